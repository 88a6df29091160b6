//! A-D: align without dribbling. The robot circles the ball, facing it and never touching it,
//! to the point behind it `p_b + (p_b − p_t)·r/|p_b − p_t|`, then approaches and kicks (the
//! paper's K, through [`super::kick::strike`]). The circle's radius grows with the angle
//! still to go (TIGERs `AroundBallCalc`), so the robot swings wide on the ball's far side and
//! closes in behind it; the circling waypoint leads the robot by at most `orbit_step_rad`.

use nalgebra::Vector2;

use super::kick::{Aim, Approach, strike};
use super::{Situation, angle_of, unit};
use crate::executor::command::{Motion, RobotCommand};
use crate::executor::motion::{Ramp, command, toward_pose};
use crate::executor::params::ExecutorParams;
use crate::executor::status::Progress;
use crate::labels::Skill;
use crate::world::RobotState;
use crate::world::units::wrap_angle;

/// The motion that takes `me` around the ball at `ball` to kick along `aim`, and the kick
/// speed (0 while circling).
pub fn around_ball(
    me: &RobotState,
    ball: Vector2<f64>,
    aim: Aim,
    params: &ExecutorParams,
    ramp: &Ramp,
) -> (Motion, f64) {
    let spec = &params.robot;
    let align = &params.align;
    let behind = angle_of(-aim.direction);
    let offset = me.pos - ball;
    let bearing = angle_of(offset);
    let to_go = angle_to_behind(me, ball, aim);
    let standoff = spec.ball_hold_distance_m() + align.standoff_gap_m;
    if to_go.abs() <= align.behind_tolerance_rad && offset.norm() <= standoff + align.clearance_m {
        return strike(me, ball, aim, params, ramp);
    }
    let mut limits = spec.limits();
    let waypoint = if to_go.abs() <= align.behind_tolerance_rad {
        ball + unit(behind) * standoff
    } else {
        let radius = spec.touch_distance_m()
            + align.clearance_m
            + align.far_side_margin_m * to_go.abs() / std::f64::consts::PI;
        // On a circle of radius r the turn alone takes v²/r of the acceleration: faster than
        // √(a·r) the robot cannot stay on it within its limit, swings past the point behind
        // the ball and comes back (traced: EXP2's Clear-ball taker at 0.84 m/s on 0.14 m,
        // twice through the point with its heading 0.6 rad off, never armed).
        limits.speed_mps = limits.speed_mps.min((limits.accel_mps2 * radius).sqrt());
        let step = to_go.signum() * to_go.abs().min(align.orbit_step_rad);
        ball + unit(bearing + step) * radius
    };
    let face_ball = angle_of(ball - me.pos);
    let wanted = toward_pose(me, waypoint, face_ball, &limits);
    (command(me, wanted, &limits, ramp), 0.0)
}

/// The bearing (rad) still to go round the ball from `me` to the point behind it for `aim`.
fn angle_to_behind(me: &RobotState, ball: Vector2<f64>, aim: Aim) -> f64 {
    wrap_angle(angle_of(-aim.direction) - angle_of(me.pos - ball))
}

/// A-D's state.
#[derive(Clone, Debug)]
pub struct Align {
    approach: Approach,
    /// Whether the last step had to go round the ball (more than `behind_tolerance_rad` from
    /// the point behind it). A step that did not drove straight in and kicked: K's motion.
    circling: bool,
}

impl Align {
    pub fn new(s: &Situation) -> Align {
        Align {
            approach: Approach::new(s),
            circling: false,
        }
    }

    pub fn step(&mut self, s: &Situation) -> (RobotCommand, Progress) {
        let aim = match self.approach.check(s, s.params.align.timeout_s) {
            Ok(aim) => aim,
            Err(failed) => return failed,
        };
        self.circling =
            angle_to_behind(s.me, s.ball.pos, aim).abs() > s.params.align.behind_tolerance_rad;
        let (motion, kick) = around_ball(s.me, s.ball.pos, aim, s.params, &s.ramp);
        (s.command(motion, kick, false), Progress::InProgress)
    }

    /// The maneuver this step executed: A-D while it goes round the ball, K once it drives
    /// straight in from behind (the paper's K; `around_ball` then calls the kick's strike).
    pub fn executed(&self) -> Skill {
        if self.circling {
            Skill::AlignNonDribbling
        } else {
            Skill::Kick
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::motion::field_velocity;
    use crate::world::{RobotKey, Team};

    /// Drives a perfect robot (it moves exactly as commanded) with `around_ball` until it is
    /// about to kick; returns the closest its centre came to the ball, and the ticks used.
    fn circle(start: Vector2<f64>, theta: f64, target: Vector2<f64>) -> (f64, usize) {
        let params = ExecutorParams::default();
        let ball = Vector2::new(0.0, 0.0);
        let aim = Aim {
            direction: (target - ball).normalize(),
            speed_mps: 4.0,
        };
        let dt = 1.0 / 60.0;
        let mut me = RobotState {
            key: RobotKey {
                team: Team::Blue,
                id: 2,
            },
            pos: start,
            theta_rad: theta,
            vel: Vector2::zeros(),
            omega_radps: 0.0,
            visible: true,
        };
        let mut closest = f64::INFINITY;
        for tick in 0..600 {
            let (motion, kick) = around_ball(&me, ball, aim, &params, &Ramp::measured(&me, dt));
            if kick > 0.0 {
                return (closest, tick);
            }
            let v = field_velocity(me.theta_rad, &motion);
            me.pos += v.linear * dt;
            me.theta_rad = wrap_angle(me.theta_rad + v.angular_radps * dt);
            me.vel = v.linear;
            me.omega_radps = v.angular_radps;
            closest = closest.min((me.pos - ball).norm());
        }
        panic!("never got behind the ball from {start:?}");
    }

    #[test]
    fn never_touches_the_ball_on_its_way_around() {
        let touch = ExecutorParams::default().robot.touch_distance_m();
        let target = Vector2::new(3.0, 0.0);
        // From in front of the ball (the far side), from either flank, close and far, and
        // facing away.
        for (start, theta) in [
            (Vector2::new(0.2, 0.0), std::f64::consts::PI),
            (Vector2::new(0.15, 0.05), 0.0),
            (Vector2::new(0.0, 0.3), -1.0),
            (Vector2::new(0.0, -0.3), 2.0),
            (Vector2::new(1.5, 0.1), 0.5),
            (Vector2::new(-0.05, 0.2), 0.0),
        ] {
            let (closest, ticks) = circle(start, theta, target);
            assert!(
                closest > touch,
                "from {start:?}: came within {closest} m (touching at {touch} m)"
            );
            assert!(ticks > 0, "from {start:?}");
        }
    }

    #[test]
    fn ends_behind_the_ball_facing_the_target() {
        let params = ExecutorParams::default();
        let ball = Vector2::new(0.0, 0.0);
        let target = Vector2::new(0.0, 3.0);
        let aim = Aim {
            direction: Vector2::new(0.0, 1.0),
            speed_mps: 4.0,
        };
        // Already behind (p_b + (p_b − p_t)·r/|p_b − p_t| with r the standoff), facing p_t.
        let standoff = params.robot.ball_hold_distance_m() + params.align.standoff_gap_m;
        let me = RobotState {
            key: RobotKey {
                team: Team::Blue,
                id: 2,
            },
            pos: ball + (ball - target).normalize() * standoff,
            theta_rad: std::f64::consts::FRAC_PI_2,
            vel: Vector2::zeros(),
            omega_radps: 0.0,
            visible: true,
        };
        let (_, kick) = around_ball(&me, ball, aim, &params, &Ramp::measured(&me, 1.0 / 60.0));
        assert_eq!(kick, 4.0);
    }
    #[test]
    fn circles_no_faster_than_its_acceleration_can_turn() {
        // From the far side, moving at 1.5 m/s already (say, arriving from afar): the command
        // while circling is at most √(a·r), the speed at which the turn alone takes the whole
        // 3 m/s² on the orbit's radius r ≥ touch distance + clearance.
        let params = ExecutorParams::default();
        let spec = &params.robot;
        let ball = Vector2::new(0.0, 0.0);
        let aim = Aim {
            direction: Vector2::new(1.0, 0.0),
            speed_mps: 4.0,
        };
        let me = RobotState {
            key: RobotKey {
                team: Team::Blue,
                id: 2,
            },
            pos: Vector2::new(0.25, 0.05),
            theta_rad: std::f64::consts::PI,
            vel: Vector2::new(0.0, 1.5),
            omega_radps: 0.0,
            visible: true,
        };
        let to_go = angle_to_behind(&me, ball, aim).abs();
        let radius = spec.touch_distance_m()
            + params.align.clearance_m
            + params.align.far_side_margin_m * to_go / std::f64::consts::PI;
        let bound = (spec.max_accel_mps2 * radius).sqrt();
        assert!(bound < 1.0, "{bound}");
        let (motion, kick) = around_ball(&me, ball, aim, &params, &Ramp::measured(&me, 1.0));
        let speed = field_velocity(me.theta_rad, &motion).linear.norm();
        assert_eq!(kick, 0.0);
        assert!(
            speed <= bound + 1e-12 && speed > 0.9 * bound,
            "{speed} vs {bound}"
        );
    }
}
