//! Writing SSL log records as an MCAP recording that Foxglove and the `mcap` tools can open.
//!
//! Protobuf types get protobuf channels: `/vision` (type 4, `SSL_WrapperPacket`),
//! `/vision_legacy` (type 2), `/referee` (type 3) and `/tracker/<source>` (type 5, one channel
//! per tracker source, named after its `source_name`, or its uuid when it has none). Each
//! channel's schema data is a `FileDescriptorSet` with the file that defines the message and all
//! its transitive dependencies, built from our own protos ([`crate::proto::DESCRIPTOR_SET`]).
//! Other types (blank, unknown, ids ≥ 7) go to schema-less raw channels `/ssl_log/type_<id>`
//! with message encoding `application/octet-stream` and channel metadata `ssl_log_type=<id>`,
//! which the MCAP reader maps back, so an SSL log survives log → MCAP → log byte for byte. The
//! index (type 6) is not copied: the log writer regenerates it. `log_time` and `publish_time`
//! are the receive time; chunks are zstd-compressed, with a summary, statistics and indexes.
//! Messages of our other schemas (what `live` sends to a simulator, the executor's decisions)
//! go on topics the caller names ([`McapWriter::write_protobuf`]).

use std::collections::{BTreeMap, HashMap};
use std::io::{Seek, Write};

use prost::Message as _;
use prost_reflect::{DescriptorPool, FileDescriptor};

use super::log_format::type_id;
use super::mcap_reader::SSL_LOG_TYPE_KEY;
use super::message::MessageKind;
use crate::proto::{DESCRIPTOR_SET, TrackerWrapperPacket};

/// Message encoding of the raw channels.
pub const RAW_ENCODING: &str = "application/octet-stream";

/// Why writing an MCAP failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum McapWriteError {
    #[error("writing the MCAP failed: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("receive time {receive_ns} ns is before 1970; MCAP log times are unsigned")]
    NegativeTime { receive_ns: i64 },
    #[error("the built-in schemas do not define {0}")]
    MissingSchema(&'static str),
    #[error("the built-in descriptor set does not decode: {0}")]
    DescriptorSet(#[from] prost_reflect::DescriptorError),
}

/// Options of an [`McapWriter`].
#[derive(Clone, Debug)]
pub struct McapWriteOptions {
    /// The file the records come from, stored in a `source` metadata record.
    pub source: Option<String>,
    /// Chunk compression (default zstd; `None` writes uncompressed chunks).
    pub compression: Option<mcap::Compression>,
    /// Uncompressed bytes per chunk (`None`: the `mcap` crate's default).
    pub chunk_size: Option<u64>,
    /// Write messages into chunks (default); without, they sit at the top level.
    pub use_chunks: bool,
}

impl Default for McapWriteOptions {
    fn default() -> Self {
        McapWriteOptions {
            source: None,
            compression: Some(mcap::Compression::Zstd),
            chunk_size: None,
            use_chunks: true,
        }
    }
}

/// What one channel is keyed by.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum ChannelKey {
    /// A protobuf type; for the tracker, its source (name, uuid).
    Protobuf(i32, Option<(String, String)>),
    Raw(i32),
    /// A protobuf message of our own schemas on a topic the caller names.
    Named(String, &'static str),
    /// JSON messages on a topic the caller names, with a JSON Schema (name, schema text).
    Json(String, &'static str, &'static str),
}

/// A channel and the sequence number of its next message.
struct ChannelState {
    id: u16,
    sequence: u32,
}

/// Writes SSL log records to an MCAP file.
pub struct McapWriter<W: Write + Seek> {
    writer: mcap::Writer<W>,
    pool: DescriptorPool,
    schemas: HashMap<&'static str, u16>,
    channels: HashMap<ChannelKey, ChannelState>,
    /// Tracker topics in use, with the source they belong to.
    tracker_topics: HashMap<String, (String, String)>,
    skipped_index: u64,
}

/// `[A-Za-z0-9_-]` of a name, other characters as `_`.
fn sanitize(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A `FileDescriptorSet` with the file of `message` and all its transitive dependencies,
/// dependencies first, each file once.
pub fn schema_descriptor_set(pool: &DescriptorPool, message: &str) -> Option<Vec<u8>> {
    fn visit(
        file: FileDescriptor,
        seen: &mut Vec<String>,
        out: &mut Vec<prost_types::FileDescriptorProto>,
    ) {
        if seen.iter().any(|name| name == file.name()) {
            return;
        }
        seen.push(file.name().to_owned());
        for dependency in file.dependencies() {
            visit(dependency, seen, out);
        }
        out.push(file.file_descriptor_proto().clone());
    }
    let descriptor = pool.get_message_by_name(message)?;
    let mut files = Vec::new();
    visit(descriptor.parent_file(), &mut Vec::new(), &mut files);
    Some(prost_types::FileDescriptorSet { file: files }.encode_to_vec())
}

impl<W: Write + Seek> McapWriter<W> {
    /// Starts an MCAP file: header, and the `source` metadata when given.
    pub fn new(inner: W, options: &McapWriteOptions) -> Result<Self, McapWriteError> {
        let pool = DescriptorPool::decode(DESCRIPTOR_SET)?;
        let mut write_options = mcap::WriteOptions::new()
            .compression(options.compression)
            .use_chunks(options.use_chunks);
        if options.chunk_size.is_some() {
            write_options = write_options.chunk_size(options.chunk_size);
        }
        let mut writer = write_options
            .library(format!(
                "ssl-skills/{} (mcap-rust/{})",
                env!("CARGO_PKG_VERSION"),
                mcap::VERSION
            ))
            .create(inner)?;
        if let Some(source) = &options.source {
            let metadata = BTreeMap::from([
                ("file".to_owned(), source.clone()),
                ("format".to_owned(), "ssl-log".to_owned()),
                (
                    "converter".to_owned(),
                    format!("ssl-skills {}", env!("CARGO_PKG_VERSION")),
                ),
            ]);
            writer.write_metadata(&mcap::records::Metadata {
                name: "source".to_owned(),
                metadata,
            })?;
        }
        Ok(McapWriter {
            writer,
            pool,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            tracker_topics: HashMap::new(),
            skipped_index: 0,
        })
    }

    /// Index records (type 6) left out so far.
    pub fn skipped_index_records(&self) -> u64 {
        self.skipped_index
    }

    fn schema_id(&mut self, name: &'static str) -> Result<u16, McapWriteError> {
        if let Some(&id) = self.schemas.get(name) {
            return Ok(id);
        }
        let data =
            schema_descriptor_set(&self.pool, name).ok_or(McapWriteError::MissingSchema(name))?;
        let id = self.writer.add_schema(name, "protobuf", &data)?;
        self.schemas.insert(name, id);
        Ok(id)
    }

    /// The topic of a tracker source, unique per (name, uuid).
    fn tracker_topic(&mut self, source: &(String, String)) -> String {
        let (name, uuid) = source;
        let base = match (sanitize(name), sanitize(uuid)) {
            (name, _) if !name.is_empty() => format!("/tracker/{name}"),
            (_, uuid) if !uuid.is_empty() => format!("/tracker/{uuid}"),
            _ => "/tracker".to_owned(),
        };
        let mut topic = base.clone();
        let mut n = 1;
        while self
            .tracker_topics
            .get(&topic)
            .is_some_and(|owner| owner != source)
        {
            n += 1;
            topic = format!("{base}_{n}");
        }
        self.tracker_topics.insert(topic.clone(), source.clone());
        topic
    }

    fn channel_key(type_id: i32, payload: &[u8]) -> ChannelKey {
        match MessageKind::from_type_id(type_id).schema_name() {
            None => ChannelKey::Raw(type_id),
            Some(_) if type_id == type_id::TRACKER => {
                // An undecodable tracker payload still goes to a tracker channel, sourceless.
                let source = TrackerWrapperPacket::decode(payload)
                    .ok()
                    .map(|p| (p.source_name().to_owned(), p.uuid().to_owned()));
                ChannelKey::Protobuf(type_id, source)
            }
            Some(_) => ChannelKey::Protobuf(type_id, None),
        }
    }

    fn channel(&mut self, key: ChannelKey) -> Result<&mut ChannelState, McapWriteError> {
        if !self.channels.contains_key(&key) {
            let mut metadata = BTreeMap::new();
            let id = match &key {
                ChannelKey::Raw(id) => {
                    metadata.insert(SSL_LOG_TYPE_KEY.to_owned(), id.to_string());
                    self.writer.add_channel(
                        0,
                        &format!("/ssl_log/type_{id}"),
                        RAW_ENCODING,
                        &metadata,
                    )?
                }
                ChannelKey::Named(topic, schema) => {
                    let schema_id = self.schema_id(schema)?;
                    self.writer
                        .add_channel(schema_id, topic, "protobuf", &metadata)?
                }
                ChannelKey::Json(topic, name, schema) => {
                    let schema_id = match self.schemas.get(name) {
                        Some(&id) => id,
                        None => {
                            let id =
                                self.writer
                                    .add_schema(name, "jsonschema", schema.as_bytes())?;
                            self.schemas.insert(name, id);
                            id
                        }
                    };
                    self.writer
                        .add_channel(schema_id, topic, "json", &metadata)?
                }
                ChannelKey::Protobuf(id, source) => {
                    let kind = MessageKind::from_type_id(*id);
                    let schema = kind
                        .schema_name()
                        .ok_or(McapWriteError::MissingSchema("a protobuf type"))?;
                    let topic = match (*id, source) {
                        (type_id::VISION_2014, _) => "/vision".to_owned(),
                        (type_id::VISION_2010, _) => "/vision_legacy".to_owned(),
                        (type_id::REFEREE, _) => "/referee".to_owned(),
                        (_, Some(source)) => self.tracker_topic(source),
                        (_, None) => "/tracker".to_owned(),
                    };
                    metadata.insert(SSL_LOG_TYPE_KEY.to_owned(), id.to_string());
                    let schema_id = self.schema_id(schema)?;
                    self.writer
                        .add_channel(schema_id, &topic, "protobuf", &metadata)?
                }
            };
            self.channels
                .insert(key.clone(), ChannelState { id, sequence: 1 });
        }
        self.channels
            .get_mut(&key)
            .ok_or(McapWriteError::MissingSchema("a channel"))
    }

    /// Writes one record (index records are skipped and counted).
    pub fn write_record(
        &mut self,
        receive_ns: i64,
        type_id: i32,
        payload: &[u8],
    ) -> Result<(), McapWriteError> {
        if type_id == type_id::INDEX {
            self.skipped_index += 1;
            return Ok(());
        }
        let key = Self::channel_key(type_id, payload);
        self.write_on(key, receive_ns, payload)
    }

    /// Writes a protobuf message that is not an SSL log record (a simulation-protocol message,
    /// an executor decision) on `topic`, with `schema`, any message of [`DESCRIPTOR_SET`].
    /// Readers of SSL data list such channels and skip them.
    pub fn write_protobuf(
        &mut self,
        topic: &str,
        schema: &'static str,
        log_time_ns: i64,
        payload: &[u8],
    ) -> Result<(), McapWriteError> {
        self.write_on(
            ChannelKey::Named(topic.to_owned(), schema),
            log_time_ns,
            payload,
        )
    }

    /// Writes one JSON message on `topic`, whose schema is the JSON Schema `schema` named
    /// `name` (Foxglove decodes `json` channels with a `jsonschema` schema).
    pub fn write_json(
        &mut self,
        topic: &str,
        name: &'static str,
        schema: &'static str,
        log_time_ns: i64,
        payload: &[u8],
    ) -> Result<(), McapWriteError> {
        self.write_on(
            ChannelKey::Json(topic.to_owned(), name, schema),
            log_time_ns,
            payload,
        )
    }

    fn write_on(
        &mut self,
        key: ChannelKey,
        receive_ns: i64,
        payload: &[u8],
    ) -> Result<(), McapWriteError> {
        let log_time =
            u64::try_from(receive_ns).map_err(|_| McapWriteError::NegativeTime { receive_ns })?;
        let channel = self.channel(key)?;
        let header = mcap::records::MessageHeader {
            channel_id: channel.id,
            sequence: channel.sequence,
            log_time,
            publish_time: log_time,
        };
        channel.sequence = channel.sequence.wrapping_add(1);
        self.writer.write_to_known_channel(&header, payload)?;
        Ok(())
    }

    /// Ends the current chunk and flushes, so a reader gets every message so far even if the
    /// file is never finished (a recording killed mid-session).
    pub fn flush(&mut self) -> Result<(), McapWriteError> {
        self.writer.flush()?;
        Ok(())
    }

    /// Writes the summary and returns the inner writer.
    pub fn finish(mut self) -> Result<W, McapWriteError> {
        self.writer.finish()?;
        Ok(self.writer.into_inner())
    }
}
