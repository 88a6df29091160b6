//! What the executor asks of one robot, and what a robot or simulator reports back: the SSL
//! simulation protocol's `RobotCommand` and `RobotFeedback` (`proto/ssl_simulation_robot_*.proto`)
//! in SI units, with conversions to and from the protobuf messages.

use crate::proto;
use crate::world::RobotKey;

/// How a robot is asked to move: the three forms of the protocol's `RobotMoveCommand`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Velocity in the robot's frame (the protocol's default form).
    Local {
        /// m/s along the robot's heading.
        forward_mps: f64,
        /// m/s to the robot's left.
        left_mps: f64,
        /// rad/s, counter-clockwise.
        angular_radps: f64,
    },
    /// Velocity in the field frame.
    Global {
        vx_mps: f64,
        vy_mps: f64,
        /// rad/s, counter-clockwise.
        angular_radps: f64,
    },
    /// Wheel surface speeds (m/s).
    Wheels {
        front_right_mps: f64,
        back_right_mps: f64,
        back_left_mps: f64,
        front_left_mps: f64,
    },
}

impl Motion {
    /// Standing still.
    pub const STOP: Motion = Motion::Local {
        forward_mps: 0.0,
        left_mps: 0.0,
        angular_radps: 0.0,
    };
}

/// One robot's command for one control step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotCommand {
    pub robot: RobotKey,
    pub motion: Motion,
    /// Kick speed (m/s) the kicker fires at on the next ball contact; 0 = not armed.
    pub kick_speed_mps: f64,
    /// Kick angle (degrees above the ground); 0 = flat kick.
    pub kick_angle_deg: f64,
    /// Dribbler speed (rpm); 0 = off.
    pub dribbler_speed_rpm: f64,
}

impl RobotCommand {
    /// A command that stops the robot, kicker disarmed and dribbler off.
    pub fn stop(robot: RobotKey) -> RobotCommand {
        RobotCommand {
            robot,
            motion: Motion::STOP,
            kick_speed_mps: 0.0,
            kick_angle_deg: 0.0,
            dribbler_speed_rpm: 0.0,
        }
    }

    /// The protocol message (the team is implied by the port it is sent to).
    pub fn to_proto(&self) -> proto::RobotCommand {
        use proto::robot_move_command::Command;
        let command = match self.motion {
            Motion::Local {
                forward_mps,
                left_mps,
                angular_radps,
            } => Command::LocalVelocity(proto::MoveLocalVelocity {
                forward: Some(forward_mps as f32),
                left: Some(left_mps as f32),
                angular: Some(angular_radps as f32),
            }),
            Motion::Global {
                vx_mps,
                vy_mps,
                angular_radps,
            } => Command::GlobalVelocity(proto::MoveGlobalVelocity {
                x: Some(vx_mps as f32),
                y: Some(vy_mps as f32),
                angular: Some(angular_radps as f32),
            }),
            Motion::Wheels {
                front_right_mps,
                back_right_mps,
                back_left_mps,
                front_left_mps,
            } => Command::WheelVelocity(proto::MoveWheelVelocity {
                front_right: Some(front_right_mps as f32),
                back_right: Some(back_right_mps as f32),
                back_left: Some(back_left_mps as f32),
                front_left: Some(front_left_mps as f32),
            }),
        };
        proto::RobotCommand {
            id: Some(self.robot.id),
            move_command: Some(proto::RobotMoveCommand {
                command: Some(command),
            }),
            kick_speed: Some(self.kick_speed_mps as f32),
            kick_angle: Some(self.kick_angle_deg as f32),
            dribbler_speed: Some(self.dribbler_speed_rpm as f32),
        }
    }
}

/// What a robot or simulator reports about one robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RobotFeedback {
    pub robot: RobotKey,
    /// Whether the ball touches the dribbler, where the source reports it.
    pub dribbler_ball_contact: Option<bool>,
}

impl RobotFeedback {
    /// Reads the protocol's feedback for a robot of `team`.
    pub fn from_proto(team: crate::world::Team, feedback: &proto::RobotFeedback) -> RobotFeedback {
        RobotFeedback {
            robot: RobotKey {
                team,
                id: feedback.id.unwrap_or(0),
            },
            dribbler_ball_contact: feedback.dribbler_ball_contact,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Team;
    use prost::Message;

    #[test]
    fn local_command_encodes_with_the_league_field_numbers() {
        let cmd = RobotCommand {
            robot: RobotKey {
                team: Team::Blue,
                id: 3,
            },
            motion: Motion::Local {
                forward_mps: 1.0,
                left_mps: 0.0,
                angular_radps: 0.0,
            },
            kick_speed_mps: 0.0,
            kick_angle_deg: 0.0,
            dribbler_speed_rpm: 0.0,
        };
        let bytes = cmd.to_proto().encode_to_vec();
        // id = 1 (varint): 08 03; move_command = 2 (len): 12 0f, local_velocity = 2 (len): 12 0f
        // holding forward = 1 (fixed32 1.0f = 00 00 80 3f), left = 2, angular = 3 (0.0f);
        // kick_speed = 3, kick_angle = 4, dribbler_speed = 5 (fixed32 0.0f).
        let mut expected = vec![0x08, 0x03, 0x12, 0x11, 0x12, 0x0f];
        expected.extend_from_slice(&[0x0d, 0x00, 0x00, 0x80, 0x3f]);
        expected.extend_from_slice(&[0x15, 0, 0, 0, 0, 0x1d, 0, 0, 0, 0]);
        expected.extend_from_slice(&[0x1d, 0, 0, 0, 0, 0x25, 0, 0, 0, 0, 0x2d, 0, 0, 0, 0]);
        assert_eq!(bytes, expected);
    }

    #[test]
    fn feedback_keeps_a_missing_contact_unknown() {
        let fb = proto::RobotFeedback {
            id: Some(5),
            dribbler_ball_contact: None,
            custom: None,
        };
        let read = RobotFeedback::from_proto(Team::Yellow, &fb);
        assert_eq!(read.robot.id, 5);
        assert_eq!(read.dribbler_ball_contact, None);
    }
}
