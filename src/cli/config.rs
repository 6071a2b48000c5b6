//! `hrc config show`: the resolved pipeline config.

use std::path::Path;

use super::output::Printer;
use crate::config::Pipeline;

/// Prints a pipeline with every default filled in (TOML, or JSON with `--json`).
pub fn show(printer: &Printer, pipeline: &Path) -> anyhow::Result<()> {
    let p = Pipeline::load(pipeline)?;
    let human = format!("# {} resolved\n{}", pipeline.display(), p.resolved_toml());
    printer.result("config show", &p, &human)
}
