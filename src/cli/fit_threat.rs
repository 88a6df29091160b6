//! `ssl-skills fit-threat INPUT... [--opponent NAME] [--horizon S] [-o FILE.toml]`: fits eq. 2's
//! M_enter and M_exit per opponent to whether the opponent took the ball within the horizon
//! ([`crate::stats::threat_fit`]), evaluates the fit by cross-validation by match
//! ([`crate::stats::threat_cv`]) and writes the per-opponent values as a `--config` fragment
//! that `label`, `report` and `compare` read (`docs/threat.md`).

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{Context as _, bail};
use clap::Args;

use super::report::writer;
use super::{Context, Outcome, WindowArgs, label};
use crate::output::threat_table::{self, ThreatFormat, ThreatRun};
use crate::stats::threat_cv::{ThreatOptions, analyse, folds_by_match};
use crate::stats::threat_fit::{FitOptions, Observed, observe};

#[derive(Debug, Args)]
pub(super) struct FitThreatArgs {
    /// Logs and MCAP recordings (labelled on the fly), possession tables (`.csv`, `.parquet`)
    /// or datasets written by `label`, as for `report`. Tables must come from a `label` that
    /// keeps the threat samples (the `threat_samples` column).
    #[arg(required = true, value_name = "INPUT")]
    inputs: Vec<PathBuf>,
    /// Only this opponent's row (its name as in the table's `opponent` column); the pooled fit
    /// still uses every opponent.
    #[arg(long, value_name = "NAME")]
    opponent: Option<String>,
    /// A sample counts as a steal when the opponent took the ball at most this many seconds
    /// later. Default 1 s: the paper's steal lasts 1 s (§4.2), and the SDA must react within it.
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    horizon: f64,
    /// Write the per-opponent values as a `--config` fragment (`[labels.threat."TEAM"]`).
    #[arg(short, long, value_name = "FILE.toml")]
    output: Option<PathBuf>,
    /// `table` (default) or `json`.
    #[arg(long, value_enum, default_value_t = ThreatFormat::Table)]
    format: ThreatFormat,
    /// Folds of the cross-validation by match (at most one per match).
    #[arg(long, default_value_t = 5)]
    folds: usize,
    /// An opponent with fewer possessions gets the pooled values. Default 10: below that a
    /// handful of steals decides two parameters.
    #[arg(long, value_name = "N", default_value_t = 10)]
    min_possessions: usize,
    /// How many steals' worth of evidence the pooled fit counts for: an opponent's own fit gets
    /// weight steals / (steals + this). Default 10: with 10 steals a logistic slope's relative
    /// standard error is about 1/√10 ≈ 0.3, as uncertain as the difference between teams.
    #[arg(long, value_name = "STEALS", default_value_t = 10.0)]
    prior_steals: f64,
    /// Bootstrap replicates for the intervals of the M values (0: none).
    #[arg(long, value_name = "N", default_value_t = 200)]
    bootstrap: usize,
    /// Seed of the bootstrap.
    #[arg(long, default_value_t = 18)]
    seed: u64,
    #[command(flatten)]
    window: WindowArgs,
}

pub(super) fn run(context: &Context, args: &FitThreatArgs) -> anyhow::Result<Outcome> {
    if !(args.horizon.is_finite() && args.horizon > 0.0) {
        bail!(
            "--horizon {}: give a positive number of seconds",
            args.horizon
        );
    }
    if args.folds < 2 {
        bail!("--folds {}: cross-validation needs at least 2", args.folds);
    }
    if !(args.prior_steals.is_finite() && args.prior_steals >= 0.0) {
        bail!("--prior-steals {}: give a number ≥ 0", args.prior_steals);
    }
    let (labels, outcome) =
        label::load(context, &args.inputs, &context.input_options(&args.window));
    if !labels.is_empty() && labels.iter().all(|l| l.threat_samples.is_empty()) {
        bail!(
            "no threat samples in {}: possession tables written before `fit-threat` lack the \
             `threat_samples` column; label the logs again",
            args.inputs
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let without_opponent = labels.iter().filter(|l| l.opponent.is_empty()).count();
    if without_opponent > 0 && !context.quiet {
        eprintln!(
            "warning: {without_opponent} possessions without an `opponent` (an older table) are \
             left out"
        );
    }
    let observed: Vec<Observed> = labels
        .iter()
        .filter(|l| !l.opponent.is_empty())
        .map(|l| observe(l, args.horizon))
        .filter(|o| !o.samples.is_empty())
        .collect();
    if observed.is_empty() {
        bail!("no possession with threat samples in the inputs");
    }
    if let Some(name) = &args.opponent
        && !observed.iter().any(|o| &o.opponent == name)
    {
        let mut names: Vec<&str> = observed.iter().map(|o| o.opponent.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        bail!("--opponent {name:?}: no such opponent; the inputs have {names:?}");
    }
    let defaults = &context.config.labels;
    let options = ThreatOptions {
        fit: FitOptions {
            min_possessions: args.min_possessions,
            prior_steals: args.prior_steals,
        },
        folds: args.folds,
        bootstrap: args.bootstrap,
        seed: args.seed,
        default_m_enter: defaults.m_enter,
        default_m_exit_m: defaults.m_exit_m,
        only: args.opponent.clone(),
    };
    let rows = analyse(&observed, &options);
    let folds = folds_by_match(observed.iter().map(|o| o.match_name.as_str()), args.folds);
    let run = ThreatRun {
        horizon_s: args.horizon,
        matches: folds.len(),
        folds: folds.values().max().map_or(0, |f| f + 1),
        default_m_enter: defaults.m_enter,
        default_m_exit_m: defaults.m_exit_m,
    };
    let mut out = writer(None)?;
    match args.format {
        ThreatFormat::Table => out.write_all(threat_table::table(&rows, &run).as_bytes())?,
        ThreatFormat::Json => threat_table::json(&rows, &mut out)?,
    }
    out.flush()?;
    if let Some(path) = &args.output {
        let text = threat_table::config_fragment(&rows, &run)?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
        if !context.quiet {
            eprintln!(
                "per-opponent threat for {} opponents to {} (use it with --config)",
                rows.len() - 1,
                path.display()
            );
        }
    }
    Ok(outcome)
}
