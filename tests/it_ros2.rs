//! ROS 2 recordings (rosbag2 MCAP, CDR messages): the A-Team and CON-SAI sample recordings in
//! `fixtures/ros2/` against their truth sidecars and against the SSL logs they were made from,
//! message by message, frame by frame and kick by kick.
//!
//! Tolerances, from how each bridge stores values:
//! - CON-SAI copies the protobuf values raw (mm, rad, s as float64): everything is compared
//!   exactly.
//! - The A-Team bridge scales lengths by the float32 constant 1e-3 in float32 arithmetic; we
//!   divide by the same constant and round to float32. Each of the two roundings is at most half
//!   a float32 ulp, so a length comes back within one ulp: |Δ| ≤ f32::EPSILON · |x|.
//! - A-Team orientations pass through a float64 quaternion: within one float32 ulp of the angle.
//! - A-Team times are `int64(t · 1e9)` ns, read back as float64 seconds: within 1 ns plus the
//!   float64 rounding of a Unix time in seconds (ulp 2.4e-7 s at 1.75e9 s): |Δ| ≤ 1e-6 s.

use std::path::{Path, PathBuf};

use ssl_skills::config::Config;
use ssl_skills::error::Diagnostics;
use ssl_skills::events::Event;
use ssl_skills::input::mcap_reader::records_from_bytes;
use ssl_skills::input::summary::ChannelSummary;
use ssl_skills::input::{Message, MessageStream, OpenOptions, TimeWindow, open};
use ssl_skills::pipeline::detect_events;
use ssl_skills::proto::{SslDetectionFrame, SslDetectionRobot, SslWrapperPacket};
use ssl_skills::world::{Frame, FrameBuilder, config::SourceChoice};

use crate::common::{code, fixture, reference, run};

fn ros2(name: &str) -> PathBuf {
    fixture("ros2").join(name)
}

const ATEAM: &str = "ateam-match-11v11-60s.mcap";
const CONSAI: &str = "consai-short-6v6.mcap";
/// The A-Team recording holds the first 60 s of this log (its sidecar's `source.window`).
const ATEAM_SOURCE_S: f64 = 60.0;

fn truth(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(ros2(&format!("{name}.truth.json"))).expect("truth");
    serde_json::from_str(&text).expect("truth JSON")
}

/// The messages of an input (vision 2014 and referee only), with receive times.
fn messages(path: &Path, window: TimeWindow) -> (Vec<(i64, Message)>, u64) {
    let options = OpenOptions {
        window,
        ..OpenOptions::default()
    };
    let mut stream = MessageStream::new(open(path, options).expect("opens"));
    let kept = stream
        .by_ref()
        .filter(|m| matches!(m.message, Message::Vision2014(_) | Message::Referee(_)))
        .map(|m| (m.receive_ns, m.message))
        .collect();
    let skipped = stream.records().diagnostics().skipped_messages;
    (kept, skipped)
}

fn source_window(name: &str) -> (PathBuf, TimeWindow) {
    if name == ATEAM {
        (
            reference("match-11v11.log.gz"),
            TimeWindow {
                from_s: None,
                to_s: Some(ATEAM_SOURCE_S),
            },
        )
    } else {
        (reference("short-6v6.log"), TimeWindow::default())
    }
}

#[test]
fn info_counts_per_topic_and_type_equal_the_truth() {
    for name in [ATEAM, CONSAI] {
        let truth = truth(name);
        let path = ros2(name);
        let output = run(&["info", "--format", "json", path.to_str().unwrap()]);
        assert_eq!(
            code(&output),
            0,
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let info: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
        let channels = info["channels"].as_array().expect("channels");
        let topics = truth["topics"].as_object().unwrap();
        assert_eq!(channels.len(), topics.len(), "{name}");
        for channel in channels {
            let topic = channel["topic"].as_str().unwrap();
            let expected = &topics[topic];
            assert_eq!(channel["schema"], expected["type"], "{name} {topic}");
            assert_eq!(channel["messages"], expected["count"], "{name} {topic}");
            assert_eq!(channel["used"], true, "{name} {topic}");
        }
        let by_type = &info["messages"]["by_type"];
        let converted = &truth["ssl_messages_by_type"];
        assert_eq!(
            by_type["vision_2014"],
            converted["vision_2014"]["converted"]
        );
        assert_eq!(by_type["referee"], converted["referee"]["converted"]);
        assert_eq!(info["messages"]["total"], truth["message_count"], "{name}");
        let content = &truth["content"];
        assert_eq!(
            info["messages"]["geometry_packets"], content["geometry_packets"],
            "{name}"
        );
        let cameras: Vec<String> = info["cameras"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.to_string())
            .collect();
        let expected: Vec<&String> = content["cameras"].as_object().unwrap().keys().collect();
        assert_eq!(cameras.len(), expected.len(), "{name}");
        assert!(info["field"].is_object(), "{name}: geometry read");
    }
}

fn within(a: f32, b: f32, what: &str) {
    let tolerance = f32::EPSILON * a.abs().max(b.abs());
    assert!((a - b).abs() <= tolerance, "{what}: {a} vs {b}");
}

fn angle_within(a: f32, b: f32, what: &str) {
    let mut d = f64::from(a) - f64::from(b);
    while d > std::f64::consts::PI {
        d -= std::f64::consts::TAU;
    }
    while d < -std::f64::consts::PI {
        d += std::f64::consts::TAU;
    }
    let tolerance = f64::from(f32::EPSILON) * f64::from(a.abs().max(b.abs()).max(1.0));
    assert!(d.abs() <= tolerance, "{what}: {a} vs {b}");
}

fn bits(x: Option<f32>) -> Option<u32> {
    x.map(f32::to_bits)
}

/// Messages as (receive time, protobuf bytes): compares NaNs by their bits.
fn encoded(messages: &[(i64, Message)]) -> Vec<(i64, Vec<u8>)> {
    use prost::Message as _;
    messages
        .iter()
        .map(|(t, m)| {
            let bytes = match m {
                Message::Vision2014(p) => p.encode_to_vec(),
                Message::Referee(p) => p.encode_to_vec(),
                other => panic!("unexpected {other:?}"),
            };
            (*t, bytes)
        })
        .collect()
}

fn same_robots(ros: &[SslDetectionRobot], log: &[SslDetectionRobot], what: &str) {
    assert_eq!(ros.len(), log.len(), "{what}: robot count");
    for (r, l) in ros.iter().zip(log) {
        assert_eq!(r.robot_id, l.robot_id, "{what}");
        within(r.x(), l.x(), what);
        within(r.y(), l.y(), what);
        angle_within(r.orientation(), l.orientation(), what);
        // Bit-equal: confidences may be NaN.
        assert_eq!(bits(r.confidence), bits(l.confidence), "{what}");
        assert_eq!(r.pixel_x, l.pixel_x, "{what}");
        assert_eq!(r.height(), l.height(), "{what}");
    }
}

fn same_detection(ros: &SslDetectionFrame, log: &SslDetectionFrame, what: &str) {
    assert_eq!(ros.frame_number, log.frame_number, "{what}");
    assert_eq!(ros.camera_id, log.camera_id, "{what}");
    assert!((ros.t_capture() - log.t_capture()).abs() <= 1e-6, "{what}");
    assert!((ros.t_sent() - log.t_sent()).abs() <= 1e-6, "{what}");
    assert_eq!(ros.balls.len(), log.balls.len(), "{what}: balls");
    for (r, l) in ros.balls.iter().zip(&log.balls) {
        within(r.x(), l.x(), what);
        within(r.y(), l.y(), what);
        assert_eq!(bits(r.confidence), bits(l.confidence), "{what}");
    }
    same_robots(&ros.robots_yellow, &log.robots_yellow, what);
    same_robots(&ros.robots_blue, &log.robots_blue, what);
}

/// The A-Team recording against the first 60 s of its source log: every vision packet and
/// referee message, in order, same receive time, same values.
#[test]
fn ateam_messages_equal_the_source_log() {
    let (ros, ros_skipped) = messages(&ros2(ATEAM), TimeWindow::default());
    assert_eq!(ros_skipped, 0);
    let (path, window) = source_window(ATEAM);
    let (log, _) = messages(&path, window);
    assert_eq!(ros.len(), log.len());
    let mut geometry = 0;
    for (i, ((rt, rm), (lt, lm))) in ros.iter().zip(&log).enumerate() {
        let what = format!("message {i}");
        assert_eq!(rt, lt, "{what}: receive time");
        match (rm, lm) {
            (Message::Vision2014(r), Message::Vision2014(l)) => {
                match (&r.detection, &l.detection) {
                    (Some(rd), Some(ld)) => same_detection(rd, ld, &what),
                    (None, None) => {}
                    _ => panic!("{what}: detection present in one only"),
                }
                assert_eq!(r.geometry.is_some(), l.geometry.is_some(), "{what}");
                if let (Some(rg), Some(lg)) = (&r.geometry, &l.geometry) {
                    geometry += 1;
                    let (rf, lf) = (rg.field.as_ref().unwrap(), lg.field.as_ref().unwrap());
                    assert_eq!(rf.field_length, lf.field_length, "{what}");
                    assert_eq!(rf.field_width, lf.field_width, "{what}");
                    assert_eq!(rf.goal_width, lf.goal_width, "{what}");
                    assert_eq!(rf.penalty_area_depth, lf.penalty_area_depth, "{what}");
                    assert_eq!(rf.field_lines.len(), lf.field_lines.len(), "{what}");
                    for (a, b) in rf.field_lines.iter().zip(&lf.field_lines) {
                        assert_eq!(a.name, b.name);
                        let (a1, b1) = (a.p1.as_ref().unwrap(), b.p1.as_ref().unwrap());
                        within(a1.x(), b1.x(), &what);
                        within(a1.y(), b1.y(), &what);
                        within(a.thickness(), b.thickness(), &what);
                    }
                    assert_eq!(rg.calib.len(), lg.calib.len(), "{what}");
                    for (a, b) in rg.calib.iter().zip(&lg.calib) {
                        assert_eq!(a.camera_id, b.camera_id);
                        assert_eq!((a.q0, a.q1, a.q2, a.q3), (b.q0, b.q1, b.q2, b.q3));
                        within(a.tz(), b.tz(), &what);
                        assert_eq!(a.focal_length, b.focal_length);
                    }
                }
            }
            (Message::Referee(r), Message::Referee(l)) => {
                assert_eq!(r.stage, l.stage, "{what}");
                assert_eq!(r.command, l.command, "{what}");
                assert_eq!(r.command_counter, l.command_counter, "{what}");
                assert_eq!(r.packet_timestamp, l.packet_timestamp, "{what}");
                assert_eq!(r.command_timestamp, l.command_timestamp, "{what}");
                assert_eq!(r.stage_time_left, l.stage_time_left, "{what}");
                // The bridge's TeamInfo has no hull colour.
                let carried = |team: &Option<ssl_skills::proto::referee::TeamInfo>| {
                    team.clone().map(|mut t| {
                        t.hull_color = None;
                        t
                    })
                };
                assert_eq!(r.yellow, carried(&l.yellow), "{what}: yellow team info");
                assert_eq!(r.blue, carried(&l.blue), "{what}: blue team info");
                assert_eq!(
                    r.current_action_time_remaining,
                    l.current_action_time_remaining
                );
                assert_eq!(r.next_command, l.next_command, "{what}");
                assert_eq!(
                    r.blue_team_on_positive_half, l.blue_team_on_positive_half,
                    "{what}"
                );
                assert_eq!(r.source_identifier, l.source_identifier, "{what}");
                assert_eq!(r.match_type, l.match_type, "{what}");
                match (&r.designated_position, &l.designated_position) {
                    (Some(a), Some(b)) => {
                        // mm / 1e3 in float32, then × 1e3: two float32 roundings.
                        within(a.x(), b.x(), &what);
                        within(a.y(), b.y(), &what);
                    }
                    (None, None) => {}
                    _ => panic!("{what}: designated position in one only"),
                }
                assert_eq!(r.game_events, l.game_events, "{what}: game events");
            }
            _ => panic!("{what}: different kinds"),
        }
    }
    assert_eq!(geometry, 60);
}

/// The CON-SAI recording against its source log: CON-SAI copies values raw, so every carried
/// field is equal exactly.
#[test]
fn consai_messages_equal_the_source_log() {
    let (ros, ros_skipped) = messages(&ros2(CONSAI), TimeWindow::default());
    assert_eq!(ros_skipped, 0);
    let (path, window) = source_window(CONSAI);
    let (log, _) = messages(&path, window);
    assert_eq!(ros.len(), log.len());
    for (i, ((rt, rm), (lt, lm))) in ros.iter().zip(&log).enumerate() {
        let what = format!("message {i}");
        assert_eq!(rt, lt, "{what}: receive time");
        match (rm, lm) {
            (Message::Vision2014(r), Message::Vision2014(l)) => {
                let expected = SslWrapperPacket {
                    // One ROS message per part: a packet with both would be two messages.
                    detection: l.detection.clone().map(|mut d| {
                        d.t_capture_camera = None;
                        d
                    }),
                    geometry: l.geometry.clone().map(|mut g| {
                        if let Some(f) = g.field.as_mut() {
                            // CON-SAI's GeometryFieldSize ends at penalty_area_width.
                            *f = ssl_skills::proto::SslGeometryFieldSize {
                                center_circle_radius: None,
                                line_thickness: None,
                                goal_center_to_penalty_mark: None,
                                goal_height: None,
                                ball_radius: None,
                                max_robot_radius: None,
                                boundary_width_goal_line: None,
                                goal_substitution_area_width: None,
                                ..f.clone()
                            };
                        }
                        g
                    }),
                    source: None,
                };
                // The bridge's GeometryData leaves `models` empty.
                let expected = SslWrapperPacket {
                    geometry: expected
                        .geometry
                        .map(|g| ssl_skills::proto::SslGeometryData { models: None, ..g }),
                    ..expected
                };
                use prost::Message as _;
                assert_eq!(r.encode_to_vec(), expected.encode_to_vec(), "{what}: {r:?}");
            }
            (Message::Referee(r), Message::Referee(l)) => {
                assert_eq!(r.stage, l.stage, "{what}");
                assert_eq!(r.command, l.command, "{what}");
                assert_eq!(r.command_counter, l.command_counter, "{what}");
                assert_eq!(r.packet_timestamp, l.packet_timestamp, "{what}");
                assert_eq!(r.command_timestamp, l.command_timestamp, "{what}");
                assert_eq!(r.designated_position, l.designated_position, "{what}");
                assert_eq!(r.next_command, l.next_command, "{what}");
                for (a, b) in [(&r.yellow, &l.yellow), (&r.blue, &l.blue)] {
                    let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
                    assert_eq!(a.name, b.name, "{what}");
                    assert_eq!(a.score, b.score, "{what}");
                    assert_eq!(a.goalkeeper, b.goalkeeper, "{what}");
                    assert_eq!(a.yellow_card_times, b.yellow_card_times, "{what}");
                    assert_eq!(a.timeouts, b.timeouts, "{what}");
                    assert_eq!(a.foul_counter, b.foul_counter, "{what}");
                    assert_eq!(a.can_place_ball, b.can_place_ball, "{what}");
                }
                assert!(r.game_events.is_empty(), "CON-SAI carries no game events");
            }
            _ => panic!("{what}: different kinds"),
        }
    }
}

fn vision_config() -> Config {
    let mut config = Config::default();
    config.world.source = SourceChoice::Vision;
    config
}

fn frames(path: &Path, window: TimeWindow) -> Vec<Frame> {
    let config = vision_config();
    let options = OpenOptions {
        window,
        ..OpenOptions::default()
    };
    let mut builder = FrameBuilder::new(config.world.clone());
    let mut out = Vec::new();
    for message in MessageStream::new(open(path, options).expect("opens")) {
        builder.push(&message);
        while let Some(frame) = builder.pop_frame() {
            out.push(frame);
        }
    }
    builder.finish();
    while let Some(frame) = builder.pop_frame() {
        out.push(frame);
    }
    out
}

/// Frames on the vision path: same times, robots, referee states; positions within the float
/// precision the bridge keeps (exactly for CON-SAI). The filters average their inputs, so an
/// input error of one float32 ulp of a field coordinate (≤ 1 µm at 9 m) stays below 10 µm.
#[test]
fn frames_equal_the_source_logs_frames_on_the_vision_path() {
    for name in [ATEAM, CONSAI] {
        let ros = frames(&ros2(name), TimeWindow::default());
        let (path, window) = source_window(name);
        let log = frames(&path, window);
        assert!(ros.len() > 1000, "{name}: {} frames", ros.len());
        assert_eq!(ros.len(), log.len(), "{name}: frame count");
        let tolerance_m = if name == CONSAI { 0.0 } else { 1e-5 };
        for (r, l) in ros.iter().zip(&log) {
            let what = format!("{name} frame at {} s", l.t_s);
            assert_eq!(r.log_time_ns, l.log_time_ns, "{what}");
            assert_eq!(r.referee, l.referee, "{what}: referee state");
            let ids = |f: &Frame| f.robots.iter().map(|x| x.key).collect::<Vec<_>>();
            assert_eq!(ids(r), ids(l), "{what}: robot ids");
            for (a, b) in r.robots.iter().zip(&l.robots) {
                let d = (a.pos - b.pos).norm();
                assert!(d <= tolerance_m, "{what}: robot {:?} {d} m apart", a.key);
            }
            match (&r.ball, &l.ball) {
                (Some(a), Some(b)) => {
                    let d = (a.pos - b.pos).norm();
                    assert!(d <= tolerance_m, "{what}: ball {d} m apart");
                }
                (None, None) => {}
                _ => panic!("{what}: ball seen in one only"),
            }
        }
    }
}

fn kicks(path: &Path, window: TimeWindow) -> Vec<(i64, ssl_skills::world::RobotKey)> {
    let options = OpenOptions {
        window,
        ..OpenOptions::default()
    };
    let run = detect_events(path, &options, &vision_config(), &mut |_, _| {}).expect("runs");
    run.events
        .iter()
        .filter_map(|e| match e {
            Event::Kick(k) => Some((k.log_time_ns, k.kicker)),
            _ => None,
        })
        .collect()
}

#[test]
fn events_find_the_same_kicks_as_on_the_source_log() {
    for name in [ATEAM, CONSAI] {
        let ros = kicks(&ros2(name), TimeWindow::default());
        let (path, window) = source_window(name);
        let log = kicks(&path, window);
        assert!(!log.is_empty(), "{name}: the source window has kicks");
        assert_eq!(ros.len(), log.len(), "{name}");
        // Kick times are extrapolated back from the filtered ball: positions within 1 µm (see
        // the frames test) at kick speeds of at least 1 m/s move them by at most 1 µs; allow
        // 10 µs. CON-SAI's values are raw copies: exact.
        let tolerance_ns = if name == CONSAI { 0 } else { 10_000 };
        for (r, l) in ros.iter().zip(&log) {
            assert_eq!(r.1, l.1, "{name}: kicker");
            assert!(
                (r.0 - l.0).abs() <= tolerance_ns,
                "{name}: {} vs {} ns",
                r.0,
                l.0
            );
        }
    }
}

#[test]
fn every_subcommand_reads_a_ros2_recording() {
    let dir = tempfile::tempdir().unwrap();
    let path = ros2(CONSAI);
    let input = path.to_str().unwrap();
    for args in [
        vec!["frames", input, "-o"],
        vec!["events", input, "-o"],
        vec!["label", input, "-o"],
    ] {
        let out = dir.path().join(format!("{}.csv", args[0]));
        let mut full = args.clone();
        full.push(out.to_str().unwrap());
        let output = run(&full);
        assert_eq!(
            code(&output),
            0,
            "{args:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.lines().count() > 1, "{args:?} wrote rows");
    }
    let output = run(&["report", input]);
    assert_eq!(
        code(&output),
        0,
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(!output.stdout.is_empty());
    // convert: to an SSL log and to a protobuf MCAP, both read back with the same messages.
    let (expected, _) = messages(&path, TimeWindow::default());
    for out in ["back.log", "back.mcap"] {
        let out = dir.path().join(out);
        let output = run(&["convert", input, out.to_str().unwrap()]);
        assert_eq!(
            code(&output),
            0,
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let (again, skipped) = messages(&out, TimeWindow::default());
        assert_eq!(skipped, 0);
        assert_eq!(encoded(&again), encoded(&expected), "{}", out.display());
    }
}

#[test]
fn topic_still_selects_among_ros2_channels() {
    let path = ros2(CONSAI);
    let options = OpenOptions {
        topics: vec!["/referee".into()],
        ..OpenOptions::default()
    };
    // Naming the referee topic keeps the vision channels (another schema) as they are.
    let all: Vec<_> = MessageStream::new(open(&path, options).unwrap()).collect();
    assert_eq!(all.len(), 15363);
}

/// One message of a rebuilt recording: topic, schema (name, encoding, data), log time, body.
struct Out {
    topic: String,
    schema: (String, String, Vec<u8>),
    log_time: u64,
    body: Vec<u8>,
}

/// The fixture `name` rewritten message by message by `edit` (which may drop, change or add
/// messages), as a new MCAP in memory.
fn rebuild(name: &str, mut edit: impl FnMut(usize, Out) -> Vec<Out>) -> Vec<u8> {
    let bytes = std::fs::read(ros2(name)).unwrap();
    let mut writer = mcap::Writer::new(std::io::Cursor::new(Vec::new())).unwrap();
    let mut channels = std::collections::HashMap::new();
    for (i, message) in mcap::MessageStream::new(&bytes).unwrap().enumerate() {
        let message = message.unwrap();
        let schema = message.channel.schema.as_ref().unwrap();
        let out = Out {
            topic: message.channel.topic.clone(),
            schema: (
                schema.name.clone(),
                schema.encoding.clone(),
                schema.data.to_vec(),
            ),
            log_time: message.log_time,
            body: message.data.to_vec(),
        };
        for out in edit(i, out) {
            let key = (out.topic.clone(), out.schema.clone());
            let channel = *channels.entry(key).or_insert_with(|| {
                let (name, encoding, data) = &out.schema;
                let schema = writer.add_schema(name, encoding, data).unwrap();
                writer
                    .add_channel(schema, &out.topic, "cdr", &Default::default())
                    .unwrap()
            });
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: 0,
                log_time: out.log_time,
                publish_time: out.log_time,
            };
            writer.write_to_known_channel(&header, &out.body).unwrap();
        }
    }
    writer.finish().unwrap();
    writer.into_inner().into_inner()
}

/// Everything read from an MCAP in memory: messages, diagnostics, channels.
type ReadBack = (Vec<(i64, Message)>, Diagnostics, Vec<ChannelSummary>);

fn read_bytes(bytes: &[u8]) -> ReadBack {
    let stream = records_from_bytes(bytes).unwrap();
    let mut messages = MessageStream::new(stream);
    let kept = messages
        .by_ref()
        .map(|m| (m.receive_ns, m.message))
        .collect();
    let stream = messages.into_records();
    let channels = stream.channels();
    (kept, stream.into_diagnostics(), channels)
}

#[test]
fn a_malformed_cdr_body_is_skipped_with_its_channel_and_position() {
    let bytes = rebuild(CONSAI, |i, mut out| {
        if i == 100 {
            out.body.truncate(out.body.len() / 2);
        }
        vec![out]
    });
    let (messages, diagnostics, _) = read_bytes(&bytes);
    assert_eq!(messages.len(), 15363 - 1);
    assert_eq!(diagnostics.skipped_messages, 1);
    let warning = diagnostics
        .warnings
        .iter()
        .find(|w| w.message.contains("ROS 2 message skipped"))
        .expect("a warning");
    assert_eq!(warning.position.map(|p| p.message), Some(100), "{warning}");
    assert!(warning.message.contains("channel /"), "{warning}");
    assert!(warning.message.contains("CDR byte"), "{warning}");
}

#[test]
fn unknown_ros_types_are_listed_and_skipped_with_a_count() {
    let odometry = (
        "nav_msgs/msg/Odometry".to_owned(),
        "ros2msg".to_owned(),
        b"float64 x\n".to_vec(),
    );
    let bytes = rebuild(CONSAI, |i, out| {
        let extra = (i % 10 == 0).then(|| Out {
            topic: "/odom".into(),
            schema: odometry.clone(),
            log_time: out.log_time,
            body: vec![0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0],
        });
        std::iter::once(out).chain(extra).collect()
    });
    let (messages, diagnostics, channels) = read_bytes(&bytes);
    assert_eq!(messages.len(), 15363);
    assert_eq!(
        diagnostics.skipped_messages, 0,
        "not lost: not ours to read"
    );
    let odom = channels
        .iter()
        .find(|c| c.topic == "/odom")
        .expect("listed");
    assert_eq!(odom.messages, 1537);
    assert!(!odom.used);
    assert!(
        diagnostics
            .warnings
            .iter()
            .any(|w| w.message.contains("/odom: 1537 messages skipped")
                && w.message.contains("nav_msgs/msg/Odometry has no mapping"))
    );
}

#[test]
fn topic_chooses_among_channels_of_one_ros_type() {
    // Every other referee message again on a second topic: by default the busier channel is
    // read (with a warning), `--topic` picks the other.
    let bytes = rebuild(CONSAI, |i, out| {
        let copy = (out.topic == "/referee" && i % 2 == 0).then(|| Out {
            topic: "/referee_backup".into(),
            schema: out.schema.clone(),
            log_time: out.log_time,
            body: out.body.clone(),
        });
        std::iter::once(out).chain(copy).collect()
    });
    let referees = |messages: &[(i64, Message)]| {
        messages
            .iter()
            .filter(|m| matches!(m.1, Message::Referee(_)))
            .count()
    };
    let (messages, diagnostics, _) = read_bytes(&bytes);
    assert_eq!(referees(&messages), 624);
    assert!(
        diagnostics
            .warnings
            .iter()
            .any(|w| w.message.contains("/referee_backup"))
    );
    let options = OpenOptions {
        topics: vec!["/referee_backup".into()],
        ..OpenOptions::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two.mcap");
    std::fs::write(&path, &bytes).unwrap();
    let chosen: Vec<(i64, Message)> = MessageStream::new(open(&path, options).unwrap())
        .map(|m| (m.receive_ns, m.message))
        .collect();
    let backup = referees(&chosen);
    assert!(backup > 250 && backup < 624, "{backup}");
    // The vision channels (other types) are read as before.
    assert_eq!(chosen.len() - backup, 14739);
}

/// CON-SAI's detection types as rosidl writes them in `.idl` files (what rosbag2 embeds when it
/// cannot find the `.msg` files, as for `robocup_ssl_msgs`).
const CONSAI_DETECTION_IDL: &str = r#"// generated from rosidl_adapter/resource/msg.idl.em
// with input from robocup_ssl_msgs/msg/DetectionFrame.msg
// generated code does not contain a copyright notice

#include "robocup_ssl_msgs/msg/DetectionBall.idl"
#include "robocup_ssl_msgs/msg/DetectionRobot.idl"

module robocup_ssl_msgs {
  module msg {
    struct DetectionFrame {
      uint32 frame_number;

      double t_capture;

      double t_sent;

      uint32 camera_id;

      sequence<robocup_ssl_msgs::msg::DetectionBall> balls;

      sequence<robocup_ssl_msgs::msg::DetectionRobot> robots_yellow;

      sequence<robocup_ssl_msgs::msg::DetectionRobot> robots_blue;
    };
  };
};

================================================================================
IDL: robocup_ssl_msgs/msg/DetectionBall
// generated from rosidl_adapter/resource/msg.idl.em

module robocup_ssl_msgs {
  module msg {
    struct DetectionBall {
      float confidence;

      sequence<uint32, 1> area;

      float x;

      float y;

      sequence<float, 1> z;

      float pixel_x;

      float pixel_y;
    };
  };
};

================================================================================
IDL: robocup_ssl_msgs/msg/DetectionRobot
module robocup_ssl_msgs {
  module msg {
    struct DetectionRobot {
      float confidence;
      sequence<uint32, 1> robot_id;
      float x;
      float y;
      sequence<float, 1> orientation;
      float pixel_x;
      float pixel_y;
      sequence<float, 1> height;
    };
  };
};
"#;

#[test]
fn ros2idl_schemas_decode_like_ros2msg_ones() {
    let bytes = rebuild(CONSAI, |_, mut out| {
        if out.topic == "/detection" {
            out.schema = (
                "robocup_ssl_msgs/msg/DetectionFrame".into(),
                "ros2idl".into(),
                CONSAI_DETECTION_IDL.as_bytes().to_vec(),
            );
        }
        vec![out]
    });
    let (with_idl, diagnostics, channels) = read_bytes(&bytes);
    assert_eq!(diagnostics.skipped_messages, 0);
    assert!(
        channels
            .iter()
            .any(|c| c.schema_encoding == "ros2idl" && c.used)
    );
    let (with_msg, _) = messages(&ros2(CONSAI), TimeWindow::default());
    assert_eq!(encoded(&with_idl), encoded(&with_msg));
}

/// A big-endian body (encapsulation `00 00`) of the same CON-SAI detection decodes to the same
/// packet: the body is re-encoded byte-swapped by hand from the little-endian original.
#[test]
fn a_big_endian_recording_reads_the_same() {
    let bytes = rebuild(CONSAI, |_, mut out| {
        if out.topic == "/detection" {
            out.body = detection_to_big_endian(&out.body);
        }
        vec![out]
    });
    let (big, diagnostics, _) = read_bytes(&bytes);
    assert_eq!(diagnostics.skipped_messages, 0);
    let (little, _) = messages(&ros2(CONSAI), TimeWindow::default());
    assert_eq!(encoded(&big), encoded(&little));
}

/// Swaps a little-endian `robocup_ssl_msgs/DetectionFrame` body to big endian. Every field of
/// that type is 4 bytes wide (u32, f32, sequence lengths) except the two float64 times, which
/// sit at offsets 8 and 16 of the body after the header: swap each in place.
fn detection_to_big_endian(le: &[u8]) -> Vec<u8> {
    let mut out = le.to_vec();
    out[1] = 0;
    let body = &mut out[4..];
    let mut at = 0;
    while at + 4 <= body.len() {
        if at == 8 || at == 16 {
            body[at..at + 8].reverse();
            at += 8;
        } else {
            body[at..at + 4].reverse();
            at += 4;
        }
    }
    out
}
