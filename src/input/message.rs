//! Decoded SSL log messages: one [`Message`] enum for every input format.
//!
//! Both the SSL-log reader and the MCAP reader produce [`RawRecord`]s (type id + payload);
//! [`decode`] turns them into messages (vision and tracker payloads through `fast_decode`, the
//! rest and anything unusual through prost). Types 0–6 decode into their variants; any other id is
//! kept as [`Message::Other`] with its number and bytes, ignored by analyses and counted.

use prost::Message as _;

use super::fast_decode;
use super::log_format::{parse_index_payload, type_id};
use super::log_reader::{RawRecord, RecordHeaderAt};
use crate::error::Position;
use crate::proto::{self, robo_cup2014_legacy};

/// The kind of a message, by its type id.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum MessageKind {
    Blank,
    Unknown,
    Vision2010,
    Referee,
    Vision2014,
    Tracker,
    Index,
    /// An id outside 0–6 (e.g. TIGERs' 1002/1003).
    Other(i32),
}

impl MessageKind {
    pub fn from_type_id(id: i32) -> Self {
        match id {
            type_id::BLANK => MessageKind::Blank,
            type_id::UNKNOWN => MessageKind::Unknown,
            type_id::VISION_2010 => MessageKind::Vision2010,
            type_id::REFEREE => MessageKind::Referee,
            type_id::VISION_2014 => MessageKind::Vision2014,
            type_id::TRACKER => MessageKind::Tracker,
            type_id::INDEX => MessageKind::Index,
            other => MessageKind::Other(other),
        }
    }

    pub fn type_id(self) -> i32 {
        match self {
            MessageKind::Blank => type_id::BLANK,
            MessageKind::Unknown => type_id::UNKNOWN,
            MessageKind::Vision2010 => type_id::VISION_2010,
            MessageKind::Referee => type_id::REFEREE,
            MessageKind::Vision2014 => type_id::VISION_2014,
            MessageKind::Tracker => type_id::TRACKER,
            MessageKind::Index => type_id::INDEX,
            MessageKind::Other(id) => id,
        }
    }

    /// The name used in `info` and `dump` output.
    pub fn name(self) -> &'static str {
        match self {
            MessageKind::Blank => "blank",
            MessageKind::Unknown => "unknown",
            MessageKind::Vision2010 => "vision_2010",
            MessageKind::Referee => "referee",
            MessageKind::Vision2014 => "vision_2014",
            MessageKind::Tracker => "tracker",
            MessageKind::Index => "index",
            MessageKind::Other(_) => "other",
        }
    }

    /// The protobuf message name of the payload, for kinds that carry one.
    pub fn schema_name(self) -> Option<&'static str> {
        match self {
            MessageKind::Vision2010 => Some("RoboCup2014Legacy.Wrapper.SSL_WrapperPacket"),
            MessageKind::Referee => Some("Referee"),
            MessageKind::Vision2014 => Some("SSL_WrapperPacket"),
            MessageKind::Tracker => Some("TrackerWrapperPacket"),
            _ => None,
        }
    }
}

/// A decoded message.
#[derive(Clone, Debug, PartialEq)]
pub enum Message {
    Blank,
    /// Type 1: payload of unknown type, kept as bytes.
    Unknown(Vec<u8>),
    /// Type 2: vision with the legacy geometry layout.
    Vision2010(Box<robo_cup2014_legacy::wrapper::SslWrapperPacket>),
    Referee(Box<proto::Referee>),
    Vision2014(Box<proto::SslWrapperPacket>),
    Tracker(Box<proto::TrackerWrapperPacket>),
    /// Type 6: offsets of every earlier record.
    Index(Vec<u64>),
    /// Ids outside 0–6, kept with their number and bytes.
    Other {
        type_id: i32,
        payload: Vec<u8>,
    },
}

impl Message {
    pub fn kind(&self) -> MessageKind {
        match self {
            Message::Blank => MessageKind::Blank,
            Message::Unknown(_) => MessageKind::Unknown,
            Message::Vision2010(_) => MessageKind::Vision2010,
            Message::Referee(_) => MessageKind::Referee,
            Message::Vision2014(_) => MessageKind::Vision2014,
            Message::Tracker(_) => MessageKind::Tracker,
            Message::Index(_) => MessageKind::Index,
            Message::Other { type_id, .. } => MessageKind::Other(*type_id),
        }
    }
}

/// A decoded message with its receive time and position.
#[derive(Clone, Debug, PartialEq)]
pub struct LogMessage {
    pub position: Position,
    /// Receive time, ns since the Unix epoch.
    pub receive_ns: i64,
    pub message: Message,
}

/// Why a payload did not decode.
#[derive(Debug, thiserror::Error)]
#[error("{position}: cannot decode the {size}-byte {kind} payload: {reason}", kind = .kind.name())]
pub struct DecodeError {
    pub position: Position,
    pub kind: MessageKind,
    pub size: usize,
    pub reason: String,
}

/// Decodes one record's payload.
pub fn decode(record: RawRecord) -> Result<LogMessage, DecodeError> {
    let header = RecordHeaderAt {
        position: record.position,
        receive_ns: record.receive_ns,
        type_id: record.type_id,
    };
    decode_payload(header, &record.payload)
}

/// Decodes a payload read into a reused buffer (see [`super::RecordStream::next_record_into`]);
/// only the kinds kept as bytes copy it.
pub fn decode_payload(header: RecordHeaderAt, payload: &[u8]) -> Result<LogMessage, DecodeError> {
    let RecordHeaderAt {
        position,
        receive_ns,
        type_id,
    } = header;
    let kind = MessageKind::from_type_id(type_id);
    let fail = |reason: String, size: usize| DecodeError {
        position,
        kind,
        size,
        reason,
    };
    let size = payload.len();
    let message = match kind {
        MessageKind::Blank => Message::Blank,
        MessageKind::Unknown => Message::Unknown(payload.to_vec()),
        MessageKind::Vision2010 => Message::Vision2010(
            fast_or_prost(fast_decode::legacy_vision, payload)
                .map_err(|e| fail(e.to_string(), size))?,
        ),
        MessageKind::Referee => Message::Referee(Box::new(
            proto::Referee::decode(payload).map_err(|e| fail(e.to_string(), size))?,
        )),
        MessageKind::Vision2014 => Message::Vision2014(
            fast_or_prost(fast_decode::vision, payload).map_err(|e| fail(e.to_string(), size))?,
        ),
        MessageKind::Tracker => Message::Tracker(
            fast_or_prost(fast_decode::tracker, payload).map_err(|e| fail(e.to_string(), size))?,
        ),
        MessageKind::Index => Message::Index(
            parse_index_payload(payload)
                .ok_or_else(|| fail("not a valid index layout".into(), size))?,
        ),
        MessageKind::Other(type_id) => Message::Other {
            type_id,
            payload: payload.to_vec(),
        },
    };
    Ok(LogMessage {
        position,
        receive_ns,
        message,
    })
}

/// The hand-written decoder's message, or prost's (and prost's error) where it declines.
fn fast_or_prost<T: prost::Message + Default>(
    fast: fn(&[u8]) -> Option<Box<T>>,
    payload: &[u8],
) -> Result<Box<T>, prost::DecodeError> {
    match fast(payload) {
        Some(message) => Ok(message),
        None => T::decode(payload).map(Box::new),
    }
}
