//! The realism reference log (issue #12: chips, camera seams, a stray ball, misreads, two
//! trackers of which one falls silent, clock offsets) on the tracker and on the vision path:
//! kicks, chips, pass outcomes, possessions and maneuvers against its truth, with the issue's
//! targets. The world-model accuracy on it is in `it_world`.
//!
//! The log is 20 MB: each path reads it once per test binary ([`run`]) and every test of that
//! path shares the frames, events and labels.

use std::sync::OnceLock;

use ssl_skills::config::Config;
use ssl_skills::events::{EventDetector, Kick, Possession};
use ssl_skills::input::{MessageStream, OpenOptions, open};
use ssl_skills::labels::{Labeler, PossessionLabel};
use ssl_skills::world::{Frame, SourceChoice, WorldConfig, frames};

use crate::common::reference;
use crate::it_events::{Scores, scores_of, split};
use crate::it_labels::{matched_of, scores_of as label_scores};

const LOG: &str = "realism-11v11.log.gz";

/// Issue #12's targets, the same as the old reference logs': kicks precision and recall, chip
/// kicks flagged, pass outcomes, possessions precision and recall, maneuver accuracy.
const KICKS: f64 = 0.98;
const CHIPS_FLAGGED: f64 = 0.9;
const PASS_OUTCOMES: f64 = 0.95;
const POSSESSIONS: f64 = 0.95;
const MANEUVER: f64 = 0.90;

/// One path's frames, events and labels on the realism log.
pub struct Run {
    pub frames: Vec<Frame>,
    pub kicks: Vec<Kick>,
    pub possessions: Vec<Possession>,
    pub labels: Vec<PossessionLabel>,
}

/// The realism log through one source (tracker or vision), read once per test binary.
pub fn run(source: SourceChoice) -> &'static Run {
    static TRACKER: OnceLock<Run> = OnceLock::new();
    static VISION: OnceLock<Run> = OnceLock::new();
    let cell = match source {
        SourceChoice::Vision => &VISION,
        _ => &TRACKER,
    };
    cell.get_or_init(|| read(source))
}

fn read(source: SourceChoice) -> Run {
    let records = open(&reference(LOG), OpenOptions::default()).expect("opens");
    let world = WorldConfig {
        source,
        ..Default::default()
    };
    let config = Config::default();
    let mut detector = EventDetector::new(config.events.clone());
    let mut labeler = Labeler::new("realism-11v11", config.events.clone(), config.labels);
    let mut all = Vec::new();
    let mut events = Vec::new();
    let mut kept = Vec::new();
    for frame in frames(MessageStream::new(records), &world) {
        detector.push(&frame, &mut events);
        labeler.push_frame(frame.clone());
        for event in events.drain(..) {
            labeler.push_event(&event);
            all.push(event);
        }
        kept.push(frame);
    }
    detector.finish(&mut events);
    for event in events.drain(..) {
        labeler.push_event(&event);
        all.push(event);
    }
    let (kicks, possessions) = split(all);
    Run {
        frames: kept,
        kicks,
        possessions,
        labels: labeler.finish(),
    }
}

fn scores(source: SourceChoice) -> Scores {
    let run = run(source);
    scores_of(LOG, &run.kicks, &run.possessions)
}

fn check_kicks(s: &Scores) {
    assert!(
        s.kick_precision >= KICKS && s.kick_recall >= KICKS,
        "kicks: precision {:.3}, recall {:.3}",
        s.kick_precision,
        s.kick_recall
    );
}

fn check_chips(s: &Scores) {
    let (flagged, chips) = s.chips;
    assert!(chips > 0);
    assert!(
        flagged as f64 >= CHIPS_FLAGGED * chips as f64,
        "chips flagged {flagged}/{chips}"
    );
}

fn check_passes(s: &Scores) {
    assert!(
        s.pass_outcomes >= PASS_OUTCOMES,
        "pass outcomes {:.3}",
        s.pass_outcomes
    );
}

fn check_possessions(s: &Scores) {
    assert!(
        s.possession_precision >= POSSESSIONS && s.possession_recall >= POSSESSIONS,
        "possessions: precision {:.3}, recall {:.3}",
        s.possession_precision,
        s.possession_recall
    );
}

fn check_maneuver(source: SourceChoice) {
    let (truth, ours) = matched_of(LOG, &run(source).labels);
    let (maneuver, _) = label_scores(LOG, &truth, &ours);
    assert!(maneuver >= MANEUVER, "maneuver {maneuver:.3}");
}

#[test]
fn tracker_kicks_on_realism_11v11() {
    check_kicks(&scores(SourceChoice::Tracker));
}

#[test]
fn tracker_chips_on_realism_11v11() {
    check_chips(&scores(SourceChoice::Tracker));
}

#[test]
fn tracker_pass_outcomes_on_realism_11v11() {
    check_passes(&scores(SourceChoice::Tracker));
}

#[test]
fn tracker_possessions_on_realism_11v11() {
    check_possessions(&scores(SourceChoice::Tracker));
}

#[test]
fn tracker_maneuver_on_realism_11v11() {
    check_maneuver(SourceChoice::Tracker);
}

#[test]
fn vision_kicks_on_realism_11v11() {
    check_kicks(&scores(SourceChoice::Vision));
}

#[test]
fn vision_chips_on_realism_11v11() {
    check_chips(&scores(SourceChoice::Vision));
}

#[test]
fn vision_pass_outcomes_on_realism_11v11() {
    check_passes(&scores(SourceChoice::Vision));
}

#[test]
fn vision_possessions_on_realism_11v11() {
    check_possessions(&scores(SourceChoice::Vision));
}

#[test]
fn vision_maneuver_on_realism_11v11() {
    check_maneuver(SourceChoice::Vision);
}
