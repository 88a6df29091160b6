//! [`WorldConfig`]: every setting of the world model, with its default and where the default
//! comes from. A later global `--config FILE` embeds it as a `[world]` TOML table; every field
//! may be left out.

use serde::{Deserialize, Serialize};

use super::vision::{BallFilterConfig, RobotFilterConfig};

/// Where robot and ball states come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SourceChoice {
    /// Tracker packets (type 5) when the input has any, otherwise raw vision.
    #[default]
    Auto,
    /// Tracker packets only.
    Tracker,
    /// Raw vision only (type 4, or type 2 when there is no type 4), filtered here.
    Vision,
}

/// Settings of the world model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldConfig {
    /// Where states come from. Default `auto`.
    pub source: SourceChoice,
    /// The tracker source to use, by `source_name` or `uuid`; no other source is used then.
    /// Default: none, meaning the source with the most frames (the `frames` command finds it
    /// with a pre-scan; the library alone takes the first source, switching only when another
    /// has a clear lead), and when it goes silent another live source.
    pub tracker: Option<String>,
    /// A tracker source (by `source_name` or `uuid`) used whenever it sends, without pinning:
    /// when it goes silent another source takes over. Set by the `frames` command's pre-scan
    /// (the source with the most frames); not part of the configuration file.
    #[serde(skip)]
    pub preferred_tracker: Option<String>,
    /// Frames per second on the receive clock. Default 60 (the vision and tracker rate of the
    /// league's systems).
    pub rate_hz: f64,
    /// How long (s of capture time) camera packets wait to be put into capture order before
    /// the filters see them. Default 0.05: the reference logs delay a packet by at most 30 ms
    /// (fixtures README, "Clocks"), real networks by a few ms.
    pub reorder_window_s: f64,
    /// In `auto` mode, how long (s of receive time) to wait for a tracker packet before
    /// deciding on vision. Default 1.0: trackers send at 60 Hz.
    pub auto_decide_s: f64,
    /// How many seconds of frames wait for a geometry packet before the standard field of
    /// the division the robot count suggests is used. Default 2.0: vision sends geometry
    /// about once per second.
    pub geometry_wait_s: f64,
    /// Ball filter settings.
    pub ball: BallFilterConfig,
    /// Robot filter settings.
    pub robot: RobotFilterConfig,
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            source: SourceChoice::Auto,
            tracker: None,
            preferred_tracker: None,
            rate_hz: 60.0,
            reorder_window_s: 0.05,
            auto_decide_s: 1.0,
            geometry_wait_s: 2.0,
            ball: BallFilterConfig::default(),
            robot: RobotFilterConfig::default(),
        }
    }
}

impl WorldConfig {
    /// This configuration as robots use it online, to control from: no reorder wait (camera
    /// packets come in capture order over the network, and waiting delays every frame) and a
    /// robot fit window of ±2 frames (±33 ms, about the 35 ms vision delay of the league's
    /// realistic simulator presets). The offline ±100 ms smooths more, but a robot driven at
    /// its full acceleration from positions that old overshoots and runs into the ball.
    pub fn online(mut self) -> WorldConfig {
        self.reorder_window_s = 0.0;
        self.robot.fit_half_window_s = 2.0 / 60.0;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_json_keeps_defaults() {
        let config: WorldConfig =
            serde_json::from_str(r#"{"source": "vision", "rate_hz": 100}"#).unwrap();
        assert_eq!(config.source, SourceChoice::Vision);
        assert_eq!(config.rate_hz, 100.0);
        assert_eq!(config.ball, BallFilterConfig::default());
    }
}
