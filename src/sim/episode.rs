//! One episode, lock-step: every 1/60 s the simulator renders its vision packets, a
//! [`Perception`] turns them into the frame the robots see (the world model's `FrameBuilder`
//! in the CLI, so the executor sees what it would see on a real field), a [`Policy`] answers
//! with one command per robot, the physics advances one frame, and the [`Judge`] decides the
//! episode on the true state.
//!
//! Everything random is drawn from seeds derived from the episode's seed, so an episode is a
//! pure function of its [`EpisodeSpec`]: the same on any thread, in any order.

use serde::Serialize;

use super::judge::{Judge, Outcome};
use super::params::SimParams;
use super::physics::{SimKick, Simulator};
use super::scenario::{self, Approach, Cell, Layout};
use super::vision::{Renderer, SimPacket, running_referee};
use crate::executor::RobotCommand;
use crate::world::{Division, Frame, LiveFrames, SourceChoice, WorldConfig};

/// Time (s) before the episode's clock starts, with every robot standing still, so the world
/// model has its geometry and its filters have settled. 0.5: the ball and robot filters
/// converge within a few frames; the geometry comes with the first packet.
pub const WARMUP_S: f64 = 0.5;

/// Time (s) a recorded episode goes on after the judge decided it, the robots still playing,
/// so that a labeller reading the recording sees what became of the last kick: the events
/// settle a reception within their `reception_window_s` (0.2 s) of the touch, or their
/// `reception_hold_s` (0.1 s) on the dribbler, and an out at the crossing; 0.5 s is over twice
/// the longer window. The result is the judge's, at its decision.
pub const RECORD_TAIL_S: f64 = 0.5;

/// Turns the simulator's packets into the frame the robots see.
pub trait Perception {
    /// Takes one frame's packets (and the true state, which a perfect perception returns);
    /// answers with the newest frame it can build, if any.
    fn perceive(&mut self, packets: &[SimPacket], truth: &Frame) -> Option<Frame>;
}

/// Sees the true state at once: no vision, no filter, no latency.
#[derive(Clone, Copy, Debug, Default)]
pub struct PerfectPerception;

impl Perception for PerfectPerception {
    fn perceive(&mut self, _packets: &[SimPacket], truth: &Frame) -> Option<Frame> {
        Some(truth.clone())
    }
}

/// Vision through the world model, as from a log: the rendered packets go through
/// [`LiveFrames`] (the `FrameBuilder`), so the robots see noise, filters and latency.
#[derive(Debug)]
pub struct VisionPerception {
    frames: LiveFrames,
}

impl VisionPerception {
    pub fn new(config: WorldConfig) -> Self {
        VisionPerception {
            frames: LiveFrames::new(config),
        }
    }

    /// The world model as the robots use it online ([`WorldConfig::online`]), on vision only.
    pub fn online_config() -> WorldConfig {
        WorldConfig {
            source: SourceChoice::Vision,
            ..WorldConfig::default()
        }
        .online()
    }
}

impl Perception for VisionPerception {
    fn perceive(&mut self, packets: &[SimPacket], _truth: &Frame) -> Option<Frame> {
        for packet in packets {
            match packet {
                SimPacket::Vision { receive_ns, packet } => {
                    self.frames.push_vision(*receive_ns, packet);
                }
                SimPacket::Referee { receive_ns, packet } => {
                    self.frames.push_referee(*receive_ns, packet);
                }
            }
        }
        self.frames.newest_frame()
    }
}

/// The robots' brains for one episode.
pub trait Policy {
    /// What the policy records about its choices (e.g. the skill per robot).
    type Decision: Clone + std::fmt::Debug + Serialize;

    /// Commands for `frame` at episode time `now_s`; decisions worth recording go to
    /// `decisions`.
    fn act(
        &mut self,
        frame: &Frame,
        now_s: f64,
        commands: &mut Vec<RobotCommand>,
        decisions: &mut Vec<Self::Decision>,
    );
}

/// One episode to run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EpisodeSpec {
    pub cell: Cell,
    pub approach: Approach,
    /// Index of the episode within its cell and approach.
    pub index: u32,
    /// The episode's own seed (derived from the run's seed, the cell, the approach and the
    /// index).
    pub seed: u64,
}

/// How an episode went.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EpisodeResult {
    pub spec: EpisodeSpec,
    pub outcome: Outcome,
    /// Episode time (s) at the decision.
    pub duration_s: f64,
    /// Kicks fired by any robot.
    pub kicks: u64,
}

/// A decision with its episode time and the log time of the frame it was made on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Timed<D> {
    /// Episode time (s): 0 when the robots start, [`WARMUP_S`] after the recording's first
    /// frame.
    pub t_s: f64,
    /// The decided-on frame's `log_time_ns` (ns since the Unix epoch, the receive clock the
    /// recording's messages carry), to join the decisions with the log's frames.
    pub log_time_ns: i64,
    #[serde(flatten)]
    pub decision: D,
}

/// Everything an episode sent and decided, for `--record`, and what really happened, for
/// `validate --experiments` to check the labels of the recording against.
#[derive(Clone, Debug)]
pub struct Recording<D> {
    pub packets: Vec<SimPacket>,
    pub decisions: Vec<Timed<D>>,
    /// The true state at every frame whose packets were sent (simulated time, warm-up
    /// included; the decisions' times are episode times, [`WARMUP_S`] less).
    pub truth: Vec<Frame>,
    /// Every kicker firing, in order.
    pub kicks: Vec<SimKick>,
}

impl<D> Recording<D> {
    fn new() -> Self {
        Recording {
            packets: Vec::new(),
            decisions: Vec::new(),
            truth: Vec::new(),
            kicks: Vec::new(),
        }
    }
}

/// SplitMix64: a well-mixed 64-bit value from any input (Steele, Lea & Flood 2014), used to
/// derive independent seeds.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Runs one episode. With `record`, also returns every packet and decision, and goes on for
/// [`RECORD_TAIL_S`] after the decision.
pub fn run_episode<P: Policy, V: Perception>(
    params: &SimParams,
    spec: &EpisodeSpec,
    policy: &mut P,
    perception: &mut V,
    record: bool,
) -> (EpisodeResult, Option<Recording<P::Decision>>) {
    let geometry = Division::B.geometry();
    let mut sim = Simulator::new(params.clone(), geometry, mix(spec.seed ^ 1));
    let layout = Layout {
        center_to_dribbler_m: params.robot.center_to_dribbler_m,
        ball_radius_m: params.ball.radius_m,
    };
    sim.apply(&scenario::setup(&spec.cell, &layout, mix(spec.seed ^ 2)));
    let mut renderer = Renderer::new(params, mix(spec.seed ^ 3));
    let referee = running_referee();
    let mut judge = Judge::new();
    let mut recording = record.then(Recording::new);
    let mut packets = Vec::new();
    let mut commands = Vec::new();
    let mut decisions = Vec::new();
    let start_s = WARMUP_S;
    let mut decided = None;
    loop {
        let truth = sim.truth_frame(&referee);
        packets.clear();
        renderer.render(&truth, &mut packets);
        let seen = perception.perceive(&packets, &truth);
        let now_s = truth.t_s - start_s;
        commands.clear();
        decisions.clear();
        if now_s >= 0.0 {
            if decided.is_none()
                && let Some(outcome) = judge.observe(&truth)
            {
                decided = Some(EpisodeResult {
                    spec: *spec,
                    outcome,
                    duration_s: now_s,
                    kicks: sim.stats().kicks,
                });
            }
            if let Some(result) = decided
                && (recording.is_none() || now_s >= result.duration_s + RECORD_TAIL_S)
            {
                return (result, recording);
            }
            if let Some(frame) = &seen {
                policy.act(frame, now_s, &mut commands, &mut decisions);
            }
        }
        if let Some(rec) = &mut recording {
            rec.packets.extend(packets.iter().cloned());
            let log_time_ns = seen.as_ref().map_or(0, |f| f.log_time_ns);
            rec.decisions.extend(decisions.iter().map(|d| Timed {
                t_s: now_s,
                log_time_ns,
                decision: d.clone(),
            }));
            rec.truth.push(truth);
        }
        sim.step_frame(&commands);
        if let Some(rec) = &mut recording {
            rec.kicks.extend_from_slice(sim.kicks());
        }
    }
}
