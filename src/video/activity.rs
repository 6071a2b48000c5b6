//! The activity profile of a video and the active/idle intervals it implies.
//!
//! Each frame is cropped to the region of interest, shrunk to a small grey image and blurred,
//! so sensor and compression noise fall below the per-pixel threshold; the profile value of
//! frame `i` is the share of pixels whose grey level changed by more than that threshold since
//! frame `i - 1`. A centred moving average smooths it, and two thresholds with hysteresis cut it
//! into intervals: activity starts above `high` and lasts until the profile drops below `low`,
//! so flicker around one threshold does not split an interval.

use std::path::Path;

use opencv::core::{self, Mat, Rect, Size};
use opencv::imgproc;
use opencv::prelude::*;

use super::capture;
use super::error::{CvContext, Error};

/// How the profile is measured and cut.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ActivitySettings {
    /// Width of the grey image the difference is taken on, in pixels.
    pub width: u32,
    /// Grey-level change (0–255) above which a pixel counts as changed.
    pub pixel_threshold: f64,
    /// Frames in the centred moving average (odd).
    pub smooth_frames: usize,
    /// Share of changed pixels above which activity starts.
    pub high: f64,
    /// Share of changed pixels below which activity ends.
    pub low: f64,
    /// Active intervals shorter than this are dropped, in seconds.
    pub min_active_s: f64,
    /// Idle gaps shorter than this are closed, in seconds.
    pub min_idle_s: f64,
}

impl Default for ActivitySettings {
    fn default() -> Self {
        ActivitySettings {
            width: 160,
            pixel_threshold: 25.0,
            smooth_frames: 5,
            high: 0.003,
            low: 0.0015,
            min_active_s: 0.5,
            min_idle_s: 0.5,
        }
    }
}

impl ActivitySettings {
    /// Rejects settings that cannot work, naming the setting.
    pub fn check(&self) -> Result<(), Error> {
        let bad = |what: String| Err(Error::Setting(what));
        if !(16..=4096).contains(&self.width) {
            return bad(format!(
                "width must be 16..=4096 pixels, found {}",
                self.width
            ));
        }
        if self.smooth_frames == 0 || self.smooth_frames % 2 == 0 {
            return bad(format!(
                "smoothing must be an odd number of frames, found {}",
                self.smooth_frames
            ));
        }
        if !(0.0 < self.low && self.low <= self.high && self.high < 1.0) {
            return bad(format!(
                "thresholds must satisfy 0 < low <= high < 1, found low {} and high {}",
                self.low, self.high
            ));
        }
        if !(self.min_active_s >= 0.0 && self.min_idle_s >= 0.0) {
            return bad("minimum interval lengths must be non-negative seconds".into());
        }
        Ok(())
    }
}

/// A rectangle of the frame, in the video's own pixels.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Roi {
    /// Left edge.
    pub x: u32,
    /// Top edge.
    pub y: u32,
    /// Width.
    pub w: u32,
    /// Height.
    pub h: u32,
}

impl std::str::FromStr for Roi {
    type Err = String;

    fn from_str(s: &str) -> Result<Roi, String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let nums: Option<Vec<u32>> = parts.iter().map(|p| p.parse().ok()).collect();
        match nums.as_deref() {
            Some(&[x, y, w, h]) if w > 0 && h > 0 => Ok(Roi { x, y, w, h }),
            _ => Err(format!(
                "expected x,y,w,h in pixels with w and h above 0 (e.g. 0,0,320,180), found `{s}`"
            )),
        }
    }
}

/// The activity of every frame of one video.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Frames per second of the video.
    pub fps: f64,
    /// Share of changed pixels per frame (frame 0 has none to compare with: 0).
    pub raw: Vec<f32>,
    /// The centred moving average of `raw`.
    pub smoothed: Vec<f32>,
}

/// A run of frames, `start_frame..end_frame` (end exclusive).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Interval {
    /// First frame.
    pub start_frame: u64,
    /// One past the last frame.
    pub end_frame: u64,
}

/// Measures the activity profile of a video; `on_frame` is called after each frame.
pub fn profile(
    path: &Path,
    roi: Option<Roi>,
    settings: &ActivitySettings,
    on_frame: &mut dyn FnMut(u64),
) -> Result<Profile, Error> {
    settings.check()?;
    let mut video = capture::open(path)?;
    let header = video.header.clone();
    if header.fps <= 0.0 {
        return Err(Error::Video {
            path: path.to_path_buf(),
            why: "the container gives no frame rate, so frames cannot be placed in time".into(),
        });
    }
    let rect = match roi {
        None => Rect::new(0, 0, header.width as i32, header.height as i32),
        Some(r) => {
            if u64::from(r.x) + u64::from(r.w) > u64::from(header.width)
                || u64::from(r.y) + u64::from(r.h) > u64::from(header.height)
            {
                return Err(Error::Setting(format!(
                    "--roi {},{},{},{} reaches outside the {}x{} frame of {}",
                    r.x,
                    r.y,
                    r.w,
                    r.h,
                    header.width,
                    header.height,
                    path.display()
                )));
            }
            Rect::new(r.x as i32, r.y as i32, r.w as i32, r.h as i32)
        }
    };
    let small_w = settings.width.min(rect.width.max(1) as u32).max(1) as i32;
    let small_h = ((rect.height as f64) * (small_w as f64) / (rect.width.max(1) as f64))
        .round()
        .max(1.0) as i32;
    let size = Size::new(small_w, small_h);
    let pixels = f64::from(small_w * small_h);

    let (mut frame, mut small, mut grey) = (Mat::default(), Mat::default(), Mat::default());
    let (mut blurred, mut previous, mut diff, mut changed) = (
        Mat::default(),
        Mat::default(),
        Mat::default(),
        Mat::default(),
    );
    // The container's frame count is only a hint (a damaged header may say anything): the
    // capacity follows it up to about an hour at 60 fps, and the vector grows past that.
    let mut raw = Vec::with_capacity(header.frame_count.clamp(0, 1 << 18) as usize);
    while video.read(path, &mut frame)? {
        let cropped = Mat::roi(&frame, rect).cv(path, "cropping to the region of interest")?;
        imgproc::resize(&cropped, &mut small, size, 0.0, 0.0, imgproc::INTER_AREA)
            .cv(path, "shrinking a frame")?;
        imgproc::cvt_color_def(&small, &mut grey, imgproc::COLOR_BGR2GRAY)
            .cv(path, "converting to grey")?;
        imgproc::gaussian_blur(
            &grey,
            &mut blurred,
            Size::new(5, 5),
            0.0,
            0.0,
            core::BORDER_DEFAULT,
        )
        .cv(path, "blurring")?;
        let value = if previous.empty() {
            0.0
        } else {
            core::absdiff(&blurred, &previous, &mut diff).cv(path, "differencing")?;
            imgproc::threshold(
                &diff,
                &mut changed,
                settings.pixel_threshold,
                255.0,
                imgproc::THRESH_BINARY,
            )
            .cv(path, "thresholding")?;
            f64::from(core::count_non_zero(&changed).cv(path, "counting")?) / pixels
        };
        raw.push(value as f32);
        std::mem::swap(&mut previous, &mut blurred);
        on_frame(raw.len() as u64);
    }
    if raw.is_empty() {
        return Err(Error::Video {
            path: path.to_path_buf(),
            why: "no frame decodes".into(),
        });
    }
    let smoothed = moving_average(&raw, settings.smooth_frames);
    Ok(Profile {
        fps: header.fps,
        raw,
        smoothed,
    })
}

/// Centred moving average over `window` (odd) values, the window shrinking at the ends.
pub fn moving_average(values: &[f32], window: usize) -> Vec<f32> {
    let half = window / 2;
    let mut prefix = Vec::with_capacity(values.len() + 1);
    prefix.push(0.0f64);
    for v in values {
        prefix.push(prefix[prefix.len() - 1] + f64::from(*v));
    }
    (0..values.len())
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(values.len()));
            ((prefix[hi] - prefix[lo]) / (hi - lo) as f64) as f32
        })
        .collect()
}

/// The active intervals of a profile: hysteresis on the smoothed values, then idle gaps
/// shorter than `min_idle_s` closed and active runs shorter than `min_active_s` dropped.
///
/// A value at frame `i` is the change from frame `i - 1`, so a run of active values
/// `p..=q` makes frames `p - 1..=q` active.
pub fn active_intervals(profile: &Profile, settings: &ActivitySettings) -> Vec<Interval> {
    let raw = &profile.raw;
    let half = settings.smooth_frames / 2;
    // Smoothing moves a strong edge up to `half` frames early or late; the raw values within
    // that reach place it exactly.
    let refine_start = |p: usize| {
        (p.saturating_sub(half)..=(p + half).min(raw.len() - 1))
            .find(|&j| f64::from(raw[j]) > settings.high)
            .unwrap_or(p)
    };
    let refine_end = |i: usize| {
        let last = i.saturating_sub(1);
        (last.saturating_sub(half)..=(last + half).min(raw.len() - 1))
            .rev()
            .find(|&j| f64::from(raw[j]) > settings.low)
            .map_or(i, |j| j + 1)
    };
    let mut runs: Vec<Interval> = Vec::new();
    let mut start: Option<usize> = None;
    let close = |p: usize, i: usize, runs: &mut Vec<Interval>| {
        let (p, i) = (refine_start(p), refine_end(i));
        runs.push(Interval {
            start_frame: p.saturating_sub(1) as u64,
            end_frame: i.max(p + 1) as u64,
        });
    };
    for (i, &v) in profile.smoothed.iter().enumerate() {
        let v = f64::from(v);
        match start {
            None if v > settings.high => start = Some(i),
            Some(p) if v < settings.low => {
                close(p, i, &mut runs);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(p) = start {
        close(p, profile.smoothed.len(), &mut runs);
    }
    let frames = |s: f64| (s * profile.fps).round() as u64;
    let mut merged: Vec<Interval> = Vec::with_capacity(runs.len());
    for run in runs {
        match merged.last_mut() {
            Some(last)
                if run.start_frame.saturating_sub(last.end_frame) < frames(settings.min_idle_s) =>
            {
                last.end_frame = run.end_frame;
            }
            _ => merged.push(run),
        }
    }
    merged.retain(|r| r.end_frame - r.start_frame >= frames(settings.min_active_s).max(1));
    merged
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile_of(raw: Vec<f32>, settings: &ActivitySettings) -> Profile {
        Profile {
            fps: 10.0,
            smoothed: moving_average(&raw, settings.smooth_frames),
            raw,
        }
    }

    #[test]
    fn a_step_of_activity_gives_one_interval_at_its_edges() {
        let s = ActivitySettings::default();
        // Frames 20..=40 change from their predecessor: frames 19..=40 move.
        let raw: Vec<f32> = (0..80)
            .map(|i| if (20..=40).contains(&i) { 0.02 } else { 0.0 })
            .collect();
        let got = active_intervals(&profile_of(raw, &s), &s);
        assert_eq!(got.len(), 1, "{got:?}");
        assert!(got[0].start_frame.abs_diff(19) <= 2, "{got:?}");
        assert!(got[0].end_frame.abs_diff(41) <= 2, "{got:?}");
    }

    #[test]
    fn strong_edges_are_placed_exactly_despite_smoothing() {
        let s = ActivitySettings::default();
        let raw: Vec<f32> = (0..80)
            .map(|i| if (20..=40).contains(&i) { 0.5 } else { 0.0 })
            .collect();
        let got = active_intervals(&profile_of(raw, &s), &s);
        assert_eq!(
            got,
            vec![Interval {
                start_frame: 19,
                end_frame: 41
            }]
        );
    }

    #[test]
    fn flicker_between_the_thresholds_does_not_split_an_interval() {
        let s = ActivitySettings {
            smooth_frames: 1,
            min_idle_s: 0.0,
            min_active_s: 0.0,
            ..ActivitySettings::default()
        };
        let mut raw = vec![0.0f32; 10];
        raw.extend([0.01, 0.002, 0.01, 0.002, 0.01]);
        raw.extend(vec![0.0; 10]);
        let got = active_intervals(&profile_of(raw, &s), &s);
        assert_eq!(
            got,
            vec![Interval {
                start_frame: 9,
                end_frame: 15
            }]
        );
    }

    #[test]
    fn short_gaps_close_and_short_bursts_drop() {
        let s = ActivitySettings {
            min_active_s: 1.0,             // 10 frames at 10 fps
            ..ActivitySettings::default()  // gaps under 0.5 s = 5 frames close
        };
        let mut raw = vec![0.0f32; 10];
        raw.extend(vec![0.05; 20]);
        raw.extend(vec![0.0; 3]); // closed
        raw.extend(vec![0.05; 20]);
        raw.extend(vec![0.0; 30]);
        raw.extend(vec![0.05; 1]); // a one-frame burst: dropped
        raw.extend(vec![0.0; 30]);
        let got = active_intervals(&profile_of(raw, &s), &s);
        assert_eq!(got.len(), 1, "{got:?}");
    }

    #[test]
    fn roi_text_parses_or_says_what_it_wants() {
        assert_eq!(
            "1, 2,30,40".parse::<Roi>(),
            Ok(Roi {
                x: 1,
                y: 2,
                w: 30,
                h: 40
            })
        );
        assert!("1,2,0,4".parse::<Roi>().unwrap_err().contains("x,y,w,h"));
        assert!("a,b".parse::<Roi>().is_err());
    }

    #[test]
    fn settings_are_checked() {
        let s = ActivitySettings {
            smooth_frames: 4,
            ..ActivitySettings::default()
        };
        assert!(s.check().unwrap_err().to_string().contains("odd"));
        let s = ActivitySettings {
            low: 0.5,
            high: 0.1,
            ..ActivitySettings::default()
        };
        assert!(s.check().unwrap_err().to_string().contains("low"));
    }
}
