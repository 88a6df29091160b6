//! Skill labels: the paper's predicates (possession threat P, alignment A, pass evaluation
//! E(p_t)), its Skill Decision Algorithm, and the maneuver each robot actually executed, for
//! every possession. Nothing here does I/O: the online executor uses the same predicates.

pub mod config;
pub mod evaluation;
pub mod labeler;
pub mod maneuver;
pub mod predicates;
pub mod row;
pub mod sda;

pub use config::{LabelConfig, ThreatParams};
pub use labeler::Labeler;
pub use row::{PossessionLabel, Side, Skill, THREAT_SAMPLE_RATE_HZ, ThreatSample};
