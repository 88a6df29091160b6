//! One team's robot control: `RobotControl` datagrams to the simulator's team port (10301
//! blue, 10302 yellow), re-sent at a steady rate by a thread of their own, and the
//! `RobotControlResponse`s that come back on the same socket (`dribbler_ball_contact` per
//! robot, and the simulator's errors, e.g. the ER-Force simulator refusing global velocities).

use std::collections::BTreeMap;
use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, TrySendError};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use prost::Message as _;

use super::receiver::is_timeout;
use super::traffic::{Channel, Count, Counters, MAX_DATAGRAM, Traffic, now_ns};
use crate::executor::{RobotCommand, RobotFeedback};
use crate::proto;
use crate::world::Team;

/// The most simulator error texts kept (the oldest go first); a simulator that refuses every
/// command repeats one error at the command rate.
const MAX_ERRORS: usize = 16;

/// What the control thread and the caller share.
#[derive(Debug, Default)]
struct State {
    /// The latest `RobotControl`, encoded, re-sent until replaced.
    latest: Option<Vec<u8>>,
    last_sent: Option<Instant>,
    feedback: BTreeMap<u32, RobotFeedback>,
    /// Distinct error texts from the simulator, with how often each came.
    errors: Vec<(String, u64)>,
}

/// Everything a control thread needs.
struct Shared {
    socket: UdpSocket,
    target: SocketAddr,
    team: Team,
    state: Mutex<State>,
    counters: Arc<Counters>,
    /// Where sent and received datagrams are copied for recording.
    tap: Option<SyncSender<Traffic>>,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        // A poisoned lock only means another thread panicked while holding it; the state
        // itself (plain data) is still whole.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn copy(&self, channel: Channel, peer: SocketAddr, bytes: &[u8]) {
        if let Some(tap) = &self.tap {
            let traffic = Traffic {
                channel,
                time_ns: now_ns(),
                peer,
                bytes: bytes.to_vec(),
            };
            if let Err(TrySendError::Full(_)) = tap.try_send(traffic) {
                self.counters.bump(channel, Count::Dropped);
            }
        }
    }

    /// Sends `bytes` now and notes the time.
    fn send(&self, state: &mut State, bytes: &[u8]) {
        let channel = Channel::RobotControl(self.team);
        match self.socket.send_to(bytes, self.target) {
            Ok(_) => {
                self.counters.datagram(channel, bytes.len());
                self.copy(channel, self.target, bytes);
            }
            Err(_) => self.counters.bump(channel, Count::Error),
        }
        state.last_sent = Some(Instant::now());
    }

    fn receive(&self, bytes: &[u8], peer: SocketAddr) {
        let channel = Channel::RobotControlResponse(self.team);
        self.counters.datagram(channel, bytes.len());
        if peer != self.target {
            self.counters.bump(channel, Count::Unexpected);
            return;
        }
        let Ok(response) = proto::RobotControlResponse::decode(bytes) else {
            self.counters.bump(channel, Count::Malformed);
            return;
        };
        self.copy(channel, peer, bytes);
        let mut state = self.lock();
        for feedback in &response.feedback {
            let feedback = RobotFeedback::from_proto(self.team, feedback);
            state.feedback.insert(feedback.robot.id, feedback);
        }
        for error in &response.errors {
            let text = format!("{}: {}", error.code(), error.message());
            match state.errors.iter_mut().find(|(t, _)| *t == text) {
                Some((_, n)) => *n += 1,
                None => {
                    if state.errors.len() == MAX_ERRORS {
                        state.errors.remove(0);
                    }
                    state.errors.push((text, 1));
                }
            }
        }
    }
}

/// Sends one team's commands and reads the answers; see the module documentation.
pub struct ControlLink {
    shared: Arc<Shared>,
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

impl ControlLink {
    /// Opens a socket for `team`'s commands to `target`, re-sending every `period`.
    pub fn open(
        team: Team,
        target: SocketAddr,
        period: Duration,
        counters: Arc<Counters>,
        tap: Option<SyncSender<Traffic>>,
    ) -> io::Result<ControlLink> {
        let local: SocketAddr = if target.is_ipv4() {
            "0.0.0.0:0".parse().expect("a literal address")
        } else {
            "[::]:0".parse().expect("a literal address")
        };
        let socket = UdpSocket::bind(local)?;
        let shared = Arc::new(Shared {
            socket,
            target,
            team,
            state: Mutex::new(State::default()),
            counters,
            tap,
        });
        let stop = Arc::new(AtomicBool::new(false));
        let period = period.max(Duration::from_millis(1));
        let handle = {
            let shared = shared.clone();
            let stop = stop.clone();
            std::thread::Builder::new()
                .name(format!("link-control-{}", team.name()))
                .spawn(move || control_loop(&shared, &stop, period))?
        };
        Ok(ControlLink {
            shared,
            stop,
            handle: Some(handle),
        })
    }

    pub fn team(&self) -> Team {
        self.shared.team
    }

    /// Where the commands go.
    pub fn target(&self) -> SocketAddr {
        self.shared.target
    }

    /// Sends these commands now (one `RobotControl` datagram) and keeps re-sending them until
    /// the next call. Commands of robots of the other team are the caller's mistake and left out.
    pub fn send(&self, commands: &[RobotCommand]) {
        let message = proto::RobotControl {
            robot_commands: commands
                .iter()
                .filter(|c| c.robot.team == self.shared.team)
                .map(RobotCommand::to_proto)
                .collect(),
        };
        let bytes = message.encode_to_vec();
        let mut state = self.shared.lock();
        self.shared.send(&mut state, &bytes);
        state.latest = Some(bytes);
    }

    /// The latest feedback the simulator gave about a robot.
    pub fn feedback(&self, id: u32) -> Option<RobotFeedback> {
        self.shared.lock().feedback.get(&id).copied()
    }

    /// The simulator's error texts so far, each with how often it came.
    pub fn errors(&self) -> Vec<(String, u64)> {
        self.shared.lock().errors.clone()
    }

    /// Stops re-sending; the thread ends within [`super::receiver::POLL`].
    pub fn close(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(handle) = self.handle.take() {
            let _ = handle.join();
        }
    }
}

impl Drop for ControlLink {
    fn drop(&mut self) {
        self.close();
    }
}

/// Reads responses and re-sends the latest command whenever `period` passed without a send.
fn control_loop(shared: &Shared, stop: &AtomicBool, period: Duration) {
    let mut buf = vec![0u8; MAX_DATAGRAM];
    let channel = Channel::RobotControlResponse(shared.team);
    while !stop.load(Ordering::Relaxed) {
        let wait = {
            let mut state = shared.lock();
            let due = state
                .last_sent
                .map_or(Duration::ZERO, |t| period.saturating_sub(t.elapsed()));
            if due.is_zero() {
                if let Some(bytes) = state.latest.clone() {
                    shared.send(&mut state, &bytes);
                }
                period
            } else {
                due
            }
        };
        let wait = wait.clamp(Duration::from_millis(1), super::receiver::POLL);
        if shared.socket.set_read_timeout(Some(wait)).is_err() {
            shared.counters.bump(channel, Count::Error);
            std::thread::sleep(wait);
            continue;
        }
        match shared.socket.recv_from(&mut buf) {
            Ok((len, peer)) => shared.receive(&buf[..len], peer),
            Err(error) if is_timeout(&error) => {}
            // An ICMP "port unreachable" from a simulator not (yet) running shows up here on
            // some systems; it is counted, and sending goes on.
            Err(_) => {
                shared.counters.bump(channel, Count::Error);
                std::thread::sleep(wait);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::Motion;
    use crate::world::RobotKey;

    fn command(id: u32, forward_mps: f64) -> RobotCommand {
        RobotCommand {
            motion: Motion::Local {
                forward_mps,
                left_mps: 0.0,
                angular_radps: 0.0,
            },
            ..RobotCommand::stop(RobotKey {
                team: Team::Yellow,
                id,
            })
        }
    }

    #[test]
    fn commands_are_resent_and_answers_read() {
        let sim = UdpSocket::bind("127.0.0.1:0").unwrap();
        sim.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let counters = Counters::shared();
        let period = Duration::from_millis(20);
        let link = ControlLink::open(
            Team::Yellow,
            sim.local_addr().unwrap(),
            period,
            counters.clone(),
            None,
        )
        .unwrap();
        link.send(&[command(4, 1.5)]);
        let mut buf = [0u8; 2048];
        let mut peer = None;
        // The first datagram is the send itself; the next three can only be re-sends.
        for _ in 0..4 {
            let (len, from) = sim.recv_from(&mut buf).expect("a command within 5 s");
            let control = proto::RobotControl::decode(&buf[..len]).unwrap();
            assert_eq!(control.robot_commands.len(), 1);
            assert_eq!(control.robot_commands[0].id, Some(4));
            peer = Some(from);
        }
        let response = proto::RobotControlResponse {
            errors: vec![proto::SimulatorError {
                code: Some("E1".into()),
                message: Some("no".into()),
            }],
            feedback: vec![proto::RobotFeedback {
                id: Some(4),
                dribbler_ball_contact: Some(true),
                custom: None,
            }],
        };
        let peer = peer.unwrap();
        sim.send_to(&response.encode_to_vec(), peer).unwrap();
        sim.send_to(b"\xff\xff\xff", peer).unwrap();
        let stranger = UdpSocket::bind("127.0.0.1:0").unwrap();
        stranger.send_to(&response.encode_to_vec(), peer).unwrap();
        let deadline = Instant::now() + Duration::from_secs(5);
        let responses = Channel::RobotControlResponse(Team::Yellow);
        while counters.get(responses).datagrams < 3 && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(
            link.feedback(4).and_then(|f| f.dribbler_ball_contact),
            Some(true)
        );
        assert_eq!(link.feedback(5), None);
        assert_eq!(link.errors(), vec![("E1: no".to_owned(), 1)]);
        let stats = counters.get(responses);
        assert_eq!(
            (stats.datagrams, stats.malformed, stats.unexpected),
            (3, 1, 1)
        );
        assert!(counters.get(Channel::RobotControl(Team::Yellow)).datagrams >= 4);
    }

    #[test]
    fn other_teams_commands_are_left_out() {
        let sim = UdpSocket::bind("127.0.0.1:0").unwrap();
        sim.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let link = ControlLink::open(
            Team::Blue,
            sim.local_addr().unwrap(),
            Duration::from_secs(10),
            Counters::shared(),
            None,
        )
        .unwrap();
        link.send(&[command(1, 1.0)]);
        let mut buf = [0u8; 2048];
        let (len, _) = sim.recv_from(&mut buf).unwrap();
        assert_eq!(
            proto::RobotControl::decode(&buf[..len])
                .unwrap()
                .robot_commands,
            vec![]
        );
    }
}
