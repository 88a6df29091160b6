//! [`EventDetector`]: a push-based state machine over frames that finds touches, kicks (with
//! the path the ball took and its outcome) and per-robot possession segments.
//!
//! Per frame, while the game runs:
//! 1. the ball leaving the field ends the possession (`out`) and the ball's path (`out`,
//!    `goal` or `missed`);
//! 2. a kick is a rise of the ball speed by more than [`EventConfig::kick_speed_jump_mps`]
//!    within [`EventConfig::kick_window_s`], traced back along the ball's path to the robot it
//!    left in the direction of that robot's heading; the kick time is back-extrapolated to
//!    the moment the ball left the robot's front;
//! 3. contacts (touch along the ball's path since the last frame, or the ball on the
//!    dribbler) resolve a ball in flight (the first toucher other than the kicker is the
//!    receiver) and move the possession: a possessor keeps the ball while nobody else touches
//!    it (so a robot circling the resting ball still has it), and loses it to a robot that
//!    holds it while the possessor does not, or holds it clearly better.
//!
//! A stoppage ends whatever is open. The first possession after a restart command starts at
//! the command.

use std::collections::VecDeque;

use nalgebra::Vector2;

use super::config::EventConfig;
use super::contact::{Contact, angle_between, ball_contacts};
use super::field::{attacked_goal_sign, goal_entered, goal_line_crossing, is_out};
use super::kinematics::robot_travel_s;
use super::types::{
    Event, Kick, KickOutcome, KickTarget, Possession, PossessionEnd, PossessionStart, Touch,
};
use crate::world::{Frame, RobotKey, RobotState};

/// A kicked ball is not received by its own kicker within this time (s): the ball is still
/// leaving its dribbler. 0.3 s covers a 1 m/s kick clearing the 0.14 m mouth twice over.
const KICKER_BLIND_S: f64 = 0.3;
/// The ball sits this far (m) in front of the centre of the robot that holds it: robot radius
/// 0.09 + ball radius 0.0215 (the rules' maximum robot radius; kick back-extrapolation).
const BALL_HELD_OFFSET_M: f64 = 0.1115;
/// A possessor that is farther than this (m) from the ball no longer controls it: twice the
/// largest radius at which an align-non-dribbling robot circles the resting ball (0.24 m,
/// reference-log README), with margin.
const LOST_DISTANCE_M: f64 = 1.0;

#[derive(Clone, Debug)]
struct OpenPossession {
    robot: RobotKey,
    t_start_s: f64,
    log_time_start_ns: i64,
    start: PossessionStart,
    start_pos: Vector2<f64>,
}

#[derive(Clone, Debug)]
struct Flight {
    kick: Kick,
    rest_since_s: Option<f64>,
}

/// See the module documentation.
#[derive(Debug)]
pub struct EventDetector {
    config: EventConfig,
    previous_ball: Option<Vector2<f64>>,
    speeds: VecDeque<(f64, f64)>,
    last_kick_s: f64,
    kicks: usize,
    possession: Option<OpenPossession>,
    flight: Option<Flight>,
    restart: Option<(f64, i64)>,
    running: bool,
    ball_out: bool,
    touching: Vec<RobotKey>,
    last_frame: Option<(f64, i64)>,
}

impl EventDetector {
    pub fn new(config: EventConfig) -> Self {
        EventDetector {
            config,
            previous_ball: None,
            speeds: VecDeque::new(),
            last_kick_s: f64::NEG_INFINITY,
            kicks: 0,
            possession: None,
            flight: None,
            restart: None,
            running: false,
            ball_out: false,
            touching: Vec::new(),
            last_frame: None,
        }
    }

    /// Takes the next frame; settled events are appended to `out`.
    pub fn push(&mut self, frame: &Frame, out: &mut Vec<Event>) {
        let t = frame.t_s;
        let ns = frame.log_time_ns;
        self.last_frame = Some((t, ns));
        let ball_pos = frame.ball.map(|b| b.pos);
        if !frame.referee.running {
            if self.running {
                self.stop_all(
                    t,
                    ns,
                    ball_pos,
                    PossessionEnd::Stopped,
                    KickOutcome::Stopped,
                    out,
                );
            }
            self.running = false;
            self.reset_motion(ball_pos);
            return;
        }
        if !self.running {
            self.running = true;
            self.restart = Some((t, ns));
        }
        let Some(ball) = frame.ball else {
            return;
        };
        // 1. Out of the field.
        if is_out(ball.pos, &frame.geometry) {
            if !self.ball_out {
                self.ball_out = true;
                let outcome = match (&self.flight, goal_entered(ball.pos, &frame.geometry)) {
                    (Some(flight), Some(goal)) => {
                        let attacked = attacked_goal_sign(flight.kick.kicker.team, &frame.referee);
                        if attacked.is_none_or(|sign| sign == goal) {
                            KickOutcome::Goal
                        } else {
                            KickOutcome::Out
                        }
                    }
                    (Some(flight), None) if flight.kick.target == KickTarget::Shot => {
                        KickOutcome::Missed
                    }
                    _ => KickOutcome::Out,
                };
                self.stop_all(t, ns, Some(ball.pos), PossessionEnd::Out, outcome, out);
            }
            self.reset_motion(Some(ball.pos));
            return;
        }
        self.ball_out = false;
        // 2. Kicks.
        let speed = ball.vel.norm();
        self.speeds.push_back((t, speed));
        while self
            .speeds
            .front()
            .is_some_and(|(ts, _)| t - ts > self.config.kick_window_s + 1e-9)
        {
            self.speeds.pop_front();
        }
        let slowest = self
            .speeds
            .iter()
            .map(|(_, s)| *s)
            .fold(f64::INFINITY, f64::min);
        if speed >= self.config.kick_min_speed_mps
            && speed <= self.config.kick_max_speed_mps
            && speed - slowest >= self.config.kick_speed_jump_mps
            && t - self.last_kick_s >= self.config.kick_refractory_s
            && let Some((kicker, back_m)) = self.find_kicker(frame, ball.pos, ball.vel)
        {
            let t_kick = t - (back_m - BALL_HELD_OFFSET_M).max(0.0) / speed;
            let ns_kick = ns - ((t - t_kick) * 1e9).round() as i64;
            self.kick(frame, kicker, t_kick, ns_kick, ball.pos, ball.vel, out);
            self.previous_ball = Some(ball.pos);
            self.speeds.clear();
            self.speeds.push_back((t, speed));
            return;
        }
        // 3. Contacts.
        let found = ball_contacts(
            &frame.robots,
            &ball,
            self.previous_ball,
            &frame.geometry,
            &self.config,
        );
        for contact in found.iter().filter(|c| c.touching) {
            if !self.touching.contains(&contact.robot) {
                out.push(Event::Touch(Touch {
                    t_s: t,
                    log_time_ns: ns,
                    robot: contact.robot,
                    ball_pos: ball.pos,
                }));
            }
        }
        self.touching = found
            .iter()
            .filter(|c| c.touching)
            .map(|c| c.robot)
            .collect();
        self.update_flight(frame, &found, ball.pos, speed, out);
        if self.flight.is_none() {
            self.update_possession(frame, &found, ball.pos, out);
        }
        self.previous_ball = Some(ball.pos);
    }

    /// Ends whatever is open at the end of the input.
    pub fn finish(&mut self, out: &mut Vec<Event>) {
        if let Some((t, ns)) = self.last_frame {
            let pos = self.previous_ball;
            self.stop_all(
                t,
                ns,
                pos,
                PossessionEnd::Stopped,
                KickOutcome::Stopped,
                out,
            );
        }
    }

    fn reset_motion(&mut self, ball: Option<Vector2<f64>>) {
        self.previous_ball = ball;
        self.speeds.clear();
        self.touching.clear();
    }

    fn stop_all(
        &mut self,
        t: f64,
        ns: i64,
        ball: Option<Vector2<f64>>,
        end: PossessionEnd,
        outcome: KickOutcome,
        out: &mut Vec<Event>,
    ) {
        let pos = ball.unwrap_or_else(Vector2::zeros);
        self.close_possession(t, ns, pos, end, None, None, out);
        if let Some(flight) = self.flight.take() {
            out.push(Event::Kick(settle(flight.kick, outcome, None, t, pos)));
        }
        self.restart = None;
    }

    #[allow(clippy::too_many_arguments)]
    fn close_possession(
        &mut self,
        t: f64,
        ns: i64,
        pos: Vector2<f64>,
        end: PossessionEnd,
        kick: Option<usize>,
        taken_by: Option<RobotKey>,
        out: &mut Vec<Event>,
    ) {
        if let Some(open) = self.possession.take() {
            out.push(Event::Possession(Possession {
                robot: open.robot,
                t_start_s: open.t_start_s,
                t_end_s: t.max(open.t_start_s),
                log_time_start_ns: open.log_time_start_ns,
                log_time_end_ns: ns.max(open.log_time_start_ns),
                start: open.start,
                end,
                start_pos: open.start_pos,
                end_pos: pos,
                kick,
                taken_by,
            }));
        }
    }

    /// Opens a possession for `robot` at `t` (or at the pending restart command).
    fn open_possession(
        &mut self,
        robot: RobotKey,
        t: f64,
        ns: i64,
        start: PossessionStart,
        pos: Vector2<f64>,
    ) {
        let (t_start_s, log_time_start_ns, start) = match self.restart.take() {
            Some((rt, rns)) if start == PossessionStart::Collected => {
                (rt, rns, PossessionStart::Restart)
            }
            _ => (t, ns, start),
        };
        self.possession = Some(OpenPossession {
            robot,
            t_start_s,
            log_time_start_ns,
            start,
            start_pos: pos,
        });
    }

    /// The robot the ball left: its backward path passes the robot's centre closely, and the
    /// ball moves along the robot's heading. Returns the robot and how far back along the
    /// path (m) it stands.
    fn find_kicker(
        &self,
        frame: &Frame,
        ball: Vector2<f64>,
        vel: Vector2<f64>,
    ) -> Option<(RobotKey, f64)> {
        let direction = vel.normalize();
        let heading_of_ball = direction.y.atan2(direction.x);
        frame
            .robots
            .iter()
            .filter_map(|robot| {
                let rel = robot.pos - ball;
                let back = -rel.dot(&direction);
                if !(0.0..=self.config.kicker_search_m).contains(&back) {
                    return None;
                }
                let lateral = (rel + direction * back).norm();
                let heading_ok = angle_between(robot.theta_rad, heading_of_ball)
                    <= self.config.kick_heading_tolerance_rad;
                (lateral <= self.config.kicker_distance_m && heading_ok)
                    .then_some((robot.key, back, lateral))
            })
            .min_by(|a, b| a.2.total_cmp(&b.2))
            .map(|(key, back, _)| (key, back))
    }

    #[allow(clippy::too_many_arguments)]
    fn kick(
        &mut self,
        frame: &Frame,
        kicker: RobotKey,
        t_kick: f64,
        ns_kick: i64,
        ball: Vector2<f64>,
        vel: Vector2<f64>,
        out: &mut Vec<Event>,
    ) {
        self.last_kick_s = frame.t_s;
        // A ball still in flight was taken by the kicker (a one-touch redirect).
        if let Some(flight) = self.flight.take() {
            let outcome = reception_outcome(&flight.kick, kicker, frame);
            let start = reception_start(&flight.kick, kicker);
            out.push(Event::Kick(settle(
                flight.kick,
                outcome,
                Some(kicker),
                t_kick,
                ball,
            )));
            self.open_possession(kicker, t_kick, ns_kick, start, ball);
        }
        match &self.possession {
            Some(open) if open.robot == kicker => {}
            Some(open) => {
                let end = if open.robot.team == kicker.team {
                    PossessionEnd::Lost
                } else {
                    PossessionEnd::Stolen
                };
                let start = if end == PossessionEnd::Stolen {
                    PossessionStart::Stolen
                } else {
                    PossessionStart::Collected
                };
                self.close_possession(t_kick, ns_kick, ball, end, None, Some(kicker), out);
                self.open_possession(kicker, t_kick, ns_kick, start, ball);
            }
            None => self.open_possession(kicker, t_kick, ns_kick, PossessionStart::Collected, ball),
        }
        let index = self.kicks;
        self.kicks += 1;
        self.close_possession(
            t_kick,
            ns_kick,
            ball,
            PossessionEnd::Kick,
            Some(index),
            None,
            out,
        );
        let speed = vel.norm();
        let direction = vel / speed;
        let (target, intended_receiver) = self.classify(frame, kicker, ball, direction, speed);
        self.flight = Some(Flight {
            kick: Kick {
                index,
                t_s: t_kick,
                log_time_ns: ns_kick,
                kicker,
                pos: ball,
                speed_mps: speed,
                direction_rad: direction.y.atan2(direction.x),
                target,
                intended_receiver,
                outcome: KickOutcome::Stopped,
                receiver: None,
                t_end_s: t_kick,
                end_pos: ball,
                chipped: None,
            },
            rest_since_s: None,
        });
    }

    /// A pass when a teammate ahead can reach the kick line before the ball (the one closest
    /// to the line is the intended receiver), else a shot when the ray hits the attacked goal
    /// mouth (widened), else a clear.
    fn classify(
        &self,
        frame: &Frame,
        kicker: RobotKey,
        ball: Vector2<f64>,
        direction: Vector2<f64>,
        speed: f64,
    ) -> (KickTarget, Option<RobotKey>) {
        let geometry = &frame.geometry;
        let receiver = frame
            .team(kicker.team)
            .filter(|r| r.key != kicker)
            .filter_map(|r| {
                let rel = r.pos - ball;
                let along = rel.dot(&direction);
                let lateral = (rel - direction * along).norm();
                let to_line = (lateral - geometry.max_robot_radius_m).max(0.0);
                let reachable = along > 0.0
                    && robot_travel_s(
                        to_line,
                        self.config.receiver_max_speed_mps,
                        self.config.receiver_max_accel_mps2,
                    ) <= self.config.ball_roll().travel_s(speed, along);
                reachable.then_some((r.key, lateral))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(key, _)| key);
        if let Some(key) = receiver {
            return (KickTarget::Pass, Some(key));
        }
        let mouth = geometry.goal_width_m / 2.0 + self.config.shot_goal_margin_m;
        let goals: Vec<f64> = match attacked_goal_sign(kicker.team, &frame.referee) {
            Some(sign) => vec![sign],
            None => vec![1.0, -1.0],
        };
        let shot = goals.into_iter().any(|sign| {
            goal_line_crossing(ball, direction, sign, geometry).is_some_and(|y| y.abs() <= mouth)
        });
        if shot {
            (KickTarget::Shot, None)
        } else {
            (KickTarget::Clear, None)
        }
    }

    fn update_flight(
        &mut self,
        frame: &Frame,
        found: &[Contact],
        ball: Vector2<f64>,
        speed: f64,
        out: &mut Vec<Event>,
    ) {
        let Some(flight) = &mut self.flight else {
            return;
        };
        let t = frame.t_s;
        if let Some(height) = frame.ball.and_then(|b| b.height_m) {
            let chipped =
                flight.kick.chipped.unwrap_or(false) || height > self.config.chip_height_m;
            flight.kick.chipped = Some(chipped);
        }
        let kicker = flight.kick.kicker;
        let blind = t - flight.kick.t_s < KICKER_BLIND_S;
        let toucher = found
            .iter()
            .filter(|c| (c.colliding || c.holds_to_gain) && !(blind && c.robot == kicker))
            .min_by(|a, b| a.distance_m.total_cmp(&b.distance_m))
            .map(|c| c.robot);
        if let Some(robot) = toucher {
            let Some(flight) = self.flight.take() else {
                return;
            };
            let outcome = reception_outcome(&flight.kick, robot, frame);
            let start = reception_start(&flight.kick, robot);
            out.push(Event::Kick(settle(
                flight.kick,
                outcome,
                Some(robot),
                t,
                ball,
            )));
            self.open_possession(robot, t, frame.log_time_ns, start, ball);
            return;
        }
        if speed < self.config.ball_rest_speed_mps {
            let since = *flight.rest_since_s.get_or_insert(t);
            if t - since >= self.config.rest_timeout_s
                && let Some(flight) = self.flight.take()
            {
                out.push(Event::Kick(settle(
                    flight.kick,
                    KickOutcome::Stopped,
                    None,
                    t,
                    ball,
                )));
            }
        } else {
            flight.rest_since_s = None;
        }
    }

    fn update_possession(
        &mut self,
        frame: &Frame,
        found: &[Contact],
        ball: Vector2<f64>,
        out: &mut Vec<Event>,
    ) {
        let t = frame.t_s;
        let ns = frame.log_time_ns;
        // The robot holding the ball best among those that could gain it.
        let gaining = |except: Option<RobotKey>| {
            found
                .iter()
                .filter(|c| c.holds_to_gain && Some(c.robot) != except)
                .min_by(|a, b| a.dribbler_gap_m.total_cmp(&b.dribbler_gap_m))
                .copied()
        };
        let Some(open) = &self.possession else {
            if let Some(first) = gaining(None) {
                self.open_possession(first.robot, t, ns, PossessionStart::Collected, ball);
            }
            return;
        };
        let holder = open.robot;
        let own = found
            .iter()
            .find(|c| c.robot == holder && c.holds_to_keep)
            .copied();
        let takeover = gaining(Some(holder)).filter(|other| match own {
            None => true,
            Some(own) => other.dribbler_gap_m + self.config.takeover_margin_m < own.dribbler_gap_m,
        });
        if let Some(other) = takeover {
            let stolen = other.robot.team != holder.team;
            let (end, start) = if stolen {
                (PossessionEnd::Stolen, PossessionStart::Stolen)
            } else {
                (PossessionEnd::Lost, PossessionStart::Collected)
            };
            self.close_possession(t, ns, ball, end, None, Some(other.robot), out);
            self.open_possession(other.robot, t, ns, start, ball);
            return;
        }
        if own.is_none()
            && frame
                .robot(holder)
                .is_some_and(|r: &RobotState| (r.pos - ball).norm() > LOST_DISTANCE_M)
        {
            self.close_possession(t, ns, ball, PossessionEnd::Lost, None, None, out);
        }
    }
}

/// The outcome of a kick whose path ended at `robot`'s touch.
fn reception_outcome(kick: &Kick, robot: RobotKey, frame: &Frame) -> KickOutcome {
    if robot == kick.kicker {
        return KickOutcome::Stopped;
    }
    let same_team = robot.team == kick.kicker.team;
    match kick.target {
        KickTarget::Shot if same_team => KickOutcome::Completed,
        KickTarget::Shot => {
            let goalkeeper = match robot.team {
                crate::world::Team::Yellow => frame.referee.yellow_goalkeeper,
                crate::world::Team::Blue => frame.referee.blue_goalkeeper,
            };
            if robot.id == goalkeeper {
                KickOutcome::Saved
            } else {
                KickOutcome::Blocked
            }
        }
        _ if same_team => KickOutcome::Completed,
        _ => KickOutcome::Intercepted,
    }
}

fn reception_start(kick: &Kick, robot: RobotKey) -> PossessionStart {
    if robot.team == kick.kicker.team {
        PossessionStart::Received
    } else {
        PossessionStart::Intercepted
    }
}

fn settle(
    mut kick: Kick,
    outcome: KickOutcome,
    receiver: Option<RobotKey>,
    t: f64,
    pos: Vector2<f64>,
) -> Kick {
    kick.outcome = outcome;
    kick.receiver = receiver;
    kick.t_end_s = t.max(kick.t_s);
    kick.end_pos = pos;
    kick
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{BallState, RefereeState, Team, geometry::Division};

    const DT: f64 = 1.0 / 60.0;
    const A: RobotKey = RobotKey {
        team: Team::Yellow,
        id: 1,
    };
    const B: RobotKey = RobotKey {
        team: Team::Yellow,
        id: 2,
    };
    const C: RobotKey = RobotKey {
        team: Team::Blue,
        id: 3,
    };

    fn robot(key: RobotKey, x: f64, y: f64, theta: f64) -> RobotState {
        RobotState {
            key,
            pos: Vector2::new(x, y),
            theta_rad: theta,
            vel: Vector2::zeros(),
            omega_radps: 0.0,
            visible: true,
        }
    }

    fn frame(t: f64, ball: (f64, f64, f64, f64), robots: Vec<RobotState>, running: bool) -> Frame {
        let mut robots = robots;
        robots.sort_by_key(|r| r.key);
        Frame {
            log_time_ns: (t * 1e9) as i64,
            t_s: t,
            ball: Some(BallState {
                pos: Vector2::new(ball.0, ball.1),
                vel: Vector2::new(ball.2, ball.3),
                height_m: None,
                visible: true,
            }),
            robots,
            referee: RefereeState {
                running,
                positive_half: Some(Team::Blue),
                blue_goalkeeper: 0,
                ..RefereeState::default()
            },
            geometry: Division::A.geometry(),
        }
    }

    /// Runs the detector over frames at 60 Hz from t = 0 to `end`, made by `scene(t)`.
    fn run(end: f64, scene: impl Fn(f64) -> Frame) -> Vec<Event> {
        let mut detector = EventDetector::new(EventConfig::default());
        let mut out = Vec::new();
        let mut t = 0.0;
        while t <= end {
            detector.push(&scene(t), &mut out);
            t += DT;
        }
        detector.finish(&mut out);
        out
    }

    fn kicks(events: &[Event]) -> Vec<&Kick> {
        events
            .iter()
            .filter_map(|e| {
                if let Event::Kick(k) = e {
                    Some(k)
                } else {
                    None
                }
            })
            .collect()
    }

    fn possessions(events: &[Event]) -> Vec<&Possession> {
        events
            .iter()
            .filter_map(|e| {
                if let Event::Possession(p) = e {
                    Some(p)
                } else {
                    None
                }
            })
            .collect()
    }

    /// A holds the ball at (0.1115, 0) and kicks it at 4 m/s along +x at t = 0.5.
    fn kicked_ball(t: f64) -> (f64, f64, f64, f64) {
        if t < 0.5 {
            (0.1115, 0.0, 0.0, 0.0)
        } else {
            (0.1115 + 4.0 * (t - 0.5), 0.0, 4.0, 0.0)
        }
    }

    /// A kicks at t = 0.5 toward `other`, which waits at (`x`, 0) facing A; the ball stops on
    /// its dribbler. Returns the events and when the ball arrived.
    fn kick_onto(other: RobotKey, x: f64, end: f64) -> (Vec<Event>, f64) {
        let stop_x = x - 0.1115;
        let arrive = 0.5 + (stop_x - 0.1115) / 4.0;
        let events = run(end, |t| {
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
                    robot(other, x, 0.0, std::f64::consts::PI),
                ],
                true,
            )
        });
        (events, arrive)
    }

    #[test]
    fn a_completed_pass() {
        // B waits at 3 m facing A; the ball stops on B's dribbler.
        let (events, arrive) = kick_onto(B, 3.0, 2.0);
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
        assert!((kick.speed_mps - 4.0).abs() < 1e-9);
        let p = possessions(&events);
        assert_eq!(p[0].robot, A);
        assert_eq!(
            (p[0].start, p[0].end),
            (PossessionStart::Restart, PossessionEnd::Kick)
        );
        assert!((p[0].t_end_s - kick.t_s).abs() < 1e-9);
        assert_eq!((p[1].robot, p[1].start), (B, PossessionStart::Received));
        assert!((p[1].t_start_s - arrive).abs() <= DT + 1e-9);
    }

    #[test]
    fn a_kick_straight_into_an_opponent() {
        // C stands 0.5 m ahead of A, facing it; the ball stops against C.
        let (events, _) = kick_onto(C, 0.5, 1.5);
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
    fn two_robots_on_the_ball_then_one_takes_it() {
        // A holds the ball; from 0.5 s opponent C presses into it from the front (both touch);
        // at 1.0 s A backs off and C keeps the ball.
        let events = run(1.6, |t| {
            let a_x = if t < 1.0 { 0.0 } else { -0.5 * (t - 1.0) };
            let c_x = if t < 0.5 { 0.6 } else { 0.223 };
            frame(
                t,
                (0.1115, 0.0, 0.0, 0.0),
                vec![
                    robot(A, a_x, 0.0, 0.0),
                    robot(C, c_x, 0.0, std::f64::consts::PI),
                ],
                true,
            )
        });
        assert!(kicks(&events).is_empty());
        let p = possessions(&events);
        assert_eq!(p.len(), 2, "{p:?}");
        assert_eq!(
            (p[0].robot, p[0].end, p[0].taken_by),
            (A, PossessionEnd::Stolen, Some(C))
        );
        // A keeps the ball while both hold it equally, loses it once it backs off beyond its keep
        // margin (0.03 m at 0.5 m/s: 60 ms after 1.0 s).
        assert!(p[0].t_end_s > 1.0 && p[0].t_end_s < 1.1, "{}", p[0].t_end_s);
        assert_eq!(
            (p[1].robot, p[1].start, p[1].end),
            (C, PossessionStart::Stolen, PossessionEnd::Stopped)
        );
    }

    #[test]
    fn a_ball_dribbled_then_released_stays_in_possession() {
        // A drives with the ball at 1 m/s for 1 s, then stops and backs off 0.2 m, then
        // teammate B collects the resting ball at 3 s.
        let events = run(3.5, |t| {
            let x = t.min(1.0);
            let back = if t > 1.2 {
                (0.5 * (t - 1.2)).min(0.2)
            } else {
                0.0
            };
            let moving = t < 1.0;
            let ball_x = x + 0.1115;
            let mut a = robot(A, x - back, 0.0, 0.0);
            a.vel = Vector2::new(if moving { 1.0 } else { 0.0 }, 0.0);
            let b_x = if t < 3.0 {
                ball_x + 1.5
            } else {
                ball_x + 0.1115
            };
            frame(
                t,
                (ball_x, 0.0, if moving { 1.0 } else { 0.0 }, 0.0),
                vec![a, robot(B, b_x, 0.0, std::f64::consts::PI)],
                true,
            )
        });
        assert!(
            kicks(&events).is_empty(),
            "a dribble and a release are no kick"
        );
        let p = possessions(&events);
        assert_eq!(
            (p[0].robot, p[0].end, p[0].taken_by),
            (A, PossessionEnd::Lost, Some(B))
        );
        assert!(
            (p[0].t_end_s - 3.0).abs() <= DT + 1e-9,
            "A kept the ball until B took it: {}",
            p[0].t_end_s
        );
    }

    #[test]
    fn chips_are_told_from_flat_kicks_where_the_height_is_known() {
        // The same kick three times: no height (vision), flat (z = 0), and a chip that rises
        // to 0.3 m.
        for (height, want) in [
            (None, None),
            (Some(0.0), Some(false)),
            (Some(0.3), Some(true)),
        ] {
            let events = run(1.2, |t| {
                let mut f = frame(t, kicked_ball(t), vec![robot(A, 0.0, 0.0, 0.0)], true);
                if let Some(ball) = f.ball.as_mut() {
                    ball.height_m =
                        height.map(|h: f64| if (0.6..0.9).contains(&t) { h } else { 0.0 });
                }
                f
            });
            assert_eq!(kicks(&events)[0].chipped, want, "{height:?}");
        }
    }

    #[test]
    fn a_kick_during_a_stoppage_is_no_event() {
        let events = run(1.5, |t| {
            frame(t, kicked_ball(t), vec![robot(A, 0.0, 0.0, 0.0)], false)
        });
        assert!(events.is_empty(), "{events:?}");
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
}
