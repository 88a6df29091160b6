//! The experiments' robots on the executor: ρ runs the executor toward ρ₂ (the full SDA, or
//! one approach alone, which kicks once it is aligned), ρ₂ gets open in the bounded area, and
//! T runs the cell's opponent behaviour (*Drive to ball* or *Clear ball*).

use serde::Serialize;

use super::episode::{EpisodeSpec, Policy};
use super::scenario::{Approach, GET_OPEN_AREA, Opponent, RHO, RHO2, TAKER};
use crate::executor::behaviour::{self, Area};
use crate::executor::motion::LastCommands;
use crate::executor::{Executor, ExecutorParams, Progress, RobotCommand, Target};
use crate::labels::Skill;
use crate::world::{Frame, RobotKey};

/// What ρ's executor decided at one frame, for the recording's decisions table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RobotDecision {
    pub robot: RobotKey,
    /// The skill that produced the command.
    pub skill: Option<Skill>,
    /// The SDA's inputs: E(p_t), A and P (even when one approach is forced).
    pub evaluation: Option<f64>,
    pub aligned: Option<bool>,
    pub threat: Option<bool>,
    /// The running skill's state.
    pub progress: ProgressLabel,
}

/// A skill's state as recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ProgressLabel {
    InProgress,
    Done,
    BallLost,
    Timeout,
    Blocked,
    DribbleLimit,
    NotSeen,
}

impl ProgressLabel {
    pub fn of(progress: Progress) -> Self {
        use crate::executor::Failure;
        match progress {
            Progress::InProgress => ProgressLabel::InProgress,
            Progress::Done => ProgressLabel::Done,
            Progress::Failed(Failure::BallLost) => ProgressLabel::BallLost,
            Progress::Failed(Failure::Timeout) => ProgressLabel::Timeout,
            Progress::Failed(Failure::Blocked) => ProgressLabel::Blocked,
            Progress::Failed(Failure::DribbleLimit) => ProgressLabel::DribbleLimit,
            Progress::Failed(Failure::NotSeen) => ProgressLabel::NotSeen,
        }
    }

    fn name(self) -> &'static str {
        match self {
            ProgressLabel::InProgress => "in-progress",
            ProgressLabel::Done => "done",
            ProgressLabel::BallLost => "ball-lost",
            ProgressLabel::Timeout => "timeout",
            ProgressLabel::Blocked => "blocked",
            ProgressLabel::DribbleLimit => "dribble-limit",
            ProgressLabel::NotSeen => "not-seen",
        }
    }
}

impl RobotDecision {
    /// The decisions table's columns after the time columns.
    pub const CSV_HEADER: &'static str = "team,robot_id,skill,evaluation,aligned,threat,progress";

    /// The row's fields after the time columns, as CSV.
    pub fn csv_fields(&self) -> String {
        let opt_bool = |b: Option<bool>| b.map(|b| b.to_string()).unwrap_or_default();
        format!(
            "{},{},{},{},{},{},{}",
            self.robot.team.name(),
            self.robot.id,
            self.skill.map(Skill::code).unwrap_or(""),
            self.evaluation
                .map(|e| format!("{e:.4}"))
                .unwrap_or_default(),
            opt_bool(self.aligned),
            opt_bool(self.threat),
            self.progress.name()
        )
    }
}

/// ρ, ρ₂ and T for one episode.
#[derive(Debug)]
pub struct ExperimentPolicy {
    params: ExecutorParams,
    rho: Executor,
    opponent: Opponent,
    area: Area,
    last: LastCommands,
}

impl ExperimentPolicy {
    pub fn new(spec: &EpisodeSpec, params: &ExecutorParams) -> Self {
        let mut params = params.clone();
        // Each episode plans with its own seed, so episodes are independent draws.
        params.planner.seed = spec.seed;
        let only = match spec.approach {
            Approach::AlignNonDribbling => Some(Skill::AlignNonDribbling),
            Approach::DribblingRotate => Some(Skill::DribblingRotate),
            Approach::DribblingMove => Some(Skill::DribblingMove),
            Approach::Sda => None,
        };
        ExperimentPolicy {
            rho: Executor::new(params.clone()).with_only(only),
            params,
            opponent: spec.cell.opponent,
            area: Area {
                min: GET_OPEN_AREA.min,
                max: GET_OPEN_AREA.max,
            },
            last: LastCommands::default(),
        }
    }
}

impl Policy for ExperimentPolicy {
    type Decision = RobotDecision;

    fn act(
        &mut self,
        frame: &Frame,
        now_s: f64,
        commands: &mut Vec<RobotCommand>,
        decisions: &mut Vec<RobotDecision>,
    ) {
        let first = commands.len();
        if let Some(receiver) = frame.robot(RHO2) {
            let target = Target::Point(receiver.pos);
            let (mut command, mut status) = self.rho.tick(frame, RHO, target, now_s, &self.last);
            // A kicked ball slower than a kick (the executor's own kick-detection speed) is
            // no longer a pass: it was blocked or died, and ρ plays it again (the paper's
            // A-D rebounds off T).
            let pass_died = frame
                .ball
                .is_some_and(|b| b.vel.norm() < self.params.kick.success_speed_mps);
            if status.progress == Progress::Done && pass_died {
                self.rho.reset();
                (command, status) = self.rho.tick(frame, RHO, target, now_s, &self.last);
            }
            commands.push(command);
            decisions.push(RobotDecision {
                robot: RHO,
                skill: status.skill,
                evaluation: status.decision.map(|d| d.evaluation),
                aligned: status.decision.map(|d| d.aligned),
                threat: status.decision.map(|d| d.threat),
                progress: ProgressLabel::of(status.progress),
            });
        }
        let control = &self.params.control;
        let ramp = self.last.ramp(frame, RHO2, now_s, control);
        commands.push(behaviour::get_open(
            frame,
            RHO2,
            RHO,
            self.area,
            &self.params,
            &ramp,
        ));
        let ramp = self.last.ramp(frame, TAKER, now_s, control);
        commands.push(match self.opponent {
            Opponent::DriveToBall => behaviour::drive_to_ball(frame, TAKER, &self.params, &ramp),
            Opponent::ClearBall => behaviour::clear_ball(frame, TAKER, &self.params, &ramp),
        });
        self.last.record(frame, &commands[first..], now_s);
    }
}
