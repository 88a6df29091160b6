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

    /// The configuration as TOML with each setting's documentation (what it is, its unit, its
    /// default and where the default comes from) as `#` comments above it.
    pub fn to_documented_toml(&self) -> anyhow::Result<String> {
        Ok(document_toml(&self.to_toml()?))
    }
}

/// The source of each TOML table's struct, and the struct's name: the doc comments of its
/// fields are the documentation `config --default` prints (one text, so the two cannot drift).
const TABLE_SOURCES: [(&str, &str, &str); 10] = [
    ("world", include_str!("world/config.rs"), "WorldConfig"),
    (
        "world.ball",
        include_str!("world/vision/ball_filter.rs"),
        "BallFilterConfig",
    ),
    (
        "world.robot",
        include_str!("world/vision/robot_filter.rs"),
        "RobotFilterConfig",
    ),
    ("events", include_str!("events/config.rs"), "EventConfig"),
    ("labels", include_str!("labels/config.rs"), "LabelConfig"),
    ("sim", include_str!("sim/params.rs"), "SimParams"),
    ("sim.robot", include_str!("sim/params.rs"), "RobotParams"),
    ("sim.ball", include_str!("sim/params.rs"), "BallParams"),
    (
        "sim.ball.model",
        include_str!("world/geometry.rs"),
        "BallModel",
    ),
    ("sim.vision", include_str!("sim/params.rs"), "VisionParams"),
];

/// The doc comment of each `pub` field of `pub struct NAME` in Rust `source`, in order.
fn field_docs(source: &str, name: &str) -> Vec<(String, String)> {
    let header = format!("pub struct {name} {{");
    let mut docs = Vec::new();
    let mut pending = String::new();
    let body = source
        .lines()
        .skip_while(|line| line.trim() != header)
        .skip(1)
        .take_while(|line| line.trim() != "}");
    for line in body {
        let line = line.trim();
        if let Some(doc) = line.strip_prefix("///") {
            if !pending.is_empty() {
                pending.push(' ');
            }
            pending.push_str(doc.trim());
        } else if let Some((field, _)) = line
            .strip_prefix("pub ")
            .and_then(|rest| rest.split_once(':'))
        {
            docs.push((field.trim().to_owned(), std::mem::take(&mut pending)));
        } else if !line.starts_with("#[") {
            pending.clear();
        }
    }
    docs
}

/// Wraps `text` into `# ` comment lines of at most 100 characters.
fn comment_lines(text: &str, out: &mut String) {
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.len() + 1 + word.len() > 100 && line.len() > 1 {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    if line.len() > 1 {
        out.push_str(&line);
        out.push('\n');
    }
}

/// `toml` (as [`Config::to_toml`] writes it) with each field's doc comment above it.
fn document_toml(toml: &str) -> String {
    let tables: Vec<(&str, Vec<(String, String)>)> = TABLE_SOURCES
        .iter()
        .map(|(table, source, name)| (*table, field_docs(source, name)))
        .collect();
    let doc_of = |table: &str, key: &str| {
        tables
            .iter()
            .find(|(t, _)| *t == table)
            .and_then(|(_, docs)| docs.iter().find(|(field, _)| field == key))
            .map(|(_, doc)| doc.clone())
    };
    let mut table = String::new();
    let mut out = String::new();
    for line in toml.lines() {
        let trimmed = line.trim();
        if let Some(name) = trimmed.strip_prefix('[').and_then(|t| t.strip_suffix(']')) {
            table = name.to_owned();
            // A table that is a field of its parent (`[labels.threat]`): the field's doc.
            if let Some(doc) = name
                .rsplit_once('.')
                .and_then(|(parent, field)| doc_of(parent, field))
            {
                comment_lines(&doc, &mut out);
            }
        } else if let Some(doc) = trimmed
            .split_once(" = ")
            .and_then(|(key, _)| doc_of(&table, key.trim()))
        {
            comment_lines(&doc, &mut out);
        }
        out.push_str(line);
        out.push('\n');
    }
    out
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
    fn every_default_is_printed_with_its_documentation() {
        let text = Config::default().to_documented_toml().unwrap();
        let back: Config = toml::from_str(&text).unwrap();
        assert_eq!(back, Config::default());
        let lines: Vec<&str> = text.lines().collect();
        let mut settings = 0;
        for (i, line) in lines.iter().enumerate() {
            if line.starts_with('#') || line.starts_with('[') || line.trim().is_empty() {
                continue;
            }
            settings += 1;
            // Above every setting: its comment, which names the default's source or reason.
            let comment: Vec<&str> = lines[..i]
                .iter()
                .rev()
                .take_while(|l| l.starts_with('#'))
                .copied()
                .collect();
            assert!(!comment.is_empty(), "no comment above `{line}`");
            assert!(comment.iter().all(|l| l.len() <= 100), "{comment:?}");
        }
        assert!(settings > 50, "{settings} settings");
        assert!(text.contains(
            "# SDA threshold δ: with E(p_t) ≤ δ the SDA chooses Dribbling-move. Default 0.1 (paper"
        ));
        // A table of settings (`[labels.threat]`, empty by default) gets its field's comment.
        let threat = lines.iter().position(|l| *l == "[labels.threat]").unwrap();
        assert!(
            lines[threat - 4].starts_with("# Possession threat per opponent team"),
            "{:?}",
            &lines[threat - 4..=threat]
        );
    }

    #[test]
    fn partial_files_keep_defaults_and_typos_fail() {
        let config: Config = toml::from_str("[labels]\ndelta = 0.2\n").unwrap();
        assert_eq!(config.labels.delta, 0.2);
        assert_eq!(config.events, EventConfig::default());
        assert!(toml::from_str::<Config>("[labels]\ndleta = 0.2\n").is_err());
    }
}
