//! What a kick was aimed at ([`KickTarget`]), decided from the first
//! [`EventConfig::kick_target_window_s`] of ball motion (the line the ball took then, and where
//! the robots were and went), never from who touched the ball later:
//! 1. a **shot** when the ball is headed into the attacked goal mouth (widened by
//!    [`EventConfig::shot_goal_margin_m`]) and rolls that far;
//! 2. else a **pass** when it is aimed at a teammate: the ball rolls to the teammate's
//!    projection on the line, and the teammate, moving on as it moves now, is then within
//!    robot radius + ball radius of the line, plus an aim allowance of
//!    [`EventConfig::receiver_aim_slack_per_m`] per metre the ball travels (the closest such
//!    teammate, relative to its allowance, is the intended receiver);
//! 3. else a **clear**.

use nalgebra::Vector2;

use super::config::EventConfig;
use super::field::{attacked_goal_sign, goal_line_crossing};
use super::kinematics::ball_travel_s;
use super::types::KickTarget;
use crate::world::{Frame, RobotKey};

/// The line a kicked ball took over the first part of its path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KickLine {
    pub kicker: RobotKey,
    /// Where the ball was when the kick was seen.
    pub origin: Vector2<f64>,
    /// Unit direction of the ball's path.
    pub direction: Vector2<f64>,
    /// Initial ball speed (m/s).
    pub speed_mps: f64,
}

/// The direction of travel of a ball seen at `samples` (time s, position): the least-squares
/// velocity, which averages out the measurement noise of single frames. `None` with fewer than
/// two distinct times or no motion.
pub fn fitted_direction(samples: &[(f64, Vector2<f64>)]) -> Option<Vector2<f64>> {
    let n = samples.len() as f64;
    if samples.len() < 2 {
        return None;
    }
    let t_mean = samples.iter().map(|(t, _)| t).sum::<f64>() / n;
    let p_mean = samples.iter().map(|(_, p)| p).sum::<Vector2<f64>>() / n;
    let (mut stt, mut stp) = (0.0, Vector2::zeros());
    for (t, p) in samples {
        stt += (t - t_mean) * (t - t_mean);
        stp += (p - p_mean) * (t - t_mean);
    }
    if stt <= 1e-12 {
        return None;
    }
    (stp / stt).try_normalize(1e-9)
}

/// The target of the kick along `line`, with the intended receiver for a pass, given the
/// robots of `frame` (taken at the end of the decision window).
pub fn classify(
    frame: &Frame,
    line: &KickLine,
    config: &EventConfig,
) -> (KickTarget, Option<RobotKey>) {
    if is_shot(frame, line, config) {
        return (KickTarget::Shot, None);
    }
    match intended_receiver(frame, line, config) {
        Some(key) => (KickTarget::Pass, Some(key)),
        None => (KickTarget::Clear, None),
    }
}

/// Whether the line crosses the attacked goal line (either goal line when the sides are
/// unknown) within the widened mouth, and the ball rolls that far.
fn is_shot(frame: &Frame, line: &KickLine, config: &EventConfig) -> bool {
    let geometry = &frame.geometry;
    let mouth = geometry.goal_width_m / 2.0 + config.shot_goal_margin_m;
    let goals: &[f64] = match attacked_goal_sign(line.kicker.team, &frame.referee) {
        Some(sign) if sign > 0.0 => &[1.0],
        Some(_) => &[-1.0],
        None => &[1.0, -1.0],
    };
    goals.iter().any(|&sign| {
        goal_line_crossing(line.origin, line.direction, sign, geometry).is_some_and(|y| {
            let crossing = Vector2::new(sign * geometry.field_length_m / 2.0, y);
            let distance = (crossing - line.origin).norm();
            y.abs() <= mouth
                && ball_travel_s(&geometry.ball_model, line.speed_mps, distance).is_finite()
        })
    })
}

/// The teammate the kick is aimed at (see the module documentation).
fn intended_receiver(frame: &Frame, line: &KickLine, config: &EventConfig) -> Option<RobotKey> {
    let geometry = &frame.geometry;
    let body = geometry.max_robot_radius_m + geometry.ball_radius_m;
    let normal = Vector2::new(-line.direction.y, line.direction.x);
    frame
        .team(line.kicker.team)
        .filter(|r| r.key != line.kicker)
        .filter_map(|r| {
            let rel = r.pos - line.origin;
            let along = rel.dot(&line.direction);
            let arrival_s = ball_travel_s(&geometry.ball_model, line.speed_mps, along);
            if along <= 0.0 || !arrival_s.is_finite() {
                return None;
            }
            // Signed offset from the line and the speed toward it (negative: moving away).
            let offset = rel.dot(&normal);
            let lateral_mps = r.vel.dot(&normal);
            let toward_mps = if offset.abs() < 1e-9 {
                -lateral_mps.abs()
            } else {
                -offset.signum() * lateral_mps
            };
            let predicted = (offset.abs() - toward_mps * arrival_s).max(0.0);
            let allowance = body + config.receiver_aim_slack_per_m * along;
            (predicted <= allowance).then_some((r.key, predicted / allowance))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(key, _)| key)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::scenes::{A, B, C, frame, robot};
    use crate::world::RobotState;

    /// A kicks from (0.1115, 0) along (vx, vy) at |v| = 4 m/s; yellow attacks +x.
    fn kick_along(vx: f64, vy: f64, others: Vec<RobotState>) -> (KickTarget, Option<RobotKey>) {
        let mut robots = vec![robot(A, 0.0, 0.0, vy.atan2(vx))];
        robots.extend(others);
        let f = frame(0.0, (0.1115, 0.0, vx, vy), robots, true);
        let direction = Vector2::new(vx, vy).normalize();
        let line = KickLine {
            kicker: A,
            origin: Vector2::new(0.1115, 0.0),
            direction,
            speed_mps: 4.0,
        };
        classify(&f, &line, &EventConfig::default())
    }

    fn moving(mut r: RobotState, vx: f64, vy: f64) -> RobotState {
        r.vel = Vector2::new(vx, vy);
        r
    }

    #[test]
    fn toward_the_attacked_goal_is_a_shot_elsewhere_a_clear() {
        // Yellow attacks +x (blue defends the positive half): the goal at +6 m, mouth ±0.9 m.
        assert_eq!(kick_along(1.0, 0.0, vec![]), (KickTarget::Shot, None));
        assert_eq!(kick_along(-1.0, 0.0, vec![]), (KickTarget::Clear, None));
        // 0.16 rad up: crosses x = 6 at y = 0.95 m, inside the mouth widened by 0.12 m; 0.19
        // rad: at y = 1.13 m, outside.
        assert_eq!(
            kick_along(0.16f64.cos(), 0.16f64.sin(), vec![]).0,
            KickTarget::Shot
        );
        assert_eq!(
            kick_along(0.19f64.cos(), 0.19f64.sin(), vec![]).0,
            KickTarget::Clear
        );
        // An opponent on the line changes nothing; nor does a teammate: the goal comes first.
        assert_eq!(
            kick_along(
                1.0,
                0.0,
                vec![robot(C, 2.0, 0.0, 0.0), robot(B, 3.0, 0.0, 0.0)]
            ),
            (KickTarget::Shot, None)
        );
    }

    #[test]
    fn a_shot_that_stops_short_of_the_goal_is_none() {
        // 1 m/s from 5 m out: the ball rolls 0.09 + 0.79 m (two-phase model) and stops.
        let f = frame(
            0.0,
            (1.0, 0.0, 1.0, 0.0),
            vec![robot(A, 0.9, 0.0, 0.0)],
            true,
        );
        let line = KickLine {
            kicker: A,
            origin: Vector2::new(1.0, 0.0),
            direction: Vector2::new(1.0, 0.0),
            speed_mps: 1.0,
        };
        assert_eq!(
            classify(&f, &line, &EventConfig::default()),
            (KickTarget::Clear, None)
        );
    }

    #[test]
    fn aimed_at_a_teammate_is_a_pass() {
        // Straight up (+y) to B 2 m away, 0.2 m off the line: allowance 0.1115 + 0.1 × 2.
        assert_eq!(
            kick_along(0.0, 1.0, vec![robot(B, 0.3115, 2.0, 0.0)]),
            (KickTarget::Pass, Some(B))
        );
        // 0.4 m off the line and standing: beyond the allowance, a clear.
        assert_eq!(
            kick_along(0.0, 1.0, vec![robot(B, 0.5115, 2.0, 0.0)]),
            (KickTarget::Clear, None)
        );
        // ... unless it moves onto the line: at 0.5 m/s toward it for the 0.65 s the ball
        // takes, it is 0.08 m off on arrival.
        assert_eq!(
            kick_along(
                0.0,
                1.0,
                vec![moving(robot(B, 0.5115, 2.0, 0.0), -0.5, 0.0)]
            ),
            (KickTarget::Pass, Some(B))
        );
        // On the line but leaving it at 1 m/s: 0.65 m off by the time the ball is there.
        assert_eq!(
            kick_along(0.0, 1.0, vec![moving(robot(B, 0.1115, 2.0, 0.0), 1.0, 0.0)]),
            (KickTarget::Clear, None)
        );
        // Behind the kicker, or farther than the ball rolls: no receiver.
        assert_eq!(
            kick_along(0.0, 1.0, vec![robot(B, 0.1115, -2.0, 0.0)]),
            (KickTarget::Clear, None)
        );
        assert_eq!(
            kick_along(0.0, 1.0, vec![robot(B, 0.1115, 4.4, 0.0)]).0,
            KickTarget::Pass
        );
    }

    #[test]
    fn the_receiver_is_the_teammate_best_in_line() {
        let b2 = RobotKey { id: 7, ..B };
        assert_eq!(
            kick_along(
                0.0,
                1.0,
                vec![robot(B, 0.25, 1.5, 0.0), robot(b2, 0.12, 3.0, 0.0)]
            ),
            (KickTarget::Pass, Some(b2))
        );
    }

    #[test]
    fn the_fitted_direction_averages_noise() {
        // Along +x at 4 m/s with ±2 mm alternating lateral noise.
        let samples: Vec<(f64, Vector2<f64>)> = (0..9)
            .map(|i| {
                let t = i as f64 / 60.0;
                let noise = if i % 2 == 0 { 0.002 } else { -0.002 };
                (t, Vector2::new(4.0 * t, noise))
            })
            .collect();
        let d = fitted_direction(&samples).unwrap();
        assert!(d.y.abs() < 0.01 && d.x > 0.999, "{d:?}");
        assert!(fitted_direction(&samples[..1]).is_none());
    }
}
