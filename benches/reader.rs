//! Reader throughput: framing alone and framing + protobuf decoding, for plain and gzip logs,
//! beside inflation alone (the floor for `.log.gz`), and gzip decoding with inflation on a second
//! thread as `open` does it. Inputs are generated at run time: a
//! 11-vs-11, 8-camera game of vision packets (60 Hz per camera), referee at 10 Hz and one
//! tracker source at 60 Hz.
//!
//! Run with `cargo bench --bench reader`; figures go to `docs/benchmarks/reader.md`.

use std::io::Read;
use std::sync::Arc;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use prost::Message as _;
use ssl_skills::input::read_ahead::ReadAhead;
use ssl_skills::input::{LogReader, LogWriter, WriteOptions, message::decode_payload};
use ssl_skills::proto::{
    Referee, RobotId, SslDetectionBall, SslDetectionFrame, SslDetectionRobot, SslWrapperPacket,
    TrackedFrame, TrackedRobot, TrackerWrapperPacket, Vector2, referee::TeamInfo,
};

/// Seconds of game generated per benchmark input.
const GAME_SECONDS: u32 = 60;
const CAMERAS: u32 = 8;
const ROBOTS_PER_TEAM: u32 = 11;

fn robot(i: u32, t: f32) -> SslDetectionRobot {
    SslDetectionRobot {
        confidence: Some(0.9),
        robot_id: Some(i % ROBOTS_PER_TEAM),
        x: Some(-5000.0 + 450.0 * i as f32 + 300.0 * t.sin()),
        y: Some(-3000.0 + 270.0 * i as f32 + 200.0 * t.cos()),
        orientation: Some(t + i as f32),
        pixel_x: Some(100.0 + i as f32),
        pixel_y: Some(200.0 + i as f32),
        height: Some(150.0),
    }
}

/// Encoded records of a synthetic game.
fn game_records() -> Vec<(i64, i32, Vec<u8>)> {
    let mut records = Vec::new();
    let start_ns = 1_700_000_000_000_000_000i64;
    let frames = GAME_SECONDS * 60;
    for frame in 0..frames {
        let t = frame as f32 / 60.0;
        for camera in 0..CAMERAS {
            // Each camera sees the robots of its column (≈ a quarter of each team).
            let seen: Vec<u32> = (0..ROBOTS_PER_TEAM * 2)
                .filter(|i| i % CAMERAS == camera || (i + 1) % CAMERAS == camera)
                .collect();
            let (yellow, blue): (Vec<u32>, Vec<u32>) =
                seen.into_iter().partition(|i| *i < ROBOTS_PER_TEAM);
            let packet = SslWrapperPacket {
                detection: Some(SslDetectionFrame {
                    frame_number: Some(frame),
                    t_capture: Some(f64::from(t)),
                    t_sent: Some(f64::from(t) + 0.003),
                    t_capture_camera: None,
                    camera_id: Some(camera),
                    balls: if camera == frame % CAMERAS {
                        vec![SslDetectionBall {
                            confidence: Some(0.95),
                            area: Some(80),
                            x: Some(100.0 * t),
                            y: Some(50.0 * t),
                            z: None,
                            pixel_x: Some(10.0),
                            pixel_y: Some(20.0),
                        }]
                    } else {
                        Vec::new()
                    },
                    robots_yellow: yellow.iter().map(|&i| robot(i, t)).collect(),
                    robots_blue: blue.iter().map(|&i| robot(i, t)).collect(),
                }),
                geometry: None,
                source: None,
            };
            let at = start_ns + i64::from(frame) * 16_666_667 + i64::from(camera) * 2_000_000;
            records.push((at, 4, packet.encode_to_vec()));
        }
        let at = start_ns + i64::from(frame) * 16_666_667 + 9_000_000;
        let tracked = TrackerWrapperPacket {
            uuid: Some("3f1c5b9e-bench".into()),
            source_name: Some("bench".into()),
            tracked_frame: Some(TrackedFrame {
                frame_number: Some(frame),
                timestamp: Some(f64::from(t)),
                robots: (0..ROBOTS_PER_TEAM * 2)
                    .map(|i| TrackedRobot {
                        robot_id: Some(RobotId {
                            id: Some(i % ROBOTS_PER_TEAM),
                            team: Some(1 + (i / ROBOTS_PER_TEAM) as i32),
                        }),
                        pos: Some(Vector2 {
                            x: Some(i as f32),
                            y: Some(t),
                        }),
                        orientation: Some(t),
                        vel: Some(Vector2 {
                            x: Some(0.5),
                            y: Some(0.1),
                        }),
                        vel_angular: Some(0.0),
                        visibility: Some(1.0),
                    })
                    .collect(),
                ..TrackedFrame::default()
            }),
        };
        records.push((at, 5, tracked.encode_to_vec()));
        if frame % 6 == 0 {
            let team = |name: &str| TeamInfo {
                name: Some(name.into()),
                score: Some(0),
                ..TeamInfo::default()
            };
            let referee = Referee {
                packet_timestamp: Some(frame as u64),
                stage: Some(1),
                command: Some(2),
                command_counter: Some(3),
                yellow: Some(team("Yellow")),
                blue: Some(team("Blue")),
                ..Referee::default()
            };
            records.push((at + 1_000_000, 3, referee.encode_to_vec()));
        }
    }
    records
}

fn encode(records: &[(i64, i32, Vec<u8>)], gzip: bool) -> Vec<u8> {
    let mut writer =
        LogWriter::new(Vec::new(), WriteOptions { gzip, index: false }).expect("header");
    for (t, ty, payload) in records {
        writer.write_record(*t, *ty, payload).expect("in memory");
    }
    writer.finish().expect("in memory")
}

fn bench_reader(c: &mut Criterion) {
    let records = game_records();
    let plain = encode(&records, false);
    let gzip = encode(&records, true);
    let count = records.len() as u64;
    eprintln!(
        "input: {count} messages, {} plain bytes, {} gzip bytes",
        plain.len(),
        gzip.len()
    );

    let mut group = c.benchmark_group("reader/plain");
    group.sample_size(20);
    group.throughput(Throughput::Bytes(plain.len() as u64));
    group.bench_function("frame", |b| {
        b.iter(|| assert_eq!(frame_all(plain_reader(&plain)), count))
    });
    group.bench_function("decode", |b| {
        b.iter(|| assert_eq!(decode_all(plain_reader(&plain)), count))
    });
    group.throughput(Throughput::Elements(count));
    group.bench_function("decode_messages", |b| {
        b.iter(|| decode_all(plain_reader(&plain)))
    });
    group.finish();

    let mut group = c.benchmark_group("reader/gzip");
    group.sample_size(10);
    group.throughput(Throughput::Bytes(plain.len() as u64));
    group.bench_function("inflate_only", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(plain.len());
            flate2::read::MultiGzDecoder::new(gzip.as_slice())
                .read_to_end(&mut out)
                .expect("valid gzip");
            out.len()
        });
    });
    group.bench_function("frame", |b| {
        b.iter(|| assert_eq!(frame_all(gzip_reader(&gzip)), count))
    });
    group.bench_function("decode", |b| {
        b.iter(|| assert_eq!(decode_all(gzip_reader(&gzip)), count))
    });
    let shared: Arc<[u8]> = gzip.as_slice().into();
    group.bench_function("decode_read_ahead", |b| {
        b.iter(|| assert_eq!(decode_all(read_ahead_reader(&shared)), count))
    });
    group.finish();
}

fn plain_reader(bytes: &[u8]) -> LogReader<&[u8]> {
    LogReader::new(bytes, false).expect("header")
}

fn gzip_reader(bytes: &[u8]) -> LogReader<impl Read + '_> {
    let decoder =
        std::io::BufReader::with_capacity(256 << 10, flate2::read::MultiGzDecoder::new(bytes));
    LogReader::new(decoder, true).expect("header")
}

/// Inflation on a second thread, as `ssl_skills::input::open` reads a `.log.gz`.
fn read_ahead_reader(bytes: &Arc<[u8]>) -> LogReader<ReadAhead> {
    let decoder = flate2::read::MultiGzDecoder::new(std::io::Cursor::new(bytes.clone()));
    LogReader::new(ReadAhead::spawn(decoder).expect("thread"), true).expect("header")
}

/// Frames every record into one reused buffer; returns how many there were.
fn frame_all(mut reader: LogReader<impl Read>) -> u64 {
    let mut payload = Vec::new();
    let mut n = 0u64;
    while let Ok(Some(_)) = reader.read_into(&mut payload) {
        n += 1;
    }
    n
}

/// Frames and decodes every record into one reused payload buffer, as `MessageStream` does;
/// returns how many decoded.
fn decode_all(mut reader: LogReader<impl Read>) -> u64 {
    let mut payload = Vec::new();
    let mut n = 0u64;
    while let Ok(Some(header)) = reader.read_into(&mut payload) {
        n += u64::from(decode_payload(header, &payload).is_ok());
    }
    n
}

criterion_group!(benches, bench_reader);
criterion_main!(benches);
