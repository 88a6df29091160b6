//! Positions, errors and warnings shared by every input reader.
//!
//! A [`Position`] names where in an input a problem was found: the byte offset of the record's
//! first byte (in the uncompressed stream for `.gz` files) and the record's index, both counted
//! from 0. Fatal problems are [`LogError`]s; recoverable ones become [`Warning`]s collected in
//! [`Diagnostics`], so that a bad message never costs the good data around it.

use std::fmt;

/// Where in an input a record starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Position {
    /// Byte offset of the record's first byte (uncompressed stream).
    pub byte: u64,
    /// Index of the record in the input, counted from 0.
    pub message: u64,
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "message #{} at byte {} (0x{:x})",
            self.message, self.byte, self.byte
        )
    }
}

/// A problem that stops reading an SSL log (or ends it early).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    #[error(
        "the file is empty (an SSL log starts with the 16-byte header \"SSL_LOG_FILE\" + version)"
    )]
    Empty,
    #[error("the file ends after {len} bytes, inside the 16-byte file header")]
    TruncatedFileHeader { len: usize },
    #[error("not an SSL log file: header is {}, expected \"SSL_LOG_FILE\"", show_magic(.found))]
    BadMagic { found: [u8; 12] },
    #[error("unsupported SSL log version {version} (only version 1 exists)")]
    UnsupportedVersion { version: i32 },
    #[error("{pos}: input ends {got} bytes into the 16-byte message header")]
    TruncatedHeader { pos: Position, got: usize },
    #[error("{pos}: input ends {got} bytes into a {expected}-byte payload")]
    TruncatedPayload {
        pos: Position,
        expected: u32,
        got: u64,
    },
    #[error("{pos}: message size {size} is negative")]
    NegativeSize { pos: Position, size: i32 },
    #[error("{pos}: message size {size} is above the {limit}-byte limit")]
    SizeOverLimit {
        pos: Position,
        size: i32,
        limit: u32,
    },
    #[error("{pos}: the gzip stream is truncated or corrupt ({source})")]
    Gzip {
        pos: Position,
        #[source]
        source: std::io::Error,
    },
    #[error("{pos}: read failed")]
    Io {
        pos: Position,
        #[source]
        source: std::io::Error,
    },
    #[error("not an MCAP file: magic is {}, expected 89 4d 43 41 50 30 0d 0a (\"\\x89MCAP0\\r\\n\")", show_bytes(.found))]
    McapBadMagic { found: [u8; 8] },
    #[error("{pos}: the MCAP file is cut short: {detail}")]
    McapTruncated { pos: Position, detail: Box<str> },
    #[error("{pos}: corrupt MCAP record: {detail}")]
    McapCorrupt { pos: Position, detail: Box<str> },
}

const _: () = assert!(
    std::mem::size_of::<LogError>() <= 48,
    "LogError is too large"
);

fn show_magic(found: &[u8; 12]) -> String {
    if found.iter().all(|b| b.is_ascii_graphic() || *b == b' ') {
        format!("{:?}", String::from_utf8_lossy(found))
    } else {
        show_bytes(found)
    }
}

fn show_bytes(found: &[u8]) -> String {
    found
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect::<Vec<_>>()
        .join(" ")
}

impl LogError {
    /// A short machine-readable name for the problem (the `status` of the edge-case README).
    pub fn status(&self) -> &'static str {
        match self {
            LogError::Empty => "empty",
            LogError::TruncatedFileHeader { .. } => "truncated_header",
            LogError::BadMagic { .. } => "bad_magic",
            LogError::UnsupportedVersion { .. } => "bad_version",
            LogError::TruncatedHeader { .. } => "truncated_header",
            LogError::TruncatedPayload { .. } => "truncated_payload",
            LogError::NegativeSize { .. } => "negative_size",
            LogError::SizeOverLimit { .. } => "huge_size",
            LogError::Gzip { .. } => "gzip_truncated",
            LogError::Io { .. } => "io_error",
            LogError::McapBadMagic { .. } => "mcap_bad_magic",
            LogError::McapTruncated { .. } => "mcap_truncated",
            LogError::McapCorrupt { .. } => "mcap_corrupt",
        }
    }

    /// Whether the problem means the input was cut short (as opposed to corrupt framing).
    pub fn is_truncation(&self) -> bool {
        matches!(
            self,
            LogError::TruncatedHeader { .. }
                | LogError::TruncatedPayload { .. }
                | LogError::Gzip { .. }
                | LogError::McapTruncated { .. }
        )
    }
}

/// What kind of recoverable problem a [`Warning`] reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WarningKind {
    /// A payload that does not decode; the message was skipped.
    UndecodablePayload,
    /// The input ended (or stopped being readable) early; everything before was delivered.
    StreamEnded,
    /// The index is wrong; the reader falls back to scanning.
    BadIndex,
    /// A message of a kind this build cannot analyse (listed, not lost).
    Unsupported,
    /// Geometry or other context had to be guessed.
    Assumption,
    /// The analysis met something it reports rather than hides: a recording gap that ended
    /// the open events, robots without headings, a possession it could not label.
    Analysis,
}

impl WarningKind {
    /// Whether the warning means data was skipped (which makes a run exit with code 3).
    pub fn loses_data(self) -> bool {
        matches!(
            self,
            WarningKind::UndecodablePayload | WarningKind::StreamEnded
        )
    }
}

/// A recoverable problem, with where it happened.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Warning {
    pub kind: WarningKind,
    /// Where the problem is, when the input has positions.
    pub position: Option<Position>,
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.position {
            Some(pos) => write!(f, "{pos}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

/// How many warnings are kept verbatim; further ones are only counted.
pub const MAX_KEPT_WARNINGS: usize = 100;

/// Warnings and data-loss counters of one input.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Diagnostics {
    /// The first [`MAX_KEPT_WARNINGS`] warnings.
    pub warnings: Vec<Warning>,
    /// All warnings, including those not kept.
    pub warning_count: u64,
    /// Messages skipped because their payload did not decode.
    pub skipped_messages: u64,
    /// Whether the input ended early (truncated, corrupt framing or gzip stream).
    pub truncated: bool,
    /// The error that ended the input early, if any (its `status`).
    pub end_status: Option<&'static str>,
    /// MCAP chunks that did not decompress or failed their CRC: their messages after the damage
    /// (all of them, on a CRC mismatch) are lost; the other chunks are still read.
    pub corrupt_chunks: u64,
    /// Possessions the labeller found but could not label (no frame shows them): missing
    /// from the labels, so counted as skipped data.
    pub unlabelled_possessions: u64,
}

impl Diagnostics {
    pub fn warn(&mut self, kind: WarningKind, position: Option<Position>, message: String) {
        self.warning_count += 1;
        if self.warnings.len() < MAX_KEPT_WARNINGS {
            self.warnings.push(Warning {
                kind,
                position,
                message,
            });
        }
    }

    /// Records the error that ended a stream early.
    pub fn ended_by(&mut self, error: &LogError) {
        self.truncated = true;
        self.end_status = Some(error.status());
        let position = match error {
            LogError::TruncatedHeader { pos, .. }
            | LogError::TruncatedPayload { pos, .. }
            | LogError::NegativeSize { pos, .. }
            | LogError::SizeOverLimit { pos, .. }
            | LogError::Gzip { pos, .. }
            | LogError::Io { pos, .. }
            | LogError::McapTruncated { pos, .. }
            | LogError::McapCorrupt { pos, .. } => Some(*pos),
            _ => None,
        };
        let text = error.to_string();
        // The position is part of the error text already; keep it structured, not twice.
        let text = match position {
            Some(pos) => text
                .strip_prefix(&format!("{pos}: "))
                .map(str::to_owned)
                .unwrap_or(text),
            None => text,
        };
        self.warn(
            WarningKind::StreamEnded,
            position,
            format!("{text}; reading stopped here, everything before was kept"),
        );
    }

    /// Whether any warning means data was skipped.
    pub fn lost_data(&self) -> bool {
        self.skipped_messages > 0
            || self.truncated
            || self.corrupt_chunks > 0
            || self.unlabelled_possessions > 0
    }

    /// A one-line summary of the data that was skipped, if any.
    pub fn loss_summary(&self) -> Option<String> {
        if !self.lost_data() {
            return None;
        }
        let mut parts = Vec::new();
        if self.skipped_messages > 0 {
            parts.push(format!(
                "{} undecodable message{} skipped",
                self.skipped_messages,
                if self.skipped_messages == 1 { "" } else { "s" }
            ));
        }
        if self.corrupt_chunks > 0 {
            parts.push(format!(
                "{} corrupt MCAP chunk{} partly or wholly skipped",
                self.corrupt_chunks,
                if self.corrupt_chunks == 1 { "" } else { "s" }
            ));
        }
        if self.unlabelled_possessions > 0 {
            parts.push(format!(
                "{} possession{} could not be labelled",
                self.unlabelled_possessions,
                if self.unlabelled_possessions == 1 {
                    ""
                } else {
                    "s"
                }
            ));
        }
        if let Some(status) = self.end_status {
            parts.push(format!("input ended early ({status})"));
        }
        Some(parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_possession_that_could_not_be_labelled_is_skipped_data() {
        let mut diagnostics = Diagnostics::default();
        assert!(!diagnostics.lost_data());
        diagnostics.unlabelled_possessions = 2;
        // Skipped data: the run exits with code 3 (an error under `--strict`).
        assert!(diagnostics.lost_data());
        assert_eq!(
            diagnostics.loss_summary().as_deref(),
            Some("2 possessions could not be labelled")
        );
    }
}
