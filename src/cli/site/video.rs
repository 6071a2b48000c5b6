//! `hrc probe`, `hrc review`, `hrc suggest`: the footage verbs.
//!
//! They run in a second program, `hrc-video`, installed beside `hrc`: only it links OpenCV's
//! video and image modules, whose 240 shared libraries (FFmpeg, GStreamer, GDAL, ...) took
//! 0.2 s to load at every start. (`hrc` still loads `libopencv_core` and its 14 dependencies,
//! for the opencv crate's C++ glue that the linker keeps: the loader's mapping of them is about
//! a tenth of a 6.7 ms start in a profile.) `hrc` hands these commands to it with the same
//! arguments ([`delegate`]).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use crate::artifacts::Store;
use crate::cli::output::Printer;
use crate::pipeline::footage::{self, Reviewed, SuggestRequest, Suggested};
use crate::video::activity::{ActivitySettings, Roi};
use crate::video::suggest::CheckSettings;
use crate::video::{probe, Probe, Status};

/// Name of the program that runs the footage commands.
pub const FOOTAGE_PROGRAM: &str = "hrc-video";

/// Runs this command line in `hrc-video` beside the running program, which it replaces
/// (on Unix), so its output and exit code are this command's.
pub fn delegate() -> anyhow::Result<()> {
    let me = std::env::current_exe().context("finding the running hrc program")?;
    let helper = me.with_file_name(format!("{FOOTAGE_PROGRAM}{}", std::env::consts::EXE_SUFFIX));
    if !helper.is_file() {
        anyhow::bail!(
            "the footage commands run in `{FOOTAGE_PROGRAM}`, which is not beside hrc ({} is missing); \
             build both programs with `cargo build --bins` or install them with `cargo install --path .`",
            helper.display()
        );
    }
    let mut command = std::process::Command::new(&helper);
    command.args(std::env::args_os().skip(1));
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        let e = command.exec();
        Err(e).with_context(|| format!("starting {}", helper.display()))
    }
    #[cfg(not(unix))]
    {
        let status = command
            .status()
            .with_context(|| format!("starting {}", helper.display()))?;
        std::process::exit(status.code().unwrap_or(1));
    }
}

/// Runs a footage command: the dispatch of `hrc-video`.
pub fn run(cli: crate::cli::Cli) -> anyhow::Result<()> {
    let printer = Printer::new(cli.json, cli.quiet);
    let store = Store::new(&cli.models);
    match cli.command {
        crate::cli::Command::Probe(args) => probe(&printer, &args),
        crate::cli::Command::Review(args) => review(&printer, &store, &args),
        crate::cli::Command::Suggest(args) => suggest(&printer, &store, &args),
        _ => anyhow::bail!(
            "{FOOTAGE_PROGRAM} runs only the footage commands (probe, review, suggest); run hrc for the others"
        ),
    }
}

/// Flags of `hrc probe`.
#[derive(Debug, Args)]
pub struct ProbeArgs {
    /// The footage folder; `manifest.csv` is written into it.
    #[arg(default_value = "raw")]
    pub dir: PathBuf,
}

/// Flags of `hrc review`.
#[derive(Debug, Args)]
pub struct ReviewArgs {
    /// The durations version whose segments to show (id, prefix or `latest`).
    #[arg(long, default_value = "latest")]
    pub durations: String,
    /// Only this video (basename).
    #[arg(long)]
    pub video: Option<String>,
    /// The footage folder.
    #[arg(long, default_value = "raw")]
    pub raw: PathBuf,
    /// Where the sheets go: `<out>/<durations id>/<video>.png`.
    #[arg(long, default_value = "reviews")]
    pub out: PathBuf,
}

/// Flags of `hrc suggest`.
#[derive(Debug, Args)]
pub struct SuggestArgs {
    /// The video to profile.
    pub video: PathBuf,
    /// Only this rectangle of the frame, in the video's pixels: x,y,w,h.
    #[arg(long)]
    pub roi: Option<Roi>,
    /// Check this durations version's segments of the video against the profile.
    #[arg(long)]
    pub durations: Option<String>,
    /// The proposals file (native CSV); default `suggestions/<video stem>.csv`. With
    /// --durations, the flags go beside it as `<stem>.flags.csv`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the per-frame profile (frame, time_s, raw, smoothed) as CSV here.
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
    /// Replace output files that exist (they may hold someone's labels).
    #[arg(long)]
    pub force: bool,
    /// Share of changed pixels above which activity starts.
    #[arg(long, default_value_t = ActivitySettings::default().high)]
    pub high: f64,
    /// Share of changed pixels below which activity ends.
    #[arg(long, default_value_t = ActivitySettings::default().low)]
    pub low: f64,
    /// Grey-level change (0-255) that counts a pixel as changed.
    #[arg(long, default_value_t = ActivitySettings::default().pixel_threshold)]
    pub pixel_threshold: f64,
    /// Frames in the moving average (odd).
    #[arg(long, default_value_t = ActivitySettings::default().smooth_frames)]
    pub smooth: usize,
    /// Drop active intervals shorter than this (seconds).
    #[arg(long, default_value_t = ActivitySettings::default().min_active_s)]
    pub min_active_s: f64,
    /// Close idle gaps shorter than this (seconds).
    #[arg(long, default_value_t = ActivitySettings::default().min_idle_s)]
    pub min_idle_s: f64,
    /// Flag a segment holding an idle run at least this long (seconds).
    #[arg(long, default_value_t = CheckSettings::default().max_idle_s)]
    pub max_idle_s: f64,
    /// Flag a segment with less than this share of active frames.
    #[arg(long, default_value_t = CheckSettings::default().min_active_share)]
    pub min_active_share: f64,
}

/// `hrc probe DIR`.
pub fn probe(printer: &Printer, args: &ProbeArgs) -> anyhow::Result<()> {
    let probes = probe::probe_folder(&args.dir, printer.progress())?;
    printer.result("probe", &probes, &render_probes(&args.dir, &probes))
}

fn render_probes(dir: &std::path::Path, probes: &[Probe]) -> String {
    let mut out = format!(
        "probed {} files; wrote {}\n",
        probes.len(),
        dir.join(probe::MANIFEST_FILE).display()
    );
    let opt = |v: Option<String>| v.unwrap_or_else(|| "-".into());
    for p in probes {
        let _ = writeln!(
            out,
            "  {:<32} {:>7} fps {:>8} frames {:>9} s  {:>9}  {:<6} constant fps: {}",
            p.file,
            opt(p.fps.map(|v| format!("{v:.3}"))),
            opt(p.frame_count.map(|v| v.to_string())),
            opt(p.duration_s.map(|v| format!("{v:.2}"))),
            opt(p.width.zip(p.height).map(|(w, h)| format!("{w}x{h}"))),
            opt(p.fourcc.clone()),
            opt(p.constant_fps.map(|v| v.to_string())),
        );
        if p.status != Status::Ok {
            let _ = writeln!(out, "    {}: {}", p.file, p.status);
        }
    }
    out
}

/// `hrc review --durations ID`.
pub fn review(printer: &Printer, store: &Store, args: &ReviewArgs) -> anyhow::Result<()> {
    let reviewed = footage::review(
        store,
        &args.durations,
        &args.raw,
        args.video.as_deref(),
        &args.out,
        printer.progress(),
    )?;
    let data = serde_json::json!({
        "durations": reviewed.durations,
        "sheets": reviewed.sheets,
        "raw": args.raw,
    });
    printer.result("review", &data, &render_review(&reviewed, &args.raw))
}

fn render_review(r: &Reviewed, raw: &std::path::Path) -> String {
    let mut out = format!("contact sheets of durations/{}\n", r.durations);
    for s in &r.sheets {
        match s.files.as_slice() {
            [] => {
                let _ = writeln!(
                    out,
                    "  {}: {} segments, no such video under {}: no sheet",
                    s.video,
                    s.segments,
                    raw.display()
                );
            }
            files => {
                for f in files {
                    let _ = writeln!(
                        out,
                        "  {}: {} segments -> {}",
                        s.video,
                        s.segments,
                        f.display()
                    );
                }
            }
        }
    }
    out
}

/// `hrc suggest VIDEO`.
pub fn suggest(printer: &Printer, store: &Store, args: &SuggestArgs) -> anyhow::Result<()> {
    let stem = args
        .video
        .file_stem()
        .map_or_else(|| "video".into(), |s| s.to_string_lossy().to_string());
    let request = SuggestRequest {
        video: &args.video,
        roi: args.roi,
        activity: ActivitySettings {
            high: args.high,
            low: args.low,
            pixel_threshold: args.pixel_threshold,
            smooth_frames: args.smooth,
            min_active_s: args.min_active_s,
            min_idle_s: args.min_idle_s,
            ..ActivitySettings::default()
        },
        check: CheckSettings {
            max_idle_s: args.max_idle_s,
            min_active_share: args.min_active_share,
        },
        durations: args.durations.as_deref(),
        out: args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("suggestions").join(format!("{stem}.csv"))),
        profile_out: args.profile.clone(),
        force: args.force,
    };
    let suggested = footage::suggest(store, &request, printer.progress())?;
    printer.result("suggest", &suggested, &render_suggest(&suggested))
}

fn render_suggest(s: &Suggested) -> String {
    let mut out = format!(
        "{}: {} frames at {:.3} fps, {} active intervals -> {}\n",
        s.video,
        s.frames,
        s.fps,
        s.intervals.len(),
        s.out.display()
    );
    for iv in &s.intervals {
        let _ = writeln!(
            out,
            "  frames {:>7}..{:<7} {:>9.2} s .. {:>9.2} s",
            iv.start_frame,
            iv.end_frame,
            iv.start_frame as f64 / s.fps,
            iv.end_frame as f64 / s.fps
        );
    }
    if let Some((id, path)) = &s.checked {
        let _ = writeln!(
            out,
            "checked {} segments of durations/{id}: {} contradicted -> {}",
            s.segments_checked,
            s.flags.len(),
            path.display()
        );
        for f in &s.flags {
            let _ = writeln!(
                out,
                "  {:<9} {} ({:.2}..{:.2} s): {:.0}% of frames active, longest idle run {:.1} s",
                f.rule.id(),
                f.segment,
                f.start_s,
                f.end_s,
                100.0 * f.active_share,
                f.longest_idle_s
            );
        }
    }
    out
}
