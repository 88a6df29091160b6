//! `ssl-skills info`: one summary per input, as a table for people or JSON for programs.

use std::fmt::Write as _;
use std::io::Write as _;

use clap::{Args, ValueEnum};

use super::{Context, InputArgs, Outcome, WindowArgs, print_error, progress};
use crate::input::source::InputFormat;
use crate::input::summary::{Summary, SummaryBuilder};
use crate::input::{MessageStream, open};

#[derive(Debug, Args)]
pub(super) struct InfoArgs {
    #[command(flatten)]
    inputs: InputArgs,
    #[command(flatten)]
    window: WindowArgs,
    /// `table` for people, `json` for programs (one object, or an array for several inputs).
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    Table,
    Json,
}

pub(super) fn run(context: &Context, args: &InfoArgs) -> anyhow::Result<Outcome> {
    let mut outcome = Outcome::Success;
    let mut summaries = Vec::new();
    for path in &args.inputs.inputs {
        let records = match open(path, context.input_options(&args.window)) {
            Ok(records) => records,
            Err(error) => {
                print_error(path, &error);
                outcome = outcome.merge(Outcome::Failed);
                continue;
            }
        };
        let info = records.info().clone();
        let bar = progress::for_input(context.progress_visible, &info.path, info.file_bytes);
        let mut builder = SummaryBuilder::default();
        let mut messages = MessageStream::new(records);
        let mut seen = 0u64;
        while let Some(message) = messages.next() {
            builder.push(&message);
            seen += 1;
            if seen.is_multiple_of(progress::UPDATE_EVERY) {
                bar.set_position(messages.records().bytes_consumed());
            }
        }
        bar.finish_and_clear();
        let records = messages.into_records();
        outcome = outcome.merge(context.report(path, records.diagnostics()));
        let mut summary = builder.finish(&info, records.diagnostics());
        summary.channels = records.channels();
        summaries.push(summary);
    }
    let text = match args.format {
        Format::Json if summaries.len() == 1 => serde_json::to_string_pretty(&summaries[0])?,
        Format::Json => serde_json::to_string_pretty(&summaries)?,
        Format::Table => summaries.iter().map(table).collect::<Vec<_>>().join("\n"),
    };
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{text}")?;
    Ok(outcome)
}

/// Groups digits in threes for reading (`146992` → `146 992`).
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// How many gaps the table lists (JSON lists them all).
const GAPS_IN_TABLE: usize = 20;

/// `gaps` lines: every stretch of a second or more without world-state messages.
fn write_gaps(out: &mut String, summary: &Summary) {
    let Some(first) = summary.gaps.first() else {
        let _ = writeln!(out, "  gaps       none of 1 s or more");
        return;
    };
    let source = serde_json::to_value(first.source)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default();
    let _ = writeln!(
        out,
        "  gaps       {} of 1 s or more without {source} frames (no events across them)",
        summary.gap_count
    );
    for gap in summary.gaps.iter().take(GAPS_IN_TABLE) {
        let _ = writeln!(
            out,
            "    {:.3}–{:.3} s ({:.3} s)",
            gap.start_s, gap.end_s, gap.duration_s
        );
    }
    let hidden = summary.gap_count.saturating_sub(GAPS_IN_TABLE as u64);
    if hidden > 0 {
        let _ = writeln!(out, "    … and {hidden} more (`--format json` lists them)");
    }
}

fn table(summary: &Summary) -> String {
    let mut out = String::new();
    let mcap = summary.format == InputFormat::Mcap;
    let mut flags = vec![match (mcap, summary.compressed) {
        (false, true) => "gzip",
        (false, false) => "plain",
        (true, true) => "compressed chunks",
        (true, false) => "uncompressed",
    }];
    if summary.indexed {
        flags.push("indexed");
    }
    if summary.truncated {
        flags.push("TRUNCATED");
    }
    let format = serde_json::to_value(summary.format)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default();
    let _ = writeln!(out, "{}", summary.path);
    let _ = writeln!(out, "  format     {format} ({})", flags.join(", "));
    let recorded = if (summary.duration_s - summary.recorded_s).abs() > 1e-9 {
        format!(" ({:.3} s recorded)", summary.recorded_s)
    } else {
        String::new()
    };
    let _ = writeln!(out, "  duration   {:.3} s{recorded}", summary.duration_s);
    write_gaps(&mut out, summary);
    let _ = writeln!(out, "  messages   {}", thousands(summary.messages.total));
    for (name, count) in summary.messages.by_type.entries() {
        if count == 0 {
            continue;
        }
        let rate = summary
            .messages
            .rates_hz
            .get(name)
            .map(|hz| format!("{hz:8.1} Hz"))
            .unwrap_or_default();
        let _ = writeln!(out, "    {name:<12} {:>9} {rate}", thousands(count));
    }
    if summary.messages.geometry_packets > 0 {
        let _ = writeln!(
            out,
            "    (geometry packets: {})",
            thousands(summary.messages.geometry_packets)
        );
    }
    for (id, count) in &summary.messages.other_ids {
        let _ = writeln!(out, "    (type {id}: {})", thousands(*count));
    }
    for (i, channel) in summary.channels.iter().enumerate() {
        let label = if i == 0 { "channels" } else { "" };
        let schema = if channel.schema.is_empty() {
            "no schema".to_owned()
        } else {
            format!("{} {}", channel.schema_encoding, channel.schema)
        };
        let _ = writeln!(
            out,
            "  {label:<10} {} ({schema}, {}): {}{}",
            channel.topic,
            channel.encoding,
            thousands(channel.messages),
            if channel.used { "" } else { ", skipped" }
        );
    }
    let cameras: Vec<String> = summary.cameras.iter().map(u32::to_string).collect();
    let _ = writeln!(
        out,
        "  cameras    {}",
        if cameras.is_empty() {
            "none".into()
        } else {
            cameras.join(" ")
        }
    );
    if summary.tracker_sources.is_empty() {
        let _ = writeln!(out, "  trackers   none");
    }
    for (i, source) in summary.tracker_sources.iter().enumerate() {
        let label = if i == 0 { "trackers" } else { "" };
        let _ = writeln!(
            out,
            "  {label:<10} {} ({}), {} frames",
            source.source_name,
            source.uuid,
            thousands(source.frames)
        );
    }
    let name = |n: &Option<String>| n.clone().unwrap_or_else(|| "?".into());
    let score = |s: Option<u32>| s.map_or_else(|| "?".into(), |s| s.to_string());
    let _ = writeln!(
        out,
        "  teams      {} (yellow) {} : {} {} (blue)",
        name(&summary.teams.yellow),
        score(summary.score.yellow),
        score(summary.score.blue),
        name(&summary.teams.blue)
    );
    let _ = writeln!(
        out,
        "  stages     {}",
        if summary.stages.is_empty() {
            "none".into()
        } else {
            summary.stages.join(", ")
        }
    );
    match summary.field {
        Some(field) => {
            let _ = writeln!(
                out,
                "  field      {:.3} m × {:.3} m",
                field.length_m, field.width_m
            );
        }
        None => {
            let _ = writeln!(out, "  field      no geometry");
        }
    }
    let _ = write!(out, "  warnings   {}", summary.warnings.len());
    out
}
