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
//! MCAP from an SSL log. ROS 2 channels (CDR messages, `ros2msg`/`ros2idl` schemas) of the types
//! [`super::ros2`] maps are converted to SSL records; channels of other schemas or encodings are
//! listed and skipped with a count.
//!
//! Reading is robust by construction: the top-level framing is parsed here on the whole file
//! (read into memory once, never memory-mapped), so a length is only ever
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
use super::ros2::{RosChannel, RosType, SchemaEncoding};
use super::source::{OpenOptions, RecordStream};
use super::summary::ChannelSummary;
use crate::error::{Diagnostics, LogError, WarningKind};

/// The MCAP magic, at the start and the end of a file.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
/// Channel metadata key that names the SSL log type of a raw (schema-less) channel.
pub const SSL_LOG_TYPE_KEY: &str = "ssl_log_type";

/// Reads a whole MCAP file into memory.
///
/// MCAP needs random access (the summary sits at the end), and a memory map would be the cheap
/// way to get it, but a map of a file that another process truncates or rewrites while it is
/// read faults (SIGBUS) instead of failing, and mapping needs code the crate forbids. Reading
/// the file once costs one copy at disk speed; a file cut short meanwhile is then simply a
/// truncated MCAP (a warning and exit code 3), a rewritten one a corrupt one (CRC warnings).
pub fn read_file(file: &mut std::fs::File, size_hint: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read as _;
    // The size comes from the file system, not from the file's content; a file that grows
    // while it is read is read to its end all the same.
    let mut data = Vec::with_capacity(usize::try_from(size_hint).unwrap_or(0));
    file.read_to_end(&mut data)?;
    Ok(data)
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
        bytes.to_vec(),
        OpenOptions::default(),
        Diagnostics::default(),
    )
}

/// What is done with a channel's messages.
#[derive(Clone, Debug)]
enum Use {
    /// Delivered as records of this SSL log type.
    Ssl(i32),
    /// ROS 2 messages converted to SSL records of [`RosType::ssl_type`].
    Ros(Arc<RosChannel>),
    /// A channel that should be read but cannot: its messages are lost (counted as skipped).
    Undecodable(String),
    /// An SSL channel not chosen (another channel of its schema is read).
    NotChosen,
    /// A channel this build cannot read, with the reason.
    Unsupported(String),
}

/// Where a channel's messages go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Route {
    /// Payloads that are SSL messages of this type already.
    Ssl(i32),
    /// ROS 2 messages of a type that maps onto SSL messages.
    Ros(RosType),
}

impl Route {
    fn type_id(self) -> i32 {
        match self {
            Route::Ssl(id) => id,
            Route::Ros(kind) => kind.ssl_type(),
        }
    }
}

/// How a channel maps onto SSL types, ignoring the choice among channels.
fn classify(channel: &ChannelDecl, schema: Option<&SchemaDecl>) -> Result<Route, String> {
    if let Some(schema) = schema {
        if channel.message_encoding == "protobuf" && schema.encoding == "protobuf" {
            return type_for_schema(&schema.name)
                .map(Route::Ssl)
                .ok_or_else(|| format!("protobuf schema {} is not an SSL message", schema.name));
        }
        if channel.message_encoding == "cdr" || schema.encoding.starts_with("ros2") {
            let known = RosType::from_schema_name(&schema.name);
            let encoding = SchemaEncoding::from_mcap(&schema.encoding);
            return match (known, encoding, channel.message_encoding.as_str()) {
                (Some(kind), Some(_), "cdr") => Ok(Route::Ros(kind)),
                (Some(_), _, _) => Err(format!(
                    "ROS 2 type {} with {} schema and {} message encoding: only ros2msg or \
                     ros2idl schemas with cdr messages are read",
                    schema.name, schema.encoding, channel.message_encoding
                )),
                (None, _, _) => Err(format!(
                    "ROS 2 type {} has no mapping to SSL messages (see docs/mcap.md, \
                     \"ROS 2 recordings\")",
                    schema.name
                )),
            };
        }
        return Err(format!(
            "message encoding {:?} with {} schema {} is not supported",
            channel.message_encoding, schema.encoding, schema.name
        ));
    }
    if let Some(id) = channel.metadata.get(SSL_LOG_TYPE_KEY) {
        return id
            .parse::<i32>()
            .map(Route::Ssl)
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
    // Channels compete per SSL type and origin: CON-SAI's detection and geometry topics both
    // carry vision packets, and both are read.
    let mut by_type: BTreeMap<(bool, i32, Route), Vec<u16>> = BTreeMap::new();
    for (&id, channel) in channels {
        let schema = schemas.get(&channel.schema_id);
        match classify(channel, schema) {
            Ok(route) => by_type
                .entry((schema.is_none(), route.type_id(), route))
                .or_default()
                .push(id),
            Err(reason) => {
                uses.insert(id, Use::Unsupported(reason));
            }
        }
    }
    for ((raw, type_id, route), ids) in by_type {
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
            let found = if chosen.contains(&id) {
                route_use(route, schemas.get(&channels[&id].schema_id))
            } else {
                Use::NotChosen
            };
            uses.insert(id, found);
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

/// The use of a chosen channel: ROS 2 channels get their schema's decoder.
fn route_use(route: Route, schema: Option<&SchemaDecl>) -> Use {
    match (route, schema) {
        (Route::Ssl(type_id), _) => Use::Ssl(type_id),
        (Route::Ros(kind), Some(schema)) => {
            let encoding =
                SchemaEncoding::from_mcap(&schema.encoding).unwrap_or(SchemaEncoding::Msg);
            match RosChannel::new(kind, &schema.name, encoding, &schema.data) {
                Ok(channel) => Use::Ros(Arc::new(channel)),
                Err(reason) => Use::Undecodable(reason),
            }
        }
        (Route::Ros(_), None) => Use::Undecodable("the channel has no schema".to_owned()),
    }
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
        data: Vec<u8>,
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
            Ok(route) => {
                let same_route_taken = self.uses.iter().any(|(id, u)| {
                    let taken = match u {
                        Use::Ssl(type_id) => Some(Route::Ssl(*type_id)),
                        Use::Ros(channel) => Some(Route::Ros(channel.kind())),
                        _ => None,
                    };
                    taken == Some(route) && self.scanner.channels.contains_key(id)
                });
                let named = self.topics.contains(&channel.topic);
                let take_all = schema.is_none() || route.type_id() == type_id::TRACKER;
                if named || take_all || !same_route_taken {
                    route_use(route, schema)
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
            let want = |id: u16| matches!(uses.get(&id), Some(Use::Ssl(_) | Use::Ros(_)) | None);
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
                    let (type_id, payload) = match found {
                        Use::Ssl(type_id) => {
                            if self
                                .scanner
                                .channels
                                .get(&message.channel_id)
                                .is_some_and(|c| c.schema_id != 0)
                            {
                                self.check_schema(message.channel_id, diagnostics);
                            }
                            (type_id, payload)
                        }
                        Use::Ros(channel) => match channel.convert(&payload) {
                            Ok(converted) => (channel.kind().ssl_type(), converted),
                            Err(reason) => {
                                diagnostics.skipped_messages += 1;
                                let topic = &self.scanner.channels[&message.channel_id].topic;
                                diagnostics.warn(
                                    WarningKind::UndecodablePayload,
                                    Some(message.position),
                                    format!("channel {topic}: ROS 2 message skipped: {reason}"),
                                );
                                continue;
                            }
                        },
                        _ => continue,
                    };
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
            let count = self.counts.get(id).copied().unwrap_or(0);
            match self.uses.get(id) {
                Some(Use::Unsupported(reason)) => diagnostics.warn(
                    WarningKind::Unsupported,
                    None,
                    format!(
                        "channel {}: {count} messages skipped: {reason}",
                        channel.topic
                    ),
                ),
                Some(Use::Undecodable(reason)) => {
                    diagnostics.skipped_messages += count;
                    diagnostics.warn(
                        WarningKind::UndecodablePayload,
                        None,
                        format!(
                            "channel {}: {count} messages skipped: {reason}",
                            channel.topic
                        ),
                    );
                }
                _ => {}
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
                    used: matches!(self.uses.get(id), Some(Use::Ssl(_) | Use::Ros(_))),
                }
            })
            .collect()
    }
}
