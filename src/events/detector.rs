//! [`EventDetector`]: a push-based state machine over frames that wires the detectors of this
//! module together: touches ([`super::touch`]), kicks ([`super::kick`]) and their targets
//! ([`super::kick_target`]), the ball's path and its outcome ([`super::flight`]) and per-robot
//! possession segments ([`super::possession`]).
//!
//! Per frame, while the game runs:
//! 1. the ball leaving the field ends the possession (`out`) and the ball's path (`out`,
//!    `goal` or `missed`);
//! 2. a kick ends the path in flight (a one-touch redirect) and the kicker's possession, and
//!    starts a new path;
//! 3. otherwise contacts (touch along the ball's path since the last frame, or the ball on the
//!    dribbler) are reported as touches, resolve a ball in flight (the first toucher other
//!    than the kicker is the receiver) and, with no ball in flight, move the possession.
//!
//! A stoppage, a new referee command while the game runs and a recording gap
//! ([`super::continuity`]) end whatever is open; after a gap or at the log's first frame play
//! is already under way, so no possession is dated back to a restart command then.

use nalgebra::Vector2;

use super::config::EventConfig;
use super::contact::ball_contacts;
use super::continuity::{Continuity, RecordingGap};
use super::field::is_out;
use super::flight::{Flight, FlightStep, reception_start};
use super::kick::{KickDetector, KickStart};
use super::moment::Moment;
use super::possession::PossessionTracker;
use super::touch::TouchTracker;
use super::types::{Event, Kick, KickOutcome, KickTarget, PossessionEnd};
use crate::world::Frame;

/// See the module documentation.
#[derive(Debug)]
pub struct EventDetector {
    config: EventConfig,
    previous_ball: Option<Vector2<f64>>,
    kick_detector: KickDetector,
    kicks: usize,
    possession: PossessionTracker,
    flight: Option<Flight>,
    touches: TouchTracker,
    running: bool,
    ball_out: bool,
    last_frame: Option<(f64, i64)>,
    continuity: Continuity,
}

impl EventDetector {
    pub fn new(config: EventConfig) -> Self {
        EventDetector {
            config,
            previous_ball: None,
            kick_detector: KickDetector::default(),
            kicks: 0,
            possession: PossessionTracker::default(),
            flight: None,
            touches: TouchTracker::default(),
            running: false,
            ball_out: false,
            last_frame: None,
            continuity: Continuity::default(),
        }
    }

    /// Takes the next frame; settled events are appended to `out`.
    pub fn push(&mut self, frame: &Frame, out: &mut Vec<Event>) {
        let t = frame.t_s;
        let ns = frame.log_time_ns;
        self.last_frame = Some((t, ns));
        let ball_pos = frame.ball.map(|b| b.pos);
        let breaks = self.continuity.push(frame, &self.config);
        if let Some(gap) = breaks.gap {
            self.stop_all(gap.from, PossessionEnd::Gap, KickOutcome::Gap, out);
            self.running = false;
        }
        if breaks.ball_path_broken {
            self.reset_motion(None);
        }
        if !frame.referee.running {
            // Play stopped on the frame the ball left the field (a game controller that sends
            // its STOP at once): the ball's leaving ended the kick and the possession, as
            // when the STOP comes frames later.
            if self.running
                && let Some(ball) = frame.ball
                && is_out(ball.pos, &frame.geometry)
            {
                self.ball_left_field(frame, ball.pos, out);
            }
            if self.running {
                let at = moment(t, ns, ball_pos);
                self.stop_all(at, PossessionEnd::Stopped, KickOutcome::Stopped, out);
            }
            self.running = false;
            self.reset_motion(ball_pos);
            return;
        }
        if self.running && breaks.command_given {
            let at = moment(t, ns, ball_pos.or(self.previous_ball));
            self.stop_all(at, PossessionEnd::Stopped, KickOutcome::Stopped, out);
            self.running = false;
        }
        if !self.running {
            self.running = true;
            if self.continuity.command_seen_given() {
                self.possession.restart_at(t, ns);
            }
        }
        let Some(ball) = frame.ball else {
            return;
        };
        let at = Moment {
            t_s: t,
            log_time_ns: ns,
            ball: ball.pos,
        };
        // 1. Out of the field.
        if is_out(ball.pos, &frame.geometry) {
            self.ball_left_field(frame, ball.pos, out);
            self.reset_motion(Some(ball.pos));
            return;
        }
        self.ball_out = false;
        // 2. Kicks.
        if let Some(start) = self.kick_detector.push(frame, &ball, &self.config) {
            self.kick(frame, start, out);
            self.previous_ball = Some(ball.pos);
            return;
        }
        // 3. Contacts.
        let found = ball_contacts(
            &frame.robots,
            &ball,
            self.previous_ball,
            &frame.geometry,
            &self.config,
        );
        self.touches.push(&found, at, out);
        if let Some(mut flight) = self.flight.take() {
            match flight.step(frame, &found, at, ball.vel.norm(), &self.config) {
                FlightStep::Flying => self.flight = Some(flight),
                FlightStep::Received(robot, since) => {
                    let start = reception_start(flight.kick(), robot);
                    out.push(Event::Kick(flight.received(
                        robot,
                        since,
                        frame,
                        &self.config,
                    )));
                    self.possession.open(robot, since, start);
                }
                FlightStep::Rested => {
                    out.push(Event::Kick(flight.rested(at, frame, &self.config)));
                }
            }
        }
        if self.flight.is_none() && !self.kick_detector.is_pending() {
            self.possession.update(frame, &found, at, &self.config, out);
        }
        self.previous_ball = Some(ball.pos);
    }

    /// The recording gaps met so far (the first [`super::continuity::MAX_KEPT_GAPS`]), for
    /// one warning each.
    pub fn gaps(&self) -> &[RecordingGap] {
        self.continuity.gaps()
    }

    /// How many recording gaps were met.
    pub fn gap_count(&self) -> u64 {
        self.continuity.gap_count()
    }

    /// Ends whatever is open at the end of the input.
    pub fn finish(&mut self, out: &mut Vec<Event>) {
        if let Some((t, ns)) = self.last_frame {
            let at = moment(t, ns, self.previous_ball);
            self.stop_all(at, PossessionEnd::Stopped, KickOutcome::Stopped, out);
        }
    }

    /// The ball is out of the field on this frame: on the first such frame the open kick and
    /// possession end there.
    fn ball_left_field(&mut self, frame: &Frame, ball: Vector2<f64>, out: &mut Vec<Event>) {
        if self.ball_out {
            return;
        }
        self.ball_out = true;
        // A kick whose ball left the field before it could be confirmed.
        if let Some(start) = self.kick_detector.take_pending(&self.config) {
            self.kick(frame, start, out);
        }
        let outcome = self.flight.as_mut().map_or(KickOutcome::Out, |f| {
            f.left_field(ball, frame, &self.config)
        });
        let at = moment(frame.t_s, frame.log_time_ns, Some(ball));
        self.stop_all(at, PossessionEnd::Out, outcome, out);
    }

    fn reset_motion(&mut self, ball: Option<Vector2<f64>>) {
        self.previous_ball = ball;
        self.kick_detector.reset();
        self.touches.clear();
    }

    fn stop_all(
        &mut self,
        at: Moment,
        end: PossessionEnd,
        outcome: KickOutcome,
        out: &mut Vec<Event>,
    ) {
        self.possession.close(at, end, None, None, out);
        if let Some(flight) = self.flight.take() {
            out.push(Event::Kick(flight.ended(outcome, at, &self.config)));
        }
        self.possession.clear_restart();
    }

    fn kick(&mut self, frame: &Frame, start: KickStart, out: &mut Vec<Event>) {
        let kicker = start.kicker;
        let at = start.at;
        // A ball still in flight was taken by the kicker (a one-touch redirect), or received
        // by it and kicked on before the reception's hold was over: received at its first
        // touch then.
        if let Some(flight) = self.flight.take() {
            let possession_start = reception_start(flight.kick(), kicker);
            let received = flight.gained_by(kicker).unwrap_or(at);
            out.push(Event::Kick(flight.received(
                kicker,
                received,
                frame,
                &self.config,
            )));
            self.possession.open(kicker, received, possession_start);
        }
        let index = self.kicks;
        self.kicks += 1;
        self.possession.kicked_by(kicker, at, index, out);
        let speed = start.vel.norm();
        let direction = start.vel / speed;
        // The target is decided once the first part of the path has been seen.
        let kick = Kick {
            index,
            t_s: at.t_s,
            log_time_ns: at.log_time_ns,
            kicker,
            pos: at.ball,
            speed_mps: speed,
            direction_rad: direction.y.atan2(direction.x),
            target: KickTarget::Clear,
            intended_receiver: None,
            outcome: KickOutcome::Stopped,
            receiver: None,
            t_end_s: at.t_s,
            end_pos: at.ball,
            chipped: None,
        };
        self.flight = Some(Flight::new(kick, frame));
    }
}

/// A moment with the ball where it was last seen (the origin when it never was).
fn moment(t_s: f64, log_time_ns: i64, ball: Option<Vector2<f64>>) -> Moment {
    Moment {
        t_s,
        log_time_ns,
        ball: ball.unwrap_or_else(Vector2::zeros),
    }
}

#[cfg(test)]
mod tests {
    use crate::events::scenes::{A, frame, kicked_ball, kicks, possessions, robot, run};
    use crate::events::{KickOutcome, PossessionEnd};

    #[test]
    fn a_ball_out_on_the_frame_play_stops_ended_out() {
        // A kicks along +y from (0, 4.4) at 3 m/s: the touch line of a Div A field is at
        // 4.5 m, and the game controller's STOP arrives on the first frame with the ball out.
        let events = run(1.2, |t| {
            let y = if t < 0.5 {
                4.4115
            } else {
                4.4115 + 3.0 * (t - 0.5)
            };
            let v = if t < 0.5 { 0.0 } else { 3.0 };
            let running = y <= 4.5 + 0.0215;
            frame(
                t,
                (0.0, y, 0.0, v),
                vec![robot(A, 0.0, 4.3, std::f64::consts::FRAC_PI_2)],
                running,
            )
        });
        let kick = kicks(&events);
        assert_eq!(kick.len(), 1, "{events:?}");
        assert_eq!(kick[0].outcome, KickOutcome::Out);
        assert!(kick[0].end_pos.y > 4.5 + 0.0215);
        // A's possession ended with its kick, not with the stop.
        let possession = possessions(&events);
        assert_eq!(possession.len(), 1, "{events:?}");
        assert_eq!(possession[0].end, PossessionEnd::Kick);
    }

    #[test]
    fn a_kick_during_a_stoppage_is_no_event() {
        let events = run(1.5, |t| {
            frame(t, kicked_ball(t), vec![robot(A, 0.0, 0.0, 0.0)], false)
        });
        assert!(events.is_empty(), "{events:?}");
    }
}
