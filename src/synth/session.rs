//! One simulated session of one worker, before annotation, and the numbered random streams
//! of a campaign: shared by the campaign generator (`generate`) and the truth Monte Carlo
//! (`truth`), so neither imports the other.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::config::SynthConfig;
use super::mesh::{decompose, WorkItem};
use super::model::{CampaignModel, SegmentDraw};
use crate::domain::Skill;

/// A simulated segment before annotation; start is relative to the video's clock.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SimSegment {
    pub(crate) item: WorkItem,
    pub(crate) start_ms: i64,
    pub(crate) draw: SegmentDraw,
}

impl SimSegment {
    pub(crate) fn end_ms(&self) -> i64 {
        self.start_ms + self.draw.total_ms()
    }
}

/// A fresh generator for one numbered stream of the config's seed.
pub(crate) fn stream(cfg: &SynthConfig, number: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    rng.set_stream(number);
    rng
}

/// Simulates one session of a worker: draws the mesh, decomposes it and times every item.
pub(crate) fn simulate_session(
    cfg: &SynthConfig,
    model: &CampaignModel,
    skill: Skill,
    speed: f64,
    rng: &mut impl Rng,
) -> Vec<SimSegment> {
    let mesh = cfg.mesh_sizes[rng.random_range(0..cfg.mesh_sizes.len())];
    let items = decompose(mesh, cfg, rng);
    let [lead_lo, lead_hi] = cfg.gaps.lead_in_ms;
    let session_start = rng.random_range(lead_lo..=lead_hi);
    let mut now = session_start;
    let mut out = Vec::with_capacity(items.len());
    for item in items {
        let draw = model.draw_segment(
            skill,
            speed,
            item.subtask,
            item.units,
            now - session_start,
            rng,
        );
        let sim = SimSegment {
            item,
            start_ms: now,
            draw,
        };
        now = sim.end_ms() + model.draw_gap_ms(rng);
        out.push(sim);
    }
    out
}
