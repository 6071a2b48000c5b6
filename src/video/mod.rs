//! Videos: the manifest `hrc probe` writes (fps, frame count, duration per file) and the
//! frame-to-time conversion that frame-based annotations need.
//!
//! Probing footage with OpenCV (issue #6) is not built yet; reading a manifest is, so
//! frame-based annotations can already be aligned with a hand-written or probed manifest.

mod manifest;

pub use manifest::{basename, read_manifest, Error, VideoInfo, VideoManifest};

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
