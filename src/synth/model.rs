//! The duration model: how long a worker takes for one segment, and the gaps between segments.
//!
//! Per-unit time = speed × F(t) × L, with L lognormal per (subtask, skill) (calibration §7.4: "Human
//! tasks: lognormal … Multiply by the skill factor S and the fatigue factor F(t) from §2"; the skill
//! factor is already in the per-skill medians of §7.1), the worker's speed factor lognormal with
//! median 1, and F(t) = min(1 + slope · hours since the session started, cap) (§2, §7.1 fatigue row).
//! A segment of `units` units takes `units` × per-unit time, plus a pause if it is interrupted.
//!
//! One per-unit draw covers the whole segment, not one draw per unit: the SVTNN is fitted on duration
//! per unit of segments, and the §7.1 ranges describe the time per item, so the segment-level draw keeps
//! that spread visible; independent draws per unit would shrink it by √units in long segments.

use rand::Rng;
use rand_distr::{Distribution, LogNormal};

use super::config::{PerSkill, SynthConfig};
use super::SynthError;
use crate::domain::{Skill, Subtask};

/// Milliseconds in an hour.
const MS_PER_HOUR: f64 = 3_600_000.0;

/// The fatigue multiplier after `elapsed_ms` of a session: `min(1 + per_hour · hours, cap)`.
pub fn fatigue_factor(per_hour: f64, cap: f64, elapsed_ms: i64) -> f64 {
    let hours = elapsed_ms.max(0) as f64 / MS_PER_HOUR;
    (1.0 + per_hour * hours).min(cap)
}

/// One drawn segment duration, before annotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentDraw {
    /// Working time, milliseconds (units × per-unit time).
    pub work_ms: i64,
    /// Pause added inside the segment, milliseconds (0 if not interrupted).
    pub pause_ms: i64,
    /// Whether a pause was added.
    pub interrupted: bool,
}

impl SegmentDraw {
    /// The whole duration on the video, milliseconds.
    pub fn total_ms(&self) -> i64 {
        self.work_ms + self.pause_ms
    }
}

/// The samplers of a config, built once per campaign.
#[derive(Debug, Clone)]
pub struct CampaignModel {
    unit: [PerSkill<LogNormal<f64>>; 8],
    speed: LogNormal<f64>,
    pause: LogNormal<f64>,
    gap_extra: LogNormal<f64>,
    fatigue_per_hour: PerSkill<f64>,
    fatigue_cap: f64,
    interruption_probability: f64,
    gap_min_ms: i64,
}

fn lognormal(key: &str, median: f64, sigma: f64) -> Result<LogNormal<f64>, SynthError> {
    LogNormal::new(median.ln(), sigma)
        .map_err(|e| SynthError::config(key, format!("not a valid lognormal: {e}")))
}

fn unit_samplers(
    cfg: &SynthConfig,
    subtask: Subtask,
) -> Result<PerSkill<LogNormal<f64>>, SynthError> {
    let group = cfg.unit_durations.get(subtask);
    let make = |skill: Skill| {
        let u = group.get(skill);
        lognormal(
            &format!("unit_durations.{}.{}", subtask.id(), skill.id()),
            u.median_s,
            u.sigma_log,
        )
    };
    Ok(PerSkill {
        apprentice: make(Skill::Apprentice)?,
        journeyman: make(Skill::Journeyman)?,
        expert: make(Skill::Expert)?,
    })
}

/// Rounds seconds to whole milliseconds, at least 1 ms.
fn to_ms(seconds: f64) -> i64 {
    ((seconds * 1000.0).round() as i64).max(1)
}

impl CampaignModel {
    /// Builds the samplers of a config, validating it first (the error names the offending key).
    pub fn new(cfg: &SynthConfig) -> Result<Self, SynthError> {
        cfg.validate()?;
        let mut unit = Vec::with_capacity(8);
        for subtask in Subtask::ALL {
            unit.push(unit_samplers(cfg, subtask)?);
        }
        let unit: [PerSkill<LogNormal<f64>>; 8] = unit
            .try_into()
            .map_err(|_| SynthError::config("unit_durations", "expected eight subtasks"))?;
        let i = &cfg.interruptions;
        Ok(CampaignModel {
            unit,
            speed: lognormal("speed_sigma_log", 1.0, cfg.speed_sigma_log)?,
            pause: lognormal("interruptions", i.pause_median_s, i.pause_sigma_log)?,
            gap_extra: lognormal("gaps", cfg.gaps.extra_median_s, cfg.gaps.extra_sigma_log)?,
            fatigue_per_hour: cfg.fatigue.per_hour,
            fatigue_cap: cfg.fatigue.cap,
            interruption_probability: i.probability,
            gap_min_ms: cfg.gaps.min_ms,
        })
    }

    /// Draws a worker's speed factor (lognormal, median 1).
    pub fn draw_speed(&self, rng: &mut impl Rng) -> f64 {
        self.speed.sample(rng)
    }

    /// Draws the duration of one segment of `units` units, started `elapsed_ms` into the session.
    ///
    /// The random draws do not depend on the fatigue settings, so two configs that differ only there
    /// give the same segments, stretched (the fatigue test relies on this).
    pub fn draw_segment(
        &self,
        skill: Skill,
        speed: f64,
        subtask: Subtask,
        units: u32,
        elapsed_ms: i64,
        rng: &mut impl Rng,
    ) -> SegmentDraw {
        let base = self.unit[subtask_index(subtask)].get(skill).sample(rng);
        let fatigue = fatigue_factor(
            self.fatigue_per_hour.get(skill),
            self.fatigue_cap,
            elapsed_ms,
        );
        let work_ms = to_ms(f64::from(units) * speed * fatigue * base);
        let interrupted = rng.random_bool(self.interruption_probability);
        let pause_ms = if interrupted {
            to_ms(self.pause.sample(rng))
        } else {
            0
        };
        SegmentDraw {
            work_ms,
            pause_ms,
            interrupted,
        }
    }

    /// Draws the idle time before the next segment, milliseconds.
    pub fn draw_gap_ms(&self, rng: &mut impl Rng) -> i64 {
        self.gap_min_ms + to_ms(self.gap_extra.sample(rng))
    }
}

/// Index into [`Subtask::ALL`]: the enum's discriminants follow that order (checked by a test).
fn subtask_index(subtask: Subtask) -> usize {
    subtask as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn subtask_index_follows_all() {
        for (i, s) in Subtask::ALL.iter().enumerate() {
            assert_eq!(subtask_index(*s), i);
        }
    }

    #[test]
    fn fatigue_grows_linearly_then_caps() {
        assert_eq!(fatigue_factor(0.02, 1.15, 0), 1.0);
        assert!((fatigue_factor(0.02, 1.15, 3_600_000) - 1.02).abs() < 1e-12);
        assert_eq!(fatigue_factor(0.1, 1.15, 10 * 3_600_000), 1.15);
        assert_eq!(fatigue_factor(0.1, 1.15, -5), 1.0);
    }

    #[test]
    fn segment_scales_with_units_and_speed() {
        let mut cfg = SynthConfig::default();
        cfg.interruptions.probability = 0.0;
        let model = CampaignModel::new(&cfg).unwrap();
        let draw = |units, speed| {
            let mut rng = ChaCha8Rng::seed_from_u64(9);
            model.draw_segment(
                Skill::Journeyman,
                speed,
                Subtask::TieMiddle,
                units,
                0,
                &mut rng,
            )
        };
        let one = draw(1, 1.0).work_ms as f64;
        assert!((draw(10, 1.0).work_ms as f64 / one - 10.0).abs() < 0.01);
        assert!((draw(10, 2.0).work_ms as f64 / one - 20.0).abs() < 0.01);
        assert!(!draw(1, 1.0).interrupted);
    }

    #[test]
    fn certain_interruption_adds_a_pause() {
        let mut cfg = SynthConfig::default();
        cfg.interruptions.probability = 1.0;
        let model = CampaignModel::new(&cfg).unwrap();
        let d = model.draw_segment(
            Skill::Expert,
            1.0,
            Subtask::TieEdge,
            3,
            0,
            &mut ChaCha8Rng::seed_from_u64(1),
        );
        assert!(d.interrupted && d.pause_ms > 0 && d.total_ms() == d.work_ms + d.pause_ms);
    }
}
