//! The SSL-log reader and writer against the reference logs, the malformed edge cases, and
//! hand-built logs: counts, error statuses and positions, truncation at every byte, one byte
//! at a time, round trips, index seeking and the CLI's exit codes.

use std::io::{self, Read};
use std::path::Path;

use proptest::prelude::*;
use ssl_skills::error::{LogError, Position, WarningKind};
use ssl_skills::input::read_ahead::ReadAhead;
use ssl_skills::input::summary::{GapSource, Summary, SummaryBuilder};
use ssl_skills::input::{
    LogReader, LogWriter, MessageStream, OpenOptions, RawRecord, TimeWindow, WriteOptions, open,
};

use crate::common::{code, reference, run};

fn summarise(path: &Path, options: OpenOptions) -> (Summary, ssl_skills::error::Diagnostics) {
    let records = open(path, options).expect("opens");
    let info = records.info().clone();
    let mut messages = MessageStream::new(records);
    let mut builder = SummaryBuilder::default();
    for message in messages.by_ref() {
        builder.push(&message);
    }
    let diagnostics = messages.into_records().into_diagnostics();
    (builder.finish(&info, &diagnostics), diagnostics)
}

#[test]
fn short_6v6_counts_match_its_readme() {
    let (summary, diagnostics) = summarise(&reference("short-6v6.log"), OpenOptions::default());
    let by = &summary.messages.by_type;
    assert_eq!(summary.messages.total, 15_364);
    assert_eq!((by.referee, by.vision_2014, by.index), (624, 14_739, 1));
    assert_eq!(
        by.blank + by.unknown + by.vision_2010 + by.tracker + by.other,
        0
    );
    assert_eq!(summary.messages.geometry_packets, 62);
    assert!(summary.indexed && !summary.compressed && !summary.truncated);
    assert_eq!(summary.cameras, vec![0, 1, 2, 3]);
    assert_eq!(summary.teams.yellow.as_deref(), Some("ER-Force"));
    assert_eq!(summary.teams.blue.as_deref(), Some("ZJUNlict"));
    assert_eq!(
        (summary.score.yellow, summary.score.blue),
        (Some(0), Some(1))
    );
    let field = summary.field.expect("geometry");
    assert_eq!((field.length_m, field.width_m), (9.0, 6.0));
    assert_eq!(diagnostics.warning_count, 0);
}

#[test]
fn match_11v11_counts_match_its_readme() {
    let (summary, diagnostics) =
        summarise(&reference("match-11v11.log.gz"), OpenOptions::default());
    let by = &summary.messages.by_type;
    assert_eq!(summary.messages.total, 315_435);
    assert_eq!(
        (
            by.blank,
            by.vision_2010,
            by.referee,
            by.vision_2014,
            by.tracker,
            by.other
        ),
        (1, 146_992, 3_112, 146_992, 18_335, 3)
    );
    assert_eq!(by.index + by.unknown, 0);
    assert_eq!(summary.messages.other_ids.get(&1002), Some(&3));
    assert_eq!(summary.messages.geometry_packets, 305);
    assert!(summary.compressed && !summary.indexed && !summary.truncated);
    assert_eq!(summary.cameras, (0..8).collect::<Vec<_>>());
    assert_eq!(summary.tracker_sources.len(), 1);
    assert_eq!(summary.tracker_sources[0].source_name, "TIGERs AutoRef");
    assert_eq!(summary.tracker_sources[0].frames, 18_335);
    assert_eq!(
        (summary.score.yellow, summary.score.blue),
        (Some(0), Some(1))
    );
    // 305.6 s recorded, 605.6 s from first to last message (README).
    assert!(
        (summary.duration_s - 605.6).abs() < 0.05,
        "{}",
        summary.duration_s
    );
    assert!(
        (summary.recorded_s - 305.6).abs() < 0.05,
        "{}",
        summary.recorded_s
    );
    // The one gap of a second or more is the unrecorded 300 s half-time break (README), in
    // the tracker frames the world model uses.
    assert_eq!(summary.gap_count, 1, "{:?}", summary.gaps);
    assert_eq!(summary.gaps[0].source, GapSource::Tracker);
    assert!(
        (summary.gaps[0].duration_s - 300.0).abs() < 0.1,
        "{:?}",
        summary.gaps
    );
    assert_eq!(
        summary.stages.first().map(String::as_str),
        Some("NORMAL_FIRST_HALF_PRE")
    );
    assert_eq!(summary.stages.last().map(String::as_str), Some("POST_GAME"));
    let field = summary.field.expect("geometry");
    assert_eq!((field.length_m, field.width_m), (12.0, 9.0));
    assert_eq!(diagnostics.warning_count, 0);
}

/// The framing of a log, walked by hand (independently of the reader): offsets of every
/// complete record.
fn record_offsets(bytes: &[u8]) -> Vec<u64> {
    let mut offsets = Vec::new();
    let mut at = 16usize;
    while at + 16 <= bytes.len() {
        let size = i32::from_be_bytes(bytes[at + 12..at + 16].try_into().unwrap());
        if size < 0 || at + 16 + size as usize > bytes.len() {
            break;
        }
        offsets.push(at as u64);
        at += 16 + size as usize;
    }
    offsets
}

#[test]
fn edge_cases_give_the_documented_outcomes() {
    let dir = reference("edge");
    let expected: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("expected.json")).unwrap()).unwrap();
    let expected = expected.as_object().unwrap();
    assert_eq!(expected.len(), 11);
    for (name, want) in expected {
        let path = dir.join(name);
        let status = want["status"].as_str().unwrap();
        match open(&path, OpenOptions::default()) {
            Err(error) => {
                assert_eq!(error.status(), status, "{name}: {error}");
                assert_eq!(want["decodable_messages"].as_u64(), Some(0), "{name}");
            }
            Ok(records) => {
                let indexed = records.info().indexed;
                let mut messages = MessageStream::new(records);
                let delivered = messages.by_ref().count() as u64;
                let diagnostics = messages.into_records().into_diagnostics();
                let end = diagnostics.end_status.unwrap_or("ok");
                if status == "gzip_truncated" {
                    assert_eq!(end, "gzip_truncated", "{name}");
                    let min = want["min_decodable_messages"].as_u64().unwrap();
                    assert!(delivered >= min, "{name}: {delivered} < {min}");
                    continue;
                }
                assert_eq!(end, status, "{name}");
                assert_eq!(
                    Some(delivered),
                    want["decodable_messages"].as_u64(),
                    "{name}"
                );
                let undecodable = want["undecodable_payloads"].as_u64().unwrap_or(0);
                assert_eq!(diagnostics.skipped_messages, undecodable, "{name}");
                if let Some(valid) = want["index_valid"].as_bool() {
                    assert_eq!(indexed, valid, "{name}");
                    let bad_index = diagnostics
                        .warnings
                        .iter()
                        .any(|w| w.kind == WarningKind::BadIndex);
                    assert_eq!(bad_index, !valid, "{name}");
                }
            }
        }
    }
}

#[test]
fn edge_case_errors_name_the_exact_position() {
    let dir = reference("edge");
    // 252 good messages, then the damaged one at the byte after the last good record.
    for name in [
        "truncated-header.log",
        "truncated-payload.log",
        "negative-size.log",
        "size-2147483647.log",
    ] {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        let offsets = record_offsets(&bytes);
        assert_eq!(offsets.len(), 252, "{name}");
        let last = *offsets.last().unwrap();
        let size = i32::from_be_bytes(
            bytes[last as usize + 12..last as usize + 16]
                .try_into()
                .unwrap(),
        );
        let damaged = Position {
            byte: last + 16 + size as u64,
            message: 252,
        };
        let mut reader = LogReader::new(bytes.as_slice(), false).unwrap();
        for _ in 0..252 {
            reader.next().unwrap().unwrap();
        }
        let error = reader.next().unwrap().unwrap_err();
        let pos = match &error {
            LogError::TruncatedHeader { pos, got } => {
                assert_eq!(*got, 7);
                *pos
            }
            LogError::TruncatedPayload { pos, expected, got } => {
                assert_eq!((*expected, *got), (182, 91));
                *pos
            }
            LogError::NegativeSize { pos, size } => {
                assert_eq!(*size, -5);
                *pos
            }
            LogError::SizeOverLimit { pos, size, .. } => {
                assert_eq!(*size, i32::MAX);
                *pos
            }
            other => panic!("{name}: unexpected {other}"),
        };
        assert_eq!(pos, damaged, "{name}");
        assert!(
            error
                .to_string()
                .starts_with(&format!("message #252 at byte {}", damaged.byte))
        );
        assert!(
            reader.next().is_none(),
            "{name}: the stream ends after the error"
        );
    }
    // The garbage payload is "message number 127" of the edge README, counting from 1: our
    // positions count from 0, so it is message #126. The framing goes on around it.
    let bytes = std::fs::read(dir.join("garbage-payload.log")).unwrap();
    let offsets = record_offsets(&bytes);
    let framed = LogReader::new(bytes.as_slice(), false)
        .unwrap()
        .filter(Result::is_ok)
        .count();
    assert_eq!((offsets.len(), framed), (253, 253));
    let mut messages =
        MessageStream::new(open(&dir.join("garbage-payload.log"), OpenOptions::default()).unwrap());
    let positions: Vec<u64> = messages.by_ref().map(|m| m.position.message).collect();
    assert_eq!(positions.len(), 252);
    assert!(!positions.contains(&126) && positions.contains(&125) && positions.contains(&127));
    let diagnostics = messages.into_records().into_diagnostics();
    let warning = &diagnostics.warnings[0];
    assert_eq!(warning.kind, WarningKind::UndecodablePayload);
    assert_eq!(
        warning.position,
        Some(Position {
            byte: offsets[126],
            message: 126
        })
    );
    // Header problems.
    let error = LogReader::new(&b"SSL_LOG_FILX\0\0\0\x01"[..], false)
        .err()
        .unwrap();
    assert_eq!(
        error.to_string(),
        "not an SSL log file: header is \"SSL_LOG_FILX\", expected \"SSL_LOG_FILE\""
    );
    let error = LogReader::new(&b"SSL_LOG_FILE\0\0\0\x02"[..], false)
        .err()
        .unwrap();
    assert_eq!(
        error.to_string(),
        "unsupported SSL log version 2 (only version 1 exists)"
    );
}

/// A small hand-made log: the records and the encoded file.
fn small_log(records: &[(i64, i32, Vec<u8>)], options: WriteOptions) -> Vec<u8> {
    let mut writer = LogWriter::new(Vec::new(), options).unwrap();
    for (t, ty, payload) in records {
        writer.write_record(*t, *ty, payload).unwrap();
    }
    writer.finish().unwrap()
}

fn sample_records() -> Vec<(i64, i32, Vec<u8>)> {
    vec![
        (1_000, 4, vec![0x08, 0x01]),
        (2_000, 0, vec![]),
        (3_000, 1002, vec![7; 12]),
        (4_000, 3, (0..40).collect()),
        (5_000, 5, vec![0x0a, 0x00]),
    ]
}

#[test]
fn truncation_at_every_byte_delivers_every_complete_record() {
    let records = sample_records();
    let bytes = small_log(&records, WriteOptions::default());
    let offsets = record_offsets(&bytes);
    let ends: Vec<u64> = offsets
        .iter()
        .zip(&records)
        .map(|(o, r)| o + 16 + r.2.len() as u64)
        .collect();
    for cut in 0..=bytes.len() {
        let input = &bytes[..cut];
        let reader = match LogReader::new(input, false) {
            Ok(reader) => reader,
            Err(LogError::Empty) => {
                assert_eq!(cut, 0);
                continue;
            }
            Err(LogError::TruncatedFileHeader { len }) => {
                assert_eq!(len, cut);
                assert!(cut < 16);
                continue;
            }
            Err(other) => panic!("cut {cut}: {other}"),
        };
        assert!(cut >= 16);
        let results: Vec<_> = reader.collect();
        let complete = ends.iter().filter(|&&e| e as usize <= cut).count();
        let delivered = results.iter().filter(|r| r.is_ok()).count();
        assert_eq!(delivered, complete, "cut {cut}");
        for (got, want) in results.iter().flatten().zip(&records) {
            assert_eq!(
                (got.receive_ns, got.type_id, &got.payload),
                (want.0, want.1, &want.2)
            );
        }
        let at_boundary = cut == 16 || ends.contains(&(cut as u64));
        match results.last() {
            Some(Err(error)) => {
                assert!(!at_boundary, "cut {cut}: {error}");
                let start = offsets[complete];
                let pos = Position {
                    byte: start,
                    message: complete as u64,
                };
                match error {
                    LogError::TruncatedHeader { pos: p, got } => {
                        assert_eq!((*p, *got as u64), (pos, cut as u64 - start));
                    }
                    LogError::TruncatedPayload {
                        pos: p,
                        expected,
                        got,
                    } => {
                        assert_eq!(*p, pos);
                        assert_eq!(*expected as usize, records[complete].2.len());
                        assert_eq!(*got, cut as u64 - start - 16);
                    }
                    other => panic!("cut {cut}: {other}"),
                }
            }
            _ => assert!(
                at_boundary,
                "cut {cut}: a cut inside a record must be reported"
            ),
        }
    }
}

#[test]
fn truncated_gzip_at_every_byte_never_panics_and_keeps_a_prefix() {
    let records = sample_records();
    let bytes = small_log(
        &records,
        WriteOptions {
            gzip: true,
            index: false,
        },
    );
    for cut in 0..bytes.len() {
        let decoder = flate2::read::MultiGzDecoder::new(&bytes[..cut]);
        let Ok(reader) = LogReader::new(decoder, true) else {
            continue;
        };
        let results: Vec<_> = reader.collect();
        for (got, want) in results.iter().flatten().zip(&records) {
            assert_eq!(
                (got.receive_ns, got.type_id, &got.payload),
                (want.0, want.1, &want.2)
            );
        }
        // A cut gzip stream always ends with an error, never silently.
        assert!(matches!(results.last(), Some(Err(_))), "cut {cut}");
        // Inflating on a second thread (as `open` does) gives the same records and error.
        let cut_bytes = std::io::Cursor::new(bytes[..cut].to_vec());
        let ahead = ReadAhead::spawn(flate2::read::MultiGzDecoder::new(cut_bytes)).unwrap();
        let ahead: Vec<_> = LogReader::new(ahead, true).unwrap().collect();
        assert_eq!(format!("{ahead:?}"), format!("{results:?}"), "cut {cut}");
    }
}

/// A reader that hands out one byte per call.
struct OneByte<'a>(&'a [u8]);

impl Read for OneByte<'_> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        match (self.0.split_first(), buf.first_mut()) {
            (Some((b, rest)), Some(slot)) => {
                *slot = *b;
                self.0 = rest;
                Ok(1)
            }
            _ => Ok(0),
        }
    }
}

#[test]
fn one_byte_at_a_time_reads_the_same_records() {
    let bytes = std::fs::read(reference("edge/truncated-payload.log")).unwrap();
    let whole: Vec<String> = LogReader::new(bytes.as_slice(), false)
        .unwrap()
        .map(|r| format!("{r:?}"))
        .collect();
    let trickled: Vec<String> = LogReader::new(OneByte(&bytes), false)
        .unwrap()
        .map(|r| format!("{r:?}"))
        .collect();
    assert_eq!(whole.len(), 253);
    assert_eq!(whole, trickled);
}

fn arbitrary_record() -> impl Strategy<Value = (i64, i32, Vec<u8>)> {
    (
        any::<i64>(),
        prop_oneof![
            Just(0),
            Just(1),
            Just(2),
            Just(3),
            Just(4),
            Just(5),
            Just(1002),
            any::<i32>()
        ]
        .prop_filter("the index is written by finish()", |t| *t != 6),
        prop::collection::vec(any::<u8>(), 0..600),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn writer_then_reader_round_trips(
        records in prop::collection::vec(arbitrary_record(), 0..40),
        gzip in any::<bool>(),
        index in any::<bool>(),
    ) {
        let bytes = small_log(&records, WriteOptions { gzip, index });
        let raw: Vec<RawRecord> = if gzip {
            LogReader::new(flate2::read::MultiGzDecoder::new(bytes.as_slice()), true)
                .unwrap()
                .collect::<Result<_, _>>()
                .unwrap()
        } else {
            LogReader::new(bytes.as_slice(), false).unwrap().collect::<Result<_, _>>().unwrap()
        };
        let expected = records.len() + usize::from(index);
        prop_assert_eq!(raw.len(), expected);
        let mut at = 16u64;
        for (got, want) in raw.iter().zip(&records) {
            prop_assert_eq!((got.receive_ns, got.type_id, &got.payload), (want.0, want.1, &want.2));
            prop_assert_eq!(got.position.byte, at);
            at += 16 + want.2.len() as u64;
        }
        if index {
            let index_record = raw.last().unwrap();
            prop_assert_eq!(index_record.type_id, 6);
            let offsets = ssl_skills::input::log_format::parse_index_payload(&index_record.payload);
            prop_assert_eq!(offsets, Some(raw[..records.len()].iter().map(|r| r.position.byte).collect()));
        }
    }
}

#[test]
fn written_index_is_found_validated_and_used_to_seek() {
    let records: Vec<(i64, i32, Vec<u8>)> = (0..1000)
        .map(|i| {
            (
                1_700_000_000_000_000_000 + i * 10_000_000,
                1002,
                vec![i as u8; (i % 50) as usize],
            )
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("indexed.log");
    std::fs::write(
        &path,
        small_log(
            &records,
            WriteOptions {
                gzip: false,
                index: true,
            },
        ),
    )
    .unwrap();
    let options = OpenOptions {
        window: TimeWindow {
            from_s: Some(2.5),
            to_s: Some(4.0),
        },
        ..OpenOptions::default()
    };
    let mut stream = open(&path, options).unwrap();
    assert!(stream.info().indexed);
    let mut got = Vec::new();
    while let Some(record) = stream.next_record() {
        got.push(record);
    }
    // Records are 10 ms apart: 2.50 s … 4.00 s is records 250 … 400.
    assert_eq!(got.first().map(|r| r.position.message), Some(250));
    assert_eq!(got.last().map(|r| r.position.message), Some(400));
    assert_eq!(got.len(), 151);
    assert_eq!(stream.diagnostics().warning_count, 0);
}

#[test]
fn seeking_the_reference_log_matches_a_full_scan() {
    let path = reference("short-6v6.log");
    let window = TimeWindow {
        from_s: Some(30.0),
        to_s: Some(31.0),
    };
    let seek: Vec<(u64, i64)> = {
        let mut stream = open(
            &path,
            OpenOptions {
                window,
                ..OpenOptions::default()
            },
        )
        .unwrap();
        assert!(stream.info().indexed);
        std::iter::from_fn(|| stream.next_record())
            .map(|r| (r.position.message, r.receive_ns))
            .collect()
    };
    let bytes = std::fs::read(&path).unwrap();
    let all: Vec<RawRecord> = LogReader::new(bytes.as_slice(), false)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let start = all[0].receive_ns;
    let scan: Vec<(u64, i64)> = all
        .iter()
        .filter(|r| r.type_id != 6)
        .filter(|r| (30.0..=31.0).contains(&((r.receive_ns - start) as f64 * 1e-9)))
        .map(|r| (r.position.message, r.receive_ns))
        .collect();
    assert!(scan.len() > 200, "{}", scan.len());
    assert_eq!(seek, scan);
}

#[test]
fn cli_exit_codes() {
    let good = reference("short-6v6.log");
    let truncated = reference("edge/truncated-payload.log");
    let bad = reference("edge/bad-magic.log");
    let s = |p: &Path| p.to_str().unwrap().to_owned();
    assert_eq!(code(&run(&["info", &s(&good)])), 0);
    assert_eq!(code(&run(&["info", &s(&truncated)])), 3);
    assert_eq!(code(&run(&["--strict", "info", &s(&truncated)])), 1);
    let output = run(&["info", &s(&bad)]);
    assert_eq!(code(&output), 1);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("bad-magic.log") && stderr.contains("SSL_LOG_FILX"),
        "{stderr}"
    );
    // One bad file does not stop the others.
    let output = run(&["info", "--format", "json", &s(&bad), &s(&good)]);
    assert_eq!(code(&output), 1);
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["messages"]["total"], 15_364);
    assert_eq!(code(&run(&["info", "--no-such-flag"])), 2);
    assert_eq!(code(&run(&["--help"])), 0);
    let output = run(&["info", "--quiet", &s(&truncated)]);
    assert_eq!((code(&output), output.stderr.is_empty()), (3, true));
}

#[test]
fn cli_info_json_has_the_documented_names() {
    let output = run(&[
        "info",
        "--format",
        "json",
        reference("short-6v6.log").to_str().unwrap(),
    ]);
    assert_eq!(code(&output), 0);
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["format"], "ssl-log");
    assert_eq!(json["compressed"], false);
    assert_eq!(json["indexed"], true);
    assert_eq!(json["truncated"], false);
    assert_eq!(json["messages"]["by_type"]["vision_2014"], 14_739);
    assert_eq!(json["messages"]["by_type"]["other"], 0);
    assert_eq!(json["cameras"], serde_json::json!([0, 1, 2, 3]));
    assert_eq!(json["teams"]["yellow"], "ER-Force");
    assert_eq!(json["score"]["blue"], 1);
    assert_eq!(json["field"]["length_m"], 9.0);
    assert_eq!(json["tracker_sources"], serde_json::json!([]));
    assert_eq!(json["warnings"], serde_json::json!([]));
    assert!((json["duration_s"].as_f64().unwrap() - 61.15).abs() < 0.01);
}

#[test]
fn cli_dump_prints_json_lines_with_proto_field_names() {
    let path = reference("short-6v6.log");
    let output = run(&[
        "dump",
        "--type",
        "referee",
        "--to",
        "1",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code(&output), 0);
    let lines: Vec<serde_json::Value> = output
        .stdout
        .split(|b| *b == b'\n')
        .filter(|l| !l.is_empty())
        .map(|l| serde_json::from_slice(l).unwrap())
        .collect();
    // Referee at 10 Hz plus command changes: about 10 in the first second.
    assert!((9..=14).contains(&lines.len()), "{}", lines.len());
    let first = &lines[0];
    assert_eq!(first["type"], "referee");
    assert_eq!(first["message"]["yellow"]["name"], "ER-Force");
    assert_eq!(first["message"]["stage"], "NORMAL_FIRST_HALF_PRE");
    assert!(first["message"]["command_counter"].is_u64());
    let output = run(&[
        "dump",
        "--type",
        "vision",
        "--to",
        "0.1",
        path.to_str().unwrap(),
    ]);
    let line: serde_json::Value =
        serde_json::from_slice(output.stdout.split(|b| *b == b'\n').next().unwrap()).unwrap();
    assert!(line["message"]["detection"]["camera_id"].is_u64(), "{line}");
    assert!(line["message"]["detection"]["t_capture"].is_f64());
}
