//! The executed-maneuver classifier: from the possessor's and the ball's kinematics over a
//! possession, the maneuver that ended it: the one that delivered the kick, or was running
//! when the ball was lost (the paper credits a pass to the skill that made it, §4.1).
//!
//! A possession is cut into **phases**: stretches in which the robot holds the ball (gained
//! at the events' gain margin, kept within their keep margin, as the possession detector
//! holds it) and stretches in which it does not. A loss shorter than `dribble_break_max_s`
//! does not end a dribble. Features of each phase (net ranges, never sums of frame-to-frame
//! changes, so vision noise does not accumulate):
//! - **orbit** (off the ball): while the ball is slow and within `orbit_radius_m`, the range
//!   of the robot's bearing around it (unwrapped);
//! - **standoff** (off the ball, after having held it in the possession): how long it stood
//!   off the slow ball within `orbit_radius_m`, neither driving at it nor away from it (it
//!   released the ball to circle or wait beside it);
//! - **carry** (holding): the largest forward progress along the phase's final heading;
//! - **turn** (holding): the range of its heading (unwrapped);
//! - **held** (holding): how long, not counting a pull-back (driving backwards with the ball,
//!   as a robot does right after a steal).
//!
//! A phase's maneuver, in order: orbit ≥ `orbit_min_rad` or standoff ≥ `standoff_min_s` →
//! A-D; carry ≥ `carry_min_m` → D-M; turn ≥ `turn_min_rad` or held ≥ `kick_max_hold_s` →
//! D-R; else none (an approach, a touch, a strike). A-D, D-M, and a D-R that both turned and
//! lasted show clearly; a D-R that only turned or only lasted shows weakly. The possession's
//! maneuver is that of the last phase that showed one clearly, else of the last that showed
//! one weakly, else K (kicked at once).

use std::f64::consts::{PI, TAU};

use super::config::LabelConfig;
use super::row::Skill;
use crate::events::EventConfig;
use crate::events::contact::contacts;
use crate::world::{Frame, RobotKey};
use nalgebra::Vector2;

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

/// The features of one phase: a stretch in which the robot held the ball (a dribble), or one in
/// which it did not.
#[derive(Default)]
struct Phase {
    holding: bool,
    orbit: AngleRange,
    orbit_best: f64,
    standoff_s: f64,
    turn: AngleRange,
    turn_best: f64,
    held: Vec<Vector2<f64>>,
    held_s: f64,
    final_heading: Option<f64>,
}

impl Phase {
    fn new(holding: bool) -> Phase {
        Phase {
            holding,
            ..Phase::default()
        }
    }

    fn features(&self) -> ManeuverFeatures {
        let carry_m = self.final_heading.map_or(0.0, |theta| {
            let h = Vector2::new(theta.cos(), theta.sin());
            let mut lowest = f64::INFINITY;
            let mut best = 0.0f64;
            for p in &self.held {
                let along = p.dot(&h);
                lowest = lowest.min(along);
                best = best.max(along - lowest);
            }
            best
        });
        ManeuverFeatures {
            orbit_rad: self.orbit_best,
            carry_m,
            turn_rad: self.turn_best,
            held_s: self.held_s,
            standoff_s: self.standoff_s,
        }
    }
}

/// The maneuver a phase with `features` shows, if any, and whether it shows it clearly.
/// Circling or standing off the ball (A-D), carrying it (D-M) and a dribble of
/// `kick_max_hold_s` or more that turned (D-R) do. A hold that only turned briefly (a quick
/// D-R, or a strike turning to aim) or only lasted (holding the ball still) shows D-R weakly:
/// it decides only when no phase shows a maneuver clearly. A plain approach or touch shows
/// nothing.
fn signature(features: &ManeuverFeatures, config: &LabelConfig) -> Option<(Skill, bool)> {
    match classify(features, config) {
        Skill::Kick => None,
        Skill::DribblingRotate => Some((
            Skill::DribblingRotate,
            features.held_s >= config.kick_max_hold_s && features.turn_rad >= config.turn_min_rad,
        )),
        skill => Some((skill, true)),
    }
}

/// Measures the features of `robot`'s possession over `frames` (in time order): those of the
/// *last* phase that shows a maneuver (module documentation), all zero when none does.
pub fn features(
    robot: RobotKey,
    frames: &[&Frame],
    events: &EventConfig,
    config: &LabelConfig,
) -> ManeuverFeatures {
    let mut phase = Phase::new(false);
    // A dribble interrupted for less than `dribble_break_max_s`, and the stretch off the
    // ball meanwhile: the dribble goes on when the robot has the ball again in time.
    let mut paused: Option<(Phase, f64)> = None;
    // The features of the last phase that showed a maneuver clearly, and weakly.
    let mut last_shown: [Option<ManeuverFeatures>; 2] = [None, None];
    let mut has_held = false;
    let mut last_t: Option<f64> = None;
    let close = |phase: &Phase, last_shown: &mut [Option<ManeuverFeatures>; 2]| {
        let features = phase.features();
        if let Some((_, clear)) = signature(&features, config) {
            last_shown[usize::from(!clear)] = Some(features);
        }
    };
    for frame in frames {
        let (Some(state), Some(ball)) = (frame.robot(robot), frame.ball) else {
            phase.orbit.gap();
            phase.turn.gap();
            continue;
        };
        let contact = contacts(
            std::slice::from_ref(state),
            ball.pos,
            None,
            &frame.geometry,
            events,
        );
        // Held as the possession detector holds: gained at the gain margin, kept within the
        // keep margin. A robot circling the ball 20 mm off its front (A-D's orbit) is inside
        // the keep margin but never gained the ball: it does not hold it.
        let holds = contact.first().is_some_and(|c| {
            if phase.holding {
                c.holds_to_keep
            } else {
                c.holds_to_gain
            }
        });
        let dt = last_t.map_or(0.0, |t| (frame.t_s - t).clamp(0.0, 0.1));
        last_t = Some(frame.t_s);
        if holds != phase.holding {
            if holds {
                match paused.take() {
                    // Back on the ball within the break: the dribble goes on.
                    Some((dribble, since)) if frame.t_s - since <= config.dribble_break_max_s => {
                        phase = dribble;
                        phase.turn.gap();
                    }
                    earlier => {
                        if let Some((dribble, _)) = earlier {
                            close(&dribble, &mut last_shown);
                        }
                        close(&phase, &mut last_shown);
                        phase = Phase::new(true);
                    }
                }
            } else {
                let dribble = std::mem::replace(&mut phase, Phase::new(false));
                paused = Some((dribble, frame.t_s));
            }
        }
        if let Some((dribble, since)) = &paused
            && frame.t_s - since > config.dribble_break_max_s
        {
            close(dribble, &mut last_shown);
            paused = None;
        }
        if holds {
            has_held = true;
            // Pulling the ball back (after a steal) is not dribbling toward a target.
            let heading = Vector2::new(state.theta_rad.cos(), state.theta_rad.sin());
            if state.vel.dot(&heading) >= -config.standoff_radial_speed_mps {
                phase.held_s += dt;
            }
            phase.held.push(state.pos);
            phase.turn.push(state.theta_rad);
            phase.final_heading = Some(state.theta_rad);
            phase.turn_best = phase.turn_best.max(phase.turn.range());
        } else {
            let rel = state.pos - ball.pos;
            if rel.norm() <= config.orbit_radius_m && ball.vel.norm() <= config.orbit_ball_speed_mps
            {
                phase.orbit.push(rel.y.atan2(rel.x));
                let radial_speed = (state.vel - ball.vel).dot(&rel) / rel.norm().max(1e-9);
                if has_held && radial_speed.abs() <= config.standoff_radial_speed_mps {
                    phase.standoff_s += dt;
                }
            } else {
                phase.orbit.gap();
            }
            phase.orbit_best = phase.orbit_best.max(phase.orbit.range());
        }
    }
    // A break still open at the end: the dribble before it, then the stretch after it.
    if let Some((dribble, _)) = &paused {
        close(dribble, &mut last_shown);
    }
    close(&phase, &mut last_shown);
    let [clear, weak] = last_shown;
    clear.or(weak).unwrap_or_default()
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
    use std::f64::consts::FRAC_PI_2;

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
        // A 0.25 rad turn with the ball is beyond the 0.2 rad a kicker aims within: D-R; a
        // 0.15 rad one is aiming, a K.
        assert_eq!(
            classify(&f(0.1, 0.2, 0.25, 0.2, 0.0), &config),
            Skill::DribblingRotate
        );
        assert_eq!(classify(&f(0.1, 0.2, 0.15, 0.2, 0.0), &config), Skill::Kick);
    }

    use crate::events::scenes::{A, DT, frame, robot};
    use crate::world::Frame;

    /// The held ball's centre: touching the front of a Div A robot at (x, y) facing `theta`.
    const HOLD_M: f64 = 0.09 + 0.0215;

    /// The robot at `(x, y, theta)` and the ball at `ball`, at rest.
    fn at(t: f64, x: f64, y: f64, theta: f64, ball: (f64, f64)) -> Frame {
        frame(
            t,
            (ball.0, ball.1, 0.0, 0.0),
            vec![robot(A, x, y, theta)],
            true,
        )
    }

    /// The robot holding the ball at `(x, y)` facing `theta`.
    fn holding(t: f64, x: f64, y: f64, theta: f64) -> Frame {
        let ball = (x + HOLD_M * theta.cos(), y + HOLD_M * theta.sin());
        at(t, x, y, theta, ball)
    }

    /// The robot `radius_m` from a ball at the origin, at bearing `bearing`, facing the ball.
    fn circling(t: f64, radius_m: f64, bearing: f64) -> Frame {
        let (x, y) = (radius_m * bearing.cos(), radius_m * bearing.sin());
        at(t, x, y, bearing + PI, (0.0, 0.0))
    }

    /// `n` frames from `t0` at 60 Hz, `make(t, fraction done)`.
    fn stretch(t0: f64, n: usize, make: impl Fn(f64, f64) -> Frame) -> Vec<Frame> {
        (0..n)
            .map(|i| make(t0 + i as f64 * DT, i as f64 / (n - 1).max(1) as f64))
            .collect()
    }

    fn maneuver_of(frames: &[Frame]) -> Skill {
        let config = LabelConfig::default();
        let refs: Vec<&Frame> = frames.iter().collect();
        classify(
            &features(A, &refs, &EventConfig::default(), &config),
            &config,
        )
    }

    #[test]
    fn an_orbit_then_a_strike_is_a_d() {
        // A quarter circle 0.2 m around the ball in 1 s, then 0.1 s on the ball: the strike
        // shows no maneuver, the orbit does.
        let mut frames = stretch(0.0, 60, |t, f| circling(t, 0.2, PI - f * FRAC_PI_2));
        frames.extend(stretch(1.0, 6, |t, _| holding(t, -HOLD_M, 0.0, 0.0)));
        assert_eq!(maneuver_of(&frames), Skill::AlignNonDribbling);
    }

    #[test]
    fn a_dribble_that_turned_after_an_orbit_is_d_r() {
        // The orbit, then the ball taken and turned with by 1 rad in 0.6 s: the dribble came
        // last and ended the possession.
        let mut frames = stretch(0.0, 60, |t, f| circling(t, 0.2, PI - f * FRAC_PI_2));
        frames.extend(stretch(1.0, 36, |t, f| holding(t, -HOLD_M, 0.0, f)));
        assert_eq!(maneuver_of(&frames), Skill::DribblingRotate);
    }

    #[test]
    fn circling_inside_the_keep_margin_never_holds_the_ball() {
        // 20 mm off the ball (inside the 30 mm keep margin, outside the 5 mm gain margin)
        // facing it, half way round: the robot never gained the ball, so it circled (A-D), it
        // did not turn with it (D-R).
        let frames = stretch(0.0, 60, |t, f| {
            circling(t, HOLD_M + 0.02, PI - f * FRAC_PI_2)
        });
        assert_eq!(maneuver_of(&frames), Skill::AlignNonDribbling);
    }

    #[test]
    fn a_short_loss_does_not_split_a_dribble() {
        // Carried 0.2 m, the ball pushed 40 mm off the dribbler (still rolling at 0.5 m/s, so
        // no stand-off) for `gap` frames, carried 0.2 m more.
        let carried = |gap: usize| {
            let mut frames = stretch(0.0, 30, |t, f| holding(t, 0.2 * f, 0.0, 0.0));
            frames.extend(stretch(0.5, gap, |t, _| {
                let ball = (0.2 + HOLD_M + 0.04, 0.0, 0.5, 0.0);
                frame(t, ball, vec![robot(A, 0.2, 0.0, 0.0)], true)
            }));
            let t1 = 0.5 + gap as f64 * DT;
            frames.extend(stretch(t1, 30, |t, f| holding(t, 0.2 + 0.2 * f, 0.0, 0.0)));
            maneuver_of(&frames)
        };
        // 3 frames (50 ms) is within the 0.1 s break: one carry of 0.4 m.
        assert_eq!(carried(3), Skill::DribblingMove);
        // 12 frames (0.2 s): two dribbles of 0.2 m, each held 0.5 s without turning: D-R,
        // shown weakly.
        assert_eq!(carried(12), Skill::DribblingRotate);
    }

    #[test]
    fn holding_still_after_standing_off_is_a_d() {
        // Received (0.1 s on the dribbler), released and stood 0.1 m off the ball for 0.4 s,
        // then 0.75 s on it again without turning before the kick: the stand-off shows A-D
        // clearly, the still hold only weakly.
        let mut frames = stretch(0.0, 6, |t, _| holding(t, -HOLD_M, 0.0, 0.0));
        frames.extend(stretch(0.1, 24, |t, _| {
            at(t, -HOLD_M - 0.1, 0.0, 0.0, (0.0, 0.0))
        }));
        frames.extend(stretch(0.5, 45, |t, _| holding(t, -HOLD_M, 0.0, 0.0)));
        assert_eq!(maneuver_of(&frames), Skill::AlignNonDribbling);
        // The same hold alone is a D-R (held longer than a kick at once).
        let alone = stretch(0.0, 45, |t, _| holding(t, -HOLD_M, 0.0, 0.0));
        assert_eq!(maneuver_of(&alone), Skill::DribblingRotate);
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
