//! The learned scheduler's hot paths on the 15×15 mesh with 3W+1P+6T (27 subtasks, 10
//! executors): one forward pass, a greedy plan, rollout decisions per second with 8
//! environments in lockstep, and one PPO update of 216 transitions (8 episodes).

mod common;

use burn::prelude::*;
use common::rebar15;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hrc::rl::dispatch::infer::{plan, Decode};
use hrc::rl::env::episode::Setup;
use hrc::rl::env::features::Inputs;
use hrc::rl::env::features::ProblemFeatures;
use hrc::rl::env::realize::realize;
use hrc::rl::net::batch::{graph, Structure};
use hrc::rl::net::rollout::{self, Choice, Episodes, Net, Transition};
use hrc::rl::train::config::TrainConfig;
use hrc::rl::train::ppo::{gae, update, Batch};
use hrc::sched::exec::sim::Mode;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn inference(c: &mut Criterion) {
    let device = Device::flex();
    device.seed(0);
    let cfg = TrainConfig::default();
    let policy = cfg.policy().init(&device);
    let p = rebar15();
    let f = ProblemFeatures::new(&p);
    let s = Structure::new(&f, &device);
    let obs = f.obs();
    c.bench_function("policy_forward_15x15_batch1", |b| {
        b.iter(|| {
            black_box(policy.forward(&graph(&f, &s, &[&obs], &device)))
                .values
                .into_data()
        })
    });
    // The first decision of a plan (its feasible pairs offered), as the PyTorch twin runs it:
    // with the graph built from the observation each time, and on a prebuilt graph.
    let mut first = f.obs();
    hrc::rl::env::episode::Episode::new(
        &p,
        &f,
        &hrc::rl::env::realize::points(&p),
        &Setup::new(0.5, Mode::Active),
    )
    .expect("episode")
    .observe(&mut first);
    c.bench_function("policy_forward_15x15_batch1_first_decision", |b| {
        b.iter(|| {
            black_box(policy.forward(&graph(&f, &s, &[&first], &device)))
                .values
                .into_data()
        })
    });
    let prebuilt = graph(&f, &s, &[&first], &device);
    c.bench_function("policy_forward_15x15_batch1_prebuilt", |b| {
        b.iter(|| black_box(policy.forward(&prebuilt)).values.into_data())
    });
    // The same decision by the actor's host copy (what planning on the CPU runs).
    let host = hrc::rl::net::host::HostPolicy::of(&policy).expect("host copy");
    c.bench_function("policy_host_15x15_first_decision", |b| {
        b.iter(|| black_box(host.log_probs(&[(&f, &first)]).expect("log-probs")))
    });
    // A greedy plan: `plan` on the CPU runs the host copy; burn's network for comparison.
    c.bench_function("policy_greedy_plan_15x15_burn", |b| {
        let points = vec![hrc::rl::env::realize::points(&p)];
        b.iter(|| {
            black_box(
                rollout::run::<ChaCha8Rng>(
                    Net::Burn(&policy),
                    &p,
                    &f,
                    &s,
                    &Episodes {
                        durations: &points,
                        setup: Setup::new(0.0, Mode::Active),
                    },
                    Choice::Greedy,
                    None,
                    &device,
                )
                .expect("plan"),
            )
        })
    });
    c.bench_function("policy_greedy_plan_15x15", |b| {
        b.iter(|| {
            black_box(
                plan(
                    &policy,
                    &p,
                    Decode::Greedy,
                    Mode::Active,
                    Inputs::default(),
                    &device,
                )
                .expect("plan"),
            )
        })
    });
    let mut g = c.benchmark_group("policy_rollout_15x15_8envs");
    g.throughput(Throughput::Elements((8 * p.n_tasks()) as u64));
    g.bench_function("decisions", |b| {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let d: Vec<Vec<f64>> = (0..8).map(|_| realize(&p, &mut rng)).collect();
        b.iter(|| {
            rollout::run(
                Net::Burn(&policy),
                &p,
                &f,
                &s,
                &Episodes {
                    durations: &d,
                    setup: Setup::new(0.5, Mode::Active),
                },
                Choice::Sample(&mut rng),
                None,
                &device,
            )
            .expect("rollout")
        })
    });
    g.finish();
}

fn ppo_update(c: &mut Criterion) {
    let device = Device::flex();
    let train_device = device.clone().autodiff();
    train_device.seed(0);
    let cfg = TrainConfig::default();
    let p = rebar15();
    let f = ProblemFeatures::new(&p);
    let s = Structure::new(&f, &device);
    let st = Structure::new(&f, &train_device);
    let policy = cfg.policy().init(&train_device);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let d: Vec<Vec<f64>> = (0..8).map(|_| realize(&p, &mut rng)).collect();
    let mut traj: Vec<Vec<Transition>> = Vec::new();
    rollout::run(
        Net::Burn(&policy.valid()),
        &p,
        &f,
        &s,
        &Episodes {
            durations: &d,
            setup: Setup::new(0.5, Mode::Active),
        },
        Choice::Sample(&mut rng),
        Some(&mut traj),
        &device,
    )
    .expect("rollout");
    let (mut adv, mut ret) = (Vec::new(), Vec::new());
    for t in &traj {
        let (a, r) = gae(t, 1.0, 0.95);
        adv.extend(a);
        ret.extend(r);
    }
    let transitions: Vec<&Transition> = traj.iter().flatten().collect();
    let batch = Batch {
        problems: vec![(&f, &st)],
        of_problem: vec![0; transitions.len()],
        transitions,
        advantages: adv,
        returns: ret,
    };
    let mut g = c.benchmark_group("ppo_update_15x15");
    g.sample_size(10);
    // One pass per minibatch, and the minibatch split across 2 shards (`[train.ppo] shards`).
    // And the host's backward pass (`[train.ppo] engine = "host"`).
    use hrc::rl::train::config::Engine;
    for (name, shards, engine) in [
        ("216_transitions_4_epochs_minibatch_64", 1, Engine::Burn),
        (
            "216_transitions_4_epochs_minibatch_64_shards_2",
            2,
            Engine::Burn,
        ),
        (
            "216_transitions_4_epochs_minibatch_64_host",
            1,
            Engine::Host,
        ),
    ] {
        let ppo = hrc::rl::train::config::PpoConfig {
            shards,
            engine,
            ..cfg.ppo.clone()
        };
        g.bench_function(name, |b| {
            // The host engine keeps its own moments (`rl::train::adam`); burn's, burn's optimizer.
            let mut optim = match engine {
                Engine::Host => hrc::rl::train::ppo::Optim::Host(Default::default()),
                _ => hrc::rl::train::ppo::Optim::Burn(burn::optim::AdamConfig::new().init()),
            };
            let mut model = Some(policy.clone());
            b.iter(|| {
                let (next, stats) = update(
                    model.take().expect("model"),
                    &mut optim,
                    &batch,
                    &ppo,
                    &mut rng,
                    &train_device,
                )
                .expect("update");
                model = Some(next);
                black_box(stats)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, inference, ppo_update);
criterion_main!(benches);
