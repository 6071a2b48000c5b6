//! Load on `hrc serve`: many runs of the committed 15×15 schedule at once, each a site
//! carrying out one SVTNN realization through real HTTP (ask what to start, start it, report
//! completions), every event fsynced by the service before its answer.
//!
//! Not criterion: the figures are a sustained rate and latency percentiles over one long
//! stream, with the service in its own process. Two phases of fresh runs: the clients as fast
//! as they go (the most the service sustains, every client always waiting on it), then the
//! events paced at RATE a second (a site's load: what a `GET next` costs when the service is
//! not saturated). Prints events per second, the P50/P99/max of `GET next` and of `POST
//! events`, and the service's resident memory per run.
//!
//! `cargo bench --profile dev --bench serve_load -- [RUNS] [AT_ONCE] [SERVICE_THREADS] [RATE]`
//! (default 200 runs, 100 at once, 2 threads, 1000 events/s: about 10,800 events a phase).

#[path = "../tests/serve_site.rs"]
mod serve_site;

use std::path::Path;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use serde_json::json;
use serve_site::{copy_dir, drive, problem, realization, Server, SCHEDULE};

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let runs = args.first().copied().unwrap_or(200);
    let at_once = args.get(1).copied().unwrap_or(100).min(runs);
    let threads = args.get(2).copied().unwrap_or(2);
    let rate = args.get(3).copied().unwrap_or(1000) as f64;
    let dir = tempfile::tempdir().expect("a scratch folder");
    copy_dir(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("models"),
        &dir.path().join("models"),
    );
    let p = problem(&dir.path().join("models"));
    // HRC_BIN: another build of hrc to load (to compare two builds back to back).
    let bin = std::env::var("HRC_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_hrc").to_string());
    let mut cmd = Command::new(bin);
    cmd.current_dir(dir.path()).args([
        "serve",
        "--listen",
        "127.0.0.1:0",
        "--insecure-local",
        "--state",
        "state",
        "--no-field",
        "--threads",
        &threads.to_string(),
    ]);
    // HRC_SERVE_PID=PID with HRC_SERVE_URL=http://…: load a service already running (to
    // profile it) instead of starting one.
    let mut s = match std::env::var("HRC_SERVE_URL") {
        Ok(base) => {
            let mut echo = Command::new("echo");
            echo.arg(&base);
            let mut s = Server::spawn(echo, None);
            s.base = base;
            s
        }
        Err(_) => Server::spawn(cmd, None),
    };
    let pid = match std::env::var("HRC_SERVE_PID") {
        Ok(p) => p.parse().expect("HRC_SERVE_PID is a process id"),
        Err(_) => s.child.id(),
    };
    println!(
        "hrc serve under load: {runs} runs of schedules/{SCHEDULE} (27 subtasks, 10 executors) \
         per phase, {at_once} at once, service threads {threads}"
    );
    println!("| phase | events (each fsynced) | events/s | `GET next` P50 / P99 / max | `POST events` P50 / P99 / max | service memory before → after | service CPU |");
    println!("|---|---|---|---|---|---|---|");
    for (phase, rate) in [("as fast as the clients go", None), ("paced", Some(rate))] {
        let rss0 = rss_kb(pid);
        let cpu0 = cpu_s(pid);
        let ids: Vec<String> = (0..runs)
            .map(|r| {
                let body = json!({"schedule": SCHEDULE, "judge_draws": 32, "seed": 1, "stream": r});
                let (status, run) = s.post("/runs", &body);
                assert_eq!(status, 201, "{run}");
                run["run"].as_str().unwrap().to_string()
            })
            .collect();
        s.timings = Some(Mutex::new(Vec::with_capacity(runs * 120)));
        let acked = AtomicUsize::new(0);
        let next_run = AtomicUsize::new(0);
        let issued = AtomicUsize::new(0);
        let started = Instant::now();
        // Event j is posted no sooner than j / rate seconds after the start.
        let pace = || {
            if let Some(r) = rate {
                let j = issued.fetch_add(1, Ordering::SeqCst);
                let due = started + Duration::from_secs_f64(j as f64 / r);
                if let Some(wait) = due.checked_duration_since(Instant::now()) {
                    std::thread::sleep(wait);
                }
            }
        };
        std::thread::scope(|scope| {
            for _ in 0..at_once {
                scope.spawn(|| loop {
                    let r = next_run.fetch_add(1, Ordering::SeqCst);
                    if r >= runs {
                        break;
                    }
                    let d = realization(&p, 1, r as u64);
                    drive(&s, &ids[r], &p, &d, &acked, &pace).expect("the service answers");
                });
            }
        });
        let wall = started.elapsed().as_secs_f64();
        let rss1 = rss_kb(pid);
        let cpu = cpu_s(pid) - cpu0;
        let events = acked.load(Ordering::SeqCst);
        let timings = s.timings.take().unwrap().into_inner().unwrap();
        let pct = |route: &str| {
            let mut t: Vec<f64> = timings
                .iter()
                .filter(|x| x.0 == route)
                .map(|x| x.1 * 1e3)
                .collect();
            t.sort_by(f64::total_cmp);
            let at = |q: f64| t[((q * t.len() as f64).ceil() as usize).clamp(1, t.len()) - 1];
            format!(
                "{:.2} / {:.2} / {:.2} ms",
                at(0.5),
                at(0.99),
                t[t.len() - 1]
            )
        };
        let phase = match rate {
            Some(r) => format!("{phase} at {r:.0} events/s"),
            None => phase.to_string(),
        };
        println!(
            "| {phase} | {events} in {wall:.2} s | {:.0} | {} | {} | {:.1} → {:.1} MB ({:.0} KB per run) | {cpu:.2} s ({:.0} µs per event) |",
            events as f64 / wall,
            pct("next"),
            pct("event"),
            rss0 as f64 / 1024.0,
            rss1 as f64 / 1024.0,
            rss1.saturating_sub(rss0) as f64 / runs as f64,
            1e6 * cpu / events as f64
        );
    }
    s.kill();
}

/// The CPU time (user + system) process `pid` has used, in seconds.
fn cpu_s(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    // The fields after the command name (which is in parentheses and may hold spaces).
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    // utime and stime are fields 14 and 15 of stat, 12 and 13 after the name; 100 ticks a second.
    (ticks(11) + ticks(12)) / 100.0
}

/// The resident set of process `pid`, in KB.
fn rss_kb(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}
