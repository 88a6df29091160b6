//! `ssl-skills validate`: plays a free-play game in the embedded simulator, records it,
//! re-labels the recording through the normal label pipeline (frames of the world model from
//! the rendered vision, not the simulator's state) and reports how the labels agree with the
//! executor's truth ([`crate::validation`]). With `--experiments` it does the same with the
//! paper's EXP1 and EXP2 episodes, one recording per episode
//! ([`crate::validation::experiments`]). Exits 1 when a target of issue #15 is missed, so it
//! works as a check.

use std::fs::File;
use std::io::{self, BufWriter, Write as _};
use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};
use clap::Args;

use super::simulate::{episode_name, experiment_executor, run_one};
use super::simulate_game::{play, write_game, write_log};
use super::{Context, Outcome, VERSION};
use crate::events::{Event, Kick};
use crate::input::{OpenOptions, WriteOptions};
use crate::output::validation_table::{ValidationFormat, write_report};
use crate::pipeline::{FrameLabelling, label_log_observed};
use crate::sim::game::Game;
use crate::sim::game::lineup::Lineup;
use crate::sim::scenario::{self, Approach, Experiment};
use crate::sim::vision::EPOCH_NS;
use crate::sim::{episode_specs, run_all};
use crate::validation::experiments::{
    EpisodeCheck, ExperimentsReport, check_episode, episode_truth,
};
use crate::validation::{FrameComparer, FrameSource, Labelled, RunInfo, compare};
use crate::world::Frame;

#[derive(Debug, Args)]
pub(super) struct ValidateArgs {
    /// Simulated playing time (min, two halves). A minute takes a few seconds.
    #[arg(long, default_value_t = 2.0, value_name = "N")]
    minutes: f64,
    /// Seed of the game (noise, planners) and of the episodes: the same seed gives the same
    /// figures.
    #[arg(long, default_value_t = 1, value_name = "N")]
    seed: u64,
    /// Output format: a table, JSON (one object: seed, minutes, version, every figure, the
    /// confusion matrices, the Table 1 cells and the targets) or markdown.
    #[arg(long, value_enum, default_value_t = ValidationFormat::Table)]
    format: ValidationFormat,
    /// Keep the recording here (an SSL log) instead of a temporary file.
    #[arg(long, value_name = "FILE")]
    record: Option<PathBuf>,
    /// Also run the paper's EXP1 and EXP2 episodes (every cell, A-D, D-R and D-M forced and
    /// the SDA), record and re-label each, and check the labels of ρ's possessions against
    /// the skill it executed and its pass against the judge (JSON: `experiments`).
    #[arg(long)]
    experiments: bool,
    /// With `--experiments`: episodes per cell and approach (8 cells × 4 approaches each).
    #[arg(long, default_value_t = 2, value_name = "N")]
    episodes: u32,
    /// Label the simulator's true state at every frame instead of the recording's vision:
    /// no camera noise, no world model. What still disagrees is a difference of definition
    /// between the labeller and the executor, not of perception.
    #[arg(long)]
    true_frames: bool,
}

pub(super) fn run(context: &Context, args: &ValidateArgs) -> anyhow::Result<Outcome> {
    if args.experiments && args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let source = if args.true_frames {
        FrameSource::TrueFrames
    } else {
        FrameSource::Vision
    };
    let mut labelling = args
        .true_frames
        .then(|| TrueFrameLabelling::new(&format!("validate-{}", args.seed), context));
    let game = play(
        context,
        args.minutes,
        args.seed,
        Lineup::default(),
        &mut |frame| {
            if let Some(labelling) = &mut labelling {
                labelling.push(frame);
            }
        },
    )?;
    let mut frames = FrameComparer::new(&game.truth.frames, 0.0, context.config.labels.clone());
    let labelled = match labelling {
        Some(labelling) => Ok(labelling.finish()),
        None => relabel_recording(context, &game, args, &mut frames),
    };
    let info = RunInfo {
        seed: args.seed,
        minutes: args.minutes,
        version: VERSION.to_owned(),
        source,
    };
    let mut report = compare(&info, &game.truth, &labelled?, &frames);
    if args.experiments {
        report.add_experiments(experiments(context, args.episodes, args.seed, source)?);
    }
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    write_report(&mut out, args.format, &report)?;
    out.flush()?;
    Ok(if report.all_targets_met {
        Outcome::Success
    } else {
        Outcome::Failed
    })
}

/// Records the game (at `--record`, or in a temporary file) and labels the recording.
fn relabel_recording(
    context: &Context,
    game: &Game,
    args: &ValidateArgs,
    frames: &mut FrameComparer<'_>,
) -> anyhow::Result<Labelled> {
    let processing_s = context.config.sim.vision.processing_s;
    let temporary = args
        .record
        .is_none()
        .then(|| temporary_path(&format!("{}", args.seed)));
    let path = args
        .record
        .clone()
        .or_else(|| temporary.clone())
        .expect("one of the two");
    write_game(&path, game, processing_s).with_context(|| format!("writing {}", path.display()))?;
    let labelled = relabel(context, &path, frames);
    if let Some(temporary) = &temporary {
        // Best effort: a temporary file left behind is only litter.
        let _ = std::fs::remove_file(temporary);
    }
    labelled
}

/// The event and label stages over the simulator's true frames, as they come
/// (`--true-frames`); the simulated clock is the frames' clock, so no offset.
struct TrueFrameLabelling {
    labelling: FrameLabelling,
    kicks: Vec<Kick>,
}

impl TrueFrameLabelling {
    fn new(name: &str, context: &Context) -> Self {
        TrueFrameLabelling {
            labelling: FrameLabelling::new(name, &context.config),
            kicks: Vec::new(),
        }
    }

    fn push(&mut self, frame: &Frame) {
        let kicks = &mut self.kicks;
        self.labelling
            .push(frame.clone(), &mut |event| keep_kick(event, kicks));
    }

    /// Ends the stream. P and A per frame are not compared: on the true frames both sides
    /// would evaluate the same predicates on the same state.
    fn finish(mut self) -> Labelled {
        let kicks = &mut self.kicks;
        let labelled = self.labelling.finish(&mut |event| keep_kick(event, kicks));
        Labelled {
            kicks: self.kicks,
            labels: labelled.labels,
            offset_s: 0.0,
        }
    }
}

/// Keeps the detector's kicks (what `validate` matches against the true ones).
fn keep_kick(event: &Event, kicks: &mut Vec<Kick>) {
    if let Event::Kick(kick) = event {
        kicks.push(kick.clone());
    }
}

/// A file in the temporary directory for one recording of this process.
fn temporary_path(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!(
        "ssl-skills-validate-{}-{name}.log",
        std::process::id()
    ))
}

/// Labels the recording at `path` through the normal label pipeline, handing every frame of
/// the world model to `frames` and keeping the detector's kicks.
fn relabel(
    context: &Context,
    path: &Path,
    frames: &mut FrameComparer<'_>,
) -> anyhow::Result<Labelled> {
    let processing_s = context.config.sim.vision.processing_s;
    let mut kicks = Vec::new();
    // The recording's clock starts at its first message; the simulated clock at the capture
    // of the first frame, `processing_s` earlier. Known after the first message, before any
    // frame: the comparer takes it from the first frame's receive time.
    let mut offset_s = None;
    let labelled = label_log_observed(
        path,
        &OpenOptions::default(),
        &context.config,
        &mut |_, _| {},
        &mut |frame| {
            let offset = *offset_s.get_or_insert_with(|| {
                (frame.log_time_ns - EPOCH_NS) as f64 * 1e-9 - processing_s - frame.t_s
            });
            frames.set_offset(offset);
            frames.push(frame);
        },
        &mut |event| keep_kick(event, &mut kicks),
    )?;
    Ok(Labelled {
        kicks,
        labels: labelled.labels,
        offset_s: offset_s.unwrap_or(0.0),
    })
}

/// The EXP1 and EXP2 episodes, `episodes` per cell and approach, each recorded, re-labelled
/// and checked (in parallel; the figures do not depend on the thread count).
fn experiments(
    context: &Context,
    episodes: u32,
    seed: u64,
    source: FrameSource,
) -> anyhow::Result<ExperimentsReport> {
    let cells: Vec<_> = [Experiment::Exp1, Experiment::Exp2]
        .into_iter()
        .flat_map(scenario::cells)
        .collect();
    let specs = episode_specs(&cells, &Approach::ALL, episodes, seed);
    let params = context.config.sim.clone();
    let executor = experiment_executor(context);
    let checks: Vec<anyhow::Result<EpisodeCheck>> = run_all(
        &specs,
        |spec| {
            let (result, recording) = run_one(&params, &executor, spec, false, true);
            let recording = recording.expect("asked to record");
            let truth = episode_truth(&recording, &context.config.events, &context.config.labels);
            let mut frames = FrameComparer::new(&truth.frames, 0.0, context.config.labels.clone());
            let labelled = match source {
                FrameSource::TrueFrames => {
                    let mut labelling = TrueFrameLabelling::new(&episode_name(spec), context);
                    recording.truth.iter().for_each(|f| labelling.push(f));
                    Ok(labelling.finish())
                }
                FrameSource::Vision => {
                    let path = temporary_path(&format!("{seed}-{}", episode_name(spec)));
                    let written = File::create(&path)
                        .map_err(anyhow::Error::from)
                        .and_then(|file| {
                            write_log(
                                BufWriter::new(file),
                                &recording.packets,
                                WriteOptions::default(),
                            )
                        })
                        .with_context(|| format!("writing {}", path.display()));
                    let labelled = written.and_then(|()| relabel(context, &path, &mut frames));
                    // Best effort, as for the game's recording.
                    let _ = std::fs::remove_file(&path);
                    labelled
                }
            };
            Ok(check_episode(
                spec.cell.experiment,
                spec.approach,
                result.outcome,
                &truth,
                &recording.kicks,
                &labelled?,
                &frames,
            ))
        },
        &|| {},
    );
    let checks = checks.into_iter().collect::<anyhow::Result<Vec<_>>>()?;
    let names = cells
        .iter()
        .map(|c| {
            format!(
                "{} {} {}mm",
                c.experiment.name(),
                c.opponent.name(),
                (c.d_t_m * 1000.0).round()
            )
        })
        .collect();
    Ok(ExperimentsReport::new(episodes, names, &checks))
}
