//! The covariance of a one-axis position/velocity Kalman filter with a white-acceleration
//! process model. The ball and robot filters treat x and y as independent axes with equal,
//! isotropic noise, so one [`AxisCov`] serves both axes (and a second one the orientation);
//! this keeps every update to a handful of multiplications.

/// Covariance `[[pp, pv], [pv, vv]]` of (position, velocity) along one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisCov {
    pub pp: f64,
    pub pv: f64,
    pub vv: f64,
}

/// Kalman gains of one scalar position measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gain {
    /// Innovation variance.
    pub s: f64,
    pub k_pos: f64,
    pub k_vel: f64,
}

impl AxisCov {
    /// Independent position and velocity variances.
    pub fn diagonal(pp: f64, vv: f64) -> Self {
        AxisCov { pp, pv: 0.0, vv }
    }

    /// Propagates over `dt` seconds with continuous white acceleration of spectral density
    /// `q` (m²/s³, i.e. σ_a² × 1 s).
    pub fn predict(&mut self, dt: f64, q: f64) {
        if dt <= 0.0 {
            return;
        }
        let dt2 = dt * dt;
        self.pp += 2.0 * dt * self.pv + dt2 * self.vv + q * dt2 * dt / 3.0;
        self.pv += dt * self.vv + q * dt2 / 2.0;
        self.vv += q * dt;
    }

    /// Gains for a position measurement of variance `r`.
    pub fn gain(&self, r: f64) -> Gain {
        let s = self.pp + r;
        Gain {
            s,
            k_pos: self.pp / s,
            k_vel: self.pv / s,
        }
    }

    /// Applies a measurement update with `gain` (from [`AxisCov::gain`] on this covariance).
    pub fn update(&mut self, gain: Gain) {
        let AxisCov { pp, pv, vv } = *self;
        self.pp = (1.0 - gain.k_pos) * pp;
        self.pv = (1.0 - gain.k_pos) * pv;
        self.vv = vv - gain.k_vel * pv;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converges_and_stays_positive() {
        let mut cov = AxisCov::diagonal(1.0, 1.0);
        for _ in 0..1000 {
            cov.predict(1.0 / 60.0, 1.0);
            let gain = cov.gain(4e-6);
            cov.update(gain);
        }
        assert!(cov.pp > 0.0 && cov.vv > 0.0);
        assert!(cov.pp * cov.vv >= cov.pv * cov.pv);
        assert!(cov.pp < 4e-6);
    }
}
