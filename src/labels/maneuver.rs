//! The executed-maneuver classifier: from the possessor's and the ball's kinematics over a
//! possession, what the robot did before it kicked or lost the ball.
//!
//! Features (all net ranges, never sums of frame-to-frame changes, so vision noise does not
//! accumulate):
//! - **orbit**: while the robot does *not* hold the ball, the ball is slow and within
//!   `orbit_radius_m`, the range of the robot's bearing around the ball (unwrapped);
//! - **carry**: while it holds the ball, the largest forward progress of the robot along its
//!   final heading (the direction it kicks in);
//! - **turn**: while it holds the ball, the range of its heading (unwrapped);
//! - **held**: how long it held the ball, not counting a pull-back (driving backwards with it,
//!   as a robot does right after a steal);
//! - **standoff**: how long, after having held the ball, it stood off the slow ball (not holding
//!   it, within `orbit_radius_m`, neither driving at it nor away from it: it released the ball
//!   to circle or wait beside it).
//!
//! Rules, in order: orbit ≥ `orbit_min_rad` or standoff ≥ `standoff_min_s` → A-D (kept the ball
//! without touching it); carry ≥ `carry_min_m` → D-M (drove with the ball); turn ≥
//! `turn_min_rad` or held ≥ `kick_max_hold_s` → D-R (dribbled, turning to the target);
//! otherwise K (kicked at once).

use std::f64::consts::{PI, TAU};

use super::config::LabelConfig;
use super::row::Skill;
use crate::events::EventConfig;
use crate::events::contact::contacts;
use crate::world::{Frame, RobotKey};

/// What the classifier measured over one possession.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ManeuverFeatures {
    /// Range of the bearing around the resting ball while not holding it (rad).
    pub orbit_rad: f64,
    /// Largest forward progress along the final heading while holding (m).
    pub carry_m: f64,
    /// Range of the heading while holding (rad).
    pub turn_rad: f64,
    /// Time the robot held the ball, not counting time spent pulling it back (s).
    pub held_s: f64,
    /// Time the robot stood off the slow ball after having held it: not holding it, within
    /// `orbit_radius_m`, not driving at or away from it (s).
    pub standoff_s: f64,
}

/// Tracks the range of an angle that is unwrapped as it goes.
#[derive(Default)]
struct AngleRange {
    last: Option<f64>,
    unwrapped: f64,
    min: f64,
    max: f64,
}

impl AngleRange {
    fn push(&mut self, angle: f64) {
        match self.last {
            None => {
                self.unwrapped = angle;
                self.min = angle;
                self.max = angle;
            }
            Some(last) => {
                let step = (angle - last + PI).rem_euclid(TAU) - PI;
                self.unwrapped += step;
                self.min = self.min.min(self.unwrapped);
                self.max = self.max.max(self.unwrapped);
            }
        }
        self.last = Some(angle);
    }

    /// Breaks the run: the next angle starts a new unwrapping, the range is kept.
    fn gap(&mut self) {
        self.last = None;
    }

    fn range(&self) -> f64 {
        self.max - self.min
    }
}

/// Measures the features of `robot`'s possession over `frames` (in time order).
pub fn features(
    robot: RobotKey,
    frames: &[&Frame],
    events: &EventConfig,
    config: &LabelConfig,
) -> ManeuverFeatures {
    let mut orbit = AngleRange::default();
    let mut turn = AngleRange::default();
    let mut held: Vec<nalgebra::Vector2<f64>> = Vec::new();
    let mut held_s = 0.0;
    let mut final_heading = None;
    let mut last_t: Option<f64> = None;
    let mut orbit_best = 0.0f64;
    let mut standoff_s = 0.0;
    let mut has_held = false;
    let mut turn_best = 0.0f64;
    for frame in frames {
        let (Some(state), Some(ball)) = (frame.robot(robot), frame.ball) else {
            continue;
        };
        final_heading = Some(state.theta_rad);
        let holds = contacts(
            std::slice::from_ref(state),
            ball.pos,
            None,
            &frame.geometry,
            events,
        )
        .first()
        .is_some_and(|c| c.holds_to_keep);
        let dt = last_t.map_or(0.0, |t| (frame.t_s - t).clamp(0.0, 0.1));
        last_t = Some(frame.t_s);
        if holds {
            has_held = true;
            // Pulling the ball back (after a steal) is not dribbling toward a target.
            let heading = nalgebra::Vector2::new(state.theta_rad.cos(), state.theta_rad.sin());
            if state.vel.dot(&heading) >= -config.standoff_radial_speed_mps {
                held_s += dt;
            }
            held.push(state.pos);
            turn.push(state.theta_rad);
            orbit.gap();
        } else {
            turn.gap();
            let rel = state.pos - ball.pos;
            if rel.norm() <= config.orbit_radius_m && ball.vel.norm() <= config.orbit_ball_speed_mps
            {
                orbit.push(rel.y.atan2(rel.x));
                let radial_speed = (state.vel - ball.vel).dot(&rel) / rel.norm().max(1e-9);
                if has_held && radial_speed.abs() <= config.standoff_radial_speed_mps {
                    standoff_s += dt;
                }
            } else {
                orbit.gap();
            }
        }
        orbit_best = orbit_best.max(orbit.range());
        turn_best = turn_best.max(turn.range());
    }
    let carry_m = final_heading.map_or(0.0, |theta| {
        let h = nalgebra::Vector2::new(theta.cos(), theta.sin());
        let mut lowest = f64::INFINITY;
        let mut best = 0.0f64;
        for p in &held {
            let along = p.dot(&h);
            lowest = lowest.min(along);
            best = best.max(along - lowest);
        }
        best
    });
    ManeuverFeatures {
        orbit_rad: orbit_best,
        carry_m,
        turn_rad: turn_best,
        held_s,
        standoff_s,
    }
}

/// The maneuver the features describe (rules in the module documentation).
pub fn classify(features: &ManeuverFeatures, config: &LabelConfig) -> Skill {
    if features.orbit_rad >= config.orbit_min_rad || features.standoff_s >= config.standoff_min_s {
        Skill::AlignNonDribbling
    } else if features.carry_m >= config.carry_min_m {
        Skill::DribblingMove
    } else if features.turn_rad >= config.turn_min_rad || features.held_s >= config.kick_max_hold_s
    {
        Skill::DribblingRotate
    } else {
        Skill::Kick
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_in_order() {
        let config = LabelConfig::default();
        let f = |orbit_rad, carry_m, turn_rad, held_s, standoff_s| ManeuverFeatures {
            orbit_rad,
            carry_m,
            turn_rad,
            held_s,
            standoff_s,
        };
        assert_eq!(
            classify(&f(0.5, 0.5, 0.5, 0.5, 0.0), &config),
            Skill::AlignNonDribbling
        );
        assert_eq!(
            classify(&f(0.1, 0.5, 0.5, 0.5, 0.2), &config),
            Skill::AlignNonDribbling
        );
        assert_eq!(
            classify(&f(0.1, 0.5, 0.5, 0.5, 0.05), &config),
            Skill::DribblingMove
        );
        assert_eq!(
            classify(&f(0.1, 0.2, 0.5, 0.1, 0.0), &config),
            Skill::DribblingRotate
        );
        assert_eq!(
            classify(&f(0.1, 0.2, 0.2, 0.5, 0.0), &config),
            Skill::DribblingRotate
        );
        assert_eq!(classify(&f(0.1, 0.2, 0.2, 0.2, 0.0), &config), Skill::Kick);
    }

    #[test]
    fn angle_ranges_unwrap_across_pi() {
        let mut range = AngleRange::default();
        for a in [3.0, 3.1, -3.1, -3.0] {
            range.push(a);
        }
        assert!((range.range() - (TAU - 6.0)).abs() < 1e-9);
    }
}
