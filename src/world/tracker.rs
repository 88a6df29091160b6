//! States from tracker packets (type 5, `TrackerWrapperPacket`). Every source (by `uuid`) keeps
//! its own clock offset and queue of frames in sample time; each output frame takes the newest
//! frame of the *active* source at or before its time, extrapolated with the tracked velocities.
//! Tracker positions are already in metres.
//!
//! Which source is active: the one pinned by name or uuid (`--tracker`; only matching sources
//! are used, so a restart under the same name continues), else the preferred one (the `frames`
//! command's pre-scan), else the first seen, replaced by another only when that one has
//! [`SWITCH_LEAD_FRAMES`] more frames. When the active source has no frame within
//! [`MAX_EXTRAPOLATION_S`] of an output frame (it went silent, or restarted under a new uuid),
//! the frame is taken from another live source instead, and a warning names the switch; the
//! preferred source takes over again as soon as it is live.

use std::collections::{BTreeMap, VecDeque};

use nalgebra::Vector2;

use super::clock::ClockSync;
use super::frame::{BallState, RobotKey, RobotState, Team};
use super::units::wrap_angle;
use crate::proto;

/// A tracker frame older than this (s) at an output frame's time is not used: the tracker
/// sends at 60 Hz, so 0.1 s means several frames were lost. It is also how soon another
/// source takes over from a silent one (the issue asks for less than 0.5 s).
pub const MAX_EXTRAPOLATION_S: f64 = 0.1;
/// With automatic selection, another source replaces the active one only when it has this
/// many more frames (1 s at 60 Hz), so two sources of equal rate do not alternate.
pub const SWITCH_LEAD_FRAMES: u64 = 60;

/// One tracker source seen in the input.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct TrackerSourceInfo {
    pub uuid: String,
    pub source_name: String,
    pub frames: u64,
}

/// One tracker frame in world units and world time.
#[derive(Clone, Debug)]
struct Sample {
    t: f64,
    ball: Option<BallState>,
    robots: Vec<RobotState>,
}

/// One source: what was seen of it, its clock and its queued frames.
#[derive(Debug)]
struct Source {
    info: TrackerSourceInfo,
    /// Whether `--tracker` allows it (always, when nothing is pinned).
    usable: bool,
    clock: ClockSync,
    queue: VecDeque<Sample>,
    newest_t: Option<f64>,
}

impl Source {
    /// Drops frames older than the newest one at or before `t`.
    fn trim(&mut self, t: f64) {
        while self.queue.len() > 1 && self.queue.get(1).is_some_and(|s| s.t <= t) {
            self.queue.pop_front();
        }
    }

    /// The frame to extrapolate to `t`, if it is recent enough.
    fn sample_at(&self, t: f64) -> Option<&Sample> {
        self.queue
            .front()
            .filter(|s| s.t <= t && t - s.t <= MAX_EXTRAPOLATION_S)
    }
}

/// The tracker path of the world model.
#[derive(Debug)]
pub struct TrackerPath {
    pin: Option<String>,
    preferred: Option<String>,
    sources: BTreeMap<String, Source>,
    active: Option<String>,
    /// The last output time asked for (frames of other sources before it are dropped).
    last_t: f64,
    /// Whether a state was made yet (the preferred source then takes over silently).
    served: bool,
    warnings: Vec<String>,
}

fn team_of(value: Option<i32>) -> Option<Team> {
    match value {
        Some(1) => Some(Team::Yellow),
        Some(2) => Some(Team::Blue),
        _ => None,
    }
}

fn vec2(v: Option<&proto::Vector2>) -> Option<Vector2<f64>> {
    let v = v?;
    let p = Vector2::new(f64::from(v.x?), f64::from(v.y?));
    (p.x.is_finite() && p.y.is_finite()).then_some(p)
}

fn vec3_xy(v: Option<&proto::Vector3>) -> Option<(Vector2<f64>, Option<f64>)> {
    let v = v?;
    let p = Vector2::new(f64::from(v.x?), f64::from(v.y?));
    let z = v.z.map(f64::from).filter(|z| z.is_finite());
    (p.x.is_finite() && p.y.is_finite()).then_some((p, z))
}

fn matches(wanted: &str, info: &TrackerSourceInfo) -> bool {
    wanted == info.uuid || wanted == info.source_name
}

fn describe(info: &TrackerSourceInfo) -> String {
    format!("{} ({})", info.source_name, info.uuid)
}

impl TrackerPath {
    /// `pin` restricts the path to sources with that `source_name` or `uuid`; `preferred`
    /// (same matching) is used whenever it is live; with neither, the first source is used
    /// until another one has a clear lead in frames.
    pub fn new(pin: Option<String>, preferred: Option<String>) -> Self {
        TrackerPath {
            pin,
            preferred,
            sources: BTreeMap::new(),
            active: None,
            last_t: f64::NEG_INFINITY,
            served: false,
            warnings: Vec::new(),
        }
    }

    /// The sources seen so far, by uuid.
    pub fn sources(&self) -> impl Iterator<Item = &TrackerSourceInfo> {
        self.sources.values().map(|s| &s.info)
    }

    /// The source in use.
    pub fn active(&self) -> Option<&TrackerSourceInfo> {
        self.active
            .as_ref()
            .and_then(|uuid| self.sources.get(uuid))
            .map(|s| &s.info)
    }

    /// Whether any frame of a usable source arrived.
    pub fn has_frames(&self) -> bool {
        self.sources.values().any(|s| s.newest_t.is_some())
    }

    /// Warnings about source switches since the last call.
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    /// Takes one tracker packet received at `receive_s` (world seconds); `epoch_s` is the
    /// world epoch in Unix seconds.
    pub fn push(&mut self, packet: &proto::TrackerWrapperPacket, receive_s: f64, epoch_s: f64) {
        let Some(frame) = &packet.tracked_frame else {
            return;
        };
        let uuid = packet.uuid();
        if !self.sources.contains_key(uuid) {
            let info = TrackerSourceInfo {
                uuid: uuid.to_owned(),
                source_name: packet.source_name().to_owned(),
                frames: 0,
            };
            let usable = self.pin.as_deref().is_none_or(|pin| matches(pin, &info));
            self.sources.insert(
                uuid.to_owned(),
                Source {
                    info,
                    usable,
                    clock: ClockSync::default(),
                    queue: VecDeque::new(),
                    newest_t: None,
                },
            );
        }
        let Some(source) = self.sources.get_mut(uuid) else {
            return;
        };
        source.info.frames += 1;
        if !source.usable {
            return;
        }
        let Some(timestamp) = frame.timestamp.filter(|t| t.is_finite()) else {
            return;
        };
        let t = source
            .clock
            .to_receive_clock(receive_s, timestamp - epoch_s);
        if source.newest_t.is_some_and(|newest| t <= newest) {
            return;
        }
        source.newest_t = Some(t);
        source.queue.push_back(convert(frame, t));
        let last_t = self.last_t;
        source.trim(last_t);
        let frames = source.info.frames;
        self.choose_on_frames(uuid, frames);
    }

    /// Automatic choice by frame count: the first source (the preferred one, if it comes
    /// before any frame was made), or, without a preference, one with a clear lead.
    fn choose_on_frames(&mut self, uuid: &str, frames: u64) {
        let is_preferred = self.preferred.as_deref().is_some_and(|p| {
            self.sources
                .get(uuid)
                .is_some_and(|source| matches(p, &source.info))
        });
        if self.active.is_none() || (is_preferred && !self.served) {
            self.active = Some(uuid.to_owned());
            return;
        }
        let active_frames = self
            .active
            .as_ref()
            .and_then(|a| self.sources.get(a))
            .map_or(0, |s| s.info.frames);
        let is_active = self.active.as_deref() == Some(uuid);
        if self.preferred.is_none() && !is_active && frames > active_frames + SWITCH_LEAD_FRAMES {
            self.switch_to(uuid, None, "it has more frames");
        }
    }

    /// Makes `uuid` the active source, with a warning naming the switch.
    fn switch_to(&mut self, uuid: &str, t: Option<f64>, reason: &str) {
        let warning = match (self.active(), self.sources.get(uuid)) {
            (Some(from), Some(to)) => Some(format!(
                "at {:.2} s: switching from tracker source {} to {} ({reason})",
                t.or(to.newest_t).unwrap_or(f64::NAN),
                describe(from),
                describe(&to.info)
            )),
            _ => None,
        };
        self.warnings.extend(warning);
        self.active = Some(uuid.to_owned());
    }

    /// The newest sample time of the active source (world s), if any.
    pub fn newest_t(&self) -> Option<f64> {
        self.active
            .as_ref()
            .and_then(|uuid| self.sources.get(uuid))
            .and_then(|s| s.newest_t)
    }

    /// The source to use at `t`: the active one while it is live, else (with a warning) the
    /// preferred one or the live source with the most frames.
    fn live_source_at(&mut self, t: f64) -> Option<String> {
        let live = |s: &Source| s.usable && s.sample_at(t).is_some();
        let preferred = self.preferred.as_deref().and_then(|p| {
            self.sources
                .values()
                .find(|s| matches(p, &s.info) && live(s))
                .map(|s| s.info.uuid.clone())
        });
        if let Some(preferred) = preferred {
            if self.active.as_deref() != Some(preferred.as_str()) {
                self.switch_to(&preferred, Some(t), "the preferred source is back");
            }
            return Some(preferred);
        }
        if let Some(active) = self.active.as_ref().and_then(|a| self.sources.get(a))
            && live(active)
        {
            return self.active.clone();
        }
        let replacement = self.sources.values().filter(|s| live(s)).max_by_key(|s| {
            let preferred = self
                .preferred
                .as_deref()
                .is_some_and(|p| matches(p, &s.info));
            (preferred, s.info.frames)
        })?;
        let to = describe(&replacement.info);
        let uuid = replacement.info.uuid.clone();
        let from = self
            .active
            .as_ref()
            .and_then(|a| self.sources.get(a))
            .map(|s| {
                let silent = s.newest_t.map_or(0.0, |n| t - n);
                format!(
                    "tracker source {} sent nothing for {silent:.2} s",
                    describe(&s.info)
                )
            });
        if let Some(from) = from {
            self.warnings
                .push(format!("at {t:.2} s: {from}; continuing from {to}"));
        }
        self.active = Some(uuid.clone());
        Some(uuid)
    }

    /// The state at world time `t` (non-decreasing between calls): the newest frame of the
    /// source in use at or before `t`, extrapolated to `t`.
    pub fn state_at(&mut self, t: f64) -> (Option<BallState>, Vec<RobotState>) {
        self.last_t = t;
        for source in self.sources.values_mut() {
            source.trim(t);
        }
        let Some(uuid) = self.live_source_at(t) else {
            return (None, Vec::new());
        };
        self.served = true;
        let Some(sample) = self.sources.get(&uuid).and_then(|s| s.sample_at(t)) else {
            return (None, Vec::new());
        };
        let dt = t - sample.t;
        let ball = sample.ball.map(|b| BallState {
            pos: b.pos + b.vel * dt,
            ..b
        });
        let robots = sample
            .robots
            .iter()
            .map(|r| RobotState {
                pos: r.pos + r.vel * dt,
                theta_rad: wrap_angle(r.theta_rad + r.omega_radps * dt),
                ..*r
            })
            .collect();
        (ball, robots)
    }
}

fn convert(frame: &proto::TrackedFrame, t: f64) -> Sample {
    let ball = frame.balls.iter().find_map(|ball| {
        let (pos, z) = vec3_xy(ball.pos.as_ref())?;
        let vel = vec3_xy(ball.vel.as_ref()).map_or_else(Vector2::zeros, |(v, _)| v);
        Some(BallState {
            pos,
            vel,
            height_m: z,
            apex_m: None,
            visible: ball.visibility.is_none_or(|v| v > 0.0),
        })
    });
    let mut robots: Vec<RobotState> = frame
        .robots
        .iter()
        .filter_map(|robot| {
            let id = robot.robot_id.as_ref()?;
            let key = RobotKey {
                team: team_of(id.team)?,
                id: id.id?,
            };
            let pos = vec2(robot.pos.as_ref())?;
            let theta = f64::from(robot.orientation?);
            if !theta.is_finite() {
                return None;
            }
            let omega = robot
                .vel_angular
                .map(f64::from)
                .filter(|w| w.is_finite())
                .unwrap_or(0.0);
            Some(RobotState {
                key,
                pos,
                theta_rad: wrap_angle(theta),
                vel: vec2(robot.vel.as_ref()).unwrap_or_else(Vector2::zeros),
                omega_radps: omega,
                visible: robot.visibility.is_none_or(|v| v > 0.0),
            })
        })
        .collect();
    robots.sort_by_key(|r| r.key);
    robots.dedup_by_key(|r| r.key);
    Sample { t, ball, robots }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn packet(uuid: &str, timestamp: f64, x: f32) -> proto::TrackerWrapperPacket {
        proto::TrackerWrapperPacket {
            uuid: Some(uuid.into()),
            source_name: Some(format!("name-{uuid}")),
            tracked_frame: Some(proto::TrackedFrame {
                frame_number: Some(1),
                timestamp: Some(timestamp),
                balls: vec![proto::TrackedBall {
                    pos: Some(proto::Vector3 {
                        x: Some(x),
                        y: Some(0.0),
                        z: Some(0.0),
                    }),
                    vel: Some(proto::Vector3 {
                        x: Some(1.0),
                        y: Some(0.0),
                        z: Some(0.0),
                    }),
                    visibility: Some(1.0),
                }],
                robots: vec![proto::TrackedRobot {
                    robot_id: Some(proto::RobotId {
                        id: Some(3),
                        team: Some(2),
                    }),
                    pos: Some(proto::Vector2 {
                        x: Some(1.0),
                        y: Some(2.0),
                    }),
                    orientation: Some(0.5),
                    vel: None,
                    vel_angular: Some(1.0),
                    visibility: Some(1.0),
                }],
                kicked_ball: None,
                capabilities: Vec::new(),
            }),
        }
    }

    #[test]
    fn extrapolates_newest_frame() {
        let mut path = TrackerPath::new(None, None);
        path.push(&packet("a", 100.0, 0.0), 0.005, 100.0);
        path.push(&packet("a", 100.1, 0.1), 0.105, 100.0);
        let (ball, robots) = path.state_at(0.05);
        let ball = ball.unwrap();
        assert!((ball.pos.x - 0.05).abs() < 1e-6);
        assert_eq!(ball.height_m, Some(0.0));
        assert_eq!(robots.len(), 1);
        assert_eq!(
            robots[0].key,
            RobotKey {
                team: Team::Blue,
                id: 3
            }
        );
        assert!((robots[0].theta_rad - 0.55).abs() < 1e-6);
        let (ball, _) = path.state_at(0.11);
        assert!((ball.unwrap().pos.x - 0.11).abs() < 1e-6);
        assert!(path.state_at(0.5).0.is_none());
    }

    #[test]
    fn selects_by_name_or_uuid() {
        let mut path = TrackerPath::new(Some("name-b".into()), None);
        path.push(&packet("a", 100.0, 0.0), 0.005, 100.0);
        assert!(!path.has_frames());
        path.push(&packet("b", 100.0, 0.0), 0.005, 100.0);
        assert!(path.has_frames());
        assert_eq!(path.active().map(|s| s.uuid.as_str()), Some("b"));
        assert_eq!(path.sources().count(), 2);
    }

    #[test]
    fn silent_source_is_replaced_within_a_frame_and_the_switch_is_named() {
        // Source a (preferred) goes silent from 1.0 s to 2.0 s; b sends throughout with an
        // offset clock (18 s ahead) and 12 ms more latency. Frames every 1/60 s.
        let mut path = TrackerPath::new(None, Some("a".into()));
        let mut worst_gap = 0.0f64;
        let mut last_with_state = 0.0;
        for i in 0..180 {
            let t = f64::from(i) / 60.0;
            let x = t as f32;
            if !(1.0..2.0).contains(&t) {
                path.push(&packet("a", 100.0 + t, x), t + 0.005, 100.0);
            }
            path.push(&packet("b", 118.0 + t, x), t + 0.017, 100.0);
            if i > 2 {
                let frame_t = t - 0.02;
                let (ball, robots) = path.state_at(frame_t);
                if let Some(ball) = ball {
                    // Both sources report the same ball: the offset of b is taken out.
                    assert!(
                        (ball.pos.x - frame_t).abs() < 0.02,
                        "at {frame_t}: {ball:?}"
                    );
                    assert_eq!(robots.len(), 1);
                    worst_gap = worst_gap.max(frame_t - last_with_state);
                    last_with_state = frame_t;
                }
            }
        }
        assert!(worst_gap < 0.5, "frames resumed after {worst_gap} s");
        assert!(
            worst_gap < 0.12,
            "within one extrapolation limit: {worst_gap} s"
        );
        let warnings = path.take_warnings();
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert!(
            warnings[0].contains("name-a (a) sent nothing"),
            "{warnings:?}"
        );
        assert!(
            warnings[0].contains("continuing from name-b (b)"),
            "{warnings:?}"
        );
        assert!(warnings[1].contains("to name-a (a) (the preferred source is back)"));
        assert_eq!(path.active().map(|s| s.uuid.as_str()), Some("a"));
    }

    #[test]
    fn restart_under_a_new_uuid_continues() {
        let mut path = TrackerPath::new(None, None);
        for i in 0..120 {
            let t = f64::from(i) / 60.0;
            let uuid = if t < 1.0 { "old" } else { "new" };
            path.push(&packet(uuid, 100.0 + t, 0.0), t + 0.005, 100.0);
            if i > 0 {
                assert!(path.state_at(t - 0.01).0.is_some(), "frame at {t}");
            }
        }
        assert_eq!(path.active().map(|s| s.uuid.as_str()), Some("new"));
        assert_eq!(path.take_warnings().len(), 1);
    }

    #[test]
    fn a_pinned_source_is_not_replaced() {
        let mut path = TrackerPath::new(Some("a".into()), None);
        path.push(&packet("a", 100.0, 0.0), 0.005, 100.0);
        path.push(&packet("b", 100.0, 0.0), 0.005, 100.0);
        path.push(&packet("b", 100.5, 0.0), 0.505, 100.0);
        assert!(path.state_at(0.01).0.is_some());
        assert!(path.state_at(0.5).0.is_none(), "b is never used");
        assert!(path.take_warnings().is_empty());
    }
}
