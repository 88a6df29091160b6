//! The simulator-control port (10300): a [`Teleport`] (where the ball and robots go, in SI
//! units; the embedded simulator's scenarios use the same type) becomes a `SimulatorCommand` with `teleport_ball` / `teleport_robot`; robot specs go as
//! `config.robot_specs`. The answer is a `SimulatorResponse` with errors: grSim answers every
//! command, the ER-Force simulator only when something is wrong (`shared/simulators.md`
//! §1.2), so silence within the wait means accepted.

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::mpsc::{SyncSender, TrySendError};
use std::time::{Duration, Instant};

use prost::Message as _;

use super::receiver::is_timeout;
use super::traffic::{Channel, Count, Counters, MAX_DATAGRAM, Traffic, now_ns};
use crate::proto;
use crate::sim::scenario::Teleport;
use crate::world::Team;

/// The protocol's team enum (`ssl_gc_common.proto`: 1 yellow, 2 blue).
pub fn proto_team(team: Team) -> proto::Team {
    match team {
        Team::Yellow => proto::Team::Yellow,
        Team::Blue => proto::Team::Blue,
    }
}

/// The `SimulatorCommand` that teleports everything `teleport` names (the sim's own
/// [`Teleport`], so a scenario set up for the embedded simulator goes to an external one
/// unchanged).
pub fn teleport_command(teleport: &Teleport) -> proto::SimulatorCommand {
    let teleport_ball = teleport.ball.map(|b| proto::TeleportBall {
        x: Some(b.pos.x as f32),
        y: Some(b.pos.y as f32),
        z: Some(0.0),
        vx: Some(b.vel.x as f32),
        vy: Some(b.vel.y as f32),
        vz: Some(0.0),
        ..Default::default()
    });
    let teleport_robot = teleport
        .robots
        .iter()
        .map(|r| proto::TeleportRobot {
            id: Some(proto::RobotId {
                id: Some(r.key.id),
                team: Some(proto_team(r.key.team) as i32),
            }),
            x: Some(r.pos.x as f32),
            y: Some(r.pos.y as f32),
            orientation: Some(r.theta_rad as f32),
            v_x: Some(r.vel.x as f32),
            v_y: Some(r.vel.y as f32),
            v_angular: Some(0.0),
            present: Some(r.present),
            by_force: None,
        })
        .collect();
    proto::SimulatorCommand {
        control: Some(proto::SimulatorControl {
            teleport_ball,
            teleport_robot,
            simulation_speed: None,
        }),
        config: None,
    }
}

/// What the simulator said about a command.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimulatorReply {
    /// Whether any answer came within the wait.
    pub answered: bool,
    /// Its errors, as `code: message`.
    pub errors: Vec<String>,
}

/// Sends `SimulatorCommand`s and waits for their answers.
pub struct SimulatorLink {
    socket: UdpSocket,
    target: SocketAddr,
    counters: Arc<Counters>,
    tap: Option<SyncSender<Traffic>>,
}

impl SimulatorLink {
    pub fn open(
        target: SocketAddr,
        counters: Arc<Counters>,
        tap: Option<SyncSender<Traffic>>,
    ) -> io::Result<SimulatorLink> {
        let local: SocketAddr = if target.is_ipv4() {
            "0.0.0.0:0".parse().expect("a literal address")
        } else {
            "[::]:0".parse().expect("a literal address")
        };
        Ok(SimulatorLink {
            socket: UdpSocket::bind(local)?,
            target,
            counters,
            tap,
        })
    }

    fn copy(&self, channel: Channel, bytes: &[u8]) {
        if let Some(tap) = &self.tap {
            let traffic = Traffic {
                channel,
                time_ns: now_ns(),
                peer: self.target,
                bytes: bytes.to_vec(),
            };
            if let Err(TrySendError::Full(_)) = tap.try_send(traffic) {
                self.counters.bump(channel, Count::Dropped);
            }
        }
    }

    /// Sends `command` and waits up to `wait` for the answer (the first `SimulatorResponse`
    /// from the simulator's address; other datagrams are counted and ignored).
    pub fn send(
        &self,
        command: &proto::SimulatorCommand,
        wait: Duration,
    ) -> io::Result<SimulatorReply> {
        let bytes = command.encode_to_vec();
        self.socket.send_to(&bytes, self.target).inspect_err(|_| {
            self.counters.bump(Channel::SimulatorCommand, Count::Error);
        })?;
        self.counters
            .datagram(Channel::SimulatorCommand, bytes.len());
        self.copy(Channel::SimulatorCommand, &bytes);
        let channel = Channel::SimulatorResponse;
        let deadline = Instant::now() + wait;
        let mut buf = vec![0u8; MAX_DATAGRAM];
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(SimulatorReply::default());
            }
            self.socket.set_read_timeout(Some(left))?;
            let (len, peer) = match self.socket.recv_from(&mut buf) {
                Ok(got) => got,
                Err(error) if is_timeout(&error) => continue,
                Err(_) => {
                    // ICMP "port unreachable": nothing listens there (yet).
                    self.counters.bump(channel, Count::Error);
                    std::thread::sleep(left.min(Duration::from_millis(10)));
                    continue;
                }
            };
            self.counters.datagram(channel, len);
            if peer != self.target {
                self.counters.bump(channel, Count::Unexpected);
                continue;
            }
            let Ok(response) = proto::SimulatorResponse::decode(&buf[..len]) else {
                self.counters.bump(channel, Count::Malformed);
                continue;
            };
            self.copy(channel, &buf[..len]);
            return Ok(SimulatorReply {
                answered: true,
                errors: response
                    .errors
                    .iter()
                    .map(|e| format!("{}: {}", e.code(), e.message()))
                    .collect(),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scenario::{BallPlacement, RobotPlacement};
    use crate::world::RobotKey;
    use nalgebra::Vector2;

    /// Hand-built from the field tables (`shared/reference/ssl-protocols.md` §2.9, §2.4):
    /// SimulatorCommand.control = 1 (len) holding SimulatorControl.teleport_robot = 2 (len)
    /// holding TeleportRobot{1 id RobotId{1 id = 3, 2 team = 2 (BLUE)}, 2 x, 3 y,
    /// 4 orientation (fixed32), 5 v_x, 6 v_y, 7 v_angular, 8 present = 1}.
    #[test]
    fn a_robot_teleport_has_the_league_field_numbers() {
        let scene = Teleport {
            ball: None,
            robots: vec![RobotPlacement {
                key: RobotKey {
                    team: Team::Blue,
                    id: 3,
                },
                pos: Vector2::new(1.0, -0.5),
                theta_rad: 0.0,
                vel: Vector2::zeros(),
                present: true,
            }],
        };
        let bytes = teleport_command(&scene).encode_to_vec();
        let mut robot = vec![0x0a, 0x04, 0x08, 0x03, 0x10, 0x02];
        robot.extend_from_slice(&[0x15, 0x00, 0x00, 0x80, 0x3f]); // x = 1.0f
        robot.extend_from_slice(&[0x1d, 0x00, 0x00, 0x00, 0xbf]); // y = -0.5f
        robot.extend_from_slice(&[0x25, 0, 0, 0, 0]); // orientation 0
        robot.extend_from_slice(&[0x2d, 0, 0, 0, 0, 0x35, 0, 0, 0, 0, 0x3d, 0, 0, 0, 0]);
        robot.extend_from_slice(&[0x40, 0x01]); // present = true
        let mut control = vec![0x12, robot.len() as u8];
        control.extend_from_slice(&robot);
        let mut expected = vec![0x0a, control.len() as u8];
        expected.extend_from_slice(&control);
        assert_eq!(bytes, expected);
    }

    /// TeleportBall{1 x, 2 y, 3 z, 4 vx, 5 vy, 6 vz} (all fixed32 floats) inside
    /// SimulatorControl.teleport_ball = 1 inside SimulatorCommand.control = 1.
    #[test]
    fn a_ball_teleport_has_the_league_field_numbers() {
        let scene = Teleport {
            ball: Some(BallPlacement {
                pos: Vector2::new(2.0, 0.0),
                vel: Vector2::new(0.0, 1.0),
            }),
            robots: vec![],
        };
        let bytes = teleport_command(&scene).encode_to_vec();
        let ball: Vec<u8> = [
            [0x0d, 0x00, 0x00, 0x00, 0x40], // x = 2.0f
            [0x15, 0, 0, 0, 0],             // y
            [0x1d, 0, 0, 0, 0],             // z
            [0x25, 0, 0, 0, 0],             // vx
            [0x2d, 0x00, 0x00, 0x80, 0x3f], // vy = 1.0f
            [0x35, 0, 0, 0, 0],             // vz
        ]
        .concat();
        let mut expected = vec![0x0a, ball.len() as u8 + 2, 0x0a, ball.len() as u8];
        expected.extend_from_slice(&ball);
        assert_eq!(bytes, expected);
    }

    #[test]
    fn replies_are_read_and_silence_is_no_answer() {
        let sim = UdpSocket::bind("127.0.0.1:0").unwrap();
        sim.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let counters = Counters::shared();
        let link = SimulatorLink::open(sim.local_addr().unwrap(), counters.clone(), None).unwrap();
        let answerer = std::thread::spawn(move || {
            let mut buf = [0u8; 2048];
            let (len, peer) = sim.recv_from(&mut buf).unwrap();
            assert!(proto::SimulatorCommand::decode(&buf[..len]).is_ok());
            sim.send_to(b"\xff", peer).unwrap();
            let response = proto::SimulatorResponse {
                errors: vec![proto::SimulatorError {
                    code: Some("GRSIM_UNSUPPORTED_CONFIG".into()),
                    message: Some("geometry".into()),
                }],
            };
            sim.send_to(&response.encode_to_vec(), peer).unwrap();
            // The second command gets no answer.
            sim.recv_from(&mut buf).unwrap();
        });
        let reply = link
            .send(
                &teleport_command(&Teleport::default()),
                Duration::from_secs(5),
            )
            .unwrap();
        assert!(reply.answered);
        assert_eq!(
            reply.errors,
            vec!["GRSIM_UNSUPPORTED_CONFIG: geometry".to_owned()]
        );
        let reply = link
            .send(
                &teleport_command(&Teleport::default()),
                Duration::from_millis(50),
            )
            .unwrap();
        assert_eq!(reply, SimulatorReply::default());
        answerer.join().unwrap();
        assert_eq!(counters.get(Channel::SimulatorResponse).malformed, 1);
        assert_eq!(counters.get(Channel::SimulatorCommand).datagrams, 2);
    }
}
