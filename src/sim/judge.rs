//! The episode judge of the paper's *passing with marking* (§4.2), on [`Frame`]s only, so it
//! judges this simulator's true state and an external simulator's vision alike.
//!
//! - **Steal**: T has the ball within a robot radius plus a ball radius for at least 1 s
//!   (the paper's definition, which ends stalemates), or the ball is out of the field.
//! - **Success**: the ball reaches ρ₂ (within a robot radius plus a ball radius of its centre).
//! - **Timeout**: neither within the episode's time limit (a failure, not a steal).
//!
//! "Within" allows [`CONTACT_MARGIN_M`] beyond touching, for measurement noise and the
//! dribbler's capture zone.

use serde::Serialize;

use super::scenario::{RHO2, TAKER};
use crate::world::{Frame, RobotKey};

/// How long T must hold the ball for a steal (s): the paper's 1 s.
pub const STEAL_HOLD_S: f64 = 1.0;
/// Episode time limit (s). 10: the time a team has to play the ball after a free kick in
/// Division B by the rules (the paper gives none); a pass that has not happened by then
/// has failed.
pub const EPISODE_LIMIT_S: f64 = 10.0;
/// Margin (m) beyond touching that still counts as "within r_robot + r_ball". 0.01: the
/// dribbler's capture zone reaches 10 mm beyond the bar, and vision noise is ~1 mm.
pub const CONTACT_MARGIN_M: f64 = 0.01;

/// How an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// The pass reached ρ₂.
    Success,
    /// T held the ball for the steal time.
    Stolen,
    /// The ball left the field.
    BallOut,
    /// Nothing decided within the time limit.
    Timeout,
}

impl Outcome {
    pub const ALL: [Outcome; 4] = [
        Outcome::Success,
        Outcome::Stolen,
        Outcome::BallOut,
        Outcome::Timeout,
    ];

    /// The name as serialised.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Stolen => "stolen",
            Outcome::BallOut => "ball-out",
            Outcome::Timeout => "timeout",
        }
    }

    /// Whether this counts as a steal in the paper's sense (T's hold or the ball out).
    pub fn is_steal(self) -> bool {
        matches!(self, Outcome::Stolen | Outcome::BallOut)
    }
}

/// Judges one episode from its frames.
#[derive(Clone, Debug)]
pub struct Judge {
    start_s: Option<f64>,
    taker_since_s: Option<f64>,
}

impl Default for Judge {
    fn default() -> Self {
        Self::new()
    }
}

impl Judge {
    pub fn new() -> Self {
        Judge {
            start_s: None,
            taker_since_s: None,
        }
    }

    /// Looks at the next frame; `Some` once the episode is decided.
    pub fn observe(&mut self, frame: &Frame) -> Option<Outcome> {
        let start = *self.start_s.get_or_insert(frame.t_s);
        let g = &frame.geometry;
        let reach = g.max_robot_radius_m + g.ball_radius_m + CONTACT_MARGIN_M;
        if let Some(ball) = &frame.ball {
            let near = |key: RobotKey| {
                frame
                    .robot(key)
                    .is_some_and(|r| (r.pos - ball.pos).norm() <= reach)
            };
            if near(RHO2) {
                return Some(Outcome::Success);
            }
            // Out once the whole ball has crossed a touch line or goal line (the rules).
            let out_x = ball.pos.x.abs() > 0.5 * g.field_length_m + g.ball_radius_m;
            let out_y = ball.pos.y.abs() > 0.5 * g.field_width_m + g.ball_radius_m;
            if out_x || out_y {
                return Some(Outcome::BallOut);
            }
            if near(TAKER) {
                let since = *self.taker_since_s.get_or_insert(frame.t_s);
                if frame.t_s - since >= STEAL_HOLD_S {
                    return Some(Outcome::Stolen);
                }
            } else {
                self.taker_since_s = None;
            }
        }
        (frame.t_s - start >= EPISODE_LIMIT_S).then_some(Outcome::Timeout)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::scenes;
    use crate::world::{Division, Team};

    /// The events' test frame (robots at rest facing +x, the ball at rest) on the experiments'
    /// Division B field.
    fn frame(t: f64, ball: (f64, f64), robots: &[(RobotKey, f64, f64)]) -> Frame {
        let robots = robots
            .iter()
            .map(|&(key, x, y)| scenes::robot(key, x, y, 0.0))
            .collect();
        let mut frame = scenes::frame(t, (ball.0, ball.1, 0.0, 0.0), robots, true);
        frame.geometry = Division::B.geometry();
        frame
    }

    const RHO: RobotKey = RobotKey {
        team: Team::Blue,
        id: 0,
    };

    #[test]
    fn a_steal_needs_a_full_second_of_the_taker_at_the_ball() {
        let mut judge = Judge::new();
        // T's centre 0.12 m from the ball: within 0.09 + 0.0215 + 0.01 = 0.1215.
        for k in 0..60 {
            let t = k as f64 / 60.0;
            let f = frame(t, (0.0, 0.0), &[(TAKER, 0.12, 0.0), (RHO, -0.1, 0.0)]);
            assert_eq!(judge.observe(&f), None, "at {t}");
        }
        let f = frame(1.0, (0.0, 0.0), &[(TAKER, 0.12, 0.0)]);
        assert_eq!(judge.observe(&f), Some(Outcome::Stolen));
    }

    #[test]
    fn the_hold_restarts_when_the_taker_lets_go() {
        let mut judge = Judge::new();
        assert_eq!(
            judge.observe(&frame(0.0, (0.0, 0.0), &[(TAKER, 0.12, 0.0)])),
            None
        );
        assert_eq!(
            judge.observe(&frame(0.5, (0.0, 0.0), &[(TAKER, 0.13, 0.0)])),
            None
        );
        assert_eq!(
            judge.observe(&frame(0.6, (0.0, 0.0), &[(TAKER, 0.12, 0.0)])),
            None
        );
        assert_eq!(
            judge.observe(&frame(1.55, (0.0, 0.0), &[(TAKER, 0.12, 0.0)])),
            None
        );
        assert_eq!(
            judge.observe(&frame(1.6, (0.0, 0.0), &[(TAKER, 0.12, 0.0)])),
            Some(Outcome::Stolen)
        );
    }

    #[test]
    fn the_ball_reaching_the_receiver_is_a_success_and_leaving_the_field_a_steal() {
        let mut judge = Judge::new();
        let f = frame(0.0, (2.0, 0.1), &[(RHO2, 2.0, 0.0)]);
        assert_eq!(judge.observe(&f), Some(Outcome::Success));
        // Division B: the touch line is at y = 3; out once the ball is 3.0215 m out.
        let mut judge = Judge::new();
        assert_eq!(judge.observe(&frame(0.0, (0.0, 3.02), &[])), None);
        assert_eq!(
            judge.observe(&frame(0.1, (0.0, 3.022), &[])),
            Some(Outcome::BallOut)
        );
        assert!(Outcome::BallOut.is_steal() && !Outcome::Timeout.is_steal());
    }

    #[test]
    fn nothing_decided_in_the_limit_is_a_timeout() {
        let mut judge = Judge::new();
        assert_eq!(judge.observe(&frame(3.0, (0.0, 0.0), &[])), None);
        assert_eq!(
            judge.observe(&frame(3.0 + EPISODE_LIMIT_S, (0.0, 0.0), &[])),
            Some(Outcome::Timeout)
        );
    }
}
