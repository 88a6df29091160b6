//! `ssl-skills live --team blue|yellow --robot ID [--target X,Y|goal]`: the executor for one
//! robot on network vision, its commands sent to a simulator (or a base station speaking the
//! SSL simulation protocol), optionally recorded.
//!
//! The loop: every datagram from the link is recorded (if asked), league streams go through the
//! same `FrameBuilder` a log does (with [`WorldConfig::online`]'s windows, since the robot is
//! controlled from it), and each new frame gets one `Executor::tick`, whose command
//! goes out at once (and is re-sent by the link until the next one). The simulator's
//! `dribbler_ball_contact` feedback is handed to the executor before each tick. The run ends at
//! `--duration`, with `--once` when the job is done or failed, or on Ctrl-C / SIGTERM; then the
//! robot is stopped and the recording is finished (index and summary), so it stays valid.

use std::net::Ipv4Addr;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, bail};
use clap::{Args, ValueEnum};
use nalgebra::Vector2;
use prost::Message as _;

use super::recording::Recording;
use super::{Context, Outcome};
use crate::executor::motion::LastCommands;
use crate::executor::{Executor, ExecutorParams, Failure, Progress, RobotCommand, Status, Target};
use crate::labels::Skill;
use crate::link::config::{DEFAULT_REFEREE, DEFAULT_TRACKER, DEFAULT_VISION, parse_listen};
use crate::link::{Channel, ChannelStats, Link, LinkConfig, SimulatorAddress, Traffic};
use crate::proto;
use crate::world::{Frame, FrameBuilder, RobotKey, SourceChoice, Team, WorldConfig};

/// A team on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(super) enum TeamArg {
    Blue,
    Yellow,
}

impl From<TeamArg> for Team {
    fn from(team: TeamArg) -> Team {
        match team {
            TeamArg::Blue => Team::Blue,
            TeamArg::Yellow => Team::Yellow,
        }
    }
}

#[derive(Debug, Args)]
pub(super) struct LiveArgs {
    /// The robot's team.
    #[arg(long, value_enum)]
    team: TeamArg,
    /// The robot's number.
    #[arg(long, value_name = "ID")]
    robot: u32,
    /// Where the ball should go: `X,Y` in metres (a pass), or `goal` (a shot at the opponents'
    /// goal; which end that is comes from the referee, +x when it does not say).
    #[arg(long, default_value = "goal", value_name = "X,Y|goal")]
    target: String,
    /// Where vision arrives: a multicast group to join or a unicast address to bind, as
    /// `HOST:PORT` or a port alone (224.5.23.2:10020 is the simulators'; ssl-vision uses 10006).
    #[arg(long, default_value = "224.5.23.2:10020", value_name = "ADDR")]
    vision: String,
    /// Where tracker packets arrive, or `off`.
    #[arg(long, default_value = "224.5.23.2:10010", value_name = "ADDR|off")]
    tracker: String,
    /// Where the game controller's referee messages arrive, or `off`.
    #[arg(long, default_value = "224.5.23.1:10003", value_name = "ADDR|off")]
    referee: String,
    /// The local interface to join multicast groups on.
    #[arg(long, default_value = "0.0.0.0", value_name = "IP")]
    interface: Ipv4Addr,
    /// The simulator: `udp://HOST[:PORT]`, PORT its control port (default 10300); robot
    /// commands go to PORT+1 (blue) or PORT+2 (yellow).
    #[arg(long, default_value = "udp://127.0.0.1:10300", value_name = "URL")]
    simulator: String,
    /// How often the latest command is re-sent (Hz); grSim stops a robot after 1 s without one,
    /// the ER-Force simulator after 0.1 s.
    #[arg(long, default_value_t = crate::link::config::DEFAULT_RESEND_HZ, value_name = "HZ")]
    resend_hz: f64,
    /// Stop after this many seconds (default: run until Ctrl-C).
    #[arg(long, value_name = "SECONDS")]
    duration: Option<f64>,
    /// Stop when the job ends (the ball kicked toward the target, or the skill failed)
    /// instead of starting the next one.
    #[arg(long)]
    once: bool,
    /// Record everything received and sent into DIR: `live.log` (SSL log) and `live.mcap`
    /// (league channels, simulation-protocol traffic, executor decisions).
    #[arg(long, value_name = "DIR")]
    record: Option<PathBuf>,
}

/// Where p_t is.
#[derive(Clone, Copy, Debug, PartialEq)]
enum TargetArg {
    Point(Vector2<f64>),
    OpponentGoal,
}

fn parse_target(text: &str) -> Result<TargetArg> {
    if text.eq_ignore_ascii_case("goal") {
        return Ok(TargetArg::OpponentGoal);
    }
    let parse = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    match text.split_once(',').map(|(x, y)| (parse(x), parse(y))) {
        Some((Some(x), Some(y))) => Ok(TargetArg::Point(Vector2::new(x, y))),
        _ => bail!("--target {text:?} is neither `X,Y` (metres) nor `goal`"),
    }
}

impl TargetArg {
    /// The executor's target on this frame.
    fn resolve(self, frame: &Frame, team: Team) -> Target {
        match self {
            TargetArg::Point(p) => Target::Point(p),
            // The opponents' goal is on the half they defend.
            TargetArg::OpponentGoal => match frame.referee.positive_half {
                Some(defender) if defender == team => Target::Goal(-1.0),
                _ => Target::Goal(1.0),
            },
        }
    }
}

fn listen(
    text: &str,
    default: std::net::SocketAddr,
    what: &str,
) -> Result<Option<std::net::SocketAddr>> {
    if text.eq_ignore_ascii_case("off") {
        return Ok(None);
    }
    parse_listen(text, default)
        .map(Some)
        .with_context(|| format!("--{what}"))
}

/// What the run did, for the summary.
#[derive(Debug, Default)]
struct Tally {
    frames: u64,
    ticks: u64,
    /// Ticks per skill that produced the command, in `Skill::ALL` order.
    by_skill: [u64; 4],
    done: u64,
    /// Jobs that failed, with why, in the order they failed.
    failed: Vec<Failure>,
    undecodable: u64,
}

pub(super) fn run(context: &Context, args: &LiveArgs) -> Result<Outcome> {
    let team = Team::from(args.team);
    let robot = RobotKey {
        team,
        id: args.robot,
    };
    let target = parse_target(&args.target)?;
    if !(args.resend_hz.is_finite() && args.resend_hz > 0.0) {
        bail!(
            "--resend-hz must be a positive number, not {}",
            args.resend_hz
        );
    }
    let simulator = SimulatorAddress::parse(&args.simulator).context("--simulator")?;
    let config = LinkConfig {
        vision: listen(&args.vision, DEFAULT_VISION, "vision")?
            .context("--vision cannot be off: the executor needs vision")?,
        tracker: listen(&args.tracker, DEFAULT_TRACKER, "tracker")?,
        referee: listen(&args.referee, DEFAULT_REFEREE, "referee")?,
        interface: args.interface,
        simulator,
        teams: vec![team],
        resend_period: Duration::from_secs_f64(1.0 / args.resend_hz),
    };
    let mut link = Link::open(&config, args.record.is_some())?;
    let mut recording = args
        .record
        .as_deref()
        .map(|dir| Recording::create(dir, "live"))
        .transpose()?;
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, stop.clone())
            .context("cannot catch Ctrl-C to stop cleanly")?;
    }
    if !context.quiet {
        let show = |c: Channel| {
            link.local_addr(c)
                .map_or("off".to_owned(), |a| a.to_string())
        };
        eprintln!(
            "live: {} robot {} → {}; listening: vision {}, tracker {}, referee {} (Ctrl-C stops)",
            team.name(),
            robot.id,
            config.simulator.team(team),
            show(Channel::Vision),
            show(Channel::Tracker),
            show(Channel::Referee),
        );
    }
    let mut world: WorldConfig = context.config.world.clone();
    // Without a tracker there is nothing to wait for: decide on vision at once.
    if config.tracker.is_none() && world.source == SourceChoice::Auto {
        world.source = SourceChoice::Vision;
    }
    let mut builder = FrameBuilder::new(world.online());
    let mut executor = Executor::new(ExecutorParams::default());
    let mut tally = Tally::default();
    let mut last = LastCommands::default();
    let started = Instant::now();
    let deadline = args
        .duration
        .map(|s| started + Duration::from_secs_f64(s.max(0.0)));
    let mut warned_silence = false;
    let mut first_error = None;
    while !stop.load(Ordering::Relaxed) && deadline.is_none_or(|d| Instant::now() < d) {
        let Some(traffic) = link.recv_timeout(Duration::from_millis(50)) else {
            if !warned_silence
                && !context.quiet
                && tally.frames == 0
                && started.elapsed() > Duration::from_secs(3)
            {
                warned_silence = true;
                eprintln!(
                    "warning: no frames after 3 s; is the simulator sending vision to {}?",
                    config.vision
                );
            }
            continue;
        };
        if let Some(recording) = &mut recording {
            recording.traffic(&traffic)?;
        }
        match link.decode(&traffic) {
            Some(Ok(message)) => builder.push(&message),
            Some(Err(error)) => {
                tally.undecodable += 1;
                if context.strict {
                    bail!("{}: {error} (--strict)", traffic.channel.name());
                }
                first_error.get_or_insert_with(|| format!("{}: {error}", traffic.channel.name()));
                continue;
            }
            None => continue,
        }
        let mut latest = None;
        while let Some(frame) = builder.pop_frame() {
            tally.frames += 1;
            latest = Some(frame);
        }
        let Some(frame) = latest else { continue };
        if let Some(feedback) = link.feedback(robot) {
            executor.feedback(&feedback);
        }
        let (command, status) = executor.tick(
            &frame,
            robot,
            target.resolve(&frame, team),
            frame.t_s,
            &last,
        );
        // Only our own team is linked, so sending cannot be refused.
        let _ = link.send(&[command]);
        last.record(&frame, &[command], frame.t_s);
        tally.ticks += 1;
        if let Some(i) = status
            .skill
            .and_then(|skill| Skill::ALL.iter().position(|s| *s == skill))
        {
            tally.by_skill[i] += 1;
        }
        if let Some(recording) = &mut recording {
            let decision = decision_proto(
                &frame,
                robot,
                target.resolve(&frame, team),
                &status,
                &command,
                &link,
            );
            recording.decision(frame.log_time_ns, &decision.encode_to_vec())?;
        }
        let job_over = match status.progress {
            Progress::Done => {
                tally.done += 1;
                true
            }
            Progress::Failed(Failure::NotSeen) | Progress::InProgress => false,
            Progress::Failed(why) => {
                tally.failed.push(why);
                true
            }
        };
        if job_over {
            if args.once {
                break;
            }
            executor.reset();
        }
    }
    let elapsed = started.elapsed();
    let rest = link_close(link, robot, &mut recording)?;
    let paths = recording.map(Recording::finish).transpose()?;
    print_summary(elapsed, &tally, &rest);
    if let Some((log, mcap)) = paths {
        println!("recorded: {} and {}", log.display(), mcap.display());
    }
    let lost: u64 = rest
        .stats
        .iter()
        .map(|(_, s)| s.malformed + s.unexpected + s.dropped)
        .sum();
    if lost > 0 {
        if !context.quiet {
            eprintln!(
                "warning: {lost} datagrams were malformed, unexpected or dropped{}",
                first_error
                    .map(|e| format!(" (first: {e})"))
                    .unwrap_or_default()
            );
        }
        return Ok(Outcome::DataSkipped);
    }
    Ok(Outcome::Success)
}

/// What is left once the link is closed.
struct Closed {
    stats: Vec<(Channel, ChannelStats)>,
    errors: Vec<(Team, String, u64)>,
}

/// Stops the robot, closes the link and records what was still queued.
fn link_close(link: Link, robot: RobotKey, recording: &mut Option<Recording>) -> Result<Closed> {
    let errors = link.control_errors();
    let stats_before = link.stats();
    let queued: Vec<Traffic> = link.close(&[robot]);
    if let Some(recording) = recording {
        for traffic in &queued {
            recording.traffic(traffic)?;
        }
    }
    Ok(Closed {
        stats: stats_before,
        errors,
    })
}

fn skill_proto(skill: Skill) -> proto::ExecutorSkill {
    match skill {
        Skill::Kick => proto::ExecutorSkill::Kick,
        Skill::AlignNonDribbling => proto::ExecutorSkill::AlignNonDribbling,
        Skill::DribblingRotate => proto::ExecutorSkill::DribblingRotate,
        Skill::DribblingMove => proto::ExecutorSkill::DribblingMove,
    }
}

fn progress_proto(progress: Progress) -> proto::ExecutorProgress {
    use proto::ExecutorProgress as P;
    match progress {
        Progress::InProgress => P::InProgress,
        Progress::Done => P::Done,
        Progress::Failed(Failure::BallLost) => P::BallLost,
        Progress::Failed(Failure::Timeout) => P::Timeout,
        Progress::Failed(Failure::Blocked) => P::Blocked,
        Progress::Failed(Failure::DribbleLimit) => P::DribbleLimit,
        Progress::Failed(Failure::NotSeen) => P::NotSeen,
    }
}

/// One tick as an `ExecutorDecision` (`proto/ssl_skills_executor.proto`).
fn decision_proto(
    frame: &Frame,
    robot: RobotKey,
    target: Target,
    status: &Status,
    command: &RobotCommand,
    link: &Link,
) -> proto::ExecutorDecision {
    let p_t = target.point(frame);
    proto::ExecutorDecision {
        frame_time_ns: Some(frame.log_time_ns),
        robot: Some(proto::RobotId {
            id: Some(robot.id),
            team: Some(crate::link::simulator::proto_team(robot.team) as i32),
        }),
        target: Some(proto::Vector2 {
            x: Some(p_t.x as f32),
            y: Some(p_t.y as f32),
        }),
        evaluation: status.decision.map(|d| d.evaluation),
        aligned: status.decision.map(|d| d.aligned),
        threat: status.decision.map(|d| d.threat),
        chosen: status.decision.map(|d| skill_proto(d.skill) as i32),
        running: status.skill.map(|s| skill_proto(s) as i32),
        progress: Some(progress_proto(status.progress) as i32),
        command: Some(command.to_proto()),
        dribbler_ball_contact: link.feedback(robot).and_then(|f| f.dribbler_ball_contact),
    }
}

/// " (blocked, timeout)": why the failed jobs failed, or nothing when none did.
fn failure_reasons(failed: &[Failure]) -> String {
    if failed.is_empty() {
        return String::new();
    }
    let reasons: Vec<&str> = failed.iter().map(|f| f.describe()).collect();
    format!(" ({})", reasons.join(", "))
}

fn print_summary(elapsed: Duration, tally: &Tally, closed: &Closed) {
    println!(
        "live: {:.1} s of wall-clock time (a live run is not deterministic); {} frames, {} ticks, \
         {} jobs done, {} failed{}, {} undecodable datagrams",
        elapsed.as_secs_f64(),
        tally.frames,
        tally.ticks,
        tally.done,
        tally.failed.len(),
        failure_reasons(&tally.failed),
        tally.undecodable
    );
    println!("{:<6} {:>8}", "skill", "ticks");
    for (skill, n) in Skill::ALL.iter().zip(tally.by_skill) {
        println!("{:<6} {:>8}", skill.code(), n);
    }
    println!(
        "{:<30} {:>9} {:>11} {:>9} {:>10} {:>7} {:>6}",
        "channel", "datagrams", "bytes", "malformed", "unexpected", "dropped", "errors"
    );
    for (channel, s) in &closed.stats {
        println!(
            "{:<30} {:>9} {:>11} {:>9} {:>10} {:>7} {:>6}",
            channel.name(),
            s.datagrams,
            s.bytes,
            s.malformed,
            s.unexpected,
            s.dropped,
            s.errors
        );
    }
    for (team, text, n) in &closed.errors {
        println!("simulator error ({} control, {n}×): {text}", team.name());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_parse() {
        assert_eq!(parse_target("goal").unwrap(), TargetArg::OpponentGoal);
        assert_eq!(
            parse_target("1.5,-2").unwrap(),
            TargetArg::Point(Vector2::new(1.5, -2.0))
        );
        assert!(parse_target("1.5").is_err());
        assert!(parse_target("nan,0").is_err());
    }
}
