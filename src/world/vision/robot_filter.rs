//! The robot filter: per robot, a Kalman filter on position and velocity and one on heading
//! and angular velocity (headings unwrapped through the innovation), both with white
//! acceleration process noise sized from the robots' motion limits.
//!
//! Detections of the same robot by overlapping cameras are independent measurements at their
//! own capture times and are applied in time order, which merges them. A detection far from
//! the prediction (a robot put back on the field, an id swap) restarts the track.
//!
//! The Kalman filter gates and associates; the state reported at a frame is a local quadratic
//! least-squares fit to the detections within ±[`RobotFilterConfig::fit_half_window_s`] of
//! the frame time (a fixed-lag smoother: the frames trail the input by the reorder window
//! anyway, so detections after the frame time are there). It has neither the lag of a causal
//! filter nor its noise; where too few detections surround the frame, the Kalman state is
//! used.

use std::collections::VecDeque;

use nalgebra::{Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use super::kalman::AxisCov;
use crate::world::frame::{RobotKey, RobotState};
use crate::world::units::wrap_angle;

/// Initial velocity standard deviation (m/s) of a new track: the robots' top speed, 3 m/s
/// (fixtures README "Simulation model"; league robots reach 3–3.5 m/s).
pub const INITIAL_SPEED_SIGMA_MPS: f64 = 3.0;
/// Initial angular velocity standard deviation (rad/s) of a new track: turn rate ≤ 10 rad/s.
pub const INITIAL_TURN_SIGMA_RADPS: f64 = 10.0;

/// A local fit needs this many detections, at least one on each side of the frame time.
pub const MIN_FIT_POINTS: usize = 5;
/// A new track is reported only after this many detections: a real robot is seen in nearly
/// every camera frame (60 Hz), a ghost in one frame (once, or twice in a camera overlap).
pub const CONFIRM_DETECTIONS: u32 = 3;
/// An unconfirmed track without a detection for this long (s) is dropped: three camera
/// frames at 60 Hz.
pub const UNCONFIRMED_TIMEOUT_S: f64 = 0.05;
/// A robot is predicted with its velocity for at most this long (s) past its last detection,
/// then held there: without detections its motion is unknown (the tracker path's limit too).
pub const MAX_PREDICTION_S: f64 = 0.1;

/// A local fit: position, velocity and, when every point had one, heading and turn rate.
type LocalFit = (Vector2<f64>, Vector2<f64>, Option<(f64, f64)>);

/// Robot filter settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotFilterConfig {
    /// Standard deviation (m) of one robot position detection. Default 0.003 (the reference
    /// logs' N(0, 3 mm)).
    pub measurement_sigma_m: f64,
    /// Standard deviation (rad) of one orientation detection. Default 0.02 (reference logs).
    pub orientation_sigma_rad: f64,
    /// Process noise: the square root of the spectral density of a white acceleration
    /// (m/s²/√Hz). Default 0.3, tuned on the reference logs (position RMSE 3.4 mm; 0.1 lags,
    /// 1.0 passes more noise) for robots accelerating at up to 3 m/s² (fixtures README
    /// "Simulation model").
    pub accel_noise: f64,
    /// The same for the angular acceleration (rad/s²/√Hz). Default 2.0, tuned on the
    /// reference logs (0.5–8 tried) for robots turning at up to 10 rad/s with up to 40 rad/s².
    pub angular_accel_noise: f64,
    /// A detection this far (m) from the prediction restarts the track. Default 0.5: a robot
    /// covers 0.05 m in one 60 Hz frame at 3 m/s.
    pub reset_distance_m: f64,
    /// A robot without detections for this long (s) leaves the frames; until then it stays
    /// (predicted, `visible = false`) and keeps its track. Default 1.0: robots hidden by
    /// others or by the goal for up to a second keep their identity (issue #12).
    pub timeout_s: f64,
    /// A robot measured within this long (s) before a frame is `visible`. Default 0.05.
    pub visible_within_s: f64,
    /// Half width (s) of the local fit window around each frame. Default 0.1, tuned on the
    /// reference logs (±50 ms: 2.6 mm / 0.012 rad; ±100 ms: 1.8 mm / 0.0085 rad; wider
    /// windows smooth away accelerations). Frames wait this much longer for their detections.
    pub fit_half_window_s: f64,
}

impl Default for RobotFilterConfig {
    fn default() -> Self {
        RobotFilterConfig {
            measurement_sigma_m: 0.003,
            orientation_sigma_rad: 0.02,
            accel_noise: 0.3,
            angular_accel_noise: 2.0,
            reset_distance_m: 0.5,
            timeout_s: 1.0,
            visible_within_s: 0.05,
            fit_half_window_s: 0.1,
        }
    }
}

/// One robot detection in world units and world time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotMeasurement {
    pub t: f64,
    pub pos: Vector2<f64>,
    /// Heading (rad), when the detection has one.
    pub theta_rad: Option<f64>,
}

/// The filter state of one robot.
#[derive(Clone, Debug)]
pub struct RobotTrack {
    t: f64,
    pos: Vector2<f64>,
    vel: Vector2<f64>,
    cov: AxisCov,
    theta: f64,
    omega: f64,
    theta_cov: AxisCov,
    has_theta: bool,
    last_seen: f64,
    first_seen: f64,
    /// Detections taken since the track started.
    detections: u32,
    /// Recent detections: time, position, heading unwrapped to be continuous (NaN if none).
    history: VecDeque<(f64, Vector2<f64>, f64)>,
}

impl RobotTrack {
    /// A new track at the first detection.
    pub fn new(m: &RobotMeasurement, config: &RobotFilterConfig) -> Self {
        RobotTrack {
            t: m.t,
            pos: m.pos,
            vel: Vector2::zeros(),
            cov: AxisCov::diagonal(
                config.measurement_sigma_m.powi(2),
                INITIAL_SPEED_SIGMA_MPS.powi(2),
            ),
            theta: m.theta_rad.unwrap_or(0.0),
            omega: 0.0,
            theta_cov: AxisCov::diagonal(
                config.orientation_sigma_rad.powi(2),
                INITIAL_TURN_SIGMA_RADPS.powi(2),
            ),
            has_theta: m.theta_rad.is_some(),
            last_seen: m.t,
            first_seen: m.t,
            detections: 1,
            history: VecDeque::from([(m.t, m.pos, m.theta_rad.unwrap_or(f64::NAN))]),
        }
    }

    /// The last position estimate (m).
    pub fn pos(&self) -> Vector2<f64> {
        self.pos
    }

    /// Whether the track has gone without detections for longer than the timeout at `t`
    /// ([`UNCONFIRMED_TIMEOUT_S`] while it is not confirmed).
    pub fn timed_out(&self, t: f64, config: &RobotFilterConfig) -> bool {
        let timeout = if self.confirmed() {
            config.timeout_s
        } else {
            UNCONFIRMED_TIMEOUT_S
        };
        t - self.last_seen > timeout
    }

    /// Whether the track has [`CONFIRM_DETECTIONS`] detections: only then is it reported.
    pub fn confirmed(&self) -> bool {
        self.detections >= CONFIRM_DETECTIONS
    }

    /// Time of the last detection.
    pub fn last_seen(&self) -> f64 {
        self.last_seen
    }

    /// Time of the first detection.
    pub fn first_seen(&self) -> f64 {
        self.first_seen
    }

    /// The predicted position at `t` (at most [`MAX_PREDICTION_S`] past the last detection).
    pub fn predicted(&self, t: f64) -> Vector2<f64> {
        self.pos + self.vel * (t - self.t).clamp(0.0, MAX_PREDICTION_S)
    }

    /// Whether a detection belongs to this track: within
    /// [`RobotFilterConfig::reset_distance_m`] of the prediction, before the timeout.
    pub fn accepts(&self, m: &RobotMeasurement, config: &RobotFilterConfig) -> bool {
        !self.timed_out(m.t, config)
            && (m.pos - self.predicted(m.t)).norm() <= config.reset_distance_m
    }

    /// Takes one detection (non-decreasing time). Returns `false` when it restarted the track.
    pub fn update(&mut self, m: &RobotMeasurement, config: &RobotFilterConfig) -> bool {
        let dt = m.t - self.t;
        if self.timed_out(m.t, config) {
            *self = RobotTrack::new(m, config);
            return false;
        }
        let dt = dt.max(0.0);
        let predicted = self.predicted(m.t);
        if (m.pos - predicted).norm() > config.reset_distance_m {
            *self = RobotTrack::new(m, config);
            return false;
        }
        let mut cov = self.cov;
        cov.predict(dt, config.accel_noise.powi(2));
        let gain = cov.gain(config.measurement_sigma_m.powi(2));
        cov.update(gain);
        let innovation = m.pos - predicted;
        self.pos = predicted + innovation * gain.k_pos;
        self.vel += innovation * gain.k_vel;
        self.cov = cov;

        let predicted_theta = self.theta + self.omega * dt;
        let mut theta_cov = self.theta_cov;
        theta_cov.predict(dt, config.angular_accel_noise.powi(2));
        match m.theta_rad {
            Some(theta) if self.has_theta => {
                let gain = theta_cov.gain(config.orientation_sigma_rad.powi(2));
                theta_cov.update(gain);
                let innovation = wrap_angle(theta - predicted_theta);
                self.theta = wrap_angle(predicted_theta + gain.k_pos * innovation);
                self.omega += gain.k_vel * innovation;
            }
            Some(theta) => {
                self.theta = theta;
                self.has_theta = true;
            }
            None => self.theta = wrap_angle(predicted_theta),
        }
        self.theta_cov = theta_cov;
        self.t = m.t;
        self.last_seen = m.t;
        self.detections = self.detections.saturating_add(1);
        let unwrapped = match (m.theta_rad, self.history.back()) {
            (Some(theta), Some(&(_, _, last))) if last.is_finite() => {
                last + wrap_angle(theta - last)
            }
            (Some(theta), _) => theta,
            (None, _) => f64::NAN,
        };
        self.history.push_back((m.t, m.pos, unwrapped));
        true
    }

    /// Forgets detections before `t`.
    pub fn forget_before(&mut self, t: f64) {
        while self.history.front().is_some_and(|p| p.0 < t) {
            self.history.pop_front();
        }
    }

    /// The local quadratic fit at `t`: position, velocity and, when every point has one,
    /// heading and angular velocity.
    fn fit(&self, t: f64, half_window: f64) -> Option<LocalFit> {
        let points = || {
            self.history
                .iter()
                .filter(move |p| (p.0 - t).abs() <= half_window)
        };
        let (mut before, mut after, mut n) = (false, false, 0);
        let mut m = Matrix3::zeros();
        let (mut bx, mut by, mut bt) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        let mut all_theta = true;
        for &(ti, pos, theta) in points() {
            let tau = ti - t;
            before |= tau <= 0.0;
            after |= tau >= 0.0;
            n += 1;
            let basis = Vector3::new(1.0, tau, tau * tau);
            m += basis * basis.transpose();
            bx += basis * pos.x;
            by += basis * pos.y;
            if theta.is_finite() {
                bt += basis * theta;
            } else {
                all_theta = false;
            }
        }
        if n < MIN_FIT_POINTS || !before || !after {
            return None;
        }
        let inverse = m.try_inverse()?;
        let (cx, cy) = (inverse * bx, inverse * by);
        let pos = Vector2::new(cx[0], cy[0]);
        let vel = Vector2::new(cx[1], cy[1]);
        let theta = all_theta.then(|| {
            let ct = inverse * bt;
            (wrap_angle(ct[0]), ct[1])
        });
        Some((pos, vel, theta))
    }

    /// The robot's state at world time `t`: the local fit, or else the Kalman state
    /// extrapolated to `t`.
    pub fn state_at(&self, key: RobotKey, t: f64, config: &RobotFilterConfig) -> RobotState {
        let dt = (t - self.t).min(MAX_PREDICTION_S);
        let mut state = RobotState {
            key,
            pos: self.pos + self.vel * dt,
            theta_rad: wrap_angle(self.theta + self.omega * dt),
            vel: self.vel,
            omega_radps: self.omega,
            visible: self
                .history
                .iter()
                .any(|p| p.0 <= t && t - p.0 <= config.visible_within_s),
        };
        if let Some((pos, vel, theta)) = self.fit(t, config.fit_half_window_s) {
            state.pos = pos;
            state.vel = vel;
            if let Some((theta, omega)) = theta {
                state.theta_rad = theta;
                state.omega_radps = omega;
            }
        }
        state
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::frame::Team;

    const KEY: RobotKey = RobotKey {
        team: Team::Blue,
        id: 1,
    };

    #[test]
    fn follows_a_turning_robot_across_the_wrap() {
        let config = RobotFilterConfig::default();
        let mut seed = 1u64;
        let mut noise = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 0.02
        };
        let truth = |t: f64| (Vector2::new(1.0 * t, -0.5 * t), wrap_angle(3.0 + 2.0 * t));
        let (pos0, theta0) = truth(0.0);
        let mut track = RobotTrack::new(
            &RobotMeasurement {
                t: 0.0,
                pos: pos0,
                theta_rad: Some(theta0),
            },
            &config,
        );
        let mut worst = (0.0f64, 0.0f64);
        for i in 1..180 {
            let t = f64::from(i) / 60.0;
            let (pos, theta) = truth(t);
            let m = RobotMeasurement {
                t,
                pos: pos + Vector2::new(noise() * 0.1, noise() * 0.1),
                theta_rad: Some(wrap_angle(theta + noise())),
            };
            assert!(track.update(&m, &config));
            if i > 60 {
                // The frame 0.1 s back has detections on both sides: the local fit.
                let t_frame = t - 0.1;
                let (pos, theta) = truth(t_frame);
                let state = track.state_at(KEY, t_frame, &config);
                worst.0 = worst.0.max((state.pos - pos).norm());
                worst.1 = worst.1.max(wrap_angle(state.theta_rad - theta).abs());
                assert!((state.vel - Vector2::new(1.0, -0.5)).norm() < 0.1);
                assert!((state.omega_radps - 2.0).abs() < 0.5);
            }
        }
        assert!(worst.0 < 0.004, "{worst:?}");
        assert!(worst.1 < 0.02, "{worst:?}");
    }

    #[test]
    fn jump_restarts_the_track() {
        let config = RobotFilterConfig::default();
        let m = |t: f64, x: f64| RobotMeasurement {
            t,
            pos: Vector2::new(x, 0.0),
            theta_rad: None,
        };
        let mut track = RobotTrack::new(&m(0.0, 0.0), &config);
        assert!(track.update(&m(0.016, 0.001), &config));
        assert!(!track.update(&m(0.033, 2.0), &config));
        assert_eq!(track.pos(), Vector2::new(2.0, 0.0));
        assert!(!track.update(&m(5.0, 2.0), &config), "timed out");
    }

    #[test]
    fn tracks_are_confirmed_by_three_detections_and_hidden_ones_are_held() {
        let config = RobotFilterConfig::default();
        let m = |t: f64, x: f64| RobotMeasurement {
            t,
            pos: Vector2::new(x, 0.0),
            theta_rad: Some(0.0),
        };
        let mut track = RobotTrack::new(&m(0.0, 0.0), &config);
        assert!(!track.confirmed());
        assert!(track.timed_out(0.06, &config), "a one-frame ghost expires");
        for i in 1..30 {
            let t = f64::from(i) / 60.0;
            assert!(track.accepts(&m(t, 2.0 * t), &config));
            track.update(&m(t, 2.0 * t), &config);
        }
        assert!(track.confirmed());
        // Hidden from 0.483 s for almost a second: kept, held 0.1 s past the last detection.
        let last = 29.0 / 60.0;
        assert!(!track.timed_out(last + 0.95, &config));
        assert!(track.timed_out(last + 1.05, &config));
        let held = track.state_at(KEY, last + 0.9, &config);
        assert!(!held.visible);
        assert!((held.pos.x - (2.0 * last + 0.2)).abs() < 0.02, "{held:?}");
        // A detection 0.6 m off the prediction is not this robot's.
        assert!(!track.accepts(&m(last + 0.02, 2.0 * last + 0.6), &config));
    }
}
