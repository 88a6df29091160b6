//! The online skill executor: the paper's Skill Decision Algorithm driving Kick,
//! Align-non-dribbling, Dribbling-rotate and Dribbling-move from live world state. No I/O and no
//! clock of its own: every step is handed a [`crate::world::Frame`] and the time, and answers
//! with a [`RobotCommand`] shaped like the SSL simulation protocol's robot command. It shares
//! the predicates P, A and E(p_t) with the offline labeller (`crate::labels`).

pub mod command;

pub use command::{Motion, RobotCommand, RobotFeedback};
