//! Hot paths of the scheduling core: simulator decisions on a 15×15 mesh, Monte Carlo evaluation
//! of a 15×15 plan, SAA scoring of 15×15 plans (what the robust search does per candidate), and
//! the GA on Brandimarte mk01–mk10 (gaps printed).
//!
//! `GA_SECS` (default 1) sets the GA time per instance; `GA_SECS=10` gives the setting.

mod common;

use common::rebar15;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hrc::sched::exec::evaluate::{makespans, McConfig, Realizations};
use hrc::sched::exec::execute::ExecOptions;
use hrc::sched::exec::saa::{Objective, Saa};
use hrc::sched::exec::sim::{Mode, Sim, SimOptions};
use hrc::sched::model::fjsp::parse_fjs;
use hrc::sched::model::problem::Problem;
use hrc::sched::search::dispatch::{plan_with_rule, DispatchRule};
use hrc::sched::search::ga::{solve, GaConfig};
use std::hint::black_box;
use std::time::{Duration, Instant};

const BKS: [f64; 10] = [
    40.0, 26.0, 204.0, 60.0, 172.0, 57.0, 139.0, 523.0, 307.0, 195.0,
];

/// Episodes that always take the last pair; one decision per task.
fn decisions(c: &mut Criterion) {
    let p = rebar15();
    for mode in [Mode::NonDelay, Mode::Active] {
        let mut sim = Sim::new(
            &p,
            SimOptions {
                mode,
                ..Default::default()
            },
        );
        let mut g = c.benchmark_group("sim_decisions_15x15");
        g.throughput(Throughput::Elements(p.n_tasks() as u64));
        g.bench_function(format!("{mode:?}"), |b| {
            b.iter(|| {
                sim.reset();
                while !sim.is_done() {
                    let a = sim.pairs().len() - 1;
                    let q = sim.pairs()[a];
                    sim.step(a, p.dur(q.task as usize, q.executor as usize))
                        .expect("pair from the simulator");
                }
                black_box(sim.partial_makespan())
            })
        });
        g.finish();
    }
}

fn monte_carlo(c: &mut Criterion) {
    let p = rebar15();
    let plan = plan_with_rule(&p, DispatchRule::Mwkr, SimOptions::default())
        .expect("rule plans are total");
    let cfg = McConfig {
        realizations: 10_000,
        seed: 1,
        source: Realizations::Svtnn,
        exec: ExecOptions::default(),
    };
    let mut g = c.benchmark_group("monte_carlo_15x15");
    g.sample_size(20);
    g.bench_function("10000_realizations", |b| {
        b.iter(|| black_box(makespans(&p, &plan, &cfg).expect("valid plan")))
    });
    g.finish();
}

/// One plan scored under 100 common realizations, on one thread (the robust search scores its
/// candidates one after another); throughput in plans.
fn saa_score(c: &mut Criterion) {
    let p = rebar15();
    let plan = plan_with_rule(&p, DispatchRule::Mwkr, SimOptions::default())
        .expect("rule plans are total");
    let mut g = c.benchmark_group("saa_15x15");
    g.throughput(Throughput::Elements(1));
    for objective in [Objective::Mean, Objective::Var95] {
        let saa = Saa::new(&p, 100, 1, objective, "bench").expect("100 realizations");
        let mut buf = saa.buffers(&p);
        g.bench_function(format!("{}_100_realizations", objective.name()), |b| {
            b.iter(|| black_box(saa.score(&p, &plan, &mut buf)))
        });
    }
    g.finish();
}

fn ga_brandimarte(c: &mut Criterion) {
    let secs: f64 = std::env::var("GA_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.0);
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fjsp");
    let mut gaps = Vec::new();
    for k in 1..=10 {
        let Ok(text) = std::fs::read_to_string(format!("{dir}/mk{k:02}.fjs")) else {
            continue;
        };
        let p = Problem::new(&parse_fjs("mk", &text).expect("fixture parses"))
            .expect("fixture is consistent");
        let deadline = Instant::now() + Duration::from_secs_f64(secs);
        let stop = move || Instant::now() >= deadline;
        let r = solve(
            &p,
            &GaConfig {
                max_evals: u64::MAX,
                stop: Some(&stop),
                target: Some(BKS[k - 1]),
                ..Default::default()
            },
        );
        let gap = 100.0 * (r.makespan - BKS[k - 1]) / BKS[k - 1];
        println!(
            "ga mk{k:02}: makespan {} (bks {}) gap {gap:.2}% in {secs} s",
            r.makespan,
            BKS[k - 1]
        );
        gaps.push(gap);
    }
    println!(
        "ga mean gap {:.2}% over {} instances",
        gaps.iter().sum::<f64>() / gaps.len().max(1) as f64,
        gaps.len()
    );
    if let Ok(text) = std::fs::read_to_string(format!("{dir}/mk01.fjs")) {
        let p = Problem::new(&parse_fjs("mk01", &text).expect("fixture parses"))
            .expect("fixture is consistent");
        let mut g = c.benchmark_group("ga");
        g.sample_size(10);
        g.bench_function("mk01_20000_evals", |b| {
            b.iter(|| {
                black_box(
                    solve(
                        &p,
                        &GaConfig {
                            max_evals: 20_000,
                            ..Default::default()
                        },
                    )
                    .makespan,
                )
            })
        });
        g.finish();
    }
}

criterion_group!(benches, decisions, monte_carlo, saa_score, ga_brandimarte);
criterion_main!(benches);
