//! Integration tests: one binary, one module per area.

mod common;

#[path = "it_log.rs"]
mod it_log;

#[path = "it_mcap.rs"]
mod it_mcap;

#[path = "it_world.rs"]
mod it_world;

#[path = "it_stats.rs"]
mod it_stats;
