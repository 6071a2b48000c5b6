//! The workers writer: `workers.csv` (`worker,skill`), the roster the pipeline joins segments to.

use std::path::Path;

use super::generate::Campaign;
use super::native_csv::csv_field;
use super::SynthError;

/// The text of `workers.csv`: header `worker,skill`, one row per worker in id order.
pub fn workers_csv(campaign: &Campaign) -> String {
    let mut out = String::from("worker,skill\n");
    for w in &campaign.workers {
        out.push_str(&format!("{},{}\n", csv_field(&w.id), w.skill.id()));
    }
    out
}

/// Writes `workers.csv` to `path`.
pub fn write_workers_csv(campaign: &Campaign, path: &Path) -> Result<(), SynthError> {
    std::fs::write(path, workers_csv(campaign)).map_err(|e| SynthError::write(path, e))
}
