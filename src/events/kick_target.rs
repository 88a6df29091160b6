//! What a kick was aimed at ([`KickTarget`]): a pass, a shot or a clear, decided when the kick
//! is seen from its direction and speed.

use nalgebra::Vector2;

use super::config::EventConfig;
use super::field::{attacked_goal_sign, goal_line_crossing};
use super::kick::KickStart;
use super::kinematics::robot_travel_s;
use super::types::KickTarget;
use crate::world::{Frame, RobotKey};

/// A pass when a teammate ahead can reach the kick line before the ball (the one closest
/// to the line is the intended receiver), else a shot when the ray hits the attacked goal
/// mouth (widened), else a clear.
pub fn classify(
    frame: &Frame,
    kick: &KickStart,
    config: &EventConfig,
) -> (KickTarget, Option<RobotKey>) {
    let geometry = &frame.geometry;
    let ball = kick.at.ball;
    let speed = kick.vel.norm();
    let direction: Vector2<f64> = kick.vel / speed;
    let kicker = kick.kicker;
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
                    config.receiver_max_speed_mps,
                    config.receiver_max_accel_mps2,
                ) <= config.ball_roll().travel_s(speed, along);
            reachable.then_some((r.key, lateral))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(key, _)| key);
    if let Some(key) = receiver {
        return (KickTarget::Pass, Some(key));
    }
    let mouth = geometry.goal_width_m / 2.0 + config.shot_goal_margin_m;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::moment::Moment;
    use crate::events::scenes::{A, B, C, frame, robot};

    fn kick_along(
        vx: f64,
        vy: f64,
        others: Vec<crate::world::RobotState>,
    ) -> (KickTarget, Option<RobotKey>) {
        let mut robots = vec![robot(A, 0.0, 0.0, vy.atan2(vx))];
        robots.extend(others);
        let f = frame(0.0, (0.1115, 0.0, vx, vy), robots, true);
        let kick = KickStart {
            kicker: A,
            at: Moment {
                t_s: 0.0,
                log_time_ns: 0,
                ball: Vector2::new(0.1115, 0.0),
            },
            vel: Vector2::new(vx, vy),
        };
        classify(&f, &kick, &EventConfig::default())
    }

    #[test]
    fn toward_the_attacked_goal_is_a_shot_elsewhere_a_clear() {
        // Yellow attacks +x (blue defends the positive half).
        assert_eq!(kick_along(4.0, 0.0, vec![]), (KickTarget::Shot, None));
        assert_eq!(kick_along(-4.0, 0.0, vec![]), (KickTarget::Clear, None));
        // An opponent on the line changes nothing.
        assert_eq!(
            kick_along(4.0, 0.0, vec![robot(C, 2.0, 0.0, 0.0)]),
            (KickTarget::Shot, None)
        );
    }

    #[test]
    fn toward_a_teammate_is_a_pass() {
        assert_eq!(
            kick_along(0.0, 4.0, vec![robot(B, 0.1, 2.0, 0.0)]),
            (KickTarget::Pass, Some(B))
        );
    }
}
