//! `hrc report` (`make report`): trains or finds what the report needs (the policy, its λ = 0 and
//! point-feature ablations, the team study), computes the robustness, ablation and online
//! comparisons and the robustness again on the split task model, and stores `report.md`,
//! `report.json` and its figures as the `reports` artifact, with every artifact it read as
//! upstream.

use anyhow::{bail, Context};
use burn::prelude::Device;

use super::schedule;
use super::teams::{self, StudyInputs};
use super::train::{self, Resume, Start};
use crate::artifacts::{Spec, Store, Upstream, Written};
use crate::config::{Pipeline, ReportConfig};
use crate::durations;
use crate::progress::Progress;
use crate::report::equal_time::{POINT_GA, ROBUST, SAA_GA};
use crate::report::{
    line_chart, render_markdown, CountRow, EqualTimeRow, PolicyRow, ReportData, RobustRow, Series,
    Sources, SvtnnRow, TeamFinding, ANCHORED, ONLINE,
};
use crate::rl::dispatch::infer::Decode;
use crate::rl::dispatch::infer::{PolicyPlanner, TrainedPolicy};
use crate::rl::env::features::FeatureView;
use crate::sched::exec::evaluate::{
    makespans, makespans_under, paired_p, summarize, McConfig, Realizations, Robustness,
};
use crate::sched::exec::execute::ExecOptions;
use crate::sched::exec::saa::{draws_by_subtask, Objective};
use crate::sched::exec::sim::SimOptions;
use crate::sched::model::durations::ObservedTable;
use crate::sched::model::instance::Instance;
use crate::sched::model::problem::Problem;
use crate::sched::output::schedule::Schedule;
use crate::sched::search::dispatch::best_rule;
use crate::sched::search::solve::{self, Budget, Method, SaaSettings, Search, Seeding};

/// The artifact kind.
pub const KIND: &str = "reports";
/// Payload format version.
pub const FORMAT: u32 = 1;

// The payload of a `reports` version, written by [`report`].
/// The report as data ([`ReportData`]); every number of the Markdown comes from it.
pub const DATA_FILE: &str = "report.json";
/// The report as Markdown.
pub const MARKDOWN_FILE: &str = "report.md";
/// The figures the Markdown links.
pub const FIGURES_DIR: &str = "figures";

/// The report and where it is stored.
pub struct Reported {
    /// The artifact.
    pub artifact: Written,
    /// What it says.
    pub data: ReportData,
}

/// A policy of the report.
struct Trained<'a> {
    /// What it stands for: the policy, or an ablation.
    role: &'a str,
    /// Its artifact id.
    id: String,
    /// The network.
    loaded: TrainedPolicy,
    /// Its artifact folder.
    dir: std::path::PathBuf,
}

/// One plan of a case, with its realized makespans under one source.
struct Run {
    method: String,
    planned: f64,
    c: Vec<f64>,
}

/// Builds (or finds) the report of `pipeline` on the `svtnn` version: check the settings,
/// train (or find) the three policies, run the team study, and, unless a report of exactly
/// these inputs is stored, compare on every case and write it.
pub fn report(
    store: &Store,
    pipeline: &Pipeline,
    svtnn: &str,
    device: &Device,
    progress: Progress,
) -> anyhow::Result<Reported> {
    let cfg = &pipeline.report;
    check(cfg)?;
    let svtnn_version = store.resolve(super::fit::KIND, svtnn, "hrc fit")?;
    let svtnn_id = svtnn_version.manifest.id.clone();
    let durations_id = svtnn_version
        .manifest
        .upstream_id(durations::KIND)
        .map(str::to_string)
        .context("the svtnn artifact names no durations artifact upstream")?;
    let durations_version = store.resolve(durations::KIND, &durations_id, "hrc ingest")?;

    let trained = train_policies(store, pipeline, &svtnn_id, device, progress)?;
    let studied = teams::study(
        store,
        &StudyInputs {
            pipeline,
            svtnn: &svtnn_id,
            policy: Some(&trained[0].loaded),
            device,
        },
        &pipeline.teams,
        progress,
    )?;
    let sources = Sources {
        durations: durations_id.clone(),
        svtnn: svtnn_id.clone(),
        policy: trained[0].id.clone(),
        policy_lambda0: trained[1].id.clone(),
        policy_point: trained[2].id.clone(),
        teams: studied.artifact.id.clone(),
    };
    let spec = spec(pipeline, &sources, &trained);
    if let Some(existing) = store.existing(&spec)? {
        store.set_latest(KIND, &existing.id)?;
        let path = existing.dir.join(DATA_FILE);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        return Ok(Reported {
            artifact: existing,
            data: serde_json::from_str(&text)
                .with_context(|| format!("reading {}", path.display()))?,
        });
    }

    // 1–2: data and fits.
    let summary = durations::read_summary(&durations_version.dir)?;
    let counts = summary
        .groups
        .iter()
        .map(|g| CountRow {
            subtask: g.subtask.id().to_string(),
            skill: g.skill.id().to_string(),
            segments: g.segments,
        })
        .collect();
    let svtnn_rows = super::fit::read_fits(&svtnn_version.dir)?
        .iter()
        .map(|g| SvtnnRow {
            subtask: g.subtask.id().to_string(),
            skill: g.skill.id().to_string(),
            a: g.svtnn.a,
            tif: [g.svtnn.t, g.svtnn.i, g.svtnn.f],
            n: g.n,
            n_own: g.n_own,
            pooled: g.pooled_from.is_some(),
        })
        .collect();

    // 5: robustness on each case, 6: ablations, 7: online, 8: robustness on the split model.
    let observed = schedule::observed(store, &durations_id)?;
    let bar = progress.bar(cfg.cases.len() as u64, "report", "cases");
    let mut compared = CaseRows::default();
    for case in &cfg.cases {
        bar.set_message(case.clone());
        let rows = compare_case(
            store, pipeline, &svtnn_id, case, &trained, &observed, device,
        )?;
        compared.robustness.extend(rows.robustness);
        compared.ablations.extend(rows.ablations);
        compared.online.extend(rows.online);
        compared.split.extend(rows.split);
        compared.equal_time.extend(rows.equal_time);
        compared.split_equal_time.extend(rows.split_equal_time);
        bar.inc(1);
    }
    bar.finish_and_clear();

    let histograms: Vec<String> = crate::domain::Subtask::ALL
        .iter()
        .map(|s| format!("figures/svtnn-{}.svg", s.id()))
        .filter(|f| {
            svtnn_version
                .dir
                .join(super::fit::PLOTS_DIR)
                .join(f.trim_start_matches("figures/svtnn-"))
                .is_file()
        })
        .collect();
    let data = ReportData {
        mesh: format!(
            "{}x{}",
            pipeline.task.main_bars, pipeline.task.distribution_bars
        ),
        sources,
        segments: summary.segments,
        rejected: summary.rejected,
        counts,
        svtnn: svtnn_rows,
        histograms,
        policies: policy_rows(&trained)?,
        training_figures: vec![
            "figures/policy-reward.svg".into(),
            "figures/policy-loss.svg".into(),
            "figures/validation.svg".into(),
        ],
        teams: team_findings(&studied),
        robustness: compared.robustness,
        ablations: compared.ablations,
        online: compared.online,
        split: compared.split,
        split_batches: cfg.split_batches,
        samples: cfg.samples,
        anchor_draws: cfg.anchor_draws,
        judge: cfg.judge,
        realizations: cfg.realizations,
        equal_time: compared.equal_time,
        split_equal_time: compared.split_equal_time,
    };
    let written = write(store, &spec, &data, &svtnn_version.dir, &trained, &studied)?;
    Ok(Reported {
        artifact: written,
        data,
    })
}

/// Refuses settings the report cannot use.
fn check(cfg: &ReportConfig) -> anyhow::Result<()> {
    let most = crate::sched::exec::evaluate::MAX_REALIZATIONS;
    if cfg.realizations < 2 || cfg.realizations > most {
        bail!(
            "[report] realizations must be at least 2 and at most {most}, found {}",
            cfg.realizations
        );
    }
    if cfg.split_batches == 0 {
        bail!(
            "[report] split_batches must be at least 1 (1 leaves the split task model's section \
             out), found 0"
        );
    }
    if cfg.cases.is_empty() {
        bail!("[report] cases is empty: give the teams to compare on, e.g. [\"3W+1P+6T\"]");
    }
    if let Some(b) = cfg.budgets.iter().find(|b| !(b.is_finite() && **b > 0.0)) {
        bail!("[report] budgets: expected seconds > 0, found {b}");
    }
    if !cfg.budgets.is_empty() && cfg.judge == 0 {
        bail!(
            "[report] judge = 0 with budgets: the SAA searches score plans under `judge` \
             realizations; set judge >= 1 or budgets = []"
        );
    }
    Ok(())
}

/// Trains (or finds) the three policies: the pipeline's, and its λ = 0 and point-feature
/// ablations, in that order.
fn train_policies<'r>(
    store: &Store,
    pipeline: &Pipeline,
    svtnn_id: &str,
    device: &Device,
    progress: Progress,
) -> anyhow::Result<Vec<Trained<'r>>> {
    let start = Start {
        resume: Resume::Continue,
        stop_after: None,
    };
    let base = &pipeline.train;
    let mut trained = Vec::new();
    for (role, lambda, features) in [
        ("policy", base.lambda, base.features),
        ("λ = 0", 0.0, base.features),
        ("point features", base.lambda, FeatureView::Point),
    ] {
        let mut train_cfg = base.clone();
        train_cfg.lambda = lambda;
        train_cfg.features = features;
        let out = train::train(
            store,
            &train_cfg,
            &pipeline.executors,
            svtnn_id,
            start,
            device,
            progress,
        )
        .with_context(|| format!("training the {role} policy for the report"))?;
        trained.push(Trained {
            role,
            id: out.artifact.id.clone(),
            loaded: train::load(store, &out.artifact.id, device)?,
            dir: out.artifact.dir.clone(),
        });
    }
    // The ablations are found or written after the policy under study, which would leave
    // `latest` naming one of them; `hrc schedule --method policy` means the main one.
    store.set_latest(train::KIND, &trained[0].id)?;
    Ok(trained)
}

/// What determines a report: its settings and every artifact it reads.
fn spec(pipeline: &Pipeline, sources: &Sources, trained: &[Trained<'_>]) -> Spec {
    let upstream = |kind: &str, id: &str| Upstream {
        kind: kind.into(),
        id: id.to_string(),
    };
    let mut ups = vec![
        upstream(durations::KIND, &sources.durations),
        upstream(super::fit::KIND, &sources.svtnn),
        upstream(teams::KIND, &sources.teams),
    ];
    ups.extend(trained.iter().map(|t| upstream(train::KIND, &t.id)));
    Spec {
        kind: KIND.into(),
        format: FORMAT,
        config: serde_json::json!({ "report": pipeline.report, "task": pipeline.task, "skills": pipeline.team.skills, "executors": pipeline.executors }),
        seed: Some(pipeline.report.seed),
        inputs: vec![],
        upstream: ups,
    }
}

/// The rows one case adds to sections 5–8.
#[derive(Default)]
struct CaseRows {
    robustness: Vec<RobustRow>,
    ablations: Vec<RobustRow>,
    online: Vec<RobustRow>,
    split: Vec<RobustRow>,
    equal_time: Vec<EqualTimeRow>,
    split_equal_time: Vec<EqualTimeRow>,
}

/// The three plans of one case that sections 5 and 8 compare: the policy's best of K, the GA's
/// and the best rule's, each with its row's method name.
struct Planned {
    instance: Instance,
    team: String,
    p: Problem,
    plans: [(String, Schedule); 3],
}

impl Planned {
    /// The three plans executed under `mc`'s realizations, in row order.
    fn runs(&self, mc: &McConfig<'_>) -> anyhow::Result<Vec<Run>> {
        self.plans
            .iter()
            .map(|(method, s)| run_plan(&self.p, s, method, mc))
            .collect()
    }
}

/// The report's policy planner: the best of `[report] samples` plans of `loaded`, judged by
/// their mean makespan under `[report] judge` realizations of their own.
fn best_of<'a>(
    loaded: &'a TrainedPolicy,
    cfg: &ReportConfig,
    device: &'a Device,
) -> PolicyPlanner<'a> {
    PolicyPlanner {
        trained: loaded,
        decode: Decode::best_of(cfg.samples, cfg.seed).judged(cfg.judge),
        device,
    }
}

/// The name of the policy's row in sections 5 and 8.
fn policy_method(cfg: &ReportConfig) -> String {
    if cfg.judge > 0 {
        format!("policy (best of {} by E[C])", cfg.samples)
    } else {
        format!("policy (best of {})", cfg.samples)
    }
}

/// The point GA, the SAA GA and the policy-seeded robust search at each of `[report] budgets`
/// on `planned`'s case, executed under `mc`; `policy` is the run of the policy's plan under
/// the same realizations.
fn equal_time(
    planned: &Planned,
    case: &str,
    cfg: &ReportConfig,
    policy: (&PolicyPlanner<'_>, &Run),
    mc: &McConfig<'_>,
) -> anyhow::Result<Vec<EqualTimeRow>> {
    let (planner, reference) = policy;
    let saa = SaaSettings {
        objective: Objective::Mean,
        realizations: cfg.judge,
    };
    let mut out = Vec::new();
    for &seconds in &cfg.budgets {
        let budget = Budget::Time(std::time::Duration::from_secs_f64(seconds));
        let plan = |method, planner, seeding| {
            let search = Search::new(method, cfg.seed, budget)
                .judged(saa)
                .seeded(seeding);
            schedule::plan(&planned.instance, &planned.team, &search, planner)
        };
        let runs = [
            (POINT_GA, plan(Method::Ga, None, Seeding::Own)?),
            (SAA_GA, plan(Method::Robust, None, Seeding::Own)?),
            (
                ROBUST,
                plan(Method::Robust, Some(planner), Seeding::Planner)?,
            ),
        ]
        .into_iter()
        .map(|(method, s)| run_plan(&planned.p, &s, method, mc))
        .collect::<anyhow::Result<Vec<Run>>>()?;
        let stats: Vec<Robustness> = runs
            .iter()
            .map(|r| summarize(r.planned, r.c.clone()))
            .collect();
        let reference_mean = reference.c.iter().sum::<f64>() / reference.c.len() as f64;
        let (ga, saa_ga) = (&stats[0], &stats[1]);
        for ((r, st), k) in runs.iter().zip(&stats).zip(0..) {
            let robust = r.method == ROBUST;
            out.push(EqualTimeRow {
                team: case.to_string(),
                seconds,
                method: r.method.clone(),
                planned: r.planned,
                mean: st.mean,
                std: st.std,
                rd: st.rd,
                vs_ga: (st.mean - ga.mean) / ga.mean,
                p_ga: (k > 0).then(|| paired_p(&r.c, &runs[0].c)),
                vs_saa: robust.then(|| (st.mean - saa_ga.mean) / saa_ga.mean),
                p_saa: robust.then(|| paired_p(&r.c, &runs[1].c)),
                vs_policy: (st.mean - reference_mean) / reference_mean,
                p_policy: paired_p(&r.c, &reference.c),
            });
        }
    }
    Ok(out)
}

/// Plans one case of `pipeline`'s mesh by the policy (best of `[report] samples`), the GA
/// (point estimates) and the best dispatching rule.
fn plan_case(
    store: &Store,
    pipeline: &Pipeline,
    svtnn_id: &str,
    case: &str,
    policy: &PolicyPlanner<'_>,
) -> anyhow::Result<Planned> {
    let cfg = &pipeline.report;
    let (instance, team) = schedule::pipeline_instance(store, pipeline, svtnn_id, Some(case))?;
    let p = Problem::new(&instance)?;
    let plan = |method, budget, run| {
        schedule::plan(
            &instance,
            &team,
            &Search::new(method, cfg.seed, budget),
            run,
        )
    };
    let policy_plan = plan(Method::Policy, Budget::Count(0), Some(policy))?;
    let ga_plan = plan(Method::Ga, Budget::Count(cfg.ga_budget), None)?;
    let (rule, _) = best_rule(&p, SimOptions::default())?;
    let rule_plan = plan(Method::Rule(rule), Budget::Count(0), None)?;
    Ok(Planned {
        plans: [
            (policy_method(cfg), policy_plan),
            ("ga (point estimates)".into(), ga_plan),
            (
                format!("best rule {} (point estimates)", rule.name()),
                rule_plan,
            ),
        ],
        instance,
        team,
        p,
    })
}

/// One case (a team on the pipeline's mesh): the policy's best-of-K plan against the GA and
/// the best rule under SVTNN and observed realizations, the ablations' plans, online dispatch
/// against the fixed plan, and the three plans again on the split task model (SVTNN
/// realizations) unless `[report] split_batches` is 1.
fn compare_case(
    store: &Store,
    pipeline: &Pipeline,
    svtnn_id: &str,
    case: &str,
    trained: &[Trained<'_>],
    observed: &ObservedTable,
    device: &Device,
) -> anyhow::Result<CaseRows> {
    let cfg = &pipeline.report;
    let main = &trained[0].loaded;
    let planner = best_of(main, cfg, device);
    let planned = plan_case(store, pipeline, svtnn_id, case, &planner)?;
    let (instance, team, p) = (&planned.instance, &planned.team, &planned.p);
    let main_plan = planned.plans[0].1.clone();
    let policy_plan = |loaded: &TrainedPolicy| -> anyhow::Result<Schedule> {
        Ok(schedule::plan(
            instance,
            team,
            &Search::new(Method::Policy, cfg.seed, Budget::Count(0)),
            Some(&best_of(loaded, cfg, device)),
        )?)
    };
    let mc = |source| McConfig {
        realizations: cfg.realizations,
        seed: cfg.seed,
        source,
        exec: ExecOptions::default(),
    };
    let mut out = CaseRows::default();
    for (source, realizations) in [
        ("svtnn", Realizations::Svtnn),
        ("observed", Realizations::Observed(observed)),
    ] {
        let mc = mc(realizations);
        let runs = planned.runs(&mc)?;
        out.robustness.extend(rows(case, source, &runs));
        if source == "svtnn" {
            out.equal_time = equal_time(&planned, case, cfg, (&planner, &runs[0]), &mc)?;
        }
    }
    if cfg.split_batches > 1 {
        let mut split = pipeline.clone();
        split.task = split.task.batched(cfg.split_batches);
        let planned = plan_case(store, &split, svtnn_id, case, &planner)
            .context("planning the split task model's case")?;
        let mc = mc(Realizations::Svtnn);
        let runs = planned.runs(&mc)?;
        out.split = rows(case, "svtnn", &runs);
        out.split_equal_time = equal_time(&planned, case, cfg, (&planner, &runs[0]), &mc)
            .context("the split task model's searches at equal wall time")?;
    }
    let mc = mc(Realizations::Svtnn);
    let mut runs = Vec::new();
    for Trained { role, loaded, .. } in trained {
        let plan = if std::ptr::eq(loaded, main) {
            main_plan.clone()
        } else {
            policy_plan(loaded)?
        };
        runs.push(run_plan(p, &plan, role, &mc)?);
    }
    out.ablations.extend(rows(case, "svtnn", &runs));
    // The fixed plan and both online dispatchings under the same realizations, drawn per
    // subtask, so the online rows' p-values are paired.
    let plan = solve::to_plan(p, &main_plan)?;
    let draws = draws_by_subtask(p, cfg.realizations, cfg.seed);
    let anchored = main.anchored_under(p, &draws, &plan, cfg.anchor_draws, cfg.seed, device)?;
    let runs = [
        Run {
            method: "fixed plan (policy)".into(),
            planned: main_plan.makespan,
            c: makespans_under(p, &plan, &draws)?,
        },
        Run {
            method: ONLINE.into(),
            planned: main_plan.makespan,
            c: main.online_under(p, &draws, device)?,
        },
        Run {
            method: ANCHORED.into(),
            planned: main_plan.makespan,
            c: anchored.plans.iter().map(|x| x.makespan()).collect(),
        },
    ];
    out.online = rows(case, "svtnn", &runs);
    Ok(out)
}

/// Section 4: the best team of each size beside the paper's.
fn team_findings(studied: &teams::Studied) -> Vec<TeamFinding> {
    studied
        .study
        .best
        .iter()
        .map(|best| {
            let paper = crate::sched::model::team::PAPER_TEAMS
                .iter()
                .find(|(s, _)| *s == best.size)
                .map(|(_, t)| t.to_string());
            let ours = studied
                .study
                .rows
                .iter()
                .filter(|r| r.size == best.size && r.method == studied.study.ranked_by);
            let paper_row = paper
                .as_ref()
                .and_then(|p| ours.clone().find(|r| r.team == *p));
            TeamFinding {
                size: best.size,
                ours: best.team.clone(),
                expected: best.expected,
                paper,
                paper_rank: paper_row.and_then(|r| r.rank),
                paper_expected: paper_row.and_then(|r| r.expected),
                teams: ours.count(),
                gantt: format!("figures/teams-{}", best.gantt),
            }
        })
        .collect()
}

/// Section 3: each policy with its λ, features, iterations and last validation score.
fn policy_rows(trained: &[Trained<'_>]) -> anyhow::Result<Vec<PolicyRow>> {
    trained
        .iter()
        .map(|t| {
            let meta = &t.loaded.meta;
            Ok(PolicyRow {
                role: t.role.to_string(),
                id: t.id.clone(),
                lambda: meta.lambda,
                features: if meta.features.is_fuzzy() {
                    "fuzzy"
                } else {
                    "point"
                }
                .into(),
                iterations: meta.iterations,
                validation_ratio: train::read_validation(&t.dir)?.map(|v| v.ratio_to_best_rule),
            })
        })
        .collect()
}

/// Stores the report: `report.json`, `report.md` and the figures it links, copied from the
/// artifacts they belong to.
fn write(
    store: &Store,
    spec: &Spec,
    data: &ReportData,
    svtnn_dir: &std::path::Path,
    trained: &[Trained<'_>],
    studied: &teams::Studied,
) -> anyhow::Result<Written> {
    let validation_svg = validation_chart(trained)?;
    let markdown = render_markdown(data);
    store
        .write(spec, |dir| -> anyhow::Result<serde_json::Value> {
            let figures = dir.join(FIGURES_DIR);
            std::fs::create_dir_all(&figures)?;
            for h in &data.histograms {
                let name = h.trim_start_matches("figures/svtnn-");
                std::fs::copy(
                    svtnn_dir.join(super::fit::PLOTS_DIR).join(name),
                    dir.join(h),
                )?;
            }
            let main_dir = &trained[0].dir;
            std::fs::copy(
                main_dir.join(train::REWARD_PLOT),
                figures.join("policy-reward.svg"),
            )?;
            std::fs::copy(
                main_dir.join(train::LOSS_PLOT),
                figures.join("policy-loss.svg"),
            )?;
            std::fs::write(figures.join("validation.svg"), &validation_svg)?;
            for b in &studied.study.best {
                std::fs::copy(
                    studied.artifact.dir.join(&b.gantt),
                    figures.join(format!("teams-{}", b.gantt)),
                )?;
            }
            std::fs::write(dir.join(DATA_FILE), serde_json::to_string_pretty(data)?)?;
            std::fs::write(dir.join(MARKDOWN_FILE), &markdown)?;
            Ok(serde_json::json!({ "sources": data.sources, "teams": data.teams }))
        })
        .map_err(Into::into)
}

/// Validation greedy makespan / best rule over training, one curve per policy.
fn validation_chart(trained: &[Trained<'_>]) -> anyhow::Result<String> {
    let mut series = Vec::new();
    for Trained { role, id, dir, .. } in trained {
        let points = train::read_validations(dir)?
            .iter()
            .map(|r| (r.iteration as f64, r.validation.ratio_to_best_rule))
            .collect();
        series.push(Series {
            name: format!("{role} ({id})"),
            points,
        });
    }
    Ok(line_chart(
        "validation: greedy makespan / best rule",
        "iteration",
        &series,
    )?)
}

/// The plan `s` of `p` executed under `mc`'s realizations, as a row's run named `method`.
fn run_plan(p: &Problem, s: &Schedule, method: &str, mc: &McConfig<'_>) -> anyhow::Result<Run> {
    let plan = solve::to_plan(p, s)?;
    Ok(Run {
        method: method.to_string(),
        planned: s.makespan,
        c: makespans(p, &plan, mc)?,
    })
}

/// Rows of one case and source; the first run is the reference of the others.
fn rows(case: &str, source: &str, runs: &[Run]) -> Vec<RobustRow> {
    let reference = summarize(runs[0].planned, runs[0].c.clone());
    let first = robust_row(
        case,
        source,
        &runs[0].method,
        &reference,
        &RobustRow::blank(),
        None,
    );
    let mut out = vec![first.clone()];
    for r in &runs[1..] {
        let stats = summarize(r.planned, r.c.clone());
        out.push(robust_row(
            case,
            source,
            &r.method,
            &stats,
            &first,
            Some(paired_p(&r.c, &runs[0].c)),
        ));
    }
    out
}

fn robust_row(
    case: &str,
    source: &str,
    method: &str,
    r: &Robustness,
    reference: &RobustRow,
    p_value: Option<f64>,
) -> RobustRow {
    RobustRow {
        team: case.to_string(),
        source: source.to_string(),
        method: method.to_string(),
        n: r.n,
        planned: r.planned,
        mean: r.mean,
        ci: r.mean_ci95(),
        std: r.std,
        rd: r.rd,
        mean_abs_rd: r.mean_abs_rd,
        p_on_time: r.p_on_time,
        vs_reference: if reference.mean > 0.0 {
            (r.mean - reference.mean) / reference.mean
        } else {
            0.0
        },
        p_value,
    }
}

impl RobustRow {
    fn blank() -> RobustRow {
        RobustRow {
            team: String::new(),
            source: String::new(),
            method: String::new(),
            n: 0,
            planned: 0.0,
            mean: 0.0,
            ci: [0.0; 2],
            std: 0.0,
            rd: 0.0,
            mean_abs_rd: 0.0,
            p_on_time: 0.0,
            vs_reference: 0.0,
            p_value: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_the_report_cannot_use_are_refused_by_name() {
        assert!(check(&ReportConfig::default()).is_ok());
        let refused = |cfg: ReportConfig| check(&cfg).unwrap_err().to_string();
        let e = refused(ReportConfig {
            realizations: 1,
            ..ReportConfig::default()
        });
        assert!(
            e.contains("[report] realizations") && e.contains("found 1"),
            "{e}"
        );
        let e = refused(ReportConfig {
            split_batches: 0,
            ..ReportConfig::default()
        });
        assert!(
            e.contains("[report] split_batches") && e.contains("found 0"),
            "{e}"
        );
        let e = refused(ReportConfig {
            cases: vec![],
            ..ReportConfig::default()
        });
        assert!(e.contains("[report] cases is empty"), "{e}");
    }
}
