//! [`ExecutorParams`]: every constant of the executor's skills, planner and behaviours, one
//! documented struct per concern, each field with its value, unit and source. The thresholds
//! the SDA shares with the labeller (δ, ε_a, ε_d, M_enter, M_exit, the E(p_t) model) are the
//! labeller's own [`LabelConfig`], so that what the executor decides and what the labeller
//! says about it agree by construction.

use serde::{Deserialize, Serialize};

use super::motion::Limits;
use super::robot::RobotSpec;
use crate::labels::LabelConfig;
use crate::world::Geometry;

/// Standard gravity (m/s²), for eq. 5.
pub const GRAVITY_MPS2: f64 = 9.81;

/// Everything the executor needs besides the world.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExecutorParams {
    /// P, A, E(p_t) and the SDA's δ: shared with the labeller.
    pub labels: LabelConfig,
    pub robot: RobotSpec,
    pub control: ControlParams,
    pub dribble: DribbleParams,
    pub kick: KickParams,
    pub align: AlignParams,
    pub rotate: RotateParams,
    pub dribble_move: DribbleMoveParams,
    pub planner: PlannerParams,
    pub team: TeamParams,
}

/// The control loop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlParams {
    /// The control period (s) assumed when there is no previous tick to measure it from, and
    /// by the stateless behaviours. Default 1/60: the vision rate of the paper's era
    /// (`executor-practice.md` item 17; TIGERs runs at 100 Hz).
    pub period_s: f64,
    /// The longest gap (s) between ticks still treated as one control period; longer gaps
    /// (a pause, a lost frame burst) are clamped so one tick never allows a huge velocity
    /// change. A command older than this is no longer in force, and the next acceleration
    /// ramp starts from the measured velocity ([`super::motion::LastCommands`]). Default 0.1:
    /// ER-Force's simulator stops a robot after 0.1 s without commands.
    pub max_period_s: f64,
    /// A skill fails as blocked after this long (s) stuck: D-M with no path to p_t, or any
    /// skill with an opponent on the ball as well (a stalemate). Default 1.0: the paper's
    /// stalemate rule (§4.2: the taker holding the ball within a robot and a ball radius for
    /// 1 s is a steal).
    pub blocked_s: f64,
}

impl Default for ControlParams {
    fn default() -> Self {
        ControlParams {
            period_s: 1.0 / 60.0,
            max_period_s: 0.1,
            blocked_s: 1.0,
        }
    }
}

/// Limits while the ball is on the dribbler, shared by D-R and D-M.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DribbleParams {
    /// Speed (m/s) with the ball. Default 1.2 (TIGERs `DragBallSkill` and the first 0.25 s of
    /// `DribbleKickSkill`; RoboTeam 1.2 m/s on real robots).
    pub speed_mps: f64,
    /// Acceleration (m/s²) with the ball. Default 1.0 (TIGERs `MoveWithBallSkill`,
    /// `DragBallSkill`).
    pub accel_mps2: f64,
    /// Angular speed (rad/s) with the ball. Default 5 (TIGERs `ProtectiveGetBallSkill` with
    /// contact).
    pub angular_radps: f64,
    /// Angular acceleration (rad/s²) with the ball. Default 5 (TIGERs `ProtectiveGetBallSkill`
    /// and `DribbleKickSkill` while the ball's binding is weak).
    pub angular_accel_radps2: f64,
    /// The farthest (m) the ball is carried from where the robot took it. Default 0.9: the
    /// rules' excessive-dribbling foul is at 1 m; Thunderbots stops at 0.9 m.
    pub max_distance_m: f64,
    /// The ball counts as lost only after this long (s) off the dribbler. Default 0.1 (TIGERs:
    /// skills fail after 0.1 s without contact).
    pub loss_debounce_s: f64,
    /// Vision gains the ball only when its centre is within this (m) beyond its resting
    /// place on the dribbler (it keeps it while Algorithm 2's wider checks hold). Default 0.02
    /// (TIGERs `BallContactCalculator`: gain within r_b + 20 mm of the kicker).
    pub gain_margin_m: f64,
    /// The robot has taken the ball after this long (s) of contact. Default 0.15 (TIGERs
    /// `ProtectiveGetBallSkill`: success after 0.15 s of contact).
    pub grab_s: f64,
}

impl Default for DribbleParams {
    fn default() -> Self {
        DribbleParams {
            speed_mps: 1.2,
            accel_mps2: 1.0,
            angular_radps: 5.0,
            angular_accel_radps2: 5.0,
            max_distance_m: 0.9,
            loss_debounce_s: 0.1,
            gain_margin_m: 0.02,
            grab_s: 0.15,
        }
    }
}

impl DribbleParams {
    pub fn limits(&self) -> Limits {
        Limits {
            speed_mps: self.speed_mps,
            accel_mps2: self.accel_mps2,
            angular_radps: self.angular_radps,
            angular_accel_radps2: self.angular_accel_radps2,
        }
    }
}

/// K: kick when aligned (eq. 1), compensating the robot's own velocity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KickParams {
    /// Kick speed (m/s) of a shot. Default 6.0: the rules' 6.5 m/s limit less a margin for
    /// the kicker's spread (TIGERs caps at 6.2). Passes use [`LabelConfig::pass_speed_mps`],
    /// the speed E(p_t) times them with.
    pub shot_speed_mps: f64,
    /// The kicker is never asked for more (m/s). Default 6.2 (TIGERs `RuleConstraints`
    /// internal limit under the rules' 6.5).
    pub max_speed_mps: f64,
    /// The kicker is armed once the heading is this close (rad) to the compensated kick
    /// direction. Default 0.1 (TIGERs `ABallHandlingSkill` roughAngleTolerance).
    pub aim_tolerance_rad: f64,
    /// Speed (m/s) at which the robot drives into the ball to kick. Default 1.0 (RoboJackets
    /// `LineKickPathPlanner`).
    pub approach_speed_mps: f64,
    /// The kick succeeded once the ball is this fast (m/s) ... Default 1.2 (TIGERs
    /// `TouchKickSkill`).
    pub success_speed_mps: f64,
    /// ... within this angle (rad) of the target. Default π/4 (TIGERs `TouchKickSkill`: 45°).
    pub success_cone_rad: f64,
    /// A fast ball counts as this robot's kick only within this long (s) after its kicker was
    /// last armed. Default 0.2 (TIGERs judges contact over the last 0.2 s; at 60 Hz vision a
    /// kicked ball is seen moving within 2–3 frames).
    pub detect_window_s: f64,
    /// The kick failed (ball lost) once the ball is this far (m) from where the skill found it
    /// without having been kicked to the target. Default 0.5 (TIGERs `TouchKickSkill`).
    pub ball_moved_m: f64,
    /// The kick failed (timeout) after this long (s). Default 5: the rules give a free kick
    /// 5 s in Division A; a kick taking longer in open play has been outplayed.
    pub timeout_s: f64,
    /// When set, a pass is kicked at the speed that brings the ball to p_t at this speed
    /// (m/s; the slowest of at least this and at most [`LabelConfig::pass_speed_mps`]), as
    /// TIGERs' `PassFactory` sizes passes for the receiver. Default none: every pass at
    /// `pass_speed_mps` (the paper's experiments). Free play sets the events'
    /// `receiver_max_ball_speed_mps` (2.5), so a pass is one the receiver can take and the
    /// events' pass rule can recognise (`docs/validation.md`).
    pub pass_arrival_speed_mps: Option<f64>,
}

impl Default for KickParams {
    fn default() -> Self {
        KickParams {
            shot_speed_mps: 6.0,
            max_speed_mps: 6.2,
            aim_tolerance_rad: 0.1,
            approach_speed_mps: 1.0,
            success_speed_mps: 1.2,
            pass_arrival_speed_mps: None,
            success_cone_rad: std::f64::consts::FRAC_PI_4,
            detect_window_s: 0.2,
            ball_moved_m: 0.5,
            timeout_s: 5.0,
        }
    }
}

/// A-D: circle the ball without touching it to the point behind it, then kick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AlignParams {
    /// Clearance (m) kept between the robot's hull and the ball while circling, beyond
    /// touching. Default 0.02 (TIGERs nearBallTolerance 20 mm).
    pub clearance_m: f64,
    /// Extra clearance (m) when the robot is on the far side of the ball, scaled by the angle
    /// still to go over π. Default 0.07 (TIGERs `AroundBallCalc`: 70 mm · Δ/π).
    pub far_side_margin_m: f64,
    /// The circling waypoint leads the robot's bearing around the ball by at most this (rad).
    /// Default 0.7 (TIGERs `AroundBallCalc` rotates the ball→robot vector by ≤ 0.7 rad).
    pub orbit_step_rad: f64,
    /// The robot is behind the ball when its bearing around it is this close (rad) to the
    /// wanted one. Default 0.1 (the kick's aim tolerance).
    pub behind_tolerance_rad: f64,
    /// Gap (m) between the dribbler and the ball at the point behind it. Default 0.02: with
    /// the 0.0965 m hold distance the robot's centre is 0.1165 m from the ball, inside the
    /// 0.14 m ε_d of alignment, so A holds and the SDA hands over to K.
    pub standoff_gap_m: f64,
    /// A-D failed (timeout) after this long (s). Default 5 (as K).
    pub timeout_s: f64,
}

impl Default for AlignParams {
    fn default() -> Self {
        AlignParams {
            clearance_m: 0.02,
            far_side_margin_m: 0.07,
            orbit_step_rad: 0.7,
            behind_tolerance_rad: 0.1,
            standoff_gap_m: 0.02,
            timeout_s: 5.0,
        }
    }
}

/// D-R: take the ball, then turn with it on a circle with the inward heading offset of eq. 5.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RotateParams {
    /// Radius R (m) of the circle the robot drives while turning with the ball. Default 0.2
    /// (TIGERs' on-robot `CIRCLE_BALL` skill).
    pub radius_m: f64,
    /// Carpet friction μ of eq. 5. Default 0.5: TIGERs' `CIRCLE_BALL` friction factor 0.02
    /// corresponds to μ ≈ 0.52; the paper tuned μ on its robots and gives no value.
    pub mu: f64,
    /// The offset φ is capped at this (rad). Default π/3 (60°, `executor-practice.md` item 5):
    /// beyond it the robot pushes the ball sideways more than forwards.
    pub max_offset_rad: f64,
    /// D-R failed (timeout) after this long (s). Default 5 (as K).
    pub timeout_s: f64,
}

impl Default for RotateParams {
    fn default() -> Self {
        RotateParams {
            radius_m: 0.2,
            mu: 0.5,
            max_offset_rad: std::f64::consts::FRAC_PI_3,
            timeout_s: 5.0,
        }
    }
}

/// D-M: Algorithm 2.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DribbleMoveParams {
    /// α (rad): beyond this angle between the heading and the next waypoint the robot stops
    /// and rotates in place with the ball. Default 40° (paper §3.4).
    pub alpha_rad: f64,
    /// γ (1/s): while driving, the heading turns toward the next waypoint at γ times the
    /// angle still to go. The paper "empirically tuned" γ per step and gives no value; a rate
    /// keeps it independent of the tick rate. Default 3: the largest error driven with
    /// (α = 0.70 rad) turns at 2.1 rad/s, within the 5 rad/s dribbling limit, and the error
    /// decays with a 1/3 s time constant, about one robot length at the dribbling speed.
    pub gamma_per_s: f64,
    /// D_min (m): a waypoint closer than this gives no direction to drive in; the robot
    /// rotates in place instead. Default 0.05 (TIGERs `MoveWithBallSkill` arrives within
    /// 50 mm).
    pub d_min_m: f64,
    /// D-M is done within this distance (m) of p_t. Default 0.1 (Thunderbots `DribbleFSM`:
    /// done with the ball within 0.1 m of its destination).
    pub done_tolerance_m: f64,
    /// Turning threat: an opponent this close (m) to the ball ... Default 0.3 (TIGERs
    /// `BallHandlingSkillMovementCalc`).
    pub threat_radius_m: f64,
    /// ... when the turn still to go exceeds this (rad) and the opponent lies between the
    /// heading and the way the robot would turn. Default 30° (TIGERs, as above).
    pub threat_min_turn_rad: f64,
    /// D-M failed (ball lost) when the ball is not back on the dribbler this long (s) after
    /// losing it. Default 1.1 (TIGERs resets its ball handling after 1.1 s without contact).
    pub regain_timeout_s: f64,
    /// D-M failed (timeout) after this long (s). Default 10: twice the kicks', as driving the
    /// ball 1 m at 1.2 m/s with turns in place takes a few seconds.
    pub timeout_s: f64,
}

impl Default for DribbleMoveParams {
    fn default() -> Self {
        DribbleMoveParams {
            alpha_rad: 40f64.to_radians(),
            gamma_per_s: 3.0,
            d_min_m: 0.05,
            done_tolerance_m: 0.1,
            threat_radius_m: 0.3,
            threat_min_turn_rad: 30f64.to_radians(),
            regain_timeout_s: 1.1,
            timeout_s: 10.0,
        }
    }
}

/// The ERRT path planner (`planner.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerParams {
    /// Tree nodes per plan at most. Default 400 (CMDragons'02 ERRT MAX_NODES; rocos 400).
    pub max_nodes: usize,
    /// Waypoint cache size. Default 100 (CMDragons'02 MAX_WAYPTS).
    pub cache_size: usize,
    /// Extension step (m). Default 0.15 (RoboJackets RRT step; CMDragons used the robot size,
    /// 0.09–0.18 m).
    pub step_m: f64,
    /// Probability of extending toward the goal. Default 0.1 (ER-Force p_dest; open ERRTs use
    /// 0.05–0.3).
    pub goal_bias: f64,
    /// Probability of extending toward a cached waypoint. Default 0.6 (open ERRTs: 0.4–0.65).
    pub waypoint_bias: f64,
    /// Clearance (m) added to the sum of the two robots' radii around every obstacle. Default
    /// 0.02 (the rules' robot radius is a maximum; 2 cm covers vision noise of a few mm).
    pub clearance_m: f64,
    /// A kept path is given up once the goal has moved more than this (m) from its end.
    /// Default 0.025 (RoboJackets `planning_params.cpp`: replan when the target moved
    /// > 0.025 m).
    pub replan_goal_moved_m: f64,
    /// ... or once the robot is more than this (m) off it. Default 0.1 (RoboJackets: replan
    /// when the robot is > 0.1 m off the path).
    pub replan_off_path_m: f64,
    /// Seed of the planner's random numbers.
    pub seed: u64,
}

impl Default for PlannerParams {
    fn default() -> Self {
        PlannerParams {
            max_nodes: 400,
            cache_size: 100,
            step_m: 0.15,
            goal_bias: 0.1,
            waypoint_bias: 0.6,
            clearance_m: 0.02,
            replan_goal_moved_m: 0.025,
            replan_off_path_m: 0.1,
            seed: 0x5eed_5eed,
        }
    }
}

/// The team layer: the receiver getting open.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TeamParams {
    /// Get open: candidate points per axis of the bounded area (a grid, so the choice is
    /// deterministic). Default 9: 81 evaluations of E, about 0.1 m apart in a 1 m area.
    pub open_samples_per_axis: usize,
    /// Get open: a candidate must beat the receiver's current spot by this much E to move.
    /// Default 0.05, so two nearly equal spots do not make the receiver dither.
    pub open_hysteresis: f64,
    /// Receive: a free ball rolling toward the receiver faster than this (m/s) is a pass to
    /// meet on its line. Default 0.7 (TIGERs' own-team pass tracker ignores kicks below
    /// 0.7 m/s, `OngoingPassCalc`).
    pub receive_min_speed_mps: f64,
    /// Receive: the ball is free when no other robot's centre is within robot radius + ball
    /// radius + this (m) of it. Default 0.03 (the keep margin of a hold, ER-Force `ballowner`
    /// hysteresis: a ball that close is still on a dribbler).
    pub receive_free_margin_m: f64,
    /// Get open: a spot nearer the ball than this (m) is no open spot. Default 0.4: the
    /// nearest an open area (centred 1.0 m from the ball, 0.6 m half-size) comes to the ball
    /// when the field's edge does not push it back; a spot beside the passer offers no pass
    /// and crowds the ball its teammate plays.
    pub open_min_ball_distance_m: f64,
}

impl TeamParams {
    /// Robot radius + ball radius + [`Self::receive_free_margin_m`] (m): a robot whose centre
    /// is this near the ball holds or touches it (the ball is not free, and a robot that does
    /// not play the ball keeps out of it).
    pub fn ball_reach_m(&self, geometry: &Geometry) -> f64 {
        geometry.max_robot_radius_m + geometry.ball_radius_m + self.receive_free_margin_m
    }
}

impl Default for TeamParams {
    fn default() -> Self {
        TeamParams {
            open_samples_per_axis: 9,
            open_hysteresis: 0.05,
            receive_min_speed_mps: 0.7,
            receive_free_margin_m: 0.03,
            open_min_ball_distance_m: 0.4,
        }
    }
}
