//! Receiving sockets: one thread per subscribed stream (vision, tracker, referee) that reads
//! datagrams into a fixed [`MAX_DATAGRAM`] buffer, stamps them with the wall clock and hands
//! them to the link's bounded inbox. Multicast groups are joined with `SO_REUSEADDR`, so the
//! link listens beside other programs (the recorder, a team's AI); a unicast address is bound as
//! given (port 0: an ephemeral port, as the tests use).

use std::io;
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, TrySendError};
use std::thread::JoinHandle;
use std::time::Duration;

use socket2::{Domain, Protocol, Socket, Type};

use super::traffic::{Channel, Count, Counters, MAX_DATAGRAM, Traffic, now_ns};

/// How long a blocking receive waits before the thread looks at its stop flag: a tenth of a
/// second bounds how long closing the link takes.
pub const POLL: Duration = Duration::from_millis(100);

/// A socket bound to receive `addr`: joined to the group if `addr` is multicast (bound to the
/// group's port on every interface), bound to `addr` itself otherwise.
pub fn bind_receiver(addr: SocketAddr, interface: Ipv4Addr) -> io::Result<UdpSocket> {
    let multicast = addr.ip().is_multicast();
    let socket = Socket::new(Domain::for_address(addr), Type::DGRAM, Some(Protocol::UDP))?;
    if multicast {
        socket.set_reuse_address(true)?;
    }
    let bind = match (multicast, addr.ip()) {
        (true, IpAddr::V4(_)) => SocketAddr::new(IpAddr::V4(Ipv4Addr::UNSPECIFIED), addr.port()),
        (true, IpAddr::V6(_)) => SocketAddr::new(IpAddr::V6(Ipv6Addr::UNSPECIFIED), addr.port()),
        (false, _) => addr,
    };
    socket.bind(&bind.into())?;
    let socket: UdpSocket = socket.into();
    match addr.ip() {
        IpAddr::V4(group) if multicast => socket.join_multicast_v4(&group, &interface)?,
        IpAddr::V6(group) if multicast => socket.join_multicast_v6(&group, 0)?,
        _ => {}
    }
    socket.set_read_timeout(Some(POLL))?;
    Ok(socket)
}

/// Whether a receive error only means "nothing arrived in time".
pub fn is_timeout(error: &io::Error) -> bool {
    matches!(
        error.kind(),
        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut | io::ErrorKind::Interrupted
    )
}

/// A thread reading one socket into the inbox until its stop flag is set.
pub struct ReceiveThread {
    handle: Option<JoinHandle<()>>,
}

impl ReceiveThread {
    /// Starts reading `socket` as `channel`.
    pub fn spawn(
        socket: UdpSocket,
        channel: Channel,
        inbox: SyncSender<Traffic>,
        counters: Arc<Counters>,
        stop: Arc<AtomicBool>,
    ) -> io::Result<ReceiveThread> {
        let handle = std::thread::Builder::new()
            .name(format!("link-{}", channel.name()))
            .spawn(move || {
                let mut buf = vec![0u8; MAX_DATAGRAM];
                while !stop.load(Ordering::Relaxed) {
                    match socket.recv_from(&mut buf) {
                        Ok((len, peer)) => {
                            counters.datagram(channel, len);
                            let traffic = Traffic {
                                channel,
                                time_ns: now_ns(),
                                peer,
                                bytes: buf[..len].to_vec(),
                            };
                            match inbox.try_send(traffic) {
                                Ok(()) => {}
                                Err(TrySendError::Full(_)) => {
                                    counters.bump(channel, Count::Dropped)
                                }
                                Err(TrySendError::Disconnected(_)) => break,
                            }
                        }
                        Err(error) if is_timeout(&error) => {}
                        Err(_) => {
                            counters.bump(channel, Count::Error);
                            // A failing socket must not spin a core.
                            std::thread::sleep(POLL);
                        }
                    }
                }
            })?;
        Ok(ReceiveThread {
            handle: Some(handle),
        })
    }

    /// Waits for the thread (its stop flag must be set).
    pub fn join(&mut self) {
        if let Some(handle) = self.handle.take() {
            // A panic cannot happen in the loop above; if one did, the link still closes.
            let _ = handle.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc::sync_channel;

    #[test]
    fn unicast_datagrams_reach_the_inbox_with_their_sender() {
        let socket = bind_receiver("127.0.0.1:0".parse().unwrap(), Ipv4Addr::UNSPECIFIED).unwrap();
        let addr = socket.local_addr().unwrap();
        let (tx, rx) = sync_channel(4);
        let counters = Counters::shared();
        let stop = Arc::new(AtomicBool::new(false));
        let mut thread =
            ReceiveThread::spawn(socket, Channel::Referee, tx, counters.clone(), stop.clone())
                .unwrap();
        let sender = UdpSocket::bind("127.0.0.1:0").unwrap();
        sender.send_to(b"\x08\x01", addr).unwrap();
        let got = rx.recv_timeout(Duration::from_secs(5)).expect("a datagram");
        assert_eq!(got.channel, Channel::Referee);
        assert_eq!(got.bytes, b"\x08\x01");
        assert_eq!(got.peer, sender.local_addr().unwrap());
        assert!(got.time_ns > 0);
        stop.store(true, Ordering::Relaxed);
        thread.join();
        assert_eq!(counters.get(Channel::Referee).datagrams, 1);
    }

    #[test]
    fn a_full_inbox_drops_and_counts() {
        let socket = bind_receiver("127.0.0.1:0".parse().unwrap(), Ipv4Addr::UNSPECIFIED).unwrap();
        let addr = socket.local_addr().unwrap();
        let (tx, rx) = sync_channel(1);
        let counters = Counters::shared();
        let stop = Arc::new(AtomicBool::new(false));
        let mut thread =
            ReceiveThread::spawn(socket, Channel::Vision, tx, counters.clone(), stop.clone())
                .unwrap();
        let sender = UdpSocket::bind("127.0.0.1:0").unwrap();
        for _ in 0..3 {
            sender.send_to(b"x", addr).unwrap();
        }
        // Bounded wait: the three datagrams are counted within five seconds on any machine.
        let deadline = std::time::Instant::now() + Duration::from_secs(5);
        while counters.get(Channel::Vision).datagrams < 3 && std::time::Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(5));
        }
        stop.store(true, Ordering::Relaxed);
        thread.join();
        let stats = counters.get(Channel::Vision);
        assert_eq!((stats.datagrams, stats.dropped), (3, 2));
        assert_eq!(rx.try_iter().count(), 1);
    }
}
