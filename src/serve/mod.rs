//! `hrc serve`: the trained policy dispatching a real site, over HTTP.
//!
//! A front beside `cli`: it parses requests and calls the same library the commands call
//! (the store, `rl::dispatch::live`, the Gantt renderer). A site starts a run from a
//! `schedules` version, posts what happens (`started`, `finished`, `executor_unavailable`,
//! `executor_available`), and asks what each idle executor starts now; the answer is the
//! anchored online re-planning of `hrc evaluate --online --anchor`, decided from the work
//! done and reported so far.
//!
//! * [`http`]: the routes, the bearer token, body limits;
//! * [`site`]: one run: ids to indices, the answers, the forecast, the live Gantt chart;
//! * [`log`]: a run's durable log (every accepted event and decision, fsynced first);
//! * [`field`]: the run's observed durations as field annotations, for retraining.
//!
//! **Invariants:** nothing acknowledged is lost (a record is on the disk before its 2xx), and
//! on start every run's log is replayed to the state it had; no request value becomes a path
//! (run ids are made here, versions are looked up by the store, which takes hex ids only).

pub mod field;
mod http;
pub mod log;
pub mod site;

use std::collections::{BTreeMap, HashMap};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, RwLock};

use anyhow::{bail, Context};
use burn::prelude::Device;

use crate::artifacts::Store;
use crate::rl::dispatch::infer::TrainedPolicy;
use crate::sched::model::instance::Instance;
use crate::sched::output::schedule::Schedule;
use site::{Followed, Record, RunHeader, SiteRun};

/// How the service runs.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// Address to listen on.
    pub listen: SocketAddr,
    /// A file holding the bearer token every request must send.
    pub token_file: Option<PathBuf>,
    /// No token: binds 127.0.0.1 only.
    pub insecure_local: bool,
    /// Where the run logs live (`runs/<run>.jsonl`).
    pub state_dir: PathBuf,
    /// The field folder the runs' annotations go to (none: not written).
    pub field_dir: Option<PathBuf>,
    /// The workers file the runs' workers are added to (none: not written).
    pub workers_file: Option<PathBuf>,
    /// Largest request body, in bytes.
    pub max_body: usize,
    /// Worker threads of the HTTP runtime.
    pub threads: usize,
    /// Whether the ready line is the `--json` document (one line) instead of text.
    pub json: bool,
}

/// The service's state, shared by every request.
pub(crate) struct Service {
    store: Store,
    device: Device,
    runs_dir: PathBuf,
    field_dir: Option<PathBuf>,
    workers_file: Option<PathBuf>,
    runs: RwLock<BTreeMap<String, Arc<Mutex<SiteRun>>>>,
    policies: Mutex<HashMap<String, Arc<TrainedPolicy>>>,
    /// Serializes run creation (the next run id).
    creating: Mutex<()>,
    token: Option<Vec<u8>>,
}

/// A request to start a run.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NewRun {
    /// The `schedules` version to follow (`latest` or an id).
    #[serde(default = "latest")]
    pub schedule: String,
    /// The `policies` version that re-plans (default: the one the schedule was planned with,
    /// else `latest`).
    #[serde(default)]
    pub policy: Option<String>,
    /// Draws each deviation is judged under.
    #[serde(default = "judge_draws")]
    pub judge_draws: usize,
    /// Seed of the judging draws.
    #[serde(default)]
    pub seed: u64,
    /// Stream of the judging draws.
    #[serde(default)]
    pub stream: u64,
    /// Executor id → the site's worker name, for the field annotations.
    #[serde(default)]
    pub workers: BTreeMap<String, String>,
}

fn latest() -> String {
    "latest".into()
}

/// `hrc evaluate --anchor-draws`' default.
fn judge_draws() -> usize {
    32
}

use crate::rl::dispatch::infer::MAX_JUDGE_DRAWS;

/// Runs the service until it is killed.
pub fn serve(opts: &ServeOptions, store: Store, device: Device) -> anyhow::Result<()> {
    let token = match (&opts.token_file, opts.insecure_local) {
        (Some(path), _) => Some(read_token(path)?),
        (None, true) => {
            if !opts.listen.ip().is_loopback() {
                bail!(
                    "--insecure-local serves without a token and binds 127.0.0.1 only; {} is not \
                     a loopback address (give --token-file FILE to listen there)",
                    opts.listen.ip()
                );
            }
            None
        }
        (None, false) => bail!(
            "hrc serve needs a bearer token: --token-file FILE (or `token_file` in the serve \
             config), a file holding the token every request must send as `Authorization: \
             Bearer <token>`; or --insecure-local to serve without one on 127.0.0.1 only"
        ),
    };
    let runs_dir = opts.state_dir.join("runs");
    std::fs::create_dir_all(&runs_dir)
        .with_context(|| format!("creating the state folder {}", runs_dir.display()))?;
    let _held = hold(&opts.state_dir)?;
    let service = Arc::new(Service {
        store,
        device,
        runs_dir,
        field_dir: opts.field_dir.clone(),
        workers_file: opts.workers_file.clone(),
        runs: RwLock::new(BTreeMap::new()),
        policies: Mutex::new(HashMap::new()),
        creating: Mutex::new(()),
        token,
    });
    let replayed = service.replay_all()?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(opts.threads.max(1))
        // The re-plans and fsyncs run here: as many as two per thread, so a hundred runs at
        // once queue for the cores instead of a hundred threads (and their heaps) sharing them.
        .max_blocking_threads(2 * opts.threads.max(1))
        .enable_io()
        .build()
        .context("starting the HTTP runtime")?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(opts.listen)
            .await
            .with_context(|| format!("listening on {}", opts.listen))?;
        let addr = listener.local_addr().context("reading the bound address")?;
        // The one line a supervisor (or a test) reads to find the service.
        if opts.json {
            let doc = serde_json::json!({
                "schema": 1,
                "verb": "serve",
                "data": { "listening": format!("http://{addr}"), "replayed": replayed, "state": opts.state_dir },
            });
            println!("{doc}");
        } else {
            println!(
                "hrc serve: listening on http://{addr} ({replayed} runs replayed from {})",
                opts.state_dir.display()
            );
        }
        use std::io::Write as _;
        let _ = std::io::stdout().flush();
        let app = http::router(service, opts.max_body);
        axum::serve(listener, app).await.context("serving HTTP")
    })
}

/// Holds the state folder for this process (until it exits, however it exits): a second
/// service on the same folder would append to the same logs.
fn hold(dir: &Path) -> anyhow::Result<std::fs::File> {
    let path = dir.join("lock");
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .with_context(|| format!("opening {}", path.display()))?;
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        // SAFETY: flock(2) on a descriptor `file` owns and keeps open; no memory is passed.
        let held = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0;
        if !held {
            bail!(
                "another hrc serve holds the state folder {} ({}); stop it, or give this one \
                 another --state",
                dir.display(),
                std::io::Error::last_os_error()
            );
        }
    }
    Ok(file)
}

/// The token in `path`, trimmed; refused when short.
fn read_token(path: &Path) -> anyhow::Result<Vec<u8>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the token file {}", path.display()))?;
    let token = text.trim();
    if token.len() < 16 {
        bail!(
            "{}: the token is {} characters; use at least 16 (e.g. `openssl rand -hex 32 > {}`)",
            path.display(),
            token.len(),
            path.display()
        );
    }
    Ok(token.as_bytes().to_vec())
}

impl Service {
    /// Replays every run log; returns how many.
    fn replay_all(&self) -> anyhow::Result<usize> {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(&self.runs_dir)
            .with_context(|| format!("reading {}", self.runs_dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
            .collect();
        paths.sort();
        let mut runs = self.runs.write().unwrap_or_else(|e| e.into_inner());
        for path in &paths {
            let (log, records) = log::RunLog::open::<Record>(path)?;
            let Some(Record::Run(header)) = records.first().cloned() else {
                bail!(
                    "{}: line 1: expected the run's header record, found none; move the file \
                     aside to start without this run",
                    path.display()
                );
            };
            let run = self
                .followed(&header.schedule, Some(&header.policy))
                .and_then(|f| {
                    SiteRun::replay(log, records, f, self.field_dir.clone(), &self.device)
                })
                .with_context(|| format!("replaying {}", path.display()))?;
            runs.insert(header.run.clone(), Arc::new(Mutex::new(run)));
        }
        Ok(paths.len())
    }

    /// The schedule, instance and policy of a run.
    fn followed(&self, schedule: &str, policy: Option<&str>) -> anyhow::Result<Followed> {
        let version = self.store.resolve(
            crate::pipeline::schedule::KIND,
            schedule,
            "hrc run (or hrc schedule --store)",
        )?;
        let read = |name: &str| {
            let path = version.dir.join(name);
            std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))
        };
        let plan = Schedule::from_json(&read(crate::pipeline::schedule::SCHEDULE_FILE)?)
            .with_context(|| format!("schedules/{}", version.manifest.id))?;
        let instance = Instance::from_json(&read(crate::pipeline::schedule::INSTANCE_FILE)?)
            .with_context(|| format!("schedules/{}", version.manifest.id))?;
        let upstream = version
            .manifest
            .upstream
            .iter()
            .find(|u| u.kind == crate::pipeline::train::KIND)
            .map(|u| u.id.clone());
        let policy = policy
            .map(str::to_string)
            .or(upstream)
            .unwrap_or_else(latest);
        Ok(Followed {
            id: version.manifest.id.clone(),
            schedule: plan,
            instance,
            policy: self.policy(&policy)?,
        })
    }

    /// A loaded policy (once per id).
    fn policy(&self, reference: &str) -> anyhow::Result<Arc<TrainedPolicy>> {
        let id = self
            .store
            .resolve(crate::pipeline::train::KIND, reference, "hrc train")?
            .manifest
            .id;
        let mut cache = self.policies.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = cache.get(&id) {
            return Ok(p.clone());
        }
        let loaded = Arc::new(crate::pipeline::train::load(
            &self.store,
            &id,
            &self.device,
        )?);
        cache.insert(id, loaded.clone());
        Ok(loaded)
    }

    /// Starts a run.
    fn create(&self, req: NewRun) -> anyhow::Result<RunHeader> {
        if req.judge_draws > MAX_JUDGE_DRAWS {
            bail!(
                "judge_draws is {}; at most {MAX_JUDGE_DRAWS}",
                req.judge_draws
            );
        }
        let followed = self.followed(&req.schedule, req.policy.as_deref())?;
        let ids: Vec<&str> = followed
            .instance
            .executors
            .iter()
            .map(|e| e.id.as_str())
            .collect();
        if let Some(k) = req.workers.keys().find(|k| !ids.contains(&k.as_str())) {
            bail!(
                "workers names executor `{}`, which the schedule does not have (its executors: {})",
                k.chars().take(40).collect::<String>(),
                ids.join(", ")
            );
        }
        if let Some((k, v)) = req
            .workers
            .iter()
            .find(|(_, v)| v.is_empty() || v.len() > 64 || v.contains(['\n', '\r']))
        {
            bail!("workers: the name of {k} must be 1 to 64 characters on one line, found {v:?}");
        }
        let _creating = self.creating.lock().unwrap_or_else(|e| e.into_inner());
        let run = self.next_run_id();
        let header = RunHeader {
            run: run.clone(),
            schedule: followed.id.clone(),
            policy: followed.policy.id.clone(),
            judge_draws: req.judge_draws,
            seed: req.seed,
            stream: req.stream,
            workers: req.workers,
            created_at: jiff::Timestamp::now().to_string(),
        };
        let path = self.runs_dir.join(format!("{run}.jsonl"));
        let site = SiteRun::create(
            header.clone(),
            followed,
            &path,
            self.field_dir.clone(),
            &self.device,
        )?;
        if let Some(file) = &self.workers_file {
            if let Err(e) = field::add_workers(file, &site.workers()) {
                tracing::warn!("run {run}: {e:#}");
            }
        }
        self.runs
            .write()
            .unwrap_or_else(|e| e.into_inner())
            .insert(run, Arc::new(Mutex::new(site)));
        Ok(header)
    }

    /// The next free run id: neither a log nor field annotations of it exist.
    fn next_run_id(&self) -> String {
        let runs = self.runs.read().unwrap_or_else(|e| e.into_inner());
        let mut n = runs.len() as u64 + 1;
        loop {
            let id = format!("run-{n:04}");
            let taken = runs.contains_key(&id)
                || self.runs_dir.join(format!("{id}.jsonl")).exists()
                || self
                    .field_dir
                    .as_deref()
                    .is_some_and(|d| field::has_run(d, &id));
            if !taken {
                return id;
            }
            n += 1;
        }
    }

    /// A run by id.
    fn run(&self, id: &str) -> Option<Arc<Mutex<SiteRun>>> {
        self.runs
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .get(id)
            .cloned()
    }

    /// Every run's header.
    fn list(&self) -> Vec<RunHeader> {
        let runs: Vec<_> = self
            .runs
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .values()
            .cloned()
            .collect();
        runs.iter()
            .map(|r| r.lock().unwrap_or_else(|e| e.into_inner()).header().clone())
            .collect()
    }
}
