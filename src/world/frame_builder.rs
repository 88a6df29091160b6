//! [`FrameBuilder`]: the push-based state machine that turns log messages into [`Frame`]s at
//! a fixed rate on the receive clock, and [`frames`], the same as an iterator adaptor.
//!
//! ```text
//! push(message) ─┬─ referee ──► RefereeTracker ─► queue by receive time ─┐
//!                ├─ geometry ─► GeometryTracker ─────────────────────────┤
//!                ├─ tracker ──► TrackerPath (chosen source) ─────────────┼─► Frame at T_k
//!                └─ vision ───► VisionWorld (reorder, ball + robot filters)┘   (k = 0, 1, …)
//! ```
//!
//! Frame `k` is at receive time `T_k = first message + k / rate` and is built once every
//! sample it needs has arrived (the source's watermark has passed it), so frames trail the
//! input by the reorder window (plus the robot fit window on the vision path). The ball
//! never uses measurements after the frame time; robots use those within the fit window. Across a recording
//! gap (no message for [`RECORDING_GAP_S`]) no frames are made. Frames wait (at most
//! [`WorldConfig::geometry_wait_s`]) for the first geometry packet; without one they get the
//! standard field of the division the robot count suggests, with a warning.

use std::collections::VecDeque;

use serde::Serialize;

use super::config::{SourceChoice, WorldConfig};
use super::frame::{BallState, Frame, RefereeState, RobotState, Team};
use super::geometry::{Division, GeometryOrigin, GeometryTracker};
use super::referee_state::RefereeTracker;
use super::tracker::{TrackerPath, TrackerSourceInfo};
use super::units::{NS_PER_S, s_from_ns};
use super::vision::{FieldBounds, VisionStats, VisionWorld};
use crate::input::{LogMessage, Message};

/// A pause without any message longer than this (s) is a recording gap (e.g. the unrecorded
/// half-time break): no frames are made inside it. Longer than any message period of a live
/// game (vision and tracker 60 Hz, referee 10 Hz).
pub const RECORDING_GAP_S: f64 = 1.0;
/// Samples delayed by more than this (s) beyond the reorder window are not waited for: a frame
/// is built once the receive clock is this far past it even if its source sent nothing.
pub const MAX_SOURCE_DELAY_S: f64 = 0.1;

/// Which path produces the states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ActiveSource {
    Tracker,
    Vision,
}

/// What the world model did, for reports.
#[derive(Clone, Debug, Default, Serialize)]
pub struct WorldStats {
    /// The path that produced the states (`None` before it was decided).
    pub source: Option<ActiveSource>,
    /// The tracker source in use.
    pub tracker: Option<TrackerSourceInfo>,
    /// Every tracker source seen.
    pub tracker_sources: Vec<TrackerSourceInfo>,
    /// Counters of the vision path, when it ran.
    pub vision: Option<VisionStats>,
    pub frames: u64,
    /// Where the geometry came from (of the last frame).
    pub geometry: Option<GeometryOrigin>,
    /// Messages whose receive time was earlier than the one before (kept, in file order).
    pub receive_steps_back: u64,
    /// The largest such step back (s).
    pub largest_step_back_s: f64,
    pub warnings: Vec<String>,
}

/// Turns messages into frames; see the module documentation.
#[derive(Debug)]
pub struct FrameBuilder {
    config: WorldConfig,
    period_ns: i64,
    epoch_ns: Option<i64>,
    next_frame_ns: i64,
    last_receive_ns: i64,
    source: Option<ActiveSource>,
    tracker: Option<TrackerPath>,
    vision: Option<VisionWorld>,
    saw_vision_2014: bool,
    referee: RefereeTracker,
    referee_queue: VecDeque<(i64, RefereeState)>,
    referee_current: RefereeState,
    geometry: GeometryTracker,
    most_robots_per_team: usize,
    /// Frames waiting for the first geometry.
    pending: VecDeque<Frame>,
    ready: VecDeque<Frame>,
    frames: u64,
    receive_steps_back: u64,
    largest_step_back_ns: i64,
    warnings: Vec<String>,
}

impl FrameBuilder {
    pub fn new(config: WorldConfig) -> Self {
        let rate = if config.rate_hz.is_finite() && config.rate_hz > 0.0 {
            config.rate_hz
        } else {
            WorldConfig::default().rate_hz
        };
        let source = match config.source {
            SourceChoice::Auto => None,
            SourceChoice::Tracker => Some(ActiveSource::Tracker),
            SourceChoice::Vision => Some(ActiveSource::Vision),
        };
        let tracker = (source != Some(ActiveSource::Vision))
            .then(|| TrackerPath::new(config.tracker.clone(), config.preferred_tracker.clone()));
        let vision = (source != Some(ActiveSource::Tracker)).then(|| {
            VisionWorld::new(
                config.reorder_window_s,
                config.ball.clone(),
                config.robot.clone(),
            )
        });
        FrameBuilder {
            period_ns: ((NS_PER_S / rate).round() as i64).max(1),
            config,
            epoch_ns: None,
            next_frame_ns: 0,
            last_receive_ns: 0,
            source,
            tracker,
            vision,
            saw_vision_2014: false,
            referee: RefereeTracker::default(),
            referee_queue: VecDeque::new(),
            referee_current: RefereeState::default(),
            geometry: GeometryTracker::default(),
            most_robots_per_team: 0,
            pending: VecDeque::new(),
            ready: VecDeque::new(),
            frames: 0,
            receive_steps_back: 0,
            largest_step_back_ns: 0,
            warnings: Vec::new(),
        }
    }

    /// Takes the next message (in receive order).
    pub fn push(&mut self, message: &LogMessage) {
        if matches!(message.message, Message::Index(_)) {
            return;
        }
        let receive_ns = message.receive_ns;
        let epoch_ns = *self.epoch_ns.get_or_insert_with(|| {
            self.next_frame_ns = receive_ns;
            self.last_receive_ns = receive_ns;
            receive_ns
        });
        // Messages come in receive order, but real recorders stamp a few of them a little
        // earlier than the one before (up to 2.4 ms in a RoboCup 2022 log): such a message is
        // kept and used in file order, counted, and does not move the clock back.
        if receive_ns < self.last_receive_ns {
            self.receive_steps_back += 1;
            self.largest_step_back_ns = self
                .largest_step_back_ns
                .max(self.last_receive_ns - receive_ns);
        } else {
            if s_from_ns(receive_ns - self.last_receive_ns) > RECORDING_GAP_S {
                self.emit(self.world_s(self.last_receive_ns));
                let behind = receive_ns - self.next_frame_ns;
                if behind > 0 {
                    let steps = (behind + self.period_ns - 1) / self.period_ns;
                    self.next_frame_ns += steps * self.period_ns;
                }
            }
            self.last_receive_ns = receive_ns;
        }
        let receive_s = self.world_s(receive_ns);
        let epoch_s = s_from_ns(epoch_ns);
        match &message.message {
            Message::Referee(referee) => {
                self.referee.push(referee);
                self.referee_queue
                    .push_back((receive_ns, self.referee.state().clone()));
            }
            Message::Vision2014(packet) => {
                self.saw_vision_2014 = true;
                if let Some(geometry) = &packet.geometry {
                    self.geometry.push(geometry);
                    self.geometry_changed();
                }
                if let (Some(vision), Some(detection)) = (&mut self.vision, &packet.detection) {
                    vision.set_ball_model(self.geometry.ball_model());
                    vision.set_chip_model(self.geometry.chip_model());
                    vision.push(detection, receive_s, epoch_s);
                }
            }
            Message::Vision2010(packet) => {
                if let Some(geometry) = &packet.geometry {
                    self.geometry.push_legacy(geometry);
                    self.geometry_changed();
                }
                if let (false, Some(vision), Some(detection)) =
                    (self.saw_vision_2014, &mut self.vision, &packet.detection)
                {
                    vision.push(detection, receive_s, epoch_s);
                }
            }
            Message::Tracker(packet) => {
                if let Some(tracker) = &mut self.tracker {
                    tracker.push(packet, receive_s, epoch_s);
                }
            }
            _ => {}
        }
        self.decide_source(false);
        let watermark = self.watermark(receive_s);
        self.emit(watermark);
    }

    /// Ends the input: builds the remaining frames up to the last message.
    pub fn finish(&mut self) {
        if self.epoch_ns.is_none() {
            return;
        }
        self.decide_source(true);
        self.emit(self.world_s(self.last_receive_ns));
        if !self.pending.is_empty() {
            self.default_geometry();
        }
    }

    /// The next finished frame.
    pub fn pop_frame(&mut self) -> Option<Frame> {
        self.ready.pop_front()
    }

    /// What the world model did so far.
    pub fn stats(&self) -> WorldStats {
        WorldStats {
            source: self.source,
            tracker: self.tracker.as_ref().and_then(|t| t.active().cloned()),
            tracker_sources: self
                .tracker
                .as_ref()
                .map(|t| t.sources().cloned().collect())
                .unwrap_or_default(),
            vision: self.vision.as_ref().map(VisionWorld::stats),
            frames: self.frames,
            geometry: self.geometry.origin(),
            receive_steps_back: self.receive_steps_back,
            largest_step_back_s: s_from_ns(self.largest_step_back_ns),
            warnings: self.warnings(),
        }
    }

    /// The warnings so far, with one about receive times that went backwards.
    fn warnings(&self) -> Vec<String> {
        let mut warnings = self.warnings.clone();
        if self.receive_steps_back > 0 {
            warnings.push(format!(
                "receive timestamps went backwards {} times (by up to {:.1} ms); those \
                 messages were used in file order",
                self.receive_steps_back,
                s_from_ns(self.largest_step_back_ns) * 1e3
            ));
        }
        warnings
    }

    fn world_s(&self, ns: i64) -> f64 {
        s_from_ns(ns - self.epoch_ns.unwrap_or(ns))
    }

    /// In `auto` mode: tracker once a tracker frame arrived, vision after
    /// [`WorldConfig::auto_decide_s`] without one.
    fn decide_source(&mut self, at_end: bool) {
        if self.source.is_some() {
            return;
        }
        let has_tracker = self.tracker.as_ref().is_some_and(TrackerPath::has_frames);
        let waited = self.world_s(self.last_receive_ns) >= self.config.auto_decide_s;
        if has_tracker {
            self.source = Some(ActiveSource::Tracker);
            self.vision = None;
        } else if waited || at_end {
            self.source = Some(ActiveSource::Vision);
            self.tracker = None;
        }
    }

    /// World time up to which frames can be built now.
    fn watermark(&self, now_s: f64) -> f64 {
        match self.source {
            None => f64::NEG_INFINITY,
            Some(ActiveSource::Tracker) => {
                let newest = self
                    .tracker
                    .as_ref()
                    .and_then(TrackerPath::newest_t)
                    .unwrap_or(f64::NEG_INFINITY);
                newest.max(now_s - MAX_SOURCE_DELAY_S)
            }
            Some(ActiveSource::Vision) => {
                let window = self.config.reorder_window_s + self.config.robot.fit_half_window_s;
                let newest = self
                    .vision
                    .as_ref()
                    .map_or(f64::NEG_INFINITY, VisionWorld::frame_watermark);
                newest.max(now_s - window - MAX_SOURCE_DELAY_S)
            }
        }
    }

    fn emit(&mut self, watermark: f64) {
        let Some(epoch_ns) = self.epoch_ns else {
            return;
        };
        if self.source.is_none() {
            return;
        }
        loop {
            let frame_ns = self.next_frame_ns;
            let t = s_from_ns(frame_ns - epoch_ns);
            if t > watermark || frame_ns > self.last_receive_ns {
                break;
            }
            let (ball, robots) = self.state_at(t);
            while let Some((_, state)) =
                self.referee_queue.front().filter(|(ns, _)| *ns <= frame_ns)
            {
                self.referee_current = state.clone();
                self.referee_queue.pop_front();
            }
            let yellow = robots.iter().filter(|r| r.key.team == Team::Yellow).count();
            self.most_robots_per_team = self
                .most_robots_per_team
                .max(yellow)
                .max(robots.len() - yellow);
            let frame = Frame {
                log_time_ns: frame_ns,
                t_s: t,
                ball,
                robots,
                referee: self.referee_current.clone(),
                geometry: self
                    .geometry
                    .geometry()
                    .copied()
                    .unwrap_or_else(|| Division::B.geometry()),
            };
            self.frames += 1;
            self.next_frame_ns += self.period_ns;
            if self.geometry.geometry().is_some() {
                self.ready.push_back(frame);
            } else {
                self.pending.push_back(frame);
                let wait_frames = self.config.geometry_wait_s * NS_PER_S / self.period_ns as f64;
                if self.pending.len() as f64 >= wait_frames {
                    self.default_geometry();
                }
            }
        }
    }

    fn state_at(&mut self, t: f64) -> (Option<BallState>, Vec<RobotState>) {
        match (self.source, &mut self.tracker, &mut self.vision) {
            (Some(ActiveSource::Tracker), Some(tracker), _) => {
                let state = tracker.state_at(t);
                self.warnings.extend(tracker.take_warnings());
                state
            }
            (Some(ActiveSource::Vision), _, Some(vision)) => vision.state_at(t),
            _ => (None, Vec::new()),
        }
    }

    fn default_geometry(&mut self) {
        let division = Division::from_robots_per_team(self.most_robots_per_team);
        self.geometry.set_default(division);
        if let Some(vision) = &mut self.vision {
            let geometry = division.geometry();
            vision.set_field(FieldBounds {
                half_length_m: geometry.field_length_m / 2.0,
                half_width_m: geometry.field_width_m / 2.0,
                ball_radius_m: geometry.ball_radius_m,
            });
        }
        self.warnings.push(format!(
            "no geometry packet in the first {:.1} s; using the standard Division {division:?} \
             field ({} robots per team seen)",
            self.config.geometry_wait_s, self.most_robots_per_team
        ));
        self.release_pending();
    }

    /// Passes new geometry to the vision filters and releases the frames waiting for it.
    fn geometry_changed(&mut self) {
        if let (Some(vision), Some(geometry)) = (&mut self.vision, self.geometry.geometry()) {
            vision.set_field(FieldBounds {
                half_length_m: geometry.field_length_m / 2.0,
                half_width_m: geometry.field_width_m / 2.0,
                ball_radius_m: geometry.ball_radius_m,
            });
            vision.set_cameras(self.geometry.cameras());
        }
        self.release_pending();
    }

    fn release_pending(&mut self) {
        let Some(geometry) = self.geometry.geometry().copied() else {
            return;
        };
        self.ready
            .extend(self.pending.drain(..).map(|mut frame: Frame| {
                frame.geometry = geometry;
                frame
            }));
    }
}

/// Frames of a message stream, built lazily; see [`frames`].
pub struct Frames<I> {
    messages: I,
    builder: FrameBuilder,
    done: bool,
}

impl<I> Frames<I> {
    pub fn builder(&self) -> &FrameBuilder {
        &self.builder
    }

    /// The message iterator (e.g. for progress).
    pub fn messages(&self) -> &I {
        &self.messages
    }

    /// The message iterator (for its diagnostics) and the builder (for its stats).
    pub fn into_parts(self) -> (I, FrameBuilder) {
        (self.messages, self.builder)
    }
}

impl<I: Iterator<Item = LogMessage>> Iterator for Frames<I> {
    type Item = Frame;

    fn next(&mut self) -> Option<Frame> {
        loop {
            if let Some(frame) = self.builder.pop_frame() {
                return Some(frame);
            }
            if self.done {
                return None;
            }
            match self.messages.next() {
                Some(message) => self.builder.push(&message),
                None => {
                    self.builder.finish();
                    self.done = true;
                }
            }
        }
    }
}

/// The frames of a message stream, in bounded memory.
pub fn frames<I: IntoIterator<Item = LogMessage>>(
    messages: I,
    config: &WorldConfig,
) -> Frames<I::IntoIter> {
    Frames {
        messages: messages.into_iter(),
        builder: FrameBuilder::new(config.clone()),
        done: false,
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use super::*;
    use crate::error::Position;
    use crate::proto;

    /// Receive clock of the tests: Unix second 1000 is world time 0.
    const EPOCH_S: f64 = 1000.0;

    fn at(t: f64, i: u64, message: Message) -> LogMessage {
        LogMessage {
            position: Position {
                byte: i * 100,
                message: i,
            },
            receive_ns: ((EPOCH_S + t) * 1e9).round() as i64,
            message,
        }
    }

    fn tracker(t: f64, i: u64, ball: (f32, f32, f32)) -> LogMessage {
        let v3 = |x: f32, y: f32| proto::Vector3 {
            x: Some(x),
            y: Some(y),
            z: Some(0.0),
        };
        let packet = proto::TrackerWrapperPacket {
            uuid: Some("u".into()),
            source_name: Some("t".into()),
            tracked_frame: Some(proto::TrackedFrame {
                frame_number: Some(i as u32),
                timestamp: Some(EPOCH_S + t),
                balls: vec![proto::TrackedBall {
                    pos: Some(v3(ball.0, ball.1)),
                    vel: Some(v3(ball.2, 0.0)),
                    visibility: Some(1.0),
                }],
                robots: vec![proto::TrackedRobot {
                    robot_id: Some(proto::RobotId {
                        id: Some(3),
                        team: Some(1),
                    }),
                    pos: Some(proto::Vector2 {
                        x: Some(-1.0),
                        y: Some(0.0),
                    }),
                    orientation: Some(0.3),
                    vel: None,
                    vel_angular: None,
                    visibility: Some(1.0),
                }],
                kicked_ball: None,
                capabilities: Vec::new(),
            }),
        };
        at(t, i, Message::Tracker(Box::new(packet)))
    }

    /// Frames of tracker packets at 60 Hz over `[0, 95]` s except `silent`, with the ball
    /// rolling at 1 m/s from x = 0 before the gap and resting at (3, 1) after it; the referee
    /// sends at 10 Hz throughout when `referee_through`.
    fn frames_around_gap(silent: std::ops::Range<f64>, referee_through: bool) -> Vec<Frame> {
        let config = WorldConfig {
            source: SourceChoice::Tracker,
            ..WorldConfig::default()
        };
        let mut builder = FrameBuilder::new(config);
        let mut out = Vec::new();
        let (mut i, mut k) = (0u64, 0u32);
        loop {
            let t = f64::from(k) / 60.0;
            if t > 95.0 {
                break;
            }
            let in_gap = silent.contains(&t);
            if !in_gap {
                let ball = if t < silent.start {
                    (t as f32, 0.0, 1.0)
                } else {
                    (3.0, 1.0, 0.0)
                };
                builder.push(&tracker(t, i, ball));
                i += 1;
            }
            if k % 6 == 0 && (referee_through || !in_gap) {
                let referee = proto::Referee::default();
                builder.push(&at(t + 0.001, i, Message::Referee(Box::new(referee))));
                i += 1;
            }
            while let Some(frame) = builder.pop_frame() {
                out.push(frame);
            }
            k += 1;
        }
        builder.finish();
        while let Some(frame) = builder.pop_frame() {
            out.push(frame);
        }
        out
    }

    fn assert_nothing_bridged(frames: &[Frame]) {
        for frame in frames {
            let t = frame.t_s;
            if t > 2.0 + MAX_SOURCE_DELAY_S + 1e-6 && t < 87.0 - 1e-6 {
                assert!(
                    frame.ball.is_none() && frame.robots.is_empty(),
                    "state inside the gap at {t}"
                );
            }
            if let Some(ball) = frame.ball {
                // Before the gap the ball was at x = t ≤ 2.1; after it, at rest at (3, 1).
                let before = t < 2.5 && (ball.pos.x - t).abs() < 0.2 && ball.pos.y == 0.0;
                let after = t >= 87.0 - 1e-6
                    && (ball.pos - Vector2::new(3.0, 1.0)).norm() < 1e-6
                    && ball.vel.norm() < 1e-6;
                assert!(before || after, "t = {t}: ball {ball:?}");
            }
        }
        let first_after = frames
            .iter()
            .find(|f| f.t_s >= 87.0 - 1e-6 && f.ball.is_some())
            .expect("frames after the gap");
        assert!(first_after.t_s < 87.0 + 0.05, "{}", first_after.t_s);
    }

    #[test]
    fn an_85_s_gap_in_the_tracker_is_neither_interpolated_nor_extrapolated() {
        // The referee keeps sending: frames are made, but without a ball or robots.
        let frames = frames_around_gap(2.0..87.0, true);
        assert_nothing_bridged(&frames);
        assert!(frames.iter().any(|f| f.t_s > 10.0 && f.t_s < 80.0));
    }

    #[test]
    fn an_85_s_silence_makes_no_frames() {
        let frames = frames_around_gap(2.0..87.0, false);
        assert_nothing_bridged(&frames);
        assert!(
            !frames.iter().any(|f| f.t_s > 2.5 && f.t_s < 86.9),
            "frames inside a recording gap"
        );
    }

    /// Camera `camera` seeing robot yellow 1 at x = 1 m/s × true time; its clock runs `ahead`
    /// s ahead of the receive clock.
    fn vision(camera: u32, true_s: f64, ahead: f64) -> Message {
        Message::Vision2014(Box::new(proto::SslWrapperPacket {
            detection: Some(proto::SslDetectionFrame {
                frame_number: Some(1),
                t_capture: Some(true_s + ahead),
                t_sent: Some(true_s + ahead + 0.002),
                camera_id: Some(camera),
                robots_yellow: vec![proto::SslDetectionRobot {
                    confidence: Some(0.9),
                    robot_id: Some(1),
                    x: Some((true_s - 1000.0) as f32 * 1000.0),
                    y: Some(0.0),
                    orientation: Some(0.0),
                    ..Default::default()
                }],
                ..Default::default()
            }),
            ..Default::default()
        }))
    }

    #[test]
    fn a_sender_18_s_ahead_and_receive_times_stepping_back() {
        let config = WorldConfig {
            source: SourceChoice::Vision,
            ..Default::default()
        };
        let mut builder = FrameBuilder::new(config);
        let mut frames = Vec::new();
        let mut index = 0u64;
        let mut push = |builder: &mut FrameBuilder, receive_s: f64, message: Message| {
            builder.push(&LogMessage {
                position: Position {
                    byte: 16 + index * 100,
                    message: index,
                },
                receive_ns: (receive_s * 1e9).round() as i64,
                message,
            });
            index += 1;
        };
        for i in 0..180u64 {
            let t = 1000.0 + i as f64 / 60.0;
            // Two cameras on the robot (an overlap), 4 ms latency; in every 20th frame the
            // second camera's packet is stamped 2.4 ms before the first one's.
            push(&mut builder, t + 0.004, vision(0, t, 18.0));
            let late = if i % 20 == 10 { t + 0.0016 } else { t + 0.006 };
            push(&mut builder, late, vision(1, t + 0.002, 18.0));
            while let Some(frame) = builder.pop_frame() {
                frames.push(frame);
            }
        }
        builder.finish();
        while let Some(frame) = builder.pop_frame() {
            frames.push(frame);
        }
        assert!(frames.len() > 150, "{} frames", frames.len());
        assert!(
            frames
                .windows(2)
                .all(|w| w[1].log_time_ns - w[0].log_time_ns == 16_666_667)
        );
        // The 18 s are taken out: the offset is the smallest receive − t_sent difference
        // (−18 s − 2.4 ms, from an early stamp), so a frame at receive time T shows the robot
        // at T + 2.4 ms.
        // (Frames from 0.5 s on: the first frame that reveals the smallest delay is the 11th.)
        let mut checked = 0;
        for frame in frames.iter().filter(|f| f.t_s >= 0.5) {
            if let Some(robot) = frame.robots.first() {
                let expected = frame.log_time_ns as f64 * 1e-9 - 1000.0 + 0.0024;
                assert!((robot.pos.x - expected).abs() < 0.002, "{frame:?}");
                checked += 1;
            }
        }
        assert!(checked > 120);
        let stats = builder.stats();
        assert_eq!(stats.receive_steps_back, 9);
        assert!((stats.largest_step_back_s - 0.0024).abs() < 1e-6);
        assert!(
            stats
                .warnings
                .iter()
                .any(|w| w.contains("went backwards 9 times"))
        );
        assert_eq!(stats.vision.map(|v| v.late_packets), Some(0));
    }
}
