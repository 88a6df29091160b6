//! Ball–ground friction: the league's straight two-phase model applied as a velocity decrement
//! each physics step (the engine's own friction is off for the ball). A free ball slides at
//! `acc_slide` until its speed falls to `k_switch` × its launch speed, then rolls at
//! `acc_roll`, and stops below the rest speed. A kick, or any contact that speeds a free ball
//! up, starts a new launch. A ball held on a dribbler rolls with the robot (the bar spins it,
//! so its surface does not slide on the carpet): it feels rolling friction only, and leaves
//! the bar rolling.
//!
//! The switch from sliding to rolling is placed exactly within the step it falls in: a step of
//! 1/240 s at 3.9 m/s² overshoots the switch speed by up to 0.016 m/s, which costs
//! v · Δv / acc_roll ≈ 64 mm of rolling distance from 1.38 m/s (the error the first version of
//! this model had).

use nalgebra::Vector2;

use super::params::BallParams;

/// Speed gain (m/s) within one step above which a contact counts as a new launch (the ball
/// slides again). 0.05: well above one step's friction decrement (3.9 m/s² · 1/240 s ≈ 0.016).
const RELAUNCH_GAIN_MPS: f64 = 0.05;

/// The ball's friction phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallFriction {
    /// Speed (m/s) below which the ball rolls: `k_switch` × the launch speed while it slides
    /// after a launch, infinite once it rolls.
    switch_speed_mps: f64,
    /// Speed after the previous friction update (m/s).
    last_speed_mps: f64,
}

impl BallFriction {
    /// A ball launched (kicked, teleported) at `speed_mps`.
    pub fn launched(params: &BallParams, speed_mps: f64) -> Self {
        BallFriction {
            switch_speed_mps: params.model.k_switch * speed_mps,
            last_speed_mps: speed_mps,
        }
    }

    /// Whether the ball is in the sliding phase at `speed_mps`.
    pub fn sliding(&self, speed_mps: f64) -> bool {
        speed_mps > self.switch_speed_mps
    }

    /// The velocity after `dt` of ground friction, from the velocity the engine produced;
    /// `held` when a dribbler gripped the ball during the step.
    pub fn apply(
        &mut self,
        params: &BallParams,
        vel: Vector2<f64>,
        dt: f64,
        held: bool,
    ) -> Vector2<f64> {
        let speed = vel.norm();
        if held {
            self.switch_speed_mps = f64::INFINITY;
        } else if speed > self.last_speed_mps + RELAUNCH_GAIN_MPS {
            self.switch_speed_mps = params.model.k_switch * speed;
        }
        let model = &params.model;
        let new_speed = if self.sliding(speed) {
            let to_switch_s = (speed - self.switch_speed_mps) / model.acc_slide_mps2;
            if to_switch_s >= dt {
                speed - model.acc_slide_mps2 * dt
            } else {
                self.switch_speed_mps - model.acc_roll_mps2 * (dt - to_switch_s)
            }
        } else {
            speed - model.acc_roll_mps2 * dt
        };
        let out = if new_speed <= params.rest_speed_mps {
            Vector2::zeros()
        } else {
            vel * (new_speed / speed)
        };
        self.last_speed_mps = out.norm();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates the model from `v0` until the ball stops; returns (distance, time).
    fn roll_out(v0: f64, dt: f64) -> (f64, f64) {
        let params = BallParams::default();
        let mut friction = BallFriction::launched(&params, v0);
        let mut vel = Vector2::new(v0, 0.0);
        let (mut x, mut t) = (0.0, 0.0);
        while vel.x > 0.0 {
            let next = friction.apply(&params, vel, dt, false);
            x += 0.5 * (vel.x + next.x) * dt;
            t += dt;
            vel = next;
        }
        (x, t)
    }

    #[test]
    fn a_kicked_ball_slides_then_rolls_as_the_two_phase_model_says() {
        // By hand, v0 = 4 m/s, ER-Force model (slide 3.9, roll 0.35, k 0.69): sliding to
        // 2.76 m/s takes 1.24/3.9 = 0.3179 s over (16 − 7.6176)/7.8 = 1.0747 m; rolling to rest
        // takes 2.76/0.35 = 7.886 s over 7.6176/0.7 = 10.882 m, less the last 0.01 m/s the
        // rest threshold cuts (0.0286 s, 0.1 mm). Total 11.957 m, 8.175 s.
        let (x, t) = roll_out(4.0, 1e-4);
        assert!((x - 11.957).abs() < 0.005, "distance {x}");
        assert!((t - 8.175).abs() < 0.005, "time {t}");
    }

    #[test]
    fn a_push_that_speeds_the_ball_up_starts_a_new_slide() {
        let params = BallParams::default();
        let mut friction = BallFriction::launched(&params, 0.0);
        let dt = 1.0 / 240.0;
        let out = friction.apply(&params, Vector2::new(2.0, 0.0), dt, false);
        assert!((out.x - (2.0 - 3.9 * dt)).abs() < 1e-12, "slides: {out:?}");
        assert!(friction.sliding(out.x));
    }

    #[test]
    fn a_slow_ball_comes_to_rest() {
        let params = BallParams::default();
        let mut friction = BallFriction::launched(&params, 0.005);
        let out = friction.apply(&params, Vector2::new(0.005, 0.0), 1.0 / 240.0, false);
        assert_eq!(out, Vector2::zeros());
    }

    #[test]
    fn the_switch_to_rolling_falls_inside_the_step() {
        // From 1.3900 m/s with switch speed 1.38 (launch 2 m/s): 0.01 / 3.9 = 2.564 ms of
        // sliding, then 1/240 − 2.564 ms = 1.603 ms of rolling at 0.35 m/s².
        let params = BallParams::default();
        let mut friction = BallFriction::launched(&params, 2.0);
        let dt = 1.0 / 240.0;
        let out = friction.apply(&params, Vector2::new(1.39, 0.0), dt, false);
        let expected = 1.38 - 0.35 * (dt - 0.01 / 3.9);
        assert!((out.x - expected).abs() < 1e-12, "{out:?} vs {expected}");
    }

    #[test]
    fn a_held_ball_rolls_and_leaves_the_bar_rolling() {
        // Carried at 1 m/s and sped up by the dribbler: rolling friction only, no new slide.
        let params = BallParams::default();
        let mut friction = BallFriction::launched(&params, 0.0);
        let dt = 1.0 / 240.0;
        let out = friction.apply(&params, Vector2::new(1.0, 0.0), dt, true);
        assert!((out.x - (1.0 - 0.35 * dt)).abs() < 1e-12, "{out:?}");
        let free = friction.apply(&params, out, dt, false);
        assert!((free.x - (out.x - 0.35 * dt)).abs() < 1e-12, "{free:?}");
    }
}
