//! [`PossessionLabel`]: one labelled possession, the row that `label` writes and `report`
//! aggregates. Field names are the column names of the possession table.

use serde::{Deserialize, Serialize};

/// One of the paper's four ball-manipulation skills.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Skill {
    /// Kick (K): kick the ball to the target at once.
    #[serde(rename = "K")]
    Kick,
    /// Align-non-dribbling (A-D): move around the ball without touching it, then kick.
    #[serde(rename = "A-D")]
    AlignNonDribbling,
    /// Dribbling-rotate (D-R): take the ball on the dribbler and turn with it.
    #[serde(rename = "D-R")]
    DribblingRotate,
    /// Dribbling-move (D-M): take the ball and drive with it.
    #[serde(rename = "D-M")]
    DribblingMove,
}

impl Skill {
    pub const ALL: [Skill; 4] = [
        Skill::Kick,
        Skill::AlignNonDribbling,
        Skill::DribblingRotate,
        Skill::DribblingMove,
    ];

    /// The paper's abbreviation: `K`, `A-D`, `D-R`, `D-M`.
    pub fn code(self) -> &'static str {
        match self {
            Skill::Kick => "K",
            Skill::AlignNonDribbling => "A-D",
            Skill::DribblingRotate => "D-R",
            Skill::DribblingMove => "D-M",
        }
    }

    pub fn from_code(code: &str) -> Option<Skill> {
        Skill::ALL.into_iter().find(|s| s.code() == code)
    }
}

/// Which half a possession started in, from the possessor's team's point of view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The half of the goal the team attacks.
    Offensive,
    Defensive,
}

/// One labelled possession (see `docs/labels.md` for every definition).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PossessionLabel {
    /// The match, derived from the input's file name.
    #[serde(rename = "match")]
    pub match_name: String,
    /// The team's name from the referee (its colour when the referee gives none).
    pub team: String,
    /// `yellow` or `blue`.
    pub team_color: String,
    pub robot_id: u32,
    pub t_start_s: f64,
    pub t_end_s: f64,
    pub log_time_start_ns: i64,
    /// The maneuver the robot executed.
    pub maneuver: Skill,
    /// The skill the Skill Decision Algorithm chooses at the possession's start.
    pub sda_skill_at_start: Skill,
    /// The SDA's choices over the possession, run-length compressed (`D-R>K`).
    pub sda_sequence: String,
    /// Possession threat P at the start.
    pub threat_at_start: bool,
    /// P held in any frame of the possession.
    pub threat_any: bool,
    /// Alignment A at the kick (false without a kick).
    pub aligned_at_kick: bool,
    /// Pass or shot evaluation E(p_t) at the start.
    pub e_at_start: f64,
    /// E(p_t) at the kick (NaN without a kick).
    pub e_at_kick: f64,
    /// How the possession ended: kick, stolen, lost, out, stopped.
    pub end: String,
    /// What became of the kick: completed, intercepted, out, stopped, goal, saved, blocked,
    /// missed; empty without a kick.
    pub pass_outcome: String,
    /// `pass`, `shot` or `clear`; empty without a kick.
    pub kick_target: String,
    /// The team colour and id of the first robot to touch the ball after the kick.
    pub receiver_team: String,
    pub receiver_id: Option<u32>,
    /// Where the ball was when the possession started (m).
    pub x_start_m: f64,
    pub y_start_m: f64,
    /// Where the ball was when the possession ended: the kick, the steal, the loss (m).
    pub x_end_m: f64,
    pub y_end_m: f64,
    pub side: Side,
    /// The opponent team's name from the referee (its colour when the referee gives none).
    pub opponent: String,
    /// The possession ended by the opponent taking the ball: `stolen`, or `lost` with an
    /// opponent the last robot to touch the ball (it poked the ball away).
    pub taken_by_opponent: bool,
    /// d_ρ and d_T from the first labelled frame (the approach, for a loose ball) to the end,
    /// thinned to [`THREAT_SAMPLE_RATE_HZ`]: what `fit-threat` fits eq. 2 to.
    pub threat_samples: Vec<ThreatSample>,
}

/// The rate (Hz) at which [`PossessionLabel::threat_samples`] keeps frames: 10 samples per
/// second of the 1 s steal horizon. Consecutive 60 Hz frames differ by at most a few
/// centimetres (a robot at full 3 m/s moves 5 cm per frame) and almost always share their
/// outcome, so denser samples add rows that repeat each other — weight, not information — and
/// a 30-minute game's samples stay small (≈ 300 possessions × 2 s × 10 Hz).
pub const THREAT_SAMPLE_RATE_HZ: f64 = 10.0;

/// One sample of a possession's threat geometry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThreatSample {
    /// Time relative to the possession's start `t_start_s` (s; negative during the approach).
    pub t_s: f64,
    /// The possessor's distance to the ball (m).
    pub d_rho_m: f64,
    /// The closest opponent's distance to the ball (m; infinite without opponents).
    pub d_t_m: f64,
}

impl PossessionLabel {
    /// The possession got its pass or shot off (the paper's "Success/Total uses").
    pub fn kicked(&self) -> bool {
        self.end == "kick" && (self.kick_target == "pass" || self.kick_target == "shot")
    }

    /// The kick reached a teammate (a completed pass) or scored.
    pub fn reached_teammate(&self) -> bool {
        self.pass_outcome == "completed" || self.pass_outcome == "goal"
    }
}
