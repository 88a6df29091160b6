//! What a kick was aimed at ([`KickTarget`]), decided from the first
//! [`EventConfig::kick_target_window_s`] of ball motion (the line the ball took then, and where
//! the robots were and went), never from who touched the ball later:
//! 1. a **shot** when the ball is headed into the attacked goal mouth (widened by
//!    [`EventConfig::shot_goal_margin_m`], and by [`EventConfig::shot_aim_slack_per_m`] per
//!    metre when the ball would reach the goal line too fast for any robot to receive it, so
//!    that a shot aimed a few degrees wide is still a shot), rolls that far, and no teammate
//!    stands in its way
//!    (a robot within robot radius + ball radius of the line before the goal would be hit
//!    first: nobody shoots through a teammate);
//! 2. else a **pass** when it is aimed at a teammate, inferred as TIGERs'
//!    `OpponentPassReceiverCalc` infers the receiver of an opponent's pass: a teammate ahead,
//!    which the ball reaches, whose braking curve (where it would stop from its velocity now)
//!    comes within [`EventConfig::receiver_curve_margin_m`] of the line, or
//!    [`EventConfig::receiver_curve_margin_wide_m`] when nobody is that close, plus
//!    [`EventConfig::receiver_aim_slack_per_m`] per metre from the ball, and that the ball
//!    reaches no faster than [`EventConfig::receiver_max_ball_speed_mps`]. The teammate best in
//!    line relative to its allowance is the intended receiver;
//! 3. else a **clear**.

use nalgebra::Vector2;

use super::config::EventConfig;
use super::field::{attacked_goal_sign, goal_line_crossing};
use super::kinematics::ball_speed_after;
use super::types::KickTarget;
use crate::world::{Frame, RobotKey, RobotState};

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
/// unknown) within the widened mouth, the ball rolls that far, and no teammate stands on the
/// line before it.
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
            // `None` when the ball stops short of the goal line.
            let Some(arrival) = ball_speed_after(&geometry.ball_model, line.speed_mps, distance)
            else {
                return false;
            };
            let slack = if arrival > config.receiver_max_ball_speed_mps {
                config.shot_aim_slack_per_m * distance
            } else {
                0.0
            };
            y.abs() <= mouth + slack && !teammate_in_the_way(frame, line, distance)
        })
    })
}

/// The kicker's teammates with their offset from the kick's origin split along the line (m,
/// positive ahead) and across it (m, signed).
fn teammates_on_the_line<'a>(
    frame: &'a Frame,
    line: &'a KickLine,
) -> impl Iterator<Item = (&'a RobotState, Vector2<f64>, f64, f64)> + 'a {
    let normal = Vector2::new(-line.direction.y, line.direction.x);
    frame
        .team(line.kicker.team)
        .filter(|r| r.key != line.kicker)
        .map(move |r| {
            let rel = r.pos - line.origin;
            (r, rel, rel.dot(&line.direction), rel.dot(&normal))
        })
}

/// Whether a teammate of the kicker stands on the line within `distance` (m) of its origin:
/// its centre within robot radius + ball radius of the line, so the ball would hit it.
fn teammate_in_the_way(frame: &Frame, line: &KickLine, distance: f64) -> bool {
    let body = frame.geometry.max_robot_radius_m + frame.geometry.ball_radius_m;
    teammates_on_the_line(frame, line)
        .any(|(_, _, along, across)| along > 0.0 && along < distance && across.abs() <= body)
}

/// The teammate the kick is aimed at (see the module documentation).
fn intended_receiver(frame: &Frame, line: &KickLine, config: &EventConfig) -> Option<RobotKey> {
    let geometry = &frame.geometry;
    let normal = Vector2::new(-line.direction.y, line.direction.x);
    teammates_on_the_line(frame, line)
        .filter_map(|(r, rel, along, now)| {
            // Ahead, and the ball gets there slowly enough to be received.
            let arrival = ball_speed_after(&geometry.ball_model, line.speed_mps, along.max(0.0))?;
            if along <= 0.0 || arrival > config.receiver_max_ball_speed_mps {
                return None;
            }
            // The braking curve: from where it is to where it stops braking from its velocity.
            let speed = r.vel.norm();
            let stop = rel + r.vel * (speed / (2.0 * config.receiver_brake_mps2));
            let then = stop.dot(&normal);
            let curve = if now * then <= 0.0 {
                0.0
            } else {
                now.abs().min(then.abs())
            };
            let slack = config.receiver_aim_slack_per_m * rel.norm();
            let narrow = config.receiver_curve_margin_m + slack;
            (curve <= config.receiver_curve_margin_wide_m + slack)
                .then_some((r.key, curve / narrow))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(key, _)| key)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::scenes::{A, B, C, frame, robot};

    /// A kicks from (0.1115, 0) along (vx, vy) at `speed` (m/s); yellow attacks +x.
    fn kick_at(
        speed: f64,
        vx: f64,
        vy: f64,
        others: Vec<RobotState>,
    ) -> (KickTarget, Option<RobotKey>) {
        let mut robots = vec![robot(A, 0.0, 0.0, vy.atan2(vx))];
        robots.extend(others);
        let f = frame(0.0, (0.1115, 0.0, vx, vy), robots, true);
        let direction = Vector2::new(vx, vy).normalize();
        let line = KickLine {
            kicker: A,
            origin: Vector2::new(0.1115, 0.0),
            direction,
            speed_mps: speed,
        };
        classify(&f, &line, &EventConfig::default())
    }

    /// ... at 3 m/s: 1.76 m/s after 2 m, 1.36 m/s after 4.4 m (two-phase model).
    fn kick_along(vx: f64, vy: f64, others: Vec<RobotState>) -> (KickTarget, Option<RobotKey>) {
        kick_at(3.0, vx, vy, others)
    }

    #[test]
    fn a_ball_too_fast_to_receive_is_no_pass() {
        // 6 m/s to a teammate 1 m ahead on the line: it arrives at √(36 − 6) = 5.5 m/s, above
        // the 2.5 m/s a receiver takes; kicked at 2.5 m/s it arrives at 1.5 m/s.
        let b = || vec![robot(B, 0.1115, 1.1115, 0.0)];
        assert_eq!(kick_at(6.0, 0.0, 1.0, b()), (KickTarget::Clear, None));
        assert_eq!(kick_at(2.5, 0.0, 1.0, b()), (KickTarget::Pass, Some(B)));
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
        // An opponent on the line changes nothing, nor does a teammate beside it that could
        // reach it: the goal comes first.
        assert_eq!(
            kick_along(
                1.0,
                0.0,
                vec![robot(C, 2.0, 0.0, 0.0), robot(B, 3.0, 0.5, 0.0)]
            ),
            (KickTarget::Shot, None)
        );
        // A teammate standing on the line would be hit first: the kick is a pass to it.
        assert_eq!(
            kick_along(1.0, 0.0, vec![robot(B, 3.0, 0.05, 0.0)]),
            (KickTarget::Pass, Some(B))
        );
        // ... but not one behind the goal line's crossing or behind the kicker.
        assert_eq!(
            kick_along(1.0, 0.0, vec![robot(B, -1.0, 0.0, 0.0)]),
            (KickTarget::Shot, None)
        );
    }

    #[test]
    fn a_fast_kick_a_little_wide_of_the_goal_is_a_shot() {
        // 0.19 rad up crosses x = 6 at y = 1.13 m, 5.99 m away: outside the 0.9 + 0.12 m
        // mouth. At 6 m/s the ball gets there at 3.7 m/s, too fast to receive, so the mouth
        // widens by 0.1 × 5.99 m to 1.62 m: a shot gone wide. At 3 m/s (above) it arrives
        // slower than 2.5 m/s and stays a clear. 0.30 rad crosses at 1.82 m, beyond 1.64 m.
        let up = |a: f64| (a.cos(), a.sin());
        let (vx, vy) = up(0.19);
        assert_eq!(kick_at(6.0, vx, vy, vec![]), (KickTarget::Shot, None));
        assert_eq!(kick_at(3.0, vx, vy, vec![]), (KickTarget::Clear, None));
        let (vx, vy) = up(0.30);
        assert_eq!(kick_at(6.0, vx, vy, vec![]), (KickTarget::Clear, None));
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
        // Straight up (+y) to B about 2 m away, 0.2 m off the line: within 0.3 + 0.1 × 2.01.
        assert_eq!(
            kick_along(0.0, 1.0, vec![robot(B, 0.3115, 2.0, 0.0)]),
            (KickTarget::Pass, Some(B))
        );
        // 0.6 m off: beyond 0.3 + 0.21 but within the second pass's 0.45 + 0.21.
        assert_eq!(
            kick_along(0.0, 1.0, vec![robot(B, 0.7115, 2.0, 0.0)]),
            (KickTarget::Pass, Some(B))
        );
        // 0.8 m off and standing: beyond both, a clear.
        assert_eq!(
            kick_along(0.0, 1.0, vec![robot(B, 0.9115, 2.0, 0.0)]),
            (KickTarget::Clear, None)
        );
        // ... unless it is moving onto the line: braking from 1.5 m/s at 3 m/s² it stops
        // 0.375 m closer, 0.425 m off.
        assert_eq!(
            kick_along(
                0.0,
                1.0,
                vec![moving(robot(B, 0.9115, 2.0, 0.0), -1.5, 0.0)]
            ),
            (KickTarget::Pass, Some(B))
        );
        // Its braking curve crossing the line counts as on it.
        assert_eq!(
            kick_along(0.0, 1.0, vec![moving(robot(B, 1.2, 2.0, 0.0), -3.0, 0.0)]),
            (KickTarget::Pass, Some(B))
        );
        // Behind the kicker: no receiver; far ahead on the line: a pass.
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
