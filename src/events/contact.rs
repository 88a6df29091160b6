//! Per-frame ball contact: which robots touch the ball (along its path since the last frame,
//! so fast balls are not missed between frames) and which hold it on their dribbler. A ball
//! higher than any robot (a chip in flight, where the source knows the height) touches none.

use nalgebra::Vector2;

use super::config::EventConfig;
use crate::world::{BallState, Geometry, RobotKey, RobotState};

/// The tallest robot the rules allow (m): robots are at most 0.15 m high (ssl-rules, "Robot
/// Shape"). A ball whose lowest point is higher passes over every robot: no contact, touch,
/// interception or possession gain. TIGERs' `BotLastTouchedBallCalculator` gates touches on
/// the same 150 mm (detection-practice.md §1.2); ER-Force's tracker likewise ignores flying
/// balls for robot contacts.
pub const MAX_ROBOT_HEIGHT_M: f64 = 0.15;

/// Whether the ball is known to fly above every robot.
pub fn above_robots(ball: &BallState) -> bool {
    ball.height_m.is_some_and(|h| h > MAX_ROBOT_HEIGHT_M)
}

/// Distance from `point` to the segment `a`–`b`.
pub fn distance_to_segment(point: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 < 1e-12 {
        return (point - a).norm();
    }
    let s = ((point - a).dot(&ab) / len2).clamp(0.0, 1.0);
    (point - (a + ab * s)).norm()
}

/// The smallest difference between two angles (rad), in [0, π].
pub fn angle_between(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// `point` in the frame of a robot: x along its heading, y to its left.
pub fn in_robot_frame(robot: &RobotState, point: Vector2<f64>) -> Vector2<f64> {
    let (sin, cos) = robot.theta_rad.sin_cos();
    let d = point - robot.pos;
    Vector2::new(d.x * cos + d.y * sin, -d.x * sin + d.y * cos)
}

/// A robot's contact with the ball in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub robot: RobotKey,
    /// Centre distance to the ball now (m).
    pub distance_m: f64,
    /// The ball's path since the last frame came within the touch distance (with margin).
    pub touching: bool,
    /// The ball's path came within robot radius + ball radius: the bodies met.
    pub colliding: bool,
    /// The ball is on the dribbler, close enough to gain it.
    pub holds_to_gain: bool,
    /// The ball is on the dribbler, close enough to keep it.
    pub holds_to_keep: bool,
    /// Gap (m) between the ball's surface and the robot's circle (negative when the ball sits
    /// inside it, against a dribbler set back from the circle).
    pub dribbler_gap_m: f64,
}

/// Robots in contact with a ball that moved from `previous` to `ball` since the last frame.
pub fn contacts(
    robots: &[RobotState],
    ball: Vector2<f64>,
    previous: Option<Vector2<f64>>,
    geometry: &Geometry,
    config: &EventConfig,
) -> Vec<Contact> {
    let from = previous.unwrap_or(ball);
    let reach = geometry.max_robot_radius_m + geometry.ball_radius_m;
    robots
        .iter()
        .filter_map(|robot| {
            let path_distance = distance_to_segment(robot.pos, from, ball);
            let local = in_robot_frame(robot, ball);
            let distance_m = (ball - robot.pos).norm();
            let gap = distance_m - reach;
            let on_bar = local.x > 0.0
                && local.y.abs() <= config.dribbler_half_width_m + geometry.ball_radius_m;
            let contact = Contact {
                robot: robot.key,
                distance_m,
                touching: path_distance <= config.touch_distance_m,
                colliding: path_distance <= reach,
                holds_to_gain: on_bar && gap <= config.hold_gain_margin_m,
                holds_to_keep: on_bar && gap <= config.hold_keep_margin_m,
                dribbler_gap_m: gap,
            };
            (contact.touching || contact.holds_to_keep).then_some(contact)
        })
        .collect()
}

/// [`contacts`] of a ball state: none while the ball flies above the robots.
pub fn ball_contacts(
    robots: &[RobotState],
    ball: &BallState,
    previous: Option<Vector2<f64>>,
    geometry: &Geometry,
    config: &EventConfig,
) -> Vec<Contact> {
    if above_robots(ball) {
        return Vec::new();
    }
    contacts(robots, ball.pos, previous, geometry, config)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Team, geometry::Division};

    fn robot(x: f64, y: f64, theta: f64) -> RobotState {
        RobotState {
            key: RobotKey {
                team: Team::Yellow,
                id: 1,
            },
            pos: Vector2::new(x, y),
            theta_rad: theta,
            vel: Vector2::zeros(),
            omega_radps: 0.0,
            visible: true,
        }
    }

    fn at(ball: Vector2<f64>, previous: Option<Vector2<f64>>) -> Vec<Contact> {
        let geometry = Division::A.geometry();
        contacts(
            &[robot(0.0, 0.0, 0.0)],
            ball,
            previous,
            &geometry,
            &EventConfig::default(),
        )
    }

    #[test]
    fn a_fast_ball_passing_between_frames_is_a_touch() {
        // The ball jumped from 0.3 m before to 0.3 m past the robot: no frame saw it close.
        let found = at(Vector2::new(0.3, 0.05), Some(Vector2::new(-0.3, 0.05)));
        assert_eq!(found.len(), 1);
        assert!(found[0].touching && found[0].colliding && !found[0].holds_to_keep);
    }

    #[test]
    fn holding_needs_the_ball_on_the_dribbler() {
        // Held ball: centre 0.1115 m ahead, touching the robot's front.
        let held = at(Vector2::new(0.1115, 0.0), None);
        assert!(held[0].holds_to_gain && held[0].holds_to_keep);
        assert!(held[0].dribbler_gap_m.abs() < 1e-9);
        // 0.116 m: still gains (margin 5 mm); 0.118 m: keeps but does not gain.
        assert!(at(Vector2::new(0.116, 0.0), None)[0].holds_to_gain);
        let near = at(Vector2::new(0.118, 0.0), None);
        assert!(!near[0].holds_to_gain && near[0].holds_to_keep);
        // Behind the robot: touching, not holding.
        let behind = at(Vector2::new(-0.11, 0.0), None);
        assert!(behind[0].touching && !behind[0].holds_to_keep);
        // 0.145 m ahead: beyond the 30 mm keep margin.
        assert!(at(Vector2::new(0.145, 0.0), None).is_empty());
        // Off the side of the bar (lateral 0.06 > 0.035 + 0.0215).
        assert!(
            at(Vector2::new(0.09, 0.06), None)
                .iter()
                .all(|c| !c.holds_to_keep)
        );
        // A pressing robot 0.17 m away neither touches nor holds.
        assert!(at(Vector2::new(0.17, 0.0), None).is_empty());
        // 0.115 m to the side touches (within 0.1215) but the bodies did not meet (> 0.1115).
        let brush = at(Vector2::new(0.0, 0.115), None);
        assert!(brush[0].touching && !brush[0].colliding);
    }

    #[test]
    fn a_ball_above_robot_height_touches_nobody() {
        let geometry = Division::A.geometry();
        let held = |height_m| BallState {
            pos: Vector2::new(0.1115, 0.0),
            vel: Vector2::zeros(),
            height_m,
            apex_m: None,
            visible: true,
        };
        let found = |height_m| {
            ball_contacts(
                &[robot(0.0, 0.0, 0.0)],
                &held(height_m),
                Some(Vector2::new(-0.3, 0.0)),
                &geometry,
                &EventConfig::default(),
            )
        };
        // On the dribbler and on its path: a contact at any height up to 0.15 m.
        assert_eq!(found(None).len(), 1, "height unknown");
        assert_eq!(found(Some(0.0)).len(), 1);
        assert_eq!(found(Some(0.149)).len(), 1);
        // A chip 0.16 m up passes over the robot.
        assert!(found(Some(0.16)).is_empty());
    }

    #[test]
    fn angles_wrap() {
        assert!((angle_between(3.1, -3.1) - (std::f64::consts::TAU - 6.2)).abs() < 1e-12);
        assert!((angle_between(0.5, -0.5) - 1.0).abs() < 1e-12);
    }
}
