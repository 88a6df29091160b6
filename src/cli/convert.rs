//! `ssl-skills convert IN OUT`: SSL log ↔ MCAP, by the output's extension.
//!
//! The input may be any format `open` reads (detected by its magic bytes). `.mcap` output gets
//! protobuf channels, zstd chunks, a summary and a `source` metadata record (see
//! [`crate::input::mcap_writer`]); `.log` gets an index at the end, `.log.gz` none (as the
//! league's tools write them). Every record is copied with its type, receive time and bytes (the
//! messages of a ROS 2 recording as the protobuf packets they are converted to); an input index
//! is never copied (a new one is written for `.log`).

use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};
use clap::Args;

use super::{Context, Outcome, WindowArgs, print_error, progress};
use crate::input::log_format::type_id;
use crate::input::mcap_writer::{McapWriteOptions, McapWriter};
use crate::input::{LogWriter, WriteOptions, open};

#[derive(Debug, Args)]
pub(super) struct ConvertArgs {
    /// The input: an SSL log or an MCAP recording, protobuf or ROS 2 (`-` reads standard input).
    #[arg(value_name = "IN")]
    input: PathBuf,
    /// The output: `.mcap`, `.log` (indexed) or `.log.gz`.
    #[arg(value_name = "OUT")]
    output: PathBuf,
    #[command(flatten)]
    window: WindowArgs,
}

/// The output format, from the file name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Target {
    Mcap,
    Log,
    LogGz,
}

impl Target {
    fn of(path: &Path) -> Option<Target> {
        let name = path.file_name()?.to_str()?.to_ascii_lowercase();
        if name.ends_with(".mcap") {
            Some(Target::Mcap)
        } else if name.ends_with(".log.gz") {
            Some(Target::LogGz)
        } else if name.ends_with(".log") {
            Some(Target::Log)
        } else {
            None
        }
    }
}

/// Where records go.
enum Sink {
    Mcap(Box<McapWriter<BufWriter<File>>>),
    Log(LogWriter<BufWriter<File>>),
}

pub(super) fn run(context: &Context, args: &ConvertArgs) -> anyhow::Result<Outcome> {
    let Some(target) = Target::of(&args.output) else {
        bail!(
            "cannot tell the output format of {}: name it *.mcap, *.log or *.log.gz",
            args.output.display()
        );
    };
    if args.input != Path::new("-")
        && let (Ok(a), Ok(b)) = (args.input.canonicalize(), args.output.canonicalize())
        && a == b
    {
        bail!(
            "the input and the output are the same file: {}",
            a.display()
        );
    }
    let mut records = match open(&args.input, context.input_options(&args.window)) {
        Ok(records) => records,
        Err(error) => {
            print_error(&args.input, &error);
            return Ok(Outcome::Failed);
        }
    };
    let file = File::create(&args.output)
        .with_context(|| format!("creating {}", args.output.display()))?;
    let out = BufWriter::with_capacity(1 << 20, file);
    let source = args
        .input
        .file_name()
        .map(|name| name.to_string_lossy().into_owned());
    let mut sink = match target {
        Target::Mcap => Sink::Mcap(Box::new(
            McapWriter::new(
                out,
                &McapWriteOptions {
                    source,
                    ..McapWriteOptions::default()
                },
            )
            .with_context(|| format!("writing {}", args.output.display()))?,
        )),
        Target::Log | Target::LogGz => Sink::Log(LogWriter::new(
            out,
            WriteOptions {
                gzip: target == Target::LogGz,
                index: target == Target::Log,
            },
        )?),
    };
    let bar = progress::for_input(
        context.progress_visible,
        &records.info().path,
        records.info().file_bytes,
    );
    let mut written = 0u64;
    let mut seen = 0u64;
    while let Some(record) = records.next_record() {
        seen += 1;
        if seen.is_multiple_of(progress::UPDATE_EVERY) {
            bar.set_position(records.bytes_consumed());
        }
        if record.type_id == type_id::INDEX {
            continue;
        }
        match &mut sink {
            Sink::Mcap(writer) => {
                writer.write_record(record.receive_ns, record.type_id, &record.payload)?
            }
            Sink::Log(writer) => {
                writer.write_record(record.receive_ns, record.type_id, &record.payload)?
            }
        }
        written += 1;
    }
    bar.finish_and_clear();
    let context_of = || format!("finishing {}", args.output.display());
    let mut out = match sink {
        Sink::Mcap(writer) => writer.finish().with_context(context_of)?,
        Sink::Log(writer) => writer.finish().with_context(context_of)?,
    };
    out.flush().with_context(context_of)?;
    if !context.quiet {
        eprintln!(
            "{}: {written} messages written to {}",
            args.input.display(),
            args.output.display()
        );
    }
    Ok(context.report(&args.input, records.diagnostics()))
}
