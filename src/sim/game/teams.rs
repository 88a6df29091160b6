//! Both teams of a free-play game on the executor. Each tick, per team: the *ball team* (the
//! one whose nearest robot is nearer the ball, with hysteresis; the restart's team while a
//! restart is being taken) plays its robot nearest the ball on the SDA toward the best-rated
//! target (a pass to a teammate or a shot), and its other field robots get open; the other
//! team presses the ball with its nearest robot (the paper's *Clear ball* in its own half,
//! *Drive to ball* in the opponent's) and marks the ball team's receivers with the rest. Each
//! goalkeeper stays between the ball and its goal, and plays the ball on the SDA when it rests
//! in its own defence area. During a stoppage every robot takes its restart spot (the SSL
//! rules' kick-off formation, 0.5 m from the ball at free kicks).

use std::collections::BTreeMap;

use nalgebra::Vector2;
use serde::Serialize;

use super::referee::Restart;
use crate::events::contact::distance_to_segment;
use crate::executor::behaviour::{self, Area};
use crate::executor::motion::{LastCommands, Ramp};
use crate::executor::{Executor, ExecutorParams, Progress, RobotCommand, Target};
use crate::labels::Skill;
use crate::labels::evaluation::{Target as PassTarget, best_target};
use crate::sim::episode::mix;
use crate::sim::policy::ProgressLabel;
use crate::world::{Frame, Geometry, RobotKey, RobotState, Team};

/// Robots per team: Division B's 6 (the rules' maximum there), id 0 the goalkeeper.
pub const ROBOTS_PER_TEAM: u32 = 6;
/// The goalkeeper's id in both teams.
pub const GOALKEEPER_ID: u32 = 0;
/// The ball team changes only when the other team's nearest robot is this much nearer the
/// ball (m). 0.1: about a robot radius, more than vision noise and a tick's motion (5 cm at
/// 3 m/s), so two robots racing side by side do not swap roles every frame.
const BALL_TEAM_MARGIN_M: f64 = 0.1;
/// Distance (m) every robot keeps from the ball during STOP and from a free kick's ball until
/// it is in play: the rules' 0.5 m, plus 0.1 m for the drive's control error.
const KEEP_AWAY_M: f64 = 0.6;
/// A restart's ball is in play once it moved this far (m) from its spot: the rules' 0.05 m.
const IN_PLAY_M: f64 = 0.05;
/// How far behind the ball (m, centre to ball) a restart's kicker waits: robot radius + ball
/// radius + 0.14 m, so it can line up without touching the ball early.
const KICKER_WAIT_M: f64 = 0.25;
/// A marker's spot, on the line from its opponent to the ball (m from the opponent). 0.4:
/// two robot diameters, in the pass lane without colliding with the robot it marks.
const MARK_DISTANCE_M: f64 = 0.4;
/// The goalkeeper's spot, from the goal's centre toward the ball (m). 0.35: inside the
/// 1 m deep defence area, close enough to the line to cover the 1 m goal mouth.
const KEEPER_DISTANCE_M: f64 = 0.35;
/// How often (s) a receiver re-chooses its open spot. 0.1: the world model's 10 Hz referee
/// rate and the experiments' decisions change no faster than the ball moves a few cm.
const OPEN_SPOT_PERIOD_S: f64 = 0.1;
/// Half size (m) of a receiver's get-open area around its base spot (1.2 × 1.2 m areas).
const OPEN_AREA_HALF_M: f64 = 0.6;
/// Margin (m) of the get-open areas from the field lines: the rules' 0.3 m run-off is where
/// balls go out, so receivers stay a robot diameter inside the lines.
const OPEN_AREA_INSET_M: f64 = 0.3;
/// A kicked ball slower than this (m/s) is no longer a pass: the executor's own kick-success
/// speed (`kick.success_speed_mps`), as in the experiments' policy.
fn pass_died(frame: &Frame, params: &ExecutorParams) -> bool {
    frame
        .ball
        .is_some_and(|b| b.vel.norm() < params.kick.success_speed_mps)
}

/// What a robot was doing at a tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Behaviour {
    /// The executor's SDA and skills.
    Sda,
    /// The paper's *Clear ball*.
    ClearBall,
    /// The paper's *Drive to ball*.
    DriveToBall,
    GetOpen,
    Mark,
    Keep,
    /// Taking its restart spot during a stoppage.
    RestartSpot,
}

/// What the kick a robot is preparing is meant for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Intent {
    Pass { receiver: RobotKey },
    Shot,
    Clear,
}

/// One ball-playing robot's decision at one tick (SDA, Clear ball, Drive to ball), as the
/// recording's decisions channel carries it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GameDecision {
    /// Simulated time of the tick (s).
    pub t_s: f64,
    pub robot: RobotKey,
    pub behaviour: Behaviour,
    /// What a kick would be for (SDA: its target; Clear ball: a clear).
    pub intent: Option<Intent>,
    /// The skill that produced the command (SDA only).
    pub skill: Option<Skill>,
    /// The SDA's choice and its inputs E(p_t), A, P this tick (SDA only).
    pub chosen: Option<Skill>,
    pub evaluation: Option<f64>,
    pub aligned: Option<bool>,
    pub threat: Option<bool>,
    pub progress: Option<ProgressLabel>,
}

/// What the teams need of the referee besides the frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefereeView {
    /// Robots take restart spots (STOP, half-time).
    pub stopped: bool,
    /// The restart being prepared or taken.
    pub restart: Option<Restart>,
    /// Which team defends the positive half.
    pub positive_half: Team,
}

/// The sign of x toward the goal `team` attacks.
pub fn attack_sign(team: Team, positive_half: Team) -> f64 {
    if team == positive_half { -1.0 } else { 1.0 }
}

/// An SDA job: the robot's executor and its target.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Aim {
    Pass(RobotKey),
    Shot,
}

/// The kick-off formation (rules: every robot in its own half, the defenders outside the
/// centre circle, 0.5 m): (x, y) for ids 1–5 with the team attacking +x; the first spot is the
/// kicker's (or the nearest defender's) at the centre circle.
const KICKOFF_SPOTS: [(f64, f64); 5] = [
    (-KICKER_WAIT_M, 0.0),
    (-1.0, 1.2),
    (-1.0, -1.2),
    (-2.2, 0.8),
    (-2.2, -0.8),
];
/// The defending team's first spot, outside the centre circle (0.5 m + 0.3 m).
const KICKOFF_DEFENDER_X_M: f64 = -0.8;

/// Where `robot` stands for a kick-off (`kicking` its team's), `positive_half` defending +x.
pub fn kickoff_spot(
    robot: RobotKey,
    kicking: Team,
    positive_half: Team,
    geometry: &Geometry,
) -> (Vector2<f64>, f64) {
    let s = attack_sign(robot.team, positive_half);
    let heading = if s > 0.0 { 0.0 } else { std::f64::consts::PI };
    if robot.id == GOALKEEPER_ID {
        return (
            Vector2::new(-s * (geometry.field_length_m / 2.0 - 0.2), 0.0),
            heading,
        );
    }
    let (mut x, y) = KICKOFF_SPOTS[((robot.id - 1) as usize) % KICKOFF_SPOTS.len()];
    if robot.id == 1 && robot.team != kicking {
        x = KICKOFF_DEFENDER_X_M;
    }
    (Vector2::new(s * x, y), heading)
}

/// Both teams' brains.
#[derive(Debug)]
pub struct Teams {
    /// Each team's executor constants (they differ in the motion limits when one team is
    /// faster, [`super::lineup`]).
    params: BTreeMap<Team, ExecutorParams>,
    executors: BTreeMap<RobotKey, Executor>,
    aims: BTreeMap<RobotKey, Aim>,
    open_spots: BTreeMap<RobotKey, (Vector2<f64>, f64)>,
    ball_team: Option<Team>,
    /// Each team's robot playing the ball (SDA or pressing).
    players: BTreeMap<Team, RobotKey>,
    /// The restart's ball spot, until the ball is in play.
    restart_spot: Option<Vector2<f64>>,
    last_restart: Option<Restart>,
    /// Every robot's last command, where its next acceleration ramp starts.
    last: LastCommands,
}

impl Teams {
    /// The teams with `params(team)` as each team's executor constants.
    pub fn new(params: impl Fn(Team) -> ExecutorParams, seed: u64) -> Self {
        let params: BTreeMap<Team, ExecutorParams> = [Team::Yellow, Team::Blue]
            .into_iter()
            .map(|team| (team, params(team)))
            .collect();
        let mut executors = BTreeMap::new();
        for (&team, team_params) in &params {
            for id in 0..ROBOTS_PER_TEAM {
                let key = RobotKey { team, id };
                let mut p = team_params.clone();
                p.planner.seed = mix(seed ^ (u64::from(id) + 1) ^ ((team as u64) << 8));
                executors.insert(key, Executor::new(p));
            }
        }
        Teams {
            params,
            executors,
            aims: BTreeMap::new(),
            open_spots: BTreeMap::new(),
            ball_team: None,
            players: BTreeMap::new(),
            restart_spot: None,
            last_restart: None,
            last: LastCommands::default(),
        }
    }

    /// Commands for every robot of `frame` at simulated time `now_s`; decisions of the
    /// ball-playing robots go to `decisions`.
    pub fn act(
        &mut self,
        frame: &Frame,
        referee: RefereeView,
        now_s: f64,
        commands: &mut Vec<RobotCommand>,
        decisions: &mut Vec<GameDecision>,
    ) {
        let first = commands.len();
        'plan: {
            let Some(ball) = frame.ball else {
                commands.extend(frame.robots.iter().map(|r| RobotCommand::stop(r.key)));
                break 'plan;
            };
            if referee.restart != self.last_restart {
                self.last_restart = referee.restart;
                self.restart_spot = referee.restart.map(|_| ball.pos);
                self.stop_jobs();
            }
            if referee.stopped {
                self.stop_jobs();
                for robot in &frame.robots {
                    let spot = round_the_ball(
                        robot.pos,
                        ball.pos,
                        self.restart_spot_of(frame, robot, referee),
                        KEEP_AWAY_M,
                    );
                    commands.push(behaviour::go_to(
                        frame,
                        robot.key,
                        spot,
                        &self.params[&robot.key.team],
                        &self.ramp(frame, robot.key, now_s),
                    ));
                }
                break 'plan;
            }
            if self
                .restart_spot
                .is_some_and(|spot| (ball.pos - spot).norm() > IN_PLAY_M)
            {
                self.restart_spot = None;
            }
            let ball_team = self.ball_team(frame, referee);
            for team in [Team::Yellow, Team::Blue] {
                let s = attack_sign(team, referee.positive_half);
                let in_own_area = in_defence_area(ball.pos, -s, &frame.geometry);
                let keeper = RobotKey {
                    team,
                    id: GOALKEEPER_ID,
                };
                let field: Vec<&RobotState> = frame
                    .team(team)
                    .filter(|r| r.key.id != GOALKEEPER_ID)
                    .collect();
                let nearest = self.player(team, &field, ball.pos);
                // The keeper plays a ball in its own defence area (field robots may not enter).
                let player = if in_own_area && frame.robot(keeper).is_some() {
                    Some(keeper)
                } else {
                    nearest
                };
                for robot in frame.team(team) {
                    let key = robot.key;
                    let taken = self.restart_spot.is_none();
                    let (command, decision) = if Some(key) == player && team == ball_team {
                        self.sda(frame, key, s, now_s)
                    } else if Some(key) == player && !taken {
                        (self.keep_away(frame, robot, s, now_s), None)
                    } else if Some(key) == player {
                        self.press(frame, key, s, now_s)
                    } else if key.id == GOALKEEPER_ID {
                        (self.keep(frame, key, s, now_s), None)
                    } else if team == ball_team {
                        (self.get_open(frame, key, player, s, now_s), None)
                    } else {
                        (self.mark(frame, key, &field, player, s, now_s), None)
                    };
                    if decision.is_none_or(|d| d.behaviour != Behaviour::Sda) {
                        self.end_job(key);
                    }
                    commands.push(command);
                    decisions.extend(decision);
                }
            }
        }
        self.last.record(frame, &commands[first..], now_s);
    }

    /// Where `key`'s acceleration ramp starts for a behaviour's tick at `now_s`.
    fn ramp(&self, frame: &Frame, key: RobotKey, now_s: f64) -> Ramp {
        self.last
            .ramp(frame, key, now_s, &self.params[&key.team].control)
    }

    fn stop_jobs(&mut self) {
        let keys: Vec<RobotKey> = self.aims.keys().copied().collect();
        for key in keys {
            self.end_job(key);
        }
    }

    fn end_job(&mut self, key: RobotKey) {
        if self.aims.remove(&key).is_some()
            && let Some(executor) = self.executors.get_mut(&key)
        {
            executor.reset();
        }
    }

    /// The team whose nearest robot is nearer the ball (with [`BALL_TEAM_MARGIN_M`]); the
    /// restart's team until its ball is in play.
    fn ball_team(&mut self, frame: &Frame, referee: RefereeView) -> Team {
        if self.restart_spot.is_some()
            && let Some(Restart::Kickoff(team) | Restart::FreeKick(team)) = referee.restart
        {
            self.ball_team = Some(team);
            return team;
        }
        let ball = frame.ball.map_or_else(Vector2::zeros, |b| b.pos);
        let distance = |team: Team| {
            frame
                .team(team)
                .map(|r| (r.pos - ball).norm())
                .fold(f64::INFINITY, f64::min)
        };
        let (yellow, blue) = (distance(Team::Yellow), distance(Team::Blue));
        let team = match self.ball_team {
            Some(Team::Yellow) if blue + BALL_TEAM_MARGIN_M < yellow => Team::Blue,
            Some(Team::Blue) if yellow + BALL_TEAM_MARGIN_M < blue => Team::Yellow,
            Some(team) => team,
            None if yellow < blue => Team::Yellow,
            None => Team::Blue,
        };
        self.ball_team = Some(team);
        team
    }

    /// The team's field robot nearest the ball; the one playing it keeps it unless another is
    /// nearer by [`BALL_TEAM_MARGIN_M`] (the same reason as for the ball team: two teammates
    /// side by side must not swap roles every frame).
    fn player(
        &mut self,
        team: Team,
        field: &[&RobotState],
        ball: Vector2<f64>,
    ) -> Option<RobotKey> {
        let best = nearest(field, ball)?;
        let distance = |key: RobotKey| {
            field
                .iter()
                .find(|r| r.key == key)
                .map_or(f64::INFINITY, |r| (r.pos - ball).norm())
        };
        let keep = self
            .players
            .get(&team)
            .copied()
            .filter(|&current| distance(best) + BALL_TEAM_MARGIN_M >= distance(current));
        let player = keep.unwrap_or(best);
        self.players.insert(team, player);
        Some(player)
    }

    /// The best-rated target for `key`: the labeller's rule ([`best_target`]: a shot, or a
    /// pass to any teammate that evaluates higher), so the executor aims where the labeller
    /// looks for its p_t.
    fn choose_aim(&self, frame: &Frame, key: RobotKey, s: f64) -> Aim {
        match best_target(frame, key, s, &self.params[&key.team].labels) {
            PassTarget::Teammate(mate) => Aim::Pass(mate),
            PassTarget::Goal(_) => Aim::Shot,
        }
    }

    fn sda(
        &mut self,
        frame: &Frame,
        key: RobotKey,
        s: f64,
        now_s: f64,
    ) -> (RobotCommand, Option<GameDecision>) {
        let aim = match self.aims.get(&key) {
            Some(&aim) => aim,
            None => {
                let aim = self.choose_aim(frame, key, s);
                self.aims.insert(key, aim);
                aim
            }
        };
        let target = |frame: &Frame| match aim {
            Aim::Pass(mate) => frame.robot(mate).map(|r| Target::Point(r.pos)),
            Aim::Shot => Some(Target::Goal(s)),
        };
        let Some(mut goal) = target(frame) else {
            self.end_job(key);
            return (RobotCommand::stop(key), None);
        };
        let params = &self.params[&key.team];
        let executor = self.executors.get_mut(&key).expect("every robot has one");
        let (mut command, mut status) = executor.tick(frame, key, goal, now_s, &self.last);
        let finished = match status.progress {
            Progress::Done => pass_died(frame, params),
            Progress::Failed(_) => true,
            Progress::InProgress => false,
        };
        let mut aim_now = aim;
        if finished {
            // A new job: the target is chosen again on the frame as it is now.
            executor.reset();
            aim_now = self.choose_aim(frame, key, s);
            self.aims.insert(key, aim_now);
            goal = match aim_now {
                Aim::Pass(mate) => frame
                    .robot(mate)
                    .map_or(Target::Goal(s), |r| Target::Point(r.pos)),
                Aim::Shot => Target::Goal(s),
            };
            let executor = self.executors.get_mut(&key).expect("every robot has one");
            (command, status) = executor.tick(frame, key, goal, now_s, &self.last);
        }
        let decision = GameDecision {
            t_s: now_s,
            robot: key,
            behaviour: Behaviour::Sda,
            intent: Some(match aim_now {
                Aim::Pass(receiver) => Intent::Pass { receiver },
                Aim::Shot => Intent::Shot,
            }),
            skill: status.skill,
            chosen: status.decision.map(|d| d.skill),
            evaluation: status.decision.map(|d| d.evaluation),
            aligned: status.decision.map(|d| d.aligned),
            threat: status.decision.map(|d| d.threat),
            progress: Some(ProgressLabel::of(status.progress)),
        };
        (command, Some(decision))
    }

    fn press(
        &self,
        frame: &Frame,
        key: RobotKey,
        s: f64,
        now_s: f64,
    ) -> (RobotCommand, Option<GameDecision>) {
        let ball_x = frame.ball.map_or(0.0, |b| b.pos.x);
        let own_half = ball_x * s < 0.0;
        let ramp = self.ramp(frame, key, now_s);
        let (command, behaviour, intent) = if own_half {
            (
                behaviour::clear_ball(frame, key, &self.params[&key.team], &ramp),
                Behaviour::ClearBall,
                Some(Intent::Clear),
            )
        } else {
            (
                behaviour::drive_to_ball(frame, key, &self.params[&key.team], &ramp),
                Behaviour::DriveToBall,
                None,
            )
        };
        let decision = GameDecision {
            t_s: now_s,
            robot: key,
            behaviour,
            intent,
            skill: None,
            chosen: None,
            evaluation: None,
            aligned: None,
            threat: None,
            progress: None,
        };
        (command, Some(decision))
    }

    /// Waits [`KEEP_AWAY_M`] from a restart's ball, on its way to its own goal.
    fn keep_away(&self, frame: &Frame, robot: &RobotState, s: f64, now_s: f64) -> RobotCommand {
        let ball = frame.ball.map_or_else(Vector2::zeros, |b| b.pos);
        let goal = Vector2::new(-s * frame.geometry.field_length_m / 2.0, 0.0);
        let toward_goal = (goal - ball).try_normalize(1e-9).unwrap_or(Vector2::x());
        let spot = if (robot.pos - ball).norm() < KEEP_AWAY_M {
            ball + toward_goal * KEEP_AWAY_M
        } else {
            robot.pos
        };
        let ramp = self.ramp(frame, robot.key, now_s);
        behaviour::go_to(frame, robot.key, spot, &self.params[&robot.key.team], &ramp)
    }

    fn keep(&self, frame: &Frame, key: RobotKey, s: f64, now_s: f64) -> RobotCommand {
        let g = &frame.geometry;
        let goal = Vector2::new(-s * g.field_length_m / 2.0, 0.0);
        let ball = frame.ball.map_or(goal, |b| b.pos);
        let toward = (ball - goal)
            .try_normalize(1e-9)
            .unwrap_or(Vector2::new(s, 0.0));
        let mut spot = goal + toward * KEEPER_DISTANCE_M;
        spot.y = spot.y.clamp(-g.goal_width_m / 2.0, g.goal_width_m / 2.0);
        let ramp = self.ramp(frame, key, now_s);
        behaviour::go_to(frame, key, spot, &self.params[&key.team], &ramp)
    }

    /// Get open in this receiver's area (its rank among the field teammates decides which);
    /// the spot is re-chosen every [`OPEN_SPOT_PERIOD_S`].
    fn get_open(
        &mut self,
        frame: &Frame,
        key: RobotKey,
        passer: Option<RobotKey>,
        s: f64,
        now_s: f64,
    ) -> RobotCommand {
        let ramp = self.ramp(frame, key, now_s);
        if let Some(meet) = behaviour::receive(frame, key, &self.params[&key.team], &ramp) {
            return meet;
        }
        let Some(passer) = passer else {
            return RobotCommand::stop(key);
        };
        let spot = match self.open_spots.get(&key) {
            Some(&(spot, at)) if now_s - at < OPEN_SPOT_PERIOD_S => Some(spot),
            _ => {
                let rank = frame
                    .team(key.team)
                    .filter(|r| r.key.id != GOALKEEPER_ID && r.key != passer && r.key < key)
                    .count();
                let area = open_area(frame, rank, s);
                let spot = behaviour::open_spot(frame, key, passer, area, &self.params[&key.team]);
                if let Some(spot) = spot {
                    self.open_spots.insert(key, (spot, now_s));
                }
                spot
            }
        };
        match spot {
            Some(spot) => self.go_to_off_the_ball(frame, key, spot, &ramp),
            None => RobotCommand::stop(key),
        }
    }

    /// Drives `key`, which does not play the ball, to `spot` without touching the ball: the
    /// spot is moved out of the ball's reach ([`crate::executor::params::TeamParams::ball_reach_m`]:
    /// nearer, the robot would hold or squeeze the ball its teammate plays) and reached round
    /// the ball.
    fn go_to_off_the_ball(
        &self,
        frame: &Frame,
        key: RobotKey,
        spot: Vector2<f64>,
        ramp: &Ramp,
    ) -> RobotCommand {
        let params = &self.params[&key.team];
        let (Some(ball), Some(me)) = (frame.ball, frame.robot(key)) else {
            return behaviour::go_to(frame, key, spot, params, ramp);
        };
        let reach = params.team.ball_reach_m(&frame.geometry);
        let via = off_the_ball(me.pos, ball.pos, spot, reach);
        behaviour::go_to(frame, key, via, params, ramp)
    }

    /// Marks one of the ball team's receivers: the opponents nearest the own goal are taken
    /// first, each by the free marker nearest it.
    fn mark(
        &self,
        frame: &Frame,
        key: RobotKey,
        field: &[&RobotState],
        presser: Option<RobotKey>,
        s: f64,
        now_s: f64,
    ) -> RobotCommand {
        let ramp = self.ramp(frame, key, now_s);
        let g = &frame.geometry;
        let goal = Vector2::new(-s * g.field_length_m / 2.0, 0.0);
        let ball = frame.ball.map_or(goal, |b| b.pos);
        let opponents_ball_player = self.players.get(&key.team.opponent()).copied();
        let mut receivers: Vec<&RobotState> = frame
            .team(key.team.opponent())
            .filter(|r| r.key.id != GOALKEEPER_ID && Some(r.key) != opponents_ball_player)
            .collect();
        receivers.sort_by(|a, b| {
            (a.pos - goal)
                .norm()
                .total_cmp(&(b.pos - goal).norm())
                .then(a.key.cmp(&b.key))
        });
        let mut markers: Vec<&RobotState> = field
            .iter()
            .copied()
            .filter(|r| Some(r.key) != presser)
            .collect();
        for receiver in receivers {
            let Some(i) = (0..markers.len()).min_by(|&i, &j| {
                (markers[i].pos - receiver.pos)
                    .norm()
                    .total_cmp(&(markers[j].pos - receiver.pos).norm())
            }) else {
                break;
            };
            if markers[i].key == key {
                let toward_ball = (ball - receiver.pos)
                    .try_normalize(1e-9)
                    .unwrap_or(Vector2::zeros());
                let spot = receiver.pos + toward_ball * MARK_DISTANCE_M;
                return self.go_to_off_the_ball(frame, key, spot, &ramp);
            }
            markers.remove(i);
        }
        // No receiver left to mark: cover the way from the ball to the goal.
        let spot = goal + (ball - goal) * 0.5;
        self.go_to_off_the_ball(frame, key, spot, &ramp)
    }

    /// Where `robot` goes during a stoppage.
    fn restart_spot_of(
        &self,
        frame: &Frame,
        robot: &RobotState,
        referee: RefereeView,
    ) -> Vector2<f64> {
        let g = &frame.geometry;
        let s = attack_sign(robot.key.team, referee.positive_half);
        let ball = frame.ball.map_or_else(Vector2::zeros, |b| b.pos);
        match referee.restart {
            Some(Restart::Kickoff(team)) => {
                kickoff_spot(robot.key, team, referee.positive_half, g).0
            }
            _ if robot.key.id == GOALKEEPER_ID => {
                Vector2::new(-s * (g.field_length_m / 2.0 - 0.2), 0.0)
            }
            Some(Restart::FreeKick(team))
                if team == robot.key.team && {
                    let field: Vec<&RobotState> = frame
                        .team(team)
                        .filter(|r| r.key.id != GOALKEEPER_ID)
                        .collect();
                    nearest(&field, ball) == Some(robot.key)
                } =>
            {
                // The rules keep the kicker 0.5 m away too until the free kick is given.
                ball - Vector2::new(s, 0.0) * KEEP_AWAY_M
            }
            _ => {
                let away = robot.pos - ball;
                if away.norm() < KEEP_AWAY_M {
                    ball + away.try_normalize(1e-9).unwrap_or(Vector2::new(-s, 0.0)) * KEEP_AWAY_M
                } else {
                    robot.pos
                }
            }
        }
    }
}

/// Where a robot at `from` heads for `spot` without coming nearer the ball than `clearance`
/// (during a stoppage the rules' 0.5 m; off the ball its reach, [`off_the_ball`]): the spot
/// when the straight way keeps that far from the ball (or the spot itself is nearer, as a
/// kick-off's kicker's is); straight out first when the robot is inside the clearance; else a
/// quarter turn round the ball, the shorter way toward the spot.
fn round_the_ball(
    from: Vector2<f64>,
    ball: Vector2<f64>,
    spot: Vector2<f64>,
    clearance: f64,
) -> Vector2<f64> {
    let keep = clearance.min((spot - ball).norm());
    if distance_to_segment(ball, from, spot) >= keep - 1e-3 {
        return spot;
    }
    let out = (from - ball).try_normalize(1e-9).unwrap_or(Vector2::x());
    if (from - ball).norm() < keep - 1e-3 {
        return ball + out * keep;
    }
    let side = (out.x * (spot - ball).y - out.y * (spot - ball).x).signum();
    ball + Vector2::new(-out.y, out.x) * side * clearance
}

/// Where a robot at `from` heads for `spot` without coming within `reach` of the ball: the spot
/// moved straight out of that reach (away from the ball, or toward the robot when the spot is
/// the ball's own), then [`round_the_ball`].
fn off_the_ball(
    from: Vector2<f64>,
    ball: Vector2<f64>,
    spot: Vector2<f64>,
    reach: f64,
) -> Vector2<f64> {
    let away = spot - ball;
    let spot = if away.norm() < reach {
        let out = away
            .try_normalize(1e-9)
            .or_else(|| (from - ball).try_normalize(1e-9))
            .unwrap_or(Vector2::x());
        ball + out * reach
    } else {
        spot
    };
    round_the_ball(from, ball, spot, reach)
}

fn nearest(robots: &[&RobotState], point: Vector2<f64>) -> Option<RobotKey> {
    robots
        .iter()
        .min_by(|a, b| {
            (a.pos - point)
                .norm()
                .total_cmp(&(b.pos - point).norm())
                .then(a.key.cmp(&b.key))
        })
        .map(|r| r.key)
}

/// Whether `p` is inside the defence area of the goal at x sign `goal_sign`.
pub fn in_defence_area(p: Vector2<f64>, goal_sign: f64, g: &Geometry) -> bool {
    let line = g.field_length_m / 2.0;
    p.x * goal_sign > line - g.penalty_area_depth_m
        && p.x * goal_sign <= line
        && p.y.abs() < g.penalty_area_width_m / 2.0
}

/// The get-open area of the receiver of this rank: ahead left, ahead right, far ahead,
/// behind the ball, each [`OPEN_AREA_HALF_M`] around its base spot, inside the field.
fn open_area(frame: &Frame, rank: usize, s: f64) -> Area {
    const BASES: [(f64, f64); 4] = [(1.5, 1.2), (1.5, -1.2), (3.0, 0.0), (-1.0, 0.0)];
    let g = &frame.geometry;
    let ball = frame.ball.map_or_else(Vector2::zeros, |b| b.pos);
    let (dx, y) = BASES[rank % BASES.len()];
    let hx = g.field_length_m / 2.0 - OPEN_AREA_INSET_M - OPEN_AREA_HALF_M;
    let hy = g.field_width_m / 2.0 - OPEN_AREA_INSET_M - OPEN_AREA_HALF_M;
    // Outside the opponents' defence area too.
    let hx_attack = g.field_length_m / 2.0 - g.penalty_area_depth_m - OPEN_AREA_HALF_M;
    let x = (ball.x + s * dx).clamp(-hx, hx);
    let x = if x * s > hx_attack { s * hx_attack } else { x };
    let centre = Vector2::new(x, y.clamp(-hy, hy));
    let half = Vector2::new(OPEN_AREA_HALF_M, OPEN_AREA_HALF_M);
    Area {
        min: centre - half,
        max: centre + half,
    }
}

#[cfg(test)]
#[path = "teams_tests.rs"]
mod tests;
