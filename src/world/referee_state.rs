//! The referee state at each frame: stage, command, counter, team names, scores, goalkeepers,
//! sides, and whether the ball is in play, tracked from `Referee` messages (type 3).

use super::frame::{RefereeState, Team};
use crate::proto::{self, referee::Command, referee::Stage};

/// Whether the ball is in play: the last command was NORMAL_START, FORCE_START or a free kick
/// (direct, or the deprecated indirect), and the stage is one in which the game is played
/// (a half, extra time or the penalty shoot-out). STOP, HALT, PREPARE_*, TIMEOUT_* and
/// BALL_PLACEMENT_* end it. This follows the game controller's command semantics
/// (`ssl-game-controller:proto/state/ssl_gc_referee_message.proto`).
pub fn is_running(stage: i32, command: i32) -> bool {
    let playing_stage = matches!(
        Stage::try_from(stage),
        Ok(Stage::NormalFirstHalf
            | Stage::NormalSecondHalf
            | Stage::ExtraFirstHalf
            | Stage::ExtraSecondHalf
            | Stage::PenaltyShootout)
    );
    let running_command = matches!(
        Command::try_from(command),
        Ok(Command::NormalStart
            | Command::ForceStart
            | Command::DirectFreeYellow
            | Command::DirectFreeBlue
            | Command::IndirectFreeYellow
            | Command::IndirectFreeBlue)
    );
    playing_stage && running_command
}

/// Tracks the referee state message by message.
#[derive(Clone, Debug, Default)]
pub struct RefereeTracker {
    state: RefereeState,
}

impl RefereeTracker {
    /// Takes one referee message. Fields a message leaves out keep their previous value.
    pub fn push(&mut self, referee: &proto::Referee) {
        let state = &mut self.state;
        if let Some(stage) = referee.stage {
            state.stage = stage;
        }
        if let Some(command) = referee.command {
            state.command = command;
        }
        if let Some(counter) = referee.command_counter {
            state.command_counter = counter;
        }
        for (info, name, score, goalkeeper) in [
            (
                referee.yellow.as_ref(),
                &mut state.yellow_name,
                &mut state.yellow_score,
                &mut state.yellow_goalkeeper,
            ),
            (
                referee.blue.as_ref(),
                &mut state.blue_name,
                &mut state.blue_score,
                &mut state.blue_goalkeeper,
            ),
        ] {
            let Some(info) = info else { continue };
            if let Some(n) = &info.name {
                n.clone_into(name);
            }
            if let Some(s) = info.score {
                *score = s;
            }
            if let Some(g) = info.goalkeeper {
                *goalkeeper = g;
            }
        }
        if let Some(blue_positive) = referee.blue_team_on_positive_half {
            state.positive_half = Some(if blue_positive {
                Team::Blue
            } else {
                Team::Yellow
            });
        }
        state.running = is_running(state.stage, state.command);
    }

    pub fn state(&self) -> &RefereeState {
        &self.state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(stage: Stage, command: Command) -> proto::Referee {
        proto::Referee {
            stage: Some(stage as i32),
            command: Some(command as i32),
            command_counter: Some(3),
            blue_team_on_positive_half: Some(true),
            yellow: Some(proto::referee::TeamInfo {
                name: Some("ER-Force".into()),
                score: Some(1),
                goalkeeper: Some(3),
                ..Default::default()
            }),
            ..Default::default()
        }
    }

    #[test]
    fn running_only_in_play() {
        let mut tracker = RefereeTracker::default();
        tracker.push(&message(
            Stage::NormalFirstHalfPre,
            Command::PrepareKickoffBlue,
        ));
        assert!(!tracker.state().running);
        tracker.push(&message(Stage::NormalFirstHalf, Command::NormalStart));
        assert!(tracker.state().running);
        assert_eq!(tracker.state().yellow_name, "ER-Force");
        assert_eq!(tracker.state().yellow_score, 1);
        assert_eq!(tracker.state().yellow_goalkeeper, 3);
        assert_eq!(tracker.state().positive_half, Some(Team::Blue));
        tracker.push(&message(Stage::NormalFirstHalf, Command::Stop));
        assert!(!tracker.state().running);
        tracker.push(&message(Stage::NormalFirstHalf, Command::DirectFreeYellow));
        assert!(tracker.state().running);
        tracker.push(&message(Stage::NormalHalfTime, Command::ForceStart));
        assert!(!tracker.state().running);
    }
}
