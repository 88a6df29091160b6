//! [`EventConfig`]: every threshold of the event detectors, with its default and where the
//! default comes from (`../shared/reference/detection-practice.md` names the code paths).

use serde::{Deserialize, Serialize};

/// Thresholds of touch, kick, possession and pass detection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EventConfig {
    /// A robot touches the ball when its centre comes within this distance (m) of the ball's
    /// path during the last frame. Default 0.1215 = robot radius 0.09 + ball radius 0.0215 +
    /// 0.01 (TIGERs `BotLastTouchedBallCalculator`).
    pub touch_distance_m: f64,
    /// Half the width (m) of the dribbler bar: the ball is on the dribbler only within this
    /// lateral offset (plus the ball radius) in the robot's frame. Default 0.035 (ER-Force
    /// `dribbler_width` 0.07).
    pub dribbler_half_width_m: f64,
    /// A robot gains the ball when the ball, on its dribbler, is within robot radius + ball
    /// radius + this margin (m) of its centre: the ball touches the robot's front. Default
    /// 0.005 (ER-Force `hasBall`: vision position error 5 mm). A possessor whose gap passes
    /// it while a challenger holds the ball has let go from then (`events/possession.rs`).
    pub hold_gain_margin_m: f64,
    /// ... and keeps it while it stays within robot radius + ball radius + this (m). Default
    /// 0.03 (ER-Force `ballowner` hysteresis 0.03 m).
    pub hold_keep_margin_m: f64,
    /// A kick is a rise of the ball speed by more than this (m/s) over [`Self::kick_window_s`].
    /// Default 1.0 (TIGERs `EarlyKickDetector`: velocity jump > 1000 mm/s).
    pub kick_speed_jump_mps: f64,
    /// The window (s) over which the speed rise is measured. Default 0.05 (3 frames at 60 Hz,
    /// TIGERs `EarlyKickDetector` works on 3 samples).
    pub kick_window_s: f64,
    /// The ball must then move faster than this (m/s), and as fast relative to the kicker
    /// while the kick is confirmed (a robot driving into the ball bounces it off faster than
    /// this over the ground but not away from itself). Default 1.0 (TIGERs `OngoingPassCalc`
    /// ignores kicks < 0.7 m/s; the rules' slowest pass is faster).
    pub kick_min_speed_mps: f64,
    /// Speeds above this (m/s) are measurement errors, not kicks. Default 10 (TIGERs drops
    /// samples above 10 m/s; the rules cap kicks at 6.5 m/s).
    pub kick_max_speed_mps: f64,
    /// The kicker: the ball's backward path must pass within this distance (m) of the robot's
    /// centre. Default 0.15 (TIGERs `EarlyKickDetector` needs a bot within 150 mm).
    pub kicker_distance_m: f64,
    /// ... with the kick direction within this angle (rad) of the robot's heading. Default 45°
    /// (TIGERs `DirectionValidator`).
    pub kick_heading_tolerance_rad: f64,
    /// How far back (m) along the ball's path the kicker is searched. Default 0.6: a 6.5 m/s
    /// kick travels 0.33 m in the 50 ms the speed rise takes to show, plus margin.
    pub kicker_search_m: f64,
    /// A kick whose ball rises above this height (m) while in flight is a chip. Default 0.15
    /// (TIGERs `PassDetectionAutoRefCalc`: chip if the maximum height exceeds 150 mm).
    pub chip_height_m: f64,
    /// Two kicks closer than this (s) are one. Default 0.1 (TIGERs: kicks ≥ 0.1 s apart).
    pub kick_refractory_s: f64,
    /// The kicker is the robot that touched or held the ball most recently within this time
    /// (s) of the speed rise. Default 0.1: the rise shows within [`Self::kick_window_s`] of the
    /// ball leaving the robot, and a tracker's velocity lags a kick by about another window.
    pub kick_contact_memory_s: f64,
    /// A speed rise is a kick only if it lasts at least this long (s): speed above
    /// [`Self::kick_min_speed_mps`] and the ball moving away from the kicker on every frame.
    /// Default 0.05 (three frames at 60 Hz; TIGERs `EarlyKickDetector` works on 3 samples).
    pub kick_confirm_s: f64,
    /// The kick speed is fitted to the ball positions of this long (s) after the rise (less
    /// when the ball meets a robot first). Default 0.1 (six frames at 60 Hz; TIGERs'
    /// `KickDetector` window is 5 frames, the issue asks for the first 0.1 s of flight).
    pub kick_speed_fit_s: f64,
    /// ... and by its end the ball must be farther than this (m) from the kicker's centre.
    /// Default 0.16 (TIGERs `KickDetector` distance validator: a sample beyond 160 mm).
    pub kick_leave_distance_m: f64,
    /// A stretch longer than this (s) without any frame that shows a ball or a robot is a
    /// recording gap: open kicks and possessions end there as `gap`. Default 0.5: the world
    /// model's coasting limit (the vision ball filter's `max_coast_s` and the robot tracks'
    /// `timeout_s`; the tracker path extrapolates at most 0.1 s).
    pub recording_gap_s: f64,
    /// The shot test widens the goal mouth by this much (m) on each side. Default 0.12 (TIGERs
    /// `ShotDetection`: goal line widened by 120 mm).
    pub shot_goal_margin_m: f64,
    /// ... and a kick that would still reach the goal line faster than
    /// [`Self::receiver_max_ball_speed_mps`] (too fast for any robot to receive, so it was
    /// meant to score) by this much more (m) per metre from the ball to the goal line: aim
    /// error is an angle, so the miss grows with distance. Default 0.1 (TIGERs
    /// `OpponentPassReceiverCalc`: +0.1 m of aim allowance per metre of distance, the same
    /// allowance [`Self::receiver_aim_slack_per_m`] gives a pass).
    pub shot_aim_slack_per_m: f64,
    /// The kick target (pass, shot or clear) is decided from the ball's path over this long
    /// (s) after the kick is seen, or when the path ends sooner. Default 0.15: long enough for
    /// a line fit through 9 frames at 60 Hz to average out 2–3 mm of vision noise (TIGERs'
    /// kick fit works on 5 frames, `KickDetector`), short enough to decide before a receiver
    /// moves the ball (TIGERs `OngoingPassCalc` trusts a kick fit after 0.2 s).
    pub kick_target_window_s: f64,
    /// A pass is aimed at a teammate whose braking curve (where it would stop if it braked
    /// now, at [`Self::receiver_brake_mps2`]) comes within this distance (m) of the kick line,
    /// plus [`Self::receiver_aim_slack_per_m`] per metre from the ball. Default 0.3 (TIGERs
    /// `OpponentPassReceiverCalc`, which infers the receiver of an opponent's pass this way).
    pub receiver_curve_margin_m: f64,
    /// ... and when no teammate is that close, this wider distance (m). Default 0.45 (TIGERs
    /// `OpponentPassReceiverCalc`'s second pass, 450 mm).
    pub receiver_curve_margin_wide_m: f64,
    /// The allowance (m) added per metre between the ball and the teammate: aim error grows
    /// with distance. Default 0.1 (TIGERs `OpponentPassReceiverCalc`: +0.1 m per metre of
    /// distance to the ball).
    pub receiver_aim_slack_per_m: f64,
    /// The deceleration (m/s²) of a robot's braking curve. Default 3.0 (the robot model of
    /// E(p_t), `intercept_max_accel_mps2`: TIGERs' model of an unknown team).
    pub receiver_brake_mps2: f64,
    /// ... and the ball must reach it no faster than this (m/s): a faster ball is no pass a
    /// robot receives. Default 2.5 (TIGERs `PassFactory`: default maximum ball speed when
    /// receiving the ball, 2.5 m/s).
    pub receiver_max_ball_speed_mps: f64,
    /// A kicked ball is not received by its own kicker within this time (s): the ball is still
    /// leaving its dribbler. Default 0.3: a 1 m/s kick (the slowest, `kick_min_speed_mps`)
    /// clears the 0.14 m of a robot's mouth twice over.
    pub kicker_blind_s: f64,
    /// A robot that touched a kicked ball received it (controls it) when the ball comes to
    /// rest within its reach within this time (s) of the touch, or it gains the ball on its
    /// dribbler and keeps it ([`Self::reception_hold_s`]); otherwise the touch was a
    /// deflection and the path goes on. Default 0.2
    /// (TIGERs `BallContact`: a contact counts as recent for 0.2 s).
    pub reception_window_s: f64,
    /// A robot that gains a kicked ball on its dribbler controls it once it has kept it there
    /// (within the keep margin) this long (s); sooner off, the ball bounced or rolled off the
    /// dribbler and the touch was a deflection. Default 0.1 (CMDragons TDP 2015/2016 as
    /// TIGERs `BallPossessionCalc` and Thunderbots implement it: a team has the ball after
    /// 0.1 s near it; `team_near_time_s`). 0 receives on the first frame on the dribbler.
    pub reception_hold_s: f64,
    /// A kicked ball whose path passed within [`Self::touch_distance_m`] of a robot, though not
    /// within the bodies' reach (a graze between frames, seen a few millimetres off), was
    /// deflected by that robot when its direction then turns by more than this (rad) within
    /// [`Self::graze_window_s`], faster than [`Self::kick_min_speed_mps`] before and after
    /// (slower, vision noise turns it). A ball rolls straight unless something touches it.
    /// Default 30° (the league's pass end: where the ball "changes direction by more than
    /// 30°", ssl-hardware-challenge-rules 2021; TIGERs' pass end uses 45°).
    pub graze_turn_rad: f64,
    /// ... within this time (s) after the graze. Default 0.1 (TIGERs `PassDetectionAutoRefCalc`
    /// compares the heading with 5 frames earlier, 0.083 s at 60 Hz: a filtered velocity takes
    /// a few frames to follow a turn).
    pub graze_window_s: f64,
    /// A ball slower than this (m/s) is at rest. Default 0.1 (TIGERs pass end: |v| < 0.1 m/s).
    pub ball_rest_speed_mps: f64,
    /// A kicked ball resting untouched this long (s) ends the pass as `stopped`. Default 1.5
    /// (TIGERs possession: NO_ONE after 1.5 s far from everybody).
    pub rest_timeout_s: f64,
    /// Another robot takes the ball from a possessor that still holds it only when the ball is
    /// closer to its dribbler by this margin (m). Default 0.01 (ER-Force `hasBall` side
    /// hysteresis: twice the position error of 5 mm).
    pub takeover_margin_m: f64,
    /// While the possessor still holds the ball, a robot holding it better takes it only
    /// after holding it this long (s). Default 1.0 (paper §4.2: a steal is the taker having
    /// the ball within a robot radius plus a ball radius for at least 1 second, which ends
    /// stalemates of two robots driving into the ball).
    pub steal_hold_s: f64,
    /// A possessor that is farther than this (m) from the ball, nobody else having taken it, no
    /// longer controls it (`lost`). Default 1.0: an align-non-dribbling robot lines up about a
    /// robot radius behind the ball (paper §3.2: at p_b + r_ρ·(p_b − p_t)/|p_b − p_t|) and
    /// circles it a little farther out; 1 m is several times that, and twice the 0.5 m the
    /// rules make opponents keep from the ball at free kicks, so circling or waiting beside the
    /// ball keeps it.
    pub lost_distance_m: f64,
    /// Team possession (CMDragons TDP lineage, TIGERs `BallPossessionCalc`): a team is near
    /// when its closest robot is within `robot radius + ball radius + team_near_gap_m`.
    /// Default 0.04.
    pub team_near_gap_m: f64,
    /// ... far beyond `+ team_far_gap_m`. Default 0.08.
    pub team_far_gap_m: f64,
    /// Near this long (s) gives the team the ball. Default 0.1.
    pub team_near_time_s: f64,
    /// Both teams far this long (s) gives nobody the ball. Default 1.5.
    pub team_far_time_s: f64,
}

impl Default for EventConfig {
    fn default() -> Self {
        EventConfig {
            touch_distance_m: 0.1215,
            dribbler_half_width_m: 0.035,
            hold_gain_margin_m: 0.005,
            hold_keep_margin_m: 0.03,
            kick_speed_jump_mps: 1.0,
            kick_window_s: 0.05,
            kick_min_speed_mps: 1.0,
            kick_max_speed_mps: 10.0,
            kicker_distance_m: 0.15,
            kick_heading_tolerance_rad: 45f64.to_radians(),
            kicker_search_m: 0.6,
            kick_refractory_s: 0.1,
            kick_contact_memory_s: 0.1,
            kick_confirm_s: 0.05,
            kick_speed_fit_s: 0.1,
            kick_leave_distance_m: 0.16,
            recording_gap_s: 0.5,
            chip_height_m: 0.15,
            shot_goal_margin_m: 0.12,
            shot_aim_slack_per_m: 0.1,
            kick_target_window_s: 0.15,
            receiver_curve_margin_m: 0.3,
            receiver_curve_margin_wide_m: 0.45,
            receiver_aim_slack_per_m: 0.1,
            receiver_brake_mps2: 3.0,
            receiver_max_ball_speed_mps: 2.5,
            kicker_blind_s: 0.3,
            reception_window_s: 0.2,
            reception_hold_s: 0.1,
            graze_turn_rad: 30f64.to_radians(),
            graze_window_s: 0.1,
            ball_rest_speed_mps: 0.1,
            rest_timeout_s: 1.5,
            takeover_margin_m: 0.01,
            steal_hold_s: 1.0,
            lost_distance_m: 1.0,
            team_near_gap_m: 0.04,
            team_far_gap_m: 0.08,
            team_near_time_s: 0.1,
            team_far_time_s: 1.5,
        }
    }
}
