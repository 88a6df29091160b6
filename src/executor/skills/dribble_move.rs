//! D-M: dribbling-move, the paper's Algorithm 2. With the ball on the dribbler the robot plans
//! a path to p_t with every other robot an obstacle (ERRT, [`crate::executor::planner`]) and
//! drives forward along it, turning its heading toward the next waypoint P¹ at γ times the
//! angle still to go; when that angle exceeds α (40°), or P¹ is closer than D_min, it stops and
//! rotates in place with the ball, the long way round under a *turning threat* (an opponent
//! near the ball on the side it would turn to). A lost ball is driven at directly to regain it.
//! Done at p_t; it never carries the ball farther than the dribbling limit (the rules' 1 m).
//!
//! Departures from the printed Algorithm 2, each for the reason given: `B_lost` is "not all
//! three ball checks" (see [`crate::executor::robot::BallOnDribbler`]); the turn is
//! `θ + (P¹_angle − θ)·γ` (printed `(R_angle − P¹_angle)`, which turns away from P¹), as a rate
//! so it does not depend on the tick rate; under a turning threat the robot turns the long way
//! to P¹_angle rather than to `P¹_angle + 180°`, which would face it away from its path (the
//! paper's text: "it turns in the opposite direction").

use nalgebra::Vector2;

use super::{Situation, angle_of, ball_approach};
use crate::executor::command::RobotCommand;
use crate::executor::motion::{Velocity, braking_speed, command, toward_pose, turn_rate};
use crate::executor::planner::Planner;
use crate::executor::status::{Failure, Progress};
use crate::world::units::wrap_angle;

/// Whether turning by `turn` (rad, signed) would swing the ball toward an opponent: one is
/// within `threat_radius_m` of the ball, the turn exceeds `threat_min_turn_rad`, and the
/// opponent lies between the heading and the turn's end (TIGERs
/// `BallHandlingSkillMovementCalc`).
pub fn turning_threat(s: &Situation, turn: f64) -> bool {
    let p = &s.params.dribble_move;
    if turn.abs() <= p.threat_min_turn_rad {
        return false;
    }
    s.frame.team(s.me.key.team.opponent()).any(|o| {
        let near = (o.pos - s.ball.pos).norm() <= p.threat_radius_m;
        let bearing = wrap_angle(angle_of(o.pos - s.me.pos) - s.me.theta_rad);
        near && bearing.signum() == turn.signum() && bearing.abs() <= turn.abs()
    })
}

/// P¹: the first point of `path` (after the start) at least `d_min` from the robot, else
/// p_t. A plan can start with a point a few millimetres from the robot (a tree node grown next
/// to the start that happens to see p_t past an obstacle the start only grazes); aiming at it
/// gives a meaningless heading, and the robot turned in place toward it instead of driving.
pub fn first_waypoint(
    path: &[Vector2<f64>],
    me: Vector2<f64>,
    d_min: f64,
    target: Vector2<f64>,
) -> Vector2<f64> {
    path.iter()
        .skip(1)
        .copied()
        .find(|p| (p - me).norm() >= d_min)
        .unwrap_or(target)
}

/// D-M's state.
#[derive(Clone, Debug)]
pub struct DribbleMove {
    started_s: f64,
    /// When the ball was last lost (for the regain timeout).
    lost_since_s: Option<f64>,
    /// The direction (±1) of the rotation in place under way, kept until it ends so a threat
    /// that comes and goes does not make the robot dither.
    turning: Option<f64>,
    /// Since when no plan has reached p_t.
    unreachable_since_s: Option<f64>,
}

impl DribbleMove {
    pub fn new(s: &Situation) -> DribbleMove {
        DribbleMove {
            started_s: s.now_s,
            lost_since_s: None,
            turning: None,
            unreachable_since_s: None,
        }
    }

    pub fn step(&mut self, s: &Situation, planner: &mut Planner) -> (RobotCommand, Progress) {
        let p = s.params;
        let dm = &p.dribble_move;
        let hold = command(s.me, Velocity::zero(), &p.dribble.limits(), &s.ramp);
        if s.timed_out(self.started_s, dm.timeout_s) {
            return (
                s.command(hold, 0.0, true),
                Progress::Failed(Failure::Timeout),
            );
        }
        if (s.me.pos - s.target).norm() <= dm.done_tolerance_m {
            return (s.command(hold, 0.0, true), Progress::Done);
        }
        if !s.contact.held {
            return self.regain(s, planner);
        }
        self.lost_since_s = None;
        // Within D_min of the limit there is no move left worth making.
        let allowance = p.dribble.max_distance_m - s.contact.carried_m;
        if allowance <= dm.d_min_m {
            return (
                s.command(hold, 0.0, true),
                Progress::Failed(Failure::DribbleLimit),
            );
        }
        let (path, info) = planner.follow(s.me.pos, s.target, s.obstacles, s.bounds);
        if info.reached {
            self.unreachable_since_s = None;
        } else if s.now_s - *self.unreachable_since_s.get_or_insert(s.now_s) > p.control.blocked_s {
            return (
                s.command(hold, 0.0, true),
                Progress::Failed(Failure::Blocked),
            );
        }
        let next = first_waypoint(path, s.me.pos, dm.d_min_m, s.target);
        let remaining: f64 = path.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let limits = p.dribble.limits();
        let error = wrap_angle(angle_of(next - s.me.pos) - s.me.theta_rad);
        let rotate_in_place = error.abs() > dm.alpha_rad || (next - s.me.pos).norm() < dm.d_min_m;
        let wanted = if rotate_in_place {
            let way = *self.turning.get_or_insert_with(|| {
                if turning_threat(s, error) {
                    -error.signum()
                } else {
                    error.signum()
                }
            });
            // The angle to go the chosen way round.
            let to_go = if way == error.signum() {
                error
            } else {
                error - error.signum() * std::f64::consts::TAU
            };
            Velocity {
                linear: Vector2::zeros(),
                angular_radps: turn_rate(to_go, &limits),
            }
        } else {
            self.turning = None;
            let speed = braking_speed(remaining, limits.accel_mps2, limits.speed_mps).min(
                braking_speed(allowance, limits.accel_mps2, limits.speed_mps),
            );
            Velocity {
                linear: super::unit(s.me.theta_rad) * speed,
                angular_radps: dm.gamma_per_s * error,
            }
        };
        let motion = command(s.me, wanted, &limits, &s.ramp);
        (s.command(motion, 0.0, true), Progress::InProgress)
    }

    /// Algorithm 2's `B_lost` branch: a path to the ball, driven facing it, dribbler on.
    fn regain(&mut self, s: &Situation, planner: &mut Planner) -> (RobotCommand, Progress) {
        let p = s.params;
        self.turning = None;
        let lost_since = *self.lost_since_s.get_or_insert(s.now_s);
        if s.now_s - lost_since > p.dribble_move.regain_timeout_s {
            let hold = command(s.me, Velocity::zero(), &p.robot.limits(), &s.ramp);
            return (
                s.command(hold, 0.0, true),
                Progress::Failed(Failure::BallLost),
            );
        }
        let goal = ball_approach(s.me, s.ball.pos, &p.robot);
        let (path, _) = planner.plan(s.me.pos, goal, s.obstacles, s.bounds);
        let next = path.get(1).copied().unwrap_or(goal);
        let limits = p.robot.limits();
        let wanted = toward_pose(s.me, next, angle_of(s.ball.pos - s.me.pos), &limits);
        let motion = command(s.me, wanted, &limits, &s.ramp);
        (s.command(motion, 0.0, true), Progress::InProgress)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::command::Motion;
    use crate::executor::contact::Contact;
    use crate::executor::motion::field_velocity;
    use crate::executor::params::{ExecutorParams, PlannerParams};
    use crate::executor::testkit::{HELD, ME, frame, opponent, robot, situation, v};
    use crate::world::Frame;

    /// One D-M step for `ME` holding the ball (at rest on its dribbler, facing +x from the
    /// origin) toward `target`, with `others` on the field.
    fn step(target: Vector2<f64>, others: Vec<crate::world::RobotState>) -> (Motion, Progress) {
        let mut robots = vec![robot(ME, 0.0, 0.0, 0.0)];
        robots.extend(others);
        let f = frame(v(0.0965, 0.0), robots);
        step_in(&f, target, HELD)
    }

    fn step_in(f: &Frame, target: Vector2<f64>, contact: Contact) -> (Motion, Progress) {
        let params = ExecutorParams::default();
        let s = situation(f, &params, &[], target, contact);
        let mut planner = Planner::new(PlannerParams::default());
        let (cmd, progress) = DribbleMove::new(&s).step(&s, &mut planner);
        assert!(cmd.dribbler_speed_rpm > 0.0 && cmd.kick_speed_mps == 0.0);
        (cmd.motion, progress)
    }

    fn local(m: Motion) -> (f64, f64, f64) {
        let Motion::Local {
            forward_mps,
            left_mps,
            angular_radps,
        } = m
        else {
            panic!("local motion expected");
        };
        (forward_mps, left_mps, angular_radps)
    }

    #[test]
    fn beyond_alpha_it_stops_and_rotates_in_place() {
        // Target 41° to the left: rotate in place, counter-clockwise.
        let at = |deg: f64| v(2.0 * deg.to_radians().cos(), 2.0 * deg.to_radians().sin());
        let (motion, progress) = step(at(41.0), vec![]);
        let (forward, left, angular) = local(motion);
        assert_eq!(progress, Progress::InProgress);
        assert_eq!((forward, left), (0.0, 0.0));
        assert!(angular > 0.0);
        // Target 39° to the left: drive forward while turning toward it.
        let (forward, left, angular) = local(step(at(39.0), vec![]).0);
        assert!(
            forward > 0.0 && left == 0.0 && angular > 0.0,
            "{forward} {left} {angular}"
        );
        // To the right: the other way.
        let (_, _, angular) = local(step(at(-90.0), vec![]).0);
        assert!(angular < 0.0);
    }

    #[test]
    fn the_first_waypoint_skips_points_next_to_the_robot() {
        let me = v(1.0, 1.0);
        let target = v(3.0, 0.0);
        // A node 3 mm from the start, then a real waypoint: P¹ is the waypoint.
        let path = [me, v(1.003, 1.0), v(2.0, 1.5), target];
        assert_eq!(first_waypoint(&path, me, 0.05, target), v(2.0, 1.5));
        // Nothing beyond D_min but the start: p_t.
        assert_eq!(
            first_waypoint(&[me, v(1.01, 1.0)], me, 0.05, target),
            target
        );
        assert_eq!(first_waypoint(&[me], me, 0.05, target), target);
    }

    #[test]
    fn turns_away_from_a_turning_threat() {
        let target = v(0.0, 2.0);
        // An opponent 0.25 m from the ball on the left, between heading and target: turn
        // clockwise, the long way round.
        let (_, _, angular) = local(step(target, vec![opponent(3, 0.1, 0.25)]).0);
        assert!(angular < 0.0, "{angular}");
        // The same opponent on the right is no threat to a left turn.
        let (_, _, angular) = local(step(target, vec![opponent(3, 0.1, -0.25)]).0);
        assert!(angular > 0.0, "{angular}");
        // Nor is one farther than 0.3 m from the ball.
        let (_, _, angular) = local(step(target, vec![opponent(3, 0.1, 0.45)]).0);
        assert!(angular > 0.0, "{angular}");
    }

    #[test]
    fn a_lost_ball_is_driven_at() {
        let f = frame(v(1.0, 1.0), vec![robot(ME, 0.0, 0.0, 0.0)]);
        let lost = Contact {
            held: false,
            held_for_s: 0.0,
            carried_m: 0.0,
        };
        let (motion, progress) = step_in(&f, v(-2.0, 0.0), lost);
        assert_eq!(progress, Progress::InProgress);
        let vel = field_velocity(0.0, &motion).linear;
        assert!(vel.x > 0.0 && (vel.x - vel.y).abs() < 1e-9, "{vel:?}");
    }

    #[test]
    fn done_at_the_target_and_never_past_the_dribbling_limit() {
        let (_, progress) = step(v(0.05, 0.0), vec![]);
        assert_eq!(progress, Progress::Done);
        let f = frame(v(0.0965, 0.0), vec![robot(ME, 0.0, 0.0, 0.0)]);
        let carried = Contact {
            carried_m: 0.86,
            ..HELD
        };
        let (_, progress) = step_in(&f, v(3.0, 0.0), carried);
        assert_eq!(progress, Progress::Failed(Failure::DribbleLimit));
    }

    #[test]
    fn a_perfect_robot_stops_within_the_limit() {
        // Push the ball (glued to the dribbler) 3 m straight ahead: D-M must stop by 0.9 m,
        // give or take one tick of travel at the dribbling speed (1.2 m/s / 60 Hz = 0.02 m).
        let params = ExecutorParams::default();
        let mut planner = Planner::new(PlannerParams::default());
        let mut f = frame(v(0.0965, 0.0), vec![robot(ME, 0.0, 0.0, 0.0)]);
        let start = v(0.0965, 0.0);
        let dt = 1.0 / 60.0;
        let mut skill = None;
        let mut carried: f64 = 0.0;
        let mut limited = false;
        for _ in 0..600 {
            let ball = f.ball.unwrap().pos;
            carried = carried.max((ball - start).norm());
            let contact = Contact {
                carried_m: (ball - start).norm(),
                ..HELD
            };
            let s = situation(&f, &params, &[], v(3.0, 0.0), contact);
            let dm = skill.get_or_insert_with(|| DribbleMove::new(&s));
            let (cmd, progress) = dm.step(&s, &mut planner);
            if progress == Progress::Failed(Failure::DribbleLimit) {
                limited = true;
                break;
            }
            crate::executor::testkit::apply(&mut f, &cmd, dt);
            let me = *f.robot(ME).unwrap();
            f.ball.as_mut().unwrap().pos = me.pos + super::super::unit(me.theta_rad) * 0.0965;
        }
        let tick = params.dribble.speed_mps * dt;
        let limit = params.dribble.max_distance_m;
        assert!(limited, "D-M reports the dribbling limit");
        assert!(carried <= limit + tick, "{carried}");
        assert!(
            carried > limit - params.dribble_move.d_min_m - tick,
            "{carried}"
        );
    }
}
