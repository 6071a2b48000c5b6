//! `SynthConfig`: every knob of the synthetic campaign, its calibrated default, and its validation.
//!
//! Defaults come from `calibration/rebar-durations.md`; each field names the row it uses.
//! Flags there: **P** published, **D** derived, **E** the calibrator's estimate.
//! Parsing is strict (`deny_unknown_fields`); a missing top-level field takes its default.
//! The per-group duration table is replaced a whole subtask at a time: an entry given in a config
//! must list all three skills with both parameters.

use serde::{Deserialize, Serialize};

use super::SynthError;
use crate::domain::{Skill, Subtask};

/// Configuration of a synthetic observation campaign; `Default` is the shipped campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SynthConfig {
    /// Seed of every random stream. Default `2026`.
    pub seed: u64,
    /// Number of workers per skill level. Default 2 apprentices, 3 journeymen, 2 experts
    /// (ids `W01..W07` in that order).
    pub workers: WorkerCounts,
    /// Sessions (videos) recorded per worker. Default `16`, so that even the one-segment-per-session
    /// subtasks (main bars, distribution bars) have 2 × 16 = 32 ≥ 30 segments in the smallest skill group.
    pub sessions_per_worker: u32,
    /// Mesh sizes a session draws from, uniformly, as `[main bars, distribution bars]`; each at least 3.
    /// Default the paper's range, 5×5 (Figure 2) to 15×15 (Figure 5), odd sizes only.
    pub mesh_sizes: Vec<[u32; 2]>,
    /// Bar spacing in metres. Default `0.2` (calibration §7 reference job: 150–300 mm spacing).
    pub bar_spacing_m: f64,
    /// Largest distance between chairs on a support line, metres. Default `0.9`
    /// (calibration §5, "Chairs / supports spacing": chairs < 36 in (0.9 m) apart, P).
    pub chair_spacing_m: f64,
    /// Bars carried per transport trip, inclusive range. Default `[1, 4]`
    /// (calibration §7.1, "Transport bars": 1–4 bars per trip).
    pub bars_per_trip: [u32; 2],
    /// Per-unit duration model of each (subtask, skill) group. Default from calibration §7.1.
    pub unit_durations: UnitDurations,
    /// σ of the natural log of each worker's speed factor (lognormal with median 1). Default `0.15`
    /// (E: calibration §2 gives skill-level multipliers with ranges, e.g. expert 0.7–0.9 around 0.8,
    /// i.e. about ±12% within a level; 0.15 puts 80% of workers within ±18%).
    pub speed_sigma_log: f64,
    /// Within-session fatigue drift.
    pub fatigue: FatigueConfig,
    /// Occasional interruptions inside a segment.
    pub interruptions: InterruptionConfig,
    /// Idle time between segments and before the first one.
    pub gaps: GapConfig,
    /// Annotation noise.
    pub annotation: AnnotationConfig,
    /// Simulated sessions per skill level in the Monte Carlo that computes the truth quantiles; every
    /// group gets at least this many per-unit draws (the one-per-session groups exactly this many, the
    /// tying and transport groups 2–16 times more). Default `200_000`: the Monte Carlo error of a
    /// quantile is then well under 1% (σ_log ≤ 0.65, q05: √(0.05 · 0.95 / n) / φ(1.645) · σ ≈ 0.4%), and
    /// the record takes about 2.5 s of CPU (three threads) in a release build.
    pub truth_draws: u32,
}

impl Default for SynthConfig {
    fn default() -> Self {
        SynthConfig {
            seed: 2026,
            workers: WorkerCounts::default(),
            sessions_per_worker: 16,
            mesh_sizes: vec![[5, 5], [7, 7], [9, 9], [11, 11], [13, 13], [15, 15]],
            bar_spacing_m: 0.2,
            chair_spacing_m: 0.9,
            bars_per_trip: [1, 4],
            unit_durations: UnitDurations::default(),
            speed_sigma_log: DEFAULT_SPEED_SIGMA,
            fatigue: FatigueConfig::default(),
            interruptions: InterruptionConfig::default(),
            gaps: GapConfig::default(),
            annotation: AnnotationConfig::default(),
            truth_draws: 200_000,
        }
    }
}

/// Default σ of the worker speed factor; the default group spreads are reduced by it (see
/// [`UnitDuration::from_calibration_row`]).
const DEFAULT_SPEED_SIGMA: f64 = 0.15;

/// Number of workers per skill level.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorkerCounts {
    /// Apprentices. Default `2`.
    pub apprentice: u32,
    /// Journeymen. Default `3`.
    pub journeyman: u32,
    /// Experts. Default `2`.
    pub expert: u32,
}

impl Default for WorkerCounts {
    fn default() -> Self {
        WorkerCounts {
            apprentice: 2,
            journeyman: 3,
            expert: 2,
        }
    }
}

impl WorkerCounts {
    /// The count for one skill level.
    pub fn get(&self, skill: Skill) -> u32 {
        match skill {
            Skill::Apprentice => self.apprentice,
            Skill::Journeyman => self.journeyman,
            Skill::Expert => self.expert,
        }
    }
}

/// One value per skill level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerSkill<T> {
    /// Value for apprentices.
    pub apprentice: T,
    /// Value for journeymen.
    pub journeyman: T,
    /// Value for experts.
    pub expert: T,
}

impl<T: Copy> PerSkill<T> {
    /// The value for one skill level.
    pub fn get(&self, skill: Skill) -> T {
        match skill {
            Skill::Apprentice => self.apprentice,
            Skill::Journeyman => self.journeyman,
            Skill::Expert => self.expert,
        }
    }
}

/// Lognormal per-unit duration of one (subtask, skill) group, before worker speed, fatigue and
/// interruptions: `ln(seconds per unit) ~ Normal(ln median_s, sigma_log²)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitDuration {
    /// Median seconds per unit.
    pub median_s: f64,
    /// σ of the natural log of seconds per unit, within one worker.
    pub sigma_log: f64,
}

/// The z-score of the 90th percentile of a standard normal.
const Z90: f64 = 1.281_551_565_545;

/// Smallest within-worker σ the calibration rows are reduced to (E: even the tightest §7.1 rows keep
/// a few percent of unit-to-unit variation).
const MIN_SIGMA_LOG: f64 = 0.10;

impl UnitDuration {
    /// Turns a calibration row (median with a 10th–90th percentile range, calibration §7 "Typical is a
    /// median to use; the range is a plausible 10th–90th percentile") into a lognormal.
    ///
    /// The row's range describes all workers of the level, so the worker speed spread is taken out:
    /// σ = √(max(σ_row² − σ_speed², 0.10²)) with σ_row = ln(p90 / p10) / (2 · z₀.₉). Fatigue and
    /// interruptions widen the generated data a little beyond the row; `truth.json` reports the result.
    pub fn from_calibration_row(median_s: f64, p10_s: f64, p90_s: f64, speed_sigma: f64) -> Self {
        let row_sigma = (p90_s / p10_s).ln() / (2.0 * Z90);
        let within =
            (row_sigma * row_sigma - speed_sigma * speed_sigma).max(MIN_SIGMA_LOG * MIN_SIGMA_LOG);
        UnitDuration {
            median_s,
            sigma_log: within.sqrt(),
        }
    }
}

/// Per-unit duration models of all eight subtasks; default from calibration §7.1 (human workers).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UnitDurations {
    /// T1 per chair. §7.1 "Place support/chair/spacer block": 15 s (10–25), 8 s (5–15), 6 s (4–10), E.
    pub place_supports: PerSkill<UnitDuration>,
    /// T2 per bar. §7.1 "Transport bars stock → workface": 40 s (25–80), 25 s (12–60), 18 s (10–40), E.
    pub transport_rebar: PerSkill<UnitDuration>,
    /// T3 per mark. §7.1 "Mark spacing": 8 s (5–12), 5 s (3–8), 4 s (2–6), E.
    pub mark_rebar: PerSkill<UnitDuration>,
    /// T4 per bar. §7.1 "Place main bar": 90 s (60–150), 60 s (30–120), 40 s (25–70), D/E.
    pub place_main_bars: PerSkill<UnitDuration>,
    /// T5 per bar. §7.1 "Place distribution bar": 70 s (45–120), 45 s (25–90), 30 s (20–60), E.
    pub place_distribution_bars: PerSkill<UnitDuration>,
    /// T6 per intersection. §7.1 "Tie corner intersection, saddle": 50 s (35–80), 30 s (20–45),
    /// 18 s (12–30), E.
    pub tie_corner: PerSkill<UnitDuration>,
    /// T7 per intersection. §7.1 "Tie edge intersection, pliers": 35 s (25–50), 22 s (16–35),
    /// 12 s (8–18), E.
    pub tie_edge: PerSkill<UnitDuration>,
    /// T8 per intersection. §7.1 "Tie middle intersection, pliers, snap tie": apprentice 25–35 s all-in
    /// (median 30 s; the row gives no 10–90 range, so the journeyman row's relative range ×0.78–×1.33 is
    /// used: 23–40 s, D), journeyman 18 s (14–24) P/D, expert 8–12 s (median 10 s, 8–12 as the range) D.
    pub tie_middle: PerSkill<UnitDuration>,
}

/// Calibration §7.1 rows as (median, p10, p90) seconds for apprentice, journeyman, expert, in
/// [`Subtask::ALL`] order. See the field docs of [`UnitDurations`] for each row's name and flag.
const CALIBRATION_ROWS: [[(f64, f64, f64); 3]; 8] = [
    [(15.0, 10.0, 25.0), (8.0, 5.0, 15.0), (6.0, 4.0, 10.0)],
    [(40.0, 25.0, 80.0), (25.0, 12.0, 60.0), (18.0, 10.0, 40.0)],
    [(8.0, 5.0, 12.0), (5.0, 3.0, 8.0), (4.0, 2.0, 6.0)],
    [(90.0, 60.0, 150.0), (60.0, 30.0, 120.0), (40.0, 25.0, 70.0)],
    [(70.0, 45.0, 120.0), (45.0, 25.0, 90.0), (30.0, 20.0, 60.0)],
    [(50.0, 35.0, 80.0), (30.0, 20.0, 45.0), (18.0, 12.0, 30.0)],
    [(35.0, 25.0, 50.0), (22.0, 16.0, 35.0), (12.0, 8.0, 18.0)],
    [(30.0, 23.0, 40.0), (18.0, 14.0, 24.0), (10.0, 8.0, 12.0)],
];

fn row(index: usize) -> PerSkill<UnitDuration> {
    let [a, j, e] = CALIBRATION_ROWS[index];
    // σ is rounded to three decimals so the defaults read well in `truth.json` and parse back to the
    // same f64 (serde_json reads short decimals exactly), keeping a re-run from that file identical.
    let make = |(m, lo, hi): (f64, f64, f64)| {
        let u = UnitDuration::from_calibration_row(m, lo, hi, DEFAULT_SPEED_SIGMA);
        UnitDuration {
            sigma_log: (u.sigma_log * 1000.0).round() / 1000.0,
            ..u
        }
    };
    PerSkill {
        apprentice: make(a),
        journeyman: make(j),
        expert: make(e),
    }
}

impl Default for UnitDurations {
    fn default() -> Self {
        UnitDurations {
            place_supports: row(0),
            transport_rebar: row(1),
            mark_rebar: row(2),
            place_main_bars: row(3),
            place_distribution_bars: row(4),
            tie_corner: row(5),
            tie_edge: row(6),
            tie_middle: row(7),
        }
    }
}

impl UnitDurations {
    /// The model of one subtask's three skill levels.
    pub fn get(&self, subtask: Subtask) -> &PerSkill<UnitDuration> {
        match subtask {
            Subtask::PlaceSupports => &self.place_supports,
            Subtask::TransportRebar => &self.transport_rebar,
            Subtask::MarkRebar => &self.mark_rebar,
            Subtask::PlaceMainBars => &self.place_main_bars,
            Subtask::PlaceDistributionBars => &self.place_distribution_bars,
            Subtask::TieCorner => &self.tie_corner,
            Subtask::TieEdge => &self.tie_edge,
            Subtask::TieMiddle => &self.tie_middle,
        }
    }
}

/// Fatigue: per-unit times are multiplied by `min(1 + per_hour · hours since the session started, cap)`.
///
/// Each session is one trade-examination video, started rested; its pauses are short (see
/// [`InterruptionConfig`]), so none resets fatigue (calibration §2 resets only after a 15–30 min break).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FatigueConfig {
    /// Multiplicative slowdown per hour worked. Default 0.0375 / 0.02 / 0.015 per hour: the §7.1 row
    /// "Fatigue multiplier, end of 4-h block" (1.15 / 1.08 / 1.06, E) spread over 4 h; the journeyman
    /// and expert slopes bracket §2's suggested 0.015 per hour for pliers tying (E).
    pub per_hour: PerSkill<f64>,
    /// Largest multiplier. Default `1.15` (§2: "capped at 1.15").
    pub cap: f64,
}

impl Default for FatigueConfig {
    fn default() -> Self {
        FatigueConfig {
            per_hour: PerSkill {
                apprentice: 0.0375,
                journeyman: 0.02,
                expert: 0.015,
            },
            cap: 1.15,
        }
    }
}

/// Interruptions: with `probability` per segment, a pause (lognormal) is added inside the segment;
/// the annotator does not split the segment, and the truth record flags it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InterruptionConfig {
    /// Chance that a segment contains a pause. Default `0.05` (E: an examination leaves little idle
    /// time inside a subtask; the §7.1 "Effective time share" row, 0.75 P (Ameh 2013), counts whole-shift
    /// idle time, most of which falls between segments here).
    pub probability: f64,
    /// Median pause, seconds. Default `45.0` (E: fetching wire, a word with the examiner).
    pub pause_median_s: f64,
    /// σ of the natural log of the pause. Default `0.6` (E).
    pub pause_sigma_log: f64,
}

impl Default for InterruptionConfig {
    fn default() -> Self {
        InterruptionConfig {
            probability: 0.05,
            pause_median_s: 45.0,
            pause_sigma_log: 0.6,
        }
    }
}

/// Idle time between consecutive segments of a session: `min_ms` plus a lognormal extra.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GapConfig {
    /// Shortest gap, milliseconds; must exceed the largest annotation error of two boundaries so that
    /// annotated segments never overlap. Default `1000`.
    pub min_ms: i64,
    /// Median of the extra gap, seconds. Default `3.0` (E: putting one tool down, picking up the next).
    pub extra_median_s: f64,
    /// σ of the natural log of the extra gap. Default `0.8` (E).
    pub extra_sigma_log: f64,
    /// Video time before the first segment, milliseconds, drawn uniformly from this inclusive range.
    /// Default `[2000, 20000]` (E: the camera starts before the examination does).
    pub lead_in_ms: [i64; 2],
}

impl Default for GapConfig {
    fn default() -> Self {
        GapConfig {
            min_ms: 1000,
            extra_median_s: 3.0,
            extra_sigma_log: 0.8,
            lead_in_ms: [2000, 20_000],
        }
    }
}

/// Annotation noise: boundaries snap to video frames, then move by a whole number of frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AnnotationConfig {
    /// Video frame rate. Default `25`.
    pub fps: u32,
    /// Largest boundary error, in frames, drawn uniformly from `-jitter_frames..=jitter_frames`.
    /// Default `2` (80 ms at 25 fps).
    pub jitter_frames: u32,
}

impl Default for AnnotationConfig {
    fn default() -> Self {
        AnnotationConfig {
            fps: 25,
            jitter_frames: 2,
        }
    }
}

impl AnnotationConfig {
    /// Milliseconds of `frames` frames, rounded up.
    pub(crate) fn frames_ms(&self, frames: u32) -> i64 {
        (i64::from(frames) * 1000 + i64::from(self.fps) - 1) / i64::from(self.fps)
    }
}

fn positive(key: &str, value: f64) -> Result<(), SynthError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SynthError::config(
            key,
            format!("expected a positive finite number, found {value}"),
        ))
    }
}

fn non_negative(key: &str, value: f64) -> Result<(), SynthError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SynthError::config(
            key,
            format!("expected a finite number >= 0, found {value}"),
        ))
    }
}

fn at_least(key: &str, value: u64, min: u64) -> Result<(), SynthError> {
    if value >= min {
        Ok(())
    } else {
        Err(SynthError::config(
            key,
            format!("expected at least {min}, found {value}"),
        ))
    }
}

impl SynthConfig {
    /// Checks every value; the error names the first offending key.
    pub fn validate(&self) -> Result<(), SynthError> {
        self.validate_counts()?;
        self.validate_mesh()?;
        self.validate_durations()?;
        self.validate_noise()
    }

    fn validate_counts(&self) -> Result<(), SynthError> {
        let w = &self.workers;
        let total = u64::from(w.apprentice) + u64::from(w.journeyman) + u64::from(w.expert);
        at_least("workers", total, 1)?;
        // Worker ids are two digits (`W01`..`W99`) so that files sort in id order.
        if total > 99 {
            return Err(SynthError::config(
                "workers",
                format!("expected at most 99 workers in all, found {total}"),
            ));
        }
        at_least("sessions_per_worker", self.sessions_per_worker.into(), 1)?;
        if self.sessions_per_worker > 99 {
            return Err(SynthError::config(
                "sessions_per_worker",
                format!("expected at most 99, found {}", self.sessions_per_worker),
            ));
        }
        at_least("truth_draws", self.truth_draws.into(), 1)?;
        if self.truth_draws > 10_000_000 {
            return Err(SynthError::config(
                "truth_draws",
                format!("expected at most 10000000, found {}", self.truth_draws),
            ));
        }
        Ok(())
    }

    fn validate_mesh(&self) -> Result<(), SynthError> {
        if self.mesh_sizes.is_empty() {
            return Err(SynthError::config(
                "mesh_sizes",
                "expected at least one [main, distribution] size",
            ));
        }
        for (i, [main, dist]) in self.mesh_sizes.iter().enumerate() {
            // A mesh needs at least one middle intersection: (main − 2) × (dist − 2) ≥ 1.
            at_least(&format!("mesh_sizes[{i}][0]"), (*main).into(), 3)?;
            at_least(&format!("mesh_sizes[{i}][1]"), (*dist).into(), 3)?;
            if *main > 1000 || *dist > 1000 {
                return Err(SynthError::config(
                    format!("mesh_sizes[{i}]"),
                    "expected at most 1000 bars a side",
                ));
            }
        }
        positive("bar_spacing_m", self.bar_spacing_m)?;
        positive("chair_spacing_m", self.chair_spacing_m)?;
        let [lo, hi] = self.bars_per_trip;
        at_least("bars_per_trip[0]", lo.into(), 1)?;
        if hi < lo {
            return Err(SynthError::config(
                "bars_per_trip[1]",
                format!("expected at least {lo} (the minimum), found {hi}"),
            ));
        }
        Ok(())
    }

    fn validate_durations(&self) -> Result<(), SynthError> {
        for subtask in Subtask::ALL {
            let group = self.unit_durations.get(subtask);
            for skill in Skill::ALL {
                let key = format!("unit_durations.{}.{}", subtask.id(), skill.id());
                let model = group.get(skill);
                positive(&format!("{key}.median_s"), model.median_s)?;
                positive(&format!("{key}.sigma_log"), model.sigma_log)?;
            }
        }
        non_negative("speed_sigma_log", self.speed_sigma_log)?;
        for skill in Skill::ALL {
            non_negative(
                &format!("fatigue.per_hour.{}", skill.id()),
                self.fatigue.per_hour.get(skill),
            )?;
        }
        if !(self.fatigue.cap.is_finite() && self.fatigue.cap >= 1.0) {
            return Err(SynthError::config(
                "fatigue.cap",
                format!("expected a number >= 1, found {}", self.fatigue.cap),
            ));
        }
        Ok(())
    }

    fn validate_noise(&self) -> Result<(), SynthError> {
        let p = self.interruptions.probability;
        if !(0.0..=1.0).contains(&p) {
            return Err(SynthError::config(
                "interruptions.probability",
                format!("expected 0..=1, found {p}"),
            ));
        }
        positive(
            "interruptions.pause_median_s",
            self.interruptions.pause_median_s,
        )?;
        positive(
            "interruptions.pause_sigma_log",
            self.interruptions.pause_sigma_log,
        )?;
        positive("gaps.extra_median_s", self.gaps.extra_median_s)?;
        positive("gaps.extra_sigma_log", self.gaps.extra_sigma_log)?;
        let [lo, hi] = self.gaps.lead_in_ms;
        if lo < 0 || hi < lo {
            return Err(SynthError::config(
                "gaps.lead_in_ms",
                format!("expected 0 <= min <= max, found [{lo}, {hi}]"),
            ));
        }
        at_least("annotation.fps", self.annotation.fps.into(), 1)?;
        // Each boundary moves by at most half a frame (snapping) plus the jitter; two boundaries plus
        // one frame of room must fit in the shortest gap, or neighbouring segments could overlap.
        let margin = self
            .annotation
            .frames_ms(2 * self.annotation.jitter_frames + 2);
        if self.gaps.min_ms <= margin {
            return Err(SynthError::config(
                "gaps.min_ms",
                format!(
                    "expected more than {margin} ms ((2 x annotation.jitter_frames + 2) frames), found {}",
                    self.gaps.min_ms
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A change that makes the default config invalid.
    type Mutation = fn(&mut SynthConfig);

    fn key_of(cfg: &SynthConfig) -> String {
        cfg.validate().unwrap_err().key().unwrap().to_string()
    }

    #[test]
    fn default_is_valid_and_round_trips() {
        let cfg = SynthConfig::default();
        cfg.validate().unwrap();
        let json = serde_json::to_string(&cfg).unwrap();
        let back: SynthConfig = serde_json::from_str(&json).unwrap();
        assert_eq!(back, cfg);
    }

    #[test]
    fn partial_config_takes_defaults_and_unknown_keys_fail() {
        let cfg: SynthConfig =
            serde_json::from_str(r#"{"seed": 7, "workers": {"expert": 5}}"#).unwrap();
        assert_eq!(cfg.seed, 7);
        assert_eq!(cfg.workers.expert, 5);
        assert_eq!(cfg.workers.apprentice, 2);
        assert!(serde_json::from_str::<SynthConfig>(r#"{"sed": 7}"#).is_err());
        assert!(serde_json::from_str::<SynthConfig>(r#"{"gaps": {"min": 7}}"#).is_err());
    }

    #[test]
    fn calibration_row_keeps_the_median_and_removes_speed_spread() {
        let u = UnitDuration::from_calibration_row(18.0, 14.0, 24.0, 0.15);
        assert_eq!(u.median_s, 18.0);
        let row = (24.0f64 / 14.0).ln() / (2.0 * Z90);
        assert!((u.sigma_log.powi(2) + 0.15f64.powi(2) - row * row).abs() < 1e-12);
        assert_eq!(
            UnitDuration::from_calibration_row(10.0, 9.9, 10.1, 0.15).sigma_log,
            MIN_SIGMA_LOG
        );
    }

    #[test]
    fn bad_values_name_their_key() {
        let cases: Vec<(Mutation, &str)> = vec![
            (
                |c| {
                    c.workers = WorkerCounts {
                        apprentice: 0,
                        journeyman: 0,
                        expert: 0,
                    }
                },
                "workers",
            ),
            (|c| c.sessions_per_worker = 0, "sessions_per_worker"),
            (|c| c.truth_draws = 0, "truth_draws"),
            (|c| c.mesh_sizes.clear(), "mesh_sizes"),
            (|c| c.mesh_sizes[1] = [2, 5], "mesh_sizes[1][0]"),
            (|c| c.bar_spacing_m = 0.0, "bar_spacing_m"),
            (|c| c.bars_per_trip = [3, 2], "bars_per_trip[1]"),
            (
                |c| c.unit_durations.tie_edge.expert.sigma_log = -1.0,
                "unit_durations.tie_edge.expert.sigma_log",
            ),
            (
                |c| c.unit_durations.mark_rebar.apprentice.median_s = f64::NAN,
                "unit_durations.mark_rebar.apprentice.median_s",
            ),
            (|c| c.speed_sigma_log = -0.1, "speed_sigma_log"),
            (
                |c| c.fatigue.per_hour.journeyman = -0.1,
                "fatigue.per_hour.journeyman",
            ),
            (|c| c.fatigue.cap = 0.9, "fatigue.cap"),
            (
                |c| c.interruptions.probability = 1.5,
                "interruptions.probability",
            ),
            (|c| c.gaps.lead_in_ms = [5, 1], "gaps.lead_in_ms"),
            (|c| c.annotation.fps = 0, "annotation.fps"),
            (|c| c.annotation.jitter_frames = 20, "gaps.min_ms"),
        ];
        for (mutate, key) in cases {
            let mut cfg = SynthConfig::default();
            mutate(&mut cfg);
            assert_eq!(key_of(&cfg), key);
        }
    }
}
