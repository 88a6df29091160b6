//! Reading MCAP recordings as SSL log records.
//!
//! An MCAP file is a sequence of records (opcode, little-endian u64 length, body); messages sit
//! at the top level or inside zstd/lz4/uncompressed chunks, and the optional summary section at
//! the end repeats the schemas and channels with statistics and chunk indexes. This module maps
//! channels onto SSL message types by their schema, not their topic: protobuf channels with the
//! schemas `SSL_WrapperPacket` (type 4), `RoboCup2014Legacy.Wrapper.SSL_WrapperPacket` (2),
//! `Referee` (3) and `TrackerWrapperPacket` (5), plus the schema-less raw channels our writer
//! emits for the other types (channel metadata `ssl_log_type`). Every message becomes a
//! [`RawRecord`] with `log_time` as its receive time, so the rest of the pipeline cannot tell an
//! MCAP from an SSL log. Channels of other schemas or encodings (ROS 2 CDR among them) are listed
//! and skipped with a count.
//!
//! Reading is robust by construction: the top-level framing is parsed here on the whole file
//! (memory-mapped, or in memory for standard input and fuzzing), so a length is only ever
//! compared with the bytes that exist; each chunk is decoded by its own `mcap` sans-io reader,
//! fed exactly that chunk's bytes, with a record-length limit derived from the chunk's size, and
//! a complete chunk's CRC is checked before any of its messages is used. A corrupt chunk is a
//! warning (the next chunk is read as usual); a truncated file ends with a warning after every
//! complete message was delivered.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::sync::Arc;

use prost_reflect::DescriptorPool;

use super::log_format::type_id;
use super::log_reader::RawRecord;
use super::mcap_scan::{self, ChannelDecl, Problem, Scanner, SchemaDecl};
use super::source::{OpenOptions, RecordStream};
use super::summary::ChannelSummary;
use crate::error::{Diagnostics, LogError, WarningKind};

/// The MCAP magic, at the start and the end of a file.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
/// Channel metadata key that names the SSL log type of a raw (schema-less) channel.
pub const SSL_LOG_TYPE_KEY: &str = "ssl_log_type";

/// The bytes of an MCAP file: memory-mapped when it is a seekable file, owned otherwise.
pub enum McapBytes {
    Mapped(memmap2::Mmap),
    Owned(Vec<u8>),
}

impl std::ops::Deref for McapBytes {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        match self {
            McapBytes::Mapped(map) => map,
            McapBytes::Owned(bytes) => bytes,
        }
    }
}

/// Maps a file read-only.
///
/// A memory map avoids copying every chunk through a read buffer and lets the summary be read
/// from the end without seeking; the `sans_io` streaming reader would work too, but a map costs
/// nothing for the common case of a file on disk.
#[allow(unsafe_code)]
pub fn map_file(file: &std::fs::File) -> std::io::Result<memmap2::Mmap> {
    // SAFETY: the file is opened read-only and the map is only ever read. The documented risk of
    // `Mmap::map` is another process truncating or rewriting the file while it is mapped, which
    // can fault or change bytes under us; recordings are not edited in place while being read,
    // and every length read from the map is bounds-checked, so changed bytes only make a corrupt
    // file, never an out-of-bounds access.
    unsafe { memmap2::Mmap::map(file) }
}

/// The SSL log type of a protobuf schema name.
pub fn type_for_schema(name: &str) -> Option<i32> {
    match name {
        "SSL_WrapperPacket" => Some(type_id::VISION_2014),
        "RoboCup2014Legacy.Wrapper.SSL_WrapperPacket" => Some(type_id::VISION_2010),
        "Referee" => Some(type_id::REFEREE),
        "TrackerWrapperPacket" => Some(type_id::TRACKER),
        _ => None,
    }
}

/// Opens MCAP data held in memory (the fuzzing and test entry point of the MCAP path).
pub fn records_from_bytes(bytes: &[u8]) -> Result<RecordStream, LogError> {
    super::source::open_mcap(
        "<memory>".to_owned(),
        None,
        McapBytes::Owned(bytes.to_vec()),
        OpenOptions::default(),
        Diagnostics::default(),
    )
}

/// What is done with a channel's messages.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Use {
    /// Delivered as records of this SSL log type.
    Ssl(i32),
    /// An SSL channel not chosen (another channel of its schema is read).
    NotChosen,
    /// A channel this build cannot read, with the reason.
    Unsupported(String),
}

/// How a channel maps onto SSL types, ignoring the choice among channels.
fn classify(channel: &ChannelDecl, schema: Option<&SchemaDecl>) -> Result<i32, String> {
    if let Some(schema) = schema {
        if channel.message_encoding == "protobuf" && schema.encoding == "protobuf" {
            return type_for_schema(&schema.name)
                .ok_or_else(|| format!("protobuf schema {} is not an SSL message", schema.name));
        }
        if channel.message_encoding == "cdr" || schema.encoding.starts_with("ros2") {
            return Err(format!(
                "ROS 2 messages ({} schema {}, {} encoding) are not supported yet; see docs/mcap.md",
                schema.encoding, schema.name, channel.message_encoding
            ));
        }
        return Err(format!(
            "message encoding {:?} with {} schema {} is not supported",
            channel.message_encoding, schema.encoding, schema.name
        ));
    }
    if let Some(id) = channel.metadata.get(SSL_LOG_TYPE_KEY) {
        return id
            .parse::<i32>()
            .map_err(|_| format!("channel metadata {SSL_LOG_TYPE_KEY}={id:?} is not a type id"));
    }
    Err(format!(
        "schema-less channel with message encoding {:?} is not supported",
        channel.message_encoding
    ))
}

/// Chooses the channels to read and returns the warnings about the choice.
///
/// Vision, legacy vision and referee: the channel with the most messages (the first on a tie),
/// unless `--topic` names channels of that schema. Tracker and raw channels: all of them, since
/// every tracker packet names its source and raw records keep their own type; `--topic` narrows
/// them too.
fn choose(
    channels: &BTreeMap<u16, ChannelDecl>,
    schemas: &HashMap<u16, SchemaDecl>,
    counts: &BTreeMap<u16, u64>,
    topics: &[String],
) -> (HashMap<u16, Use>, Vec<(WarningKind, String)>) {
    let mut uses = HashMap::new();
    let mut warnings = Vec::new();
    let mut by_type: BTreeMap<(bool, i32), Vec<u16>> = BTreeMap::new();
    for (&id, channel) in channels {
        let schema = schemas.get(&channel.schema_id);
        match classify(channel, schema) {
            Ok(type_id) => by_type
                .entry((schema.is_none(), type_id))
                .or_default()
                .push(id),
            Err(reason) => {
                uses.insert(id, Use::Unsupported(reason));
            }
        }
    }
    for ((raw, type_id), ids) in by_type {
        let named: Vec<u16> = ids
            .iter()
            .copied()
            .filter(|id| topics.contains(&channels[id].topic))
            .collect();
        let take_all = raw || type_id == type_id::TRACKER;
        let chosen: Vec<u16> = if !named.is_empty() {
            named
        } else if take_all || ids.len() == 1 {
            ids.clone()
        } else {
            let count = |id: &u16| counts.get(id).copied().unwrap_or(0);
            let best =
                ids.iter().copied().fold(
                    ids[0],
                    |best, id| if count(&id) > count(&best) { id } else { best },
                );
            let others: Vec<String> = ids
                .iter()
                .filter(|&&id| id != best)
                .map(|id| format!("{} ({} messages)", channels[id].topic, count(id)))
                .collect();
            warnings.push((
                WarningKind::Assumption,
                format!(
                    "{} channels carry {}: reading {} ({} messages), skipping {}; choose with --topic",
                    ids.len(),
                    super::message::MessageKind::from_type_id(type_id)
                        .schema_name()
                        .unwrap_or("the same type"),
                    channels[&best].topic,
                    count(&best),
                    others.join(", ")
                ),
            ));
            vec![best]
        };
        for id in ids {
            let chosen = chosen.contains(&id);
            uses.insert(
                id,
                if chosen {
                    Use::Ssl(type_id)
                } else {
                    Use::NotChosen
                },
            );
        }
    }
    let known: BTreeSet<&str> = channels.values().map(|c| c.topic.as_str()).collect();
    for topic in topics {
        if !known.contains(topic.as_str()) {
            warnings.push((
                WarningKind::Assumption,
                format!(
                    "--topic {topic}: the file has no such channel (it has {})",
                    known.iter().copied().collect::<Vec<_>>().join(", ")
                ),
            ));
        }
    }
    (uses, warnings)
}

/// Facts about an MCAP file known once it is opened.
pub struct McapFacts {
    /// Whether the chunks are compressed.
    pub compressed: bool,
    /// Whether the file has a readable summary with chunk indexes.
    pub indexed: bool,
}

/// The MCAP backend of a [`RecordStream`]: SSL records of the chosen channels.
pub struct McapRecords {
    scanner: Scanner,
    uses: HashMap<u16, Use>,
    counts: BTreeMap<u16, u64>,
    topics: Vec<String>,
    /// Messages on channel ids the file never declares.
    orphans: u64,
    /// Channels whose schema data was checked.
    schemas_checked: BTreeSet<u16>,
    finished: bool,
}

impl McapRecords {
    /// Opens MCAP data: reads the summary (or scans the file once when it has none, to learn
    /// every channel and its message count) and chooses the channels to read.
    pub fn open(
        data: McapBytes,
        options: &OpenOptions,
        diagnostics: &mut Diagnostics,
    ) -> Result<(Self, McapFacts), LogError> {
        let data = Arc::new(data);
        let head = &data[..data.len().min(MAGIC.len())];
        if head != MAGIC && !MAGIC.starts_with(head) {
            let mut found = [0u8; 8];
            found[..head.len()].copy_from_slice(head);
            return Err(LogError::McapBadMagic { found });
        }
        // A file that does not end with the magic has no footer, hence no summary.
        let sane = data.ends_with(MAGIC) && mcap_scan::summary_is_sane(&data);
        if data.ends_with(MAGIC) && !sane {
            diagnostics.warn(
                WarningKind::Assumption,
                None,
                "the summary section is corrupt; scanning the file".to_owned(),
            );
        }
        let summary = match sane.then(|| mcap::Summary::read(&data)) {
            None => None,
            Some(Ok(summary)) => summary,
            Some(Err(error)) => {
                diagnostics.warn(
                    WarningKind::Assumption,
                    None,
                    format!("the summary section is unreadable ({error}); scanning the file"),
                );
                None
            }
        };
        let mut channels = BTreeMap::new();
        let mut schemas = HashMap::new();
        let mut counts = BTreeMap::new();
        let mut facts = McapFacts {
            compressed: false,
            indexed: false,
        };
        // The summary serves when it has statistics and lists the channels (or there are no
        // messages at all).
        let from_summary = summary.as_ref().filter(|s| {
            s.stats
                .as_ref()
                .is_some_and(|stats| !s.channels.is_empty() || stats.message_count == 0)
        });
        if let Some(summary) = from_summary {
            for (&id, channel) in &summary.channels {
                if let Some(schema) = &channel.schema {
                    schemas.entry(schema.id).or_insert_with(|| SchemaDecl {
                        name: schema.name.clone(),
                        encoding: schema.encoding.clone(),
                        data: schema.data.to_vec(),
                    });
                }
                channels.insert(
                    id,
                    ChannelDecl {
                        topic: channel.topic.clone(),
                        message_encoding: channel.message_encoding.clone(),
                        schema_id: channel.schema.as_ref().map_or(0, |s| s.id),
                        metadata: channel.metadata.clone(),
                    },
                );
            }
            if let Some(stats) = &summary.stats {
                counts = stats.channel_message_counts.clone();
            }
            facts.indexed = !summary.chunk_indexes.is_empty();
            facts.compressed = summary
                .chunk_indexes
                .iter()
                .any(|index| !index.compression.is_empty());
        } else {
            // No usable summary: learn the channels and their counts by one pass over the file.
            let mut scanner = Scanner::new(data.clone());
            while let Some(item) = scanner.next(&|_| false) {
                if let Ok(message) = item {
                    *counts.entry(message.channel_id).or_insert(0) += 1;
                }
            }
            channels = scanner.channels;
            schemas = scanner.schemas;
            facts.compressed = scanner.compression.is_some_and(|c| !c.is_empty());
        }
        let (uses, warnings) = choose(&channels, &schemas, &counts, &options.topics);
        for (kind, text) in warnings {
            diagnostics.warn(kind, None, text);
        }
        let mut scanner = Scanner::new(data);
        scanner.channels = channels;
        scanner.schemas = schemas;
        let records = McapRecords {
            scanner,
            uses,
            counts: BTreeMap::new(),
            topics: options.topics.clone(),
            orphans: 0,
            schemas_checked: BTreeSet::new(),
            finished: false,
        };
        Ok((records, facts))
    }

    /// Bytes of the file passed so far.
    pub fn position(&self) -> u64 {
        self.scanner.offset as u64
    }

    /// How a channel is used, deciding for channels the summary did not list.
    fn use_of(&mut self, channel_id: u16, diagnostics: &mut Diagnostics) -> Option<Use> {
        if let Some(found) = self.uses.get(&channel_id) {
            return Some(found.clone());
        }
        let channel = self.scanner.channels.get(&channel_id)?;
        let schema = self.scanner.schemas.get(&channel.schema_id);
        let decided = match classify(channel, schema) {
            Err(reason) => Use::Unsupported(reason),
            Ok(type_id) => {
                let same_type_taken = self.uses.iter().any(|(id, u)| {
                    *u == Use::Ssl(type_id) && self.scanner.channels.contains_key(id)
                });
                let named = self.topics.contains(&channel.topic);
                let take_all = schema.is_none() || type_id == type_id::TRACKER;
                if named || take_all || !same_type_taken {
                    Use::Ssl(type_id)
                } else {
                    diagnostics.warn(
                        WarningKind::Assumption,
                        None,
                        format!(
                            "channel {} appears after the summary and duplicates a channel \
                             already read; skipped (choose with --topic)",
                            channel.topic
                        ),
                    );
                    Use::NotChosen
                }
            }
        };
        self.uses.insert(channel_id, decided.clone());
        Some(decided)
    }

    /// Checks once per channel that the schema data is a descriptor set defining the message.
    fn check_schema(&mut self, channel_id: u16, diagnostics: &mut Diagnostics) {
        if !self.schemas_checked.insert(channel_id) {
            return;
        }
        let Some(channel) = self.scanner.channels.get(&channel_id) else {
            return;
        };
        let Some(schema) = self.scanner.schemas.get(&channel.schema_id) else {
            return;
        };
        let problem = match DescriptorPool::decode(schema.data.as_slice()) {
            Err(error) => Some(format!("is not a FileDescriptorSet ({error})")),
            Ok(pool) if pool.get_message_by_name(&schema.name).is_none() => {
                Some(format!("does not define {}", schema.name))
            }
            Ok(_) => None,
        };
        if let Some(problem) = problem {
            diagnostics.warn(
                WarningKind::Assumption,
                None,
                format!(
                    "channel {}: the schema data of {} {problem}; decoding with the built-in {} schema",
                    channel.topic, schema.name, schema.name
                ),
            );
        }
    }

    /// The next SSL record of the chosen channels; `None` at the end (problems are in
    /// `diagnostics`).
    pub fn next_record(&mut self, diagnostics: &mut Diagnostics) -> Option<RawRecord> {
        loop {
            if self.finished {
                return None;
            }
            let uses = &self.uses;
            let want = |id: u16| matches!(uses.get(&id), Some(Use::Ssl(_)) | None);
            let Some(item) = self.scanner.next(&want) else {
                self.finish(diagnostics);
                return None;
            };
            match item {
                Ok(message) => {
                    let Some(payload) = message.payload else {
                        // A channel known not to be read.
                        *self.counts.entry(message.channel_id).or_insert(0) += 1;
                        continue;
                    };
                    let Some(found) = self.use_of(message.channel_id, diagnostics) else {
                        self.orphans += 1;
                        continue;
                    };
                    *self.counts.entry(message.channel_id).or_insert(0) += 1;
                    let Use::Ssl(type_id) = found else {
                        continue;
                    };
                    if self
                        .scanner
                        .channels
                        .get(&message.channel_id)
                        .is_some_and(|c| c.schema_id != 0)
                    {
                        self.check_schema(message.channel_id, diagnostics);
                    }
                    return Some(RawRecord {
                        position: message.position,
                        receive_ns: i64::try_from(message.log_time).unwrap_or(i64::MAX),
                        type_id,
                        payload,
                    });
                }
                Err(Problem::Fatal(error)) => {
                    diagnostics.ended_by(&error);
                    self.finish(diagnostics);
                    return None;
                }
                Err(Problem::Chunk { pos, detail }) => {
                    diagnostics.corrupt_chunks += 1;
                    diagnostics.warn(
                        WarningKind::UndecodablePayload,
                        Some(pos),
                        format!(
                            "corrupt chunk ({detail}): its messages from message #{} on are lost; \
                             reading goes on with the next chunk",
                            pos.message
                        ),
                    );
                }
                Err(Problem::Record { pos, detail }) => {
                    diagnostics.skipped_messages += 1;
                    diagnostics.warn(WarningKind::UndecodablePayload, Some(pos), detail);
                }
            }
        }
    }

    /// Reports the skipped channels once the file is read.
    fn finish(&mut self, diagnostics: &mut Diagnostics) {
        if self.finished {
            return;
        }
        self.finished = true;
        for (id, channel) in &self.scanner.channels {
            if let Some(Use::Unsupported(reason)) = self.uses.get(id) {
                let count = self.counts.get(id).copied().unwrap_or(0);
                diagnostics.warn(
                    WarningKind::Unsupported,
                    None,
                    format!(
                        "channel {}: {count} messages skipped: {reason}",
                        channel.topic
                    ),
                );
            }
        }
        if self.orphans > 0 {
            diagnostics.skipped_messages += self.orphans;
            diagnostics.warn(
                WarningKind::UndecodablePayload,
                None,
                format!(
                    "{} messages refer to channels the file never declares; skipped",
                    self.orphans
                ),
            );
        }
    }

    /// Every channel with its message count so far, in channel-id order.
    pub fn channels(&self) -> Vec<ChannelSummary> {
        self.scanner
            .channels
            .iter()
            .map(|(id, channel)| {
                let schema = self.scanner.schemas.get(&channel.schema_id);
                ChannelSummary {
                    topic: channel.topic.clone(),
                    schema: schema.map(|s| s.name.clone()).unwrap_or_default(),
                    schema_encoding: schema.map(|s| s.encoding.clone()).unwrap_or_default(),
                    encoding: channel.message_encoding.clone(),
                    messages: self.counts.get(id).copied().unwrap_or(0),
                    used: matches!(self.uses.get(id), Some(Use::Ssl(_))),
                }
            })
            .collect()
    }
}
