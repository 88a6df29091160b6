//! MCAP input and output: the reference MCAP against its SSL log, log → MCAP → log round
//! trips, chunk variants (zstd, lz4, uncompressed, unchunked, no summary), channel choice and
//! `--topic`, unsupported (unmapped ROS 2) channels, and corrupt files built in memory from a small MCAP
//! that our own writer made.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::Path;

use ssl_skills::error::{Diagnostics, LogError, WarningKind};
use ssl_skills::input::mcap_reader::records_from_bytes;
use ssl_skills::input::mcap_writer::{McapWriteOptions, McapWriter, schema_descriptor_set};
use ssl_skills::input::summary::{Summary, SummaryBuilder};
use ssl_skills::input::{
    LogReader, LogWriter, MessageStream, OpenOptions, RawRecord, RecordStream, WriteOptions, open,
};

use crate::common::{code, reference, run};

/// (receive time, type, payload) of a record.
type Rec = (i64, i32, Vec<u8>);

fn key(record: RawRecord) -> Rec {
    (record.receive_ns, record.type_id, record.payload)
}

fn drain(mut stream: RecordStream) -> (Vec<Rec>, Diagnostics) {
    let records = std::iter::from_fn(|| stream.next_record())
        .map(key)
        .collect();
    (records, stream.into_diagnostics())
}

fn read_path(path: &Path, options: OpenOptions) -> (Vec<Rec>, Diagnostics) {
    drain(open(path, options).expect("opens"))
}

fn summarise(stream: RecordStream) -> (Summary, Diagnostics) {
    let info = stream.info().clone();
    let mut messages = MessageStream::new(stream);
    let mut builder = SummaryBuilder::default();
    for message in messages.by_ref() {
        builder.push(&message);
    }
    let records = messages.into_records();
    let mut summary = builder.finish(&info, records.diagnostics());
    summary.channels = records.channels();
    (summary, records.into_diagnostics())
}

fn write_mcap(records: &[Rec], options: &McapWriteOptions) -> Vec<u8> {
    let mut writer = McapWriter::new(Cursor::new(Vec::new()), options).expect("starts");
    for (t, type_id, payload) in records {
        writer.write_record(*t, *type_id, payload).expect("writes");
    }
    writer.finish().expect("finishes").into_inner()
}

fn write_log(records: &[Rec], options: WriteOptions) -> Vec<u8> {
    let mut writer = LogWriter::new(Vec::new(), options).expect("starts");
    for (t, type_id, payload) in records {
        writer.write_record(*t, *type_id, payload).expect("writes");
    }
    writer.finish().expect("finishes")
}

fn log_records(bytes: &[u8]) -> Vec<Rec> {
    LogReader::new(bytes, false)
        .expect("header")
        .map(|r| key(r.expect("record")))
        .collect()
}

/// The records of `short-6v6.log` without its index.
fn short_records() -> Vec<Rec> {
    read_path(&reference("short-6v6.log"), OpenOptions::default())
        .0
        .into_iter()
        .filter(|r| r.1 != 6)
        .collect()
}

/// A small MCAP of several zstd chunks, with the records it holds.
fn small_mcap() -> (Vec<u8>, Vec<Rec>) {
    let records: Vec<Rec> = short_records().into_iter().take(400).collect();
    let options = McapWriteOptions {
        chunk_size: Some(8 << 10),
        ..McapWriteOptions::default()
    };
    (write_mcap(&records, &options), records)
}

/// Offsets and lengths of the chunk records, from the summary.
fn chunks(bytes: &[u8]) -> Vec<(usize, usize)> {
    let summary = mcap::Summary::read(bytes).unwrap().expect("summary");
    summary
        .chunk_indexes
        .iter()
        .map(|c| (c.chunk_start_offset as usize, c.chunk_length as usize))
        .collect()
}

#[test]
fn reference_mcap_matches_the_log_gz_message_by_message() {
    let (mcap, diagnostics) = read_path(&reference("match-11v11.mcap"), OpenOptions::default());
    assert_eq!(diagnostics.warning_count, 0, "{:?}", diagnostics.warnings);
    let (log, _) = read_path(&reference("match-11v11.log.gz"), OpenOptions::default());
    let log: Vec<Rec> = log.into_iter().filter(|r| matches!(r.1, 3..=5)).collect();
    let count = |records: &[Rec], type_id| records.iter().filter(|r| r.1 == type_id).count();
    assert_eq!(count(&mcap, 3), 3_112);
    assert_eq!(count(&mcap, 4), 146_992);
    assert_eq!(count(&mcap, 5), 18_335);
    assert_eq!(mcap.len(), 168_439);
    assert_eq!(mcap.len(), log.len());
    for (i, (a, b)) in mcap.iter().zip(&log).enumerate() {
        assert!(
            a == b,
            "message {i} differs: {:?} vs {:?}",
            (a.0, a.1),
            (b.0, b.1)
        );
    }
}

#[test]
fn reference_mcap_summary_names_its_channels() {
    let stream = open(&reference("match-11v11.mcap"), OpenOptions::default()).unwrap();
    assert!(stream.info().indexed && stream.info().compressed);
    let (summary, _) = summarise(stream);
    assert_eq!(summary.messages.geometry_packets, 305);
    assert_eq!(summary.teams.yellow.as_deref(), Some("RoboTeam Twente"));
    let channels: Vec<(&str, &str, &str, u64)> = summary
        .channels
        .iter()
        .map(|c| {
            (
                c.topic.as_str(),
                c.schema.as_str(),
                c.encoding.as_str(),
                c.messages,
            )
        })
        .collect();
    assert_eq!(
        channels,
        vec![
            ("/vision", "SSL_WrapperPacket", "protobuf", 146_992),
            ("/referee", "Referee", "protobuf", 3_112),
            ("/tracker", "TrackerWrapperPacket", "protobuf", 18_335),
        ]
    );
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["format"], "mcap");
    assert_eq!(json["channels"][1]["topic"], "/referee");
}

#[test]
fn log_to_mcap_to_log_is_identical_per_message() {
    for name in ["short-6v6.log", "match-11v11.log.gz"] {
        let (records, _) = read_path(&reference(name), OpenOptions::default());
        let records: Vec<Rec> = records.into_iter().filter(|r| r.1 != 6).collect();
        let bytes = write_mcap(&records, &McapWriteOptions::default());
        let (back, diagnostics) = drain(records_from_bytes(&bytes).unwrap());
        assert_eq!(
            diagnostics.warning_count, 0,
            "{name}: {:?}",
            diagnostics.warnings
        );
        assert_eq!(back.len(), records.len(), "{name}");
        assert!(back == records, "{name}: records differ");
        let log = write_log(
            &back,
            WriteOptions {
                gzip: false,
                index: true,
            },
        );
        let again: Vec<Rec> = log_records(&log).into_iter().filter(|r| r.1 != 6).collect();
        assert!(again == records, "{name}: log → MCAP → log differs");
    }
}

#[test]
fn unknown_and_blank_types_use_raw_channels() {
    let records: Vec<Rec> = vec![
        (1_000, 0, vec![]),
        (2_000, 1002, vec![1, 2, 3]),
        (3_000, 1, vec![9]),
        (4_000, -7, vec![4, 4]),
    ];
    let bytes = write_mcap(&records, &McapWriteOptions::default());
    let stream = records_from_bytes(&bytes).unwrap();
    let topics: Vec<String> = stream.channels().into_iter().map(|c| c.topic).collect();
    assert_eq!(
        topics,
        [
            "/ssl_log/type_0",
            "/ssl_log/type_1002",
            "/ssl_log/type_1",
            "/ssl_log/type_-7"
        ]
    );
    assert_eq!(drain(stream).0, records);
}

#[test]
fn chunk_variants_read_the_same_records() {
    let records = short_records();
    let zstd = write_mcap(&records, &McapWriteOptions::default());
    let variants = [
        (
            "lz4",
            McapWriteOptions {
                compression: Some(mcap::Compression::Lz4),
                ..McapWriteOptions::default()
            },
        ),
        (
            "uncompressed chunks",
            McapWriteOptions {
                compression: None,
                chunk_size: Some(64 << 10),
                ..McapWriteOptions::default()
            },
        ),
        (
            "unchunked",
            McapWriteOptions {
                use_chunks: false,
                ..McapWriteOptions::default()
            },
        ),
    ];
    for (name, options) in variants {
        let bytes = write_mcap(&records, &options);
        let (back, diagnostics) = drain(records_from_bytes(&bytes).unwrap());
        assert_eq!(
            diagnostics.warning_count, 0,
            "{name}: {:?}",
            diagnostics.warnings
        );
        assert!(back == records, "{name}: records differ");
    }
    // Without a summary (the file cut after its data-end record), the reader scans for channels.
    let footer = mcap::read::footer(&zstd).unwrap();
    let cut = &zstd[..footer.summary_start as usize];
    let stream = records_from_bytes(cut).unwrap();
    assert!(!stream.info().indexed);
    let (back, diagnostics) = drain(stream);
    assert_eq!(diagnostics.warning_count, 0, "{:?}", diagnostics.warnings);
    assert!(back == records, "no summary: records differ");
}

#[test]
fn tracker_sources_get_their_own_topics() {
    use prost::Message as _;
    use ssl_skills::proto::TrackerWrapperPacket;
    let packet = |name: &str, uuid: &str| {
        TrackerWrapperPacket {
            uuid: Some(uuid.into()),
            source_name: Some(name.into()),
            tracked_frame: None,
        }
        .encode_to_vec()
    };
    let records: Vec<Rec> = vec![
        (1, 5, packet("TIGERs AutoRef", "a-1")),
        (2, 5, packet("ER-Force/autoref", "b-2")),
        (3, 5, packet("", "c 3")),
        (4, 5, packet("TIGERs AutoRef", "d-4")),
        (5, 5, packet("TIGERs AutoRef", "a-1")),
    ];
    let bytes = write_mcap(&records, &McapWriteOptions::default());
    let stream = records_from_bytes(&bytes).unwrap();
    let topics: Vec<(String, u64)> = stream
        .channels()
        .into_iter()
        .map(|c| (c.topic, c.messages))
        .collect();
    let (back, _) = drain(stream);
    assert_eq!(back, records, "every tracker channel is read by default");
    let topics: Vec<&str> = topics.iter().map(|(t, _)| t.as_str()).collect();
    assert_eq!(
        topics,
        [
            "/tracker/TIGERs_AutoRef",
            "/tracker/ER-Force_autoref",
            "/tracker/c_3",
            "/tracker/TIGERs_AutoRef_2"
        ]
    );
}

/// An MCAP written with the `mcap` crate directly: two referee channels, a ROS 2 channel of a
/// type without a mapping to SSL messages, and a protobuf channel whose schema data is garbage.
fn hand_made_mcap(referee_schema: &[u8]) -> Vec<u8> {
    let pool = prost_reflect::DescriptorPool::decode(ssl_skills::proto::DESCRIPTOR_SET).unwrap();
    let referee = prost::Message::encode_to_vec(&ssl_skills::proto::Referee {
        command_counter: Some(7),
        ..Default::default()
    });
    let good = schema_descriptor_set(&pool, "Referee").unwrap();
    let mut writer = mcap::Writer::new(Cursor::new(Vec::new())).unwrap();
    let bad_schema = writer
        .add_schema("Referee", "protobuf", referee_schema)
        .unwrap();
    let good_schema = writer
        .add_schema("Referee", "protobuf", &good)
        .unwrap_or(bad_schema);
    let ros = writer
        .add_schema("nav_msgs/msg/Odometry", "ros2msg", b"uint8 stage\n")
        .unwrap();
    let none = BTreeMap::new();
    let main = writer
        .add_channel(bad_schema, "/referee", "protobuf", &none)
        .unwrap();
    let second = writer
        .add_channel(good_schema, "/referee2", "protobuf", &none)
        .unwrap();
    let ros = writer.add_channel(ros, "/odom", "cdr", &none).unwrap();
    let mut write = |channel_id, t: u64, data: &[u8]| {
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: 0,
            log_time: t,
            publish_time: t,
        };
        writer.write_to_known_channel(&header, data).unwrap();
    };
    for i in 0..5 {
        write(main, 1_000 + i, &referee);
    }
    write(second, 2_000, &referee);
    for i in 0..3 {
        write(ros, 3_000 + i, &[0, 1, 0, 0, 4]);
    }
    writer.finish().unwrap();
    writer.into_inner().into_inner()
}

#[test]
fn busiest_channel_is_read_and_topic_chooses_another() {
    let bytes = hand_made_mcap(b"not a descriptor set");
    let path = tempfile::NamedTempFile::new().unwrap();
    std::fs::write(path.path(), &bytes).unwrap();
    let (records, diagnostics) = read_path(path.path(), OpenOptions::default());
    assert_eq!(records.len(), 5);
    assert!(records.iter().all(|r| r.1 == 3));
    let texts: Vec<&str> = diagnostics
        .warnings
        .iter()
        .map(|w| w.message.as_str())
        .collect();
    assert!(
        texts
            .iter()
            .any(|t| t.contains("reading /referee (5 messages), skipping /referee2 (1 messages)")),
        "{texts:?}"
    );
    // Schema data that is not a descriptor set: a warning, and the messages are still read.
    assert!(
        diagnostics
            .warnings
            .iter()
            .any(|w| w.kind == WarningKind::Assumption
                && w.message
                    .contains("/referee: the schema data of Referee is not a FileDescriptorSet")),
        "{texts:?}"
    );
    // The ROS 2 channel is listed and skipped with its count, which loses no SSL data.
    assert!(
        diagnostics
            .warnings
            .iter()
            .any(|w| w.kind == WarningKind::Unsupported
                && w.message
                    .contains("/odom: 3 messages skipped: ROS 2 type nav_msgs/msg/Odometry")
                && w.message.contains("has no mapping to SSL messages")),
        "{texts:?}"
    );
    assert!(!diagnostics.lost_data());

    let (records, _) = read_path(
        path.path(),
        OpenOptions {
            topics: vec!["/referee2".into()],
            ..OpenOptions::default()
        },
    );
    assert_eq!(records.iter().map(|r| r.0).collect::<Vec<_>>(), [2_000]);
}

#[test]
fn bad_magic_is_a_clear_error() {
    let (mut bytes, _) = small_mcap();
    bytes[1] = b'X';
    let error = records_from_bytes(&bytes).err().expect("fails");
    assert!(matches!(error, LogError::McapBadMagic { .. }));
    assert!(
        error
            .to_string()
            .contains("not an MCAP file: magic is 89 58 43 41 50 30 0d 0a")
    );

    // A wrong version byte is still recognised as an MCAP attempt when opening a file.
    let (mut bytes, _) = small_mcap();
    bytes[5] = b'1';
    let path = tempfile::NamedTempFile::new().unwrap();
    std::fs::write(path.path(), &bytes).unwrap();
    let error = open(path.path(), OpenOptions::default())
        .err()
        .expect("fails");
    assert_eq!(error.status(), "mcap_bad_magic");
}

#[test]
fn truncated_chunk_keeps_the_messages_before_the_cut() {
    let (bytes, records) = small_mcap();
    let chunks = chunks(&bytes);
    assert!(chunks.len() >= 4, "{}", chunks.len());
    let (start, len) = chunks[2];
    let cut = &bytes[..start + len / 2];
    let (got, diagnostics) = drain(records_from_bytes(cut).unwrap());
    assert!(diagnostics.truncated);
    assert_eq!(diagnostics.end_status, Some("mcap_truncated"));
    let before: usize = {
        let (upto, _) = drain(records_from_bytes(&bytes[..start]).unwrap());
        upto.len()
    };
    assert!(got.len() >= before, "{} < {before}", got.len());
    assert_eq!(got[..], records[..got.len()]);
}

/// Cuts `bytes` at each offset in `cuts` and checks that what is read is a prefix of `records`,
/// growing with the cut, and that a cut before the summary is reported.
fn check_cuts(bytes: &[u8], records: &[Rec], cuts: impl Iterator<Item = usize>) {
    let summary_start = mcap::read::footer(bytes).unwrap().summary_start as usize;
    let mut longest = 0;
    for end in cuts {
        let Ok(stream) = records_from_bytes(&bytes[..end]) else {
            panic!("cut at {end}: a truncated MCAP still opens");
        };
        let (got, diagnostics) = drain(stream);
        assert_eq!(got[..], records[..got.len()], "cut at {end}");
        assert!(
            got.len() >= longest,
            "cut at {end}: fewer messages than before"
        );
        longest = got.len();
        // Every cut before the data end is reported; cuts inside the summary lose nothing.
        assert_eq!(diagnostics.truncated, end < summary_start, "cut at {end}");
    }
    assert_eq!(longest, records.len());
}

#[test]
fn truncation_at_every_byte_never_panics_and_keeps_a_prefix() {
    // Raw records (no schemas), so that the file is small enough to cut at every byte.
    let records: Vec<Rec> = (0..60)
        .map(|i| {
            (
                1_000 * i,
                1002 + (i % 3) as i32,
                vec![i as u8; (i % 40) as usize],
            )
        })
        .collect();
    let options = McapWriteOptions {
        chunk_size: Some(512),
        ..McapWriteOptions::default()
    };
    let bytes = write_mcap(&records, &options);
    assert!(chunks(&bytes).len() >= 4);
    check_cuts(&bytes, &records, 0..bytes.len());
}

#[test]
fn truncation_of_protobuf_chunks_keeps_a_prefix() {
    let (bytes, records) = small_mcap();
    let step = (bytes.len() / 1500).max(1);
    check_cuts(&bytes, &records, (0..bytes.len()).step_by(step));
}

#[test]
fn flipped_byte_in_a_chunk_skips_that_chunk_only() {
    let (bytes, records) = small_mcap();
    let chunks = chunks(&bytes);
    let (start, len) = chunks[1];
    let in_chunk = |from: usize, to: usize| {
        let (got, _) = drain(records_from_bytes(&bytes[..to]).unwrap());
        let (before, _) = drain(records_from_bytes(&bytes[..from]).unwrap());
        got.len() - before.len()
    };
    let lost = in_chunk(start, start + len);
    assert!(lost > 0);
    let mut corrupt = bytes.clone();
    corrupt[start + len / 2] ^= 0x55;
    let (got, diagnostics) = drain(records_from_bytes(&corrupt).unwrap());
    assert_eq!(diagnostics.corrupt_chunks, 1, "{:?}", diagnostics.warnings);
    assert!(diagnostics.lost_data());
    let warning = diagnostics
        .warnings
        .iter()
        .find(|w| w.message.contains("corrupt chunk"))
        .expect("a warning");
    assert_eq!(warning.position.map(|p| p.byte), Some(start as u64));
    assert_eq!(got.len(), records.len() - lost);
    // Every other chunk is delivered intact.
    let kept: Vec<&Rec> = records.iter().filter(|r| got.contains(r)).collect();
    assert_eq!(kept.len(), got.len());
}

#[test]
fn cli_convert_round_trips_and_info_lists_channels() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("short.mcap");
    let log = dir.path().join("back.log");
    let gz = dir.path().join("back.log.gz");
    let src = reference("short-6v6.log");
    let s = |p: &Path| p.to_str().unwrap().to_owned();
    assert_eq!(code(&run(&["-q", "convert", &s(&src), &s(&mcap)])), 0);
    assert_eq!(code(&run(&["-q", "convert", &s(&mcap), &s(&log)])), 0);
    assert_eq!(code(&run(&["-q", "convert", &s(&mcap), &s(&gz)])), 0);
    let original = short_records();
    let (back, _) = read_path(&log, OpenOptions::default());
    assert!(open(&log, OpenOptions::default()).unwrap().info().indexed);
    assert!(back[..original.len()] == original[..]);
    assert_eq!(back.len(), original.len() + 1, "plus the new index");
    let (back, _) = read_path(&gz, OpenOptions::default());
    assert!(back == original, ".log.gz has no index");

    let output = run(&["info", "--format", "json", &s(&mcap)]);
    assert_eq!(code(&output), 0);
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["format"], "mcap");
    assert_eq!(json["messages"]["by_type"]["vision_2014"], 14_739);
    let channels: Vec<(String, u64)> = json["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["topic"].as_str().unwrap().to_owned(),
                c["messages"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        channels,
        [("/referee".to_owned(), 624), ("/vision".to_owned(), 14_739)]
    );

    let output = run(&["convert", &s(&src), &s(&dir.path().join("out.txt"))]);
    assert_eq!(code(&output), 1);
    assert!(String::from_utf8_lossy(&output.stderr).contains("name it *.mcap, *.log or *.log.gz"));
}

#[test]
fn fuzz_regression_string_length_beyond_the_record_is_skipped() {
    // Found by `fuzz_targets/mcap_input.rs`: a schema record whose name claims 4 GiB made the
    // `mcap` crate's parser reserve that much before reading.
    let data: [u8; 53] = [
        0x03, 0x20, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xfe, 0xff, 0xff,
        0xff, 0xff, 0xff, 0xff, 0xff, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x00, 0x00, 0x0a, 0x00, 0x00, 0x0a, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x0a, 0x4d,
    ];
    let bytes = [ssl_skills::input::mcap_reader::MAGIC.as_slice(), &data].concat();
    let (records, diagnostics) = drain(records_from_bytes(&bytes).unwrap());
    assert!(records.is_empty());
    assert!(
        diagnostics
            .warnings
            .iter()
            .any(|w| w.message.contains("length fields overrun it")),
        "{:?}",
        diagnostics.warnings
    );
}

/// `frames --topic` reaches the reader: a topic the recording lacks is named in a warning, and
/// an SSL log says the option does not apply.
#[test]
fn frames_honours_topic() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frames.csv");
    let out = out.to_str().unwrap();
    let mcap = reference("match-11v11.mcap");
    let output = run(&[
        "frames",
        mcap.to_str().unwrap(),
        "--topic",
        "/nope",
        "--to",
        "1",
        "-o",
        out,
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(code(&output), 0, "{stderr}");
    assert!(
        stderr.contains("--topic /nope: the file has no such channel"),
        "{stderr}"
    );
    let log = reference("short-6v6.log");
    let output = run(&[
        "frames",
        log.to_str().unwrap(),
        "--topic",
        "/vision",
        "--to",
        "1",
        "-o",
        out,
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("--topic applies to MCAP inputs only"),
        "{stderr}"
    );
}

/// Issue #12, item 7: an MCAP file cut short by another process while it is being read. The
/// reader holds the file's bytes (it does not map the file, whose pages would fault with SIGBUS
/// once the file shrinks), so the read that started goes on with the data it has, and opening the
/// cut file afterwards reports a truncated recording (exit code 3), never a crash.
#[test]
fn an_mcap_file_truncated_while_it_is_read_never_faults() {
    let records = short_records();
    let bytes = write_mcap(&records, &McapWriteOptions::default());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut-while-read.mcap");
    std::fs::write(&path, &bytes).unwrap();
    let mut stream = open(&path, OpenOptions::default()).expect("opens");
    let first = stream.next_record().expect("a first record");
    // Another process truncates the file in the middle of the read.
    std::fs::OpenOptions::new()
        .write(true)
        .open(&path)
        .unwrap()
        .set_len(bytes.len() as u64 / 2)
        .unwrap();
    let rest: Vec<Rec> = std::iter::from_fn(|| stream.next_record())
        .map(key)
        .collect();
    assert_eq!(rest.len() + 1, records.len());
    assert_eq!(key(first), records[0]);
    assert!(!stream.diagnostics().lost_data());
    // Read again, the cut file is a truncated recording: a warning and exit code 3.
    let output = run(&["info", path.to_str().unwrap()]);
    assert_eq!(
        code(&output),
        3,
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("truncated")
            || String::from_utf8_lossy(&output.stderr).contains("ends")
    );
}
