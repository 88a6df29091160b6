//! The game's referee: the flow of SSL referee commands a game controller would send for a
//! simulated match, decided from the true state. Kickoff at the start of each half (the
//! conceding team's after a goal), ball out of the field → a direct free kick for the team
//! that did not touch it last, with the ball placed inside the field as the rules place it
//! once it has lain where it went for [`PLACEMENT_DELAY_S`] (after a goal too), no progress →
//! a forced start, and one half-time switch of sides. Pure: it reads the ball's
//! true position and the robots that touched it, and answers with the referee state and what
//! the simulator must do (place the ball, switch sides).
//!
//! Commands and stages are those of `ssl_gc_referee_message.proto`
//! (`shared/reference/ssl-protocols.md`): STOP, PREPARE_KICKOFF_X, NORMAL_START,
//! DIRECT_FREE_X, FORCE_START, HALT; stages NORMAL_FIRST_HALF_PRE … POST_GAME.

use nalgebra::Vector2;

use crate::events::field::is_out;
use crate::proto::referee::{Command, Stage};
use crate::world::{Geometry, RefereeState, RobotKey, Team};

/// How long (s) robots get to take their places after STOP before the restart. 3: a robot at
/// the executor's 3 m/s and 3 m/s² crosses 6 m (beyond half the 9 m field) in 3 s, so every
/// robot reaches its restart spot; human referees wait about as long before a restart.
pub const STOP_S: f64 = 3.0;
/// How long (s) PREPARE_KICKOFF lasts before NORMAL_START. 1: the kicker stands behind the
/// ball already (it took its spot during STOP).
pub const PREPARE_S: f64 = 1.0;
/// How long (s) the half-time break lasts in simulated time. 5: nothing happens in it (the
/// rules' 5 minutes add only still frames); long enough that readers see a stoppage.
pub const HALF_TIME_S: f64 = 5.0;
/// How long (s) a ball that left the field (or went in) lies where it went before it is
/// placed for the restart. 1: a ball is never placed the instant it crosses a line (a robot
/// or a person has to reach it and carry it back, which takes seconds in a real game), and
/// in that second the ball's path after the line stays in view, so the kick that sent it out
/// can be seen whole: the events confirm a kick within 0.1 s of its start, and a 6 m/s clear
/// 0.2 m from the touch line is over it after 0.03 s. Placed at once, such a clear left three
/// frames before the ball jumped back into the field, and the labeller missed it.
pub const PLACEMENT_DELAY_S: f64 = 1.0;
/// Distance (m) of a placed ball from the field lines. 0.2: the SSL rules ("Ball leaves the
/// field": the free kick is taken 0.2 m inside the field lines; over the goal line, from the
/// nearer corner, 0.2 m from the goal line and the touch line).
pub const PLACEMENT_INSET_M: f64 = 0.2;
/// No progress: the game controller stops the game when the ball stays within this distance
/// (m) of one spot for [`NO_PROGRESS_S`] while it runs, and restarts it with FORCE_START.
/// 0.1 m: a ball pushed about in a stalemate between two robots moves less than a robot
/// radius.
pub const NO_PROGRESS_M: f64 = 0.1;
/// See [`NO_PROGRESS_M`]. 10 s: the rules' Division B time for a free kick and the game
/// controller's no-progress timeout.
pub const NO_PROGRESS_S: f64 = 10.0;

/// How play resumes after a stoppage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Restart {
    /// Kick-off for this team: ball at the centre, PREPARE_KICKOFF then NORMAL_START.
    Kickoff(Team),
    /// Direct free kick for this team from where the ball was placed.
    FreeKick(Team),
    /// FORCE_START: either team may play the ball.
    Force,
}

/// What the simulator must do now, besides showing the referee state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Call {
    /// Put the ball at rest here (m).
    PlaceBall(Vector2<f64>),
    /// Half-time: the teams change sides; put the ball at the centre.
    SwitchSides,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// STOP until `until_s`, then `restart`; the ball is placed at `place` once the time given
    /// with it has come.
    Stop {
        until_s: f64,
        restart: Restart,
        place: Option<(Vector2<f64>, f64)>,
    },
    /// PREPARE_KICKOFF until `until_s`, then NORMAL_START.
    Prepare { until_s: f64 },
    /// The ball is in play.
    Running,
    /// Half-time until `until_s`.
    HalfTime { until_s: f64 },
    /// The game is over.
    Over,
}

/// See the module documentation.
#[derive(Clone, Debug)]
pub struct RefereeFlow {
    state: RefereeState,
    phase: Phase,
    half_s: f64,
    second_half: bool,
    /// The team that kicked off the first half; the other kicks off the second.
    first_kickoff: Team,
    /// The team whose robot touched the ball last.
    last_touch: Option<Team>,
    /// Where and since when the ball has stayed (no-progress watch).
    still_at: Option<(Vector2<f64>, f64)>,
    /// The restart being taken: the restart possession waits for the command.
    restart: Option<Restart>,
}

fn command_of(restart: Restart) -> Command {
    match restart {
        Restart::Kickoff(Team::Yellow) => Command::PrepareKickoffYellow,
        Restart::Kickoff(Team::Blue) => Command::PrepareKickoffBlue,
        Restart::FreeKick(Team::Yellow) => Command::DirectFreeYellow,
        Restart::FreeKick(Team::Blue) => Command::DirectFreeBlue,
        Restart::Force => Command::ForceStart,
    }
}

/// Where the ball is placed for the free kick after it left the field at `out` (m): 0.2 m
/// inside the touch line where it crossed, or over a goal line at the nearer corner, 0.2 m
/// from both lines ([`PLACEMENT_INSET_M`]).
pub fn placement_point(out: Vector2<f64>, geometry: &Geometry) -> Vector2<f64> {
    let hx = geometry.field_length_m / 2.0 - PLACEMENT_INSET_M;
    let hy = geometry.field_width_m / 2.0 - PLACEMENT_INSET_M;
    if out.x.abs() > geometry.field_length_m / 2.0 {
        Vector2::new(hx.copysign(out.x), hy.copysign(out.y))
    } else {
        Vector2::new(out.x.clamp(-hx, hx), out.y.clamp(-hy, hy))
    }
}

/// The team that scored if the ball at `ball` is in a goal (wholly over the goal line between
/// the posts), given which team defends the positive half.
pub fn scorer(ball: Vector2<f64>, geometry: &Geometry, positive_half: Team) -> Option<Team> {
    let over = ball.x.abs() > geometry.field_length_m / 2.0 + geometry.ball_radius_m;
    let between = ball.y.abs() < geometry.goal_width_m / 2.0;
    (over && between).then(|| {
        if ball.x > 0.0 {
            positive_half.opponent()
        } else {
            positive_half
        }
    })
}

impl RefereeFlow {
    /// A game of two halves of `half_s` seconds each; `first_kickoff` kicks off the first half,
    /// blue defends the positive half first. The game starts with STOP before the kick-off.
    pub fn new(half_s: f64, first_kickoff: Team, yellow_name: &str, blue_name: &str) -> Self {
        let state = RefereeState {
            stage: Stage::NormalFirstHalfPre as i32,
            command: Command::Stop as i32,
            command_counter: 0,
            running: false,
            yellow_name: yellow_name.to_owned(),
            blue_name: blue_name.to_owned(),
            positive_half: Some(Team::Blue),
            ..RefereeState::default()
        };
        RefereeFlow {
            state,
            phase: Phase::Stop {
                until_s: STOP_S,
                restart: Restart::Kickoff(first_kickoff),
                place: None,
            },
            half_s,
            second_half: false,
            first_kickoff,
            last_touch: None,
            still_at: None,
            restart: None,
        }
    }

    pub fn state(&self) -> &RefereeState {
        &self.state
    }

    /// The restart the teams are preparing for or taking (`None` in open play).
    pub fn restart(&self) -> Option<Restart> {
        match self.phase {
            Phase::Stop { restart, .. } => Some(restart),
            Phase::Prepare { .. } => self.restart,
            Phase::Running => self.restart,
            Phase::HalfTime { .. } | Phase::Over => None,
        }
    }

    /// Whether the game is over.
    pub fn over(&self) -> bool {
        self.phase == Phase::Over
    }

    /// Whether the teams wait at their restart spots (STOP, PREPARE_KICKOFF until
    /// NORMAL_START, half-time): nobody may touch the ball.
    pub fn stopped(&self) -> bool {
        matches!(
            self.phase,
            Phase::Stop { .. } | Phase::Prepare { .. } | Phase::HalfTime { .. }
        )
    }

    fn give(&mut self, command: Command) {
        self.state.command = command as i32;
        self.state.command_counter += 1;
        self.state.running =
            crate::world::referee_state::is_running(self.state.stage, command as i32);
    }

    /// STOP for `restart`; a ball to be placed at `place` lies still for
    /// [`PLACEMENT_DELAY_S`] first, and the robots get [`STOP_S`] after the placement.
    fn stop(&mut self, t_s: f64, restart: Restart, place: Option<Vector2<f64>>) {
        let (until_s, place) = match place {
            Some(at) => (
                t_s + PLACEMENT_DELAY_S + STOP_S,
                Some((at, t_s + PLACEMENT_DELAY_S)),
            ),
            None => (t_s + STOP_S, None),
        };
        self.phase = Phase::Stop {
            until_s,
            restart,
            place,
        };
        self.restart = None;
        self.still_at = None;
        self.give(Command::Stop);
    }

    /// Advances to simulated time `t_s` with the ball's true position and the robots that
    /// touched it since the last call; answers what the simulator must do.
    pub fn observe(
        &mut self,
        t_s: f64,
        ball: Vector2<f64>,
        touches: &[RobotKey],
        geometry: &Geometry,
    ) -> Option<Call> {
        if let Some(last) = touches.last() {
            // Two teams touching in one frame: the later contact is unknown; either is fair.
            self.last_touch = Some(last.team);
        }
        match self.phase {
            Phase::Over => None,
            Phase::HalfTime { until_s } => {
                if t_s >= until_s {
                    self.second_half = true;
                    self.state.stage = Stage::NormalSecondHalfPre as i32;
                    self.stop(t_s, Restart::Kickoff(self.first_kickoff.opponent()), None);
                }
                None
            }
            Phase::Stop {
                until_s,
                restart,
                place,
            } => {
                if let Some((at, when)) = place
                    && t_s >= when
                {
                    self.phase = Phase::Stop {
                        until_s,
                        restart,
                        place: None,
                    };
                    return Some(Call::PlaceBall(at));
                }
                if t_s < until_s {
                    return None;
                }
                self.restart = Some(restart);
                self.last_touch = None;
                match restart {
                    Restart::Kickoff(_) => {
                        self.phase = Phase::Prepare {
                            until_s: t_s + PREPARE_S,
                        };
                    }
                    Restart::FreeKick(_) | Restart::Force => self.phase = Phase::Running,
                }
                self.give(command_of(restart));
                None
            }
            Phase::Prepare { until_s } => {
                if t_s >= until_s {
                    self.state.stage = if self.second_half {
                        Stage::NormalSecondHalf
                    } else {
                        Stage::NormalFirstHalf
                    } as i32;
                    self.phase = Phase::Running;
                    self.give(Command::NormalStart);
                }
                None
            }
            Phase::Running => self.running(t_s, ball, geometry),
        }
    }

    fn running(&mut self, t_s: f64, ball: Vector2<f64>, geometry: &Geometry) -> Option<Call> {
        let half_end = if self.second_half { 2.0 } else { 1.0 } * self.half_s;
        if t_s >= half_end {
            self.restart = None;
            if self.second_half {
                self.phase = Phase::Over;
                self.state.stage = Stage::PostGame as i32;
                self.give(Command::Halt);
                return None;
            }
            self.phase = Phase::HalfTime {
                until_s: t_s + HALF_TIME_S,
            };
            self.state.stage = Stage::NormalHalfTime as i32;
            self.state.positive_half = self.state.positive_half.map(Team::opponent);
            self.give(Command::Stop);
            return Some(Call::SwitchSides);
        }
        let positive = self.state.positive_half.unwrap_or(Team::Blue);
        if let Some(team) = scorer(ball, geometry, positive) {
            match team {
                Team::Yellow => self.state.yellow_score += 1,
                Team::Blue => self.state.blue_score += 1,
            }
            self.stop(
                t_s,
                Restart::Kickoff(team.opponent()),
                Some(Vector2::zeros()),
            );
            return None;
        }
        if is_out(ball, geometry) {
            // Nobody touched it since the restart: the free kick goes to the team defending
            // the half it left from.
            let team = self.last_touch.map_or_else(
                || {
                    if ball.x > 0.0 {
                        positive
                    } else {
                        positive.opponent()
                    }
                },
                Team::opponent,
            );
            self.stop(
                t_s,
                Restart::FreeKick(team),
                Some(placement_point(ball, geometry)),
            );
            return None;
        }
        match self.still_at {
            Some((at, since)) if (ball - at).norm() <= NO_PROGRESS_M => {
                if t_s - since >= NO_PROGRESS_S {
                    self.stop(t_s, Restart::Force, None);
                }
            }
            _ => self.still_at = Some((ball, t_s)),
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Division;

    const YELLOW_1: RobotKey = RobotKey {
        team: Team::Yellow,
        id: 1,
    };

    fn flow() -> RefereeFlow {
        RefereeFlow::new(60.0, Team::Blue, "Y", "B")
    }

    fn command(f: &RefereeFlow) -> Command {
        Command::try_from(f.state().command).unwrap()
    }

    /// Runs the flow from STOP through the kick-off to NORMAL_START.
    fn kick_off(f: &mut RefereeFlow, g: &Geometry) -> f64 {
        let c = Vector2::zeros();
        assert_eq!(f.observe(0.0, c, &[], g), None);
        assert_eq!(command(f), Command::Stop);
        f.observe(STOP_S, c, &[], g);
        assert_eq!(command(f), Command::PrepareKickoffBlue);
        assert!(!f.state().running);
        f.observe(STOP_S + PREPARE_S, c, &[], g);
        assert_eq!(command(f), Command::NormalStart);
        assert!(f.state().running);
        STOP_S + PREPARE_S
    }

    #[test]
    fn the_game_starts_with_a_kickoff() {
        let g = Division::B.geometry();
        let mut f = flow();
        kick_off(&mut f, &g);
        assert_eq!(f.state().stage, Stage::NormalFirstHalf as i32);
        assert_eq!(f.state().command_counter, 2);
    }

    #[test]
    fn ball_over_the_touch_line_is_a_free_kick_for_the_other_team_0_2_m_inside() {
        let g = Division::B.geometry();
        let mut f = flow();
        let t = kick_off(&mut f, &g);
        // Yellow 1 touches the ball; it leaves over the +y touch line at x = 1.0.
        f.observe(t + 0.1, Vector2::new(1.0, 2.9), &[YELLOW_1], &g);
        let out = Vector2::new(1.0, 3.0 + 0.0215 + 0.001);
        // STOP at once; the ball lies where it went for the placement delay, then is placed.
        assert_eq!(f.observe(t + 0.2, out, &[], &g), None);
        assert_eq!(command(&f), Command::Stop);
        assert!(!f.state().running);
        assert_eq!(f.restart(), Some(Restart::FreeKick(Team::Blue)));
        let further = Vector2::new(1.1, 3.2);
        assert_eq!(f.observe(t + 0.2 + 0.5, further, &[], &g), None);
        let placed = f.observe(t + 0.2 + PLACEMENT_DELAY_S, further, &[], &g);
        assert_eq!(placed, Some(Call::PlaceBall(Vector2::new(1.0, 2.8))));
        // The robots then get the whole STOP time to take their spots.
        let restart_s = t + 0.2 + PLACEMENT_DELAY_S + STOP_S;
        f.observe(restart_s - 0.1, Vector2::new(1.0, 2.8), &[], &g);
        assert_eq!(command(&f), Command::Stop);
        f.observe(restart_s, Vector2::new(1.0, 2.8), &[], &g);
        assert_eq!(command(&f), Command::DirectFreeBlue);
        assert!(f.state().running);
    }

    #[test]
    fn a_ball_on_the_line_is_not_out() {
        let g = Division::B.geometry();
        let mut f = flow();
        let t = kick_off(&mut f, &g);
        // Centre 1 mm less than a ball radius beyond the touch line: still touching the line.
        let call = f.observe(t + 0.1, Vector2::new(1.0, 3.0 + 0.0205), &[YELLOW_1], &g);
        assert_eq!(call, None);
        assert!(f.state().running);
    }

    #[test]
    fn ball_over_the_goal_line_beside_the_goal_goes_to_the_nearer_corner() {
        let g = Division::B.geometry();
        assert_eq!(
            placement_point(Vector2::new(-4.53, -1.2), &g),
            Vector2::new(-4.3, -2.8)
        );
        assert_eq!(
            placement_point(Vector2::new(4.6, 0.7), &g),
            Vector2::new(4.3, 2.8)
        );
        // Over the touch line near a corner: inside both lines.
        assert_eq!(
            placement_point(Vector2::new(4.45, 3.05), &g),
            Vector2::new(4.3, 2.8)
        );
    }

    #[test]
    fn a_goal_counts_and_the_conceding_team_kicks_off() {
        let g = Division::B.geometry();
        let mut f = flow();
        let t = kick_off(&mut f, &g);
        // Blue defends +x, so a ball in the +x goal is yellow's goal.
        let in_goal = Vector2::new(4.56, 0.1);
        assert_eq!(f.observe(t + 1.0, in_goal, &[], &g), None);
        assert_eq!(f.state().yellow_score, 1);
        assert_eq!(f.state().blue_score, 0);
        assert_eq!(f.restart(), Some(Restart::Kickoff(Team::Blue)));
        // The ball stays in the goal for the placement delay, then goes to the centre.
        let placed = f.observe(t + 1.0 + PLACEMENT_DELAY_S, in_goal, &[], &g);
        assert_eq!(placed, Some(Call::PlaceBall(Vector2::zeros())));
        assert_eq!(f.state().yellow_score, 1);
        f.observe(
            t + 1.0 + PLACEMENT_DELAY_S + STOP_S,
            Vector2::zeros(),
            &[],
            &g,
        );
        assert_eq!(command(&f), Command::PrepareKickoffBlue);
    }

    #[test]
    fn half_time_switches_sides_and_the_other_team_kicks_off() {
        let g = Division::B.geometry();
        let mut f = flow();
        kick_off(&mut f, &g);
        let call = f.observe(60.0, Vector2::new(0.5, 0.5), &[], &g);
        assert_eq!(call, Some(Call::SwitchSides));
        assert_eq!(f.state().stage, Stage::NormalHalfTime as i32);
        assert_eq!(f.state().positive_half, Some(Team::Yellow));
        f.observe(60.0 + HALF_TIME_S, Vector2::zeros(), &[], &g);
        assert_eq!(f.restart(), Some(Restart::Kickoff(Team::Yellow)));
        let t = 60.0 + HALF_TIME_S + STOP_S;
        f.observe(t, Vector2::zeros(), &[], &g);
        assert_eq!(command(&f), Command::PrepareKickoffYellow);
        f.observe(t + PREPARE_S, Vector2::zeros(), &[], &g);
        assert_eq!(f.state().stage, Stage::NormalSecondHalf as i32);
        f.observe(
            120.0 + HALF_TIME_S + STOP_S + PREPARE_S,
            Vector2::zeros(),
            &[],
            &g,
        );
        assert!(f.over());
        assert_eq!(command(&f), Command::Halt);
    }

    #[test]
    fn a_still_ball_is_forced_into_play_after_the_no_progress_time() {
        let g = Division::B.geometry();
        let mut f = flow();
        let t = kick_off(&mut f, &g);
        let b = Vector2::new(1.0, 1.0);
        f.observe(t, b, &[], &g);
        f.observe(
            t + NO_PROGRESS_S - 0.1,
            b + Vector2::new(0.05, 0.0),
            &[],
            &g,
        );
        assert!(f.state().running);
        f.observe(t + NO_PROGRESS_S, b, &[], &g);
        assert_eq!(command(&f), Command::Stop);
        f.observe(t + NO_PROGRESS_S + STOP_S, b, &[], &g);
        assert_eq!(command(&f), Command::ForceStart);
        assert!(f.state().running);
    }
}
