//! The vision path of the world model: raw camera detections (type 4, or type 2 when there is
//! no type 4) merged into one ball and one track per robot.
//!
//! Camera packets arrive out of capture order (each camera has its own phase and latency), so
//! they wait in a small reorder buffer ([`super::WorldConfig::reorder_window_s`]) and reach
//! the filters in capture-time order. Packets that arrive after their time was processed are
//! dropped and counted, as are repeated packets of a camera and detections with a NaN
//! confidence or position. Robots are updated before the ball of each packet, so the ball
//! filter knows which balls are near a robot.
//!
//! Robot detections are processed as soon as the reorder buffer releases them (up to the
//! watermark, ahead of the frame being built), so the robot filter can fit around the frame
//! time; ball detections then wait in time order and reach the (causal) ball filter only up to
//! the frame time.

pub mod ball_filter;
pub mod camera_alignment;
pub mod camera_bias;
pub mod chip;
pub mod kalman;
pub mod robot_filter;
pub mod robot_tracks;

use std::cmp::{Ordering, Reverse};
use std::collections::{BTreeMap, BinaryHeap, VecDeque};

use nalgebra::{Vector2, Vector3};
use serde::Serialize;

pub use ball_filter::{
    BallFilter, BallFilterConfig, BallFilterStats, BallMeasurement, FieldBounds,
};
pub use robot_filter::{RobotFilterConfig, RobotMeasurement, RobotTrack};
pub use robot_tracks::{AssociationStats, RobotTracks};

use self::camera_alignment::CameraAlignment;
use self::camera_bias::CameraView;
use super::clock::ClockSync;
use super::frame::{BallState, RobotKey, RobotState, Team};
use super::geometry::{BallModel, ChipModel};
use super::units::{m_from_mm, wrap_angle};
use crate::proto;

/// Two packets of one camera closer than this in capture time (s) are the same frame (a
/// camera at 60 Hz sends every 16.7 ms; the type-2 copy of a type-4 packet repeats it).
pub const SAME_FRAME_S: f64 = 1e-4;

/// Counters of the vision path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct VisionStats {
    /// Camera packets taken.
    pub packets: u64,
    /// Packets that arrived after their capture time had been processed.
    pub late_packets: u64,
    /// Repeated packets of one camera frame.
    pub duplicate_packets: u64,
    /// Packets without a usable capture time.
    pub packets_without_time: u64,
    /// Detections dropped for a NaN confidence.
    pub nan_confidence: u64,
    /// Detections dropped for a non-finite position or a missing robot id.
    pub invalid_detections: u64,
    /// Robot detections, tracks restarted, misreads and ghosts.
    pub robots: AssociationStats,
    pub ball: BallFilterStats,
}

#[derive(Clone, Debug)]
struct Packet {
    t: f64,
    seq: u64,
    camera: u32,
    balls: Vec<(f32, Vector2<f64>)>,
    robots: Vec<(RobotKey, f32, RobotMeasurement)>,
}

impl PartialEq for Packet {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Packet {}
impl PartialOrd for Packet {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Packet {
    fn cmp(&self, other: &Self) -> Ordering {
        self.t.total_cmp(&other.t).then(self.seq.cmp(&other.seq))
    }
}

/// The vision path: reorder buffer, ball filter and robot filters.
#[derive(Debug)]
pub struct VisionWorld {
    reorder_window_s: f64,
    robot_config: RobotFilterConfig,
    near_robot_m: f64,
    heap: BinaryHeap<Reverse<Packet>>,
    seq: u64,
    newest_capture: f64,
    last_processed: f64,
    camera_last: BTreeMap<u32, f64>,
    clock: ClockSync,
    ball: BallFilter,
    /// Ball detections released by the reorder buffer, in time order, not yet filtered.
    ball_queue: VecDeque<BallMeasurement>,
    robots: RobotTracks,
    /// Camera positions from the geometry calibration, by camera id.
    cameras: BTreeMap<u32, Vector3<f64>>,
    alignment: CameraAlignment,
    stats: VisionStats,
}

/// Confidence as a number, with NaN kept (it is counted and dropped later).
fn confidence(value: Option<f32>) -> f32 {
    value.unwrap_or(1.0)
}

impl VisionWorld {
    pub fn new(
        reorder_window_s: f64,
        ball: BallFilterConfig,
        robot_config: RobotFilterConfig,
    ) -> Self {
        VisionWorld {
            reorder_window_s,
            robot_config,
            near_robot_m: ball.near_robot_m,
            heap: BinaryHeap::new(),
            seq: 0,
            newest_capture: f64::NEG_INFINITY,
            last_processed: f64::NEG_INFINITY,
            camera_last: BTreeMap::new(),
            clock: ClockSync::default(),
            ball: BallFilter::new(ball),
            ball_queue: VecDeque::new(),
            robots: RobotTracks::default(),
            cameras: BTreeMap::new(),
            alignment: CameraAlignment::default(),
            stats: VisionStats::default(),
        }
    }

    pub fn set_ball_model(&mut self, model: BallModel) {
        self.ball.set_model(model);
    }

    pub fn set_chip_model(&mut self, model: ChipModel) {
        self.ball.set_chip_model(model);
    }

    /// Camera positions (m) by id, from the geometry calibration: ball detections then carry
    /// them for the chip fit.
    pub fn set_cameras(&mut self, cameras: &BTreeMap<u32, Vector3<f64>>) {
        self.cameras.clone_from(cameras);
        self.alignment.set_cameras(cameras);
    }

    /// The field lines, for the ball filter's game-ball rule.
    pub fn set_field(&mut self, field: FieldBounds) {
        self.ball.set_field(field);
    }

    pub fn stats(&self) -> VisionStats {
        VisionStats {
            ball: self.ball.stats(),
            robots: self.robots.stats(),
            ..self.stats
        }
    }

    /// Takes one detection frame received at `receive_s` (world seconds); `epoch_s` is the
    /// world epoch in Unix seconds.
    pub fn push(&mut self, detection: &proto::SslDetectionFrame, receive_s: f64, epoch_s: f64) {
        let Some(t_capture) = detection.t_capture.filter(|t| t.is_finite()) else {
            self.stats.packets_without_time += 1;
            return;
        };
        self.stats.packets += 1;
        // The offset comes from t_sent (transport latency only), where the sender gives it.
        let sent = detection
            .t_sent
            .filter(|t| t.is_finite() && *t >= t_capture)
            .unwrap_or(t_capture);
        self.clock.observe(receive_s, sent - epoch_s);
        let t = t_capture - epoch_s + self.clock.offset_s();
        let mut balls = Vec::with_capacity(detection.balls.len());
        for ball in &detection.balls {
            let c = confidence(ball.confidence);
            if c.is_nan() {
                self.stats.nan_confidence += 1;
                continue;
            }
            let pos = Vector2::new(m_from_mm(ball.x()), m_from_mm(ball.y()));
            if !(pos.x.is_finite() && pos.y.is_finite()) {
                self.stats.invalid_detections += 1;
                continue;
            }
            balls.push((c, pos));
        }
        let mut robots =
            Vec::with_capacity(detection.robots_yellow.len() + detection.robots_blue.len());
        for (team, list) in [
            (Team::Yellow, &detection.robots_yellow),
            (Team::Blue, &detection.robots_blue),
        ] {
            for robot in list {
                let c = confidence(robot.confidence);
                if c.is_nan() {
                    self.stats.nan_confidence += 1;
                    continue;
                }
                let pos = Vector2::new(m_from_mm(robot.x()), m_from_mm(robot.y()));
                let Some(id) = robot.robot_id else {
                    self.stats.invalid_detections += 1;
                    continue;
                };
                if !(pos.x.is_finite() && pos.y.is_finite()) {
                    self.stats.invalid_detections += 1;
                    continue;
                }
                let theta_rad = robot
                    .orientation
                    .map(f64::from)
                    .filter(|o| o.is_finite())
                    .map(wrap_angle);
                robots.push((
                    RobotKey { team, id },
                    c,
                    RobotMeasurement { t, pos, theta_rad },
                ));
            }
        }
        // One detection per robot and packet: the most confident.
        robots.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)));
        robots.dedup_by_key(|r| r.0);
        balls.sort_by(|a, b| b.0.total_cmp(&a.0));
        self.newest_capture = self.newest_capture.max(t);
        self.seq += 1;
        self.heap.push(Reverse(Packet {
            t,
            seq: self.seq,
            camera: detection.camera_id(),
            balls,
            robots,
        }));
    }

    /// Capture times (world s) up to this one are complete: every packet up to it has arrived.
    pub fn watermark(&self) -> f64 {
        self.newest_capture - self.reorder_window_s
    }

    /// Frames up to this world time can be built: the robot fit around them is complete.
    pub fn frame_watermark(&self) -> f64 {
        self.watermark() - self.robot_config.fit_half_window_s
    }

    /// Feeds the filters every buffered packet captured at or before `t`.
    fn advance(&mut self, t: f64) {
        while self.heap.peek().is_some_and(|p| p.0.t <= t) {
            let Some(Reverse(packet)) = self.heap.pop() else {
                break;
            };
            self.process(packet);
        }
    }

    fn process(&mut self, packet: Packet) {
        if packet.t < self.last_processed {
            self.stats.late_packets += 1;
            return;
        }
        let last = self
            .camera_last
            .entry(packet.camera)
            .or_insert(f64::NEG_INFINITY);
        if packet.t - *last < SAME_FRAME_S {
            self.stats.duplicate_packets += 1;
            return;
        }
        *last = packet.t;
        self.last_processed = packet.t;
        let rotation = self.alignment.rotation(packet.camera);
        for (key, _, raw) in &packet.robots {
            let team = match key.team {
                Team::Yellow => 0,
                Team::Blue => 1,
            };
            self.alignment
                .observe((team, key.id), packet.camera, packet.t, raw.pos);
            let m = RobotMeasurement {
                pos: self.alignment.correct(packet.camera, raw.pos),
                theta_rad: raw.theta_rad.map(|theta| wrap_angle(theta + rotation)),
                ..*raw
            };
            self.robots.update(*key, &m, &self.robot_config);
        }
        let camera = self.cameras.get(&packet.camera).copied();
        for &(_, raw) in &packet.balls {
            self.alignment.observe_ball(packet.camera, packet.t, raw);
            let pos = self.alignment.correct(packet.camera, raw);
            let near_robot =
                self.robots
                    .confirmed_at(packet.t, &self.robot_config)
                    .any(|(_, r)| {
                        (r.pos() - pos).norm_squared() < self.near_robot_m * self.near_robot_m
                    });
            self.ball_queue.push_back(BallMeasurement {
                t: packet.t,
                pos,
                near_robot,
                camera,
                view: Some(CameraView {
                    id: packet.camera,
                    sigma_m: camera_bias::prior_sigma(
                        self.alignment.determined(packet.camera),
                        self.alignment.disagreement(packet.camera, raw),
                    ),
                }),
            });
        }
    }

    /// The state at world time `t` (non-decreasing between calls), after feeding the filters
    /// every packet captured up to `t`.
    pub fn state_at(&mut self, t: f64) -> (Option<BallState>, Vec<RobotState>) {
        self.advance(self.watermark().max(t));
        while let Some(m) = self.ball_queue.front().filter(|m| m.t <= t).copied() {
            self.ball_queue.pop_front();
            self.ball.update(m);
        }
        let config = &self.robot_config;
        let keep_from = t - config.fit_half_window_s.max(config.visible_within_s);
        self.robots.forget(t, keep_from, config);
        let robots = self.robots.states_at(t, config);
        (self.ball.state_at(t), robots)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn detection(camera: u32, t: f64, ball_x: f32, robot_x: f32) -> proto::SslDetectionFrame {
        proto::SslDetectionFrame {
            frame_number: Some(1),
            t_capture: Some(t),
            t_sent: Some(t),
            t_capture_camera: None,
            camera_id: Some(camera),
            balls: vec![proto::SslDetectionBall {
                confidence: Some(0.9),
                area: Some(80),
                x: Some(ball_x),
                y: Some(0.0),
                z: None,
                pixel_x: Some(0.0),
                pixel_y: Some(0.0),
            }],
            robots_yellow: vec![proto::SslDetectionRobot {
                confidence: Some(0.9),
                robot_id: Some(4),
                x: Some(robot_x),
                y: Some(1000.0),
                orientation: Some(0.5),
                pixel_x: Some(0.0),
                pixel_y: Some(0.0),
                height: Some(150.0),
            }],
            robots_blue: Vec::new(),
        }
    }

    #[test]
    fn out_of_order_packets_are_sorted_and_duplicates_merged() {
        let mut world = VisionWorld::new(
            0.05,
            BallFilterConfig::default(),
            RobotFilterConfig::default(),
        );
        // Camera 1 arrives before camera 0 although it was captured later; both see the
        // robot (overlap).
        for i in 0..30 {
            let t = f64::from(i) / 60.0;
            world.push(&detection(1, t + 0.008, 0.0, 0.0), t + 0.012, 0.0);
            world.push(&detection(0, t, 0.0, 0.0), t + 0.013, 0.0);
        }
        let (ball, robots) = world.state_at(0.3);
        assert_eq!(world.stats().late_packets, 0);
        assert!(ball.is_some_and(|b| b.pos.norm() < 1e-3));
        assert_eq!(robots.len(), 1);
        assert!((robots[0].pos - Vector2::new(0.0, 1.0)).norm() < 1e-3);
        assert!((robots[0].theta_rad - 0.5).abs() < 1e-3);
    }

    #[test]
    fn nan_confidence_and_repeats_are_dropped() {
        let mut world = VisionWorld::new(
            0.05,
            BallFilterConfig::default(),
            RobotFilterConfig::default(),
        );
        let mut packet = detection(0, 0.0, 0.0, 0.0);
        packet.robots_yellow[0].confidence = Some(f32::NAN);
        world.push(&packet, 0.004, 0.0);
        world.push(&detection(0, 0.0, 0.0, 0.0), 0.005, 0.0);
        let (_, robots) = world.state_at(0.01);
        assert!(robots.is_empty());
        assert_eq!(world.stats().nan_confidence, 1);
        assert_eq!(world.stats().duplicate_packets, 1);
    }

    #[test]
    fn cameras_that_disagree_by_centimetres_merge_into_one_track() {
        let mut world = VisionWorld::new(
            0.05,
            BallFilterConfig::default(),
            RobotFilterConfig::default(),
        );
        let cameras: BTreeMap<u32, Vector3<f64>> = [
            (0, Vector3::new(-1.5, 0.5, 4.0)),
            (1, Vector3::new(1.5, 0.5, 4.0)),
        ]
        .into();
        world.set_cameras(&cameras);
        // Both cameras see the robot (x = 0.5 m/s × t − 1 m, y = 1 m) and a resting ball;
        // camera 0 reports everything 15 mm too far in +x, camera 1 15 mm too far in −x.
        let mut late_outliers = 0;
        for i in 0..300 {
            let t = f64::from(i) / 60.0;
            let x_mm = (0.5 * t - 1.0) * 1000.0;
            let outliers = world.stats().ball.outliers;
            world.push(&detection(0, t, 15.0, (x_mm + 15.0) as f32), t + 0.004, 0.0);
            world.push(
                &detection(1, t + 0.007, -15.0, (x_mm + 3.5 - 15.0) as f32),
                t + 0.011,
                0.0,
            );
            let frame_t = t - 0.2;
            if frame_t < 0.0 {
                continue;
            }
            let (ball, robots) = world.state_at(frame_t);
            if frame_t > 3.0 {
                late_outliers += world.stats().ball.outliers - outliers;
                assert_eq!(robots.len(), 1);
                let want = Vector2::new(0.5 * frame_t - 1.0, 1.0);
                assert!((robots[0].pos - want).norm() < 0.002, "{:?}", robots[0].pos);
                assert!(ball.is_some_and(|b| b.pos.norm() < 0.002), "{ball:?}");
            }
        }
        assert_eq!(
            late_outliers, 0,
            "both cameras' ball detections are in the gate"
        );
    }

    #[test]
    fn late_packet_is_counted() {
        let mut world = VisionWorld::new(
            0.05,
            BallFilterConfig::default(),
            RobotFilterConfig::default(),
        );
        world.push(&detection(0, 0.1, 0.0, 0.0), 0.104, 0.0);
        world.state_at(0.1);
        world.push(&detection(1, 0.05, 0.0, 0.0), 0.2, 0.0);
        world.state_at(0.2);
        assert_eq!(world.stats().late_packets, 1);
    }
}
