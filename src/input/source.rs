//! Opening inputs: files or standard input, SSL logs plain or gzip, or MCAP recordings (all by
//! magic bytes, not by name), with the index used to seek by time, and problems collected as
//! [`Diagnostics`].
//!
//! [`RecordStream`] yields framed records and never fails mid-stream: a framing problem ends it
//! with a warning, everything before having been delivered. [`MessageStream`] decodes them;
//! a payload that does not decode is a warning and reading continues with the next record.

use std::fs::File;
use std::io::{self, BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use flate2::bufread::MultiGzDecoder;

use super::log_format::{RECORD_HEADER_LEN, RecordHeader, type_id};
use super::log_index::{IndexCheck, IndexStatus, LogIndex, read_index};
use super::log_reader::{LogReader, RawRecord, RecordHeaderAt};
use super::mcap_reader::{self, McapRecords};
use super::message::{LogMessage, decode_payload};
use super::read_ahead::ReadAhead;
use super::summary::ChannelSummary;
use crate::error::{Diagnostics, LogError, Position, WarningKind};

/// Buffer size for file reads.
const READ_BUFFER: usize = 256 << 10;
/// The gzip magic bytes.
const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// A time window in seconds since the first message of the input.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TimeWindow {
    pub from_s: Option<f64>,
    pub to_s: Option<f64>,
}

/// How to open an input.
#[derive(Clone, Debug, Default)]
pub struct OpenOptions {
    pub window: TimeWindow,
    /// Stop at the first problem that loses data instead of warning and going on.
    pub strict: bool,
    /// MCAP topics to read: for each SSL schema that has channels named here, only those are
    /// read (by default the busiest channel of each schema, and every tracker channel).
    pub topics: Vec<String>,
}

/// What kind of container an input is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InputFormat {
    SslLog,
    Mcap,
}

/// Facts about an opened input that are known before reading it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct InputInfo {
    pub path: String,
    pub format: InputFormat,
    pub compressed: bool,
    /// A valid index was found (a wrong one is a warning and counts as absent).
    pub indexed: bool,
    /// Size on disk, when the input is a file.
    pub file_bytes: Option<u64>,
}

/// A reader that counts the bytes taken from the underlying input (for progress bars). Only
/// this reader writes the count, so it publishes its own total with a plain store.
struct Counting<R> {
    inner: R,
    total: u64,
    count: Arc<AtomicU64>,
}

impl<R> Counting<R> {
    fn new(inner: R, count: &Arc<AtomicU64>) -> Self {
        Counting {
            inner,
            total: count.load(Ordering::Relaxed),
            count: count.clone(),
        }
    }

    fn add(&mut self, n: usize) {
        self.total += n as u64;
        self.count.store(self.total, Ordering::Relaxed);
    }
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.add(n);
        Ok(n)
    }
}

impl<R: BufRead> BufRead for Counting<R> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        self.inner.fill_buf()
    }
    fn consume(&mut self, amount: usize) {
        self.add(amount);
        self.inner.consume(amount);
    }
}

/// A plain log file, buffered, from byte `start` on.
fn plain_file(
    mut file: File,
    start: u64,
    consumed: &Arc<AtomicU64>,
) -> Result<BoxedRead, LogError> {
    file.seek(SeekFrom::Start(start))
        .map_err(|source| LogError::Io {
            pos: Position::default(),
            source,
        })?;
    consumed.store(start, Ordering::Relaxed);
    Ok(Box::new(Counting::new(
        BufReader::with_capacity(READ_BUFFER, file),
        consumed,
    )))
}

type BoxedRead = Box<dyn Read + Send>;

/// Where the records of a stream come from.
enum Backend {
    Log {
        reader: LogReader<BoxedRead>,
        index_check: Option<IndexCheck>,
    },
    Mcap(Box<McapRecords>),
}

/// Framed records of one input, with its diagnostics.
pub struct RecordStream {
    info: InputInfo,
    backend: Backend,
    diagnostics: Diagnostics,
    start_ns: Option<i64>,
    options: OpenOptions,
    consumed: Arc<AtomicU64>,
    stopped: bool,
}

/// The first bytes of an MCAP file that are enough to tell it from other inputs (the full magic
/// is checked by the MCAP reader, which then names a wrong one).
const MCAP_PREFIX: &[u8] = b"\x89MCAP";

/// Opens an SSL log or an MCAP recording (`-` is standard input).
pub fn open(path: &Path, options: OpenOptions) -> Result<RecordStream, LogError> {
    let consumed = Arc::new(AtomicU64::new(0));
    let mut diagnostics = Diagnostics::default();
    let label = path.display().to_string();
    if path == Path::new("-") {
        let stdin = BufReader::with_capacity(READ_BUFFER, io::stdin());
        return from_buffered(label, None, stdin, options, consumed, diagnostics);
    }
    let io_error = |source| LogError::Io {
        pos: Position::default(),
        source,
    };
    let mut file = File::open(path).map_err(io_error)?;
    let file_bytes = file.metadata().map_err(io_error)?.len();
    let mut magic = Vec::with_capacity(MCAP_PREFIX.len());
    (&mut file)
        .take(MCAP_PREFIX.len() as u64)
        .read_to_end(&mut magic)
        .map_err(io_error)?;
    file.seek(SeekFrom::Start(0)).map_err(io_error)?;
    if magic == MCAP_PREFIX {
        let data = mcap_reader::read_file(&mut file, file_bytes).map_err(io_error)?;
        return open_mcap(label, Some(file_bytes), data, options, diagnostics);
    }
    warn_topics_ignored(&options, &mut diagnostics);
    if magic.starts_with(&GZIP_MAGIC) {
        let buffered = BufReader::with_capacity(READ_BUFFER, file);
        return from_buffered(
            label,
            Some(file_bytes),
            buffered,
            options,
            consumed,
            diagnostics,
        );
    }
    let index = match read_index(&mut file).map_err(io_error)? {
        IndexStatus::Absent => None,
        IndexStatus::Valid(index) => Some(index),
        IndexStatus::Invalid(reason) => {
            diagnostics.warn(
                WarningKind::BadIndex,
                None,
                format!("the index is wrong ({reason}); reading by scanning instead"),
            );
            None
        }
    };
    file.seek(SeekFrom::Start(0)).map_err(io_error)?;
    let info = InputInfo {
        path: label,
        format: InputFormat::SslLog,
        compressed: false,
        indexed: index.is_some(),
        file_bytes: Some(file_bytes),
    };
    match index {
        Some(index) => open_indexed(info, file, index, options, consumed, diagnostics),
        None => {
            let reader = LogReader::new(plain_file(file, 0, &consumed)?, false)?;
            Ok(RecordStream::new(
                info,
                reader,
                diagnostics,
                None,
                options,
                consumed,
            ))
        }
    }
}

/// `--topic` means nothing for an SSL log: say so rather than silently ignoring it.
fn warn_topics_ignored(options: &OpenOptions, diagnostics: &mut Diagnostics) {
    if !options.topics.is_empty() {
        diagnostics.warn(
            WarningKind::Assumption,
            None,
            "--topic applies to MCAP inputs only; ignored for this SSL log".to_owned(),
        );
    }
}

/// Opens MCAP data held in memory.
pub(crate) fn open_mcap(
    path: String,
    file_bytes: Option<u64>,
    data: Vec<u8>,
    options: OpenOptions,
    mut diagnostics: Diagnostics,
) -> Result<RecordStream, LogError> {
    let (records, facts) = McapRecords::open(data, &options, &mut diagnostics)?;
    let info = InputInfo {
        path,
        format: InputFormat::Mcap,
        compressed: facts.compressed,
        indexed: facts.indexed,
        file_bytes,
    };
    Ok(RecordStream {
        info,
        backend: Backend::Mcap(Box::new(records)),
        diagnostics,
        start_ns: None,
        options,
        consumed: Arc::new(AtomicU64::new(0)),
        stopped: false,
    })
}

fn from_buffered<R: BufRead + Send + 'static>(
    path: String,
    file_bytes: Option<u64>,
    mut input: R,
    options: OpenOptions,
    consumed: Arc<AtomicU64>,
    mut diagnostics: Diagnostics,
) -> Result<RecordStream, LogError> {
    let io_error = |source| LogError::Io {
        pos: Position::default(),
        source,
    };
    let head = input.fill_buf().map_err(io_error)?;
    if head.starts_with(MCAP_PREFIX) {
        // MCAP needs random access (the summary is at the end): standard input is read whole.
        let mut data = Vec::new();
        input.read_to_end(&mut data).map_err(io_error)?;
        return open_mcap(path, file_bytes, data, options, diagnostics);
    }
    warn_topics_ignored(&options, &mut diagnostics);
    let gzip = head.starts_with(&GZIP_MAGIC);
    let counted = Counting::new(input, &consumed);
    let boxed: BoxedRead = if gzip {
        // Inflation runs on the second core, ahead of framing and decoding.
        Box::new(ReadAhead::spawn(MultiGzDecoder::new(counted)).map_err(io_error)?)
    } else {
        Box::new(counted)
    };
    let reader = LogReader::new(boxed, gzip)?;
    let info = InputInfo {
        path,
        format: InputFormat::SslLog,
        compressed: gzip,
        indexed: false,
        file_bytes,
    };
    Ok(RecordStream::new(
        info,
        reader,
        diagnostics,
        None,
        options,
        consumed,
    ))
}

fn open_indexed(
    info: InputInfo,
    mut file: File,
    index: LogIndex,
    options: OpenOptions,
    consumed: Arc<AtomicU64>,
    diagnostics: Diagnostics,
) -> Result<RecordStream, LogError> {
    let io_error = |source| LogError::Io {
        pos: Position::default(),
        source,
    };
    // Check the header as any reader would, then seek to the window's first record.
    LogReader::new(&mut file, false)?;
    let mut start_ns = None;
    let mut first = 0;
    if let Some(&first_offset) = index.offsets.first() {
        let mut header = [0u8; RECORD_HEADER_LEN as usize];
        file.seek(SeekFrom::Start(first_offset)).map_err(io_error)?;
        file.read_exact(&mut header).map_err(io_error)?;
        let start = RecordHeader::decode(&header).receive_ns;
        start_ns = Some(start);
        if let Some(from_s) = options.window.from_s {
            first = index
                .first_at_or_after(&mut file, start + seconds_to_ns(from_s))
                .map_err(io_error)?;
        }
    }
    let byte = index
        .offsets
        .get(first)
        .copied()
        .unwrap_or(index.index_offset);
    let position = Position {
        byte,
        message: first as u64,
    };
    let reader = LogReader::after_header(plain_file(file, byte, &consumed)?, false, position);
    let check = IndexCheck::new(index.offsets);
    let mut stream = RecordStream::new(info, reader, diagnostics, Some(check), options, consumed);
    stream.start_ns = start_ns;
    Ok(stream)
}

fn seconds_to_ns(s: f64) -> i64 {
    (s * 1e9).round() as i64
}

impl RecordStream {
    fn new(
        info: InputInfo,
        reader: LogReader<BoxedRead>,
        diagnostics: Diagnostics,
        index_check: Option<IndexCheck>,
        options: OpenOptions,
        consumed: Arc<AtomicU64>,
    ) -> Self {
        RecordStream {
            info,
            backend: Backend::Log {
                reader,
                index_check,
            },
            diagnostics,
            start_ns: None,
            options,
            consumed,
            stopped: false,
        }
    }

    pub fn info(&self) -> &InputInfo {
        &self.info
    }

    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diagnostics
    }

    pub fn into_diagnostics(self) -> Diagnostics {
        self.diagnostics
    }

    /// Bytes taken from the file so far (compressed bytes for `.gz`), for progress bars.
    pub fn bytes_consumed(&self) -> u64 {
        match &self.backend {
            Backend::Log { .. } => self.consumed.load(Ordering::Relaxed),
            Backend::Mcap(records) => records.position(),
        }
    }

    /// The channels of an MCAP input with their message counts so far (empty for SSL logs).
    pub fn channels(&self) -> Vec<ChannelSummary> {
        match &self.backend {
            Backend::Log { .. } => Vec::new(),
            Backend::Mcap(records) => records.channels(),
        }
    }

    /// Whether reading stopped because `--strict` turned a problem into an error.
    pub fn stopped_strict(&self) -> bool {
        self.options.strict && self.diagnostics.lost_data()
    }

    /// The next record in the window, or `None` at the end (also after a framing problem,
    /// which is then in the diagnostics).
    pub fn next_record(&mut self) -> Option<RawRecord> {
        let mut payload = Vec::new();
        let header = self.next_record_into(&mut payload)?;
        Some(RawRecord {
            position: header.position,
            receive_ns: header.receive_ns,
            type_id: header.type_id,
            payload,
        })
    }

    /// [`Self::next_record`] with the payload read into `payload` (replacing its contents), so
    /// that a loop over a log reuses one buffer.
    pub fn next_record_into(&mut self, payload: &mut Vec<u8>) -> Option<RecordHeaderAt> {
        if let Backend::Mcap(records) = &mut self.backend {
            return loop {
                if self.stopped {
                    break None;
                }
                let record = records.next_record(&mut self.diagnostics)?;
                if self.options.strict && self.diagnostics.lost_data() {
                    self.stopped = true;
                    break None;
                }
                // MCAP messages need not be in time order across chunks: filter, never stop.
                let start = *self.start_ns.get_or_insert(record.receive_ns);
                let t_s = (record.receive_ns - start) as f64 * 1e-9;
                let window = self.options.window;
                if window.from_s.is_some_and(|from| t_s < from)
                    || window.to_s.is_some_and(|to| t_s > to)
                {
                    continue;
                }
                *payload = record.payload;
                break Some(RecordHeaderAt {
                    position: record.position,
                    receive_ns: record.receive_ns,
                    type_id: record.type_id,
                });
            };
        }
        let Backend::Log {
            reader,
            index_check,
        } = &mut self.backend
        else {
            return None;
        };
        loop {
            if self.stopped {
                return None;
            }
            let record = match reader.read_into(payload) {
                Ok(None) => {
                    if let Some(check) = index_check.take() {
                        Self::finish_index_check(
                            &mut self.info,
                            &mut self.diagnostics,
                            check,
                            None,
                        );
                    }
                    return None;
                }
                Err(error) => {
                    self.diagnostics.ended_by(&error);
                    self.stopped = true;
                    return None;
                }
                Ok(Some(record)) => record,
            };
            if let Some(check) = index_check
                && record.type_id != type_id::INDEX
            {
                check.check(record.position.message, record.position.byte);
            }
            let is_index = record.type_id == type_id::INDEX;
            if is_index && let Some(check) = index_check.take() {
                Self::finish_index_check(
                    &mut self.info,
                    &mut self.diagnostics,
                    check,
                    Some(record.position.message),
                );
            }
            let start = *self.start_ns.get_or_insert(record.receive_ns);
            if !is_index {
                let t_s = (record.receive_ns - start) as f64 * 1e-9;
                if self.options.window.from_s.is_some_and(|from| t_s < from) {
                    continue;
                }
                if self.options.window.to_s.is_some_and(|to| t_s > to) {
                    self.stopped = true;
                    return None;
                }
            }
            return Some(record);
        }
    }

    /// Turns a mismatch found while scanning into a warning (once, at the end of the scan).
    fn finish_index_check(
        info: &mut InputInfo,
        diagnostics: &mut Diagnostics,
        mut check: IndexCheck,
        index_message: Option<u64>,
    ) {
        if let Some(records) = index_message {
            check.expect_count(records);
        }
        if let Some(reason) = check.mismatch() {
            info.indexed = false;
            diagnostics.warn(
                WarningKind::BadIndex,
                None,
                format!("the index does not match the records ({reason})"),
            );
        }
    }

    /// Records a message that was skipped because it does not decode; under `--strict` it
    /// stops the stream.
    pub fn skip_undecodable(&mut self, position: Position, message: String) {
        self.diagnostics.skipped_messages += 1;
        self.diagnostics
            .warn(WarningKind::UndecodablePayload, Some(position), message);
        if self.options.strict {
            self.stopped = true;
        }
    }
}

/// Decoded messages of one input.
pub struct MessageStream {
    records: RecordStream,
    /// The payload buffer, reused for every record.
    payload: Vec<u8>,
}

impl MessageStream {
    pub fn new(records: RecordStream) -> Self {
        MessageStream {
            records,
            payload: Vec::new(),
        }
    }

    pub fn records(&self) -> &RecordStream {
        &self.records
    }

    pub fn into_records(self) -> RecordStream {
        self.records
    }
}

impl Iterator for MessageStream {
    type Item = LogMessage;

    fn next(&mut self) -> Option<LogMessage> {
        loop {
            let header = self.records.next_record_into(&mut self.payload)?;
            match decode_payload(header, &self.payload) {
                Ok(message) => return Some(message),
                Err(error) => {
                    let message = error.to_string();
                    let message = message
                        .strip_prefix(&format!("{}: ", error.position))
                        .unwrap_or(&message)
                        .to_owned();
                    self.records
                        .skip_undecodable(error.position, format!("{message}; message skipped"));
                }
            }
        }
    }
}
