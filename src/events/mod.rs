//! Events: touches, kicks with the ball's path and outcome (passes, shots, clears), and
//! per-robot possession segments, found in [`Frame`](crate::world::Frame)s. Only while the
//! game runs: a stoppage ends whatever is open. Definitions and thresholds are in
//! `docs/labels.md` and [`EventConfig`].

pub mod config;
pub mod contact;
pub mod continuity;
pub mod crosscheck;
pub mod detector;
pub mod field;
pub mod flight;
pub mod heading;
pub mod kick;
pub mod kick_target;
pub mod kinematics;
pub mod moment;
pub mod possession;
#[cfg(test)]
pub(crate) mod scenes;
pub mod team_possession;
pub mod touch;
pub mod types;

pub use config::EventConfig;
pub use detector::EventDetector;
pub use types::{
    Event, Kick, KickOutcome, KickTarget, Possession, PossessionEnd, PossessionStart, Touch,
};
