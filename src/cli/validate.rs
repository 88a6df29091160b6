//! `ssl-skills validate`: plays a free-play game in the embedded simulator, records it,
//! re-labels the recording through the normal label pipeline (frames of the world model from
//! the rendered vision, not the simulator's state) and reports how the labels agree with the
//! executor's truth ([`crate::validation`]). Exits 1 when a target of issue #15 is missed, so
//! it works as a check.

use std::io::{self, BufWriter, Write as _};
use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use super::simulate_game::{play, write_game};
use super::{Context, Outcome, VERSION};
use crate::events::Event;
use crate::input::OpenOptions;
use crate::output::validation_table::{ValidationFormat, write_report};
use crate::pipeline::label_log_observed;
use crate::sim::game::lineup::Lineup;
use crate::sim::vision::EPOCH_NS;
use crate::validation::{FrameComparer, Labelled, RunInfo, compare};

#[derive(Debug, Args)]
pub(super) struct ValidateArgs {
    /// Simulated playing time (min, two halves). A minute takes a few seconds.
    #[arg(long, default_value_t = 2.0, value_name = "N")]
    minutes: f64,
    /// Seed of the game (noise, planners): the same seed gives the same figures.
    #[arg(long, default_value_t = 1, value_name = "N")]
    seed: u64,
    /// Output format: a table, JSON (one object: seed, minutes, version, every figure, the
    /// confusion matrices, the Table 1 cells and the targets) or markdown.
    #[arg(long, value_enum, default_value_t = ValidationFormat::Table)]
    format: ValidationFormat,
    /// Keep the recording here (an SSL log) instead of a temporary file.
    #[arg(long, value_name = "FILE")]
    record: Option<PathBuf>,
}

pub(super) fn run(context: &Context, args: &ValidateArgs) -> anyhow::Result<Outcome> {
    let game = play(context, args.minutes, args.seed, Lineup::default())?;
    let processing_s = context.config.sim.vision.processing_s;
    let temporary = args.record.is_none().then(|| {
        std::env::temp_dir().join(format!(
            "ssl-skills-validate-{}-{}.log",
            std::process::id(),
            args.seed
        ))
    });
    let path = args
        .record
        .clone()
        .or_else(|| temporary.clone())
        .expect("one of the two");
    write_game(&path, &game, processing_s)
        .with_context(|| format!("writing {}", path.display()))?;
    let mut frames = FrameComparer::new(&game.truth.frames, 0.0, context.config.labels.clone());
    let mut kicks = Vec::new();
    // The recording's clock starts at its first message; the simulated clock at the capture
    // of the first frame, `processing_s` earlier. Known after the first message, before any
    // frame: the comparer takes it from the first frame's receive time.
    let mut offset_s = None;
    let labelled = label_log_observed(
        &path,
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
        &mut |event| {
            if let Event::Kick(kick) = event {
                kicks.push(kick.clone());
            }
        },
    );
    if let Some(temporary) = &temporary {
        // Best effort: a temporary file left behind is only litter.
        let _ = std::fs::remove_file(temporary);
    }
    let labelled = Labelled {
        kicks,
        labels: labelled?.labels,
        offset_s: offset_s.unwrap_or(0.0),
    };
    let info = RunInfo {
        seed: args.seed,
        minutes: args.minutes,
        version: VERSION.to_owned(),
    };
    let report = compare(&info, &game.truth, &labelled, &frames);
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
