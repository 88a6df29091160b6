//! `validate`'s report as a table for the terminal, as markdown (`docs/validation.md`'s form)
//! or as JSON (one object, the fields of [`ValidationReport`]), with the experiments' section
//! after the game's when `--experiments` ran.

use std::io::{self, Write};

use crate::validation::ValidationReport;
use crate::validation::experiments::ExperimentsReport;
use crate::validation::matching::Confusion;

/// The output formats of `validate`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ValidationFormat {
    #[default]
    Table,
    Json,
    Markdown,
}

fn figure(value: Option<f64>) -> String {
    value.map_or_else(|| "n/a".to_owned(), |v| format!("{v:.3}"))
}

/// One line of figures: (metric, value, counts, target).
type Line = (String, String, String, String);

/// The target of `metric`, as the tables show it (empty without one).
fn target(r: &ValidationReport, metric: &str) -> String {
    r.targets
        .iter()
        .find(|t| t.metric == metric)
        .map_or_else(String::new, |t| {
            format!("≥ {:.2} {}", t.target, if t.met { "met" } else { "MISSED" })
        })
}

/// The figures with their counts and targets, one line each.
fn lines(r: &ValidationReport) -> Vec<Line> {
    let target = |metric: &str| target(r, metric);
    let row = |name: &str, value: Option<f64>, counts: String| {
        (name.to_owned(), figure(value), counts, target(name))
    };
    vec![
        row(
            "p_frame_agreement",
            r.p_frame_agreement,
            format!("{} frames", r.frames_compared),
        ),
        row(
            "a_frame_agreement",
            r.a_frame_agreement,
            format!("{} frames", r.frames_compared),
        ),
        row(
            "maneuver_accuracy",
            r.maneuver_accuracy,
            format!("{} possessions", r.maneuver_confusion.total()),
        ),
        row(
            "maneuver_accuracy_kicked",
            r.maneuver_accuracy_kicked,
            format!("{} possessions", r.maneuver_confusion_kicked.total()),
        ),
        row(
            "sda_accuracy",
            r.sda_accuracy,
            format!("{} possessions", r.sda_confusion.total()),
        ),
        row(
            "kick_precision",
            r.kick_precision,
            format!("{}/{}", r.kicks_matched, r.kicks_detected),
        ),
        row(
            "kick_recall",
            r.kick_recall,
            format!("{}/{}", r.kicks_matched, r.kicks_true),
        ),
        row(
            "kick_target_accuracy",
            r.kick_target_accuracy,
            format!("{} kicks", r.kicks_true),
        ),
        row(
            "pass_outcome_accuracy",
            r.pass_outcome_accuracy,
            format!("{} passes", r.passes_true),
        ),
        row(
            "possession_precision",
            r.possession_precision,
            format!("{}/{}", r.possessions_matched, r.possessions_labelled),
        ),
        row(
            "possession_recall",
            r.possession_recall,
            format!("{}/{}", r.possessions_matched, r.possessions_true),
        ),
        (
            "table1_cells_within".to_owned(),
            format!("{}/{}", r.table1_cells_within, r.table1_cells),
            "max(1, 10 %)".to_owned(),
            target("table1_cells_within_share"),
        ),
    ]
}

/// The experiments' figures, one line each, as [`lines`].
fn experiment_lines(r: &ValidationReport, e: &ExperimentsReport) -> Vec<Line> {
    let row = |name: &str, value: Option<f64>, counts: String| {
        let metric = format!("experiments.{name}");
        (name.to_owned(), figure(value), counts, target(r, &metric))
    };
    let possessions = |c: &Confusion| format!("{} possessions", c.total());
    vec![
        row(
            "p_frame_agreement",
            e.p_frame_agreement,
            format!("{} frames", e.frames_compared),
        ),
        row(
            "a_frame_agreement",
            e.a_frame_agreement,
            format!("{} frames", e.frames_compared),
        ),
        row(
            "maneuver_accuracy",
            e.maneuver_accuracy,
            possessions(&e.maneuver_confusion),
        ),
        row(
            "maneuver_accuracy_kicked",
            e.maneuver_accuracy_kicked,
            possessions(&e.maneuver_confusion_kicked),
        ),
        row(
            "sda_maneuver_accuracy",
            e.sda_maneuver_accuracy,
            possessions(&e.sda_maneuver_confusion),
        ),
        row(
            "possession_precision",
            e.possession_precision,
            format!(
                "{}/{}",
                e.rho_possessions_matched, e.rho_possessions_labelled
            ),
        ),
        row(
            "possession_recall",
            e.possession_recall,
            format!("{}/{}", e.rho_possessions_matched, e.rho_possessions_true),
        ),
        row(
            "pass_reached_agreement",
            e.pass_reached_agreement,
            format!("{} episodes", e.episodes_rho_fired),
        ),
        row(
            "pass_outcome_agreement",
            e.pass_outcome_agreement,
            format!("{} episodes", e.episodes_rho_fired),
        ),
        row(
            "kick_found",
            e.kick_found,
            format!("{}/{}", e.successes_kick_found, e.successes_rho_fired),
        ),
    ]
}

fn write_lines(out: &mut dyn Write, lines: Vec<Line>, markdown: bool) -> io::Result<()> {
    if markdown {
        writeln!(out, "| metric | value | counts | target |")?;
        writeln!(out, "|---|---|---|---|")?;
        for (name, value, counts, target) in lines {
            writeln!(out, "| `{name}` | {value} | {counts} | {target} |")?;
        }
    } else {
        for (name, value, counts, target) in lines {
            writeln!(out, "{name:<24}{value:>8}  {counts:<18}{target}")?;
        }
    }
    Ok(())
}

fn write_experiments(
    out: &mut dyn Write,
    r: &ValidationReport,
    e: &ExperimentsReport,
    markdown: bool,
) -> io::Result<()> {
    writeln!(
        out,
        "\nExperiments: {} episodes ({} per cell and approach, {} cells × A-D, D-R, D-M, SDA), \
         {} without a possession of ρ\n",
        e.episodes,
        e.episodes_per_cell,
        e.cells.len(),
        e.episodes_without_rho_possession
    )?;
    write_lines(out, experiment_lines(r, e), markdown)?;
    write_confusion(
        out,
        "Experiments, forced approach: executed maneuver",
        &e.maneuver_confusion,
        markdown,
    )?;
    for m in &e.maneuver_by_experiment {
        write_confusion(
            out,
            &format!(
                "Experiments, forced approach, {} only ({})",
                m.experiment.name(),
                figure(m.maneuver_accuracy)
            ),
            &m.maneuver_confusion,
            markdown,
        )?;
    }
    write_confusion(
        out,
        "Experiments, forced approach, possessions ending in a kick",
        &e.maneuver_confusion_kicked,
        markdown,
    )?;
    write_confusion(
        out,
        "Experiments, SDA: executed maneuver",
        &e.sda_maneuver_confusion,
        markdown,
    )?;
    write_confusion(
        out,
        "Experiments: judge's outcome against ρ's last detected kick",
        &e.judge_confusion,
        markdown,
    )
}

fn write_confusion(
    out: &mut dyn Write,
    title: &str,
    c: &Confusion,
    markdown: bool,
) -> io::Result<()> {
    if markdown {
        writeln!(out, "\n{title} (rows: truth; columns: labelled)\n")?;
        writeln!(out, "| | {} |", c.columns.join(" | "))?;
        writeln!(out, "|---|{}", "---|".repeat(c.columns.len()))?;
        for (name, row) in c.rows.iter().zip(&c.counts) {
            let cells: Vec<String> = row.iter().map(u64::to_string).collect();
            writeln!(out, "| {name} | {} |", cells.join(" | "))?;
        }
    } else {
        writeln!(out, "\n{title} (rows: truth; columns: labelled)")?;
        // Wide enough for the longest name (`intercepted`) and a space.
        let width = c
            .rows
            .iter()
            .chain(&c.columns)
            .map(String::len)
            .max()
            .unwrap_or(8)
            + 1;
        write!(out, "{:<width$}", "")?;
        for column in &c.columns {
            write!(out, "{column:>width$}")?;
        }
        writeln!(out)?;
        for (name, row) in c.rows.iter().zip(&c.counts) {
            write!(out, "{name:<width$}")?;
            for n in row {
                write!(out, "{n:>width$}")?;
            }
            writeln!(out)?;
        }
    }
    Ok(())
}

/// Writes the report in `format`.
pub fn write_report(
    out: &mut dyn Write,
    format: ValidationFormat,
    r: &ValidationReport,
) -> io::Result<()> {
    if format == ValidationFormat::Json {
        serde_json::to_writer_pretty(&mut *out, r)?;
        return writeln!(out);
    }
    let markdown = format == ValidationFormat::Markdown;
    let header = format!(
        "validate: seed {}, {} simulated minutes, labelled from {}, ssl-skills {}",
        r.seed,
        r.minutes,
        r.source.name(),
        r.version
    );
    writeln!(out, "{header}{}", if markdown { "\n" } else { "" })?;
    write_lines(out, lines(r), markdown)?;
    write_confusion(out, "Maneuver", &r.maneuver_confusion, markdown)?;
    write_confusion(
        out,
        "Maneuver, possessions ending in a kick",
        &r.maneuver_confusion_kicked,
        markdown,
    )?;
    write_confusion(out, "SDA at the start", &r.sda_confusion, markdown)?;
    write_confusion(out, "Kick target", &r.kick_target_confusion, markdown)?;
    write_confusion(out, "Pass outcome", &r.pass_outcome_confusion, markdown)?;
    let off: Vec<String> = r
        .table1
        .iter()
        .filter(|c| !c.within)
        .map(|c| {
            format!(
                "{} {} {}: truth {}, labelled {}",
                c.team, c.skill, c.column, c.truth, c.labelled
            )
        })
        .collect();
    writeln!(out)?;
    if off.is_empty() {
        writeln!(out, "Table 1: every cell within max(1, 10 %) of the truth")?;
    } else {
        writeln!(out, "Table 1 cells outside max(1, 10 %):")?;
        for line in off {
            writeln!(out, "{}{line}", if markdown { "- " } else { "  " })?;
        }
    }
    if let Some(e) = &r.experiments {
        write_experiments(out, r, e, markdown)?;
    }
    writeln!(
        out,
        "\n{}",
        if r.all_targets_met {
            "every target met"
        } else {
            "targets missed (exit code 1)"
        }
    )
}
