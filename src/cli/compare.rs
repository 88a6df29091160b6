//! `ssl-skills compare --baseline A... --candidate B...` (or `compare INPUT... --baseline-tag X
//! --candidate-tag Y`): per team and skill, the two success rates, their difference, a
//! two-proportion z-test or Fisher's exact test (when an expected cell is below 5) and a plain
//! statement of which differences are significant at α = 0.05.

use std::path::PathBuf;

use anyhow::{Context as _, bail};
use clap::Args;

use super::report::{FilterArgs, writer};
use super::{Context, Outcome, WindowArgs, label};
use crate::labels::PossessionLabel;
use crate::output::report::{ReportFormat, write_comparison};
use crate::stats::GroupBy;
use crate::stats::compare::compare;

#[derive(Debug, Args)]
pub(super) struct CompareArgs {
    /// The baseline's inputs (logs, MCAP, possession tables, datasets; as for `report`).
    #[arg(long, value_name = "INPUT", num_args = 1.., requires = "candidate")]
    baseline: Vec<PathBuf>,
    /// The candidate's inputs.
    #[arg(long, value_name = "INPUT", num_args = 1.., requires = "baseline")]
    candidate: Vec<PathBuf>,
    /// Inputs split by tag (with --baseline-tag and --candidate-tag) instead of --baseline and
    /// --candidate.
    #[arg(value_name = "INPUT", conflicts_with_all = ["baseline", "candidate"])]
    inputs: Vec<PathBuf>,
    /// With INPUT...: the tag of the baseline's matches (see --tag-pattern).
    #[arg(long, value_name = "TAG", requires = "candidate_tag")]
    baseline_tag: Option<String>,
    /// With INPUT...: the tag of the candidate's matches.
    #[arg(long, value_name = "TAG", requires = "baseline_tag")]
    candidate_tag: Option<String>,
    #[command(flatten)]
    filters: FilterArgs,
    /// `table` (default), `markdown` or `json` ({"rows": [...], "summary": [...]}).
    #[arg(long, value_enum, default_value_t = ReportFormat::Table)]
    format: ReportFormat,
    /// Write to FILE instead of standard output.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    #[command(flatten)]
    window: WindowArgs,
}

pub(super) fn run(context: &Context, args: &CompareArgs) -> anyhow::Result<Outcome> {
    if matches!(args.format, ReportFormat::Csv | ReportFormat::Parquet) {
        bail!("compare writes --format table, markdown or json");
    }
    let options = args.filters.options(GroupBy::Team)?;
    let input_options = context.input_options(&args.window);
    let (baseline, candidate, outcome): (Vec<PossessionLabel>, Vec<PossessionLabel>, Outcome) =
        if !args.baseline.is_empty() {
            let (b, ob) = label::load(context, &args.baseline, &input_options);
            let (c, oc) = label::load(context, &args.candidate, &input_options);
            (b, c, ob.merge(oc))
        } else {
            let (Some(b_tag), Some(c_tag)) = (&args.baseline_tag, &args.candidate_tag) else {
                bail!(
                    "give --baseline and --candidate, or INPUT... with --baseline-tag and --candidate-tag"
                );
            };
            if args.inputs.is_empty() {
                bail!("no INPUT to split by --baseline-tag and --candidate-tag");
            }
            let (all, outcome) = label::load(context, &args.inputs, &input_options);
            let (b, c): (Vec<_>, Vec<_>) = all
                .into_iter()
                .filter(|l| {
                    let tag = options.tags.tag(&l.match_name);
                    tag == *b_tag || tag == *c_tag
                })
                .partition(|l| options.tags.tag(&l.match_name) == *b_tag);
            (b, c, outcome)
        };
    if baseline.is_empty() || candidate.is_empty() {
        eprintln!(
            "warning: {} baseline and {} candidate possessions",
            baseline.len(),
            candidate.len()
        );
    }
    let rows = compare(&baseline, &candidate, &options);
    let mut out = writer(args.output.as_deref())?;
    write_comparison(&mut out, args.format, &rows).context("writing the comparison")?;
    Ok(outcome)
}
