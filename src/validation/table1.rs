//! Table 1 from the executor's truth against Table 1 from the labels, cell by cell. The
//! truth's possessions become [`PossessionLabel`]s (the executed skill, the SDA's choice and P
//! at the start, the true kick's intent and outcome), so both tables come from the same
//! [`crate::stats::report`] with the same definitions.

use serde::Serialize;

use crate::labels::{PossessionLabel, Side, Skill};
use crate::sim::game::truth::{GameTruth, TruePossession, attack_sign_of_team};
use crate::sim::game::{BLUE_NAME, YELLOW_NAME};
use crate::stats::{GroupBy, ReportOptions, ReportRow, report};
use crate::world::Team;

/// A cell is within when it differs from the truth by at most max(1, 10 % of the truth): the
/// issue's tolerance (#15); one possession either way is the smallest difference counts have.
pub fn within(truth: u64, labelled: u64) -> bool {
    let tolerance = (0.1 * truth as f64).max(1.0);
    (truth as f64 - labelled as f64).abs() <= tolerance
}

/// One cell of Table 1.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cell {
    pub team: String,
    /// `K`, `A-D`, `D-R`, `D-M` or `overall`.
    pub skill: String,
    /// `uses`, `successes`, `threat_uses` or `threat_pass_completed`.
    pub column: &'static str,
    pub truth: u64,
    pub labelled: u64,
    pub within: bool,
}

/// A true possession as the row the labeller would have written, had it been right.
fn as_label(truth: &GameTruth, p: &TruePossession) -> Option<PossessionLabel> {
    let skill = p.skill?;
    let robot = p.possession.robot;
    let (team, opponent) = match robot.team {
        Team::Yellow => (YELLOW_NAME, BLUE_NAME),
        Team::Blue => (BLUE_NAME, YELLOW_NAME),
    };
    let kick = p.kick.map(|i| &truth.kicks[i]);
    let target = kick.map(|k| super::intent_target(k.intent));
    let start = p.possession.start_pos;
    let attack = attack_sign_of_team(robot.team, p.possession.t_start_s, truth);
    Some(PossessionLabel {
        match_name: "truth".to_owned(),
        team: team.to_owned(),
        team_color: robot.team.name().to_owned(),
        robot_id: robot.id,
        t_start_s: p.possession.t_start_s,
        t_end_s: p.possession.t_end_s,
        log_time_start_ns: p.possession.log_time_start_ns,
        maneuver: skill,
        sda_skill_at_start: p.choice.map_or(skill, |c| c.skill),
        sda_sequence: String::new(),
        threat_at_start: p.choice.is_some_and(|c| c.threat),
        threat_any: p.choice.is_some_and(|c| c.threat),
        aligned_at_kick: false,
        e_at_start: p.choice.map_or(f64::NAN, |c| c.evaluation),
        e_at_kick: f64::NAN,
        end: p.possession.end.name().to_owned(),
        pass_outcome: kick
            .and_then(|k| k.outcome)
            .map_or_else(String::new, |o| o.name().to_owned()),
        kick_target: target.map_or_else(String::new, |t| t.name().to_owned()),
        receiver_team: String::new(),
        receiver_id: None,
        x_start_m: start.x,
        y_start_m: start.y,
        x_end_m: p.possession.end_pos.x,
        y_end_m: p.possession.end_pos.y,
        side: if start.x * attack >= 0.0 {
            Side::Offensive
        } else {
            Side::Defensive
        },
        opponent: opponent.to_owned(),
        taken_by_opponent: false,
        threat_samples: Vec::new(),
    })
}

/// The truth's possessions that have an executed skill, as labels.
pub fn truth_labels(truth: &GameTruth) -> Vec<PossessionLabel> {
    truth
        .possessions
        .iter()
        .filter_map(|p| as_label(truth, p))
        .collect()
}

fn rows(labels: &[PossessionLabel]) -> Vec<ReportRow> {
    let options = ReportOptions {
        by: GroupBy::Team,
        ..ReportOptions::default()
    };
    report(labels, &options)
}

/// Every cell of both tables (per team: the four skills and overall, four columns each).
pub fn compare(truth: &GameTruth, labels: &[PossessionLabel]) -> Vec<Cell> {
    cells(&rows(&truth_labels(truth)), &rows(labels))
}

/// The cells of two reports, by (team, skill); a row missing on one side counts zero there.
pub fn cells(truth: &[ReportRow], labelled: &[ReportRow]) -> Vec<Cell> {
    let mut keys: Vec<(String, String)> = truth
        .iter()
        .chain(labelled)
        .map(|r| (r.team.clone(), r.skill.clone()))
        .collect();
    keys.sort_by(|a, b| a.0.cmp(&b.0).then(skill_rank(&a.1).cmp(&skill_rank(&b.1))));
    keys.dedup();
    let find = |rows: &[ReportRow], key: &(String, String)| {
        rows.iter()
            .find(|r| r.team == key.0 && r.skill == key.1)
            .map(ReportRow::counts)
            .unwrap_or_default()
    };
    let mut out = Vec::new();
    for key in &keys {
        let (t, l) = (find(truth, key), find(labelled, key));
        for (column, a, b) in [
            ("uses", t.uses, l.uses),
            ("successes", t.successes, l.successes),
            ("threat_uses", t.threat_uses, l.threat_uses),
            (
                "threat_pass_completed",
                t.threat_pass_completed,
                l.threat_pass_completed,
            ),
        ] {
            out.push(Cell {
                team: key.0.clone(),
                skill: key.1.clone(),
                column,
                truth: a,
                labelled: b,
                within: within(a, b),
            });
        }
    }
    out
}

fn skill_rank(code: &str) -> usize {
    Skill::from_code(code).map_or(Skill::ALL.len(), |s| {
        Skill::ALL.iter().position(|x| *x == s).unwrap_or(0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::Counts;

    #[test]
    fn within_is_max_of_one_and_ten_percent() {
        assert!(within(0, 1));
        assert!(!within(0, 2));
        assert!(within(10, 9));
        assert!(!within(10, 12));
        assert!(within(30, 33));
        assert!(!within(30, 34));
        assert!(within(30, 27));
    }

    fn row(team: &str, skill: &str, c: Counts) -> ReportRow {
        ReportRow {
            team: team.into(),
            match_name: "all".into(),
            skill: skill.into(),
            uses: c.uses,
            successes: c.successes,
            threat_uses: c.threat_uses,
            threat_pass_completed: c.threat_pass_completed,
            rate: None,
            rate_ci_low: None,
            rate_ci_high: None,
        }
    }

    #[test]
    fn cells_pair_rows_by_team_and_skill_and_missing_rows_count_zero() {
        let c = |uses, successes, threat_uses, completed| Counts {
            uses,
            successes,
            threat_uses,
            threat_pass_completed: completed,
        };
        let truth = [
            row("A", "K", c(12, 8, 4, 2)),
            row("A", "D-M", c(3, 1, 1, 0)),
        ];
        let labelled = [row("A", "K", c(10, 8, 5, 2))];
        let cells = cells(&truth, &labelled);
        assert_eq!(cells.len(), 8);
        // K first (the skills' order), then D-M.
        assert_eq!((cells[0].skill.as_str(), cells[0].column), ("K", "uses"));
        // 12 against 10: off by 2 > max(1, 1.2).
        assert!(!cells[0].within);
        assert!(cells[1].within && cells[2].within && cells[3].within);
        // D-M is missing in the labels: 3 against 0 is out, 1 against 0 within.
        assert_eq!((cells[4].truth, cells[4].labelled), (3, 0));
        assert!(!cells[4].within);
        assert!(cells[5].within);
    }
}
