//! `hrc teams` and `hrc report` on a tiny campaign and policy: the tables agree with the
//! artifacts they cite, and pruning never removes a team that could have won.

use crate::train::TINY_PIPELINE;
use crate::util::Dir;

const STUDY: &str = "\
[teams]
sizes = [3, 4]
realizations = 60
ga_budget = 400
samples = 2
[report]
realizations = 80
ga_budget = 400
samples = 2
judge = 8
budgets = [0.05]
cases = [\"2W+1P+2T\", \"1W+1P+1T\"]
";

fn campaign(dir: &Dir) {
    crate::pipeline::small_campaign(dir);
    dir.write("p.toml", format!("{TINY_PIPELINE}{STUDY}"));
    dir.run(&["ingest", "--pipeline", "p.toml", "annotations/campaign.csv"])
        .ok();
    dir.run(&["fit", "--pipeline", "p.toml"]).ok();
    dir.run(&["train", "--pipeline", "p.toml"]).ok();
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

#[test]
fn the_team_study_ranks_every_team_and_prunes_only_losers() {
    let dir = Dir::new();
    campaign(&dir);
    let pruned = dir
        .run(&["--json", "teams", "--pipeline", "p.toml"])
        .json_data();
    let full = dir
        .run(&["--json", "teams", "--pipeline", "p.toml", "--no-prune"])
        .json_data();
    assert_ne!(pruned["id"], full["id"]);
    assert_eq!(full["outcome"], "created", "{full}");
    let again = dir
        .run(&["--json", "teams", "--pipeline", "p.toml", "--no-prune"])
        .json_data();
    assert_eq!(again["outcome"], "existing", "{again}");
    let rows = |d: &serde_json::Value| d["study"]["rows"].as_array().unwrap().clone();
    // 6 teams of 3 and 10 of 4, three methods each.
    assert_eq!(rows(&full).len(), 16 * 3);
    assert_eq!(rows(&pruned).len(), 16 * 3);
    assert_eq!(full["study"]["pruned_teams"], 0);
    for size in [3u64, 4] {
        let policy_rows = |d: &serde_json::Value| -> Vec<serde_json::Value> {
            rows(d)
                .into_iter()
                .filter(|r| r["size"] == size && r["method"] == "policy")
                .collect()
        };
        let all = policy_rows(&full);
        let best = all.iter().find(|r| r["rank"] == 1).unwrap();
        let best_mean = num(&best["expected"]);
        // Rank 1 has the lowest E[C]; ranks are 1..n in E[C] order.
        let mut ranked: Vec<(u64, f64)> = all
            .iter()
            .map(|r| (r["rank"].as_u64().unwrap(), num(&r["expected"])))
            .collect();
        ranked.sort_by_key(|r| r.0);
        assert_eq!(
            ranked.iter().map(|r| r.0).collect::<Vec<_>>(),
            (1..=all.len() as u64).collect::<Vec<_>>()
        );
        assert!(ranked.windows(2).all(|w| w[0].1 <= w[1].1), "{ranked:?}");
        // The pruned study finds the same best team.
        let p_best = policy_rows(&pruned)
            .into_iter()
            .find(|r| r["rank"] == 1)
            .unwrap();
        assert_eq!(p_best["team"], best["team"], "size {size}");
        for r in policy_rows(&pruned).iter().filter(|r| r["pruned"] == true) {
            // A pruned team's bound reaches the best E[C], and its E[C] (from the full study)
            // is at least its bound, within Monte Carlo error.
            assert!(num(&r["bound"]) >= num(&p_best["expected"]), "{r}");
            let same = all.iter().find(|f| f["team"] == r["team"]).unwrap();
            let se = num(&same["std"]) / 60f64.sqrt();
            assert!(
                num(&same["expected"]) + 4.0 * se >= num(&r["bound"]),
                "{same} vs {r}"
            );
            assert!(num(&same["expected"]) >= best_mean);
        }
        // Every planned row carries its statistics.
        for r in all {
            let ci = r["expected_ci"].as_array().unwrap();
            assert!(num(&ci[0]) <= num(&r["expected"]) && num(&r["expected"]) <= num(&ci[1]));
            assert!(num(&r["var95"]) >= num(&r["planned"]) * 0.5);
        }
    }
    let dir_of = |d: &serde_json::Value| dir.path().join(d["dir"].as_str().unwrap());
    let out = dir_of(&full);
    for f in [
        "teams.json",
        "teams.parquet",
        "gantt-3.svg",
        "gantt-4.svg",
        "manifest.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let again = dir
        .run(&["teams", "--pipeline", "p.toml", "--no-prune"])
        .ok();
    assert!(again.contains("up to date"), "{again}");
    let err = dir
        .run(&[
            "teams",
            "--pipeline",
            "p.toml",
            "--methods",
            "policy,nonsense",
        ])
        .user_error();
    assert!(err.contains("nonsense"), "{err}");
}

#[test]
fn the_report_agrees_with_the_artifacts_it_cites() {
    let dir = Dir::new();
    campaign(&dir);
    let data = dir
        .run(&["--json", "report", "--pipeline", "p.toml"])
        .json_data();
    assert_eq!(data["outcome"], "created", "{data}");
    // The text's last line, figure by figure.
    let text = dir.run(&["report", "--pipeline", "p.toml"]).ok();
    let h = &data["headline"];
    for (key, words) in [
        ("rd_policy", "RD is"),
        ("rd_ga", "for the policy's plan,"),
        ("rd_rule", "for the GA's and"),
    ] {
        let x = format!("{words} {:.2}%", 100.0 * h[key].as_f64().unwrap());
        assert!(text.contains(&x), "{key}: {x} not in\n{text}");
    }
    let out = dir.path().join(data["dir"].as_str().unwrap());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let sources = &report["sources"];
    let models = dir.path().join("models");
    // The ablations trained after it leave `latest` naming the policy under study.
    let latest = std::fs::read_to_string(models.join("policies/latest")).unwrap();
    assert_eq!(latest.trim(), sources["policy"].as_str().unwrap());
    // Every cited artifact exists, is upstream in the manifest and is named in the text.
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let upstream: Vec<String> = manifest["upstream"]
        .as_array()
        .unwrap()
        .iter()
        .map(|u| {
            format!(
                "{}/{}",
                u["kind"].as_str().unwrap(),
                u["id"].as_str().unwrap()
            )
        })
        .collect();
    for (key, kind) in [
        ("durations", "durations"),
        ("svtnn", "svtnn"),
        ("policy", "policies"),
        ("policy_lambda0", "policies"),
        ("policy_point", "policies"),
        ("teams", "teams"),
    ] {
        let id = sources[key].as_str().unwrap();
        assert!(models.join(kind).join(id).is_dir(), "{key}");
        assert!(
            upstream.contains(&format!("{kind}/{id}")),
            "{key} not upstream: {upstream:?}"
        );
        assert!(md.contains(id), "{key} {id} not in the report");
    }
    let ids: std::collections::BTreeSet<&str> = ["policy", "policy_lambda0", "policy_point"]
        .iter()
        .map(|k| sources[*k].as_str().unwrap())
        .collect();
    assert_eq!(ids.len(), 3, "three separately trained policies");
    // The SVTNN table is the svtnn artifact's.
    let fits: Vec<serde_json::Value> = serde_json::from_str(
        &std::fs::read_to_string(
            models
                .join("svtnn")
                .join(sources["svtnn"].as_str().unwrap())
                .join("svtnn.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let table = report["svtnn"].as_array().unwrap();
    assert_eq!(table.len(), fits.len());
    for (row, fit) in table.iter().zip(&fits) {
        assert_eq!(row["subtask"], fit["subtask"]);
        assert_eq!(row["a"], fit["svtnn"]["a"]);
        assert_eq!(row["n"], fit["n"]);
        let a1 = format!(
            "| {} | {} | {:.2} |",
            row["subtask"].as_str().unwrap(),
            row["skill"].as_str().unwrap(),
            num(&row["a"][0])
        );
        assert!(md.contains(&a1), "{a1} not in the report");
    }
    // The best teams are the team study's.
    let study: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            models
                .join("teams")
                .join(sources["teams"].as_str().unwrap())
                .join("teams.json"),
        )
        .unwrap(),
    )
    .unwrap();
    assert_eq!(
        report["teams"].as_array().unwrap().len(),
        2,
        "sizes 3 and 4"
    );
    for t in report["teams"].as_array().unwrap() {
        let best = study["best"]
            .as_array()
            .unwrap()
            .iter()
            .find(|b| b["size"] == t["size"])
            .unwrap();
        assert_eq!(t["ours"], best["team"]);
        assert!(out.join(t["gantt"].as_str().unwrap()).is_file());
    }
    // Robustness: 2 cases x 2 sources x 3 methods; ablations 2 x 3; online 2 x 3 (the fixed
    // plan, re-planning, anchored), both online rows paired with the fixed plan.
    assert_eq!(report["robustness"].as_array().unwrap().len(), 12);
    assert_eq!(report["ablations"].as_array().unwrap().len(), 6);
    let online = report["online"].as_array().unwrap();
    assert_eq!(online.len(), 6);
    for r in online
        .iter()
        .filter(|r| r["method"] != "fixed plan (policy)")
    {
        let p = r["p_value"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&p), "{r}");
    }
    assert!(
        md.contains("anchored on the fixed plan"),
        "no anchored row or claim"
    );
    for r in report["robustness"].as_array().unwrap() {
        assert_eq!(r["n"], 80);
        let line = format!("| {:.1} | {:.1} |", num(&r["planned"]), num(&r["mean"]));
        assert!(md.contains(&line), "{line} not in the report");
    }
    for f in report["histograms"]
        .as_array()
        .unwrap()
        .iter()
        .chain(report["training_figures"].as_array().unwrap())
    {
        assert!(out.join(f.as_str().unwrap()).is_file(), "{f}");
    }
    // The split task model: the same 2 cases x 3 methods, under SVTNN realizations, each row
    // paired with the policy's plan on a mesh of more subtasks than Table 1's.
    let split = report["split"].as_array().unwrap();
    assert_eq!(split.len(), 6);
    assert_eq!(report["split_batches"], 3);
    for r in split {
        assert_eq!(r["source"], "svtnn");
        let line = format!("| {:.1} | {:.1} |", num(&r["planned"]), num(&r["mean"]));
        assert!(md.contains(&line), "{line} not in the report");
    }
    // The searches at equal wall time: per case and model, the point GA, the SAA GA and the
    // robust search, paired with the point GA, the robust one with the SAA GA too.
    for key in ["equal_time", "split_equal_time"] {
        let rows = report[key].as_array().unwrap();
        assert_eq!(rows.len(), 2 * 3, "{key}");
        for r in rows {
            assert_eq!(r["seconds"], 0.05);
            let robust = r["method"] == "robust (policy-seeded)";
            assert_eq!(r["p_saa"].is_number(), robust, "{r}");
            assert_eq!(
                r["p_ga"].is_number(),
                r["method"] != "ga (point estimates)",
                "{r}"
            );
            let line = format!("| {:.1} | {:.1} |", num(&r["planned"]), num(&r["mean"]));
            assert!(md.contains(&line), "{line} not in the report");
        }
    }
    assert_eq!(report["judge"], 8);
    assert!(
        md.contains("policy (best of 2 by E[C])"),
        "the judged policy row"
    );
    assert!(
        md.contains("- Uncertainty-aware planning beats deterministic planning at equal wall time")
    );
    assert!(md.contains("- On the split task model: The policy's plans help the search"));
    assert!(md.contains("From Table 1's task model (section 5) to the split one"));
    assert!(md.contains("On the split task model: more robust"));
    for section in [
        "## 1.",
        "## 2.",
        "## 3.",
        "## 4.",
        "## 5.",
        "## 6.",
        "## 7.",
        "## 8. The split",
        "## 9. The paper's claims",
    ] {
        assert!(md.contains(section), "{section}");
    }
    let again = dir.run(&["report", "--pipeline", "p.toml"]).ok();
    assert!(again.contains("up to date"), "{again}");
}
