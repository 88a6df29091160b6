//! States from tracker packets (type 5, `TrackerWrapperPacket`): one source is chosen (by name
//! or uuid, or the one with the most frames), its frames are queued by sample time, and each
//! output frame takes the newest tracker frame at or before its time, extrapolated with the
//! tracked velocities. Tracker positions are already in metres.

use std::collections::{BTreeMap, VecDeque};

use nalgebra::Vector2;

use super::clock::ClockSync;
use super::frame::{BallState, RobotKey, RobotState, Team};
use super::units::wrap_angle;
use crate::proto;

/// A tracker frame older than this (s) at an output frame's time is not used: the tracker
/// sends at 60 Hz, so 0.1 s means several frames were lost.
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

/// The tracker path of the world model.
#[derive(Debug)]
pub struct TrackerPath {
    wanted: Option<String>,
    sources: BTreeMap<String, TrackerSourceInfo>,
    active: Option<String>,
    queue: VecDeque<Sample>,
    clock: ClockSync,
    newest_t: Option<f64>,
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

impl TrackerPath {
    /// `wanted` selects a source by `source_name` or `uuid`; `None` takes the one with the
    /// most frames.
    pub fn new(wanted: Option<String>) -> Self {
        TrackerPath {
            wanted,
            sources: BTreeMap::new(),
            active: None,
            queue: VecDeque::new(),
            clock: ClockSync::default(),
            newest_t: None,
        }
    }

    /// The sources seen so far, by uuid.
    pub fn sources(&self) -> impl Iterator<Item = &TrackerSourceInfo> {
        self.sources.values()
    }

    /// The source in use.
    pub fn active(&self) -> Option<&TrackerSourceInfo> {
        self.active.as_ref().and_then(|uuid| self.sources.get(uuid))
    }

    /// Whether any frame of the selected source arrived.
    pub fn has_frames(&self) -> bool {
        self.newest_t.is_some()
    }

    /// Takes one tracker packet received at `receive_s` (world seconds); `epoch_s` is the
    /// world epoch in Unix seconds.
    pub fn push(&mut self, packet: &proto::TrackerWrapperPacket, receive_s: f64, epoch_s: f64) {
        let Some(frame) = &packet.tracked_frame else {
            return;
        };
        let uuid = packet.uuid().to_owned();
        let name = packet.source_name().to_owned();
        let info = self
            .sources
            .entry(uuid.clone())
            .or_insert_with(|| TrackerSourceInfo {
                uuid: uuid.clone(),
                source_name: name.clone(),
                frames: 0,
            });
        info.frames += 1;
        info.source_name = name.clone();
        let frames = info.frames;
        match &self.wanted {
            Some(wanted) => {
                if *wanted != uuid && *wanted != name {
                    return;
                }
                self.active = Some(uuid.clone());
            }
            None => {
                let active_frames = self
                    .active
                    .as_ref()
                    .and_then(|a| self.sources.get(a))
                    .map_or(0, |s| s.frames);
                let is_active = self.active.as_deref() == Some(uuid.as_str());
                if self.active.is_none()
                    || (!is_active && frames > active_frames + SWITCH_LEAD_FRAMES)
                {
                    self.active = Some(uuid.clone());
                    self.queue.clear();
                    self.newest_t = None;
                }
            }
        }
        if self.active.as_deref() != Some(uuid.as_str()) {
            return;
        }
        let Some(timestamp) = frame.timestamp.filter(|t| t.is_finite()) else {
            return;
        };
        let t = self.clock.to_receive_clock(receive_s, timestamp - epoch_s);
        if self.newest_t.is_some_and(|newest| t <= newest) {
            return;
        }
        self.newest_t = Some(t);
        self.queue.push_back(convert(frame, t));
    }

    /// The newest sample time seen (world s), if any.
    pub fn newest_t(&self) -> Option<f64> {
        self.newest_t
    }

    /// The state at world time `t` (non-decreasing between calls): the newest tracker frame at
    /// or before `t`, extrapolated to `t`.
    pub fn state_at(&mut self, t: f64) -> (Option<BallState>, Vec<RobotState>) {
        while self.queue.len() > 1 && self.queue.get(1).is_some_and(|s| s.t <= t) {
            self.queue.pop_front();
        }
        let Some(sample) = self.queue.front().filter(|s| s.t <= t) else {
            return (None, Vec::new());
        };
        let dt = t - sample.t;
        if dt > MAX_EXTRAPOLATION_S {
            return (None, Vec::new());
        }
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
        let mut path = TrackerPath::new(None);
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
        let mut path = TrackerPath::new(Some("name-b".into()));
        path.push(&packet("a", 100.0, 0.0), 0.005, 100.0);
        assert!(!path.has_frames());
        path.push(&packet("b", 100.0, 0.0), 0.005, 100.0);
        assert!(path.has_frames());
        assert_eq!(path.active().map(|s| s.uuid.as_str()), Some("b"));
        assert_eq!(path.sources().count(), 2);
    }
}
