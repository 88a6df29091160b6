//! `ssl-skills simulate game`: a free-play game of two six-robot teams on the executor in the
//! embedded simulator ([`crate::sim::game`]), written as an SSL log (the rendered vision and
//! the referee, readable by every other subcommand) or, for a `.mcap` file, as an MCAP with
//! the same channels plus the executor's decisions as JSON on [`DECISIONS_TOPIC`]. `validate`
//! plays its games here too.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::{Context as _, bail};
use prost::Message as _;

use super::{Context, Outcome};
use crate::executor::ExecutorParams;
use crate::input::log_format::type_id;
use crate::input::mcap_writer::{McapWriteOptions, McapWriter};
use crate::input::{LogWriter, WriteOptions};
use crate::sim::SimPacket;
use crate::sim::episode::VisionPerception;
use crate::sim::game::lineup::{Lineup, check_speed_scale};
use crate::sim::game::teams::GameDecision;
use crate::sim::game::{Game, GameConfig, GameSpec, run_game};
use crate::sim::vision::receive_ns_at;
use crate::world::{Frame, Team};

/// The MCAP topic of the game's decisions: one JSON message per ball-playing robot per tick.
pub(super) const DECISIONS_TOPIC: &str = "/ssl_skills/decisions";
/// The JSON Schema of [`crate::sim::game::teams::GameDecision`] as serialised.
const DECISION_SCHEMA: &str = r##"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "GameDecision",
  "type": "object",
  "properties": {
    "t_s": {"type": "number", "description": "simulated time of the tick (s)"},
    "robot": {"type": "object", "properties": {"team": {"enum": ["yellow", "blue"]}, "id": {"type": "integer"}}},
    "behaviour": {"enum": ["sda", "clear-ball", "drive-to-ball", "get-open", "mark", "keep", "restart-spot"]},
    "intent": {"type": ["object", "null"], "properties": {"kind": {"enum": ["pass", "shot", "clear"]}, "receiver": {"type": "object"}}},
    "skill": {"enum": ["K", "A-D", "D-R", "D-M", null]},
    "chosen": {"enum": ["K", "A-D", "D-R", "D-M", null]},
    "evaluation": {"type": ["number", "null"]},
    "aligned": {"type": ["boolean", "null"]},
    "threat": {"type": ["boolean", "null"]},
    "progress": {"type": ["string", "null"]}
  }
}"##;

/// `TEAM=VALUE` of `--speed-scale` and `--team-name`: the team, and the text after `=`.
fn team_value(arg: &str) -> Result<(Team, &str), String> {
    let (team, value) = arg
        .split_once('=')
        .ok_or_else(|| format!("expected TEAM=VALUE (yellow=… or blue=…), not `{arg}`"))?;
    let team = match team.trim().to_ascii_lowercase().as_str() {
        "yellow" => Team::Yellow,
        "blue" => Team::Blue,
        other => return Err(format!("the team is yellow or blue, not `{other}`")),
    };
    Ok((team, value.trim()))
}

/// Parses `--speed-scale TEAM=S`.
pub(super) fn parse_speed_scale(arg: &str) -> Result<(Team, f64), String> {
    let (team, value) = team_value(arg)?;
    let scale = value
        .parse::<f64>()
        .map_err(|e| format!("speed scale `{value}`: {e}"))?;
    Ok((team, check_speed_scale(scale)?))
}

/// Parses `--team-name TEAM=NAME`.
pub(super) fn parse_team_name(arg: &str) -> Result<(Team, String), String> {
    let (team, name) = team_value(arg)?;
    if name.is_empty() {
        return Err("a team name must not be empty".to_owned());
    }
    Ok((team, name.to_owned()))
}

/// The lineup of `simulate game`: the default names and speeds, changed per team.
pub(super) fn lineup(speed_scales: &[(Team, f64)], names: &[(Team, String)]) -> Lineup {
    let mut lineup = Lineup::default();
    for &(team, scale) in speed_scales {
        lineup.side_mut(team).speed_scale = scale;
    }
    for (team, name) in names {
        lineup.side_mut(*team).name.clone_from(name);
    }
    lineup
}

/// Plays one game with the configured thresholds, the robots seeing the rendered vision
/// through the world model (as `simulate` does).
pub(super) fn play(
    context: &Context,
    minutes: f64,
    seed: u64,
    lineup: Lineup,
    on_true_frame: &mut dyn FnMut(&Frame),
) -> anyhow::Result<Game> {
    if !(minutes > 0.0 && minutes.is_finite()) {
        bail!("--minutes must be a positive number, not {minutes}");
    }
    let config = GameConfig {
        sim: context.config.sim.clone(),
        executor: free_play_executor(context),
        events: context.config.events.clone(),
        labels: context.config.labels.clone(),
    };
    let mut perception = VisionPerception::new(VisionPerception::online_config());
    Ok(run_game(
        &config,
        &GameSpec {
            minutes,
            seed,
            lineup,
        },
        &mut perception,
        on_true_frame,
    ))
}

/// How many standard deviations of the kicker's speed spread a planned pass stays below the
/// receivable speed: 3, the usual three-sigma margin. A pass planned to arrive exactly at the
/// events' `receiver_max_ball_speed_mps` arrives faster half the time (the kicker's 2 % spread
/// is 0.08 m/s at 4 m/s), and the events then rightly call it a clear: 22 of 46 passes of a
/// 20-minute game were.
const PASS_SPEED_MARGIN_SIGMAS: f64 = 3.0;

/// The executor of free play: the configured labeller thresholds, and passes sized for the
/// receiver (see [`crate::executor::params::KickParams::pass_arrival_speed_mps`]): to arrive
/// [`PASS_SPEED_MARGIN_SIGMAS`] of the simulated kicker's speed spread (at the fastest pass)
/// below the speed a robot still receives.
fn free_play_executor(context: &Context) -> ExecutorParams {
    let mut executor = ExecutorParams {
        labels: context.config.labels.clone(),
        ..ExecutorParams::default()
    };
    let spread_mps = context.config.sim.robot.kick_speed_noise_rel * executor.labels.pass_speed_mps;
    executor.kick.pass_arrival_speed_mps = Some(
        context.config.events.receiver_max_ball_speed_mps - PASS_SPEED_MARGIN_SIGMAS * spread_mps,
    );
    executor
}

fn encode(packet: &SimPacket) -> (i32, Vec<u8>) {
    match packet {
        SimPacket::Vision { packet, .. } => (type_id::VISION_2014, packet.encode_to_vec()),
        SimPacket::Referee { packet, .. } => (type_id::REFEREE, packet.encode_to_vec()),
    }
}

/// Writes a game to `path`: MCAP with the decisions for `.mcap`, else an indexed SSL log.
pub(super) fn write_game(path: &Path, game: &Game, processing_s: f64) -> anyhow::Result<()> {
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let out = BufWriter::new(file);
    let is_mcap = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"));
    if !is_mcap {
        let options = WriteOptions {
            gzip: false,
            index: true,
        };
        return write_log(out, &game.packets, options);
    }
    let options = McapWriteOptions {
        source: Some("ssl-skills simulate game".to_owned()),
        ..McapWriteOptions::default()
    };
    let mut mcap = McapWriter::new(out, &options)?;
    let write_decision = |mcap: &mut McapWriter<_>, d: &GameDecision| -> anyhow::Result<()> {
        let json = serde_json::to_vec(d)?;
        let t = receive_ns_at(d.t_s, processing_s);
        mcap.write_json(DECISIONS_TOPIC, "GameDecision", DECISION_SCHEMA, t, &json)?;
        Ok(())
    };
    let mut decisions = game.decisions.iter().peekable();
    for packet in &game.packets {
        let receive_ns = packet.receive_ns();
        // Each tick's decisions go out with the frame they acted on.
        while let Some(d) = decisions.next_if(|d| receive_ns_at(d.t_s, processing_s) <= receive_ns)
        {
            write_decision(&mut mcap, d)?;
        }
        let (kind, bytes) = encode(packet);
        mcap.write_record(receive_ns, kind, &bytes)?;
    }
    for d in decisions {
        write_decision(&mut mcap, d)?;
    }
    mcap.finish()?.flush()?;
    Ok(())
}

/// Writes the simulator's packets to `out` as an SSL log.
pub(super) fn write_log<W: Write>(
    out: W,
    packets: &[SimPacket],
    options: WriteOptions,
) -> anyhow::Result<()> {
    let mut log = LogWriter::new(out, options)?;
    for packet in packets {
        let (kind, bytes) = encode(packet);
        log.write_record(packet.receive_ns(), kind, &bytes)?;
    }
    log.finish()?.flush()?;
    Ok(())
}

/// `simulate game`.
pub(super) fn run(
    context: &Context,
    minutes: f64,
    seed: u64,
    lineup: Lineup,
    record: Option<&Path>,
) -> anyhow::Result<Outcome> {
    let Some(path) = record else {
        bail!("`simulate game` needs --record FILE (.log, or .mcap for the decisions too)");
    };
    let names = format!(
        "{} (×{}) : {} (×{})",
        lineup.yellow.name, lineup.yellow.speed_scale, lineup.blue.name, lineup.blue.speed_scale
    );
    let game = play(context, minutes, seed, lineup, &mut |_| {})?;
    write_game(path, &game, context.config.sim.vision.processing_s)
        .with_context(|| format!("writing {}", path.display()))?;
    if !context.quiet {
        eprintln!(
            "simulated a {minutes}-minute game (seed {seed}, {names}): {:.1} s, score {} : {}, \
             {} kicks, {} possessions; wrote {}",
            game.duration_s,
            game.score.0,
            game.score.1,
            game.truth.kicks.len(),
            game.truth.possessions.len(),
            path.display()
        );
    }
    Ok(Outcome::Success)
}
