//! The data stages through the real binary: synth → ingest → fit, and the store's behaviour
//! across them (unchanged inputs are no-ops, one changed annotation gives new ids downstream).

use std::path::Path;

use crate::util::Dir;

/// A small, fast campaign config (few workers, a cheap truth Monte Carlo).
const SMALL_CAMPAIGN: &str = "seed = 7\nsessions_per_worker = 2\ntruth_draws = 2000\n[workers]\napprentice = 1\njourneyman = 1\nexpert = 1\n";

pub fn small_campaign(dir: &Dir) {
    dir.write("synth.toml", SMALL_CAMPAIGN);
    dir.run(&["synth", "--config", "synth.toml", "--out", "annotations"])
        .ok();
}

/// Rows of a native CSV as (video, worker, label, start, end, units) text.
fn csv_rows(path: &Path) -> Vec<(String, String, String, String, String, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].into(),
                f[1].into(),
                f[2].into(),
                f[3].into(),
                f[4].into(),
                f[5].into(),
            )
        })
        .collect()
}

#[test]
fn synth_then_ingest_holds_exactly_the_generated_segments() {
    let dir = Dir::new();
    small_campaign(&dir);
    let data = dir
        .run(&["--json", "ingest", "annotations/campaign.csv"])
        .json_data();
    let id = data["artifact"]["id"].as_str().unwrap().to_string();
    assert_eq!(data["summary"]["rejected"], 0, "{data}");
    let generated = csv_rows(&dir.join("annotations/campaign.csv"));
    assert_eq!(data["summary"]["segments"], generated.len());

    let df =
        hrc::durations::read_parquet(&dir.join(&format!("models/durations/{id}/segments.parquet")))
            .unwrap();
    let col = |n: &str| df.column(n).unwrap().clone();
    let (video, worker, label) = (col("video"), col("worker"), col("label"));
    let (start_us, end_us, units) = (col("start_us"), col("end_us"), col("units"));
    let mut table: Vec<(String, String, String, i64, i64, f64)> = (0..df.height())
        .map(|i| {
            (
                video.str().unwrap().get(i).unwrap().to_string(),
                worker.str().unwrap().get(i).unwrap().to_string(),
                label.str().unwrap().get(i).unwrap().to_string(),
                start_us.i64().unwrap().get(i).unwrap(),
                end_us.i64().unwrap().get(i).unwrap(),
                units.f64().unwrap().get(i).unwrap(),
            )
        })
        .collect();
    let micros = |s: &str| hrc::ingest::time::parse_micros(s.as_bytes(), false).unwrap();
    let mut expected: Vec<_> = generated
        .iter()
        .map(|(v, w, l, s, e, u)| {
            (
                v.clone(),
                w.clone(),
                l.clone(),
                micros(s),
                micros(e),
                u.parse::<f64>().unwrap(),
            )
        })
        .collect();
    table.sort_by(|a, b| a.partial_cmp(b).unwrap());
    expected.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(table, expected);
}

#[test]
fn the_elan_copy_of_a_campaign_ingests_to_the_same_segments() {
    let dir = Dir::new();
    small_campaign(&dir);
    let csv = dir
        .run(&["--json", "ingest", "annotations/campaign.csv"])
        .json_data();
    let elan = dir
        .run(&["--json", "ingest", "annotations/elan"])
        .json_data();
    assert_eq!(elan["summary"]["rejected"], 0, "{elan}");
    assert_eq!(elan["summary"]["segments"], csv["summary"]["segments"]);
    assert_eq!(elan["summary"]["groups"], csv["summary"]["groups"]);
}

#[test]
fn unchanged_sources_are_a_no_op_and_one_changed_byte_renews_ids_downstream() {
    let dir = Dir::new();
    small_campaign(&dir);
    let first = dir
        .run(&["--json", "ingest", "annotations/campaign.csv"])
        .json_data();
    assert_eq!(first["artifact"]["outcome"], "created");
    let again = dir
        .run(&["--json", "ingest", "annotations/campaign.csv"])
        .json_data();
    assert_eq!(again["artifact"]["outcome"], "existing");
    assert_eq!(again["artifact"]["id"], first["artifact"]["id"]);

    dir.write("p.toml", "[fit]\nmin_count = 3\n");
    let fit1 = dir
        .run(&["--json", "fit", "--pipeline", "p.toml"])
        .json_data();
    assert_eq!(fit1["artifact"]["outcome"], "created");
    let fit_again = dir
        .run(&["--json", "fit", "--pipeline", "p.toml"])
        .json_data();
    assert_eq!(fit_again["artifact"]["outcome"], "existing");
    assert_eq!(fit_again["artifact"]["id"], fit1["artifact"]["id"]);

    // Move one segment's end by a millisecond: a new table, and a new fit on it.
    let path = dir.join("annotations/campaign.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut f: Vec<String> = lines[1].split(',').map(str::to_string).collect();
    let end: f64 = f[4].parse().unwrap();
    f[4] = format!("{:.3}", end + 0.001);
    lines[1] = f.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let changed = dir
        .run(&["--json", "ingest", "annotations/campaign.csv"])
        .json_data();
    assert_eq!(changed["artifact"]["outcome"], "created");
    assert_ne!(changed["artifact"]["id"], first["artifact"]["id"]);
    let fit2 = dir
        .run(&["--json", "fit", "--pipeline", "p.toml"])
        .json_data();
    assert_ne!(fit2["artifact"]["id"], fit1["artifact"]["id"]);
    assert_eq!(fit2["durations"], changed["artifact"]["id"]);
    dir.run(&["artifacts", "verify"]).ok();
    let lineage = dir
        .run(&[
            "artifacts",
            "show",
            fit2["artifact"]["id"].as_str().unwrap(),
        ])
        .ok();
    assert!(lineage.contains("annotations/campaign.csv"), "{lineage}");
}

#[test]
fn synth_never_overwrites_different_files() {
    let dir = Dir::new();
    small_campaign(&dir);
    let again = dir
        .run(&["synth", "--config", "synth.toml", "--out", "annotations"])
        .ok();
    assert!(again.contains("up to date"), "{again}");
    let err = dir
        .run(&[
            "synth",
            "--config",
            "synth.toml",
            "--seed",
            "8",
            "--out",
            "annotations",
        ])
        .user_error();
    assert!(err.contains("refusing to overwrite"), "{err}");
}

#[test]
fn the_shipped_campaign_fits_to_its_generator_truth() {
    // The committed sample data and the generator's Monte Carlo truth beside it.
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = Dir::new();
    let csv = format!("{root}/annotations/campaign.csv");
    let workers = format!("{root}/annotations/workers.csv");
    dir.run(&["ingest", "--workers", &workers, &csv]).ok();
    let fit = dir.run(&["--json", "fit"]).json_data();
    let truth: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{root}/annotations/truth.json")).unwrap(),
    )
    .unwrap();
    let groups = fit["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 24, "8 subtasks x 3 skills");
    let mut covered = 0;
    let mut total = 0;
    for g in groups {
        let t = truth["groups"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["subtask"] == g["subtask"] && t["skill"] == g["skill"])
            .unwrap_or_else(|| panic!("no truth for {g}"));
        let q = ["q05_s", "q25_s", "q75_s", "q95_s"].map(|k| t[k].as_f64().unwrap());
        for (k, q) in q.iter().enumerate() {
            let ci = &g["vertex_ci"][k];
            let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
            total += 1;
            if *q >= lo && *q <= hi {
                covered += 1;
            }
        }
    }
    // 95% intervals: with 96 vertices a handful outside is chance; the bootstrap also ignores
    // that observations of one worker share a speed, so it is somewhat narrow.
    let share = covered as f64 / total as f64;
    assert!(
        share >= 0.8,
        "only {covered}/{total} true quantiles inside the fitted 95% intervals"
    );
}
