//! `hrc artifacts list|show|verify`: looking into the store.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context as _;
use serde::Serialize;

use crate::artifacts::{
    Finding, Lineage, LineageLink, Outcome, Remote, Store, Synced, Upstream, Version,
};
use crate::cli::output::Printer;
use crate::config::Pipeline;

/// Lists versions, newest last, with `*` on each kind's `latest`.
pub fn list(printer: &Printer, store: &Store, kind: Option<&str>) -> anyhow::Result<()> {
    let versions = store.list(kind)?;
    let mut human = String::new();
    if versions.is_empty() {
        let _ = writeln!(
            human,
            "no artifacts under {}{}",
            store.root().display(),
            kind.map(|k| format!(" of kind `{k}`")).unwrap_or_default()
        );
    } else {
        let _ = writeln!(
            human,
            "  {:<10} {:<16} {:<27} upstream",
            "kind", "id", "created"
        );
    }
    for v in &versions {
        let m = &v.manifest;
        let upstream: Vec<_> = m
            .upstream
            .iter()
            .map(|u| format!("{}/{}", u.kind, u.id))
            .collect();
        let _ = writeln!(
            human,
            "{} {:<10} {:<16} {:<27} {}",
            if v.is_latest { '*' } else { ' ' },
            m.kind,
            m.id,
            m.created_at,
            if upstream.is_empty() {
                "-".to_string()
            } else {
                upstream.join(", ")
            }
        );
    }
    let data: Vec<ListRow> = versions
        .iter()
        .map(|v| ListRow {
            kind: &v.manifest.kind,
            id: &v.manifest.id,
            created_at: &v.manifest.created_at,
            latest: v.is_latest,
            upstream: &v.manifest.upstream,
            dir: &v.dir,
        })
        .collect();
    printer.result("artifacts list", &data, &human)
}

/// Shows one version's manifest and its lineage down to the source files.
pub fn show(printer: &Printer, store: &Store, id: &str) -> anyhow::Result<()> {
    let version = store.find(id)?;
    let lineage = store.lineage(&version)?;
    let m = &version.manifest;
    let mut human = String::new();
    let _ = writeln!(
        human,
        "{} {}{}",
        m.kind,
        m.id,
        if version.is_latest { " (latest)" } else { "" }
    );
    let _ = writeln!(human, "  folder:   {}", version.dir.display());
    let _ = writeln!(human, "  created:  {}", m.created_at);
    let _ = writeln!(human, "  code:     {}", m.code_version);
    let _ = writeln!(
        human,
        "  seed:     {}",
        m.seed.map_or("-".to_string(), |s| s.to_string())
    );
    let _ = writeln!(human, "  payload:");
    for f in &m.payload {
        let _ = writeln!(
            human,
            "    {:<32} {:>10} B  {}",
            f.path,
            f.bytes,
            &f.sha256[..16.min(f.sha256.len())]
        );
    }
    if !m.summary.is_null() {
        let _ = writeln!(human, "  summary:  {}", m.summary);
    }
    let _ = writeln!(human, "  lineage:");
    render_lineage(&mut human, &lineage, 2);
    let data = Shown {
        manifest: m,
        dir: &version.dir,
        latest: version.is_latest,
        lineage: &lineage,
    };
    printer.result("artifacts show", &data, &human)
}

fn render_lineage(out: &mut String, node: &Lineage, depth: usize) {
    let pad = "  ".repeat(depth);
    let _ = writeln!(out, "{pad}{}/{}", node.kind, node.id);
    for input in &node.inputs {
        let _ = writeln!(
            out,
            "{pad}  <- {} (sha256 {})",
            input.path,
            &input.sha256[..16.min(input.sha256.len())]
        );
    }
    for link in &node.upstream {
        match link {
            LineageLink::Present(up) => render_lineage(out, up, depth + 1),
            LineageLink::Missing(up) => {
                let _ = writeln!(
                    out,
                    "{pad}  <- {}/{} (missing from the store)",
                    up.kind, up.id
                );
            }
        }
    }
}

/// Re-hashes one version, or every version; any problem makes the command fail (exit 1).
pub fn verify(printer: &Printer, store: &Store, id: Option<&str>) -> anyhow::Result<()> {
    let versions: Vec<Version> = match id {
        Some(id) => vec![store.find(id)?],
        None => store.list(None)?,
    };
    let mut problems: Vec<Finding> = Vec::new();
    for v in &versions {
        problems.extend(store.verify(v)?);
    }
    let mut human = String::new();
    for p in &problems {
        let _ = writeln!(human, "{p}");
    }
    let ok = problems.is_empty();
    let _ = writeln!(
        human,
        "{} version(s) checked, {} problem(s)",
        versions.len(),
        problems.len()
    );
    let data = Verified {
        checked: versions.len(),
        problems: &problems,
    };
    printer.result("artifacts verify", &data, &human)?;
    if ok {
        Ok(())
    } else {
        anyhow::bail!(
            "{} problem(s) in the store under {}: a payload no longer matches its manifest; \
             delete the damaged version folder and re-run the stage that made it",
            problems.len(),
            store.root().display()
        )
    }
}

/// `--json` data of `artifacts list`: one per version.
#[derive(Serialize)]
struct ListRow<'a> {
    kind: &'a str,
    id: &'a str,
    created_at: &'a str,
    latest: bool,
    upstream: &'a [crate::artifacts::Upstream],
    dir: &'a Path,
}

/// `--json` data of `artifacts show`.
#[derive(Serialize)]
struct Shown<'a> {
    manifest: &'a crate::artifacts::Manifest,
    dir: &'a Path,
    latest: bool,
    lineage: &'a Lineage,
}

/// `--json` data of `artifacts verify`.
#[derive(Serialize)]
struct Verified<'a> {
    checked: usize,
    problems: &'a [Finding],
}

/// The store's remote, or an error saying how to name one.
pub fn remote_of(store: &Store) -> anyhow::Result<&Remote> {
    store.remote().ok_or_else(|| {
        anyhow::anyhow!(
            "no remote store: give --remote URL (s3://bucket/prefix, gs://…, az://…, file:///path) \
             or set HRC_REMOTE"
        )
    })
}

/// `kind/id`, a full id or a unique prefix, among `versions`.
fn pick<'a>(versions: &'a [Upstream], reference: &str, url: &str) -> anyhow::Result<&'a Upstream> {
    let (kind, id) = match reference.split_once('/') {
        Some((k, i)) => (Some(k), i),
        None => (None, reference),
    };
    let hits: Vec<&Upstream> = versions
        .iter()
        .filter(|v| kind.is_none_or(|k| v.kind == k) && v.id.starts_with(id))
        .collect();
    match hits.as_slice() {
        [one] if id.len() >= 4 => Ok(one),
        [] | [_] => anyhow::bail!(
            "no version `{reference}` in the remote store `{url}` (give kind/id, an id or a prefix of at least 4 digits; `hrc artifacts pull --dry-run` lists them)"
        ),
        many => anyhow::bail!(
            "`{reference}` names {} versions in `{url}`: {}; give more digits",
            many.len(),
            many.iter().map(|v| format!("{}/{}", v.kind, v.id)).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// Pushes versions (all when none is named) with their upstream to the store's remote.
pub fn push(printer: &Printer, store: &Store, refs: &[String]) -> anyhow::Result<()> {
    let remote = remote_of(store)?;
    let versions: Vec<Upstream> = if refs.is_empty() {
        store.list(None)?.into_iter().map(|v| as_ref(&v)).collect()
    } else {
        refs.iter()
            .map(|r| {
                match r.split_once('/') {
                    Some((kind, id)) => store.resolve(kind, id, "hrc run"),
                    None => store.find(r),
                }
                .map(|v| as_ref(&v))
            })
            .collect::<Result<_, _>>()?
    };
    let started = std::time::Instant::now();
    let synced = store.push(remote, &versions)?;
    let wall = started.elapsed().as_secs_f64();
    printer.result(
        "artifacts push",
        &synced,
        &render_synced("pushed", "already in", remote.url(), &synced, wall),
    )
}

/// Pulls versions (all the remote has when none is named) with their upstream, verified.
pub fn pull(
    printer: &Printer,
    store: &Store,
    refs: &[String],
    dry_run: bool,
) -> anyhow::Result<()> {
    let remote = remote_of(store)?;
    let there = store.remote_versions(remote)?;
    if dry_run {
        let mut human = format!("{} version(s) in {}\n", there.len(), remote.url());
        for v in &there {
            let _ = writeln!(human, "  {:<10} {}", v.kind, v.id);
        }
        return printer.result("artifacts pull", &there, &human);
    }
    let wanted: Vec<&Upstream> = if refs.is_empty() {
        there.iter().collect()
    } else {
        refs.iter()
            .map(|r| pick(&there, r, remote.url()))
            .collect::<Result<_, _>>()?
    };
    let started = std::time::Instant::now();
    let mut synced: Vec<Synced> = Vec::new();
    for v in wanted {
        for s in store.pull(remote, &v.kind, &v.id)? {
            if !synced.iter().any(|x| x.kind == s.kind && x.id == s.id) {
                synced.push(s);
            }
        }
    }
    let wall = started.elapsed().as_secs_f64();
    printer.result(
        "artifacts pull",
        &synced,
        &render_synced("pulled", "already here", remote.url(), &synced, wall),
    )
}

fn as_ref(v: &Version) -> Upstream {
    Upstream {
        kind: v.manifest.kind.clone(),
        id: v.manifest.id.clone(),
    }
}

fn render_synced(done: &str, had: &str, url: &str, synced: &[Synced], wall: f64) -> String {
    let mut out = String::new();
    let (mut files, mut bytes) = (0, 0);
    for s in synced {
        let what = if s.outcome == Outcome::Existing {
            had.to_string()
        } else {
            files += s.files;
            bytes += s.bytes;
            format!("{done} ({} files, {} B)", s.files, s.bytes)
        };
        let _ = writeln!(out, "  {:<10} {}  {what}", s.kind, s.id);
    }
    let _ = writeln!(
        out,
        "{} version(s), {files} files, {bytes} B {done} {} {url} in {wall:.2} s",
        synced.len(),
        if done == "pushed" { "to" } else { "from" }
    );
    out
}

/// `store`, falling back on the pipeline's `[store] remote` when no `--remote` was given.
pub fn with_pipeline_remote(store: &Store, pipeline: &Pipeline) -> anyhow::Result<Store> {
    match (store.remote(), &pipeline.store.remote) {
        (None, Some(url)) => Ok(store
            .clone()
            .with_remote(Remote::open(url).context("in the pipeline's [store] remote")?)),
        _ => Ok(store.clone()),
    }
}

/// What `--push` sent: the `--json` field `pushed` of the verbs that take it.
#[derive(Debug, serde::Serialize)]
pub struct Pushed {
    /// The remote store.
    pub remote: String,
    /// Versions copied to it.
    pub copied: usize,
    /// Versions it already held.
    pub already_there: usize,
}

impl Pushed {
    /// The line the text output prints.
    pub fn line(&self) -> String {
        format!(
            "pushed {} version(s) to {} ({} already there)\n",
            self.copied, self.remote, self.already_there
        )
    }
}

/// `--push`: publishes `made` (as `kind/id`) with its upstream; says what went.
pub fn push_made(store: &Store, made: &[String]) -> anyhow::Result<Pushed> {
    let remote = remote_of(store).context("--push")?;
    let versions: Vec<Upstream> = made
        .iter()
        .filter_map(|a| a.split_once('/'))
        .map(|(kind, id)| Upstream {
            kind: kind.to_string(),
            id: id.to_string(),
        })
        .collect();
    let synced = store.push(remote, &versions)?;
    let copied = synced
        .iter()
        .filter(|s| s.outcome == Outcome::Created)
        .count();
    Ok(Pushed {
        remote: remote.url().to_string(),
        copied,
        already_there: synced.len() - copied,
    })
}
