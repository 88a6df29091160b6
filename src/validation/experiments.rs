//! `validate --experiments`: the labeller against the paper's passing-with-marking episodes
//! (EXP1 and EXP2, [`crate::sim::scenario`]), where ρ runs one approach alone (A-D, D-R or D-M,
//! then its kick) or the full SDA, so the maneuver it executed is known exactly. The CLI runs
//! each episode, records its rendered vision, re-labels the recording through the normal label
//! pipeline and hands both sides here; this module does no I/O.
//!
//! **The truth of an episode, in one place** ([`episode_truth`]):
//! - *possessions*: the events' possession detector run on the episode's true frames, as free
//!   play's truth does, so both sides begin and end a possession by one definition;
//! - only **ρ's** possessions carry a truth: T runs the paper's opponent behaviour (*Drive to
//!   ball* / *Clear ball*, not a skill) and ρ₂ only gets open and receives, so their
//!   possessions, labelled or not, are not counted; an episode in which ρ never had a true
//!   possession (T took the ball first, a pass dribbled to ρ₂ without a take) adds no maneuver
//!   and is counted in `episodes_without_rho_possession`;
//! - the *executed maneuver* of a ρ possession is free play's rule
//!   ([`executed_skill`]: the approach skill that ran last for at least `standoff_min_s`,
//!   K when only the kick ran), over ρ's ticks from the possession's evaluated start (a loose
//!   ball's: when the ball last became loose, the end of the latest earlier possession of any
//!   robot, or the episode's start) to its end. With one approach forced that is the forced
//!   skill, or K when ρ was aligned and kicked at once;
//! - *P and A per frame*: ρ's P and A toward ρ₂ on the true frame of each of its ticks.
//!
//! **The pass against the judge**: the judge's outcome against what the detector made of ρ's
//! last kick, over the episodes in which ρ's kicker fired. The judge's success is the ball
//! *reaching* ρ₂ (within a robot and a ball radius, +10 mm), controlled or not; the events'
//! kick `receiver` is the robot that controlled the ball after it or, when none did, the first
//! that touched it. So `pass_reached_agreement` (the target) pairs the judge's success with
//! "ρ₂ is the last kick's receiver", the same definition on both sides;
//! `pass_outcome_agreement` pairs it with "completed to ρ₂", which also asks that ρ₂
//! controlled the ball (the events' outcome), stricter than the judge.

use serde::Serialize;

use super::matching::{Confusion, POSSESSION_MATCH_S, Timed, match_items, ratio};
use super::{FrameComparer, Labelled, label_robot};
use crate::events::{
    Event, EventConfig, EventDetector, KickOutcome, Possession, PossessionEnd, PossessionStart,
};
use crate::labels::predicates::threat_and_aligned;
use crate::labels::{LabelConfig, Skill};
use crate::sim::episode::{Recording, WARMUP_S};
use crate::sim::game::truth::{
    FrameTruth, Ran, TICK_SLACK_S, TargetRef, TruePossession, executed_skill,
};
use crate::sim::judge::Outcome;
use crate::sim::physics::SimKick;
use crate::sim::policy::RobotDecision;
use crate::sim::scenario::{Approach, Experiment, RHO, RHO2};

/// What really happened in one episode (see the module documentation).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpisodeTruth {
    /// ρ's possessions, each with its executed maneuver.
    pub possessions: Vec<TruePossession>,
    /// ρ's P and A toward ρ₂ at each of its ticks, on the true state.
    pub frames: Vec<FrameTruth>,
}

/// An episode's truth from its recording (true frames and ρ's decisions).
pub fn episode_truth(
    recording: &Recording<RobotDecision>,
    events: &EventConfig,
    labels: &LabelConfig,
) -> EpisodeTruth {
    let mut detector = EventDetector::new(events.clone());
    let mut found = Vec::new();
    for frame in &recording.truth {
        detector.push(frame, &mut found);
    }
    detector.finish(&mut found);
    let possessions: Vec<Possession> = found
        .into_iter()
        .filter_map(|e| match e {
            Event::Possession(p) => Some(p),
            _ => None,
        })
        .collect();
    // ρ's ticks on the simulated clock (the decisions carry episode time).
    let ticks: Vec<(Ran, f64)> = recording
        .decisions
        .iter()
        .filter(|d| d.decision.robot == RHO)
        .filter_map(|d| Some((Ran::Skill(d.decision.skill?), d.t_s + WARMUP_S)))
        .collect();
    let mut frames = Vec::new();
    let mut next = recording.truth.iter().peekable();
    for d in recording
        .decisions
        .iter()
        .filter(|d| d.decision.robot == RHO)
    {
        let t_s = d.t_s + WARMUP_S;
        // The tick acted on the true frame of its time (the same loop pass).
        while next.next_if(|f| f.t_s < t_s - TICK_SLACK_S / 2.0).is_some() {}
        let Some(frame) = next.peek() else { break };
        let (Some(me), Some(ball), Some(to)) = (frame.robot(RHO), frame.ball, frame.robot(RHO2))
        else {
            continue;
        };
        let (threat, aligned) =
            threat_and_aligned(frame, RHO.team, me.pos, ball.pos, to.pos, labels);
        frames.push(FrameTruth {
            t_s: frame.t_s,
            robot: RHO,
            target: TargetRef::Robot(RHO2),
            threat,
            aligned,
        });
    }
    let start_s = recording.truth.first().map_or(0.0, |f| f.t_s);
    EpisodeTruth {
        possessions: rho_possessions(&possessions, &ticks, start_s, labels.standoff_min_s),
        frames,
    }
}

/// ρ's possessions among `possessions` (every robot's, in time order), each with the skill it
/// executed from its evaluated start: a loose ball's when the ball last became loose (the end
/// of the latest earlier possession, or `start_s`), any other at its start.
fn rho_possessions(
    possessions: &[Possession],
    ticks: &[(Ran, f64)],
    start_s: f64,
    min_s: f64,
) -> Vec<TruePossession> {
    possessions
        .iter()
        .filter(|p| p.robot == RHO)
        .map(|p| {
            let from = if p.start == PossessionStart::Collected {
                possessions
                    .iter()
                    .map(|q| q.t_end_s)
                    .filter(|end| *end <= p.t_start_s)
                    .fold(start_s, f64::max)
            } else {
                p.t_start_s
            };
            let during: Vec<(Ran, f64)> = ticks
                .iter()
                .copied()
                .filter(|(_, t)| *t >= from - TICK_SLACK_S && *t <= p.t_end_s + TICK_SLACK_S)
                .collect();
            TruePossession {
                possession: p.clone(),
                skill: executed_skill(&during, min_s),
                choice: None,
                kick: None,
            }
        })
        .collect()
}

/// One episode checked: what [`ExperimentsReport`] sums.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeCheck {
    pub experiment: Experiment,
    pub approach: Approach,
    pub outcome: Outcome,
    /// Per true ρ possession with an executed skill: (that skill, the matched label's
    /// maneuver or `None`, whether it ended in a kick).
    pub maneuvers: Vec<(Skill, Option<Skill>, bool)>,
    pub rho_possessions_true: u64,
    pub rho_possessions_labelled: u64,
    pub rho_possessions_matched: u64,
    /// ρ's kicker fired in the episode.
    pub rho_fired: bool,
    /// The outcome of ρ's last detected kick, and whether ρ₂ received it.
    pub last_kick: Option<(KickOutcome, bool)>,
    pub frames_compared: u64,
    pub threat_agree: u64,
    pub aligned_agree: u64,
}

/// Checks one episode's labels (`labelled`, with `frames` the finished comparer of its
/// perceived frames against `truth.frames`) against its truth.
pub fn check_episode(
    experiment: Experiment,
    approach: Approach,
    outcome: Outcome,
    truth: &EpisodeTruth,
    kicks: &[SimKick],
    labelled: &Labelled,
    frames: &FrameComparer<'_>,
) -> EpisodeCheck {
    let offset = labelled.offset_s;
    let true_timed: Vec<Timed> = truth
        .possessions
        .iter()
        .map(|p| Timed {
            robot: RHO,
            t_s: p.possession.t_start_s,
            t2_s: Some(p.possession.t_end_s),
        })
        .collect();
    let rho_labels: Vec<&crate::labels::PossessionLabel> = labelled
        .labels
        .iter()
        .filter(|l| label_robot(l) == Some(RHO))
        .collect();
    let found_timed: Vec<Timed> = rho_labels
        .iter()
        .map(|l| Timed {
            robot: RHO,
            t_s: l.t_start_s + offset,
            t2_s: Some(l.t_end_s + offset),
        })
        .collect();
    let matched = match_items(&true_timed, &found_timed, POSSESSION_MATCH_S);
    let maneuvers = truth
        .possessions
        .iter()
        .zip(&matched)
        .filter_map(|(p, m)| {
            let kicked = p.possession.end == PossessionEnd::Kick;
            Some((p.skill?, m.map(|j| rho_labels[j].maneuver), kicked))
        })
        .collect();
    let last_kick = labelled
        .kicks
        .iter()
        .filter(|k| k.kicker == RHO)
        .max_by(|a, b| a.t_s.total_cmp(&b.t_s))
        .map(|k| (k.outcome, k.receiver == Some(RHO2)));
    EpisodeCheck {
        experiment,
        approach,
        outcome,
        maneuvers,
        rho_possessions_true: truth.possessions.len() as u64,
        rho_possessions_labelled: rho_labels.len() as u64,
        rho_possessions_matched: matched.iter().flatten().count() as u64,
        rho_fired: kicks.iter().any(|k| k.robot == RHO),
        last_kick,
        frames_compared: frames.compared,
        threat_agree: frames.threat_agree,
        aligned_agree: frames.aligned_agree,
    }
}

/// What `validate --experiments` adds to the report (the JSON's `experiments` object).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExperimentsReport {
    /// Episodes per cell and approach.
    pub episodes_per_cell: u32,
    /// EXP1 and EXP2's cells, as `EXP1 drive-to-ball 260mm`.
    pub cells: Vec<String>,
    pub episodes: u64,
    /// Episodes with no true possession of ρ: no maneuver to check.
    pub episodes_without_rho_possession: u64,
    pub rho_possessions_true: u64,
    pub rho_possessions_labelled: u64,
    pub rho_possessions_matched: u64,
    pub possession_precision: Option<f64>,
    pub possession_recall: Option<f64>,
    /// The episodes with one approach forced: rows the executed skill (the forced one, or K),
    /// columns the matched label's maneuver; unmatched count as wrong.
    pub maneuver_accuracy: Option<f64>,
    pub maneuver_confusion: Confusion,
    /// The same by experiment (EXP1: ρ starts behind the ball facing ρ₂; EXP2: the ball on
    /// its dribbler, facing away).
    pub maneuver_by_experiment: Vec<ExperimentManeuvers>,
    /// The same over the possessions that ended in a kick.
    pub maneuver_accuracy_kicked: Option<f64>,
    pub maneuver_confusion_kicked: Confusion,
    /// The SDA's episodes: rows the skill it executed last.
    pub sda_maneuver_accuracy: Option<f64>,
    pub sda_maneuver_confusion: Confusion,
    /// Rows: the judge's outcome; columns: the outcome of ρ's last detected kick, unmatched
    /// when none was detected. Every episode.
    pub judge_confusion: Confusion,
    /// Episodes in which ρ's kicker fired.
    pub episodes_rho_fired: u64,
    /// Of those, the share where the judge's success and ρ₂ as the receiver of ρ's last
    /// detected kick go together.
    pub pass_reached_agreement: Option<f64>,
    /// The same with a pass completed to ρ₂ (ρ₂ controlled it) instead.
    pub pass_outcome_agreement: Option<f64>,
    /// Successes in which ρ's kicker fired, and those in which a kick of ρ was detected.
    pub successes_rho_fired: u64,
    pub successes_kick_found: u64,
    pub kick_found: Option<f64>,
    pub frames_compared: u64,
    pub p_frame_agreement: Option<f64>,
    pub a_frame_agreement: Option<f64>,
}

/// The forced approaches' maneuvers of one experiment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExperimentManeuvers {
    pub experiment: Experiment,
    pub maneuver_accuracy: Option<f64>,
    pub maneuver_confusion: Confusion,
}

impl ExperimentsReport {
    /// Sums the checked episodes.
    pub fn new(episodes_per_cell: u32, cells: Vec<String>, checks: &[EpisodeCheck]) -> Self {
        let mut by_experiment: Vec<(Experiment, Confusion)> = Vec::new();
        let mut maneuver = Confusion::skills();
        let mut maneuver_kicked = Confusion::skills();
        let mut sda = Confusion::skills();
        let mut judge = Confusion::with_columns(
            Outcome::ALL.map(Outcome::name),
            super::OUTCOMES.map(KickOutcome::name),
        );
        let (mut fired, mut reached, mut agree) = (0, 0, 0);
        let (mut successes_fired, mut found) = (0, 0);
        let (mut compared, mut threat, mut aligned) = (0, 0, 0);
        for c in checks {
            for &(truth, label, kicked) in &c.maneuvers {
                if c.approach == Approach::Sda {
                    sda.push(truth, label);
                } else {
                    maneuver.push(truth, label);
                    let at = match by_experiment.iter().position(|(e, _)| *e == c.experiment) {
                        Some(at) => at,
                        None => {
                            by_experiment.push((c.experiment, Confusion::skills()));
                            by_experiment.len() - 1
                        }
                    };
                    by_experiment[at].1.push(truth, label);
                    if kicked {
                        maneuver_kicked.push(truth, label);
                    }
                }
            }
            let row = Outcome::ALL
                .iter()
                .position(|o| *o == c.outcome)
                .expect("every outcome is listed");
            judge.count(row, c.last_kick.map(|(o, _)| super::outcome_index(o)));
            if c.rho_fired {
                fired += 1;
                let success = c.outcome == Outcome::Success;
                let to_rho2 = c.last_kick.is_some_and(|(_, to_rho2)| to_rho2);
                reached += u64::from(success == to_rho2);
                let completed = c.last_kick == Some((KickOutcome::Completed, true));
                agree += u64::from(success == completed);
                if c.outcome == Outcome::Success {
                    successes_fired += 1;
                    found += u64::from(c.last_kick.is_some());
                }
            }
            compared += c.frames_compared;
            threat += c.threat_agree;
            aligned += c.aligned_agree;
        }
        let sum = |f: fn(&EpisodeCheck) -> u64| checks.iter().map(f).sum::<u64>();
        let (true_n, labelled_n, matched_n) = (
            sum(|c| c.rho_possessions_true),
            sum(|c| c.rho_possessions_labelled),
            sum(|c| c.rho_possessions_matched),
        );
        ExperimentsReport {
            episodes_per_cell,
            cells,
            episodes: checks.len() as u64,
            episodes_without_rho_possession: sum(|c| u64::from(c.rho_possessions_true == 0)),
            rho_possessions_true: true_n,
            rho_possessions_labelled: labelled_n,
            rho_possessions_matched: matched_n,
            possession_precision: ratio(matched_n, labelled_n),
            possession_recall: ratio(matched_n, true_n),
            maneuver_accuracy: maneuver.accuracy(),
            maneuver_confusion: maneuver,
            maneuver_by_experiment: by_experiment
                .into_iter()
                .map(|(experiment, c)| ExperimentManeuvers {
                    experiment,
                    maneuver_accuracy: c.accuracy(),
                    maneuver_confusion: c,
                })
                .collect(),
            maneuver_accuracy_kicked: maneuver_kicked.accuracy(),
            maneuver_confusion_kicked: maneuver_kicked,
            sda_maneuver_accuracy: sda.accuracy(),
            sda_maneuver_confusion: sda,
            judge_confusion: judge,
            episodes_rho_fired: fired,
            pass_reached_agreement: ratio(reached, fired),
            pass_outcome_agreement: ratio(agree, fired),
            successes_rho_fired: successes_fired,
            successes_kick_found: found,
            kick_found: ratio(found, successes_fired),
            frames_compared: compared,
            p_frame_agreement: ratio(threat, compared),
            a_frame_agreement: ratio(aligned, compared),
        }
    }
}

/// A figure of the experiments' report that has a target.
type Figure = fn(&ExperimentsReport) -> Option<f64>;

/// The per-frame targets (#15) as they apply to the episodes: P and A ≥ 0.98 (not
/// checked on the true frames, as the game's, [`super::FRAME_TARGETS`]).
pub const FRAME_TARGETS: [(&str, f64, Figure); 2] = [
    ("experiments.p_frame_agreement", 0.98, |r| {
        r.p_frame_agreement
    }),
    ("experiments.a_frame_agreement", 0.98, |r| {
        r.a_frame_agreement
    }),
];

/// The other targets (#15) as they apply to the episodes: the maneuver (of the forced
/// approaches, whose truth is exact) ≥ 0.90, the pass against the judge (reached ρ₂, the
/// judge's definition) ≥ 0.98 (the pass outcome's target).
pub const TARGETS: [(&str, f64, Figure); 2] = [
    ("experiments.maneuver_accuracy", 0.90, |r| {
        r.maneuver_accuracy
    }),
    ("experiments.pass_reached_agreement", 0.98, |r| {
        r.pass_reached_agreement
    }),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::Kick;
    use crate::labels::PossessionLabel;
    use crate::sim::scenario::TAKER;
    use crate::world::RobotKey;
    use nalgebra::Vector2;

    fn possession(robot: RobotKey, a: f64, b: f64, start: PossessionStart) -> Possession {
        Possession {
            robot,
            t_start_s: a,
            t_end_s: b,
            log_time_start_ns: 0,
            log_time_end_ns: 0,
            start,
            end: PossessionEnd::Kick,
            start_pos: Vector2::zeros(),
            end_pos: Vector2::zeros(),
            kick: None,
            taken_by: None,
        }
    }

    /// `n` ticks at 60 Hz from `t0` of `skill`.
    fn ticks(t0: f64, n: usize, skill: Skill) -> Vec<(Ran, f64)> {
        (0..n)
            .map(|i| (Ran::Skill(skill), t0 + i as f64 / 60.0))
            .collect()
    }

    #[test]
    fn each_rho_possession_gets_the_skill_it_ran_since_the_ball_was_loose() {
        let min_s = LabelConfig::default().standoff_min_s;
        // ρ orbits (A-D) from the start at 0.5 s, takes the ball at 1.0 and kicks at 1.2; T
        // has it from 1.5 to 2.0; ρ runs D-R from 2.0, takes it at 2.5, and at 2.8 runs K
        // (aligned) until its kick at 2.9.
        let mut t = ticks(0.5, 42, Skill::AlignNonDribbling);
        t.extend(ticks(2.0, 48, Skill::DribblingRotate));
        t.extend(ticks(2.8, 6, Skill::Kick));
        let all = [
            possession(RHO, 1.0, 1.2, PossessionStart::Collected),
            possession(TAKER, 1.5, 2.0, PossessionStart::Collected),
            possession(RHO, 2.5, 2.9, PossessionStart::Collected),
        ];
        let rho = rho_possessions(&all, &t, 0.5, min_s);
        assert_eq!(rho.len(), 2, "T's possession has no truth");
        // The first from the start (0.5): 42 ticks of A-D, 0.68 s.
        assert_eq!(rho[0].skill, Some(Skill::AlignNonDribbling));
        // The second from T's end (2.0): D-R ran 0.78 s, then K; the A-D before 2.0 is not
        // in it.
        assert_eq!(rho[1].skill, Some(Skill::DribblingRotate));
        // A received ball is evaluated from the reception: ρ kicked at once, K.
        let received = [
            possession(RHO, 1.0, 1.2, PossessionStart::Collected),
            possession(RHO, 2.8, 2.9, PossessionStart::Received),
        ];
        let rho = rho_possessions(&received, &t, 0.5, min_s);
        assert_eq!(rho[1].skill, Some(Skill::Kick));
    }

    fn label(a: f64, b: f64, skill: Skill) -> PossessionLabel {
        let mut l = crate::stats::tests::label("ssl-skills", "m", skill, false, "kick", "", "");
        l.team_color = "blue".into();
        l.robot_id = RHO.id;
        (l.t_start_s, l.t_end_s) = (a, b);
        l
    }

    fn kick(t_s: f64, outcome: KickOutcome, receiver: Option<RobotKey>) -> Kick {
        Kick {
            index: 0,
            t_s,
            log_time_ns: 0,
            kicker: RHO,
            pos: Vector2::zeros(),
            speed_mps: 3.0,
            direction_rad: 0.0,
            target: crate::events::KickTarget::Pass,
            intended_receiver: Some(RHO2),
            outcome,
            receiver,
            t_end_s: t_s + 1.0,
            end_pos: Vector2::zeros(),
            chipped: None,
        }
    }

    fn truth(skills: &[(f64, f64, Skill)]) -> EpisodeTruth {
        EpisodeTruth {
            possessions: skills
                .iter()
                .map(|&(a, b, skill)| TruePossession {
                    possession: possession(RHO, a, b, PossessionStart::Collected),
                    skill: Some(skill),
                    choice: None,
                    kick: None,
                })
                .collect(),
            frames: Vec::new(),
        }
    }

    /// ρ's kicker fired once.
    fn fired() -> [SimKick; 1] {
        [SimKick {
            robot: RHO,
            t_s: 1.2,
            vel: Vector2::new(3.0, 0.0),
        }]
    }

    #[test]
    fn episodes_by_hand() {
        let frames = FrameComparer::new(&[], 0.0, LabelConfig::default());
        // Episode 1, D-M forced: two true possessions (D-M, then K); the recording's clock
        // runs 0.5 s behind. The first is found as D-M, the second as D-R; a spurious label
        // of ρ and one of T (not counted). The pass reached ρ₂ and was detected completed.
        let e1 = check_episode(
            Experiment::Exp1,
            Approach::DribblingMove,
            Outcome::Success,
            &truth(&[(1.0, 2.0, Skill::DribblingMove), (3.0, 3.2, Skill::Kick)]),
            &fired(),
            &Labelled {
                kicks: vec![kick(1.5, KickOutcome::Completed, Some(RHO2))],
                labels: vec![
                    label(0.55, 1.45, Skill::DribblingMove),
                    label(2.5, 2.7, Skill::DribblingRotate),
                    label(4.0, 4.5, Skill::DribblingRotate),
                    {
                        let mut t = label(0.55, 1.45, Skill::DribblingMove);
                        t.team_color = "yellow".into();
                        t
                    },
                ],
                offset_s: 0.5,
            },
            &frames,
        );
        assert_eq!(
            (
                e1.rho_possessions_true,
                e1.rho_possessions_labelled,
                e1.rho_possessions_matched
            ),
            (2, 3, 2)
        );
        assert_eq!(e1.last_kick, Some((KickOutcome::Completed, true)));
        // Episode 2, A-D forced: found as D-R; stolen, but the detector called ρ's pass
        // completed to ρ₂: the judge and the label disagree.
        let e2 = check_episode(
            Experiment::Exp2,
            Approach::AlignNonDribbling,
            Outcome::Stolen,
            &truth(&[(1.0, 1.2, Skill::AlignNonDribbling)]),
            &fired(),
            &Labelled {
                kicks: vec![
                    kick(0.9, KickOutcome::Intercepted, Some(TAKER)),
                    kick(1.2, KickOutcome::Completed, Some(RHO2)),
                ],
                labels: vec![label(1.0, 1.2, Skill::DribblingRotate)],
                offset_s: 0.0,
            },
            &frames,
        );
        // Episode 3, the SDA: ρ never had the ball, never fired; a timeout.
        let e3 = check_episode(
            Experiment::Exp1,
            Approach::Sda,
            Outcome::Timeout,
            &truth(&[]),
            &[],
            &Labelled {
                kicks: Vec::new(),
                labels: Vec::new(),
                offset_s: 0.0,
            },
            &frames,
        );
        // Episode 4, the SDA: D-R, unmatched (its label ends 0.3 s late); the pass went out
        // and the detector says so.
        let e4 = check_episode(
            Experiment::Exp2,
            Approach::Sda,
            Outcome::BallOut,
            &truth(&[(1.0, 2.0, Skill::DribblingRotate)]),
            &fired(),
            &Labelled {
                kicks: vec![kick(2.0, KickOutcome::Out, None)],
                labels: vec![label(1.0, 2.3, Skill::DribblingRotate)],
                offset_s: 0.0,
            },
            &frames,
        );
        // Episode 5, D-R forced, no label: the pass reached ρ₂ too fast to control; it
        // bounced off (receiver ρ₂, the first to touch it) and the recording ended with it
        // rolling (stopped).
        let e5 = check_episode(
            Experiment::Exp1,
            Approach::DribblingRotate,
            Outcome::Success,
            &truth(&[]),
            &fired(),
            &Labelled {
                kicks: vec![kick(1.2, KickOutcome::Stopped, Some(RHO2))],
                labels: Vec::new(),
                offset_s: 0.0,
            },
            &frames,
        );
        let r = ExperimentsReport::new(1, vec!["c".into()], &[e1, e2, e3, e4, e5]);
        assert_eq!(r.episodes, 5);
        assert_eq!(r.episodes_without_rho_possession, 2);
        assert_eq!(
            (
                r.rho_possessions_true,
                r.rho_possessions_labelled,
                r.rho_possessions_matched
            ),
            (4, 5, 3)
        );
        assert_eq!(r.possession_precision, Some(0.6));
        assert_eq!(r.possession_recall, Some(0.75));
        // Forced: D-M right, K labelled D-R, A-D labelled D-R: 1 of 3.
        assert_eq!(r.maneuver_accuracy, Some(1.0 / 3.0));
        assert_eq!(r.maneuver_confusion.counts[0], vec![0, 0, 1, 0, 0]);
        assert_eq!(r.maneuver_confusion.counts[1], vec![0, 0, 1, 0, 0]);
        assert_eq!(r.maneuver_confusion.counts[3], vec![0, 0, 0, 1, 0]);
        assert_eq!(r.maneuver_confusion_kicked.total(), 3);
        // By experiment: EXP1 (episode 1) 1 of 2, EXP2 (episode 2) 0 of 1.
        let by: Vec<_> = r
            .maneuver_by_experiment
            .iter()
            .map(|m| {
                (
                    m.experiment,
                    m.maneuver_confusion.total(),
                    m.maneuver_accuracy,
                )
            })
            .collect();
        assert_eq!(
            by,
            vec![
                (Experiment::Exp1, 2, Some(0.5)),
                (Experiment::Exp2, 1, Some(0.0))
            ]
        );
        // SDA: one D-R, unmatched.
        assert_eq!(r.sda_maneuver_confusion.counts[2], vec![0, 0, 0, 0, 1]);
        assert_eq!(r.sda_maneuver_accuracy, Some(0.0));
        // Judge: success / completed, stolen / completed, timeout / none, ball-out / out,
        // success / stopped.
        let j = &r.judge_confusion;
        assert_eq!(j.total(), 5);
        assert_eq!(j.columns.len(), 11);
        assert_eq!((j.counts[0][0], j.counts[1][0], j.counts[2][2]), (1, 1, 1));
        assert_eq!((j.counts[3][10], j.counts[0][3]), (1, 1));
        // Fired in 4. Reached ρ₂: agree in 1, 4 and 5, not 2 (ρ₂ the receiver, no success).
        // Completed: agree in 1 and 4 only (5's pass was not controlled).
        assert_eq!(r.episodes_rho_fired, 4);
        assert_eq!(r.pass_reached_agreement, Some(0.75));
        assert_eq!(r.pass_outcome_agreement, Some(0.5));
        assert_eq!((r.successes_rho_fired, r.successes_kick_found), (2, 2));
        assert_eq!(r.p_frame_agreement, None);
    }
}
