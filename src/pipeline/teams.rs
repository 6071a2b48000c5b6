//! The team composition study (`hrc teams`): every team of each size with at least one worker,
//! planned by each method and executed under Monte Carlo SVTNN realizations, ranked by expected
//! makespan (ties: RD, then fewer robots), stored as the `teams` artifact with a Gantt chart of
//! the best team per size.
//!
//! A size-n study has n(n+1)/2 teams (15, 36 and 55 for 5, 8 and 10). Teams are evaluated in
//! order of their point lower bound, and a team is pruned, unplanned, when a lower bound of the
//! expected makespan of any of its plans already reaches the best E[C] found at its size, so it
//! cannot rank first. The bound is the makespan lower bound with every duration at (a lower
//! bound of) its mean: a fixed plan's makespan is convex in the durations, so by Jensen no plan
//! expects to finish sooner ([`Problem::at_mean_draws`]). Pruned teams stay in the table,
//! marked, with their bound.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Context};
use burn::prelude::Device;
use serde::{Deserialize, Serialize};

use super::schedule;
pub use super::shard::Shard;
use crate::artifacts::{Spec, Store, Upstream, Written};
use crate::config::Pipeline;
use crate::config::TeamsConfig;
use crate::domain::ExecutorKind;
use crate::durations::{write_columns, Values};
use crate::progress::Progress;
use crate::rl::dispatch::infer::Decode;
use crate::rl::dispatch::infer::{PolicyPlanner, TrainedPolicy};
use crate::sched::model::bound::lower_bound;
use crate::sched::model::instance::Instance;
use crate::sched::model::problem::Problem;
use crate::sched::model::team::Team;
use crate::sched::output::schedule::Schedule;
use crate::sched::search::solve::{self, Budget, Method, Search};

/// The artifact kind.
pub const KIND: &str = "teams";
/// Payload format version.
pub const FORMAT: u32 = 1;

// The payload of a `teams` version, written by [`study`], read by [`read_study`].
/// The [`Study`]: every team's rows and the ranking per size.
pub const STUDY_FILE: &str = "teams.json";
/// The rows flattened.
pub const TABLE_FILE: &str = "teams.parquet";

impl TeamsConfig {
    /// Rejects settings that cannot run, naming the key.
    pub fn check(&self) -> anyhow::Result<Vec<Method>> {
        if self.sizes.is_empty() || self.sizes.iter().any(|&s| s == 0 || s > 30) {
            bail!(
                "[teams] sizes must be 1..=30 executors, found {:?}",
                self.sizes
            );
        }
        let most = crate::sched::exec::evaluate::MAX_REALIZATIONS;
        if self.realizations < 2 || self.realizations > most {
            bail!(
                "[teams] realizations must be 2 (a confidence interval needs two) to {most}, found {}",
                self.realizations
            );
        }
        if self.methods.is_empty() {
            bail!(
                "[teams] methods is empty: give at least one, e.g. [\"policy\", \"ga\", \"mwkr\"]"
            );
        }
        self.methods
            .iter()
            .map(|m| m.parse::<Method>())
            .collect::<Result<Vec<_>, _>>()
            .context("in [teams] methods")
    }
}

/// Every team of `size` executors with at least one worker.
pub fn compositions(size: u32) -> Vec<Team> {
    let mut out = Vec::new();
    for workers in 1..=size {
        for placing in 0..=size - workers {
            out.push(Team {
                workers,
                placing,
                tying: size - workers - placing,
            });
        }
    }
    out
}

/// A team as the paper writes it: zero terms left out (`3W+5T`).
pub fn short_name(t: &Team) -> String {
    let mut parts = vec![format!("{}W", t.workers)];
    if t.placing > 0 {
        parts.push(format!("{}P", t.placing));
    }
    if t.tying > 0 {
        parts.push(format!("{}T", t.tying));
    }
    parts.join("+")
}

/// One team under one method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeamRow {
    /// Executors in the team.
    pub size: u32,
    /// The team, e.g. `3W+1P+6T`.
    pub team: String,
    /// Workers.
    pub workers: u32,
    /// Placing robots.
    pub placing: u32,
    /// Tying robots.
    pub tying: u32,
    /// The planning method.
    pub method: String,
    /// Rank within its size by the ranking method (1 = best); None for other methods and pruned teams.
    pub rank: Option<usize>,
    /// Not planned: its expected-makespan bound reached the best E[C] of its size.
    pub pruned: bool,
    /// Lower bound of E[C] over all its plans, s.
    pub bound: f64,
    /// Planned makespan C_plan, s.
    pub planned: Option<f64>,
    /// E[C], s.
    pub expected: Option<f64>,
    /// 95% confidence interval of E[C] (normal approximation), s.
    pub expected_ci: Option<[f64; 2]>,
    /// Std[C], s.
    pub std: Option<f64>,
    /// (E[C] − C_plan) / C_plan.
    pub rd: Option<f64>,
    /// 95th percentile of C, s.
    pub var95: Option<f64>,
    /// P[C ≤ C_plan].
    pub p_on_time: Option<f64>,
    /// Planned busy share of the workers, placing robots, tying robots (None without any).
    pub utilization: [Option<f64>; 3],
}

/// The best team of one size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Best {
    /// Executors.
    pub size: u32,
    /// The team.
    pub team: String,
    /// E[C] under the ranking method, s.
    pub expected: f64,
    /// The Gantt chart's file in the artifact.
    pub gantt: String,
}

/// What the study found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Study {
    /// The ranking method.
    pub ranked_by: String,
    /// Every (team, method), sizes in order, ranked teams first.
    pub rows: Vec<TeamRow>,
    /// Best team per size.
    pub best: Vec<Best>,
    /// Teams planned and teams pruned, over all sizes.
    pub planned_teams: usize,
    /// Teams pruned.
    pub pruned_teams: usize,
}

/// The study and where it is stored.
pub struct Studied {
    /// The artifact.
    pub artifact: Written,
    /// Its content.
    pub study: Study,
}

/// What the study needs besides its config.
pub struct StudyInputs<'a> {
    /// The pipeline (mesh, executors, worker skills).
    pub pipeline: &'a Pipeline,
    /// The svtnn version timing the workers.
    pub svtnn: &'a str,
    /// The policy, when a method is `policy`.
    pub policy: Option<&'a TrainedPolicy>,
    /// Its device.
    pub device: &'a Device,
}

/// Runs (or finds) the study of `cfg` and stores it: every team of each size, planned by each
/// method and run under Monte Carlo, ranked by the first method.
pub fn study(
    store: &Store,
    inputs: &StudyInputs<'_>,
    cfg: &TeamsConfig,
    progress: Progress,
) -> anyhow::Result<Studied> {
    let run = Prepared::new(store, inputs, cfg)?;
    let spec = spec(inputs.pipeline, cfg, &run.svtnn_id, run.policy);
    if let Some(found) = found_study(store, &spec)? {
        return Ok(found);
    }
    let bar = progress.bar(run.total_teams() as u64, "teams", "teams");
    let size_run = run.size_run(&bar);
    let study =
        size_run.all_sizes(&mut |team, instance, base| size_run.evaluate(team, instance, base))?;
    bar.finish_and_clear();
    write_study(store, &spec, study)
}

/// The artifact kind of one shard of a study.
pub const SHARD_KIND: &str = "teams-shard";
/// A shard's payload: its [`ShardPayload`].
pub const SHARD_FILE: &str = "shard.json";

/// One team planned by every method: its rows (unranked) and the ranking method's plan,
/// from which the merge draws the best team's Gantt chart.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Evaluated {
    /// Executors in the team.
    pub size: u32,
    /// The team, e.g. `3W+1P+6T`.
    pub team: String,
    /// One row per method, in the order of `methods`.
    pub rows: Vec<TeamRow>,
    /// The ranking method's plan.
    pub schedule: Schedule,
}

/// What a shard stores.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardPayload {
    /// Which shard.
    pub shard: Shard,
    /// Its teams, each evaluated whole (a shard cannot prune: the best E[C] of a size is
    /// only known once every shard is done; the merge prunes as the one-machine study does).
    pub teams: Vec<Evaluated>,
}

/// A stored shard.
pub struct Sharded {
    /// The artifact.
    pub artifact: Written,
    /// Its content.
    pub payload: ShardPayload,
}

/// Runs (or finds) one shard of the study of `cfg` and stores it as a `teams-shard` version.
pub fn shard(
    store: &Store,
    inputs: &StudyInputs<'_>,
    cfg: &TeamsConfig,
    shard: Shard,
    progress: Progress,
) -> anyhow::Result<Sharded> {
    let run = Prepared::new(store, inputs, cfg)?;
    let spec = shard_spec(inputs.pipeline, cfg, &run.svtnn_id, run.policy, shard);
    if let Some(existing) = store.existing(&spec)? {
        store.set_latest(SHARD_KIND, &existing.id)?;
        let payload = read_shard(&existing.dir)?;
        return Ok(Sharded {
            artifact: existing,
            payload,
        });
    }
    let mine: Vec<(u32, Team)> = run
        .teams_in_order()
        .enumerate()
        .filter(|(k, _)| shard.takes(*k))
        .map(|(_, t)| t)
        .collect();
    let bar = progress.bar(mine.len() as u64, "teams", "teams");
    let size_run = run.size_run(&bar);
    let mut teams = Vec::with_capacity(mine.len());
    for (size, team) in mine {
        bar.set_message(format!("{size} executors: {}", short_name(&team)));
        let case = size_run.case(size, team)?;
        teams.push(size_run.evaluate(&case.team, &case.instance, &case.base)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let payload = ShardPayload { shard, teams };
    let written = store.write(&spec, |dir| -> anyhow::Result<serde_json::Value> {
        std::fs::write(dir.join(SHARD_FILE), serde_json::to_string(&payload)?)?;
        Ok(serde_json::json!({ "shard": shard.to_string(), "teams": payload.teams.len() }))
    })?;
    Ok(Sharded {
        artifact: written,
        payload,
    })
}

/// The study of `cfg` from its `count` shards (in this store, or pulled from its remote):
/// the same pruning and ranking as [`study`] replayed over the shards' rows, so the stored
/// study is the one-machine study byte for byte, with the same id.
pub fn merge(
    store: &Store,
    inputs: &StudyInputs<'_>,
    cfg: &TeamsConfig,
    count: u32,
    progress: Progress,
) -> anyhow::Result<Studied> {
    if count == 0 {
        bail!("--shards must be at least 1");
    }
    let run = Prepared::new(store, inputs, cfg)?;
    let spec = spec(inputs.pipeline, cfg, &run.svtnn_id, run.policy);
    if let Some(found) = found_study(store, &spec)? {
        return Ok(found);
    }
    let mut evaluated: BTreeMap<(u32, String), Evaluated> = BTreeMap::new();
    for index in 0..count {
        let shard = Shard { index, count };
        let sspec = shard_spec(inputs.pipeline, cfg, &run.svtnn_id, run.policy, shard);
        let Some(found) = store.existing(&sspec)? else {
            bail!(
                "shard {shard} of this study (teams-shard/{}) is in neither this store nor its remote; \
                 run `hrc teams --shard {shard}` with the same pipeline and flags first",
                sspec.id()
            );
        };
        let payload = read_shard(&found.dir)?;
        if payload.shard != shard {
            bail!(
                "{}: holds shard {}, expected {shard}",
                found.dir.display(),
                payload.shard
            );
        }
        for e in payload.teams {
            evaluated.insert((e.size, e.team.clone()), e);
        }
    }
    let bar = progress.bar(run.total_teams() as u64, "teams", "teams");
    let size_run = run.size_run(&bar);
    let study = size_run.all_sizes(&mut |_, _, base| {
        evaluated
            .remove(&(base.size, base.team.clone()))
            .with_context(|| {
                format!(
                    "no shard of {count} holds team {} of size {}: the shards were made for other settings",
                    base.team, base.size
                )
            })
    })?;
    bar.finish_and_clear();
    write_study(store, &spec, study)
}

/// The stored study of `spec`, if there is one.
fn found_study(store: &Store, spec: &Spec) -> anyhow::Result<Option<Studied>> {
    let Some(existing) = store.existing(spec)? else {
        return Ok(None);
    };
    store.set_latest(KIND, &existing.id)?;
    let study = read_study(&existing.dir)?;
    Ok(Some(Studied {
        artifact: existing,
        study,
    }))
}

/// Stores a study with its Gantt charts.
fn write_study(
    store: &Store,
    spec: &Spec,
    (study, gantts): (Study, Vec<(String, String)>),
) -> anyhow::Result<Studied> {
    let written = store.write(spec, |dir| -> anyhow::Result<serde_json::Value> {
        std::fs::write(dir.join(STUDY_FILE), serde_json::to_string_pretty(&study)?)?;
        write_parquet(&dir.join(TABLE_FILE), &study.rows)?;
        for (file, svg) in &gantts {
            std::fs::write(dir.join(file), svg)?;
        }
        Ok(serde_json::json!({ "best": study.best, "planned_teams": study.planned_teams, "pruned_teams": study.pruned_teams }))
    })?;
    Ok(Studied {
        artifact: written,
        study,
    })
}

/// What determines a study: its settings, the mesh, skills and executors, the `svtnn` version
/// and the policy when a method uses one.
fn spec(p: &Pipeline, cfg: &TeamsConfig, svtnn_id: &str, policy: Option<&TrainedPolicy>) -> Spec {
    let mut upstream = vec![Upstream {
        kind: super::fit::KIND.into(),
        id: svtnn_id.to_string(),
    }];
    if let Some(policy) = policy {
        upstream.push(Upstream {
            kind: super::train::KIND.into(),
            id: policy.id.clone(),
        });
    }
    Spec {
        kind: KIND.into(),
        format: FORMAT,
        config: serde_json::json!({ "teams": cfg, "task": p.task, "skills": p.team.skills, "executors": p.executors }),
        seed: Some(cfg.seed),
        inputs: vec![],
        upstream,
    }
}

/// A shard's spec: the study's, of its own kind, with the shard in its config.
fn shard_spec(
    p: &Pipeline,
    cfg: &TeamsConfig,
    svtnn_id: &str,
    policy: Option<&TrainedPolicy>,
    shard: Shard,
) -> Spec {
    let mut s = spec(p, cfg, svtnn_id, policy);
    s.kind = SHARD_KIND.into();
    s.config = serde_json::json!({ "study": s.config, "shard": shard });
    s
}

/// Reads a stored shard.
pub fn read_shard(dir: &Path) -> anyhow::Result<ShardPayload> {
    let path = &dir.join(SHARD_FILE);
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("reading {}: not a team-study shard", path.display()))
}

/// The checked settings and resolved inputs shared by the study, a shard and the merge.
struct Prepared<'a> {
    store: &'a Store,
    pipeline: &'a Pipeline,
    cfg: &'a TeamsConfig,
    methods: Vec<Method>,
    svtnn_id: String,
    policy: Option<&'a TrainedPolicy>,
    planner: Option<PolicyPlanner<'a>>,
}

impl<'a> Prepared<'a> {
    fn new(
        store: &'a Store,
        inputs: &StudyInputs<'a>,
        cfg: &'a TeamsConfig,
    ) -> anyhow::Result<Prepared<'a>> {
        let methods = cfg.check()?;
        let (_, svtnn_id) = super::train::duration_table(store, inputs.svtnn)?;
        let policy = match (methods.contains(&Method::Policy), inputs.policy) {
            (true, None) => return Err(solve::SolveError::NoPlanner.into()),
            (true, Some(p)) => Some(p),
            (false, _) => None,
        };
        let planner = policy.map(|trained| PolicyPlanner {
            trained,
            decode: Decode::best_of(cfg.samples, cfg.seed).judged(cfg.judge),
            device: inputs.device,
        });
        Ok(Prepared {
            store,
            pipeline: inputs.pipeline,
            cfg,
            methods,
            svtnn_id,
            policy,
            planner,
        })
    }

    /// Every team of the study, sizes as configured, each size's compositions in order.
    fn teams_in_order(&self) -> impl Iterator<Item = (u32, Team)> + '_ {
        self.cfg
            .sizes
            .iter()
            .flat_map(|&size| compositions(size).into_iter().map(move |t| (size, t)))
    }

    fn total_teams(&self) -> usize {
        self.teams_in_order().count()
    }

    fn size_run<'b>(&'b self, bar: &'b indicatif::ProgressBar) -> SizeRun<'b> {
        SizeRun {
            store: self.store,
            pipeline: self.pipeline,
            svtnn_id: &self.svtnn_id,
            cfg: self.cfg,
            methods: &self.methods,
            planner: self.planner.as_ref(),
            bar,
        }
    }
}

/// What the study of one size needs.
struct SizeRun<'a> {
    store: &'a Store,
    pipeline: &'a Pipeline,
    svtnn_id: &'a str,
    cfg: &'a TeamsConfig,
    methods: &'a [Method],
    planner: Option<&'a PolicyPlanner<'a>>,
    bar: &'a indicatif::ProgressBar,
}

/// The study of one size: its rows, its best team with that team's Gantt chart, and how many
/// teams were planned and pruned.
struct SizeDone {
    rows: Vec<TeamRow>,
    best: Option<Best>,
    gantt: Option<(String, String)>,
    planned: usize,
    pruned: usize,
}

/// One team to study: its instance, its point bound (the order of study) and its row before
/// any method has run.
struct Case {
    team: Team,
    instance: Instance,
    point: f64,
    base: TeamRow,
}

/// Where a team's evaluation comes from: planned now, or read from a shard.
type Source<'s> = dyn FnMut(&Team, &Instance, &TeamRow) -> anyhow::Result<Evaluated> + 's;

impl SizeRun<'_> {
    /// Every size in order, gathered into the study and its Gantt charts.
    fn all_sizes(&self, source: &mut Source<'_>) -> anyhow::Result<(Study, Vec<(String, String)>)> {
        let mut study = Study {
            ranked_by: self.cfg.methods[0].clone(),
            rows: Vec::new(),
            best: Vec::new(),
            planned_teams: 0,
            pruned_teams: 0,
        };
        let mut gantts: Vec<(String, String)> = Vec::new();
        for &size in &self.cfg.sizes {
            let done = self.size(size, source)?;
            study.rows.extend(done.rows);
            study.best.extend(done.best);
            gantts.extend(done.gantt);
            study.planned_teams += done.planned;
            study.pruned_teams += done.pruned;
        }
        Ok((study, gantts))
    }

    /// A team's instance, bounds and empty row.
    fn case(&self, size: u32, team: Team) -> anyhow::Result<Case> {
        let spec = team.to_string();
        let (instance, _) =
            schedule::pipeline_instance(self.store, self.pipeline, self.svtnn_id, Some(&spec))?;
        let problem = Problem::new(&instance)?;
        let point = lower_bound(&problem).value;
        let shortest = lower_bound(&problem.at_mean_draws()).value;
        let base = TeamRow {
            size,
            team: short_name(&team),
            workers: team.workers,
            placing: team.placing,
            tying: team.tying,
            method: String::new(),
            rank: None,
            pruned: false,
            bound: shortest,
            planned: None,
            expected: None,
            expected_ci: None,
            std: None,
            rd: None,
            var95: None,
            p_on_time: None,
            utilization: [None; 3],
        };
        Ok(Case {
            team,
            instance,
            point,
            base,
        })
    }

    /// Plans one team by every method and runs each plan under Monte Carlo. Depends on the
    /// team and the settings only (not on the order of study), so a shard computes the same.
    fn evaluate(
        &self,
        team: &Team,
        instance: &Instance,
        base: &TeamRow,
    ) -> anyhow::Result<Evaluated> {
        let cfg = self.cfg;
        let label = team.to_string();
        let mut rows = Vec::with_capacity(self.methods.len());
        let mut ranked: Option<Schedule> = None;
        for (k, method) in self.methods.iter().enumerate() {
            let search = Search::new(*method, cfg.seed, Budget::Count(cfg.ga_budget));
            let s = schedule::plan(instance, &label, &search, self.planner)
                .with_context(|| format!("planning {label} with {}", cfg.methods[k]))?;
            let r = solve::robustness(instance, &s, cfg.realizations, cfg.seed, None)?;
            rows.push(TeamRow {
                method: cfg.methods[k].clone(),
                planned: Some(r.planned),
                expected: Some(r.mean),
                expected_ci: Some(r.mean_ci95()),
                std: Some(r.std),
                rd: Some(r.rd),
                var95: Some(r.var95),
                p_on_time: Some(r.p_on_time),
                utilization: utilization(instance, &s),
                ..base.clone()
            });
            if k == 0 {
                ranked = Some(s);
            }
        }
        let schedule = ranked.context("[teams] methods is empty")?;
        Ok(Evaluated {
            size: base.size,
            team: base.team.clone(),
            rows,
            schedule,
        })
    }

    /// Every team of `size`, in order of their point-duration lower bound, so that the Jensen
    /// bound can prune the rest once a good team is known.
    fn size(&self, size: u32, source: &mut Source<'_>) -> anyhow::Result<SizeDone> {
        let cfg = self.cfg;
        let mut cases = Vec::new();
        for team in compositions(size) {
            cases.push(self.case(size, team)?);
        }
        cases.sort_by(|a, b| a.point.total_cmp(&b.point));
        let mut done = SizeDone {
            rows: Vec::new(),
            best: None,
            gantt: None,
            planned: 0,
            pruned: 0,
        };
        let mut best_here: Option<Leader> = None;
        for case in cases {
            let Case {
                team,
                instance,
                base,
                ..
            } = case;
            self.bar
                .set_message(format!("{size} executors: {}", short_name(&team)));
            let best_mean = best_here.as_ref().map(|b| b.key.0);
            if cfg.prune && best_mean.is_some_and(|m| base.bound >= m) {
                done.pruned += 1;
                for m in &cfg.methods {
                    done.rows.push(TeamRow {
                        method: m.clone(),
                        pruned: true,
                        ..base.clone()
                    });
                }
                self.bar.inc(1);
                continue;
            }
            done.planned += 1;
            let evaluated = source(&team, &instance, &base)?;
            let first = &evaluated.rows[0];
            let key = (
                first.expected.unwrap_or(f64::INFINITY),
                first.rd.unwrap_or(f64::INFINITY),
                team.placing + team.tying,
            );
            done.rows.extend(evaluated.rows);
            if best_here.as_ref().is_none_or(|b| key < b.key) {
                best_here = Some(Leader {
                    key,
                    schedule: evaluated.schedule,
                    instance,
                });
            }
            self.bar.inc(1);
        }
        rank(&mut done.rows, &cfg.methods[0]);
        if let Some(leader) = best_here {
            let file = format!("gantt-{size}.svg");
            done.gantt = Some((
                file.clone(),
                schedule::gantt_svg(&leader.instance, &leader.schedule, cfg.seed)?,
            ));
            let name = done
                .rows
                .iter()
                .find(|r| r.rank == Some(1))
                .map_or(String::new(), |r| r.team.clone());
            done.best = Some(Best {
                size,
                team: name,
                expected: leader.key.0,
                gantt: file,
            });
        }
        Ok(done)
    }
}

/// The best team of a size so far under the ranking method.
struct Leader {
    /// (E[C], RD, robots): lower is better, in that order.
    key: (f64, f64, u32),
    schedule: Schedule,
    instance: Instance,
}

/// Ranks the teams of one size by the ranking method's rows; the others keep `rank: None`.
fn rank(rows: &mut [TeamRow], by: &str) {
    let mut order: Vec<usize> = (0..rows.len())
        .filter(|&i| rows[i].method == by && !rows[i].pruned)
        .collect();
    order.sort_by(|&a, &b| {
        let key = |r: &TeamRow| {
            (
                r.expected.unwrap_or(f64::INFINITY),
                r.rd.unwrap_or(f64::INFINITY),
                r.placing + r.tying,
            )
        };
        let (ka, kb) = (key(&rows[a]), key(&rows[b]));
        ka.0.total_cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(ka.2.cmp(&kb.2))
    });
    for (r, &i) in order.iter().enumerate() {
        rows[i].rank = Some(r + 1);
    }
    // Teams in rank order, each team's methods together, pruned teams last.
    let team_rank: BTreeMap<String, usize> = rows
        .iter()
        .filter_map(|r| r.rank.map(|k| (r.team.clone(), k)))
        .collect();
    rows.sort_by_key(|r| {
        (
            team_rank.get(&r.team).copied().unwrap_or(usize::MAX),
            r.team.clone(),
            r.method != by,
        )
    });
}

/// Planned busy time over available time, per executor type.
fn utilization(instance: &Instance, s: &Schedule) -> [Option<f64>; 3] {
    let kind_of: BTreeMap<&str, ExecutorKind> = instance
        .executors
        .iter()
        .map(|e| (e.id.as_str(), e.kind))
        .collect();
    // Benchmark machines have no place in a rebar team; they are not counted.
    let slot = |k: ExecutorKind| match k {
        ExecutorKind::Worker => Some(0),
        ExecutorKind::PlacingRobot => Some(1),
        ExecutorKind::TyingRobot => Some(2),
        ExecutorKind::Machine => None,
    };
    let mut count = [0usize; 3];
    for e in &instance.executors {
        if let Some(i) = slot(e.kind) {
            count[i] += 1;
        }
    }
    let mut busy = [0.0f64; 3];
    for a in &s.assignments {
        if let Some(i) = kind_of.get(a.executor.as_str()).and_then(|&k| slot(k)) {
            busy[i] += a.end - a.start;
        }
    }
    std::array::from_fn(|i| {
        (count[i] > 0 && s.makespan > 0.0).then(|| busy[i] / (count[i] as f64 * s.makespan))
    })
}

fn write_parquet(path: &Path, rows: &[TeamRow]) -> anyhow::Result<()> {
    let f = |g: &dyn Fn(&TeamRow) -> Option<f64>| Values::OptF64(rows.iter().map(g).collect());
    write_columns(
        path,
        vec![
            (
                "size",
                Values::U64(rows.iter().map(|r| u64::from(r.size)).collect()),
            ),
            (
                "team",
                Values::Str(rows.iter().map(|r| r.team.clone()).collect()),
            ),
            (
                "workers",
                Values::U64(rows.iter().map(|r| u64::from(r.workers)).collect()),
            ),
            (
                "placing",
                Values::U64(rows.iter().map(|r| u64::from(r.placing)).collect()),
            ),
            (
                "tying",
                Values::U64(rows.iter().map(|r| u64::from(r.tying)).collect()),
            ),
            (
                "method",
                Values::Str(rows.iter().map(|r| r.method.clone()).collect()),
            ),
            ("rank", f(&|r| r.rank.map(|k| k as f64))),
            (
                "pruned",
                Values::U64(rows.iter().map(|r| u64::from(r.pruned)).collect()),
            ),
            ("bound", Values::F64(rows.iter().map(|r| r.bound).collect())),
            ("planned", f(&|r| r.planned)),
            ("expected", f(&|r| r.expected)),
            ("expected_ci_low", f(&|r| r.expected_ci.map(|c| c[0]))),
            ("expected_ci_high", f(&|r| r.expected_ci.map(|c| c[1]))),
            ("std", f(&|r| r.std)),
            ("rd", f(&|r| r.rd)),
            ("var95", f(&|r| r.var95)),
            ("p_on_time", f(&|r| r.p_on_time)),
            ("utilization_workers", f(&|r| r.utilization[0])),
            ("utilization_placing", f(&|r| r.utilization[1])),
            ("utilization_tying", f(&|r| r.utilization[2])),
        ],
    )?;
    Ok(())
}

/// Reads a stored study.
pub fn read_study(dir: &Path) -> anyhow::Result<Study> {
    let path = &dir.join(STUDY_FILE);
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("reading {}: not a team study", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_team_with_a_worker_is_enumerated_once() {
        for n in [1u32, 5, 8, 10] {
            let teams = compositions(n);
            assert_eq!(teams.len() as u32, n * (n + 1) / 2, "size {n}");
            assert!(teams.iter().all(|t| t.size() == n && t.workers >= 1));
            let mut names: Vec<String> = teams.iter().map(Team::to_string).collect();
            names.sort();
            names.dedup();
            assert_eq!(names.len() as u32, n * (n + 1) / 2);
        }
        let t = Team {
            workers: 3,
            placing: 0,
            tying: 5,
        };
        assert_eq!(short_name(&t), "3W+5T");
    }

    fn row(team: &str, method: &str, expected: f64, rd: f64, robots: u32) -> TeamRow {
        TeamRow {
            size: 5,
            team: team.into(),
            workers: 5 - robots,
            placing: 0,
            tying: robots,
            method: method.into(),
            rank: None,
            pruned: false,
            bound: 0.0,
            planned: Some(expected),
            expected: Some(expected),
            expected_ci: None,
            std: None,
            rd: Some(rd),
            var95: None,
            p_on_time: None,
            utilization: [None; 3],
        }
    }

    #[test]
    fn ranks_by_expected_makespan_then_rd_then_robots() {
        let mut rows = vec![
            row("a", "policy", 100.0, 0.1, 2),
            row("a", "ga", 90.0, 0.1, 2),
            row("b", "policy", 100.0, 0.1, 1),
            row("c", "policy", 100.0, 0.05, 3),
            row("d", "policy", 99.0, 0.3, 4),
        ];
        rank(&mut rows, "policy");
        let order: Vec<(&str, &str, Option<usize>)> = rows
            .iter()
            .map(|r| (r.team.as_str(), r.method.as_str(), r.rank))
            .collect();
        assert_eq!(
            order,
            [
                ("d", "policy", Some(1)),
                ("c", "policy", Some(2)),
                ("b", "policy", Some(3)),
                ("a", "policy", Some(4)),
                ("a", "ga", None),
            ]
        );
    }
}
