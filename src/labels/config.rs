//! [`LabelConfig`]: the thresholds of the paper's predicates, its Skill Decision Algorithm, the
//! pass evaluation model and the maneuver classifier, each with its default and source.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Settings of the skill labels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LabelConfig {
    /// SDA threshold δ: with E(p_t) ≤ δ the SDA chooses Dribbling-move. Default 0.1 (paper
    /// §4.1: D-M was chosen when E(p_t) was low, "< 0.1").
    pub delta: f64,
    /// Alignment ε_a: the heading and the direction to the target agree when their dot product
    /// exceeds ε_a, i.e. within acos(ε_a). Default cos(0.2 rad) = 0.980 (TIGERs
    /// `DribbleKickSkill` angle tolerance 0.2 rad).
    pub epsilon_a: f64,
    /// Alignment ε_d: the ball is within this distance (m) of the robot's centre. Default
    /// 0.14: robot radius 0.09 + ball radius 0.0215 + 0.0285 slack, TIGERs' 60 mm keep
    /// tolerance halved.
    pub epsilon_d_m: f64,
    /// Possession threat M_enter: proportional gain on the possessor's distance d_ρ (P holds
    /// when d_ρ + d_ρ·M_enter > d_T). Default 0.5 (an opponent 1.5 times as far from the ball
    /// reaches it first at equal speed once reaction and turning are counted; the paper gives
    /// no value).
    pub m_enter: f64,
    /// Possession threat M_exit: an opponent closer than this (m) to the ball is a threat.
    /// Default 0.5: from rest at 3 m/s² an opponent covers 0.5 m in 0.58 s, less than an
    /// align-non-dribbling circle around the ball takes (the paper gives no value).
    pub m_exit_m: f64,
    /// Pass evaluation: opponents' reaction time (s) before they move to intercept. Default
    /// 0.1 (TIGERs' slow-robot model: 0.08 s reaction).
    pub intercept_reaction_s: f64,
    /// ... their top speed (m/s). Default 3.0 (Thunderbots' enemy model; TIGERs' unknown team).
    pub intercept_max_speed_mps: f64,
    /// ... their acceleration (m/s²). Default 3.0 (TIGERs' unknown team; Thunderbots 4.0).
    pub intercept_max_accel_mps2: f64,
    /// ... the time margin (s) over which an interception goes from likely to unlikely: the
    /// width of the logistic in the margin (Thunderbots `ratePass`: sigmoid width 1 s).
    pub intercept_margin_width_s: f64,
    /// The speed (m/s) at which passes are assumed to be kicked when timing the ball. Default
    /// 4.0: between the league's usual pass speeds and its 6.5 m/s limit.
    pub pass_speed_mps: f64,
    /// The speed (m/s) at which shots are assumed to be kicked. Default 6.0: the rules' 6.5
    /// m/s limit less a margin for accuracy.
    pub shot_speed_mps: f64,
    /// Pass distance (m) at which the distance factor is one half. Default 6.0 (half a Div A
    /// field length: passes beyond it are rare and imprecise).
    pub distance_half_m: f64,
    /// Width (m) of the distance factor's logistic. Default 3.0.
    pub distance_width_m: f64,
    /// Open angle (rad) at which the open-angle factor saturates at 1. Default 0.3 (TIGERs
    /// `AngleRangeRater`: min(open angle / 0.3 rad, 1)).
    pub open_angle_full_rad: f64,
    /// Maneuver classifier: the robot circled the ball (A-D) when, while not holding it and
    /// within [`Self::orbit_radius_m`] of a slow ball, its bearing around the ball swept at
    /// least this angle (rad). Default 0.35 (20°): well above the 0.1 rad that 3 mm vision noise
    /// at 0.2 m causes.
    pub orbit_min_rad: f64,
    /// ... within this distance (m) of the ball. Default 0.35 (A-D circles at 0.16–0.24 m
    /// plus the robot's own radius of approach).
    pub orbit_radius_m: f64,
    /// ... of a ball slower than this (m/s). Default 0.3.
    pub orbit_ball_speed_mps: f64,
    /// A-D also when the robot, after having held the ball, stood off it this long (s): within
    /// [`Self::orbit_radius_m`] of the slow ball, not holding it, its radial speed below
    /// [`Self::standoff_radial_speed_mps`]: it released the ball instead of dribbling. Default
    /// 0.1 (6 frames).
    pub standoff_min_s: f64,
    /// ... radial speed limit (m/s): faster is driving at the ball (a kick run-up) or away.
    /// Default 0.25 (half the 0.5 m/s at which A-D drives in for the kick).
    pub standoff_radial_speed_mps: f64,
    /// K is a kick "at once": a robot that held the ball longer than this (s) dribbled (D-R
    /// when it did not carry the ball). Default 0.3: the league's fastest receive-and-kick
    /// takes a few frames; CMDragons' one-touch K kicks on contact.
    pub kick_max_hold_s: f64,
    /// D-M: the robot carried the ball forward (along its final heading) by at least this
    /// (m). Default 0.3: beyond the D-R pivot's largest displacement (2 × 0.105 m) and a
    /// pull-back after a steal, below the paper's D-M distances.
    pub carry_min_m: f64,
    /// D-R: the robot turned with the ball by at least this (rad). Default 0.2 (11°): TIGERs'
    /// `DribbleKickSkill` counts a robot within 0.2 rad of its aim as aligned and kicks, so a
    /// smaller turn is aiming, not a rotation; far above the 0.01 rad RMS of a robot's
    /// heading from vision (docs/world.md).
    pub turn_min_rad: f64,
    /// A dribble goes on through a loss of the ball shorter than this (s). Default 0.1
    /// (TIGERs' ball-handling skills fail after 0.1 s without contact, the executor's
    /// `loss_debounce_s`).
    pub dribble_break_max_s: f64,
    /// Possession threat per opponent team: `[labels.threat."TEAM"]` with `m_enter` and
    /// `m_exit_m` replaces the two values above when that team is the opponent (its name as
    /// the referee gives it, or its colour). Default: none, every opponent gets the values
    /// above. `ssl-skills fit-threat -o FILE.toml` writes this table (docs/threat.md).
    pub threat: BTreeMap<String, ThreatParams>,
}

/// The possession threat's two parameters (eq. 2) for one opponent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThreatParams {
    /// M_enter, as [`LabelConfig::m_enter`].
    pub m_enter: f64,
    /// M_exit (m), as [`LabelConfig::m_exit_m`].
    pub m_exit_m: f64,
}

impl LabelConfig {
    /// M_enter and M_exit for possessions against `opponent` (a team name or colour): its own
    /// entry of [`Self::threat`], else the defaults.
    pub fn threat_for(&self, opponent: &str) -> ThreatParams {
        self.threat.get(opponent).copied().unwrap_or(ThreatParams {
            m_enter: self.m_enter,
            m_exit_m: self.m_exit_m,
        })
    }
}

impl Default for LabelConfig {
    fn default() -> Self {
        LabelConfig {
            delta: 0.1,
            epsilon_a: 0.2f64.cos(),
            epsilon_d_m: 0.14,
            m_enter: 0.5,
            m_exit_m: 0.5,
            intercept_reaction_s: 0.1,
            intercept_max_speed_mps: 3.0,
            intercept_max_accel_mps2: 3.0,
            intercept_margin_width_s: 1.0,
            pass_speed_mps: 4.0,
            shot_speed_mps: 6.0,
            distance_half_m: 6.0,
            distance_width_m: 3.0,
            open_angle_full_rad: 0.3,
            orbit_min_rad: 0.35,
            orbit_radius_m: 0.35,
            orbit_ball_speed_mps: 0.3,
            standoff_min_s: 0.1,
            standoff_radial_speed_mps: 0.25,
            kick_max_hold_s: 0.3,
            carry_min_m: 0.3,
            turn_min_rad: 0.2,
            dribble_break_max_s: 0.1,
            threat: BTreeMap::new(),
        }
    }
}
