//! `ssl-skills events`: touches, kicks, possessions, passes and shots of one log as a table
//! (CSV, Parquet or JSON lines), with a summary on standard error: counts, team possession and
//! the cross-check against the referee's game events.

use std::path::PathBuf;

use clap::Args;

use super::{Context, Outcome, WindowArgs, progress};
use crate::events::Event;
use crate::output::events_table::{self, EventRow};
use crate::pipeline::detect_events;

#[derive(Debug, Args)]
pub(super) struct EventsArgs {
    /// The log or MCAP recording (`-` reads standard input).
    #[arg(value_name = "LOG")]
    input: PathBuf,
    /// Where to write the table: `.csv`, `.parquet`, `.jsonl`; `-` is CSV on standard output.
    #[arg(short, long, value_name = "FILE", default_value = "-")]
    output: PathBuf,
    #[command(flatten)]
    window: WindowArgs,
}

pub(super) fn run(context: &Context, args: &EventsArgs) -> anyhow::Result<Outcome> {
    let options = context.input_options(&args.window);
    let label = args.input.display().to_string();
    let bar = progress::for_input(context.progress_visible, &label, None);
    let mut on_progress = |done: u64, total: Option<u64>| {
        if let Some(total) = total {
            bar.set_length(total);
        }
        bar.set_position(done);
    };
    let run = match detect_events(&args.input, &options, &context.config, &mut on_progress) {
        Ok(run) => run,
        Err(error) => {
            bar.finish_and_clear();
            eprintln!("error: {error:#}");
            return Ok(Outcome::Failed);
        }
    };
    bar.finish_and_clear();
    let mut rows: Vec<EventRow> = run.events.iter().flat_map(events_table::rows).collect();
    rows.sort_by(|a, b| a.log_time_ns.cmp(&b.log_time_ns).then(a.kind.cmp(b.kind)));
    events_table::write(&args.output, &rows)?;
    if !context.quiet {
        let count = |f: fn(&Event) -> bool| run.events.iter().filter(|e| f(e)).count();
        let time = run.team_possession;
        let running = time.yellow_s + time.blue_s + time.contested_s + time.nobody_s;
        let share = |s: f64| {
            if running > 0.0 {
                100.0 * s / running
            } else {
                0.0
            }
        };
        let check = run.crosscheck;
        eprintln!(
            "{label}: {} touches, {} kicks, {} possessions; team possession yellow {:.0} %, blue {:.0} %, contested {:.0} %, nobody {:.0} % of {running:.1} s running; cross-checks: ball left field by the robot we saw last {}/{}, goals {}/{}, tracker kicks we found {}/{}",
            count(|e| matches!(e, Event::Touch(_))),
            count(|e| matches!(e, Event::Kick(_))),
            count(|e| matches!(e, Event::Possession(_))),
            share(time.yellow_s),
            share(time.blue_s),
            share(time.contested_s),
            share(time.nobody_s),
            check.ball_left_field_agree,
            check.ball_left_field,
            check.goals_agree,
            check.goals,
            check.tracker_kicks_agree,
            check.tracker_kicks,
        );
    }
    Ok(context.report(&args.input, &run.diagnostics))
}
