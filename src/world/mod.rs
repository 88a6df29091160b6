//! World model: turns the message stream into [`Frame`]s at a fixed rate, from tracker packets
//! or from raw multi-camera vision, with the referee state and the field geometry.
//!
//! Second stage of the pipeline (input → **world** → events → labels → stats → output). Use
//! [`frames`] on any iterator of [`LogMessage`](crate::input::LogMessage)s, or push messages
//! into a [`FrameBuilder`] yourself. Everything inside is SI (m, m/s, rad); [`units`] is the
//! one place where millimetres and nanoseconds are converted.

pub mod clock;
pub mod config;
pub mod frame;
pub mod frame_builder;
pub mod geometry;
pub mod live;
pub mod referee_state;
pub mod tracker;
pub mod units;
pub mod vision;

pub use config::{SourceChoice, WorldConfig};
pub use frame::{BallState, Frame, Geometry, RefereeState, RobotKey, RobotState, Team};
pub use frame_builder::{ActiveSource, FrameBuilder, Frames, WorldStats, frames};
pub use geometry::{BallModel, ChipModel, Division, GeometryOrigin};
pub use live::LiveFrames;
pub use tracker::TrackerSourceInfo;
