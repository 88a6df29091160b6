//! Integration tests: one binary, one module per area.

mod common;

#[path = "it_log.rs"]
mod it_log;

#[path = "it_mcap.rs"]
mod it_mcap;

#[path = "it_ros2.rs"]
mod it_ros2;

#[path = "it_world.rs"]
mod it_world;

#[path = "it_events.rs"]
mod it_events;

#[path = "it_realism.rs"]
mod it_realism;

#[path = "it_stats.rs"]
mod it_stats;

#[path = "it_labels.rs"]
mod it_labels;

#[path = "it_sim.rs"]
mod it_sim;

#[path = "it_lab.rs"]
mod it_lab;

#[path = "it_link.rs"]
mod it_link;

#[path = "it_live.rs"]
mod it_live;

#[path = "it_install.rs"]
mod it_install;

#[path = "it_dataset.rs"]
mod it_dataset;

#[path = "it_threat.rs"]
mod it_threat;

#[path = "it_threat_speed.rs"]
mod it_threat_speed;

#[path = "it_kick_speed.rs"]
mod it_kick_speed;

#[path = "it_validate.rs"]
mod it_validate;
