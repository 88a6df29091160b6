//! [`Labeler`]: labels every possession as the event detector settles it, from the frames it
//! spanned. Push frames and events in order; frames are kept only for the last
//! [`FRAME_BUFFER_S`] seconds, so memory stays bounded whatever the length of the match.
//!
//! The paper's skills act from the moment the robot goes for the ball, not from when it holds
//! it: align-non-dribbling circles a *loose* ball and kicks on first contact. So a possession
//! of a loose ball (start `collected`) is labelled from its **approach**: going back from the
//! moment the robot took the ball, as long as the robot was driving at the ball (faster than
//! [`LabelConfig::standoff_radial_speed_mps`]) or within [`LabelConfig::orbit_radius_m`] of
//! it, but not before the ball became loose (the previous possession or kick path ended) nor
//! across a recording gap ([`EventConfig::recording_gap_s`]).
//! The SDA, P (with d_ρ then, so M_enter matters as in the paper's Fig. 3) and the maneuver
//! are evaluated from the approach on; the possession's start time stays the take.
//!
//! A possession that begins and ends between two frames (a one-touch redirect, a kick
//! back-dated before the frame that saw the gain) keeps its start and end and is labelled
//! from the nearest frame; one that no frame within [`NEAREST_FRAME_S`] shows is never
//! dropped silently: it is listed in [`Labeler::unlabelled`].

use std::collections::VecDeque;

use nalgebra::Vector2;

use super::config::LabelConfig;
use super::evaluation::{Target, best_target, evaluate_pass, evaluate_shot};
use super::maneuver::{classify, features};
use super::predicates::{aligned, nearest_opponent_m, possession_threat};
use super::row::{PossessionLabel, Side, Skill, THREAT_SAMPLE_RATE_HZ, ThreatSample};
use super::sda;
use crate::events::field::attacked_goal_sign;
use crate::events::{
    Event, EventConfig, Kick, KickTarget, Possession, PossessionEnd, PossessionStart, Touch,
};
use crate::world::{Frame, RobotKey};

/// How many seconds of frames are kept for possessions still open. Fixed, not a setting: it
/// bounds memory, and is longer than any possession the rules let last (the game controller
/// calls no progress after 5 s in Division A and 10 s in B, `ssl-game-controller`
/// `process_noprogress.go`; a 30 s possession is three times the longer).
pub const FRAME_BUFFER_S: f64 = 30.0;

/// A possession that no frame lies within is labelled from the nearest frame that shows the
/// ball and the robot, if that frame is at most this far (s) from the possession: the world
/// model does not extrapolate a tracker frame further either (`world::tracker`), and at 60 Hz
/// six frames fit in it.
pub const NEAREST_FRAME_S: f64 = 0.1;

/// A possession the labeller could not label, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Unlabelled {
    pub robot: RobotKey,
    pub t_start_s: f64,
    pub t_end_s: f64,
    pub reason: &'static str,
}

struct Pending {
    possession: Possession,
    frames: Vec<Frame>,
}

/// See the module documentation.
pub struct Labeler {
    config: LabelConfig,
    events: EventConfig,
    match_name: String,
    frames: VecDeque<Frame>,
    pending: Vec<Pending>,
    labels: Vec<PossessionLabel>,
    /// The touches of the last [`FRAME_BUFFER_S`] seconds: who poked a lost ball away.
    touches: VecDeque<Touch>,
    /// When the ball last became loose: the end of the latest possession or kick path.
    loose_since_s: f64,
    unlabelled: Vec<Unlabelled>,
}

impl Labeler {
    pub fn new(match_name: impl Into<String>, events: EventConfig, config: LabelConfig) -> Self {
        Labeler {
            config,
            events,
            match_name: match_name.into(),
            frames: VecDeque::new(),
            pending: Vec::new(),
            labels: Vec::new(),
            touches: VecDeque::new(),
            loose_since_s: f64::NEG_INFINITY,
            unlabelled: Vec::new(),
        }
    }

    /// Takes the next frame (before the events the detector settled at it).
    pub fn push_frame(&mut self, frame: Frame) {
        while self
            .frames
            .front()
            .is_some_and(|f| frame.t_s - f.t_s > FRAME_BUFFER_S)
        {
            self.frames.pop_front();
        }
        while self
            .touches
            .front()
            .is_some_and(|t| frame.t_s - t.t_s > FRAME_BUFFER_S)
        {
            self.touches.pop_front();
        }
        self.frames.push_back(frame);
    }

    /// Takes a settled event.
    pub fn push_event(&mut self, event: &Event) {
        match event {
            Event::Possession(possession) => {
                let collected = possession.start == PossessionStart::Collected;
                let from = if collected {
                    self.loose_since_s.min(possession.t_start_s)
                } else {
                    possession.t_start_s
                };
                let mut frames: Vec<Frame> = self
                    .frames
                    .iter()
                    .filter(|f| f.t_s >= from - 1e-9 && f.t_s <= possession.t_end_s + 1e-9)
                    .cloned()
                    .collect();
                if collected {
                    let approach = self.approach_start(possession, &frames);
                    frames.drain(..approach);
                }
                if !frames.iter().any(|f| shows(f, possession.robot)) {
                    frames = self.nearest_frame(possession).into_iter().collect();
                }
                self.loose_since_s = self.loose_since_s.max(possession.t_end_s);
                if possession.kick.is_some() {
                    self.pending.push(Pending {
                        possession: possession.clone(),
                        frames,
                    });
                } else {
                    self.add_label(possession, &frames, None);
                }
            }
            Event::Kick(kick) => {
                self.loose_since_s = self.loose_since_s.max(kick.t_end_s);
                if let Some(i) = self
                    .pending
                    .iter()
                    .position(|p| p.possession.kick == Some(kick.index))
                {
                    let pending = self.pending.swap_remove(i);
                    self.add_label(&pending.possession, &pending.frames, Some(kick));
                }
            }
            Event::Touch(touch) => self.touches.push_back(touch.clone()),
        }
    }

    /// The possessions that could not be labelled so far (each also ended up in no label).
    pub fn unlabelled(&self) -> &[Unlabelled] {
        &self.unlabelled
    }

    /// Labels what is still waiting (a possession ended by a kick whose path never ended) and
    /// returns every label in start order; see [`Self::unlabelled`] for what could not be.
    pub fn finish(&mut self) -> Vec<PossessionLabel> {
        for pending in std::mem::take(&mut self.pending) {
            self.add_label(&pending.possession, &pending.frames, None);
        }
        self.labels.sort_by(|a, b| {
            a.log_time_start_ns
                .cmp(&b.log_time_start_ns)
                .then(a.robot_id.cmp(&b.robot_id))
        });
        std::mem::take(&mut self.labels)
    }

    /// For a possession no frame it spans shows (it begins and ends between two frames): the
    /// nearest frame that shows the ball and the possessor, if within [`NEAREST_FRAME_S`].
    fn nearest_frame(&self, possession: &Possession) -> Option<Frame> {
        let off = |f: &Frame| {
            (possession.t_start_s - f.t_s)
                .max(f.t_s - possession.t_end_s)
                .max(0.0)
        };
        self.frames
            .iter()
            .filter(|f| shows(f, possession.robot) && off(f) <= NEAREST_FRAME_S)
            .min_by(|a, b| off(a).total_cmp(&off(b)))
            .cloned()
    }

    fn add_label(&mut self, possession: &Possession, frames: &[Frame], kick: Option<&Kick>) {
        match self.label(possession, frames, kick) {
            Some(label) => self.labels.push(label),
            None => self.unlabelled.push(Unlabelled {
                robot: possession.robot,
                t_start_s: possession.t_start_s,
                t_end_s: possession.t_end_s,
                reason: "no frame near it shows the ball and the robot",
            }),
        }
    }

    /// The index in `frames` (in time order, the last ones those of the possession) of the
    /// frame where `possession`'s robot started to go for the ball (see the module
    /// documentation).
    fn approach_start(&self, possession: &Possession, frames: &[Frame]) -> usize {
        let taken = frames
            .iter()
            .position(|f| f.t_s >= possession.t_start_s - 1e-9)
            .unwrap_or(frames.len());
        let going_for_ball = |frame: &Frame| {
            let (Some(ball), Some(robot)) = (frame.ball, frame.robot(possession.robot)) else {
                return false;
            };
            let to_ball = ball.pos - robot.pos;
            let distance = to_ball.norm();
            let closing_mps = (robot.vel - ball.vel).dot(&to_ball) / distance.max(1e-9);
            distance <= self.config.orbit_radius_m
                || closing_mps > self.config.standoff_radial_speed_mps
        };
        // Never across a recording gap: what the robot did during it is unknown.
        let mut later_s = possession.t_start_s;
        for (i, frame) in frames[..taken].iter().enumerate().rev() {
            if later_s - frame.t_s > self.events.recording_gap_s || !going_for_ball(frame) {
                return i + 1;
            }
            later_s = frame.t_s;
        }
        0
    }

    /// Whether the opponent took the ball: a steal, or a loss (to nobody in particular) whose
    /// last touch between `from_s` and the end was an opponent's.
    fn taken_by_opponent(&self, possession: &Possession, from_s: f64) -> bool {
        let opponent = possession.robot.team.opponent();
        match possession.end {
            PossessionEnd::Stolen => true,
            PossessionEnd::Lost => {
                possession.taken_by.is_none_or(|r| r.team == opponent)
                    && self
                        .touches
                        .iter()
                        .rfind(|t| t.t_s >= from_s - 1e-9 && t.t_s <= possession.t_end_s + 1e-9)
                        .is_some_and(|t| t.robot.team == opponent)
            }
            PossessionEnd::Kick
            | PossessionEnd::Out
            | PossessionEnd::Stopped
            | PossessionEnd::Gap => false,
        }
    }

    fn target_point(target: Target, frame: &Frame) -> Option<Vector2<f64>> {
        match target {
            Target::Teammate(key) => frame.robot(key).map(|r| r.pos),
            Target::Goal(sign) => Some(Vector2::new(
                sign * frame.geometry.field_length_m / 2.0,
                0.0,
            )),
        }
    }

    fn evaluate(&self, robot: RobotKey, target: Target, frame: &Frame) -> f64 {
        match target {
            Target::Teammate(_) => Self::target_point(target, frame)
                .map_or(0.0, |to| evaluate_pass(frame, robot, to, &self.config)),
            Target::Goal(sign) => evaluate_shot(frame, robot, sign, &self.config),
        }
    }

    /// The target at the start when the possession did not end in a pass or a shot: the
    /// best-evaluated teammate or the attacked goal ([`best_target`], the rule free play's
    /// attackers choose their targets by).
    fn best_target(&self, robot: RobotKey, frame: &Frame) -> Target {
        let goal = attacked_goal_sign(robot.team, &frame.referee).unwrap_or(1.0);
        best_target(frame, robot, goal, &self.config)
    }

    fn label(
        &self,
        possession: &Possession,
        frames: &[Frame],
        kick: Option<&Kick>,
    ) -> Option<PossessionLabel> {
        let robot = possession.robot;
        let with_ball: Vec<&Frame> = frames.iter().collect();
        let start = *with_ball.first()?;
        let target = match kick.map(|k| (k.target, k.intended_receiver)) {
            Some((KickTarget::Pass, Some(receiver))) => Target::Teammate(receiver),
            Some((KickTarget::Shot, _)) => Target::Goal(
                attacked_goal_sign(robot.team, &start.referee)
                    .unwrap_or_else(|| kick.map_or(1.0, |k| k.direction_rad.cos().signum())),
            ),
            _ => self.best_target(robot, start),
        };
        let config = &self.config;
        let opponent = start.referee.team_name(robot.team.opponent());
        let threat_params = config.threat_for(&opponent);
        let mut threat_samples: Vec<ThreatSample> = Vec::new();
        let mut choices = Vec::with_capacity(with_ball.len());
        let mut threat_any = false;
        let mut per_frame = Vec::with_capacity(with_ball.len());
        for frame in &with_ball {
            let (Some(ball), Some(state)) = (frame.ball, frame.robot(robot)) else {
                continue;
            };
            let d_rho = (state.pos - ball.pos).norm();
            let d_t = nearest_opponent_m(frame, robot.team, ball.pos);
            let threat =
                possession_threat(d_rho, d_t, threat_params.m_enter, threat_params.m_exit_m);
            let t_s = frame.t_s - possession.t_start_s;
            // Every 1/rate seconds, less half a 60 Hz frame so that jitter drops no sample.
            if threat_samples
                .last()
                .is_none_or(|last| t_s - last.t_s >= 1.0 / THREAT_SAMPLE_RATE_HZ - 0.5 / 60.0)
            {
                threat_samples.push(ThreatSample {
                    t_s,
                    d_rho_m: d_rho,
                    d_t_m: d_t,
                });
            }
            let is_aligned = Self::target_point(target, frame).is_some_and(|to| {
                aligned(
                    state.pos,
                    ball.pos,
                    to,
                    config.epsilon_a,
                    config.epsilon_d_m,
                )
            });
            let e = self.evaluate(robot, target, frame);
            threat_any |= threat;
            choices.push(sda::choose(e, is_aligned, threat, config.delta));
            per_frame.push((threat, is_aligned, e));
        }
        let (threat_at_start, _, e_at_start) = *per_frame.first()?;
        let kicked = kick.is_some();
        let (_, aligned_at_kick, e_at_kick) = if kicked {
            *per_frame.last()?
        } else {
            (false, false, f64::NAN)
        };
        let maneuver = classify(&features(robot, &with_ball, &self.events, config), config);
        // Where the ball was when the robot took it (the approach may start elsewhere).
        let ball_start = possession.start_pos;
        let side = match attacked_goal_sign(robot.team, &start.referee) {
            Some(sign) if ball_start.x * sign < 0.0 => Side::Defensive,
            _ => Side::Offensive,
        };
        let team = start.referee.team_name(robot.team);
        let taken_by_opponent = self.taken_by_opponent(possession, start.t_s);
        let receiver = kick.and_then(|k| k.receiver);
        Some(PossessionLabel {
            match_name: self.match_name.clone(),
            team,
            team_color: robot.team.name().to_owned(),
            robot_id: robot.id,
            t_start_s: possession.t_start_s,
            t_end_s: possession.t_end_s,
            log_time_start_ns: possession.log_time_start_ns,
            maneuver,
            sda_skill_at_start: choices.first().copied().unwrap_or(Skill::AlignNonDribbling),
            sda_sequence: sda::sequence(&choices),
            threat_at_start,
            threat_any,
            aligned_at_kick,
            e_at_start,
            e_at_kick,
            end: possession.end.name().to_owned(),
            pass_outcome: kick
                .map(|k| k.outcome.name().to_owned())
                .unwrap_or_default(),
            kick_target: kick.map(|k| k.target.name()).unwrap_or_default().to_owned(),
            receiver_team: receiver
                .map(|r| r.team.name().to_owned())
                .unwrap_or_default(),
            receiver_id: receiver.map(|r| r.id),
            x_start_m: ball_start.x,
            y_start_m: ball_start.y,
            x_end_m: possession.end_pos.x,
            y_end_m: possession.end_pos.y,
            side,
            opponent,
            taken_by_opponent,
            threat_samples,
        })
    }
}

/// Whether `frame` shows the ball and `robot`: what labelling a possession needs.
fn shows(frame: &Frame, robot: RobotKey) -> bool {
    frame.ball.is_some() && frame.robot(robot).is_some()
}

#[cfg(test)]
mod tests {
    use std::f64::consts::FRAC_PI_2;

    use nalgebra::Vector2;

    use super::*;
    use crate::events::EventDetector;
    use crate::events::scenes::{A, B, C, DT, frame, robot};
    use crate::world::RobotState;
    use crate::world::Team;

    /// Runs the detector and the labeller over a 60 Hz scene from t = 0 to `end`.
    fn label(end: f64, scene: impl Fn(f64) -> Frame) -> Vec<PossessionLabel> {
        label_with(LabelConfig::default(), end, scene)
    }

    fn label_with(
        config: LabelConfig,
        end: f64,
        scene: impl Fn(f64) -> Frame,
    ) -> Vec<PossessionLabel> {
        let mut detector = EventDetector::new(EventConfig::default());
        let mut labeler = Labeler::new("scene", EventConfig::default(), config);
        let mut events = Vec::new();
        let mut t = 0.0;
        while t <= end {
            let f = scene(t);
            detector.push(&f, &mut events);
            labeler.push_frame(f);
            for event in events.drain(..) {
                labeler.push_event(&event);
            }
            t += DT;
        }
        detector.finish(&mut events);
        for event in events.drain(..) {
            labeler.push_event(&event);
        }
        labeler.finish()
    }

    /// A holds the ball at the origin from the start, then from 0.5 s moves 1.5 m away
    /// sideways (−y) and leaves it loose; B (at `b`) kicks it along +x at `kick_s`.
    fn loose_ball_scene(t: f64, kick_s: f64, b: RobotState, others: &[RobotState]) -> Frame {
        let a_y = -3.0 * (t - 0.5).clamp(0.0, 0.5);
        let ball = if t < kick_s {
            (0.0, 0.0, 0.0, 0.0)
        } else {
            (4.0 * (t - kick_s), 0.0, 4.0, 0.0)
        };
        let mut robots = vec![robot(A, -0.1115, a_y, 0.0), b];
        robots.extend_from_slice(others);
        let mut f = frame(t, ball, robots, true);
        // Yellow attacks −x: the kick along +x is neither a shot nor a pass, which does not
        // matter here.
        f.referee.positive_half = Some(Team::Yellow);
        f
    }

    #[test]
    fn align_non_dribbling_around_a_loose_ball_is_a_d() {
        // B circles the loose ball at 0.2 m from bearing π/2 to π (1.0–2.0 s), drives in
        // (2.0–2.2 s) and kicks on first contact: it never held the ball.
        let kick_s = 2.2;
        let labels = label(3.0, |t| {
            let b = if t < 2.0 {
                let bearing = FRAC_PI_2 + FRAC_PI_2 * (t - 1.0).clamp(0.0, 1.0);
                let pos = Vector2::new(0.2 * bearing.cos(), 0.2 * bearing.sin());
                let mut b = robot(B, pos.x, pos.y, (-pos.y).atan2(-pos.x));
                if (1.0..2.0).contains(&t) {
                    b.vel = Vector2::new(-pos.y, pos.x) * FRAC_PI_2;
                }
                b
            } else {
                let x = -0.2 + (0.2 - 0.1115) * ((t - 2.0) / 0.2).min(1.0);
                let mut b = robot(B, x, 0.0, 0.0);
                b.vel = Vector2::new(if t < kick_s { 0.44 } else { 0.0 }, 0.0);
                b
            };
            loose_ball_scene(t, kick_s, b, &[])
        });
        let b = labels
            .iter()
            .find(|l| l.robot_id == B.id)
            .expect("B's possession");
        assert_eq!(b.maneuver, Skill::AlignNonDribbling, "{b:?}");
        assert_eq!(b.end, "kick");
        assert!((b.t_start_s - kick_s).abs() < 2.0 * DT, "{}", b.t_start_s);
    }

    #[test]
    fn the_threat_is_evaluated_when_the_robot_goes_for_the_ball() {
        // B waits 1 m from the loose ball until 1.2 s, then drives straight in at 2 m/s and
        // kicks on contact; opponent C stands 1.3 m from the ball. When B goes for the ball
        // d_ρ = 1.0: 1.0 + 0.5 · 1.0 > 1.3, a threat (the M_enter branch); at the contact
        // d_ρ = 0.11 and C is beyond M_exit: no threat.
        let go_s = 1.2;
        let kick_s = go_s + (1.0 - 0.1115) / 2.0;
        let labels = label(3.0, |t| {
            let x = -1.0 + 2.0 * (t - go_s).clamp(0.0, kick_s - go_s);
            let mut b = robot(B, x, 0.0, 0.0);
            if (go_s..kick_s).contains(&t) {
                b.vel = Vector2::new(2.0, 0.0);
            }
            loose_ball_scene(t, kick_s, b, &[robot(C, 0.0, 1.3, -FRAC_PI_2)])
        });
        let b = labels
            .iter()
            .find(|l| l.robot_id == B.id)
            .expect("B's possession");
        assert!(b.threat_at_start, "{b:?}");
        assert_eq!(b.maneuver, Skill::Kick, "{b:?}");
        // Its samples: from when B went for the ball (d_ρ = 1.0, d_T = 1.3, C the only
        // opponent) every 0.1 s to the kick; the referee names no team, so the opponent is
        // C's colour. No steal.
        assert_eq!(b.opponent, "blue");
        assert!(!b.taken_by_opponent);
        let first = b.threat_samples[0];
        assert!((first.d_rho_m - 1.0).abs() < 0.04, "{first:?}");
        assert!((first.d_t_m - 1.3).abs() < 1e-9, "{first:?}");
        assert!(
            (first.t_s - (go_s - b.t_start_s)).abs() < 2.0 * DT,
            "{first:?}"
        );
        for pair in b.threat_samples.windows(2) {
            let gap = pair[1].t_s - pair[0].t_s;
            assert!(gap > 0.1 - 0.5 / 60.0 && gap < 0.1 + 1.5 / 60.0, "{pair:?}");
        }
        // A, holding the ball with C 1.3 m away, was under no threat.
        let a = labels
            .iter()
            .find(|l| l.robot_id == A.id)
            .expect("A's possession");
        assert!(!a.threat_at_start, "{a:?}");
        // Against an opponent fitted with M_enter 0.2 the same approach is no threat: 1.0 +
        // 0.2 · 1.0 = 1.2 < 1.3 (and C is beyond M_exit 0.5); the other opponents' entries
        // do not matter.
        let mut config = LabelConfig::default();
        for (team, m_enter) in [("blue", 0.2), ("yellow", 3.0)] {
            config.threat.insert(
                team.into(),
                crate::labels::ThreatParams {
                    m_enter,
                    m_exit_m: 0.5,
                },
            );
        }
        let labels = label_with(config, 3.0, |t| {
            let x = -1.0 + 2.0 * (t - go_s).clamp(0.0, kick_s - go_s);
            let mut b = robot(B, x, 0.0, 0.0);
            if (go_s..kick_s).contains(&t) {
                b.vel = Vector2::new(2.0, 0.0);
            }
            loose_ball_scene(t, kick_s, b, &[robot(C, 0.0, 1.3, -FRAC_PI_2)])
        });
        let b = labels.iter().find(|l| l.robot_id == B.id).expect("B");
        assert!(!b.threat_at_start, "{b:?}");
    }
}

/// Possessions that no frame lies within: labelled from the nearest frame, or listed.
#[cfg(test)]
mod between_frames {
    use super::*;
    use crate::events::{PossessionEnd, PossessionStart};
    use crate::world::{BallState, RefereeState, RobotState, Team, geometry::Division};

    const A: RobotKey = RobotKey {
        team: Team::Yellow,
        id: 1,
    };

    /// A frame at `t` with A holding the ball at the origin's front.
    fn frame(t: f64) -> Frame {
        Frame {
            log_time_ns: (t * 1e9).round() as i64,
            t_s: t,
            ball: Some(BallState {
                pos: Vector2::new(0.1115, 0.0),
                vel: Vector2::zeros(),
                height_m: None,
                apex_m: None,
                visible: true,
            }),
            robots: vec![RobotState {
                key: A,
                pos: Vector2::zeros(),
                theta_rad: 0.0,
                vel: Vector2::zeros(),
                omega_radps: 0.0,
                visible: true,
            }],
            referee: RefereeState {
                running: true,
                ..RefereeState::default()
            },
            geometry: Division::A.geometry(),
        }
    }

    fn possession(t_start_s: f64, t_end_s: f64) -> Possession {
        Possession {
            robot: A,
            t_start_s,
            t_end_s,
            log_time_start_ns: (t_start_s * 1e9).round() as i64,
            log_time_end_ns: (t_end_s * 1e9).round() as i64,
            start: PossessionStart::Collected,
            end: PossessionEnd::Lost,
            start_pos: Vector2::new(0.1115, 0.0),
            end_pos: Vector2::new(0.1115, 0.0),
            kick: None,
            taken_by: None,
        }
    }

    fn labeler() -> Labeler {
        Labeler::new("m", EventConfig::default(), LabelConfig::default())
    }

    #[test]
    fn a_possession_between_two_frames_keeps_its_times_and_is_labelled() {
        let mut labeler = labeler();
        for k in 0..=120 {
            labeler.push_frame(frame(f64::from(k) / 60.0));
        }
        // 1.005–1.010 s lies between the frames at 1.0 and 1.0167 s.
        labeler.push_event(&Event::Possession(possession(1.005, 1.010)));
        let labels = labeler.finish();
        assert!(labeler.unlabelled().is_empty());
        assert_eq!(labels.len(), 1);
        assert_eq!((labels[0].t_start_s, labels[0].t_end_s), (1.005, 1.010));
        assert_eq!(labels[0].robot_id, 1);
    }

    #[test]
    fn a_possession_no_frame_shows_is_listed_not_dropped() {
        let mut labeler = labeler();
        // Frames up to 1 s, then none until 3 s (a recording gap).
        for k in (0..=60).chain(180..=200) {
            labeler.push_frame(frame(f64::from(k) / 60.0));
        }
        labeler.push_event(&Event::Possession(possession(2.0, 2.05)));
        let labels = labeler.finish();
        assert!(labels.is_empty());
        assert_eq!(
            labeler.unlabelled(),
            &[Unlabelled {
                robot: A,
                t_start_s: 2.0,
                t_end_s: 2.05,
                reason: "no frame near it shows the ball and the robot",
            }]
        );
    }
}
