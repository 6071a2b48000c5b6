//! `hrc config show`: the resolved pipeline config.

use std::path::Path;

use crate::cli::output::Printer;
use crate::config::Pipeline;

/// Prints a pipeline with every setting, defaults filled in (TOML, or JSON with `--json`):
/// also those serialized configs leave out at their defaults ([`crate::elide`]).
pub fn show(printer: &Printer, pipeline: &Path) -> anyhow::Result<()> {
    let p = Pipeline::load(pipeline)?;
    crate::elide::showing_all(|| {
        let human = format!("# {} resolved\n{}", pipeline.display(), p.resolved_toml());
        printer.result("config show", &p, &human)
    })
}
