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

/// Per log: (kick precision, kick recall, pass outcome accuracy, possession match rate).
fn scores(name: &str) -> (f64, f64, f64, f64) {
    let (kicks, possessions) = detect(&reference(name));
    let truth = truth(name);
    let true_kicks = truth["kicks"].as_array().unwrap();
    let start_unix = truth["log"]["first_message_ns"].as_i64().unwrap();
    let _ = start_unix;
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
    // Pass outcomes: every true pass, through its kick.
    let passes = truth["passes"].as_array().unwrap();
    let mut right = 0usize;
    for pass in passes {
        let kick = pass["kick"].as_u64().unwrap() as usize;
        let outcome = pass["outcome"].as_str().unwrap();
        let ours = matched_kick[kick].map(|j| &kicks[j]);
        let ok = ours.is_some_and(|k| k.target == KickTarget::Pass && k.outcome.name() == outcome);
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
    let possession_rate = hits as f64 / true_possessions.len().max(1) as f64;
    eprintln!(
        "{name}: kicks {} ours / {} true, precision {precision:.3}, recall {recall:.3}; pass outcomes {right}/{}; possessions {hits}/{} (ours {})",
        kicks.len(),
        true_kicks.len(),
        passes.len(),
        true_possessions.len(),
        possessions.len()
    );
    (precision, recall, pass_accuracy, possession_rate)
}

#[test]
fn events_match_the_ground_truth_of_short_6v6() {
    let (precision, recall, passes, possessions) = scores("short-6v6.log");
    assert!(
        precision >= 0.98 && recall >= 0.98,
        "kicks {precision} {recall}"
    );
    assert!(passes >= 0.95, "pass outcomes {passes}");
    assert!(possessions >= 0.95, "possessions {possessions}");
}

#[test]
fn events_match_the_ground_truth_of_match_11v11() {
    let (precision, recall, passes, possessions) = scores("match-11v11.log.gz");
    assert!(
        precision >= 0.98 && recall >= 0.98,
        "kicks {precision} {recall}"
    );
    assert!(passes >= 0.95, "pass outcomes {passes}");
    assert!(possessions >= 0.95, "possessions {possessions}");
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
