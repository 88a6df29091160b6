//! Comparing two sets of possessions (a baseline and a candidate: two tournaments, two software
//! versions): per team and skill, the success rates, their difference and a significance test
//! ([`proportion::compare`]), and a plain statement of which differences are significant at
//! [`ALPHA`].

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use super::proportion::{self, ALPHA, Z_95, wilson};
use super::{Counts, OVERALL, ReportOptions, count};
use crate::labels::{PossessionLabel, Skill};

/// One team and skill in both sets.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompareRow {
    pub team: String,
    /// `K`, `A-D`, `D-R`, `D-M` or `overall`.
    pub skill: String,
    pub baseline_uses: u64,
    pub baseline_successes: u64,
    pub baseline_rate: Option<f64>,
    pub candidate_uses: u64,
    pub candidate_successes: u64,
    pub candidate_rate: Option<f64>,
    /// candidate_rate − baseline_rate.
    pub difference: Option<f64>,
    /// Wilson 95 % intervals of the two rates.
    pub baseline_ci_low: Option<f64>,
    pub baseline_ci_high: Option<f64>,
    pub candidate_ci_low: Option<f64>,
    pub candidate_ci_high: Option<f64>,
    /// `two_proportion_z` or `fisher_exact`; null when a side has no uses.
    pub test: Option<proportion::Test>,
    pub p_value: Option<f64>,
    /// p_value < α (0.05).
    pub significant: bool,
}

fn rate(c: &Counts) -> Option<f64> {
    (c.uses > 0).then(|| c.successes as f64 / c.uses as f64)
}

impl CompareRow {
    fn new(team: &str, skill: &str, baseline: Counts, candidate: Counts) -> CompareRow {
        let test = proportion::compare(
            baseline.successes,
            baseline.uses,
            candidate.successes,
            candidate.uses,
        );
        let b_ci = wilson(baseline.successes, baseline.uses, Z_95);
        let c_ci = wilson(candidate.successes, candidate.uses, Z_95);
        let (b_rate, c_rate) = (rate(&baseline), rate(&candidate));
        CompareRow {
            team: team.to_owned(),
            skill: skill.to_owned(),
            baseline_uses: baseline.uses,
            baseline_successes: baseline.successes,
            baseline_rate: b_rate,
            candidate_uses: candidate.uses,
            candidate_successes: candidate.successes,
            candidate_rate: c_rate,
            difference: b_rate.zip(c_rate).map(|(b, c)| c - b),
            baseline_ci_low: b_ci.map(|c| c.low),
            baseline_ci_high: b_ci.map(|c| c.high),
            candidate_ci_low: c_ci.map(|c| c.low),
            candidate_ci_high: c_ci.map(|c| c.high),
            test: test.map(|t| t.test),
            p_value: test.map(|t| t.p_value),
            significant: test.is_some_and(|t| t.p_value < ALPHA),
        }
    }

    /// One sentence about this row.
    pub fn statement(&self) -> String {
        let who = format!("{} {}", self.team, self.skill);
        match (
            self.baseline_rate,
            self.candidate_rate,
            self.test,
            self.p_value,
        ) {
            (Some(b), Some(c), Some(test), Some(p)) => format!(
                "{who}: success rate {b:.2} ({}/{}) → {c:.2} ({}/{}), {:+.2}; {} p = {p:.3}: {}",
                self.baseline_successes,
                self.baseline_uses,
                self.candidate_successes,
                self.candidate_uses,
                c - b,
                test.name(),
                if self.significant {
                    format!("significant at α = {ALPHA}")
                } else {
                    format!("not significant at α = {ALPHA}")
                }
            ),
            _ => format!(
                "{who}: not comparable (used {} times in the baseline, {} in the candidate)",
                self.baseline_uses, self.candidate_uses
            ),
        }
    }
}

/// Compares baseline and candidate possessions per team and skill (the `group` of `options`
/// is ignored: each side is one group). Rows are sorted by team, then skill, with an
/// `overall` row per team; a skill appears when either side used it.
pub fn compare(
    baseline: &[PossessionLabel],
    candidate: &[PossessionLabel],
    options: &ReportOptions,
) -> Vec<CompareRow> {
    let options = ReportOptions {
        by: super::GroupBy::Team,
        ..options.clone()
    };
    let per_team = |labels: &[PossessionLabel]| -> BTreeMap<String, BTreeMap<Skill, Counts>> {
        count(labels, &options)
            .into_iter()
            .map(|((team, _), skills)| (team, skills))
            .collect()
    };
    let (base, cand) = (per_team(baseline), per_team(candidate));
    let teams: BTreeSet<&String> = base.keys().chain(cand.keys()).collect();
    let empty = BTreeMap::new();
    let mut rows = Vec::new();
    for team in teams {
        let b = base.get(team).unwrap_or(&empty);
        let c = cand.get(team).unwrap_or(&empty);
        let (mut b_all, mut c_all) = (Counts::default(), Counts::default());
        for skill in Skill::ALL {
            let (bs, cs) = (
                b.get(&skill).copied().unwrap_or_default(),
                c.get(&skill).copied().unwrap_or_default(),
            );
            b_all.merge(&bs);
            c_all.merge(&cs);
            if bs.uses + cs.uses > 0 {
                rows.push(CompareRow::new(team, skill.code(), bs, cs));
            }
        }
        rows.push(CompareRow::new(team, OVERALL, b_all, c_all));
    }
    rows
}

/// The plain-language summary: which differences are significant, or that none is.
pub fn summary(rows: &[CompareRow]) -> Vec<String> {
    let significant: Vec<&CompareRow> = rows.iter().filter(|r| r.significant).collect();
    if significant.is_empty() {
        let tested = rows.iter().filter(|r| r.p_value.is_some()).count();
        return vec![format!(
            "No difference in success rate is significant at α = {ALPHA} ({tested} tested)."
        )];
    }
    significant
        .iter()
        .map(|r| {
            let direction = if r.difference.unwrap_or(0.0) > 0.0 {
                "higher"
            } else {
                "lower"
            };
            format!(
                "{} {}: the candidate's success rate is significantly {direction} ({:+.2}, {} p = {:.3}).",
                r.team,
                r.skill,
                r.difference.unwrap_or(0.0),
                r.test.map_or("", |t| t.name()),
                r.p_value.unwrap_or(1.0)
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::tests::label;

    fn many(n_success: usize, n_fail: usize, skill: Skill) -> Vec<PossessionLabel> {
        let ok = label("A", "m", skill, false, "kick", "pass", "completed");
        let bad = label("A", "m", skill, false, "stolen", "", "");
        std::iter::repeat_n(ok, n_success)
            .chain(std::iter::repeat_n(bad, n_fail))
            .collect()
    }

    #[test]
    fn compares_per_skill_with_the_right_test() {
        let mut baseline = many(20, 30, Skill::Kick);
        baseline.extend(many(3, 1, Skill::DribblingMove));
        let mut candidate = many(30, 20, Skill::Kick);
        candidate.extend(many(1, 3, Skill::DribblingMove));
        let rows = compare(&baseline, &candidate, &ReportOptions::default());
        assert_eq!(rows.len(), 3);
        let k = &rows[0];
        assert_eq!(k.skill, "K");
        assert_eq!(k.test, Some(proportion::Test::TwoProportionZ));
        assert!((k.difference.unwrap() - 0.2).abs() < 1e-12);
        assert!((k.p_value.unwrap() - 0.045_500_26).abs() < 1e-6);
        assert!(k.significant);
        let dm = &rows[1];
        assert_eq!(dm.skill, "D-M");
        assert_eq!(dm.test, Some(proportion::Test::FisherExact));
        assert!((dm.p_value.unwrap() - 34.0 / 70.0).abs() < 1e-12);
        assert!(!dm.significant);
        assert_eq!(rows[2].skill, OVERALL);
        assert_eq!((rows[2].baseline_uses, rows[2].candidate_uses), (54, 54));
        let text = summary(&rows);
        assert_eq!(text.len(), 1);
        assert!(text[0].starts_with("A K: the candidate's success rate is significantly higher"));
        assert!(dm.statement().contains("not significant"));
    }

    #[test]
    fn one_sided_skills_are_not_comparable() {
        let rows = compare(&many(1, 1, Skill::Kick), &[], &ReportOptions::default());
        assert_eq!(rows[0].test, None);
        assert!(!rows[0].significant);
        assert!(rows[0].statement().contains("not comparable"));
        assert!(summary(&rows)[0].starts_with("No difference"));
    }
}
