//! `ssl-skills report INPUT...`: the paper's Table 1 (per team and match, for each skill:
//! Success/Total uses, rate with a Wilson 95 % interval, P + Pass) from logs, MCAP recordings,
//! possession tables or datasets; see [`crate::stats`] for the definitions.

use std::fs::File;
use std::io::{BufWriter, IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};

use anyhow::{Context as _, anyhow, bail};
use clap::Args;
use regex::Regex;

use super::{Context, Outcome, WindowArgs, label};
use crate::output::raster::{PlotFormat, write_plot};
use crate::output::report::{ReportFormat, write_report};
use crate::output::{plot, timeline};
use crate::stats::{GroupBy, ReportOptions, SideFilter, SkillSource, TagRule, report};

#[derive(Debug, Args)]
pub(super) struct ReportArgs {
    /// Logs (`.log`, `.log.gz`) and MCAP recordings (`.mcap`), labelled on the fly (in
    /// parallel, one per core at a time); possession tables written by `label` (`.csv`,
    /// `.parquet`); or dataset directories written by `label --dataset`.
    #[arg(required = true, value_name = "INPUT")]
    inputs: Vec<PathBuf>,
    #[command(flatten)]
    filters: FilterArgs,
    /// What to group by besides the team: the match (the file name without extensions), the
    /// team alone (`match` = `all`), the tag of the match name (see --tag-pattern), or the half
    /// where the possession started.
    #[arg(long, value_enum, default_value_t = GroupBy::Match)]
    by: GroupBy,
    /// Output format (default: from the extension of -o, else `table`). JSON is a list of
    /// rows {team, match, skill, uses, successes, threat_uses, threat_pass_completed, rate,
    /// rate_ci_low, rate_ci_high}; CSV and Parquet have those columns.
    #[arg(long, value_enum)]
    format: Option<ReportFormat>,
    /// Write to FILE instead of standard output (needed for Parquet).
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Also draw per-skill success rates with their intervals, one bar per team, and a field
    /// map of where possessions started and where the ball was lost without a kick: `.svg`, or
    /// `.png` (rendered with a bundled font, no system libraries).
    #[arg(long, value_name = "FILE.svg|.png")]
    plot: Option<PathBuf>,
    /// Also draw a timeline per match: each team's possessions along the log's clock, kicks
    /// and goals marked; `.svg` or `.png`.
    #[arg(long, value_name = "FILE.svg|.png")]
    timeline: Option<PathBuf>,
    #[command(flatten)]
    window: WindowArgs,
}

/// Which possessions count and under which skill (shared with `compare`).
#[derive(Debug, Args)]
pub(super) struct FilterArgs {
    /// Only this team (its name or colour, any case).
    #[arg(long, value_name = "NAME")]
    team: Option<String>,
    /// Only possessions that started in this half of the possessing team (the paper allowed
    /// dribbling only in the offensive half).
    #[arg(long, value_enum, default_value_t = SideFilter::All)]
    side: SideFilter,
    /// Count each possession under the maneuver the robot executed, or under the skill the
    /// Skill Decision Algorithm chose at its start.
    #[arg(long, value_enum, default_value_t = SkillSource::Maneuver)]
    skill_source: SkillSource,
    /// The tag of a match: the first capture group of this regular expression applied to the
    /// match name (the file name without directory and extensions); names it does not match
    /// are `untagged`. Default: the part before the first `_` (`rc2024_final` → `rc2024`).
    #[arg(long, value_name = "REGEX")]
    tag_pattern: Option<String>,
}

impl FilterArgs {
    pub(super) fn options(&self, by: GroupBy) -> anyhow::Result<ReportOptions> {
        let tags = match &self.tag_pattern {
            Some(pattern) => TagRule::Pattern(
                Regex::new(pattern).with_context(|| format!("--tag-pattern {pattern:?}"))?,
            ),
            None => TagRule::BeforeUnderscore,
        };
        Ok(ReportOptions {
            by,
            team: self.team.clone(),
            side: self.side,
            skill_source: self.skill_source,
            tags,
        })
    }

    /// The note in each table block's title: skill source and side.
    pub(super) fn note(&self) -> String {
        match self.side {
            SideFilter::All => self.skill_source.name().to_owned(),
            SideFilter::Offensive => format!("{}, offensive half", self.skill_source.name()),
            SideFilter::Defensive => format!("{}, defensive half", self.skill_source.name()),
        }
    }
}

/// The format of a plot path, checked before any work is done.
fn plot_format(option: &str, path: &Path) -> anyhow::Result<PlotFormat> {
    PlotFormat::from_path(path).ok_or_else(|| {
        anyhow!(
            "{option} {}: the plot file must end in .svg or .png",
            path.display()
        )
    })
}

/// Where output goes: a file, or standard output.
pub(super) fn writer(output: Option<&Path>) -> anyhow::Result<Box<dyn std::io::Write>> {
    Ok(match output {
        Some(path) => Box::new(BufWriter::new(
            File::create(path).with_context(|| format!("creating {}", path.display()))?,
        )),
        None => Box::new(std::io::stdout().lock()),
    })
}

pub(super) fn run(context: &Context, args: &ReportArgs) -> anyhow::Result<Outcome> {
    let format = args
        .format
        .or_else(|| args.output.as_deref().and_then(ReportFormat::from_path))
        .unwrap_or(ReportFormat::Table);
    if format == ReportFormat::Parquet && args.output.is_none() && std::io::stdout().is_terminal() {
        bail!("Parquet is binary: give -o FILE.parquet (or redirect standard output)");
    }
    let plot_to = match &args.plot {
        Some(path) => Some((path, plot_format("--plot", path)?)),
        None => None,
    };
    let timeline_to = match &args.timeline {
        Some(path) => Some((path, plot_format("--timeline", path)?)),
        None => None,
    };
    let options = args.filters.options(args.by)?;
    let (labels, outcome) =
        label::load(context, &args.inputs, &context.input_options(&args.window));
    let rows = report(&labels, &options);
    let mut out = writer(args.output.as_deref())?;
    write_report(&mut out, format, &rows, &args.filters.note()).with_context(|| {
        match &args.output {
            Some(path) => format!("writing {}", path.display()),
            None => "writing the report".to_owned(),
        }
    })?;
    out.flush()?;
    if plot_to.is_none() && timeline_to.is_none() {
        return Ok(outcome);
    }
    let kept: Vec<_> = labels
        .iter()
        .filter(|l| options.keeps(l))
        .cloned()
        .collect();
    if let Some((path, format)) = plot_to {
        let by_team = report(
            &kept,
            &ReportOptions {
                by: GroupBy::Team,
                ..options.clone()
            },
        );
        write_plot(path, format, &plot::svg(&by_team, &kept))?;
    }
    if let Some((path, format)) = timeline_to {
        write_plot(path, format, &timeline::svg(&kept))?;
    }
    Ok(outcome)
}
