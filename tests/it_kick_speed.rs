//! Kick speeds on `match-11v11.log.gz`: the speed the ball reaches after a kick, the same on
//! the tracker and on the vision path (issue #20: within 0.2 m/s), and against the truth.

use ssl_skills::events::{Event, EventConfig, EventDetector, Kick};
use ssl_skills::input::{MessageStream, OpenOptions, open};
use ssl_skills::world::{RobotKey, SourceChoice, WorldConfig, frame_builder::frames};

use crate::common::reference;
use crate::it_events::{robot, truth};

/// The kicks of a log with the world built from `source`.
fn kicks_on(name: &str, source: SourceChoice) -> Vec<Kick> {
    let records = open(&reference(name), OpenOptions::default()).expect("opens");
    let world = WorldConfig {
        source,
        ..WorldConfig::default()
    };
    let mut detector = EventDetector::new(EventConfig::default());
    let mut events = Vec::new();
    for frame in frames(MessageStream::new(records), &world) {
        detector.push(&frame, &mut events);
    }
    detector.finish(&mut events);
    events
        .into_iter()
        .filter_map(|e| match e {
            Event::Kick(k) => Some(k),
            _ => None,
        })
        .collect()
}

/// Our kick of `who` nearest to `t` (Unix s), within 50 ms (the kick-matching rule of
/// `it_events`).
fn find(kicks: &[Kick], who: RobotKey, t: f64) -> Option<&Kick> {
    let off = |k: &Kick| (k.log_time_ns as f64 * 1e-9 - t).abs();
    kicks
        .iter()
        .filter(|k| k.kicker == who && off(k) <= 0.05)
        .min_by(|a, b| off(a).total_cmp(&off(b)))
}

#[test]
fn kick_speeds_agree_between_the_tracker_and_the_vision_path() {
    let name = "match-11v11.log.gz";
    let tracker = kicks_on(name, SourceChoice::Tracker);
    let vision = kicks_on(name, SourceChoice::Vision);
    let truth = truth(name);
    let (mut both, mut worst_pair) = (0usize, 0.0f64);
    let (mut worst_tracker, mut worst_vision) = (0.0f64, 0.0f64);
    let (mut sum_tracker, mut sum_vision) = (0.0, 0.0);
    for true_kick in truth["kicks"].as_array().unwrap() {
        let who = robot(true_kick).unwrap();
        let t = true_kick["t"].as_f64().unwrap();
        let speed = true_kick["speed"].as_f64().unwrap();
        let (Some(a), Some(b)) = (find(&tracker, who, t), find(&vision, who, t)) else {
            let near = |kicks: &[Kick]| {
                kicks
                    .iter()
                    .filter(|k| (k.log_time_ns as f64 * 1e-9 - t).abs() < 0.5)
                    .map(|k| (k.log_time_ns as f64 * 1e-9 - t, k.kicker, k.speed_mps))
                    .collect::<Vec<_>>()
            };
            eprintln!(
                "{name}: kick at {t:.3} by {who:?} ({speed:.2} m/s) not found on both paths; \
                 within 0.5 s, tracker {:?}, vision {:?}",
                near(&tracker),
                near(&vision)
            );
            continue;
        };
        both += 1;
        let pair = (a.speed_mps - b.speed_mps).abs();
        if pair > 0.2 {
            eprintln!(
                "{name}: kick at {t:.3} by {who:?}: tracker {:.2}, vision {:.2}, truth {speed:.2}",
                a.speed_mps, b.speed_mps
            );
        }
        worst_pair = worst_pair.max(pair);
        worst_tracker = worst_tracker.max((a.speed_mps - speed).abs());
        worst_vision = worst_vision.max((b.speed_mps - speed).abs());
        sum_tracker += (a.speed_mps - speed).abs();
        sum_vision += (b.speed_mps - speed).abs();
    }
    let n = truth["kicks"].as_array().unwrap().len();
    eprintln!(
        "{name}: {both}/{n} kicks found on both paths; |tracker − vision| max {worst_pair:.3} m/s; \
         against the truth: tracker mean {:.3} / max {worst_tracker:.3}, vision mean {:.3} / \
         max {worst_vision:.3} m/s",
        sum_tracker / both.max(1) as f64,
        sum_vision / both.max(1) as f64,
    );
    assert_eq!(both, n, "every true kick found on both paths");
    assert!(
        worst_pair <= 0.2,
        "tracker and vision differ by {worst_pair} m/s"
    );
}
