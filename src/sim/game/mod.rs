//! Free play: a whole game of two six-robot teams (Division B) on the executor, with a
//! referee, in the embedded simulator. Every 1/60 s the simulator renders its vision and
//! referee packets, the robots see them through a [`Perception`] and [`teams::Teams`] answers
//! with their commands, the physics advances one frame, [`referee::RefereeFlow`] calls
//! restarts, goals and half-time from the true state, and [`truth::TruthRecorder`] writes down
//! what really happened (kicks, their fate on the true contacts, possessions with the
//! executor's skills and SDA choices, P and A per frame). Deterministic: the whole game is a
//! pure function of its [`GameSpec`].

pub mod lineup;
pub mod referee;
pub mod teams;
pub mod truth;

use nalgebra::Vector2;

use super::episode::{Perception, mix};
use super::params::SimParams;
use super::physics::Simulator;
use super::scenario::{BallPlacement, RobotPlacement, Teleport};
use super::vision::{Renderer, SimPacket};
use crate::events::EventConfig;
use crate::executor::ExecutorParams;
use crate::labels::LabelConfig;
use crate::world::{Division, Frame, Geometry, RobotKey, Team};
use lineup::Lineup;
use referee::{Call, RefereeFlow};
use teams::{GameDecision, ROBOTS_PER_TEAM, RefereeView, Teams, kickoff_spot};
use truth::{GameTruth, StepFacts, TruthRecorder};

/// The teams' names in the referee messages (and so in Table 1) unless the [`Lineup`] names
/// them.
pub const YELLOW_NAME: &str = "sim-yellow";
pub const BLUE_NAME: &str = "sim-blue";

/// One game to play.
#[derive(Clone, Debug, PartialEq)]
pub struct GameSpec {
    /// Playing time (min), split into two halves.
    pub minutes: f64,
    pub seed: u64,
    /// The teams' names and speeds.
    pub lineup: Lineup,
}

/// Everything a game sent, decided and did.
#[derive(Clone, Debug)]
pub struct Game {
    pub packets: Vec<SimPacket>,
    pub decisions: Vec<GameDecision>,
    pub truth: GameTruth,
    /// Simulated time (s) when the game ended.
    pub duration_s: f64,
    /// Final score (yellow, blue).
    pub score: (u32, u32),
}

/// The thresholds the game's players and its truth use.
#[derive(Clone, Debug)]
pub struct GameConfig {
    pub sim: SimParams,
    pub executor: ExecutorParams,
    pub events: EventConfig,
    pub labels: LabelConfig,
}

/// Every robot at its kick-off spot (`kicking` kicks off, `positive_half` defends +x), the
/// ball at rest at the centre.
fn kickoff_teleport(kicking: Team, positive_half: Team, geometry: &Geometry) -> Teleport {
    let robots = [Team::Yellow, Team::Blue]
        .into_iter()
        .flat_map(|team| (0..ROBOTS_PER_TEAM).map(move |id| RobotKey { team, id }))
        .map(|key| {
            let (pos, theta_rad) = kickoff_spot(key, kicking, positive_half, geometry);
            RobotPlacement {
                key,
                pos,
                theta_rad,
                vel: Vector2::zeros(),
                present: true,
            }
        })
        .collect();
    Teleport {
        ball: Some(BallPlacement {
            pos: Vector2::zeros(),
            vel: Vector2::zeros(),
        }),
        robots,
    }
}

/// Plays one game; `on_true_frame` sees the true state after every frame (what
/// `validate --true-frames` labels).
pub fn run_game<V: Perception>(
    config: &GameConfig,
    spec: &GameSpec,
    perception: &mut V,
    on_true_frame: &mut dyn FnMut(&Frame),
) -> Game {
    let geometry = Division::B.geometry();
    let mut sim = Simulator::new(config.sim.clone(), geometry, mix(spec.seed ^ 1));
    let first_kickoff = Team::Blue;
    let half_s = spec.minutes * 60.0 / 2.0;
    let lineup = &spec.lineup;
    let mut flow = RefereeFlow::new(
        half_s,
        first_kickoff,
        &lineup.yellow.name,
        &lineup.blue.name,
    );
    for team in [Team::Yellow, Team::Blue] {
        sim.set_team_drive(team, lineup.side(team).drive(&config.sim.robot));
    }
    sim.apply(&kickoff_teleport(first_kickoff, Team::Blue, &geometry));
    let mut renderer = Renderer::new(&config.sim, mix(spec.seed ^ 3));
    let mut teams = Teams::new(
        |team| lineup.side(team).executor(&config.executor),
        mix(spec.seed ^ 4),
    );
    let mut recorder = TruthRecorder::new(config.events.clone(), config.labels.clone());
    let mut game_packets = Vec::new();
    let mut all_decisions = Vec::new();
    let mut packets = Vec::new();
    let mut commands = Vec::new();
    let mut decisions = Vec::new();
    while !flow.over() {
        let truth = sim.truth_frame(flow.state());
        packets.clear();
        renderer.render(&truth, &mut packets);
        let seen = perception.perceive(&packets, &truth);
        commands.clear();
        decisions.clear();
        if let Some(frame) = &seen {
            let view = RefereeView {
                stopped: flow.stopped(),
                restart: flow.restart(),
                positive_half: flow.state().positive_half.unwrap_or(Team::Blue),
            };
            teams.act(frame, view, truth.t_s, &mut commands, &mut decisions);
        }
        game_packets.append(&mut packets);
        sim.step_frame(&commands);
        let after = sim.truth_frame(flow.state());
        recorder.push(
            &after,
            StepFacts {
                touches: sim.touches(),
                kicks: sim.kicks(),
                decisions: &decisions,
            },
        );
        on_true_frame(&after);
        all_decisions.extend_from_slice(&decisions);
        let ball = after.ball.map_or_else(Vector2::zeros, |b| b.pos);
        match flow.observe(after.t_s, ball, sim.touches(), &geometry) {
            Some(Call::PlaceBall(pos)) => sim.apply(&Teleport {
                ball: Some(BallPlacement {
                    pos,
                    vel: Vector2::zeros(),
                }),
                robots: Vec::new(),
            }),
            Some(Call::SwitchSides) => {
                let positive = flow.state().positive_half.unwrap_or(Team::Yellow);
                sim.apply(&kickoff_teleport(
                    first_kickoff.opponent(),
                    positive,
                    &geometry,
                ));
            }
            None => {}
        }
    }
    let state = flow.state();
    Game {
        packets: game_packets,
        decisions: all_decisions,
        truth: recorder.finish(),
        duration_s: sim.time_s(),
        score: (state.yellow_score, state.blue_score),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::episode::VisionPerception;

    fn play(seed: u64) -> Game {
        let config = GameConfig {
            sim: SimParams::default(),
            executor: ExecutorParams::default(),
            events: EventConfig::default(),
            labels: LabelConfig::default(),
        };
        let mut perception = VisionPerception::new(VisionPerception::online_config());
        // 0.2 min: the opening stoppage, the kick-off and 7 s of play.
        let spec = GameSpec {
            minutes: 0.2,
            seed,
            lineup: Lineup::default(),
        };
        run_game(&config, &spec, &mut perception, &mut |_| {})
    }

    #[test]
    fn the_same_seed_gives_a_bit_identical_game() {
        let (a, b) = (play(7), play(7));
        assert_eq!(a.packets, b.packets);
        assert_eq!(a.truth, b.truth);
        assert_eq!(
            serde_json::to_string(&a.decisions).unwrap(),
            serde_json::to_string(&b.decisions).unwrap()
        );
        // Another seed draws other noise.
        assert_ne!(a.packets, play(8).packets);
    }

    #[test]
    fn the_game_starts_stopped_and_kicks_off_on_the_true_clock() {
        let game = play(7);
        // Halves of 6 s on the game clock: STOP 3 s + PREPARE 1 s, play to 6 s, half-time 5 s,
        // STOP 3 s and PREPARE 1 s to 15 s, when the second half (to 12 s) is already over.
        // Each of the six phase changes happens at the first frame at or after its time: up to
        // six frames late.
        let expected = 6.0 + referee::HALF_TIME_S + referee::STOP_S + referee::PREPARE_S;
        let late = game.duration_s - expected;
        assert!(
            (0.0..=6.0 / 60.0 + 1e-9).contains(&late),
            "{}",
            game.duration_s
        );
        // The first kick-off is blue's (`run_game`): blue's robot is the first on the SDA,
        // not before the STOP and PREPARE_KICKOFF time.
        let first = game.decisions.first().expect("someone plays the ball");
        assert_eq!(first.robot.team, Team::Blue);
        assert!(first.t_s >= referee::STOP_S + referee::PREPARE_S - 0.02);
    }
}
