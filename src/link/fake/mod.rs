//! A fake simulator on the loopback interface: the [`world::FakeWorld`] behind the SSL
//! simulation protocol, for tests and demonstrations without grSim. It listens for
//! `SimulatorCommand` and both teams' `RobotControl` on three consecutive free ports of
//! 127.0.0.1 (laid out as 10300–10302 are), answers
//! `SimulatorResponse` (always, as grSim does) and `RobotControlResponse` (with
//! `dribbler_ball_contact` for every commanded robot), and sends SSL vision at 60 Hz (geometry
//! in the first packet and every 120th, as grSim) and, if asked, referee messages at 10 Hz (the
//! game controller's rate) saying the game runs (`FORCE_START` in the first half).
//!
//! It refuses to send anywhere but the loopback range, counts malformed datagrams on every port,
//! and its thread ends when it is dropped or after a maximum lifetime, whichever comes first.

pub mod world;

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use nalgebra::Vector2;
use prost::Message as _;

pub use world::{FakeParams, FakeWorld};

use super::traffic::{MAX_DATAGRAM, now_ns};
use crate::proto;
use crate::world::{RobotKey, Team};

/// Vision frames per second (grSim's `DesiredFPS` 60).
pub const VISION_HZ: f64 = 60.0;
/// Geometry is repeated every this many frames (grSim: 120).
pub const GEOMETRY_EVERY: u32 = 120;
/// Referee messages per second (the game controller sends about 10 Hz; `ssl-protocols.md` §1.2
/// shows 65.8 Hz in one official log, but any rate above the world model's needs works).
pub const REFEREE_HZ: f64 = 10.0;
/// At most this many datagrams are read from one port per loop turn, so a flood cannot starve
/// the world's clock.
const MAX_READS_PER_TURN: usize = 64;

/// How the fake simulator starts.
#[derive(Clone, Debug)]
pub struct FakeConfig {
    /// The world at the start.
    pub world: FakeWorld,
    /// The thread stops after this long even if never dropped.
    pub max_lifetime: Duration,
}

impl Default for FakeConfig {
    /// An empty Division B field, for at most two minutes.
    fn default() -> Self {
        FakeConfig {
            world: FakeWorld::new(FakeParams::default()),
            max_lifetime: Duration::from_secs(120),
        }
    }
}

/// What the fake simulator received.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FakeStats {
    pub robot_controls: u64,
    pub simulator_commands: u64,
    /// Datagrams on any port that did not decode.
    pub malformed: u64,
    pub vision_sent: u64,
    pub referee_sent: u64,
}

#[derive(Debug)]
struct Shared {
    world: FakeWorld,
    stats: FakeStats,
    /// Where vision goes (nowhere until [`FakeSimulator::aim`]).
    vision_to: Option<SocketAddr>,
    referee_to: Option<SocketAddr>,
}

/// The running fake simulator; see the module documentation.
pub struct FakeSimulator {
    control: SocketAddr,
    blue: SocketAddr,
    yellow: SocketAddr,
    shared: Arc<Mutex<Shared>>,
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

/// How many random port triples are tried before giving up.
const PORT_ATTEMPTS: usize = 32;

/// Three consecutive ports on 127.0.0.1 (control, blue, yellow), as the protocol lays them out
/// (10300–10302), so the fake can be named as `udp://127.0.0.1:PORT` like a real simulator. The
/// first port is ephemeral; if one of the next two is taken, another triple is tried.
fn bind_protocol_ports() -> io::Result<(UdpSocket, UdpSocket, UdpSocket)> {
    let mut last_error = None;
    for _ in 0..PORT_ATTEMPTS {
        let control = UdpSocket::bind("127.0.0.1:0")?;
        let port = control.local_addr()?.port();
        let next = |offset: u16| -> io::Result<UdpSocket> {
            let port = port.checked_add(offset).ok_or_else(|| {
                io::Error::new(io::ErrorKind::AddrNotAvailable, "no room above the port")
            })?;
            UdpSocket::bind(("127.0.0.1", port))
        };
        match (next(1), next(2)) {
            (Ok(blue), Ok(yellow)) => {
                for socket in [&control, &blue, &yellow] {
                    socket.set_nonblocking(true)?;
                }
                return Ok((control, blue, yellow));
            }
            (Err(e), _) | (_, Err(e)) => last_error = Some(e),
        }
    }
    Err(last_error.unwrap_or_else(|| io::Error::other("no free port triple")))
}

fn loopback_only(addr: SocketAddr) -> io::Result<SocketAddr> {
    if addr.ip().is_loopback() {
        Ok(addr)
    } else {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("the fake simulator sends only to loopback addresses, not {addr}"),
        ))
    }
}

impl FakeSimulator {
    /// Binds the three protocol ports on 127.0.0.1 (ephemeral) and starts the world; it sends
    /// nothing until [`FakeSimulator::aim`] says where to.
    pub fn start(config: FakeConfig) -> io::Result<FakeSimulator> {
        let (control, blue, yellow) = bind_protocol_ports()?;
        let out = UdpSocket::bind("127.0.0.1:0")?;
        let sockets = Sockets {
            control,
            blue,
            yellow,
            out,
        };
        let shared = Arc::new(Mutex::new(Shared {
            world: config.world,
            stats: FakeStats::default(),
            vision_to: None,
            referee_to: None,
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let control = sockets.control.local_addr()?;
        let blue = sockets.blue.local_addr()?;
        let yellow = sockets.yellow.local_addr()?;
        let handle = {
            let shared = shared.clone();
            let stop = stop.clone();
            let lifetime = config.max_lifetime;
            std::thread::Builder::new()
                .name("fake-simulator".into())
                .spawn(move || run(&sockets, &shared, &stop, lifetime))?
        };
        Ok(FakeSimulator {
            control,
            blue,
            yellow,
            shared,
            stop,
            handle: Some(handle),
        })
    }

    /// The simulator-control address (`SimulatorCommand`).
    pub fn control_addr(&self) -> SocketAddr {
        self.control
    }

    /// A team's robot-control address (`RobotControl`).
    pub fn team_addr(&self, team: Team) -> SocketAddr {
        match team {
            Team::Blue => self.blue,
            Team::Yellow => self.yellow,
        }
    }

    /// The addresses as a [`super::SimulatorAddress`].
    pub fn address(&self) -> super::SimulatorAddress {
        super::SimulatorAddress {
            control: self.control,
            blue: self.blue,
            yellow: self.yellow,
        }
    }

    /// Sends vision (and referee messages, if given) to these loopback addresses from now on.
    pub fn aim(&self, vision: SocketAddr, referee: Option<SocketAddr>) -> io::Result<()> {
        let vision = loopback_only(vision)?;
        let referee = referee.map(loopback_only).transpose()?;
        let mut shared = self.lock();
        shared.vision_to = Some(vision);
        shared.referee_to = referee;
        Ok(())
    }

    fn lock(&self) -> MutexGuard<'_, Shared> {
        self.shared.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A copy of the world now.
    pub fn world(&self) -> FakeWorld {
        self.lock().world.clone()
    }

    pub fn stats(&self) -> FakeStats {
        self.lock().stats
    }

    /// Stops the thread.
    pub fn stop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(handle) = self.handle.take() {
            let _ = handle.join();
        }
    }
}

impl Drop for FakeSimulator {
    fn drop(&mut self) {
        self.stop();
    }
}

struct Sockets {
    control: UdpSocket,
    blue: UdpSocket,
    yellow: UdpSocket,
    /// Sends vision and referee.
    out: UdpSocket,
}

fn run(sockets: &Sockets, shared: &Mutex<Shared>, stop: &AtomicBool, lifetime: Duration) {
    let start = Instant::now();
    let mut buf = vec![0u8; MAX_DATAGRAM];
    let mut frame: u32 = 0;
    let mut next_vision = Duration::ZERO;
    let mut next_referee = Duration::ZERO;
    let started_us = u64::try_from(now_ns() / 1000).unwrap_or(0);
    let lock = || shared.lock().unwrap_or_else(|e| e.into_inner());
    while !stop.load(Ordering::Relaxed) && start.elapsed() < lifetime {
        {
            let mut shared = lock();
            for (socket, team) in [(&sockets.blue, Team::Blue), (&sockets.yellow, Team::Yellow)] {
                for _ in 0..MAX_READS_PER_TURN {
                    let Ok((len, peer)) = socket.recv_from(&mut buf) else {
                        break;
                    };
                    if let Some(reply) = robot_control(&mut shared, team, &buf[..len]) {
                        let _ = socket.send_to(&reply, peer);
                    }
                }
            }
            for _ in 0..MAX_READS_PER_TURN {
                let Ok((len, peer)) = sockets.control.recv_from(&mut buf) else {
                    break;
                };
                if let Some(reply) = simulator_command(&mut shared, &buf[..len]) {
                    let _ = sockets.control.send_to(&reply, peer);
                }
            }
            let now = start.elapsed();
            let behind = now.as_secs_f64() - shared.world.t_s;
            if behind > 0.0 {
                shared.world.advance(behind);
            }
            if let Some(to) = shared.vision_to.filter(|_| now >= next_vision) {
                let packet = proto::SslWrapperPacket {
                    detection: Some(shared.world.detection(frame, shared.world.t_s)),
                    geometry: frame
                        .is_multiple_of(GEOMETRY_EVERY)
                        .then(|| shared.world.geometry_packet()),
                    source: None,
                };
                if sockets.out.send_to(&packet.encode_to_vec(), to).is_ok() {
                    shared.stats.vision_sent += 1;
                }
                frame = frame.wrapping_add(1);
                next_vision = next_turn(next_vision, now, 1.0 / VISION_HZ);
            }
            if let Some(to) = shared.referee_to.filter(|_| now >= next_referee) {
                if sockets
                    .out
                    .send_to(&referee(started_us).encode_to_vec(), to)
                    .is_ok()
                {
                    shared.stats.referee_sent += 1;
                }
                next_referee = next_turn(next_referee, now, 1.0 / REFEREE_HZ);
            }
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// When a periodic send is next due: one period after the last due time, or one period from
/// now when the thread fell behind by more than that (no burst of catch-up packets).
fn next_turn(due: Duration, now: Duration, period_s: f64) -> Duration {
    let period = Duration::from_secs_f64(period_s);
    let next = due + period;
    if next <= now { now + period } else { next }
}

/// Follows a `RobotControl` and answers it.
fn robot_control(shared: &mut Shared, team: Team, bytes: &[u8]) -> Option<Vec<u8>> {
    let Ok(control) = proto::RobotControl::decode(bytes) else {
        shared.stats.malformed += 1;
        return None;
    };
    shared.stats.robot_controls += 1;
    let mut response = proto::RobotControlResponse::default();
    for command in &control.robot_commands {
        match shared.world.command(team, command) {
            Ok(()) => {
                let id = command.id.unwrap_or(0);
                let contact = shared
                    .world
                    .robot(RobotKey { team, id })
                    .map(|r| shared.world.ball_on_dribbler(r));
                response.feedback.push(proto::RobotFeedback {
                    id: Some(id),
                    dribbler_ball_contact: contact,
                    custom: None,
                });
            }
            Err(reason) => response.errors.push(error("FAKE_BAD_COMMAND", reason)),
        }
    }
    Some(response.encode_to_vec())
}

fn error(code: &str, message: String) -> proto::SimulatorError {
    proto::SimulatorError {
        code: Some(code.to_owned()),
        message: Some(message),
    }
}

/// Carries out a `SimulatorCommand` and answers it.
fn simulator_command(shared: &mut Shared, bytes: &[u8]) -> Option<Vec<u8>> {
    let Ok(command) = proto::SimulatorCommand::decode(bytes) else {
        shared.stats.malformed += 1;
        return None;
    };
    shared.stats.simulator_commands += 1;
    let mut errors = Vec::new();
    let world = &mut shared.world;
    if let Some(control) = &command.control {
        if let Some(ball) = &control.teleport_ball {
            world.ball.pos = Vector2::new(f64::from(ball.x()), f64::from(ball.y()));
            world.ball.vel = Vector2::new(f64::from(ball.vx()), f64::from(ball.vy()));
        }
        for teleport in &control.teleport_robot {
            let Some(id) = &teleport.id else {
                errors.push(error(
                    "FAKE_BAD_TELEPORT",
                    "a robot teleport without id".into(),
                ));
                continue;
            };
            let team = match id.team() {
                proto::Team::Blue => Team::Blue,
                proto::Team::Yellow => Team::Yellow,
                proto::Team::Unknown => {
                    errors.push(error("FAKE_BAD_TELEPORT", "a robot of no team".into()));
                    continue;
                }
            };
            let key = RobotKey { team, id: id.id() };
            if teleport.present == Some(false) {
                world.remove_robot(key);
            } else {
                let pos = Vector2::new(f64::from(teleport.x()), f64::from(teleport.y()));
                world.place_robot(key, pos, f64::from(teleport.orientation()));
            }
        }
    }
    if let Some(config) = &command.config {
        // Robot specs are accepted (the fake keeps one set of constants); like grSim it cannot
        // change the geometry, the realism or the vision port.
        if config.geometry.is_some()
            || config.realism_config.is_some()
            || config.vision_port.is_some()
        {
            errors.push(error(
                "FAKE_UNSUPPORTED_CONFIG",
                "geometry, realism and vision port cannot be changed".into(),
            ));
        }
    }
    Some(proto::SimulatorResponse { errors }.encode_to_vec())
}

/// A referee message: first half, `FORCE_START` (the ball is in play) since `command_us`
/// (µs since the Unix epoch), teams named.
fn referee(command_us: u64) -> proto::Referee {
    let team = |name: &str| proto::referee::TeamInfo {
        name: Some(name.to_owned()),
        score: Some(0),
        red_cards: Some(0),
        yellow_cards: Some(0),
        timeouts: Some(4),
        timeout_time: Some(300_000_000),
        goalkeeper: Some(0),
        ..Default::default()
    };
    let now_us = u64::try_from(now_ns() / 1000).unwrap_or(0);
    proto::Referee {
        packet_timestamp: Some(now_us),
        stage: Some(proto::referee::Stage::NormalFirstHalf as i32),
        command: Some(proto::referee::Command::ForceStart as i32),
        command_counter: Some(1),
        command_timestamp: Some(command_us),
        yellow: Some(team("Fake Yellow")),
        blue: Some(team("Fake Blue")),
        blue_team_on_positive_half: Some(false),
        source_identifier: Some("ssl-skills fake simulator".to_owned()),
        ..Default::default()
    }
}
