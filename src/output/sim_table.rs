//! Writers for `simulate` results ([`crate::sim::Row`]): the paper's Tables 2–4 layout for
//! people (one block per experiment, approaches down, cells across, ours beside the paper's),
//! Markdown in the same layout, CSV with [`SIM_COLUMNS`], and JSON (a list of rows).

use std::fmt::Write as _;
use std::io::Write;

use crate::sim::{Experiment, Row};

/// The columns of the CSV output (the JSON fields, in the same order).
pub const SIM_COLUMNS: [&str; 12] = [
    "experiment",
    "opponent",
    "d_t_mm",
    "approach",
    "episodes",
    "successes",
    "steals",
    "rate",
    "ci_low",
    "ci_high",
    "paper_successes",
    "paper_episodes",
];

/// An output format of `simulate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SimFormat {
    /// The paper's table layout.
    Table,
    Csv,
    Json,
    Markdown,
}

/// The cells (opponent, d_T) of one experiment in first-seen order.
fn columns(rows: &[&Row]) -> Vec<(crate::sim::Opponent, u32)> {
    let mut columns = Vec::new();
    for row in rows {
        let key = (row.opponent, row.d_t_mm);
        if !columns.contains(&key) {
            columns.push(key);
        }
    }
    columns
}

fn approaches(rows: &[&Row]) -> Vec<crate::sim::Approach> {
    let mut out = Vec::new();
    for row in rows {
        if !out.contains(&row.approach) {
            out.push(row.approach);
        }
    }
    out
}

fn entry(row: Option<&&Row>) -> String {
    let Some(row) = row else {
        return "–".to_owned();
    };
    let paper = match (row.paper_successes, row.paper_episodes) {
        (Some(k), Some(n)) => format!("{k}/{n}"),
        _ => "–".to_owned(),
    };
    format!(
        "{}/{} [{:.2}, {:.2}] ({paper})",
        row.successes, row.episodes, row.ci_low, row.ci_high
    )
}

/// Blocks of (experiment, rows of it).
fn by_experiment(rows: &[Row]) -> Vec<(Experiment, Vec<&Row>)> {
    let mut blocks: Vec<(Experiment, Vec<&Row>)> = Vec::new();
    for row in rows {
        match blocks.iter_mut().find(|(e, _)| *e == row.experiment) {
            Some((_, block)) => block.push(row),
            None => blocks.push((row.experiment, vec![row])),
        }
    }
    blocks
}

fn grid(rows: &[Row]) -> Vec<(Experiment, Vec<String>, Vec<Vec<String>>)> {
    by_experiment(rows)
        .into_iter()
        .map(|(experiment, block)| {
            let cols = columns(&block);
            let mut header = vec!["approach".to_owned()];
            header.extend(
                cols.iter()
                    .map(|(opponent, d)| format!("{} d_T={d} mm", opponent.name())),
            );
            let body = approaches(&block)
                .into_iter()
                .map(|approach| {
                    let mut line = vec![approach.name().to_owned()];
                    line.extend(cols.iter().map(|&(opponent, d)| {
                        entry(block.iter().find(|r| {
                            r.approach == approach && r.opponent == opponent && r.d_t_mm == d
                        }))
                    }));
                    line
                })
                .collect();
            (experiment, header, body)
        })
        .collect()
}

/// The tables for people: successes/episodes with the Wilson 95 % interval, the paper's count
/// in parentheses.
pub fn table(rows: &[Row]) -> String {
    let mut out = String::new();
    for (experiment, header, body) in grid(rows) {
        let _ = writeln!(
            out,
            "{} — successes/episodes [95 % interval] (paper)",
            experiment.name()
        );
        let widths: Vec<usize> = (0..header.len())
            .map(|i| {
                body.iter()
                    .map(|l| l[i].chars().count())
                    .chain([header[i].chars().count()])
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        for line in std::iter::once(&header).chain(&body) {
            let cells: Vec<String> = line
                .iter()
                .zip(&widths)
                .map(|(c, w)| format!("{c:<w$}"))
                .collect();
            let _ = writeln!(out, "  {}", cells.join("  ").trim_end());
        }
        out.push('\n');
    }
    out
}

/// The same tables in Markdown.
pub fn markdown(rows: &[Row]) -> String {
    let mut out = String::new();
    for (experiment, header, body) in grid(rows) {
        let _ = writeln!(
            out,
            "**{}** — successes/episodes [95 % interval] (paper)\n",
            experiment.name()
        );
        let _ = writeln!(out, "| {} |", header.join(" | "));
        let _ = writeln!(out, "|{}", "---|".repeat(header.len()));
        for line in &body {
            let _ = writeln!(out, "| {} |", line.join(" | "));
        }
        out.push('\n');
    }
    out
}

fn opt(v: Option<u32>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

/// Writes `rows` in `format`.
pub fn write_rows(out: &mut dyn Write, format: SimFormat, rows: &[Row]) -> std::io::Result<()> {
    match format {
        SimFormat::Table => out.write_all(table(rows).as_bytes()),
        SimFormat::Markdown => out.write_all(markdown(rows).as_bytes()),
        SimFormat::Json => {
            serde_json::to_writer_pretty(&mut *out, rows)?;
            out.write_all(b"\n")
        }
        SimFormat::Csv => {
            writeln!(out, "{}", SIM_COLUMNS.join(","))?;
            for r in rows {
                writeln!(
                    out,
                    "{},{},{},{},{},{},{},{:.4},{:.4},{:.4},{},{}",
                    r.experiment.name(),
                    r.opponent.name(),
                    r.d_t_mm,
                    r.approach.name(),
                    r.episodes,
                    r.successes,
                    r.steals,
                    r.rate,
                    r.ci_low,
                    r.ci_high,
                    opt(r.paper_successes),
                    opt(r.paper_episodes)
                )?;
            }
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Approach, Opponent};

    fn row(approach: Approach, d: u32, k: u32, paper: Option<u32>) -> Row {
        Row {
            experiment: Experiment::Exp1,
            opponent: Opponent::DriveToBall,
            d_t_mm: d,
            approach,
            episodes: 10,
            successes: k,
            steals: 10 - k,
            rate: f64::from(k) / 10.0,
            ci_low: 0.1,
            ci_high: 0.9,
            paper_successes: paper,
            paper_episodes: paper.map(|_| 100),
        }
    }

    #[test]
    fn the_table_puts_approaches_down_and_cells_across() {
        let rows = [
            row(Approach::AlignNonDribbling, 260, 1, Some(15)),
            row(Approach::AlignNonDribbling, 360, 2, Some(11)),
            row(Approach::Sda, 260, 7, None),
        ];
        let text = table(&rows);
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].starts_with("EXP1"));
        assert!(lines[1].contains("drive-to-ball d_T=260 mm") && lines[1].contains("d_T=360 mm"));
        assert!(lines[2].starts_with("  A-D") && lines[2].contains("1/10 [0.10, 0.90] (15/100)"));
        assert!(
            lines[3].starts_with("  SDA") && lines[3].contains("(–)") && lines[3].ends_with("–")
        );
    }

    #[test]
    fn csv_and_json_carry_every_column() {
        let rows = [row(Approach::DribblingMove, 860, 9, Some(97))];
        let mut csv = Vec::new();
        write_rows(&mut csv, SimFormat::Csv, &rows).unwrap();
        let csv = String::from_utf8(csv).unwrap();
        assert_eq!(
            csv.lines().nth(1),
            Some("EXP1,drive-to-ball,860,D-M,10,9,1,0.9000,0.1000,0.9000,97,100")
        );
        let mut json = Vec::new();
        write_rows(&mut json, SimFormat::Json, &rows).unwrap();
        let value: serde_json::Value = serde_json::from_slice(&json).unwrap();
        let fields: Vec<&str> = value[0]
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        let mut expected = SIM_COLUMNS.to_vec();
        expected.sort_unstable();
        let mut fields = fields;
        fields.sort_unstable();
        assert_eq!(fields, expected);
        assert_eq!(value[0]["approach"], "D-M");
        assert_eq!(value[0]["experiment"], "EXP1");
    }
}
