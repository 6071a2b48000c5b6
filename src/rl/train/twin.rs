//! What the PyTorch twin (`benches/twin/`) needs to run the very work hrc runs: a policy's
//! weights by module path, one batch graph's tensors, hrc's outputs on it (the twin checks its
//! own against them before timing), and a PPO update's transitions.
//!
//! The batch is the benchmark case of `benches/policy.rs`: the 15×15 mesh with 3W+1P+6T, a
//! seeded policy, the first decision's state for the forward pass, and the 216 transitions of 8
//! sampled episodes for the update.

use burn::module::{Module, ModuleVisitor, Param};
use burn::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

use super::config::TrainConfig;
use super::ppo::gae;
use crate::rl::env::episode::{Episode, Setup};
use crate::rl::env::features::{Obs, ProblemFeatures};
use crate::rl::env::realize::{points, realize};
use crate::rl::net::batch::{graph, Structure};
use crate::rl::net::model::{Adjacency, Graph, Policy, Precedence};
use crate::rl::net::rollout::{self, Choice, Episodes, Net, Transition};
use crate::rl::read;
use crate::rl::RlError;
use crate::sched::exec::sim::Mode;
use crate::sched::model::durations::calibration_table;
use crate::sched::model::executor::ExecutorConfig;
use crate::sched::model::instance::Instance;
use crate::sched::model::problem::Problem;
use crate::sched::model::task_model::{MeshConfig, TaskModel};
use crate::sched::model::team::TeamConfig;

/// The benchmark case: the 15×15 mesh with the default team (3W+1P+6T: 27 subtasks, 10
/// executors), workers timed by the published calibration table.
pub fn benchmark_problem() -> Result<Problem, RlError> {
    let invalid = |e: &dyn std::fmt::Display| RlError::Invalid(format!("the benchmark case: {e}"));
    let tm = TaskModel::generate(&MeshConfig::square(15)).map_err(|e| invalid(&e))?;
    let (_, ex) = TeamConfig::default().executors().map_err(|e| invalid(&e))?;
    let inst = Instance::rebar(
        "rebar-15x15",
        &tm,
        &ex,
        &ExecutorConfig::default(),
        &calibration_table(),
    )
    .map_err(|e| invalid(&e))?;
    Problem::new(&inst).map_err(|e| invalid(&e))
}

/// A float tensor as `{"shape": [...], "data": [...]}`.
fn float<const D: usize>(t: Tensor<D>) -> Result<Value, RlError> {
    let shape = t.dims().to_vec();
    Ok(json!({ "shape": shape, "data": read(t)? }))
}

/// An int tensor likewise.
fn int(t: Tensor<1, Int>) -> Result<Value, RlError> {
    let shape = t.dims().to_vec();
    let data = t
        .into_data()
        .convert::<i64>()
        .try_to_vec::<i64>()
        .map_err(|e| RlError::Tensor(format!("{e:?}")))?;
    Ok(json!({ "shape": shape, "data": data }))
}

/// One parameter of a policy: its module path (`layers.0.precedence.value.weight`), its shape
/// (a linear layer's weight is `[in, out]`: y = x·W + b) and its values, row-major.
pub struct NamedParam {
    /// Module path.
    pub name: String,
    /// Shape.
    pub shape: Vec<usize>,
    /// Values, row-major.
    pub data: Vec<f32>,
}

/// Every float parameter of `policy` by its module path, in the module's own order.
pub fn named_params(policy: &Policy) -> Result<Vec<NamedParam>, RlError> {
    /// Module path as entered so far, and the parameters found.
    struct Named(Vec<String>, Vec<(String, Vec<usize>, Tensor<1>)>);
    impl ModuleVisitor for Named {
        fn enter_module(&mut self, name: &str, _container: &str) {
            self.0.push(name.to_string());
        }
        fn exit_module(&mut self, _name: &str, _container: &str) {
            self.0.pop();
        }
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let tensor = param.val();
            let dims = tensor.dims().to_vec();
            let flat = tensor.reshape([dims.iter().product::<usize>()]);
            self.1.push((self.0.join("."), dims, flat));
        }
    }
    let mut named = Named(Vec::new(), Vec::new());
    policy.visit(&mut named);
    if named.1.is_empty() {
        return Err(RlError::Invalid(
            "the policy has no parameters to export".into(),
        ));
    }
    named
        .1
        .into_iter()
        .map(|(name, shape, t)| {
            Ok(NamedParam {
                name,
                shape,
                data: read(t)?,
            })
        })
        .collect()
}

/// Every float parameter of `policy` as `{"shape", "data"}` by its module path.
fn params(policy: &Policy) -> Result<Value, RlError> {
    let mut out = serde_json::Map::new();
    for p in named_params(policy)? {
        out.insert(p.name, json!({ "shape": p.shape, "data": p.data }));
    }
    Ok(Value::Object(out))
}

fn adjacency(a: &Adjacency) -> Result<Value, RlError> {
    Ok(json!({ "bias": float(a.bias.clone())?, "keep": float(a.keep.clone())? }))
}

/// A batch graph's tensors (one problem: no pooling weights).
fn graph_json(g: &Graph) -> Result<Value, RlError> {
    Ok(json!({
        "task": float(g.task.clone())?,
        "exec": float(g.exec.clone())?,
        "pair": float(g.pair.clone())?,
        "pair_index": int(g.pair_index.clone())?,
        "pair_task": int(g.pair_task.clone())?,
        "pair_exec": int(g.pair_exec.clone())?,
        "pair_state": int(g.pair_state.clone())?,
        "prec": match &g.prec {
            Precedence::Dense(a) => json!({ "dense": adjacency(a)? }),
            Precedence::Sparse(nb) => json!({ "sparse": {
                "index": int(nb.index.clone())?,
                "bias": float(nb.bias.clone())?,
                "keep": float(nb.keep.clone())?,
                "k": nb.k,
            }}),
        },
        "cap": adjacency(&g.cap)?,
        "cap_t": adjacency(&g.cap_t)?,
        "mask": float(g.mask.clone().float())?,
    }))
}

/// The forward case and the update case of `p` (see the module doc), as one JSON document,
/// with `trained`'s weights (trained under `cfg`), or a policy seeded 0 of `cfg`'s network.
pub fn export(
    p: &Problem,
    cfg: &TrainConfig,
    trained: Option<&Policy>,
    device: &Device,
) -> Result<Value, RlError> {
    device.seed(0);
    let policy = match trained {
        Some(t) => t.clone(),
        None => cfg.policy().init(device),
    };
    let f = ProblemFeatures::of(p, cfg.inputs());
    let s = Structure::new(&f, device);
    // The forward case: the first decision of a plan on point durations.
    let mut first = f.obs();
    Episode::new(p, &f, &points(p), &Setup::new(cfg.lambda, Mode::Active))?.observe(&mut first);
    let g = graph(&f, &s, &[&first], device);
    let out = policy.forward(&g);
    let forward = json!({
        "graph": graph_json(&g)?,
        "log_probs": float(out.log_probs)?,
        "values": float(out.values)?,
    });
    // The update case: 8 sampled episodes, as benches/policy.rs rolls them out.
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let d: Vec<Vec<f64>> = (0..cfg.envs).map(|_| realize(p, &mut rng)).collect();
    let mut traj: Vec<Vec<Transition>> = Vec::new();
    rollout::run(
        Net::Burn(&policy),
        p,
        &f,
        &s,
        &Episodes {
            durations: &d,
            setup: Setup::new(cfg.lambda, Mode::Active),
        },
        Choice::Sample(&mut rng),
        Some(&mut traj),
        device,
    )?;
    let (mut advantages, mut returns) = (Vec::new(), Vec::new());
    for t in &traj {
        let (a, r) = gae(t, cfg.ppo.gamma, cfg.ppo.gae_lambda);
        advantages.extend(a);
        returns.extend(r);
    }
    let all: Vec<&Transition> = traj.iter().flatten().collect();
    let obs: Vec<&Obs> = all.iter().map(|t| &t.obs).collect();
    let update = json!({
        "graph": graph_json(&graph(&f, &s, &obs, device))?,
        "actions": all.iter().map(|t| t.action).collect::<Vec<_>>(),
        "old_log_probs": all.iter().map(|t| t.log_prob).collect::<Vec<_>>(),
        "advantages": advantages,
        "returns": returns,
        "ppo": cfg.ppo,
    });
    Ok(json!({
        "net": cfg.policy(),
        "subtasks": f.n,
        "executors": f.m,
        "params": params(&policy)?,
        "forward": forward,
        "update": update,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sched::testutil;

    #[test]
    fn the_export_names_every_parameter_and_holds_both_cases() {
        let (_, p) = testutil::rebar_problem(3, "1W+1P+1T");
        let doc = export(&p, &TrainConfig::default(), None, &Device::flex()).unwrap();
        let params = doc["params"].as_object().unwrap();
        assert!(
            params.contains_key("layers.0.precedence.value.weight"),
            "{:?}",
            params.keys()
        );
        assert!(params.contains_key("critic_out.bias"));
        let n_params: usize = params
            .values()
            .map(|v| v["data"].as_array().unwrap().len())
            .sum();
        assert_eq!(
            n_params,
            crate::rl::train::trainer::weights(&cfg_policy()).len()
        );
        let lp = doc["forward"]["log_probs"]["data"].as_array().unwrap();
        assert_eq!(lp.len(), p.n_tasks() * p.n_execs());
        let actions = doc["update"]["actions"].as_array().unwrap();
        assert_eq!(actions.len(), 8 * p.n_tasks());
    }

    fn cfg_policy() -> Policy {
        TrainConfig::default().policy().init(&Device::flex())
    }
}
