//! World model: turns the message stream into [`Frame`]s at a fixed rate, from tracker packets
//! or from raw multi-camera vision, with the referee state and the field geometry.

pub mod frame;

pub use frame::{BallState, Frame, Geometry, RefereeState, RobotKey, RobotState, Team};
