//! End-to-end `report` throughput on a 30-minute game, beside `zcat` of the same file (plain
//! inflation, the floor for a `.log.gz`).
//!
//! The game is generated at run time from the reference match (`match-11v11.log.gz`, 305.6 s
//! recorded, 8 cameras, tracker, referee): its recorded content is played [`COPIES`] times
//! back to back, every receive time and every time inside the payloads (vision `t_capture`,
//! `t_sent`; tracker `timestamp`, kicked-ball times; referee packet, command and event times)
//! and every frame number shifted, so the result reads as one continuous 30-minute log. It is
//! written gzip-compressed to a temporary directory.
//!
//! Run with `cargo bench --bench report`; the figures are written to
//! `docs/benchmarks/report.md` (give `REPORT_BENCH_OUT=PATH` to write elsewhere).

mod common;

use std::fmt::Write as _;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use prost::Message as _;
use ssl_skills::input::log_format::type_id;
use ssl_skills::input::{LogWriter, OpenOptions, WriteOptions, open};
use ssl_skills::proto::{Referee, SslWrapperPacket, TrackerWrapperPacket};

/// Copies of the reference match's recorded content: 6 × 305.6 s ≈ 30.6 min.
const COPIES: u32 = 6;
/// Timed runs of each command (the median is reported).
const RUNS: usize = 3;

/// Shifts every time in a payload by `shift_s` seconds and frame numbers by `frames`.
fn shift_payload(type_id_: i32, payload: &[u8], shift_s: f64, frames: u32) -> Vec<u8> {
    let shift_us = (shift_s * 1e6) as u64;
    match type_id_ {
        type_id::VISION_2014 | type_id::VISION_2010 => match SslWrapperPacket::decode(payload) {
            // Type-2 geometry is the legacy layout: copied as it is.
            Ok(mut packet) if type_id_ == type_id::VISION_2014 || packet.geometry.is_none() => {
                if let Some(d) = &mut packet.detection {
                    d.t_capture = d.t_capture.map(|t| t + shift_s);
                    d.t_sent = d.t_sent.map(|t| t + shift_s);
                    d.t_capture_camera = d.t_capture_camera.map(|t| t + shift_s);
                    d.frame_number = d.frame_number.map(|n| n.wrapping_add(frames));
                }
                packet.encode_to_vec()
            }
            _ => payload.to_vec(),
        },
        type_id::TRACKER => match TrackerWrapperPacket::decode(payload) {
            Ok(mut packet) => {
                if let Some(f) = &mut packet.tracked_frame {
                    f.timestamp = f.timestamp.map(|t| t + shift_s);
                    f.frame_number = f.frame_number.map(|n| n.wrapping_add(frames));
                    if let Some(k) = &mut f.kicked_ball {
                        k.start_timestamp = k.start_timestamp.map(|t| t + shift_s);
                        k.stop_timestamp = k.stop_timestamp.map(|t| t + shift_s);
                    }
                }
                packet.encode_to_vec()
            }
            Err(_) => payload.to_vec(),
        },
        type_id::REFEREE => match Referee::decode(payload) {
            Ok(mut packet) => {
                packet.packet_timestamp = packet.packet_timestamp.map(|t| t + shift_us);
                packet.command_timestamp = packet.command_timestamp.map(|t| t + shift_us);
                for event in &mut packet.game_events {
                    event.created_timestamp = event.created_timestamp.map(|t| t + shift_us);
                }
                packet.encode_to_vec()
            }
            Err(_) => payload.to_vec(),
        },
        _ => payload.to_vec(),
    }
}

/// Writes the 30-minute game to `out`; returns its recorded seconds.
fn generate(reference: &Path, out: &Path) -> f64 {
    let mut records = Vec::new();
    let mut input = open(reference, OpenOptions::default()).expect("the reference log opens");
    while let Some(record) = input.next_record() {
        if record.type_id != type_id::INDEX {
            records.push(record);
        }
    }
    let first = records.first().map_or(0, |r| r.receive_ns);
    let last = records.last().map_or(0, |r| r.receive_ns);
    // One copy spans first..last plus a second of silence.
    let span_ns = last - first + 1_000_000_000;
    let file = BufWriter::new(File::create(out).expect("create the game"));
    let mut writer = LogWriter::new(
        file,
        WriteOptions {
            gzip: true,
            ..WriteOptions::default()
        },
    )
    .expect("write the header");
    for copy in 0..COPIES {
        let shift_ns = span_ns * i64::from(copy);
        let shift_s = shift_ns as f64 / 1e9;
        let frames = copy * 40_000;
        for record in &records {
            let payload = if copy == 0 {
                record.payload.clone()
            } else {
                shift_payload(record.type_id, &record.payload, shift_s, frames)
            };
            writer
                .write_record(record.receive_ns + shift_ns, record.type_id, &payload)
                .expect("write a record");
        }
    }
    writer.finish().expect("finish the game");
    305.6 * f64::from(COPIES)
}

/// Median wall time of `RUNS` runs of a command with its standard output discarded.
fn time(program: &str, args: &[&str]) -> f64 {
    let mut times: Vec<f64> = (0..RUNS)
        .map(|_| {
            let start = Instant::now();
            let status = Command::new(program)
                .args(args)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status()
                .expect("the command runs");
            assert!(
                matches!(status.code(), Some(0 | 3)),
                "{program} {args:?}: {status}"
            );
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[RUNS / 2]
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().expect("a temporary directory");
    let game = dir.path().join("game-30min.log.gz");
    let recorded_s = generate(
        &root.join("fixtures/reference-logs/match-11v11.log.gz"),
        &game,
    );
    let game_str = game.to_str().expect("a UTF-8 path");
    let compressed = std::fs::metadata(&game).map(|m| m.len()).unwrap_or(0);
    let inflated = {
        let mut decoder = flate2::read::GzDecoder::new(File::open(&game).expect("open the game"));
        std::io::copy(&mut decoder, &mut std::io::sink()).expect("inflate the game")
    };
    let zcat = time("zcat", &[game_str]);
    let binary = env!("CARGO_BIN_EXE_ssl-skills");
    let report = time(binary, &["--quiet", "report", "--format", "json", game_str]);
    // What the timed command produced: the possessions it labelled (the reference match has
    // 56, so about COPIES × 56 show that every copy was analysed).
    let json = Command::new(binary)
        .args([
            "--quiet", "report", "--format", "json", "--by", "team", game_str,
        ])
        .output()
        .expect("report runs");
    let rows: serde_json::Value = serde_json::from_slice(&json.stdout).expect("report JSON");
    let possessions: u64 = rows
        .as_array()
        .into_iter()
        .flatten()
        .filter(|r| r["skill"] == "overall")
        .filter_map(|r| r["uses"].as_u64())
        .sum();
    let mb = |bytes: u64, s: f64| bytes as f64 / 1e6 / s;
    let date = common::date();
    let cpu = common::cpu_model();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut text = String::new();
    let _ = writeln!(text, "# `report` end to end beside `zcat`\n");
    let _ = writeln!(
        text,
        "Generated by `cargo bench --bench report` (benches/report.rs) on {date}, {cpu}, {cores} \
         cores. Input: the reference match's recorded content played {COPIES} times (times \
         and frame numbers shifted), {recorded_s:.0} s ≈ {:.1} min of an 11 v 11 Division A game \
         with 8 cameras, tracker and referee; {:.1} MB gzip, {:.1} MB inflated. Median of \
         {RUNS} runs each, release build.\n",
        recorded_s / 60.0,
        compressed as f64 / 1e6,
        inflated as f64 / 1e6
    );
    let _ = writeln!(
        text,
        "| command | seconds | MB/s (inflated) | MB/s (gzip) | × zcat |"
    );
    let _ = writeln!(text, "|---|---:|---:|---:|---:|");
    for (name, seconds) in [
        ("`zcat game.log.gz > /dev/null`", zcat),
        ("`ssl-skills report --format json game.log.gz`", report),
    ] {
        let _ = writeln!(
            text,
            "| {name} | {seconds:.2} | {:.1} | {:.1} | {:.2} |",
            mb(inflated, seconds),
            mb(compressed, seconds),
            seconds / zcat
        );
    }
    let _ = writeln!(
        text,
        "\n`report` labelled {possessions} possessions (the reference match has 56; × {COPIES} = \
         {}). Target: `report` within 2× of plain inflation. For one file, inflation runs on a second \
         core ahead of decoding and labelling; several files are labelled in parallel, one per \
         core.",
        56 * COPIES
    );
    print!("{text}");
    let out = std::env::var_os("REPORT_BENCH_OUT")
        .map_or_else(|| root.join("docs/benchmarks/report.md"), PathBuf::from);
    if let Some(parent) = out.parent() {
        std::fs::create_dir_all(parent).expect("create docs/benchmarks");
    }
    std::fs::write(&out, text).expect("write the benchmark page");
}
