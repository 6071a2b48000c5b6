//! Opening footage with OpenCV's FFmpeg backend, quietly.
//!
//! OpenCV tries every backend it has when asked for `CAP_ANY` and logs each failure to stderr
//! (GStreamer, image sequences); for a file that is not a video that is a screenful of noise
//! before hrc can say so in one line. So hrc asks for FFmpeg only and silences OpenCV's log and
//! FFmpeg's (unless the user set `OPENCV_FFMPEG_DEBUG` to see it).

use std::path::Path;
use std::sync::Once;

use opencv::core::{self, Mat};
use opencv::prelude::*;
use opencv::videoio::{self, VideoCapture};

use super::error::{CvContext, Error};

/// What the container says about a video, read right after opening it.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Frames per second (0 when the container does not say).
    pub fps: f64,
    /// Frame count the container claims (0 or less when it does not say).
    pub frame_count: i64,
    /// Frame size in pixels.
    pub width: u32,
    /// Frame size in pixels.
    pub height: u32,
    /// The codec's four-character code, as text.
    pub fourcc: String,
}

/// An opened video, read frame by frame.
pub struct Video {
    capture: VideoCapture,
    /// What the container says.
    pub header: Header,
}

fn silence_opencv() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // OpenCV reads these when it first loads FFmpeg, which is after this point; -8 is
        // AV_LOG_QUIET. Set before any video is opened, while only the caller's thread reads
        // the environment.
        if std::env::var_os("OPENCV_FFMPEG_DEBUG").is_none() {
            std::env::set_var("OPENCV_FFMPEG_DEBUG", "1");
            std::env::set_var("OPENCV_FFMPEG_LOGLEVEL", "-8");
        }
        let _ = core::set_log_level(core::LogLevel::LOG_LEVEL_SILENT);
    });
}

/// Opens a video, or says in words why OpenCV cannot.
pub fn open(path: &Path) -> Result<Video, Error> {
    silence_opencv();
    let unreadable = |why: String| Error::Video {
        path: path.to_path_buf(),
        why,
    };
    let name = path
        .to_str()
        .ok_or_else(|| unreadable("the path is not valid UTF-8, which OpenCV needs".into()))?;
    let capture = VideoCapture::from_file(name, videoio::CAP_FFMPEG)
        .map_err(|e| unreadable(format!("OpenCV could not open it: {}", e.message)))?;
    if !capture.is_opened().unwrap_or(false) {
        return Err(unreadable(
            "not a video OpenCV's FFmpeg backend can decode".into(),
        ));
    }
    let prop = |id: i32| capture.get(id).cv(path, "reading a property");
    let header = Header {
        fps: finite_or_zero(prop(videoio::CAP_PROP_FPS)?),
        frame_count: finite_or_zero(prop(videoio::CAP_PROP_FRAME_COUNT)?).round() as i64,
        width: finite_or_zero(prop(videoio::CAP_PROP_FRAME_WIDTH)?).max(0.0) as u32,
        height: finite_or_zero(prop(videoio::CAP_PROP_FRAME_HEIGHT)?).max(0.0) as u32,
        fourcc: fourcc_text(finite_or_zero(prop(videoio::CAP_PROP_FOURCC)?)),
    };
    Ok(Video { capture, header })
}

fn finite_or_zero(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// The four characters of a fourcc code, or its hex when they are not printable.
pub fn fourcc_text(code: f64) -> String {
    let code = code as i64 as u32;
    let bytes = code.to_le_bytes();
    if code != 0 && bytes.iter().all(|b| b.is_ascii_graphic() || *b == b' ') {
        String::from_utf8_lossy(&bytes).trim_end().to_string()
    } else {
        format!("0x{code:08x}")
    }
}

impl Video {
    /// Decodes the next frame without converting it to BGR; false at the end of the stream.
    pub fn grab(&mut self) -> bool {
        self.capture.grab().unwrap_or(false)
    }

    /// The BGR image of the frame last grabbed.
    pub fn retrieve(&mut self, path: &Path, frame: &mut Mat) -> Result<bool, Error> {
        self.capture
            .retrieve(frame, 0)
            .cv(path, "converting a frame")
    }

    /// Decodes and converts the next frame; false at the end of the stream.
    pub fn read(&mut self, path: &Path, frame: &mut Mat) -> Result<bool, Error> {
        Ok(self.grab() && self.retrieve(path, frame)? && !frame.empty())
    }

    /// The presentation time of the frame last grabbed, in milliseconds (None if unknown).
    pub fn position_ms(&self) -> Option<f64> {
        self.capture
            .get(videoio::CAP_PROP_POS_MSEC)
            .ok()
            .filter(|v| v.is_finite() && *v >= 0.0)
    }

    /// Moves to a 0-based frame index, so the next grab returns that frame.
    pub fn seek(&mut self, path: &Path, frame: i64) -> Result<(), Error> {
        self.capture
            .set(videoio::CAP_PROP_POS_FRAMES, frame as f64)
            .cv(path, "seeking")
            .map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourcc_codes_read_as_text() {
        assert_eq!(fourcc_text(1_196_444_237.0), "MJPG");
        assert_eq!(fourcc_text(0.0), "0x00000000");
        assert_eq!(fourcc_text(1.0), "0x00000001");
    }
}
