//! The frames table: world [`Frame`]s in long format, one row per object and frame, with the
//! columns [`COLUMNS`] (SI units in the names). Written as CSV or Parquet, chosen by the file
//! extension, streaming: CSV row by row, Parquet in row groups of [`ROW_GROUP_ROWS`].

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use polars::prelude::*;

use crate::world::Frame;

/// The columns, in order.
pub const COLUMNS: [&str; 11] = [
    "t_s",
    "log_time_ns",
    "object",
    "team",
    "robot_id",
    "x_m",
    "y_m",
    "theta_rad",
    "vx_mps",
    "vy_mps",
    "visible",
];

/// Rows per Parquet row group (and the most rows held in memory): about 1 minute of an
/// 11 v 11 game at 60 Hz.
pub const ROW_GROUP_ROWS: usize = 65_536;

/// A table file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableFormat {
    Csv,
    Parquet,
}

impl TableFormat {
    /// The format a file name asks for (`.csv`, `.parquet` or `.pq`, any case).
    pub fn from_path(path: &Path) -> Option<TableFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "csv" => Some(TableFormat::Csv),
            "parquet" | "pq" => Some(TableFormat::Parquet),
            _ => None,
        }
    }
}

/// One row of the table.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Row<'a> {
    t_s: f64,
    log_time_ns: i64,
    object: &'static str,
    team: Option<&'a str>,
    robot_id: Option<u32>,
    x_m: f64,
    y_m: f64,
    theta_rad: Option<f64>,
    vx_mps: f64,
    vy_mps: f64,
    visible: bool,
}

fn rows(frame: &Frame) -> impl Iterator<Item = Row<'static>> + '_ {
    let ball = frame.ball.iter().map(|b| Row {
        t_s: frame.t_s,
        log_time_ns: frame.log_time_ns,
        object: "ball",
        team: None,
        robot_id: None,
        x_m: b.pos.x,
        y_m: b.pos.y,
        theta_rad: None,
        vx_mps: b.vel.x,
        vy_mps: b.vel.y,
        visible: b.visible,
    });
    let robots = frame.robots.iter().map(|r| Row {
        t_s: frame.t_s,
        log_time_ns: frame.log_time_ns,
        object: "robot",
        team: Some(r.key.team.name()),
        robot_id: Some(r.key.id),
        x_m: r.pos.x,
        y_m: r.pos.y,
        theta_rad: Some(r.theta_rad),
        vx_mps: r.vel.x,
        vy_mps: r.vel.y,
        visible: r.visible,
    });
    ball.chain(robots)
}

/// Writes frames as CSV (header, then one line per row; positions to 0.01 mm, angles to
/// 10 µrad, speeds to 0.1 mm/s, times to 1 µs).
pub struct FramesCsv<W: Write> {
    out: W,
    rows: u64,
}

impl<W: Write> FramesCsv<W> {
    pub fn new(mut out: W) -> io::Result<Self> {
        writeln!(out, "{}", COLUMNS.join(","))?;
        Ok(FramesCsv { out, rows: 0 })
    }

    pub fn write_frame(&mut self, frame: &Frame) -> io::Result<()> {
        for row in rows(frame) {
            write!(
                self.out,
                "{:.6},{},{},{},",
                row.t_s,
                row.log_time_ns,
                row.object,
                row.team.unwrap_or("")
            )?;
            if let Some(id) = row.robot_id {
                write!(self.out, "{id}")?;
            }
            write!(self.out, ",{:.5},{:.5},", row.x_m, row.y_m)?;
            if let Some(theta) = row.theta_rad {
                write!(self.out, "{theta:.5}")?;
            }
            writeln!(
                self.out,
                ",{:.4},{:.4},{}",
                row.vx_mps, row.vy_mps, row.visible
            )?;
            self.rows += 1;
        }
        Ok(())
    }

    /// Flushes and returns the number of rows written.
    pub fn finish(mut self) -> io::Result<u64> {
        self.out.flush()?;
        Ok(self.rows)
    }
}

/// Column buffers of one Parquet row group.
#[derive(Default)]
struct Columns {
    t_s: Vec<f64>,
    log_time_ns: Vec<i64>,
    object: Vec<&'static str>,
    team: Vec<Option<&'static str>>,
    robot_id: Vec<Option<u32>>,
    x_m: Vec<f64>,
    y_m: Vec<f64>,
    theta_rad: Vec<Option<f64>>,
    vx_mps: Vec<f64>,
    vy_mps: Vec<f64>,
    visible: Vec<bool>,
}

impl Columns {
    fn len(&self) -> usize {
        self.t_s.len()
    }

    fn push(&mut self, row: Row<'static>) {
        self.t_s.push(row.t_s);
        self.log_time_ns.push(row.log_time_ns);
        self.object.push(row.object);
        self.team.push(row.team);
        self.robot_id.push(row.robot_id);
        self.x_m.push(row.x_m);
        self.y_m.push(row.y_m);
        self.theta_rad.push(row.theta_rad);
        self.vx_mps.push(row.vx_mps);
        self.vy_mps.push(row.vy_mps);
        self.visible.push(row.visible);
    }

    /// The buffered rows as a data frame (the buffers are emptied).
    fn take(&mut self) -> PolarsResult<DataFrame> {
        let c = std::mem::take(self);
        let height = c.len();
        let [t, ns, object, team, id, x, y, theta, vx, vy, visible] = COLUMNS;
        DataFrame::new(
            height,
            vec![
                Column::new(t.into(), c.t_s),
                Column::new(ns.into(), c.log_time_ns),
                Column::new(object.into(), c.object),
                Column::new(team.into(), c.team),
                Column::new(id.into(), c.robot_id),
                Column::new(x.into(), c.x_m),
                Column::new(y.into(), c.y_m),
                Column::new(theta.into(), c.theta_rad),
                Column::new(vx.into(), c.vx_mps),
                Column::new(vy.into(), c.vy_mps),
                Column::new(visible.into(), c.visible),
            ],
        )
    }
}

/// Writes frames as Parquet, one row group per [`ROW_GROUP_ROWS`] rows.
pub struct FramesParquet {
    file: Option<File>,
    writer: Option<polars::io::parquet::write::BatchedWriter<File>>,
    columns: Columns,
    rows: u64,
}

impl FramesParquet {
    pub fn new(file: File) -> Self {
        FramesParquet {
            file: Some(file),
            writer: None,
            columns: Columns::default(),
            rows: 0,
        }
    }

    pub fn write_frame(&mut self, frame: &Frame) -> PolarsResult<()> {
        for row in rows(frame) {
            self.columns.push(row);
            self.rows += 1;
        }
        if self.columns.len() >= ROW_GROUP_ROWS {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> PolarsResult<()> {
        let df = self.columns.take()?;
        if self.writer.is_none()
            && let Some(file) = self.file.take()
        {
            self.writer = Some(ParquetWriter::new(file).batched(df.schema())?);
        }
        match &mut self.writer {
            Some(writer) => writer.write_batch(&df),
            None => Err(PolarsError::ComputeError(
                "parquet writer already closed".into(),
            )),
        }
    }

    /// Writes the last row group and the footer; returns the number of rows.
    pub fn finish(mut self) -> PolarsResult<u64> {
        if self.columns.len() > 0 || self.writer.is_none() {
            self.flush()?;
        }
        if let Some(writer) = self.writer.take() {
            writer.finish()?;
        }
        Ok(self.rows)
    }
}

/// A frames table being written to a file, in either format.
pub enum FramesTable {
    Csv(FramesCsv<BufWriter<File>>),
    Parquet(Box<FramesParquet>),
}

impl FramesTable {
    /// Creates `path` in `format`.
    pub fn create(path: &Path, format: TableFormat) -> anyhow::Result<Self> {
        let file = File::create(path)?;
        Ok(match format {
            TableFormat::Csv => {
                FramesTable::Csv(FramesCsv::new(BufWriter::with_capacity(1 << 20, file))?)
            }
            TableFormat::Parquet => FramesTable::Parquet(Box::new(FramesParquet::new(file))),
        })
    }

    pub fn write_frame(&mut self, frame: &Frame) -> anyhow::Result<()> {
        match self {
            FramesTable::Csv(csv) => csv.write_frame(frame)?,
            FramesTable::Parquet(parquet) => parquet.write_frame(frame)?,
        }
        Ok(())
    }

    /// Finishes the file; returns the number of rows.
    pub fn finish(self) -> anyhow::Result<u64> {
        Ok(match self {
            FramesTable::Csv(csv) => csv.finish()?,
            FramesTable::Parquet(parquet) => parquet.finish()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use super::*;
    use crate::world::{BallState, Division, RobotKey, RobotState, Team};

    fn frame() -> Frame {
        Frame {
            log_time_ns: 1_000_016_666_667,
            t_s: 0.016666667,
            ball: Some(BallState {
                pos: Vector2::new(0.5, -0.25),
                vel: Vector2::new(1.0, 0.0),
                height_m: None,
                apex_m: None,
                visible: true,
            }),
            robots: vec![RobotState {
                key: RobotKey {
                    team: Team::Blue,
                    id: 7,
                },
                pos: Vector2::new(-1.0, 2.0),
                theta_rad: 0.5,
                vel: Vector2::zeros(),
                omega_radps: 0.0,
                visible: false,
            }],
            referee: Default::default(),
            geometry: Division::B.geometry(),
        }
    }

    #[test]
    fn csv_rows() {
        let mut csv = FramesCsv::new(Vec::new()).unwrap();
        csv.write_frame(&frame()).unwrap();
        assert_eq!(csv.rows, 2);
        let text = String::from_utf8(csv.out.clone()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], COLUMNS.join(","));
        assert_eq!(
            lines[1],
            "0.016667,1000016666667,ball,,,0.50000,-0.25000,,1.0000,0.0000,true"
        );
        assert_eq!(
            lines[2],
            "0.016667,1000016666667,robot,blue,7,-1.00000,2.00000,0.50000,0.0000,0.0000,false"
        );
    }

    #[test]
    fn parquet_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("frames.parquet");
        let mut table = FramesTable::create(&path, TableFormat::Parquet).unwrap();
        for _ in 0..3 {
            table.write_frame(&frame()).unwrap();
        }
        assert_eq!(table.finish().unwrap(), 6);
        let df = ParquetReader::new(File::open(&path).unwrap())
            .finish()
            .unwrap();
        assert_eq!(df.height(), 6);
        let names: Vec<String> = df
            .get_column_names()
            .iter()
            .map(|n| n.to_string())
            .collect();
        assert_eq!(names, COLUMNS);
    }

    #[test]
    fn format_from_extension() {
        assert_eq!(
            TableFormat::from_path(Path::new("a.CSV")),
            Some(TableFormat::Csv)
        );
        assert_eq!(
            TableFormat::from_path(Path::new("a.parquet")),
            Some(TableFormat::Parquet)
        );
        assert_eq!(TableFormat::from_path(Path::new("a.txt")), None);
    }
}
