//! The labeller checked against a game whose decisions are known: what `ssl-skills validate`
//! reports. The truth comes from the embedded simulator and the executor
//! ([`crate::sim::game::truth::GameTruth`]); the other side is what the normal label pipeline
//! made of the game's recording (frames of the world model from the rendered vision, the
//! detector's kicks, the labelled possessions). Stage beside `stats`: it uses events, labels
//! and stats types and the truth's, and does no I/O (the CLI records and re-reads the game).
//!
//! Every figure is a share of the truth's items (recall-like) or of the labeller's
//! (precision); see `docs/validation.md` for the definitions and the targets (issue #15).

pub mod experiments;
pub mod matching;
pub mod table1;

use serde::Serialize;

use crate::events::{Kick, KickOutcome, KickTarget};
use crate::labels::predicates::threat_and_aligned;
use crate::labels::{LabelConfig, PossessionLabel};
use crate::sim::game::teams::Intent;
use crate::sim::game::truth::{FrameTruth, GameTruth, TargetRef};
use crate::world::{Frame, RobotKey, Team};
use matching::{Confusion, KICK_MATCH_S, POSSESSION_MATCH_S, Timed, match_items, ratio};

/// Per-frame P and A: the true frame matches the perceived frame of the same capture time
/// within half a 60 Hz frame.
const FRAME_MATCH_S: f64 = 0.5 / 60.0;

/// Compares P and A of every SDA robot on the perceived frames with their true values, frame
/// by frame, as the perceived frames stream past.
#[derive(Debug)]
pub struct FrameComparer<'a> {
    truth: &'a [FrameTruth],
    next: usize,
    /// Simulated time minus the recording's frame time (s).
    offset_s: f64,
    config: LabelConfig,
    pub compared: u64,
    pub threat_agree: u64,
    pub aligned_agree: u64,
}

impl<'a> FrameComparer<'a> {
    pub fn new(truth: &'a [FrameTruth], offset_s: f64, config: LabelConfig) -> Self {
        FrameComparer {
            truth,
            next: 0,
            offset_s,
            config,
            compared: 0,
            threat_agree: 0,
            aligned_agree: 0,
        }
    }

    /// Sets the simulated time minus the recording's frame time (s).
    pub fn set_offset(&mut self, offset_s: f64) {
        self.offset_s = offset_s;
    }

    /// One perceived frame (in time order). A truth entry with no perceived frame counts as
    /// compared when the first later frame passes it, and disagrees on both.
    pub fn push(&mut self, frame: &Frame) {
        let t = frame.t_s + self.offset_s;
        while let Some(entry) = self.truth.get(self.next) {
            if entry.t_s > t + FRAME_MATCH_S {
                break;
            }
            self.next += 1;
            self.compared += 1;
            if entry.t_s < t - FRAME_MATCH_S {
                continue;
            }
            if let Some((threat, aligned)) = self.perceived(frame, entry) {
                self.threat_agree += u64::from(threat == entry.threat);
                self.aligned_agree += u64::from(aligned == entry.aligned);
            }
        }
    }

    fn perceived(&self, frame: &Frame, entry: &FrameTruth) -> Option<(bool, bool)> {
        let me = frame.robot(entry.robot)?;
        let ball = frame.ball?;
        let p_t = match entry.target {
            TargetRef::Robot(key) => frame.robot(key)?.pos,
            TargetRef::Goal(sign) => {
                nalgebra::Vector2::new(sign * frame.geometry.field_length_m / 2.0, 0.0)
            }
        };
        Some(threat_and_aligned(
            frame,
            entry.robot.team,
            me.pos,
            ball.pos,
            p_t,
            &self.config,
        ))
    }
}

/// What the labeller made of the recording, on the simulated clock.
#[derive(Clone, Debug)]
pub struct Labelled {
    /// The detector's kicks.
    pub kicks: Vec<Kick>,
    pub labels: Vec<PossessionLabel>,
    /// Simulated time minus the recording's time (s).
    pub offset_s: f64,
}

/// One checked target.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetCheck {
    pub metric: &'static str,
    pub value: Option<f64>,
    pub target: f64,
    /// Met: the value is known and at least the target.
    pub met: bool,
}

/// Everything `validate` reports (the JSON has exactly these fields).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ValidationReport {
    pub seed: u64,
    pub minutes: f64,
    /// `ssl-skills` version (and commit, when built from git).
    pub version: String,
    /// What the labeller read: `vision` (the recording) or `true-frames`.
    pub source: FrameSource,
    pub frames_compared: u64,
    pub p_frame_agreement: Option<f64>,
    pub a_frame_agreement: Option<f64>,
    pub possessions_true: u64,
    pub possessions_labelled: u64,
    pub possessions_matched: u64,
    pub possession_precision: Option<f64>,
    pub possession_recall: Option<f64>,
    /// Over true possessions with an executed skill; unmatched count as wrong.
    pub maneuver_accuracy: Option<f64>,
    pub maneuver_confusion: Confusion,
    /// The same over the true possessions that ended in a kick (the skill ran to its end).
    pub maneuver_accuracy_kicked: Option<f64>,
    pub maneuver_confusion_kicked: Confusion,
    /// Over true possessions the SDA started; unmatched count as wrong.
    pub sda_accuracy: Option<f64>,
    pub sda_confusion: Confusion,
    pub kicks_true: u64,
    /// Kicker firings whose ball never left (not kicks; see `GameTruth::blocked_kicks`).
    pub kicks_blocked_at_once: u64,
    pub kicks_detected: u64,
    pub kicks_matched: u64,
    pub kick_precision: Option<f64>,
    pub kick_recall: Option<f64>,
    /// Pass / shot / clear of every true kick (unmatched count as wrong).
    pub kick_target_accuracy: Option<f64>,
    pub kick_target_confusion: Confusion,
    pub passes_true: u64,
    /// Rows: the true outcome of each true pass; columns: the detected kick's, or unmatched.
    pub pass_outcome_confusion: Confusion,
    /// The detected outcome of every true pass with a known outcome (unmatched count as wrong).
    pub pass_outcome_accuracy: Option<f64>,
    pub table1_cells: u64,
    pub table1_cells_within: u64,
    pub table1: Vec<table1::Cell>,
    pub targets: Vec<TargetCheck>,
    pub all_targets_met: bool,
    /// `--experiments`: the EXP1 / EXP2 episodes (absent without it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub experiments: Option<experiments::ExperimentsReport>,
}

impl ValidationReport {
    /// Adds the episodes' figures and their targets ([`experiments::TARGETS`], and
    /// [`experiments::FRAME_TARGETS`] on vision).
    pub fn add_experiments(&mut self, report: experiments::ExperimentsReport) {
        self.targets.extend(
            self.source
                .frame_targets(&experiments::FRAME_TARGETS)
                .iter()
                .chain(&experiments::TARGETS)
                .map(|&(metric, target, figure)| check(metric, target, figure(&report))),
        );
        self.all_targets_met = self.targets.iter().all(|t| t.met);
        self.experiments = Some(report);
    }
}

fn check(metric: &'static str, target: f64, value: Option<f64>) -> TargetCheck {
    TargetCheck {
        metric,
        value,
        target,
        met: value.is_some_and(|v| v >= target),
    }
}

/// A figure of the report that has a target.
type Figure = fn(&ValidationReport) -> Option<f64>;

/// The per-frame targets (#15): P and A ≥ 0.98. They measure perception only (the
/// same predicates on the perceived and the true frame), so they are not checked when the
/// labeller reads the true frames.
pub const FRAME_TARGETS: [(&str, f64, Figure); 2] = [
    ("p_frame_agreement", 0.98, |r| r.p_frame_agreement),
    ("a_frame_agreement", 0.98, |r| r.a_frame_agreement),
];

/// The other targets (#15): maneuver and SDA ≥ 0.90, kicks (precision and recall)
/// ≥ 0.98, pass outcome ≥ 0.98, and every Table 1 cell within (the share of cells within = 1).
pub const TARGETS: [(&str, f64, Figure); 6] = [
    ("maneuver_accuracy", 0.90, |r| r.maneuver_accuracy),
    ("sda_accuracy", 0.90, |r| r.sda_accuracy),
    ("kick_precision", 0.98, |r| r.kick_precision),
    ("kick_recall", 0.98, |r| r.kick_recall),
    ("pass_outcome_accuracy", 0.98, |r| r.pass_outcome_accuracy),
    ("table1_cells_within_share", 1.0, |r| {
        ratio(r.table1_cells_within, r.table1_cells)
    }),
];

pub(crate) fn intent_target(intent: Option<Intent>) -> KickTarget {
    match intent {
        Some(Intent::Pass { .. }) => KickTarget::Pass,
        Some(Intent::Shot) => KickTarget::Shot,
        Some(Intent::Clear) | None => KickTarget::Clear,
    }
}

/// Every kick outcome, in the confusion matrix's order.
const OUTCOMES: [KickOutcome; 10] = [
    KickOutcome::Completed,
    KickOutcome::Intercepted,
    KickOutcome::Out,
    KickOutcome::Stopped,
    KickOutcome::Deflected,
    KickOutcome::Goal,
    KickOutcome::Saved,
    KickOutcome::Blocked,
    KickOutcome::Missed,
    KickOutcome::Gap,
];

fn outcome_index(outcome: KickOutcome) -> usize {
    OUTCOMES
        .iter()
        .position(|o| *o == outcome)
        .expect("every outcome is listed")
}

fn target_index(target: KickTarget) -> usize {
    KickTarget::ALL
        .iter()
        .position(|t| *t == target)
        .expect("every target is listed")
}

fn label_robot(label: &PossessionLabel) -> Option<RobotKey> {
    let team = match label.team_color.as_str() {
        "yellow" => Team::Yellow,
        "blue" => Team::Blue,
        _ => return None,
    };
    Some(RobotKey {
        team,
        id: label.robot_id,
    })
}

/// Identifies the run in the report.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInfo {
    pub seed: u64,
    pub minutes: f64,
    pub version: String,
    pub source: FrameSource,
}

/// What the labeller was given to read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrameSource {
    /// The game's recording: rendered, noisy vision through the world model, as a log.
    Vision,
    /// The simulator's true state at every frame, without vision or the world model: what is
    /// left to disagree is the labeller's definitions against the executor's.
    TrueFrames,
}

impl FrameSource {
    pub fn name(self) -> &'static str {
        match self {
            FrameSource::Vision => "vision",
            FrameSource::TrueFrames => "true frames",
        }
    }

    /// The per-frame targets that apply: `targets` on vision, none on the true frames (there
    /// both sides evaluate the same predicates on the same state).
    fn frame_targets<T>(self, targets: &[T]) -> &[T] {
        match self {
            FrameSource::Vision => targets,
            FrameSource::TrueFrames => &[],
        }
    }
}

/// Compares the labeller's view with the truth; `frames` is the finished [`FrameComparer`].
pub fn compare(
    run: &RunInfo,
    truth: &GameTruth,
    labelled: &Labelled,
    frames: &FrameComparer<'_>,
) -> ValidationReport {
    let offset = labelled.offset_s;
    // Kicks.
    let true_kicks: Vec<Timed> = truth
        .kicks
        .iter()
        .map(|k| Timed {
            robot: k.kicker,
            t_s: k.t_s,
            t2_s: None,
        })
        .collect();
    let found_kicks: Vec<Timed> = labelled
        .kicks
        .iter()
        .map(|k| Timed {
            robot: k.kicker,
            t_s: k.t_s + offset,
            t2_s: None,
        })
        .collect();
    let kick_match = match_items(&true_kicks, &found_kicks, KICK_MATCH_S);
    let kicks_matched = kick_match.iter().flatten().count() as u64;
    let mut kick_target_confusion = Confusion::new(KickTarget::ALL.map(KickTarget::name));
    let mut pass_outcome_confusion = Confusion::new(OUTCOMES.map(KickOutcome::name));
    for (kick, found) in truth.kicks.iter().zip(&kick_match) {
        let found = found.map(|j| &labelled.kicks[j]);
        kick_target_confusion.count(
            target_index(intent_target(kick.intent)),
            found.map(|k| target_index(k.target)),
        );
        if let (Some(Intent::Pass { .. }), Some(outcome)) = (kick.intent, kick.outcome)
            && outcome != KickOutcome::Gap
        {
            pass_outcome_confusion.count(
                outcome_index(outcome),
                found.map(|k| outcome_index(k.outcome)),
            );
        }
    }
    // Possessions.
    let true_possessions: Vec<Timed> = truth
        .possessions
        .iter()
        .map(|p| Timed {
            robot: p.possession.robot,
            t_s: p.possession.t_start_s,
            t2_s: Some(p.possession.t_end_s),
        })
        .collect();
    // Labels without a colour cannot match; they still count as labelled.
    let (label_index, found_possessions): (Vec<usize>, Vec<Timed>) = labelled
        .labels
        .iter()
        .enumerate()
        .filter_map(|(j, l)| {
            let timed = Timed {
                robot: label_robot(l)?,
                t_s: l.t_start_s + offset,
                t2_s: Some(l.t_end_s + offset),
            };
            Some((j, timed))
        })
        .unzip();
    let possession_match: Vec<Option<usize>> =
        match_items(&true_possessions, &found_possessions, POSSESSION_MATCH_S)
            .into_iter()
            .map(|m| m.map(|k| label_index[k]))
            .collect();
    let possessions_matched = possession_match.iter().flatten().count() as u64;
    let mut maneuver_confusion = Confusion::skills();
    let mut maneuver_confusion_kicked = Confusion::skills();
    let mut sda_confusion = Confusion::skills();
    // A label of a possession whose robot ran no skill (a presser's) has no truth to count
    // against: it leaves the labelled Table 1 as the possession leaves the truth's. Labels of
    // possessions that did not happen stay, as the errors they are.
    let mut in_table1 = vec![true; labelled.labels.len()];
    for (p, found) in truth.possessions.iter().zip(&possession_match) {
        let label = found.map(|j| &labelled.labels[j]);
        if let (None, Some(j)) = (p.skill, found) {
            in_table1[*j] = false;
        }
        if let Some(skill) = p.skill {
            maneuver_confusion.push(skill, label.map(|l| l.maneuver));
            if p.kick.is_some() {
                maneuver_confusion_kicked.push(skill, label.map(|l| l.maneuver));
            }
        }
        if let Some(choice) = p.choice {
            sda_confusion.push(choice.skill, label.map(|l| l.sda_skill_at_start));
        }
    }
    let comparable: Vec<PossessionLabel> = labelled
        .labels
        .iter()
        .zip(&in_table1)
        .filter(|(_, keep)| **keep)
        .map(|(l, _)| l.clone())
        .collect();
    let table1 = table1::compare(truth, &comparable);
    let within = table1.iter().filter(|c| c.within).count() as u64;
    let cells = table1.len() as u64;
    let mut report = ValidationReport {
        seed: run.seed,
        minutes: run.minutes,
        version: run.version.clone(),
        source: run.source,
        frames_compared: frames.compared,
        p_frame_agreement: ratio(frames.threat_agree, frames.compared),
        a_frame_agreement: ratio(frames.aligned_agree, frames.compared),
        possessions_true: truth.possessions.len() as u64,
        possessions_labelled: labelled.labels.len() as u64,
        possessions_matched,
        possession_precision: ratio(possessions_matched, labelled.labels.len() as u64),
        possession_recall: ratio(possessions_matched, truth.possessions.len() as u64),
        maneuver_accuracy: maneuver_confusion.accuracy(),
        maneuver_confusion,
        maneuver_accuracy_kicked: maneuver_confusion_kicked.accuracy(),
        maneuver_confusion_kicked,
        sda_accuracy: sda_confusion.accuracy(),
        sda_confusion,
        kicks_true: truth.kicks.len() as u64,
        kicks_blocked_at_once: truth.blocked_kicks,
        kicks_detected: labelled.kicks.len() as u64,
        kicks_matched,
        kick_precision: ratio(kicks_matched, labelled.kicks.len() as u64),
        kick_recall: ratio(kicks_matched, truth.kicks.len() as u64),
        kick_target_accuracy: kick_target_confusion.accuracy(),
        kick_target_confusion,
        passes_true: pass_outcome_confusion.total(),
        pass_outcome_accuracy: pass_outcome_confusion.accuracy(),
        pass_outcome_confusion,
        table1_cells: cells,
        table1_cells_within: within,
        table1,
        targets: Vec::new(),
        all_targets_met: false,
        experiments: None,
    };
    report.targets = run
        .source
        .frame_targets(&FRAME_TARGETS)
        .iter()
        .chain(&TARGETS)
        .map(|&(metric, target, figure)| check(metric, target, figure(&report)))
        .collect();
    report.all_targets_met = report.targets.iter().all(|t| t.met);
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::{Possession, PossessionEnd, PossessionStart};
    use crate::labels::Skill;
    use crate::sim::game::truth::{TrueChoice, TrueKick, TruePossession};
    use nalgebra::Vector2;

    const B1: RobotKey = RobotKey {
        team: Team::Blue,
        id: 1,
    };
    const B2: RobotKey = RobotKey {
        team: Team::Blue,
        id: 2,
    };

    fn true_kick(t_s: f64, outcome: KickOutcome) -> TrueKick {
        TrueKick {
            t_s,
            kicker: B1,
            intent: Some(Intent::Pass { receiver: B2 }),
            speed_mps: 3.0,
            outcome: Some(outcome),
            receiver: Some(B2),
        }
    }

    fn found_kick(t_s: f64, target: KickTarget, outcome: KickOutcome) -> Kick {
        Kick {
            index: 0,
            t_s,
            log_time_ns: 0,
            kicker: B1,
            pos: Vector2::zeros(),
            speed_mps: 3.0,
            direction_rad: 0.0,
            target,
            intended_receiver: Some(B2),
            outcome,
            receiver: Some(B2),
            t_end_s: t_s + 1.0,
            end_pos: Vector2::zeros(),
            chipped: None,
        }
    }

    fn true_possession(a: f64, b: f64, skill: Skill) -> TruePossession {
        TruePossession {
            possession: Possession {
                robot: B1,
                t_start_s: a,
                t_end_s: b,
                log_time_start_ns: 0,
                log_time_end_ns: 0,
                start: PossessionStart::Collected,
                end: PossessionEnd::Lost,
                start_pos: Vector2::zeros(),
                end_pos: Vector2::zeros(),
                kick: None,
                taken_by: None,
            },
            skill: Some(skill),
            choice: Some(TrueChoice {
                skill,
                evaluation: 0.5,
                aligned: false,
                threat: false,
            }),
            kick: None,
        }
    }

    fn label(a: f64, b: f64, skill: Skill) -> PossessionLabel {
        let mut l = crate::stats::tests::label("sim-blue", "m", skill, false, "lost", "", "");
        l.team_color = "blue".into();
        l.robot_id = 1;
        (l.t_start_s, l.t_end_s) = (a, b);
        l.sda_skill_at_start = skill;
        l
    }

    #[test]
    fn figures_by_hand() {
        let truth = GameTruth {
            kicks: vec![
                true_kick(1.0, KickOutcome::Completed),
                true_kick(5.0, KickOutcome::Out),
                true_kick(9.0, KickOutcome::Intercepted),
            ],
            possessions: vec![
                true_possession(0.0, 0.9, Skill::DribblingRotate),
                true_possession(3.0, 4.9, Skill::DribblingMove),
                true_possession(7.0, 8.0, Skill::AlignNonDribbling),
            ],
            ..GameTruth::default()
        };
        // The recording's clock runs 0.5 s behind the simulated one.
        let offset_s = 0.5;
        let labelled = Labelled {
            kicks: vec![
                // Matches kick 1 (20 ms) with the right outcome.
                found_kick(0.52, KickTarget::Pass, KickOutcome::Completed),
                // Matches kick 2 (30 ms), called a clear, outcome right.
                found_kick(4.47, KickTarget::Clear, KickOutcome::Out),
                // 60 ms from kick 3: no match; and a spurious one.
                found_kick(8.56, KickTarget::Pass, KickOutcome::Intercepted),
                found_kick(12.0, KickTarget::Pass, KickOutcome::Out),
            ],
            labels: vec![
                // Possession 1: right maneuver and SDA.
                label(-0.4, 0.45, Skill::DribblingRotate),
                // Possession 2: matched, labelled D-R.
                label(2.6, 4.3, Skill::DribblingRotate),
                // Possession 3: its end 0.2 s late, no match.
                label(6.5, 7.7, Skill::AlignNonDribbling),
            ],
            offset_s,
        };
        let frames = FrameComparer::new(&[], 0.0, LabelConfig::default());
        let run = RunInfo {
            seed: 9,
            minutes: 1.0,
            version: "test".into(),
            source: FrameSource::Vision,
        };
        let r = compare(&run, &truth, &labelled, &frames);
        assert_eq!((r.kicks_matched, r.kicks_detected, r.kicks_true), (2, 4, 3));
        assert_eq!(r.kick_precision, Some(0.5));
        assert_eq!(r.kick_recall, Some(2.0 / 3.0));
        // Targets: kick 1 right, kick 2 wrong (clear), kick 3 unmatched.
        assert_eq!(r.kick_target_accuracy, Some(1.0 / 3.0));
        // Outcomes of the three true passes: two right, the unmatched one wrong.
        assert_eq!(r.passes_true, 3);
        assert_eq!(r.pass_outcome_accuracy, Some(2.0 / 3.0));
        assert_eq!(r.possessions_matched, 2);
        assert_eq!(r.possession_precision, Some(2.0 / 3.0));
        assert_eq!(r.possession_recall, Some(2.0 / 3.0));
        // Maneuver: D-R right, D-M labelled D-R, A-D unmatched: 1 of 3; SDA the same.
        assert_eq!(r.maneuver_accuracy, Some(1.0 / 3.0));
        assert_eq!(r.maneuver_confusion.counts[3], vec![0, 0, 1, 0, 0]);
        assert_eq!(r.maneuver_confusion.counts[1], vec![0, 0, 0, 0, 1]);
        assert_eq!(r.sda_accuracy, Some(1.0 / 3.0));
        // No frames compared: the per-frame figures are unknown and their targets missed.
        assert_eq!(r.p_frame_agreement, None);
        assert!(!r.all_targets_met);
        assert!(
            r.targets
                .iter()
                .any(|t| t.metric == "p_frame_agreement" && !t.met)
        );
    }

    #[test]
    fn a_possession_without_an_executed_skill_leaves_both_tables() {
        // Truth: a D-R, then a presser's possession (no executed skill).
        let mut pressed = true_possession(3.0, 4.0, Skill::DribblingMove);
        (pressed.skill, pressed.choice) = (None, None);
        let truth = GameTruth {
            possessions: vec![true_possession(0.0, 1.0, Skill::DribblingRotate), pressed],
            ..GameTruth::default()
        };
        let labelled = Labelled {
            kicks: Vec::new(),
            labels: vec![
                label(0.0, 1.0, Skill::DribblingRotate),
                // The presser's possession, found and labelled D-M: not counted.
                label(3.0, 4.0, Skill::DribblingMove),
                // A possession that did not happen, labelled A-D: counted, as an error.
                label(6.0, 7.0, Skill::AlignNonDribbling),
            ],
            offset_s: 0.0,
        };
        let frames = FrameComparer::new(&[], 0.0, LabelConfig::default());
        let run = RunInfo {
            seed: 1,
            minutes: 1.0,
            version: "test".into(),
            source: FrameSource::Vision,
        };
        let r = compare(&run, &truth, &labelled, &frames);
        let uses = |skill: &str| {
            r.table1
                .iter()
                .find(|c| c.team == "sim-blue" && c.skill == skill && c.column == "uses")
                .map(|c| (c.truth, c.labelled))
        };
        assert_eq!(uses("overall"), Some((1, 2)));
        assert_eq!(uses("D-R"), Some((1, 1)));
        assert_eq!(uses("D-M"), Some((0, 0)));
        assert_eq!(uses("A-D"), Some((0, 1)));
        // The maneuver figure leaves it out too: one possession compared, right.
        assert_eq!(r.maneuver_accuracy, Some(1.0));
    }

    #[test]
    fn frames_are_compared_at_the_same_capture_time_and_missing_ones_disagree() {
        use crate::sim::game::truth::{FrameTruth, TargetRef};
        use crate::world::{BallState, Division, RefereeState, RobotState};
        let robot = |key, x: f64| RobotState {
            key,
            pos: Vector2::new(x, 0.0),
            theta_rad: 0.0,
            vel: Vector2::zeros(),
            omega_radps: 0.0,
            visible: true,
        };
        // The perceived frame: blue 1 at 0, the ball 0.1 m ahead, blue 2 at 2 m, yellow 3 at
        // 0.4 m (within M_exit: a threat). Aligned toward blue 2.
        let perceived = |t_s: f64| Frame {
            log_time_ns: 0,
            t_s,
            ball: Some(BallState {
                pos: Vector2::new(0.1, 0.0),
                vel: Vector2::zeros(),
                height_m: None,
                apex_m: None,
                visible: true,
            }),
            robots: vec![
                robot(
                    RobotKey {
                        team: Team::Yellow,
                        id: 3,
                    },
                    0.5,
                ),
                robot(B1, 0.0),
                robot(B2, 2.0),
            ],
            referee: RefereeState::default(),
            geometry: Division::B.geometry(),
        };
        let entry = |t_s, threat, aligned| FrameTruth {
            t_s,
            robot: B1,
            target: TargetRef::Robot(B2),
            threat,
            aligned,
        };
        // Truth at 1.0 (agrees on both), 1.1 (no perceived frame then: disagrees on both),
        // 1.2 (the truth says no threat: P disagrees, A agrees).
        let truth = [
            entry(1.0, true, true),
            entry(1.1, true, true),
            entry(1.2, false, true),
        ];
        // Recording time = simulated time − 0.5 s.
        let mut c = FrameComparer::new(&truth, 0.5, LabelConfig::default());
        c.push(&perceived(0.5));
        c.push(&perceived(0.7));
        assert_eq!((c.compared, c.threat_agree, c.aligned_agree), (3, 1, 2));
    }
}
