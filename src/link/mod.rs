//! The network link to external simulators and fields: the only module of the crate that opens
//! sockets. It receives SSL vision, the tracker and the game controller's referee (multicast or
//! unicast), sends robot commands as the SSL simulation protocol's `RobotControl` to a team's
//! port (re-sent at a steady rate, so a simulator never times a robot out), reads
//! `RobotControlResponse`s, and teleports the scene with `SimulatorCommand`s.
//!
//! Everything received or sent is [`Traffic`] with a wall-clock stamp, queued in one bounded
//! inbox so the caller can record it; league streams decode into the same
//! [`LogMessage`](crate::input::LogMessage)s an SSL log gives, so the world model cannot tell
//! the network from a file. Malformed datagrams, datagrams from unexpected senders and a full
//! inbox are counted per [`Channel`] and ignored. [`fake`] is a tiny simulator behind the same
//! protocol on the loopback interface, for tests and demonstrations without grSim.
//!
//! It sits beside `executor` and `sim`: the CLI wires link + world + executor + recording.

pub mod config;
pub mod control;
pub mod fake;
pub mod receiver;
pub mod simulator;
pub mod traffic;

use std::io;
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::time::Duration;

pub use config::{LinkConfig, SimulatorAddress};
pub use control::ControlLink;
pub use simulator::{SimulatorLink, SimulatorReply, teleport_command};
pub use traffic::{Channel, ChannelStats, Traffic};

use crate::error::Position;
use crate::executor::{RobotCommand, RobotFeedback};
use crate::input::message::{DecodeError, decode_payload};
use crate::input::{LogMessage, RecordHeaderAt};
use crate::sim::scenario::Teleport;
use crate::world::{RobotKey, Team};
use receiver::ReceiveThread;
use traffic::{Count, Counters};

/// How many datagrams wait in the inbox at most: two seconds of four cameras at 60 Hz plus
/// tracker and referee. Beyond it new datagrams are dropped and counted, so a stalled caller
/// costs bounded memory.
pub const INBOX_CAPACITY: usize = 1024;

/// Why the link did not open.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    #[error("cannot listen for {channel} on {addr}: {source}", channel = .channel.name())]
    Listen {
        channel: Channel,
        addr: SocketAddr,
        #[source]
        source: io::Error,
    },
    #[error("cannot open a socket to the simulator at {addr}: {source}")]
    Connect {
        addr: SocketAddr,
        #[source]
        source: io::Error,
    },
}

/// Received league streams, one team's (or both teams') robot control, and simulator control.
pub struct Link {
    inbox: Receiver<Traffic>,
    receivers: Vec<ReceiveThread>,
    /// The local address of each receiving socket.
    listening: Vec<(Channel, SocketAddr)>,
    controls: Vec<ControlLink>,
    simulator: SimulatorLink,
    counters: Arc<Counters>,
    stop: Arc<AtomicBool>,
    /// Datagrams of each league channel decoded so far (their index in error messages).
    decoded: [u64; 3],
}

impl Link {
    /// Opens every socket `config` names. With `record_sent`, sent commands and the
    /// simulator's answers are queued in the inbox too (for a recording of both directions).
    pub fn open(config: &LinkConfig, record_sent: bool) -> Result<Link, LinkError> {
        let (tx, inbox) = sync_channel(INBOX_CAPACITY);
        let counters = Counters::shared();
        let stop = Arc::new(AtomicBool::new(false));
        let mut receivers = Vec::new();
        let mut listening = Vec::new();
        let streams = [
            (Channel::Vision, Some(config.vision)),
            (Channel::Tracker, config.tracker),
            (Channel::Referee, config.referee),
        ];
        for (channel, addr) in streams {
            let Some(addr) = addr else { continue };
            let listen = |source| LinkError::Listen {
                channel,
                addr,
                source,
            };
            let socket = receiver::bind_receiver(addr, config.interface).map_err(listen)?;
            listening.push((channel, socket.local_addr().map_err(listen)?));
            receivers.push(
                ReceiveThread::spawn(socket, channel, tx.clone(), counters.clone(), stop.clone())
                    .map_err(listen)?,
            );
        }
        let tap = |tx: &SyncSender<Traffic>| record_sent.then(|| tx.clone());
        let mut controls = Vec::new();
        for &team in &config.teams {
            let addr = config.simulator.team(team);
            controls.push(
                ControlLink::open(team, addr, config.resend_period, counters.clone(), tap(&tx))
                    .map_err(|source| LinkError::Connect { addr, source })?,
            );
        }
        let addr = config.simulator.control;
        let simulator = SimulatorLink::open(addr, counters.clone(), tap(&tx))
            .map_err(|source| LinkError::Connect { addr, source })?;
        Ok(Link {
            inbox,
            receivers,
            listening,
            controls,
            simulator,
            counters,
            stop,
            decoded: [0; 3],
        })
    }

    /// Where a receiving channel listens (useful with port 0).
    pub fn local_addr(&self, channel: Channel) -> Option<SocketAddr> {
        self.listening
            .iter()
            .find(|(c, _)| *c == channel)
            .map(|(_, a)| *a)
    }

    /// The next datagram, waiting at most `timeout`.
    pub fn recv_timeout(&self, timeout: Duration) -> Option<Traffic> {
        self.inbox.recv_timeout(timeout).ok()
    }

    /// Decodes a received league datagram (vision, tracker, referee) into the message an SSL
    /// log would hold; `None` for other channels. An undecodable one is counted as malformed
    /// and its error returned (naming the channel's datagram index; the byte offset is 0).
    pub fn decode(&mut self, traffic: &Traffic) -> Option<Result<LogMessage, DecodeError>> {
        let kind = traffic.channel.log_kind()?;
        let slot = match traffic.channel {
            Channel::Vision => 0,
            Channel::Tracker => 1,
            _ => 2,
        };
        let header = RecordHeaderAt {
            position: Position {
                byte: 0,
                message: self.decoded[slot],
            },
            receive_ns: traffic.time_ns,
            type_id: kind.type_id(),
        };
        self.decoded[slot] += 1;
        let result = decode_payload(header, &traffic.bytes);
        if result.is_err() {
            self.counters.bump(traffic.channel, Count::Malformed);
        }
        Some(result)
    }

    fn control(&self, team: Team) -> Option<&ControlLink> {
        self.controls.iter().find(|c| c.team() == team)
    }

    /// Sends commands (each to its team's port) and keeps re-sending them until replaced.
    /// Commands for a team this link does not control are returned as an error.
    pub fn send(&self, commands: &[RobotCommand]) -> Result<(), Team> {
        for team in [Team::Blue, Team::Yellow] {
            let mine: Vec<RobotCommand> = commands
                .iter()
                .filter(|c| c.robot.team == team)
                .copied()
                .collect();
            if mine.is_empty() {
                continue;
            }
            self.control(team).ok_or(team)?.send(&mine);
        }
        Ok(())
    }

    /// The latest `RobotControlResponse` feedback about a robot.
    pub fn feedback(&self, robot: RobotKey) -> Option<RobotFeedback> {
        self.control(robot.team)?.feedback(robot.id)
    }

    /// The errors the simulator reported on robot control, per team.
    pub fn control_errors(&self) -> Vec<(Team, String, u64)> {
        self.controls
            .iter()
            .flat_map(|c| c.errors().into_iter().map(move |(t, n)| (c.team(), t, n)))
            .collect()
    }

    /// Teleports a scene and waits up to `wait` for the simulator's answer.
    pub fn teleport(&self, scene: &Teleport, wait: Duration) -> io::Result<SimulatorReply> {
        self.simulator.send(&teleport_command(scene), wait)
    }

    /// Sends any `SimulatorCommand` (robot specs, for example) and waits for the answer.
    pub fn simulator_command(
        &self,
        command: &crate::proto::SimulatorCommand,
        wait: Duration,
    ) -> io::Result<SimulatorReply> {
        self.simulator.send(command, wait)
    }

    /// The counters of every channel that saw traffic.
    pub fn stats(&self) -> Vec<(Channel, ChannelStats)> {
        self.counters.snapshot()
    }

    /// The counters of one channel.
    pub fn channel_stats(&self, channel: Channel) -> ChannelStats {
        self.counters.get(channel)
    }

    /// Sends every commanded robot a stop, stops the threads and returns what is still queued.
    pub fn close(mut self, stop_robots: &[RobotKey]) -> Vec<Traffic> {
        let stops: Vec<RobotCommand> = stop_robots.iter().map(|&r| RobotCommand::stop(r)).collect();
        // A team not linked cannot be stopped by us; nothing was sent to it either.
        let _ = self.send(&stops);
        self.shutdown();
        self.inbox.try_iter().collect()
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for control in &mut self.controls {
            control.close();
        }
        for receiver in &mut self.receivers {
            receiver.join();
        }
    }
}

impl Drop for Link {
    fn drop(&mut self) {
        self.shutdown();
    }
}
