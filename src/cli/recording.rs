//! A recording of a live session: every datagram the link received or sent, as an SSL log
//! (`live.log`: vision, tracker and referee exactly as received, with their receive times, and
//! an index) and an MCAP (`live.mcap`: the same league channels, the simulation-protocol traffic
//! on `/link/<channel>` topics, and the executor's decisions on `/executor/decisions`).
//!
//! Both files are flushed about once a second, so a session that is killed outright still
//! leaves a readable prefix (SSL logs and MCAP are read up to a truncation); a clean stop
//! (Ctrl-C included) writes the log's index and the MCAP summary.

use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};

use crate::input::mcap_writer::{McapWriteOptions, McapWriter};
use crate::input::{LogWriter, WriteOptions};
use crate::link::Traffic;

/// How often the files are flushed (s): a hard kill loses at most this much.
const FLUSH_EVERY: Duration = Duration::from_secs(1);
/// The MCAP topic of the executor's decisions.
pub(super) const DECISIONS_TOPIC: &str = "/executor/decisions";

/// The two files of a recording being written.
pub(super) struct Recording {
    log: LogWriter<BufWriter<File>>,
    mcap: McapWriter<BufWriter<File>>,
    log_path: PathBuf,
    mcap_path: PathBuf,
    last_flush: Instant,
    /// Datagrams and decisions written.
    pub(super) written: u64,
}

impl Recording {
    /// Creates `DIR/STEM.log` and `DIR/STEM.mcap` (and `DIR` if needed).
    pub(super) fn create(dir: &Path, stem: &str) -> Result<Recording> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the recording directory {}", dir.display()))?;
        let log_path = dir.join(format!("{stem}.log"));
        let mcap_path = dir.join(format!("{stem}.mcap"));
        let create = |path: &Path| {
            File::create(path)
                .map(BufWriter::new)
                .with_context(|| format!("cannot create {}", path.display()))
        };
        let log = LogWriter::new(
            create(&log_path)?,
            WriteOptions {
                gzip: false,
                index: true,
            },
        )
        .with_context(|| format!("cannot write {}", log_path.display()))?;
        let options = McapWriteOptions {
            source: Some("ssl-skills live".to_owned()),
            ..McapWriteOptions::default()
        };
        let mcap = McapWriter::new(create(&mcap_path)?, &options)
            .with_context(|| format!("cannot write {}", mcap_path.display()))?;
        Ok(Recording {
            log,
            mcap,
            log_path,
            mcap_path,
            last_flush: Instant::now(),
            written: 0,
        })
    }

    /// Writes one datagram: league streams to both files, simulation-protocol traffic to the
    /// MCAP only (the SSL log format has no type for it).
    pub(super) fn traffic(&mut self, traffic: &Traffic) -> Result<()> {
        let channel = traffic.channel;
        match channel.log_kind() {
            Some(kind) => {
                self.log
                    .write_record(traffic.time_ns, kind.type_id(), &traffic.bytes)
                    .with_context(|| format!("cannot write {}", self.log_path.display()))?;
                self.mcap
                    .write_record(traffic.time_ns, kind.type_id(), &traffic.bytes)
                    .with_context(|| format!("cannot write {}", self.mcap_path.display()))?;
            }
            None => self
                .mcap
                .write_protobuf(
                    &format!("/link/{}", channel.name()),
                    channel.schema_name(),
                    traffic.time_ns,
                    &traffic.bytes,
                )
                .with_context(|| format!("cannot write {}", self.mcap_path.display()))?,
        }
        self.written += 1;
        self.flush_now_and_then()
    }

    /// Writes one encoded `ExecutorDecision`.
    pub(super) fn decision(&mut self, time_ns: i64, bytes: &[u8]) -> Result<()> {
        self.mcap
            .write_protobuf(DECISIONS_TOPIC, "ExecutorDecision", time_ns, bytes)
            .with_context(|| format!("cannot write {}", self.mcap_path.display()))?;
        self.written += 1;
        self.flush_now_and_then()
    }

    fn flush_now_and_then(&mut self) -> Result<()> {
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.last_flush = Instant::now();
            self.log
                .flush()
                .with_context(|| format!("cannot write {}", self.log_path.display()))?;
            self.mcap
                .flush()
                .with_context(|| format!("cannot write {}", self.mcap_path.display()))?;
        }
        Ok(())
    }

    /// Writes the index and the summary; returns the two paths.
    pub(super) fn finish(self) -> Result<(PathBuf, PathBuf)> {
        let mut log = self
            .log
            .finish()
            .with_context(|| format!("cannot finish {}", self.log_path.display()))?;
        log.flush()
            .with_context(|| format!("cannot finish {}", self.log_path.display()))?;
        let mut mcap = self
            .mcap
            .finish()
            .with_context(|| format!("cannot finish {}", self.mcap_path.display()))?;
        mcap.flush()
            .with_context(|| format!("cannot finish {}", self.mcap_path.display()))?;
        Ok((self.log_path, self.mcap_path))
    }
}
