//! Integration tests: one binary, one module per area.

mod common;

#[path = "it_log.rs"]
mod it_log;

#[path = "it_mcap.rs"]
mod it_mcap;

#[path = "it_world.rs"]
mod it_world;

#[path = "it_events.rs"]
mod it_events;

#[path = "it_stats.rs"]
mod it_stats;

#[path = "it_labels.rs"]
mod it_labels;

#[path = "it_kick_speed.rs"]
mod it_kick_speed;
