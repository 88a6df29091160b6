//! Fuzz target: arbitrary payloads for the vision (types 2 and 4) and tracker (type 5) records.
//! `decode` takes these through a hand-written fast path; whatever it returns must be exactly
//! what prost gives for the same bytes, message or error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use prost::Message as _;
use ssl_skills::error::Position;
use ssl_skills::input::{Message, RawRecord, message::decode};
use ssl_skills::proto::{SslWrapperPacket, TrackerWrapperPacket, robo_cup2014_legacy};

fuzz_target!(|data: &[u8]| {
    let Some((&selector, payload)) = data.split_first() else {
        return;
    };
    let type_id = [2, 4, 5][usize::from(selector % 3)];
    let record = RawRecord {
        position: Position::default(),
        receive_ns: 0,
        type_id,
        payload: payload.to_vec(),
    };
    let ours = decode(record).ok().map(|m| match m.message {
        Message::Vision2010(p) => p.encode_to_vec(),
        Message::Vision2014(p) => p.encode_to_vec(),
        Message::Tracker(p) => p.encode_to_vec(),
        other => panic!("type {type_id} decoded as {:?}", other.kind()),
    });
    let prost = match type_id {
        2 => robo_cup2014_legacy::wrapper::SslWrapperPacket::decode(payload)
            .ok()
            .map(|p| p.encode_to_vec()),
        4 => SslWrapperPacket::decode(payload).ok().map(|p| p.encode_to_vec()),
        _ => TrackerWrapperPacket::decode(payload).ok().map(|p| p.encode_to_vec()),
    };
    assert_eq!(ours, prost);
});
