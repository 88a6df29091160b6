//! Fuzz target: arbitrary bytes through the SSL-log reader and message decoder, plain and as a
//! gzip stream. Nothing may panic, and the framing must stay consistent: every delivered record
//! starts where the previous one ended.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ssl_skills::input::{LogReader, message::decode};

fuzz_target!(|data: &[u8]| {
    if let Ok(reader) = LogReader::new(data, false) {
        let mut next_byte = 16u64;
        for record in reader {
            let Ok(record) = record else { break };
            assert_eq!(record.position.byte, next_byte);
            next_byte += 16 + record.payload.len() as u64;
            let _ = decode(record);
        }
    }
    let gzip = flate2::read::MultiGzDecoder::new(data);
    if let Ok(reader) = LogReader::new(gzip, true) {
        for record in reader.take(10_000) {
            let Ok(record) = record else { break };
            let _ = decode(record);
        }
    }
});
