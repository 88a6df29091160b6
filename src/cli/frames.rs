//! `ssl-skills frames`: the world model's frames of one input as a CSV or Parquet table
//! (long format, one row per object and frame; see [`crate::output::frames_table`]).

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context as _, bail};
use clap::{Args, ValueEnum};
use prost::Message as _;

use super::{Context, Outcome, WindowArgs, print_error, progress};
use crate::input::log_format::type_id;
use crate::input::{MessageStream, OpenOptions, open};
use crate::output::frames_table::{FramesTable, TableFormat};
use crate::proto::TrackerWrapperPacket;
use crate::world::{ActiveSource, SourceChoice, TrackerSourceInfo, WorldConfig, frames};

#[derive(Debug, Args)]
pub(super) struct FramesArgs {
    /// The log (`.log`, `.log.gz`); `-` reads standard input (no tracker pre-scan then).
    #[arg(value_name = "LOG")]
    input: PathBuf,
    /// Output table; `.csv` or `.parquet` (`.pq`) by extension.
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    /// Where states come from: tracker packets when present (auto), tracker only, or the
    /// raw cameras filtered here (vision).
    #[arg(long, value_enum, default_value_t = Source::Auto)]
    source: Source,
    /// The tracker source to use, by name or uuid; no other source is used then (default: the
    /// one with the most frames, and while it is silent another source that sends).
    #[arg(long, value_name = "NAME|UUID")]
    tracker: Option<String>,
    /// Frames per second on the receive clock.
    #[arg(long, value_name = "HZ", default_value_t = 60.0)]
    rate: f64,
    /// Keep only frames while the game runs (ball in play).
    #[arg(long)]
    running: bool,
    #[command(flatten)]
    window: WindowArgs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Source {
    Auto,
    Tracker,
    Vision,
}

/// Counts the frames of every tracker source (reads only type-5 records).
fn scan_trackers(path: &std::path::Path, options: OpenOptions) -> Vec<TrackerSourceInfo> {
    let Ok(mut records) = open(path, options) else {
        return Vec::new();
    };
    let mut sources: BTreeMap<String, TrackerSourceInfo> = BTreeMap::new();
    while let Some(record) = records.next_record() {
        if record.type_id != type_id::TRACKER {
            continue;
        }
        let Ok(packet) = TrackerWrapperPacket::decode(record.payload.as_slice()) else {
            continue;
        };
        if packet.tracked_frame.is_none() {
            continue;
        }
        let uuid = packet.uuid().to_owned();
        let entry = sources
            .entry(uuid.clone())
            .or_insert_with(|| TrackerSourceInfo {
                uuid,
                source_name: packet.source_name().to_owned(),
                frames: 0,
            });
        entry.frames += 1;
    }
    let mut sources: Vec<_> = sources.into_values().collect();
    sources.sort_by(|a, b| b.frames.cmp(&a.frames).then(a.uuid.cmp(&b.uuid)));
    sources
}

pub(super) fn run(context: &Context, args: &FramesArgs) -> anyhow::Result<Outcome> {
    let Some(format) = TableFormat::from_path(&args.output) else {
        bail!(
            "cannot tell the table format of {}: use .csv or .parquet",
            args.output.display()
        );
    };
    if !(args.rate.is_finite() && args.rate > 0.0) {
        bail!("--rate must be a positive number of frames per second");
    }
    let options = context.input_options(&args.window);
    let mut config = WorldConfig {
        source: match args.source {
            Source::Auto => SourceChoice::Auto,
            Source::Tracker => SourceChoice::Tracker,
            Source::Vision => SourceChoice::Vision,
        },
        tracker: args.tracker.clone(),
        rate_hz: args.rate,
        ..context.config.world.clone()
    };
    let stdin = args.input.as_os_str() == "-";
    if config.source != SourceChoice::Vision && !stdin {
        let sources = scan_trackers(&args.input, options.clone());
        let chosen = match &args.tracker {
            Some(wanted) => sources
                .iter()
                .find(|s| s.uuid == *wanted || s.source_name == *wanted),
            None => sources.first(),
        };
        match chosen {
            Some(source) => {
                if !context.quiet {
                    eprintln!(
                        "using tracker source {} ({}), {} frames",
                        source.source_name, source.uuid, source.frames
                    );
                }
                // A source the user named is pinned; the one with the most frames is only
                // preferred, so that another takes over while it is silent.
                if args.tracker.is_some() {
                    config.tracker = Some(source.uuid.clone());
                } else {
                    config.preferred_tracker = Some(source.uuid.clone());
                }
                config.source = SourceChoice::Tracker;
            }
            None if config.source == SourceChoice::Tracker || args.tracker.is_some() => {
                bail!(
                    "{}: no tracker frames{}",
                    args.input.display(),
                    args.tracker
                        .as_ref()
                        .map(|t| format!(" from source {t}"))
                        .unwrap_or_default()
                );
            }
            None => config.source = SourceChoice::Vision,
        }
    }
    let records = match open(&args.input, options) {
        Ok(records) => records,
        Err(error) => {
            print_error(&args.input, &error);
            return Ok(Outcome::Failed);
        }
    };
    let info = records.info().clone();
    let bar = progress::for_input(context.progress_visible, &info.path, info.file_bytes);
    let mut table = FramesTable::create(&args.output, format)
        .with_context(|| format!("creating {}", args.output.display()))?;
    let mut stream = frames(MessageStream::new(records), &config);
    let mut written = 0u64;
    while let Some(frame) = stream.next() {
        if args.running && !frame.referee.running {
            continue;
        }
        table
            .write_frame(&frame)
            .with_context(|| format!("writing {}", args.output.display()))?;
        written += 1;
        if written.is_multiple_of(progress::UPDATE_EVERY) {
            bar.set_position(stream.messages().records().bytes_consumed());
        }
    }
    bar.finish_and_clear();
    let rows = table
        .finish()
        .with_context(|| format!("writing {}", args.output.display()))?;
    let (messages, builder) = stream.into_parts();
    let stats = builder.stats();
    if !context.quiet {
        let source = match stats.source {
            Some(ActiveSource::Tracker) => "tracker",
            Some(ActiveSource::Vision) => "vision",
            None => "none",
        };
        eprintln!(
            "{}: {written} frames ({rows} rows) from {source} to {}",
            args.input.display(),
            args.output.display()
        );
        if let Some(vision) = &stats.vision
            && vision.nan_confidence + vision.late_packets + vision.invalid_detections > 0
        {
            eprintln!(
                "note: {}: dropped {} detections with NaN confidence, {} invalid detections, \
                 {} late camera packets",
                args.input.display(),
                vision.nan_confidence,
                vision.invalid_detections,
                vision.late_packets
            );
        }
        for warning in &stats.warnings {
            eprintln!("warning: {}: {warning}", args.input.display());
        }
    }
    let records = messages.into_records();
    Ok(context.report(&args.input, records.diagnostics()))
}
