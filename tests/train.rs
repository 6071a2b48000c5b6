//! `hrc train`, `hrc schedule --method policy` and `hrc evaluate --online` through the binary,
//! on a tiny training config (small meshes, a few iterations) so each run takes seconds.

use crate::util::Dir;

/// A pipeline whose training run is tiny: 6 iterations on meshes of 3–5 bars.
pub const TINY_PIPELINE: &str = "\
[pipeline]
seed = 1
[fit]
min_count = 3
[task]
main_bars = 4
distribution_bars = 4
[team]
spec = \"2W+1P+2T\"
[schedule]
method = \"policy\"
samples = 4
[train]
iterations = 6
envs = 2
validation = 2
validate_every = 3
checkpoint_every = 2
seed = 5
[train.instances]
main_bars = [3, 5]
distribution_bars = [3, 5]
workers = [1, 2]
placing = [0, 1]
tying = [0, 2]
team_size = [2, 5]
[train.ppo]
epochs = 2
minibatch = 16
[train.net]
d_model = 8
heads = 2
hidden = 16
";

/// A campaign fitted and ready to train on.
fn fitted(dir: &Dir) {
    crate::pipeline::small_campaign(dir);
    dir.write("p.toml", TINY_PIPELINE);
    dir.run(&["ingest", "--pipeline", "p.toml", "annotations/campaign.csv"])
        .ok();
    dir.run(&["fit", "--pipeline", "p.toml"]).ok();
}

/// A fitted campaign with the tiny policy trained on it.
fn trained(dir: &Dir) {
    fitted(dir);
    dir.run(&["train", "--pipeline", "p.toml"]).ok();
}

fn policy_dir(dir: &Dir) -> std::path::PathBuf {
    let id = std::fs::read_to_string(dir.join("models/policies/latest")).unwrap();
    dir.join(&format!("models/policies/{}", id.trim()))
}

#[test]
fn train_writes_a_complete_policy_artifact_and_is_then_up_to_date() {
    let dir = Dir::new();
    fitted(&dir);
    let data = dir
        .run(&["--json", "train", "--pipeline", "p.toml"])
        .json_data();
    assert_eq!(data["resumed_from"], 0, "{data}");
    let out = policy_dir(&dir);
    for f in [
        "policy.bpk",
        "policy.json",
        "train.json",
        "metrics.csv",
        "validation.json",
        "reward.svg",
        "loss.svg",
        "tensorboard/events.out.tfevents.hrc",
        "manifest.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing in {}", out.display());
    }
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6, "{csv}");
    let validation: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("validation.json")).unwrap())
            .unwrap();
    assert_eq!(validation.as_array().map(Vec::len), Some(2), "{validation}");
    let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"svtnn\""), "{manifest}");
    // The run folder is gone once the artifact is stored.
    assert!(!dir.join("models/.runs").read_dir().unwrap().any(|_| true));
    let again = dir
        .run(&["--json", "train", "--pipeline", "p.toml"])
        .json_data();
    assert!(again["resumed_from"].is_null(), "{again}");
    dir.run(&["artifacts", "verify"]).ok();
}

/// A stored policy's parameters by value.
fn weights(artifact: &std::path::Path) -> Vec<f32> {
    let meta: hrc::rl::dispatch::infer::PolicyMeta =
        serde_json::from_str(&std::fs::read_to_string(artifact.join("policy.json")).unwrap())
            .unwrap();
    let device = burn::prelude::Device::flex();
    let width = meta.inputs().task_features();
    let policy = hrc::rl::train::trainer::load_policy(
        &meta.net,
        width,
        &artifact.join("policy.bpk"),
        &device,
    )
    .unwrap();
    hrc::rl::train::trainer::weights(&policy)
}

#[test]
fn a_resumed_run_ends_with_the_weights_of_an_uninterrupted_one() {
    resumed_equals_uninterrupted(TINY_PIPELINE);
}

#[test]
fn a_resumed_run_of_the_host_engine_ends_with_the_uninterrupted_weights() {
    let host = TINY_PIPELINE.replace("[train.ppo]\n", "[train.ppo]\nengine = \"host\"\n");
    assert_ne!(host, TINY_PIPELINE);
    resumed_equals_uninterrupted(&host);
}

/// `pipeline` trained in one go and stopped then resumed: the same weights and metrics.
fn resumed_equals_uninterrupted(pipeline: &str) {
    let dir = Dir::new();
    fitted(&dir);
    dir.write("p.toml", pipeline);
    // Killed after iteration 3: the checkpoint of iteration 2 survives, iteration 3 is lost.
    let stopped = dir.run(&["train", "--pipeline", "p.toml", "--stop-after", "3"]);
    assert!(stopped.user_error().contains("--resume"));
    let refused = dir.run(&["train", "--pipeline", "p.toml"]);
    assert!(
        refused.user_error().contains("iteration 2 of 6"),
        "{}",
        refused.stderr()
    );
    let data = dir
        .run(&["--json", "train", "--pipeline", "p.toml", "--resume"])
        .json_data();
    assert_eq!(data["resumed_from"], 2, "{data}");
    let resumed = weights(&policy_dir(&dir));
    let resumed_csv = std::fs::read_to_string(policy_dir(&dir).join("metrics.csv")).unwrap();

    let fresh = Dir::new();
    fitted(&fresh);
    fresh.write("p.toml", pipeline);
    fresh.run(&["train", "--pipeline", "p.toml"]).ok();
    let whole = weights(&policy_dir(&fresh));
    let whole_csv = std::fs::read_to_string(policy_dir(&fresh).join("metrics.csv")).unwrap();
    assert_eq!(policy_dir(&dir).file_name(), policy_dir(&fresh).file_name());
    assert!(!whole.is_empty());
    assert!(
        resumed == whole,
        "resumed weights differ from the uninterrupted run's"
    );
    // Same rewards and losses row for row (the three seconds columns are wall time).
    let strip = |csv: &str| -> Vec<String> {
        csv.lines()
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                [&f[..11], &f[14..]].concat().join(",")
            })
            .collect()
    };
    assert_eq!(strip(&resumed_csv), strip(&whole_csv));
}

/// `hrc evaluate --online` of the plan in s.json under `realizations` draws.
fn online(dir: &Dir, realizations: &str) -> serde_json::Value {
    dir.run(&[
        "--json",
        "evaluate",
        "--pipeline",
        "p.toml",
        "--online",
        "--schedule",
        "s.json",
        "--realizations",
        realizations,
    ])
    .json_data()
}

#[test]
fn schedule_and_online_evaluation_with_the_policy() {
    let dir = Dir::new();
    trained(&dir);
    let greedy = dir
        .run(&[
            "--json",
            "schedule",
            "--pipeline",
            "p.toml",
            "--method",
            "policy",
            "--out",
            "s.json",
            "--gantt",
            "g.svg",
        ])
        .json_data();
    assert_eq!(greedy["method"], "policy", "{greedy}");
    let sampled = dir
        .run(&[
            "--json",
            "schedule",
            "--pipeline",
            "p.toml",
            "--method",
            "policy",
            "--sample",
            "8",
        ])
        .json_data();
    assert!(sampled["makespan"].as_f64().unwrap() > 0.0);
    assert!(dir.join("g.svg").is_file());
    let r = online(&dir, "50");
    assert_eq!(r["n"], 50, "{r}");
    assert_eq!(r["planned"], greedy["makespan"]);
    assert!(r["mean"].as_f64().unwrap() > 0.0);
    // Anchored on the schedule: its planned makespan is the schedule's, and the run says how
    // often it deviated.
    let anchor_args = [
        "evaluate",
        "--pipeline",
        "p.toml",
        "--online",
        "--anchor",
        "--anchor-draws",
        "4",
        "--schedule",
        "s.json",
        "--realizations",
        "30",
    ];
    let anchored = dir.run(&anchor_args);
    let text = anchored.ok();
    assert!(text.contains("anchored on the policy schedule"), "{text}");
    // The JSON carries every figure the line prints: the fixed plan's E[C] under the same
    // realizations, the change against it and its paired p-value, the deviation counts.
    let json = dir
        .run(&[&["--json"], &anchor_args[..]].concat())
        .json_data();
    let a = &json["anchored"];
    let (mean, fixed) = (
        json["mean"].as_f64().unwrap(),
        a["fixed"]["mean"].as_f64().unwrap(),
    );
    assert_eq!(a["fixed"]["n"], 30, "{json}");
    assert!(
        text.contains(&format!("E[C] {fixed:.1}, anchored")),
        "{text}\n{json}"
    );
    let change = a["change"].as_f64().unwrap();
    assert!((change - (mean - fixed) / fixed).abs() < 1e-12, "{json}");
    assert!(
        text.contains(&format!("anchored {:+.2}%", 100.0 * change)),
        "{text}"
    );
    let p = a["p_value"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p), "{json}");
    let events = a["deviations"]["events"].as_u64().unwrap();
    assert!(text.contains(&format!("of {events} events")), "{text}");
    assert_eq!(json["schedule_method"], "policy");
    assert!(
        json["policy"].as_str().is_some_and(|s| s.len() == 16),
        "{json}"
    );
    assert!(text.contains("30 realizations"), "{text}");
    let planned = format!("planned {:.1}", greedy["makespan"].as_f64().unwrap());
    assert!(text.contains(&planned), "{text}");
    let usage = dir.run(&["evaluate", "--pipeline", "p.toml", "--online", "--anchor"]);
    assert_eq!(usage.code(), 2, "a usage error");
    assert!(usage.stderr().contains("--schedule"), "{}", usage.stderr());
}

/// The session-9 inputs and the sharded update together: a policy that reads completion
/// bounds (17 features per subtask), pools over open subtasks and prunes scheduled subtasks'
/// edges trains on 2 shards, then plans and dispatches online with what its artifact records.
#[test]
fn a_policy_with_bounds_open_pooling_and_pruned_edges_trains_and_plans() {
    let dir = Dir::new();
    crate::pipeline::small_campaign(&dir);
    let pipeline = TINY_PIPELINE
        .replace(
            "[train]\n",
            "[train]\nbounds = true\npool = \"open\"\nprune = true\n",
        )
        .replace("[train.ppo]\n", "[train.ppo]\nshards = 2\n");
    dir.write("p.toml", &pipeline);
    dir.run(&["ingest", "--pipeline", "p.toml", "annotations/campaign.csv"])
        .ok();
    dir.run(&["fit", "--pipeline", "p.toml"]).ok();
    dir.run(&["train", "--pipeline", "p.toml"]).ok();
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(policy_dir(&dir).join("policy.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        (&meta["bounds"], &meta["pool"], &meta["prune"]),
        (
            &serde_json::json!(true),
            &serde_json::json!("open"),
            &serde_json::json!(true)
        ),
        "{meta}"
    );
    // Its weights load into a network of the width its policy.json records.
    assert!(!weights(&policy_dir(&dir)).is_empty());
    let plan = dir
        .run(&[
            "--json",
            "schedule",
            "--pipeline",
            "p.toml",
            "--method",
            "policy",
            "--out",
            "s.json",
        ])
        .json_data();
    assert!(plan["makespan"].as_f64().unwrap() > 0.0, "{plan}");
    let r = online(&dir, "8");
    assert_eq!(r["n"], 8, "{r}");
}

/// A mesh far larger than any in training, split into batches, and a larger team: the policy
/// still plans it (best of 4 judged by E[C]), and the schedule passes the independent checker.
#[test]
fn a_larger_batched_mesh_than_any_trained_on_gets_a_feasible_plan() {
    let dir = Dir::new();
    trained(&dir);
    let big = TINY_PIPELINE
        .replace("main_bars = 4\ndistribution_bars = 4", "main_bars = 12\ndistribution_bars = 10\ntransport_batches = 3\nmarking_batches = 2\nmain_bar_batches = 2\ndistribution_bar_batches = 2")
        .replace("spec = \"2W+1P+2T\"", "spec = \"4W+2P+5T\"");
    assert!(big.contains("transport_batches = 3"));
    dir.write("big.toml", &big);
    let schedule = dir
        .run(&[
            "--json",
            "schedule",
            "--pipeline",
            "big.toml",
            "--method",
            "policy",
            "--policy",
            "latest",
            "--sample",
            "4",
            "--judge",
            "50",
            "--out",
            "s.json",
            "--export-instance",
            "i.json",
        ])
        .json_data();
    assert!(schedule["makespan"].as_f64().unwrap() > 0.0, "{schedule}");
    let inst = hrc::sched::model::instance::Instance::from_json(
        &std::fs::read_to_string(dir.join("i.json")).unwrap(),
    )
    .unwrap();
    assert!(inst.tasks.iter().any(|t| t.id == "S21.3"));
    let s = hrc::sched::output::schedule::Schedule::from_json(
        &std::fs::read_to_string(dir.join("s.json")).unwrap(),
    )
    .unwrap();
    let violations = hrc::sched::output::check::check(&inst, &s, Default::default());
    assert!(violations.is_empty(), "{violations:?}");
}

#[test]
fn a_damaged_weights_file_is_refused_with_its_name() {
    let dir = Dir::new();
    trained(&dir);
    let weights = policy_dir(&dir).join("policy.bpk");
    let bytes = std::fs::read(&weights).unwrap();
    std::fs::write(&weights, &bytes[..bytes.len() / 2]).unwrap();
    let err = dir
        .run(&["schedule", "--pipeline", "p.toml", "--method", "policy"])
        .user_error();
    assert!(err.contains("policy.bpk"), "{err}");
}

#[test]
fn a_team_with_an_executor_kind_never_trained_on_is_refused() {
    let dir = Dir::new();
    fitted(&dir);
    dir.write(
        "workers_only.toml",
        TINY_PIPELINE.replace(
            "placing = [0, 1]\ntying = [0, 2]",
            "placing = [0, 0]\ntying = [0, 0]",
        ),
    );
    dir.run(&["train", "--pipeline", "workers_only.toml"]).ok();
    let err = dir
        .run(&[
            "schedule",
            "--pipeline",
            "p.toml",
            "--method",
            "policy",
            "--team",
            "2W+1T",
        ])
        .user_error();
    assert!(err.contains("TyingRobot") && err.contains("T1"), "{err}");
}

#[test]
fn an_svtnn_artifact_without_a_subtask_the_mesh_needs_is_refused() {
    let dir = Dir::new();
    fitted(&dir);
    let id = std::fs::read_to_string(dir.join("models/svtnn/latest")).unwrap();
    let path = dir.join(&format!("models/svtnn/{}/svtnn.json", id.trim()));
    let mut fits: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    fits.retain(|g| g["subtask"] != "tie_middle");
    std::fs::write(&path, serde_json::to_string(&fits).unwrap()).unwrap();
    let err = dir.run(&["train", "--pipeline", "p.toml"]).user_error();
    assert!(err.contains("tie_middle"), "{err}");
}

#[test]
fn bad_train_settings_are_named() {
    let dir = Dir::new();
    fitted(&dir);
    dir.write(
        "bad.toml",
        TINY_PIPELINE.replace("workers = [1, 2]", "workers = [3, 1]"),
    );
    let err = dir.run(&["train", "--pipeline", "bad.toml"]).user_error();
    assert!(err.contains("workers") && err.contains("[3, 1]"), "{err}");
}

#[test]
fn compare_runs_the_generalization_set_and_the_searches_at_equal_wall_time() {
    let dir = Dir::new();
    trained(&dir);
    let args = [
        "--json",
        "compare",
        "--pipeline",
        "p.toml",
        "--generalization",
        "2",
        "--realizations",
        "20",
        "--samples",
        "2",
        "--ga-budget",
        "500",
        "--judge",
        "20",
        "--budgets",
        "0.05",
    ];
    let data = dir.run(&args).json_data();
    let summary = data["summary"].as_array().unwrap();
    let labels: Vec<&str> = summary
        .iter()
        .map(|s| s["team"].as_str().unwrap())
        .collect();
    // Two cases, each its own mesh and team: "g1 MxN xW+yP+zT".
    assert!(
        labels
            .iter()
            .all(|l| l.starts_with("g1 ") || l.starts_with("g2 ")),
        "{labels:?}"
    );
    assert!(
        labels.contains(&labels[0]) && labels.iter().any(|l| *l != labels[0]),
        "{labels:?}"
    );
    for l in &labels {
        let parts: Vec<&str> = l.split(' ').collect();
        let (m, n) = parts[1].split_once('x').unwrap();
        for bars in [m, n] {
            assert!((8..=24).contains(&bars.parse::<u32>().unwrap()), "{l}");
        }
        let team: Vec<u32> = parts[2]
            .split(['W', 'P', 'T', '+'])
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().unwrap())
            .collect();
        assert!(
            (3..=12).contains(&team.iter().sum::<u32>()) && team[0] >= 1,
            "{l}"
        );
    }
    let methods: Vec<&str> = summary
        .iter()
        .map(|s| s["method"].as_str().unwrap())
        .collect();
    for m in ["ga 0.05s", "saa ga 0.05s", "robust 0.05s"] {
        assert_eq!(
            methods.iter().filter(|x| **x == m).count(),
            2,
            "{m}: {methods:?}"
        );
    }
    let paired = data["paired"].as_array().unwrap();
    for (method, against) in [
        ("robust 0.05s", "ga 0.05s"),
        ("robust 0.05s", "saa ga 0.05s"),
        ("saa ga 0.05s", "ga 0.05s"),
    ] {
        assert_eq!(
            paired
                .iter()
                .filter(|t| t["method"] == method && t["against"] == against)
                .count(),
            2,
            "{method} against {against}"
        );
    }
    // The same seed draws the same cases.
    assert_eq!(
        dir.run(&args).json_data()["summary"][0]["team"],
        summary[0]["team"]
    );
    // The SAA searches need realizations to score under.
    let mut zero = args.to_vec();
    zero[13] = "0";
    let err = dir.run(&zero[1..]).user_error();
    assert!(err.contains("--judge"), "{err}");
}

#[test]
fn compare_on_validation_cases_pools_them_and_pairs_the_final_choice_with_the_search_alone() {
    let dir = Dir::new();
    trained(&dir);
    let args = [
        "--json",
        "compare",
        "--pipeline",
        "p.toml",
        "--validation-cases",
        "3",
        "--realizations",
        "20",
        "--samples",
        "2",
        "--ga-budget",
        "500",
        "--judge",
        "20",
        "--budgets",
        "0.05",
        "--selection-ablation",
    ];
    let data = dir.run(&args).json_data();
    let summary = data["summary"].as_array().unwrap();
    // One row per method over the three cases.
    assert!(
        summary.iter().all(|s| s["team"] == "validation"),
        "{summary:?}"
    );
    let rows = data["rows"].as_array().unwrap();
    let of = |m: &str| rows.iter().filter(|r| r["method"] == m).count();
    assert_eq!(of("robust 0.05s"), 3);
    assert_eq!(of("robust 0.05s in-sample"), 3);
    let paired = data["paired"].as_array().unwrap();
    let pair = paired
        .iter()
        .find(|t| t["method"] == "robust 0.05s" && t["against"] == "robust 0.05s in-sample")
        .expect("the final choice paired with the search alone");
    assert_eq!(pair["n"], 3 * 20);
    // Another [train] than the policy's would not draw its validation set.
    dir.write("other.toml", TINY_PIPELINE.replace("seed = 5", "seed = 6"));
    let mut other = args.to_vec();
    other[3] = "other.toml";
    let err = dir.run(&other[1..]).user_error();
    assert!(
        err.contains("--validation-cases") && err.contains("other.toml"),
        "{err}"
    );
    // It is not a set of held-out cases to report on as well (a usage error, exit 2).
    let out = dir.run(&[
        "compare",
        "--validation-cases",
        "2",
        "--generalization",
        "2",
    ]);
    assert_eq!(out.code(), 2);
    assert!(
        out.stderr().contains("--generalization"),
        "{}",
        out.stderr()
    );
}

#[test]
fn compare_reports_every_method_for_every_team() {
    let dir = Dir::new();
    trained(&dir);
    let data = dir
        .run(&[
            "--json",
            "compare",
            "--pipeline",
            "p.toml",
            "--teams",
            "1W+1P+1T,2W+1P+2T",
            "--cases",
            "1",
            "--realizations",
            "20",
            "--samples",
            "2",
            "--ga-budget",
            "500",
            "--judge",
            "20",
        ])
        .json_data();
    let summary = data["summary"].as_array().unwrap();
    // best rule, ga, greedy, best of 2, best of 2 by E[C], online (re-plan), online anchored
    // on the best of 2, online non-delay.
    assert_eq!(summary.len(), 2 * 8, "{data}");
    for s in summary {
        let (planned, expected) = (
            s["planned"].as_f64().unwrap(),
            s["expected"].as_f64().unwrap(),
        );
        assert!(planned > 0.0 && expected > 0.0, "{s}");
    }
    let methods: Vec<&str> = summary
        .iter()
        .map(|s| s["method"].as_str().unwrap())
        .collect();
    for m in [
        "ga",
        "policy online",
        "policy online non-delay",
        "policy online anchored",
        "policy best of 2 by E[C]",
    ] {
        assert!(methods.contains(&m), "{m} missing from {methods:?}");
    }
    let planned = |method: &str| -> Vec<f64> {
        summary
            .iter()
            .filter(|s| s["method"] == method)
            .map(|s| s["planned"].as_f64().unwrap())
            .collect()
    };
    // Anchored dispatching follows the judged plan.
    assert_eq!(
        planned("policy online anchored"),
        planned("policy best of 2 by E[C]")
    );
    let a = &data["anchored"];
    let count = |k: &str| a[k].as_u64().unwrap();
    assert!(
        count("events") > 0 && count("judged") <= count("events"),
        "{a}"
    );
    assert!(count("taken") <= count("judged"), "{a}");
    // Paired tests per team: greedy vs best rule, best of 2 (and judged) vs GA, the judged
    // plan vs greedy, online vs the best fixed plan, anchored online vs the judged plan it
    // follows, both online vs GA, each over cases × realizations.
    let paired = data["paired"].as_array().unwrap();
    assert_eq!(paired.len(), 2 * 8, "{data}");
    for t in paired {
        assert_eq!(t["n"], 20, "{t}");
        for p in ["expected_p", "rd_p"] {
            let p = t[p].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&p), "{t}");
        }
    }
    let pairs: Vec<(&str, &str)> = paired
        .iter()
        .map(|t| {
            (
                t["method"].as_str().unwrap(),
                t["against"].as_str().unwrap(),
            )
        })
        .collect();
    assert!(
        pairs.contains(&("policy online", "policy best of 2")),
        "{pairs:?}"
    );
    assert!(
        pairs.contains(&("policy best of 2 by E[C]", "ga")),
        "{pairs:?}"
    );
    assert!(
        pairs.contains(&("policy online anchored", "policy best of 2 by E[C]")),
        "{pairs:?}"
    );
}

#[test]
fn tune_scores_policies_of_different_trainings_on_one_validation_set() {
    let dir = Dir::new();
    trained(&dir);
    let first = std::fs::read_to_string(dir.join("models/policies/latest")).unwrap();
    dir.write(
        "other.toml",
        TINY_PIPELINE
            .replace("seed = 5", "seed = 6")
            .replace("validation = 2", "validation = 3"),
    );
    dir.run(&["train", "--pipeline", "other.toml"]).ok();
    let second = std::fs::read_to_string(dir.join("models/policies/latest")).unwrap();
    assert_ne!(first, second);
    let tune = |policy: &str, of: Option<&str>| {
        let mut args = vec![
            "--json",
            "compare",
            "--policy",
            policy.trim(),
            "--tune",
            "1",
            "--samples",
            "2",
        ];
        if let Some(of) = of {
            args.extend(["--validation-of", of.trim()]);
        }
        dir.run(&args).json_data()
    };
    let own = tune(&first, None);
    let common = tune(&first, Some(&second));
    assert_eq!(common["validation_of"], second.trim(), "{common}");
    assert!(own["validation_of"].is_null(), "{own}");
    // The second training's own set, scored by the first policy: other problems (another
    // seed, three of them), so other scores.
    assert_ne!(own["rows"], common["rows"], "{own} {common}");
    // Naming the policy's own training gives its own set.
    assert_eq!(tune(&first, Some(&first))["rows"], own["rows"]);
    for r in own["rows"].as_array().unwrap() {
        // Rebar plans are scored by execution, so each row has the plans' RD.
        let rd = r["rd"].as_f64().unwrap();
        assert!(rd.is_finite() && rd > -1.0, "{r}");
    }
    let err = dir
        .run(&[
            "compare",
            "--tune",
            "1",
            "--validation-of",
            "0000000000000000",
        ])
        .user_error();
    assert!(err.contains("0000000000000000"), "{err}");
}

#[test]
fn compare_pairs_a_second_policy_with_the_first_on_the_same_cases() {
    let dir = Dir::new();
    trained(&dir);
    let first = std::fs::read_to_string(dir.join("models/policies/latest")).unwrap();
    dir.write("other.toml", TINY_PIPELINE.replace("seed = 5", "seed = 6"));
    dir.run(&["train", "--pipeline", "other.toml"]).ok();
    let second = std::fs::read_to_string(dir.join("models/policies/latest")).unwrap();
    let compare = |against: &str| {
        dir.run(&[
            "--json",
            "compare",
            "--pipeline",
            "p.toml",
            "--policy",
            first.trim(),
            "--against",
            against.trim(),
            "--teams",
            "2W+1P+2T",
            "--cases",
            "2",
            "--realizations",
            "10",
            "--samples",
            "2",
            "--ga-budget",
            "300",
        ])
        .json_data()
    };
    let pair = |data: &serde_json::Value, method: &str, against: &str| {
        data["paired"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["method"] == method && t["against"] == against)
            .unwrap_or_else(|| panic!("no {method} against {against}: {data}"))
            .clone()
    };
    let data = compare(&second);
    let methods: Vec<&str> = data["summary"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["method"].as_str().unwrap())
        .collect();
    assert!(methods.contains(&"other policy greedy"), "{methods:?}");
    assert!(methods.contains(&"other policy best of 2"), "{methods:?}");
    for (m, a) in [
        ("policy greedy", "other policy greedy"),
        ("policy best of 2", "other policy best of 2"),
    ] {
        let t = pair(&data, m, a);
        assert_eq!(t["n"], 20, "{t}");
    }
    // Another training plans otherwise (seeded, so this holds run after run).
    let changes: Vec<f64> = ["greedy", "best of 2"]
        .iter()
        .map(|m| {
            pair(&data, &format!("policy {m}"), &format!("other policy {m}"))["expected_change"]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert!(changes.iter().any(|c| *c != 0.0), "{changes:?}");
    // Against itself, every pair is the same plan under the same realizations.
    let same = compare(&first);
    let t = pair(&same, "policy greedy", "other policy greedy");
    assert_eq!(t["expected_change"], 0.0, "{t}");
    assert_eq!(t["expected_p"], 1.0, "{t}");
    // --against plans held-out cases only.
    let run = dir.run(&["compare", "--tune", "1", "--against", second.trim()]);
    assert_eq!(run.code(), 2, "a usage error");
    assert!(run.stderr().contains("--against"), "{}", run.stderr());
}

#[test]
fn a_rebar_policy_refuses_a_job_shop() {
    let dir = Dir::new();
    trained(&dir);
    let mk01 = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fjsp/mk01.fjs");
    let err = dir
        .run(&[
            "schedule",
            "--instance",
            mk01.to_str().unwrap(),
            "--method",
            "policy",
        ])
        .user_error();
    assert!(
        err.contains("trained for executor kinds") && err.contains("Machine"),
        "{err}"
    );
}

#[test]
fn a_job_shop_policy_trains_without_annotations_and_reports_brandimarte_gaps() {
    let dir = Dir::new();
    dir.write(
        "fjsp.toml",
        "[train]\niterations = 2\nenvs = 2\nproblems = 2\nvalidation = 2\nvalidate_every = 1\n\
         lambda = 0.0\nkeep = \"best\"\nmode = \"giffler_thompson\"\nreward = \"lower_bound\"\n\
         [train.instances]\nfamily = \"fjsp\"\njobs = [3, 3]\nmachines = [2, 3]\n\
         [train.net]\nd_model = 8\nheads = 2\nhidden = 8\n",
    );
    let trained = dir
        .run(&["--json", "train", "--pipeline", "fjsp.toml"])
        .json_data();
    let iteration = trained["selected"]["iteration"].as_u64().unwrap();
    assert!((1..=2).contains(&iteration), "{trained}");
    let id = trained["artifact"]
        .as_str()
        .unwrap()
        .trim_start_matches("policies/");
    let meta =
        std::fs::read_to_string(dir.join(&format!("models/policies/{id}/policy.json"))).unwrap();
    assert!(
        meta.contains("\"giffler_thompson\"") && meta.contains("\"selected\""),
        "{meta}"
    );
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fjsp");
    let data = dir
        .run(&[
            "--json",
            "compare",
            "--fjsp",
            fixtures.to_str().unwrap(),
            "--samples",
            "2",
        ])
        .json_data();
    let rows = data["fjsp"].as_array().unwrap();
    assert_eq!(rows.len(), 10, "{data}");
    for r in rows {
        // No plan beats the best-known makespan by more than rounding.
        assert!(
            r["greedy"].as_f64().unwrap() >= r["bks"].as_f64().unwrap() - 1e-9,
            "{r}"
        );
        assert!(r["sampled_gap"].as_f64().unwrap() >= -1e-9, "{r}");
        // Best of K includes the greedy plan.
        assert!(r["sampled"].as_f64() <= r["greedy"].as_f64(), "{r}");
        assert!(r["greedy_seconds"].as_f64().unwrap() > 0.0, "{r}");
    }
    // Odd shops plan correctly: one machine (2 + 3 then 4 in a row), jobs of one operation
    // (J2 on M1 after J1, J3 on M2 beside them), zero times.
    for (file, text, makespan) in [
        ("one.fjs", "2 1\n2 1 1 3 1 1 2\n1 1 1 4\n", 9.0),
        ("single.fjs", "3 2\n1 1 1 3\n1 2 1 2 2 5\n1 1 2 4\n", 5.0),
        ("zero.fjs", "2 3\n1 1 1 0\n1 1 2 0\n", 0.0),
    ] {
        dir.write(file, text);
        let data = dir
            .run(&[
                "--json",
                "schedule",
                "--instance",
                file,
                "--method",
                "policy",
                "--sample",
                "4",
            ])
            .json_data();
        assert_eq!(data["makespan"].as_f64(), Some(makespan), "{file}: {data}");
    }
    // An operation no machine can do is a parse error naming the line.
    dir.write("none.fjs", "1 3\n1 0\n");
    let err = dir
        .run(&["schedule", "--instance", "none.fjs", "--method", "policy"])
        .user_error();
    assert!(err.contains("none.fjs") && err.contains("line 2"), "{err}");
    // A job-shop policy refuses a rebar team.
    dir.write(
        "team.toml",
        "[fit]\nmin_count = 3\n[team]\nspec = \"2W+1T\"\n",
    );
    crate::pipeline::small_campaign(&dir);
    dir.run(&[
        "ingest",
        "--pipeline",
        "team.toml",
        "annotations/campaign.csv",
    ])
    .ok();
    dir.run(&["fit", "--pipeline", "team.toml"]).ok();
    let err = dir
        .run(&["schedule", "--pipeline", "team.toml", "--method", "policy"])
        .user_error();
    assert!(err.contains("trained for executor kinds"), "{err}");
    // Temperatures are tuned on the policy's validation set: greedy first, then each one.
    let tuned = dir
        .run(&["--json", "compare", "--tune", "0.5,1", "--samples", "3"])
        .json_data();
    let rows = tuned["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3, "{tuned}");
    assert!(
        rows[0]["temperature"].is_null() && rows[1]["temperature"] == 0.5,
        "{tuned}"
    );
    for r in &rows[1..] {
        // Best of K includes the greedy plan, problem by problem.
        assert!(r["ratio_to_best_rule"].as_f64() <= rows[0]["ratio_to_best_rule"].as_f64());
    }
    let err = dir
        .run(&["compare", "--tune", "0", "--samples", "3"])
        .user_error();
    assert!(err.contains("expected numbers > 0, found 0"), "{err}");
    // A missing benchmark folder is named.
    let err = dir.run(&["compare", "--fjsp", "/nonexistent"]).user_error();
    assert!(err.contains("/nonexistent/mk01.fjs"), "{err}");
}
