//! Team possession with the usual states (yellow, blue, contested, nobody), after the
//! CMDragons TDP lineage as TIGERs' `BallPossessionCalc` describes it: a team has the ball when
//! its closest robot has been near it for a while and the other team's has not; both near is
//! contested; nobody has it only when both have been far for a long while; otherwise the
//! previous state holds.

use serde::Serialize;

use super::config::EventConfig;
use crate::world::{Frame, Team};

/// Who has the ball.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TeamPossessionState {
    Yellow,
    Blue,
    Contested,
    #[default]
    Nobody,
}

/// Seconds spent in each state while the game ran.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TeamPossessionTime {
    pub yellow_s: f64,
    pub blue_s: f64,
    pub contested_s: f64,
    pub nobody_s: f64,
}

/// Tracks the team possession state frame by frame.
#[derive(Debug, Default)]
pub struct TeamPossession {
    state: TeamPossessionState,
    near_s: [f64; 2],
    far_s: [f64; 2],
    last_t: Option<f64>,
    time: TeamPossessionTime,
}

impl TeamPossession {
    pub fn push(&mut self, frame: &Frame, config: &EventConfig) -> TeamPossessionState {
        let dt = self
            .last_t
            .map_or(0.0, |last| (frame.t_s - last).clamp(0.0, 0.1));
        self.last_t = Some(frame.t_s);
        let Some(ball) = frame.ball.filter(|_| frame.referee.running) else {
            self.near_s = [0.0; 2];
            self.far_s = [0.0; 2];
            return self.state;
        };
        let reach = frame.geometry.max_robot_radius_m + frame.geometry.ball_radius_m;
        for (i, team) in [Team::Yellow, Team::Blue].into_iter().enumerate() {
            let closest = frame
                .team(team)
                .map(|r| (r.pos - ball.pos).norm())
                .fold(f64::INFINITY, f64::min);
            self.near_s[i] = if closest < reach + config.team_near_gap_m {
                self.near_s[i] + dt
            } else {
                0.0
            };
            self.far_s[i] = if closest > reach + config.team_far_gap_m {
                self.far_s[i] + dt
            } else {
                0.0
            };
        }
        let near = self.near_s.map(|s| s > config.team_near_time_s);
        self.state = match near {
            [true, true] => TeamPossessionState::Contested,
            [true, false] => TeamPossessionState::Yellow,
            [false, true] => TeamPossessionState::Blue,
            [false, false] if self.far_s.iter().all(|s| *s > config.team_far_time_s) => {
                TeamPossessionState::Nobody
            }
            _ => self.state,
        };
        let slot = match self.state {
            TeamPossessionState::Yellow => &mut self.time.yellow_s,
            TeamPossessionState::Blue => &mut self.time.blue_s,
            TeamPossessionState::Contested => &mut self.time.contested_s,
            TeamPossessionState::Nobody => &mut self.time.nobody_s,
        };
        *slot += dt;
        self.state
    }

    /// Time in each state so far.
    pub fn time(&self) -> TeamPossessionTime {
        self.time
    }
}
