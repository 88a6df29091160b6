//! The network link against the in-process fake simulator on 127.0.0.1: vision into frames,
//! teleports, commands that keep a robot moving past the simulators' command timeout only
//! because they are re-sent, dribbler feedback, and malformed datagrams on every port counted and
//! ignored. Every wait is bounded in time; nothing is sent beyond the loopback range.

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use nalgebra::Vector2;
use ssl_skills::executor::{Motion, RobotCommand};
use ssl_skills::input::Message;
use ssl_skills::link::fake::{FakeConfig, FakeSimulator};
use ssl_skills::link::{Channel, Link, LinkConfig};
use ssl_skills::sim::scenario::{BallPlacement, RobotPlacement, Teleport};
use ssl_skills::world::{Frame, FrameBuilder, RobotKey, SourceChoice, Team, WorldConfig};

/// Any wait for something the fake sends at 60 Hz gives up after this long: far beyond the
/// 17 ms period, so only a broken link (not a slow machine) fails it.
const PATIENCE: Duration = Duration::from_secs(10);

const BLUE_2: RobotKey = RobotKey {
    team: Team::Blue,
    id: 2,
};

fn loopback_any() -> SocketAddr {
    "127.0.0.1:0".parse().unwrap()
}

/// A link listening on ephemeral loopback ports, and a fake simulator sending to it.
fn link_and_fake() -> (Link, FakeSimulator) {
    let fake = FakeSimulator::start(FakeConfig::default()).unwrap();
    let config = LinkConfig {
        vision: loopback_any(),
        tracker: None,
        referee: Some(loopback_any()),
        simulator: fake.address(),
        teams: vec![Team::Blue],
        resend_period: Duration::from_millis(16),
        ..LinkConfig::default()
    };
    let link = Link::open(&config, false).unwrap();
    fake.aim(
        link.local_addr(Channel::Vision).unwrap(),
        link.local_addr(Channel::Referee),
    )
    .unwrap();
    (link, fake)
}

/// Runs frames out of the link until `done` says so or the patience runs out.
fn frames_until(
    link: &mut Link,
    builder: &mut FrameBuilder,
    mut done: impl FnMut(&Frame) -> bool,
) -> Option<Frame> {
    let deadline = Instant::now() + PATIENCE;
    while Instant::now() < deadline {
        let Some(traffic) = link.recv_timeout(Duration::from_millis(50)) else {
            continue;
        };
        let Some(Ok(message)) = link.decode(&traffic) else {
            continue;
        };
        builder.push(&message);
        while let Some(frame) = builder.pop_frame() {
            if done(&frame) {
                return Some(frame);
            }
        }
    }
    None
}

fn vision_world() -> FrameBuilder {
    FrameBuilder::new(WorldConfig {
        source: SourceChoice::Vision,
        ..WorldConfig::default()
    })
}

#[test]
fn teleported_scene_comes_back_as_frames() {
    let (mut link, fake) = link_and_fake();
    let scene = Teleport {
        ball: Some(BallPlacement {
            pos: Vector2::new(1.0, -0.5),
            vel: Vector2::zeros(),
        }),
        robots: vec![RobotPlacement {
            key: BLUE_2,
            pos: Vector2::new(-1.0, 0.25),
            theta_rad: 0.5,
            vel: Vector2::zeros(),
            present: true,
        }],
    };
    let reply = link.teleport(&scene, PATIENCE).unwrap();
    assert!(
        reply.answered,
        "the fake answers every command, as grSim does"
    );
    assert_eq!(reply.errors, Vec::<String>::new());
    let mut builder = vision_world();
    let frame = frames_until(&mut link, &mut builder, |f| {
        f.robot(BLUE_2).is_some() && f.ball.is_some() && f.referee.running
    })
    .expect("a frame with the robot, the ball and a running game");
    // Vision carries millimetres as f32: the positions come back to well under 1 mm.
    let robot = frame.robot(BLUE_2).unwrap();
    assert!(
        (robot.pos - Vector2::new(-1.0, 0.25)).norm() < 1e-3,
        "{:?}",
        robot.pos
    );
    assert!((robot.theta_rad - 0.5).abs() < 1e-3);
    let ball = frame.ball.unwrap();
    assert!(
        (ball.pos - Vector2::new(1.0, -0.5)).norm() < 1e-3,
        "{:?}",
        ball.pos
    );
    assert_eq!(frame.referee.blue_name, "Fake Blue");
    // Geometry came in the fake's first packet: Division B, 9 m × 6 m.
    assert_eq!(frame.geometry.field_length_m, 9.0);
    assert_eq!(fake.stats().simulator_commands, 1);
}

#[test]
fn resent_commands_keep_a_robot_moving_past_the_timeout() {
    let (link, fake) = link_and_fake();
    let scene = Teleport {
        ball: None,
        robots: vec![RobotPlacement {
            key: BLUE_2,
            pos: Vector2::zeros(),
            theta_rad: 0.0,
            vel: Vector2::zeros(),
            present: true,
        }],
    };
    link.teleport(&scene, PATIENCE).unwrap();
    let forward = RobotCommand {
        motion: Motion::Local {
            forward_mps: 1.0,
            left_mps: 0.0,
            angular_radps: 0.0,
        },
        ..RobotCommand::stop(BLUE_2)
    };
    // One call; the fake drops a command after 1 s (grSim's timeout), so a robot that still
    // moves at 1 m/s 1.5 s later was kept going by the link's re-sending alone.
    link.send(&[forward]).unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let robot = *fake.world().robot(BLUE_2).unwrap();
    assert!(
        (robot.vel.x - 1.0).abs() < 1e-6,
        "still at 1 m/s: {:?}",
        robot.vel
    );
    // Accelerating at 4 m/s² to 1 m/s takes 0.125 m; the rest is at 1 m/s for ≥ 1.25 s.
    assert!(robot.pos.x > 1.3, "{:?}", robot.pos);
    let sent = link
        .channel_stats(Channel::RobotControl(Team::Blue))
        .datagrams;
    // 1.5 s at a 16 ms period is about 94 sends; half of them is a safe floor on a busy host.
    assert!(sent >= 45, "{sent} sends");
    assert!(fake.stats().robot_controls >= 45);
    let stop_at = fake.world().robot(BLUE_2).unwrap().pos.x;
    drop(link.close(&[BLUE_2]));
    std::thread::sleep(Duration::from_millis(500));
    let after = *fake.world().robot(BLUE_2).unwrap();
    // The stop on close brakes at 4 m/s² from 1 m/s: 0.125 m, reached within 0.25 s.
    assert_eq!(after.vel, Vector2::zeros());
    assert!(after.pos.x - stop_at < 0.2, "{} → {}", stop_at, after.pos.x);
}

#[test]
fn dribbler_contact_comes_back_in_the_response() {
    let (link, fake) = link_and_fake();
    // The ball touching the front (grSim's 73 mm centre-to-kicker plus the 21.5 mm radius).
    let scene = Teleport {
        ball: Some(BallPlacement {
            pos: Vector2::new(0.0945, 0.0),
            vel: Vector2::zeros(),
        }),
        robots: vec![RobotPlacement {
            key: BLUE_2,
            pos: Vector2::zeros(),
            theta_rad: 0.0,
            vel: Vector2::zeros(),
            present: true,
        }],
    };
    link.teleport(&scene, PATIENCE).unwrap();
    let dribble = RobotCommand {
        dribbler_speed_rpm: 1000.0,
        ..RobotCommand::stop(BLUE_2)
    };
    link.send(&[dribble]).unwrap();
    let deadline = Instant::now() + PATIENCE;
    while link.feedback(BLUE_2).is_none() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(
        link.feedback(BLUE_2).and_then(|f| f.dribbler_ball_contact),
        Some(true)
    );
    // A robot that is not on the field: the fake answers with an error, as a simulator would.
    let ghost = RobotKey {
        team: Team::Blue,
        id: 9,
    };
    link.send(&[RobotCommand::stop(ghost)]).unwrap();
    let deadline = Instant::now() + PATIENCE;
    while link.control_errors().is_empty() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    let errors = link.control_errors();
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        errors[0].1.contains("robot blue 9 is not on the field"),
        "{errors:?}"
    );
    // Commands for a team the link does not control are refused, not sent.
    let yellow = RobotKey {
        team: Team::Yellow,
        id: 0,
    };
    assert_eq!(link.send(&[RobotCommand::stop(yellow)]), Err(Team::Yellow));
    drop(fake);
}

#[test]
fn malformed_datagrams_on_every_port_are_counted_and_ignored() {
    let (mut link, mut fake) = link_and_fake();
    let garbage: &[&[u8]] = &[b"\xff\xff\xff\xff", b"\x0a\x7f", b"\x08"];
    let sender = UdpSocket::bind(loopback_any()).unwrap();
    for bytes in garbage {
        for channel in [Channel::Vision, Channel::Referee] {
            sender
                .send_to(bytes, link.local_addr(channel).unwrap())
                .unwrap();
        }
        for addr in [
            fake.control_addr(),
            fake.team_addr(Team::Blue),
            fake.team_addr(Team::Yellow),
        ] {
            sender.send_to(bytes, addr).unwrap();
        }
    }
    // Frames keep coming: the link and the fake both shrugged the garbage off.
    let mut builder = vision_world();
    let mut malformed = 0;
    let deadline = Instant::now() + PATIENCE;
    let mut good_after = 0;
    while Instant::now() < deadline && (malformed < 4 || good_after < 30) {
        let Some(traffic) = link.recv_timeout(Duration::from_millis(50)) else {
            continue;
        };
        match link.decode(&traffic) {
            Some(Ok(message)) => {
                if malformed >= 4 && matches!(message.message, Message::Vision2014(_)) {
                    good_after += 1;
                }
                builder.push(&message);
            }
            Some(Err(error)) => {
                malformed += 1;
                // The error names the stream's datagram index (there is no file offset).
                assert!(error.to_string().contains("message #"), "{error}");
            }
            None => {}
        }
    }
    // Of the three garbage payloads, `\x08` (a truncated varint) and `\xff…` (an invalid tag)
    // cannot decode; `\x0a\x7f` claims 127 bytes of a 1-byte datagram. All three fail for both
    // streams: six malformed datagrams.
    assert_eq!(link.channel_stats(Channel::Vision).malformed, 3);
    assert_eq!(link.channel_stats(Channel::Referee).malformed, 3);
    assert!(good_after >= 30, "vision went on after the garbage");
    let deadline = Instant::now() + PATIENCE;
    while fake.stats().malformed < 9 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(fake.stats().malformed, 9);
    fake.stop();
}

#[test]
fn the_fake_refuses_to_send_beyond_loopback() {
    let fake = FakeSimulator::start(FakeConfig::default()).unwrap();
    let error = fake
        .aim("192.0.2.1:10020".parse().unwrap(), None)
        .unwrap_err();
    assert!(error.to_string().contains("loopback"), "{error}");
    let error = fake
        .aim(loopback_any(), Some("224.5.23.1:10003".parse().unwrap()))
        .unwrap_err();
    assert!(error.to_string().contains("loopback"), "{error}");
    assert_eq!(fake.stats().vision_sent, 0, "nothing was sent anywhere");
}
