//! The possession table: [`PossessionLabel`]s as CSV or Parquet, one row per possession, the
//! columns named exactly as the fields ([`COLUMNS`]); a Hive-partitioned Parquet dataset
//! (`DIR/team=<team>/match=<match>/part-<recording>.parquet`) for many matches, written by
//! any number of uncoordinated writers; and the readers that
//! turn any of them back into labels for `report` (a dataset through a polars lazy scan with
//! Hive partitioning, so that only the files are listed and read, never a catalogue).
//!
//! The threat samples of a possession ([`PossessionLabel::threat_samples`]) are one string
//! cell, `t:d_rho:d_t` triples separated by `;` (ms and mm precision, [`encode_samples`]), so
//! that CSV, Parquet and every reader share one flat schema. Tables written before the last
//! three columns existed still read: `opponent` and the samples come back empty and
//! `taken_by_opponent` as `end == "stolen"`.

use std::collections::BTreeMap;
use std::fs::{self, File};
use std::path::{Path, PathBuf};

use anyhow::{Context as _, anyhow, bail};
use polars::prelude::*;

use super::frames_table::TableFormat;
use crate::labels::{PossessionLabel, Side, Skill, ThreatSample};

/// The columns, in order: the [`PossessionLabel`] fields (`match_name` is `match`).
pub const COLUMNS: [&str; 28] = [
    "match",
    "team",
    "team_color",
    "robot_id",
    "t_start_s",
    "t_end_s",
    "log_time_start_ns",
    "maneuver",
    "sda_skill_at_start",
    "sda_sequence",
    "threat_at_start",
    "threat_any",
    "aligned_at_kick",
    "e_at_start",
    "e_at_kick",
    "end",
    "pass_outcome",
    "kick_target",
    "receiver_team",
    "receiver_id",
    "x_start_m",
    "y_start_m",
    "x_end_m",
    "y_end_m",
    "side",
    "opponent",
    "taken_by_opponent",
    "threat_samples",
];

/// The columns a table written before `fit-threat` lacks, which read with defaults.
const LATER_COLUMNS: [&str; 3] = ["opponent", "taken_by_opponent", "threat_samples"];

/// The Hive partition columns of a dataset, outermost first; the part files hold the others.
pub const PARTITION_COLUMNS: [&str; 2] = ["team", "match"];

/// The polars type of each column.
fn dtype(column: &str) -> DataType {
    match column {
        "robot_id" | "receiver_id" => DataType::UInt32,
        "log_time_start_ns" => DataType::Int64,
        "t_start_s" | "t_end_s" | "e_at_start" | "e_at_kick" | "x_start_m" | "y_start_m"
        | "x_end_m" | "y_end_m" => DataType::Float64,
        "threat_at_start" | "threat_any" | "aligned_at_kick" | "taken_by_opponent" => {
            DataType::Boolean
        }
        _ => DataType::String,
    }
}

/// The schema of a possession table.
pub fn schema() -> Schema {
    COLUMNS
        .iter()
        .map(|c| Field::new((*c).into(), dtype(c)))
        .collect()
}

fn side_name(side: Side) -> &'static str {
    match side {
        Side::Offensive => "offensive",
        Side::Defensive => "defensive",
    }
}

/// Threat samples as one cell: `t:d_rho:d_t` separated by `;`, times to the millisecond and
/// distances to the millimetre (finer than vision's noise), `inf` without an opponent.
pub fn encode_samples(samples: &[ThreatSample]) -> String {
    let mut out = String::with_capacity(samples.len() * 18);
    for (i, s) in samples.iter().enumerate() {
        if i > 0 {
            out.push(';');
        }
        out.push_str(&format!("{:.3}:{:.3}:{:.3}", s.t_s, s.d_rho_m, s.d_t_m));
    }
    out
}

/// The samples [`encode_samples`] wrote; an error names the malformed sample.
pub fn decode_samples(cell: &str) -> anyhow::Result<Vec<ThreatSample>> {
    if cell.trim().is_empty() {
        return Ok(Vec::new());
    }
    cell.split(';')
        .map(|sample| {
            let mut parts = sample.split(':').map(|v| v.trim().parse::<f64>());
            match (parts.next(), parts.next(), parts.next(), parts.next()) {
                (Some(Ok(t_s)), Some(Ok(d_rho_m)), Some(Ok(d_t_m)), None)
                    if t_s.is_finite() && d_rho_m >= 0.0 && d_t_m >= 0.0 =>
                {
                    Ok(ThreatSample {
                        t_s,
                        d_rho_m,
                        d_t_m,
                    })
                }
                _ => bail!("threat sample {sample:?} is not t:d_rho:d_t (s, m, m)"),
            }
        })
        .collect()
}

/// Labels as a data frame with [`COLUMNS`].
pub fn to_data_frame(labels: &[PossessionLabel]) -> PolarsResult<DataFrame> {
    macro_rules! col {
        ($name:expr, $f:expr) => {
            Column::new($name.into(), labels.iter().map($f).collect::<Vec<_>>())
        };
    }
    DataFrame::new(
        labels.len(),
        vec![
            col!("match", |l| l.match_name.as_str()),
            col!("team", |l| l.team.as_str()),
            col!("team_color", |l| l.team_color.as_str()),
            col!("robot_id", |l| l.robot_id),
            col!("t_start_s", |l| l.t_start_s),
            col!("t_end_s", |l| l.t_end_s),
            col!("log_time_start_ns", |l| l.log_time_start_ns),
            col!("maneuver", |l| l.maneuver.code()),
            col!("sda_skill_at_start", |l| l.sda_skill_at_start.code()),
            col!("sda_sequence", |l| l.sda_sequence.as_str()),
            col!("threat_at_start", |l| l.threat_at_start),
            col!("threat_any", |l| l.threat_any),
            col!("aligned_at_kick", |l| l.aligned_at_kick),
            col!("e_at_start", |l| l.e_at_start),
            col!("e_at_kick", |l| l.e_at_kick),
            col!("end", |l| l.end.as_str()),
            col!("pass_outcome", |l| l.pass_outcome.as_str()),
            col!("kick_target", |l| l.kick_target.as_str()),
            col!("receiver_team", |l| l.receiver_team.as_str()),
            col!("receiver_id", |l| l.receiver_id),
            col!("x_start_m", |l| l.x_start_m),
            col!("y_start_m", |l| l.y_start_m),
            col!("x_end_m", |l| l.x_end_m),
            col!("y_end_m", |l| l.y_end_m),
            col!("side", |l| side_name(l.side)),
            col!("opponent", |l| l.opponent.as_str()),
            col!("taken_by_opponent", |l| l.taken_by_opponent),
            col!("threat_samples", |l| encode_samples(&l.threat_samples)),
        ],
    )
}

/// Column accessors that name the column and row of whatever is wrong.
struct Reader<'a> {
    df: &'a DataFrame,
}

impl Reader<'_> {
    fn column(&self, name: &str) -> anyhow::Result<Series> {
        let column = self
            .df
            .column(name)
            .map_err(|_| anyhow!("no column `{name}` (a possession table has {COLUMNS:?})"))?;
        column
            .as_materialized_series()
            .cast(&dtype(name))
            .map_err(|e| anyhow!("column `{name}` is not {}: {e}", dtype(name)))
    }

    /// Whether the table has `name` (only [`LATER_COLUMNS`] may be missing).
    fn has(&self, name: &str) -> bool {
        self.df.column(name).is_ok()
    }

    fn strings(&self, name: &str) -> anyhow::Result<Vec<String>> {
        let series = self.column(name)?;
        Ok(series
            .str()?
            .iter()
            .map(|s| s.unwrap_or_default().to_owned())
            .collect())
    }

    fn floats(&self, name: &str) -> anyhow::Result<Vec<f64>> {
        let series = self.column(name)?;
        Ok(series
            .f64()?
            .iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect())
    }

    fn bools(&self, name: &str) -> anyhow::Result<Vec<bool>> {
        let series = self.column(name)?;
        let values: Option<Vec<bool>> = series.bool()?.iter().collect();
        values.ok_or_else(|| anyhow!("column `{name}` has an empty value"))
    }

    fn ids(&self, name: &str) -> anyhow::Result<Vec<Option<u32>>> {
        let series = self.column(name)?;
        Ok(series.u32()?.iter().collect())
    }

    fn skills(&self, name: &str) -> anyhow::Result<Vec<Skill>> {
        self.strings(name)?
            .iter()
            .enumerate()
            .map(|(row, code)| {
                Skill::from_code(code).ok_or_else(|| {
                    anyhow!("row {row}: `{name}` is {code:?}, expected K, A-D, D-R or D-M")
                })
            })
            .collect()
    }
}

/// Labels from a data frame with (at least) [`COLUMNS`], in any order and of any type that
/// casts to theirs.
pub fn from_data_frame(df: &DataFrame) -> anyhow::Result<Vec<PossessionLabel>> {
    let r = Reader { df };
    let matches = r.strings("match")?;
    let team = r.strings("team")?;
    let team_color = r.strings("team_color")?;
    let robot_id = r.ids("robot_id")?;
    let t_start = r.floats("t_start_s")?;
    let t_end = r.floats("t_end_s")?;
    let log_time = r.column("log_time_start_ns")?;
    let log_time: Vec<i64> = log_time
        .i64()?
        .iter()
        .map(Option::unwrap_or_default)
        .collect();
    let maneuver = r.skills("maneuver")?;
    let sda = r.skills("sda_skill_at_start")?;
    let sequence = r.strings("sda_sequence")?;
    let threat_at_start = r.bools("threat_at_start")?;
    let threat_any = r.bools("threat_any")?;
    let aligned = r.bools("aligned_at_kick")?;
    let e_start = r.floats("e_at_start")?;
    let e_kick = r.floats("e_at_kick")?;
    let end = r.strings("end")?;
    let outcome = r.strings("pass_outcome")?;
    let target = r.strings("kick_target")?;
    let receiver_team = r.strings("receiver_team")?;
    let receiver_id = r.ids("receiver_id")?;
    let x = r.floats("x_start_m")?;
    let y = r.floats("y_start_m")?;
    let x_end = r.floats("x_end_m")?;
    let y_end = r.floats("y_end_m")?;
    let side = r.strings("side")?;
    let [has_opponent, has_taken, has_samples] = LATER_COLUMNS.map(|c| r.has(c));
    let opponent = if has_opponent {
        r.strings("opponent")?
    } else {
        vec![String::new(); df.height()]
    };
    let taken = if has_taken {
        r.bools("taken_by_opponent")?
    } else {
        end.iter().map(|e| e == "stolen").collect()
    };
    let samples = if has_samples {
        r.strings("threat_samples")?
    } else {
        vec![String::new(); df.height()]
    };
    (0..df.height())
        .map(|i| {
            Ok(PossessionLabel {
                match_name: matches[i].clone(),
                team: team[i].clone(),
                team_color: team_color[i].clone(),
                robot_id: robot_id[i].ok_or_else(|| anyhow!("row {i}: empty `robot_id`"))?,
                t_start_s: t_start[i],
                t_end_s: t_end[i],
                log_time_start_ns: log_time[i],
                maneuver: maneuver[i],
                sda_skill_at_start: sda[i],
                sda_sequence: sequence[i].clone(),
                threat_at_start: threat_at_start[i],
                threat_any: threat_any[i],
                aligned_at_kick: aligned[i],
                e_at_start: e_start[i],
                e_at_kick: e_kick[i],
                end: end[i].clone(),
                pass_outcome: outcome[i].clone(),
                kick_target: target[i].clone(),
                receiver_team: receiver_team[i].clone(),
                receiver_id: receiver_id[i],
                x_start_m: x[i],
                y_start_m: y[i],
                x_end_m: x_end[i],
                y_end_m: y_end[i],
                side: match side[i].as_str() {
                    "offensive" => Side::Offensive,
                    "defensive" => Side::Defensive,
                    other => bail!("row {i}: `side` is {other:?}, expected offensive or defensive"),
                },
                opponent: opponent[i].clone(),
                taken_by_opponent: taken[i],
                threat_samples: decode_samples(&samples[i])
                    .with_context(|| format!("row {i}: `threat_samples`"))?,
            })
        })
        .collect()
}

/// Writes labels to `path` as CSV or Parquet (by `format`).
pub fn write(path: &Path, format: TableFormat, labels: &[PossessionLabel]) -> anyhow::Result<()> {
    let mut df = to_data_frame(labels)?;
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    match format {
        TableFormat::Csv => CsvWriter::new(std::io::BufWriter::new(file)).finish(&mut df)?,
        TableFormat::Parquet => {
            ParquetWriter::new(file).finish(&mut df)?;
        }
    }
    Ok(())
}

/// Reads a possession table (CSV or Parquet, by `format`).
pub fn read(path: &Path, format: TableFormat) -> anyhow::Result<Vec<PossessionLabel>> {
    let df = match format {
        TableFormat::Csv => CsvReadOptions::default()
            .with_has_header(true)
            .with_schema_overwrite(Some(Arc::new(schema())))
            .try_into_reader_with_file_path(Some(path.to_path_buf()))?
            .finish()?,
        TableFormat::Parquet => ParquetReader::new(File::open(path)?).finish()?,
    };
    from_data_frame(&df)
}

/// The directory name Hive and Spark use for an empty (null) partition value.
pub const HIVE_DEFAULT_PARTITION: &str = "__HIVE_DEFAULT_PARTITION__";

/// Escapes a Hive partition value as Spark and polars expect: `%XX` for `/ \ = % : " ' # ? *`,
/// control characters and a leading `.` (hidden files); everything else is kept; an empty value
/// becomes [`HIVE_DEFAULT_PARTITION`].
pub fn hive_escape(value: &str) -> String {
    let mut out = String::with_capacity(value.len());
    for (i, c) in value.chars().enumerate() {
        let special = matches!(
            c,
            '/' | '\\' | '=' | '%' | ':' | '"' | '\'' | '#' | '?' | '*'
        ) || c.is_control()
            || (i == 0 && c == '.');
        if special {
            let mut buffer = [0u8; 4];
            for byte in c.encode_utf8(&mut buffer).bytes() {
                out.push_str(&format!("%{byte:02X}"));
            }
        } else {
            out.push(c);
        }
    }
    if out.is_empty() {
        HIVE_DEFAULT_PARTITION.to_owned()
    } else {
        out
    }
}

/// One recording's possessions, written by [`write_dataset`].
#[derive(Clone, Copy, Debug)]
pub struct DatasetPart<'a> {
    /// What names the recording's part files, `part-<recording>.parquet`: the same recording
    /// labelled again (on any machine) replaces its own parts, different recordings of the same
    /// match never overwrite each other.
    pub recording: &'a str,
    pub labels: &'a [PossessionLabel],
}

/// Writes recordings' possessions into a Hive-partitioned dataset under `dir`, one
/// `team=<team>/match=<match>/part-<recording>.parquet` per team, match and recording, without
/// the `team` and `match` columns (the directory names carry them).
///
/// Writers need no coordination, so any number of processes on any number of machines can add
/// to one dataset (on a shared file system or synced later): nothing is read, listed, locked
/// or deleted, and each part is written to a hidden temporary file in its directory and renamed
/// into place, so readers (and DuckDB's or Spark's `*.parquet` globs) never see half a file.
/// Returns the files written.
pub fn write_dataset(dir: &Path, parts: &[DatasetPart<'_>]) -> anyhow::Result<Vec<PathBuf>> {
    let mut files: BTreeMap<(&str, &str, &str), Vec<PossessionLabel>> = BTreeMap::new();
    for part in parts {
        let mut own: BTreeMap<(&str, &str, &str), Vec<PossessionLabel>> = BTreeMap::new();
        for label in part.labels {
            own.entry((
                label.team.as_str(),
                label.match_name.as_str(),
                part.recording,
            ))
            .or_default()
            .push(label.clone());
        }
        // A recording given twice in one run (a log and its MCAP conversion) is written once,
        // as labelling it again later would replace it.
        files.extend(own);
    }
    let mut written = Vec::new();
    for ((team, match_name, recording), rows) in files {
        let part_dir = dir
            .join(format!("team={}", hive_escape(team)))
            .join(format!("match={}", hive_escape(match_name)));
        fs::create_dir_all(&part_dir)
            .with_context(|| format!("creating {}", part_dir.display()))?;
        let mut df = to_data_frame(&rows)?.drop_many(PARTITION_COLUMNS);
        let name = format!("part-{}.parquet", hive_escape(recording));
        let path = part_dir.join(&name);
        let temporary = part_dir.join(format!(".{name}.{}", unique_suffix()));
        let file = File::create(&temporary)
            .with_context(|| format!("creating {}", temporary.display()))?;
        let finished = ParquetWriter::new(file)
            .finish(&mut df)
            .map_err(|e| anyhow!("writing {}: {e}", temporary.display()))
            .and_then(|_| {
                fs::rename(&temporary, &path)
                    .with_context(|| format!("renaming {} into place", temporary.display()))
            });
        if let Err(error) = finished {
            let _ = fs::remove_file(&temporary);
            return Err(error);
        }
        written.push(path);
    }
    Ok(written)
}

/// A suffix no other writer uses at the same time: process id and wall-clock nanoseconds (two
/// machines would need the same pid in the same nanosecond), ending in `.tmp`.
fn unique_suffix() -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    format!("{}-{nanos}.tmp", std::process::id())
}

/// Reads a Hive-partitioned dataset (every `*.parquet` below `dir`, `team` and `match` from
/// the `team=…/match=…` directories) with a polars lazy scan.
pub fn read_dataset(dir: &Path) -> anyhow::Result<Vec<PossessionLabel>> {
    let hive_schema: Schema = PARTITION_COLUMNS
        .iter()
        .map(|c| Field::new((*c).into(), DataType::String))
        .collect();
    let args = ScanArgsParquet {
        hive_options: HiveOptions {
            enabled: Some(true),
            hive_start_idx: 0,
            schema: Some(Arc::new(hive_schema)),
            try_parse_dates: false,
        },
        ..Default::default()
    };
    let pattern = format!(
        "{}/**/*.parquet",
        dir.display().to_string().trim_end_matches('/')
    );
    let df = LazyFrame::scan_parquet(PlRefPath::new(pattern), args)?.collect()?;
    from_data_frame(&df)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::tests::label;

    fn labels() -> Vec<PossessionLabel> {
        let mut a = label(
            "RoboTeam Twente",
            "m/1",
            Skill::Kick,
            true,
            "kick",
            "pass",
            "completed",
        );
        a.receiver_team = "yellow".into();
        a.receiver_id = Some(4);
        a.threat_samples = vec![
            ThreatSample {
                t_s: -0.25,
                d_rho_m: 0.8,
                d_t_m: 1.5,
            },
            ThreatSample {
                t_s: 0.1,
                d_rho_m: 0.11,
                d_t_m: f64::INFINITY,
            },
        ];
        let b = label(
            "ER=Force",
            "2024",
            Skill::DribblingMove,
            false,
            "stolen",
            "",
            "",
        );
        let mut b = b;
        b.taken_by_opponent = true;
        let mut c = b.clone();
        c.match_name = "other, \"quoted\"".into();
        c.side = Side::Defensive;
        vec![a, b, c]
    }

    /// Labels equal up to NaN (which is never equal to itself).
    fn same(a: &[PossessionLabel], b: &[PossessionLabel]) {
        let fix = |l: &PossessionLabel| PossessionLabel {
            e_at_kick: if l.e_at_kick.is_nan() {
                -1.0
            } else {
                l.e_at_kick
            },
            ..l.clone()
        };
        let a: Vec<_> = a.iter().map(fix).collect();
        let b: Vec<_> = b.iter().map(fix).collect();
        assert_eq!(a, b);
    }

    #[test]
    fn columns_are_the_field_names() {
        let json = serde_json::to_value(&labels()[0]).unwrap();
        let fields: Vec<&String> = json.as_object().unwrap().keys().collect();
        assert_eq!(fields.len(), COLUMNS.len());
        for column in COLUMNS {
            assert!(fields.iter().any(|f| *f == column), "{column}");
        }
        let df = to_data_frame(&labels()).unwrap();
        let names: Vec<String> = df
            .get_column_names()
            .iter()
            .map(|n| n.to_string())
            .collect();
        assert_eq!(names, COLUMNS);
    }

    #[test]
    fn csv_and_parquet_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        for (name, format) in [
            ("p.csv", TableFormat::Csv),
            ("p.parquet", TableFormat::Parquet),
        ] {
            let path = dir.path().join(name);
            write(&path, format, &labels()).unwrap();
            same(&read(&path, format).unwrap(), &labels());
        }
    }

    fn sorted(mut labels: Vec<PossessionLabel>) -> Vec<PossessionLabel> {
        labels.sort_by(|a, b| {
            (&a.team, &a.match_name, a.side as u8).cmp(&(&b.team, &b.match_name, b.side as u8))
        });
        labels
    }

    /// Every file under `dir`, relative, sorted.
    fn files(dir: &Path) -> Vec<String> {
        let mut out = Vec::new();
        let mut stack = vec![dir.to_path_buf()];
        while let Some(d) = stack.pop() {
            for entry in fs::read_dir(&d).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    stack.push(path);
                } else {
                    let relative = path.strip_prefix(dir).unwrap();
                    out.push(relative.to_string_lossy().into_owned());
                }
            }
        }
        out.sort();
        out
    }

    #[test]
    fn dataset_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let labels = labels();
        let written = write_dataset(
            dir.path(),
            &[DatasetPart {
                recording: "1700000000000000000",
                labels: &labels,
            }],
        )
        .unwrap();
        assert_eq!(written.len(), 3);
        // Exactly the three parts: no temporary file left behind.
        assert_eq!(
            files(dir.path()),
            [
                "team=ER%3DForce/match=2024/part-1700000000000000000.parquet",
                "team=ER%3DForce/match=other, %22quoted%22/part-1700000000000000000.parquet",
                "team=RoboTeam Twente/match=m%2F1/part-1700000000000000000.parquet",
            ]
        );
        same(
            &sorted(read_dataset(dir.path()).unwrap()),
            &sorted(labels.clone()),
        );
    }

    #[test]
    fn recordings_add_parts_and_replace_only_their_own() {
        let dir = tempfile::tempdir().unwrap();
        let first = labels();
        // Another recording of the same matches (say a replay from another field): its own
        // parts beside the first recording's.
        let mut second = labels();
        second[0].robot_id = 7;
        let write = |recording: &str, labels: &[PossessionLabel]| {
            write_dataset(dir.path(), &[DatasetPart { recording, labels }]).unwrap()
        };
        write("1", &first);
        write("2", &second);
        assert_eq!(files(dir.path()).len(), 6);
        let both = sorted(read_dataset(dir.path()).unwrap());
        assert_eq!(both.len(), 6);
        assert_eq!(both.iter().filter(|l| l.robot_id == 7).count(), 1);
        // Recording 1 labelled again with other results: its parts are replaced, 2's kept.
        let mut again = labels();
        again[0].robot_id = 9;
        write("1", &again);
        assert_eq!(files(dir.path()).len(), 6);
        let back = read_dataset(dir.path()).unwrap();
        let ids: Vec<u32> = back
            .iter()
            .filter(|l| l.team == "RoboTeam Twente")
            .map(|l| l.robot_id)
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        assert_eq!(ids, [7, 9]);
        // The same recording twice in one run is written once.
        let twice = tempfile::tempdir().unwrap();
        let part = DatasetPart {
            recording: "1",
            labels: &first,
        };
        write_dataset(twice.path(), &[part, part]).unwrap();
        assert_eq!(read_dataset(twice.path()).unwrap().len(), 3);
    }

    #[test]
    fn samples_round_trip_at_their_precision_and_old_tables_still_read() {
        let samples = labels()[0].threat_samples.clone();
        assert_eq!(
            encode_samples(&samples),
            "-0.250:0.800:1.500;0.100:0.110:inf"
        );
        assert_eq!(decode_samples(&encode_samples(&samples)).unwrap(), samples);
        assert_eq!(decode_samples("").unwrap(), []);
        let error = decode_samples("0.1:0.2").unwrap_err().to_string();
        assert!(error.contains("\"0.1:0.2\""), "{error}");
        assert!(decode_samples("0.1:-0.2:0.3").is_err());
        // A table without the last three columns (written before `fit-threat`).
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("old.csv");
        let mut df = to_data_frame(&labels()).unwrap().drop_many(LATER_COLUMNS);
        CsvWriter::new(File::create(&path).unwrap())
            .finish(&mut df)
            .unwrap();
        let back = read(&path, TableFormat::Csv).unwrap();
        assert_eq!(back.len(), 3);
        assert!(
            back.iter()
                .all(|l| l.opponent.is_empty() && l.threat_samples.is_empty())
        );
        let taken: Vec<bool> = back.iter().map(|l| l.taken_by_opponent).collect();
        assert_eq!(taken, [false, true, true]);
    }

    #[test]
    fn bad_tables_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.csv");
        fs::write(&path, "match,team\nm,A\n").unwrap();
        let error = read(&path, TableFormat::Csv).unwrap_err().to_string();
        assert!(error.contains("team_color"), "{error}");
        write(&path, TableFormat::Csv, &labels()).unwrap();
        let text = fs::read_to_string(&path).unwrap().replace(",D-M,", ",X,");
        fs::write(&path, text).unwrap();
        let error = read(&path, TableFormat::Csv).unwrap_err().to_string();
        assert!(error.contains("expected K, A-D"), "{error}");
        assert!(read(&dir.path().join("missing.parquet"), TableFormat::Parquet).is_err());
    }
}
