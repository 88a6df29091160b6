//! [`Flight`]: the ball's path after a kick, what it was aimed at and how it ended.
//!
//! - **Target**: decided from the first [`EventConfig::kick_target_window_s`] of the path (the
//!   fitted line of the ball and where the robots are and go then; see
//!   [`super::kick_target`]), or earlier when another robot first touches the ball (the
//!   line it was kicked along is the one before that touch) or the path ends.
//! - **Reception**: the path ends at the first robot other than the kicker (which is ignored
//!   for [`EventConfig::kicker_blind_s`] while the ball leaves it) that *controls* the ball: it
//!   gains it on its dribbler and keeps it there (within the keep margin) for
//!   [`EventConfig::reception_hold_s`], or the ball it touched comes to rest within its reach
//!   within [`EventConfig::reception_window_s`]. A ball that reaches a dribbler and bounces
//!   or rolls off sooner was touched, not received. The reception time is that robot's first
//!   touch. A touch that does not control the ball (the ball goes on) is a deflection: the
//!   path goes on.
//! - **Outcome** ([`KickOutcome`]): by the team of the robot that controlled the ball; when
//!   nobody did, `goal`, `missed` (shots), `out` or `stopped`, except that a path deflected on
//!   the way and then ending uncontrolled is `deflected` (for shots: `saved` or `blocked` by the
//!   opponent that deflected it).

use nalgebra::Vector2;

use super::config::EventConfig;
use super::contact::Contact;
use super::field::{attacked_goal_sign, goal_entered};
use super::kick_target::{KickLine, classify, fitted_direction};
use super::moment::Moment;
use super::types::{Kick, KickOutcome, KickTarget, PossessionStart};
use crate::world::{Frame, RobotKey, Team};

/// What is known about the target before it is decided: the ball since the kick was seen, and
/// the latest frame.
#[derive(Clone, Debug)]
struct Undecided {
    samples: Vec<(f64, Vector2<f64>)>,
    frame: Frame,
}

/// A ball in flight after a kick.
#[derive(Clone, Debug)]
pub struct Flight {
    kick: Kick,
    rest_since_s: Option<f64>,
    undecided: Option<Undecided>,
    /// A robot that touched the ball and may be controlling it, and when it touched.
    contact: Option<(RobotKey, Moment)>,
    /// The last robot that gained the ball on its dribbler before anybody controlled it.
    gain: Option<Gain>,
    /// The first robot that touched the ball without controlling it.
    deflected_by: Option<RobotKey>,
    /// A robot the ball passed within the touch distance of, not yet known to have touched it.
    grazed: Option<Graze>,
    /// The ball's direction of motion in the last frame, when it moved fast enough to have one.
    direction: Option<Vector2<f64>>,
}

/// A ball that passed within the touch distance of a robot without the bodies meeting on the
/// frames: a deflection once its direction turns ([`EventConfig::graze_turn_rad`]).
#[derive(Clone, Copy, Debug)]
struct Graze {
    robot: RobotKey,
    t_s: f64,
    /// The ball's direction before it passed the robot.
    before: Vector2<f64>,
}

/// A robot that gained a ball in flight on its dribbler: it controls the ball once it has
/// kept it there for [`EventConfig::reception_hold_s`].
#[derive(Clone, Copy, Debug)]
struct Gain {
    robot: RobotKey,
    /// Its first touch (the reception time if it controls the ball).
    since: Moment,
    /// When it gained the ball.
    gained_s: f64,
    /// Whether it still keeps the ball (within the keep margin).
    keeps: bool,
}

/// What a frame did to a ball in flight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlightStep {
    /// Still going.
    Flying,
    /// This robot controlled it, having touched it first at this moment.
    Received(RobotKey, Moment),
    /// It rested untouched for [`EventConfig::rest_timeout_s`].
    Rested,
}

impl Flight {
    /// A path starting with `kick` (its target not yet decided), seen in `frame`.
    pub fn new(kick: Kick, frame: &Frame) -> Self {
        Flight {
            undecided: Some(Undecided {
                samples: vec![(frame.t_s, kick.pos)],
                frame: frame.clone(),
            }),
            kick,
            rest_since_s: None,
            contact: None,
            gain: None,
            deflected_by: None,
            grazed: None,
            direction: None,
        }
    }

    pub fn kick(&self) -> &Kick {
        &self.kick
    }

    /// When `robot` first touched the ball, if it gained it on its dribbler and the ball left
    /// before [`EventConfig::reception_hold_s`] was over, or has not yet: a receiver that
    /// kicks again at once (its kick is confirmed only once the ball has left it).
    pub fn gained_by(&self, robot: RobotKey) -> Option<Moment> {
        self.gain.filter(|g| g.robot == robot).map(|g| g.since)
    }

    /// Takes the next frame: its contacts, and the ball's position and speed.
    pub fn step(
        &mut self,
        frame: &Frame,
        found: &[Contact],
        ball: Moment,
        speed: f64,
        config: &EventConfig,
    ) -> FlightStep {
        let t = frame.t_s;
        // The flight's apex counts as soon as the source knows it: the vision path may
        // recognise a chip seen by one camera only after the ball has passed its apex. A ball
        // a robot has gained on its dribbler is no longer this kick's flight: what it does
        // next (a chip of its own) is not this kick's height.
        if self.gain.is_none()
            && let Some(ball) = frame.ball
            && let Some(height) = ball.height_m
        {
            let highest = ball.apex_m.map_or(height, |apex| apex.max(height));
            let chipped = self.kick.chipped.unwrap_or(false) || highest > config.chip_height_m;
            self.kick.chipped = Some(chipped);
        }
        if let Some(undecided) = &mut self.undecided {
            undecided.samples.push((t, ball.ball));
            undecided.frame = frame.clone();
            if t - undecided.samples[0].0 >= config.kick_target_window_s - 1e-9 {
                self.decide(config);
            }
        }
        if let Some(step) = self.reception(frame, found, ball, speed, config) {
            return step;
        }
        if speed < config.ball_rest_speed_mps {
            let since = *self.rest_since_s.get_or_insert(t);
            if t - since >= config.rest_timeout_s {
                return FlightStep::Rested;
            }
        } else {
            self.rest_since_s = None;
        }
        FlightStep::Flying
    }

    /// Whether a robot controls the ball now (see the module documentation).
    fn reception(
        &mut self,
        frame: &Frame,
        found: &[Contact],
        ball: Moment,
        speed: f64,
        config: &EventConfig,
    ) -> Option<FlightStep> {
        let kicker = self.kick.kicker;
        let blind = ball.t_s - self.kick.t_s < config.kicker_blind_s;
        let eligible = |c: &&Contact| !(blind && c.robot == kicker);
        let closest = |a: &&Contact, b: &&Contact| a.distance_m.total_cmp(&b.distance_m);
        let kept = |gain: Gain| {
            (ball.t_s - gain.gained_s >= config.reception_hold_s - 1e-9)
                .then_some(FlightStep::Received(gain.robot, gain.since))
        };
        // What the kick was aimed at is read from the path up to the first touch by another
        // robot (a gain or a contact), whether or not that robot goes on to control the ball.
        if found
            .iter()
            .filter(eligible)
            .any(|c| c.holds_to_gain || c.colliding)
        {
            self.decide(config);
        }
        if let Some(gain) = self.gain.as_mut().filter(|g| g.keeps) {
            if found
                .iter()
                .any(|c| c.robot == gain.robot && c.holds_to_keep)
            {
                return kept(*gain);
            }
            // The ball came off its dribbler before the robot had it under control: the
            // touch was a deflection, and the path goes on.
            gain.keeps = false;
            let robot = gain.robot;
            self.contact = None;
            self.deflected_by.get_or_insert(robot);
        }
        if let Some(holder) = found
            .iter()
            .filter(eligible)
            .filter(|c| c.holds_to_gain)
            .min_by(closest)
        {
            let since = match self.contact {
                Some((robot, since)) if robot == holder.robot => since,
                _ => ball,
            };
            let gain = Gain {
                robot: holder.robot,
                since,
                gained_s: ball.t_s,
                keeps: true,
            };
            self.gain = Some(gain);
            return kept(gain);
        }
        if let Some((robot, since)) = self.contact {
            let reach = frame.geometry.max_robot_radius_m
                + frame.geometry.ball_radius_m
                + config.hold_keep_margin_m;
            let near = frame
                .robot(robot)
                .is_some_and(|r| (r.pos - ball.ball).norm() <= reach);
            if near && speed < config.ball_rest_speed_mps {
                return Some(FlightStep::Received(robot, since));
            }
            if !near || ball.t_s - since.t_s > config.reception_window_s {
                self.deflected_by.get_or_insert(robot);
                self.contact = None;
            }
        }
        if self.contact.is_none()
            && let Some(toucher) = found
                .iter()
                .filter(eligible)
                .filter(|c| c.colliding)
                .min_by(closest)
        {
            self.contact = Some((toucher.robot, ball));
        }
        let grazer = found
            .iter()
            .filter(eligible)
            .filter(|c| c.touching && !c.colliding)
            .min_by(closest)
            .map(|c| c.robot);
        self.graze(frame, grazer, config);
        None
    }

    /// Follows a graze: `grazer` is the nearest robot the ball passed within the touch distance
    /// of in this frame without the bodies meeting. Once the ball's direction turns by
    /// [`EventConfig::graze_turn_rad`] within [`EventConfig::graze_window_s`] of a graze, that
    /// robot deflected it, and the target is decided from the path up to the graze.
    fn graze(&mut self, frame: &Frame, grazer: Option<RobotKey>, config: &EventConfig) {
        let t = frame.t_s;
        let direction = frame
            .ball
            .filter(|b| b.vel.norm() >= config.kick_min_speed_mps)
            .and_then(|b| b.vel.try_normalize(1e-9));
        let settled = self.deflected_by.is_some() || self.contact.is_some() || self.gain.is_some();
        if settled {
            self.grazed = None;
        }
        if let Some(graze) = self.grazed {
            let turned = direction.is_some_and(|d| d.angle(&graze.before) > config.graze_turn_rad);
            if turned {
                self.deflected_by = Some(graze.robot);
                self.grazed = None;
                if let Some(undecided) = &mut self.undecided {
                    undecided.samples.retain(|&(s, _)| s <= graze.t_s + 1e-9);
                }
                self.decide(config);
            } else if t - graze.t_s > config.graze_window_s + 1e-9 {
                self.grazed = None;
            }
        }
        if !settled
            && self.grazed.is_none()
            && let (Some(robot), Some(before)) = (grazer, self.direction)
        {
            self.grazed = Some(Graze {
                robot,
                t_s: t,
                before,
            });
        }
        self.direction = direction;
    }

    /// Decides the target from what was seen so far, if it is not decided yet.
    fn decide(&mut self, config: &EventConfig) {
        let Some(undecided) = self.undecided.take() else {
            return;
        };
        let kick_direction =
            Vector2::new(self.kick.direction_rad.cos(), self.kick.direction_rad.sin());
        let direction = fitted_direction(&undecided.samples).unwrap_or(kick_direction);
        let line = KickLine {
            kicker: self.kick.kicker,
            origin: self.kick.pos,
            direction,
            speed_mps: self.kick.speed_mps,
        };
        let (target, receiver) = classify(&undecided.frame, &line, config);
        self.kick.target = target;
        self.kick.intended_receiver = receiver;
        self.kick.direction_rad = direction.y.atan2(direction.x);
    }

    /// The outcome when the ball left the field at `pos`: `goal` into the goal the kicker's
    /// team attacks; else for a shot `missed` (or `saved`/`blocked` when an opponent deflected
    /// it); else `deflected` when someone touched it on the way, `out` when nobody did.
    pub fn left_field(
        &mut self,
        pos: Vector2<f64>,
        frame: &Frame,
        config: &EventConfig,
    ) -> KickOutcome {
        self.decide(config);
        if let Some(goal) = goal_entered(pos, &frame.geometry) {
            let attacked = attacked_goal_sign(self.kick.kicker.team, &frame.referee);
            if attacked.is_none_or(|sign| sign == goal) {
                return KickOutcome::Goal;
            }
        }
        self.uncontrolled(KickOutcome::Out, frame)
    }

    /// The outcome of a path that ended with nobody controlling the ball, `plain` when nobody
    /// touched it either.
    fn uncontrolled(&self, plain: KickOutcome, frame: &Frame) -> KickOutcome {
        match (self.kick.target, self.deflected_by) {
            (KickTarget::Shot, Some(robot)) if robot.team != self.kick.kicker.team => {
                shot_stopped_by(robot, frame)
            }
            (KickTarget::Shot, _) if plain == KickOutcome::Out => KickOutcome::Missed,
            (_, Some(_)) => KickOutcome::Deflected,
            _ => plain,
        }
    }

    /// The kick, its path ended at `at` because `robot` controlled the ball.
    pub fn received(
        mut self,
        robot: RobotKey,
        at: Moment,
        frame: &Frame,
        config: &EventConfig,
    ) -> Kick {
        self.decide(config);
        let outcome = reception_outcome(&self.kick, robot, frame);
        settle(self.kick, outcome, Some(robot), at)
    }

    /// The kick, its path ended at `at` with the ball at rest untouched.
    pub fn rested(mut self, at: Moment, frame: &Frame, config: &EventConfig) -> Kick {
        self.decide(config);
        let outcome = self.uncontrolled(KickOutcome::Stopped, frame);
        let receiver = self.deflected_by;
        settle(self.kick, outcome, receiver, at)
    }

    /// The kick, its path ended at `at` by a stoppage, the ball leaving the field (`outcome`
    /// from [`Self::left_field`]) or the end of the input.
    pub fn ended(mut self, outcome: KickOutcome, at: Moment, config: &EventConfig) -> Kick {
        self.decide(config);
        let receiver = self.deflected_by;
        settle(self.kick, outcome, receiver, at)
    }
}

/// `saved` when `robot` is its team's goalkeeper (from the referee), else `blocked`.
fn shot_stopped_by(robot: RobotKey, frame: &Frame) -> KickOutcome {
    let goalkeeper = match robot.team {
        Team::Yellow => frame.referee.yellow_goalkeeper,
        Team::Blue => frame.referee.blue_goalkeeper,
    };
    if robot.id == goalkeeper {
        KickOutcome::Saved
    } else {
        KickOutcome::Blocked
    }
}

/// The outcome of a kick whose path ended with `robot` controlling the ball.
pub fn reception_outcome(kick: &Kick, robot: RobotKey, frame: &Frame) -> KickOutcome {
    if robot == kick.kicker {
        return KickOutcome::Stopped;
    }
    let same_team = robot.team == kick.kicker.team;
    match kick.target {
        _ if same_team => KickOutcome::Completed,
        KickTarget::Shot => shot_stopped_by(robot, frame),
        _ => KickOutcome::Intercepted,
    }
}

/// How the possession of the robot that ended a kick's path starts.
pub fn reception_start(kick: &Kick, robot: RobotKey) -> PossessionStart {
    if robot.team == kick.kicker.team {
        PossessionStart::Received
    } else {
        PossessionStart::Intercepted
    }
}

/// The kick with its path ended at `at`.
fn settle(mut kick: Kick, outcome: KickOutcome, receiver: Option<RobotKey>, at: Moment) -> Kick {
    kick.outcome = outcome;
    kick.receiver = receiver;
    kick.t_end_s = at.t_s.max(kick.t_s);
    kick.end_pos = at.ball;
    kick
}

#[cfg(test)]
#[path = "flight_tests.rs"]
mod tests;
