//! Per-camera ball offsets while a camera's calibration is not yet known. Until the camera
//! alignment has determined a camera's correction, that camera reports the ball with an
//! error of its own — constant over many frames, 1–2 cm on real fields and up to 4–5 cm
//! (ssl-rules PR #4, detection-practice.md §4) — on top of the detection noise. Several
//! cameras seeing one ball then disagree by that much at frame rate, which a filter that
//! takes them as unbiased reads as motion (the resting ball at the centre of four cameras of
//! `realism-11v11` "moved" at 2 m/s). Real trackers keep one ball filter per camera and fuse
//! them; here the ball filter's state is extended instead by each such camera's offset, a
//! random constant with prior N(0, σ²) per axis, σ from what the alignment's last solve
//! finds the camera to disagree with another by where the ball is ([`prior_sigma`]): a
//! detection of camera c measures position + offset_c. The joint covariance (position,
//! velocity and the offsets, one per axis, shared by x and y like [`AxisCov`]) decides how
//! each innovation is split: seen by one camera only, the ball's motion takes it (an offset
//! has no process noise, the ball has); seen by several at once, their disagreement goes to
//! the offsets. A camera's first detection is thus one uncertain by the calibration
//! disagreement, not a jump; velocities come from the motion of the ball, not from which
//! camera saw it; the position is where the cameras agree on average. An offset holds where
//! it was learnt and fades towards its prior as the ball moves ([`DECORRELATION_M`]). A
//! camera whose correction is determined, or that disagrees with none significantly, has no
//! offset.

use nalgebra::{DMatrix, Vector2};

use super::kalman::AxisCov;

/// Prior standard deviation (m, per axis) of an uncorrected camera's ball offset: the
/// realistic calibration disagreement of a still ball, 1–2 cm (ssl-rules PR #4); the worst,
/// 4–5 cm between two cameras, lies within the 99.9 % gate of their difference (σ√2 ≈ 28 mm,
/// gate 3.7 σ ≈ 105 mm, as [`super::camera_alignment::PAIR_GATE_M`]).
pub const CALIBRATION_SIGMA_M: f64 = 0.02;

/// Distance (m) over which an offset decorrelates: a camera's error is a rigid motion of its
/// image, so it changes across the image with the camera's rotation error; at the camera
/// alignment's prior of [`super::camera_alignment::PRIOR_ROTATION_RAD`] (0.02 rad, about a
/// degree) it changes by [`CALIBRATION_SIGMA_M`] over this distance.
pub const DECORRELATION_M: f64 = CALIBRATION_SIGMA_M / super::camera_alignment::PRIOR_ROTATION_RAD;

/// The camera that saw a ball detection, as far as the offsets are concerned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraView {
    pub id: u32,
    /// Prior standard deviation (m, per axis) of its offset, from [`prior_sigma`]; zero once
    /// the alignment has determined its correction (no offset then).
    pub sigma_m: f64,
}

/// The prior σ (per axis) of a camera's offset: half the `disagreement` the alignment's last
/// solve finds significant between it and another camera where the ball is (see
/// [`super::camera_alignment::CameraAlignment::disagreement`]; each of the two is off by
/// about half of it), as an RMS per axis, at most [`CALIBRATION_SIGMA_M`]. Zero (no offset)
/// when the alignment has `determined` the camera's correction, before its first solve (like
/// the corrections, the offsets wait for its evidence,
/// [`super::camera_alignment::MIN_PAIRS`] pairs), and when no disagreement is significant:
/// well-calibrated cameras are filtered as unbiased.
pub fn prior_sigma(determined: bool, disagreement: Option<f64>) -> f64 {
    match disagreement {
        Some(d) if !determined && d > 0.0 => {
            (d / 2.0 / std::f64::consts::SQRT_2).min(CALIBRATION_SIGMA_M)
        }
        _ => 0.0,
    }
}

/// The offsets of the cameras not yet determined, and their covariance with the track.
#[derive(Clone, Debug)]
pub struct CameraBiases {
    ids: Vec<u32>,
    means: Vec<Vector2<f64>>,
    /// Where each offset was last used (m): the ball's predicted position then.
    anchors: Vec<Vector2<f64>>,
    /// Covariance of the track's position with each offset.
    pos_cross: Vec<f64>,
    /// Covariance of the track's velocity with each offset.
    vel_cross: Vec<f64>,
    /// Covariance of the offsets.
    offsets: DMatrix<f64>,
}

impl Default for CameraBiases {
    fn default() -> Self {
        CameraBiases {
            ids: Vec::new(),
            means: Vec::new(),
            anchors: Vec::new(),
            pos_cross: Vec::new(),
            vel_cross: Vec::new(),
            offsets: DMatrix::zeros(0, 0),
        }
    }
}

/// The gains of one detection in the joint state.
#[derive(Clone, Debug)]
pub struct JointGain {
    /// The detection's camera, by index into the offsets.
    index: Option<usize>,
    /// Innovation variance.
    pub s: f64,
    /// Covariance of the innovation with position, velocity and each offset.
    g_pos: f64,
    g_vel: f64,
    g_offsets: Vec<f64>,
}

impl JointGain {
    pub fn k_pos(&self) -> f64 {
        self.g_pos / self.s
    }

    pub fn k_vel(&self) -> f64 {
        self.g_vel / self.s
    }
}

impl CameraBiases {
    /// The index of `view`'s offset: a new camera gets one with its prior, anchored at `pos`
    /// (see [`CameraBiases::moved_to`]); a determined one loses its own (the alignment
    /// corrects it now) and, like an unknown one, has none.
    pub fn index(&mut self, view: Option<CameraView>, pos: Vector2<f64>) -> Option<usize> {
        let view = view?;
        let found = self.ids.iter().position(|id| *id == view.id);
        let determined = view.sigma_m <= 0.0;
        match (found, determined) {
            (Some(i), true) => {
                self.remove(i);
                None
            }
            (Some(i), false) => Some(i),
            (None, true) => None,
            (None, false) => Some(self.add(view.id, pos, view.sigma_m)),
        }
    }

    /// The ball is (predicted) at `pos` when camera `index` sees it. Its offset is that of the
    /// camera's error where it last saw the ball; the further the ball has moved since, the
    /// less it tells: a first-order Gauss–Markov process over the distance moved `d`, the
    /// offset becoming α·offset + w with α = exp(−d / [`DECORRELATION_M`]) and w of variance
    /// (1 − α²)·`sigma_m`² (the camera's prior σ), so that it tends to the prior far from
    /// where it was learnt. A new offset is anchored at `pos`.
    pub fn moved_to(&mut self, index: Option<usize>, pos: Vector2<f64>, sigma_m: f64) {
        let Some(i) = index.filter(|i| *i < self.ids.len()) else {
            return;
        };
        let d = (pos - self.anchors[i]).norm();
        self.anchors[i] = pos;
        if d <= 0.0 {
            return;
        }
        let alpha = (-d / DECORRELATION_M).exp();
        self.means[i] *= alpha;
        self.pos_cross[i] *= alpha;
        self.vel_cross[i] *= alpha;
        for j in 0..self.ids.len() {
            if j != i {
                self.offsets[(i, j)] *= alpha;
                self.offsets[(j, i)] *= alpha;
            }
        }
        self.offsets[(i, i)] =
            alpha * alpha * self.offsets[(i, i)] + (1.0 - alpha * alpha) * sigma_m * sigma_m;
    }

    /// The offset to subtract from a detection of camera `index`.
    pub fn mean(&self, index: Option<usize>) -> Vector2<f64> {
        index
            .and_then(|i| self.means.get(i).copied())
            .unwrap_or_else(Vector2::zeros)
    }

    fn add(&mut self, id: u32, anchor: Vector2<f64>, sigma_m: f64) -> usize {
        let k = self.ids.len();
        self.ids.push(id);
        self.means.push(Vector2::zeros());
        self.anchors.push(anchor);
        self.pos_cross.push(0.0);
        self.vel_cross.push(0.0);
        let mut offsets = DMatrix::zeros(k + 1, k + 1);
        offsets.view_mut((0, 0), (k, k)).copy_from(&self.offsets);
        offsets[(k, k)] = sigma_m * sigma_m;
        self.offsets = offsets;
        k
    }

    fn remove(&mut self, i: usize) {
        self.ids.remove(i);
        self.means.remove(i);
        self.anchors.remove(i);
        self.pos_cross.remove(i);
        self.vel_cross.remove(i);
        self.offsets = self.offsets.clone().remove_row(i).remove_column(i);
    }

    /// The track restarts from a least-squares line through detections whose offsets were
    /// removed: `points` gives each one's camera and its weights in the fitted position and
    /// velocity (both linear in the detections), so the fit depends on those offsets as
    /// −Σ weight · offset: that is its covariance with the offsets, and their uncertainty adds
    /// to `cov`, the fit's own.
    pub fn restart(&mut self, cov: &mut AxisCov, points: &[(Option<u32>, f64, f64)]) {
        let indexed: Vec<(usize, f64, f64)> = points
            .iter()
            .filter_map(|(id, a, w)| {
                let i = self.ids.iter().position(|x| Some(*x) == *id)?;
                Some((i, *a, *w))
            })
            .collect();
        for j in 0..self.ids.len() {
            self.pos_cross[j] = -indexed
                .iter()
                .map(|(i, a, _)| a * self.offsets[(*i, j)])
                .sum::<f64>();
            self.vel_cross[j] = -indexed
                .iter()
                .map(|(i, _, w)| w * self.offsets[(*i, j)])
                .sum::<f64>();
        }
        for (i, a, w) in &indexed {
            for (l, b, u) in &indexed {
                let c = self.offsets[(*i, *l)];
                cov.pp += a * b * c;
                cov.pv += a * u * c;
                cov.vv += w * u * c;
            }
        }
    }

    /// The track's covariance was replaced by one that does not depend on the offsets.
    pub fn decouple(&mut self) {
        self.pos_cross.fill(0.0);
        self.vel_cross.fill(0.0);
    }

    /// The track moves on by `dt` (its own covariance is predicted by [`AxisCov::predict`]).
    pub fn predict(&mut self, dt: f64) {
        if dt <= 0.0 {
            return;
        }
        for (p, v) in self.pos_cross.iter_mut().zip(&self.vel_cross) {
            *p += dt * v;
        }
    }

    /// The gains of a detection of camera `index` (variance `r`) given the track's predicted
    /// covariance `cov`.
    pub fn gain(&self, cov: &AxisCov, index: Option<usize>, r: f64) -> JointGain {
        let cross = |v: &[f64]| index.and_then(|i| v.get(i).copied()).unwrap_or(0.0);
        let g_offsets: Vec<f64> = (0..self.ids.len())
            .map(|j| self.pos_cross[j] + index.map_or(0.0, |i| self.offsets[(j, i)]))
            .collect();
        let g_pos = cov.pp + cross(&self.pos_cross);
        let g_vel = cov.pv + cross(&self.vel_cross);
        let s = g_pos + index.map_or(0.0, |i| g_offsets[i]) + r;
        JointGain {
            index,
            s,
            g_pos,
            g_vel,
            g_offsets,
        }
    }

    /// Applies a taken detection: the covariances (the track's `cov` included) shrink, and
    /// each offset takes its share of the `innovation`.
    pub fn update(&mut self, cov: &mut AxisCov, gain: &JointGain, innovation: Vector2<f64>) {
        let JointGain {
            s,
            g_pos,
            g_vel,
            ref g_offsets,
            ..
        } = *gain;
        cov.pp -= g_pos * g_pos / s;
        cov.pv -= g_pos * g_vel / s;
        cov.vv -= g_vel * g_vel / s;
        for (j, g) in g_offsets.iter().enumerate() {
            self.means[j] += innovation * (g / s);
            self.pos_cross[j] -= g_pos * g / s;
            self.vel_cross[j] -= g_vel * g / s;
            for (l, h) in g_offsets.iter().enumerate() {
                self.offsets[(j, l)] -= g * h / s;
            }
        }
        debug_assert!(gain.index.is_none_or(|i| i < self.ids.len()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(id: u32) -> Option<CameraView> {
        Some(CameraView {
            id,
            sigma_m: CALIBRATION_SIGMA_M,
        })
    }

    /// A resting ball seen by two cameras that disagree by 40 mm: the offsets take the
    /// disagreement, the position is their average.
    #[test]
    fn two_cameras_that_disagree_share_the_difference() {
        let mut biases = CameraBiases::default();
        let mut cov = AxisCov::diagonal(1e-4, 1e-2);
        let mut pos = Vector2::zeros();
        let r = 4e-6;
        for k in 0..400 {
            let (id, z) = if k % 2 == 0 {
                (0, Vector2::new(0.02, 0.0))
            } else {
                (1, Vector2::new(-0.02, 0.0))
            };
            let index = biases.index(view(id), Vector2::zeros());
            biases.predict(0.008);
            cov.predict(0.008, 0.01);
            let gain = biases.gain(&cov, index, r);
            let innovation = z - biases.mean(index) - pos;
            pos += innovation * gain.k_pos();
            biases.update(&mut cov, &gain, innovation);
        }
        assert!(pos.norm() < 0.002, "{pos:?}");
        let a = biases.mean(biases.ids.iter().position(|id| *id == 0));
        assert!((a.x - 0.02).abs() < 0.002, "{a:?}");
        // Once camera 0 is determined its offset goes.
        let determined = Some(CameraView {
            id: 0,
            sigma_m: prior_sigma(true, Some(0.03)),
        });
        assert_eq!(biases.index(determined, Vector2::zeros()), None);
        assert_eq!(biases.ids, vec![1]);
        assert_eq!(biases.offsets.nrows(), 1);
    }
}
