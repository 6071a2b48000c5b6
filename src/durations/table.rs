//! The duration table and QA tables as polars DataFrames, written to and read from Parquet.
//!
//! **Invariant:** polars types stay inside `durations` (and `report`); other stages get plain
//! Rust values from [`read_samples`] and [`read_spans`].

use std::path::Path;

use polars::prelude::*;

use super::segment::{QaRow, Segment};
use super::Error;
use crate::domain::{Skill, Subtask};

/// Column order of `segments.parquet`.
pub const SEGMENT_COLUMNS: &[&str] = &[
    "video",
    "worker",
    "skill",
    "subtask",
    "label",
    "start_s",
    "end_s",
    "duration_s",
    "units",
    "duration_per_unit_s",
    "elapsed_in_session_s",
    "source_file",
    "source_record",
    "start_us",
    "end_us",
    "start_frame",
    "end_frame",
];

/// Rows per Parquet row group of `segments.parquet`, and per piece of the frame built at once.
pub const ROW_GROUP: usize = 1 << 18;

/// The duration table as a DataFrame (columns [`SEGMENT_COLUMNS`]).
///
/// Built in pieces of [`ROW_GROUP`] rows in parallel, each piece in one pass over its segments
/// (a pass per column read the whole table 17 times); the pieces stay separate chunks, which the
/// writer takes as row groups without copying.
pub fn segments_frame(segments: &[Segment]) -> Result<DataFrame, Error> {
    frame_in_pieces(segments, ROW_GROUP)
}

/// [`segments_frame`] in pieces of `rows` rows.
fn frame_in_pieces(segments: &[Segment], rows: usize) -> Result<DataFrame, Error> {
    use rayon::prelude::*;
    let pieces = segments
        .par_chunks(rows.max(1))
        .map(segments_piece)
        .collect::<Result<Vec<DataFrame>, Error>>()?;
    let mut pieces = pieces.into_iter();
    let Some(mut frame) = pieces.next() else {
        return segments_piece(&[]);
    };
    for piece in pieces {
        frame
            .vstack_mut_owned(piece)
            .map_err(|e| Error::Table(e.to_string()))?;
    }
    Ok(frame)
}

/// One piece of [`segments_frame`].
fn segments_piece(segments: &[Segment]) -> Result<DataFrame, Error> {
    let n = segments.len();
    let text = |name: &str| StringChunkedBuilder::new(name.into(), n);
    let (mut video, mut worker, mut skill, mut subtask, mut label) = (
        text("video"),
        text("worker"),
        text("skill"),
        text("subtask"),
        text("label"),
    );
    let (mut file, mut record) = (text("source_file"), text("source_record"));
    let real = || Vec::<f64>::with_capacity(n);
    let (mut start_s, mut end_s, mut duration_s) = (real(), real(), real());
    let (mut units, mut per_unit, mut elapsed) = (real(), real(), real());
    let int = || Vec::<i64>::with_capacity(n);
    let (mut start_us, mut end_us) = (int(), int());
    let frame = || Vec::<Option<i64>>::with_capacity(n);
    let (mut start_frame, mut end_frame) = (frame(), frame());
    for s in segments {
        video.append_value(&*s.video);
        worker.append_value(&*s.worker);
        skill.append_value(s.skill.id());
        subtask.append_value(s.subtask.id());
        label.append_value(&*s.label);
        start_s.push(s.start_s());
        end_s.push(s.end_s());
        duration_s.push(s.duration_s());
        units.push(s.units);
        per_unit.push(s.duration_per_unit_s());
        elapsed.push(s.elapsed_in_session_s);
        file.append_value(&*s.source_file);
        record.append_value(&*s.source_record);
        start_us.push(s.start_us);
        end_us.push(s.end_us);
        start_frame.push(s.start_frame);
        end_frame.push(s.end_frame);
    }
    let text = |b: StringChunkedBuilder| b.finish().into_column();
    let columns = vec![
        text(video),
        text(worker),
        text(skill),
        text(subtask),
        text(label),
        Column::new("start_s".into(), start_s),
        Column::new("end_s".into(), end_s),
        Column::new("duration_s".into(), duration_s),
        Column::new("units".into(), units),
        Column::new("duration_per_unit_s".into(), per_unit),
        Column::new("elapsed_in_session_s".into(), elapsed),
        text(file),
        text(record),
        Column::new("start_us".into(), start_us),
        Column::new("end_us".into(), end_us),
        Column::new("start_frame".into(), start_frame),
        Column::new("end_frame".into(), end_frame),
    ];
    DataFrame::new(n, columns).map_err(|e| Error::Table(e.to_string()))
}

/// A QA table (`rejected.parquet`, `warnings.parquet`): source_file, source_record, reason, message, raw.
pub fn qa_frame(rows: &[QaRow]) -> Result<DataFrame, Error> {
    let col = |name: &str, f: &dyn Fn(&QaRow) -> &str| {
        Column::new(name.into(), rows.iter().map(f).collect::<Vec<&str>>())
    };
    let columns = vec![
        col("source_file", &|r| &r.source_file),
        col("source_record", &|r| &r.source_record),
        col("reason", &|r| &r.reason),
        col("message", &|r| &r.message),
        col("raw", &|r| &r.raw),
    ];
    DataFrame::new(rows.len(), columns).map_err(|e| Error::Table(e.to_string()))
}

/// Writes a DataFrame to a Parquet file, LZ4-compressed.
///
/// polars compresses pages on the one thread that writes the file, so the codec's speed is
/// wall time: for a million segments LZ4 wrote the table in 0.64-0.86 s against 0.82-1.11 s
/// for zstd level 1 (and more at polars' default level 3), for a file 22% larger than
/// zstd-1's (38.5 MB vs 31.5 MB). Every Parquet reader reads LZ4_RAW.
pub fn write_parquet(df: &mut DataFrame, path: &Path) -> Result<(), Error> {
    let file = std::fs::File::create(path).map_err(|source| Error::Write {
        path: path.to_path_buf(),
        source,
    })?;
    ParquetWriter::new(file)
        .with_compression(ParquetCompression::Lz4Raw)
        .with_row_group_size(Some(ROW_GROUP))
        .finish(df)
        .map_err(|e| Error::Table(format!("writing {}: {e}", path.display())))?;
    Ok(())
}

/// Reads a Parquet file.
pub fn read_parquet(path: &Path) -> Result<DataFrame, Error> {
    let file = std::fs::File::open(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    ParquetReader::new(file)
        .finish()
        .map_err(|e| Error::Table(format!("reading {}: {e}", path.display())))
}

/// A column of plain values, for stages that write Parquet without touching polars.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Floating-point values.
    F64(Vec<f64>),
    /// Floating-point values, some missing.
    OptF64(Vec<Option<f64>>),
    /// Unsigned integers.
    U64(Vec<u64>),
    /// Text.
    Str(Vec<String>),
}

impl Values {
    fn into_column(self, name: &str) -> Column {
        match self {
            Values::F64(v) => Column::new(name.into(), v),
            Values::OptF64(v) => Column::new(name.into(), v),
            Values::U64(v) => Column::new(name.into(), v),
            Values::Str(v) => Column::new(name.into(), v),
        }
    }

    fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::OptF64(v) => v.len(),
            Values::U64(v) => v.len(),
            Values::Str(v) => v.len(),
        }
    }
}

/// Writes named columns of equal length to a Parquet file.
pub fn write_columns(path: &Path, columns: Vec<(&str, Values)>) -> Result<(), Error> {
    let height = columns.first().map_or(0, |(_, v)| v.len());
    let cols = columns.into_iter().map(|(n, v)| v.into_column(n)).collect();
    let mut df = DataFrame::new(height, cols).map_err(|e| Error::Table(e.to_string()))?;
    write_parquet(&mut df, path)
}

/// One observation for fitting: what was done, by what skill, how long per unit, and when.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// The subtask.
    pub subtask: Subtask,
    /// The worker's skill.
    pub skill: Skill,
    /// The worker.
    pub worker: String,
    /// Seconds per unit.
    pub duration_per_unit_s: f64,
    /// Seconds since the worker's first segment of the session.
    pub elapsed_in_session_s: f64,
}

/// Reads the observations of a `segments.parquet` for fitting, checking every value.
pub fn read_samples(path: &Path) -> Result<Vec<Sample>, Error> {
    let df = read_parquet(path)?;
    let bad = |what: String| Error::Table(format!("{}: {what}", path.display()));
    let strs = |name: &str| -> Result<Vec<Option<String>>, Error> {
        let c = df.column(name).map_err(|e| bad(e.to_string()))?;
        let ca = c.str().map_err(|e| bad(format!("column {name}: {e}")))?;
        Ok((0..ca.len())
            .map(|i| ca.get(i).map(str::to_string))
            .collect())
    };
    let floats = |name: &str| -> Result<Vec<Option<f64>>, Error> {
        let c = df.column(name).map_err(|e| bad(e.to_string()))?;
        let ca = c.f64().map_err(|e| bad(format!("column {name}: {e}")))?;
        Ok((0..ca.len()).map(|i| ca.get(i)).collect())
    };
    let (subtasks, skills, workers) = (strs("subtask")?, strs("skill")?, strs("worker")?);
    let (per_unit, elapsed) = (
        floats("duration_per_unit_s")?,
        floats("elapsed_in_session_s")?,
    );
    let mut out = Vec::with_capacity(df.height());
    for i in 0..df.height() {
        let row = i + 1;
        let subtask = subtasks[i].as_deref().and_then(Subtask::parse);
        let skill = skills[i].as_deref().and_then(Skill::parse);
        let (Some(subtask), Some(skill)) = (subtask, skill) else {
            return Err(bad(format!(
                "row {row}: expected a known subtask and skill, found {:?} / {:?}",
                subtasks[i], skills[i]
            )));
        };
        let (Some(d), Some(e)) = (per_unit[i], elapsed[i]) else {
            return Err(bad(format!(
                "row {row}: a missing duration or elapsed time"
            )));
        };
        out.push(Sample {
            subtask,
            skill,
            worker: workers[i].clone().unwrap_or_default(),
            duration_per_unit_s: d,
            elapsed_in_session_s: e,
        });
    }
    Ok(out)
}

/// One accepted segment as the video verbs need it: where it is in which video.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// Video basename.
    pub video: String,
    /// Worker id.
    pub worker: String,
    /// Subtask id (e.g. `tie_edge`).
    pub subtask: String,
    /// The label as annotated.
    pub label: String,
    /// Start, exact microseconds.
    pub start_us: i64,
    /// End, exact microseconds.
    pub end_us: i64,
    /// The annotation file.
    pub source_file: String,
    /// The record in it.
    pub source_record: String,
}

/// Reads where every segment of a `segments.parquet` lies, checking every value.
pub fn read_spans(path: &Path) -> Result<Vec<Span>, Error> {
    let df = read_parquet(path)?;
    let bad = |what: String| Error::Table(format!("{}: {what}", path.display()));
    let strs = |name: &str| -> Result<Vec<String>, Error> {
        let c = df.column(name).map_err(|e| bad(e.to_string()))?;
        let ca = c.str().map_err(|e| bad(format!("column {name}: {e}")))?;
        (0..ca.len())
            .map(|i| {
                ca.get(i)
                    .map(str::to_string)
                    .ok_or_else(|| bad(format!("row {}: {name} is missing", i + 1)))
            })
            .collect()
    };
    let ints = |name: &str| -> Result<Vec<i64>, Error> {
        let c = df.column(name).map_err(|e| bad(e.to_string()))?;
        let ca = c.i64().map_err(|e| bad(format!("column {name}: {e}")))?;
        (0..ca.len())
            .map(|i| {
                ca.get(i)
                    .ok_or_else(|| bad(format!("row {}: {name} is missing", i + 1)))
            })
            .collect()
    };
    let (video, worker, subtask, label) = (
        strs("video")?,
        strs("worker")?,
        strs("subtask")?,
        strs("label")?,
    );
    let (file, record) = (strs("source_file")?, strs("source_record")?);
    let (start, end) = (ints("start_us")?, ints("end_us")?);
    Ok((0..df.height())
        .map(|i| Span {
            video: video[i].clone(),
            worker: worker[i].clone(),
            subtask: subtask[i].clone(),
            label: label[i].clone(),
            start_us: start[i],
            end_us: end[i],
            source_file: file[i].clone(),
            source_record: record[i].clone(),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(i: i64) -> Segment {
        Segment {
            video: "v.mp4".into(),
            worker: "W1".into(),
            skill: Skill::Expert,
            subtask: Subtask::TieEdge,
            label: "tie edge".into(),
            start_us: i * 10_000_000,
            end_us: i * 10_000_000 + 4_500_000,
            start_frame: None,
            end_frame: Some(i),
            units: 3.0,
            elapsed_in_session_s: i as f64 * 10.0,
            source_file: "a.csv".into(),
            source_record: compact_str::format_compact!("line {}", i + 2),
        }
    }

    #[test]
    fn spans_read_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("segments.parquet");
        let segments: Vec<Segment> = (0..3).map(seg).collect();
        write_parquet(&mut segments_frame(&segments).unwrap(), &path).unwrap();
        let spans = read_spans(&path).unwrap();
        assert_eq!(spans.len(), 3);
        assert_eq!(spans[2].start_us, 20_000_000);
        assert_eq!(spans[2].end_us, 24_500_000);
        assert_eq!(spans[2].subtask, "tie_edge");
        assert_eq!(spans[1].source_record, "line 3");
    }

    #[test]
    fn a_frame_built_in_pieces_equals_one_built_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let segments: Vec<_> = (0..7).map(seg).collect();
        let whole = frame_in_pieces(&segments, 100).unwrap();
        let mut pieces = frame_in_pieces(&segments, 3).unwrap();
        assert_eq!(pieces.first_col_n_chunks(), 3);
        assert!(pieces.equals_missing(&whole));
        let path = dir.path().join("s.parquet");
        write_parquet(&mut pieces, &path).unwrap();
        assert!(read_parquet(&path).unwrap().equals_missing(&whole));
        assert_eq!(frame_in_pieces(&[], 3).unwrap().height(), 0);
    }

    #[test]
    fn segments_round_trip_through_parquet() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("segments.parquet");
        let segments: Vec<_> = (0..5).map(seg).collect();
        let mut df = segments_frame(&segments).unwrap();
        assert_eq!(df.get_column_names(), SEGMENT_COLUMNS);
        write_parquet(&mut df, &path).unwrap();
        let back = read_samples(&path).unwrap();
        assert_eq!(back.len(), 5);
        assert_eq!(back[2].duration_per_unit_s, 1.5);
        assert_eq!(back[2].elapsed_in_session_s, 20.0);
        assert_eq!(back[2].subtask, Subtask::TieEdge);
        let df = read_parquet(&path).unwrap();
        assert_eq!(
            df.column("end_frame").unwrap().i64().unwrap().get(3),
            Some(3)
        );
        assert_eq!(df.column("start_frame").unwrap().null_count(), 5);
    }

    #[test]
    fn an_empty_table_writes() {
        let dir = tempfile::tempdir().unwrap();
        let mut df = qa_frame(&[]).unwrap();
        write_parquet(&mut df, &dir.path().join("r.parquet")).unwrap();
        assert_eq!(
            read_parquet(&dir.path().join("r.parquet"))
                .unwrap()
                .height(),
            0
        );
    }
}
