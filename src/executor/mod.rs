//! The online skill executor: the paper's Skill Decision Algorithm driving Kick,
//! Align-non-dribbling, Dribbling-rotate and Dribbling-move from live world state. No I/O and no
//! clock of its own: every step is handed a [`crate::world::Frame`] and the time, and answers
//! with a [`RobotCommand`] shaped like the SSL simulation protocol's robot command. It shares
//! the predicates P, A and E(p_t) and the SDA with the offline labeller (`crate::labels`).
//!
//! [`Executor::tick`] runs one robot's skills; [`behaviour`] holds the team layer (getting
//! open, and the experiments' opponents); [`planner`] the ERRT path planner; [`robot`] the robot
//! geometry the embedded simulator shares; [`params`] every constant with its source (see
//! `docs/executor.md`).

pub mod behaviour;
pub mod command;
pub mod contact;
pub mod decide;
pub mod motion;
pub mod params;
pub mod planner;
pub mod robot;
pub mod skills;
pub mod status;
#[cfg(test)]
mod testkit;
pub mod tick;

pub use command::{Motion, RobotCommand, RobotFeedback};
pub use decide::{Target, decide};
pub use params::ExecutorParams;
pub use planner::{Bounds, Obstacle, Planner};
pub use robot::RobotSpec;
pub use status::{Decision, Failure, Progress, Status};
pub use tick::Executor;
