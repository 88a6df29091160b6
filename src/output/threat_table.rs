//! Writers for `fit-threat`: the per-opponent table for people, JSON (a list of
//! [`ThreatRow`]s), and the `--config` fragment (`[labels.threat."TEAM"]`) that `label`,
//! `report` and `compare` read (`docs/threat.md`).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write;

use serde::Serialize;

use crate::labels::ThreatParams;
use crate::stats::threat_cv::{ALL_OPPONENTS, Gain, ThreatRow};
use crate::stats::threat_fit::{Interval, M_ENTER_GRID, M_EXIT_GRID};

/// An output format of `fit-threat`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ThreatFormat {
    Table,
    /// A list of rows {opponent, possessions, steals, samples, m_enter, m_exit, m_enter_ci,
    /// m_exit_ci, slope_per_m, base_logit, own_weight, at_grid_edge, score_default, score_pooled,
    /// score_fitted, gain_over_default, gain_over_pooled}.
    Json,
}

/// What the table's title says about the run.
#[derive(Clone, Debug, PartialEq)]
pub struct ThreatRun {
    pub horizon_s: f64,
    pub matches: usize,
    pub folds: usize,
    pub default_m_enter: f64,
    pub default_m_exit_m: f64,
}

fn interval(ci: Option<Interval>) -> String {
    ci.map_or_else(
        || "[–]".to_owned(),
        |(lo, hi)| format!("[{lo:.2}, {hi:.2}]"),
    )
}

fn score(v: Option<f64>) -> String {
    v.map_or_else(|| "–".to_owned(), |v| format!("{v:.4}"))
}

fn gain(g: Option<Gain>) -> String {
    g.map_or_else(
        || "–".to_owned(),
        |g| format!("{:+.4} [{:+.4}, {:+.4}]", g.value, g.low, g.high),
    )
}

/// The table for people.
pub fn table(rows: &[ThreatRow], run: &ThreatRun) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Possession threat per opponent: steal within {:.2} s; {} matches, {} folds by match; \
         defaults M_enter {}, M_exit {} m",
        run.horizon_s, run.matches, run.folds, run.default_m_enter, run.default_m_exit_m
    );
    let _ = writeln!(
        out,
        "Scores: cross-validated log loss per sample (nats, lower is better); gain = baseline \
         − per-opponent fit, 95 % interval over possessions"
    );
    let _ = writeln!(
        out,
        "{:<22} {:>5} {:>6}  {:<19} {:<21} {:>5}  {:>7} {:>7} {:>7}  {:<26} {:<26}",
        "opponent",
        "poss",
        "steals",
        "M_enter [95% CI]",
        "M_exit m [95% CI]",
        "own w",
        "default",
        "pooled",
        "fitted",
        "gain vs default",
        "gain vs pooled"
    );
    for r in rows {
        let star = |on_edge: bool| if on_edge { "*" } else { "" };
        let _ = writeln!(
            out,
            "{:<22} {:>5} {:>6}  {:<19} {:<21} {:>5.2}  {:>7} {:>7} {:>7}  {:<26} {:<26}",
            r.opponent,
            r.possessions,
            r.steals,
            format!(
                "{:.2}{} {}",
                r.m_enter,
                star(M_ENTER_GRID.at_edge(r.m_enter)),
                interval(r.m_enter_ci)
            ),
            format!(
                "{:.2}{} {}",
                r.m_exit,
                star(M_EXIT_GRID.at_edge(r.m_exit)),
                interval(r.m_exit_ci)
            ),
            r.own_weight,
            score(r.score_default),
            score(r.score_pooled),
            score(r.score_fitted),
            gain(r.gain_over_default),
            gain(r.gain_over_pooled),
        );
    }
    if rows.iter().any(|r| r.at_grid_edge) {
        let _ = writeln!(
            out,
            "* on the edge of the grid (M_enter 0–2, M_exit 0–1 m): at 0 the branch adds nothing, \
             at the top the likelihood may want more"
        );
    }
    if rows.iter().all(|r| r.score_fitted.is_none()) {
        let _ = writeln!(
            out,
            "No cross-validation: the inputs hold fewer than two matches."
        );
    }
    out
}

/// The rows as JSON.
pub fn json(rows: &[ThreatRow], out: &mut dyn Write) -> anyhow::Result<()> {
    serde_json::to_writer_pretty(&mut *out, rows)?;
    writeln!(out)?;
    Ok(())
}

#[derive(Serialize)]
struct Fragment {
    labels: FragmentLabels,
}

#[derive(Serialize)]
struct FragmentLabels {
    threat: BTreeMap<String, ThreatParams>,
}

/// Rounds to the millimetre (and thousandths of M_enter): finer than any fit here can tell.
fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// The `--config` fragment: one `[labels.threat."TEAM"]` per opponent row, with a comment that
/// says where the values came from.
pub fn config_fragment(rows: &[ThreatRow], run: &ThreatRun) -> anyhow::Result<String> {
    let threat: BTreeMap<String, ThreatParams> = rows
        .iter()
        .filter(|r| r.opponent != ALL_OPPONENTS)
        .map(|r| {
            (
                r.opponent.clone(),
                ThreatParams {
                    m_enter: round3(r.m_enter),
                    m_exit_m: round3(r.m_exit),
                },
            )
        })
        .collect();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Possession threat per opponent, fitted by `ssl-skills fit-threat` (docs/threat.md):"
    );
    let _ = writeln!(
        out,
        "# steal within {:.2} s, {} matches. Use with `--config FILE` for label, report, compare.",
        run.horizon_s, run.matches
    );
    if let Some(all) = rows.iter().find(|r| r.opponent == ALL_OPPONENTS) {
        let _ = writeln!(
            out,
            "# Pooled over every opponent: m_enter = {:.3}, m_exit_m = {:.3} (opponents not listed \
             keep [labels] m_enter and m_exit_m).",
            all.m_enter, all.m_exit
        );
    }
    out.push_str(&toml::to_string_pretty(&Fragment {
        labels: FragmentLabels { threat },
    })?);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    fn row(opponent: &str, m_enter: f64, m_exit: f64) -> ThreatRow {
        ThreatRow {
            opponent: opponent.into(),
            possessions: 12,
            steals: 3,
            samples: 120,
            m_enter,
            m_exit,
            m_enter_ci: Some((0.1, 1.2)),
            m_exit_ci: None,
            slope_per_m: 9.0,
            base_logit: -2.0,
            own_weight: 3.0 / 13.0,
            at_grid_edge: false,
            score_default: Some(0.2),
            score_pooled: Some(0.19),
            score_fitted: Some(0.18),
            gain_over_default: Some(Gain {
                value: 0.02,
                low: -0.01,
                high: 0.05,
            }),
            gain_over_pooled: None,
        }
    }

    fn run() -> ThreatRun {
        ThreatRun {
            horizon_s: 1.0,
            matches: 2,
            folds: 2,
            default_m_enter: 0.5,
            default_m_exit_m: 0.5,
        }
    }

    #[test]
    fn the_fragment_is_a_config_with_each_opponents_values() {
        let rows = [
            row(ALL_OPPONENTS, 0.7, 0.35),
            row("TIGERs Mannheim", 1.23456, 0.4),
            row("ER-Force", 0.3, 0.25),
        ];
        let text = config_fragment(&rows, &run()).unwrap();
        assert!(
            text.contains("[labels.threat.\"TIGERs Mannheim\"]"),
            "{text}"
        );
        let config: Config = toml::from_str(&text).unwrap();
        assert_eq!(
            config.labels.threat_for("TIGERs Mannheim"),
            ThreatParams {
                m_enter: 1.235,
                m_exit_m: 0.4
            }
        );
        assert_eq!(config.labels.threat_for("ER-Force").m_exit_m, 0.25);
        // Everything else keeps its default, unseen opponents too.
        assert_eq!(config.labels.threat_for("ZJUNlict").m_enter, 0.5);
        assert_eq!(config.labels.delta, 0.1);
        assert_eq!(config.labels.threat.len(), 2);
    }

    #[test]
    fn table_and_json_show_every_row() {
        let rows = [row(ALL_OPPONENTS, 0.7, 0.35), row("ER-Force", 0.3, 0.25)];
        let text = table(&rows, &run());
        assert!(text.contains("0.70 [0.10, 1.20]"), "{text}");
        assert!(text.contains("+0.0200 [-0.0100, +0.0500]"), "{text}");
        let mut out = Vec::new();
        json(&rows, &mut out).unwrap();
        let value: serde_json::Value = serde_json::from_slice(&out).unwrap();
        assert_eq!(value[1]["opponent"], "ER-Force");
        assert_eq!(value[1]["m_enter_ci"], serde_json::json!([0.1, 1.2]));
        assert_eq!(value[1]["m_exit_ci"], serde_json::Value::Null);
        for key in [
            "possessions",
            "steals",
            "m_enter",
            "m_exit",
            "score_default",
            "score_pooled",
            "score_fitted",
        ] {
            assert!(value[0].get(key).is_some(), "{key}");
        }
    }
}
