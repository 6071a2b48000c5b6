//! Training and validation instances: a random mesh and team timed by the fitted SVTNNs, or a
//! random job shop (its durations' realizations are [`crate::rl::env::realize`]'s).

use rand::Rng;

use super::config::{Family, InstanceRanges, Range};
use crate::domain::Skill;
use crate::sched::model::durations::DurationTable;
use crate::sched::model::executor::ExecutorConfig;
use crate::sched::model::instance::{Instance, InstanceError};
use crate::sched::model::problem::ProblemError;
use crate::sched::model::task_model::{MeshConfig, TaskModel, TaskModelError};
use crate::sched::model::team::{Team, TeamError};

/// Why an instance could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InstanceDrawError {
    /// A generated job shop did not index (a bug in the generator).
    #[error("generated job shop: {0}")]
    Fjsp(String),
    /// The mesh parameters were refused.
    #[error(transparent)]
    Mesh(#[from] TaskModelError),
    /// The team was refused.
    #[error(transparent)]
    Team(#[from] TeamError),
    /// A pair had no duration (for instance a subtask missing from the SVTNN artifact).
    #[error(transparent)]
    Instance(#[from] InstanceError),
    /// The instance did not index.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// No team in the ranges has a size in `team_size`.
    #[error(
        "[train.instances]: no team of the worker/placing/tying ranges has a size in team_size"
    )]
    NoTeam,
}

/// What the instance sampler needs besides the ranges.
pub struct Sampler<'a> {
    /// The ranges.
    pub ranges: &'a InstanceRanges,
    /// Worker durations per (subtask, skill).
    pub table: &'a DurationTable,
    /// Robot rates and capabilities.
    pub executors: &'a ExecutorConfig,
}

fn draw(rng: &mut impl Rng, r: Range) -> u32 {
    rng.random_range(r.0..=r.1)
}

impl Sampler<'_> {
    /// Skills present in the table (workers are drawn among them).
    fn skills(&self) -> Vec<Skill> {
        Skill::ALL
            .into_iter()
            .filter(|s| self.table.keys().any(|(_, k)| k == s))
            .collect()
    }

    /// A random team: counts within the ranges, a size within `team_size`, at least one worker.
    pub fn team(&self, rng: &mut impl Rng) -> Result<Team, InstanceDrawError> {
        let r = self.ranges;
        for _ in 0..1000 {
            let t = Team {
                workers: draw(rng, r.workers).max(1),
                placing: draw(rng, r.placing),
                tying: draw(rng, r.tying),
            };
            if (r.team_size.0..=r.team_size.1).contains(&t.size()) {
                return Ok(t);
            }
        }
        Err(InstanceDrawError::NoTeam)
    }

    /// A random training instance of the configured family.
    pub fn instance(&self, rng: &mut impl Rng, name: &str) -> Result<Instance, InstanceDrawError> {
        match self.ranges.family {
            Family::Rebar => self.rebar(rng, name),
            Family::Fjsp => {
                let jobs = draw(rng, self.ranges.jobs);
                let machines = draw(rng, self.ranges.machines);
                Ok(random_fjsp(rng, name, jobs, machines))
            }
        }
    }

    /// A random mesh and team.
    pub fn rebar(&self, rng: &mut impl Rng, name: &str) -> Result<Instance, InstanceDrawError> {
        let (mesh, team, worker_skills) = self.draw_rebar(rng)?;
        self.build(name, &mesh, &team, &worker_skills)
    }

    /// What [`Sampler::rebar`] draws, before it is built: the mesh, the team and its workers'
    /// skills (the same draws from the same stream).
    pub fn draw_rebar(
        &self,
        rng: &mut impl Rng,
    ) -> Result<(MeshConfig, Team, Vec<Skill>), InstanceDrawError> {
        let mut mesh = MeshConfig {
            main_bars: draw(rng, self.ranges.main_bars),
            distribution_bars: draw(rng, self.ranges.distribution_bars),
            ..MeshConfig::default()
        };
        // Drawn only when it can vary, so the streams of configs without batches stay as
        // they were.
        if !self.ranges.batches.is_one() {
            mesh = mesh.batched(draw(rng, self.ranges.batches));
        }
        let team = self.team(rng)?;
        let skills = self.skills();
        let worker_skills: Vec<Skill> = (0..team.workers)
            .map(|_| {
                skills
                    .get(rng.random_range(0..skills.len().max(1)))
                    .copied()
                    .unwrap_or_default()
            })
            .collect();
        Ok((mesh, team, worker_skills))
    }

    /// The instance of a given mesh and team.
    pub fn build(
        &self,
        name: &str,
        mesh: &MeshConfig,
        team: &Team,
        skills: &[Skill],
    ) -> Result<Instance, InstanceDrawError> {
        let tasks = TaskModel::generate(mesh)?;
        let executors = team.executors(skills)?;
        Ok(Instance::rebar(
            name,
            &tasks,
            &executors,
            self.executors,
            self.table,
        )?)
    }
}

/// Random flexible job shops as Song et al. (2022) train on: `jobs` jobs of 4–6 operations on
/// `machines` machines, each operation eligible on 1–5 machines with integer times 1–20 (the
/// eligible count capped at `machines`). Tasks `J<j>.O<k>` chain within a job, as `fjsp.rs`
/// reads Brandimarte files.
pub fn random_fjsp(rng: &mut impl Rng, name: &str, jobs: u32, machines: u32) -> Instance {
    use crate::domain::ExecutorKind;
    use crate::sched::model::instance::{DurationSpec, ExecutorSpec, TaskSpec};
    let mut inst = Instance {
        name: name.to_string(),
        time_unit: "s".into(),
        tasks: Vec::new(),
        executors: (1..=machines)
            .map(|m| ExecutorSpec {
                id: format!("M{m}"),
                kind: ExecutorKind::Machine,
                skill: None,
            })
            .collect(),
        durations: Vec::new(),
    };
    let mut order: Vec<u32> = (1..=machines).collect();
    for j in 1..=jobs {
        let ops = rng.random_range(4..=6u32);
        for o in 1..=ops {
            let id = format!("J{j}.O{o}");
            inst.tasks.push(TaskSpec {
                id: id.clone(),
                subtask: None,
                units: 1,
                predecessors: if o > 1 {
                    vec![format!("J{j}.O{}", o - 1)]
                } else {
                    Vec::new()
                },
                zone: None,
            });
            let eligible = rng.random_range(1..=5u32.min(machines));
            // A partial Fisher-Yates shuffle picks `eligible` distinct machines.
            for e in 0..eligible as usize {
                let pick = rng.random_range(e..order.len());
                order.swap(e, pick);
            }
            let mut chosen: Vec<u32> = order[..eligible as usize].to_vec();
            chosen.sort_unstable();
            for m in chosen {
                inst.durations.push(DurationSpec {
                    task: id.clone(),
                    executor: format!("M{m}"),
                    point: f64::from(rng.random_range(1..=20u32)),
                    svtnn: None,
                });
            }
        }
    }
    inst
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::model::problem::Problem;
    use rand::SeedableRng;

    #[test]
    fn batched_meshes_are_drawn_only_when_asked() {
        use crate::sched::model::durations::calibration_table;
        let (table, executors) = (calibration_table(), ExecutorConfig::default());
        let plain = InstanceRanges::default();
        let batched = InstanceRanges {
            batches: Range(2, 3),
            ..InstanceRanges::default()
        };
        let draw = |ranges: &InstanceRanges| {
            let sampler = Sampler {
                ranges,
                table: &table,
                executors: &executors,
            };
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
            sampler.instance(&mut rng, "t").unwrap()
        };
        let ids =
            |inst: &Instance| -> Vec<String> { inst.tasks.iter().map(|t| t.id.clone()).collect() };
        assert!(ids(&draw(&plain)).contains(&"S21".to_string()));
        let split = ids(&draw(&batched));
        assert!(split.contains(&"S21.1".to_string()) && split.contains(&"S41.2".to_string()));
    }

    #[test]
    fn random_job_shops_follow_the_published_distribution() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..20 {
            let inst = random_fjsp(&mut rng, "r", 10, 5);
            let p = Problem::new(&inst).unwrap();
            assert!((40..=60).contains(&p.n_tasks()));
            for i in 0..p.n_tasks() {
                let c = p.capable(i);
                assert!((1..=5).contains(&c.len()));
                for &k in c {
                    let d = p.dur(i, k as usize);
                    assert!((1.0..=20.0).contains(&d) && d.fract() == 0.0);
                }
            }
        }
    }
}
