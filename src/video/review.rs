//! Contact sheets: for each annotated segment, the frame at its start and at its end, with
//! who, what and when drawn on them, so a person can check a video's annotations in a minute.
//!
//! Frames are fetched in time order, decoding forward across short gaps and seeking across long
//! ones. A segment whose frame does not decode (it lies past the end of the footage, say) gets a
//! grey tile that says so rather than disappearing from the sheet.

use std::path::{Path, PathBuf};

use opencv::core::{self, Mat, Point, Rect, Scalar, Size, Vector};
use opencv::prelude::*;
use opencv::{imgcodecs, imgproc};

use super::capture;
use super::error::{CvContext, Error};

/// Width of one thumbnail, in pixels.
pub const THUMB_WIDTH: i32 = 256;
/// Segments per row of a sheet.
pub const SEGMENTS_PER_ROW: usize = 3;
/// Segments per sheet; more make further pages.
pub const SEGMENTS_PER_PAGE: usize = 24;
/// Decode forward rather than seek when the next wanted frame is at most this far ahead.
const MAX_FORWARD: i64 = 64;
const GAP: i32 = 6;
const CAPTION_H: i32 = 22;

/// One segment to show.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// The caption above the pair (worker, subtask, record).
    pub caption: String,
    /// Start, microseconds.
    pub start_us: i64,
    /// End, microseconds.
    pub end_us: i64,
}

/// Writes the contact sheets of one video into `out_dir` as `<stem>.png` (or `<stem>-pN.png`
/// when more than one page); returns the files written.
pub fn contact_sheets(
    video_path: &Path,
    marks: &[Mark],
    out_dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, Error> {
    let mut video = capture::open(video_path)?;
    let header = video.header.clone();
    if header.fps <= 0.0 || header.width == 0 || header.height == 0 {
        return Err(Error::Video {
            path: video_path.to_path_buf(),
            why: "the container gives no frame rate or size".into(),
        });
    }
    let thumb = Size::new(
        THUMB_WIDTH,
        ((header.height as f64) * THUMB_WIDTH as f64 / header.width as f64).round() as i32,
    );
    let to_frame = |us: i64| ((us.max(0) as f64) * header.fps / 1e6).round() as i64;
    // (frame wanted, mark index, 0 start / 1 end)
    let mut wanted: Vec<(i64, usize, usize)> = Vec::with_capacity(marks.len() * 2);
    for (i, m) in marks.iter().enumerate() {
        let (a, b) = (to_frame(m.start_us), to_frame(m.end_us));
        wanted.push((a, i, 0));
        wanted.push(((b - 1).max(a), i, 1));
    }
    wanted.sort_unstable();
    let mut tiles: Vec<[Option<Mat>; 2]> = vec![[None, None]; marks.len()];
    let (mut frame, mut current) = (Mat::default(), -1i64);
    let mut last: Option<(i64, Mat)> = None;
    for (target, i, which) in wanted {
        let image = match &last {
            Some((f, img)) if *f == target => Some(img.clone()),
            _ => {
                if target <= current || target - current > MAX_FORWARD {
                    video.seek(video_path, target)?;
                    current = target - 1;
                }
                let mut ok = true;
                while current < target && ok {
                    ok = video.grab();
                    current += 1;
                }
                if ok && video.retrieve(video_path, &mut frame)? && !frame.empty() {
                    let mut small = Mat::default();
                    imgproc::resize(&frame, &mut small, thumb, 0.0, 0.0, imgproc::INTER_AREA)
                        .cv(video_path, "shrinking a frame")?;
                    last = Some((target, small.clone()));
                    Some(small)
                } else {
                    None
                }
            }
        };
        let when = if which == 0 { "start" } else { "end" };
        let t = if which == 0 {
            marks[i].start_us
        } else {
            marks[i].end_us
        };
        let label = format!("{when} {:.2} s (frame {target})", t as f64 / 1e6);
        let tile = match image {
            Some(img) => img,
            None => Mat::new_size_with_default(thumb, core::CV_8UC3, Scalar::all(90.0))
                .cv(video_path, "drawing")?,
        };
        let mut tile = tile;
        if tiles[i][which].is_none() {
            draw_label(&mut tile, &label, video_path)?;
            if last.as_ref().is_none_or(|(f, _)| *f != target) {
                draw_centered(&mut tile, "no frame decodes here", video_path)?;
            }
            tiles[i][which] = Some(tile);
        }
    }
    let mut written = Vec::new();
    let pages = marks.len().div_ceil(SEGMENTS_PER_PAGE).max(1);
    std::fs::create_dir_all(out_dir).map_err(|source| Error::Write {
        path: out_dir.to_path_buf(),
        source,
    })?;
    for page in 0..pages {
        let range = page * SEGMENTS_PER_PAGE..((page + 1) * SEGMENTS_PER_PAGE).min(marks.len());
        let sheet = compose(&marks[range.clone()], &tiles[range], thumb, video_path)?;
        let name = if pages == 1 {
            format!("{stem}.png")
        } else {
            format!("{stem}-p{}.png", page + 1)
        };
        let path = out_dir.join(name);
        let ok = imgcodecs::imwrite(&path, &sheet, &Vector::new()).cv(&path, "writing PNG")?;
        if !ok {
            return Err(Error::Write {
                path,
                source: std::io::Error::other("OpenCV could not write the PNG"),
            });
        }
        written.push(path);
    }
    Ok(written)
}

fn compose(
    marks: &[Mark],
    tiles: &[[Option<Mat>; 2]],
    thumb: Size,
    path: &Path,
) -> Result<Mat, Error> {
    let cell_w = 2 * thumb.width + GAP;
    let cell_h = CAPTION_H + thumb.height;
    let cols = SEGMENTS_PER_ROW.min(marks.len().max(1)) as i32;
    let rows = marks.len().div_ceil(SEGMENTS_PER_ROW).max(1) as i32;
    let size = Size::new(GAP + cols * (cell_w + GAP), GAP + rows * (cell_h + GAP));
    let mut sheet =
        Mat::new_size_with_default(size, core::CV_8UC3, Scalar::all(32.0)).cv(path, "drawing")?;
    for (k, (mark, pair)) in marks.iter().zip(tiles).enumerate() {
        let (col, row) = ((k % SEGMENTS_PER_ROW) as i32, (k / SEGMENTS_PER_ROW) as i32);
        let (x, y) = (GAP + col * (cell_w + GAP), GAP + row * (cell_h + GAP));
        text(
            &mut sheet,
            &mark.caption,
            Point::new(x + 2, y + 16),
            0.45,
            path,
        )?;
        for (j, tile) in pair.iter().enumerate() {
            let Some(tile) = tile else { continue };
            let rect = Rect::new(
                x + j as i32 * (thumb.width + GAP),
                y + CAPTION_H,
                thumb.width,
                thumb.height,
            );
            let mut dst = Mat::roi_mut(&mut sheet, rect).cv(path, "placing a thumbnail")?;
            tile.copy_to(&mut dst).cv(path, "placing a thumbnail")?;
        }
    }
    Ok(sheet)
}

fn text(img: &mut Mat, s: &str, at: Point, scale: f64, path: &Path) -> Result<(), Error> {
    imgproc::put_text(
        img,
        s,
        at,
        imgproc::FONT_HERSHEY_SIMPLEX,
        scale,
        Scalar::new(240.0, 240.0, 240.0, 0.0),
        1,
        imgproc::LINE_AA,
        false,
    )
    .cv(path, "drawing text")
}

/// A label on a dark band along the bottom of a thumbnail.
fn draw_label(tile: &mut Mat, s: &str, path: &Path) -> Result<(), Error> {
    let (w, h) = (tile.cols(), tile.rows());
    imgproc::rectangle(
        tile,
        Rect::new(0, h - 18, w, 18),
        Scalar::all(0.0),
        -1,
        imgproc::LINE_8,
        0,
    )
    .cv(path, "drawing")?;
    text(tile, s, Point::new(4, h - 5), 0.4, path)
}

fn draw_centered(tile: &mut Mat, s: &str, path: &Path) -> Result<(), Error> {
    let h = tile.rows();
    text(tile, s, Point::new(8, h / 2), 0.5, path)
}
