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
        None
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
mod tests {
    use super::*;
    use crate::events::scenes::{
        A, B, C, DT, frame, kick_onto, kicked_ball, kicks, possessions, robot, run,
    };
    use crate::events::{Event, PossessionEnd, PossessionStart};
    use nalgebra::Vector2;

    #[test]
    fn a_completed_pass() {
        // B waits at 3 m facing A; the ball stops on B's dribbler. Yellow attacks −x, so the
        // kick is aimed at B, not at a goal.
        let (events, arrive) = kick_onto(B, 3.0, 2.0, false);
        let kick = kicks(&events);
        assert_eq!(kick.len(), 1);
        let kick = kick[0];
        assert_eq!(
            (kick.kicker, kick.target, kick.intended_receiver),
            (A, KickTarget::Pass, Some(B))
        );
        assert_eq!(
            (kick.outcome, kick.receiver),
            (KickOutcome::Completed, Some(B))
        );
        assert!((kick.t_s - 0.5).abs() < DT, "kick at {}", kick.t_s);
        // The scene's ball slides at the 3 m/s² the kick fit corrects for: the fitted line
        // through 0.1 s of it, taken back to the kick, is 4 m/s up to the 60 Hz sampling.
        assert!((kick.speed_mps - 4.0).abs() < 0.02, "{}", kick.speed_mps);
        let p = possessions(&events);
        assert_eq!(p[0].robot, A);
        // The game runs from the first frame: no restart command was seen being given.
        assert_eq!(
            (p[0].start, p[0].end),
            (PossessionStart::Collected, PossessionEnd::Kick)
        );
        assert!((p[0].t_end_s - kick.t_s).abs() < 1e-9);
        assert_eq!((p[1].robot, p[1].start), (B, PossessionStart::Received));
        assert!((p[1].t_start_s - arrive).abs() <= DT + 1e-9);
    }

    #[test]
    fn a_kick_straight_into_an_opponent() {
        // C stands 0.5 m ahead of A, facing it; the ball stops against C.
        let (events, _) = kick_onto(C, 0.5, 1.5, true);
        let kick = kicks(&events);
        assert_eq!(kick.len(), 1);
        // The ray from (0.11, 0) along +x hits the goal at +6 m that yellow attacks: a shot,
        // blocked by a field player.
        assert_eq!(
            (kick[0].target, kick[0].outcome, kick[0].receiver),
            (KickTarget::Shot, KickOutcome::Blocked, Some(C))
        );
        let p = possessions(&events);
        assert_eq!((p[1].robot, p[1].start), (C, PossessionStart::Intercepted));
    }

    #[test]
    fn chips_are_told_from_flat_kicks_where_the_height_is_known() {
        // The same kick four times: no height (vision without camera positions), flat
        // (z = 0), a chip that rises to 0.3 m, and a chip recognised on its way down (seen at
        // 0.1 m with its flight's fitted apex at 0.25 m).
        for (height, apex, want) in [
            (None, None, None),
            (Some(0.0), None, Some(false)),
            (Some(0.3), None, Some(true)),
            (Some(0.1), Some(0.25), Some(true)),
        ] {
            let events = run(1.2, |t| {
                let mut f = frame(t, kicked_ball(t), vec![robot(A, 0.0, 0.0, 0.0)], true);
                if let Some(ball) = f.ball.as_mut() {
                    let flying = (0.6..0.9).contains(&t);
                    ball.height_m = height.map(|h: f64| if flying { h } else { 0.0 });
                    ball.apex_m = apex.filter(|_| flying);
                }
                f
            });
            assert_eq!(kicks(&events)[0].chipped, want, "{height:?} {apex:?}");
        }
    }

    #[test]
    fn a_stoppage_ends_the_pass_in_flight() {
        let events = run(1.5, |t| {
            frame(
                t,
                kicked_ball(t),
                vec![
                    robot(A, 0.0, 0.0, 0.0),
                    robot(B, 5.0, 0.0, std::f64::consts::PI),
                ],
                t < 0.8,
            )
        });
        let kick = kicks(&events);
        assert_eq!(kick.len(), 1);
        assert_eq!(
            (kick[0].outcome, kick[0].receiver),
            (KickOutcome::Stopped, None)
        );
        assert!((kick[0].t_end_s - 0.8).abs() <= DT + 1e-9);
    }

    #[test]
    fn a_ball_leaving_the_field_ends_everything() {
        // Kicked along +y from (0, 4.4): the touch line of a Div A field is at 4.5 m.
        let events = run(1.2, |t| {
            let ball = if t < 0.5 {
                (0.0, 4.4115, 0.0, 0.0)
            } else {
                (0.0, 4.4115 + 3.0 * (t - 0.5), 0.0, 3.0)
            };
            frame(
                t,
                ball,
                vec![robot(A, 0.0, 4.3, std::f64::consts::FRAC_PI_2)],
                true,
            )
        });
        let kick = kicks(&events);
        assert_eq!(
            (kick[0].target, kick[0].outcome),
            (KickTarget::Clear, KickOutcome::Out)
        );
        assert!(kick[0].end_pos.y > 4.5 + 0.0215);
    }

    #[test]
    fn a_brush_is_no_reception_and_the_ball_goes_on() {
        // A shoots along +x. B stands 1.5 m ahead, 0.115 m beside the line (not in the ball's
        // way, which is within 0.1115 m), facing across it: the ball brushes it (its path comes
        // within the touch distance, 0.1215 m) and rolls on to C, which takes
        // it at 3 m: the shot was blocked by C, not received by B.
        let stop_x = 3.0 - 0.1115;
        let arrive = 0.5 + (stop_x - 0.1115) / 4.0;
        let events = run(2.0, |t| {
            let ball = if t < arrive {
                kicked_ball(t)
            } else {
                (stop_x, 0.0, 0.0, 0.0)
            };
            frame(
                t,
                ball,
                vec![
                    robot(A, 0.0, 0.0, 0.0),
                    robot(B, 1.5, 0.115, std::f64::consts::FRAC_PI_2),
                    robot(C, 3.0, 0.0, std::f64::consts::PI),
                ],
                true,
            )
        });
        let kick = kicks(&events);
        assert_eq!(kick.len(), 1);
        assert_eq!(
            (kick[0].target, kick[0].outcome, kick[0].receiver),
            (KickTarget::Shot, KickOutcome::Blocked, Some(C)),
            "{kick:?}"
        );
        assert!((kick[0].t_end_s - arrive).abs() <= DT + 1e-9);
    }

    #[test]
    fn a_deflection_that_ends_uncontrolled_is_deflected() {
        // A clears along y = 1.2 (beside the goal mouth); opponent C, 0.1 m beside the line,
        // brushes the ball, which rolls on over the goal line: `deflected`, C touched it.
        let events = run(3.0, |t| {
            let ball = if t < 0.5 {
                (0.1115, 1.2, 0.0, 0.0)
            } else {
                (0.1115 + 4.0 * (t - 0.5), 1.2, 4.0, 0.0)
            };
            frame(
                t,
                ball,
                vec![
                    robot(A, 0.0, 1.2, 0.0),
                    robot(C, 1.5, 1.3, std::f64::consts::FRAC_PI_2),
                ],
                true,
            )
        });
        let kick = kicks(&events);
        assert_eq!(kick.len(), 1);
        assert_eq!(
            (kick[0].target, kick[0].outcome, kick[0].receiver),
            (KickTarget::Clear, KickOutcome::Deflected, Some(C)),
            "{kick:?}"
        );
    }

    /// A passes along +x at 4 m/s (`kicked_ball`) to B, 2 m ahead facing it, until the first
    /// frame (60 Hz) at which the ball would be past B's front; from then on the ball is
    /// `after(time since, front x)`. Returns the events and that frame's time.
    fn pass_to_b(
        end_after: f64,
        after: impl Fn(f64, f64) -> (f64, f64, f64, f64),
    ) -> (Vec<Event>, f64) {
        let front = 2.0 - 0.1115;
        let arrive = (0..600)
            .map(|k| f64::from(k) * DT)
            .find(|&t| kicked_ball(t).0 >= front)
            .unwrap();
        let events = run(arrive + end_after, |t| {
            let ball = if t < arrive {
                kicked_ball(t)
            } else {
                after(t - arrive, front)
            };
            frame(
                t,
                ball,
                vec![
                    robot(A, 0.0, 0.0, 0.0),
                    robot(B, 2.0, 0.0, std::f64::consts::PI),
                ],
                true,
            )
        });
        (events, arrive)
    }

    #[test]
    fn a_pass_that_bounces_off_the_dribbler_is_not_received() {
        // The ball reaches teammate B's dribbler and comes straight back off it at 0.8 m/s,
        // out of B's keep margin after three frames, and rests 0.32 m in front of it: B
        // touched it and never had it, a deflection. (A single frame on the dribbler used to
        // count as a reception.)
        let (events, _) = pass_to_b(2.5, |since, front| {
            if since < 0.4 {
                (front - 0.8 * since, 0.0, -0.8, 0.0)
            } else {
                (front - 0.32, 0.0, 0.0, 0.0)
            }
        });
        let kick = kicks(&events);
        assert_eq!(kick.len(), 1, "{kick:?}");
        assert_eq!(
            (kick[0].outcome, kick[0].receiver),
            (KickOutcome::Deflected, Some(B)),
            "{kick:?}"
        );
    }

    #[test]
    fn a_receiver_that_kicks_on_at_once_received_the_pass_at_its_first_touch() {
        // B stops the ball on its dribbler and kicks it back along −x at 3 m/s two frames
        // later, before the reception's 0.1 s hold is over: the pass was completed when the
        // ball reached B, and B's possession starts there.
        let fired = 2.0 * DT;
        let (events, arrive) = pass_to_b(1.0 + fired, |since, front| {
            if since < fired {
                (front, 0.0, 0.0, 0.0)
            } else {
                (front - 3.0 * (since - fired), 0.0, -3.0, 0.0)
            }
        });
        let kick = kicks(&events);
        assert_eq!(kick.len(), 2, "{kick:?}");
        assert_eq!(
            (kick[0].outcome, kick[0].receiver, kick[1].kicker),
            (KickOutcome::Completed, Some(B), B),
            "{kick:?}"
        );
        assert!((kick[0].t_end_s - arrive).abs() <= DT + 1e-9, "{kick:?}");
        let p = possessions(&events);
        let b = p.iter().find(|p| p.robot == B).expect("B's possession");
        assert_eq!(b.start, PossessionStart::Received);
        assert!((b.t_start_s - arrive).abs() <= DT + 1e-9, "{p:?}");
    }

    #[test]
    fn a_ball_stopping_against_a_robot_is_received() {
        // The ball stops against B's side (not on its dribbler): B controls it.
        let stop_x = 3.0 - 0.1115;
        let arrive = 0.5 + (stop_x - 0.1115) / 4.0;
        let events = run(2.0, |t| {
            let ball = if t < arrive {
                kicked_ball(t)
            } else {
                (stop_x, 0.0, 0.0, 0.0)
            };
            frame(
                t,
                ball,
                vec![
                    robot(A, 0.0, 0.0, 0.0),
                    robot(B, 3.0, 0.0, std::f64::consts::FRAC_PI_2),
                ],
                true,
            )
        });
        let kick = kicks(&events);
        assert_eq!(
            (kick[0].outcome, kick[0].receiver),
            (KickOutcome::Completed, Some(B)),
            "{kick:?}"
        );
        assert!((kick[0].t_end_s - arrive).abs() <= DT + 1e-9);
        let p = possessions(&events);
        assert_eq!((p[1].robot, p[1].start), (B, PossessionStart::Received));
    }

    #[test]
    fn the_target_comes_from_the_path_before_anyone_else_touched_the_ball() {
        // A passes along +x at 3 m/s to B, 1.5 m ahead on the line. The ball grazes the back
        // of opponent C (facing away), 0.1 m beside the line 0.6 m ahead, after 0.16 s and
        // goes off at (1.5, −2) m/s. The target decided over the whole 0.15 s would read a
        // line bent by C's touch, which misses B; what A aimed at is the line up to C: a
        // pass to B, deflected by C.
        let graze = 0.5 + (0.6 - 0.1115) / 3.0;
        let events = run(3.0, |t| {
            let ball = if t < 0.5 {
                (0.1115, 0.0, 0.0, 0.0)
            } else if t < graze {
                (0.1115 + 3.0 * (t - 0.5), 0.0, 3.0, 0.0)
            } else if t < graze + 0.4 {
                let since = t - graze;
                (0.6 + 1.5 * since, -2.0 * since, 1.5, -2.0)
            } else {
                (1.2, -0.8, 0.0, 0.0)
            };
            let robots = vec![
                robot(A, 0.0, 0.0, 0.0),
                robot(B, 1.5, 0.0, std::f64::consts::PI),
                robot(C, 0.6, 0.1, std::f64::consts::FRAC_PI_2),
            ];
            frame(t, ball, robots, true)
        });
        let kick = kicks(&events);
        assert_eq!(kick.len(), 1, "{kick:?}");
        assert_eq!(
            (kick[0].target, kick[0].intended_receiver, kick[0].outcome),
            (KickTarget::Pass, Some(B), KickOutcome::Deflected),
            "{kick:?}"
        );
    }

    #[test]
    fn the_target_comes_from_the_first_part_of_the_path() {
        // A kicks along +x; B stands 1 m beside the line 3 m ahead while the target is
        // decided (0.15 s), then runs onto the line at 2 m/s from 0.8 s: what B did later does
        // not make the kick a pass; the ray also misses the goal mouth (y = 1.5): a clear.
        let events = run(1.5, |t| {
            let ball = if t < 0.5 {
                (0.1115, 1.5, 0.0, 0.0)
            } else {
                (0.1115 + 4.0 * (t - 0.5), 1.5, 4.0, 0.0)
            };
            let mut b = robot(B, 3.0, 2.5, std::f64::consts::PI);
            if t >= 0.8 {
                b.pos.y -= (2.0 * (t - 0.8)).min(1.0);
                b.vel = Vector2::new(0.0, -2.0);
            }
            frame(t, ball, vec![robot(A, 0.0, 1.5, 0.0), b], true)
        });
        let kick = kicks(&events);
        assert_eq!(
            (kick[0].target, kick[0].intended_receiver),
            (KickTarget::Clear, None),
            "{kick:?}"
        );
    }
}
