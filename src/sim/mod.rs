//! The embedded simulator and the paper's experiments (§4.2, Tables 2–4): a lock-step,
//! seeded 2D physics world on `rapier2d-f64` with the robots' drive, dribbler and kicker, that
//! renders SSL vision and referee packets, plus the *passing with marking* scenarios, their
//! judge and a parallel episode runner. No I/O: the CLI (`ssl-skills simulate`) wires the
//! simulator to the world model's `FrameBuilder`, the executor and the recordings.
//!
//! - [`params`]: every constant, with its source.
//! - [`physics`]: the field, robots and ball on the engine; [`motion`], [`dribbler`],
//!   [`kicker`] and [`ball`] are the force laws it applies each step.
//! - [`vision`]: packets out (`SSL_WrapperPacket`, geometry, `Referee`).
//! - [`scenario`] and [`judge`]: physics-free set-up (teleports) and steal/success judging on
//!   frames, usable against an external simulator too.
//! - [`policy`]: the experiments' robots on the executor (ρ's approach, ρ₂ getting open,
//!   T's behaviour).
//! - [`episode`] and [`experiment`]: one episode, and batches of them on all cores.
//! - [`game`]: free play, two teams on the executor with a referee, and the game's truth.
//!
//! See `docs/simulator.md` for the model and its constants.

pub mod ball;
pub mod dribbler;
pub mod episode;
pub mod experiment;
pub mod game;
pub mod judge;
pub mod kicker;
pub mod motion;
pub mod params;
pub mod physics;
pub mod policy;
pub mod scenario;
pub mod vision;

pub use episode::{
    EpisodeResult, EpisodeSpec, Perception, PerfectPerception, Policy, Recording, run_episode,
};
pub use experiment::{Row, episode_specs, run_all, summarise};
pub use judge::{Judge, Outcome};
pub use params::SimParams;
pub use physics::Simulator;
pub use scenario::{Approach, Cell, Experiment, Opponent, Teleport};
pub use vision::SimPacket;

#[cfg(test)]
mod physics_tests;
