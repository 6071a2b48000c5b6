//! A site's client of `hrc serve` over real HTTP, shared by the tests (`tests/serve.rs`) and
//! the load benchmark (`benches/serve_load.rs`, which includes this file by path).

#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

/// The committed schedule the runs follow (15×15 mesh, 3W+1P+6T, planned by the shipped
/// policy, which is its upstream).
pub const SCHEDULE: &str = "157ded48bf31e414";

/// Copies a folder recursively.
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// A running `hrc serve`, killed when dropped.
pub struct Server {
    /// The service's process.
    pub child: Child,
    /// `http://127.0.0.1:PORT`.
    pub base: String,
    /// The bearer token sent, if any.
    pub token: Option<String>,
    /// The HTTP client.
    pub agent: ureq::Agent,
    /// When set, every request's (route, seconds) is recorded.
    pub timings: Option<Mutex<Vec<(&'static str, f64)>>>,
}

impl Server {
    /// Spawns `cmd` (an `hrc serve … --listen 127.0.0.1:0`) and reads the address it prints.
    pub fn spawn(mut cmd: Command, token: Option<&str>) -> Server {
        let mut child = cmd
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("starting hrc serve");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let base = line
            .split_whitespace()
            .find(|w| w.starts_with("http://"))
            .unwrap_or_else(|| panic!("no address in {line:?}"))
            .to_string();
        // Connections kept for as many clients as a load test runs at once.
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .max_idle_connections(256)
            .max_idle_connections_per_host(256)
            .build()
            .into();
        Server {
            child,
            base,
            token: token.map(str::to_string),
            agent,
            timings: None,
        }
    }

    /// GET `path`: (status, JSON body); status 0 when the service did not answer.
    pub fn get(&self, path: &str) -> (u16, Value) {
        let mut req = self.agent.get(format!("{}{path}", self.base));
        if let Some(t) = &self.token {
            req = req.header("Authorization", format!("Bearer {t}"));
        }
        let started = Instant::now();
        let answer = read(req.call());
        self.time(path, started);
        answer
    }

    /// POST `body` to `path`.
    pub fn post(&self, path: &str, body: &Value) -> (u16, Value) {
        let mut req = self.agent.post(format!("{}{path}", self.base));
        if let Some(t) = &self.token {
            req = req.header("Authorization", format!("Bearer {t}"));
        }
        let started = Instant::now();
        let answer = read(req.send_json(body));
        self.time(path, started);
        answer
    }

    fn time(&self, path: &str, started: Instant) {
        if let Some(t) = &self.timings {
            let route = if path.ends_with("/next") {
                "next"
            } else if path.ends_with("/events") {
                "event"
            } else {
                "other"
            };
            let s = started.elapsed().as_secs_f64();
            t.lock().unwrap().push((route, s));
        }
    }

    /// Kills the service (SIGKILL) and waits for it.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.kill();
    }
}

/// A response as (status, JSON body, or the text as a JSON string).
pub fn read(r: Result<ureq::http::Response<ureq::Body>, ureq::Error>) -> (u16, Value) {
    match r {
        Ok(mut resp) => {
            let status = resp.status().as_u16();
            let text = resp.body_mut().read_to_string().unwrap_or_default();
            (
                status,
                serde_json::from_str(&text).unwrap_or(Value::String(text)),
            )
        }
        Err(e) => (0, Value::String(e.to_string())),
    }
}

/// The problem of the committed schedule in the store at `models`, for drawing realizations
/// as `hrc evaluate` does.
pub fn problem(models: &Path) -> hrc::sched::model::problem::Problem {
    let path = models.join(format!("schedules/{SCHEDULE}/instance.json"));
    let text = std::fs::read_to_string(path).unwrap();
    let instance = hrc::sched::model::instance::Instance::from_json(&text).unwrap();
    hrc::sched::model::problem::Problem::new(&instance).unwrap()
}

/// Realization `r` of `hrc evaluate --seed seed` (ChaCha8 seeded with `seed`, stream r).
pub fn realization(p: &hrc::sched::model::problem::Problem, seed: u64, r: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(r);
    hrc::rl::env::realize::realize(p, &mut rng)
}

/// A site carrying out realization `d` on run `run`: asks what to start, starts it, and when
/// nothing starts reports the next completions. Event ids are `e<n>` in order; `acked` counts
/// the acknowledged events; `pace` is called before each (a load test's clock). Resumes from the run's state (work started and finished); returns
/// the makespan, or None when the service went away.
pub fn drive(
    s: &Server,
    run: &str,
    p: &hrc::sched::model::problem::Problem,
    d: &[f64],
    acked: &AtomicUsize,
    pace: &(dyn Fn() + Sync),
) -> Option<f64> {
    let m = p.n_execs();
    let index = |ids: &[String], id: &str| ids.iter().position(|x| x == id);
    let task_index = |id: &str| p.task_ids.iter().position(|x| x.as_str() == id).unwrap();
    let (status, state) = s.get(&format!("/runs/{run}"));
    if status != 200 {
        return None;
    }
    let mut ends: Vec<(f64, String)> = Vec::new();
    for w in state["work"].as_array().unwrap() {
        if w["end"].is_null() {
            let i = task_index(w["task"].as_str().unwrap());
            let k = index(&p.exec_ids, w["executor"].as_str().unwrap()).unwrap();
            ends.push((
                w["start"].as_f64().unwrap() + d[i * m + k],
                p.task_ids[i].to_string(),
            ));
        }
    }
    let mut n = state["version"].as_u64().unwrap() as usize;
    let mut post = |e: Value| -> Option<()> {
        pace();
        n += 1;
        let mut e = e;
        e["event_id"] = json!(format!("e{n}"));
        let (status, body) = s.post(&format!("/runs/{run}/events"), &e);
        if status == 0 {
            return None;
        }
        assert_eq!(status, 200, "{e}: {body}");
        acked.fetch_add(1, Ordering::SeqCst);
        Some(())
    };
    loop {
        let (status, next) = s.get(&format!("/runs/{run}/next"));
        if status == 0 {
            return None;
        }
        assert_eq!(status, 200, "{next}");
        if next["done"] == json!(true) {
            let (status, state) = s.get(&format!("/runs/{run}"));
            if status == 0 {
                return None;
            }
            let makespan = state["work"]
                .as_array()
                .unwrap()
                .iter()
                .map(|w| w["end"].as_f64().unwrap())
                .fold(0.0, f64::max);
            return Some(makespan);
        }
        let now = next["now"].as_f64().unwrap();
        let start = next["start"].as_array().unwrap();
        if !start.is_empty() {
            for st in start {
                let (task, executor) = (
                    st["task"].as_str().unwrap(),
                    st["executor"].as_str().unwrap(),
                );
                post(json!({"t": now, "kind": "started", "task": task, "executor": executor}))?;
                let (i, k) = (task_index(task), index(&p.exec_ids, executor).unwrap());
                ends.push((now + d[i * m + k], task.to_string()));
            }
            continue;
        }
        let t = ends.iter().map(|e| e.0).fold(f64::INFINITY, f64::min);
        assert!(t.is_finite(), "nothing runs and nothing starts at {now}");
        let done: Vec<String> = ends
            .iter()
            .filter(|e| e.0 == t)
            .map(|e| e.1.clone())
            .collect();
        for task in done {
            post(json!({"t": t, "kind": "finished", "task": task}))?;
        }
        ends.retain(|e| e.0 != t);
    }
}
