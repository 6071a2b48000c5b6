//! `hrc artifacts list|show|verify`: looking into the store.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::output::Printer;
use crate::artifacts::{Finding, Lineage, LineageLink, Store, Version};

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
