//! Event detection against the ground truth of the reference logs: kicks (precision and recall,
//! time within 50 ms), pass outcomes, and possession segments (same robot, start and end
//! within 150 ms).

use std::path::Path;

use serde_json::Value;
use ssl_skills::events::{Event, EventConfig, EventDetector, Kick, KickTarget, Possession};
use ssl_skills::input::{MessageStream, OpenOptions, open};
use ssl_skills::world::{RobotKey, Team, WorldConfig, frame_builder::frames};

use crate::common::reference;

/// Every event of a log, with the default world and event settings.
pub fn detect(path: &Path) -> (Vec<Kick>, Vec<Possession>) {
    let records = open(path, OpenOptions::default()).expect("opens");
    let world = WorldConfig::default();
    let mut detector = EventDetector::new(EventConfig::default());
    let mut events = Vec::new();
    for frame in frames(MessageStream::new(records), &world) {
        detector.push(&frame, &mut events);
    }
    detector.finish(&mut events);
    split(events)
}

/// Kicks (in kick order) and possessions of a list of events.
pub fn split(events: Vec<Event>) -> (Vec<Kick>, Vec<Possession>) {
    let mut kicks = Vec::new();
    let mut possessions = Vec::new();
    for event in events {
        match event {
            Event::Kick(k) => kicks.push(k),
            Event::Possession(p) => possessions.push(p),
            Event::Touch(_) => {}
        }
    }
    kicks.sort_by_key(|k| k.index);
    (kicks, possessions)
}

pub fn truth(name: &str) -> Value {
    let text = std::fs::read_to_string(reference(&format!("{name}.truth.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

pub fn robot(value: &Value) -> Option<RobotKey> {
    let team = match value.get("team")?.as_str()? {
        "yellow" => Team::Yellow,
        _ => Team::Blue,
    };
    Some(RobotKey {
        team,
        id: value.get("id").or(value.get("robot_id"))?.as_u64()? as u32,
    })
}

fn secs(ns: i64) -> f64 {
    ns as f64 * 1e-9
}

/// What the event detector scored on one log against its truth.
pub struct Scores {
    pub kick_precision: f64,
    pub kick_recall: f64,
    /// True chip kicks matched and flagged `chipped`, and true chip kicks.
    pub chips: (usize, usize),
    /// Kicks matched whose target (pass, shot, clear) is the truth's, over true kicks.
    pub target_agreement: f64,
    pub pass_outcomes: f64,
    pub possession_precision: f64,
    pub possession_recall: f64,
}

/// Kick targets must agree with the truth for at least this share of the true kicks (an
/// unmatched kick counts as wrong). Set before measuring, from what the motion of a kick can
/// tell: a pass so badly aimed that its line misses every teammate by more than the aim
/// allowance looks like a clear, and a pass along the goal line's direction like a shot; we
/// allow one kick in ten to be of that kind, not more.
const KICK_TARGET_AGREEMENT: f64 = 0.90;

const TARGETS: [KickTarget; 3] = [KickTarget::Pass, KickTarget::Shot, KickTarget::Clear];

fn target_name(target: KickTarget) -> &'static str {
    match target {
        KickTarget::Pass => "pass",
        KickTarget::Shot => "shot",
        KickTarget::Clear => "clear",
    }
}

/// Per log: kicks, kick targets, pass outcomes and possessions against the truth.
fn scores(name: &str) -> Scores {
    let (kicks, possessions) = detect(&reference(name));
    scores_of(name, &kicks, &possessions)
}

/// [`scores`] of events already detected on the log `name`.
pub fn scores_of(name: &str, kicks: &[Kick], possessions: &[Possession]) -> Scores {
    let truth = truth(name);
    let true_kicks = truth["kicks"].as_array().unwrap();
    // Kick matching: same kicker, |Δt| ≤ 50 ms, one-to-one.
    let mut used = vec![false; kicks.len()];
    let mut matched_kick = vec![None; true_kicks.len()];
    for (i, tk) in true_kicks.iter().enumerate() {
        let t = tk["t"].as_f64().unwrap();
        let who = robot(tk).unwrap();
        let best = kicks
            .iter()
            .enumerate()
            .filter(|(j, k)| {
                !used[*j] && k.kicker == who && (secs(k.log_time_ns) - t).abs() <= 0.05
            })
            .min_by(|a, b| {
                (secs(a.1.log_time_ns) - t)
                    .abs()
                    .total_cmp(&(secs(b.1.log_time_ns) - t).abs())
            })
            .map(|(j, _)| j);
        if let Some(j) = best {
            used[j] = true;
            matched_kick[i] = Some(j);
        }
    }
    let hits = matched_kick.iter().flatten().count() as f64;
    let precision = hits / kicks.len().max(1) as f64;
    let recall = hits / true_kicks.len().max(1) as f64;
    for (i, tk) in true_kicks.iter().enumerate() {
        if matched_kick[i].is_none() {
            eprintln!("{name}: missed kick {tk}");
        }
    }
    for (j, k) in kicks.iter().enumerate() {
        if !used[j] {
            eprintln!(
                "{name}: extra kick t={:.3} {:?} speed {:.2} target {:?}",
                secs(k.log_time_ns),
                k.kicker,
                k.speed_mps,
                k.target
            );
        }
    }
    // Chips: every true chip kick, through its match; unmatched ones count as not flagged.
    let true_chips: Vec<usize> = (0..true_kicks.len())
        .filter(|i| true_kicks[*i]["chipped"].as_bool() == Some(true))
        .collect();
    let flagged = true_chips
        .iter()
        .filter(|i| matched_kick[**i].is_some_and(|j| kicks[j].chipped == Some(true)))
        .count();
    // Kick targets: every true kick, through its match (unmatched count as wrong); the
    // confusion matrix has rows truth pass, shot, clear and columns ours, then unmatched.
    let mut confusion = [[0usize; 4]; 3];
    for (i, tk) in true_kicks.iter().enumerate() {
        let want = tk["target"].as_str().unwrap();
        let row = TARGETS
            .iter()
            .position(|t| target_name(*t) == want)
            .unwrap();
        let col = matched_kick[i].map_or(3, |j| {
            TARGETS.iter().position(|t| *t == kicks[j].target).unwrap()
        });
        confusion[row][col] += 1;
        if col != row {
            eprintln!(
                "{name}: kick {i} {tk} → ours {:?}",
                matched_kick[i].map(|j| (kicks[j].target, kicks[j].intended_receiver))
            );
        }
    }
    eprintln!("{name}: kick targets (rows truth pass, shot, clear; columns ours, unmatched)");
    for (target, row) in TARGETS.iter().zip(confusion) {
        eprintln!("  {:<5} {row:?}", target_name(*target));
    }
    let targets_right: usize = (0..3).map(|i| confusion[i][i]).sum();
    let target_agreement = targets_right as f64 / true_kicks.len().max(1) as f64;
    // Pass outcomes: every true pass, through its kick: the flight's outcome (completed,
    // intercepted, deflected, out, ...) must be the truth's. Whether the kick was a pass at all is
    // the kick-target agreement above, asserted on its own, so a kick-target error is not
    // counted twice.
    let passes = truth["passes"].as_array().unwrap();
    let mut right = 0usize;
    for pass in passes {
        let kick = pass["kick"].as_u64().unwrap() as usize;
        let outcome = pass["outcome"].as_str().unwrap();
        let ours = matched_kick[kick].map(|j| &kicks[j]);
        let ok = ours.is_some_and(|k| k.outcome.name() == outcome);
        if ok {
            right += 1;
        } else {
            eprintln!(
                "{name}: pass {pass} vs ours {:?}",
                ours.map(|k| (k.target, k.outcome, k.receiver))
            );
        }
    }
    let pass_accuracy = right as f64 / passes.len().max(1) as f64;
    // Possessions: same robot, start and end within 150 ms.
    let true_possessions = truth["possessions"].as_array().unwrap();
    let mut taken = vec![false; possessions.len()];
    let mut hits = 0usize;
    for tp in true_possessions {
        let who = robot(tp).unwrap();
        let (ts, te) = (
            tp["t_start"].as_f64().unwrap(),
            tp["t_end"].as_f64().unwrap(),
        );
        let found = possessions.iter().enumerate().position(|(j, p)| {
            !taken[j]
                && p.robot == who
                && (secs(p.log_time_start_ns) - ts).abs() <= 0.15
                && (secs(p.log_time_end_ns) - te).abs() <= 0.15
        });
        match found {
            Some(j) => {
                taken[j] = true;
                hits += 1;
            }
            None => {
                let near: Vec<_> = possessions
                    .iter()
                    .filter(|p| p.robot == who && (secs(p.log_time_start_ns) - ts).abs() < 3.0)
                    .map(|p| {
                        (
                            secs(p.log_time_start_ns) - ts,
                            secs(p.log_time_end_ns) - te,
                            p.start,
                            p.end,
                        )
                    })
                    .collect();
                eprintln!("{name}: possession {tp} unmatched; ours nearby: {near:?}");
            }
        }
    }
    for (j, p) in possessions.iter().enumerate() {
        if !taken[j] {
            eprintln!(
                "{name}: spurious possession {:?} {:.3}–{:.3} {:?} → {:?}",
                p.robot,
                secs(p.log_time_start_ns),
                secs(p.log_time_end_ns),
                p.start,
                p.end
            );
        }
    }
    let possession_recall = hits as f64 / true_possessions.len().max(1) as f64;
    let possession_precision = hits as f64 / possessions.len().max(1) as f64;
    eprintln!(
        "{name}: kicks {} ours / {} true, precision {precision:.3}, recall {recall:.3}; kick targets {targets_right}/{}; pass outcomes {right}/{}; possessions {hits} matched of {} true, {} ours",
        kicks.len(),
        true_kicks.len(),
        true_kicks.len(),
        passes.len(),
        true_possessions.len(),
        possessions.len()
    );
    eprintln!("{name}: chips flagged {flagged}/{}", true_chips.len());
    Scores {
        kick_precision: precision,
        kick_recall: recall,
        chips: (flagged, true_chips.len()),
        target_agreement,
        pass_outcomes: pass_accuracy,
        possession_precision,
        possession_recall,
    }
}

/// The thresholds the issues set: kicks ≥ 0.98 (precision and recall), pass outcomes ≥ 0.95,
/// possessions ≥ 0.95 (precision and recall, #11), kick targets ≥ KICK_TARGET_AGREEMENT.
fn check(s: &Scores) {
    assert!(
        s.kick_precision >= 0.98 && s.kick_recall >= 0.98,
        "kicks {} {}",
        s.kick_precision,
        s.kick_recall
    );
    assert!(s.pass_outcomes >= 0.95, "pass outcomes {}", s.pass_outcomes);
    assert!(
        s.possession_precision >= 0.95 && s.possession_recall >= 0.95,
        "possessions: precision {}, recall {}",
        s.possession_precision,
        s.possession_recall
    );
    assert!(
        s.target_agreement >= KICK_TARGET_AGREEMENT,
        "kick targets {}",
        s.target_agreement
    );
}

#[test]
fn events_match_the_ground_truth_of_short_6v6() {
    check(&scores("short-6v6.log"));
}

#[test]
fn events_match_the_ground_truth_of_match_11v11() {
    check(&scores("match-11v11.log.gz"));
}

#[test]
fn last_touches_agree_with_the_referees_game_events() {
    use ssl_skills::config::Config;
    use ssl_skills::pipeline::detect_events;
    for name in ["short-6v6.log", "match-11v11.log.gz"] {
        let run = detect_events(
            &reference(name),
            &OpenOptions::default(),
            &Config::default(),
            &mut |_, _| {},
        )
        .unwrap();
        let truth = truth(name);
        let left = truth["ball_left_field"].as_array().unwrap().len() as u32;
        let goals = truth["goals"].as_array().unwrap().len() as u32;
        let check = run.crosscheck;
        // Every BallLeftField and Goal event of the referee names a robot; ours agree on all.
        assert_eq!(
            (check.ball_left_field, check.goals),
            (left, goals),
            "{name}"
        );
        assert_eq!(
            (check.ball_left_field_agree, check.goals_agree),
            (left, goals),
            "{name}"
        );
        // The tracker of match-11v11 reports every kick (kicked_ball); we find each.
        let kicks = if name.starts_with("match") {
            truth["kicks"].as_array().unwrap().len() as u32
        } else {
            0
        };
        assert_eq!(
            (check.tracker_kicks, check.tracker_kicks_agree),
            (kicks, kicks),
            "{name}"
        );
        // Team possession shares add up to the running time.
        let t = run.team_possession;
        assert!(t.yellow_s > 0.0 && t.blue_s > 0.0, "{name}: {t:?}");
    }
}
