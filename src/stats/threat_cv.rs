//! The honest evaluation of [`super::threat_fit`] and the per-opponent table of
//! `ssl-skills fit-threat` (`docs/threat.md`).
//!
//! k-fold cross-validation **by match**: the sorted match names are dealt round-robin into
//! `min(k, matches)` folds, so all possessions of one match are in one fold and a model is never
//! scored on a match it was fitted on. In each fold three models are fitted on the other folds
//! and scored on this one: the configuration's defaults (M_enter, M_exit fixed, the slope b
//! fitted), the pooled fit (all opponents together) and the per-opponent fit (shrunk toward the
//! pooled one; an opponent not seen in the other folds gets the pooled fit). The score is the log
//! loss per sample (nats, lower is better); a gain is the difference, with a 95 % interval
//! that treats possessions as the independent units (a cluster-robust ratio estimate: the
//! samples of one possession are not independent). With few matches the possessions of one
//! match share its opponents and conditions, so the interval is narrower than one over matches
//! would be; over fewer than about ten matches an interval over folds means nothing.
//!
//! The intervals of the fitted M values come from a stratified cluster bootstrap: in each
//! replicate every opponent's possessions are resampled, and the pooled and the per-opponent
//! fits are made again from the resample, so an opponent's interval carries the pooled fit's
//! uncertainty as well as its own.

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use super::proportion::Z_95;
use super::threat_fit::{
    FitOptions, Interval, M_ENTER_GRID, M_EXIT_GRID, Observed, ThreatModel, all_samples, bootstrap,
    by_opponent, fit_fixed, fit_pooled, m_intervals, opponent_model, resample,
};

/// How `fit-threat` fits and evaluates.
#[derive(Clone, Debug, PartialEq)]
pub struct ThreatOptions {
    pub fit: FitOptions,
    /// Folds of the cross-validation (at most one per match).
    pub folds: usize,
    /// Bootstrap replicates for the intervals of the M values (0: none).
    pub bootstrap: usize,
    pub seed: u64,
    /// The configuration's M_enter and M_exit, the baseline.
    pub default_m_enter: f64,
    pub default_m_exit_m: f64,
    /// Only this opponent's row (the pooled fit still uses every opponent).
    pub only: Option<String>,
}

/// Which fold each match is in: the sorted names dealt round-robin into `min(k, matches)` folds.
pub fn folds_by_match<'a>(
    matches: impl IntoIterator<Item = &'a str>,
    k: usize,
) -> BTreeMap<&'a str, usize> {
    let names: BTreeSet<&str> = matches.into_iter().collect();
    let folds = k.min(names.len()).max(1);
    names
        .into_iter()
        .enumerate()
        .map(|(i, name)| (name, i % folds))
        .collect()
}

/// A held-out possession's summed log losses under the three models.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeldOut {
    pub samples: usize,
    pub default: f64,
    pub pooled: f64,
    pub fitted: f64,
}

/// A gain (log loss per sample saved) with its 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Gain {
    pub value: f64,
    pub low: f64,
    pub high: f64,
}

/// `Σ d_i / Σ n_i` over possessions, with a cluster-robust normal interval: the variance of a
/// ratio estimate, `N/(N − 1) · Σ (d_i − g·n_i)² / (Σ n_i)²`.
pub fn ratio_gain(per_possession: &[(f64, usize)]) -> Gain {
    let n: usize = per_possession.iter().map(|(_, n)| n).sum();
    let clusters = per_possession.len();
    if n == 0 {
        return Gain {
            value: f64::NAN,
            low: f64::NAN,
            high: f64::NAN,
        };
    }
    let total = n as f64;
    let value = per_possession.iter().map(|(d, _)| d).sum::<f64>() / total;
    let half = if clusters > 1 {
        let spread: f64 = per_possession
            .iter()
            .map(|(d, n)| (d - value * *n as f64).powi(2))
            .sum();
        let variance = clusters as f64 / (clusters as f64 - 1.0) * spread / (total * total);
        Z_95 * variance.sqrt()
    } else {
        f64::NAN
    };
    Gain {
        value,
        low: value - half,
        high: value + half,
    }
}

/// Cross-validated scores of a set of held-out possessions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scores {
    pub samples: usize,
    pub default: f64,
    pub pooled: f64,
    pub fitted: f64,
    /// Default minus fitted: positive when the per-opponent fit predicts better.
    pub gain_over_default: Gain,
    pub gain_over_pooled: Gain,
}

pub fn scores(held_out: &[HeldOut]) -> Scores {
    let samples: usize = held_out.iter().map(|h| h.samples).sum();
    let mean = |f: fn(&HeldOut) -> f64| held_out.iter().map(f).sum::<f64>() / samples as f64;
    let gain = |f: fn(&HeldOut) -> f64| {
        let d: Vec<(f64, usize)> = held_out
            .iter()
            .map(|h| (f(h) - h.fitted, h.samples))
            .collect();
        ratio_gain(&d)
    };
    Scores {
        samples,
        default: mean(|h| h.default),
        pooled: mean(|h| h.pooled),
        fitted: mean(|h| h.fitted),
        gain_over_default: gain(|h| h.default),
        gain_over_pooled: gain(|h| h.pooled),
    }
}

/// Each possession's held-out losses (in the order of `possessions`), or `None` with fewer
/// than two matches (nothing to hold out).
pub fn cross_validate(possessions: &[&Observed], options: &ThreatOptions) -> Option<Vec<HeldOut>> {
    let folds = folds_by_match(
        possessions.iter().map(|p| p.match_name.as_str()),
        options.folds,
    );
    let k = folds.values().max().map_or(0, |f| f + 1);
    if k < 2 {
        return None;
    }
    let mut out = vec![HeldOut::default(); possessions.len()];
    for fold in 0..k {
        let (test, train): (Vec<usize>, Vec<usize>) = (0..possessions.len())
            .partition(|&i| folds[possessions[i].match_name.as_str()] == fold);
        let train: Vec<&Observed> = train.into_iter().map(|i| possessions[i]).collect();
        let samples = all_samples(&train);
        let pooled = fit_pooled(&samples);
        let default = fit_fixed(
            &samples,
            pooled.base_logit,
            options.default_m_enter,
            options.default_m_exit_m,
        );
        let train_by_opponent = by_opponent(&train);
        let mut per_opponent: BTreeMap<&str, ThreatModel> = BTreeMap::new();
        for i in test {
            let p = possessions[i];
            let fitted = *per_opponent.entry(p.opponent.as_str()).or_insert_with(|| {
                train_by_opponent
                    .get(p.opponent.as_str())
                    .map_or(pooled, |own| opponent_model(own, &pooled, &options.fit).0)
            });
            let loss = |m: &ThreatModel| p.samples.iter().map(|s| m.log_loss(s)).sum::<f64>();
            out[i] = HeldOut {
                samples: p.samples.len(),
                default: loss(&default),
                pooled: loss(&pooled),
                fitted: loss(&fitted),
            };
        }
    }
    Some(out)
}

/// One row of the table: an opponent, or every opponent together (`(all)`: the pooled fit, and
/// in `score_fitted` the per-opponent fits over all held-out possessions).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ThreatRow {
    pub opponent: String,
    pub possessions: usize,
    /// Possessions that the opponent ended by taking the ball.
    pub steals: usize,
    pub samples: usize,
    pub m_enter: f64,
    pub m_exit: f64,
    pub m_enter_ci: Option<Interval>,
    pub m_exit_ci: Option<Interval>,
    pub slope_per_m: f64,
    /// The intercept a: the logit of the pooled rate of taken samples.
    pub base_logit: f64,
    /// The weight of the opponent's own fit against the pooled one (1 for `(all)`).
    pub own_weight: f64,
    /// The fit sits on the first or last grid point of M_enter or M_exit: the likelihood may
    /// want values beyond the grid.
    pub at_grid_edge: bool,
    /// Cross-validated log loss per sample (nats) of the defaults, the pooled fit and the
    /// per-opponent fit on this opponent's held-out possessions; `None` with one match.
    pub score_default: Option<f64>,
    pub score_pooled: Option<f64>,
    pub score_fitted: Option<f64>,
    pub gain_over_default: Option<Gain>,
    pub gain_over_pooled: Option<Gain>,
}

/// The label of the row of every opponent together.
pub const ALL_OPPONENTS: &str = "(all)";

/// The whole analysis: the `(all)` row first, then one row per opponent (sorted).
pub fn analyse(possessions: &[Observed], options: &ThreatOptions) -> Vec<ThreatRow> {
    let all: Vec<&Observed> = possessions.iter().collect();
    let groups = by_opponent(&all);
    let pooled = fit_pooled(&all_samples(&all));
    let models: BTreeMap<&str, (ThreatModel, f64)> = groups
        .iter()
        .map(|(name, own)| (*name, opponent_model(own, &pooled, &options.fit)))
        .collect();
    // Each replicate: the pooled model first, then each opponent's, in `groups` order.
    let replicates: Vec<Vec<ThreatModel>> = bootstrap(options.bootstrap, options.seed, |rng| {
        let drawn: Vec<Vec<&Observed>> = groups.values().map(|own| resample(own, rng)).collect();
        let union: Vec<&Observed> = drawn.iter().flatten().copied().collect();
        let pooled = fit_pooled(&all_samples(&union));
        std::iter::once(pooled)
            .chain(
                drawn
                    .iter()
                    .map(|own| opponent_model(own, &pooled, &options.fit).0),
            )
            .collect()
    });
    let intervals = |column: usize| {
        let fits: Vec<ThreatModel> = replicates.iter().map(|r| r[column]).collect();
        m_intervals(&fits)
    };
    let held_out = cross_validate(&all, options);
    let scored = |select: &dyn Fn(&Observed) -> bool| {
        held_out.as_ref().map(|h| {
            let mine: Vec<HeldOut> = all
                .iter()
                .zip(h)
                .filter(|(p, _)| select(p))
                .map(|(_, h)| *h)
                .collect();
            scores(&mine)
        })
    };
    let row = |name: &str,
               own: &[&Observed],
               model: ThreatModel,
               weight: f64,
               ci: Option<(Interval, Interval)>,
               s: Option<Scores>| ThreatRow {
        opponent: name.to_owned(),
        possessions: own.len(),
        steals: own.iter().filter(|p| p.taken).count(),
        samples: own.iter().map(|p| p.samples.len()).sum(),
        m_enter: model.m_enter,
        m_exit: model.m_exit_m,
        m_enter_ci: ci.map(|c| c.0),
        m_exit_ci: ci.map(|c| c.1),
        slope_per_m: model.slope_per_m,
        base_logit: model.base_logit,
        own_weight: weight,
        at_grid_edge: M_ENTER_GRID.at_edge(model.m_enter) || M_EXIT_GRID.at_edge(model.m_exit_m),
        score_default: s.map(|s| s.default),
        score_pooled: s.map(|s| s.pooled),
        score_fitted: s.map(|s| s.fitted),
        gain_over_default: s.map(|s| s.gain_over_default),
        gain_over_pooled: s.map(|s| s.gain_over_pooled),
    };
    let mut rows = vec![row(
        ALL_OPPONENTS,
        &all,
        pooled,
        1.0,
        intervals(0),
        scored(&|_| true),
    )];
    for (column, (name, own)) in groups.iter().enumerate() {
        if options.only.as_deref().is_some_and(|only| only != *name) {
            continue;
        }
        let (model, weight) = models[name];
        rows.push(row(
            name,
            own,
            model,
            weight,
            intervals(column + 1),
            scored(&|p| p.opponent == *name),
        ));
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::threat_fit::tests::{TRUE_MODEL, generated};

    #[test]
    fn folds_never_split_a_match() {
        let data = generated(&TRUE_MODEL, 70, 1);
        let folds = folds_by_match(data.iter().map(|p| p.match_name.as_str()), 3);
        // Seven matches m0..m6 dealt round-robin into three folds, by sorted name.
        let expected: Vec<(&str, usize)> = vec![
            ("m0", 0),
            ("m1", 1),
            ("m2", 2),
            ("m3", 0),
            ("m4", 1),
            ("m5", 2),
            ("m6", 0),
        ];
        assert_eq!(folds.into_iter().collect::<Vec<_>>(), expected);
        // More folds than matches: one match per fold; one match: one fold (no CV).
        let two = folds_by_match(["b", "a", "b"], 5);
        assert_eq!(two.into_iter().collect::<Vec<_>>(), [("a", 0), ("b", 1)]);
        assert_eq!(folds_by_match(["a", "a"], 5).len(), 1);
        let one: Vec<Observed> = data
            .iter()
            .map(|p| Observed {
                match_name: "only".into(),
                ..p.clone()
            })
            .collect();
        let refs: Vec<&Observed> = one.iter().collect();
        assert_eq!(cross_validate(&refs, &options()), None);
    }

    #[test]
    fn every_possession_is_scored_by_models_fitted_without_its_match() {
        // Two matches whose data disagree completely: in match A every sample was taken, in
        // match B none. A model fitted on B alone calls A's samples unlikely, and vice versa,
        // so held-out losses are large; a model that had seen the match would score far better.
        let mut data = generated(&TRUE_MODEL, 200, 2);
        for (i, p) in data.iter_mut().enumerate() {
            let in_a = i % 2 == 0;
            p.match_name = if in_a { "A" } else { "B" }.into();
            p.taken = in_a;
            p.samples[0].taken = in_a;
        }
        let refs: Vec<&Observed> = data.iter().collect();
        let held = cross_validate(&refs, &options()).expect("two folds");
        let scores = scores(&held);
        let own_fit = fit_pooled(&all_samples(&refs));
        let in_sample = refs
            .iter()
            .flat_map(|p| &p.samples)
            .map(|s| own_fit.log_loss(s))
            .sum::<f64>()
            / 200.0;
        // Held out, the fit knows only the other match: all-taken against none-taken gives
        // log losses above log 2 per sample (worse than a coin), in sample far less.
        assert!(scores.fitted > std::f64::consts::LN_2, "{scores:?}");
        assert!(in_sample < scores.fitted, "{in_sample} {scores:?}");
    }

    fn options() -> ThreatOptions {
        ThreatOptions {
            fit: FitOptions {
                min_possessions: 10,
                prior_steals: 10.0,
            },
            folds: 5,
            bootstrap: 0,
            seed: 18,
            default_m_enter: 0.5,
            default_m_exit_m: 0.5,
            only: None,
        }
    }

    #[test]
    fn ratio_gain_of_a_hand_computed_case() {
        // Possessions with loss differences 1, 2, 3 over 1, 1, 2 samples: g = 6 / 4 = 1.5;
        // residuals 1 − 1.5, 2 − 1.5, 3 − 3 = −0.5, 0.5, 0; variance 3/2 · 0.5 / 16 = 0.046875.
        let g = ratio_gain(&[(1.0, 1), (2.0, 1), (3.0, 2)]);
        assert!((g.value - 1.5).abs() < 1e-12);
        let half = Z_95 * 0.046_875f64.sqrt();
        assert!((g.high - 1.5 - half).abs() < 1e-12 && (1.5 - g.low - half).abs() < 1e-12);
        assert!(ratio_gain(&[]).value.is_nan());
    }

    #[test]
    fn the_analysis_shrinks_opponents_and_scores_against_the_defaults() {
        // 900 possessions from the true model (M_enter 1.0, M_exit 0.4) in seven matches
        // against three opponents: cross-validated, the fit beats the defaults (0.5, 0.5).
        let data = generated(&TRUE_MODEL, 900, 7);
        let rows = analyse(&data, &options());
        assert_eq!(
            rows.iter().map(|r| r.opponent.as_str()).collect::<Vec<_>>(),
            [ALL_OPPONENTS, "O0", "O1", "O2"]
        );
        let all = &rows[0];
        assert_eq!(all.possessions, 900);
        assert_eq!(rows[1..].iter().map(|r| r.possessions).sum::<usize>(), 900);
        let gain = all.gain_over_default.expect("cross-validated");
        assert!(gain.value > 0.0, "{all:?}");
        for r in &rows[1..] {
            let w = r.steals as f64 / (r.steals as f64 + 10.0);
            assert!((r.own_weight - w).abs() < 1e-12, "{r:?}");
        }
        // --opponent keeps the (all) row and that opponent's.
        let only = analyse(
            &data,
            &ThreatOptions {
                only: Some("O1".into()),
                ..options()
            },
        );
        assert_eq!(only.len(), 2);
        assert_eq!(only[1], rows[2]);
    }
}
