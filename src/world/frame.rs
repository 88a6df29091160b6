//! One clean, time-stamped state of the game: the ball, the robots of both teams, the referee
//! state and the field geometry, in SI units (m, m/s, rad). Every later stage (events, labels,
//! statistics) reads only [`Frame`]s.

use super::geometry::BallModel;
use nalgebra::Vector2;

/// A team colour.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Team {
    Yellow,
    Blue,
}

impl Team {
    pub fn opponent(self) -> Team {
        match self {
            Team::Yellow => Team::Blue,
            Team::Blue => Team::Yellow,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Team::Yellow => "yellow",
            Team::Blue => "blue",
        }
    }
}

/// A robot: its team and number.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
pub struct RobotKey {
    pub team: Team,
    pub id: u32,
}

/// The ball's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallState {
    /// Position on the field (m).
    pub pos: Vector2<f64>,
    /// Velocity (m/s).
    pub vel: Vector2<f64>,
    /// Height above the ground (m), where the source knows it.
    pub height_m: Option<f64>,
    /// The highest point (m) of the flight (hop) the ball is in, where the source estimates
    /// one: the vision path's chip fit, which may recognise a flight seen by one camera only
    /// after the ball has passed its apex. `None` on the ground and where unknown (trackers
    /// send the height only).
    pub apex_m: Option<f64>,
    /// Whether the ball was measured at (or just before) this frame; `false` when predicted.
    pub visible: bool,
}

/// One robot's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotState {
    pub key: RobotKey,
    /// Position of the robot's centre (m).
    pub pos: Vector2<f64>,
    /// Heading (rad, counter-clockwise from +x, in (-π, π]).
    pub theta_rad: f64,
    /// Velocity (m/s).
    pub vel: Vector2<f64>,
    /// Angular velocity (rad/s).
    pub omega_radps: f64,
    /// Whether the robot was measured at (or just before) this frame; `false` when predicted.
    pub visible: bool,
}

/// The referee state at a frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RefereeState {
    /// `Referee.Stage` value.
    pub stage: i32,
    /// `Referee.Command` value.
    pub command: i32,
    pub command_counter: u32,
    /// Whether the ball is in play (NORMAL_START / FORCE_START / a free kick, in a playing stage).
    pub running: bool,
    pub yellow_name: String,
    pub blue_name: String,
    pub yellow_score: u32,
    pub blue_score: u32,
    pub yellow_goalkeeper: u32,
    pub blue_goalkeeper: u32,
    /// Which team defends the positive-x half, when the referee says so.
    pub positive_half: Option<Team>,
}

impl RefereeState {
    /// `team`'s name from the referee, or its colour (`yellow`, `blue`) when the referee
    /// gives none: the key of a per-opponent setting (`[labels.threat."TEAM"]`).
    pub fn team_name(&self, team: Team) -> String {
        let name = match team {
            Team::Yellow => &self.yellow_name,
            Team::Blue => &self.blue_name,
        };
        if name.is_empty() {
            team.name().to_owned()
        } else {
            name.clone()
        }
    }
}

/// Field geometry in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    pub field_length_m: f64,
    pub field_width_m: f64,
    pub goal_width_m: f64,
    pub goal_depth_m: f64,
    pub boundary_width_m: f64,
    pub penalty_area_depth_m: f64,
    pub penalty_area_width_m: f64,
    pub ball_radius_m: f64,
    pub max_robot_radius_m: f64,
    /// How the ball rolls: the geometry packet's straight two-phase model where the stream
    /// has one, else TIGERs' `DIV_A` constants. Events and the pass evaluation both use it.
    pub ball_model: BallModel,
}

/// One state of the game.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Receive-clock time of the frame (ns since the Unix epoch).
    pub log_time_ns: i64,
    /// Seconds since the first message of the input.
    pub t_s: f64,
    pub ball: Option<BallState>,
    /// Robots of both teams, sorted by (team, id).
    pub robots: Vec<RobotState>,
    pub referee: RefereeState,
    pub geometry: Geometry,
}

impl Frame {
    pub fn robot(&self, key: RobotKey) -> Option<&RobotState> {
        self.robots
            .binary_search_by(|r| r.key.cmp(&key))
            .ok()
            .map(|i| &self.robots[i])
    }

    pub fn team(&self, team: Team) -> impl Iterator<Item = &RobotState> {
        self.robots.iter().filter(move |r| r.key.team == team)
    }
}
