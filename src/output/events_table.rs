//! The events table that `ssl-skills events` writes: one row per touch, kick, possession, pass
//! and shot, as CSV, Parquet or JSON lines. Columns (SI units in the names):
//! `type, t_s, t_end_s, log_time_ns, team, robot_id, other_team, other_robot_id, x_m, y_m,
//! speed_mps, outcome, chipped` (`chipped` for kicks where the ball's height is known).
//!
//! - `touch`: `robot` starts touching the ball at (x, y).
//! - `kick`: every kick; `other` is the first robot to touch the ball after it, `outcome` how
//!   the ball's path ended, `t_end_s` when.
//! - `pass` / `shot`: the same row again for kicks aimed at a teammate (`other` is then the
//!   intended receiver, the actual receiver is in the `kick` row) or at the goal.
//! - `possession`: from `t_s` to `t_end_s`, `outcome` how it ended, `other` who took the ball.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::Context as _;
use polars::prelude::*;
use serde::Serialize;

use crate::events::{Event, KickTarget};
use crate::world::RobotKey;

/// The column names, in order.
pub const COLUMNS: [&str; 13] = [
    "type",
    "t_s",
    "t_end_s",
    "log_time_ns",
    "team",
    "robot_id",
    "other_team",
    "other_robot_id",
    "x_m",
    "y_m",
    "speed_mps",
    "outcome",
    "chipped",
];

/// One row of the events table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EventRow {
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub t_s: f64,
    pub t_end_s: Option<f64>,
    pub log_time_ns: i64,
    pub team: Option<&'static str>,
    pub robot_id: Option<u32>,
    pub other_team: Option<&'static str>,
    pub other_robot_id: Option<u32>,
    pub x_m: f64,
    pub y_m: f64,
    pub speed_mps: Option<f64>,
    pub outcome: Option<&'static str>,
    /// Kicks only, when the ball's height is known: chip (`true`) or flat (`false`).
    pub chipped: Option<bool>,
}

/// The rows of one event (a kick aimed at a teammate or the goal gives two).
pub fn rows(event: &Event) -> Vec<EventRow> {
    let base = |kind, t_s, log_time_ns, robot: Option<RobotKey>, x_m, y_m| EventRow {
        kind,
        t_s,
        t_end_s: None,
        log_time_ns,
        team: robot.map(|r| r.team.name()),
        robot_id: robot.map(|r| r.id),
        other_team: None,
        other_robot_id: None,
        x_m,
        y_m,
        speed_mps: None,
        outcome: None,
        chipped: None,
    };
    let other = |row: EventRow, robot: Option<RobotKey>| EventRow {
        other_team: robot.map(|r| r.team.name()),
        other_robot_id: robot.map(|r| r.id),
        ..row
    };
    match event {
        Event::Touch(touch) => vec![base(
            "touch",
            touch.t_s,
            touch.log_time_ns,
            Some(touch.robot),
            touch.ball_pos.x,
            touch.ball_pos.y,
        )],
        Event::Kick(kick) => {
            let row = EventRow {
                t_end_s: Some(kick.t_end_s),
                speed_mps: Some(kick.speed_mps),
                outcome: Some(kick.outcome.name()),
                chipped: kick.chipped,
                ..base(
                    "kick",
                    kick.t_s,
                    kick.log_time_ns,
                    Some(kick.kicker),
                    kick.pos.x,
                    kick.pos.y,
                )
            };
            let mut out = vec![other(row.clone(), kick.receiver)];
            match kick.target {
                KickTarget::Pass => out.push(other(
                    EventRow {
                        kind: "pass",
                        ..row
                    },
                    kick.intended_receiver,
                )),
                KickTarget::Shot => out.push(EventRow {
                    kind: "shot",
                    ..row
                }),
                KickTarget::Clear => {}
            }
            out
        }
        Event::Possession(p) => vec![other(
            EventRow {
                t_end_s: Some(p.t_end_s),
                outcome: Some(p.end.name()),
                ..base(
                    "possession",
                    p.t_start_s,
                    p.log_time_start_ns,
                    Some(p.robot),
                    p.start_pos.x,
                    p.start_pos.y,
                )
            },
            p.taken_by,
        )],
    }
}

fn csv_field<T: std::fmt::Display>(value: Option<T>) -> String {
    value.map(|v| v.to_string()).unwrap_or_default()
}

/// Writes rows to `path`: `.csv`, `.parquet` (or `.pq`), `.jsonl` / `.ndjson` / `.json`
/// (JSON lines); `-` writes CSV to standard output.
pub fn write(path: &Path, rows: &[EventRow]) -> anyhow::Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let context = || format!("writing {}", path.display());
    match ext.as_str() {
        "parquet" | "pq" => {
            let mut df = data_frame(rows)?;
            let file = File::create(path).with_context(context)?;
            anyhow::Context::with_context(ParquetWriter::new(file).finish(&mut df), context)?;
        }
        "jsonl" | "ndjson" | "json" => {
            let mut out = BufWriter::new(File::create(path).with_context(context)?);
            for row in rows {
                serde_json::to_writer(&mut out, row)?;
                out.write_all(b"\n")?;
            }
            out.flush().with_context(context)?;
        }
        _ if path == Path::new("-") => write_csv(&mut std::io::stdout().lock(), rows)?,
        "csv" => {
            let mut out = BufWriter::new(File::create(path).with_context(context)?);
            write_csv(&mut out, rows)?;
            out.flush().with_context(context)?;
        }
        other => anyhow::bail!(
            "{}: unknown output format `.{other}` (use .csv, .parquet or .jsonl)",
            path.display()
        ),
    }
    Ok(())
}

fn write_csv(out: &mut impl Write, rows: &[EventRow]) -> std::io::Result<()> {
    writeln!(out, "{}", COLUMNS.join(","))?;
    for r in rows {
        writeln!(
            out,
            "{},{:.4},{},{},{},{},{},{},{:.4},{:.4},{},{},{}",
            r.kind,
            r.t_s,
            csv_field(r.t_end_s.map(|t| format!("{t:.4}"))),
            r.log_time_ns,
            csv_field(r.team),
            csv_field(r.robot_id),
            csv_field(r.other_team),
            csv_field(r.other_robot_id),
            r.x_m,
            r.y_m,
            csv_field(r.speed_mps.map(|s| format!("{s:.3}"))),
            csv_field(r.outcome),
            csv_field(r.chipped),
        )?;
    }
    Ok(())
}

fn data_frame(rows: &[EventRow]) -> PolarsResult<DataFrame> {
    let [
        kind,
        t,
        t_end,
        ns,
        team,
        id,
        other_team,
        other_id,
        x,
        y,
        speed,
        outcome,
        chipped,
    ] = COLUMNS;
    DataFrame::new(
        rows.len(),
        vec![
            Column::new(kind.into(), rows.iter().map(|r| r.kind).collect::<Vec<_>>()),
            Column::new(t.into(), rows.iter().map(|r| r.t_s).collect::<Vec<_>>()),
            Column::new(
                t_end.into(),
                rows.iter().map(|r| r.t_end_s).collect::<Vec<_>>(),
            ),
            Column::new(
                ns.into(),
                rows.iter().map(|r| r.log_time_ns).collect::<Vec<_>>(),
            ),
            Column::new(team.into(), rows.iter().map(|r| r.team).collect::<Vec<_>>()),
            Column::new(
                id.into(),
                rows.iter().map(|r| r.robot_id).collect::<Vec<_>>(),
            ),
            Column::new(
                other_team.into(),
                rows.iter().map(|r| r.other_team).collect::<Vec<_>>(),
            ),
            Column::new(
                other_id.into(),
                rows.iter().map(|r| r.other_robot_id).collect::<Vec<_>>(),
            ),
            Column::new(x.into(), rows.iter().map(|r| r.x_m).collect::<Vec<_>>()),
            Column::new(y.into(), rows.iter().map(|r| r.y_m).collect::<Vec<_>>()),
            Column::new(
                speed.into(),
                rows.iter().map(|r| r.speed_mps).collect::<Vec<_>>(),
            ),
            Column::new(
                outcome.into(),
                rows.iter().map(|r| r.outcome).collect::<Vec<_>>(),
            ),
            Column::new(
                chipped.into(),
                rows.iter().map(|r| r.chipped).collect::<Vec<_>>(),
            ),
        ],
    )
}
