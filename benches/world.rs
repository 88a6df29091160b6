//! World-model benchmark: the vision path (8 cameras at 60 Hz, 11 v 11, one ball) on a
//! synthetic detection stream generated at run time. Throughput is in frames (60 Hz) per
//! second; a 30-minute game is 108 000 frames.
//!
//! Run with `cargo bench --bench world` (only for performance work).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ssl_skills::error::Position;
use ssl_skills::input::{LogMessage, Message};
use ssl_skills::proto::{SslDetectionBall, SslDetectionFrame, SslDetectionRobot, SslWrapperPacket};
use ssl_skills::world::{FrameBuilder, SourceChoice, WorldConfig};

/// Seconds of game generated (the result is extrapolated to 30 minutes in the docs).
const SECONDS: u32 = 60;
const CAMERAS: u32 = 8;
const ROBOTS_PER_TEAM: u32 = 11;

/// A deterministic noise source.
struct Lcg(u64);
impl Lcg {
    fn noise(&mut self, scale: f32) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * scale
    }
}

/// The camera (4 columns × 2 rows over 12 × 9 m plus 150 mm overlaps) sees (x, y) in mm.
fn sees(camera: u32, x: f32, y: f32) -> bool {
    let (col, row) = ((camera % 4) as f32, (camera / 4) as f32);
    let (x0, y0) = (-6300.0 + col * 3150.0, -4800.0 + row * 4800.0);
    x >= x0 - 150.0 && x <= x0 + 3150.0 + 150.0 && y >= y0 - 150.0 && y <= y0 + 4800.0 + 150.0
}

fn stream() -> Vec<LogMessage> {
    let epoch_ns: i64 = 1_760_000_000_000_000_000;
    let mut lcg = Lcg(1);
    let mut messages = Vec::new();
    let frames_per_camera = SECONDS * 60;
    for frame in 0..frames_per_camera {
        for camera in 0..CAMERAS {
            let t = f64::from(frame) / 60.0 + f64::from(camera) * 0.002;
            let robot = |team: u32, id: u32, lcg: &mut Lcg| {
                let phase = f64::from(team * 11 + id);
                let x = (4500.0 * (0.3 * t + phase).sin()) as f32;
                let y = (3500.0 * (0.2 * t + 2.0 * phase).cos()) as f32;
                SslDetectionRobot {
                    confidence: Some(0.9),
                    robot_id: Some(id),
                    x: Some(x + lcg.noise(10.0)),
                    y: Some(y + lcg.noise(10.0)),
                    orientation: Some((0.5 * t + phase) as f32 % 3.0 + lcg.noise(0.07)),
                    pixel_x: Some(0.0),
                    pixel_y: Some(0.0),
                    height: Some(150.0),
                }
            };
            let mut yellow = Vec::new();
            let mut blue = Vec::new();
            for id in 0..ROBOTS_PER_TEAM {
                for (team, list) in [(0, &mut yellow), (1, &mut blue)] {
                    let r = robot(team, id, &mut lcg);
                    if sees(camera, r.x(), r.y()) {
                        list.push(r);
                    }
                }
            }
            let (bx, by) = (
                (3000.0 * (0.7 * t).sin()) as f32,
                (2000.0 * (0.5 * t).sin()) as f32,
            );
            let balls = if sees(camera, bx, by) {
                vec![SslDetectionBall {
                    confidence: Some(0.9),
                    area: Some(80),
                    x: Some(bx + lcg.noise(7.0)),
                    y: Some(by + lcg.noise(7.0)),
                    z: None,
                    pixel_x: Some(0.0),
                    pixel_y: Some(0.0),
                }]
            } else {
                Vec::new()
            };
            let t_capture = epoch_ns as f64 / 1e9 + t;
            let packet = SslWrapperPacket {
                detection: Some(SslDetectionFrame {
                    frame_number: Some(frame),
                    t_capture: Some(t_capture),
                    t_sent: Some(t_capture + 0.003),
                    t_capture_camera: None,
                    camera_id: Some(camera),
                    balls,
                    robots_yellow: yellow,
                    robots_blue: blue,
                }),
                geometry: None,
                source: None,
            };
            messages.push(LogMessage {
                position: Position::default(),
                receive_ns: epoch_ns + (t * 1e9) as i64 + 4_000_000,
                message: Message::Vision2014(Box::new(packet)),
            });
        }
    }
    messages.sort_by_key(|m| m.receive_ns);
    messages
}

fn run(messages: &[LogMessage], config: &WorldConfig) -> u64 {
    let mut builder = FrameBuilder::new(config.clone());
    let mut frames = 0;
    for message in messages {
        builder.push(message);
        while builder.pop_frame().is_some() {
            frames += 1;
        }
    }
    builder.finish();
    while builder.pop_frame().is_some() {
        frames += 1;
    }
    frames
}

fn world(c: &mut Criterion) {
    let messages = stream();
    let config = WorldConfig {
        source: SourceChoice::Vision,
        ..Default::default()
    };
    let frames = run(&messages, &config);
    let mut group = c.benchmark_group("world/vision");
    group.sample_size(10);
    group.throughput(Throughput::Elements(frames));
    group.bench_function(format!("8cam-11v11/{SECONDS}s"), |b| {
        b.iter(|| run(&messages, &config))
    });
    group.finish();
}

criterion_group!(benches, world);
criterion_main!(benches);
