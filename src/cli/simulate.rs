//! `ssl-skills simulate exp1|exp2|table4|all`: the paper's passing-with-marking experiments
//! (Tables 2–4) in the embedded simulator, on the executor's skills. Wires [`crate::sim`] (the
//! physics, scenarios, judge and runner; the robots see the rendered vision through the world
//! model as they would see a log or a field) to the output, and with `--record` writes one SSL
//! log per episode with the executor's decisions beside it.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write as _};
use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::simulate_external::{self, External};
use super::simulate_game::{self, write_log};
use super::{Context, Outcome};
use crate::executor::ExecutorParams;
use crate::input::WriteOptions;
use crate::link::SimulatorAddress;
use crate::link::config::{DEFAULT_VISION, parse_listen};
use crate::output::sim_table::{SimFormat, write_rows};
use crate::sim::episode::{EpisodeResult, EpisodeSpec, Recording, Timed, VisionPerception};
use crate::sim::policy::{ExperimentPolicy, RobotDecision};
use crate::sim::scenario::{self, Approach, Experiment, Opponent};
use crate::sim::{
    PerfectPerception, Row, SimParams, episode_specs, run_all, run_episode, summarise,
};
use crate::world::Team;

#[derive(Debug, Args)]
pub(super) struct SimulateArgs {
    /// Which experiment: EXP1 (ρ faces the ball and the taker), EXP2 (ρ faces away from the
    /// taker, ball on its dribbler), TABLE4 (EXP1 against Clear ball at the real-robot
    /// distances), all three, or GAME: a free-play game of two six-robot teams on the executor
    /// with a referee (kick-offs, free kicks, goals, half-time), written to `--record FILE`.
    #[arg(value_enum)]
    experiment: Which,
    /// Episodes per cell and approach (the paper ran 100).
    #[arg(long, default_value_t = 100, value_name = "N")]
    episodes: u32,
    /// GAME: playing time in minutes (two halves). Simulating one minute takes a few seconds.
    #[arg(long, default_value_t = 1.0, value_name = "N")]
    minutes: f64,
    /// GAME: make a team's robots faster or slower, as `yellow=S` or `blue=S` (repeatable):
    /// its executor's planned top speed and acceleration without the ball (by default 3 m/s
    /// and 3 m/s²) and the simulated drive's caps (3.7 m/s, speed-up 4.7 and braking
    /// 5.9 m/s²) all times S, within 0.667–1.333 so the plan stays within the 2–4 m/s SSL
    /// robots reach. Dribbling, turning and kicking are unchanged.
    #[arg(long, value_name = "TEAM=S", value_parser = simulate_game::parse_speed_scale)]
    speed_scale: Vec<(Team, f64)>,
    /// GAME: a team's name in the referee messages, as `yellow=NAME` or `blue=NAME`
    /// (repeatable; default sim-yellow and sim-blue). `label` writes it as the opponent of
    /// the other team's possessions, so `fit-threat` over several games fits one threat per
    /// name: name a faster team by its speed to pool its games across colours.
    #[arg(long, value_name = "TEAM=NAME", value_parser = simulate_game::parse_team_name)]
    team_name: Vec<(Team, String)>,
    /// Seed of the run: every episode's start jitter, actuation, kick and vision noise derive
    /// from it, so the same seed gives the same results on any number of threads.
    #[arg(long, default_value_t = 1, value_name = "N")]
    seed: u64,
    /// Only these approaches (repeatable; default all: A-D, D-R, D-M alone, and the SDA).
    #[arg(long, value_enum, value_name = "APPROACH")]
    approach: Vec<ApproachArg>,
    /// Only these opponents (repeatable; default both).
    #[arg(long, value_enum, value_name = "OPPONENT")]
    opponent: Vec<OpponentArg>,
    /// Output format. JSON is a list of rows {experiment, opponent, d_t_mm, approach,
    /// episodes, successes, steals, rate, ci_low, ci_high, paper_successes, paper_episodes};
    /// CSV has those columns.
    #[arg(long, value_enum, default_value_t = SimFormat::Table)]
    format: SimFormat,
    /// Write the table to FILE instead of standard output.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// GAME: the file to write (an SSL log, or an MCAP with the executor's decisions on
    /// `/ssl_skills/decisions` for a `.mcap` name). Experiments: write every episode to DIR:
    /// `<episode>.log` (the rendered vision and referee as an
    /// SSL log, readable by every other subcommand), `<episode>.decisions.csv` (the executor's
    /// choice per robot per frame: `t_s` is episode time, from the start 0.5 s into the log;
    /// `log_time_ns` is that of the frame it decided on, as `frames` prints it, about 50 ms
    /// earlier: the online world model's delay) and `episodes.csv` (each episode's outcome). A recorded
    /// episode goes on 0.5 s after the judge's decision, so the log shows what became of the
    /// last kick; the outcome is the judge's.
    #[arg(long, value_name = "DIR|FILE")]
    record: Option<PathBuf>,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Let the robots see the true state instead of the rendered vision through the world
    /// model (no noise, no filter latency): separates perception from physics.
    #[arg(long)]
    perfect_vision: bool,
    /// Run the episodes in an external simulator instead (grSim, the ER-Force simulator):
    /// `udp://HOST[:PORT]`, PORT its control port (default 10300), robot commands to PORT+1
    /// (blue) and PORT+2 (yellow). Episodes then run one after another in wall-clock time and
    /// are not deterministic.
    #[arg(long, value_name = "URL")]
    simulator: Option<String>,
    /// With `--simulator`: where its vision arrives, a multicast group to join or a unicast
    /// address to bind, as `HOST:PORT` or a port alone.
    #[arg(long, default_value = "224.5.23.2:10020", value_name = "ADDR")]
    vision: String,
    /// With `--simulator`: the local interface to join the vision multicast group on.
    #[arg(long, default_value = "0.0.0.0", value_name = "IP")]
    interface: std::net::Ipv4Addr,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Which {
    Exp1,
    Exp2,
    Table4,
    All,
    Game,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ApproachArg {
    #[value(name = "A-D", alias = "ad")]
    Ad,
    #[value(name = "D-R", alias = "dr")]
    Dr,
    #[value(name = "D-M", alias = "dm")]
    Dm,
    #[value(name = "SDA", alias = "sda")]
    Sda,
}

impl ApproachArg {
    fn approach(self) -> Approach {
        match self {
            ApproachArg::Ad => Approach::AlignNonDribbling,
            ApproachArg::Dr => Approach::DribblingRotate,
            ApproachArg::Dm => Approach::DribblingMove,
            ApproachArg::Sda => Approach::Sda,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum OpponentArg {
    DriveToBall,
    ClearBall,
}

impl OpponentArg {
    fn opponent(self) -> Opponent {
        match self {
            OpponentArg::DriveToBall => Opponent::DriveToBall,
            OpponentArg::ClearBall => Opponent::ClearBall,
        }
    }
}

/// The experiments' executor: it decides with the configured labeller thresholds (P, A, E,
/// δ).
pub(super) fn experiment_executor(context: &Context) -> ExecutorParams {
    ExecutorParams {
        labels: context.config.labels.clone(),
        ..ExecutorParams::default()
    }
}

/// One episode with the CLI's perception.
pub fn run_one(
    params: &SimParams,
    executor: &ExecutorParams,
    spec: &EpisodeSpec,
    perfect_vision: bool,
    record: bool,
) -> (EpisodeResult, Option<Recording<RobotDecision>>) {
    let mut policy = ExperimentPolicy::new(spec, executor);
    if perfect_vision {
        run_episode(params, spec, &mut policy, &mut PerfectPerception, record)
    } else {
        let mut perception = VisionPerception::new(VisionPerception::online_config());
        run_episode(params, spec, &mut policy, &mut perception, record)
    }
}

/// The file stem of an episode's recording.
pub(super) fn episode_name(spec: &EpisodeSpec) -> String {
    format!(
        "{}_{}_{}mm_{}_{:04}",
        spec.cell.experiment.name().to_ascii_lowercase(),
        spec.cell.opponent.name(),
        (spec.cell.d_t_m * 1000.0).round(),
        spec.approach.name(),
        spec.index
    )
}

/// Writes an episode's packets as an SSL log and its decisions as CSV.
fn write_recording(
    dir: &Path,
    spec: &EpisodeSpec,
    recording: &Recording<RobotDecision>,
) -> anyhow::Result<()> {
    let stem = episode_name(spec);
    let log_path = dir.join(format!("{stem}.log"));
    let file =
        File::create(&log_path).with_context(|| format!("creating {}", log_path.display()))?;
    write_log(
        BufWriter::new(file),
        &recording.packets,
        WriteOptions::default(),
    )?;
    let csv_path = dir.join(format!("{stem}.decisions.csv"));
    let file =
        File::create(&csv_path).with_context(|| format!("creating {}", csv_path.display()))?;
    write_decisions(&mut BufWriter::new(file), &recording.decisions)
        .with_context(|| format!("writing {}", csv_path.display()))
}

fn write_decisions(out: &mut dyn io::Write, decisions: &[Timed<RobotDecision>]) -> io::Result<()> {
    writeln!(out, "t_s,log_time_ns,{}", RobotDecision::CSV_HEADER)?;
    for d in decisions {
        writeln!(
            out,
            "{:.4},{},{}",
            d.t_s,
            d.log_time_ns,
            d.decision.csv_fields()
        )?;
    }
    out.flush()
}

fn write_episodes(path: &Path, results: &[EpisodeResult]) -> anyhow::Result<()> {
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut out = BufWriter::new(file);
    writeln!(out, "episode,seed,outcome,steal,duration_s,kicks")?;
    for r in results {
        writeln!(
            out,
            "{},{},{},{},{:.4},{}",
            episode_name(&r.spec),
            r.spec.seed,
            serde_json::to_value(r.outcome)?.as_str().unwrap_or("?"),
            r.outcome.is_steal(),
            r.duration_s,
            r.kicks
        )?;
    }
    out.flush()?;
    Ok(())
}

fn progress_bar(visible: bool, total: u64) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_draw_target(ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{prefix:.bold} [{bar:30}] {pos}/{len} episodes ({per_sec}, {eta} left)",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix("simulate");
    bar
}

pub(super) fn run(context: &Context, args: &SimulateArgs) -> anyhow::Result<Outcome> {
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let experiments = match args.experiment {
        Which::Exp1 => vec![Experiment::Exp1],
        Which::Exp2 => vec![Experiment::Exp2],
        Which::Table4 => vec![Experiment::Table4],
        Which::All => vec![Experiment::Exp1, Experiment::Exp2, Experiment::Table4],
        Which::Game => {
            return simulate_game::run(
                context,
                args.minutes,
                args.seed,
                simulate_game::lineup(&args.speed_scale, &args.team_name),
                args.record.as_deref(),
            );
        }
    };
    let opponents: Vec<Opponent> = args.opponent.iter().map(|o| o.opponent()).collect();
    let cells: Vec<_> = experiments
        .into_iter()
        .flat_map(scenario::cells)
        .filter(|c| opponents.is_empty() || opponents.contains(&c.opponent))
        .collect();
    if cells.is_empty() {
        bail!("no cell of the chosen experiment has the chosen opponent");
    }
    let mut approaches: Vec<Approach> = args.approach.iter().map(|a| a.approach()).collect();
    if approaches.is_empty() {
        approaches = Approach::ALL.to_vec();
    }
    approaches.sort();
    approaches.dedup();
    // Checked before anything is created on disk.
    let external = args
        .simulator
        .as_deref()
        .map(|url| external_options(args, url))
        .transpose()?;
    if let Some(dir) = &args.record {
        fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let params = context.config.sim.clone();
    let executor = experiment_executor(context);
    let specs = episode_specs(&cells, &approaches, args.episodes, args.seed);
    let bar = progress_bar(context.progress_visible, specs.len() as u64);
    if let Some(external) = &external {
        let results =
            simulate_external::run_episodes(external, &specs, &executor, context.quiet, &bar)?;
        bar.finish_and_clear();
        write_table(args, &summarise(&results), true)?;
        // Table and markdown end with the note; CSV and JSON stay pure data.
        if !context.quiet && !note_in_table(args.format) {
            eprintln!("{}", simulate_external::NOTE);
        }
        return Ok(Outcome::Success);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    let record_dir = args.record.as_deref();
    let failures = std::sync::Mutex::new(Vec::new());
    let results = pool.install(|| {
        run_all(
            &specs,
            |spec| {
                let (result, recording) = run_one(
                    &params,
                    &executor,
                    spec,
                    args.perfect_vision,
                    record_dir.is_some(),
                );
                if let (Some(dir), Some(recording)) = (record_dir, recording)
                    && let Err(error) = write_recording(dir, spec, &recording)
                {
                    failures.lock().expect("no panics while held").push(error);
                }
                result
            },
            &|| bar.inc(1),
        )
    });
    bar.finish_and_clear();
    if let Some(error) = failures
        .into_inner()
        .expect("no panics while held")
        .into_iter()
        .next()
    {
        return Err(error.context("writing the recordings"));
    }
    if let Some(dir) = record_dir {
        write_episodes(&dir.join("episodes.csv"), &results)?;
    }
    write_table(args, &summarise(&results), false)?;
    if !context.quiet {
        eprintln!(
            "simulated {} episodes ({} cells × {} approaches × {}), seed {}{}",
            results.len(),
            cells.len(),
            approaches.len(),
            args.episodes,
            args.seed,
            if args.perfect_vision {
                ", perfect vision"
            } else {
                ""
            }
        );
    }
    Ok(Outcome::Success)
}

/// The external simulator's addresses from the command line; `--record`, `--threads` and
/// `--perfect-vision` belong to the embedded simulator.
fn external_options(args: &SimulateArgs, url: &str) -> anyhow::Result<External> {
    if args.record.is_some() || args.threads.is_some() || args.perfect_vision {
        bail!(
            "--record, --threads and --perfect-vision work with the embedded simulator only, \
             not with --simulator"
        );
    }
    Ok(External {
        simulator: SimulatorAddress::parse(url).context("--simulator")?,
        vision: parse_listen(&args.vision, DEFAULT_VISION).context("--vision")?,
        interface: args.interface,
    })
}

/// Whether `format` is for people, so an external run's note ends the table itself.
fn note_in_table(format: SimFormat) -> bool {
    matches!(format, SimFormat::Table | SimFormat::Markdown)
}

/// Writes the rows where `--output` says, in `--format`; for people's formats (table,
/// markdown) with a last line saying the run was external, when it was.
fn write_table(args: &SimulateArgs, rows: &[Row], external: bool) -> anyhow::Result<()> {
    let note = external && note_in_table(args.format);
    let write = |out: &mut dyn io::Write| -> io::Result<()> {
        write_rows(out, args.format, rows)?;
        if note {
            writeln!(out, "\n{}", simulate_external::NOTE)?;
        }
        out.flush()
    };
    match &args.output {
        Some(path) => {
            let file =
                File::create(path).with_context(|| format!("creating {}", path.display()))?;
            write(&mut BufWriter::new(file))?;
        }
        None => {
            let stdout = io::stdout();
            if let Err(error) = write(&mut stdout.lock())
                && error.kind() != io::ErrorKind::BrokenPipe
            {
                return Err(error.into());
            }
        }
    }
    Ok(())
}
