//! [`LiveFrames`]: the [`FrameBuilder`] fed packet by packet as they arrive (from a simulator
//! or a network link) instead of from a log, answering with the newest frame after each push.
//! The packets become log messages here, so the frames are exactly those a recording of the
//! same packets would give.

use super::config::WorldConfig;
use super::frame::Frame;
use super::frame_builder::FrameBuilder;
use crate::error::Position;
use crate::input::{LogMessage, Message};
use crate::proto;

/// A frame builder for packets arriving now.
#[derive(Debug)]
pub struct LiveFrames {
    builder: FrameBuilder,
    messages: u64,
}

impl LiveFrames {
    pub fn new(config: WorldConfig) -> Self {
        LiveFrames {
            builder: FrameBuilder::new(config),
            messages: 0,
        }
    }

    fn push(&mut self, receive_ns: i64, message: Message) {
        self.builder.push(&LogMessage {
            position: Position {
                byte: 0,
                message: self.messages,
            },
            receive_ns,
            message,
        });
        self.messages += 1;
    }

    /// A vision packet received at `receive_ns` (ns since the Unix epoch).
    pub fn push_vision(&mut self, receive_ns: i64, packet: &proto::SslWrapperPacket) {
        self.push(receive_ns, Message::Vision2014(Box::new(packet.clone())));
    }

    /// A game-controller message received at `receive_ns`.
    pub fn push_referee(&mut self, receive_ns: i64, packet: &proto::Referee) {
        self.push(receive_ns, Message::Referee(Box::new(packet.clone())));
    }

    /// The newest frame finished since the last call (older ones are dropped: a controller
    /// acts on the latest state only).
    pub fn newest_frame(&mut self) -> Option<Frame> {
        let mut newest = None;
        while let Some(frame) = self.builder.pop_frame() {
            newest = Some(frame);
        }
        newest
    }
}
