//! [`RobotSpec`]: the robot's geometry and motion limits, the one place the executor and the
//! embedded simulator take them from, and the paper's ball-on-dribbler test (Algorithm 2:
//! B_front, B_close, B_ondribbler) in the robot's frame.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::motion::Limits;
use crate::world::RobotState;
use crate::world::geometry::{BALL_RADIUS_M, MAX_ROBOT_RADIUS_M};

/// A robot's size, dribbler and kicker, and how fast it may move. Defaults from
/// `shared/simulators.md` §4 and the league rules.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotSpec {
    /// Robot radius (m). Default 0.09: the rules' 0.18 m diameter cylinder.
    pub radius_m: f64,
    /// Ball radius (m). Default 0.0215 (rules: 43 mm diameter).
    pub ball_radius_m: f64,
    /// Distance (m) from the robot's centre to its flat front, where the dribbler bar is.
    /// Default 0.075 (Sumatra; grSim 0.073, the league's spec table 0.065–0.0784).
    pub center_to_dribbler_m: f64,
    /// Width (m) of the dribbler bar: a ball is on the dribbler when its centre is within half
    /// of it sideways. Default 0.07 (`simulators.md` §5: |y| < width/2 ≈ 0.035; ER-Force's
    /// spec table 0.05–0.088).
    pub dribbler_width_m: f64,
    /// Top speed (m/s) without the ball. Default 3.0: below the spec table's measured 3.7 m/s,
    /// above its 2 m/s "unknown robot" default.
    pub max_speed_mps: f64,
    /// Acceleration (m/s²) without the ball. Default 3.0 (RoboJackets' planning limit; the
    /// spec table measures 4.7 speed-up, 5.9 braking).
    pub max_accel_mps2: f64,
    /// Angular speed (rad/s) without the ball. Default 10 (TIGERs `MoveWithBallSkill`
    /// velMaxW; the spec table's 26 rad/s is the hardware limit).
    pub max_angular_radps: f64,
    /// Angular acceleration (rad/s²) without the ball. Default 30 (below the spec table's
    /// 50.8 rad/s², grSim's 50).
    pub max_angular_accel_radps2: f64,
    /// Dribbler speed (rpm) when dribbling. Default 1000: ER-Force's bar motor tops out near
    /// 1432 rpm (150 rad/s); the protocol sends rpm.
    pub dribbler_rpm: f64,
}

impl Default for RobotSpec {
    fn default() -> Self {
        RobotSpec {
            radius_m: MAX_ROBOT_RADIUS_M,
            ball_radius_m: BALL_RADIUS_M,
            center_to_dribbler_m: 0.075,
            dribbler_width_m: 0.07,
            max_speed_mps: 3.0,
            max_accel_mps2: 3.0,
            max_angular_radps: 10.0,
            max_angular_accel_radps2: 30.0,
            dribbler_rpm: 1000.0,
        }
    }
}

/// The three checks of Algorithm 2 on where the ball lies in the robot's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallOnDribbler {
    /// How far (m) ahead of the robot's centre the ball's centre lies.
    pub ahead_m: f64,
    /// B_front: the ball is ahead of the robot's centre.
    pub front: bool,
    /// B_close: the ball is less than a robot radius and a ball diameter ahead.
    pub close: bool,
    /// B_ondribbler: the ball is within the dribbler's half width sideways.
    pub on_dribbler: bool,
}

impl BallOnDribbler {
    /// The robot has the ball: all three checks hold. (Algorithm 2 prints
    /// `B_lost = ¬(B_front ∨ B_close ∨ B_ondribbler)`, which would call a ball 5 m ahead
    /// "not lost"; the text says the robot has the ball when it is in front, close *and* on
    /// the dribbler, which is what we test.)
    pub fn has_ball(self) -> bool {
        self.front && self.close && self.on_dribbler
    }
}

impl RobotSpec {
    /// Where `point` lies in the frame of `robot` (x forward, y to the left).
    pub fn in_robot_frame(robot: &RobotState, point: Vector2<f64>) -> Vector2<f64> {
        let d = point - robot.pos;
        let (s, c) = robot.theta_rad.sin_cos();
        Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
    }

    /// Algorithm 2's ball-on-dribbler checks for a ball at `ball`.
    pub fn ball_on_dribbler(&self, robot: &RobotState, ball: Vector2<f64>) -> BallOnDribbler {
        let r_b = Self::in_robot_frame(robot, ball);
        BallOnDribbler {
            ahead_m: r_b.x,
            front: r_b.x > 0.0,
            close: r_b.x < self.radius_m + 2.0 * self.ball_radius_m,
            on_dribbler: r_b.y.abs() <= self.dribbler_width_m / 2.0,
        }
    }

    /// The distance (m) from a robot's centre to the centre of a ball resting on its dribbler.
    pub fn ball_hold_distance_m(&self) -> f64 {
        self.center_to_dribbler_m + self.ball_radius_m
    }

    /// The same robot with its linear limits without the ball (top speed and acceleration)
    /// multiplied by `scale`: a faster or slower drive. The limits with the ball
    /// ([`super::params::DribbleParams`]) are the ball's grip, not the drive's, and stay.
    pub fn with_speed_scale(self, scale: f64) -> RobotSpec {
        RobotSpec {
            max_speed_mps: self.max_speed_mps * scale,
            max_accel_mps2: self.max_accel_mps2 * scale,
            ..self
        }
    }

    /// The robot's limits without the ball.
    pub fn limits(&self) -> Limits {
        Limits {
            speed_mps: self.max_speed_mps,
            accel_mps2: self.max_accel_mps2,
            angular_radps: self.max_angular_radps,
            angular_accel_radps2: self.max_angular_accel_radps2,
        }
    }

    /// The closest a robot's centre may come to the ball's centre without touching it with its
    /// round hull (m).
    pub fn touch_distance_m(&self) -> f64 {
        self.radius_m + self.ball_radius_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{RobotKey, Team};

    fn robot(theta: f64) -> RobotState {
        RobotState {
            key: RobotKey {
                team: Team::Blue,
                id: 0,
            },
            pos: Vector2::new(1.0, 1.0),
            theta_rad: theta,
            vel: Vector2::zeros(),
            omega_radps: 0.0,
            visible: true,
        }
    }

    #[test]
    fn a_ball_resting_on_the_dribbler_is_held_whatever_the_heading() {
        let spec = RobotSpec::default();
        for theta in [0.0, 1.0, -2.5, std::f64::consts::PI] {
            let r = robot(theta);
            let ball = r.pos + Vector2::new(theta.cos(), theta.sin()) * 0.0965;
            let checks = spec.ball_on_dribbler(&r, ball);
            assert!(checks.has_ball(), "{theta}: {checks:?}");
        }
    }

    #[test]
    fn each_check_fails_on_its_own_side() {
        let spec = RobotSpec::default();
        let r = robot(0.0);
        let at = |x: f64, y: f64| spec.ball_on_dribbler(&r, r.pos + Vector2::new(x, y));
        // Behind the robot: not in front.
        assert!(!at(-0.0965, 0.0).front);
        // 0.09 + 0.043 = 0.133 m ahead is the limit of B_close.
        assert!(at(0.132, 0.0).close);
        assert!(!at(0.134, 0.0).close);
        // Half the 0.07 m bar sideways.
        assert!(at(0.0965, 0.034).on_dribbler);
        assert!(!at(0.0965, -0.036).on_dribbler);
        assert!(!at(0.0965, -0.036).has_ball());
    }
}
