//! The possession threat learnt per opponent (issue #18, `docs/threat.md`): eq. 2's M_enter and
//! M_exit fitted by penalised maximum likelihood to whether the opponent took the ball within a
//! horizon, with shrinkage toward the pooled fit, cluster-bootstrap intervals and
//! cross-validation by match ([`super::threat_cv`]).
//!
//! The model: with the margin `m = max(d_ρ(1 + M_enter) − d_T, M_exit − d_T)` — eq. 2 holds
//! exactly when `m > 0` — the probability that the opponent takes the ball within the horizon
//! is `σ(a + b·m)`, with the intercept a **fixed** at the logit of the pooled rate π of taken
//! samples ([`base_logit`]): eq. 2's boundary `m = 0` is where a steal becomes more likely than
//! at an average moment of a possession, "more dangerous than usual", to which the SDA reacts
//! by protecting the ball. Two other choices fail: a free intercept absorbs M_exit (while the
//! robot holds the ball `d_ρ(1 + M_enter) < M_exit` and `a + b·m = a + b·M_exit − b·d_T`), so
//! the M values mean nothing; and the ½ contour (a = 0) does not exist on the reference logs,
//! where a steal within 1 s is at most about 12 % likely even with the opponent at the ball
//! (pressing opponents mostly do not steal), so the fit would make P never true. Every
//! opponent's model uses the same pooled π, so a team that steals more often at a distance
//! gets larger M values: the values compare opponents on one scale.
//!
//! The fit: a grid over (M_enter, M_exit) ([`M_ENTER_GRID`], [`M_EXIT_GRID`]), and at every grid
//! point the slope b by Newton's method on the log-likelihood with a weak Gaussian penalty
//! ([`SLOPE_PRIOR_SD_PER_M`]) that keeps b finite when a handful of steals are separated
//! perfectly. A grid, not gradients, because the margin is piecewise linear in the M values
//! (the `max` switches branch), so the likelihood has kinks and, with few steals, plateaus.

use std::collections::BTreeMap;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use rayon::prelude::*;

use crate::labels::PossessionLabel;

/// The grid of M_enter: 0 to 2 by 0.1. 2 is an opponent three times as far from the ball as
/// the possessor; 0.1 of d_ρ is 5 cm at half a metre, about a 60 Hz frame of a robot at 3 m/s.
pub const M_ENTER_GRID: GridAxis = GridAxis {
    from: 0.0,
    step: 0.1,
    points: 21,
};

/// The grid of M_exit (m): 0 to 1 m by 5 cm. Beyond 1 m the ball is no longer the possessor's
/// (`events.lost_distance_m`), so an opponent that far is not at the ball; 5 cm is a third of
/// the 16 cm between a robot's and the ball's edges at contact.
pub const M_EXIT_GRID: GridAxis = GridAxis {
    from: 0.0,
    step: 0.05,
    points: 21,
};

/// The Gaussian penalty's standard deviation on the slope b (log-odds per metre of margin):
/// 20/m, i.e. at one standard deviation 5 cm of margin moves the log-odds by 1 — sharper than
/// that the 1–2 cm of vision noise cannot show. It matters only when steals separate perfectly.
pub const SLOPE_PRIOR_SD_PER_M: f64 = 20.0;

/// One axis of the parameter grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridAxis {
    pub from: f64,
    pub step: f64,
    pub points: usize,
}

impl GridAxis {
    pub fn value(&self, i: usize) -> f64 {
        self.from + self.step * i as f64
    }

    /// Whether `v` lies on the first or last point (the fit may want to go beyond).
    pub fn at_edge(&self, v: f64) -> bool {
        (v - self.value(0)).abs() < self.step / 2.0
            || (v - self.value(self.points - 1)).abs() < self.step / 2.0
    }
}

/// One sample of a possession: the distances and whether the opponent took the ball within
/// the horizon after it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub d_rho_m: f64,
    pub d_t_m: f64,
    pub taken: bool,
}

/// A possession as the fit sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Observed {
    pub match_name: String,
    pub opponent: String,
    /// The opponent took the ball (at the end, whatever the horizon).
    pub taken: bool,
    pub samples: Vec<Sample>,
}

/// A possession's samples for horizon `horizon_s`: a sample is `taken` when the opponent took
/// the ball and the possession ended at most `horizon_s` after it. Samples without an opponent
/// on the field (d_T infinite) say nothing about a threat and are left out.
pub fn observe(label: &PossessionLabel, horizon_s: f64) -> Observed {
    let duration = label.t_end_s - label.t_start_s;
    Observed {
        match_name: label.match_name.clone(),
        opponent: label.opponent.clone(),
        taken: label.taken_by_opponent,
        samples: label
            .threat_samples
            .iter()
            .filter(|s| s.d_t_m.is_finite())
            .map(|s| Sample {
                d_rho_m: s.d_rho_m,
                d_t_m: s.d_t_m,
                taken: label.taken_by_opponent && duration - s.t_s <= horizon_s + 1e-9,
            })
            .collect(),
    }
}

/// eq. 2 with a slope: `P(taken within the horizon) = σ(a + b·m)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThreatModel {
    /// a, the logit of the pooled rate of taken samples (fixed, not fitted per opponent).
    pub base_logit: f64,
    pub m_enter: f64,
    pub m_exit_m: f64,
    /// b, log-odds per metre of margin.
    pub slope_per_m: f64,
}

/// The eq. 2 margin: positive exactly when eq. 2 calls a threat.
pub fn margin(d_rho_m: f64, d_t_m: f64, m_enter: f64, m_exit_m: f64) -> f64 {
    (d_rho_m * (1.0 + m_enter) - d_t_m).max(m_exit_m - d_t_m)
}

/// log σ(x), without overflow.
fn log_sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        -(-x).exp().ln_1p()
    } else {
        x - x.exp().ln_1p()
    }
}

fn sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

impl ThreatModel {
    pub fn margin(&self, s: &Sample) -> f64 {
        margin(s.d_rho_m, s.d_t_m, self.m_enter, self.m_exit_m)
    }

    pub fn probability(&self, s: &Sample) -> f64 {
        sigmoid(self.base_logit + self.slope_per_m * self.margin(s))
    }

    /// The sample's log loss (nats): −log of the probability given to what happened.
    pub fn log_loss(&self, s: &Sample) -> f64 {
        let eta = self.base_logit + self.slope_per_m * self.margin(s);
        -log_sigmoid(if s.taken { eta } else { -eta })
    }

    /// Moves every parameter toward `pooled`: `w·self + (1 − w)·pooled`.
    pub fn shrunk_toward(&self, pooled: &ThreatModel, weight: f64) -> ThreatModel {
        let mix = |own: f64, all: f64| weight * own + (1.0 - weight) * all;
        ThreatModel {
            base_logit: pooled.base_logit,
            m_enter: mix(self.m_enter, pooled.m_enter),
            m_exit_m: mix(self.m_exit_m, pooled.m_exit_m),
            slope_per_m: mix(self.slope_per_m, pooled.slope_per_m),
        }
    }
}

/// The weight of an opponent's own fit against the pooled one: `s / (s + s₀)` with s its
/// steals and s₀ `prior_steals` (the pooled fit counts as that many steals of evidence).
pub fn shrink_weight(steals: usize, prior_steals: f64) -> f64 {
    if steals == 0 {
        return 0.0;
    }
    steals as f64 / (steals as f64 + prior_steals)
}

/// The logit of the rate of taken samples, `(k + ½) / (n + 1)` (a half-count on each side, so
/// that it stays finite without a steal).
pub fn base_logit(samples: &[&Sample]) -> f64 {
    let taken = samples.iter().filter(|s| s.taken).count() as f64;
    let rate = (taken + 0.5) / (samples.len() as f64 + 1.0);
    (rate / (1.0 - rate)).ln()
}

/// The penalised log-likelihood at slope `b` for intercept `a` and fixed M values, with its
/// first and second derivatives in b, in one pass over the samples.
fn slope_objective(samples: &[&Sample], a: f64, m_enter: f64, m_exit_m: f64, b: f64) -> [f64; 3] {
    let precision = 1.0 / (SLOPE_PRIOR_SD_PER_M * SLOPE_PRIOR_SD_PER_M);
    let mut out = [-0.5 * b * b * precision, -b * precision, -precision];
    for s in samples {
        let m = margin(s.d_rho_m, s.d_t_m, m_enter, m_exit_m);
        let eta = a + b * m;
        let p = sigmoid(eta);
        out[0] += log_sigmoid(if s.taken { eta } else { -eta });
        out[1] += (f64::from(u8::from(s.taken)) - p) * m;
        out[2] -= p * (1.0 - p) * m * m;
    }
    out
}

/// The penalised log-likelihood's maximum over b for fixed M values: Newton's method from
/// `start`, each step halved until the objective does not fall (the objective is concave in b,
/// but a full Newton step from a flat region can overshoot). Returns (b, objective).
fn fit_slope(samples: &[&Sample], a: f64, m_enter: f64, m_exit_m: f64, start: f64) -> (f64, f64) {
    let mut b = start;
    let [mut objective, mut gradient, mut curvature] =
        slope_objective(samples, a, m_enter, m_exit_m, b);
    for _ in 0..100 {
        let step = -gradient / curvature;
        let mut scale = 1.0;
        loop {
            let next = b + scale * step;
            let [o, g, c] = slope_objective(samples, a, m_enter, m_exit_m, next);
            if o >= objective - 1e-12 * (1.0 + objective.abs()) || scale < 1e-6 {
                (b, objective, gradient, curvature) = (next, o, g, c);
                break;
            }
            scale /= 2.0;
        }
        if (scale * step).abs() < 1e-7 * (1.0 + b.abs()) {
            break;
        }
    }
    (b, objective)
}

/// The pooled model: [`fit`] with the intercept of these samples' own rate.
pub fn fit_pooled(samples: &[&Sample]) -> ThreatModel {
    fit(samples, base_logit(samples))
}

/// The penalised maximum-likelihood model over the grid for intercept `a` (the first best grid
/// point in M_enter-major order, so ties break the same way every run).
pub fn fit(samples: &[&Sample], a: f64) -> ThreatModel {
    let mut best = (
        f64::NEG_INFINITY,
        ThreatModel {
            base_logit: a,
            m_enter: M_ENTER_GRID.value(0),
            m_exit_m: M_EXIT_GRID.value(0),
            slope_per_m: 0.0,
        },
    );
    let mut b = 1.0;
    for i in 0..M_ENTER_GRID.points {
        let m_enter = M_ENTER_GRID.value(i);
        for j in 0..M_EXIT_GRID.points {
            let m_exit_m = M_EXIT_GRID.value(j);
            let (slope, objective) = fit_slope(samples, a, m_enter, m_exit_m, b);
            b = slope;
            if objective > best.0 {
                best = (
                    objective,
                    ThreatModel {
                        base_logit: a,
                        m_enter,
                        m_exit_m,
                        slope_per_m: slope,
                    },
                );
            }
        }
    }
    best.1
}

/// The model with fixed M values (the configuration's defaults) and b fitted.
pub fn fit_fixed(samples: &[&Sample], a: f64, m_enter: f64, m_exit_m: f64) -> ThreatModel {
    let (slope_per_m, _) = fit_slope(samples, a, m_enter, m_exit_m, 1.0);
    ThreatModel {
        base_logit: a,
        m_enter,
        m_exit_m,
        slope_per_m,
    }
}

/// Every sample of `possessions`.
pub fn all_samples<'a>(possessions: &[&'a Observed]) -> Vec<&'a Sample> {
    possessions.iter().flat_map(|p| p.samples.iter()).collect()
}

/// How the fit treats opponents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions {
    /// An opponent with fewer possessions than this gets the pooled model.
    pub min_possessions: usize,
    /// s₀ of [`shrink_weight`].
    pub prior_steals: f64,
}

/// An opponent's model: its own fit (when it has enough possessions) shrunk toward the pooled
/// one. Returns the model and the weight of its own fit.
pub fn opponent_model(
    own: &[&Observed],
    pooled: &ThreatModel,
    options: &FitOptions,
) -> (ThreatModel, f64) {
    if own.len() < options.min_possessions {
        return (*pooled, 0.0);
    }
    let steals = own.iter().filter(|p| p.taken).count();
    let weight = shrink_weight(steals, options.prior_steals);
    if weight == 0.0 {
        return (*pooled, 0.0);
    }
    let fitted = fit(&all_samples(own), pooled.base_logit);
    (fitted.shrunk_toward(pooled, weight), weight)
}

/// The possessions grouped by opponent, opponents sorted.
pub fn by_opponent<'a>(possessions: &[&'a Observed]) -> BTreeMap<&'a str, Vec<&'a Observed>> {
    let mut out: BTreeMap<&str, Vec<&Observed>> = BTreeMap::new();
    for p in possessions {
        out.entry(p.opponent.as_str()).or_default().push(p);
    }
    out
}

/// A 95 % percentile interval.
pub type Interval = (f64, f64);

/// Percentile 2.5 % and 97.5 % of `values` (sorted in place), by the nearest rank.
fn percentile_interval(values: &mut [f64]) -> Interval {
    values.sort_by(f64::total_cmp);
    let at = |q: f64| {
        let rank = (q * values.len() as f64).ceil() as usize;
        values[rank.clamp(1, values.len()) - 1]
    };
    (at(0.025), at(0.975))
}

/// `replicates` bootstrap replicates of `statistic`, each with its own generator seeded
/// `seed + r`, run in parallel and returned in replicate order: the same on every run and
/// thread count.
pub fn bootstrap<T: Send>(
    replicates: usize,
    seed: u64,
    statistic: impl Fn(&mut Pcg64) -> T + Sync,
) -> Vec<T> {
    (0..replicates)
        .into_par_iter()
        .map(|r| statistic(&mut Pcg64::seed_from_u64(seed.wrapping_add(r as u64))))
        .collect()
}

/// A resample of `possessions` with replacement, of the same size (a cluster bootstrap: the
/// samples of one possession are not independent, so whole possessions are drawn).
pub fn resample<'a>(possessions: &[&'a Observed], rng: &mut Pcg64) -> Vec<&'a Observed> {
    (0..possessions.len())
        .map(|_| possessions[rng.random_range(0..possessions.len())])
        .collect()
}

/// The percentile intervals of M_enter and M_exit over bootstrap `fits` (`None` without any).
pub fn m_intervals(fits: &[ThreatModel]) -> Option<(Interval, Interval)> {
    if fits.is_empty() {
        return None;
    }
    let mut enter: Vec<f64> = fits.iter().map(|m| m.m_enter).collect();
    let mut exit: Vec<f64> = fits.iter().map(|m| m.m_exit_m).collect();
    Some((
        percentile_interval(&mut enter),
        percentile_interval(&mut exit),
    ))
}

#[cfg(test)]
pub(crate) mod tests {
    use nalgebra::{Matrix3, Vector3};

    use super::*;
    use crate::labels::predicates::possession_threat;

    #[test]
    fn the_margin_is_positive_exactly_when_eq_2_holds() {
        // Hand-computed: d_ρ = 1, d_T = 1.3, M = 0.5, 0.5: max(1.5 − 1.3, 0.5 − 1.3) = 0.2.
        assert!((margin(1.0, 1.3, 0.5, 0.5) - 0.2).abs() < 1e-12);
        // The M_exit branch: d_ρ = 0.1, d_T = 0.3: max(0.15 − 0.3, 0.5 − 0.3) = 0.2.
        assert!((margin(0.1, 0.3, 0.5, 0.5) - 0.2).abs() < 1e-12);
        for d_rho in [0.05, 0.1, 0.3, 0.6, 1.0] {
            for d_t in [0.1, 0.25, 0.49, 0.51, 0.8, 1.2, 2.0] {
                for (me, mx) in [(0.5, 0.5), (0.0, 0.3), (1.5, 0.8)] {
                    assert_eq!(
                        margin(d_rho, d_t, me, mx) > 0.0,
                        possession_threat(d_rho, d_t, me, mx),
                        "{d_rho} {d_t} {me} {mx}"
                    );
                }
            }
        }
    }

    #[test]
    fn log_loss_of_hand_computed_cases() {
        let model = ThreatModel {
            base_logit: 0.0,
            m_enter: 0.5,
            m_exit_m: 0.5,
            slope_per_m: 10.0,
        };
        // m = 0.2, η = 2: taken → −log σ(2) = log(1 + e⁻²) = 0.126928.
        let s = Sample {
            d_rho_m: 1.0,
            d_t_m: 1.3,
            taken: true,
        };
        assert!((model.log_loss(&s) - 0.126_928_011).abs() < 1e-8);
        assert!((model.probability(&s) - 0.880_797_078).abs() < 1e-8);
        // Not taken: −log σ(−2) = 2.126928.
        let s = Sample { taken: false, ..s };
        assert!((model.log_loss(&s) - 2.126_928_011).abs() < 1e-8);
        // Far from every threat the loss stays finite and tiny.
        let far = Sample {
            d_rho_m: 0.1,
            d_t_m: 80.0,
            taken: false,
        };
        assert!(model.log_loss(&far) < 1e-12);
        // ... and taken there it is the log-odds, 10 · (80 − 0.5) = 795, not infinite.
        let far = Sample { taken: true, ..far };
        assert!((model.log_loss(&far) - 795.0).abs() < 1e-9);
        // An intercept of −2 moves η = 2 to 0: probability ½, loss log 2.
        let shifted = ThreatModel {
            base_logit: -2.0,
            ..model
        };
        let s = Sample {
            d_rho_m: 1.0,
            d_t_m: 1.3,
            taken: true,
        };
        assert!((shifted.log_loss(&s) - std::f64::consts::LN_2).abs() < 1e-12);
        // The base rate with half-counts: 1 taken of 3 → (1.5 / 4) = 0.375, logit −0.5108.
        let three = [
            s,
            Sample { taken: false, ..s },
            Sample { taken: false, ..s },
        ];
        let refs: Vec<&Sample> = three.iter().collect();
        assert!((base_logit(&refs) - (0.375f64 / 0.625).ln()).abs() < 1e-12);
    }

    #[test]
    fn samples_are_taken_within_the_horizon_before_the_opponent_took_the_ball() {
        let mut label = crate::stats::tests::label(
            "A",
            "m",
            crate::labels::Skill::DribblingRotate,
            true,
            "stolen",
            "",
            "",
        );
        label.t_start_s = 10.0;
        label.t_end_s = 12.0;
        label.threat_samples = [-0.2, 0.5, 1.0, 1.5]
            .into_iter()
            .map(|t_s| crate::labels::ThreatSample {
                t_s,
                d_rho_m: 0.1,
                d_t_m: 0.4,
            })
            .chain([crate::labels::ThreatSample {
                t_s: 1.9,
                d_rho_m: 0.1,
                d_t_m: f64::INFINITY,
            }])
            .collect();
        let taken = |label: &PossessionLabel, h: f64| -> Vec<bool> {
            observe(label, h).samples.iter().map(|s| s.taken).collect()
        };
        // 2.2, 1.5, 1.0 and 0.5 s before the end; the sample without an opponent is left out.
        assert_eq!(taken(&label, 1.0), [false, false, true, true]);
        assert_eq!(taken(&label, 0.6), [false, false, false, true]);
        label.taken_by_opponent = false;
        assert_eq!(taken(&label, 1.0), [false, false, false, false]);
    }

    #[test]
    fn shrinkage_weights_and_few_possessions() {
        assert_eq!(shrink_weight(0, 10.0), 0.0);
        assert!((shrink_weight(10, 10.0) - 0.5).abs() < 1e-12);
        assert!((shrink_weight(30, 10.0) - 0.75).abs() < 1e-12);
        let own = ThreatModel {
            base_logit: -3.0,
            m_enter: 1.5,
            m_exit_m: 0.9,
            slope_per_m: 12.0,
        };
        let pooled = ThreatModel {
            base_logit: -2.0,
            m_enter: 0.5,
            m_exit_m: 0.3,
            slope_per_m: 8.0,
        };
        let half = own.shrunk_toward(&pooled, 0.5);
        assert!((half.m_enter - 1.0).abs() < 1e-12);
        assert!((half.m_exit_m - 0.6).abs() < 1e-12);
        assert!((half.slope_per_m - 10.0).abs() < 1e-12);
        // The intercept is the pooled one, never mixed.
        assert_eq!(half.base_logit, -2.0);
        // Fewer possessions than the minimum: exactly the pooled model, whatever its data.
        let data = generated(&TRUE_MODEL, 40, 3);
        let few: Vec<&Observed> = data.iter().take(9).collect();
        let options = FitOptions {
            min_possessions: 10,
            prior_steals: 10.0,
        };
        assert_eq!(opponent_model(&few, &pooled, &options), (pooled, 0.0));
        // Enough possessions: the own fit moved toward the pooled one by s / (s + 10).
        let all: Vec<&Observed> = data.iter().collect();
        let steals = all.iter().filter(|p| p.taken).count();
        assert!(steals > 0);
        let (model, weight) = opponent_model(&all, &pooled, &options);
        let w = steals as f64 / (steals as f64 + 10.0);
        assert!((weight - w).abs() < 1e-12);
        let alone = fit(&all_samples(&all), pooled.base_logit);
        assert!((model.m_enter - (w * alone.m_enter + (1.0 - w) * 0.5)).abs() < 1e-12);
        assert!((model.m_exit_m - (w * alone.m_exit_m + (1.0 - w) * 0.3)).abs() < 1e-12);
    }

    /// The model the recovery test generates from: both M values on the grid, a steal 10 %
    /// likely on eq. 2's boundary (a = logit 0.1 = −ln 9).
    pub(crate) const TRUE_MODEL: ThreatModel = ThreatModel {
        base_logit: -2.197_224_577_336_219_6,
        m_enter: 1.0,
        m_exit_m: 0.4,
        slope_per_m: 10.0,
    };

    /// `n` possessions of one sample each (so that samples are independent), drawn from
    /// `model`: d_ρ uniform in [0.05, 1.2] m, d_T in [0.05, 2.5] m, taken ~ Bernoulli(σ(b·m)).
    /// Possession i belongs to match `m{i % 7}` against opponent `O{i % 3}`.
    pub(crate) fn generated(model: &ThreatModel, n: usize, seed: u64) -> Vec<Observed> {
        let mut rng = Pcg64::seed_from_u64(seed);
        (0..n)
            .map(|i| {
                let d_rho_m = 0.05 + 1.15 * rng.random::<f64>();
                let d_t_m = 0.05 + 2.45 * rng.random::<f64>();
                let mut s = Sample {
                    d_rho_m,
                    d_t_m,
                    taken: false,
                };
                s.taken = rng.random::<f64>() < model.probability(&s);
                Observed {
                    match_name: format!("m{}", i % 7),
                    opponent: format!("O{}", i % 3),
                    taken: s.taken,
                    samples: vec![s],
                }
            })
            .collect()
    }

    /// The asymptotic standard errors of (M_enter, M_exit, b) at `model` for these samples'
    /// design: the inverse of the expected Fisher information Σ p(1 − p) ∇η ∇ηᵀ, which depends
    /// on the distances only, not on the outcomes drawn.
    fn standard_errors(model: &ThreatModel, samples: &[&Sample]) -> Vector3<f64> {
        let mut information = Matrix3::zeros();
        for s in samples {
            let enter_branch = s.d_rho_m * (1.0 + model.m_enter) >= model.m_exit_m;
            let gradient = Vector3::new(
                if enter_branch {
                    model.slope_per_m * s.d_rho_m
                } else {
                    0.0
                },
                if enter_branch { 0.0 } else { model.slope_per_m },
                model.margin(s),
            );
            let p = model.probability(s);
            information += p * (1.0 - p) * gradient * gradient.transpose();
        }
        let covariance = information.try_inverse().expect("an informative design");
        covariance.diagonal().map(f64::sqrt)
    }

    #[test]
    fn known_m_values_are_recovered_from_data_the_model_generated() {
        let data = generated(&TRUE_MODEL, 4000, 18);
        let observed: Vec<&Observed> = data.iter().collect();
        let samples = all_samples(&observed);
        // The tolerance, fixed before fitting: 4 standard errors of the maximum-likelihood
        // estimate for this design (a normal deviate beyond 4 has probability 6e-5) plus half
        // a grid step (the grid cannot do better).
        let se = standard_errors(&TRUE_MODEL, &samples);
        let tolerance_enter = 4.0 * se[0] + M_ENTER_GRID.step / 2.0;
        let tolerance_exit = 4.0 * se[1] + M_EXIT_GRID.step / 2.0;
        let tolerance_slope = 4.0 * se[2];
        // The design must be informative enough for the test to mean something.
        assert!(tolerance_enter < 0.5 && tolerance_exit < 0.2, "{se:?}");
        let model = fit(&samples, TRUE_MODEL.base_logit);
        println!(
            "recovered {model:?} from {TRUE_MODEL:?}; tolerances {tolerance_enter:.3}, \
             {tolerance_exit:.3}, {tolerance_slope:.3}"
        );
        assert!(
            (model.m_enter - TRUE_MODEL.m_enter).abs() <= tolerance_enter,
            "{model:?} ± {tolerance_enter}"
        );
        assert!(
            (model.m_exit_m - TRUE_MODEL.m_exit_m).abs() <= tolerance_exit,
            "{model:?} ± {tolerance_exit}"
        );
        assert!(
            (model.slope_per_m - TRUE_MODEL.slope_per_m).abs() <= tolerance_slope,
            "{model:?} ± {tolerance_slope}"
        );
        // The defaults with a fitted slope explain the same data worse.
        let loss = |m: &ThreatModel| samples.iter().map(|s| m.log_loss(s)).sum::<f64>();
        assert!(loss(&model) < loss(&fit_fixed(&samples, TRUE_MODEL.base_logit, 0.5, 0.5)));
    }

    #[test]
    fn bootstrap_intervals_are_reproducible() {
        let data = generated(&TRUE_MODEL, 600, 5);
        let observed: Vec<&Observed> = data.iter().collect();
        let run = || {
            let fits = bootstrap(20, 99, |rng| {
                fit_pooled(&all_samples(&resample(&observed, rng)))
            });
            m_intervals(&fits).expect("intervals")
        };
        let (enter, exit) = run();
        assert_eq!(run(), (enter, exit));
        assert!(enter.0 <= enter.1 && exit.0 <= exit.1);
        assert_eq!(m_intervals(&[]), None);
    }

    #[test]
    fn percentiles_by_nearest_rank() {
        let mut values: Vec<f64> = (1..=40).map(f64::from).rev().collect();
        // 2.5 % of 40 is rank 1, 97.5 % rank 39.
        assert_eq!(percentile_interval(&mut values), (1.0, 39.0));
    }
}
