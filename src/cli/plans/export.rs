//! `hrc export`: artifacts in formats other tools read.

use std::fmt::Write as _;
use std::path::Path;

use burn::prelude::Device;

use crate::artifacts::Store;
use crate::cli::output::Printer;
use crate::pipeline::export;

/// `hrc export policy ID --out DIR`.
pub fn policy(
    printer: &Printer,
    store: &Store,
    reference: &str,
    out: &Path,
    device: &Device,
) -> anyhow::Result<()> {
    let done = export::policy(store, reference, out, device)?;
    let mut human = format!(
        "exported policies/{}: {} tensors, {} parameters\n",
        done.policy, done.tensors, done.parameters
    );
    for f in &done.files {
        let _ = writeln!(human, "  {}", f.display());
    }
    let _ = writeln!(
        human,
        "  load it in Python: `import hrc_policy; p = hrc_policy.load(\"{}\")` (python/README.md)",
        out.display()
    );
    printer.result("export policy", &done, &human)
}
