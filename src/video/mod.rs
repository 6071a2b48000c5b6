//! Footage: `hrc probe` (what each video file is, measured by decoding it, into `manifest.csv`),
//! the frame-to-time conversion frame-based annotations need, activity profiles and the
//! boundaries they suggest (`hrc suggest`), and contact sheets for checking annotations
//! (`hrc review`). OpenCV (videoio, imgproc, imgcodecs) does the decoding and drawing.
//!
//! The durations stage reads the manifest; the verbs that check annotations against footage
//! take plain [`suggest::Annotated`] and [`review::Mark`] values, so nothing here depends on
//! the duration table.

pub mod activity;
pub mod capture;
mod error;
mod manifest;
pub mod probe;
pub mod review;
pub mod suggest;

pub use error::Error;
pub use manifest::{
    basename, parse_manifest, read_manifest, write_manifest, Probe, Status, VideoInfo,
    VideoManifest, MANIFEST_COLUMNS,
};

/// Microseconds at a 0-based frame index for a constant frame rate, rounded to the nearest.
pub fn frame_to_micros(frame: i64, fps: f64) -> Option<i64> {
    if !(fps.is_finite() && fps > 0.0) {
        return None;
    }
    let us = (frame as f64) * 1_000_000.0 / fps;
    us.is_finite().then(|| us.round() as i64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_convert_exactly_at_common_rates() {
        assert_eq!(frame_to_micros(25, 25.0), Some(1_000_000));
        assert_eq!(frame_to_micros(1, 30000.0 / 1001.0), Some(33_367));
        assert_eq!(frame_to_micros(30, 0.0), None);
        assert_eq!(frame_to_micros(30, f64::NAN), None);
    }
}
