//! A one-pass summary of an input: message counts and rates per type, cameras, tracker sources,
//! teams, score, stages and field size. `ssl-skills info` prints it.

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use super::message::{LogMessage, Message, MessageKind};
use super::source::InputInfo;
use crate::error::{Diagnostics, Warning};
use crate::proto::referee::Stage;

/// Message counts per type, with the names `info --format json` uses.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct CountsByType {
    pub blank: u64,
    pub unknown: u64,
    pub vision_2010: u64,
    pub referee: u64,
    pub vision_2014: u64,
    pub tracker: u64,
    pub index: u64,
    /// Ids outside 0–6.
    pub other: u64,
}

impl CountsByType {
    fn slot(&mut self, kind: MessageKind) -> &mut u64 {
        match kind {
            MessageKind::Blank => &mut self.blank,
            MessageKind::Unknown => &mut self.unknown,
            MessageKind::Vision2010 => &mut self.vision_2010,
            MessageKind::Referee => &mut self.referee,
            MessageKind::Vision2014 => &mut self.vision_2014,
            MessageKind::Tracker => &mut self.tracker,
            MessageKind::Index => &mut self.index,
            MessageKind::Other(_) => &mut self.other,
        }
    }

    /// `(name, count)` in type-id order.
    pub fn entries(&self) -> [(&'static str, u64); 8] {
        [
            ("blank", self.blank),
            ("unknown", self.unknown),
            ("vision_2010", self.vision_2010),
            ("referee", self.referee),
            ("vision_2014", self.vision_2014),
            ("tracker", self.tracker),
            ("index", self.index),
            ("other", self.other),
        ]
    }
}

/// Message counts.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Counts {
    pub total: u64,
    pub by_type: CountsByType,
    /// Messages per second of log time, per type (types with messages only).
    pub rates_hz: BTreeMap<&'static str, f64>,
    /// Vision packets (type 4, or type 2 when there is no type 4) that carry geometry.
    pub geometry_packets: u64,
    /// Ids outside 0–6 with their counts.
    pub other_ids: BTreeMap<i32, u64>,
}

/// One tracker source.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct TrackerSource {
    pub uuid: String,
    pub source_name: String,
    pub frames: u64,
}

/// A pair of per-team values.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Teams<T> {
    pub yellow: T,
    pub blue: T,
}

/// The playing-field size from geometry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FieldSize {
    pub length_m: f64,
    pub width_m: f64,
}

/// One channel of an MCAP input.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ChannelSummary {
    pub topic: String,
    /// Schema name (empty for a schema-less channel).
    pub schema: String,
    /// Schema encoding (`protobuf`, `ros2msg`, ...; empty without a schema).
    pub schema_encoding: String,
    /// Message encoding (`protobuf`, `cdr`, ...).
    pub encoding: String,
    /// Messages on the channel.
    pub messages: u64,
    /// Whether its messages are read as SSL messages.
    pub used: bool,
}

/// The summary of one input.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub path: String,
    pub format: super::source::InputFormat,
    pub compressed: bool,
    pub indexed: bool,
    pub truncated: bool,
    /// Seconds from the first to the last message.
    pub duration_s: f64,
    /// Seconds actually recorded: the duration less pauses longer than [`RECORDING_GAP_S`]
    /// (official recorders pause during breaks). Rates are per recorded second.
    pub recorded_s: f64,
    pub messages: Counts,
    pub cameras: Vec<u32>,
    pub tracker_sources: Vec<TrackerSource>,
    pub teams: Teams<Option<String>>,
    pub score: Teams<Option<u32>>,
    /// Referee stages in the order they first appeared.
    pub stages: Vec<String>,
    pub field: Option<FieldSize>,
    /// The channels of an MCAP input (empty, and not serialised, for SSL logs).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub channels: Vec<ChannelSummary>,
    pub warnings: Vec<Warning>,
}

/// A silence longer than this between two messages counts as a recording pause (the league's
/// auto-recorder pauses at half time; live streams never go silent for seconds).
pub const RECORDING_GAP_S: f64 = 5.0;

/// Accumulates a [`Summary`] message by message.
#[derive(Debug, Default)]
pub struct SummaryBuilder {
    counts: Counts,
    first_ns: Option<i64>,
    last_ns: Option<i64>,
    paused_ns: i64,
    cameras: BTreeSet<u32>,
    /// Keyed by uuid; frames and the last source name.
    trackers: BTreeMap<String, (String, u64)>,
    teams: Teams<Option<String>>,
    score: Teams<Option<u32>>,
    stages: Vec<i32>,
    field: Option<FieldSize>,
    legacy_field: Option<FieldSize>,
    legacy_geometry_packets: u64,
}

impl SummaryBuilder {
    pub fn push(&mut self, message: &LogMessage) {
        let kind = message.message.kind();
        self.counts.total += 1;
        *self.counts.by_type.slot(kind) += 1;
        if let MessageKind::Other(id) = kind {
            *self.counts.other_ids.entry(id).or_default() += 1;
        }
        if kind != MessageKind::Index {
            self.first_ns.get_or_insert(message.receive_ns);
            if let Some(last) = self.last_ns {
                let gap = message.receive_ns - last;
                if gap as f64 * 1e-9 > RECORDING_GAP_S {
                    self.paused_ns += gap;
                }
            }
            self.last_ns = Some(message.receive_ns);
        }
        match &message.message {
            Message::Vision2014(packet) => {
                if let Some(detection) = &packet.detection {
                    self.cameras.insert(detection.camera_id());
                }
                if let Some(geometry) = &packet.geometry {
                    self.counts.geometry_packets += 1;
                    if let Some(field) = &geometry.field {
                        self.field = Some(FieldSize {
                            length_m: f64::from(field.field_length()) / 1000.0,
                            width_m: f64::from(field.field_width()) / 1000.0,
                        });
                    }
                }
            }
            Message::Vision2010(packet) => {
                if let Some(detection) = &packet.detection {
                    self.cameras.insert(detection.camera_id());
                }
                if let Some(geometry) = &packet.geometry {
                    self.legacy_geometry_packets += 1;
                    if let Some(field) = &geometry.field {
                        self.legacy_field = Some(FieldSize {
                            length_m: f64::from(field.field_length()) / 1000.0,
                            width_m: f64::from(field.field_width()) / 1000.0,
                        });
                    }
                }
            }
            Message::Tracker(packet) => {
                let entry = self
                    .trackers
                    .entry(packet.uuid().to_owned())
                    .or_insert_with(|| (String::new(), 0));
                entry.0 = packet.source_name().to_owned();
                if packet.tracked_frame.is_some() {
                    entry.1 += 1;
                }
            }
            Message::Referee(referee) => {
                let stage = referee.stage.unwrap_or_default();
                if !self.stages.contains(&stage) {
                    self.stages.push(stage);
                }
                for (team, name, score) in [
                    (
                        referee.yellow.as_ref(),
                        &mut self.teams.yellow,
                        &mut self.score.yellow,
                    ),
                    (
                        referee.blue.as_ref(),
                        &mut self.teams.blue,
                        &mut self.score.blue,
                    ),
                ] {
                    if let Some(team) = team {
                        *name = Some(team.name().to_owned());
                        *score = Some(team.score());
                    }
                }
            }
            _ => {}
        }
    }

    pub fn finish(mut self, info: &InputInfo, diagnostics: &Diagnostics) -> Summary {
        let duration_s = match (self.first_ns, self.last_ns) {
            (Some(first), Some(last)) => (last - first) as f64 * 1e-9,
            _ => 0.0,
        };
        let recorded_s = duration_s - self.paused_ns as f64 * 1e-9;
        if recorded_s > 0.0 {
            for (name, count) in self.counts.by_type.entries() {
                if count > 0 && name != "index" {
                    self.counts.rates_hz.insert(name, count as f64 / recorded_s);
                }
            }
        }
        if self.counts.by_type.vision_2014 == 0 {
            self.counts.geometry_packets = self.legacy_geometry_packets;
        }
        Summary {
            path: info.path.clone(),
            format: info.format,
            compressed: info.compressed,
            indexed: info.indexed,
            truncated: diagnostics.truncated,
            duration_s,
            recorded_s,
            messages: self.counts,
            cameras: self.cameras.into_iter().collect(),
            tracker_sources: self
                .trackers
                .into_iter()
                .map(|(uuid, (source_name, frames))| TrackerSource {
                    uuid,
                    source_name,
                    frames,
                })
                .collect(),
            teams: self.teams,
            score: self.score,
            stages: self.stages.into_iter().map(stage_name).collect(),
            field: self.field.or(self.legacy_field),
            channels: Vec::new(),
            warnings: diagnostics.warnings.clone(),
        }
    }
}

/// The upstream name of a referee stage (its number when unknown).
pub fn stage_name(stage: i32) -> String {
    Stage::try_from(stage)
        .map(|s| s.as_str_name().to_owned())
        .unwrap_or_else(|_| format!("STAGE_{stage}"))
}
