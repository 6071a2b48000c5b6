//! Runs the policy over a batch of episodes in lockstep: one forward pass per decision for the
//! whole batch, not one per episode. The episodes may share one problem (planning, online
//! dispatch, one-instance rollouts) or each have their own; every episode takes one decision
//! per subtask, so a batch of one problem never goes ragged, and in a mixed one the episodes of
//! smaller problems leave it as they finish.
//!
//! Used for PPO rollouts (sampling, transitions recorded), greedy and best-of-K planning, and
//! online execution against realized durations. A decision is scored by burn's network or by
//! its host copy ([`Net`]); [`plan_until`] stops each episode once it only offers pairs
//! starting after a horizon.

use burn::prelude::*;
use rand::Rng;
use rayon::prelude::*;

use super::batch::{graph, graph_mixed, Structure};
use super::host::HostPolicy;
use super::model::Policy;
use crate::rl::env::episode::{Episode, Revision, Setup};
use crate::rl::env::features::{Obs, ProblemFeatures};
use crate::sched::exec::sim::SimError;
use crate::sched::model::plan::Plan;
use crate::sched::model::problem::Problem;

use crate::rl::{read, RlError};

/// What scores a decision's pairs.
#[derive(Clone, Copy)]
pub enum Net<'a> {
    /// burn's network on its device: with burn's engine the PPO rollouts (the update
    /// recomputes their log-probabilities with the same arithmetic) and validation during
    /// training; inference on a GPU.
    Burn(&'a Policy),
    /// The actor's host copy, state by state ([`HostPolicy`]): inference on the CPU, and with
    /// the host engine the rollouts (with its critic) and validation during training.
    Host(&'a HostPolicy),
}

impl<'a> Net<'a> {
    /// The host copy when there is one, else the network.
    pub fn of(policy: &'a Policy, host: &'a Option<HostPolicy>) -> Net<'a> {
        host.as_ref().map_or(Net::Burn(policy), Net::Host)
    }
}

/// How an action is picked from the policy's distribution.
pub enum Choice<'r, R: Rng> {
    /// The most probable feasible pair.
    Greedy,
    /// A draw from the distribution.
    Sample(&'r mut R),
    /// A draw from the distribution sharpened (temperature < 1) or flattened (> 1):
    /// p_a ∝ exp(log p_a / temperature).
    Tempered(&'r mut R, f64),
}

/// One decision of one episode, as PPO stores it.
#[derive(Clone, Debug)]
pub struct Transition {
    /// What the policy saw.
    pub obs: Obs,
    /// The pair taken (task-major index).
    pub action: usize,
    /// Its log-probability when taken.
    pub log_prob: f32,
    /// The critic's value of the state.
    pub value: f32,
    /// The reward received.
    pub reward: f32,
}

/// The end of one episode.
#[derive(Clone, Debug)]
pub struct Finished {
    /// Its plan (times under the durations it was run with).
    pub plan: Plan,
    /// Its makespan.
    pub makespan: f64,
    /// The uncertainty term U of its fuzzy makespan (the setup's risk).
    pub uncertainty: f64,
    /// Sum of rewards.
    pub ret: f64,
}

/// A decision's log-probabilities: the batch's [B, N·M] grid, padded to its largest problem,
/// or each state's own n·m row.
enum Rows {
    Padded { lp: Vec<f32>, n: usize, m: usize },
    Each(Vec<Vec<f32>>),
}

/// Index of the pair picked from one row of log-probabilities (only feasible pairs count).
pub fn pick<R: Rng>(log_probs: &[f32], mask: &[bool], choice: &mut Choice<'_, R>) -> usize {
    let feasible = || (0..log_probs.len()).filter(|&a| mask[a]);
    match choice {
        Choice::Greedy => feasible()
            .max_by(|&a, &b| log_probs[a].total_cmp(&log_probs[b]).then(b.cmp(&a)))
            .unwrap_or(0),
        Choice::Sample(rng) => draw(log_probs, mask, rng, |lp| lp.exp()),
        Choice::Tempered(rng, temperature) => {
            let t = *temperature;
            draw(log_probs, mask, rng, |lp| (lp / t).exp())
        }
    }
}

/// A feasible pair drawn with probability ∝ `weight(log p)`.
fn draw<R: Rng>(
    log_probs: &[f32],
    mask: &[bool],
    rng: &mut R,
    weight: impl Fn(f64) -> f64,
) -> usize {
    let feasible = || (0..log_probs.len()).filter(|&a| mask[a]);
    let w = |a: usize| weight(f64::from(log_probs[a]));
    let total: f64 = feasible().map(w).sum();
    let mut u = rng.random::<f64>() * total;
    let mut last = 0;
    for a in feasible() {
        last = a;
        u -= w(a);
        if u <= 0.0 {
            return a;
        }
    }
    last
}

/// The episodes of one batch: one per duration matrix, all of one problem.
pub struct Episodes<'a> {
    /// Base durations per episode (task × executor, task-major).
    pub durations: &'a [Vec<f64>],
    /// Decisions (active for planning, non-delay online) and reward.
    pub setup: Setup,
}

/// One environment of a batch that may mix problems: its problem, features, structure
/// tensors and the base durations it runs with.
#[derive(Clone, Copy)]
pub struct Env<'a> {
    /// The problem.
    pub p: &'a Problem,
    /// Its features.
    pub f: &'a ProblemFeatures,
    /// Its structure tensors (used when a decision's batch holds this problem only).
    pub s: &'a Structure,
    /// Base durations (task × executor, task-major).
    pub durations: &'a [f64],
    /// Work already started, when a plan is revised during execution.
    pub revision: Option<&'a Revision>,
}

/// Runs every episode of `set` to the end. With `record`, every decision is appended to the
/// episode's trajectory.
#[allow(clippy::too_many_arguments)]
pub fn run<R: Rng>(
    net: Net<'_>,
    p: &Problem,
    f: &ProblemFeatures,
    s: &Structure,
    set: &Episodes<'_>,
    choice: Choice<'_, R>,
    record: Option<&mut Vec<Vec<Transition>>>,
    device: &Device,
) -> Result<Vec<Finished>, RlError> {
    let envs: Vec<Env<'_>> = set
        .durations
        .iter()
        .map(|d| Env {
            p,
            f,
            s,
            durations: d,
            revision: None,
        })
        .collect();
    run_envs(net, &envs, &set.setup, choice, record, device)
}

/// Runs the episodes of `envs` (each its own problem, or shared) in lockstep to the end: one
/// forward pass per decision for every episode still running. Episodes of smaller problems
/// finish first and leave the batch. With `record`, every decision is appended to its
/// episode's trajectory (which needs burn's network: its critic, and the arithmetic the PPO
/// update repeats).
pub fn run_envs<R: Rng>(
    net: Net<'_>,
    envs: &[Env<'_>],
    setup: &Setup,
    choice: Choice<'_, R>,
    record: Option<&mut Vec<Vec<Transition>>>,
    device: &Device,
) -> Result<Vec<Finished>, RlError> {
    let (episodes, returns) = drive(net, envs, setup, choice, record, None, device)?;
    episodes
        .iter()
        .zip(returns)
        .zip(envs)
        .map(|((e, ret), env)| {
            let plan = e.plan().ok_or(SimError::Stalled {
                time: e.sim().now(),
                left: env.p.n_tasks() - e.sim().n_scheduled(),
            })?;
            Ok::<_, RlError>(Finished {
                makespan: e.makespan(),
                uncertainty: e.uncertainty(),
                plan,
                ret,
            })
        })
        .collect()
}

/// Each subtask's executor and start where a partial plan decided them.
pub type Decided = Vec<Option<(u32, f64)>>;

/// The greedy plan of each env as far as it starts work by `until[j]`: each subtask's
/// (executor, start) where decided. Decisions stop once every pair an episode offers starts
/// after its `until`; a later decision cannot start earlier (a pair's earliest start only
/// grows as the plan fills, and a subtask not yet offered starts after a predecessor that is),
/// so every pair of the whole greedy plan starting by `until` is among these. Online
/// re-planning needs only those: the pairs due now.
pub fn plan_until(
    net: Net<'_>,
    envs: &[Env<'_>],
    setup: &Setup,
    until: &[f64],
    device: &Device,
) -> Result<Vec<Decided>, RlError> {
    if until.len() != envs.len() {
        return Err(RlError::Invalid(format!(
            "{} horizons for {} environments",
            until.len(),
            envs.len()
        )));
    }
    let choice = Choice::<rand_chacha::ChaCha8Rng>::Greedy;
    let (episodes, _) = drive(net, envs, setup, choice, None, Some(until), device)?;
    Ok(episodes
        .iter()
        .zip(envs)
        .map(|(e, env)| {
            (0..env.p.n_tasks())
                .map(|i| e.sim().assignment(i))
                .collect()
        })
        .collect())
}

/// Steps the episodes of `envs` in lockstep until each is done or, with `until`, offers only
/// pairs starting after its horizon; returns them with their returns.
fn drive<'e, R: Rng>(
    net: Net<'_>,
    envs: &[Env<'e>],
    setup: &Setup,
    mut choice: Choice<'_, R>,
    mut record: Option<&mut Vec<Vec<Transition>>>,
    until: Option<&[f64]>,
    device: &Device,
) -> Result<(Vec<Episode<'e>>, Vec<f64>), RlError> {
    let b = envs.len();
    let mut episodes = envs
        .iter()
        .map(|e| {
            let mut episode = Episode::new(e.p, e.f, e.durations, setup)?;
            if let Some(r) = e.revision {
                episode.resume_from(r)?;
            }
            Ok(episode)
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    let mut obs: Vec<Obs> = envs.iter().map(|e| e.f.obs()).collect();
    let mut returns = vec![0.0f64; b];
    if let Some(r) = record.as_deref_mut() {
        r.clear();
        r.resize_with(b, Vec::new);
    }
    let steps = envs.iter().map(|e| e.f.n).max().unwrap_or(0);
    let mut local = Vec::new();
    for _ in 0..steps {
        let open = |j: usize| {
            let e: &Episode<'_> = &episodes[j];
            !e.is_done() && until.is_none_or(|u| e.sim().pairs().iter().any(|q| q.start <= u[j]))
        };
        let active: Vec<usize> = (0..b).filter(|&j| open(j)).collect();
        if active.is_empty() {
            break;
        }
        // Observing and stepping are each episode's own work, so with several episodes they
        // run on rayon's pool (a best of 100 spent a quarter of its time here on one core);
        // the picks stay in order, since they draw from one generator.
        let parallel = active.len() > 1;
        let mut is_active = vec![false; b];
        active.iter().for_each(|&j| is_active[j] = true);
        let observe = |(j, o): (usize, &mut Obs)| {
            if is_active[j] {
                episodes[j].observe(o);
            }
        };
        if parallel {
            obs.par_iter_mut().enumerate().for_each(observe);
        } else {
            obs.iter_mut().enumerate().for_each(observe);
        }
        // Each active state's n·m log-probabilities over its own executors (row r of a padded
        // batch is re-laid below), and the critic's values when recording.
        let (log_probs, values) = match net {
            Net::Host(host) => {
                if record.is_some() && host.critic.is_none() {
                    return Err(RlError::Invalid(
                        "recording transitions needs the critic: copy the policy with \
                         HostPolicy::with_critic"
                            .into(),
                    ));
                }
                let items: Vec<(&ProblemFeatures, &Obs)> =
                    active.iter().map(|&j| (envs[j].f, &obs[j])).collect();
                let (rows, values) = host.scored(&items)?.into_iter().unzip();
                (Rows::Each(rows), values)
            }
            Net::Burn(policy) => {
                let first = envs[active[0]].f;
                let g = if active.iter().all(|&j| std::ptr::eq(envs[j].f, first)) {
                    let refs: Vec<&Obs> = active.iter().map(|&j| &obs[j]).collect();
                    graph(first, envs[active[0]].s, &refs, device)
                } else {
                    let items: Vec<(&ProblemFeatures, &Obs)> =
                        active.iter().map(|&j| (envs[j].f, &obs[j])).collect();
                    graph_mixed(&items, device)?
                };
                let [_, n, m] = g.dims();
                // The critic is only needed for the transitions PPO learns from.
                let (lp, values) = if record.is_some() {
                    let out = policy.forward(&g);
                    (read(out.log_probs)?, read(out.values)?)
                } else {
                    (read(policy.log_probs(&g))?, vec![0.0; active.len()])
                };
                (Rows::Padded { lp, n, m }, values)
            }
        };
        // Each active episode's action and its log-probability, in the order of `active`, and
        // each episode's action by its index (none where it is not active).
        let mut picks = Vec::with_capacity(active.len());
        let mut action = vec![None; b];
        for (r, &j) in active.iter().enumerate() {
            let f = envs[j].f;
            // The state's own pairs, task-major over its own executors (a padded row is
            // re-laid; an unpadded one already is).
            let own: &[f32] = match &log_probs {
                Rows::Each(rows) => &rows[r],
                &Rows::Padded { ref lp, n, m } => {
                    let row = &lp[r * n * m..(r + 1) * n * m];
                    if f.m == m {
                        &row[..f.n * f.m]
                    } else {
                        local.clear();
                        local.extend((0..f.n * f.m).map(|a| row[(a / f.m) * m + a % f.m]));
                        &local
                    }
                }
            };
            let a = pick(own, &obs[j].mask, &mut choice);
            picks.push((a, own[a]));
            action[j] = Some(a);
        }
        // The active episodes' rewards, in index order, which is `active`'s (rayon's collect
        // keeps it).
        let step = |(e, a): (&mut Episode<'e>, &Option<usize>)| a.map(|a| e.step(a));
        let rewards: Vec<f64> = if parallel {
            episodes
                .par_iter_mut()
                .zip(&action)
                .filter_map(step)
                .collect::<Result<_, SimError>>()?
        } else {
            episodes
                .iter_mut()
                .zip(&action)
                .filter_map(step)
                .collect::<Result<_, SimError>>()?
        };
        for (r, (&j, &(action, log_prob))) in active.iter().zip(&picks).enumerate() {
            returns[j] += rewards[r];
            if let Some(rec) = record.as_deref_mut() {
                rec[j].push(Transition {
                    obs: obs[j].clone(),
                    action,
                    log_prob,
                    value: values[r],
                    reward: rewards[r] as f32,
                });
            }
        }
    }
    Ok((episodes, returns))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    proptest! {
        #[test]
        fn picks_are_always_feasible(
            logits in proptest::collection::vec(-30.0f32..5.0, 1..40),
            mask_bits in proptest::collection::vec(any::<bool>(), 40),
            seed in any::<u64>(),
        ) {
            let n = logits.len();
            let mut mask: Vec<bool> = mask_bits[..n].to_vec();
            mask[seed as usize % n] = true;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let greedy = pick(&logits, &mask, &mut Choice::<ChaCha8Rng>::Greedy);
            prop_assert!(mask[greedy]);
            for a in (0..n).filter(|&a| mask[a]) {
                prop_assert!(logits[greedy] >= logits[a]);
            }
            let sampled = pick(&logits, &mask, &mut Choice::Sample(&mut rng));
            prop_assert!(mask[sampled]);
            let tempered = pick(&logits, &mask, &mut Choice::Tempered(&mut rng, 0.5));
            prop_assert!(mask[tempered]);
        }
    }

    #[test]
    fn episodes_in_lockstep_end_as_each_alone() {
        // Three problems of different sizes in one batch (observed and stepped on the pool, the
        // smaller leaving first) against each run alone (observed and stepped in place): the
        // same plans, returns and recorded transitions.
        use crate::rl::env::episode::Setup;
        use crate::rl::env::realize::points;
        use crate::rl::net::model::PolicyConfig;
        use crate::sched::exec::sim::Mode;
        use crate::sched::model::fjsp::parse_fjs;
        use crate::sched::testutil;
        let device = Device::flex();
        let policy = PolicyConfig::new().init(&device);
        let host = HostPolicy::with_critic(&policy).unwrap();
        let shop = |k| Problem::new(&parse_fjs("mk", &testutil::brandimarte(k).unwrap()).unwrap());
        let problems = [
            shop(1).unwrap(),
            testutil::rebar_problem(5, "1W+1P+1T").1,
            shop(2).unwrap(),
        ];
        let feats: Vec<ProblemFeatures> = problems.iter().map(ProblemFeatures::new).collect();
        let structs: Vec<Structure> = feats.iter().map(|f| Structure::new(f, &device)).collect();
        let durations: Vec<Vec<f64>> = problems.iter().map(points).collect();
        let envs: Vec<Env<'_>> = (0..problems.len())
            .map(|j| Env {
                p: &problems[j],
                f: &feats[j],
                s: &structs[j],
                durations: &durations[j],
                revision: None,
            })
            .collect();
        let setup = Setup::new(0.5, Mode::Active);
        let run = |envs: &[Env<'_>]| {
            let mut record = Vec::new();
            let done = run_envs(
                Net::Host(&host),
                envs,
                &setup,
                Choice::<ChaCha8Rng>::Greedy,
                Some(&mut record),
                &device,
            )
            .unwrap();
            (done, record)
        };
        let (together, records) = run(&envs);
        for (j, env) in envs.iter().enumerate() {
            let (alone, record) = run(std::slice::from_ref(env));
            let (a, b) = (&together[j], &alone[0]);
            assert_eq!((&a.plan.exec, &a.plan.start), (&b.plan.exec, &b.plan.start));
            assert_eq!(a.ret.to_bits(), b.ret.to_bits(), "problem {j}");
            let key = |t: &Transition| (t.action, t.log_prob.to_bits(), t.reward.to_bits());
            let (x, y): (Vec<_>, Vec<_>) = (
                records[j].iter().map(key).collect(),
                record[0].iter().map(key).collect(),
            );
            assert_eq!(x, y, "problem {j}");
            assert_eq!(x.len(), problems[j].n_tasks());
        }
    }

    #[test]
    fn sampling_follows_the_probabilities() {
        // log-probs of 0.75 and 0.25 on two feasible pairs, one infeasible with high logit.
        let lp = [0.75f32.ln(), 0.25f32.ln(), 0.0];
        let mask = [true, true, false];
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let n = 20_000;
        let first = (0..n)
            .filter(|_| pick(&lp, &mask, &mut Choice::Sample(&mut rng)) == 0)
            .count();
        let share = first as f64 / n as f64;
        assert!((share - 0.75).abs() < 0.015, "{share}");
        // At temperature 0.5 the odds 3 : 1 become 9 : 1.
        let first = (0..n)
            .filter(|_| pick(&lp, &mask, &mut Choice::Tempered(&mut rng, 0.5)) == 0)
            .count();
        let share = first as f64 / n as f64;
        assert!((share - 0.9).abs() < 0.015, "{share}");
    }
}
