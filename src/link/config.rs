//! Where the link listens and sends: the league's default addresses and ports, the simulator's
//! `udp://HOST[:PORT]` address, and the resend rate, with the source of every default.

use std::net::{IpAddr, Ipv4Addr, SocketAddr, ToSocketAddrs};
use std::time::Duration;

use crate::world::Team;

/// SSL vision as the simulators publish it: 224.5.23.2:10020 (grSim and the ER-Force simulator;
/// `shared/simulators.md` §1.5). A real ssl-vision uses port 10006.
pub const DEFAULT_VISION: SocketAddr =
    SocketAddr::new(IpAddr::V4(Ipv4Addr::new(224, 5, 23, 2)), 10020);
/// The league's tracker (`TrackerWrapperPacket`): 224.5.23.2:10010.
pub const DEFAULT_TRACKER: SocketAddr =
    SocketAddr::new(IpAddr::V4(Ipv4Addr::new(224, 5, 23, 2)), 10010);
/// The game controller's referee messages: 224.5.23.1:10003.
pub const DEFAULT_REFEREE: SocketAddr =
    SocketAddr::new(IpAddr::V4(Ipv4Addr::new(224, 5, 23, 1)), 10003);
/// The simulation protocol's simulator-control port (`SimulatorCommand`); the blue and yellow
/// robot-control ports follow it (10301, 10302), as the protocol lays them out.
pub const DEFAULT_SIMULATOR_PORT: u16 = 10300;

/// Commands are re-sent at this rate (Hz) even when the caller has nothing new: grSim zeroes a
/// robot's wheels after 1 s without a command and the ER-Force simulator puts it on standby
/// after 0.1 s (`shared/simulators.md` §1.1, §1.2), so 60 Hz (the vision rate, the rate teams
/// command at) leaves six chances within the stricter timeout.
pub const DEFAULT_RESEND_HZ: f64 = 60.0;

/// A simulator speaking the SSL simulation protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SimulatorAddress {
    /// Where `SimulatorCommand`s go (port 10300 by default).
    pub control: SocketAddr,
    /// Where the blue team's `RobotControl` goes (10301 by default).
    pub blue: SocketAddr,
    /// Where the yellow team's `RobotControl` goes (10302 by default).
    pub yellow: SocketAddr,
}

impl SimulatorAddress {
    /// A simulator at `host` with its control port `port` and the team ports after it.
    pub fn at(host: IpAddr, port: u16) -> Result<SimulatorAddress, AddressError> {
        let team_port = |offset: u16| {
            port.checked_add(offset)
                .ok_or(AddressError::PortRange { port })
        };
        Ok(SimulatorAddress {
            control: SocketAddr::new(host, port),
            blue: SocketAddr::new(host, team_port(1)?),
            yellow: SocketAddr::new(host, team_port(2)?),
        })
    }

    /// Parses `udp://HOST[:PORT]` (the scheme may be left out); `PORT` is the control port
    /// and defaults to 10300; the team ports are `PORT+1` (blue) and `PORT+2` (yellow).
    pub fn parse(text: &str) -> Result<SimulatorAddress, AddressError> {
        let rest = match text.split_once("://") {
            Some(("udp", rest)) => rest,
            Some((scheme, _)) => {
                return Err(AddressError::Scheme {
                    text: text.to_owned(),
                    scheme: scheme.to_owned(),
                });
            }
            None => text,
        };
        let rest = rest.trim_end_matches('/');
        let (host, port) = split_host_port(rest, DEFAULT_SIMULATOR_PORT)
            .ok_or_else(|| AddressError::Syntax(text.to_owned()))?;
        SimulatorAddress::at(resolve(host, text)?, port)
    }

    /// The robot-control address of a team.
    pub fn team(&self, team: Team) -> SocketAddr {
        match team {
            Team::Blue => self.blue,
            Team::Yellow => self.yellow,
        }
    }
}

impl Default for SimulatorAddress {
    fn default() -> Self {
        SimulatorAddress {
            control: SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), DEFAULT_SIMULATOR_PORT),
            blue: SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), DEFAULT_SIMULATOR_PORT + 1),
            yellow: SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), DEFAULT_SIMULATOR_PORT + 2),
        }
    }
}

/// Why an address did not parse.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum AddressError {
    #[error("{0:?} is not HOST[:PORT] (e.g. udp://127.0.0.1:10300 or 224.5.23.2:10020)")]
    Syntax(String),
    #[error(
        "{text:?}: scheme {scheme:?} is not supported; the simulation protocol runs over udp://"
    )]
    Scheme { text: String, scheme: String },
    #[error("{text:?}: host {host:?} does not resolve to an IPv4 address")]
    Unresolved { text: String, host: String },
    #[error("control port {port} leaves no room for the two team ports after it")]
    PortRange { port: u16 },
}

/// Splits `HOST[:PORT]` (IPv6 hosts in brackets), with `default` as the port.
fn split_host_port(text: &str, default: u16) -> Option<(&str, u16)> {
    if let Some(rest) = text.strip_prefix('[') {
        let (host, after) = rest.split_once(']')?;
        return match after.strip_prefix(':') {
            Some(port) => Some((host, port.parse().ok()?)),
            None if after.is_empty() => Some((host, default)),
            None => None,
        };
    }
    match text.rsplit_once(':') {
        Some((host, port)) if !host.contains(':') => Some((host, port.parse().ok()?)),
        Some(_) => None,
        None => Some((text, default)),
    }
    .filter(|(host, _)| !host.is_empty())
}

/// The IP address of a host name or literal (IPv4 preferred: the league's multicast is IPv4).
fn resolve(host: &str, text: &str) -> Result<IpAddr, AddressError> {
    if let Ok(ip) = host.parse::<IpAddr>() {
        return Ok(ip);
    }
    let unresolved = || AddressError::Unresolved {
        text: text.to_owned(),
        host: host.to_owned(),
    };
    let addrs: Vec<SocketAddr> = (host, 0)
        .to_socket_addrs()
        .map_err(|_| unresolved())?
        .collect();
    addrs
        .iter()
        .find(|a| a.is_ipv4())
        .map(SocketAddr::ip)
        .ok_or_else(unresolved)
}

/// Parses `HOST:PORT` or `PORT` (then on `default`'s host) for a receive address.
pub fn parse_listen(text: &str, default: SocketAddr) -> Result<SocketAddr, AddressError> {
    if let Ok(port) = text.parse::<u16>() {
        return Ok(SocketAddr::new(default.ip(), port));
    }
    let (host, port) = split_host_port(text.strip_prefix("udp://").unwrap_or(text), default.port())
        .ok_or_else(|| AddressError::Syntax(text.to_owned()))?;
    Ok(SocketAddr::new(resolve(host, text)?, port))
}

/// Everything the link needs to know.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkConfig {
    /// Vision (`SSL_WrapperPacket`): a multicast group to join, or a unicast address to bind.
    pub vision: SocketAddr,
    /// Tracker packets, if wanted.
    pub tracker: Option<SocketAddr>,
    /// Referee messages, if wanted.
    pub referee: Option<SocketAddr>,
    /// The local interface multicast groups are joined on (`0.0.0.0`: the system's choice).
    pub interface: Ipv4Addr,
    /// The simulator the commands go to.
    pub simulator: SimulatorAddress,
    /// The teams whose robots this link commands.
    pub teams: Vec<Team>,
    /// How often the latest commands are re-sent.
    pub resend_period: Duration,
}

impl Default for LinkConfig {
    fn default() -> Self {
        LinkConfig {
            vision: DEFAULT_VISION,
            tracker: Some(DEFAULT_TRACKER),
            referee: Some(DEFAULT_REFEREE),
            interface: Ipv4Addr::UNSPECIFIED,
            simulator: SimulatorAddress::default(),
            teams: vec![Team::Blue],
            resend_period: Duration::from_secs_f64(1.0 / DEFAULT_RESEND_HZ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v4(a: u8, b: u8, c: u8, d: u8) -> IpAddr {
        IpAddr::V4(Ipv4Addr::new(a, b, c, d))
    }

    #[test]
    fn simulator_urls_give_the_protocol_port_layout() {
        let sim = SimulatorAddress::parse("udp://127.0.0.1").unwrap();
        assert_eq!(sim.control, SocketAddr::new(v4(127, 0, 0, 1), 10300));
        assert_eq!(sim.blue.port(), 10301);
        assert_eq!(sim.yellow.port(), 10302);
        let sim = SimulatorAddress::parse("udp://10.0.0.7:20300/").unwrap();
        assert_eq!(sim.control, SocketAddr::new(v4(10, 0, 0, 7), 20300));
        assert_eq!(
            sim.team(Team::Yellow),
            SocketAddr::new(v4(10, 0, 0, 7), 20302)
        );
        assert_eq!(
            SimulatorAddress::parse("localhost:10300")
                .unwrap()
                .control
                .ip(),
            v4(127, 0, 0, 1)
        );
        assert_eq!(
            SimulatorAddress::parse("udp://[::1]:7")
                .unwrap()
                .control
                .port(),
            7
        );
    }

    #[test]
    fn bad_simulator_urls_say_why() {
        assert!(matches!(
            SimulatorAddress::parse("tcp://host"),
            Err(AddressError::Scheme { .. })
        ));
        assert!(matches!(
            SimulatorAddress::parse("udp://:10300"),
            Err(AddressError::Syntax(_))
        ));
        assert!(matches!(
            SimulatorAddress::parse("udp://a:b"),
            Err(AddressError::Syntax(_))
        ));
        assert_eq!(
            SimulatorAddress::parse("udp://1.2.3.4:65535"),
            Err(AddressError::PortRange { port: 65535 })
        );
    }

    #[test]
    fn listen_addresses_take_a_port_alone() {
        assert_eq!(
            parse_listen("10006", DEFAULT_VISION).unwrap(),
            SocketAddr::new(v4(224, 5, 23, 2), 10006)
        );
        assert_eq!(
            parse_listen("127.0.0.1:5000", DEFAULT_VISION).unwrap(),
            SocketAddr::new(v4(127, 0, 0, 1), 5000)
        );
        assert!(parse_listen("nonsense:port", DEFAULT_VISION).is_err());
    }
}
