//! Fuzz target for the ROS 2 path: the first byte chooses the schema text's length and encoding
//! (`ros2msg` or `ros2idl`), the rest is split into a schema and a CDR body. The schema is
//! parsed, and when it parses the body is decoded with it, and converted by each of the SSL
//! mappings. Nothing may panic, hang or allocate by an untrusted length.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ssl_skills::input::ros2::{RosChannel, RosType, SchemaEncoding};

/// Every mapping, so that each one meets arbitrary field trees.
const KINDS: [RosType; 5] = [
    RosType::AteamVision,
    RosType::AteamReferee,
    RosType::ConsaiDetection,
    RosType::ConsaiGeometry,
    RosType::ConsaiReferee,
];

fuzz_target!(|data: &[u8]| {
    let Some((&selector, rest)) = data.split_first() else {
        return;
    };
    let encoding = if selector & 0x80 == 0 {
        SchemaEncoding::Msg
    } else {
        SchemaEncoding::Idl
    };
    // The schema takes up to 16 × (selector & 0x7f) bytes; the body is the rest.
    let split = (usize::from(selector & 0x7f) * 16).min(rest.len());
    let (schema, body) = rest.split_at(split);
    let kind = KINDS[usize::from(selector) % KINDS.len()];
    if let Ok(channel) = RosChannel::new(kind, "fuzz_msgs/msg/Root", encoding, schema) {
        let _ = std::hint::black_box(channel.convert(body));
    }
});
