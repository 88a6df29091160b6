//! `simulate … --simulator udp://HOST[:PORT]`: the paper's experiments in an external simulator
//! (grSim, the ER-Force simulator) over the SSL simulation protocol, instead of the embedded
//! one. Each episode teleports the scene the embedded runner starts from (`sim::scenario`),
//! lets the world model settle on the simulator's vision with every robot told to stand still,
//! then runs the same policy (ρ on the executor, ρ₂ getting open, T's behaviour) on every new
//! vision frame and judges the episode from vision with the same judge. Episodes run one after
//! another in wall-clock time, so the results depend on the simulator, the machine's load and
//! the network: they are not deterministic, and the output says so.

use std::net::{Ipv4Addr, SocketAddr};
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, bail};
use indicatif::ProgressBar;
use nalgebra::Vector2;

use crate::executor::{ExecutorParams, RobotCommand};
use crate::link::config::DEFAULT_RESEND_HZ;
use crate::link::{Link, LinkConfig, SimulatorAddress};
use crate::sim::episode::{EpisodeResult, EpisodeSpec, VisionPerception, WARMUP_S, mix};
use crate::sim::policy::ExperimentPolicy;
use crate::sim::scenario::{self, Layout, RHO, RHO2, RobotPlacement, TAKER};
use crate::sim::{Judge, Policy as _};
use crate::world::{Frame, FrameBuilder, RobotKey, Team};

/// How long the simulator may take to answer a teleport (grSim answers every command; the
/// ER-Force simulator only when something is wrong, so silence means accepted). 0.2 s: a
/// dozen vision frames, far more than a loopback or LAN round trip.
const TELEPORT_WAIT: Duration = Duration::from_millis(200);
/// An episode gives up when no vision frame has come for this long. 3 s: the same patience as
/// `live`'s warning; a simulator that sends at 60 Hz is silent that long only when it is not
/// sending to us at all.
const SILENCE: Duration = Duration::from_secs(3);
/// Robot ids a team can field: 0 to 15 (the rules; ssl-vision's patterns).
const MAX_ROBOT_IDS: u32 = 16;

/// Where the external simulator is and where its vision arrives.
#[derive(Clone, Copy, Debug)]
pub(super) struct External {
    pub simulator: SimulatorAddress,
    pub vision: SocketAddr,
    pub interface: Ipv4Addr,
}

/// The one line that says what kind of run this was.
pub(super) const NOTE: &str = "Run in an external simulator in wall-clock time: the results \
     depend on the simulator and the machine's load, and are not deterministic.";

/// Runs `specs` one after another against the external simulator.
pub(super) fn run_episodes(
    external: &External,
    specs: &[EpisodeSpec],
    executor: &ExecutorParams,
    quiet: bool,
    bar: &ProgressBar,
) -> Result<Vec<EpisodeResult>> {
    let config = LinkConfig {
        vision: external.vision,
        tracker: None,
        referee: None,
        interface: external.interface,
        simulator: external.simulator,
        teams: vec![Team::Blue, Team::Yellow],
        resend_period: Duration::from_secs_f64(1.0 / DEFAULT_RESEND_HZ),
    };
    let mut link = Link::open(&config, false)?;
    if !quiet {
        let vision = link
            .local_addr(crate::link::Channel::Vision)
            .map_or_else(|| config.vision.to_string(), |a| a.to_string());
        bar.suspend(|| {
            eprintln!(
                "simulate: external simulator at {}; listening: vision {vision}",
                config.simulator.control
            );
        });
    }
    let mut results = Vec::with_capacity(specs.len());
    for spec in specs {
        match episode(&mut link, spec, executor, &config) {
            Ok(result) => results.push(result),
            Err(error) => {
                link.close(&[RHO, RHO2, TAKER]);
                return Err(error);
            }
        }
        bar.inc(1);
    }
    link.close(&[RHO, RHO2, TAKER]);
    Ok(results)
}

/// One episode: teleport, settle, play, judge.
fn episode(
    link: &mut Link,
    spec: &EpisodeSpec,
    executor: &ExecutorParams,
    config: &LinkConfig,
) -> Result<EpisodeResult> {
    let layout = Layout {
        center_to_dribbler_m: executor.robot.center_to_dribbler_m,
        ball_radius_m: executor.robot.ball_radius_m,
    };
    // The same start (and jitter) as the embedded runner's episode with this seed, with every
    // other robot taken off the field (grSim starts with a full team on each side).
    let mut scene = scenario::setup(&spec.cell, &layout, mix(spec.seed ^ 2));
    for team in [Team::Blue, Team::Yellow] {
        for id in 0..MAX_ROBOT_IDS {
            let key = RobotKey { team, id };
            if scene.robots.iter().all(|r| r.key != key) {
                scene.robots.push(RobotPlacement {
                    key,
                    pos: Vector2::zeros(),
                    theta_rad: 0.0,
                    vel: Vector2::zeros(),
                    present: false,
                });
            }
        }
    }
    let reply = link
        .teleport(&scene, TELEPORT_WAIT)
        .with_context(|| format!("teleporting to {}", config.simulator.control))?;
    if !reply.errors.is_empty() {
        bail!(
            "the simulator at {} refused the teleport: {}",
            config.simulator.control,
            reply.errors.join("; ")
        );
    }
    let stops = [RHO, RHO2, TAKER].map(RobotCommand::stop);
    // Both teams are linked, so no command can be refused.
    let _ = link.send(&stops);
    let mut builder = FrameBuilder::new(VisionPerception::online_config());
    let mut policy = ExperimentPolicy::new(spec, executor);
    let mut judge = Judge::new();
    let (mut commands, mut decisions) = (Vec::new(), Vec::new());
    let teleported = Instant::now();
    let mut last_frame = Instant::now();
    let mut start_s = None;
    loop {
        if last_frame.elapsed() > SILENCE {
            bail!(
                "no vision frame for {} s: is the simulator sending vision to {}?",
                SILENCE.as_secs(),
                config.vision
            );
        }
        let Some(frame) = next_frame(link, &mut builder) else {
            continue;
        };
        last_frame = Instant::now();
        if teleported.elapsed().as_secs_f64() < WARMUP_S {
            let _ = link.send(&stops);
            continue;
        }
        let now_s = frame.t_s - *start_s.get_or_insert(frame.t_s);
        if let Some(outcome) = judge.observe(&frame) {
            let _ = link.send(&stops);
            return Ok(EpisodeResult {
                spec: *spec,
                outcome,
                duration_s: now_s,
                // Only the embedded simulator sees the kicker fire.
                kicks: 0,
            });
        }
        commands.clear();
        decisions.clear();
        policy.act(&frame, now_s, &mut commands, &mut decisions);
        let _ = link.send(&commands);
    }
}

/// The newest frame the datagrams received in the next 50 ms make, if any.
fn next_frame(link: &mut Link, builder: &mut FrameBuilder) -> Option<Frame> {
    let traffic = link.recv_timeout(Duration::from_millis(50))?;
    // Malformed datagrams are counted by the link and skipped.
    let Some(Ok(message)) = link.decode(&traffic) else {
        return None;
    };
    builder.push(&message);
    let mut latest = None;
    while let Some(frame) = builder.pop_frame() {
        latest = Some(frame);
    }
    latest
}
