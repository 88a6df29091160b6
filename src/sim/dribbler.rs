//! The dribbler as an anisotropic friction grip, computed in the robot's frame.
//!
//! Along the heading the ball is held strongly: the front plate pushes it (a contact, no
//! limit) and the roller's backspin pulls it back with at most the roller's pull. Across the
//! bar the ball is held only by friction, at most μ_bar · N, where the normal force N is the
//! roller's preload plus whatever the plate pushes. A turning or curving robot demands a
//! lateral force m·ω²·r or m·v²/R from the bar; once that exceeds μ_bar · N the ball slips
//! sideways off the bar. Facing slightly inward (the paper's eq. 5) turns part of that demand
//! into a push along the heading, which the plate supplies and which raises N: that is why
//! Dribbling-rotate's heading offset keeps the ball. There is no glue joint and no isotropic
//! spring, which would hold the ball whatever the robot does.

use nalgebra::Vector2;

use super::params::RobotParams;

/// Natural frequency (rad/s) of the grip's position servo. 60: a 0.1 s period, slow against
/// the 240 Hz physics step (ω·dt = 0.25) so the explicit spring is stable, fast against the
/// robot's motion.
const GRIP_OMEGA_RADPS: f64 = 60.0;
/// Gap (m) at which the grip holds the ball in front of the plate, so the engine's contact
/// and the grip do not fight. 0.5 mm.
const REST_GAP_M: f64 = 0.0005;
/// How far behind and beyond the resting point (m, along the heading) the ball still touches
/// the bar: 5 mm into the plate (the engine's contact slop) to 10 mm off it
/// (`simulators.md` §5 capture zone).
const ZONE_BEHIND_M: f64 = 0.005;
const ZONE_BEYOND_M: f64 = 0.010;

/// The ball relative to a robot, in the robot's frame (x along the heading, y to the left).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Ball centre (m).
    pub pos: Vector2<f64>,
    /// Ball velocity minus the velocity of the robot's body at the ball's centre (m/s).
    pub rel_vel: Vector2<f64>,
    /// Acceleration of the robot's body at the ball's centre (m/s²): the robot's own
    /// acceleration plus α × r − ω² r.
    pub point_accel: Vector2<f64>,
}

/// Where the ball rests on the bar (robot frame).
pub fn rest_point(robot: &RobotParams, ball_radius_m: f64) -> Vector2<f64> {
    Vector2::new(robot.ball_rest_x_m(ball_radius_m) + REST_GAP_M, 0.0)
}

/// Whether the ball touches the bar: in front of the plate and within the bar's width.
pub fn on_bar(robot: &RobotParams, ball_radius_m: f64, pos: Vector2<f64>) -> bool {
    let rest = rest_point(robot, ball_radius_m).x;
    pos.x >= rest - ZONE_BEHIND_M
        && pos.x <= rest + ZONE_BEYOND_M
        && pos.y.abs() <= 0.5 * robot.dribbler_width_m
}

/// How strongly the roller grips at a commanded speed: 0 (off) to 1 (full speed).
pub fn grip(robot: &RobotParams, dribbler_rpm: f64) -> f64 {
    if robot.dribbler_full_rpm > 0.0 {
        (dribbler_rpm / robot.dribbler_full_rpm).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// The force (N, robot frame) the dribbler puts on the ball; the robot feels the opposite.
/// `None` when the ball is not on the bar or the roller is off.
pub fn force(
    robot: &RobotParams,
    ball_radius_m: f64,
    ball_mass_kg: f64,
    grip: f64,
    contact: &Contact,
) -> Option<Vector2<f64>> {
    if grip <= 0.0 || !on_bar(robot, ball_radius_m, contact.pos) {
        return None;
    }
    let error = contact.pos - rest_point(robot, ball_radius_m);
    // Critically damped servo toward the resting point, riding on the point's acceleration.
    let wanted = ball_mass_kg
        * (contact.point_accel
            - 2.0 * GRIP_OMEGA_RADPS * contact.rel_vel
            - GRIP_OMEGA_RADPS * GRIP_OMEGA_RADPS * error);
    let pull = grip * robot.dribbler_pull_n;
    // Along the heading: the plate pushes without limit, the roller pulls at most `pull`.
    let along = wanted.x.max(-pull);
    // Across the bar: friction, at most μ_bar times the normal force on the bar.
    let normal = pull + along.max(0.0);
    let limit = robot.dribbler_friction * normal;
    let across = wanted.y.clamp(-limit, limit);
    Some(Vector2::new(along, across))
}

#[cfg(test)]
mod tests {
    use super::*;

    const R_B: f64 = 0.0215;
    const M_B: f64 = 0.046;

    fn resting(point_accel: Vector2<f64>) -> Contact {
        Contact {
            pos: rest_point(&RobotParams::default(), R_B),
            rel_vel: Vector2::zeros(),
            point_accel,
        }
    }

    #[test]
    fn the_bar_holds_a_lateral_demand_up_to_friction_times_the_preload() {
        let robot = RobotParams::default();
        // μ_bar · pull = 0.8 · 0.25 N = 0.2 N, i.e. 4.35 m/s² on a 46 g ball.
        let held = force(&robot, R_B, M_B, 1.0, &resting(Vector2::new(0.0, 4.0))).unwrap();
        assert!((held.y - M_B * 4.0).abs() < 1e-12, "{held:?}");
        let slipped = force(&robot, R_B, M_B, 1.0, &resting(Vector2::new(0.0, 5.0))).unwrap();
        assert!((slipped.y - 0.2).abs() < 1e-12, "{slipped:?}");
    }

    #[test]
    fn pushing_along_the_heading_raises_the_lateral_grip() {
        let robot = RobotParams::default();
        // The plate pushes 0.046 · 10 = 0.46 N: N = 0.71 N, limit 0.568 N ≥ 0.46 N demanded.
        let f = force(&robot, R_B, M_B, 1.0, &resting(Vector2::new(10.0, 10.0))).unwrap();
        assert!(
            (f.x - 0.46).abs() < 1e-12 && (f.y - 0.46).abs() < 1e-12,
            "{f:?}"
        );
    }

    #[test]
    fn the_roller_pulls_back_at_most_its_pull() {
        let robot = RobotParams::default();
        let f = force(&robot, R_B, M_B, 1.0, &resting(Vector2::new(-50.0, 0.0))).unwrap();
        assert_eq!(f.x, -0.25);
        let half = force(&robot, R_B, M_B, 0.5, &resting(Vector2::new(-50.0, 0.0))).unwrap();
        assert_eq!(half.x, -0.125);
    }

    #[test]
    fn no_grip_off_the_bar_or_with_the_roller_off() {
        let robot = RobotParams::default();
        let mut off_side = resting(Vector2::zeros());
        off_side.pos.y = 0.036;
        assert!(force(&robot, R_B, M_B, 1.0, &off_side).is_none());
        let mut ahead = resting(Vector2::zeros());
        ahead.pos.x += 0.011;
        assert!(force(&robot, R_B, M_B, 1.0, &ahead).is_none());
        assert!(force(&robot, R_B, M_B, 0.0, &resting(Vector2::zeros())).is_none());
    }
}
