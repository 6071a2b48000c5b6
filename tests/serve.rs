//! `hrc serve` through real HTTP on 127.0.0.1: a site replaying the simulator's realizations is
//! dispatched as `hrc evaluate --online --anchor` dispatches them; `kill -9` during a stream of
//! events loses nothing acknowledged; every refusal; the field annotations close the loop.

use std::path::Path;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use serde_json::{json, Value};

use crate::serve_site::{copy_dir, drive, realization, Server, SCHEDULE};
use crate::util::Dir;

/// Copies the repository's committed store into `dir/models`.
fn committed_store(dir: &Dir) {
    let from = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    copy_dir(&from, &dir.join("models"));
}

/// `hrc serve ARGS --listen 127.0.0.1:0` in `dir`.
fn start(dir: &Dir, args: &[&str], token: Option<&str>) -> Server {
    let mut cmd = dir.hrc();
    cmd.args(["serve", "--listen", "127.0.0.1:0"]).args(args);
    Server::spawn(cmd, token)
}

/// Without a token, state in `state/`, field annotations in `field/`.
fn local(dir: &Dir) -> Server {
    start(
        dir,
        &["--insecure-local", "--state", "state", "--field", "field"],
        None,
    )
}

fn problem(dir: &Dir) -> hrc::sched::model::problem::Problem {
    crate::serve_site::problem(&dir.join("models"))
}

fn new_run(s: &Server, body: Value) -> String {
    let (status, run) = s.post("/runs", &body);
    assert_eq!(status, 201, "{run}");
    run["run"].as_str().unwrap().to_string()
}

#[test]
fn a_site_replaying_realizations_through_http_is_dispatched_as_hrc_evaluate_online_anchor() {
    let dir = Dir::new();
    committed_store(&dir);
    let p = problem(&dir);
    let (seed, n, draws) = (11u64, 4u64, 8);
    let s = local(&dir);
    let acked = AtomicUsize::new(0);
    let mut makespans = Vec::new();
    for r in 0..n {
        let body = json!({"schedule": SCHEDULE, "judge_draws": draws, "seed": seed, "stream": r});
        let run = new_run(&s, body);
        let d = realization(&p, seed, r);
        makespans.push(drive(&s, &run, &p, &d, &acked, &|| {}).expect("the service answers"));
    }
    let schedule = format!("models/schedules/{SCHEDULE}/schedule.json");
    let instance = format!("models/schedules/{SCHEDULE}/instance.json");
    let out = dir
        .run(&[
            "--json",
            "evaluate",
            "--online",
            "--anchor",
            "--schedule",
            &schedule,
            "--instance",
            &instance,
            "--realizations",
            &n.to_string(),
            "--seed",
            &seed.to_string(),
            "--anchor-draws",
            &draws.to_string(),
        ])
        .json_data();
    let mean = makespans.iter().sum::<f64>() / n as f64;
    let evaluated = out["mean"].as_f64().unwrap();
    assert!(
        (mean - evaluated).abs() < 1e-6 * evaluated,
        "served {makespans:?} (mean {mean}), evaluated {evaluated}"
    );
    // The same decisions: as many events judged and deviations taken.
    let counts = (0..n).fold((0, 0, 0), |acc, r| {
        let (_, state) = s.get(&format!("/runs/run-{:04}", r + 1));
        let d = &state["deviations"];
        let c = |k: &str| d[k].as_u64().unwrap();
        (acc.0 + c("events"), acc.1 + c("judged"), acc.2 + c("taken"))
    });
    let text = dir
        .run(&[
            "evaluate",
            "--online",
            "--anchor",
            "--schedule",
            &schedule,
            "--instance",
            &instance,
            "--realizations",
            &n.to_string(),
            "--seed",
            &seed.to_string(),
            "--anchor-draws",
            &draws.to_string(),
        ])
        .ok();
    let said = format!(
        "of {} events, {} judged a deviation, {} took it",
        counts.0, counts.1, counts.2
    );
    assert!(text.contains(&said), "served: {said}; evaluated: {text}");
    assert!(counts.1 > 0, "the runs should judge deviations");
    // The field annotations of the workers' finished work, ingested as they are.
    let runs: Vec<_> = std::fs::read_dir(dir.join("field/runs")).unwrap().collect();
    assert_eq!(runs.len(), n as usize);
    let csv = std::fs::read_to_string(dir.join("field/runs/run-0001.csv")).unwrap();
    assert!(
        csv.starts_with("video,worker,label,start_s,end_s,units\nrun-0001,W"),
        "{csv}"
    );
    let workers = std::fs::read_to_string(dir.join("field/workers.csv")).unwrap();
    assert_eq!(workers.lines().count(), 4, "{workers}");
    let ingested = dir
        .run(&[
            "--json",
            "ingest",
            "--workers",
            "field/workers.csv",
            "--strict",
            "field/runs",
        ])
        .json_data();
    let rows = csv.lines().count() as u64 - 1;
    assert_eq!(
        ingested["summary"]["segments"].as_u64(),
        Some(n * rows),
        "{ingested}"
    );
    assert_eq!(
        ingested["summary"]["rejected"].as_u64(),
        Some(0),
        "{ingested}"
    );
    // The live chart is an SVG.
    let resp = s
        .agent
        .get(format!("{}/runs/run-0001/gantt.svg", s.base))
        .call()
        .unwrap();
    assert_eq!(resp.headers()["content-type"], "image/svg+xml");
}

#[test]
fn kill_9_during_a_stream_of_events_loses_nothing_acknowledged() {
    let dir = Dir::new();
    committed_store(&dir);
    let p = problem(&dir);
    let d = realization(&p, 5, 0);
    let body = json!({"schedule": SCHEDULE, "judge_draws": 4, "seed": 5});
    // The run uninterrupted, on a service of its own.
    let other = Dir::new();
    committed_store(&other);
    let whole = {
        let s = local(&other);
        let run = new_run(&s, body.clone());
        drive(&s, &run, &p, &d, &AtomicUsize::new(0), &|| {}).unwrap()
    };
    let mut s = local(&dir);
    let run = new_run(&s, body);
    let acked = Arc::new(AtomicUsize::new(0));
    let mut kills = 0;
    let makespan = loop {
        let shared = std::thread::scope(|scope| {
            let driver = scope.spawn(|| drive(&s, &run, &p, &d, &acked, &|| {}));
            let before = acked.load(Ordering::SeqCst);
            while acked.load(Ordering::SeqCst) < before + 9 && !driver.is_finished() {
                std::thread::yield_now();
            }
            let killed = !driver.is_finished();
            if killed {
                let _ = Command::new("kill")
                    .args(["-9", &s.child.id().to_string()])
                    .status();
            }
            (killed, driver.join().unwrap())
        });
        match shared {
            (_, Some(m)) => break m,
            (true, None) => {
                kills += 1;
                s.kill();
                s = local(&dir);
                let (status, state) = s.get(&format!("/runs/{run}"));
                assert_eq!(status, 200, "{state}");
                let version = state["version"].as_u64().unwrap() as usize;
                let acknowledged = acked.load(Ordering::SeqCst);
                assert!(
                    version == acknowledged || version == acknowledged + 1,
                    "{acknowledged} acknowledged, {version} in the state after the restart"
                );
                acked.store(version, Ordering::SeqCst);
            }
            (false, None) => panic!("the service went away unkilled"),
        }
    };
    assert!(
        kills >= 2,
        "the test should kill the service mid-stream ({kills})"
    );
    assert_eq!(makespan, whole, "after {kills} kills");
}

#[test]
fn events_that_contradict_the_run_are_refused_and_change_nothing() {
    let dir = Dir::new();
    committed_store(&dir);
    let token = "0123456789abcdef0123";
    dir.write("token", format!("{token}\n"));
    dir.write(
        "serve.toml",
        "[serve]\ntoken_file = \"token\"\nstate = \"state\"\nmax_body = 2048\n",
    );
    let mut s = start(&dir, &["--config", "serve.toml"], Some(token));
    // No token, a wrong token.
    let anonymous = Server {
        child: Command::new("true").spawn().unwrap(),
        base: s.base.clone(),
        token: None,
        agent: s.agent.clone(),
        timings: None,
    };
    assert_eq!(anonymous.get("/runs").0, 401);
    let wrong = Server {
        child: Command::new("true").spawn().unwrap(),
        base: s.base.clone(),
        token: Some("0123456789abcdef0124".into()),
        agent: s.agent.clone(),
        timings: None,
    };
    assert_eq!(wrong.post("/runs", &json!({})).0, 401);
    assert_eq!(anonymous.get("/health").0, 200);
    let run = new_run(&s, json!({"schedule": "latest"}));
    let events = format!("/runs/{run}/events");
    let (_, before) = s.get(&format!("/runs/{run}"));
    let refused = |body: Value, status: u16, says: &str| {
        let (got, answer) = s.post(&events, &body);
        assert_eq!(got, status, "{body}: {answer}");
        let msg = answer["error"].as_str().unwrap_or_default();
        assert!(msg.contains(says), "{body}: {msg}");
    };
    for (body, status, says) in [
        (
            json!({"event_id": "a", "t": 0, "kind": "finished", "task": "S21"}),
            409,
            "finished before it started",
        ),
        (
            json!({"event_id": "b", "t": 0, "kind": "started", "task": "S99", "executor": "W1"}),
            422,
            "unknown subtask `S99`",
        ),
        (
            json!({"event_id": "c", "t": 0, "kind": "started", "task": "S41", "executor": "W1"}),
            409,
            "predecessor",
        ),
        (
            json!({"event_id": "d", "t": 0, "kind": "started", "task": "S21", "executor": "T1"}),
            422,
            "cannot carry out",
        ),
        (
            json!({"event_id": "e", "t": 0, "kind": "jumped", "task": "S21"}),
            422,
            "expected an event",
        ),
        (
            json!({"event_id": "f", "t": 0, "kind": "started", "task": "S21"}),
            422,
            "needs an `executor`",
        ),
        (
            json!({"event_id": "../../x", "t": -1, "kind": "executor_available", "executor": "W1"}),
            422,
            "finite number",
        ),
        (
            json!({"event_id": "g", "t": 0, "kind": "executor_available", "executor": "W1"}),
            409,
            "not away",
        ),
    ] {
        refused(body, status, says);
    }
    let (_, after) = s.get(&format!("/runs/{run}"));
    assert_eq!(before, after, "refusals changed the state");
    // Accepted, then the conflicts it makes.
    let ok = json!({"event_id": "h", "t": 10, "kind": "started", "task": "S21", "executor": "W1"});
    let (status, first) = s.post(&events, &ok);
    assert_eq!(status, 200, "{first}");
    assert_eq!(
        s.post(&events, &ok),
        (200, first),
        "a repeated POST is a no-op"
    );
    for (body, status, says) in [
        (
            json!({"event_id": "h", "t": 10, "kind": "started", "task": "S11", "executor": "W2"}),
            409,
            "already used",
        ),
        (
            json!({"event_id": "i", "t": 11, "kind": "started", "task": "S11", "executor": "W1"}),
            409,
            "busy with subtask S21",
        ),
        (
            json!({"event_id": "j", "t": 12, "kind": "started", "task": "S21", "executor": "W2"}),
            409,
            "already started",
        ),
        (
            json!({"event_id": "k", "t": 5, "kind": "finished", "task": "S21"}),
            409,
            "time goes backwards",
        ),
        (
            json!({"event_id": "l", "t": 12, "kind": "executor_unavailable", "executor": "W1"}),
            409,
            "running subtask S21",
        ),
        (
            json!({"event_id": "m", "t": 12, "kind": "finished", "task": "S21", "executor": "W2"}),
            409,
            "runs on W1",
        ),
    ] {
        refused(body, status, says);
    }
    // An executor away gets nothing to start; back, it may.
    let away = json!({"event_id": "n", "t": 12, "kind": "executor_unavailable", "executor": "W2", "until": 600});
    assert_eq!(s.post(&events, &away).0, 200);
    let (_, next) = s.get(&format!("/runs/{run}/next"));
    assert!(
        next["start"]
            .as_array()
            .unwrap()
            .iter()
            .all(|x| x["executor"] != "W2"),
        "{next}"
    );
    refused(
        json!({"event_id": "o", "t": 13, "kind": "started", "task": "S11", "executor": "W2"}),
        409,
        "is away",
    );
    // Too large a body, an unknown run.
    let big = json!({"event_id": "p", "t": 13, "kind": "finished", "task": "x".repeat(4000)});
    assert_eq!(s.post(&events, &big).0, 413);
    assert_eq!(s.get("/runs/run-9999").0, 404);
    assert_eq!(s.get("/runs/..%2F..%2Fetc/next").0, 404);
    assert_eq!(s.post("/runs", &json!({"schedule": "../policies"})).0, 422);
    // A second service on the same state folder does not start.
    let second = dir.run(&["serve", "--config", "serve.toml", "--listen", "127.0.0.1:0"]);
    assert_ne!(second.code(), 0);
    assert!(
        second.stderr().contains("holds the state folder"),
        "{}",
        second.stderr()
    );
    s.kill();
    // Without a token, the service does not start; --insecure-local binds loopback only.
    let refuses = |args: &[&str], says: &str| {
        let out = dir.run(args);
        assert_ne!(out.code(), 0);
        assert!(out.stderr().contains(says), "{}", out.stderr());
    };
    refuses(&["serve", "--state", "state"], "needs a bearer token");
    refuses(
        &["serve", "--insecure-local", "--listen", "0.0.0.0:0"],
        "loopback",
    );
    dir.write("short", "abc");
    refuses(&["serve", "--token-file", "short"], "at least 16");
    // Sizes from the flags are bounded before anything is allocated for them.
    refuses(
        &["serve", "--insecure-local", "--max-body", "99999999999"],
        "expected 1 to 16777216",
    );
    refuses(
        &["serve", "--insecure-local", "--threads", "100000"],
        "expected 1 to 256",
    );
    // With --json the ready line is one JSON document, as every verb's result is.
    let mut cmd = dir.hrc();
    cmd.args([
        "--json",
        "serve",
        "--listen",
        "127.0.0.1:0",
        "--insecure-local",
        "--state",
        "state",
    ]);
    let mut child = cmd
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("starting hrc serve");
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(child.stdout.take().unwrap()),
        &mut line,
    )
    .unwrap();
    let _ = child.kill();
    let _ = child.wait();
    let doc: Value = serde_json::from_str(&line).unwrap_or_else(|e| panic!("{e}: {line:?}"));
    assert_eq!(doc["verb"], "serve", "{doc}");
    let data = &doc["data"];
    assert!(
        data["listening"]
            .as_str()
            .unwrap()
            .starts_with("http://127.0.0.1:"),
        "{doc}"
    );
    assert!(data["replayed"].as_u64().is_some(), "{doc}");
    assert_eq!(data["state"], "state", "{doc}");
}
