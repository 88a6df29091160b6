//! Writers for `report` and `compare` results: the paper's Table 1 layout for people
//! (`table`), Markdown, JSON (a list of [`ReportRow`]s), and CSV or Parquet through polars with
//! the columns [`REPORT_COLUMNS`].

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use anyhow::bail;
use polars::prelude::*;

use crate::stats::compare::{CompareRow, summary};
use crate::stats::{OVERALL, ReportRow};

/// The columns of CSV and Parquet reports (the JSON fields, in the same order).
pub const REPORT_COLUMNS: [&str; 10] = [
    "team",
    "match",
    "skill",
    "uses",
    "successes",
    "threat_uses",
    "threat_pass_completed",
    "rate",
    "rate_ci_low",
    "rate_ci_high",
];

/// An output format of `report` and `compare`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ReportFormat {
    /// Table 1 of the paper, one block per team and group (skills without uses left out).
    Table,
    Csv,
    Json,
    Markdown,
    /// Needs `-o FILE`.
    Parquet,
}

impl ReportFormat {
    /// The format an output file's extension asks for (`.csv`, `.json`, `.md`, `.parquet`,
    /// `.pq`, `.txt`).
    pub fn from_path(path: &Path) -> Option<ReportFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "csv" => ReportFormat::Csv,
            "json" => ReportFormat::Json,
            "md" | "markdown" => ReportFormat::Markdown,
            "parquet" | "pq" => ReportFormat::Parquet,
            "txt" => ReportFormat::Table,
            _ => return None,
        })
    }
}

/// The display name of a skill code (`overall` → `Overall`).
fn skill_label(skill: &str) -> &str {
    if skill == OVERALL { "Overall" } else { skill }
}

fn ratio(k: u64, n: u64) -> String {
    format!("{k}/{n}")
}

fn rate_with_ci(row: &ReportRow) -> String {
    match (row.rate, row.rate_ci_low, row.rate_ci_high) {
        (Some(r), Some(lo), Some(hi)) => format!("{r:.2} [{lo:.2}, {hi:.2}]"),
        _ => "–".to_owned(),
    }
}

/// The rows to show people: every overall row, other rows only when used.
fn shown(row: &ReportRow) -> bool {
    row.skill == OVERALL || row.uses > 0
}

/// Table 1 for people: one block per team and group, titled `team — group (note)`.
pub fn table(rows: &[ReportRow], note: &str) -> String {
    let mut out = String::new();
    let mut current: Option<(&str, &str)> = None;
    for row in rows.iter().filter(|r| shown(r)) {
        let key = (row.team.as_str(), row.match_name.as_str());
        if current != Some(key) {
            if current.is_some() {
                out.push('\n');
            }
            current = Some(key);
            let _ = writeln!(out, "{} — {} ({note})", row.team, row.match_name);
            out.push_str("Skill   Success/Total   rate [95% CI]        P + Pass\n");
        }
        let _ = writeln!(
            out,
            "{:<8}{:<16}{:<21}{}",
            skill_label(&row.skill),
            ratio(row.successes, row.uses),
            rate_with_ci(row),
            ratio(row.threat_pass_completed, row.threat_uses)
        );
    }
    if out.is_empty() {
        out.push_str("no possessions\n");
    }
    out
}

/// One Markdown table with a line per team, group and skill.
pub fn markdown(rows: &[ReportRow]) -> String {
    let mut out = String::from(
        "| team | match | skill | Success/Total | rate [95% CI] | P + Pass |\n|---|---|---|---:|---|---:|\n",
    );
    for row in rows.iter().filter(|r| shown(r)) {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} |",
            row.team.replace('|', "\\|"),
            row.match_name.replace('|', "\\|"),
            skill_label(&row.skill),
            ratio(row.successes, row.uses),
            rate_with_ci(row),
            ratio(row.threat_pass_completed, row.threat_uses)
        );
    }
    out
}

/// Report rows as a data frame with [`REPORT_COLUMNS`].
pub fn data_frame(rows: &[ReportRow]) -> PolarsResult<DataFrame> {
    macro_rules! col {
        ($name:expr, $f:expr) => {
            Column::new($name.into(), rows.iter().map($f).collect::<Vec<_>>())
        };
    }
    DataFrame::new(
        rows.len(),
        vec![
            col!("team", |r| r.team.as_str()),
            col!("match", |r| r.match_name.as_str()),
            col!("skill", |r| r.skill.as_str()),
            col!("uses", |r| r.uses),
            col!("successes", |r| r.successes),
            col!("threat_uses", |r| r.threat_uses),
            col!("threat_pass_completed", |r| r.threat_pass_completed),
            col!("rate", |r| r.rate),
            col!("rate_ci_low", |r| r.rate_ci_low),
            col!("rate_ci_high", |r| r.rate_ci_high),
        ],
    )
}

/// Writes a report in `format` to `out`; `note` titles the blocks of `table`.
pub fn write_report(
    out: &mut dyn Write,
    format: ReportFormat,
    rows: &[ReportRow],
    note: &str,
) -> anyhow::Result<()> {
    match format {
        ReportFormat::Table => out.write_all(table(rows, note).as_bytes())?,
        ReportFormat::Markdown => out.write_all(markdown(rows).as_bytes())?,
        ReportFormat::Json => {
            serde_json::to_writer_pretty(&mut *out, rows)?;
            out.write_all(b"\n")?;
        }
        ReportFormat::Csv => CsvWriter::new(&mut *out).finish(&mut data_frame(rows)?)?,
        ReportFormat::Parquet => {
            let mut buffer = Vec::new();
            ParquetWriter::new(&mut buffer).finish(&mut data_frame(rows)?)?;
            out.write_all(&buffer)?;
        }
    }
    out.flush()?;
    Ok(())
}

fn optional(value: Option<f64>, digits: usize) -> String {
    value.map_or_else(|| "–".to_owned(), |v| format!("{v:.digits$}"))
}

/// Writes a comparison: `table` (one line per team and skill, then the summary), `markdown`
/// or `json` (`{"rows": [...], "summary": [...]}`).
pub fn write_comparison(
    out: &mut dyn Write,
    format: ReportFormat,
    rows: &[CompareRow],
) -> anyhow::Result<()> {
    let lines = summary(rows);
    match format {
        ReportFormat::Json => {
            let value = serde_json::json!({ "rows": rows, "summary": lines });
            serde_json::to_writer_pretty(&mut *out, &value)?;
            out.write_all(b"\n")?;
        }
        ReportFormat::Table | ReportFormat::Markdown => {
            let markdown = format == ReportFormat::Markdown;
            let mut text = String::new();
            let header = [
                "team",
                "skill",
                "baseline",
                "candidate",
                "difference",
                "test",
                "p",
                "",
            ];
            let cells = |row: &CompareRow| {
                [
                    row.team.clone(),
                    skill_label(&row.skill).to_owned(),
                    format!(
                        "{} {}",
                        ratio(row.baseline_successes, row.baseline_uses),
                        optional(row.baseline_rate, 2)
                    ),
                    format!(
                        "{} {}",
                        ratio(row.candidate_successes, row.candidate_uses),
                        optional(row.candidate_rate, 2)
                    ),
                    row.difference
                        .map_or_else(|| "–".to_owned(), |d| format!("{d:+.2}")),
                    row.test.map_or("–", |t| t.name()).to_owned(),
                    optional(row.p_value, 3),
                    if row.significant { "*" } else { "" }.to_owned(),
                ]
            };
            let body: Vec<[String; 8]> = rows.iter().map(cells).collect();
            if markdown {
                let _ = writeln!(text, "| {} |", header.join(" | "));
                let _ = writeln!(text, "|{}", "---|".repeat(header.len()));
                for line in &body {
                    let _ = writeln!(text, "| {} |", line.join(" | "));
                }
            } else {
                let widths: Vec<usize> = (0..header.len())
                    .map(|i| {
                        body.iter()
                            .map(|l| l[i].chars().count())
                            .chain([header[i].len()])
                            .max()
                            .unwrap_or(0)
                    })
                    .collect();
                let line = |cells: Vec<&str>| {
                    let padded: Vec<String> = cells
                        .iter()
                        .zip(&widths)
                        .map(|(c, w)| format!("{c:<w$}"))
                        .collect();
                    padded.join("  ").trim_end().to_owned()
                };
                let _ = writeln!(text, "{}", line(header.to_vec()));
                for cells in &body {
                    let _ = writeln!(text, "{}", line(cells.iter().map(String::as_str).collect()));
                }
            }
            text.push('\n');
            for sentence in &lines {
                let _ = writeln!(text, "{sentence}");
            }
            out.write_all(text.as_bytes())?;
        }
        ReportFormat::Csv | ReportFormat::Parquet => {
            bail!("compare writes table, markdown or json")
        }
    }
    out.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::labels::Skill;
    use crate::stats::tests::label;
    use crate::stats::{ReportOptions, report};

    fn rows() -> Vec<ReportRow> {
        let mut labels = Vec::new();
        for i in 0..10 {
            let end = if i < 7 { "kick" } else { "stolen" };
            let outcome = if i < 3 { "completed" } else { "" };
            labels.push(label(
                "RoboDragons",
                "m",
                Skill::Kick,
                i < 4,
                end,
                "pass",
                outcome,
            ));
        }
        report(&labels, &ReportOptions::default())
    }

    #[test]
    fn table_one_layout() {
        let text = table(&rows(), "maneuver");
        let expected = "RoboDragons — m (maneuver)\n\
            Skill   Success/Total   rate [95% CI]        P + Pass\n\
            K       7/10            0.70 [0.40, 0.89]    3/4\n\
            Overall 7/10            0.70 [0.40, 0.89]    3/4\n";
        assert_eq!(text, expected);
        assert_eq!(table(&[], "x"), "no possessions\n");
    }

    #[test]
    fn machine_formats_have_the_documented_columns() {
        let rows = rows();
        let mut json = Vec::new();
        write_report(&mut json, ReportFormat::Json, &rows, "").unwrap();
        let value: serde_json::Value = serde_json::from_slice(&json).unwrap();
        let first = value.as_array().unwrap()[0].as_object().unwrap();
        let mut keys: Vec<&str> = first.keys().map(String::as_str).collect();
        keys.sort_unstable();
        let mut expected = REPORT_COLUMNS.to_vec();
        expected.sort_unstable();
        assert_eq!(keys, expected);
        let mut csv = Vec::new();
        write_report(&mut csv, ReportFormat::Csv, &rows, "").unwrap();
        let csv = String::from_utf8(csv).unwrap();
        assert_eq!(csv.lines().next().unwrap(), REPORT_COLUMNS.join(","));
        assert!(csv.contains("\nRoboDragons,m,K,10,7,4,3,0.7,"), "{csv}");
        // Unused skills have empty rates.
        assert!(csv.contains("\nRoboDragons,m,D-M,0,0,0,0,,,\n"), "{csv}");
        let mut md = Vec::new();
        write_report(&mut md, ReportFormat::Markdown, &rows, "").unwrap();
        assert!(
            String::from_utf8(md)
                .unwrap()
                .contains("| RoboDragons | m | K | 7/10 |")
        );
        assert_eq!(
            ReportFormat::from_path(Path::new("x.PQ")),
            Some(ReportFormat::Parquet)
        );
    }
}
