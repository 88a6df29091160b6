//! What crosses the link: [`Traffic`] (one datagram, received or sent, with its wall-clock time
//! and the [`Channel`] it belongs to) and the per-channel counters every socket thread updates.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use serde::Serialize;

use crate::input::MessageKind;
use crate::world::Team;

/// The largest UDP payload over IPv4 (65,535 − 8-byte UDP header − 20-byte IP header); every
/// receive buffer has this fixed size, so no datagram is cut and none sizes an allocation.
pub const MAX_DATAGRAM: usize = 65_507;

/// The stream a datagram belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// `SSL_WrapperPacket` received.
    Vision,
    /// `TrackerWrapperPacket` received.
    Tracker,
    /// `Referee` received.
    Referee,
    /// `RobotControl` sent to a team's control port.
    RobotControl(Team),
    /// `RobotControlResponse` received from a team's control port.
    RobotControlResponse(Team),
    /// `SimulatorCommand` sent to the simulator-control port.
    SimulatorCommand,
    /// `SimulatorResponse` received from the simulator-control port.
    SimulatorResponse,
}

impl Channel {
    pub const ALL: [Channel; 9] = [
        Channel::Vision,
        Channel::Tracker,
        Channel::Referee,
        Channel::RobotControl(Team::Blue),
        Channel::RobotControl(Team::Yellow),
        Channel::RobotControlResponse(Team::Blue),
        Channel::RobotControlResponse(Team::Yellow),
        Channel::SimulatorCommand,
        Channel::SimulatorResponse,
    ];

    /// The SSL log message kind of the league streams (vision, tracker, referee); the
    /// simulation protocol has no SSL log type.
    pub fn log_kind(self) -> Option<MessageKind> {
        match self {
            Channel::Vision => Some(MessageKind::Vision2014),
            Channel::Tracker => Some(MessageKind::Tracker),
            Channel::Referee => Some(MessageKind::Referee),
            _ => None,
        }
    }

    /// The protobuf message name the datagrams carry.
    pub fn schema_name(self) -> &'static str {
        match self {
            Channel::Vision => "SSL_WrapperPacket",
            Channel::Tracker => "TrackerWrapperPacket",
            Channel::Referee => "Referee",
            Channel::RobotControl(_) => "RobotControl",
            Channel::RobotControlResponse(_) => "RobotControlResponse",
            Channel::SimulatorCommand => "SimulatorCommand",
            Channel::SimulatorResponse => "SimulatorResponse",
        }
    }

    /// A short name for tables and MCAP topics (`robot_control_blue`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Channel::Vision => "vision",
            Channel::Tracker => "tracker",
            Channel::Referee => "referee",
            Channel::RobotControl(Team::Blue) => "robot_control_blue",
            Channel::RobotControl(Team::Yellow) => "robot_control_yellow",
            Channel::RobotControlResponse(Team::Blue) => "robot_control_response_blue",
            Channel::RobotControlResponse(Team::Yellow) => "robot_control_response_yellow",
            Channel::SimulatorCommand => "simulator_command",
            Channel::SimulatorResponse => "simulator_response",
        }
    }

    /// Whether the link sends (rather than receives) on this channel.
    pub fn is_sent(self) -> bool {
        matches!(self, Channel::RobotControl(_) | Channel::SimulatorCommand)
    }

    fn index(self) -> usize {
        Channel::ALL.iter().position(|c| *c == self).unwrap_or(0)
    }
}

/// One datagram that crossed the link.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Traffic {
    pub channel: Channel,
    /// Wall-clock time it was received or sent (ns since the Unix epoch, as SSL logs stamp).
    pub time_ns: i64,
    /// The other end.
    pub peer: SocketAddr,
    pub bytes: Vec<u8>,
}

/// The wall clock in ns since the Unix epoch (0 if the clock is set before 1970).
pub fn now_ns() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
}

/// What happened on one channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ChannelStats {
    /// Datagrams received or sent.
    pub datagrams: u64,
    pub bytes: u64,
    /// Received datagrams that did not decode as the channel's message; ignored.
    pub malformed: u64,
    /// Received datagrams from another sender than the one asked; ignored.
    pub unexpected: u64,
    /// Datagrams dropped because the consumer fell behind (the queue is bounded).
    pub dropped: u64,
    /// Socket errors (a send refused, a receive failed).
    pub errors: u64,
}

/// Counters of every channel, shared by the socket threads.
#[derive(Debug, Default)]
pub struct Counters {
    cells: [[AtomicU64; 6]; Channel::ALL.len()],
}

/// Which counter to bump.
#[derive(Clone, Copy, Debug)]
pub enum Count {
    Malformed,
    Unexpected,
    Dropped,
    Error,
}

impl Counters {
    pub fn shared() -> Arc<Counters> {
        Arc::new(Counters::default())
    }

    /// Counts one datagram of `len` bytes.
    pub fn datagram(&self, channel: Channel, len: usize) {
        let cell = &self.cells[channel.index()];
        cell[0].fetch_add(1, Ordering::Relaxed);
        cell[1].fetch_add(len as u64, Ordering::Relaxed);
    }

    pub fn bump(&self, channel: Channel, what: Count) {
        let slot = match what {
            Count::Malformed => 2,
            Count::Unexpected => 3,
            Count::Dropped => 4,
            Count::Error => 5,
        };
        self.cells[channel.index()][slot].fetch_add(1, Ordering::Relaxed);
    }

    /// The counters of one channel now.
    pub fn get(&self, channel: Channel) -> ChannelStats {
        let c = &self.cells[channel.index()];
        let v = |i: usize| c[i].load(Ordering::Relaxed);
        ChannelStats {
            datagrams: v(0),
            bytes: v(1),
            malformed: v(2),
            unexpected: v(3),
            dropped: v(4),
            errors: v(5),
        }
    }

    /// Every channel that saw anything, in [`Channel::ALL`] order.
    pub fn snapshot(&self) -> Vec<(Channel, ChannelStats)> {
        Channel::ALL
            .iter()
            .map(|&c| (c, self.get(c)))
            .filter(|(_, s)| *s != ChannelStats::default())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counters_keep_channels_apart() {
        let counters = Counters::default();
        counters.datagram(Channel::Vision, 100);
        counters.datagram(Channel::Vision, 50);
        counters.bump(
            Channel::RobotControlResponse(Team::Yellow),
            Count::Malformed,
        );
        let vision = counters.get(Channel::Vision);
        assert_eq!(
            (vision.datagrams, vision.bytes, vision.malformed),
            (2, 150, 0)
        );
        let snapshot = counters.snapshot();
        assert_eq!(snapshot.len(), 2);
        assert_eq!(snapshot[1].0, Channel::RobotControlResponse(Team::Yellow));
        assert_eq!(snapshot[1].1.malformed, 1);
    }

    #[test]
    fn only_league_streams_have_a_log_type() {
        assert_eq!(Channel::Vision.log_kind(), Some(MessageKind::Vision2014));
        assert_eq!(Channel::Referee.log_kind(), Some(MessageKind::Referee));
        assert_eq!(Channel::SimulatorCommand.log_kind(), None);
        assert!(Channel::RobotControl(Team::Blue).is_sent());
        assert!(!Channel::RobotControlResponse(Team::Blue).is_sent());
    }
}
