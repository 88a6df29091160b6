//! Output: tables written from the pipeline's results (CSV by hand for fast, deterministic
//! text; Parquet through polars) and plots (SVG by hand, PNG rendered in pure Rust). Last stage of the pipeline (input → world → events → labels
//! → stats → **output**); it may read the types of every earlier stage and nothing reads it.

pub mod events_table;
pub mod frames_table;
pub mod plot;
pub mod possessions;
pub mod raster;
pub mod report;
pub mod sim_table;
pub mod threat_table;
pub mod timeline;
pub mod validation_table;
