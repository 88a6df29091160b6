//! The command-line front end: argument parsing, dispatch to one module per subcommand, and the
//! single place where an outcome becomes a process exit code.
//!
//! Exit codes: 0 success, 1 error, 2 usage error, 3 finished but some data was skipped (with
//! `--strict`, skipped data is an error instead).

mod compare;
mod completions;
mod config_cmd;
mod convert;
mod dump;
mod events;
mod fit_threat;
mod frames;
mod info;
mod label;
mod live;
mod progress;
mod recording;
mod report;
mod simulate;
mod simulate_external;
mod simulate_game;
mod validate;

use std::io::{self, IsTerminal as _};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use crate::error::Diagnostics;
use crate::input::{OpenOptions, TimeWindow};

/// `--version`: the crate version and the git commit it was built from (see `build.rs`).
const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (",
    env!("SSL_SKILLS_GIT_COMMIT"),
    ")"
);

/// Opponent-aware ball-manipulation statistics from RoboCup SSL game logs.
///
/// Reads SSL game logs (`.log`, `.log.gz`, indexed or not, truncated or not) and MCAP
/// recordings, rebuilds the game (frames, touches, kicks, possessions, passes), labels every
/// possession with the skill the robot executed and the one the paper's Skill Decision
/// Algorithm would choose, and reports how often each skill got the ball to a teammate, with
/// and without an opponent threatening possession. Start with `ssl-skills report LOG...`.
/// Every subcommand streams its input in bounded memory.
#[derive(Debug, Parser)]
#[command(name = "ssl-skills", version = VERSION, about, long_about)]
pub struct Cli {
    #[command(flatten)]
    global: GlobalArgs,
    #[command(subcommand)]
    command: Command,
}

/// Options every subcommand takes.
#[derive(Debug, Args)]
struct GlobalArgs {
    /// Hide progress bars and warnings (errors are still printed).
    #[arg(long, short, global = true)]
    quiet: bool,
    /// Treat skipped data (an undecodable message, a truncated file) as an error (exit 1)
    /// instead of warning and exiting with code 3.
    #[arg(long, global = true)]
    strict: bool,
    /// Read thresholds from this TOML file (see `ssl-skills config --default`); fields left
    /// out keep their defaults.
    #[arg(long, global = true, value_name = "FILE")]
    config: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Summarise logs: format, duration, message counts and rates, cameras, tracker sources,
    /// teams, score, stages, field size and warnings.
    Info(info::InfoArgs),
    /// Print decoded messages as JSON lines (protobuf field names), one per message, for `jq`.
    Dump(dump::DumpArgs),
    /// Convert between SSL logs and MCAP recordings, by the output's extension: `.mcap`, `.log`
    /// (with an index) or `.log.gz`.
    Convert(convert::ConvertArgs),
    /// Write the world model's frames (ball, robots; from the tracker or the filtered cameras)
    /// as a CSV or Parquet table, one row per object and frame.
    Frames(frames::FramesArgs),
    /// Label every possession of logs or MCAP recordings and write the possession table
    /// (`-o FILE.csv|.parquet`) or a Hive-partitioned Parquet dataset (`--dataset DIR`).
    Label(label::LabelArgs),
    /// The main job: the paper's Table 1 per team and match (Success/Total, rate with a 95 %
    /// interval, P + Pass per skill) from logs, MCAP, possession tables or datasets.
    Report(report::ReportArgs),
    /// Compare success rates of a baseline and a candidate set of inputs per team and skill,
    /// with a z-test or Fisher's exact test and a statement of what is significant.
    Compare(compare::CompareArgs),
    /// Fit the possession threat's M_enter and M_exit per opponent to the steals in logs or
    /// possession tables, cross-validated by match, and write them as a `--config` fragment.
    FitThreat(fit_threat::FitThreatArgs),
    /// Find touches, kicks, possessions, passes and shots, and write them as a table (CSV,
    /// Parquet or JSON lines), one row per event.
    Events(events::EventsArgs),
    /// Print the configuration (every threshold with its default) as TOML.
    Config(config_cmd::ConfigArgs),
    /// Run the paper's passing-with-marking experiments (EXP1, EXP2, Table 4) in the embedded
    /// simulator on the executor's skills and print its Tables 2–4 beside the paper's counts.
    Simulate(simulate::SimulateArgs),
    /// Check the labeller against a simulated free-play game whose decisions are known: play
    /// it, record it, re-label the recording from its rendered vision and report agreement with
    /// the executor's truth (P, A, maneuvers, SDA, kicks, pass outcomes, possessions, Table 1);
    /// exit code 1 when a target is missed. See docs/validation.md.
    Validate(validate::ValidateArgs),
    /// Run the executor for one robot on network vision (multicast or unicast), sending its
    /// commands to grSim, the ER-Force simulator or a base station over the SSL simulation
    /// protocol; optionally record everything (SSL log + MCAP with the decisions). The world
    /// model runs online: no reorder wait and a ±2-frame robot fit, whatever the configuration
    /// says for those two. Ctrl-C stops cleanly. See docs/simulators.md.
    Live(live::LiveArgs),
    /// Print a shell completion script, e.g. `ssl-skills completions bash >
    /// ~/.local/share/bash-completion/completions/ssl-skills`.
    Completions(completions::CompletionsArgs),
    /// Print the man page (roff), e.g. `ssl-skills man | man -l -`, or write one page per
    /// command with `--dir DIR`.
    Man(completions::ManArgs),
}

/// Options that select part of an input: by time, and MCAP channels by topic.
#[derive(Clone, Debug, Args)]
struct WindowArgs {
    /// Start at this many seconds after the first message (seeks through the index when the
    /// log has one).
    #[arg(long, value_name = "SECONDS")]
    from: Option<f64>,
    /// Stop at this many seconds after the first message.
    #[arg(long, value_name = "SECONDS")]
    to: Option<f64>,
    /// MCAP only: read this topic (repeatable). For each SSL schema with a channel named here,
    /// only the named channels are read; by default the busiest channel of each schema is read
    /// (and every tracker channel).
    #[arg(long, value_name = "TOPIC")]
    topic: Vec<String>,
}

impl WindowArgs {
    fn window(&self) -> TimeWindow {
        TimeWindow {
            from_s: self.from,
            to_s: self.to,
        }
    }
}

/// How a subcommand ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Outcome {
    Success,
    /// Finished, but some data was skipped.
    DataSkipped,
    /// Some input could not be processed (reported already).
    Failed,
}

impl Outcome {
    fn merge(self, other: Outcome) -> Outcome {
        use Outcome::{DataSkipped, Failed, Success};
        match (self, other) {
            (Failed, _) | (_, Failed) => Failed,
            (DataSkipped, _) | (_, DataSkipped) => DataSkipped,
            (Success, Success) => Success,
        }
    }
}

/// Context shared by every subcommand.
struct Context {
    quiet: bool,
    strict: bool,
    progress_visible: bool,
    /// Every threshold (defaults, or `--config FILE`).
    config: crate::config::Config,
}

impl Context {
    /// Input options from a subcommand's selection arguments (time window and MCAP topics).
    fn input_options(&self, selection: &WindowArgs) -> OpenOptions {
        OpenOptions {
            window: selection.window(),
            strict: self.strict,
            topics: selection.topic.clone(),
        }
    }

    /// Prints an input's warnings and returns how it ended.
    fn report(&self, path: &std::path::Path, diagnostics: &Diagnostics) -> Outcome {
        if !self.quiet || self.strict {
            for warning in &diagnostics.warnings {
                eprintln!("warning: {}: {warning}", path.display());
            }
            let hidden = diagnostics.warning_count - diagnostics.warnings.len() as u64;
            if hidden > 0 {
                eprintln!(
                    "warning: {}: {hidden} more warnings not shown",
                    path.display()
                );
            }
        }
        match diagnostics.loss_summary() {
            None => Outcome::Success,
            Some(summary) if self.strict => {
                eprintln!("error: {}: {summary} (--strict)", path.display());
                Outcome::Failed
            }
            Some(summary) => {
                if !self.quiet {
                    eprintln!("warning: {}: {summary}", path.display());
                }
                Outcome::DataSkipped
            }
        }
    }
}

/// Prints an error with its chain of causes, path last.
fn print_error(path: &std::path::Path, error: &dyn std::error::Error) {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        text.push_str(": ");
        text.push_str(&cause.to_string());
        source = cause.source();
    }
    eprintln!("error: {}: {text}", path.display());
}

/// Whether an error is a closed pipe (e.g. `| head`), which is not a failure.
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error
        .chain()
        .filter_map(|e| e.downcast_ref::<io::Error>())
        .any(|e| e.kind() == io::ErrorKind::BrokenPipe)
}

/// Inputs given on the command line.
#[derive(Clone, Debug, Args)]
struct InputArgs {
    /// Log files (`.log`, `.log.gz`) or MCAP recordings (`.mcap`), detected by their magic
    /// bytes; `-` reads standard input.
    #[arg(required = true, value_name = "LOG")]
    inputs: Vec<PathBuf>,
}

/// Runs the command line and returns the process exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            let code = if error.use_stderr() { 2 } else { 0 };
            error.print().ok();
            return ExitCode::from(code);
        }
    };
    let config = match &cli.global.config {
        Some(path) => match crate::config::Config::load(path) {
            Ok(config) => config,
            Err(error) => {
                eprintln!("error: {error:#}");
                return ExitCode::from(2);
            }
        },
        None => crate::config::Config::default(),
    };
    let context = Context {
        quiet: cli.global.quiet,
        strict: cli.global.strict,
        progress_visible: !cli.global.quiet && io::stderr().is_terminal(),
        config,
    };
    let result = match &cli.command {
        Command::Info(args) => info::run(&context, args),
        Command::Dump(args) => dump::run(&context, args),
        Command::Convert(args) => convert::run(&context, args),
        Command::Frames(args) => frames::run(&context, args),
        Command::Events(args) => events::run(&context, args),
        Command::Config(args) => config_cmd::run(&context, args),
        Command::Label(args) => label::run(&context, args),
        Command::Report(args) => report::run(&context, args),
        Command::Compare(args) => compare::run(&context, args),
        Command::FitThreat(args) => fit_threat::run(&context, args),
        Command::Simulate(args) => simulate::run(&context, args),
        Command::Validate(args) => validate::run(&context, args),
        Command::Live(args) => live::run(&context, args),
        Command::Completions(args) => completions::completions(args),
        Command::Man(args) => completions::man(args),
    };
    match result {
        Ok(Outcome::Success) => ExitCode::SUCCESS,
        Ok(Outcome::DataSkipped) => ExitCode::from(3),
        Ok(Outcome::Failed) => ExitCode::FAILURE,
        Err(error) if is_broken_pipe(&error) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}
