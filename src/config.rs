//! [`Config`]: every threshold of the pipeline in one serde structure, with documented
//! defaults: the world model, the event detectors, the skill labels and the simulator. `--config FILE` reads
//! it as TOML (any table or field may be left out); `ssl-skills config --default` prints it.

use std::path::Path;

use anyhow::Context as _;
use serde::{Deserialize, Serialize};

use crate::events::EventConfig;
use crate::labels::LabelConfig;
use crate::sim::SimParams;
use crate::world::WorldConfig;

/// Every setting, by stage.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// The world model (`[world]`).
    pub world: WorldConfig,
    /// Touches, kicks, possessions and passes (`[events]`).
    pub events: EventConfig,
    /// Predicates, SDA and maneuver classifier (`[labels]`).
    pub labels: LabelConfig,
    /// The embedded simulator's physical constants (`[sim]`, used by `simulate`).
    pub sim: SimParams,
}

impl Config {
    /// Reads a TOML file.
    pub fn load(path: &Path) -> anyhow::Result<Config> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading the configuration {}", path.display()))?;
        toml::from_str(&text)
            .with_context(|| format!("parsing the configuration {}", path.display()))
    }

    /// The configuration as TOML.
    pub fn to_toml(&self) -> anyhow::Result<String> {
        Ok(toml::to_string_pretty(self)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_round_trip_through_toml() {
        let text = Config::default().to_toml().unwrap();
        assert!(text.contains("[labels]") && text.contains("delta = 0.1"));
        let back: Config = toml::from_str(&text).unwrap();
        assert_eq!(back, Config::default());
    }

    #[test]
    fn partial_files_keep_defaults_and_typos_fail() {
        let config: Config = toml::from_str("[labels]\ndelta = 0.2\n").unwrap();
        assert_eq!(config.labels.delta, 0.2);
        assert_eq!(config.events, EventConfig::default());
        assert!(toml::from_str::<Config>("[labels]\ndleta = 0.2\n").is_err());
    }
}
