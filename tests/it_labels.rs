//! Skill labels against the ground truth of the reference logs: the executed maneuver
//! (accuracy ≥ 0.90, confusion matrix printed) and `threat_at_start` (agreement ≥ 0.95).
//! Every true possession counts; one we did not find counts as wrong.

use ssl_skills::config::Config;
use ssl_skills::input::OpenOptions;
use ssl_skills::labels::{PossessionLabel, Skill};
use ssl_skills::pipeline::label_log;

use crate::common::reference;
use crate::it_events::{robot, truth};

/// Our label for each true possession (same robot, start within 150 ms), in truth order.
pub fn matched(name: &str) -> (Vec<serde_json::Value>, Vec<Option<PossessionLabel>>) {
    let run = label_log(
        &reference(name),
        &OpenOptions::default(),
        &Config::default(),
        &mut |_, _| {},
    )
    .expect("labels");
    matched_of(name, &run.labels)
}

/// [`matched`] of labels already made on the log `name`.
pub fn matched_of(
    name: &str,
    labels: &[PossessionLabel],
) -> (Vec<serde_json::Value>, Vec<Option<PossessionLabel>>) {
    let truth = truth(name);
    let possessions = truth["possessions"].as_array().unwrap().clone();
    let mut taken = vec![false; labels.len()];
    let ours = possessions
        .iter()
        .map(|p| {
            let who = robot(p).unwrap();
            let t = p["t_start"].as_f64().unwrap();
            let j = labels.iter().enumerate().position(|(j, l)| {
                !taken[j]
                    && l.robot_id == who.id
                    && l.team_color == who.team.name()
                    && (l.log_time_start_ns as f64 * 1e-9 - t).abs() <= 0.15
            })?;
            taken[j] = true;
            Some(labels[j].clone())
        })
        .collect();
    (possessions, ours)
}

fn scores(name: &str) -> (f64, f64) {
    let (truth, ours) = matched(name);
    scores_of(name, &truth, &ours)
}

/// Maneuver accuracy and threat agreement of matched labels.
pub fn scores_of(
    name: &str,
    truth: &[serde_json::Value],
    ours: &[Option<PossessionLabel>],
) -> (f64, f64) {
    let mut confusion = [[0usize; 5]; 4];
    let mut threat_right = 0usize;
    for (t, o) in truth.iter().zip(ours) {
        let want = Skill::from_code(t["maneuver"].as_str().unwrap()).unwrap();
        let row = Skill::ALL.iter().position(|s| *s == want).unwrap();
        let col = o.as_ref().map_or(4, |l| {
            Skill::ALL.iter().position(|s| *s == l.maneuver).unwrap()
        });
        confusion[row][col] += 1;
        if o.as_ref()
            .is_some_and(|l| l.threat_at_start == t["threat_at_start"].as_bool().unwrap())
        {
            threat_right += 1;
        }
        if col != row {
            eprintln!(
                "{name}: {t} → ours {:?}",
                o.as_ref().map(|l| (l.maneuver, &l.sda_sequence))
            );
        }
    }
    eprintln!(
        "{name}: confusion (rows truth K, A-D, D-R, D-M; columns ours K, A-D, D-R, D-M, unmatched)"
    );
    for (skill, row) in Skill::ALL.iter().zip(confusion) {
        eprintln!("  {:<4} {row:?}", skill.code());
    }
    let right: usize = (0..4).map(|i| confusion[i][i]).sum();
    let n = truth.len() as f64;
    eprintln!(
        "{name}: maneuver {right}/{}, threat_at_start {threat_right}/{}",
        truth.len(),
        truth.len()
    );
    (right as f64 / n, threat_right as f64 / n)
}

#[test]
fn maneuvers_and_threat_match_the_ground_truth_of_short_6v6() {
    let (maneuver, threat) = scores("short-6v6.log");
    assert!(maneuver >= 0.90, "maneuver accuracy {maneuver}");
    assert!(threat >= 0.95, "threat agreement {threat}");
}

#[test]
fn maneuvers_and_threat_match_the_ground_truth_of_match_11v11() {
    let (maneuver, threat) = scores("match-11v11.log.gz");
    assert!(maneuver >= 0.90, "maneuver accuracy {maneuver}");
    assert!(threat >= 0.95, "threat agreement {threat}");
}
