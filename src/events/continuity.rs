//! [`Continuity`]: what breaks the flow of play between two frames, so the event detector
//! never carries an event across it.
//!
//! - A **recording gap**: no frame with any state (ball or robot) for longer than
//!   [`EventConfig::recording_gap_s`], the world model's coasting limit. Whatever was open
//!   (a kick's flight, a possession) ends where the last state before the gap was seen, with
//!   the outcome `gap`; nothing is bridged, and the gap is listed ([`Continuity::gaps`]) so
//!   that `events` and `label` warn once per gap.
//! - The ball **unseen** for longer than the same limit while robots are seen: the ball's path
//!   since its last sighting is not drawn (no touch along it, no speed rise across it).
//! - A **referee command** change: every command given (a new command or counter) while the
//!   game runs is a restart (NORMAL_START → DIRECT_FREE means a foul the recorder may not show
//!   as a stop). A possession may start at a restart command only if the command was seen
//!   being given: not at the log's first frame, and not at the first frame after a gap, which
//!   both show play already under way.

use super::config::EventConfig;
use super::moment::Moment;
use crate::world::Frame;

/// A stretch without any state: the last state before it and when state came back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordingGap {
    /// The last frame with state before the gap (and where the ball was last seen).
    pub from: Moment,
    /// World time (s) of the first frame with state after it.
    pub to_s: f64,
}

impl RecordingGap {
    pub fn duration_s(&self) -> f64 {
        self.to_s - self.from.t_s
    }
}

/// What a frame broke.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Breaks {
    /// A recording gap ended at this frame.
    pub gap: Option<RecordingGap>,
    /// The ball reappeared after longer than the gap limit unseen (or after a gap).
    pub ball_path_broken: bool,
    /// The referee gave a command at this frame (not at the first frame, not across a gap).
    pub command_given: bool,
}

/// See the module documentation.
#[derive(Debug, Default)]
pub struct Continuity {
    last_state: Option<Moment>,
    last_ball_s: Option<f64>,
    command: Option<(i32, u32)>,
    /// The current command was seen being given (no gap since).
    command_seen_given: bool,
    gaps: Vec<RecordingGap>,
    gap_count: u64,
}

/// At most this many gaps are kept for warnings (one warning each); further ones are counted.
pub const MAX_KEPT_GAPS: usize = 100;

impl Continuity {
    /// The recording gaps met so far (the first [`MAX_KEPT_GAPS`]).
    pub fn gaps(&self) -> &[RecordingGap] {
        &self.gaps
    }

    /// How many recording gaps were met, including those not kept.
    pub fn gap_count(&self) -> u64 {
        self.gap_count
    }

    /// Whether the referee command in force was seen being given: a restart may then start
    /// a possession at it. Not at the log's first command, nor across a gap.
    pub fn command_seen_given(&self) -> bool {
        self.command_seen_given
    }

    /// Takes the next frame.
    pub fn push(&mut self, frame: &Frame, config: &EventConfig) -> Breaks {
        let t = frame.t_s;
        let mut breaks = Breaks::default();
        let has_state = frame.ball.is_some() || !frame.robots.is_empty();
        if has_state {
            if let Some(last) = self.last_state
                && t - last.t_s > config.recording_gap_s
            {
                let gap = RecordingGap {
                    from: last,
                    to_s: t,
                };
                breaks.gap = Some(gap);
                self.gap_count += 1;
                if self.gaps.len() < MAX_KEPT_GAPS {
                    self.gaps.push(gap);
                }
            }
            let ball = frame
                .ball
                .map(|b| b.pos)
                .or(self.last_state.map(|m| m.ball))
                .unwrap_or_default();
            self.last_state = Some(Moment {
                t_s: t,
                log_time_ns: frame.log_time_ns,
                ball,
            });
        }
        if frame.ball.is_some() {
            breaks.ball_path_broken = breaks.gap.is_some()
                || self
                    .last_ball_s
                    .is_some_and(|last| t - last > config.recording_gap_s);
            self.last_ball_s = Some(t);
        }
        let command = (frame.referee.command, frame.referee.command_counter);
        breaks.command_given = self.command.is_some_and(|c| c != command) && breaks.gap.is_none();
        if breaks.gap.is_some() {
            self.command_seen_given = false;
        }
        self.command_seen_given |= breaks.command_given;
        self.command = Some(command);
        breaks
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::scenes::{A, frame, robot};

    #[test]
    fn gaps_unseen_balls_and_commands() {
        let config = EventConfig::default();
        let mut continuity = Continuity::default();
        let at = |t: f64| frame(t, (0.0, 0.0, 0.0, 0.0), vec![robot(A, 1.0, 0.0, 0.0)], true);
        assert_eq!(continuity.push(&at(0.0), &config), Breaks::default());
        assert_eq!(continuity.push(&at(0.4), &config), Breaks::default());
        // 85 s without a frame.
        let breaks = continuity.push(&at(85.4), &config);
        let gap = breaks.gap.expect("a gap");
        assert_eq!((gap.from.t_s, gap.to_s), (0.4, 85.4));
        assert!(breaks.ball_path_broken && !breaks.command_given);
        // Frames without a ball or robots are no state: a gap, too.
        let mut empty = at(86.0);
        empty.ball = None;
        empty.robots.clear();
        assert_eq!(continuity.push(&empty, &config), Breaks::default());
        assert!(continuity.push(&at(86.5), &config).gap.is_some());
        // The ball unseen for 0.6 s while the robot is seen: no gap, but no path across.
        let mut hidden = at(86.7);
        hidden.ball = None;
        assert_eq!(continuity.push(&hidden, &config), Breaks::default());
        let breaks = continuity.push(&at(87.1), &config);
        assert!(breaks.gap.is_none() && breaks.ball_path_broken);
        // A new command (NORMAL_START → DIRECT_FREE_BLUE) is a restart.
        let mut free_kick = at(87.2);
        free_kick.referee.command = 9;
        free_kick.referee.command_counter = 1;
        assert!(!continuity.command_seen_given());
        assert!(continuity.push(&free_kick, &config).command_given);
        assert!(continuity.command_seen_given());
        assert_eq!(continuity.gap_count(), 2);
        assert_eq!(continuity.gaps().len(), 2);
    }

    use crate::events::scenes::{B, C, DT, kicks, possessions};
    use crate::events::{Event, EventDetector, KickOutcome, PossessionEnd, PossessionStart};

    /// Runs the detector over frames at 60 Hz at the times in `spans` (a gap between them).
    fn run_spans(spans: &[(f64, f64)], scene: impl Fn(f64) -> Frame) -> Vec<Event> {
        let mut detector = EventDetector::new(EventConfig::default());
        let mut out = Vec::new();
        for &(from, to) in spans {
            for k in (from / DT).round() as u32..=(to / DT).round() as u32 {
                detector.push(&scene(f64::from(k) * DT), &mut out);
            }
        }
        detector.finish(&mut out);
        out
    }

    #[test]
    fn an_85_s_gap_inside_a_pass_ends_it_as_gap_and_is_not_bridged() {
        // A kicks toward B (5 m away) at 0.5 s; the recording stops at 0.8 s and resumes at
        // 85.8 s with the ball resting on B's dribbler. C stands on the straight line between
        // the last ball position before the gap and the first after it.
        let ball = |t: f64| {
            if t < 0.5 {
                (0.1115, 0.0, 0.0, 0.0)
            } else if t < 1.0 {
                let tau = t - 0.5;
                (
                    0.1115 + 4.0 * tau - 1.5 * tau * tau,
                    0.0,
                    4.0 - 3.0 * tau,
                    0.0,
                )
            } else {
                (4.8885, 0.0, 0.0, 0.0)
            }
        };
        let events = run_spans(&[(0.0, 0.8), (85.8, 87.0)], |t| {
            frame(
                t,
                ball(t),
                vec![
                    robot(A, 0.0, 0.0, 0.0),
                    robot(B, 5.0, 0.0, std::f64::consts::PI),
                    robot(C, 3.0, 0.1, std::f64::consts::FRAC_PI_2),
                ],
                true,
            )
        });
        let kick = kicks(&events);
        assert_eq!(kick.len(), 1, "{events:?}");
        assert_eq!(
            (kick[0].outcome, kick[0].receiver),
            (KickOutcome::Gap, None)
        );
        assert!((kick[0].t_end_s - 0.8).abs() < 1e-9, "{}", kick[0].t_end_s);
        assert!(
            !events
                .iter()
                .any(|e| matches!(e, Event::Touch(touch) if touch.robot == C)),
            "a path drawn across the gap touched C: {events:?}"
        );
        let p = possessions(&events);
        let b = p.iter().find(|p| p.robot == B).expect("B's possession");
        assert_eq!(b.start, PossessionStart::Collected);
        assert!(b.t_start_s >= 85.8 - 1e-9, "{}", b.t_start_s);
    }

    #[test]
    fn an_85_s_gap_inside_a_possession_ends_it_as_gap() {
        let events = run_spans(&[(0.0, 1.0), (86.0, 87.0)], |t| {
            frame(
                t,
                (0.1115, 0.0, 0.0, 0.0),
                vec![robot(A, 0.0, 0.0, 0.0)],
                true,
            )
        });
        let p = possessions(&events);
        assert_eq!(p.len(), 2, "{p:?}");
        assert_eq!((p[0].robot, p[0].end), (A, PossessionEnd::Gap));
        assert!((p[0].t_end_s - 1.0).abs() < 1e-9);
        assert_eq!((p[1].robot, p[1].start), (A, PossessionStart::Collected));
        assert!(p[1].t_start_s >= 86.0 - 1e-9);
    }

    /// The ball rests at the origin; A starts 1.5 m away and drives onto it by 1.0 s.
    fn approach(t: f64, running: bool, command: i32) -> Frame {
        let x = -1.5 + (1.5 - 0.1115) * (t / 1.0).min(1.0);
        let mut f = frame(
            t,
            (0.0, 0.0, 0.0, 0.0),
            vec![robot(A, x, 0.0, 0.0)],
            running,
        );
        f.referee.command = command;
        f
    }

    #[test]
    fn the_logs_first_frame_is_no_restart() {
        // Already running at t = 0 (NORMAL_START = 2): A's possession starts when it gets
        // the ball, not at t = 0.
        let events = run_spans(&[(0.0, 2.0)], |t| approach(t, true, 2));
        let p = possessions(&events);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].start, PossessionStart::Collected);
        assert!(
            (p[0].t_start_s - 1.0).abs() <= DT + 1e-9,
            "{}",
            p[0].t_start_s
        );
        // A kickoff seen being given (HALT = 0 until 0.2 s, then NORMAL_START) is a restart.
        let events = run_spans(&[(0.0, 2.0)], |t| {
            approach(t, t >= 0.2, if t < 0.2 { 0 } else { 2 })
        });
        let p = possessions(&events);
        assert_eq!(p[0].start, PossessionStart::Restart);
        assert!((p[0].t_start_s - 0.2).abs() <= DT, "{}", p[0].t_start_s);
    }

    #[test]
    fn a_new_command_while_running_is_a_restart() {
        // A holds the ball under NORMAL_START; at 1.0 s the referee gives DIRECT_FREE_BLUE (9)
        // without a stop in between, A backs off and C takes the free kick at 1.5 s.
        let events = run_spans(&[(0.0, 2.0)], |t| {
            let free_kick = t >= 1.0 - 1e-9;
            let a_x = if free_kick { -0.6 } else { 0.0 };
            let c_x = if t < 1.5 { 1.0 } else { 0.223 };
            let mut f = frame(
                t,
                (0.1115, 0.0, 0.0, 0.0),
                vec![
                    robot(A, a_x, 0.0, 0.0),
                    robot(C, c_x, 0.0, std::f64::consts::PI),
                ],
                true,
            );
            f.referee.command = if free_kick { 9 } else { 2 };
            f.referee.command_counter = u32::from(free_kick);
            f
        });
        let p = possessions(&events);
        assert_eq!(p.len(), 2, "{p:?}");
        assert_eq!((p[0].robot, p[0].end), (A, PossessionEnd::Stopped));
        assert!((p[0].t_end_s - 1.0).abs() <= DT, "{}", p[0].t_end_s);
        assert_eq!((p[1].robot, p[1].start), (C, PossessionStart::Restart));
        assert!((p[1].t_start_s - 1.0).abs() <= DT, "{}", p[1].t_start_s);
    }
}
