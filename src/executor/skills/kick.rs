//! K: kick the ball to p_t at once. The kicker adds its speed along the heading to the velocity
//! the ball already has on the robot (TIGERs `TouchKickSkill` compensates the robot's own
//! velocity), so the robot aims at `v_wanted − v_ball` and asks the kicker for that vector's
//! length; it drives through the ball along that heading and arms the kicker once the heading
//! is within the aim tolerance. The ball's velocity on the robot is the robot's velocity plus
//! its turn: ω × r at the ball (the simulator's kicker and a real one alike launch the ball
//! from the moving front).

use nalgebra::Vector2;

use super::{Situation, angle_of, unit};
use crate::executor::command::{Motion, RobotCommand};
use crate::executor::motion::{Limits, Ramp, command, toward_pose};
use crate::executor::params::ExecutorParams;
use crate::executor::status::{Failure, Progress};
use crate::world::RobotState;
use crate::world::units::wrap_angle;

/// Where the ball should go: a unit direction and a speed (m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aim {
    pub direction: Vector2<f64>,
    pub speed_mps: f64,
}

/// The velocity (m/s) of the point of `me` where the ball at `ball` sits: the robot's velocity
/// plus ω × r. A robot turning at 2.6 rad/s with the ball 0.1 m ahead moves it 0.26 m/s
/// sideways, 0.07 rad of a 3.6 m/s pass.
pub fn ball_point_velocity(me: &RobotState, ball: Vector2<f64>) -> Vector2<f64> {
    let r = ball - me.pos;
    me.vel + me.omega_radps * Vector2::new(-r.y, r.x)
}

/// The heading (rad) to kick along and the kicker speed (m/s, at most `max_mps`) that send
/// the ball along `aim` when it already moves at `ball_vel` on the robot
/// ([`ball_point_velocity`]).
pub fn compensated(aim: Aim, ball_vel: Vector2<f64>, max_mps: f64) -> (f64, f64) {
    let wanted = aim.direction * aim.speed_mps - ball_vel;
    if wanted.norm() < 1e-9 {
        return (angle_of(aim.direction), 0.0);
    }
    (angle_of(wanted), wanted.norm().min(max_mps))
}

/// Drives `me` through the ball at `ball` along the compensated heading for `aim`: to the
/// point behind the ball until the heading and the line-up are right, then into the ball with
/// the kicker armed. Answers the motion and the kick speed (0 = not armed).
pub fn strike(
    me: &RobotState,
    ball: Vector2<f64>,
    aim: Aim,
    params: &ExecutorParams,
    ramp: &Ramp,
) -> (Motion, f64) {
    let spec = &params.robot;
    let kick = &params.kick;
    let (heading, kick_speed) = compensated(aim, ball_point_velocity(me, ball), kick.max_speed_mps);
    let h = unit(heading);
    let offset = me.pos - ball;
    let lateral = h.perp(&offset);
    let aimed = wrap_angle(heading - me.theta_rad).abs() <= kick.aim_tolerance_rad;
    // The ball must meet the middle half of the kicker.
    let lined_up = lateral.abs() <= spec.dribbler_width_m / 4.0;
    let hold = spec.ball_hold_distance_m();
    let goal = if aimed && lined_up {
        // Past the contact point, so the robot still moves when it meets the ball.
        ball - h * (hold - params.align.standoff_gap_m)
    } else {
        ball - h * (hold + params.align.standoff_gap_m)
    };
    let limits = Limits {
        speed_mps: kick.approach_speed_mps.min(spec.max_speed_mps),
        ..spec.limits()
    };
    let motion = command(me, toward_pose(me, goal, heading, &limits), &limits, ramp);
    (motion, if aimed { kick_speed } else { 0.0 })
}

/// When an approach to the ball (K, or A-D on its way to K) started and where the ball was
/// then. Both fail alike: after their timeout, or once the ball has moved away before the kick.
#[derive(Clone, Debug)]
pub struct Approach {
    started_s: f64,
    ball_start: Vector2<f64>,
}

impl Approach {
    pub fn new(s: &Situation) -> Approach {
        Approach {
            started_s: s.now_s,
            ball_start: s.ball.pos,
        }
    }

    /// The failing answer once `timeout_s` has passed or the ball has moved more than the
    /// kick's `ball_moved_m` from where it lay at the start; else the aim at p_t.
    pub fn check(&self, s: &Situation, timeout_s: f64) -> Result<Aim, (RobotCommand, Progress)> {
        let failure = if s.timed_out(self.started_s, timeout_s) {
            Some(Failure::Timeout)
        } else if (s.ball.pos - self.ball_start).norm() > s.params.kick.ball_moved_m {
            Some(Failure::BallLost)
        } else {
            None
        };
        match failure {
            Some(failure) => Err((
                s.command(Motion::STOP, 0.0, false),
                Progress::Failed(failure),
            )),
            None => Ok(Aim {
                direction: s.kick_direction(),
                speed_mps: s.kick_speed_mps,
            }),
        }
    }
}

/// K's state.
#[derive(Clone, Debug)]
pub struct Kick {
    approach: Approach,
}

impl Kick {
    pub fn new(s: &Situation) -> Kick {
        Kick {
            approach: Approach::new(s),
        }
    }

    pub fn step(&mut self, s: &Situation) -> (RobotCommand, Progress) {
        let aim = match self.approach.check(s, s.params.kick.timeout_s) {
            Ok(aim) => aim,
            Err(failed) => return failed,
        };
        let (motion, kick_speed) = strike(s.me, s.ball.pos, aim, s.params, &s.ramp);
        (s.command(motion, kick_speed, false), Progress::InProgress)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::motion::field_velocity;
    use crate::world::{RobotKey, Team};

    fn robot(x: f64, y: f64, theta: f64, vel: Vector2<f64>) -> RobotState {
        RobotState {
            key: RobotKey {
                team: Team::Yellow,
                id: 1,
            },
            pos: Vector2::new(x, y),
            theta_rad: theta,
            vel,
            omega_radps: 0.0,
            visible: true,
        }
    }

    #[test]
    fn compensation_cancels_the_robots_velocity() {
        // Robot moving at 1 m/s along +y, ball to go at 4 m/s along +x: aim at (4, −1).
        let aim = Aim {
            direction: Vector2::new(1.0, 0.0),
            speed_mps: 4.0,
        };
        let (heading, speed) = compensated(aim, Vector2::new(0.0, 1.0), 6.2);
        assert!((heading - (-1.0f64).atan2(4.0)).abs() < 1e-12);
        assert!((speed - 17f64.sqrt()).abs() < 1e-12);
        // The ball's velocity, kicker along the heading plus the robot's: along +x at 4 m/s.
        let out = unit(heading) * speed + Vector2::new(0.0, 1.0);
        assert!((out - Vector2::new(4.0, 0.0)).norm() < 1e-12);
        // Never beyond the kicker's limit.
        assert_eq!(compensated(aim, Vector2::new(-5.0, 0.0), 6.2).1, 6.2);
    }

    #[test]
    fn the_ball_on_a_turning_robot_moves_with_the_turn() {
        // Facing +x, at rest, turning at 2 rad/s counter-clockwise, the ball 0.1 m ahead: the
        // ball moves 0.2 m/s along +y; moving at 1 m/s along +x as well, (1, 0.2).
        let mut me = RobotState {
            key: crate::world::RobotKey {
                team: crate::world::Team::Blue,
                id: 0,
            },
            pos: Vector2::new(1.0, 1.0),
            theta_rad: 0.0,
            vel: Vector2::zeros(),
            omega_radps: 2.0,
            visible: true,
        };
        let ball = Vector2::new(1.1, 1.0);
        assert!((ball_point_velocity(&me, ball) - Vector2::new(0.0, 0.2)).norm() < 1e-12);
        me.vel = Vector2::new(1.0, 0.0);
        assert!((ball_point_velocity(&me, ball) - Vector2::new(1.0, 0.2)).norm() < 1e-12);
    }

    #[test]
    fn the_kicker_is_armed_only_when_aimed() {
        let params = ExecutorParams::default();
        let ball = Vector2::new(0.1165, 0.0);
        let aim = Aim {
            direction: Vector2::new(1.0, 0.0),
            speed_mps: 4.0,
        };
        // Behind the ball facing the target: armed at 4 m/s, driving forward.
        let me = robot(0.0, 0.0, 0.0, Vector2::zeros());
        let (motion, kick) = strike(&me, ball, aim, &params, &Ramp::measured(&me, 1.0 / 60.0));
        assert_eq!(kick, 4.0);
        assert!(field_velocity(0.0, &motion).linear.x > 0.0);
        // Facing 0.15 rad off (beyond the 0.1 rad tolerance): not armed.
        let me = robot(0.0, 0.0, 0.15, Vector2::zeros());
        let (_, kick) = strike(&me, ball, aim, &params, &Ramp::measured(&me, 1.0 / 60.0));
        assert_eq!(kick, 0.0);
    }
}
