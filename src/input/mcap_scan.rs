//! The record walk under the MCAP reader: top-level framing, chunks, schemas and channels.
//!
//! [`Scanner`] walks an MCAP file held in memory in file order. It parses the top-level framing
//! itself (opcode, u64 length, body), comparing every length with the bytes that exist, and
//! hands each chunk to its own `mcap` sans-io reader fed exactly that chunk's bytes, with a
//! record-length limit derived from the chunk's size; a complete chunk's CRC is checked before any
//! of its messages is yielded. It yields messages (their payload copied only for channels the
//! caller wants) and problems; choosing channels and mapping them to SSL types is the job of
//! [`super::mcap_reader`].

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use mcap::records::{Record, op};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::mcap_reader::MAGIC;
use crate::error::{LogError, Position};

/// Opcode (1 byte) + length (8 bytes) in front of every record.
const OPCODE_LEN: usize = 9;
/// Channel id (2), sequence (4), log time (8), publish time (8) in front of a message's data.
const MESSAGE_HEADER_LEN: usize = 22;
/// The largest record (or decompressed chunk) accepted, whatever a length field says.
const MAX_RECORD: u64 = 256 << 20;
/// The smallest record-length limit given to a chunk reader.
const MIN_CHUNK_LIMIT: u64 = 1 << 20;
/// Decompressed bytes allowed per compressed byte of a chunk (zstd's worst case is about 1:32000
/// on constant data; real recordings compress 3–20×), so that a corrupt size field can never make
/// a small file allocate a lot.
const MAX_COMPRESSION_RATIO: u64 = 4096;

/// A schema record.
#[derive(Clone, Debug)]
pub(super) struct SchemaDecl {
    pub(super) name: String,
    pub(super) encoding: String,
    pub(super) data: Vec<u8>,
}

/// A channel record.
#[derive(Clone, Debug)]
pub(super) struct ChannelDecl {
    pub(super) topic: String,
    pub(super) message_encoding: String,
    pub(super) schema_id: u16,
    pub(super) metadata: BTreeMap<String, String>,
}

/// One message found by the [`Scanner`], its payload copied only when asked for.
pub(super) struct Scanned {
    pub(super) channel_id: u16,
    pub(super) log_time: u64,
    pub(super) position: Position,
    pub(super) payload: Option<Vec<u8>>,
}

/// A problem found while scanning.
pub(super) enum Problem {
    /// Reading stops here; everything before was delivered.
    Fatal(LogError),
    /// A chunk is damaged: the messages before the damage were delivered, the rest are lost.
    Chunk { pos: Position, detail: String },
    /// One record (schema, channel, message) does not parse and was skipped.
    Record { pos: Position, detail: String },
}

/// Walks the length-prefixed fields of a record body, checking that each fits.
struct Fields<'a> {
    body: &'a [u8],
    at: usize,
}

impl Fields<'_> {
    fn skip(&mut self, n: usize) -> bool {
        match self.at.checked_add(n) {
            Some(end) if end <= self.body.len() => {
                self.at = end;
                true
            }
            _ => false,
        }
    }

    fn len32(&mut self) -> Option<usize> {
        let bytes = self.body.get(self.at..self.at.checked_add(4)?)?;
        self.at += 4;
        Some(u32::from_le_bytes(bytes.try_into().ok()?) as usize)
    }

    /// A u32-length-prefixed string or byte array.
    fn string(&mut self) -> bool {
        self.len32().is_some_and(|len| self.skip(len))
    }

    /// A map of strings to strings: a u32 byte length, then key and value strings.
    fn string_map(&mut self) -> bool {
        let Some(len) = self.len32() else {
            return false;
        };
        let Some(end) = self
            .at
            .checked_add(len)
            .filter(|&end| end <= self.body.len())
        else {
            return false;
        };
        let mut inner = Fields {
            body: &self.body[..end],
            at: self.at,
        };
        while inner.at < end {
            if !(inner.string() && inner.string()) {
                return false;
            }
        }
        self.at = end;
        true
    }

    /// A map of fixed-size entries: a u32 byte length, then the entries.
    fn fixed_map(&mut self) -> bool {
        self.string()
    }
}

/// Whether the length-prefixed fields of a record fit in its body. The `mcap` crate's parser
/// reserves whatever a string's length field says before reading it, so every record handed to
/// it (here, or in the summary section before [`mcap::Summary::read`]) is checked first.
pub(super) fn fields_fit(opcode: u8, body: &[u8]) -> bool {
    let mut f = Fields { body, at: 0 };
    match opcode {
        op::HEADER => f.string() && f.string(),
        op::SCHEMA => f.skip(2) && f.string() && f.string() && f.string(),
        op::CHANNEL => f.skip(4) && f.string() && f.string() && f.string_map(),
        op::STATISTICS => f.skip(8 + 2 + 4 * 4 + 8 + 8) && f.fixed_map(),
        op::CHUNK_INDEX => f.skip(8 * 4) && f.fixed_map() && f.skip(8) && f.string(),
        op::ATTACHMENT_INDEX => f.skip(8 * 5) && f.string() && f.string(),
        op::METADATA_INDEX => f.skip(16) && f.string(),
        op::METADATA => f.string() && f.string_map(),
        op::MESSAGE_INDEX => f.skip(2) && f.fixed_map(),
        op::ATTACHMENT => f.skip(16) && f.string() && f.string(),
        _ => true,
    }
}

/// Whether every record of the summary section (from the footer's `summary_start` to the
/// footer) frames correctly and has fields that fit, so that [`mcap::Summary::read`] may parse it.
pub(super) fn summary_is_sane(data: &[u8]) -> bool {
    // Footer: opcode, length, summary start, summary offset start, CRC; then the magic.
    const FOOTER_LEN: usize = OPCODE_LEN + 20;
    let Some(footer_at) = data.len().checked_sub(MAGIC.len() + FOOTER_LEN) else {
        return false;
    };
    let footer = &data[footer_at..];
    if footer[0] != op::FOOTER {
        return false;
    }
    let mut start = [0u8; 8];
    start.copy_from_slice(&footer[OPCODE_LEN..OPCODE_LEN + 8]);
    let start = u64::from_le_bytes(start);
    if start == 0 {
        return true;
    }
    let Some(mut at) = usize::try_from(start).ok().filter(|&s| s <= footer_at) else {
        return false;
    };
    while at < footer_at {
        let Some(header) = data.get(at..at + OPCODE_LEN) else {
            return false;
        };
        let mut len = [0u8; 8];
        len.copy_from_slice(&header[1..]);
        let Some(end) = usize::try_from(u64::from_le_bytes(len))
            .ok()
            .and_then(|len| (at + OPCODE_LEN).checked_add(len))
            .filter(|&end| end <= footer_at)
        else {
            return false;
        };
        if !fields_fit(header[0], &data[at + OPCODE_LEN..end]) {
            return false;
        }
        at = end;
    }
    true
}

/// The chunk being read.
struct ChunkCursor {
    reader: LinearReader,
    /// Offset of the chunk record in the file.
    offset: usize,
    /// Next byte of the file to feed to the reader, and the end of what it may have.
    next: usize,
    end: usize,
    /// Whether the file ends inside this chunk.
    cut: bool,
}

/// Walks the records of an MCAP file in file order and yields its messages.
pub(super) struct Scanner {
    data: Arc<Vec<u8>>,
    pub(super) offset: usize,
    chunk: Option<ChunkCursor>,
    pub(super) schemas: HashMap<u16, SchemaDecl>,
    pub(super) channels: BTreeMap<u16, ChannelDecl>,
    /// Index of the next message record in the file.
    message_index: u64,
    /// Compression of the first chunk seen.
    pub(super) compression: Option<String>,
    /// The error to report once the chunk cut by the end of the file is drained.
    pending_end: Option<LogError>,
    finished: bool,
}

fn record_problem(opcode: u8, error: &mcap::McapError) -> String {
    let what = match opcode {
        op::SCHEMA => "schema",
        op::CHANNEL => "channel",
        op::MESSAGE => "message",
        _ => "record",
    };
    format!("{what} record does not parse ({error}); skipped")
}

impl Scanner {
    pub(super) fn new(data: Arc<Vec<u8>>) -> Self {
        Scanner {
            data,
            offset: 0,
            chunk: None,
            schemas: HashMap::new(),
            channels: BTreeMap::new(),
            message_index: 0,
            compression: None,
            pending_end: None,
            finished: false,
        }
    }

    /// Registers a schema or channel; the first definition of an id wins.
    fn register(
        schemas: &mut HashMap<u16, SchemaDecl>,
        channels: &mut BTreeMap<u16, ChannelDecl>,
        record: Record<'_>,
    ) {
        match record {
            Record::Schema { header, data } => {
                schemas.entry(header.id).or_insert_with(|| SchemaDecl {
                    name: header.name,
                    encoding: header.encoding,
                    data: data.into_owned(),
                });
            }
            Record::Channel(channel) => {
                channels.entry(channel.id).or_insert_with(|| ChannelDecl {
                    topic: channel.topic,
                    message_encoding: channel.message_encoding,
                    schema_id: channel.schema_id,
                    metadata: channel.metadata,
                });
            }
            _ => {}
        }
    }

    /// Handles one parsed-or-not record of opcode `opcode` at `pos`.
    #[allow(clippy::too_many_arguments)]
    fn handle(
        schemas: &mut HashMap<u16, SchemaDecl>,
        channels: &mut BTreeMap<u16, ChannelDecl>,
        message_index: &mut u64,
        opcode: u8,
        body: &[u8],
        byte: u64,
        want: &dyn Fn(u16) -> bool,
    ) -> Option<Result<Scanned, Problem>> {
        if !matches!(opcode, op::SCHEMA | op::CHANNEL | op::MESSAGE) {
            return None;
        }
        let pos = Position {
            byte,
            message: *message_index,
        };
        if opcode == op::MESSAGE
            && let Some(header) = body.get(..MESSAGE_HEADER_LEN)
        {
            // The fixed message header, parsed by hand: this runs once per message, and the
            // generic binrw parser is not needed for fixed-size fields.
            let field = |at: usize, len: usize| {
                let mut bytes = [0u8; 8];
                bytes[..len].copy_from_slice(&header[at..at + len]);
                u64::from_le_bytes(bytes)
            };
            *message_index += 1;
            let channel_id = field(0, 2) as u16;
            let payload = want(channel_id).then(|| body[MESSAGE_HEADER_LEN..].to_vec());
            return Some(Ok(Scanned {
                channel_id,
                log_time: field(6, 8),
                position: pos,
                payload,
            }));
        }
        if !fields_fit(opcode, body) {
            if opcode == op::MESSAGE {
                *message_index += 1;
            }
            return Some(Err(Problem::Record {
                pos,
                detail: "record whose length fields overrun it; skipped".to_owned(),
            }));
        }
        let record = match mcap::parse_record(opcode, body) {
            Ok(record) => record,
            Err(error) => {
                if opcode == op::MESSAGE {
                    *message_index += 1;
                }
                return Some(Err(Problem::Record {
                    pos,
                    detail: record_problem(opcode, &error),
                }));
            }
        };
        match record {
            Record::Message { header, data } => {
                *message_index += 1;
                let payload = want(header.channel_id).then(|| data.into_owned());
                Some(Ok(Scanned {
                    channel_id: header.channel_id,
                    log_time: header.log_time,
                    position: pos,
                    payload,
                }))
            }
            other => {
                Self::register(schemas, channels, other);
                None
            }
        }
    }

    /// The next message (or problem); `None` at the end.
    pub(super) fn next(&mut self, want: &dyn Fn(u16) -> bool) -> Option<Result<Scanned, Problem>> {
        loop {
            if self.chunk.is_some() {
                match self.step_chunk(want) {
                    Some(item) => return Some(item),
                    None => {
                        self.chunk = None;
                        if let Some(end) = self.pending_end.take() {
                            self.finished = true;
                            return Some(Err(Problem::Fatal(end)));
                        }
                        continue;
                    }
                }
            }
            if self.finished {
                return None;
            }
            if let Some(item) = self.step_file(want) {
                return Some(item);
            }
        }
    }

    /// Reads one top-level record; returns an item when it is a message or a problem.
    fn step_file(&mut self, want: &dyn Fn(u16) -> bool) -> Option<Result<Scanned, Problem>> {
        let data: &[u8] = &self.data;
        let pos = self.offset;
        let at = |byte: usize, message| Position {
            byte: byte as u64,
            message,
        };
        let fatal = |error: LogError, finished: &mut bool| {
            *finished = true;
            Some(Err(Problem::Fatal(error)))
        };
        if pos == 0 {
            let head = &data[..data.len().min(MAGIC.len())];
            if head != MAGIC {
                if MAGIC.starts_with(head) {
                    return fatal(
                        LogError::McapTruncated {
                            pos: at(0, 0),
                            detail: format!("the file ends after {} bytes", data.len()).into(),
                        },
                        &mut self.finished,
                    );
                }
                let mut found = [0u8; 8];
                found[..head.len()].copy_from_slice(head);
                return fatal(LogError::McapBadMagic { found }, &mut self.finished);
            }
            self.offset = MAGIC.len();
            return None;
        }
        let message = self.message_index;
        let remaining = data.len() - pos;
        if remaining == 0 {
            return fatal(
                LogError::McapTruncated {
                    pos: at(pos, message),
                    detail: "the file ends after its last complete record, without the data-end \
                             record and footer (the recording was not closed)"
                        .into(),
                },
                &mut self.finished,
            );
        }
        if remaining < OPCODE_LEN {
            return fatal(
                LogError::McapTruncated {
                    pos: at(pos, message),
                    detail: format!("the file ends {remaining} bytes into a record header").into(),
                },
                &mut self.finished,
            );
        }
        let opcode = data[pos];
        let mut len_bytes = [0u8; 8];
        len_bytes.copy_from_slice(&data[pos + 1..pos + OPCODE_LEN]);
        let len = u64::from_le_bytes(len_bytes);
        let available = (remaining - OPCODE_LEN) as u64;
        if len > available {
            let detail = format!(
                "the file ends {available} bytes into a {len}-byte record (opcode 0x{opcode:02x})"
            );
            let end = LogError::McapTruncated {
                pos: at(pos, message),
                detail: detail.into(),
            };
            if opcode == op::CHUNK {
                // Deliver the complete messages of the cut chunk, then report the truncation.
                let file_end = data.len();
                self.start_chunk(pos, file_end, available, true);
                self.offset = file_end;
                self.pending_end = Some(end);
                return None;
            }
            return fatal(end, &mut self.finished);
        }
        let body_start = pos + OPCODE_LEN;
        let end = body_start + len as usize;
        self.offset = end;
        match opcode {
            op::CHUNK => {
                self.start_chunk(pos, end, len, false);
                None
            }
            op::DATA_END | op::FOOTER => {
                self.finished = true;
                None
            }
            _ => Self::handle(
                &mut self.schemas,
                &mut self.channels,
                &mut self.message_index,
                opcode,
                &self.data[body_start..end],
                pos as u64,
                want,
            ),
        }
    }

    fn start_chunk(&mut self, offset: usize, end: usize, body_len: u64, cut: bool) {
        let limit = body_len
            .saturating_mul(MAX_COMPRESSION_RATIO)
            .clamp(MIN_CHUNK_LIMIT, MAX_RECORD);
        let options = LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_validate_chunk_crcs(true)
            .with_prevalidate_chunk_crcs(!cut)
            .with_record_length_limit(limit as usize);
        if self.compression.is_none() {
            self.compression = chunk_compression(&self.data[offset..end]);
        }
        self.chunk = Some(ChunkCursor {
            reader: LinearReader::new_with_options(options),
            offset,
            next: offset,
            end,
            cut,
        });
    }

    /// Reads the current chunk on; `None` when it is done.
    fn step_chunk(&mut self, want: &dyn Fn(u16) -> bool) -> Option<Result<Scanned, Problem>> {
        let chunk = self.chunk.as_mut()?;
        loop {
            match chunk.reader.next_event()? {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let take = need.min(chunk.end - chunk.next);
                    chunk
                        .reader
                        .insert(take)
                        .copy_from_slice(&self.data[chunk.next..chunk.next + take]);
                    chunk.reader.notify_read(take);
                    chunk.next += take;
                }
                Ok(LinearReadEvent::Record { opcode, data }) => {
                    if let Some(item) = Self::handle(
                        &mut self.schemas,
                        &mut self.channels,
                        &mut self.message_index,
                        opcode,
                        data,
                        chunk.offset as u64,
                        want,
                    ) {
                        return Some(item);
                    }
                }
                Err(error) => {
                    let pos = Position {
                        byte: chunk.offset as u64,
                        message: self.message_index,
                    };
                    let cut = chunk.cut;
                    self.chunk = None;
                    if cut && matches!(error, mcap::McapError::UnexpectedEof) {
                        // The truncation itself, reported by `next`.
                        return None;
                    }
                    return Some(Err(Problem::Chunk {
                        pos,
                        detail: error.to_string(),
                    }));
                }
            }
        }
    }
}

/// The compression named in a chunk record's header (`bytes` starts at its opcode).
fn chunk_compression(bytes: &[u8]) -> Option<String> {
    // opcode 1 + length 8 + start 8 + end 8 + uncompressed size 8 + crc 4, then a u32 length.
    let at = OPCODE_LEN + 28;
    let len = u32::from_le_bytes(bytes.get(at..at + 4)?.try_into().ok()?) as usize;
    let name = bytes.get(at + 4..(at + 4).checked_add(len)?)?;
    Some(String::from_utf8_lossy(name).into_owned())
}
