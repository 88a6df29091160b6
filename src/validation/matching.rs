//! One-to-one matching of the labeller's kicks and possessions with the truth's, and the
//! confusion matrices of the skills. Times are simulated seconds on both sides.
//!
//! The match rules are the reference logs' (`docs/labels.md`, "Measured on the reference
//! logs"): a kick matches a true kick of the same kicker within [`KICK_MATCH_S`]; a possession
//! matches a true one of the same robot whose start and end both lie within
//! [`POSSESSION_MATCH_S`]. Each is matched at most once, nearest first.

use serde::Serialize;

use crate::labels::Skill;
use crate::world::RobotKey;

/// A detected kick matches a true one of the same kicker within this (s): 50 ms, three 60 Hz
/// frames, the reference logs' rule (the kick time is fitted back to when the ball left the
/// robot, so both sides date the same moment).
pub const KICK_MATCH_S: f64 = 0.05;
/// A labelled possession matches a true one whose start and end are both within this (s):
/// 150 ms, the reference logs' rule (nine frames: a take is dated by a hold test that vision
/// noise moves by a few frames).
pub const POSSESSION_MATCH_S: f64 = 0.15;

/// Something with a robot and a time, to be matched.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timed {
    pub robot: RobotKey,
    pub t_s: f64,
    /// A second time that must match too (a possession's end), if any.
    pub t2_s: Option<f64>,
}

/// For each truth item the index of the detected item matched to it. Pairs are taken
/// greedily by time difference (the larger of both times' differences), smallest first, so
/// the result does not depend on the input order.
pub fn match_items(truth: &[Timed], detected: &[Timed], tolerance_s: f64) -> Vec<Option<usize>> {
    let mut pairs = Vec::new();
    for (i, t) in truth.iter().enumerate() {
        for (j, d) in detected.iter().enumerate() {
            if t.robot != d.robot {
                continue;
            }
            let mut gap = (t.t_s - d.t_s).abs();
            if let (Some(a), Some(b)) = (t.t2_s, d.t2_s) {
                gap = gap.max((a - b).abs());
            }
            if gap <= tolerance_s {
                pairs.push((gap, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut of_truth = vec![None; truth.len()];
    let mut taken = vec![false; detected.len()];
    for (_, i, j) in pairs {
        if of_truth[i].is_none() && !taken[j] {
            of_truth[i] = Some(j);
            taken[j] = true;
        }
    }
    of_truth
}

/// Rows: the truth's skill; columns: the labeller's, then `unmatched` (truth items it did not
/// find).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Confusion {
    pub rows: Vec<String>,
    pub columns: Vec<String>,
    pub counts: Vec<Vec<u64>>,
}

impl Confusion {
    /// Empty, with these classes as rows and as columns, plus the unmatched column.
    pub fn new<'a>(classes: impl IntoIterator<Item = &'a str>) -> Self {
        let rows: Vec<String> = classes.into_iter().map(str::to_owned).collect();
        let mut columns = rows.clone();
        columns.push("unmatched".to_owned());
        Confusion {
            counts: vec![vec![0; columns.len()]; rows.len()],
            rows,
            columns,
        }
    }

    /// Empty, with `rows` (the truth's classes) and `columns` (the labeller's, another set),
    /// plus the unmatched column. Its [`Confusion::accuracy`] means nothing: no diagonal.
    pub fn with_columns<'a>(
        rows: impl IntoIterator<Item = &'a str>,
        columns: impl IntoIterator<Item = &'a str>,
    ) -> Self {
        let rows: Vec<String> = rows.into_iter().map(str::to_owned).collect();
        let mut columns: Vec<String> = columns.into_iter().map(str::to_owned).collect();
        columns.push("unmatched".to_owned());
        Confusion {
            counts: vec![vec![0; columns.len()]; rows.len()],
            rows,
            columns,
        }
    }

    /// The four skills by both sides, plus the unmatched column.
    pub fn skills() -> Self {
        Confusion::new(Skill::ALL.iter().map(|s| s.code()))
    }

    /// Counts one truth item of class `row`, found as class `column` (`None`: not found, the
    /// unmatched column).
    pub fn count(&mut self, row: usize, column: Option<usize>) {
        // The unmatched column is the last.
        let column = column.unwrap_or(self.columns.len() - 1);
        self.counts[row][column] += 1;
    }

    /// Counts one truth item of skill `truth`, labelled `labelled` (`None`: not found).
    pub fn push(&mut self, truth: Skill, labelled: Option<Skill>) {
        self.count(skill_index(truth), labelled.map(skill_index));
    }

    /// Everything counted.
    pub fn total(&self) -> u64 {
        self.counts.iter().flatten().sum()
    }

    /// The share on the diagonal of everything counted (`None` when nothing was).
    pub fn accuracy(&self) -> Option<f64> {
        let right: u64 = (0..self.rows.len()).map(|i| self.counts[i][i]).sum();
        ratio(right, self.total())
    }
}

fn skill_index(skill: Skill) -> usize {
    Skill::ALL
        .iter()
        .position(|s| *s == skill)
        .expect("one of the four")
}

/// `a / b`, or `None` when `b` is 0.
pub fn ratio(a: u64, b: u64) -> Option<f64> {
    (b > 0).then(|| a as f64 / b as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Team;

    const B1: RobotKey = RobotKey {
        team: Team::Blue,
        id: 1,
    };
    const Y1: RobotKey = RobotKey {
        team: Team::Yellow,
        id: 1,
    };

    fn at(robot: RobotKey, t_s: f64) -> Timed {
        Timed {
            robot,
            t_s,
            t2_s: None,
        }
    }

    #[test]
    fn kicks_match_by_robot_and_time_once_each() {
        // Truth: blue 1 at 1.00 and 1.20 s, yellow 1 at 2.00 s, blue 1 at 5.00 s.
        let truth = [at(B1, 1.0), at(B1, 1.2), at(Y1, 2.0), at(B1, 5.0)];
        // Detected: blue 1 at 1.03 (nearer the first), 1.19 (the second), yellow 1 at 2.04,
        // blue 1 at 5.06 (61 ms: too late), and a spurious yellow 1 at 3.0.
        let detected = [
            at(B1, 1.03),
            at(B1, 1.19),
            at(Y1, 2.04),
            at(B1, 5.06),
            at(Y1, 3.0),
        ];
        let m = match_items(&truth, &detected, KICK_MATCH_S);
        assert_eq!(m, vec![Some(0), Some(1), Some(2), None]);
        // Precision 3/5, recall 3/4 by hand.
        let matched = m.iter().flatten().count() as u64;
        assert_eq!(ratio(matched, detected.len() as u64), Some(0.6));
        assert_eq!(ratio(matched, truth.len() as u64), Some(0.75));
    }

    #[test]
    fn a_detection_serves_only_its_nearest_truth() {
        // Two true kicks 40 ms apart, one detection between them, nearer the second.
        let truth = [at(B1, 1.0), at(B1, 1.04)];
        let m = match_items(&truth, &[at(B1, 1.03)], KICK_MATCH_S);
        assert_eq!(m, vec![None, Some(0)]);
    }

    #[test]
    fn possessions_need_start_and_end_within_the_window() {
        let p = |robot, a, b| Timed {
            robot,
            t_s: a,
            t2_s: Some(b),
        };
        let truth = [p(B1, 1.0, 3.0), p(Y1, 4.0, 6.0)];
        // The first starts 0.1 s late and ends 0.14 s early: a match. The second ends 0.2 s
        // late: no match.
        let detected = [p(B1, 1.1, 2.86), p(Y1, 4.0, 6.2)];
        assert_eq!(
            match_items(&truth, &detected, POSSESSION_MATCH_S),
            vec![Some(0), None]
        );
    }

    #[test]
    fn confusion_counts_and_accuracy() {
        let mut c = Confusion::skills();
        c.push(Skill::Kick, Some(Skill::Kick));
        c.push(Skill::Kick, Some(Skill::AlignNonDribbling));
        c.push(Skill::DribblingMove, Some(Skill::DribblingMove));
        c.push(Skill::DribblingRotate, None);
        assert_eq!(c.counts[0], vec![1, 1, 0, 0, 0]);
        assert_eq!(c.counts[2], vec![0, 0, 0, 0, 1]);
        assert_eq!(c.counts[3], vec![0, 0, 0, 1, 0]);
        assert_eq!(c.accuracy(), Some(0.5));
        assert_eq!(Confusion::skills().accuracy(), None);
    }

    #[test]
    fn a_confusion_with_other_columns_counts_the_unfound_in_its_last_column() {
        // Two rows, three columns and the unmatched one.
        let mut c = Confusion::with_columns(["a", "b"], ["x", "y", "z"]);
        assert_eq!(c.columns, vec!["x", "y", "z", "unmatched"]);
        c.count(0, Some(2));
        c.count(1, None);
        assert_eq!(c.counts, vec![vec![0, 0, 1, 0], vec![0, 0, 0, 1]]);
        assert_eq!(c.total(), 2);
    }
}
