//! The kicker: fires only when armed, charged and the ball touches the front (the dribbler
//! bar's zone), and gives the ball the robot's velocity at the ball (translation plus
//! rotation) plus the kick speed along the heading, capped at the rules' 6.5 m/s.

use nalgebra::{Rotation2, Vector2};

use super::dribbler;
use super::params::{MAX_KICK_SPEED_MPS, RobotParams};

/// A robot's body state in the field frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    pub pos: Vector2<f64>,
    pub theta_rad: f64,
    pub vel: Vector2<f64>,
    pub omega_radps: f64,
}

impl Body {
    /// A field-frame point in the robot's frame.
    pub fn to_local(&self, point: Vector2<f64>) -> Vector2<f64> {
        self.vector_to_local(point - self.pos)
    }

    /// A field-frame vector in the robot's frame.
    pub fn vector_to_local(&self, v: Vector2<f64>) -> Vector2<f64> {
        Rotation2::new(-self.theta_rad) * v
    }

    /// A robot-frame vector in the field frame.
    pub fn to_field(&self, local: Vector2<f64>) -> Vector2<f64> {
        Rotation2::new(self.theta_rad) * local
    }

    /// Velocity of the body's material point at `point` (field frame).
    pub fn point_velocity(&self, point: Vector2<f64>) -> Vector2<f64> {
        let r = point - self.pos;
        self.vel + self.omega_radps * Vector2::new(-r.y, r.x)
    }
}

/// One kick's noise draw: relative speed error and direction error (rad).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KickNoise {
    pub speed_rel: f64,
    pub direction_rad: f64,
}

/// The ball's velocity after a kick, or `None` when the kicker cannot fire.
pub fn kick(
    robot: &RobotParams,
    ball_radius_m: f64,
    body: &Body,
    ball_pos: Vector2<f64>,
    kick_speed_mps: f64,
    charged: bool,
    noise: KickNoise,
) -> Option<Vector2<f64>> {
    if kick_speed_mps <= 0.0 || !charged {
        return None;
    }
    if !dribbler::on_bar(robot, ball_radius_m, body.to_local(ball_pos)) {
        return None;
    }
    let speed = (kick_speed_mps * (1.0 + noise.speed_rel)).clamp(0.0, MAX_KICK_SPEED_MPS);
    let direction = body.theta_rad + noise.direction_rad;
    let heading = Vector2::new(direction.cos(), direction.sin());
    Some(body.point_velocity(ball_pos) + heading * speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body() -> Body {
        Body {
            pos: Vector2::new(1.0, 2.0),
            theta_rad: std::f64::consts::FRAC_PI_2,
            vel: Vector2::new(0.5, 0.0),
            omega_radps: 2.0,
        }
    }

    #[test]
    fn a_kick_adds_robot_motion_and_heading_speed() {
        let robot = RobotParams::default();
        let b = body();
        // Ball on the bar straight ahead (+y in the field), 0.097 m from the centre.
        let ball = b.pos + Vector2::new(0.0, 0.075 + 0.0215 + 0.0005);
        let v = kick(&robot, 0.0215, &b, ball, 4.0, true, KickNoise::default()).unwrap();
        // ω × r = 2 · (−0.097, 0) → x −0.194; heading (0, 1) · 4.
        assert!((v.x - (0.5 - 2.0 * 0.097)).abs() < 1e-9, "{v:?}");
        assert!((v.y - 4.0).abs() < 1e-9, "{v:?}");
    }

    #[test]
    fn kick_speed_is_capped_by_the_rules() {
        let robot = RobotParams::default();
        let mut b = body();
        b.vel = Vector2::zeros();
        b.omega_radps = 0.0;
        let ball = b.pos + Vector2::new(0.0, 0.097);
        let v = kick(&robot, 0.0215, &b, ball, 10.0, true, KickNoise::default()).unwrap();
        assert!((v.norm() - 6.5).abs() < 1e-9, "{v:?}");
    }

    #[test]
    fn no_kick_without_front_contact_charge_or_arming() {
        let robot = RobotParams::default();
        let b = body();
        let beside = b.pos + Vector2::new(0.097, 0.0);
        assert!(kick(&robot, 0.0215, &b, beside, 4.0, true, KickNoise::default()).is_none());
        let ahead = b.pos + Vector2::new(0.0, 0.097);
        assert!(kick(&robot, 0.0215, &b, ahead, 4.0, false, KickNoise::default()).is_none());
        assert!(kick(&robot, 0.0215, &b, ahead, 0.0, true, KickNoise::default()).is_none());
    }
}
