//! Chip kicks on the vision path: the ball's flight in 3D from ground-projected detections.
//!
//! A camera reports where the ray from its position through the ball meets the ground, so a
//! ball at height z above ground point P is seen at q = C + (P − C)·C_z / (C_z − z) (C the
//! camera position from the geometry calibration): displaced away from the camera, by a
//! different amount for each camera. For a ballistic flight P(τ) = p₀ + v·τ,
//! z(τ) = z₀ + v_z·τ − g·τ²/2, the projection equation multiplied out,
//! P + (q − C)·z / C_z = q, is *linear* in (p₀, v, z₀, v_z): one least-squares solve of six
//! unknowns over the detections since the kick gives the flight (the approach of the open SSL
//! trackers, e.g. TIGERs' chip-kick fitter and ER-Force's ball tracker, both fitting a
//! parabola to projected detections with the camera positions).
//!
//! The flight from a kick starts on the ground at the kick time that fits best
//! ([`KICK_TIME_RANGE_S`]): one camera alone cannot tell a ball high up from one farther away
//! on the ground. Detections the flat filter rejected join the fit
//! ([`ChipTracker::outlier_point`]): the flat filter follows one camera's view of a flying
//! ball, and the other cameras' views are what shows the height; [`fit_flight_robust`] leaves
//! out a false ball among them.
//!
//! A kick is a chip when the fitted apex is above robot height, 0.15 m (the TIGERs pass
//! detector's chip criterion, detection-practice.md §1.5), and the flight explains the
//! detections significantly better than a decelerating ball on the ground
//! ([`MIN_CHIP_CHI2_GAIN`]). After each landing the ball
//! bounces with the geometry's fixed-loss chip model ([`ChipModel`]) until a hop would rise
//! less than [`MIN_HOP_APEX_M`]; then it rolls.

use nalgebra::{Matrix5, Matrix6, Vector2, Vector3, Vector5, Vector6};

use crate::world::geometry::ChipModel;

/// Gravity (m/s²).
pub const GRAVITY_MPS2: f64 = 9.81;
/// A kick whose fitted apex is higher than this (m) is a chip: the robot height limit of the
/// rules (0.15 m), which is also TIGERs' chip criterion (detection-practice.md §1.5).
pub const CHIP_APEX_M: f64 = 0.15;
/// A bounce that would rise less than this (m) ends the flight: the ball rolls. At 1 cm the
/// projection of the hop moves by less than 5 mm (camera 6 m up, ball 3 m off its axis),
/// about two detection σ.
pub const MIN_HOP_APEX_M: f64 = 0.01;
/// After this many bounces the ball rolls whatever the model says (a damping of 1 would
/// bounce for ever; with the default 0.5 a 0.5 m chip has rolled after 5).
pub const MAX_HOPS: u32 = 16;
/// A flight fit needs this many detections spanning [`MIN_FIT_SPAN_S`]: six unknowns, two
/// equations per detection, and enough time for the curvature to show.
pub const MIN_FIT_POINTS: usize = 6;
/// See [`MIN_FIT_POINTS`] (s): three camera frames at 60 Hz.
pub const MIN_FIT_SPAN_S: f64 = 0.05;

/// One ball detection with the position of the camera that made it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projected {
    pub t: f64,
    /// Where the camera saw the ball on the ground (m).
    pub pos: Vector2<f64>,
    /// The camera's position (m).
    pub camera: Vector3<f64>,
}

/// One hop of a flying ball: at `t_ref` the ball is above `p_ref` at height `z_ref`, moving
/// with `vel` horizontally and `vz` vertically.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hop {
    pub t_ref: f64,
    pub p_ref: Vector2<f64>,
    pub vel: Vector2<f64>,
    pub z_ref: f64,
    pub vz: f64,
    /// 0 for the flight from the kick, 1 after the first landing, …
    pub index: u32,
}

impl Hop {
    /// The highest point of the hop (m).
    pub fn apex_m(&self) -> f64 {
        self.z_ref + self.vz.max(0.0).powi(2) / (2.0 * GRAVITY_MPS2)
    }

    /// The time of the next landing.
    pub fn landing_t(&self) -> f64 {
        let vz = self.vz;
        let disc = (vz * vz + 2.0 * GRAVITY_MPS2 * self.z_ref.max(0.0)).sqrt();
        self.t_ref + (vz + disc) / GRAVITY_MPS2
    }

    /// Ground position under the ball and height at `t` (within this hop).
    pub fn at(&self, t: f64) -> (Vector2<f64>, f64) {
        let tau = t - self.t_ref;
        let z = self.z_ref + self.vz * tau - 0.5 * GRAVITY_MPS2 * tau * tau;
        (self.p_ref + self.vel * tau, z.max(0.0))
    }

    /// Where a camera at `camera` sees the ball at `t`.
    pub fn project(&self, t: f64, camera: &Vector3<f64>) -> Vector2<f64> {
        let (p, z) = self.at(t);
        let c = camera.xy();
        let depth = (camera.z - z).max(camera.z * 0.05);
        c + (p - c) * (camera.z / depth)
    }

    /// The hop after the next landing, or `None` when the ball then rolls (the bounce would
    /// rise less than [`MIN_HOP_APEX_M`]).
    pub fn bounce(&self, model: &ChipModel) -> Option<Hop> {
        let t_land = self.landing_t();
        let (p_land, _) = self.at(t_land);
        let vz_land = (self.vz * self.vz + 2.0 * GRAVITY_MPS2 * self.z_ref.max(0.0)).sqrt();
        let damping_xy = if self.index == 0 {
            model.damping_xy_first_hop
        } else {
            model.damping_xy_other_hops
        };
        let next = Hop {
            t_ref: t_land,
            p_ref: p_land,
            vel: self.vel * damping_xy,
            z_ref: 0.0,
            vz: vz_land * model.damping_z,
            index: self.index + 1,
        };
        (next.apex_m() >= MIN_HOP_APEX_M).then_some(next)
    }
}

/// A least-squares flight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightFit {
    pub hop: Hop,
    /// RMS distance (m) between the detections and the flight's projections.
    pub rms_m: f64,
    /// How much better (χ², in units of the detection σ²) the flight explains the detections
    /// than a ball on the ground decelerating along a straight line; see
    /// [`MIN_CHIP_CHI2_GAIN`].
    pub chi2_gain: f64,
    /// Standard deviation (m/s) of the fitted vertical speed, from the normal equations
    /// with the detection σ (or the RMS residual, when larger).
    pub vz_sigma_mps: f64,
    /// The fitted kick time of a flight from a kick (hop 0): detections before it are the
    /// ball lying at the kick point.
    pub kick_t: Option<f64>,
}

impl FlightFit {
    /// Where the fitted model puts the detection `p`: the flight's projection for its camera,
    /// or, before the kick, the kick point on the ground.
    pub fn predict(&self, p: &Projected) -> Vector2<f64> {
        match self.kick_t {
            Some(kick) if p.t < kick => self.hop.at(kick).0,
            _ => self.hop.project(p.t, &p.camera),
        }
    }

    /// Whether the flight may be a chip: rising above [`CHIP_APEX_M`] and explaining the
    /// detections within the gate; [`ChipTracker`] then decides over the whole first flight.
    fn possible_chip(&self) -> bool {
        self.hop.vz > 0.0 && self.hop.apex_m() > CHIP_APEX_M && self.rms_m <= FLIGHT_GATE_M / 2.0
    }
}

/// The ball's height (m, one σ) at the kick: it lies on the ground (its lowest point at 0,
/// which is what the truth and the fit call the height). The flight from a kick (hop 0) is
/// fitted with this constraint at the kick time: seen by one camera only, a ball high up and
/// a ball on the ground farther from that camera project alike, and a free starting height
/// had put single-camera kicks 3–6 m up.
pub const KICK_HEIGHT_SIGMA_M: f64 = 0.01;
/// The kick times tried for hop 0 (s, relative to the kick's first detection), in steps of
/// [`KICK_TIME_STEP_S`]: the first detection of the kicked ball comes up to three camera
/// frames after the kick (the flat filter takes the first ones near the kicker in its wide
/// near-robot gate) or one frame before it (the candidate began with the last detection of
/// the ball arriving at the kicker). Detections before the kick time are the ball lying at
/// the kick point (on the ground, no parallax), in the flight model and the ground model
/// alike: fitted as part of the flight, the detection of a ball resting in the dribbler
/// 15 ms before a chip had put its apex at 1.2 m instead of 0.73 m.
pub const KICK_TIME_RANGE_S: (f64, f64) = (-0.05, 0.017);
/// See [`KICK_TIME_RANGE_S`]: a quarter of a camera frame at 60 Hz (the ball rises ≤ 2 cm).
pub const KICK_TIME_STEP_S: f64 = 1.0 / 240.0;

/// The least-squares flight through `points` (see the module documentation), referred to
/// the time of the first point. Hop 0, from a kick, starts on the ground
/// ([`KICK_HEIGHT_SIGMA_M`]) at the kick time among [`KICK_TIME_RANGE_S`] that fits best;
/// later hops have a free starting height. `sigma_m` is one detection's σ. `None` with too
/// few points or a degenerate system.
pub fn fit_flight(points: &[Projected], index: u32, sigma_m: f64) -> Option<FlightFit> {
    if index > 0 {
        return solve_flight(points, index, sigma_m, None);
    }
    let (from, to) = KICK_TIME_RANGE_S;
    let steps = ((to - from) / KICK_TIME_STEP_S).round() as i32;
    (0..=steps)
        .filter_map(|k| {
            let kick = from + f64::from(k) * KICK_TIME_STEP_S;
            solve_flight(points, index, sigma_m, Some(kick))
        })
        .min_by(|a, b| a.rms_m.total_cmp(&b.rms_m))
}

/// [`fit_flight`] for one kick time (relative to the first point), or a free start.
fn solve_flight(
    points: &[Projected],
    index: u32,
    sigma_m: f64,
    kick: Option<f64>,
) -> Option<FlightFit> {
    let first = points.first()?;
    let last = points.last()?;
    if points.len() < MIN_FIT_POINTS || last.t - first.t < MIN_FIT_SPAN_S {
        return None;
    }
    let t_ref = first.t;
    let mut normal = Matrix6::<f64>::zeros();
    let mut rhs = Vector6::<f64>::zeros();
    for p in points {
        let tau = p.t - t_ref;
        // Before the kick the ball lies at the kick point: no parallax, no motion.
        let (tau, d) = match kick {
            Some(s) if tau < s => (s, Vector2::zeros()),
            _ => (tau, (p.pos - p.camera.xy()) / p.camera.z),
        };
        // Unknowns (p0x, p0y, vx, vy, z0, vz); gravity moves to the right-hand side.
        let gravity = 0.5 * GRAVITY_MPS2 * tau * tau;
        for axis in 0..2 {
            let mut row = Vector6::<f64>::zeros();
            row[axis] = 1.0;
            row[2 + axis] = tau;
            row[4] = d[axis];
            row[5] = d[axis] * tau;
            let y = p.pos[axis] + d[axis] * gravity;
            normal += row * row.transpose();
            rhs += row * y;
        }
    }
    if let Some(s) = kick {
        // z(s) = z0 + vz·s − g·s²/2 = 0, weighted as a measurement of σ KICK_HEIGHT_SIGMA_M.
        let weight = (sigma_m / KICK_HEIGHT_SIGMA_M).powi(2);
        let mut row = Vector6::<f64>::zeros();
        row[4] = 1.0;
        row[5] = s;
        normal += row * row.transpose() * weight;
        rhs += row * (0.5 * GRAVITY_MPS2 * s * s * weight);
    }
    let cholesky = normal.cholesky()?;
    let x = cholesky.solve(&rhs);
    let vz_variance = cholesky.inverse()[(5, 5)];
    let hop = Hop {
        t_ref,
        p_ref: Vector2::new(x[0], x[1]),
        vel: Vector2::new(x[2], x[3]),
        z_ref: x[4],
        vz: x[5],
        index,
    };
    let mut fit = FlightFit {
        hop,
        rms_m: 0.0,
        chi2_gain: 0.0,
        vz_sigma_mps: 0.0,
        kick_t: kick.map(|s| t_ref + s),
    };
    let sum: f64 = points
        .iter()
        .map(|p| (fit.predict(p) - p.pos).norm_squared())
        .sum();
    // Per axis: the 2D RMS over √2.
    fit.rms_m = (sum / points.len() as f64).sqrt();
    let sigma = sigma_m.max(fit.rms_m / std::f64::consts::SQRT_2);
    fit.chi2_gain = ground_residual_m2(points, hop.vel, kick.unwrap_or(f64::NEG_INFINITY))
        .map_or(f64::INFINITY, |ground| (ground - sum) / (sigma * sigma));
    fit.vz_sigma_mps = sigma * vz_variance.max(0.0).sqrt();
    Some(fit)
}

/// The highest flight an outlier may reveal (m), for [`flight_parallax_m`]: a kick at the
/// rules' 6.5 m/s limit, 45° up (the longest chip), rises (6.5 m/s)² / 4g = 1.08 m.
pub const MAX_FLIGHT_HEIGHT_M: f64 = 1.08;

/// How far (m) a camera at `camera` can see a flying ball from its ground point `ground`:
/// the displacement z·|P − C| / (C_z − z) at [`MAX_FLIGHT_HEIGHT_M`], plus [`FLIGHT_GATE_M`].
/// A rejected detection farther than this from the flat track cannot be the kicked ball (a
/// spare ball beside the field, a false detection) and does not join the flight fit.
pub fn flight_parallax_m(camera: &Vector3<f64>, ground: Vector2<f64>) -> f64 {
    let depth = (camera.z - MAX_FLIGHT_HEIGHT_M).max(f64::EPSILON);
    (ground - camera.xy()).norm() * MAX_FLIGHT_HEIGHT_M / depth + FLIGHT_GATE_M
}

/// At most this share of a kick's detections is left out of its flight fit as outliers: the
/// flat filter's rejects join the fit ([`ChipTracker::outlier_point`]), and a false ball (in
/// 0.1 % of camera frames in the reference logs) or a touch among them must not spoil it, but
/// a flight explains most of the detections after its kick.
pub const MAX_REJECTED_SHARE: f64 = 0.25;

/// [`fit_flight`] with iterative outlier rejection: while the detection farthest from the
/// fitted flight's projection lies beyond [`FLIGHT_GATE_M`], it is left out and the flight
/// refitted (at most [`MAX_REJECTED_SHARE`] of the points, keeping [`MIN_FIT_POINTS`]).
pub fn fit_flight_robust(points: &[Projected], sigma_m: f64) -> Option<FlightFit> {
    let mut kept = points.to_vec();
    let max_rejected = (points.len() as f64 * MAX_REJECTED_SHARE) as usize;
    loop {
        let fit = fit_flight(&kept, 0, sigma_m)?;
        let worst = kept
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (fit.predict(p) - p.pos).norm()))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match worst {
            Some((i, residual))
                if residual > FLIGHT_GATE_M
                    && points.len() - kept.len() < max_rejected
                    && kept.len() > MIN_FIT_POINTS =>
            {
                kept.remove(i);
            }
            _ => return Some(fit),
        }
    }
}

/// A flight must beat the ground model by this much (χ² with one degree of freedom at
/// 99.9 %, 10.8): the two models differ by one unknown (height and vertical speed against a
/// deceleration). The parallax of a flight grows quadratically with time, like the sliding
/// deceleration of a flat kick seen from one side, so a flat kick can fit a low "flight" of
/// apex above 0.15 m almost as well as the ground: only a significantly better fit is a chip.
pub const MIN_CHIP_CHI2_GAIN: f64 = 10.8;

/// Sum of squared residuals (m²) of the best ground model: a ball at p₀ moving with v and
/// decelerating at a (fitted) along the direction `heading` (the flight fit's), lying still
/// before the kick at `kick` (s after the first point, as in the flight fit). `None` for a
/// degenerate system.
fn ground_residual_m2(points: &[Projected], heading: Vector2<f64>, kick: f64) -> Option<f64> {
    let first = points.first()?;
    let dir = heading.try_normalize(f64::EPSILON)?;
    let mut normal = Matrix5::<f64>::zeros();
    let mut rhs = Vector5::<f64>::zeros();
    let row = |tau: f64, axis: usize| {
        let mut row = Vector5::<f64>::zeros();
        row[axis] = 1.0;
        row[2 + axis] = tau;
        row[4] = -0.5 * tau * tau * dir[axis];
        row
    };
    for p in points {
        let tau = (p.t - first.t).max(kick);
        for axis in 0..2 {
            let r = row(tau, axis);
            normal += r * r.transpose();
            rhs += r * p.pos[axis];
        }
    }
    let x = normal.cholesky()?.solve(&rhs);
    Some(
        points
            .iter()
            .map(|p| {
                let tau = (p.t - first.t).max(kick);
                (0..2)
                    .map(|axis| (row(tau, axis).dot(&x) - p.pos[axis]).powi(2))
                    .sum::<f64>()
            })
            .sum(),
    )
}

/// For this long (s) after a kick (a track restart) its detections are fitted for a flight,
/// and later restarts within it (the flat filter losing a flying ball) belong to the same
/// kick. A chip above [`CHIP_APEX_M`] needs v_z ≥ 1.7 m/s and flies at least 0.35 s; seen by
/// two cameras it shows well within this time. Seen by one camera, whose parallax along the
/// ball's path looks like a change of speed, it may not: while the fit says the ball may be a
/// chip still in its first flight ([`FlightFit::possible_chip`], until its predicted
/// landing), the decision goes on over that whole flight, at most [`MAX_FLIGHT_S`].
pub const FLIGHT_DETECT_S: f64 = 0.3;
/// The longest first flight (s): a kick at the rules' 6.5 m/s limit, 45° up (the longest
/// chip, [`MAX_FLIGHT_HEIGHT_M`]), lands after 2 · 6.5 · sin 45° / g = 0.94 s.
pub const MAX_FLIGHT_S: f64 = 0.94;
/// The most detections kept for one fit (0.94 s of two cameras at 60 Hz is 113).
pub const MAX_FLIGHT_POINTS: usize = 128;
/// A detection belongs to the flight when it lies this close (m) to the flight's projection
/// for its camera: 15 σ of the detection noise plus 2–3 cm of disagreement between camera
/// calibrations (the realistic 1–2 cm of ssl-rules PR #4, detection-practice.md §4).
pub const FLIGHT_GATE_M: f64 = 0.05;
/// A fitted flight counts only when its vertical speed is known this well (m/s): a ball right
/// under a camera shows no height, and its fit is then left alone.
pub const MAX_VZ_SIGMA_MPS: f64 = 0.3;

/// Where a tracked flight stands at some time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlightState {
    /// In the air (or bouncing): ground position under the ball, horizontal velocity, height.
    Flying {
        pos: Vector2<f64>,
        vel: Vector2<f64>,
        height_m: f64,
        /// The highest point of the hop in progress (m).
        apex_m: f64,
        /// Vertical speed (m/s, up positive).
        vz_mps: f64,
    },
    /// The bounces ended at `t`: from then on the ball rolls from `pos` with `vel`.
    Rolling {
        t: f64,
        pos: Vector2<f64>,
        vel: Vector2<f64>,
    },
}

/// Detects chips among the detections after each kick and follows their flight.
#[derive(Clone, Debug, Default)]
pub struct ChipTracker {
    /// Time of the first detection of the current kick.
    kick_t: Option<f64>,
    /// Detections since the kick (while no flight is known) or of the current hop.
    points: Vec<Projected>,
    hop: Option<Hop>,
    /// The latest fit of the kick's detections while no flight is known.
    pending: Option<FlightFit>,
    /// Flights found.
    pub chips: u64,
}

impl ChipTracker {
    /// The ball track restarted (a kick, a touch, a reappearance) from these detections: a
    /// new kick, unless no flight is known yet and it lies within [`FLIGHT_DETECT_S`] of the
    /// last one, or later in the possible chip's first flight with its detections on that
    /// flight (within [`FLIGHT_GATE_M`]): the flat filter losing a flying ball restarts it.
    pub fn restart(&mut self, t_first: f64, points: &[Projected], sigma_m: f64) {
        let same_kick = self.hop.is_none()
            && self.kick_t.is_some_and(|kick| {
                t_first - kick <= FLIGHT_DETECT_S
                    || (self.in_first_flight(t_first)
                        && self.pending.is_some_and(|fit| {
                            points
                                .iter()
                                .all(|p| (fit.predict(p) - p.pos).norm() <= FLIGHT_GATE_M)
                        }))
            });
        if !same_kick {
            self.kick_t = Some(t_first);
            self.points.clear();
            self.pending = None;
        }
        self.hop = None;
        for p in points {
            self.push_point(*p);
        }
        self.try_chip(sigma_m);
    }

    /// Forgets the flight (the track was lost).
    pub fn reset(&mut self) {
        *self = ChipTracker {
            chips: self.chips,
            ..ChipTracker::default()
        };
    }

    fn push_point(&mut self, p: Projected) {
        // A restart hands over its candidate's detections, some of which came in as outliers.
        if self
            .points
            .iter()
            .rev()
            .take(MAX_FLIGHT_POINTS)
            .any(|q| *q == p)
        {
            return;
        }
        if self.points.len() >= MAX_FLIGHT_POINTS {
            self.points.remove(0);
        }
        self.points.push(p);
    }

    /// Whether a flight is being followed.
    pub fn flying(&self) -> bool {
        self.hop.is_some()
    }

    /// Whether a detection at `t` falls within the decision window of the kick: within
    /// [`FLIGHT_DETECT_S`] of it, or later in the first flight of a possible chip (until the
    /// pending fit's landing, at most [`MAX_FLIGHT_S`] after the kick).
    fn in_first_flight(&self, t: f64) -> bool {
        let Some(kick_t) = self.kick_t else {
            return false;
        };
        t - kick_t <= FLIGHT_DETECT_S
            || (t - kick_t <= MAX_FLIGHT_S
                && self
                    .pending
                    .is_some_and(|fit| fit.possible_chip() && t <= fit.hop.landing_t()))
    }

    /// A detection the flat filter accepted. Returns `true` when it revealed a chip: the
    /// track follows the flight from now on.
    pub fn ground_point(&mut self, p: Projected, sigma_m: f64) -> bool {
        if self.hop.is_some() || !self.in_first_flight(p.t) {
            return false;
        }
        self.push_point(p);
        self.try_chip(sigma_m)
    }

    /// A detection the flat filter rejected (outside its gate). Within the kick's decision
    /// window ([`FLIGHT_DETECT_S`]) it still joins the flight fit: each camera sees a flying
    /// ball displaced away from itself, so the flat filter, following one camera's view,
    /// rejects the others' — the very detections whose disagreement shows the height. A false ball among them is
    /// left out by the fit ([`fit_flight_robust`]). Returns `true` when it revealed a chip.
    pub fn outlier_point(&mut self, p: Projected, sigma_m: f64) -> bool {
        self.ground_point(p, sigma_m)
    }

    /// Fits the kick's detections; a chip starts the flight. Returns whether it did.
    fn try_chip(&mut self, sigma_m: f64) -> bool {
        self.pending = fit_flight_robust(&self.points, sigma_m);
        let Some(fit) = self.pending else {
            return false;
        };
        let chip = fit.possible_chip()
            && fit.chi2_gain >= MIN_CHIP_CHI2_GAIN
            && fit.vz_sigma_mps <= MAX_VZ_SIGMA_MPS;
        if chip {
            self.hop = Some(fit.hop);
            self.pending = None;
            self.chips += 1;
        }
        chip
    }

    /// The hop in progress at `t` (bouncing on from the last fitted one), or the rolling
    /// hand-over when the bounces ended before `t`.
    pub fn state_at(&self, t: f64, model: &ChipModel) -> Option<FlightState> {
        let mut hop = self.hop?;
        loop {
            if t <= hop.landing_t() && hop.index < MAX_HOPS {
                let (pos, height_m) = hop.at(t);
                return Some(FlightState::Flying {
                    pos,
                    vel: hop.vel,
                    height_m,
                    apex_m: hop.apex_m(),
                    vz_mps: hop.vz - GRAVITY_MPS2 * (t - hop.t_ref),
                });
            }
            match hop.bounce(model).filter(|next| next.index < MAX_HOPS) {
                Some(next) => hop = next,
                None => {
                    let t_land = hop.landing_t();
                    let (pos, _) = hop.at(t_land);
                    let damping = if hop.index == 0 {
                        model.damping_xy_first_hop
                    } else {
                        model.damping_xy_other_hops
                    };
                    return Some(FlightState::Rolling {
                        t: t_land,
                        pos,
                        vel: hop.vel * damping,
                    });
                }
            }
        }
    }

    /// A detection while flying: taken (and the current hop refitted) when it lies within
    /// [`FLIGHT_GATE_M`] of the flight's projection. Returns whether it was taken.
    pub fn flight_point(&mut self, p: Projected, model: &ChipModel, sigma_m: f64) -> bool {
        let Some(mut hop) = self.hop else {
            return false;
        };
        // Move on to the hop the detection falls in; its own detections start afresh.
        while p.t > hop.landing_t() {
            let Some(next) = hop.bounce(model).filter(|next| next.index < MAX_HOPS) else {
                return false;
            };
            hop = next;
            self.points.clear();
        }
        self.hop = Some(hop);
        if (hop.project(p.t, &p.camera) - p.pos).norm() > FLIGHT_GATE_M {
            return false;
        }
        self.push_point(p);
        if let Some(fit) = fit_flight(&self.points, hop.index, sigma_m)
            && fit.rms_m <= FLIGHT_GATE_M / 2.0
            && fit.vz_sigma_mps <= MAX_VZ_SIGMA_MPS
        {
            // Keep the hop's own reference (its first detection after the landing).
            self.hop = Some(fit.hop);
        }
        true
    }

    /// Follows `hop` as if it had been found (for tests of the filters using this tracker).
    #[cfg(test)]
    pub fn set_hop_for_test(&mut self, hop: Hop) {
        self.hop = Some(hop);
    }

    /// Ends the flight (the ball rolls, or a contact restarted the track).
    pub fn land(&mut self) {
        self.hop = None;
        self.kick_t = None;
        self.pending = None;
        self.points.clear();
    }
}

#[cfg(test)]
#[path = "chip_tests.rs"]
mod tests;
