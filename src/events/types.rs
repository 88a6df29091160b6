//! The events the detectors report: touches, kicks with the path the ball took, and
//! per-robot possession segments.

use nalgebra::Vector2;
use serde::Serialize;

use crate::world::RobotKey;

/// A robot starting to touch the ball.
#[derive(Clone, Debug, PartialEq)]
pub struct Touch {
    pub t_s: f64,
    pub log_time_ns: i64,
    pub robot: RobotKey,
    pub ball_pos: Vector2<f64>,
}

/// What a kick was aimed at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum KickTarget {
    /// Toward a teammate (the intended receiver).
    Pass,
    /// Toward the goal the kicker's team attacks.
    Shot,
    /// Neither.
    Clear,
}

impl KickTarget {
    pub const ALL: [KickTarget; 3] = [KickTarget::Pass, KickTarget::Shot, KickTarget::Clear];

    pub fn name(self) -> &'static str {
        match self {
            KickTarget::Pass => "pass",
            KickTarget::Shot => "shot",
            KickTarget::Clear => "clear",
        }
    }
}

/// How the ball's path after a kick ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum KickOutcome {
    /// A teammate of the kicker controlled it first (received it).
    Completed,
    /// An opponent controlled it first (for shots see `Blocked`/`Saved`).
    Intercepted,
    /// It left the field (not into the attacked goal).
    Out,
    /// It came to rest untouched, came back to the kicker, or the game was stopped.
    Stopped,
    /// It entered the goal the kicker's team attacks.
    Goal,
    /// A shot the opponents' goalkeeper touched first.
    Saved,
    /// A shot an opponent field player touched first.
    Blocked,
    /// A shot that left the field outside the goal.
    Missed,
    /// Someone touched the ball on the way without controlling it, and then nobody did
    /// (it left the field or came to rest).
    Deflected,
    /// A recording gap (no state for longer than the world model coasts) cut the path: what
    /// became of the ball is unknown.
    Gap,
}

impl KickOutcome {
    pub fn name(self) -> &'static str {
        match self {
            KickOutcome::Completed => "completed",
            KickOutcome::Intercepted => "intercepted",
            KickOutcome::Out => "out",
            KickOutcome::Stopped => "stopped",
            KickOutcome::Goal => "goal",
            KickOutcome::Saved => "saved",
            KickOutcome::Blocked => "blocked",
            KickOutcome::Missed => "missed",
            KickOutcome::Deflected => "deflected",
            KickOutcome::Gap => "gap",
        }
    }
}

/// A kick and what became of the ball.
#[derive(Clone, Debug, PartialEq)]
pub struct Kick {
    /// Index of the kick in the input (0, 1, …).
    pub index: usize,
    /// Kick time, back-extrapolated to when the ball left the kicker.
    pub t_s: f64,
    pub log_time_ns: i64,
    pub kicker: RobotKey,
    /// Ball position when the speed rise was seen.
    pub pos: Vector2<f64>,
    /// Initial ball speed (m/s).
    pub speed_mps: f64,
    pub direction_rad: f64,
    pub target: KickTarget,
    /// The teammate the pass was aimed at (passes only).
    pub intended_receiver: Option<RobotKey>,
    pub outcome: KickOutcome,
    /// The robot that controlled the ball after the kick; when nobody did, the first that
    /// touched it.
    pub receiver: Option<RobotKey>,
    /// When the path ended (touch, leaving the field, rest, stoppage).
    pub t_end_s: f64,
    /// Where the ball was then.
    pub end_pos: Vector2<f64>,
    /// Whether the kick was a chip (the ball rose above [`super::EventConfig::chip_height_m`]:
    /// its height, or its flight's fitted apex, while the path was open), when the source
    /// knows the ball's height; `None` when it does not.
    pub chipped: Option<bool>,
}

impl Kick {
    /// Straight-line distance from the kick to the end of the path (m).
    pub fn length_m(&self) -> f64 {
        (self.end_pos - self.pos).norm()
    }
}

/// How a possession began.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PossessionStart {
    /// At a restart command (kickoff, free kick, force start): the possession runs from the
    /// command.
    Restart,
    /// Received a teammate's kick.
    Received,
    /// Took an opponent's kick.
    Intercepted,
    /// Took the ball from an opponent who held it.
    Stolen,
    /// Picked up a loose ball.
    Collected,
}

/// How a possession ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PossessionEnd {
    Kick,
    /// An opponent took the ball.
    Stolen,
    /// A teammate took it, or the ball got away from the robot.
    Lost,
    /// The ball left the field.
    Out,
    /// The game was stopped, or the referee gave a new command.
    Stopped,
    /// A recording gap cut it: what became of the ball is unknown.
    Gap,
}

impl PossessionEnd {
    pub fn name(self) -> &'static str {
        match self {
            PossessionEnd::Kick => "kick",
            PossessionEnd::Stolen => "stolen",
            PossessionEnd::Lost => "lost",
            PossessionEnd::Out => "out",
            PossessionEnd::Stopped => "stopped",
            PossessionEnd::Gap => "gap",
        }
    }
}

/// One robot's possession of the ball.
#[derive(Clone, Debug, PartialEq)]
pub struct Possession {
    pub robot: RobotKey,
    pub t_start_s: f64,
    pub t_end_s: f64,
    pub log_time_start_ns: i64,
    pub log_time_end_ns: i64,
    pub start: PossessionStart,
    pub end: PossessionEnd,
    pub start_pos: Vector2<f64>,
    pub end_pos: Vector2<f64>,
    /// The kick that ended it (index into the kicks).
    pub kick: Option<usize>,
    /// Who took the ball (for `stolen` and `lost`).
    pub taken_by: Option<RobotKey>,
}

/// An event, in the order the detector settles them.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    Touch(Touch),
    /// Reported once the ball's path after the kick has ended.
    Kick(Kick),
    Possession(Possession),
}
