//! What a tick reports besides the command: the SDA's inputs and choice, and whether the
//! running skill is in progress, done or failed (and why).

use crate::labels::Skill;

/// Why a skill gave up.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Failure {
    /// The ball left the dribbler and was not regained, or moved off without being kicked.
    BallLost,
    /// The skill ran longer than its parameter allows.
    Timeout,
    /// The robot was asked to move but did not (pushing against a robot or a wall).
    Blocked,
    /// D-M carried the ball as far as the rules allow (the 1 m excessive-dribbling limit).
    DribbleLimit,
    /// The frame has no ball, or not the robot.
    NotSeen,
}

impl Failure {
    /// A few words for people: summaries and warnings.
    pub fn describe(self) -> &'static str {
        match self {
            Failure::BallLost => "ball lost",
            Failure::Timeout => "timeout",
            Failure::Blocked => "blocked",
            Failure::DribbleLimit => "dribbling limit",
            Failure::NotSeen => "not seen",
        }
    }
}

/// The state of the running skill after a tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Progress {
    InProgress,
    /// K, A-D, D-R: the ball was kicked toward the target; D-M: the robot reached p_t.
    Done,
    Failed(Failure),
}

/// The SDA's inputs and its choice at one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision {
    /// E(p_t) ∈ [0, 1].
    pub evaluation: f64,
    /// Alignment A (eq. 1).
    pub aligned: bool,
    /// Possession threat P (eq. 2).
    pub threat: bool,
    pub skill: Skill,
}

/// What [`super::Executor::tick`] reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Status {
    /// The SDA's decision; `None` when the frame lacks the ball or the robot.
    pub decision: Option<Decision>,
    /// The maneuver that produced the command: the running skill's, except that A-D driving
    /// straight in from behind the ball is K ([`crate::executor::skills::Running::executed`]);
    /// after a kick, the maneuver that kicked.
    pub skill: Option<Skill>,
    pub progress: Progress,
}
