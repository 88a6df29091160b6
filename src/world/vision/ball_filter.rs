//! The ball filter: a Kalman filter on position and velocity whose prediction follows the
//! straight two-phase ball model (slide, then roll) while the ball is free, and a constant
//! velocity model with high process noise while it is near a robot (held, dribbled, touched).
//!
//! Measurements are gated by their Mahalanobis distance. A measurement outside the gate starts
//! or extends a *candidate*: a short list of mutually consistent outliers. False detections
//! appear alone and their candidates expire; a kick (or any sudden velocity change) produces
//! outliers only, so once a candidate holds [`BallFilterConfig::confirm_measurements`] points
//! and the track got no in-gate measurement since the candidate began, the track is restarted
//! from a least-squares fit of the candidate. That follows a kick within two camera frames.
//! Without measurements the track is predicted (`visible = false`) for up to
//! [`BallFilterConfig::max_coast_s`].
//!
//! **One game ball.** Where the field is known ([`BallFilter::set_field`]), a ball wholly
//! beyond a field line (centre more than one ball radius outside: out of play by the rules'
//! definition of the ball leaving the field) is not the game ball while a track inside the
//! field is alive: a candidate outside the field never replaces it (a spare ball beside the
//! field, a false detection on the boundary). The other way round, while the track is outside
//! the field a confirmed candidate inside it takes over at once, even though the outside ball
//! is still being measured: the filter returns to the real ball as soon as it is seen twice.
//! The real ball still leaves the field tracked (it crosses the line in-gate). While the
//! track is outside the field too (the game ball went out and waits for placement), a ball
//! outside is taken only where the game ball could have got to since it was last measured
//! (at [`BallFilterConfig::max_speed_mps`]): a ball cannot jump metres between two frames;
//! and only while the track is in view (measured within
//! [`BallFilterConfig::visible_within_s`]). A ball outside never starts a track, nor takes
//! over a track that went unseen: once the game ball has vanished (picked up after a goal,
//! hidden by the robot that places it) a ball first seen outside the field cannot be told
//! from a spare ball, and the rules put the game ball back inside (kick-off mark, placement
//! position) before play goes on, so there is no ball until one is seen inside the field or
//! the track is measured again in its gate.

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

use super::camera_bias::{CameraBiases, CameraView};
use super::chip::{
    CHIP_APEX_M, ChipTracker, FLIGHT_GATE_M, FlightState, Projected, flight_parallax_m,
};
use super::kalman::AxisCov;
use crate::world::frame::BallState;
use crate::world::geometry::{BallModel, ChipModel};

/// The most outlier candidates kept at once (the oldest is dropped for a new one).
pub const MAX_CANDIDATES: usize = 4;
/// The most points a candidate keeps (older ones are dropped).
pub const MAX_CANDIDATE_POINTS: usize = 6;
/// A candidate's points must span at least this long (s) before it can replace the track, so
/// that two cameras seeing the ball at nearly the same instant do not give a wild velocity.
pub const MIN_FIT_SPAN_S: f64 = 0.008;
/// A new point joins a candidate when it lies within this distance (m) of the candidate's
/// prediction, plus [`CANDIDATE_SPEED_SLACK_MPS`] × elapsed time. 30 mm is 15 σ of the
/// detection noise of the reference logs and well below the spacing of real balls and false
/// detections.
pub const CANDIDATE_TOLERANCE_M: f64 = 0.03;
/// Velocity uncertainty (m/s) of a candidate prediction, see [`CANDIDATE_TOLERANCE_M`].
pub const CANDIDATE_SPEED_SLACK_MPS: f64 = 1.0;
/// For this long (s) after a restart the kick speed (which sets the slide/roll switch) is
/// re-estimated from the converging velocity: speed + sliding deceleration × time since the
/// first point of the restart. Two points alone give it only to ±0.2 m/s.
pub const KICK_SPEED_REFINE_S: f64 = 0.15;

/// Ball filter settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BallFilterConfig {
    /// Standard deviation (m) of one ball detection. Default 0.002 (the reference logs'
    /// N(0, 2 mm); SSL-Vision reaches 1–3 mm on a calibrated field).
    pub measurement_sigma_m: f64,
    /// Process noise of a free ball beyond the ball model: the square root of the spectral
    /// density of a white acceleration (m/s²/√Hz; over one 60 Hz frame the velocity then
    /// changes by σ = value / √60). Default 0.1: the model is exact for a free ball except
    /// near the slide/roll switch.
    pub free_accel_noise: f64,
    /// The same for a ball near a robot. Default 2.0: a dribbled ball follows the robot
    /// (≤ 3 m/s², robots turning with it ≤ 2.5 m/s² centripetal; fixtures README "Simulation
    /// model"), and contacts change its velocity abruptly.
    pub near_robot_accel_noise: f64,
    /// A ball whose centre is closer than this (m) to a robot centre counts as near it.
    /// Default 0.15: robot radius 0.09 + ball radius 0.0215 + 0.04 margin (the ER-Force
    /// has-ball distance, detection-practice.md §1.2).
    pub near_robot_m: f64,
    /// Mahalanobis gate (χ², 2 degrees of freedom). Default 13.8, the 99.9 % quantile.
    pub gate_chi2: f64,
    /// Faster outlier candidates (m/s) are not a ball. Default 10: above the 6.5 m/s rule
    /// limit; TIGERs' kick detector drops samples above 10 m/s (detection-practice.md §1.3).
    pub max_speed_mps: f64,
    /// Consistent outliers needed to restart the track (a kick) or start one. Default 2.
    pub confirm_measurements: usize,
    /// A candidate without a new point for this long (s) is dropped. Default 0.1.
    pub candidate_max_age_s: f64,
    /// How long (s) a ball without measurements is predicted before it is dropped.
    /// Default 0.5 (short occlusions by robots).
    pub max_coast_s: f64,
    /// A ball measured within this long (s) before a frame is `visible`. Default 0.05
    /// (three frames at 60 Hz).
    pub visible_within_s: f64,
}

impl Default for BallFilterConfig {
    fn default() -> Self {
        BallFilterConfig {
            measurement_sigma_m: 0.002,
            free_accel_noise: 0.1,
            near_robot_accel_noise: 2.0,
            near_robot_m: 0.15,
            gate_chi2: 13.8,
            max_speed_mps: 10.0,
            confirm_measurements: 2,
            candidate_max_age_s: 0.1,
            max_coast_s: 0.5,
            visible_within_s: 0.05,
        }
    }
}

/// One ball detection in world units and world time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallMeasurement {
    /// Capture time (s, world clock).
    pub t: f64,
    pub pos: Vector2<f64>,
    /// Whether the detection lies near a robot (see [`BallFilterConfig::near_robot_m`]).
    pub near_robot: bool,
    /// Position (m) of the camera that saw it, when the geometry calibration gives one: the
    /// chip fit needs it.
    pub camera: Option<Vector3<f64>>,
    /// Which camera saw it, for its offset while its calibration is not determined
    /// ([`super::camera_bias`]).
    pub view: Option<CameraView>,
}

impl BallMeasurement {
    fn projected(&self) -> Option<Projected> {
        self.camera.map(|camera| Projected {
            t: self.t,
            pos: self.pos,
            camera,
        })
    }
}

/// Counters of the ball filter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct BallFilterStats {
    /// Measurements inside the gate.
    pub accepted: u64,
    /// Measurements outside the gate.
    pub outliers: u64,
    /// Track (re)starts from a candidate: kicks, contacts, reappearances.
    pub restarts: u64,
    /// Tracks dropped after coasting too long.
    pub lost: u64,
    /// Confirmed candidates outside the field not taken (they do not continue a track that
    /// is outside too).
    pub rejected_outside: u64,
    /// Chip kicks found (flights above robot height).
    pub chips: u64,
}

#[derive(Clone, Copy, Debug)]
struct Track {
    t: f64,
    pos: Vector2<f64>,
    vel: Vector2<f64>,
    cov: AxisCov,
    /// Speed at the last kick or release (for the slide/roll switch).
    v0: f64,
    /// Time of the first point of the last restart (about the kick); −∞ after a chip's
    /// landing, which is no kick: its speed is then not refined as a kick speed.
    restart_t: f64,
    near_robot: bool,
    last_seen: f64,
}

#[derive(Clone, Debug, Default)]
struct Candidate {
    points: Vec<(f64, Vector2<f64>)>,
    /// The camera of each point, for its offset ([`super::camera_bias`]).
    cameras: Vec<Option<u32>>,
    /// The points whose camera is known, for the chip fit.
    projected: Vec<Projected>,
    near_robot: bool,
}

/// A least-squares line through candidate points, at the last point's time.
#[derive(Clone, Copy, Debug)]
struct Fit {
    t: f64,
    pos: Vector2<f64>,
    vel: Vector2<f64>,
    cov: AxisCov,
}

/// Moves a ball over `dt` with deceleration `decel` (m/s², along −v) until it stops.
fn coast(
    pos: Vector2<f64>,
    vel: Vector2<f64>,
    dt: f64,
    decel: f64,
) -> (Vector2<f64>, Vector2<f64>) {
    let speed = vel.norm();
    if decel <= 0.0 || speed <= 0.0 {
        return (pos + vel * dt, vel);
    }
    let t_stop = speed / decel;
    if dt >= t_stop {
        return (pos + vel * (t_stop / 2.0), Vector2::zeros());
    }
    let unit = vel / speed;
    (
        pos + vel * dt - unit * (0.5 * decel * dt * dt),
        unit * (speed - decel * dt),
    )
}

impl Track {
    /// The state after `dt` seconds under the ball model (no covariance change).
    fn propagate(&self, dt: f64, model: &BallModel) -> (Vector2<f64>, Vector2<f64>) {
        if dt <= 0.0 {
            return (self.pos, self.vel);
        }
        if self.near_robot {
            return (self.pos + self.vel * dt, self.vel);
        }
        let speed = self.vel.norm();
        let switch_speed = model.k_switch * self.v0;
        if speed > switch_speed {
            let t_switch = (speed - switch_speed) / model.acc_slide_mps2.max(f64::EPSILON);
            if dt <= t_switch {
                return coast(self.pos, self.vel, dt, model.acc_slide_mps2);
            }
            let (pos, vel) = coast(self.pos, self.vel, t_switch, model.acc_slide_mps2);
            return coast(pos, vel, dt - t_switch, model.acc_roll_mps2);
        }
        coast(self.pos, self.vel, dt, model.acc_roll_mps2)
    }
}

impl Candidate {
    /// Fits position and velocity at the last point. While the ball slides freely, the model's
    /// deceleration is removed first so that the velocity is not biased by it.
    fn fit(&self, sigma: f64, decel: f64) -> Option<Fit> {
        let &(t_last, _) = self.points.last()?;
        let n = self.points.len() as f64;
        let line = |offset: &dyn Fn(f64) -> Vector2<f64>| {
            let mean_tau = self.points.iter().map(|(t, _)| t - t_last).sum::<f64>() / n;
            let mean_z = self
                .points
                .iter()
                .map(|&(t, z)| z + offset(t - t_last))
                .sum::<Vector2<f64>>()
                / n;
            let mut s_tt = 0.0;
            let mut s_tz = Vector2::zeros();
            for &(t, z) in &self.points {
                let tau = t - t_last - mean_tau;
                s_tt += tau * tau;
                s_tz += (z + offset(t - t_last) - mean_z) * tau;
            }
            (s_tt > 0.0).then(|| {
                let vel = s_tz / s_tt;
                (mean_z - vel * mean_tau, vel, mean_tau, s_tt)
            })
        };
        let (pos, vel, mean_tau, s_tt) = line(&|_| Vector2::zeros())?;
        let (pos, vel, mean_tau, s_tt) = match vel.try_normalize(1e-9) {
            Some(unit) if decel > 0.0 && !self.near_robot => {
                line(&|tau| unit * (0.5 * decel * tau * tau)).unwrap_or((pos, vel, mean_tau, s_tt))
            }
            _ => (pos, vel, mean_tau, s_tt),
        };
        let var = sigma * sigma;
        Some(Fit {
            t: t_last,
            pos,
            vel,
            cov: AxisCov {
                pp: var * (1.0 / n + mean_tau * mean_tau / s_tt),
                pv: -var * mean_tau / s_tt,
                vv: var / s_tt,
            },
        })
    }

    /// Each point's camera and its weights in the fitted position and velocity at the last
    /// point (the least-squares line is linear in the points; removing the deceleration only
    /// adds a known term).
    fn weights(&self) -> Vec<(Option<u32>, f64, f64)> {
        let Some(&(t_last, _)) = self.points.last() else {
            return Vec::new();
        };
        let n = self.points.len() as f64;
        let mean_tau = self.points.iter().map(|(t, _)| t - t_last).sum::<f64>() / n;
        let s_tt: f64 = self
            .points
            .iter()
            .map(|(t, _)| (t - t_last - mean_tau).powi(2))
            .sum();
        self.points
            .iter()
            .zip(&self.cameras)
            .map(|((t, _), camera)| {
                let w = if s_tt > 0.0 {
                    (t - t_last - mean_tau) / s_tt
                } else {
                    0.0
                };
                (*camera, 1.0 / n - mean_tau * w, w)
            })
            .collect()
    }

    /// Where the candidate expects the ball at `t`, and how far from it a point may lie.
    fn accepts(&self, t: f64, z: Vector2<f64>, config: &BallFilterConfig) -> bool {
        let Some(&(t_last, z_last)) = self.points.last() else {
            return false;
        };
        let dt = (t - t_last).abs();
        let span = self.points.first().map_or(0.0, |p| t_last - p.0);
        let expected = match self.fit(config.measurement_sigma_m, 0.0) {
            Some(fit) if span >= MIN_FIT_SPAN_S => fit.pos + fit.vel * (t - fit.t),
            _ => {
                return (z - z_last).norm() <= config.max_speed_mps * dt + CANDIDATE_TOLERANCE_M;
            }
        };
        (z - expected).norm() <= CANDIDATE_TOLERANCE_M + CANDIDATE_SPEED_SLACK_MPS * dt
    }
}

/// The field lines for the game-ball rule: half length, half width and ball radius (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldBounds {
    pub half_length_m: f64,
    pub half_width_m: f64,
    pub ball_radius_m: f64,
}

impl FieldBounds {
    /// Whether a ball centred at `pos` lies wholly beyond a field line.
    pub fn outside(&self, pos: Vector2<f64>) -> bool {
        pos.x.abs() > self.half_length_m + self.ball_radius_m
            || pos.y.abs() > self.half_width_m + self.ball_radius_m
    }
}

/// The ball filter (see the module documentation).
#[derive(Clone, Debug)]
pub struct BallFilter {
    config: BallFilterConfig,
    model: BallModel,
    chip_model: ChipModel,
    field: Option<FieldBounds>,
    chip: ChipTracker,
    biases: CameraBiases,
    /// Whether detections came with camera positions: heights are known then.
    heights_known: bool,
    track: Option<Track>,
    candidates: Vec<Candidate>,
    stats: BallFilterStats,
}

impl BallFilter {
    pub fn new(config: BallFilterConfig) -> Self {
        BallFilter {
            config,
            model: BallModel::default(),
            chip_model: ChipModel::default(),
            field: None,
            chip: ChipTracker::default(),
            biases: CameraBiases::default(),
            heights_known: false,
            track: None,
            candidates: Vec::new(),
            stats: BallFilterStats::default(),
        }
    }

    /// Uses the ball model from geometry.
    pub fn set_model(&mut self, model: BallModel) {
        self.model = model;
    }

    /// Uses the chip model from geometry.
    pub fn set_chip_model(&mut self, model: ChipModel) {
        self.chip_model = model;
    }

    /// Uses the field lines for the game-ball rule (see the module documentation).
    pub fn set_field(&mut self, field: FieldBounds) {
        self.field = Some(field);
    }

    pub fn stats(&self) -> BallFilterStats {
        BallFilterStats {
            chips: self.chip.chips,
            ..self.stats
        }
    }

    /// Takes one detection; detections must come in non-decreasing time.
    pub fn update(&mut self, m: BallMeasurement) {
        let near = self
            .track
            .map_or(m.pos, |track| track.propagate(m.t - track.t, &self.model).0);
        let camera_index = self.biases.index(m.view, near);
        let sigma_m = m.view.map_or(0.0, |v| v.sigma_m);
        self.biases.moved_to(camera_index, near, sigma_m);
        let m = BallMeasurement {
            pos: m.pos - self.biases.mean(camera_index),
            ..m
        };
        let config = &self.config;
        if self
            .track
            .is_some_and(|track| m.t - track.last_seen > config.max_coast_s)
        {
            self.track = None;
            self.biases.decouple();
            self.stats.lost += 1;
            self.chip.reset();
        }
        self.heights_known |= m.camera.is_some();
        if self.track.is_some() && self.chip.flying() {
            match self.chip.state_at(m.t, &self.chip_model) {
                Some(FlightState::Rolling { t, pos, vel }) => self.roll_from(t, pos, vel),
                // Coming down below robot height near a robot: the robot may take or touch
                // the ball at any moment, and a detection of it stopped may still lie within
                // the flight's gate. The flat filter takes over from where the flight has it,
                // with its wide near-robot model (as for any ball at a robot).
                Some(FlightState::Flying {
                    pos,
                    vel,
                    height_m,
                    vz_mps,
                    ..
                }) if m.near_robot && height_m < CHIP_APEX_M && vz_mps < 0.0 => {
                    self.roll_from(m.t, pos, vel);
                }
                Some(FlightState::Flying { .. }) => {
                    let sigma = self.config.measurement_sigma_m;
                    let taken = m
                        .projected()
                        .is_some_and(|p| self.chip.flight_point(p, &self.chip_model, sigma));
                    if taken {
                        if let Some(track) = &mut self.track {
                            track.last_seen = m.t;
                        }
                        self.stats.accepted += 1;
                        self.candidates.clear();
                    } else {
                        self.stats.outliers += 1;
                        self.add_to_candidates(m);
                    }
                    return;
                }
                None => {}
            }
        }
        let config = &self.config;
        let r = config.measurement_sigma_m.powi(2);
        if let Some(track) = &mut self.track {
            let dt = m.t - track.t;
            track.near_robot = m.near_robot;
            let (pos, vel) = track.propagate(dt, &self.model);
            let sigma_a = if m.near_robot {
                config.near_robot_accel_noise
            } else {
                config.free_accel_noise
            };
            let mut cov = track.cov;
            cov.predict(dt, sigma_a * sigma_a);
            // The gains in the state extended by the cameras' offsets (`camera_bias`).
            let mut biases = self.biases.clone();
            biases.predict(dt);
            let gain = biases.gain(&cov, camera_index, r);
            let innovation = m.pos - pos;
            if innovation.norm_squared() / gain.s <= config.gate_chi2 {
                biases.update(&mut cov, &gain, innovation);
                self.biases = biases;
                track.t = m.t.max(track.t);
                track.pos = pos + innovation * gain.k_pos();
                track.vel = vel + innovation * gain.k_vel();
                track.cov = cov;
                track.last_seen = track.t;
                let speed = track.vel.norm();
                let since_restart = track.t - track.restart_t;
                if speed > track.v0 {
                    track.v0 = speed;
                } else if since_restart < KICK_SPEED_REFINE_S
                    && speed > self.model.k_switch * track.v0
                {
                    track.v0 = speed + self.model.acc_slide_mps2 * since_restart;
                }
                self.stats.accepted += 1;
                if let Some(p) = m.projected() {
                    self.chip.ground_point(p, config.measurement_sigma_m);
                }
                // A measured track outside the field leaves the candidates inside it alive:
                // they may be the real ball (see the module documentation).
                let field = self.field;
                let track_outside = field.is_some_and(|f| f.outside(track.pos));
                self.candidates.retain(|c| {
                    track_outside
                        && field.is_some_and(|f| c.points.last().is_some_and(|p| !f.outside(p.1)))
                });
                return;
            }
        }
        self.stats.outliers += 1;
        let sigma = self.config.measurement_sigma_m;
        if self.track.is_some()
            && m.projected().is_some_and(|p| {
                (p.pos - near).norm() <= flight_parallax_m(&p.camera, near)
                    && self.chip.outlier_point(p, sigma)
            })
        {
            // It revealed a chip: the track follows the flight from now on.
            if let Some(track) = &mut self.track {
                track.last_seen = m.t;
            }
            self.candidates.clear();
            return;
        }
        self.add_to_candidates(m);
    }

    /// The flight's bounces ended at `t`: the ball rolls on from `pos` with `vel`.
    fn roll_from(&mut self, t: f64, pos: Vector2<f64>, vel: Vector2<f64>) {
        self.chip.land();
        self.biases.decouple();
        let Some(track) = &mut self.track else {
            return;
        };
        // The flight followed detections within FLIGHT_GATE_M of its projection, so where it
        // hands the ball over is known to that (the gate at three σ), and the speed to 0.1 m/s.
        let sigma_pos = FLIGHT_GATE_M / 3.0;
        *track = Track {
            t,
            pos,
            vel,
            cov: AxisCov::diagonal(sigma_pos * sigma_pos, 0.01),
            // Rolling at once (the bounces took the sliding out of it); refining v0 as after
            // a kick would turn a detection a little faster than the hand-over speed into
            // sliding at 3 m/s², and the track would fall behind the rolling ball.
            v0: vel.norm() / self.model.k_switch.max(f64::EPSILON),
            restart_t: f64::NEG_INFINITY,
            near_robot: false,
            last_seen: track.last_seen,
        };
    }

    fn add_to_candidates(&mut self, m: BallMeasurement) {
        let config = &self.config;
        self.candidates.retain(|c| {
            c.points
                .last()
                .is_some_and(|&(t, _)| m.t - t <= config.candidate_max_age_s)
        });
        let index = match self
            .candidates
            .iter()
            .rposition(|c| c.accepts(m.t, m.pos, config))
        {
            Some(index) => index,
            None => {
                if self.candidates.len() >= MAX_CANDIDATES {
                    self.candidates.remove(0);
                }
                self.candidates.push(Candidate::default());
                self.candidates.len() - 1
            }
        };
        let Some(candidate) = self.candidates.get_mut(index) else {
            return;
        };
        if candidate.points.len() >= MAX_CANDIDATE_POINTS {
            candidate.points.remove(0);
            candidate.cameras.remove(0);
        }
        candidate.points.push((m.t, m.pos));
        candidate.cameras.push(m.view.map(|v| v.id));
        if let Some(p) = m.projected() {
            if candidate.projected.len() >= MAX_CANDIDATE_POINTS {
                candidate.projected.remove(0);
            }
            candidate.projected.push(p);
        }
        candidate.near_robot |= m.near_robot;
        let span = candidate.points.last().map_or(0.0, |p| p.0)
            - candidate.points.first().map_or(0.0, |p| p.0);
        if candidate.points.len() < config.confirm_measurements || span < MIN_FIT_SPAN_S {
            return;
        }
        let Some(fit) = candidate.fit(config.measurement_sigma_m, self.model.acc_slide_mps2) else {
            return;
        };
        if fit.vel.norm() > config.max_speed_mps {
            return;
        }
        // The game-ball rule: a ball outside the field never replaces an alive track inside
        // it and never starts a track (the candidate is kept while it lasts).
        let outside = |pos| self.field.is_some_and(|f| f.outside(pos));
        // Nor by a ball outside it that the game ball cannot have reached since it was last
        // measured, even at the fastest speed a ball can have (`max_speed_mps`): a spare ball
        // beside the field while the game ball is out of play somewhere else.
        let unreachable = |track: &Track| {
            let reach_m =
                config.max_speed_mps * (fit.t - track.last_seen).max(0.0) + CANDIDATE_TOLERANCE_M;
            (fit.pos - track.pos).norm() > reach_m
        };
        // A ball outside is the game ball only as a jump of a track that is outside too and
        // in view (measured within `visible_within_s`: the ball stopped at the wall, or was
        // nudged): one first seen there after the game ball vanished (picked up after a
        // goal, or no track at all) cannot be told from a spare ball.
        let continues_game_ball = self.track.as_ref().is_some_and(|track| {
            fit.t - track.last_seen <= config.visible_within_s
                && outside(track.pos)
                && !unreachable(track)
        });
        if outside(fit.pos) && !continues_game_ball {
            self.stats.rejected_outside += 1;
            return;
        }
        let near_robot = candidate.near_robot;
        let restart_t = candidate.points.first().map_or(fit.t, |p| p.0);
        self.chip
            .restart(restart_t, &candidate.projected, config.measurement_sigma_m);
        let candidate = self.candidates.remove(index);
        self.stats.restarts += 1;
        let mut cov = fit.cov;
        self.biases.restart(&mut cov, &candidate.weights());
        self.track = Some(Track {
            t: fit.t,
            pos: fit.pos,
            vel: fit.vel,
            cov,
            v0: fit.vel.norm() + self.model.acc_slide_mps2 * (fit.t - restart_t),
            restart_t,
            near_robot,
            last_seen: fit.t,
        });
    }

    /// The ball at world time `t` (at or after the last measurement), if it is tracked.
    pub fn state_at(&self, t: f64) -> Option<BallState> {
        let track = self.track?;
        let since_seen = t - track.last_seen;
        if since_seen > self.config.max_coast_s {
            return None;
        }
        let visible = since_seen <= self.config.visible_within_s;
        let ground = self.heights_known.then_some(0.0);
        let (pos, vel) = match self.chip.state_at(t, &self.chip_model) {
            Some(FlightState::Flying {
                pos,
                vel,
                height_m,
                apex_m,
                ..
            }) => {
                return Some(BallState {
                    pos,
                    vel,
                    height_m: Some(height_m),
                    apex_m: Some(apex_m),
                    visible,
                });
            }
            Some(FlightState::Rolling {
                t: t_land,
                pos,
                vel,
            }) => {
                let rolling = Track {
                    t: t_land,
                    pos,
                    vel,
                    v0: vel.norm() / self.model.k_switch.max(f64::EPSILON),
                    near_robot: false,
                    ..track
                };
                rolling.propagate(t - t_land, &self.model)
            }
            None => track.propagate(t - track.t, &self.model),
        };
        Some(BallState {
            pos,
            vel,
            height_m: ground,
            apex_m: None,
            visible,
        })
    }
}

#[cfg(test)]
#[path = "ball_filter_tests.rs"]
mod tests;
