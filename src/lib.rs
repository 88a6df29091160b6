//! ssl-skills: opponent-aware ball-manipulation statistics from RoboCup Small Size League game
//! logs.
//!
//! The pipeline runs one way: [`input`] (SSL logs and MCAP recordings, streamed) → world model →
//! events → skill labels → statistics → output. The command-line front end lives in [`cli`];
//! every other module is a library that knows nothing about files it was not handed. Beside the
//! pipeline, [`executor`] runs skills online and [`link`] (the only module that opens sockets)
//! connects them to external simulators and fields.

pub mod cli;
pub mod config;
pub mod error;
pub mod events;
pub mod executor;
pub mod input;
pub mod labels;
pub mod link;
pub mod output;
pub mod pipeline;
pub mod proto;
pub mod sim;
pub mod stats;
pub mod validation;
pub mod world;
