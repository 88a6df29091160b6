//! Camera seams: each camera's calibration is a little off (real fields: 1–2 cm, up to
//! 4–5 cm; ssl-rules PR #4, detection-practice.md §4), so an object in the overlap of two
//! cameras is reported twice, a few centimetres apart, and jumps when it crosses the seam.
//!
//! Every robot seen by two cameras gives one observation of how the two disagree: a detection
//! of camera b is paired with camera a's position at the same instant, interpolated between
//! the two detections of camera a that bracket it (at most [`INTERPOLATE_MAX_S`] apart), so
//! the pair needs no velocity estimate. A ball at rest seen by two cameras within
//! [`PAIR_WINDOW_S`] is one too. Each camera c gets a small rigid correction — a shift d_c
//! and a rotation θ_c about the camera's own position o_c (from the calibration):
//! p ↦ p + d_c + θ_c·J(p − o_c), J the quarter turn — and the corrections are the
//! least-squares solution making all observations agree. What the overlaps cannot tell (all cameras shifted or turned
//! together) is pinned by a weak prior towards zero, so the corrections have zero mean: the
//! field is where the cameras agree on average. The solve (3 unknowns per camera) runs once
//! per [`SOLVE_EVERY_S`] of capture time from sums accumulated over the whole game, so
//! memory stays constant.

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use nalgebra::{DMatrix, DVector, Vector2, Vector3};

/// Two detections of a resting ball by two cameras form a pair when they are at most this far
/// apart in time (s): one camera frame at 60 Hz.
pub const PAIR_WINDOW_S: f64 = 0.017;
/// Longest interval (s) between two detections of one robot by one camera across which its
/// position is interpolated to pair it with another camera's detection in between: two
/// camera frames at 60 Hz (one frame dropped). A robot accelerating at 4 m/s² (more than the
/// 3 m/s² SSL robots use, executor-practice.md) departs from the straight line by at most
/// a·Δt²/8 = 0.6 mm over it, a seventh of one pair's σ ([`PAIR_SIGMA_M`]). Extrapolating with
/// the filter's velocity instead, which lags when a robot accelerates, left the realism log's
/// vision robots at 8.55 mm against 7.31 mm (docs/world.md, "Camera seams").
pub const INTERPOLATE_MAX_S: f64 = 0.034;
/// Recent detections kept per robot for the interpolation: every camera over
/// [`INTERPOLATE_MAX_S`] (eight cameras × three frames), bounded whatever the input.
const MAX_ROBOT_HISTORY: usize = 32;
/// Pairs whose detections disagree by more than this (m) are not the same robot (or one of
/// them is a misread): 0.1 m, twice the worst real calibration disagreement.
pub const PAIR_GATE_M: f64 = 0.1;
/// Corrections are solved again after this much capture time (s).
pub const SOLVE_EVERY_S: f64 = 1.0;
/// Pairs needed before the first solve: enough to average the detection noise (4 mm per
/// pair) below 1 mm for every seam.
pub const MIN_PAIRS: u64 = 200;
/// Prior standard deviation of one camera's shift (m) and rotation (rad): weak against the
/// data (a few centimetres and about a degree), it only fixes what no overlap observes.
pub const PRIOR_SHIFT_M: f64 = 0.05;
/// See [`PRIOR_SHIFT_M`].
pub const PRIOR_ROTATION_RAD: f64 = 0.02;
/// One observation's standard deviation (m): two robot detections of σ = 3 mm each.
pub const PAIR_SIGMA_M: f64 = 0.0042;
/// A camera is corrected only once the standard deviation of its correction is at most this
/// (m): a third of one detection's σ (3 mm), so a correction that is still uncertain adds at
/// most 5 % in quadrature to a clean camera's error instead of moving it by millimetres.
pub const MAX_CORRECTION_SIGMA_M: f64 = 0.001;
/// A correction smaller than this (m) is not applied: three standard deviations of the
/// estimate ([`MAX_CORRECTION_SIGMA_M`]), so a well-calibrated camera, whose estimate is
/// noise, is left as it is; the miscalibrations this is for are 1–5 cm.
pub const MIN_CORRECTION_M: f64 = 3.0 * MAX_CORRECTION_SIGMA_M;

/// A ball has moved less than [`REST_TOLERANCE_M`] over this long (s) to be at rest: five
/// camera frames at 60 Hz.
pub const REST_BASELINE_S: f64 = 0.083;
/// See [`REST_BASELINE_S`] (m): three σ of the difference of two ball detections (σ = 2 mm
/// each), so a resting ball passes and a ball faster than 0.1 m/s does not; paired over one
/// frame (17 ms) such a ball moves less than 2 mm.
pub const REST_TOLERANCE_M: f64 = 0.0085;
/// Ball detections kept per camera for the rest test: a camera frame may hold a few balls
/// (false detections, a spare ball) over the baseline's six frames.
const MAX_BALL_HISTORY: usize = 24;

/// One camera's correction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Correction {
    pub shift: Vector2<f64>,
    pub rotation_rad: f64,
    /// The camera position on the field (m), the centre of the rotation.
    pub centre: Vector2<f64>,
}

impl Correction {
    /// A position seen by this camera, corrected.
    pub fn apply(&self, pos: Vector2<f64>) -> Vector2<f64> {
        let r = pos - self.centre;
        pos + self.shift + Vector2::new(-r.y, r.x) * self.rotation_rad
    }
}

/// The last detection of one robot.
#[derive(Clone, Copy, Debug)]
struct Seen {
    camera: u32,
    t: f64,
    pos: Vector2<f64>,
}

/// Estimates and applies the camera corrections.
#[derive(Debug, Default)]
pub struct CameraAlignment {
    /// Camera centres (m) by id; only cameras with a known position are corrected.
    centres: BTreeMap<u32, Vector2<f64>>,
    /// Normal equations over (shift x, shift y, rotation) per camera, in `centres` order.
    normal: Option<(DMatrix<f64>, DVector<f64>)>,
    /// Recent raw detections of each robot, in capture order, every camera; robots not seen
    /// within [`INTERPOLATE_MAX_S`] are dropped once per [`SOLVE_EVERY_S`], so misread or
    /// garbage ids do not accumulate.
    robot_seen: BTreeMap<(u8, u32), VecDeque<Seen>>,
    last_prune_t: Option<f64>,
    /// The last resting ball detection.
    ball_last: Option<Seen>,
    /// Recent ball detections (time, position) by camera, for the rest test.
    ball_seen: BTreeMap<u32, VecDeque<(f64, Vector2<f64>)>>,
    pairs: u64,
    last_solve_t: Option<f64>,
    corrections: BTreeMap<u32, Correction>,
    /// Cameras whose correction is known to [`MAX_CORRECTION_SIGMA_M`] (applied or not).
    determined: BTreeSet<u32>,
    /// The last solve's parameters and their covariance (gauge removed).
    solution: Option<(DVector<f64>, DMatrix<f64>)>,
}

impl CameraAlignment {
    /// Uses these camera positions (from the geometry calibration). A new camera set starts
    /// the estimate afresh.
    pub fn set_cameras(&mut self, cameras: &BTreeMap<u32, Vector3<f64>>) {
        let centres: BTreeMap<u32, Vector2<f64>> =
            cameras.iter().map(|(id, p)| (*id, p.xy())).collect();
        if centres != self.centres {
            *self = CameraAlignment {
                centres,
                ..CameraAlignment::default()
            };
        }
    }

    /// Pairs observed so far.
    pub fn pairs(&self) -> u64 {
        self.pairs
    }

    /// The current corrections by camera id.
    pub fn corrections(&self) -> &BTreeMap<u32, Correction> {
        &self.corrections
    }

    /// Whether the correction of `camera` is known to [`MAX_CORRECTION_SIGMA_M`]: its
    /// detections (corrected when the correction is significant) then agree with the other
    /// cameras' to within a third of one detection's σ.
    pub fn determined(&self, camera: u32) -> bool {
        self.determined.contains(&camera)
    }

    /// How far apart (m) a camera whose correction is not determined and the camera it
    /// disagrees with most see a point at `pos`, by the last solve: the largest difference of
    /// their estimated corrections there that is significant — at least three standard
    /// deviations of that difference (from the solve's covariance) and at least
    /// [`MIN_CORRECTION_M`]; 0 when none is. Differences at a point are what the overlaps
    /// observe directly (a ball resting where four cameras meet pins them within seconds),
    /// while each camera's own correction waits for overlaps all along its seams. `None`
    /// before the first solve, and for a determined camera, whose remaining error is below
    /// [`MAX_CORRECTION_SIGMA_M`].
    pub fn disagreement(&self, camera: u32, pos: Vector2<f64>) -> Option<f64> {
        if self.determined.contains(&camera) {
            return None;
        }
        let (x, covariance) = self.solution.as_ref()?;
        let c = self.centres.keys().position(|id| *id == camera)?;
        // d(correction at pos)/d(shift x, shift y, rotation) of camera k, per axis.
        let jacobian = |k: usize| {
            let r = pos - self.centre(k);
            [[1.0, 0.0, -r.y], [0.0, 1.0, r.x]]
        };
        let mut largest = 0.0f64;
        for d in (0..self.centres.len()).filter(|d| *d != c) {
            let (jc, jd) = (jacobian(c), jacobian(d));
            let mut diff2 = 0.0;
            let mut var = 0.0;
            for axis in 0..2 {
                let terms: Vec<(usize, f64)> = (0..3)
                    .map(|p| (3 * c + p, jc[axis][p]))
                    .chain((0..3).map(|p| (3 * d + p, -jd[axis][p])))
                    .collect();
                let mean: f64 = terms.iter().map(|(i, a)| a * x[*i]).sum();
                diff2 += mean * mean;
                for (i, a) in &terms {
                    for (j, b) in &terms {
                        var += a * b * covariance[(*i, *j)];
                    }
                }
            }
            let diff = diff2.sqrt();
            if diff >= MIN_CORRECTION_M.max(3.0 * var.max(0.0).sqrt()) {
                largest = largest.max(diff);
            }
        }
        Some(largest)
    }

    /// A detection of `camera` corrected (unchanged until corrections are solved).
    pub fn correct(&self, camera: u32, pos: Vector2<f64>) -> Vector2<f64> {
        self.corrections.get(&camera).map_or(pos, |c| c.apply(pos))
    }

    /// The heading correction (rad) of `camera`.
    pub fn rotation(&self, camera: u32) -> f64 {
        self.corrections
            .get(&camera)
            .map_or(0.0, |c| c.rotation_rad)
    }

    /// Takes one raw ball detection: a ball at rest seen by two cameras is a pair like a
    /// robot's (the ball at the centre before a kick-off is in the overlap of four cameras).
    /// The ball is at rest for a camera when that camera saw it within
    /// [`REST_TOLERANCE_M`] of here [`REST_BASELINE_S`] before; the pair then needs no
    /// velocity. Balls in motion are left to the robots: their velocity is what the
    /// corrections are needed for.
    pub fn observe_ball(&mut self, camera: u32, t: f64, pos: Vector2<f64>) {
        let history = self.ball_seen.entry(camera).or_default();
        history.retain(|(seen_t, _)| t - seen_t <= REST_BASELINE_S + PAIR_WINDOW_S);
        let at_rest = history.iter().any(|(seen_t, seen)| {
            t - seen_t >= REST_BASELINE_S && (pos - seen).norm() <= REST_TOLERANCE_M
        });
        if history.len() < MAX_BALL_HISTORY {
            history.push_back((t, pos));
        }
        if !at_rest {
            return;
        }
        if let Some(prev) = self.ball_last
            && prev.camera != camera
            && t - prev.t <= PAIR_WINDOW_S
            && (pos - prev.pos).norm() <= PAIR_GATE_M
        {
            self.add_pair_by_id(camera, pos, prev.camera, prev.pos);
        }
        self.ball_last = Some(Seen { camera, t, pos });
        self.solve_when_due(t);
    }

    /// Takes one raw robot detection (`robot` = team and id packed); detections must come in
    /// capture order. Every detection of another camera since this camera's previous one (at
    /// most [`INTERPOLATE_MAX_S`] before) is paired with this camera's view interpolated to
    /// its time.
    pub fn observe(&mut self, robot: (u8, u32), camera: u32, t: f64, pos: Vector2<f64>) {
        let history = self.robot_seen.entry(robot).or_default();
        history.retain(|seen| t - seen.t <= INTERPOLATE_MAX_S);
        let previous = history
            .iter()
            .rev()
            .find(|seen| seen.camera == camera)
            .copied();
        let mut pairs = Vec::new();
        if let Some(before) = previous
            && t > before.t
        {
            for other in history
                .iter()
                .filter(|seen| seen.camera != camera && seen.t > before.t)
            {
                let along = (other.t - before.t) / (t - before.t);
                let here = before.pos + (pos - before.pos) * along;
                if (other.pos - here).norm() <= PAIR_GATE_M {
                    pairs.push((other.camera, other.pos, here));
                }
            }
        }
        if history.len() >= MAX_ROBOT_HISTORY {
            history.pop_front();
        }
        history.push_back(Seen { camera, t, pos });
        for (other_camera, other_pos, here) in pairs {
            self.add_pair_by_id(other_camera, other_pos, camera, here);
        }
        self.solve_when_due(t);
    }

    /// Solves once [`MIN_PAIRS`] are in, then every [`SOLVE_EVERY_S`] of capture time; drops
    /// the robots not seen lately on the same cadence.
    fn solve_when_due(&mut self, t: f64) {
        if self
            .last_prune_t
            .is_none_or(|last| t - last >= SOLVE_EVERY_S)
        {
            self.robot_seen.retain(|_, history| {
                history
                    .back()
                    .is_some_and(|seen| t - seen.t <= INTERPOLATE_MAX_S)
            });
            self.last_prune_t = Some(t);
        }
        let due = self
            .last_solve_t
            .is_none_or(|last| t - last >= SOLVE_EVERY_S);
        if due && self.pairs >= MIN_PAIRS {
            self.solve();
            self.last_solve_t = Some(t);
        }
    }

    /// Camera `a` saw `p` and camera `b` saw `q` of the same point (cameras by id; a camera
    /// without a known position is not corrected and gives no pair).
    fn add_pair_by_id(&mut self, a: u32, p: Vector2<f64>, b: u32, q: Vector2<f64>) {
        let index = |id: u32| self.centres.keys().position(|c| *c == id);
        if let (Some(a), Some(b)) = (index(a), index(b)) {
            self.add_pair(a, p, b, q);
        }
    }

    fn centre(&self, index: usize) -> Vector2<f64> {
        self.centres
            .values()
            .nth(index)
            .copied()
            .unwrap_or_default()
    }

    /// Camera `a` saw `p`, camera `b` saw `q`, of the same point: f_a(p) = f_b(q).
    fn add_pair(&mut self, a: usize, p: Vector2<f64>, b: usize, q: Vector2<f64>) {
        let n = 3 * self.centres.len();
        let (oa, ob) = (self.centre(a), self.centre(b));
        let (normal, rhs) = self
            .normal
            .get_or_insert_with(|| (DMatrix::zeros(n, n), DVector::zeros(n)));
        let (ra, rb) = (p - oa, q - ob);
        // Row x: dxa − dxb − θa·ra.y + θb·rb.y = −(p.x − q.x); row y likewise.
        let rows = [
            (
                [3 * a, 3 * b, 3 * a + 2, 3 * b + 2],
                [1.0, -1.0, -ra.y, rb.y],
                q.x - p.x,
            ),
            (
                [3 * a + 1, 3 * b + 1, 3 * a + 2, 3 * b + 2],
                [1.0, -1.0, ra.x, -rb.x],
                q.y - p.y,
            ),
        ];
        for (cols, coeffs, y) in rows {
            for (i, ci) in cols.iter().zip(coeffs) {
                for (j, cj) in cols.iter().zip(coeffs) {
                    normal[(*i, *j)] += ci * cj;
                }
                rhs[*i] += ci * y;
            }
        }
        self.pairs += 1;
    }

    fn solve(&mut self) {
        let Some((normal, rhs)) = &self.normal else {
            return;
        };
        let mut system = normal.clone();
        let shift_prior = (PAIR_SIGMA_M / PRIOR_SHIFT_M).powi(2);
        let rotation_prior = (PAIR_SIGMA_M / PRIOR_ROTATION_RAD).powi(2);
        for k in 0..self.centres.len() {
            system[(3 * k, 3 * k)] += shift_prior;
            system[(3 * k + 1, 3 * k + 1)] += shift_prior;
            system[(3 * k + 2, 3 * k + 2)] += rotation_prior;
        }
        let Some(cholesky) = system.cholesky() else {
            return;
        };
        let x = cholesky.solve(rhs);
        let covariance = gauge_free(&cholesky.inverse(), &self.centres) * PAIR_SIGMA_M.powi(2);
        let levers = levers(normal);
        self.determined = self
            .centres
            .keys()
            .enumerate()
            .filter(|(k, _)| determined(&covariance, k * 3, levers[*k]))
            .map(|(_, id)| *id)
            .collect();
        let correction = |k: usize, centre: Vector2<f64>| Correction {
            shift: Vector2::new(x[3 * k], x[3 * k + 1]),
            rotation_rad: x[3 * k + 2],
            centre,
        };
        self.corrections = self
            .centres
            .iter()
            .enumerate()
            .filter(|(k, (id, _))| {
                self.determined.contains(id) && significant(&x, k * 3, levers[*k])
            })
            .map(|(k, (id, centre))| (*id, correction(k, *centre)))
            .collect();
        self.solution = Some((x, covariance));
    }
}

/// Whether a camera's correction (its parameters from index `i` of the solution `x`) moves
/// its detections by at least [`MIN_CORRECTION_M`] (shift and rotation at the RMS distance
/// `lever_m` of its observations, combined as an RMS).
fn significant(x: &DVector<f64>, i: usize, lever_m: f64) -> bool {
    let shift_m2 = x[i] * x[i] + x[i + 1] * x[i + 1];
    let turn_m = x[i + 2] * lever_m;
    (shift_m2 + turn_m * turn_m).sqrt() >= MIN_CORRECTION_M
}

/// The RMS distance (m) of each camera's observations from its centre, from the normal
/// equations (its rotation's diagonal is Σ|r|², its shift's the number of observations).
fn levers(normal: &DMatrix<f64>) -> Vec<f64> {
    (0..normal.nrows() / 3)
        .map(|k| {
            let pairs = normal[(3 * k, 3 * k)];
            if pairs > 0.0 {
                (normal[(3 * k + 2, 3 * k + 2)] / pairs).sqrt()
            } else {
                0.0
            }
        })
        .collect()
}

/// The covariance without its gauge: moving or turning the whole field (all cameras
/// together) changes no disagreement, so only the prior pins it; that part is removed by
/// projecting the parameters orthogonally to the three rigid motions of the field (a shift
/// in x, in y, and a turn φ about the origin: θ_c = φ, d_c = φ·J·o_c).
fn gauge_free(covariance: &DMatrix<f64>, centres: &BTreeMap<u32, Vector2<f64>>) -> DMatrix<f64> {
    let n = 3 * centres.len();
    let mut gauge = DMatrix::zeros(n, 3);
    for (k, o) in centres.values().enumerate() {
        gauge[(3 * k, 0)] = 1.0;
        gauge[(3 * k + 1, 1)] = 1.0;
        gauge[(3 * k, 2)] = -o.y;
        gauge[(3 * k + 1, 2)] = o.x;
        gauge[(3 * k + 2, 2)] = 1.0;
    }
    let gram = gauge.transpose() * &gauge;
    let Some(gram_inverse) = gram.try_inverse() else {
        return covariance.clone();
    };
    let projection = DMatrix::identity(n, n) - &gauge * gram_inverse * gauge.transpose();
    &projection * covariance * projection.transpose()
}

/// Whether a camera's correction (its parameters from index `i` of the gauge-free
/// `covariance`) is known to within [`MAX_CORRECTION_SIGMA_M`]: both shifts, and the rotation
/// at the RMS distance `lever_m` of its observations from the camera. Few pairs along one
/// short stretch of a seam leave the rotation and the shift along the seam free: such a
/// camera stays uncorrected until more of its overlaps are seen.
fn determined(covariance: &DMatrix<f64>, i: usize, lever_m: f64) -> bool {
    let limit_m2 = MAX_CORRECTION_SIGMA_M * MAX_CORRECTION_SIGMA_M;
    covariance[(i, i)] <= limit_m2
        && covariance[(i + 1, i + 1)] <= limit_m2
        && covariance[(i + 2, i + 2)] * lever_m * lever_m <= limit_m2
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four cameras in a 2 × 2 grid over a 9 × 6 m field, 300 mm overlaps.
    fn cameras() -> BTreeMap<u32, Vector3<f64>> {
        [(-2.25, -1.5), (2.25, -1.5), (-2.25, 1.5), (2.25, 1.5)]
            .iter()
            .enumerate()
            .map(|(i, (x, y))| (i as u32, Vector3::new(*x, *y, 4.0)))
            .collect()
    }

    /// Each camera's (unknown) error, with zero mean as the estimate assumes.
    fn errors() -> [Correction; 4] {
        let e = |x, y, r, c: (f64, f64)| Correction {
            shift: Vector2::new(x, y),
            rotation_rad: r,
            centre: Vector2::new(c.0, c.1),
        };
        [
            e(0.012, -0.008, 0.004, (-2.25, -1.5)),
            e(-0.010, 0.006, -0.003, (2.25, -1.5)),
            e(0.004, 0.010, -0.005, (-2.25, 1.5)),
            e(-0.006, -0.008, 0.004, (2.25, 1.5)),
        ]
    }

    /// Robot 1 drives along the seam y = 0, robot 2 along x = 0 (up to 3 m/s).
    fn truth(robot: u32, t: f64) -> Vector2<f64> {
        let s = (0.78 * t).sin();
        if robot == 1 {
            Vector2::new(4.0 * s, 0.1 * (4.2 * t).cos())
        } else {
            Vector2::new(0.1 * (3.0 * t).sin(), 2.8 * s)
        }
    }

    /// What camera `c` reports of a point: the inverse of its correction.
    fn seen(c: usize, p: Vector2<f64>) -> Vector2<f64> {
        p - (errors()[c].apply(p) - p)
    }

    /// Robots 1 and 2 on `path` for `frames` frames at 60 Hz, each seen by the two cameras
    /// whose overlap it is in, the second 8 ms after the first; with `drop_every` the first
    /// camera's frames with `i % drop_every == 0` are dropped. Returns how far apart the raw
    /// views were at most.
    fn drive_along_seams(
        alignment: &mut CameraAlignment,
        path: impl Fn(u32, f64) -> Vector2<f64>,
        frames: u32,
        drop_every: Option<u32>,
    ) -> f64 {
        let mut worst_raw = 0.0f64;
        for i in 0..frames {
            let t = f64::from(i) / 60.0;
            for robot in [1u32, 2] {
                let (p, q) = (path(robot, t), path(robot, t + 0.008));
                let (a, b) = match robot {
                    1 if p.x > 0.0 => (1, 3),
                    1 => (0, 2),
                    _ if p.y > 0.0 => (2, 3),
                    _ => (0, 1),
                };
                worst_raw = worst_raw.max((seen(a, p) - seen(b, p)).norm());
                if drop_every.is_none_or(|n| i % n != 0) {
                    alignment.observe((0, robot), a as u32, t, seen(a, p));
                }
                alignment.observe((0, robot), b as u32, t + 0.008, seen(b, q));
            }
        }
        worst_raw
    }

    /// Every camera's correction within [`MAX_CORRECTION_SIGMA_M`] and 0.5 mrad of its error
    /// (the errors have zero mean shift and turn, but not exactly zero common turn about the
    /// field's centre, about 0.3 mrad here, which no overlap observes).
    fn assert_errors_recovered(alignment: &CameraAlignment) {
        for (id, error) in errors().iter().enumerate() {
            let c = alignment.corrections()[&(id as u32)];
            assert!(
                (c.shift - error.shift).norm() < MAX_CORRECTION_SIGMA_M,
                "camera {id}: {c:?}"
            );
            assert!(
                (c.rotation_rad - error.rotation_rad).abs() < 0.0005,
                "camera {id}: {c:?}"
            );
        }
    }

    #[test]
    fn seams_are_closed_and_positions_corrected() {
        let mut alignment = CameraAlignment::default();
        alignment.set_cameras(&cameras());
        let worst_raw = drive_along_seams(&mut alignment, truth, 3000, None);
        assert!(alignment.pairs() > 5000);
        assert!(worst_raw > 0.02, "the cameras disagree by {worst_raw}");
        assert_errors_recovered(&alignment);
        // A point in the overlap of all four: every corrected view lies within 2 mm of it
        // (below one detection's σ of 3 mm).
        let p = Vector2::new(0.05, -0.05);
        for c in 0..4 {
            let v = alignment.correct(c as u32, seen(c, p));
            assert!((v - p).norm() < 0.002, "camera {c}: {v:?}");
        }
    }

    /// Robots that brake and accelerate at up to 3 m/s² along the seams, every tenth frame of
    /// the first camera dropped: the pairs interpolate the first camera's view, so they need
    /// no velocity, and the errors are recovered as well as from smooth driving. A gap longer
    /// than [`INTERPOLATE_MAX_S`] gives no pair.
    #[test]
    fn pairs_interpolate_accelerating_robots_and_skip_long_gaps() {
        let mut alignment = CameraAlignment::default();
        alignment.set_cameras(&cameras());
        // x(t) = 3 sin(t), y or x across the seam: |acceleration| up to 3 m/s².
        let path = |robot: u32, t: f64| {
            let s = 3.0 * t.sin();
            if robot == 1 {
                Vector2::new(s, 0.05 * t.cos())
            } else {
                Vector2::new(0.05 * t.cos(), 0.9 * s)
            }
        };
        drive_along_seams(&mut alignment, path, 6000, Some(10));
        assert_errors_recovered(&alignment);
        // One robot seen by camera 0, then by camera 1, then by camera 0 again 50 ms later.
        let mut gap = CameraAlignment::default();
        gap.set_cameras(&cameras());
        for k in 0..300 {
            let t = f64::from(k);
            gap.observe((0, 1), 0, t, Vector2::new(0.0, -1.5));
            gap.observe((0, 1), 1, t + 0.02, Vector2::new(0.0, -1.5));
            gap.observe((0, 1), 0, t + 0.05, Vector2::new(0.0, -1.5));
        }
        assert_eq!(gap.pairs(), 0);
        // A new id every frame (misreads, garbage): at most one prune interval's ids are kept,
        // the 60 frames of one second at 60 Hz, plus the one a prune keeps and the frame at
        // which the next falls due.
        for k in 0..6000u32 {
            gap.observe(
                (1, k),
                0,
                400.0 + f64::from(k) / 60.0,
                Vector2::new(0.0, 1.0),
            );
        }
        assert!(
            gap.robot_seen.len() <= 62,
            "{} robots kept",
            gap.robot_seen.len()
        );
    }

    #[test]
    fn a_resting_ball_pairs_and_a_rolling_one_does_not() {
        let mut alignment = CameraAlignment::default();
        alignment.set_cameras(&cameras());
        // At rest on the seam of cameras 0 and 1, seen 15 mm apart by the two.
        for i in 0..60 {
            let t = f64::from(i) / 60.0;
            alignment.observe_ball(0, t, Vector2::new(0.015, -1.5));
            alignment.observe_ball(1, t + 0.008, Vector2::new(0.0, -1.5));
        }
        let resting = alignment.pairs();
        assert!(resting > 90, "{resting} pairs");
        // Kicked away and rolling at 1 m/s along the seam: no pairs.
        for i in 60..120 {
            let t = f64::from(i) / 60.0;
            let y = -1.4 + (t - 1.0);
            alignment.observe_ball(0, t, Vector2::new(0.015, y));
            alignment.observe_ball(1, t + 0.008, Vector2::new(0.0, y + 0.008));
        }
        assert_eq!(alignment.pairs(), resting);
    }

    #[test]
    fn a_resting_ball_where_four_cameras_meet_shows_their_disagreement_there() {
        let mut alignment = CameraAlignment::default();
        alignment.set_cameras(&cameras());
        let errors = errors();
        let p = Vector2::new(0.0, 0.0);
        for i in 0..180 {
            let t = f64::from(i) / 60.0;
            for c in 0..4 {
                alignment.observe_ball(c as u32, t + 0.004 * c as f64, seen(c, p));
            }
        }
        // One point pins the differences there, not the corrections (nor their rotations).
        assert!(alignment.pairs() > MIN_PAIRS);
        assert!((0..4).all(|c| !alignment.determined(c)));
        assert!(alignment.corrections().is_empty());
        for c in 0..4 {
            let want = (0..4)
                .map(|d| (errors[c].apply(p) - errors[d].apply(p)).norm())
                .fold(0.0, f64::max);
            let got = alignment.disagreement(c as u32, p).unwrap();
            assert!((got - want).abs() < 0.001, "camera {c}: {got} vs {want}");
            // Far from the ball the solve knows nothing significant.
            let far = alignment.disagreement(c as u32, Vector2::new(-4.0, 2.5));
            assert_eq!(far, Some(0.0), "camera {c}");
        }
    }

    #[test]
    fn nothing_changes_without_overlap_data() {
        let mut alignment = CameraAlignment::default();
        alignment.set_cameras(&cameras());
        for i in 0..100 {
            let t = f64::from(i) / 60.0;
            alignment.observe((0, 1), 0, t, Vector2::new(-2.0, -1.0));
        }
        assert_eq!(alignment.pairs(), 0);
        let p = Vector2::new(-2.0, -1.0);
        assert_eq!(alignment.correct(0, p), p);
    }
}
