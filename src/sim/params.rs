//! Every physical constant of the embedded simulator in one documented struct, with its value,
//! unit and source. Sources are the league rules, the open simulators' measured or advertised
//! values and the robot-spec table of the league's simulation set-up, as collected in
//! `shared/simulators.md` §4; none comes from the paper's results.

use serde::{Deserialize, Serialize};

use crate::executor::RobotSpec;
use crate::world::BallModel;
use crate::world::geometry::BALL_RADIUS_M;

/// Robot body, drive and ball-handling constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotParams {
    /// Robot radius (m). Default: the executor's [`RobotSpec`] (0.09, the rules' maximum).
    pub radius_m: f64,
    /// Centre to the flat front / dribbler bar (m). Default: the executor's [`RobotSpec`]
    /// (0.075, Sumatra; the league's measured range 0.065–0.078), so "ball on the dribbler"
    /// means the same to both.
    pub center_to_dribbler_m: f64,
    /// Width of the dribbler bar (m) the ball can sit on. Default: the executor's
    /// [`RobotSpec`] (0.07, inside the ER-Force spec range 0.05–0.088).
    pub dribbler_width_m: f64,
    /// Mass (kg). 2.3: RoboTeam's measured spec (league table 1.5–2.7; grSim 2.8, rSim 2.2).
    pub mass_kg: f64,
    /// Largest speed-up acceleration (m/s²). 4.7: TIGERs-measured spec, used for most teams
    /// in the league's `robot-specs.yaml`.
    pub accel_mps2: f64,
    /// Largest braking deceleration (m/s²). 5.9: same spec table.
    pub brake_mps2: f64,
    /// Largest speed (m/s). 3.7: same spec table.
    pub max_speed_mps: f64,
    /// Largest angular speed (rad/s). 26.2: same spec table.
    pub max_omega_radps: f64,
    /// Largest angular acceleration (rad/s²). 50.8: same spec table.
    pub max_alpha_radps2: f64,
    /// Actuation noise: relative standard deviation of the achieved velocity set-point per
    /// command. 0.02: wheel-speed control error of brushless drives (a few %), the order
    /// ER-Force's `Realistic` preset uses.
    pub velocity_noise_rel: f64,
    /// Actuation noise: absolute standard deviation (m/s, rad/s) added per command. 0.02.
    pub velocity_noise_abs: f64,
    /// Pull of the dribbler roller on the ball toward the robot (N), the grip's preload.
    /// 0.25, from two field facts: TIGERs cap the robot's turn rate with the ball at 5–10
    /// rad/s (`executor-practice.md` §1.1), and the roller alone must supply the ball's
    /// centripetal m·ω²·r in an in-place turn: 0.25 N loses the ball at 7.5 rad/s. With
    /// μ_bar 0.8 the bar then holds 4.3 m/s² across it, the order of the 3 m/s² TIGERs allow
    /// once the ball is held (`DribbleKickSkill`).
    pub dribbler_pull_n: f64,
    /// Friction coefficient between bar and ball across the bar. 0.8: rubber on a golf ball;
    /// grSim's kicker box friction 0.8, ER-Force's bar friction 1.5 is its upper end.
    pub dribbler_friction: f64,
    /// Dribbler speed (rpm) at and above which the dribbler grips fully. 1432: ER-Force's
    /// 150 rad/s roller motor at `dribbler_speed` 1432 rpm.
    pub dribbler_full_rpm: f64,
    /// Kicker recharge time after a kick (s). 0.1: ER-Force's charged-kicker condition.
    pub kicker_recharge_s: f64,
    /// Relative standard deviation of the kick speed. 0.02: kick-speed spread of solenoid
    /// kickers after calibration (a few %).
    pub kick_speed_noise_rel: f64,
    /// Standard deviation of the kick direction (rad). 0.01 (0.6°).
    pub kick_direction_noise_rad: f64,
    /// Restitution of the robot hull. 0.5: `simulators.md` §5 (0.5–0.6 against the hull).
    /// Coefficients multiply: ball–hull 0.5, hull–hull 0.25. The ball's friction is 1, so it
    /// takes the other's: ball–plate μ_bar (`dribbler_friction`), ball–hull and ball–wall 0.3.
    pub hull_restitution: f64,
    /// Restitution of the front plate. 0.15: `simulators.md` §5 (0.1–0.2 against the front).
    pub front_restitution: f64,
    /// Friction between robots (hull on hull). 0.3: `simulators.md` §5 (0.2–0.3).
    pub hull_friction: f64,
}

impl Default for RobotParams {
    fn default() -> Self {
        let spec = RobotSpec::default();
        RobotParams {
            radius_m: spec.radius_m,
            center_to_dribbler_m: spec.center_to_dribbler_m,
            dribbler_width_m: spec.dribbler_width_m,
            mass_kg: 2.3,
            accel_mps2: 4.7,
            brake_mps2: 5.9,
            max_speed_mps: 3.7,
            max_omega_radps: 26.2,
            max_alpha_radps2: 50.8,
            velocity_noise_rel: 0.02,
            velocity_noise_abs: 0.02,
            dribbler_pull_n: 0.25,
            dribbler_friction: 0.8,
            dribbler_full_rpm: 1432.0,
            kicker_recharge_s: 0.1,
            kick_speed_noise_rel: 0.02,
            kick_direction_noise_rad: 0.01,
            hull_restitution: 0.5,
            front_restitution: 0.15,
            hull_friction: 0.3,
        }
    }
}

impl RobotParams {
    /// Moment of inertia (kg·m²) of a uniform disc of the robot's mass and radius.
    pub fn inertia_kgm2(&self) -> f64 {
        0.5 * self.mass_kg * self.radius_m * self.radius_m
    }

    /// The same robot with its drive's linear caps (top speed, speed-up and braking
    /// acceleration) multiplied by `scale`: a faster or slower drive on the same body.
    pub fn with_speed_scale(&self, scale: f64) -> RobotParams {
        RobotParams {
            max_speed_mps: self.max_speed_mps * scale,
            accel_mps2: self.accel_mps2 * scale,
            brake_mps2: self.brake_mps2 * scale,
            ..self.clone()
        }
    }

    /// Local x of the ball's centre when it rests on the dribbler bar.
    pub fn ball_rest_x_m(&self, ball_radius_m: f64) -> f64 {
        self.center_to_dribbler_m + ball_radius_m
    }
}

/// Ball constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BallParams {
    /// Radius (m). 0.0215: the rules (43 mm diameter).
    pub radius_m: f64,
    /// Mass (kg). 0.046: the rules (a golf ball, 45.93 g); ER-Force uses the same.
    pub mass_kg: f64,
    /// Below this speed (m/s) the ball stops. 0.01: ER-Force's snap-to-rest threshold.
    pub rest_speed_mps: f64,
    /// Restitution against field walls and goal walls. 0.5: `simulators.md` §5.
    pub wall_restitution: f64,
    /// The straight two-phase model: slide 3.9 m/s², roll 0.35 m/s², switch 0.69 (ER-Force's
    /// advertised and measured model, `simulators.md` §1.2). Published in the geometry packet,
    /// so the world model's ball filter and the simulator agree.
    pub model: BallModel,
}

impl Default for BallParams {
    fn default() -> Self {
        BallParams {
            radius_m: BALL_RADIUS_M,
            mass_kg: 0.046,
            model: BallModel {
                acc_slide_mps2: 3.9,
                acc_roll_mps2: 0.35,
                k_switch: 0.69,
            },
            rest_speed_mps: 0.01,
            wall_restitution: 0.5,
        }
    }
}

/// Vision rendering constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VisionParams {
    /// Camera frame rate (Hz). 60: ssl-vision and grSim.
    pub rate_hz: f64,
    /// Position noise (m, standard deviation per axis). 0.001: ER-Force `RC2021` realism.
    pub position_noise_m: f64,
    /// Orientation noise (rad, standard deviation). 0.01: ER-Force `RC2021` realism.
    pub orientation_noise_rad: f64,
    /// Capture-to-send processing time (s). 0.005: ER-Force (5–10 ms processing).
    pub processing_s: f64,
    /// Overlap of the two cameras' views across the halfway line (m). 0.2: grSim's quadrant
    /// overlap.
    pub camera_overlap_m: f64,
    /// A geometry packet is sent every this many frames per camera. 120: grSim.
    pub geometry_every_frames: u32,
}

impl Default for VisionParams {
    fn default() -> Self {
        VisionParams {
            rate_hz: 60.0,
            position_noise_m: 0.001,
            orientation_noise_rad: 0.01,
            processing_s: 0.005,
            camera_overlap_m: 0.2,
            geometry_every_frames: 120,
        }
    }
}

/// All simulator constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimParams {
    /// Physics steps per vision frame. 4: a 1/240 s step, close to ER-Force's 1/200 s Bullet
    /// sub-step and commensurate with 60 Hz vision and control.
    pub substeps: u32,
    pub robot: RobotParams,
    pub ball: BallParams,
    pub vision: VisionParams,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            substeps: 4,
            robot: RobotParams::default(),
            ball: BallParams::default(),
            vision: VisionParams::default(),
        }
    }
}

impl SimParams {
    /// The control and vision period (s).
    pub fn frame_s(&self) -> f64 {
        1.0 / self.vision.rate_hz
    }

    /// The physics step (s).
    pub fn step_s(&self) -> f64 {
        self.frame_s() / f64::from(self.substeps.max(1))
    }
}

/// Standard gravity (m/s²), for friction forces.
pub const GRAVITY_MPS2: f64 = 9.81;
/// The rules' largest ball speed a kick may give (m/s, `ssl-rules` `offenses.adoc`).
pub const MAX_KICK_SPEED_MPS: f64 = 6.5;
