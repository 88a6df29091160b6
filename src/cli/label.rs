//! `ssl-skills label LOG... -o possessions.csv|.parquet` and `label LOG... --dataset DIR`:
//! label every possession of the inputs and write the possession table, or a Hive-partitioned
//! Parquet dataset (`DIR/team=<team>/match=<match>/part-<recording>.parquet`, see
//! [`possessions::write_dataset`]).
//!
//! Also home of [`load`], which `report` and `compare` share: it labels logs and MCAP
//! recordings in parallel — at most one input per core at a time, so memory is bounded by that
//! many matches, not by the number of files — with one progress bar per input, and reads
//! possession tables and datasets written here.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::bail;
use clap::Args;
use indicatif::MultiProgress;

use super::{Context, Outcome, WindowArgs, progress};
use crate::input::OpenOptions;
use crate::labels::PossessionLabel;
use crate::output::frames_table::TableFormat;
use crate::output::possessions::{self, DatasetPart};
use crate::pipeline::{LabelRun, label_log};

#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("target").required(true).multiple(true))]
pub(super) struct LabelArgs {
    /// Logs (`.log`, `.log.gz`) or MCAP recordings (`.mcap`); labelled in parallel, one per
    /// core at a time.
    #[arg(required = true, value_name = "LOG")]
    inputs: Vec<PathBuf>,
    /// The possession table: `.csv` or `.parquet`, one row per possession of every input, the
    /// columns named as in `docs/labels.md`.
    #[arg(short, long, value_name = "FILE", group = "target")]
    output: Option<PathBuf>,
    /// Write a Hive-partitioned Parquet dataset under DIR instead (or as well):
    /// `DIR/team=<team>/match=<match>/part-<recording>.parquet`, the recording named by the
    /// receive time of its first message (ns). Labelling a recording again replaces its own
    /// parts; any number of writers, on any number of machines, can add to one DIR at once.
    /// `report DIR`, DuckDB, Spark or DataFusion read it back.
    #[arg(long, value_name = "DIR", group = "target")]
    dataset: Option<PathBuf>,
    #[command(flatten)]
    window: WindowArgs,
}

pub(super) fn run(context: &Context, args: &LabelArgs) -> anyhow::Result<Outcome> {
    let format = match &args.output {
        Some(path) => match TableFormat::from_path(path) {
            Some(format) => Some(format),
            None => bail!(
                "cannot tell the table format of {}: use .csv or .parquet",
                path.display()
            ),
        },
        None => None,
    };
    let options = context.input_options(&args.window);
    let (runs, outcome) = label_logs(context, &args.inputs, &options);
    let count: usize = runs.iter().map(|r| r.labels.len()).sum();
    if let (Some(path), Some(format)) = (&args.output, format) {
        let labels: Vec<PossessionLabel> = runs.iter().flat_map(|r| r.labels.clone()).collect();
        possessions::write(path, format, &labels)?;
        if !context.quiet {
            eprintln!("{count} possessions to {}", path.display());
        }
    }
    if let Some(dir) = &args.dataset {
        let parts: Vec<DatasetPart> = runs
            .iter()
            .map(|r| DatasetPart {
                recording: &r.recording,
                labels: &r.labels,
            })
            .collect();
        let files = possessions::write_dataset(dir, &parts)?;
        if !context.quiet {
            eprintln!(
                "{count} possessions in {} partitions under {}",
                files.len(),
                dir.display()
            );
        }
    }
    Ok(outcome)
}

/// What kind of input a path is for `report` and `compare`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum InputKind {
    Dataset,
    Table(TableFormat),
    Log,
}

fn kind(path: &Path) -> InputKind {
    if path.is_dir() {
        InputKind::Dataset
    } else if let Some(format) = TableFormat::from_path(path) {
        InputKind::Table(format)
    } else {
        InputKind::Log
    }
}

/// Reads or labels every input: directories as datasets, `.csv`/`.parquet` files as possession
/// tables, anything else as a log or MCAP recording. A failed input is reported on standard
/// error and counted in the outcome; the others are still returned.
pub(super) fn load(
    context: &Context,
    inputs: &[PathBuf],
    options: &OpenOptions,
) -> (Vec<PossessionLabel>, Outcome) {
    let mut labels = Vec::new();
    let mut outcome = Outcome::Success;
    let mut logs = Vec::new();
    for path in inputs {
        if kind(path) != InputKind::Log
            && !context.config.labels.threat.is_empty()
            && !context.quiet
        {
            eprintln!(
                "warning: {}: a possession table keeps the P it was labelled with; the \
                 per-opponent threat of --config applies to logs labelled now",
                path.display()
            );
        }
        let read = match kind(path) {
            InputKind::Log => {
                logs.push(path.clone());
                continue;
            }
            InputKind::Dataset => possessions::read_dataset(path),
            InputKind::Table(format) => possessions::read(path, format),
        };
        match read {
            Ok(rows) => labels.extend(rows),
            Err(error) => {
                eprintln!("error: {}: {error:#}", path.display());
                outcome = Outcome::Failed;
            }
        }
    }
    let (runs, log_outcome) = label_logs(context, &logs, options);
    labels.extend(runs.into_iter().flat_map(|r| r.labels));
    (labels, outcome.merge(log_outcome))
}

/// One input's possessions.
struct Labelled {
    /// Names the recording in a dataset's part files: the receive time of its first message
    /// (ns), which a log and its MCAP conversion share and different games practically never do.
    recording: String,
    labels: Vec<PossessionLabel>,
}

/// Labels logs in parallel (at most `available_parallelism()` at once, each with its own
/// progress bar), in input order; failed inputs are reported and left out.
fn label_logs(
    context: &Context,
    paths: &[PathBuf],
    options: &OpenOptions,
) -> (Vec<Labelled>, Outcome) {
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(paths.len());
    let bars = MultiProgress::new();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<anyhow::Result<LabelRun>>>> =
        Mutex::new((0..paths.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(path) = paths.get(i) else { break };
                    let bar = bars.add(progress::for_input(
                        context.progress_visible,
                        &path.display().to_string(),
                        None,
                    ));
                    let mut on_progress = |done: u64, total: Option<u64>| {
                        if let Some(total) = total {
                            bar.set_length(total);
                        }
                        bar.set_position(done);
                    };
                    let run = label_log(path, options, &context.config, &mut on_progress);
                    bar.finish_and_clear();
                    bars.remove(&bar);
                    if let Ok(mut slots) = results.lock() {
                        slots[i] = Some(run);
                    }
                }
            });
        }
    });
    let mut labelled = Vec::new();
    let mut outcome = Outcome::Success;
    let results = results
        .into_inner()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    for (path, result) in paths.iter().zip(results) {
        match result {
            Some(Ok(run)) => {
                outcome = outcome.merge(context.report(path, &run.diagnostics));
                labelled.push(Labelled {
                    recording: run
                        .first_receive_ns
                        .map_or_else(|| "empty".to_owned(), |ns| ns.to_string()),
                    labels: run.labels,
                });
            }
            Some(Err(error)) => {
                eprintln!("error: {}: {error:#}", path.display());
                outcome = Outcome::Failed;
            }
            None => {
                eprintln!("error: {}: labelling stopped unexpectedly", path.display());
                outcome = Outcome::Failed;
            }
        }
    }
    (labelled, outcome)
}
