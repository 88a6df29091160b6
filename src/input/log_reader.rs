//! Streaming reader of SSL log records.
//!
//! [`LogReader`] pulls records from any [`Read`] (a file, a gzip decoder, standard input) with
//! one reusable header buffer and a payload buffer that grows only with bytes actually read, so
//! a corrupt size field can never make it allocate more than the input holds. Framing problems
//! end the stream with a [`LogError`] that carries the record's [`Position`]; everything before
//! it has been delivered. Decoding payloads is the job of [`super::message`].

use std::io::{self, Read};

use super::log_format::{self, FILE_HEADER_LEN, RECORD_HEADER_LEN, RecordHeader};
use crate::error::{LogError, Position};

/// Payloads up to this size (a UDP datagram's maximum) are allocated at once; larger ones grow
/// with the bytes that arrive.
const INITIAL_PAYLOAD_RESERVE: usize = 64 << 10;

/// One framed record, payload still encoded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawRecord {
    pub position: Position,
    /// Receive time, ns since the Unix epoch (the recorder's clock).
    pub receive_ns: i64,
    pub type_id: i32,
    pub payload: Vec<u8>,
}

/// Reads SSL log records from a byte stream.
pub struct LogReader<R> {
    inner: R,
    next: Position,
    max_payload: u32,
    /// Whether the stream is a gzip decoder (read errors are then gzip problems).
    gzip: bool,
    finished: bool,
}

/// Reads into `buf` until it is full or the input ends; returns how many bytes were read.
fn fill(inner: &mut impl Read, buf: &mut [u8]) -> io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match inner.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

impl<R: Read> LogReader<R> {
    /// Reads and checks the file header.
    pub fn new(mut inner: R, gzip: bool) -> Result<Self, LogError> {
        let mut header = [0u8; FILE_HEADER_LEN as usize];
        let got = fill(&mut inner, &mut header).map_err(|source| {
            let pos = Position::default();
            if gzip {
                LogError::Gzip { pos, source }
            } else {
                LogError::Io { pos, source }
            }
        })?;
        if got == 0 {
            return Err(LogError::Empty);
        }
        let mut magic = [0u8; 12];
        magic.copy_from_slice(&header[..12]);
        if got >= 12 && &magic != log_format::MAGIC {
            return Err(LogError::BadMagic { found: magic });
        }
        if got < header.len() {
            return Err(LogError::TruncatedFileHeader { len: got });
        }
        let version = i32::from_be_bytes([header[12], header[13], header[14], header[15]]);
        if version != log_format::VERSION {
            return Err(LogError::UnsupportedVersion { version });
        }
        Ok(Self::after_header(
            inner,
            gzip,
            Position {
                byte: FILE_HEADER_LEN,
                message: 0,
            },
        ))
    }

    /// A reader positioned at a record boundary (after a seek through the index).
    pub fn after_header(inner: R, gzip: bool, next: Position) -> Self {
        LogReader {
            inner,
            next,
            max_payload: log_format::DEFAULT_MAX_PAYLOAD,
            gzip,
            finished: false,
        }
    }

    /// Sets the largest payload accepted (bigger sizes end the stream with an error).
    pub fn with_max_payload(mut self, max_payload: u32) -> Self {
        self.max_payload = max_payload;
        self
    }

    /// Where the next record starts.
    pub fn position(&self) -> Position {
        self.next
    }

    fn io_error(&self, source: io::Error) -> LogError {
        let pos = self.next;
        if self.gzip {
            LogError::Gzip { pos, source }
        } else {
            LogError::Io { pos, source }
        }
    }

    /// Reads the next record into `payload` (cleared first); `Ok(None)` at a clean end.
    pub fn read_into(&mut self, payload: &mut Vec<u8>) -> Result<Option<RecordHeaderAt>, LogError> {
        if self.finished {
            return Ok(None);
        }
        let result = self.read_record(payload);
        if !matches!(result, Ok(Some(_))) {
            self.finished = true;
        }
        result
    }

    fn read_record(&mut self, payload: &mut Vec<u8>) -> Result<Option<RecordHeaderAt>, LogError> {
        let pos = self.next;
        let mut header = [0u8; RECORD_HEADER_LEN as usize];
        let got = fill(&mut self.inner, &mut header).map_err(|e| self.io_error(e))?;
        if got == 0 {
            return Ok(None);
        }
        if got < header.len() {
            return Err(LogError::TruncatedHeader { pos, got });
        }
        let header = RecordHeader::decode(&header);
        if header.size < 0 {
            return Err(LogError::NegativeSize {
                pos,
                size: header.size,
            });
        }
        let size = header.size as u32;
        if size > self.max_payload {
            return Err(LogError::SizeOverLimit {
                pos,
                size: header.size,
                limit: self.max_payload,
            });
        }
        payload.clear();
        let got = if size as usize <= INITIAL_PAYLOAD_RESERVE {
            // Up to a datagram's size the buffer is sized at once and filled directly.
            payload.resize(size as usize, 0);
            let got = fill(&mut self.inner, payload).map_err(|e| self.io_error(e))?;
            payload.truncate(got);
            got
        } else {
            // Larger payloads grow only with the bytes that really arrive, so a corrupt size
            // cannot trigger a large allocation.
            payload.reserve(INITIAL_PAYLOAD_RESERVE);
            (&mut self.inner)
                .take(u64::from(size))
                .read_to_end(payload)
                .map_err(|e| self.io_error(e))?
        };
        if got < size as usize {
            return Err(LogError::TruncatedPayload {
                pos,
                expected: size,
                got: got as u64,
            });
        }
        self.next = Position {
            byte: pos.byte + RECORD_HEADER_LEN + u64::from(size),
            message: pos.message + 1,
        };
        Ok(Some(RecordHeaderAt {
            position: pos,
            receive_ns: header.receive_ns,
            type_id: header.type_id,
        }))
    }
}

/// A record header with the position it was read at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordHeaderAt {
    pub position: Position,
    pub receive_ns: i64,
    pub type_id: i32,
}

impl<R: Read> Iterator for LogReader<R> {
    type Item = Result<RawRecord, LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        let mut payload = Vec::new();
        match self.read_into(&mut payload) {
            Ok(Some(h)) => Some(Ok(RawRecord {
                position: h.position,
                receive_ns: h.receive_ns,
                type_id: h.type_id,
                payload,
            })),
            Ok(None) => None,
            Err(e) => Some(Err(e)),
        }
    }
}
