//! Renders the simulated field as the league's systems would send it: one
//! `SSL_WrapperPacket` per camera and frame (two cameras, one per half, overlapping across the
//! halfway line), positions in mm with Gaussian noise, a geometry packet with the field size,
//! the camera positions and the ball model every so many frames, and a game-controller
//! `Referee` message at 10 Hz saying the ball is in play. The packets carry receive times on a
//! fixed epoch, so they run through the world model's `FrameBuilder` like a log and can be
//! written as one.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

use super::params::{SimParams, VisionParams};
use crate::proto;
use crate::world::{Frame, Geometry, RefereeState, Team};

/// The receive clock's epoch (ns since the Unix epoch): 2015-07-19 00:00 UTC, the day of the
/// RoboCup 2015 final, so recordings have a plausible, fixed date.
pub const EPOCH_NS: i64 = 1_437_264_000_000_000_000;
/// Referee messages per second between changes (a change is sent at once). 10: the game
/// controller's steady rate.
pub const REFEREE_RATE_HZ: f64 = 10.0;
/// Camera height above the field (m). 4.0: a typical SSL camera mount.
const CAMERA_HEIGHT_M: f64 = 4.0;
/// Robot height reported by vision (m). 0.15: the rules' largest.
const ROBOT_HEIGHT_M: f64 = 0.15;

/// The receive time (ns since the Unix epoch) of what the cameras capture at simulated time
/// `t_s`, sent `processing_s` later.
pub fn receive_ns_at(t_s: f64, processing_s: f64) -> i64 {
    EPOCH_NS + ((t_s + processing_s) * 1e9).round() as i64
}

/// One message the simulator sends, with its receive time.
#[derive(Clone, Debug, PartialEq)]
pub enum SimPacket {
    Vision {
        receive_ns: i64,
        packet: proto::SslWrapperPacket,
    },
    Referee {
        receive_ns: i64,
        packet: proto::Referee,
    },
}

impl SimPacket {
    pub fn receive_ns(&self) -> i64 {
        match self {
            SimPacket::Vision { receive_ns, .. } | SimPacket::Referee { receive_ns, .. } => {
                *receive_ns
            }
        }
    }
}

/// The referee state of the experiments: first half, FORCE_START, ball in play.
pub fn running_referee() -> RefereeState {
    RefereeState {
        stage: proto::referee::Stage::NormalFirstHalf as i32,
        command: proto::referee::Command::ForceStart as i32,
        command_counter: 1,
        running: true,
        yellow_name: "opponent".to_string(),
        blue_name: "ssl-skills".to_string(),
        ..RefereeState::default()
    }
}

/// Renders frames of the simulator into packets.
#[derive(Debug)]
pub struct Renderer {
    params: VisionParams,
    models: proto::SslGeometryModels,
    rng: Pcg64,
    frame_number: u32,
    /// The referee state of the last referee packet sent, to send a change at once.
    last_referee: Option<RefereeState>,
}

fn mm(m: f64) -> f32 {
    (m * 1000.0) as f32
}

fn mm_i32(m: f64) -> i32 {
    (m * 1000.0).round() as i32
}

impl Renderer {
    pub fn new(params: &SimParams, seed: u64) -> Self {
        Renderer {
            params: params.vision.clone(),
            models: models(params),
            rng: Pcg64::seed_from_u64(seed),
            frame_number: 0,
            last_referee: None,
        }
    }

    fn noise(&mut self, sigma: f64) -> f64 {
        let n: f64 = StandardNormal.sample(&mut self.rng);
        n * sigma
    }

    /// The packets of one frame of `truth` (a frame at simulated time `truth.t_s`).
    pub fn render(&mut self, truth: &Frame, out: &mut Vec<SimPacket>) {
        let p = self.params.clone();
        let t = truth.t_s;
        let capture_s = EPOCH_NS as f64 * 1e-9 + t;
        let receive_ns = receive_ns_at(t, p.processing_s);
        let with_geometry = self
            .frame_number
            .is_multiple_of(p.geometry_every_frames.max(1));
        for camera in 0..2u32 {
            // Camera 0 sees x ≤ overlap/2, camera 1 sees x ≥ −overlap/2.
            let sees = |x: f64| {
                if camera == 0 {
                    x <= 0.5 * p.camera_overlap_m
                } else {
                    x >= -0.5 * p.camera_overlap_m
                }
            };
            let mut detection = proto::SslDetectionFrame {
                frame_number: Some(self.frame_number),
                t_capture: Some(capture_s),
                t_sent: Some(capture_s + p.processing_s),
                t_capture_camera: None,
                camera_id: Some(camera),
                balls: Vec::new(),
                robots_yellow: Vec::new(),
                robots_blue: Vec::new(),
            };
            if let Some(ball) = truth.ball.filter(|b| sees(b.pos.x)) {
                let (x, y) = (
                    ball.pos.x + self.noise(p.position_noise_m),
                    ball.pos.y + self.noise(p.position_noise_m),
                );
                detection.balls.push(proto::SslDetectionBall {
                    confidence: Some(1.0),
                    area: None,
                    x: Some(mm(x)),
                    y: Some(mm(y)),
                    z: Some(0.0),
                    pixel_x: None,
                    pixel_y: None,
                });
            }
            for robot in truth.robots.iter().filter(|r| sees(r.pos.x)) {
                let detected = proto::SslDetectionRobot {
                    confidence: Some(1.0),
                    robot_id: Some(robot.key.id),
                    x: Some(mm(robot.pos.x + self.noise(p.position_noise_m))),
                    y: Some(mm(robot.pos.y + self.noise(p.position_noise_m))),
                    orientation: Some(
                        (robot.theta_rad + self.noise(p.orientation_noise_rad)) as f32,
                    ),
                    pixel_x: None,
                    pixel_y: None,
                    height: Some(mm(ROBOT_HEIGHT_M)),
                };
                match robot.key.team {
                    Team::Yellow => detection.robots_yellow.push(detected),
                    Team::Blue => detection.robots_blue.push(detected),
                }
            }
            let packet = proto::SslWrapperPacket {
                detection: Some(detection),
                geometry: with_geometry.then(|| geometry_packet(&truth.geometry, &self.models)),
                source: Some(proto::SslSource::Other as i32),
            };
            out.push(SimPacket::Vision { receive_ns, packet });
        }
        // The game controller sends every change at once and repeats its state at 10 Hz
        // between changes, so robots never act on a command the log does not show yet.
        let referee_every = (p.rate_hz / REFEREE_RATE_HZ).round().max(1.0) as u32;
        let changed = self.last_referee.as_ref() != Some(&truth.referee);
        if changed || self.frame_number.is_multiple_of(referee_every) {
            self.last_referee = Some(truth.referee.clone());
            out.push(SimPacket::Referee {
                receive_ns,
                packet: referee_packet(&truth.referee, receive_ns),
            });
        }
        self.frame_number += 1;
    }
}

/// The geometry packet: field size, the two cameras above the halves and the ball model.
fn geometry_packet(g: &Geometry, models: &proto::SslGeometryModels) -> proto::SslGeometryData {
    let field = proto::SslGeometryFieldSize {
        field_length: Some(mm_i32(g.field_length_m)),
        field_width: Some(mm_i32(g.field_width_m)),
        goal_width: Some(mm_i32(g.goal_width_m)),
        goal_depth: Some(mm_i32(g.goal_depth_m)),
        boundary_width: Some(mm_i32(g.boundary_width_m)),
        penalty_area_depth: Some(mm_i32(g.penalty_area_depth_m)),
        penalty_area_width: Some(mm_i32(g.penalty_area_width_m)),
        ball_radius: Some(mm(g.ball_radius_m)),
        max_robot_radius: Some(mm(g.max_robot_radius_m)),
        ..Default::default()
    };
    let calib = (0..2u32)
        .map(|camera| {
            let x = if camera == 0 { -0.25 } else { 0.25 } * g.field_length_m;
            proto::SslGeometryCameraCalibration {
                camera_id: Some(camera),
                derived_camera_world_tx: Some(mm(x)),
                derived_camera_world_ty: Some(0.0),
                derived_camera_world_tz: Some(mm(CAMERA_HEIGHT_M)),
                ..Default::default()
            }
        })
        .collect();
    proto::SslGeometryData {
        field: Some(field),
        calib,
        models: Some(*models),
    }
}

/// The protocol's ball models for the simulator's ball (decelerations negative).
fn models(params: &SimParams) -> proto::SslGeometryModels {
    let m = &params.ball.model;
    proto::SslGeometryModels {
        straight_two_phase: Some(proto::SslBallModelStraightTwoPhase {
            acc_slide: Some(-m.acc_slide_mps2),
            acc_roll: Some(-m.acc_roll_mps2),
            k_switch: Some(m.k_switch),
        }),
        chip_fixed_loss: None,
    }
}

/// The game controller's message for a referee state.
fn referee_packet(state: &RefereeState, receive_ns: i64) -> proto::Referee {
    let team = |name: &str, goalkeeper: u32, score: u32| proto::referee::TeamInfo {
        name: Some(name.to_string()),
        score: Some(score),
        goalkeeper: Some(goalkeeper),
        ..Default::default()
    };
    proto::Referee {
        packet_timestamp: Some((receive_ns / 1000) as u64),
        stage: Some(state.stage),
        command: Some(state.command),
        command_counter: Some(state.command_counter),
        command_timestamp: Some((EPOCH_NS / 1000) as u64),
        yellow: Some(team(
            &state.yellow_name,
            state.yellow_goalkeeper,
            state.yellow_score,
        )),
        blue: Some(team(
            &state.blue_name,
            state.blue_goalkeeper,
            state.blue_score,
        )),
        blue_team_on_positive_half: state.positive_half.map(|t| t == Team::Blue),
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::scenes::frame;

    fn referees(packets: &[SimPacket]) -> Vec<i32> {
        packets
            .iter()
            .filter_map(|p| match p {
                SimPacket::Referee { packet, .. } => packet.command,
                SimPacket::Vision { .. } => None,
            })
            .collect()
    }

    #[test]
    fn a_referee_change_is_sent_at_once_and_the_state_repeated_at_10_hz() {
        let mut renderer = Renderer::new(&SimParams::default(), 1);
        let mut sent = Vec::new();
        for k in 0..12 {
            let mut f = frame(f64::from(k) / 60.0, (0.0, 0.0, 0.0, 0.0), Vec::new(), true);
            // STOP from frame 2 on (not a multiple of the 6 frames between repeats).
            f.referee.command = if k < 2 {
                proto::referee::Command::ForceStart as i32
            } else {
                proto::referee::Command::Stop as i32
            };
            let mut packets = Vec::new();
            renderer.render(&f, &mut packets);
            sent.push(referees(&packets));
        }
        let (start, stop) = (
            proto::referee::Command::ForceStart as i32,
            proto::referee::Command::Stop as i32,
        );
        // Frame 0 (the first, and a repeat), frame 2 (the change), frame 6 (a repeat).
        assert_eq!(sent[0], vec![start]);
        assert_eq!(sent[1], Vec::<i32>::new());
        assert_eq!(sent[2], vec![stop]);
        assert!(sent[3..6].iter().all(Vec::is_empty), "{sent:?}");
        assert_eq!(sent[6], vec![stop]);
    }
}
