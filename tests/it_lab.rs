//! A lab recording: vision only, no game controller and no geometry packets. The analysis runs
//! as if the game were running and says so, with the world model's own warnings, on every
//! subcommand that analyses the game.

use std::path::Path;

use prost::Message as _;
use ssl_skills::input::log_format::type_id;
use ssl_skills::input::{LogWriter, OpenOptions, WriteOptions, open};
use ssl_skills::proto::SslWrapperPacket;

use crate::common::{code, reference, run};

/// `short-6v6.log` without its referee messages and geometry packets, written to `path`.
fn lab_recording(path: &Path) {
    let mut records = open(&reference("short-6v6.log"), OpenOptions::default()).unwrap();
    let mut writer = LogWriter::new(Vec::new(), WriteOptions::default()).unwrap();
    while let Some(record) = records.next_record() {
        let geometry_only = record.type_id == type_id::VISION_2014
            && SslWrapperPacket::decode(record.payload.as_slice())
                .is_ok_and(|p| p.detection.is_none());
        if record.type_id == type_id::REFEREE || record.type_id == type_id::INDEX || geometry_only {
            continue;
        }
        writer
            .write_record(record.receive_ns, record.type_id, &record.payload)
            .unwrap();
    }
    std::fs::write(path, writer.finish().unwrap()).unwrap();
}

#[test]
fn a_recording_without_referee_is_analysed_as_running_with_warnings() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("lab.log");
    lab_recording(&log);
    let log = log.to_str().unwrap();
    let csv = dir.path().join("p.csv");
    let events = dir.path().join("e.csv");
    for args in [
        vec!["label", log, "-o", csv.to_str().unwrap()],
        vec!["events", log, "-o", events.to_str().unwrap()],
        vec!["report", log],
    ] {
        let output = run(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        // Assumptions lose no data: exit 0.
        assert_eq!(code(&output), 0, "{args:?}: {stderr}");
        assert_eq!(
            stderr
                .matches("no referee messages in the first 1 s")
                .count(),
            1,
            "{args:?}: {stderr}"
        );
        assert!(stderr.contains("no geometry packet"), "{args:?}: {stderr}");
    }
    // The possessions of the game are found although no referee said the game ran.
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows = text.lines().count() - 1;
    assert!(rows >= 10, "{rows} possessions:\n{text}");
}
