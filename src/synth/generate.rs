//! `generate`: simulates every worker's sessions and annotates them, giving a [`Campaign`].
//!
//! A session is one video of one worker building one mesh (the paper's trade-examination clips):
//! its work items (see [`mesh`](super::mesh)) run back to back with small gaps, each timed by the
//! [`CampaignModel`]; the annotator then marks each boundary on a video frame, a few frames off.
//!
//! Random streams (all from `ChaCha8Rng::seed_from_u64(config.seed)`, numbered with `set_stream`):
//! worker speeds use stream 0; session `s` of worker `w` simulates on one stream and annotates on
//! another, so changing the annotation noise leaves the true times alone; the truth Monte Carlo has
//! one stream per skill level.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::config::{AnnotationConfig, SynthConfig};
use super::model::CampaignModel;
use super::session::{simulate_session, stream};
use super::truth::{self, GroupTruth};
use super::SynthError;
use crate::domain::Skill;

/// A generated worker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SynthWorker {
    /// Worker id, `W01`, `W02`, … numbered apprentices first, then journeymen, then experts.
    pub id: String,
    /// Skill level.
    pub skill: Skill,
    /// The worker's speed factor: every per-unit time is multiplied by it (median 1 across workers).
    pub speed: f64,
}

/// One annotated segment: one subtask on a group of units in one video.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SynthSegment {
    /// Video file name, e.g. `session-W01-02.mp4`.
    pub video: String,
    /// Worker id.
    pub worker: String,
    /// Canonical subtask id, e.g. `tie_edge`.
    pub subtask: String,
    /// What the annotator typed, e.g. `tie edge` (see [`default_labels`](super::default_labels)).
    pub label: String,
    /// Annotated start on the video's clock, milliseconds (a video frame, with annotation noise).
    pub start_ms: i64,
    /// Annotated end, milliseconds.
    pub end_ms: i64,
    /// Units in the group (chairs, bars, marks or intersections).
    pub units: u32,
    /// Whether a pause was added inside the segment.
    pub interrupted: bool,
    /// True start before annotation noise, milliseconds.
    pub true_start_ms: i64,
    /// True end before annotation noise, milliseconds; `true_end_ms − true_start_ms` is the generated
    /// duration including any pause.
    pub true_end_ms: i64,
}

/// A generated observation campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Campaign {
    /// The config it was generated from.
    pub config: SynthConfig,
    /// Workers, in id order.
    pub workers: Vec<SynthWorker>,
    /// Segments ordered by video (worker, then session), then by start time.
    pub segments: Vec<SynthSegment>,
    /// Per-unit duration quantiles of the generating model, one per (subtask, skill) group.
    pub truth: Vec<GroupTruth>,
}

/// Stream of the worker speed draws.
const WORKER_STREAM: u64 = 0;

/// Stream of session `session` of worker `worker` (0-based); `purpose` 0 simulates, 1 annotates.
fn session_stream(worker: usize, session: u32, purpose: u64) -> u64 {
    (1 << 40) | ((worker as u64) << 20) | (u64::from(session) << 1) | purpose
}

/// Frame index nearest to `ms` (non-negative times).
fn nearest_frame(ms: i64, fps: i64) -> i64 {
    (ms.max(0) * fps * 2 + 1000) / 2000
}

/// The time of frame `frame`, rounded to the nearest millisecond.
fn frame_ms(frame: i64, fps: i64) -> i64 {
    (frame * 2000 + fps) / (2 * fps)
}

/// Annotated (start, end): each boundary snaps to a frame and moves by up to `jitter_frames` frames;
/// the end stays at least one frame after the start.
fn annotate(
    start_ms: i64,
    end_ms: i64,
    noise: &AnnotationConfig,
    rng: &mut impl Rng,
) -> (i64, i64) {
    let fps = i64::from(noise.fps);
    let j = i64::from(noise.jitter_frames);
    let start = (nearest_frame(start_ms, fps) + rng.random_range(-j..=j)).max(0);
    let end = (nearest_frame(end_ms, fps) + rng.random_range(-j..=j)).max(start + 1);
    (frame_ms(start, fps), frame_ms(end, fps))
}

/// Worker ids and speeds, in [`Skill::ALL`] order.
fn make_workers(cfg: &SynthConfig, model: &CampaignModel) -> Vec<SynthWorker> {
    let mut rng = stream(cfg, WORKER_STREAM);
    let skills = Skill::ALL
        .iter()
        .flat_map(|&s| std::iter::repeat_n(s, cfg.workers.get(s) as usize));
    skills
        .enumerate()
        .map(|(i, skill)| SynthWorker {
            id: format!("W{:02}", i + 1),
            skill,
            speed: model.draw_speed(&mut rng),
        })
        .collect()
}

/// The annotated segments of one session.
fn session_segments(
    cfg: &SynthConfig,
    model: &CampaignModel,
    index: usize,
    worker: &SynthWorker,
    session: u32,
) -> Vec<SynthSegment> {
    let sims = simulate_session(
        cfg,
        model,
        worker.skill,
        worker.speed,
        &mut stream(cfg, session_stream(index, session, 0)),
    );
    let mut noise = stream(cfg, session_stream(index, session, 1));
    let video = format!("session-{}-{:02}.mp4", worker.id, session + 1);
    sims.iter()
        .map(|sim| {
            let (start_ms, end_ms) =
                annotate(sim.start_ms, sim.end_ms(), &cfg.annotation, &mut noise);
            SynthSegment {
                video: video.clone(),
                worker: worker.id.clone(),
                subtask: sim.item.subtask.id().to_string(),
                label: sim.item.subtask.label().to_string(),
                start_ms,
                end_ms,
                units: sim.item.units,
                interrupted: sim.draw.interrupted,
                true_start_ms: sim.start_ms,
                true_end_ms: sim.end_ms(),
            }
        })
        .collect()
}

/// Generates the campaign a config describes, with its truth record.
///
/// Validates the config first; the error names the offending key. Deterministic: the same config
/// gives the same campaign.
pub fn generate(cfg: &SynthConfig) -> Result<Campaign, SynthError> {
    cfg.validate()?;
    let model = CampaignModel::new(cfg)?;
    let workers = make_workers(cfg, &model);
    let mut segments = Vec::new();
    for (index, worker) in workers.iter().enumerate() {
        for session in 0..cfg.sessions_per_worker {
            segments.extend(session_segments(cfg, &model, index, worker, session));
        }
    }
    let speeds: Vec<(Skill, f64)> = workers.iter().map(|w| (w.skill, w.speed)).collect();
    let truth = truth::compute(cfg, &model, &speeds);
    Ok(Campaign {
        config: cfg.clone(),
        workers,
        segments,
        truth,
    })
}

#[cfg(test)]
mod tests;
