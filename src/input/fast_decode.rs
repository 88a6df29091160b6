//! Hand-written protobuf decoding of the payloads that make up nearly all of a log's bytes:
//! vision detection frames (types 2 and 4) and tracker frames (type 5).
//!
//! prost decodes any message through generic per-field code; for these few, flat messages a
//! direct loop over single-byte keys and fixed-width floats is about twice as fast
//! (`docs/benchmarks/reader.md`). The decoder only takes the layout that encoders write: known
//! fields with their declared wire types and keys of one byte. Anything else (an unknown field, a
//! geometry packet, a packed enum list, invalid UTF-8, truncation) makes it give up with `None`,
//! and the caller decodes the payload with prost instead. So whenever this module returns a
//! message it is the one prost would return, and every payload it does not take gets prost's
//! result and prost's error; a property test holds the two equal on random and damaged payloads.

use crate::proto::{
    KickedBall, RobotId, SslDetectionBall, SslDetectionFrame, SslDetectionRobot, SslWrapperPacket,
    TrackedBall, TrackedFrame, TrackedRobot, TrackerWrapperPacket, Vector2, Vector3,
    robo_cup2014_legacy,
};

/// Protobuf wire types this decoder takes.
const VARINT: u8 = 0;
const FIXED64: u8 = 1;
const LEN: u8 = 2;
const FIXED32: u8 = 5;

/// A type-4 payload (`SSL_WrapperPacket`) without geometry, or `None` to leave it to prost.
pub fn vision(bytes: &[u8]) -> Option<Box<SslWrapperPacket>> {
    // Built in place: the packet (with its empty geometry slot) is large to move.
    let mut packet = Box::<SslWrapperPacket>::default();
    fields(bytes, |wire, key| match key {
        (1, LEN) => merge_detection(packet.detection.get_or_insert_default(), wire.len()?),
        (3, VARINT) => wire.varint().map(|v| packet.source = Some(v as i32)),
        _ => None,
    })?;
    Some(packet)
}

/// A type-2 payload (legacy `SSL_WrapperPacket`) without geometry, or `None`.
pub fn legacy_vision(bytes: &[u8]) -> Option<Box<robo_cup2014_legacy::wrapper::SslWrapperPacket>> {
    let mut packet = Box::<robo_cup2014_legacy::wrapper::SslWrapperPacket>::default();
    fields(bytes, |wire, key| match key {
        (1, LEN) => merge_detection(packet.detection.get_or_insert_default(), wire.len()?),
        _ => None,
    })?;
    Some(packet)
}

/// A type-5 payload (`TrackerWrapperPacket`), or `None`.
pub fn tracker(bytes: &[u8]) -> Option<Box<TrackerWrapperPacket>> {
    let mut packet = Box::<TrackerWrapperPacket>::default();
    fields(bytes, |wire, key| match key {
        (1, LEN) => wire.string().map(|s| packet.uuid = Some(s)),
        (2, LEN) => wire.string().map(|s| packet.source_name = Some(s)),
        (3, LEN) => merge_tracked_frame(packet.tracked_frame.get_or_insert_default(), wire.len()?),
        _ => None,
    })?;
    Some(packet)
}

fn merge_detection(frame: &mut SslDetectionFrame, bytes: &[u8]) -> Option<()> {
    fields(bytes, |wire, key| {
        match key {
            (1, VARINT) => frame.frame_number = Some(wire.varint()? as u32),
            (2, FIXED64) => frame.t_capture = Some(wire.f64()?),
            (3, FIXED64) => frame.t_sent = Some(wire.f64()?),
            (4, VARINT) => frame.camera_id = Some(wire.varint()? as u32),
            (5, LEN) => push_merged(&mut frame.balls, wire.len()?, merge_detection_ball)?,
            (6, LEN) => push_merged(&mut frame.robots_yellow, wire.len()?, merge_detection_robot)?,
            (7, LEN) => push_merged(&mut frame.robots_blue, wire.len()?, merge_detection_robot)?,
            (8, FIXED64) => frame.t_capture_camera = Some(wire.f64()?),
            _ => return None,
        }
        Some(())
    })
}

fn merge_detection_ball(ball: &mut SslDetectionBall, bytes: &[u8]) -> Option<()> {
    fields(bytes, |wire, key| {
        let slot = match key {
            (2, VARINT) => {
                ball.area = Some(wire.varint()? as u32);
                return Some(());
            }
            (1, FIXED32) => &mut ball.confidence,
            (3, FIXED32) => &mut ball.x,
            (4, FIXED32) => &mut ball.y,
            (5, FIXED32) => &mut ball.z,
            (6, FIXED32) => &mut ball.pixel_x,
            (7, FIXED32) => &mut ball.pixel_y,
            _ => return None,
        };
        *slot = Some(wire.f32()?);
        Some(())
    })
}

fn merge_detection_robot(robot: &mut SslDetectionRobot, bytes: &[u8]) -> Option<()> {
    fields(bytes, |wire, key| {
        let slot = match key {
            (2, VARINT) => {
                robot.robot_id = Some(wire.varint()? as u32);
                return Some(());
            }
            (1, FIXED32) => &mut robot.confidence,
            (3, FIXED32) => &mut robot.x,
            (4, FIXED32) => &mut robot.y,
            (5, FIXED32) => &mut robot.orientation,
            (6, FIXED32) => &mut robot.pixel_x,
            (7, FIXED32) => &mut robot.pixel_y,
            (8, FIXED32) => &mut robot.height,
            _ => return None,
        };
        *slot = Some(wire.f32()?);
        Some(())
    })
}

fn merge_tracked_frame(frame: &mut TrackedFrame, bytes: &[u8]) -> Option<()> {
    fields(bytes, |wire, key| {
        match key {
            (1, VARINT) => frame.frame_number = Some(wire.varint()? as u32),
            (2, FIXED64) => frame.timestamp = Some(wire.f64()?),
            (3, LEN) => push_merged(&mut frame.balls, wire.len()?, merge_tracked_ball)?,
            (4, LEN) => push_merged(&mut frame.robots, wire.len()?, merge_tracked_robot)?,
            (5, LEN) => merge_kicked_ball(frame.kicked_ball.get_or_insert_default(), wire.len()?)?,
            (6, VARINT) => frame.capabilities.push(wire.varint()? as i32),
            _ => return None,
        }
        Some(())
    })
}

fn merge_tracked_ball(ball: &mut TrackedBall, bytes: &[u8]) -> Option<()> {
    fields(bytes, |wire, key| match key {
        (1, LEN) => merge_vector3(ball.pos.get_or_insert_default(), wire.len()?),
        (2, LEN) => merge_vector3(ball.vel.get_or_insert_default(), wire.len()?),
        (3, FIXED32) => wire.f32().map(|v| ball.visibility = Some(v)),
        _ => None,
    })
}

fn merge_tracked_robot(robot: &mut TrackedRobot, bytes: &[u8]) -> Option<()> {
    fields(bytes, |wire, key| match key {
        (1, LEN) => merge_robot_id(robot.robot_id.get_or_insert_default(), wire.len()?),
        (2, LEN) => merge_vector2(robot.pos.get_or_insert_default(), wire.len()?),
        (3, FIXED32) => wire.f32().map(|v| robot.orientation = Some(v)),
        (4, LEN) => merge_vector2(robot.vel.get_or_insert_default(), wire.len()?),
        (5, FIXED32) => wire.f32().map(|v| robot.vel_angular = Some(v)),
        (6, FIXED32) => wire.f32().map(|v| robot.visibility = Some(v)),
        _ => None,
    })
}

fn merge_kicked_ball(kick: &mut KickedBall, bytes: &[u8]) -> Option<()> {
    fields(bytes, |wire, key| match key {
        (1, LEN) => merge_vector2(kick.pos.get_or_insert_default(), wire.len()?),
        (2, LEN) => merge_vector3(kick.vel.get_or_insert_default(), wire.len()?),
        (3, FIXED64) => wire.f64().map(|v| kick.start_timestamp = Some(v)),
        (4, FIXED64) => wire.f64().map(|v| kick.stop_timestamp = Some(v)),
        (5, LEN) => merge_vector2(kick.stop_pos.get_or_insert_default(), wire.len()?),
        (6, LEN) => merge_robot_id(kick.robot_id.get_or_insert_default(), wire.len()?),
        _ => None,
    })
}

fn merge_robot_id(id: &mut RobotId, bytes: &[u8]) -> Option<()> {
    fields(bytes, |wire, key| match key {
        (1, VARINT) => wire.varint().map(|v| id.id = Some(v as u32)),
        (2, VARINT) => wire.varint().map(|v| id.team = Some(v as i32)),
        _ => None,
    })
}

fn merge_vector2(v: &mut Vector2, bytes: &[u8]) -> Option<()> {
    fields(bytes, |wire, key| {
        let slot = match key {
            (1, FIXED32) => &mut v.x,
            (2, FIXED32) => &mut v.y,
            _ => return None,
        };
        *slot = Some(wire.f32()?);
        Some(())
    })
}

fn merge_vector3(v: &mut Vector3, bytes: &[u8]) -> Option<()> {
    fields(bytes, |wire, key| {
        let slot = match key {
            (1, FIXED32) => &mut v.x,
            (2, FIXED32) => &mut v.y,
            (3, FIXED32) => &mut v.z,
            _ => return None,
        };
        *slot = Some(wire.f32()?);
        Some(())
    })
}

/// Appends a repeated element: a default message with `bytes` merged in, built in place.
#[inline(always)]
fn push_merged<T: Default>(
    list: &mut Vec<T>,
    bytes: &[u8],
    merge: impl FnOnce(&mut T, &[u8]) -> Option<()>,
) -> Option<()> {
    list.push(T::default());
    merge(list.last_mut()?, bytes)
}

/// Runs `field` on every `(field number, wire type)` key of one message, in order; `field`
/// reads the value. Stops with `None` at a key of more than one byte (field numbers above 15)
/// or when `field` does.
#[inline(always)]
fn fields<'a>(
    bytes: &'a [u8],
    mut field: impl FnMut(&mut Wire<'a>, (u8, u8)) -> Option<()>,
) -> Option<()> {
    let mut wire = Wire { bytes };
    while let Some((&key, rest)) = wire.bytes.split_first() {
        if key & 0x80 != 0 {
            return None;
        }
        wire.bytes = rest;
        field(&mut wire, (key >> 3, key & 7))?;
    }
    Some(())
}

/// The unread bytes of one message.
struct Wire<'a> {
    bytes: &'a [u8],
}

impl<'a> Wire<'a> {
    #[inline(always)]
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (head, rest) = self.bytes.split_first_chunk::<N>()?;
        self.bytes = rest;
        Some(*head)
    }

    #[inline(always)]
    fn f32(&mut self) -> Option<f32> {
        self.take().map(f32::from_le_bytes)
    }

    #[inline(always)]
    fn f64(&mut self) -> Option<f64> {
        self.take().map(f64::from_le_bytes)
    }

    /// A varint (negative `int32` values take ten bytes). A tenth byte above 1 overflows 64
    /// bits: prost rejects that, so it is left to prost.
    #[inline(always)]
    fn varint(&mut self) -> Option<u64> {
        if let Some((&byte, rest)) = self.bytes.split_first()
            && byte & 0x80 == 0
        {
            self.bytes = rest;
            return Some(u64::from(byte));
        }
        let mut value = 0u64;
        for (i, &byte) in self.bytes.iter().take(10).enumerate() {
            if i == 9 && byte > 1 {
                return None;
            }
            value |= u64::from(byte & 0x7f) << (7 * i);
            if byte & 0x80 == 0 {
                self.bytes = &self.bytes[i + 1..];
                return Some(value);
            }
        }
        None
    }

    /// A length-delimited value.
    #[inline(always)]
    fn len(&mut self) -> Option<&'a [u8]> {
        let len = usize::try_from(self.varint()?).ok()?;
        if len > self.bytes.len() {
            return None;
        }
        let (value, rest) = self.bytes.split_at(len);
        self.bytes = rest;
        Some(value)
    }

    fn string(&mut self) -> Option<String> {
        std::str::from_utf8(self.len()?).ok().map(str::to_owned)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prost::Message as _;

    fn robot(id: u32) -> SslDetectionRobot {
        SslDetectionRobot {
            confidence: Some(0.9),
            robot_id: Some(id),
            x: Some(-1234.5),
            y: Some(f32::NAN),
            orientation: Some(3.1),
            pixel_x: Some(10.0),
            pixel_y: None,
            height: Some(150.0),
        }
    }

    fn detection_packet() -> SslWrapperPacket {
        SslWrapperPacket {
            detection: Some(SslDetectionFrame {
                frame_number: Some(4_000_000_000),
                t_capture: Some(1.7e9),
                t_sent: Some(1.7e9 + 0.01),
                t_capture_camera: Some(12.5),
                camera_id: Some(7),
                balls: vec![SslDetectionBall {
                    confidence: Some(0.5),
                    area: Some(300),
                    x: Some(1.0),
                    y: Some(-2.0),
                    z: Some(0.0),
                    pixel_x: Some(3.0),
                    pixel_y: Some(4.0),
                }],
                robots_yellow: vec![robot(0), robot(15)],
                robots_blue: vec![robot(3)],
            }),
            geometry: None,
            source: Some(2),
        }
    }

    fn tracker_packet() -> TrackerWrapperPacket {
        let v2 = |x, y| Vector2 {
            x: Some(x),
            y: Some(y),
        };
        let v3 = |x, y, z| Vector3 {
            x: Some(x),
            y: Some(y),
            z: Some(z),
        };
        let id = RobotId {
            id: Some(5),
            team: Some(2),
        };
        TrackerWrapperPacket {
            uuid: Some("6c9c3d7e".into()),
            source_name: Some("TIGERs AutoRef ü".into()),
            tracked_frame: Some(TrackedFrame {
                frame_number: Some(99),
                timestamp: Some(1.7e9),
                balls: vec![TrackedBall {
                    pos: Some(v3(1.0, 2.0, 0.1)),
                    vel: Some(v3(3.0, 0.0, -1.0)),
                    visibility: Some(1.0),
                }],
                robots: vec![TrackedRobot {
                    robot_id: Some(id),
                    pos: Some(v2(-1.0, 0.5)),
                    orientation: Some(0.2),
                    vel: Some(v2(0.0, 0.1)),
                    vel_angular: Some(-0.3),
                    visibility: Some(0.8),
                }],
                kicked_ball: Some(KickedBall {
                    pos: Some(v2(0.0, 0.0)),
                    vel: Some(v3(5.0, 1.0, 0.0)),
                    start_timestamp: Some(1.7e9 - 0.1),
                    stop_timestamp: None,
                    stop_pos: Some(v2(4.0, 0.8)),
                    robot_id: Some(id),
                }),
                capabilities: vec![1, 3],
            }),
        }
    }

    #[test]
    fn takes_what_encoders_write() {
        let vision_bytes = detection_packet().encode_to_vec();
        let fast = vision(&vision_bytes).expect("plain layout");
        assert_eq!(fast.encode_to_vec(), vision_bytes);
        assert!(fast.detection.unwrap().robots_yellow[0].y.unwrap().is_nan());

        let tracker_bytes = tracker_packet().encode_to_vec();
        let fast = tracker(&tracker_bytes).expect("plain layout");
        assert_eq!(*fast, tracker_packet());

        let legacy = robo_cup2014_legacy::wrapper::SslWrapperPacket {
            detection: detection_packet().detection,
            geometry: None,
        };
        let fast = legacy_vision(&legacy.encode_to_vec()).expect("plain layout");
        assert_eq!(fast.encode_to_vec(), legacy.encode_to_vec());
    }

    #[test]
    fn leaves_the_rest_to_prost() {
        let mut with_geometry = detection_packet();
        with_geometry.geometry = Some(Default::default());
        assert!(vision(&with_geometry.encode_to_vec()).is_none());

        let bytes = detection_packet().encode_to_vec();
        // Truncated anywhere inside: never a wrong message.
        for end in 0..bytes.len() {
            if let Some(packet) = vision(&bytes[..end]) {
                let prost = SslWrapperPacket::decode(&bytes[..end]).expect("prost agrees");
                assert_eq!(
                    packet.encode_to_vec(),
                    prost.encode_to_vec(),
                    "cut at {end}"
                );
            }
        }
        // An unknown field (number 9, varint) and a two-byte key (field 16).
        assert!(vision(&[0x48, 0x01]).is_none());
        assert!(vision(&[0x80, 0x01, 0x01]).is_none());
        // Invalid UTF-8 in a string.
        assert!(tracker(&[0x0a, 0x01, 0xff]).is_none());
    }

    #[test]
    fn repeated_optional_messages_merge_as_in_prost() {
        // Two `detection` fields: protobuf merges them (scalars: last wins; lists: appended).
        let first = SslWrapperPacket {
            detection: Some(SslDetectionFrame {
                camera_id: Some(1),
                robots_blue: vec![robot(1)],
                ..Default::default()
            }),
            ..Default::default()
        };
        let second = SslWrapperPacket {
            detection: Some(SslDetectionFrame {
                camera_id: Some(2),
                robots_blue: vec![robot(2)],
                ..Default::default()
            }),
            ..Default::default()
        };
        let mut bytes = first.encode_to_vec();
        bytes.extend(second.encode_to_vec());
        let fast = vision(&bytes).expect("plain layout").detection.unwrap();
        assert_eq!(fast.camera_id, Some(2));
        let ids: Vec<_> = fast.robots_blue.iter().map(|r| r.robot_id).collect();
        assert_eq!(ids, [Some(1), Some(2)]);
    }

    mod equivalence {
        //! Random messages, and random damage to their bytes: whatever the fast decoder takes,
        //! prost decodes to the same message.
        use super::*;
        use proptest::collection::vec;
        use proptest::option::of;
        use proptest::prelude::*;

        fn detection_robot() -> impl Strategy<Value = SslDetectionRobot> {
            let f = || of(any::<f32>());
            (f(), of(any::<u32>()), f(), f(), f(), f(), f(), f()).prop_map(
                |(confidence, robot_id, x, y, orientation, pixel_x, pixel_y, height)| {
                    SslDetectionRobot {
                        confidence,
                        robot_id,
                        x,
                        y,
                        orientation,
                        pixel_x,
                        pixel_y,
                        height,
                    }
                },
            )
        }

        fn vision_packet() -> impl Strategy<Value = SslWrapperPacket> {
            let ball = (of(any::<f32>()), of(any::<u32>()), of(any::<f32>())).prop_map(
                |(confidence, area, z)| SslDetectionBall {
                    confidence,
                    area,
                    x: Some(1.0),
                    y: z,
                    z,
                    pixel_x: confidence,
                    pixel_y: None,
                },
            );
            let frame = (
                of(any::<u32>()),
                of(any::<f64>()),
                of(any::<f64>()),
                of(any::<u32>()),
                vec(ball, 0..3),
                vec(detection_robot(), 0..8),
                vec(detection_robot(), 0..8),
            )
                .prop_map(
                    |(frame_number, t_capture, t_sent, camera_id, balls, y, b)| SslDetectionFrame {
                        frame_number,
                        t_capture,
                        t_sent,
                        t_capture_camera: t_sent,
                        camera_id,
                        balls,
                        robots_yellow: y,
                        robots_blue: b,
                    },
                );
            (of(frame), of(any::<i32>())).prop_map(|(detection, source)| SslWrapperPacket {
                detection,
                geometry: None,
                source,
            })
        }

        fn tracker_packet() -> impl Strategy<Value = TrackerWrapperPacket> {
            let v2 = || {
                of((any::<f32>(), of(any::<f32>())))
                    .prop_map(|v| v.map(|(x, y)| Vector2 { x: Some(x), y }))
            };
            let v3 = || {
                of((any::<f32>(), any::<f32>(), of(any::<f32>()))).prop_map(|v| {
                    v.map(|(x, y, z)| Vector3 {
                        x: Some(x),
                        y: Some(y),
                        z,
                    })
                })
            };
            let id = || {
                of((of(any::<u32>()), of(any::<i32>())))
                    .prop_map(|v| v.map(|(id, team)| RobotId { id, team }))
            };
            let robot = (id(), v2(), of(any::<f32>()), v2(), of(any::<f32>())).prop_map(
                |(robot_id, pos, orientation, vel, vel_angular)| TrackedRobot {
                    robot_id,
                    pos,
                    orientation,
                    vel,
                    vel_angular,
                    visibility: orientation,
                },
            );
            let ball =
                (v3(), v3(), of(any::<f32>())).prop_map(|(pos, vel, visibility)| TrackedBall {
                    pos,
                    vel,
                    visibility,
                });
            let kick = of((v2(), v3(), of(any::<f64>()), id())).prop_map(|k| {
                k.map(|(pos, vel, start_timestamp, robot_id)| KickedBall {
                    pos,
                    vel,
                    start_timestamp,
                    stop_timestamp: start_timestamp,
                    stop_pos: pos,
                    robot_id,
                })
            });
            let frame = (
                of(any::<u32>()),
                of(any::<f64>()),
                vec(ball, 0..3),
                vec(robot, 0..12),
                kick,
                vec(any::<i32>(), 0..4),
            )
                .prop_map(
                    |(frame_number, timestamp, balls, robots, kicked_ball, capabilities)| {
                        TrackedFrame {
                            frame_number,
                            timestamp,
                            balls,
                            robots,
                            kicked_ball,
                            capabilities,
                        }
                    },
                );
            (of(".*"), of("[a-z ]*"), of(frame)).prop_map(|(uuid, source_name, tracked_frame)| {
                TrackerWrapperPacket {
                    uuid,
                    source_name,
                    tracked_frame,
                }
            })
        }

        /// Damage to an encoding: a cut, a changed byte, or inserted bytes.
        #[derive(Debug, Clone)]
        enum Damage {
            Cut(prop::sample::Index),
            Set(prop::sample::Index, u8),
            Insert(prop::sample::Index, Vec<u8>),
        }

        fn damage() -> impl Strategy<Value = Damage> {
            prop_oneof![
                any::<prop::sample::Index>().prop_map(Damage::Cut),
                (any::<prop::sample::Index>(), any::<u8>()).prop_map(|(i, b)| Damage::Set(i, b)),
                (any::<prop::sample::Index>(), vec(any::<u8>(), 1..6))
                    .prop_map(|(i, b)| Damage::Insert(i, b)),
            ]
        }

        fn damaged(mut bytes: Vec<u8>, damage: &Damage) -> Vec<u8> {
            if bytes.is_empty() {
                return bytes;
            }
            match damage {
                Damage::Cut(i) => bytes.truncate(i.index(bytes.len())),
                Damage::Set(i, b) => {
                    let i = i.index(bytes.len());
                    bytes[i] = *b;
                }
                Damage::Insert(i, extra) => {
                    let i = i.index(bytes.len());
                    bytes.splice(i..i, extra.iter().copied());
                }
            }
            bytes
        }

        /// Whatever `fast` takes, prost decodes to the same message (compared by encoding, so
        /// that NaNs compare by their bits).
        fn agrees<T: prost::Message + Default>(
            fast: fn(&[u8]) -> Option<Box<T>>,
            bytes: &[u8],
        ) -> Result<(), TestCaseError> {
            if let Some(message) = fast(bytes) {
                match T::decode(bytes) {
                    Ok(prost) => prop_assert_eq!(message.encode_to_vec(), prost.encode_to_vec()),
                    Err(e) => prop_assert!(false, "taken, but prost says {}", e),
                }
            }
            Ok(())
        }

        proptest! {
            #[test]
            fn vision_agrees_with_prost(packet in vision_packet(), hurt in vec(damage(), 0..3)) {
                let bytes = packet.encode_to_vec();
                prop_assert!(vision(&bytes).is_some(), "an encoder's layout is taken");
                agrees(vision, &bytes)?;
                let legacy = robo_cup2014_legacy::wrapper::SslWrapperPacket {
                    detection: packet.detection,
                    geometry: None,
                };
                let legacy_bytes = legacy.encode_to_vec();
                prop_assert!(legacy_vision(&legacy_bytes).is_some());
                agrees(legacy_vision, &legacy_bytes)?;
                let bad = hurt.iter().fold(bytes, damaged);
                agrees(vision, &bad)?;
                agrees(legacy_vision, &bad)?;
            }

            #[test]
            fn tracker_agrees_with_prost(packet in tracker_packet(), hurt in vec(damage(), 0..3)) {
                let bytes = packet.encode_to_vec();
                prop_assert!(tracker(&bytes).is_some(), "an encoder's layout is taken");
                agrees(tracker, &bytes)?;
                let bad = hurt.iter().fold(bytes, damaged);
                agrees(tracker, &bad)?;
            }
        }
    }
}
