//! [`PossessionTracker`]: per-robot possession segments. A robot gains possession when it gains
//! the ball on its dribbler and nobody has it, or takes it from the possessor; the possessor
//! keeps the ball while nobody else takes it (so a robot circling the resting ball still has
//! it) and loses it to a robot that holds it while the possessor does not, or holds it clearly
//! better. The first possession after a restart command starts at the command.

use super::config::EventConfig;
use super::contact::Contact;
use super::moment::Moment;
use super::types::{Event, Possession, PossessionEnd, PossessionStart};
use crate::world::{Frame, RobotKey, RobotState};

/// A possessor that is farther than this (m) from the ball no longer controls it: twice the
/// largest radius at which an align-non-dribbling robot circles the resting ball (0.24 m,
/// reference-log README), with margin.
const LOST_DISTANCE_M: f64 = 1.0;

#[derive(Clone, Debug)]
struct OpenPossession {
    robot: RobotKey,
    start: PossessionStart,
    from: Moment,
}

/// The open possession and the restart command waiting for its first possession.
#[derive(Debug, Default)]
pub struct PossessionTracker {
    open: Option<OpenPossession>,
    restart: Option<(f64, i64)>,
}

impl PossessionTracker {
    /// The game (re)started at `t`: the next collected ball is a possession from then.
    pub fn restart_at(&mut self, t_s: f64, log_time_ns: i64) {
        self.restart = Some((t_s, log_time_ns));
    }

    /// Forgets the pending restart (a stoppage).
    pub fn clear_restart(&mut self) {
        self.restart = None;
    }

    /// Ends the open possession, if any, at `at`.
    pub fn close(
        &mut self,
        at: Moment,
        end: PossessionEnd,
        kick: Option<usize>,
        taken_by: Option<RobotKey>,
        out: &mut Vec<Event>,
    ) {
        if let Some(open) = self.open.take() {
            out.push(Event::Possession(Possession {
                robot: open.robot,
                t_start_s: open.from.t_s,
                t_end_s: at.t_s.max(open.from.t_s),
                log_time_start_ns: open.from.log_time_ns,
                log_time_end_ns: at.log_time_ns.max(open.from.log_time_ns),
                start: open.start,
                end,
                start_pos: open.from.ball,
                end_pos: at.ball,
                kick,
                taken_by,
            }));
        }
    }

    /// Opens a possession for `robot` at `at` (or at the pending restart command).
    pub fn open(&mut self, robot: RobotKey, at: Moment, start: PossessionStart) {
        let (from, start) = match self.restart.take() {
            Some((t_s, log_time_ns)) if start == PossessionStart::Collected => (
                Moment {
                    t_s,
                    log_time_ns,
                    ball: at.ball,
                },
                PossessionStart::Restart,
            ),
            _ => (at, start),
        };
        self.open = Some(OpenPossession { robot, start, from });
    }

    /// `kicker` kicked at `at` (kick number `index`): whoever had the ball loses it to the
    /// kicker, whose possession ends with the kick.
    pub fn kicked_by(&mut self, kicker: RobotKey, at: Moment, index: usize, out: &mut Vec<Event>) {
        match &self.open {
            Some(open) if open.robot == kicker => {}
            Some(open) => {
                let end = if open.robot.team == kicker.team {
                    PossessionEnd::Lost
                } else {
                    PossessionEnd::Stolen
                };
                let start = if end == PossessionEnd::Stolen {
                    PossessionStart::Stolen
                } else {
                    PossessionStart::Collected
                };
                self.close(at, end, None, Some(kicker), out);
                self.open(kicker, at, start);
            }
            None => self.open(kicker, at, PossessionStart::Collected),
        }
        self.close(at, PossessionEnd::Kick, Some(index), None, out);
    }

    /// Takes the contacts of a frame with no ball in flight.
    pub fn update(
        &mut self,
        frame: &Frame,
        found: &[Contact],
        at: Moment,
        config: &EventConfig,
        out: &mut Vec<Event>,
    ) {
        // The robot holding the ball best among those that could gain it.
        let gaining = |except: Option<RobotKey>| {
            found
                .iter()
                .filter(|c| c.holds_to_gain && Some(c.robot) != except)
                .min_by(|a, b| a.dribbler_gap_m.total_cmp(&b.dribbler_gap_m))
                .copied()
        };
        let Some(open) = &self.open else {
            if let Some(first) = gaining(None) {
                self.open(first.robot, at, PossessionStart::Collected);
            }
            return;
        };
        let holder = open.robot;
        let own = found
            .iter()
            .find(|c| c.robot == holder && c.holds_to_keep)
            .copied();
        let takeover = gaining(Some(holder)).filter(|other| match own {
            None => true,
            Some(own) => other.dribbler_gap_m + config.takeover_margin_m < own.dribbler_gap_m,
        });
        if let Some(other) = takeover {
            let stolen = other.robot.team != holder.team;
            let (end, start) = if stolen {
                (PossessionEnd::Stolen, PossessionStart::Stolen)
            } else {
                (PossessionEnd::Lost, PossessionStart::Collected)
            };
            self.close(at, end, None, Some(other.robot), out);
            self.open(other.robot, at, start);
            return;
        }
        if own.is_none()
            && frame
                .robot(holder)
                .is_some_and(|r: &RobotState| (r.pos - at.ball).norm() > LOST_DISTANCE_M)
        {
            self.close(at, PossessionEnd::Lost, None, None, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use crate::events::scenes::{A, B, C, DT, frame, kicks, possessions, robot, run};
    use crate::events::{PossessionEnd, PossessionStart};

    #[test]
    fn two_robots_on_the_ball_then_one_takes_it() {
        // A holds the ball; from 0.5 s opponent C presses into it from the front (both touch);
        // at 1.0 s A backs off and C keeps the ball.
        let events = run(1.6, |t| {
            let a_x = if t < 1.0 { 0.0 } else { -0.5 * (t - 1.0) };
            let c_x = if t < 0.5 { 0.6 } else { 0.223 };
            frame(
                t,
                (0.1115, 0.0, 0.0, 0.0),
                vec![
                    robot(A, a_x, 0.0, 0.0),
                    robot(C, c_x, 0.0, std::f64::consts::PI),
                ],
                true,
            )
        });
        assert!(kicks(&events).is_empty());
        let p = possessions(&events);
        assert_eq!(p.len(), 2, "{p:?}");
        assert_eq!(
            (p[0].robot, p[0].end, p[0].taken_by),
            (A, PossessionEnd::Stolen, Some(C))
        );
        // A keeps the ball while both hold it equally, loses it once it backs off beyond its keep
        // margin (0.03 m at 0.5 m/s: 60 ms after 1.0 s).
        assert!(p[0].t_end_s > 1.0 && p[0].t_end_s < 1.1, "{}", p[0].t_end_s);
        assert_eq!(
            (p[1].robot, p[1].start, p[1].end),
            (C, PossessionStart::Stolen, PossessionEnd::Stopped)
        );
    }

    #[test]
    fn a_ball_dribbled_then_released_stays_in_possession() {
        // A drives with the ball at 1 m/s for 1 s, then stops and backs off 0.2 m, then
        // teammate B collects the resting ball at 3 s.
        let events = run(3.5, |t| {
            let x = t.min(1.0);
            let back = if t > 1.2 {
                (0.5 * (t - 1.2)).min(0.2)
            } else {
                0.0
            };
            let moving = t < 1.0;
            let ball_x = x + 0.1115;
            let mut a = robot(A, x - back, 0.0, 0.0);
            a.vel = Vector2::new(if moving { 1.0 } else { 0.0 }, 0.0);
            let b_x = if t < 3.0 {
                ball_x + 1.5
            } else {
                ball_x + 0.1115
            };
            frame(
                t,
                (ball_x, 0.0, if moving { 1.0 } else { 0.0 }, 0.0),
                vec![a, robot(B, b_x, 0.0, std::f64::consts::PI)],
                true,
            )
        });
        assert!(
            kicks(&events).is_empty(),
            "a dribble and a release are no kick"
        );
        let p = possessions(&events);
        assert_eq!(
            (p[0].robot, p[0].end, p[0].taken_by),
            (A, PossessionEnd::Lost, Some(B))
        );
        assert!(
            (p[0].t_end_s - 3.0).abs() <= DT + 1e-9,
            "A kept the ball until B took it: {}",
            p[0].t_end_s
        );
    }
}
