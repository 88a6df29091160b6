//! Fuzz target for the MCAP input path: any bytes go through the MCAP reader (framing, chunk
//! decompression, CRCs, schema and channel records, channel choice) and the protobuf decoding of
//! every record it yields. It must never panic, hang or allocate by an untrusted length.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ssl_skills::input::MessageStream;
use ssl_skills::input::mcap_reader::{MAGIC, records_from_bytes};

fuzz_target!(|data: &[u8]| {
    // Most inputs lack the magic; prepend it to half of them so the fuzzer reaches the records.
    let owned;
    let bytes = if data.first().is_some_and(|b| b & 1 == 1) {
        owned = [MAGIC.as_slice(), &data[1..]].concat();
        owned.as_slice()
    } else {
        data
    };
    if let Ok(records) = records_from_bytes(bytes) {
        let mut messages = MessageStream::new(records);
        for message in messages.by_ref() {
            std::hint::black_box(message);
        }
        let records = messages.into_records();
        std::hint::black_box((records.channels(), records.diagnostics().loss_summary()));
    }
});
