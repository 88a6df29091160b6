//! The whole analysis of one input, stage by stage: input → world → events → labels. This is
//! where the streaming stages meet; each stays ignorant of the others' inputs.

use std::path::Path;

use crate::config::Config;
use crate::error::{Diagnostics, WarningKind};
use crate::events::crosscheck::{CrossCheckSummary, RefereeCrossCheck};
use crate::events::heading::{HeadingWatch, MISSING_HEADINGS_WARNING};
use crate::events::team_possession::{TeamPossession, TeamPossessionTime};
use crate::events::{Event, EventDetector};
use crate::input::{LogMessage, Message};
use crate::input::{MessageStream, OpenOptions, open};
use crate::labels::labeler::NEAREST_FRAME_S;
use crate::labels::{Labeler, PossessionLabel};
use crate::world::{Frame, FrameBuilder};

/// What labelling one input produced.
#[derive(Debug)]
pub struct LabelRun {
    pub labels: Vec<PossessionLabel>,
    pub diagnostics: Diagnostics,
    /// Team names (yellow, blue) from the referee; empty when it gave none.
    pub teams: (String, String),
    /// The receive time of the input's first message (ns since the Unix epoch; `None` without
    /// messages). With the match name it tells recordings apart: a log and its MCAP conversion
    /// share it, two different games almost never do (see `label --dataset`).
    pub first_receive_ns: Option<i64>,
}

/// What [`stream_frames`] learnt about an input besides its frames.
struct Streamed {
    diagnostics: Diagnostics,
    first_receive_ns: Option<i64>,
}

/// How many frames pass between progress reports.
const PROGRESS_EVERY_FRAMES: u64 = 600;

/// A recording with no referee message in its first this many seconds is a lab recording
/// (no game controller): it is analysed as if the game were running. Fixed, not a setting: a
/// game controller publishes its state continuously, tens of times a second in official logs
/// (65.8 Hz in one, `shared/reference/ssl-protocols.md`), so one second without a message means
/// there is none.
const NO_REFEREE_GRACE_S: f64 = 1.0;

/// Watches for referee messages; without any, marks frames as running once
/// [`NO_REFEREE_GRACE_S`] has passed.
#[derive(Debug, Default)]
struct RefereeWatch {
    seen: bool,
    assumed_running: bool,
}

impl RefereeWatch {
    fn message(&mut self, message: &Message) {
        if matches!(message, Message::Referee(_)) {
            self.seen = true;
        }
    }

    fn frame(&mut self, frame: &mut Frame) {
        if !self.seen && frame.t_s >= NO_REFEREE_GRACE_S {
            self.assumed_running = true;
        }
        if self.assumed_running && !self.seen {
            frame.referee.running = true;
        }
    }

    /// The warning to give at the end, if the game was assumed to run.
    fn warning(&self) -> Option<String> {
        self.assumed_running.then(|| {
            format!(
                "no referee messages in the first {NO_REFEREE_GRACE_S:.0} s: analysed as if the \
                 game were running from then on (a recording without a game controller)"
            )
        })
    }
}

/// The match name of an input: its file name without directories and the extensions
/// `.log`, `.gz`, `.mcap`, `.csv`, `.parquet`.
pub fn match_name(path: &Path) -> String {
    let mut name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "stdin".into());
    for ext in [".gz", ".log", ".mcap", ".csv", ".parquet"] {
        if let Some(stripped) = name.strip_suffix(ext) {
            name = stripped.to_owned();
        }
    }
    name
}

/// Streams an input through the world model: `on_message` sees every message, `on_frame`
/// every frame (in order), `on_progress` the bytes read so far and the input's size. Returns the
/// input's diagnostics and first receive time.
fn stream_frames(
    path: &Path,
    options: &OpenOptions,
    config: &Config,
    on_progress: &mut dyn FnMut(u64, Option<u64>),
    on_message: &mut dyn FnMut(&LogMessage),
    on_frame: &mut dyn FnMut(Frame),
) -> anyhow::Result<Streamed> {
    let records =
        open(path, options.clone()).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let total = records.info().file_bytes;
    let mut messages = MessageStream::new(records);
    let mut builder = FrameBuilder::new(config.world.clone());
    let mut referee = RefereeWatch::default();
    let mut headings = HeadingWatch::default();
    let mut missing_headings = false;
    let mut frames = 0u64;
    let mut first_receive_ns = None;
    while let Some(message) = messages.next() {
        first_receive_ns.get_or_insert(message.receive_ns);
        on_message(&message);
        referee.message(&message.message);
        builder.push(&message);
        while let Some(mut frame) = builder.pop_frame() {
            referee.frame(&mut frame);
            missing_headings |= headings.push(&mut frame);
            on_frame(frame);
            frames += 1;
            if frames.is_multiple_of(PROGRESS_EVERY_FRAMES) {
                on_progress(messages.records().bytes_consumed(), total);
            }
        }
    }
    builder.finish();
    while let Some(mut frame) = builder.pop_frame() {
        referee.frame(&mut frame);
        missing_headings |= headings.push(&mut frame);
        on_frame(frame);
    }
    on_progress(messages.records().bytes_consumed(), total);
    let mut diagnostics = messages.into_records().into_diagnostics();
    // The world model's own warnings (geometry guessed, tracker source switched, …) and the
    // missing referee belong with the input's warnings: every subcommand prints those.
    let world_warnings = builder.stats().warnings.into_iter();
    for warning in world_warnings.chain(referee.warning()) {
        diagnostics.warn(WarningKind::Assumption, None, warning);
    }
    // Frames reach the caller with headings restored (see `HeadingWatch`), warned of once.
    if missing_headings {
        let warning = MISSING_HEADINGS_WARNING.to_owned();
        diagnostics.warn(WarningKind::Analysis, None, warning);
    }
    Ok(Streamed {
        diagnostics,
        first_receive_ns,
    })
}

/// Labels every possession of an input. `on_progress` gets the bytes read so far and the
/// input's size.
pub fn label_log(
    path: &Path,
    options: &OpenOptions,
    config: &Config,
    on_progress: &mut dyn FnMut(u64, Option<u64>),
) -> anyhow::Result<LabelRun> {
    label_log_observed(path, options, config, on_progress, &mut |_| {}, &mut |_| {})
}

/// [`label_log`], also handing every frame of the world model and every event the detector
/// settled to the caller, as the labeller sees them (`validate` compares them with the truth).
pub fn label_log_observed(
    path: &Path,
    options: &OpenOptions,
    config: &Config,
    on_progress: &mut dyn FnMut(u64, Option<u64>),
    on_frame: &mut dyn FnMut(&Frame),
    on_event: &mut dyn FnMut(&Event),
) -> anyhow::Result<LabelRun> {
    let mut labelling = FrameLabelling::new(match_name(path), config);
    let Streamed {
        mut diagnostics,
        first_receive_ns,
    } = stream_frames(
        path,
        options,
        config,
        on_progress,
        &mut |_| {},
        &mut |frame| {
            on_frame(&frame);
            labelling.push(frame, on_event);
        },
    )?;
    let labelled = labelling.finish(on_event);
    diagnostics.unlabelled_possessions += labelled.unlabelled;
    for message in labelled.warnings {
        diagnostics.warn(WarningKind::Analysis, None, message);
    }
    Ok(LabelRun {
        labels: labelled.labels,
        diagnostics,
        teams: labelled.teams,
        first_receive_ns,
    })
}

/// The event and label stages over a stream of frames, whatever made them: the world model
/// from a log ([`label_log_observed`]) or a simulator's true state (`validate --true-frames`).
pub struct FrameLabelling {
    detector: EventDetector,
    labeler: Labeler,
    events: Vec<Event>,
    teams: (String, String),
}

/// What [`FrameLabelling::finish`] hands back.
#[derive(Debug)]
pub struct FramesLabelled {
    pub labels: Vec<PossessionLabel>,
    /// Team names (yellow, blue) from the frames' referee state; empty when it gave none.
    pub teams: (String, String),
    /// Possessions that could not be labelled (each is also one of `warnings`).
    pub unlabelled: u64,
    /// The analysis warnings: recording gaps and the possessions not labelled.
    pub warnings: Vec<String>,
}

impl FrameLabelling {
    pub fn new(match_name: impl Into<String>, config: &Config) -> Self {
        FrameLabelling {
            detector: EventDetector::new(config.events.clone()),
            labeler: Labeler::new(match_name, config.events.clone(), config.labels.clone()),
            events: Vec::new(),
            teams: (String::new(), String::new()),
        }
    }

    /// Takes the next frame; `on_event` sees every event the detector settles at it.
    pub fn push(&mut self, frame: Frame, on_event: &mut dyn FnMut(&Event)) {
        self.detector.push(&frame, &mut self.events);
        if !frame.referee.yellow_name.is_empty() {
            self.teams = (
                frame.referee.yellow_name.clone(),
                frame.referee.blue_name.clone(),
            );
        }
        self.labeler.push_frame(frame);
        self.hand_on(on_event);
    }

    /// Ends the stream: settles what is open and labels every possession.
    pub fn finish(mut self, on_event: &mut dyn FnMut(&Event)) -> FramesLabelled {
        self.detector.finish(&mut self.events);
        self.hand_on(on_event);
        let mut warnings = gap_warnings(&self.detector);
        let labels = self.labeler.finish();
        let unlabelled = self.labeler.unlabelled();
        for missing in unlabelled {
            warnings.push(format!(
                "the possession of {} {} from {:.3} to {:.3} s could not be labelled: {} \
                 (nearest frame allowed {NEAREST_FRAME_S} s away)",
                missing.robot.team.name(),
                missing.robot.id,
                missing.t_start_s,
                missing.t_end_s,
                missing.reason,
            ));
        }
        FramesLabelled {
            labels,
            teams: self.teams,
            unlabelled: unlabelled.len() as u64,
            warnings,
        }
    }

    fn hand_on(&mut self, on_event: &mut dyn FnMut(&Event)) {
        for event in self.events.drain(..) {
            on_event(&event);
            self.labeler.push_event(&event);
        }
    }
}

/// One warning per recording gap the detector met (and one for those not kept).
fn gap_warnings(detector: &EventDetector) -> Vec<String> {
    let mut warnings: Vec<String> = detector
        .gaps()
        .iter()
        .map(|gap| {
            format!(
                "recording gap: no ball or robot from {:.3} s to {:.3} s ({:.1} s); whatever \
                 was open (a kick in flight, a possession) ended at {:.3} s as `gap`, nothing \
                 is carried across",
                gap.from.t_s,
                gap.to_s,
                gap.duration_s(),
                gap.from.t_s
            )
        })
        .collect();
    let hidden = detector.gap_count() - detector.gaps().len() as u64;
    if hidden > 0 {
        warnings.push(format!(
            "{hidden} more recording gaps, handled the same way"
        ));
    }
    warnings
}

/// What event detection on one input produced.
#[derive(Debug)]
pub struct EventRun {
    /// Every event, in the order the detector settled them.
    pub events: Vec<Event>,
    /// How our events compare with the referee's game events and the tracker's kicks.
    pub crosscheck: CrossCheckSummary,
    /// Time in each team-possession state while the game ran.
    pub team_possession: TeamPossessionTime,
    pub diagnostics: Diagnostics,
}

/// Finds every event of an input.
pub fn detect_events(
    path: &Path,
    options: &OpenOptions,
    config: &Config,
    on_progress: &mut dyn FnMut(u64, Option<u64>),
) -> anyhow::Result<EventRun> {
    let mut detector = EventDetector::new(config.events.clone());
    let mut crosscheck = RefereeCrossCheck::default();
    let mut team_possession = TeamPossession::default();
    let mut events = Vec::new();
    let Streamed {
        mut diagnostics, ..
    } = stream_frames(
        path,
        options,
        config,
        on_progress,
        &mut |message| match &message.message {
            Message::Referee(referee) => crosscheck.push_referee(referee, message.receive_ns),
            Message::Tracker(packet) => crosscheck.push_tracker(packet, message.receive_ns),
            _ => {}
        },
        &mut |frame| {
            team_possession.push(&frame, &config.events);
            detector.push(&frame, &mut events);
        },
    )?;
    detector.finish(&mut events);
    for message in gap_warnings(&detector) {
        diagnostics.warn(WarningKind::Analysis, None, message);
    }
    for event in &events {
        crosscheck.push_event(event);
    }
    Ok(EventRun {
        events,
        crosscheck: crosscheck.summary(),
        team_possession: team_possession.time(),
        diagnostics,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn match_names_drop_folders_and_extensions() {
        assert_eq!(
            match_name(Path::new("a/b/2025-07-15_GROUP_A-vs-B.log.gz")),
            "2025-07-15_GROUP_A-vs-B"
        );
        assert_eq!(match_name(Path::new("x.mcap")), "x");
        assert_eq!(match_name(Path::new("p.parquet")), "p");
    }
}
