//! Beyond one machine, without an engine: a `file://` remote store shared by separate stores
//! (as separate machines would), the team study in shards merged back to the one-machine study
//! byte for byte, comparison shards, `hrc run` pulling instead of recomputing, and sweeps.

use crate::train::TINY_PIPELINE;
use crate::util::Dir;

const STUDY: &str = "\
[teams]
sizes = [3, 4]
realizations = 40
ga_budget = 300
samples = 2
judge = 8
";

/// A trained tiny campaign whose `hrc run` is up to date in `models/`.
fn campaign(dir: &Dir) -> String {
    crate::pipeline::small_campaign(dir);
    let text = format!("{TINY_PIPELINE}{STUDY}[ingest]\npaths = [\"annotations/campaign.csv\"]\n");
    dir.write("p.toml", &text);
    dir.run(&["run", "--pipeline", "p.toml"]).ok();
    text
}

fn remote(dir: &Dir) -> String {
    format!("file://{}", dir.join("remote").display())
}

fn latest(dir: &Dir, models: &str, kind: &str) -> String {
    std::fs::read_to_string(dir.join(models).join(kind).join("latest"))
        .unwrap()
        .trim()
        .to_string()
}

fn version_files(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.file_name().unwrap() != "manifest.json")
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

#[test]
fn a_study_in_shards_on_separate_stores_merges_to_the_one_machine_study_byte_for_byte() {
    let dir = Dir::new();
    campaign(&dir);
    let url = remote(&dir);
    let pushed = dir.run(&["--remote", &url, "artifacts", "push"]).ok();
    assert!(pushed.contains("pushed"), "{pushed}");
    let policy = latest(&dir, "models", "policies");
    let svtnn = latest(&dir, "models", "svtnn");
    // Each shard on a store of its own, with only the remote in common; the policy and the
    // svtnn are pulled by id.
    for i in 0..3 {
        let models = format!("m{i}");
        let shard = format!("{i}/3");
        let out = dir
            .run(&[
                "--models",
                &models,
                "--remote",
                &url,
                "teams",
                "--pipeline",
                "p.toml",
                "--policy",
                &policy,
                "--svtnn",
                &svtnn,
                "--shard",
                &shard,
                "--push",
            ])
            .ok();
        assert!(out.contains(&format!("shard {shard}")), "{out}");
    }
    let merged = dir
        .run(&[
            "--json",
            "--models",
            "mm",
            "--remote",
            &url,
            "teams",
            "merge",
            "--shards",
            "3",
            "--pipeline",
            "p.toml",
            "--policy",
            &policy,
            "--svtnn",
            &svtnn,
        ])
        .json_data();
    let one = dir
        .run(&["--json", "teams", "--pipeline", "p.toml"])
        .json_data();
    assert_eq!(merged["id"], one["id"], "the merge is the same version");
    let at = |models: &str, id: &serde_json::Value| {
        dir.join(models).join("teams").join(id.as_str().unwrap())
    };
    let (a, b) = (
        version_files(&at("mm", &merged["id"])),
        version_files(&at("models", &one["id"])),
    );
    assert_eq!(
        a.iter().map(|f| &f.0).collect::<Vec<_>>(),
        ["gantt-3.svg", "gantt-4.svg", "teams.json", "teams.parquet"]
    );
    assert!(
        a == b,
        "the merged payload differs from the one-machine study"
    );
    // A missing shard is named, with the command that makes it.
    let e = dir
        .run(&[
            "--models",
            "m0",
            "teams",
            "merge",
            "--shards",
            "3",
            "--pipeline",
            "p.toml",
            "--policy",
            &policy,
            "--svtnn",
            &svtnn,
        ])
        .user_error();
    assert!(
        e.contains("shard 1/3") && e.contains("hrc teams --shard 1/3"),
        "{e}"
    );
}

#[test]
fn run_with_a_remote_pulls_what_another_machine_made_and_pushes_what_it_makes() {
    let dir = Dir::new();
    let text = campaign(&dir);
    let url = remote(&dir);
    dir.run(&["--remote", &url, "artifacts", "push"]).ok();
    dir.write("q.toml", format!("{text}[store]\nremote = \"{url}\"\n"));
    let out = dir
        .run(&["--models", "fresh", "run", "--pipeline", "q.toml"])
        .ok();
    for stage in ["ingest", "fit", "train", "schedule"] {
        let line = out
            .lines()
            .find(|l| l.trim_start().starts_with(stage))
            .unwrap();
        assert!(line.contains("pulled"), "{stage} was not pulled: {out}");
    }
    let v = dir.run(&["--models", "fresh", "artifacts", "verify"]).ok();
    assert!(v.contains("0 problem(s)"), "{v}");
    // A changed stage is computed, and --push publishes it.
    dir.write(
        "r.toml",
        format!("{text}[store]\nremote = \"{url}\"\n").replace("samples = 4", "samples = 3"),
    );
    let out = dir
        .run(&["--models", "fresh", "run", "--pipeline", "r.toml", "--push"])
        .ok();
    let line = out
        .lines()
        .find(|l| l.trim_start().starts_with("schedule"))
        .unwrap();
    assert!(line.contains("created"), "{out}");
    assert!(out.contains("pushed 1 version(s)"), "{out}");
    let listed = dir
        .run(&["--remote", &url, "artifacts", "pull", "--dry-run"])
        .ok();
    let id = latest(&dir, "fresh", "schedules");
    assert!(listed.contains(&id), "{listed}");
}

#[test]
fn a_damaged_remote_object_is_named_on_pull_and_nothing_is_written() {
    let dir = Dir::new();
    campaign(&dir);
    let url = remote(&dir);
    dir.run(&["--remote", &url, "artifacts", "push"]).ok();
    let policy = latest(&dir, "models", "policies");
    let svtnn = latest(&dir, "models", "svtnn");
    let victim = std::fs::read_dir(dir.join("remote/svtnn").join(&svtnn))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.is_file() && p.file_name().unwrap() != "manifest.json")
        .unwrap();
    let mut bytes = std::fs::read(&victim).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x20;
    std::fs::write(&victim, bytes).unwrap();
    let e = dir
        .run(&[
            "--models",
            "other",
            "--remote",
            &url,
            "artifacts",
            "pull",
            &policy,
        ])
        .user_error();
    let name = victim.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        e.contains(&format!("svtnn/{svtnn}/{name}")) && e.contains("sha256"),
        "{e}"
    );
    let v = dir.run(&["--models", "other", "artifacts", "list"]).ok();
    assert!(v.contains("no artifacts"), "{v}");
}

#[test]
fn a_comparison_in_shards_merges_to_the_one_machine_tables() {
    let dir = Dir::new();
    campaign(&dir);
    let flags = [
        "compare",
        "--pipeline",
        "p.toml",
        "--teams",
        "2W+1P+2T,1W+1P+1T",
        "--cases",
        "2",
        "--realizations",
        "30",
        "--samples",
        "2",
        "--ga-budget",
        "300",
        "--judge",
        "8",
        "--anchor-draws",
        "4",
    ];
    let mut one_args = vec!["--json"];
    one_args.extend(flags);
    let one = dir.run(&one_args).json_data();
    let mut files = Vec::new();
    for i in 0..3 {
        let (shard, out) = (format!("{i}/3"), format!("shard-{i}.json"));
        let mut args = flags.to_vec();
        args.extend(["--shard", &shard, "--out", &out]);
        dir.run(&args).ok();
        files.push(out);
    }
    let mut merge = vec!["--json", "compare", "merge"];
    // In any order.
    merge.extend(files.iter().rev().map(String::as_str));
    let merged = dir.run(&merge).json_data();
    assert_eq!(merged, one);
    let e = dir
        .run(&["compare", "merge", &files[0], &files[2]])
        .user_error();
    assert!(e.contains("1/3") && e.contains("missing"), "{e}");
}

#[test]
fn a_sweep_writes_checked_variants_and_one_job_per_line_and_never_overwrites() {
    let dir = Dir::new();
    dir.write("p.toml", TINY_PIPELINE);
    let args = [
        "sweep",
        "p.toml",
        "--seeds",
        "1..3",
        "--set",
        "train.iterations=2,4",
        "--set",
        "schedule.method=ga,mwkr",
        "--out",
        "sw",
    ];
    let out = dir.run(&args).ok();
    assert!(out.contains("wrote 8 variant(s)"), "{out}");
    let jobs = std::fs::read_to_string(dir.join("sw/jobs.txt")).unwrap();
    assert_eq!(jobs.lines().count(), 8);
    let first = jobs.lines().next().unwrap();
    let path = first.strip_prefix("hrc run --pipeline ").unwrap();
    let shown = dir.run(&["config", "show", "--pipeline", path]).ok();
    assert!(
        shown.contains("iterations = 2") && shown.contains("method = \"ga\""),
        "{shown}"
    );
    // The same sweep again is a no-op; a variant edited by hand is not overwritten.
    dir.run(&args).ok();
    std::fs::write(dir.join(path), "# mine\n").unwrap();
    let e = dir.run(&args).user_error();
    assert!(e.contains("not overwriting"), "{e}");
    let e = dir
        .run(&[
            "sweep",
            "p.toml",
            "--seeds",
            "1",
            "--set",
            "train.iteratons=2",
            "--out",
            "s2",
        ])
        .user_error();
    assert!(e.contains("iteratons"), "{e}");
    assert!(!dir.join("s2/jobs.txt").exists());
}

#[test]
fn an_exported_policy_is_safetensors_with_its_spec_and_is_never_overwritten() {
    let dir = Dir::new();
    campaign(&dir);
    let out = dir
        .run(&["--json", "export", "policy", "latest", "--out", "exp"])
        .json_data();
    let bytes = std::fs::read(dir.join("exp/model.safetensors")).unwrap();
    let tensors = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let spec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("exp/policy.json")).unwrap())
            .unwrap();
    let listed = spec["tensors"].as_array().unwrap();
    assert_eq!(tensors.len(), listed.len());
    assert_eq!(out["tensors"].as_u64().unwrap() as usize, listed.len());
    let mut total = 0;
    for t in listed {
        let view = tensors.tensor(t["name"].as_str().unwrap()).unwrap();
        assert_eq!(view.dtype(), safetensors::Dtype::F32);
        let shape: Vec<usize> = serde_json::from_value(t["shape"].clone()).unwrap();
        assert_eq!(view.shape(), shape.as_slice());
        total += shape.iter().product::<usize>();
    }
    assert_eq!(out["parameters"].as_u64().unwrap() as usize, total);
    assert_eq!(spec["policy"], out["policy"]);
    // The same export again is a no-op; a file changed by hand is not overwritten.
    dir.run(&["export", "policy", "latest", "--out", "exp"])
        .ok();
    std::fs::write(dir.join("exp/policy.json"), "{}").unwrap();
    let e = dir
        .run(&["export", "policy", "latest", "--out", "exp"])
        .user_error();
    assert!(e.contains("not overwriting"), "{e}");
}

#[test]
fn a_schedule_exports_as_microsoft_project_xml_with_every_task_resource_and_link() {
    let dir = Dir::new();
    campaign(&dir);
    let out = dir
        .run(&[
            "schedule",
            "--pipeline",
            "p.toml",
            "--method",
            "mwkr",
            "--out",
            "s.json",
            "--export-instance",
            "i.json",
            "--export",
            "mspdi",
            "s.xml",
        ])
        .ok();
    assert!(out.contains("mspdi: s.xml"), "{out}");
    let xml = std::fs::read_to_string(dir.join("s.xml")).unwrap();
    let schedule: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    let instance: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("i.json")).unwrap()).unwrap();
    let count = |tag: &str| xml.matches(&format!("<{tag}>")).count();
    let tasks = schedule["assignments"].as_array().unwrap().len();
    assert_eq!(count("Task"), tasks + 1);
    assert_eq!(count("Assignment"), tasks);
    assert_eq!(
        count("Resource"),
        instance["executors"].as_array().unwrap().len()
    );
    let links: usize = instance["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["predecessors"].as_array().map_or(0, Vec::len))
        .sum();
    assert_eq!(count("PredecessorLink"), links);
    assert_eq!(
        count("Value"),
        tasks,
        "a P95 finish per task under the SVTNNs"
    );
    assert!(xml.contains("<StartDate>2026-01-05T08:00:00</StartDate>"));
    let e = dir
        .run(&[
            "schedule",
            "--pipeline",
            "p.toml",
            "--method",
            "mwkr",
            "--export",
            "mpp",
            "x",
        ])
        .user_error();
    assert!(e.contains("expected mspdi"), "{e}");
}
