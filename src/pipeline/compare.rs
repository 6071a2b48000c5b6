//! The policy against the baselines (`hrc compare`): on held-out rebar cases, the planned and
//! expected makespans and the relative deviation RD of the best dispatching rule, the GA on
//! point estimates, the greedy policy and its best of K samples (plus the policy dispatching
//! online); on Brandimarte files, the policy's gaps to the best-known makespans.
//!
//! Held-out cases are the pipeline's mesh with each requested team and worker skills drawn from
//! a seed that training never uses; the generalization set (`--generalization N`) is N cases
//! each of its own random mesh (8–24 × 8–24 bars) and team (3–12 executors, at least one
//! worker), drawn from another such seed. Every plan is executed under the same
//! realizations, drawn apart from those any plan was chosen under (`saa::JUDGE_SEED`).
//!
//! With `budgets`, the searches also run at equal wall time: the point GA, the SAA GA (the
//! robust search seeded by the rules and a point GA only) and the policy-seeded robust search,
//! each given the same seconds (the policy's candidates are planned inside the robust search's
//! seconds).

use std::path::Path;

use anyhow::{bail, Context};
use burn::prelude::Device;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::train;
use crate::artifacts::Store;
use crate::config::Pipeline;
use crate::domain::Skill;
use crate::rl::dispatch::infer::{validate_decode, Decode, PolicyPlanner, TrainedPolicy};
use crate::rl::dispatch::replan::Deviations;
use crate::rl::train::instances::Sampler;
use crate::rl::train::trainer::{validation_set, validation_stream};
use crate::sched::exec::evaluate::{makespans_under, paired_p, summarize};
use crate::sched::exec::saa::{draws_by_subtask, Objective, Saa, JUDGE_SEED};
use crate::sched::exec::sim::SimOptions;
use crate::sched::model::durations::DurationTable;
use crate::sched::model::executor::ExecutorConfig;
use crate::sched::model::fjsp;
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;
use crate::sched::model::task_model::MeshConfig;
use crate::sched::model::team::Team;
use crate::sched::output::check::{check, CheckOptions};
use crate::sched::output::schedule::Schedule;
use crate::sched::search::dispatch::best_rule;
use crate::sched::search::ga;
use crate::sched::search::robust::{self, RobustConfig};
use crate::sched::search::solve::Planner;

/// Settings of a rebar comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CompareConfig {
    /// Team specs, one group of cases each.
    pub teams: Vec<String>,
    /// Cases (skill draws) per team.
    pub cases: usize,
    /// Realizations each plan is executed under.
    pub realizations: usize,
    /// Sampled policy plans (best of K).
    pub samples: usize,
    /// GA evaluation budget.
    pub ga_budget: u64,
    /// Seed of the cases, the GA, the sampling and the realizations.
    pub seed: u64,
    /// Sampling temperature of the best-of-K plans (1: the policy's own distribution).
    pub temperature: f64,
    /// Realizations the judged best of K is chosen under (0: no such row).
    pub judge: usize,
    /// With --tune: validation problems (default: the policy's own count).
    pub validation: Option<usize>,
    /// With --tune: the policy whose training distribution and validation stream draw the
    /// problems (default: the tuned policy's own), so that policies trained on different
    /// distributions or seeds are scored on one common set.
    pub validation_of: Option<String>,
    /// Another policy planned beside this one (greedy and best of K), each paired with this
    /// one's: a training change measured on the same held-out cases.
    pub against: Option<String>,
    /// Draws of what is not yet known that the anchored online dispatching judges a deviation
    /// from its best fixed plan under (`replan::Judge::draws`; 0: at expected durations).
    pub anchor_draws: usize,
    /// Cases of the generalization set instead of the held-out teams (0: none).
    pub generalization: usize,
    /// Wall-clock seconds of the equal-time searches (empty: none).
    pub budgets: Vec<f64>,
    /// Cases of the policy's own training distribution, drawn as its validation set is
    /// (its first problems), instead of the held-out teams (0: none): where search and
    /// planning settings are chosen, never on a case that is reported.
    #[serde(default)]
    pub validation_cases: usize,
    /// Also each robust search's plan of least score under its own draws, without the final
    /// choice under fresh ones (`robust S s in-sample`): that choice's effect, paired.
    #[serde(default)]
    pub selection_ablation: bool,
    /// The share of each SAA search's seconds its point GA seed gets (None or 0: the point GA
    /// of `robust::POINT_SEED_EVALS` decodings, the default), a setting tried on validation
    /// cases (docs/experiments/robust-planning.md, session 30: not adopted).
    #[serde(default)]
    pub point_share: Option<f64>,
}

/// One method on one case.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Team spec.
    pub team: String,
    /// Case number within the team.
    pub case: usize,
    /// Worker skills of the case.
    pub skills: Vec<Skill>,
    /// Method name.
    pub method: String,
    /// Planned makespan (s).
    pub planned: f64,
    /// E[C] executing the plan's assignment and order under the realizations (s); for `online`,
    /// the mean of the policy's online dispatching.
    pub expected: f64,
    /// Std[C] under the realizations (s).
    pub std: f64,
    /// (E[C] − planned) / planned.
    pub rd: f64,
}

/// Means per (team, method).
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Team spec.
    pub team: String,
    /// Method.
    pub method: String,
    /// Mean planned makespan.
    pub planned: f64,
    /// Mean E[C].
    pub expected: f64,
    /// Mean Std[C].
    pub std: f64,
    /// Mean RD.
    pub rd: f64,
}

/// A paired comparison of a policy's method with a reference on one team: every case's two
/// plans executed under the same numbered realizations, the differences over all cases and
/// realizations (each realization index an independent pair, so the paired t-test holds
/// however the two makespans of a pair are coupled).
#[derive(Clone, Debug, Serialize)]
pub struct Paired {
    /// Team spec.
    pub team: String,
    /// The method.
    pub method: String,
    /// The reference it is compared with.
    pub against: String,
    /// Pairs (cases × realizations).
    pub n: usize,
    /// Mean makespan difference (method − reference) over the reference's mean E[C].
    pub expected_change: f64,
    /// Two-sided p-value of the paired t-test on the makespans.
    pub expected_p: f64,
    /// RD(method) − RD(reference), each realization's relative deviation from its own plan's
    /// planned makespan.
    pub rd_change: f64,
    /// `rd_change` over the reference's RD (−0.10: 10% below); none when the reference's RD
    /// is 0 (crisp durations).
    pub rd_relative: Option<f64>,
    /// Two-sided p-value of the paired t-test on the relative deviations.
    pub rd_p: f64,
}

/// One method's realized makespans on one case, kept for the paired tests; what a shard of
/// a comparison stores, from which [`conclude`] makes the rows, means and tests.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Sample {
    /// The case's place in the comparison's order (what a shard is cut by).
    order: usize,
    team: String,
    case: usize,
    skills: Vec<Skill>,
    method: String,
    planned: f64,
    makespans: Vec<f64>,
}

impl Sample {
    /// The case's place in the comparison's order.
    pub fn order(&self) -> usize {
        self.order
    }
}

/// The samples of the cases of one shard of a comparison (all cases without one), in order.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct CaseResults {
    /// Every method on each of the shard's cases.
    pub samples: Vec<Sample>,
    /// The anchored online dispatching's deviations over the shard's cases.
    pub anchored: Deviations,
}

/// The method names of the other policy's plans (`CompareConfig::against`).
pub const OTHER: &str = "other policy";

/// The method name of online dispatching anchored on the policy's best fixed plan.
pub const ANCHORED: &str = "policy online anchored";

/// What the name of a robust search's row gains for its plan without the final choice under
/// fresh draws (`CompareConfig::selection_ablation`).
pub const IN_SAMPLE: &str = "in-sample";

/// The pairs `hrc compare` tests, (method, reference) by family name: the targets of the
/// learned scheduler (greedy against the best rule; the sampled plans against the GA;
/// online dispatch against the policy's own best fixed plan and against the GA), and with
/// `other`, the policy's greedy and best-of-K plans against the other policy's.
fn pairs(
    samples: usize,
    judged: bool,
    other: bool,
    budgets: &[f64],
    ablation: bool,
) -> Vec<(String, String)> {
    let best = format!("policy best of {samples}");
    let mut out = vec![
        ("policy greedy".to_string(), "best rule".to_string()),
        (best.clone(), "ga".to_string()),
    ];
    // The anchored dispatching follows the judged plan when there is one.
    let followed = if judged {
        let judged = format!("{best} by E[C]");
        out.push((judged.clone(), "ga".to_string()));
        out.push((judged.clone(), "policy greedy".to_string()));
        judged
    } else {
        best.clone()
    };
    out.push(("policy online".to_string(), best.clone()));
    out.push(("policy online".to_string(), "ga".to_string()));
    out.push((ANCHORED.to_string(), followed));
    out.push((ANCHORED.to_string(), "ga".to_string()));
    for b in budgets {
        let (ga, saa, robust) = budget_names(*b);
        out.push((robust.clone(), ga.clone()));
        out.push((robust.clone(), saa.clone()));
        out.push((saa, ga));
        if ablation {
            out.push((robust.clone(), format!("{robust} {IN_SAMPLE}")));
        }
    }
    if other {
        out.push(("policy greedy".to_string(), format!("{OTHER} greedy")));
        out.push((best, format!("{OTHER} best of {samples}")));
    }
    out
}

/// Paired tests of `pairs` per team over `samples`.
fn paired_tests(samples: &[Sample], pairs: &[(String, String)]) -> Vec<Paired> {
    let mut teams: Vec<&str> = Vec::new();
    for s in samples {
        if !teams.contains(&s.team.as_str()) {
            teams.push(&s.team);
        }
    }
    let mut out = Vec::new();
    for team in teams {
        for (method, against) in pairs {
            let of = |name: &str| -> Vec<&Sample> {
                samples
                    .iter()
                    .filter(|s| s.team == team && family(&s.method) == name)
                    .collect()
            };
            let (a, b) = (of(method), of(against));
            let (mut ca, mut cb, mut ra, mut rb) = (vec![], vec![], vec![], vec![]);
            for x in &a {
                let Some(y) = b.iter().find(|y| y.case == x.case) else {
                    continue;
                };
                for (&u, &v) in x.makespans.iter().zip(&y.makespans) {
                    ca.push(u);
                    cb.push(v);
                    ra.push((u - x.planned) / x.planned);
                    rb.push((v - y.planned) / y.planned);
                }
            }
            if ca.is_empty() {
                continue;
            }
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let rd_against = mean(&rb);
            out.push(Paired {
                team: team.to_string(),
                method: method.clone(),
                against: against.clone(),
                n: ca.len(),
                expected_change: (mean(&ca) - mean(&cb)) / mean(&cb),
                expected_p: paired_p(&ca, &cb),
                rd_change: mean(&ra) - rd_against,
                rd_relative: (rd_against != 0.0).then(|| (mean(&ra) - rd_against) / rd_against),
                rd_p: paired_p(&ra, &rb),
            });
        }
    }
    out
}

/// What a rebar comparison gives: every method on every case, means per team and method, and
/// the paired tests.
pub struct Compared {
    /// Per case and method.
    pub rows: Vec<Row>,
    /// Means per team and method.
    pub summary: Vec<Summary>,
    /// Paired tests of the policy's methods against their references.
    pub paired: Vec<Paired>,
    /// The anchored online dispatching's deviations over every case and realization.
    pub anchored: Deviations,
}

/// The rows, means and paired tests of a comparison's samples (of one machine, or of every
/// shard put back in order).
pub fn conclude(cfg: &CompareConfig, other: bool, results: CaseResults) -> Compared {
    let mut samples = results.samples;
    samples.sort_by_key(|s| s.order);
    let rows: Vec<Row> = samples
        .iter()
        .map(|s| {
            let r = summarize(s.planned, s.makespans.clone());
            Row {
                team: s.team.clone(),
                case: s.case,
                skills: s.skills.clone(),
                method: s.method.clone(),
                planned: r.planned,
                expected: r.mean,
                std: r.std,
                rd: (r.mean - r.planned) / r.planned,
            }
        })
        .collect();
    let summary = summarize_rows(&rows);
    let paired = paired_tests(
        &samples,
        &pairs(
            cfg.samples,
            cfg.judge > 0,
            other,
            &cfg.budgets,
            cfg.selection_ablation,
        ),
    );
    Compared {
        rows,
        summary,
        paired,
        anchored: results.anchored,
    }
}

/// Every method on the held-out cases of `pipeline`'s mesh (or the generalization set) that
/// `shard` takes (all of them when None), in order; `other` (the policy `cfg.against` names)
/// plans each case beside `loaded`. [`conclude`] makes the tables of the samples.
pub fn rebar_cases(
    pipeline: &Pipeline,
    table: &DurationTable,
    loaded: &TrainedPolicy,
    other: Option<&TrainedPolicy>,
    cfg: &CompareConfig,
    device: &Device,
    shard: Option<super::shard::Shard>,
) -> anyhow::Result<CaseResults> {
    let sampler = Sampler {
        ranges: &pipeline.train.instances,
        table,
        executors: &pipeline.executors,
    };
    let skills: Vec<Skill> = Skill::ALL
        .into_iter()
        .filter(|s| table.keys().any(|(_, k)| k == s))
        .collect();
    if skills.is_empty() {
        bail!("the svtnn artifact has no worker groups");
    }
    if !cfg.budgets.is_empty() && cfg.judge == 0 {
        bail!("--budgets: the SAA searches score plans under --judge realizations; give --judge N >= 1");
    }
    let mut samples = Vec::new();
    let mut deviations = Deviations::default();
    for (order, c) in cases(pipeline, &sampler, &skills, cfg)?
        .into_iter()
        .enumerate()
    {
        if shard.is_some_and(|s| !s.takes(order)) {
            continue;
        }
        let (spec, case, case_skills) = (&c.label, c.case, &c.skills);
        let inst = sampler.build(
            &if cfg.validation_cases > 0 {
                format!("validation-{case}")
            } else {
                format!("held-out-{spec}-{case}").replace(' ', "-")
            },
            &c.mesh,
            &c.team,
            case_skills,
        )?;
        let p = Problem::new(&inst)?;
        loaded.check(&p)?;
        if let Some(o) = other {
            o.check(&p)?;
        }
        // Every plan, fixed or dispatched online, meets the same realizations, each drawn
        // per subtask (`realize_by_subtask`), so paired differences are the methods' own.
        let seed = cfg.seed.wrapping_add(case as u64);
        let draws = draws_by_subtask(&p, cfg.realizations, seed);
        let mut push = |method: String, planned: f64, makespans: Vec<f64>| {
            samples.push(Sample {
                order,
                team: spec.clone(),
                case,
                skills: case_skills.to_vec(),
                method,
                planned,
                makespans,
            });
        };
        let fixed = |plan: &Plan| -> anyhow::Result<(f64, Vec<f64>)> {
            Ok((plan.makespan(), makespans_under(&p, plan, &draws)?))
        };
        let (rule, plan) = best_rule(&p, SimOptions::default())?;
        let (planned, c) = fixed(&plan)?;
        push(format!("best rule ({})", rule.name()), planned, c);
        let ga_cfg = ga::GaConfig {
            seed: cfg.seed,
            max_evals: cfg.ga_budget,
            ..Default::default()
        };
        let plan = ga::solve(&p, &ga_cfg).plan;
        let (planned, c) = fixed(&plan)?;
        push("ga".into(), planned, c);
        let sampling = Decode::best_of(cfg.samples, cfg.seed).at(cfg.temperature);
        let greedy = loaded.plan(&p, Decode::Greedy, device)?;
        let (planned, c) = fixed(&greedy)?;
        push("policy greedy".into(), planned, c);
        let best = loaded.plan(&p, sampling, device)?;
        let (planned, c) = fixed(&best)?;
        push(format!("policy best of {}", cfg.samples), planned, c);
        let mut followed = best.clone();
        if cfg.judge > 0 {
            let judged = loaded.plan(&p, sampling.judged(cfg.judge), device)?;
            let (planned, c) = fixed(&judged)?;
            push(
                format!("policy best of {} by E[C]", cfg.samples),
                planned,
                c,
            );
            followed = judged;
        }
        for &seconds in &cfg.budgets {
            let (ga_name, saa_name, robust_name) = budget_names(seconds);
            let limit = std::time::Duration::from_secs_f64(seconds);
            let started = std::time::Instant::now();
            let stop = move || started.elapsed() >= limit;
            let point = ga::solve(
                &p,
                &ga::GaConfig {
                    seed: cfg.seed,
                    max_evals: u64::MAX,
                    stop: Some(&stop),
                    ..Default::default()
                },
            )
            .plan;
            let (planned, c) = fixed(&point)?;
            push(ga_name, planned, c);
            // The SAA's draws are the judge's, seeded apart from the evaluation's.
            let saa = Saa::new(&p, cfg.judge, seed ^ JUDGE_SEED, Objective::Mean, "--judge")?;
            let select = robust::selection(&p, Objective::Mean, cfg.judge, seed)?;
            let share = cfg.point_share.unwrap_or(0.0);
            for (name, seeded) in [(saa_name, false), (robust_name, true)] {
                let started = std::time::Instant::now();
                let stop = move || started.elapsed() >= limit;
                let point_stop = move || started.elapsed() >= limit.mul_f64(share);
                let seeds = if seeded {
                    let planner = PolicyPlanner {
                        trained: loaded,
                        decode: sampling,
                        device,
                    };
                    planner.candidates(&p).map_err(anyhow::Error::msg)?
                } else {
                    Vec::new()
                };
                let r = robust::solve(
                    &p,
                    &RobustConfig {
                        saa: &saa,
                        select: Some(&select),
                        seeds,
                        seed: cfg.seed,
                        stop: Some(&stop),
                        max_evals: u64::MAX,
                        // With a share of the seconds the point GA runs until that share.
                        point_evals: if share > 0.0 {
                            u64::MAX
                        } else {
                            robust::POINT_SEED_EVALS
                        },
                        point_stop: (share > 0.0).then_some(&point_stop as _),
                    },
                )?;
                let (planned, c) = fixed(&r.plan)?;
                if seeded && cfg.selection_ablation {
                    let (planned, c) = fixed(&r.in_sample.0)?;
                    push(format!("{name} {IN_SAMPLE}"), planned, c);
                }
                push(name, planned, c);
            }
        }
        if let Some(o) = other {
            let (planned, c) = fixed(&o.plan(&p, Decode::Greedy, device)?)?;
            push(format!("{OTHER} greedy"), planned, c);
            let (planned, c) = fixed(&o.plan(&p, sampling, device)?)?;
            push(format!("{OTHER} best of {}", cfg.samples), planned, c);
        }
        let online = loaded.online_under(&p, &draws, device)?;
        push("policy online".into(), greedy.makespan(), online);
        let anchored =
            loaded.anchored_under(&p, &draws, &followed, cfg.anchor_draws, cfg.seed, device)?;
        let online = anchored.plans.iter().map(Plan::makespan).collect();
        push(ANCHORED.into(), followed.makespan(), online);
        deviations.add(anchored.deviations);
        let online = loaded.online_non_delay(&p, &draws, device)?;
        push("policy online non-delay".into(), greedy.makespan(), online);
    }
    Ok(CaseResults {
        samples,
        anchored: deviations,
    })
}

/// Version of [`ShardFile`]'s layout.
pub const SHARD_FORMAT: u32 = 1;

/// One shard of a rebar comparison, as `hrc compare --shard I/N --out FILE` writes it: what
/// it was run with and the samples of its cases, for `hrc compare merge`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ShardFile {
    /// [`SHARD_FORMAT`].
    pub format: u32,
    /// Which shard.
    pub shard: super::shard::Shard,
    /// The comparison's settings.
    pub config: CompareConfig,
    /// The `policies` version compared.
    pub policy: String,
    /// The `--against` policy, if any.
    pub other: Option<String>,
    /// The `svtnn` version timing the workers.
    pub svtnn: String,
    /// The pipeline's mesh, main × distribution bars.
    pub mesh: [u32; 2],
    /// The shard's samples.
    pub results: CaseResults,
}

/// Puts the shards of one comparison back together: all made with the same settings and
/// versions, shards 0..N each exactly once; the samples in the one-machine order.
pub fn merge_shards(files: Vec<(std::path::PathBuf, ShardFile)>) -> anyhow::Result<ShardFile> {
    let Some((first_path, first)) = files.first().cloned() else {
        bail!("`hrc compare merge` needs the shard files (hrc compare --shard I/N --out FILE)");
    };
    let count = first.shard.count;
    let mut seen = vec![None; count as usize];
    let mut results = CaseResults::default();
    for (path, f) in files {
        if f.format != SHARD_FORMAT {
            bail!(
                "{}: shard format {}, expected {SHARD_FORMAT} (made by another hrc version)",
                path.display(),
                f.format
            );
        }
        let same = f.config == first.config
            && f.policy == first.policy
            && f.other == first.other
            && f.svtnn == first.svtnn
            && f.mesh == first.mesh
            && f.shard.count == count;
        if !same {
            bail!(
                "{} and {} are shards of different comparisons (settings, policy, svtnn, mesh or shard count differ)",
                first_path.display(),
                path.display()
            );
        }
        let Some(slot) = seen.get_mut(f.shard.index as usize) else {
            bail!(
                "{}: shard {} is not one of {count}",
                path.display(),
                f.shard
            );
        };
        if let Some(other) = slot.replace(path.clone()) {
            bail!(
                "shard {} is given twice: {} and {}",
                f.shard,
                other.display(),
                path.display()
            );
        }
        results.samples.extend(f.results.samples);
        results.anchored.add(f.results.anchored);
    }
    let missing: Vec<String> = (0..count)
        .filter(|&i| seen[i as usize].is_none())
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        bail!(
            "shard(s) {} missing: give every shard's file",
            missing.join(", ")
        );
    }
    results.samples.sort_by_key(|s| s.order);
    Ok(ShardFile {
        shard: super::shard::Shard { index: 0, count: 1 },
        results,
        ..first
    })
}

/// The names of the equal-time searches at `seconds`: the point GA, the SAA GA, the
/// policy-seeded robust search.
pub fn budget_names(seconds: f64) -> (String, String, String) {
    (
        format!("ga {seconds}s"),
        format!("saa ga {seconds}s"),
        format!("robust {seconds}s"),
    )
}

/// One case of a comparison: its label (the team, or the generalization case), its number
/// within the label, its mesh, team and worker skills.
struct Case {
    label: String,
    case: usize,
    mesh: MeshConfig,
    team: Team,
    skills: Vec<Skill>,
}

/// The label of every validation case (one, so that the paired tests pool them).
pub const VALIDATION: &str = "validation";

/// The cases of `cfg`: the held-out teams on the pipeline's mesh, the generalization set, or
/// the validation cases (`sampler` draws them as the pipeline's `[train]` draws its
/// validation problems).
fn cases(
    pipeline: &Pipeline,
    sampler: &Sampler<'_>,
    skills: &[Skill],
    cfg: &CompareConfig,
) -> anyhow::Result<Vec<Case>> {
    let mut out = Vec::new();
    if cfg.validation_cases > 0 {
        let mut rng = validation_stream(pipeline.train.seed);
        for case in 0..cfg.validation_cases {
            let (mesh, team, skills) = sampler.draw_rebar(&mut rng)?;
            out.push(Case {
                label: VALIDATION.to_string(),
                case,
                mesh,
                team,
                skills,
            });
        }
        return Ok(out);
    }
    if cfg.generalization > 0 {
        // A stream of its own, apart from training's, validation's and the held-out cases'.
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed ^ 0x0067_656e_6572_616c);
        for case in 0..cfg.generalization {
            let mesh = MeshConfig {
                main_bars: rng.random_range(8..=24),
                distribution_bars: rng.random_range(8..=24),
                ..pipeline.task.clone()
            };
            // At least one worker; the robots' kinds may be missing (as in training's teams).
            let total: u32 = rng.random_range(3..=12);
            let workers = rng.random_range(1..=total);
            let placing = rng.random_range(0..=total - workers);
            let team = Team {
                workers,
                placing,
                tying: total - workers - placing,
            };
            let case_skills = (0..workers)
                .map(|_| skills[rng.random_range(0..skills.len())])
                .collect();
            out.push(Case {
                label: format!(
                    "g{} {}x{} {team}",
                    case + 1,
                    mesh.main_bars,
                    mesh.distribution_bars
                ),
                case: 0,
                mesh,
                team,
                skills: case_skills,
            });
        }
        return Ok(out);
    }
    // A stream of its own, apart from training's (seed, iteration) and validation streams.
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed ^ 0x0068_656c_646f_7574);
    for spec in &cfg.teams {
        let team: Team = spec.parse()?;
        for case in 0..cfg.cases {
            let case_skills: Vec<Skill> = (0..team.workers)
                .map(|_| skills[rng.random_range(0..skills.len())])
                .collect();
            out.push(Case {
                label: spec.clone(),
                case,
                mesh: pipeline.task.clone(),
                team,
                skills: case_skills,
            });
        }
    }
    Ok(out)
}

/// The method a row is averaged under: the best rule of every case together, whichever rule
/// it was.
fn family(method: &str) -> &str {
    if method.starts_with("best rule") {
        "best rule"
    } else {
        method
    }
}

fn summarize_rows(rows: &[Row]) -> Vec<Summary> {
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in rows {
        let k = (r.team.clone(), family(&r.method).to_string());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(team, family_name)| {
            let of: Vec<&Row> = rows
                .iter()
                .filter(|r| r.team == team && family(&r.method) == family_name)
                .collect();
            let n = of.len().max(1) as f64;
            // The rules that were best, in case order: "best rule (eft, mor)".
            let mut names: Vec<&str> = Vec::new();
            for r in &of {
                if !names.contains(&r.method.as_str()) {
                    names.push(&r.method);
                }
            }
            let method = match names.as_slice() {
                [one] => one.to_string(),
                many => format!(
                    "best rule ({})",
                    many.iter()
                        .map(|m| m.trim_start_matches("best rule (").trim_end_matches(')'))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            Summary {
                planned: of.iter().map(|r| r.planned).sum::<f64>() / n,
                expected: of.iter().map(|r| r.expected).sum::<f64>() / n,
                std: of.iter().map(|r| r.std).sum::<f64>() / n,
                rd: of.iter().map(|r| r.rd).sum::<f64>() / n,
                team,
                method,
            }
        })
        .collect()
}

/// One Brandimarte instance.
#[derive(Clone, Debug, Serialize)]
pub struct FjspRow {
    /// Instance name.
    pub instance: String,
    /// Best-known makespan.
    pub bks: f64,
    /// Greedy policy makespan.
    pub greedy: f64,
    /// Best of K sampled.
    pub sampled: f64,
    /// Gaps (C − BKS)/BKS.
    pub greedy_gap: f64,
    /// Gap of the sampled plan.
    pub sampled_gap: f64,
    /// Wall time of the greedy plan (s).
    pub greedy_seconds: f64,
    /// Wall time of the best-of-K plan, greedy included (s).
    pub sampled_seconds: f64,
}

/// One sampling temperature on the policy's validation set.
#[derive(Clone, Debug, Serialize)]
pub struct TemperatureRow {
    /// The temperature (`None`: the greedy plan).
    pub temperature: Option<f64>,
    /// Mean over the validation problems of plan makespan / best rule makespan.
    pub ratio_to_best_rule: f64,
    /// Mean plan makespan.
    pub makespan: f64,
    /// Mean relative deviation (E[C] − planned) / planned of the plans (none: no problem is
    /// scored by execution).
    pub rd: Option<f64>,
}

/// The greedy plan and the best of `settings.samples` (judged under `settings.judge` draws of
/// their own, 0: by planned makespan) at each of `temperatures` on the validation set of the policy's own
/// `[train]` (instances of its training distribution, seeded apart from training; rebar plans
/// scored by E[C] under fixed draws): how to choose decoding settings, or compare training
/// configs, without looking at a benchmark.
pub fn tune_temperature(
    store: &Store,
    loaded: &TrainedPolicy,
    settings: &CompareConfig,
    temperatures: &[f64],
    device: &Device,
) -> anyhow::Result<Vec<TemperatureRow>> {
    let (samples, seed, judge) = (settings.samples, settings.seed, settings.judge);
    let mut cfg = train::train_config(&store.resolve(train::KIND, &loaded.id, "hrc train")?)?;
    // The problems (and the svtnn and executors that time them) come from the reference's
    // training distribution and validation stream; the features from the tuned policy's own
    // inputs, which it was trained on.
    let reference = settings.validation_of.as_deref().unwrap_or(&loaded.id);
    let version = store.resolve(train::KIND, reference, "hrc train")?;
    let of = train::train_config(&version)?;
    cfg.instances = of.instances;
    cfg.seed = of.seed;
    // More problems of the same stream: the first `of.validation` are its training's own.
    cfg.validation = settings.validation.unwrap_or(of.validation);
    if cfg.validation == 0 {
        bail!(
            "policies/{} was trained with validation = 0: it has no validation set to tune on \
             (pass --validation N)",
            version.manifest.id
        );
    }
    let svtnn = if version.manifest.id == loaded.id {
        loaded.meta.svtnn.clone()
    } else {
        train::load(store, &version.manifest.id, device)?.meta.svtnn
    };
    let table = match &svtnn {
        Some(id) => train::duration_table(store, id)?.0,
        None => DurationTable::new(),
    };
    let executors: ExecutorConfig = match version.manifest.config.get("executors") {
        Some(v) => serde_json::from_value(v.clone()).with_context(|| {
            format!("policies/{}: the manifest's executors", version.manifest.id)
        })?,
        None => ExecutorConfig::default(),
    };
    let sampler = Sampler {
        ranges: &cfg.instances,
        table: &table,
        executors: &executors,
    };
    // Rebar plans by their E[C] under fixed draws (the held-out comparison's measure), crisp
    // job shops by their makespan.
    let set = validation_set(&cfg, &sampler, true)?;
    let row = |temperature: Option<f64>, decode: Decode| -> anyhow::Result<TemperatureRow> {
        let v = validate_decode(loaded, &set, decode, device)?;
        Ok(TemperatureRow {
            temperature,
            ratio_to_best_rule: v.validation.ratio_to_best_rule,
            makespan: v.validation.policy_makespan,
            rd: v.rd,
        })
    };
    let mut rows = vec![row(None, Decode::Greedy)?];
    for &t in temperatures {
        rows.push(row(
            Some(t),
            Decode::best_of(samples, seed).at(t).judged(judge),
        )?);
    }
    Ok(rows)
}

/// The `[train]` section a `policies` version was trained with.
/// Greedy and best-of-`samples` gaps of the policy on `mk01.fjs` … `mk10.fjs` in `dir`.
pub fn fjsp_gaps(
    dir: &Path,
    loaded: &TrainedPolicy,
    decode: Decode,
    device: &Device,
) -> anyhow::Result<Vec<FjspRow>> {
    let mut rows = Vec::new();
    for (name, bks) in crate::sched::model::fjsp::BRANDIMARTE_BKS {
        let path = dir.join(format!("{name}.fjs"));
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let inst = fjsp::parse_fjs(name, &text).with_context(|| format!("{}", path.display()))?;
        let p = Problem::new(&inst)?;
        loaded.check(&p)?;
        let timed = |decode: Decode| -> anyhow::Result<(f64, f64)> {
            let started = std::time::Instant::now();
            let plan = loaded.plan(&p, decode, device)?;
            let seconds = started.elapsed().as_secs_f64();
            // Every plan the policy returns passes the independent checker.
            let s = Schedule::from_plan(&p, &plan, "policy", name, None);
            let violations = check(&inst, &s, CheckOptions::default());
            if let Some(v) = violations.first() {
                anyhow::bail!(
                    "{}: the policy's plan is infeasible ({} violations), first: {v}; \
                     this is a bug in hrc, please report it with the policy id {}",
                    path.display(),
                    violations.len(),
                    loaded.id
                );
            }
            Ok((plan.makespan(), seconds))
        };
        let (greedy, greedy_seconds) = timed(Decode::Greedy)?;
        let (sampled, sampled_seconds) = timed(decode)?;
        rows.push(FjspRow {
            greedy_seconds,
            sampled_seconds,
            instance: name.into(),
            bks,
            greedy,
            sampled,
            greedy_gap: (greedy - bks) / bks,
            sampled_gap: (sampled - bks) / bks,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(case: usize, method: &str, expected: f64) -> Row {
        Row {
            team: "2W+1P+2T".into(),
            case,
            skills: Vec::new(),
            method: method.into(),
            planned: 100.0,
            expected,
            std: 10.0,
            rd: (expected - 100.0) / 100.0,
        }
    }

    #[test]
    fn the_best_rule_averages_over_every_case_whichever_rule_won() {
        let rows = [
            row(0, "best rule (eft)", 120.0),
            row(0, "ga", 110.0),
            row(1, "best rule (mor)", 140.0),
            row(1, "ga", 112.0),
        ];
        let s = summarize_rows(&rows);
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].method, "best rule (eft, mor)");
        assert_eq!(s[0].expected, 130.0);
        assert_eq!((s[1].method.as_str(), s[1].expected), ("ga", 111.0));
    }

    #[test]
    fn the_validation_cases_are_the_first_problems_of_the_trainings_validation_set() {
        use crate::sched::model::durations::calibration_table;
        let mut pipeline = Pipeline::default();
        pipeline.train.seed = 77;
        pipeline.train.validation = 4;
        pipeline.train.instances.batches = crate::rl::train::config::Range(1, 3);
        let (table, executors) = (calibration_table(), ExecutorConfig::default());
        let sampler = Sampler {
            ranges: &pipeline.train.instances,
            table: &table,
            executors: &executors,
        };
        let cfg = CompareConfig {
            validation_cases: 4,
            ..config_of(&[])
        };
        let skills = Skill::ALL.to_vec();
        let set = validation_set(&pipeline.train, &sampler, false).unwrap();
        let cases = cases(&pipeline, &sampler, &skills, &cfg).unwrap();
        assert_eq!(cases.len(), 4);
        for (c, p) in cases.iter().zip(set.problems()) {
            assert_eq!(c.label, VALIDATION);
            let inst = sampler.build("v", &c.mesh, &c.team, &c.skills).unwrap();
            let q = Problem::new(&inst).unwrap();
            assert_eq!(q.n_tasks(), p.n_tasks());
            assert_eq!(q.n_execs(), p.n_execs());
            for i in 0..q.n_tasks() {
                for k in 0..q.n_execs() {
                    assert_eq!(q.dur(i, k), p.dur(i, k), "case {} pair {i},{k}", c.case);
                }
            }
        }
    }

    fn config_of(budgets: &[f64]) -> CompareConfig {
        CompareConfig {
            teams: vec!["2W+1P+2T".into()],
            cases: 3,
            realizations: 2,
            samples: 2,
            ga_budget: 1,
            seed: 0,
            temperature: 1.0,
            judge: 0,
            validation: None,
            validation_of: None,
            against: None,
            anchor_draws: 0,
            generalization: 0,
            budgets: budgets.to_vec(),
            validation_cases: 0,
            selection_ablation: false,
            point_share: None,
        }
    }

    fn sample(case: usize, method: &str, planned: f64, makespans: Vec<f64>) -> Sample {
        Sample {
            order: case,
            team: "2W+1P+2T".into(),
            case,
            skills: vec![],
            method: method.into(),
            planned,
            makespans,
        }
    }

    #[test]
    fn shards_merge_back_into_the_one_machine_order_and_gaps_or_repeats_are_named() {
        let cfg = config_of(&[]);
        let all: Vec<Sample> = (0..3)
            .flat_map(|c| {
                [
                    sample(c, "ga", 10.0, vec![11.0, 12.0]),
                    sample(c, "policy greedy", 9.0, vec![10.0, 13.0]),
                ]
            })
            .collect();
        let file = |index: u32| ShardFile {
            format: SHARD_FORMAT,
            shard: crate::pipeline::shard::Shard { index, count: 2 },
            config: cfg.clone(),
            policy: "p".into(),
            other: None,
            svtnn: "s".into(),
            mesh: [4, 4],
            results: CaseResults {
                samples: all
                    .iter()
                    .filter(|s| s.order % 2 == index as usize)
                    .cloned()
                    .collect(),
                anchored: Deviations {
                    events: index as usize + 1,
                    judged: 0,
                    taken: 0,
                },
            },
        };
        let path = |i: u32| std::path::PathBuf::from(format!("shard-{i}.json"));
        let merged = merge_shards(vec![(path(1), file(1)), (path(0), file(0))]).unwrap();
        assert_eq!(merged.results.samples, all);
        assert_eq!(merged.results.anchored.events, 3);
        let e = merge_shards(vec![(path(0), file(0))])
            .unwrap_err()
            .to_string();
        assert!(e.contains("1/2") && e.contains("missing"), "{e}");
        let e = merge_shards(vec![(path(0), file(0)), (path(1), file(0))])
            .unwrap_err()
            .to_string();
        assert!(e.contains("given twice"), "{e}");
        let mut other = file(1);
        other.policy = "q".into();
        let e = merge_shards(vec![(path(0), file(0)), (path(1), other)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("different comparisons"), "{e}");
    }

    #[test]
    fn paired_tests_pair_each_case_and_realization_with_the_reference() {
        // Two cases; the GA's plans realize at 100 + noise, the policy's 4% lower on every
        // realization of case 0 and 6% lower on case 1; planned 90 against 95.
        let noise = |r: usize| (r % 5) as f64 * 3.0;
        let ga = |case: usize, base: f64| {
            sample(case, "ga", 95.0, (0..50).map(|r| base + noise(r)).collect())
        };
        let policy = |case: usize, base: f64, f: f64| {
            let c = (0..50).map(|r| (base + noise(r)) * f).collect();
            sample(case, "policy best of 16", 90.0, c)
        };
        let samples = vec![
            ga(0, 100.0),
            policy(0, 100.0, 0.96),
            ga(1, 100.0),
            policy(1, 100.0, 0.94),
            // A rule row of case 0 only: the greedy pair has no reference there and is left out.
            sample(0, "policy greedy", 90.0, vec![100.0; 50]),
        ];
        let tests = paired_tests(&samples, &pairs(16, false, false, &[], false));
        assert_eq!(tests.len(), 1, "{tests:?}");
        let t = &tests[0];
        assert_eq!(
            (t.method.as_str(), t.against.as_str(), t.n),
            ("policy best of 16", "ga", 100)
        );
        assert!(
            (t.expected_change + 0.05).abs() < 1e-9,
            "{}",
            t.expected_change
        );
        assert!(t.expected_p < 1e-6);
        // RD: the GA's mean deviation from 95 against the policy's from 90.
        let mean_c = 100.0 + 6.0;
        let rd_ga = (mean_c - 95.0) / 95.0;
        let rd_policy = (0.95 * mean_c - 90.0) / 90.0;
        assert!((t.rd_change - (rd_policy - rd_ga)).abs() < 1e-9);
        let relative = t.rd_relative.unwrap();
        assert!((relative - (rd_policy - rd_ga) / rd_ga).abs() < 1e-9);
    }
}
