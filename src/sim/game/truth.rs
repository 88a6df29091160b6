//! What really happened in a free-play game, from the simulator's own state and the
//! executor's decisions, for `ssl-skills validate` to check the labeller against:
//!
//! - **kicks**: every kick the kickers fired (kicks of one robot closer than the events'
//!   `kick_refractory_s` are one, as the detector counts them), with the intent the robot had
//!   (the SDA's target: a pass to whom or a shot; *Clear ball*: a clear);
//! - **what became of each kick**, from the engine's contacts (every physics step, so no
//!   touch between two frames is missed) and the true positions: the first robot other than
//!   the kicker (blind for `kicker_blind_s` while the ball leaves it) that *controls* the
//!   ball — it gained it on its dribbler and kept it there (the events' gain and keep margins
//!   on the true positions) for their `reception_hold_s`, or the ball it touched rests within
//!   its reach within `reception_window_s` — ends the path (a robot already touching
//!   the ball when it was fired counts only once it has let go), completed (a teammate) or
//!   intercepted (an opponent; for shots saved by the goalkeeper or blocked); a ball out is
//!   out (shots: missed), and any kick into the goal its team attacks (a deflected pass too) a
//!   goal, a ball at rest for `rest_timeout_s` or a stoppage is
//!   stopped; a touch without control before either is a deflection — the events' outcome
//!   definitions (`docs/labels.md`) applied to the true contacts;
//! - **possessions**: the events' own possession detector run on the true frames, so a
//!   possession begins and ends by the one definition the labeller uses (`docs/labels.md`,
//!   "Possession" and "The paper's possession"), with what the executor did in it: the skill
//!   it executed, the SDA's choice and P, A, E(p_t) at the start (the approach of a loose
//!   ball, the reception, the restart command, as the labeller evaluates);
//! - **P and A per frame** for every robot on the SDA, on the true state.

use nalgebra::Vector2;

use super::referee::scorer;
use super::teams::{Behaviour, GameDecision, Intent};
use crate::events::contact::{angle_between, contacts};
use crate::events::field::is_out;
use crate::events::{Event, EventConfig, EventDetector, KickOutcome, Possession, PossessionStart};
use crate::labels::predicates::threat_and_aligned;
use crate::labels::{LabelConfig, Skill};
use crate::sim::physics::SimKick;
use crate::world::{Frame, RobotKey, Team};

/// A kick the simulator fired whose ball left the kicker: it got `kick_leave_distance_m` from
/// the kicker's centre before any other robot touched it (the events' confirmation distance,
/// TIGERs' 160 mm, applied to the true state; a kicker firing into a ball pressed against
/// another robot moves nothing and is no kick by that definition).
#[derive(Clone, Debug, PartialEq)]
pub struct TrueKick {
    pub t_s: f64,
    pub kicker: RobotKey,
    /// What the kicker meant it for; `None` if it had no intent recorded (counted as a clear).
    pub intent: Option<Intent>,
    pub speed_mps: f64,
    /// What became of it (`None` while the game had not decided when it ended).
    pub outcome: Option<KickOutcome>,
    /// The robot that controlled the ball after it, or the first to touch it.
    pub receiver: Option<RobotKey>,
}

/// What the SDA decided at one tick, for a possession's start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrueChoice {
    pub skill: Skill,
    pub evaluation: f64,
    pub aligned: bool,
    pub threat: bool,
}

/// A possession by the events' definition on the true frames, with the executor's view.
#[derive(Clone, Debug, PartialEq)]
pub struct TruePossession {
    pub possession: Possession,
    /// The maneuver the executor executed, from the approach on: the approach skill (A-D, D-R
    /// or D-M) that ran last for at least the labeller's shortest maneuver (`standoff_min_s`,
    /// 0.1 s) — the one that delivered the kick or lost the ball; the SDA hands over to K once
    /// aligned, so a K at the end of an approach is the approach's kick, as the paper counts
    /// it. K only when nothing else ran. `None` when the robot ran none of the executor's
    /// skills: the paper's opponents' *Clear ball* and *Drive to ball* are behaviours, not
    /// skills, and such a possession has no executed skill to check a label against.
    pub skill: Option<Skill>,
    /// The SDA's choice and inputs at the start (`None` when the robot was not on the SDA).
    pub choice: Option<TrueChoice>,
    /// The true kick that ended it (index into [`GameTruth::kicks`]).
    pub kick: Option<usize>,
}

/// Where an SDA robot's p_t was at a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TargetRef {
    /// A pass to this robot (p_t its position).
    Robot(RobotKey),
    /// A shot at the goal whose x has this sign.
    Goal(f64),
}

/// P and A of one robot on the SDA at one frame, on the true state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTruth {
    pub t_s: f64,
    pub robot: RobotKey,
    pub target: TargetRef,
    pub threat: bool,
    pub aligned: bool,
}

/// Everything [`TruthRecorder`] found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GameTruth {
    pub kicks: Vec<TrueKick>,
    pub possessions: Vec<TruePossession>,
    pub frames: Vec<FrameTruth>,
    /// Which team defended the positive half from when (s), in time order.
    pub positive_half: Vec<(f64, Team)>,
    /// Kicker firings whose ball never left: it was not `kick_leave_distance_m` from the
    /// kicker within the events' confirmation window (`kick_speed_fit_s`), it came out more
    /// than the events' `kick_heading_tolerance_rad` off the kicker's heading (squeezed out
    /// sideways), or the kicker fired again first. Not kicks (see [`TrueKick`]), counted so the report can say how many there
    /// were.
    pub blocked_kicks: u64,
}

impl GameTruth {
    /// Which team defended the positive half at `t_s`.
    pub fn positive_half_at(&self, t_s: f64) -> Team {
        self.positive_half
            .iter()
            .take_while(|(from, _)| *from <= t_s)
            .last()
            .or(self.positive_half.first())
            .map_or(Team::Blue, |(_, team)| *team)
    }
}

/// The sign of x toward the goal `team` attacked at `t_s`.
pub fn attack_sign_of_team(team: Team, t_s: f64, truth: &GameTruth) -> f64 {
    super::teams::attack_sign(team, truth.positive_half_at(t_s))
}

#[derive(Clone, Debug)]
struct Flight {
    kick: usize,
    /// The ball got `kick_leave_distance_m` from the kicker: the kick stands.
    left: bool,
    touched: Vec<(RobotKey, f64)>,
    rest_since: Option<f64>,
    /// Robots other than the kicker already touching the ball when it was fired (an opponent
    /// pressing the dribbler), while that contact lasts: the ball leaving along their hull is
    /// the kick's start, not a deflection (the labeller sees no new touch there either). A
    /// robot that lets go and touches the ball again counts.
    pressing: Vec<RobotKey>,
    /// The robot that gained the ball on its dribbler, and since when, while it has kept it
    /// (the events' gain and keep margins, on the true positions): it controls the ball once
    /// that has lasted the events' `reception_hold_s` (a ball that comes straight off the
    /// dribbler was touched, not received, for both sides).
    gained: Option<(RobotKey, f64)>,
}

/// Builds the [`GameTruth`] frame by frame.
#[derive(Debug)]
pub struct TruthRecorder {
    events: EventConfig,
    labels: LabelConfig,
    detector: EventDetector,
    possessions: Vec<Possession>,
    decisions: Vec<GameDecision>,
    flight: Option<Flight>,
    truth: GameTruth,
    scratch: Vec<Event>,
}

/// Per-frame inputs of the recorder besides the true frame.
#[derive(Clone, Copy, Debug)]
pub struct StepFacts<'a> {
    /// Robots in contact with the ball during the frame's physics steps.
    pub touches: &'a [RobotKey],
    /// Kicks fired during them.
    pub kicks: &'a [SimKick],
    /// The decisions of this frame's tick.
    pub decisions: &'a [GameDecision],
}

impl TruthRecorder {
    pub fn new(events: EventConfig, labels: LabelConfig) -> Self {
        TruthRecorder {
            detector: EventDetector::new(events.clone()),
            events,
            labels,
            possessions: Vec::new(),
            decisions: Vec::new(),
            flight: None,
            truth: GameTruth::default(),
            scratch: Vec::new(),
        }
    }

    /// Takes the true frame after a physics frame and what happened in it.
    pub fn push(&mut self, truth: &Frame, facts: StepFacts<'_>) {
        let half = truth.referee.positive_half.unwrap_or(Team::Blue);
        if self
            .truth
            .positive_half
            .last()
            .is_none_or(|(_, h)| *h != half)
        {
            self.truth.positive_half.push((truth.t_s, half));
        }
        self.per_frame(truth, facts.decisions);
        self.decisions.extend_from_slice(facts.decisions);
        for kick in facts.kicks {
            self.kick(truth, kick, facts.touches);
        }
        self.follow(truth, facts.touches);
        self.detector.push(truth, &mut self.scratch);
        self.collect();
    }

    fn collect(&mut self) {
        for event in self.scratch.drain(..) {
            if let Event::Possession(p) = event {
                self.possessions.push(p);
            }
        }
    }

    fn per_frame(&mut self, truth: &Frame, decisions: &[GameDecision]) {
        let Some(ball) = truth.ball else { return };
        for d in decisions.iter().filter(|d| d.behaviour == Behaviour::Sda) {
            let (Some(me), Some(intent)) = (truth.robot(d.robot), d.intent) else {
                continue;
            };
            let sign = attack_sign_of(truth, d.robot.team);
            let (target, p_t) = match intent {
                Intent::Pass { receiver } => match truth.robot(receiver) {
                    Some(r) => (TargetRef::Robot(receiver), r.pos),
                    None => continue,
                },
                Intent::Shot | Intent::Clear => (
                    TargetRef::Goal(sign),
                    Vector2::new(sign * truth.geometry.field_length_m / 2.0, 0.0),
                ),
            };
            let (threat, aligned) =
                threat_and_aligned(truth, d.robot.team, me.pos, ball.pos, p_t, &self.labels);
            self.truth.frames.push(FrameTruth {
                t_s: truth.t_s,
                robot: d.robot,
                target,
                threat,
                aligned,
            });
        }
    }

    fn kick(&mut self, truth: &Frame, kick: &SimKick, touches: &[RobotKey]) {
        if let Some(last) = self.truth.kicks.last()
            && last.kicker == kick.robot
            && kick.t_s - last.t_s < self.events.kick_refractory_s
        {
            return;
        }
        if let Some(flight) = self.flight.take_if(|f| !f.left) {
            // The ball of the last firing never left.
            self.drop_kick(flight.kick);
        }
        if let Some(flight) = self.flight.take() {
            // Whoever kicks next controlled the ball first.
            let outcome = self.controlled(flight.kick, kick.robot, truth);
            self.close(flight.kick, outcome, Some(kick.robot));
        }
        let intent = self
            .decisions
            .iter()
            .rev()
            .take_while(|d| kick.t_s - d.t_s <= self.events.kick_refractory_s)
            .find(|d| d.robot == kick.robot)
            .and_then(|d| d.intent);
        self.truth.kicks.push(TrueKick {
            t_s: kick.t_s,
            kicker: kick.robot,
            intent,
            speed_mps: kick.vel.norm(),
            outcome: None,
            receiver: None,
        });
        self.flight = Some(Flight {
            kick: self.truth.kicks.len() - 1,
            left: false,
            touched: Vec::new(),
            rest_since: None,
            gained: None,
            pressing: touches
                .iter()
                .copied()
                .filter(|r| *r != kick.robot)
                .collect(),
        });
    }

    fn drop_kick(&mut self, kick: usize) {
        debug_assert_eq!(
            kick + 1,
            self.truth.kicks.len(),
            "only the last kick is pending"
        );
        self.truth.kicks.truncate(kick);
        self.truth.blocked_kicks += 1;
    }

    fn is_shot(&self, kick: usize) -> bool {
        self.truth.kicks[kick].intent == Some(Intent::Shot)
    }

    /// The outcome when `robot` controls the ball after `kick`.
    fn controlled(&self, kick: usize, robot: RobotKey, truth: &Frame) -> KickOutcome {
        let kicker = self.truth.kicks[kick].kicker;
        if robot == kicker {
            KickOutcome::Stopped
        } else if robot.team == kicker.team {
            KickOutcome::Completed
        } else if self.is_shot(kick) {
            let keeper = match robot.team {
                Team::Yellow => truth.referee.yellow_goalkeeper,
                Team::Blue => truth.referee.blue_goalkeeper,
            };
            if robot.id == keeper {
                KickOutcome::Saved
            } else {
                KickOutcome::Blocked
            }
        } else {
            KickOutcome::Intercepted
        }
    }

    fn close(&mut self, kick: usize, outcome: KickOutcome, receiver: Option<RobotKey>) {
        let k = &mut self.truth.kicks[kick];
        k.outcome = Some(outcome);
        k.receiver = receiver;
    }

    /// Follows the open kick's ball on the true contacts.
    fn follow(&mut self, truth: &Frame, touches: &[RobotKey]) {
        let Some(mut flight) = self.flight.take() else {
            return;
        };
        let Some(ball) = truth.ball else {
            self.flight = Some(flight);
            return;
        };
        let kick = &self.truth.kicks[flight.kick];
        let (kicker, since) = (kick.kicker, truth.t_s - kick.t_s);
        flight.pressing.retain(|r| touches.contains(r));
        if !flight.left {
            // The events' confirmation window: a kick's ball is past the leave distance by
            // its end. A robot already touching the ball when it is fired (an opponent
            // pressing the dribbler) does not stop it leaving, so touches do not decide.
            if since > self.events.kick_speed_fit_s + 1e-9 {
                self.drop_kick(flight.kick);
                return;
            }
            let Some(me) = truth.robot(kicker) else {
                self.flight = Some(flight);
                return;
            };
            flight.left = (me.pos - ball.pos).norm() > self.events.kick_leave_distance_m;
            if !flight.left {
                self.flight = Some(flight);
                return;
            }
            // ... and leaves the kicker's front: within the events' heading tolerance of it
            // (TIGERs `DirectionValidator`, 45°). A firing into a ball held hull to hull by
            // an opponent squirts it out sideways: a squeeze, not a kick, for both sides.
            let away = ball.vel.try_normalize(1e-9).unwrap_or(ball.pos - me.pos);
            if angle_between(me.theta_rad, away.y.atan2(away.x))
                > self.events.kick_heading_tolerance_rad
            {
                self.drop_kick(flight.kick);
                return;
            }
        }
        let pressing = &flight.pressing;
        let counts = |r: &RobotKey| {
            (*r != kicker || since > self.events.kicker_blind_s) && !pressing.contains(r)
        };
        for &robot in touches.iter().filter(|r| counts(r)) {
            if !flight.touched.iter().any(|(r, _)| *r == robot) {
                flight.touched.push((robot, truth.t_s));
            }
        }
        let reach = truth.geometry.max_robot_radius_m
            + truth.geometry.ball_radius_m
            + self.events.hold_keep_margin_m;
        let resting = ball.vel.norm() < self.events.ball_rest_speed_mps;
        // Within reach: the labeller's keep margin, on the true positions; a touch controls a
        // ball that rests within reach.
        let within = |r: RobotKey| {
            truth
                .robot(r)
                .is_some_and(|s| (s.pos - ball.pos).norm() <= reach)
        };
        // On the dribbler as the events hold a ball: gained within their gain margin in front
        // of the robot's circle, kept within their keep margin. (The engine's own bar contact
        // is a different test: a ball 11 mm off a flat front is held by the events' circle
        // and not touching the simulated bar; with it the truth missed receptions the
        // labeller, reading the same definition off the true frames, rightly made.)
        let held = contacts(&truth.robots, ball.pos, None, &truth.geometry, &self.events);
        flight.gained = flight
            .gained
            .filter(|(r, _)| held.iter().any(|c| c.robot == *r && c.holds_to_keep))
            .or_else(|| {
                held.iter()
                    .filter(|c| c.holds_to_gain && counts(&c.robot))
                    .min_by(|a, b| a.distance_m.total_cmp(&b.distance_m))
                    .map(|c| (c.robot, truth.t_s))
            });
        let kept = flight.gained.and_then(|(r, since)| {
            (truth.t_s - since >= self.events.reception_hold_s - 1e-9).then_some(r)
        });
        let controller = kept.or_else(|| {
            flight
                .touched
                .iter()
                .find(|(r, t)| {
                    resting && truth.t_s - t <= self.events.reception_window_s && within(*r)
                })
                .map(|(r, _)| *r)
        });
        let first_touch = flight.touched.first().map(|(r, _)| *r);
        let shot = self.is_shot(flight.kick);
        let positive = truth.referee.positive_half.unwrap_or(Team::Blue);
        let end = if let Some(robot) = controller {
            Some((self.controlled(flight.kick, robot, truth), Some(robot)))
        } else if scorer(ball.pos, &truth.geometry, positive) == Some(kicker.team) {
            // Any kick that ends in the goal its team attacks is a goal, a pass deflected in
            // as well as a shot (the events' outcome).
            Some((KickOutcome::Goal, first_touch))
        } else if is_out(ball.pos, &truth.geometry) {
            let outcome = match (shot, first_touch) {
                (true, _) => KickOutcome::Missed,
                (false, Some(_)) => KickOutcome::Deflected,
                (false, None) => KickOutcome::Out,
            };
            Some((outcome, first_touch))
        } else if !truth.referee.running {
            Some((KickOutcome::Stopped, first_touch))
        } else {
            if resting {
                flight.rest_since.get_or_insert(truth.t_s);
            } else {
                flight.rest_since = None;
            }
            flight
                .rest_since
                .filter(|t| truth.t_s - t >= self.events.rest_timeout_s)
                .map(|_| {
                    let outcome = if first_touch.is_some() {
                        KickOutcome::Deflected
                    } else {
                        KickOutcome::Stopped
                    };
                    (outcome, first_touch)
                })
        };
        match end {
            Some((outcome, receiver)) => self.close(flight.kick, outcome, receiver),
            None => self.flight = Some(flight),
        }
    }

    /// Ends the game: closes what is open and annotates every possession.
    pub fn finish(mut self) -> GameTruth {
        self.detector.finish(&mut self.scratch);
        self.collect();
        if let Some(flight) = self.flight.take() {
            if flight.left {
                self.close(flight.kick, KickOutcome::Stopped, None);
            } else {
                self.drop_kick(flight.kick);
            }
        }
        let possessions = std::mem::take(&mut self.possessions);
        self.truth.possessions = possessions.into_iter().map(|p| self.annotate(p)).collect();
        self.truth
    }

    fn annotate(&self, possession: Possession) -> TruePossession {
        let robot = possession.robot;
        let mine: Vec<&GameDecision> = self.decisions.iter().filter(|d| d.robot == robot).collect();
        let anchor = self.anchor(&possession, &mine);
        let during: Vec<&GameDecision> = mine
            .iter()
            .copied()
            .filter(|d| {
                d.t_s >= anchor - TICK_SLACK_S && d.t_s <= possession.t_end_s + TICK_SLACK_S
            })
            .collect();
        let choice = during
            .iter()
            .find(|d| d.behaviour == Behaviour::Sda)
            .and_then(|d| {
                Some(TrueChoice {
                    skill: d.chosen?,
                    evaluation: d.evaluation?,
                    aligned: d.aligned?,
                    threat: d.threat?,
                })
            });
        let kick = self.truth.kicks.iter().position(|k| {
            k.kicker == robot
                && possession.end == crate::events::PossessionEnd::Kick
                && (k.t_s - possession.t_end_s).abs() <= KICK_MATCH_S
        });
        let skill = executed_skill_of(&during, self.labels.standoff_min_s);
        TruePossession {
            possession,
            skill,
            choice,
            kick,
        }
    }

    /// When the labeller evaluates a possession's start: a loose ball's from the approach
    /// (the robot's SDA ticks running up to the take without a break), others at the start.
    fn anchor(&self, possession: &Possession, mine: &[&GameDecision]) -> f64 {
        if possession.start != PossessionStart::Collected {
            return possession.t_start_s;
        }
        let mut anchor = possession.t_start_s;
        for d in mine
            .iter()
            .rev()
            .skip_while(|d| d.t_s > possession.t_start_s)
        {
            if d.behaviour != Behaviour::Sda || anchor - d.t_s > STINT_GAP_S {
                break;
            }
            anchor = d.t_s;
        }
        anchor
    }
}

/// A tick's slack (s) when matching times to decisions: one 60 Hz frame and a bit.
pub(crate) const TICK_SLACK_S: f64 = 0.02;
/// Most time (s) between two ticks of one continuous SDA stint: two 60 Hz frames.
const STINT_GAP_S: f64 = 0.035;
/// A true kick ends the possession whose end lies within this (s) of it: the events' kick
/// time is fitted back to when the ball left the robot, within the 0.1 s refractory period.
const KICK_MATCH_S: f64 = 0.1;

/// What the robot ran at one tick, as far as the executed maneuver goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ran {
    Skill(Skill),
    /// The paper's opponents' *Clear ball* or *Drive to ball*.
    Behaviour,
}

/// [`executed_skill`] of free play's decisions: the SDA's skills, and the pressers'
/// behaviours; other behaviours (get open, mark, keep) play no ball and are left out.
fn executed_skill_of(decisions: &[&GameDecision], min_s: f64) -> Option<Skill> {
    let ticks: Vec<(Ran, f64)> = decisions
        .iter()
        .filter_map(|d| match d.behaviour {
            Behaviour::Sda => d.skill.map(|skill| (Ran::Skill(skill), d.t_s)),
            Behaviour::ClearBall | Behaviour::DriveToBall => Some((Ran::Behaviour, d.t_s)),
            _ => None,
        })
        .collect();
    executed_skill(&ticks, min_s)
}

/// The executed maneuver of a possession from what its robot ran at each tick (time order,
/// the ticks from the possession's start as the labeller evaluates it to its end): the
/// approach skill that ran last for at least `min_s` (a shorter stint moves the robot too
/// little for any maneuver to show): the one that delivered the kick or lost the ball, as the
/// paper credits a pass to the skill that made it (§4.1). K when only K (or only short
/// stints) ran; `None` when nothing ran, or when the last such stint was a presser's
/// behaviour, not a skill. Free play's truth and `validate --experiments`' both use it.
pub fn executed_skill(ticks: &[(Ran, f64)], min_s: f64) -> Option<Skill> {
    // Stints: runs of ticks of one skill or behaviour.
    let last = ticks
        .chunk_by(|a, b| a.0 == b.0)
        .rfind(|stint| {
            let (ran, from) = stint[0];
            ran != Ran::Skill(Skill::Kick) && stint[stint.len() - 1].1 - from >= min_s
        })
        .map(|stint| stint[0].0);
    match last {
        Some(Ran::Skill(skill)) => Some(skill),
        Some(Ran::Behaviour) => None,
        None => ticks
            .iter()
            .any(|(ran, _)| matches!(ran, Ran::Skill(_)))
            .then_some(Skill::Kick),
    }
}

/// The sign of x toward the goal `team` attacks in `frame`.
pub fn attack_sign_of(frame: &Frame, team: Team) -> f64 {
    super::teams::attack_sign(team, frame.referee.positive_half.unwrap_or(Team::Blue))
}

#[cfg(test)]
#[path = "truth_tests.rs"]
mod tests;
