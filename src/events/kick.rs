//! [`KickDetector`]: when a kick starts, who kicked and how fast. A kick is a rise of the ball
//! speed by more than [`EventConfig::kick_speed_jump_mps`] within
//! [`EventConfig::kick_window_s`], traced back along the ball's path to the robot it left in
//! the direction of that robot's heading; the kick time is back-extrapolated to the moment the
//! ball left the robot's front.

use std::collections::VecDeque;

use nalgebra::Vector2;

use super::config::EventConfig;
use super::contact::angle_between;
use super::moment::Moment;
use crate::world::{BallState, Frame, RobotKey};

/// The ball sits this far (m) in front of the centre of the robot that holds it: robot radius
/// 0.09 + ball radius 0.0215 (the rules' maximum robot radius; kick back-extrapolation).
const BALL_HELD_OFFSET_M: f64 = 0.1115;

/// A kick as first seen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KickStart {
    pub kicker: RobotKey,
    /// When the ball left the kicker (back-extrapolated) and where the ball was when the rise
    /// was seen.
    pub at: Moment,
    /// The ball's velocity when the rise was seen (m/s).
    pub vel: Vector2<f64>,
}

/// The recent ball speeds and the last kick.
#[derive(Debug)]
pub struct KickDetector {
    speeds: VecDeque<(f64, f64)>,
    last_kick_s: f64,
}

impl Default for KickDetector {
    fn default() -> Self {
        KickDetector {
            speeds: VecDeque::new(),
            last_kick_s: f64::NEG_INFINITY,
        }
    }
}

impl KickDetector {
    /// Takes the ball of the next frame (the game running, the ball in the field); returns the
    /// kick that starts here, if one does.
    pub fn push(
        &mut self,
        frame: &Frame,
        ball: &BallState,
        config: &EventConfig,
    ) -> Option<KickStart> {
        let t = frame.t_s;
        let speed = ball.vel.norm();
        self.speeds.push_back((t, speed));
        while self
            .speeds
            .front()
            .is_some_and(|(ts, _)| t - ts > config.kick_window_s + 1e-9)
        {
            self.speeds.pop_front();
        }
        let slowest = self
            .speeds
            .iter()
            .map(|(_, s)| *s)
            .fold(f64::INFINITY, f64::min);
        if speed >= config.kick_min_speed_mps
            && speed <= config.kick_max_speed_mps
            && speed - slowest >= config.kick_speed_jump_mps
            && t - self.last_kick_s >= config.kick_refractory_s
            && let Some((kicker, back_m)) = find_kicker(frame, ball.pos, ball.vel, config)
        {
            let t_kick = t - (back_m - BALL_HELD_OFFSET_M).max(0.0) / speed;
            let ns_kick = frame.log_time_ns - ((t - t_kick) * 1e9).round() as i64;
            self.last_kick_s = t;
            self.speeds.clear();
            self.speeds.push_back((t, speed));
            return Some(KickStart {
                kicker,
                at: Moment {
                    t_s: t_kick,
                    log_time_ns: ns_kick,
                    ball: ball.pos,
                },
                vel: ball.vel,
            });
        }
        None
    }

    /// Forgets the recent speeds (a stoppage, the ball out): the next rise starts afresh.
    pub fn reset(&mut self) {
        self.speeds.clear();
    }
}

/// The robot the ball left: its backward path passes the robot's centre closely, and the
/// ball moves along the robot's heading. Returns the robot and how far back along the
/// path (m) it stands.
fn find_kicker(
    frame: &Frame,
    ball: Vector2<f64>,
    vel: Vector2<f64>,
    config: &EventConfig,
) -> Option<(RobotKey, f64)> {
    let direction = vel.normalize();
    let heading_of_ball = direction.y.atan2(direction.x);
    frame
        .robots
        .iter()
        .filter_map(|robot| {
            let rel = robot.pos - ball;
            let back = -rel.dot(&direction);
            if !(0.0..=config.kicker_search_m).contains(&back) {
                return None;
            }
            let lateral = (rel + direction * back).norm();
            let heading_ok = angle_between(robot.theta_rad, heading_of_ball)
                <= config.kick_heading_tolerance_rad;
            (lateral <= config.kicker_distance_m && heading_ok)
                .then_some((robot.key, back, lateral))
        })
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .map(|(key, back, _)| (key, back))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::scenes::{A, B, DT, frame, kicked_ball, robot};

    /// Runs the kick detector alone over A's kick (4 m/s along +x at 0.5 s).
    fn starts(robots: impl Fn() -> Vec<crate::world::RobotState>) -> Vec<KickStart> {
        let mut detector = KickDetector::default();
        let config = EventConfig::default();
        let mut found = Vec::new();
        let mut t = 0.0;
        while t <= 1.0 {
            let f = frame(t, kicked_ball(t), robots(), true);
            let ball = f.ball.unwrap();
            found.extend(detector.push(&f, &ball, &config));
            t += DT;
        }
        found
    }

    #[test]
    fn a_kick_is_found_once_with_its_kicker_time_and_speed() {
        let found = starts(|| vec![robot(A, 0.0, 0.0, 0.0)]);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kicker, A);
        assert!((found[0].at.t_s - 0.5).abs() < DT, "{}", found[0].at.t_s);
        assert!((found[0].vel.norm() - 4.0).abs() < 1e-9);
    }

    #[test]
    fn a_robot_facing_away_is_no_kicker() {
        // B stands where A stood but faces −x: the ball leaves its back.
        let found = starts(|| vec![robot(B, 0.0, 0.0, std::f64::consts::PI)]);
        assert!(found.is_empty(), "{found:?}");
    }
}
