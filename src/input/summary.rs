//! A one-pass summary of an input: message counts and rates per type, cameras, tracker sources,
//! teams, score, stages, field size and recording gaps. `ssl-skills info` prints it.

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
    /// Stretches of [`RECORDING_GAP_S`] or more without a world-state message of the source the
    /// world model uses by default (tracker packets when the input has any, else vision
    /// detections), in time order; at most [`MAX_LISTED_GAPS`].
    pub gaps: Vec<RecordingGap>,
    /// How many such gaps there were, including those not listed.
    pub gap_count: u64,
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

/// A silence of at least this long (s) counts as a recording gap: the league's auto-recorder
/// pauses at half time, and a live game never goes silent for a second (vision and trackers
/// send at 60 Hz, the game controller at 10 Hz). The world model makes no frames inside one
/// (`world::frame_builder::RECORDING_GAP_S`, the same value).
pub const RECORDING_GAP_S: f64 = 1.0;

/// At most this many gaps are listed (a 30-minute log with a gap every other second has
/// fewer); further ones are only counted.
pub const MAX_LISTED_GAPS: usize = 1000;

/// Which messages a gap is a silence of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GapSource {
    /// Tracker packets (type 5) with a tracked frame.
    Tracker,
    /// Vision packets (type 2 or 4) with a detection frame.
    Vision,
}

/// A stretch without world-state messages: see [`Summary::gaps`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RecordingGap {
    pub source: GapSource,
    /// Seconds from the input's first message to the last message before the gap.
    pub start_s: f64,
    /// ... to the first message after it.
    pub end_s: f64,
    pub duration_s: f64,
}

/// Silences of one kind of world-state message.
#[derive(Debug, Default)]
struct GapTracker {
    last_ns: Option<i64>,
    /// (start, end) receive times of the first gaps.
    listed: Vec<(i64, i64)>,
    count: u64,
}

impl GapTracker {
    fn push(&mut self, receive_ns: i64) {
        if let Some(last) = self.last_ns {
            if receive_ns < last {
                return;
            }
            if (receive_ns - last) as f64 * 1e-9 >= RECORDING_GAP_S {
                self.count += 1;
                if self.listed.len() < MAX_LISTED_GAPS {
                    self.listed.push((last, receive_ns));
                }
            }
        }
        self.last_ns = Some(receive_ns);
    }

    fn gaps(&self, source: GapSource, first_ns: i64) -> Vec<RecordingGap> {
        self.listed
            .iter()
            .map(|&(start, end)| RecordingGap {
                source,
                start_s: (start - first_ns) as f64 * 1e-9,
                end_s: (end - first_ns) as f64 * 1e-9,
                duration_s: (end - start) as f64 * 1e-9,
            })
            .collect()
    }
}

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
    vision_gaps: GapTracker,
    tracker_gaps: GapTracker,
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
                if gap as f64 * 1e-9 >= RECORDING_GAP_S {
                    self.paused_ns += gap;
                }
            }
            self.last_ns = Some(message.receive_ns);
        }
        match &message.message {
            Message::Vision2014(packet) => {
                if let Some(detection) = &packet.detection {
                    self.cameras.insert(detection.camera_id());
                    self.vision_gaps.push(message.receive_ns);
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
                    self.vision_gaps.push(message.receive_ns);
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
                    self.tracker_gaps.push(message.receive_ns);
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
        // The source the world model uses by default (`--source auto`).
        let (gap_source, gaps) = if self.tracker_gaps.last_ns.is_some() {
            (GapSource::Tracker, &self.tracker_gaps)
        } else {
            (GapSource::Vision, &self.vision_gaps)
        };
        let gap_count = gaps.count;
        let gaps = gaps.gaps(gap_source, self.first_ns.unwrap_or_default());
        Summary {
            path: info.path.clone(),
            format: info.format,
            compressed: info.compressed,
            indexed: info.indexed,
            truncated: diagnostics.truncated,
            duration_s,
            recorded_s,
            gaps,
            gap_count,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Position;
    use crate::input::source::InputFormat;
    use crate::proto;

    fn message(i: u64, receive_s: f64, message: Message) -> LogMessage {
        LogMessage {
            position: Position {
                byte: i * 100,
                message: i,
            },
            receive_ns: (receive_s * 1e9).round() as i64,
            message,
        }
    }

    fn tracker(i: u64, receive_s: f64) -> LogMessage {
        let packet = proto::TrackerWrapperPacket {
            uuid: Some("u".into()),
            source_name: Some("t".into()),
            tracked_frame: Some(proto::TrackedFrame::default()),
        };
        message(i, receive_s, Message::Tracker(Box::new(packet)))
    }

    fn vision(i: u64, receive_s: f64) -> LogMessage {
        let packet = proto::SslWrapperPacket {
            detection: Some(proto::SslDetectionFrame::default()),
            ..Default::default()
        };
        message(i, receive_s, Message::Vision2014(Box::new(packet)))
    }

    fn summarise(messages: &[LogMessage]) -> Summary {
        let mut builder = SummaryBuilder::default();
        for m in messages {
            builder.push(m);
        }
        let info = InputInfo {
            path: "test.log".into(),
            format: InputFormat::SslLog,
            compressed: false,
            indexed: false,
            file_bytes: None,
        };
        builder.finish(&info, &Diagnostics::default())
    }

    #[test]
    fn gaps_of_a_second_or_more_are_listed_from_the_default_source() {
        // Tracker at 60 Hz from 0 to 2 s, silent 2–87 s (an 85 s gap) and 90–91.5 s (1.5 s),
        // while vision keeps sending throughout except 50–50.9 s (0.9 s: no gap).
        let mut messages = Vec::new();
        let mut i = 0;
        let mut t = 0.0;
        while t <= 95.0 {
            let tracker_silent = (2.0..87.0).contains(&t) || (90.0..91.5).contains(&t);
            if !tracker_silent {
                messages.push(tracker(i, t));
                i += 1;
            }
            if !(50.0..50.9).contains(&t) {
                messages.push(vision(i, t + 0.001));
                i += 1;
            }
            t += 1.0 / 60.0;
        }
        let summary = summarise(&messages);
        assert_eq!(summary.gap_count, 2);
        let [long, short] = summary.gaps[..] else {
            panic!("{:?}", summary.gaps)
        };
        assert_eq!(long.source, GapSource::Tracker);
        assert!((long.start_s - 2.0).abs() < 0.02, "{long:?}");
        assert!((long.duration_s - 85.0).abs() < 0.02, "{long:?}");
        assert!((short.start_s - 90.0).abs() < 0.02 && (short.duration_s - 1.5).abs() < 0.02);
        // Without the tracker, vision is the source: its 0.9 s silence is no gap.
        let vision_only: Vec<LogMessage> = messages
            .into_iter()
            .filter(|m| !matches!(m.message, Message::Tracker(_)))
            .collect();
        let summary = summarise(&vision_only);
        assert_eq!(summary.gap_count, 0, "{:?}", summary.gaps);
        // No pause in the messages as a whole (vision kept sending): everything was recorded.
        assert!((summary.duration_s - summary.recorded_s).abs() < 1e-9);
    }
}
