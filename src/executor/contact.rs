//! Whether the robot has the ball, tick by tick: the robot's own `dribbler_ball_contact`
//! feedback where it gives one, else the paper's vision test (Algorithm 2), with the loss
//! debounced and the distance the ball was carried since it was taken (for the rules' 1 m
//! excessive-dribbling limit).

use nalgebra::Vector2;

use super::params::DribbleParams;
use super::robot::{BallOnDribbler, RobotSpec};

/// What this tick says about contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sensed {
    /// The robot's own `dribbler_ball_contact`.
    Feedback(bool),
    /// Where vision sees the ball relative to the robot.
    Vision(BallOnDribbler),
}

/// The contact state at one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The ball is on the dribbler now, or left it less than the debounce time ago.
    pub held: bool,
    /// Since when (s) the ball has been held; 0 when it is not.
    pub held_for_s: f64,
    /// How far (m) the ball is from where the robot took it; 0 when it is not held.
    pub carried_m: f64,
}

/// Tracks contact between ticks.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactTracker {
    last_contact_s: Option<f64>,
    since_s: Option<f64>,
    origin: Option<Vector2<f64>>,
}

impl ContactTracker {
    /// Takes this tick's contact reading with the ball at `ball`. From vision, a ball is
    /// gained only within `gain_margin_m` of the dribbler, and kept while Algorithm 2's checks
    /// hold (the wider B_close).
    pub fn update(
        &mut self,
        sensed: Sensed,
        ball: Vector2<f64>,
        now_s: f64,
        spec: &RobotSpec,
        params: &DribbleParams,
    ) -> Contact {
        let on_dribbler = match sensed {
            Sensed::Feedback(contact) => contact,
            Sensed::Vision(checks) => {
                let gained = checks.ahead_m <= spec.ball_hold_distance_m() + params.gain_margin_m;
                checks.has_ball() && (gained || self.last_contact_s.is_some())
            }
        };
        if on_dribbler {
            self.last_contact_s = Some(now_s);
        }
        let held = self
            .last_contact_s
            .is_some_and(|t| now_s - t <= params.loss_debounce_s);
        if !held {
            *self = ContactTracker::default();
            return Contact {
                held: false,
                held_for_s: 0.0,
                carried_m: 0.0,
            };
        }
        let since = *self.since_s.get_or_insert(now_s);
        let origin = *self.origin.get_or_insert(ball);
        Contact {
            held: true,
            held_for_s: now_s - since,
            carried_m: (ball - origin).norm(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loss_is_debounced_and_the_carry_restarts_after_it() {
        let (spec, params) = (RobotSpec::default(), DribbleParams::default());
        let mut t = ContactTracker::default();
        let at = |x: f64| Vector2::new(x, 0.0);
        let mut update =
            |on: bool, x: f64, now: f64| t.update(Sensed::Feedback(on), at(x), now, &spec, &params);
        assert!(!update(false, 0.0, 0.0).held);
        let c = update(true, 0.0, 1.0);
        assert!(c.held && c.held_for_s == 0.0 && c.carried_m == 0.0);
        let c = update(true, 0.5, 1.5);
        assert!((c.held_for_s - 0.5).abs() < 1e-12 && (c.carried_m - 0.5).abs() < 1e-12);
        // 0.09 s without contact: still held (debounce 0.1 s).
        let c = update(false, 0.6, 1.59);
        assert!(c.held && (c.carried_m - 0.6).abs() < 1e-12);
        // 0.11 s: lost, and a new contact starts a new carry.
        assert!(!update(false, 0.6, 1.61).held);
        let c = update(true, 0.7, 1.7);
        assert!(c.held && c.carried_m == 0.0 && c.held_for_s == 0.0);
    }

    #[test]
    fn vision_gains_the_ball_at_the_dribbler_and_keeps_it_within_b_close() {
        let (spec, params) = (RobotSpec::default(), DribbleParams::default());
        let seen = |ahead: f64| {
            Sensed::Vision(BallOnDribbler {
                ahead_m: ahead,
                front: true,
                close: ahead < 0.133,
                on_dribbler: true,
            })
        };
        let ball = Vector2::zeros();
        let mut t = ContactTracker::default();
        // 0.125 m ahead passes Algorithm 2's B_close but is 3 cm off the dribbler: not gained.
        assert!(!t.update(seen(0.125), ball, 0.0, &spec, &params).held);
        // 0.1165 m (hold distance 0.0965 + the 0.02 m margin): gained ...
        assert!(t.update(seen(0.1165), ball, 0.1, &spec, &params).held);
        // ... and kept at 0.125 m, lost beyond B_close once the debounce is over.
        assert!(t.update(seen(0.125), ball, 0.2, &spec, &params).held);
        assert!(t.update(seen(0.14), ball, 0.25, &spec, &params).held);
        assert!(!t.update(seen(0.14), ball, 0.31, &spec, &params).held);
    }
}
