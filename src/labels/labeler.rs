//! [`Labeler`]: labels every possession as the event detector settles it, from the frames it
//! spanned. Push frames and events in order; frames are kept only for the last
//! [`FRAME_BUFFER_S`] seconds, so memory stays bounded whatever the length of the match.
//!
//! A possession that begins and ends between two frames (a one-touch redirect, a kick
//! back-dated before the frame that saw the gain) keeps its start and end and is labelled
//! from the nearest frame; one that no frame within [`NEAREST_FRAME_S`] shows is never
//! dropped silently: it is listed in [`Labeler::unlabelled`].

use std::collections::VecDeque;

use nalgebra::Vector2;

use super::config::LabelConfig;
use super::evaluation::{evaluate_pass, evaluate_shot};
use super::maneuver::{classify, features};
use super::predicates::{aligned, possession_threat};
use super::row::{PossessionLabel, Side, Skill};
use super::sda;
use crate::events::field::attacked_goal_sign;
use crate::events::{Event, EventConfig, Kick, KickTarget, Possession};
use crate::world::{Frame, RobotKey, Team};

/// How many seconds of frames are kept for possessions still open. Longer than any possession
/// the league's rules allow without a kick (the ball may not be held for long).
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

/// The target p_t of a possession.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Target {
    /// A teammate (its position frame by frame).
    Teammate(RobotKey),
    /// The goal at x with this sign.
    Goal(f64),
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
        self.frames.push_back(frame);
    }

    /// Takes a settled event.
    pub fn push_event(&mut self, event: &Event) {
        match event {
            Event::Possession(possession) => {
                let frames = self.frames_of(possession);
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
                if let Some(i) = self
                    .pending
                    .iter()
                    .position(|p| p.possession.kick == Some(kick.index))
                {
                    let pending = self.pending.swap_remove(i);
                    self.add_label(&pending.possession, &pending.frames, Some(kick));
                }
            }
            Event::Touch(_) => {}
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

    /// The frames a possession spans that show the ball and the possessor; for a possession
    /// between two frames, the nearest such frame within [`NEAREST_FRAME_S`].
    fn frames_of(&self, possession: &Possession) -> Vec<Frame> {
        let usable = |f: &&Frame| f.ball.is_some() && f.robot(possession.robot).is_some();
        let within: Vec<Frame> = self
            .frames
            .iter()
            .filter(|f| f.t_s >= possession.t_start_s - 1e-9 && f.t_s <= possession.t_end_s + 1e-9)
            .filter(usable)
            .cloned()
            .collect();
        if !within.is_empty() {
            return within;
        }
        let off = |f: &Frame| {
            (possession.t_start_s - f.t_s)
                .max(f.t_s - possession.t_end_s)
                .max(0.0)
        };
        self.frames
            .iter()
            .filter(usable)
            .filter(|f| off(f) <= NEAREST_FRAME_S)
            .min_by(|a, b| off(a).total_cmp(&off(b)))
            .cloned()
            .into_iter()
            .collect()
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
    /// best-evaluated teammate or the attacked goal.
    fn best_target(&self, robot: RobotKey, frame: &Frame) -> Target {
        let goal = attacked_goal_sign(robot.team, &frame.referee).unwrap_or(1.0);
        let mut best = (
            Target::Goal(goal),
            evaluate_shot(frame, robot, goal, &self.config),
        );
        for mate in frame.team(robot.team).filter(|r| r.key != robot) {
            let e = evaluate_pass(frame, robot, mate.pos, &self.config);
            if e > best.1 {
                best = (Target::Teammate(mate.key), e);
            }
        }
        best.0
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
        let mut choices = Vec::with_capacity(with_ball.len());
        let mut threat_any = false;
        let mut per_frame = Vec::with_capacity(with_ball.len());
        for frame in &with_ball {
            let (Some(ball), Some(state)) = (frame.ball, frame.robot(robot)) else {
                continue;
            };
            let d_rho = (state.pos - ball.pos).norm();
            let d_t = frame
                .team(robot.team.opponent())
                .map(|r| (r.pos - ball.pos).norm())
                .fold(f64::INFINITY, f64::min);
            let threat = possession_threat(d_rho, d_t, config.m_enter, config.m_exit_m);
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
        let ball_start = start.ball.map_or(possession.start_pos, |b| b.pos);
        let side = match attacked_goal_sign(robot.team, &start.referee) {
            Some(sign) if ball_start.x * sign < 0.0 => Side::Defensive,
            _ => Side::Offensive,
        };
        let team = match robot.team {
            Team::Yellow => &start.referee.yellow_name,
            Team::Blue => &start.referee.blue_name,
        };
        let team = if team.is_empty() {
            robot.team.name().to_owned()
        } else {
            team.clone()
        };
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
            kick_target: kick
                .map(|k| match k.target {
                    KickTarget::Pass => "pass",
                    KickTarget::Shot => "shot",
                    KickTarget::Clear => "clear",
                })
                .unwrap_or_default()
                .to_owned(),
            receiver_team: receiver
                .map(|r| r.team.name().to_owned())
                .unwrap_or_default(),
            receiver_id: receiver.map(|r| r.id),
            x_start_m: ball_start.x,
            y_start_m: ball_start.y,
            x_end_m: possession.end_pos.x,
            y_end_m: possession.end_pos.y,
            side,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::{PossessionEnd, PossessionStart};
    use crate::world::{BallState, RefereeState, RobotState, geometry::Division};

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
