//! [`Executor`]: one robot's skill execution, one [`Executor::tick`] per frame. Each tick it
//! reads contact (feedback or vision), runs the SDA on the frame, starts the chosen skill
//! afresh when the choice changes (a skill keeps its state while it stays chosen), runs it,
//! and watches for the end: a kick toward p_t after the kicker was armed finishes the job; a
//! failed skill is dropped so the next tick starts anew.

use nalgebra::Vector2;

use super::command::{RobotCommand, RobotFeedback};
use super::contact::{ContactTracker, Sensed};
use super::decide::{Target, decide};
use super::motion::{LastCommands, Ramp};
use super::params::ExecutorParams;
use super::planner::{Bounds, Obstacle, Planner};
use super::skills::{Running, Situation};
use super::status::{Failure, Progress, Status};
use crate::events::kinematics::ball_speed_after;
use crate::labels::Skill;
use crate::world::{BallState, Frame, RobotKey, RobotState};

/// See the module documentation.
#[derive(Clone, Debug)]
pub struct Executor {
    params: ExecutorParams,
    planner: Planner,
    running: Option<Running>,
    contact: ContactTracker,
    /// `dribbler_ball_contact` reported since the last tick.
    feedback: Option<bool>,
    last_tick_s: Option<f64>,
    /// The skill that last armed the kicker, and when.
    armed: Option<(Skill, f64)>,
    /// Set once the ball was kicked toward p_t: the job is done.
    kicked: Option<Skill>,
    /// Since when an opponent has been on the ball as well.
    contested_since_s: Option<f64>,
    obstacles: Vec<Obstacle>,
    /// Run this skill whatever the SDA picks (the paper's single-approach experiments, §4.2).
    only: Option<Skill>,
}

impl Executor {
    pub fn new(params: ExecutorParams) -> Executor {
        Executor {
            planner: Planner::new(params.planner),
            params,
            running: None,
            contact: ContactTracker::default(),
            feedback: None,
            last_tick_s: None,
            armed: None,
            kicked: None,
            contested_since_s: None,
            obstacles: Vec::new(),
            only: None,
        }
    }

    /// The executor running `only` (when given) instead of the SDA's choice except its Kick:
    /// the paper's experiments use one approach alone, kicking once aligned (§4.2). The
    /// decision is still computed and reported.
    pub fn with_only(mut self, only: Option<Skill>) -> Executor {
        self.only = only;
        self
    }

    pub fn params(&self) -> &ExecutorParams {
        &self.params
    }

    /// The skill running now, if any.
    pub fn skill(&self) -> Option<Skill> {
        self.running.as_ref().map(Running::skill)
    }

    /// Forgets the job (a new possession); the planner keeps its waypoint cache.
    pub fn reset(&mut self) {
        self.running = None;
        self.contact = ContactTracker::default();
        self.feedback = None;
        self.last_tick_s = None;
        self.armed = None;
        self.kicked = None;
        self.contested_since_s = None;
    }

    /// Takes the robot's feedback; its `dribbler_ball_contact`, where given, is used instead
    /// of the vision test at the next tick.
    pub fn feedback(&mut self, feedback: &RobotFeedback) {
        self.feedback = feedback.dribbler_ball_contact;
    }

    /// The kick speed (m/s) of a pass from `from` to `to`: `pass_speed_mps`, or with
    /// `kick.pass_arrival_speed_mps` the speed that brings the ball there at that speed under
    /// the frame's ball model (bisection: the speed on arrival rises with the kick speed).
    fn pass_speed(&self, frame: &Frame, from: Vector2<f64>, to: Vector2<f64>) -> f64 {
        let most = self.params.labels.pass_speed_mps;
        let Some(arrival) = self.params.kick.pass_arrival_speed_mps else {
            return most;
        };
        let distance = (to - from).norm();
        let model = &frame.geometry.ball_model;
        let on_arrival = |v: f64| ball_speed_after(model, v, distance).unwrap_or(0.0);
        let (mut low, mut high) = (arrival.min(most), most);
        if on_arrival(high) <= arrival {
            return high;
        }
        // 40 halvings of a few m/s: far below the kicker's 2 % spread.
        for _ in 0..40 {
            let mid = 0.5 * (low + high);
            if on_arrival(mid) > arrival {
                high = mid;
            } else {
                low = mid;
            }
        }
        high
    }

    /// One control step for `robot` to move the ball to `target` at time `now_s` (s, any
    /// clock that only moves forward); `last` holds the commands sent so far on that clock,
    /// where the acceleration limit starts.
    pub fn tick(
        &mut self,
        frame: &Frame,
        robot: RobotKey,
        target: Target,
        now_s: f64,
        last: &LastCommands,
    ) -> (RobotCommand, Status) {
        let period_s = self.period(now_s);
        let (Some(me), Some(ball)) = (frame.robot(robot), frame.ball.as_ref()) else {
            self.running = None;
            return (
                RobotCommand::stop(robot),
                Status {
                    decision: None,
                    skill: None,
                    progress: Progress::Failed(Failure::NotSeen),
                },
            );
        };
        let p_t = target.point(frame);
        if self.kicked.is_none() && self.kick_seen(ball, p_t, now_s) {
            self.kicked = self.armed.map(|(skill, _)| skill);
            self.running = None;
        }
        if let Some(skill) = self.kicked {
            return (
                RobotCommand::stop(robot),
                Status {
                    decision: None,
                    skill: Some(skill),
                    progress: Progress::Done,
                },
            );
        }
        let sensed = match self.feedback.take() {
            Some(contact) => Sensed::Feedback(contact),
            None => Sensed::Vision(self.params.robot.ball_on_dribbler(me, ball.pos)),
        };
        let contact = self.contact.update(
            sensed,
            ball.pos,
            now_s,
            &self.params.robot,
            &self.params.dribble,
        );
        let decision = decide(frame, me, ball, target, &self.params.labels);
        self.fill_obstacles(frame, robot);
        let s = Situation {
            frame,
            me,
            ball,
            target: p_t,
            kick_speed_mps: match target {
                Target::Point(p) => self.pass_speed(frame, ball.pos, p),
                Target::Goal(_) => self.params.kick.shot_speed_mps,
            },
            now_s,
            ramp: Ramp {
                from: last.from(me, now_s, &self.params.control),
                period_s,
            },
            contact,
            obstacles: &self.obstacles,
            bounds: Bounds::field(&frame.geometry, self.params.robot.radius_m),
            params: &self.params,
        };
        // A forced approach still kicks where the SDA would (aligned, E above δ).
        let skill = match (self.only, decision.skill) {
            (Some(_), Skill::Kick) | (None, _) => decision.skill,
            (Some(only), _) => only,
        };
        let running = match &mut self.running {
            Some(r) if r.skill() == skill => r,
            slot => slot.insert(Running::start(skill, &s)),
        };
        let (command, mut progress) = running.step(&s, &mut self.planner);
        let executed = running.executed();
        if command.kick_speed_mps > 0.0 {
            self.armed = Some((executed, now_s));
        }
        if progress == Progress::InProgress && self.stalemate(frame, me, ball, now_s) {
            progress = Progress::Failed(Failure::Blocked);
        }
        if matches!(progress, Progress::Failed(_)) {
            self.running = None;
        }
        (
            command,
            Status {
                decision: Some(decision),
                skill: Some(executed),
                progress,
            },
        )
    }

    /// The time since the last tick, or the nominal period.
    fn period(&mut self, now_s: f64) -> f64 {
        let control = self.params.control;
        let period = match self.last_tick_s {
            Some(last) if now_s > last => (now_s - last).min(control.max_period_s),
            _ => control.period_s,
        };
        self.last_tick_s = Some(now_s);
        period
    }

    /// Whether the ball is moving toward p_t fast, soon after this robot armed its kicker.
    fn kick_seen(&self, ball: &BallState, p_t: Vector2<f64>, now_s: f64) -> bool {
        let kick = &self.params.kick;
        let Some((_, armed_s)) = self.armed else {
            return false;
        };
        let speed = ball.vel.norm();
        now_s - armed_s <= kick.detect_window_s
            && speed >= kick.success_speed_mps
            && (p_t - ball.pos)
                .try_normalize(1e-9)
                .is_some_and(|d| ball.vel.dot(&d) / speed >= kick.success_cone_rad.cos())
    }

    /// Whether an opponent has been touching the ball (within its radius and the ball's) for
    /// `blocked_s` while this robot is on it too.
    fn stalemate(&mut self, frame: &Frame, me: &RobotState, ball: &BallState, now_s: f64) -> bool {
        let touch = frame.geometry.max_robot_radius_m + frame.geometry.ball_radius_m;
        let mine = (me.pos - ball.pos).norm() <= self.params.robot.touch_distance_m();
        let theirs = frame
            .team(me.key.team.opponent())
            .any(|o| (o.pos - ball.pos).norm() <= touch);
        if !(mine && theirs) {
            self.contested_since_s = None;
            return false;
        }
        now_s - *self.contested_since_s.get_or_insert(now_s) >= self.params.control.blocked_s
    }

    fn fill_obstacles(&mut self, frame: &Frame, robot: RobotKey) {
        let inflate = self.params.robot.radius_m + self.params.planner.clearance_m;
        self.obstacles.clear();
        self.obstacles.extend(
            frame
                .robots
                .iter()
                .filter(|r| r.key != robot)
                .map(|r| Obstacle {
                    centre: r.pos,
                    radius_m: frame.geometry.max_robot_radius_m + inflate,
                }),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::testkit::{ME, apply, frame, opponent, robot, v};

    const PASS: Target = Target::Point(Vector2::new(3.0, 0.0));

    fn first_tick(f: &Frame) -> (RobotCommand, Status) {
        Executor::new(ExecutorParams::default()).tick(f, ME, PASS, 0.0, &LastCommands::default())
    }

    fn skill_of(status: &Status) -> Skill {
        status.decision.expect("a decision").skill
    }

    #[test]
    fn aligned_with_an_open_pass_kicks() {
        // Behind the ball on the line to p_t, 0.1165 m from it (inside ε_d = 0.14).
        let f = frame(v(0.0, 0.0), vec![robot(ME, -0.1165, 0.0, 0.0)]);
        let (cmd, status) = first_tick(&f);
        let d = status.decision.unwrap();
        assert!(d.aligned && !d.threat && d.evaluation > 0.9, "{d:?}");
        assert_eq!(d.skill, Skill::Kick);
        assert_eq!(
            cmd.kick_speed_mps,
            ExecutorParams::default().labels.pass_speed_mps
        );
        assert_eq!(cmd.dribbler_speed_rpm, 0.0);
    }

    #[test]
    fn not_aligned_and_unthreatened_aligns_without_the_dribbler() {
        let f = frame(v(0.0, 0.0), vec![robot(ME, 0.0, -0.3, 1.57)]);
        let (cmd, status) = first_tick(&f);
        let d = status.decision.unwrap();
        assert!(!d.aligned && !d.threat, "{d:?}");
        assert_eq!(d.skill, Skill::AlignNonDribbling);
        assert_eq!((cmd.kick_speed_mps, cmd.dribbler_speed_rpm), (0.0, 0.0));
    }

    #[test]
    fn not_aligned_and_threatened_dribbles_and_rotates() {
        // An opponent 0.4 m behind the ball: inside M_exit (0.5 m), off the pass line.
        let f = frame(
            v(0.0, 0.0),
            vec![robot(ME, 0.0, -0.3, 1.57), opponent(4, -0.4, 0.0)],
        );
        let (cmd, status) = first_tick(&f);
        let d = status.decision.unwrap();
        assert!(!d.aligned && d.threat && d.evaluation > 0.1, "{d:?}");
        assert_eq!(d.skill, Skill::DribblingRotate);
        assert!(cmd.dribbler_speed_rpm > 0.0);
    }

    #[test]
    fn a_blocked_pass_dribbles_and_moves() {
        // An opponent on the pass line: E ≈ 0 ≤ δ, whatever A and P say.
        let f = frame(
            v(0.0, 0.0),
            vec![robot(ME, -0.1165, 0.0, 0.0), opponent(4, 1.5, 0.0)],
        );
        let (cmd, status) = first_tick(&f);
        let d = status.decision.unwrap();
        assert!(d.evaluation <= 0.1 && d.aligned, "{d:?}");
        assert_eq!(d.skill, Skill::DribblingMove);
        assert!(cmd.dribbler_speed_rpm > 0.0);
    }

    #[test]
    fn a_kick_toward_the_target_finishes_the_job() {
        let mut f = frame(v(0.0, 0.0), vec![robot(ME, -0.1165, 0.0, 0.0)]);
        let mut ex = Executor::new(ExecutorParams::default());
        let (cmd, status) = ex.tick(&f, ME, PASS, 0.0, &LastCommands::default());
        assert!(cmd.kick_speed_mps > 0.0 && status.progress == Progress::InProgress);
        // Next frame: the ball leaves at 4 m/s toward p_t.
        let ball = f.ball.as_mut().unwrap();
        ball.pos = v(0.07, 0.0);
        ball.vel = v(4.0, 0.0);
        for k in 1..4 {
            let (cmd, status) = ex.tick(&f, ME, PASS, k as f64 / 60.0, &LastCommands::default());
            assert_eq!(status.progress, Progress::Done);
            assert_eq!(status.skill, Some(Skill::Kick));
            assert_eq!(cmd, RobotCommand::stop(ME));
        }
        // A new job starts again.
        ex.reset();
        let (_, status) = ex.tick(&f, ME, PASS, 1.0, &LastCommands::default());
        assert_eq!(status.progress, Progress::InProgress);
    }

    #[test]
    fn a_ball_kicked_the_wrong_way_is_not_a_success() {
        let mut f = frame(v(0.0, 0.0), vec![robot(ME, -0.1165, 0.0, 0.0)]);
        let mut ex = Executor::new(ExecutorParams::default());
        ex.tick(&f, ME, PASS, 0.0, &LastCommands::default());
        f.ball.as_mut().unwrap().vel = v(0.0, 4.0);
        let (_, status) = ex.tick(&f, ME, PASS, 1.0 / 60.0, &LastCommands::default());
        assert_ne!(status.progress, Progress::Done);
    }

    #[test]
    fn a_frame_without_ball_or_robot_is_not_seen() {
        let mut f = frame(v(0.0, 0.0), vec![robot(ME, -0.1165, 0.0, 0.0)]);
        f.ball = None;
        let (cmd, status) = first_tick(&f);
        assert_eq!(status.progress, Progress::Failed(Failure::NotSeen));
        assert_eq!(cmd, RobotCommand::stop(ME));
        let f = frame(v(0.0, 0.0), vec![opponent(2, 1.0, 1.0)]);
        assert_eq!(
            first_tick(&f).1.progress,
            Progress::Failed(Failure::NotSeen)
        );
    }

    #[test]
    fn a_stalemate_on_the_ball_fails_as_blocked_after_one_second() {
        // Ball on the dribbler, an opponent's front on it from the other side.
        let f = frame(
            v(0.0, 0.0),
            vec![robot(ME, -0.0965, 0.0, 0.0), opponent(4, 0.1, 0.0)],
        );
        let mut ex = Executor::new(ExecutorParams::default());
        let mut blocked_at = None;
        for k in 0..90 {
            let t = k as f64 / 60.0;
            let (_, status) = ex.tick(&f, ME, PASS, t, &LastCommands::default());
            if status.progress == Progress::Failed(Failure::Blocked) {
                blocked_at = Some(t);
                break;
            }
            assert_eq!(status.progress, Progress::InProgress, "at {t}");
        }
        let t = blocked_at.expect("blocked");
        assert!((t - 1.0).abs() < 1.0 / 60.0 + 1e-9, "{t}");
    }

    #[test]
    fn feedback_overrides_the_vision_contact_test() {
        // The ball looks 0.5 m away, but the robot reports contact: D-R grabs, not approaches.
        let f = frame(
            v(0.0, 0.0),
            vec![robot(ME, 0.0, -0.5, 1.57), opponent(4, -0.4, 0.0)],
        );
        let mut ex = Executor::new(ExecutorParams::default());
        ex.feedback(&RobotFeedback {
            robot: ME,
            dribbler_ball_contact: Some(true),
        });
        let (cmd, status) = ex.tick(&f, ME, PASS, 0.0, &LastCommands::default());
        assert_eq!(skill_of(&status), Skill::DribblingRotate);
        // Holding still with the ball during the grab time.
        assert_eq!(
            crate::executor::motion::field_velocity(1.57, &cmd.motion).linear,
            Vector2::zeros()
        );
        // Without it, D-R drives to the ball.
        let (cmd, _) = first_tick(&f);
        assert!(
            crate::executor::motion::field_velocity(1.57, &cmd.motion)
                .linear
                .y
                > 0.0
        );
    }

    #[test]
    fn drives_a_perfect_robot_around_the_ball_to_a_kick() {
        // From in front of the ball, unthreatened: A-D circles, then K arms the kicker.
        let mut f = frame(v(0.0, 0.0), vec![robot(ME, 0.3, 0.05, 3.0)]);
        let mut ex = Executor::new(ExecutorParams::default());
        let touch = ex.params().robot.touch_distance_m();
        let dt = 1.0 / 60.0;
        let mut last = LastCommands::default();
        for k in 0..600 {
            let (cmd, status) = ex.tick(&f, ME, PASS, k as f64 * dt, &last);
            last.record(&f, &[cmd], k as f64 * dt);
            if cmd.kick_speed_mps > 0.0 {
                assert_eq!(skill_of(&status), Skill::Kick, "the SDA hands over to K");
                let me = f.robot(ME).unwrap();
                let ball = f.ball.unwrap().pos;
                assert!(me.pos.x < 0.0, "behind the ball: {me:?}");
                // The ball leaves toward p_t (+x) within what the aim tolerance allows: the
                // kicker along the heading plus the ball's velocity on the turning robot.
                let heading = Vector2::new(me.theta_rad.cos(), me.theta_rad.sin());
                let out = heading * cmd.kick_speed_mps
                    + crate::executor::skills::kick::ball_point_velocity(me, ball);
                let p = ex.params();
                let bound = (cmd.kick_speed_mps * p.kick.aim_tolerance_rad
                    / p.labels.pass_speed_mps)
                    .asin();
                let error = out.angle(&(Vector2::new(3.0, 0.0) - ball));
                assert!(error <= bound + 1e-9, "{error} > {bound}: {me:?}");
                return;
            }
            apply(&mut f, &cmd, dt);
            let gap = (f.robot(ME).unwrap().pos - f.ball.unwrap().pos).norm();
            assert!(gap > touch, "touched the ball at tick {k}");
        }
        panic!("never kicked");
    }

    #[test]
    fn a_forced_align_reports_k_while_it_drives_straight_in_and_a_d_while_it_circles() {
        let forced =
            || Executor::new(ExecutorParams::default()).with_only(Some(Skill::AlignNonDribbling));
        // 0.5 m behind the ball on the line to p_t (not aligned yet: beyond ε_d), facing it:
        // A-D runs and drives straight in, which is K's motion.
        let f = frame(v(0.0, 0.0), vec![robot(ME, -0.5, 0.0, 0.0)]);
        let (_, status) = forced().tick(&f, ME, PASS, 0.0, &LastCommands::default());
        assert_eq!(
            skill_of(&status),
            Skill::AlignNonDribbling,
            "the SDA's choice"
        );
        assert_eq!(status.skill, Some(Skill::Kick), "the maneuver executed");
        // In front of the ball: it has to go round it.
        let f = frame(v(0.0, 0.0), vec![robot(ME, 0.3, 0.05, 3.0)]);
        let (_, status) = forced().tick(&f, ME, PASS, 0.0, &LastCommands::default());
        assert_eq!(status.skill, Some(Skill::AlignNonDribbling));
    }
}
