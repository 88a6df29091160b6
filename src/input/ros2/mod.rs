//! ROS 2 messages in MCAP recordings (rosbag2: message encoding `cdr`, schemas `ros2msg` or
//! `ros2idl`), turned back into the league's protobuf messages.
//!
//! A channel's schema record is parsed ([`schema`], [`idl`]) into struct types; each message
//! body is decoded by [`cdr`] into a value tree; a mapping chosen by the schema's type name
//! ([`RosType`]) builds the protobuf message it stands for, which is encoded so that it flows
//! through the same records as a protobuf MCAP or an SSL log. Mappings:
//!
//! | ROS type | bridge | becomes |
//! |---|---|---|
//! | `ssl_league_msgs/msg/VisionWrapper` | A-Team `ssl_ros_bridge` | `SSL_WrapperPacket` ([`ateam`]) |
//! | `ssl_league_msgs/msg/Referee` | A-Team | `Referee` (mirrored; metres → mm for `designated_position`) |
//! | `robocup_ssl_msgs/msg/DetectionFrame` | CON-SAI `robocup_ssl_comm` | `SSL_WrapperPacket` with a detection (mirrored) |
//! | `robocup_ssl_msgs/msg/GeometryData` | CON-SAI | `SSL_WrapperPacket` with geometry (mirrored) |
//! | `robocup_ssl_msgs/msg/Referee` | CON-SAI | `Referee` (mirrored) |
//!
//! "Mirrored" types copy the protobuf field by field ([`mirror`]). Any other ROS type is listed
//! by `info` and skipped with a count.

pub mod ateam;
pub mod cdr;
pub mod idl;
pub mod mirror;
pub mod schema;

use std::sync::OnceLock;

use prost::Message as _;
use prost_reflect::{DescriptorPool, DynamicMessage, MessageDescriptor};

use self::cdr::{Decoder, Msg};
use self::mirror::Rules;
use super::log_format::type_id;

/// A ROS 2 message type that maps onto an SSL message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RosType {
    /// `ssl_league_msgs/msg/VisionWrapper`.
    AteamVision,
    /// `ssl_league_msgs/msg/Referee`.
    AteamReferee,
    /// `robocup_ssl_msgs/msg/DetectionFrame`.
    ConsaiDetection,
    /// `robocup_ssl_msgs/msg/GeometryData`.
    ConsaiGeometry,
    /// `robocup_ssl_msgs/msg/Referee`.
    ConsaiReferee,
}

/// A-Team referee: the packet time is `timestamp`; the designated position is in metres.
const ATEAM_REFEREE: Rules = Rules {
    renames: &[("timestamp", "packet_timestamp")],
    scaled: &[("designated_position", 1000.0)],
};

impl RosType {
    /// The mapping for a schema name (`pkg/msg/Type`, or `pkg/Type`).
    pub fn from_schema_name(name: &str) -> Option<RosType> {
        Some(match schema::canonical_name(name).as_str() {
            "ssl_league_msgs/VisionWrapper" => RosType::AteamVision,
            "ssl_league_msgs/Referee" => RosType::AteamReferee,
            "robocup_ssl_msgs/DetectionFrame" => RosType::ConsaiDetection,
            "robocup_ssl_msgs/GeometryData" => RosType::ConsaiGeometry,
            "robocup_ssl_msgs/Referee" => RosType::ConsaiReferee,
            _ => return None,
        })
    }

    /// The SSL log type of the messages it becomes.
    pub fn ssl_type(self) -> i32 {
        match self {
            RosType::AteamVision | RosType::ConsaiDetection | RosType::ConsaiGeometry => {
                type_id::VISION_2014
            }
            RosType::AteamReferee | RosType::ConsaiReferee => type_id::REFEREE,
        }
    }
}

/// The protobuf descriptors compiled into ssl-skills.
fn pool() -> &'static DescriptorPool {
    static POOL: OnceLock<DescriptorPool> = OnceLock::new();
    POOL.get_or_init(|| {
        DescriptorPool::decode(crate::proto::DESCRIPTOR_SET).expect("the built-in descriptor set")
    })
}

fn descriptor(name: &str) -> MessageDescriptor {
    pool()
        .get_message_by_name(name)
        .unwrap_or_else(|| panic!("the built-in descriptor set defines {name}"))
}

/// How the schema of a channel is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SchemaEncoding {
    Msg,
    Idl,
}

impl SchemaEncoding {
    /// The encoding named in an MCAP schema record, if it is a ROS 2 one.
    pub fn from_mcap(name: &str) -> Option<SchemaEncoding> {
        match name {
            "ros2msg" => Some(SchemaEncoding::Msg),
            "ros2idl" => Some(SchemaEncoding::Idl),
            _ => None,
        }
    }
}

/// A ROS 2 channel that ssl-skills reads: its mapping and its schema's decoder.
#[derive(Debug)]
pub struct RosChannel {
    kind: RosType,
    decoder: Decoder,
}

impl RosChannel {
    /// Prepares a channel from its schema record; an error says why it cannot be read.
    pub fn new(
        kind: RosType,
        schema_name: &str,
        encoding: SchemaEncoding,
        data: &[u8],
    ) -> Result<RosChannel, String> {
        let text = std::str::from_utf8(data)
            .map_err(|e| format!("the {schema_name} schema is not UTF-8 text ({e})"))?;
        let parsed = match encoding {
            SchemaEncoding::Msg => schema::parse_msg(schema_name, text),
            SchemaEncoding::Idl => idl::parse_idl(schema_name, text),
        }
        .map_err(|e| format!("the {schema_name} schema does not parse: {e}"))?;
        let decoder = Decoder::new(parsed).map_err(|e| format!("the {schema_name} schema: {e}"))?;
        Ok(RosChannel { kind, decoder })
    }

    pub fn kind(&self) -> RosType {
        self.kind
    }

    /// The protobuf payload (of SSL type [`RosType::ssl_type`]) of one CDR body.
    pub fn convert(&self, body: &[u8]) -> Result<Vec<u8>, String> {
        let value = self.decoder.decode(body).map_err(|e| e.to_string())?;
        let msg = Msg::new(self.decoder.schema(), &value)
            .ok_or_else(|| "the root value is not a struct".to_owned())?;
        Ok(match self.kind {
            RosType::AteamVision => ateam::vision_wrapper(msg)?.encode_to_vec(),
            RosType::AteamReferee => {
                mirror::mirror(msg, &descriptor("Referee"), &ATEAM_REFEREE, 1.0).encode_to_vec()
            }
            RosType::ConsaiReferee => {
                mirror::mirror(msg, &descriptor("Referee"), &mirror::PLAIN, 1.0).encode_to_vec()
            }
            RosType::ConsaiDetection => wrap(msg, "detection", "SSL_DetectionFrame"),
            RosType::ConsaiGeometry => wrap(msg, "geometry", "SSL_GeometryData"),
        })
    }
}

/// An `SSL_WrapperPacket` whose field `field` is the mirrored message.
fn wrap(msg: Msg<'_>, field: &str, message: &str) -> Vec<u8> {
    let inner = mirror::mirror(msg, &descriptor(message), &mirror::PLAIN, 1.0);
    let wrapper = descriptor("SSL_WrapperPacket");
    let mut packet = DynamicMessage::new(wrapper.clone());
    if let Some(f) = wrapper.get_field_by_name(field) {
        packet.set_field(&f, prost_reflect::Value::Message(inner));
    }
    packet.encode_to_vec()
}

#[cfg(test)]
mod tests {
    use proptest::collection::vec;
    use proptest::prelude::*;
    use prost::Message as _;

    use super::*;

    /// The A-Team's vision schema as rosbag2 writes it (upstream field lists).
    const ATEAM_VISION: &str = "ssl_league_msgs/VisionDetectionFrame[] detection\n\
        ssl_league_msgs/VisionGeometryData[] geometry\n\
        ================================================================================\n\
        MSG: ssl_league_msgs/VisionDetectionFrame\n\
        uint32 frame_number\nbuiltin_interfaces/Time t_capture\nbuiltin_interfaces/Time t_sent\n\
        builtin_interfaces/Time t_capture_camera\nuint32 camera_id\n\
        ssl_league_msgs/VisionDetectionBall[] balls\n\
        ssl_league_msgs/VisionDetectionRobot[] robots_yellow\n\
        ssl_league_msgs/VisionDetectionRobot[] robots_blue\n\
        ================================================================================\n\
        MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n\
        ================================================================================\n\
        MSG: ssl_league_msgs/VisionDetectionBall\n\
        float32 confidence\nuint32 area\ngeometry_msgs/Point32 pos\ngeometry_msgs/Point32 pixel\n\
        ================================================================================\n\
        MSG: geometry_msgs/Point32\nfloat32 x\nfloat32 y\nfloat32 z\n\
        ================================================================================\n\
        MSG: ssl_league_msgs/VisionDetectionRobot\n\
        float32 confidence\nuint32 robot_id\ngeometry_msgs/Pose pose\n\
        geometry_msgs/Point32 pixel\nfloat32 height\n\
        ================================================================================\n\
        MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n\
        ================================================================================\n\
        MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n\
        ================================================================================\n\
        MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n\
        ================================================================================\n\
        MSG: ssl_league_msgs/VisionGeometryData\n\
        ssl_league_msgs/VisionGeometryFieldSize field\n\
        ================================================================================\n\
        MSG: ssl_league_msgs/VisionGeometryFieldSize\nfloat32 field_length\n";

    /// Hand-encodes a VisionWrapper with one detection frame holding one blue robot.
    fn one_robot_body(x_m: f32, yaw: f64) -> Vec<u8> {
        let mut b = vec![0u8, 1, 0, 0];
        let pad = |b: &mut Vec<u8>, n: usize| {
            while !(b.len() - 4).is_multiple_of(n) {
                b.push(0);
            }
        };
        let u32le = |b: &mut Vec<u8>, x: u32| {
            pad(b, 4);
            b.extend_from_slice(&x.to_le_bytes());
        };
        let f64le = |b: &mut Vec<u8>, x: f64| {
            pad(b, 8);
            b.extend_from_slice(&x.to_le_bytes());
        };
        u32le(&mut b, 1); // one detection
        u32le(&mut b, 42); // frame_number
        for (sec, nanosec) in [
            (1_700_000_000, 500_000_000),
            (1_700_000_000, 600_000_000),
            (0, 0),
        ] {
            u32le(&mut b, sec);
            u32le(&mut b, nanosec);
        }
        u32le(&mut b, 3); // camera_id
        u32le(&mut b, 0); // no balls
        u32le(&mut b, 0); // no yellow robots
        u32le(&mut b, 1); // one blue robot
        b.extend_from_slice(&0.9f32.to_le_bytes()); // confidence
        u32le(&mut b, 7); // robot_id
        f64le(&mut b, f64::from(x_m));
        f64le(&mut b, -1.25);
        f64le(&mut b, 0.0);
        for q in [0.0, 0.0, (yaw / 2.0).sin(), (yaw / 2.0).cos()] {
            f64le(&mut b, q);
        }
        for p in [320.0f32, 240.0, 0.0, 0.0] {
            // pixel x, y, z, then height
            u32le(&mut b, p.to_bits());
        }
        u32le(&mut b, 0); // no geometry
        b
    }

    fn ateam_vision() -> RosChannel {
        RosChannel::new(
            RosType::AteamVision,
            "ssl_league_msgs/msg/VisionWrapper",
            SchemaEncoding::Msg,
            ATEAM_VISION.as_bytes(),
        )
        .unwrap()
    }

    #[test]
    fn an_ateam_robot_comes_back_in_millimetres_with_its_yaw() {
        let x_mm = 1234.5f32;
        let yaw = -2.75f64;
        let body = one_robot_body(x_mm * 1.0e-3f32, yaw);
        let packet = crate::proto::SslWrapperPacket::decode(
            ateam_vision().convert(&body).unwrap().as_slice(),
        )
        .unwrap();
        let frame = packet.detection.unwrap();
        assert_eq!(frame.frame_number, Some(42));
        assert_eq!(frame.camera_id, Some(3));
        assert!((frame.t_capture() - 1_700_000_000.5).abs() < 1e-6);
        assert_eq!(frame.t_capture_camera, None, "0 s 0 ns means absent");
        let robot = &frame.robots_blue[0];
        assert_eq!(robot.robot_id, Some(7));
        assert!(
            (robot.x() - x_mm).abs() <= f32::EPSILON * x_mm,
            "{}",
            robot.x()
        );
        assert!((robot.y() + 1250.0).abs() <= f32::EPSILON * 1250.0);
        assert!((f64::from(robot.orientation()) - yaw).abs() < 1e-6);
        assert_eq!(robot.pixel_x, Some(320.0));
        assert_eq!(robot.height, None);
        assert!(packet.geometry.is_none());
    }

    proptest! {
        #[test]
        fn damaged_bodies_are_errors_or_packets_never_panics(
            x in -6.0f32..6.0, yaw in -3.1f64..3.1,
            hurt in vec((any::<usize>(), any::<u8>()), 1..6),
            cut in any::<usize>(),
        ) {
            let channel = ateam_vision();
            let mut body = one_robot_body(x, yaw);
            prop_assert!(channel.convert(&body).is_ok());
            for (at, byte) in hurt {
                let at = at % body.len();
                body[at] = byte;
            }
            let _ = channel.convert(&body);
            let _ = channel.convert(&body[..cut % (body.len() + 1)]);
        }

        #[test]
        fn arbitrary_bytes_never_panic(body in vec(any::<u8>(), 0..256)) {
            let _ = ateam_vision().convert(&body);
            let mut le = vec![0, 1, 0, 0];
            le.extend_from_slice(&body);
            let _ = ateam_vision().convert(&le);
        }

        #[test]
        fn arbitrary_schema_text_never_panics(text in "[a-z_/<=\\[\\]0-9 #:\n{};]{0,200}") {
            for encoding in [SchemaEncoding::Msg, SchemaEncoding::Idl] {
                if let Ok(channel) = RosChannel::new(RosType::ConsaiReferee, "p/msg/A", encoding, text.as_bytes()) {
                    let _ = channel.convert(&[0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0]);
                }
            }
        }
    }
}
