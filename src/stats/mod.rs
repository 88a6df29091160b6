//! Statistics: labelled possessions ([`PossessionLabel`]) in, the paper's Table 1 out (per team,
//! group and skill: uses, successes, P + Pass, success rate with a Wilson 95 % interval), and
//! comparisons of two sets of possessions with significance tests. Stage after `labels`, before
//! `output`; knows nothing of files (the match name comes with each label, see
//! [`crate::pipeline::match_name`]; a tag is derived from it).
//!
//! Definitions (Table 1 of the paper, §4.1):
//! - `uses`: possessions whose skill (the executed maneuver, or the SDA's choice at the start
//!   with [`SkillSource::Sda`]) is that skill;
//! - `successes`: of those, the possessions that got their pass or shot off
//!   ([`PossessionLabel::kicked`]);
//! - `threat_uses`: of the uses, those under possession threat P at the start;
//! - `threat_pass_completed`: of those, the ones whose kick reached a teammate (or scored,
//!   [`PossessionLabel::reached_teammate`]) — the paper's "P + Pass" column;
//! - `rate` = successes / uses, with its Wilson score interval at 95 %.

pub mod compare;
pub mod proportion;
pub mod threat_cv;
pub mod threat_fit;

use std::collections::BTreeMap;

use regex::Regex;
use serde::Serialize;

use crate::labels::{PossessionLabel, Side, Skill};
use proportion::{Z_95, wilson};

/// Which skill a possession is counted under.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum SkillSource {
    /// The maneuver the robot executed (`maneuver`).
    #[default]
    Maneuver,
    /// The skill the Skill Decision Algorithm chose at the start (`sda_skill_at_start`).
    Sda,
}

impl SkillSource {
    pub fn skill(self, label: &PossessionLabel) -> Skill {
        match self {
            SkillSource::Maneuver => label.maneuver,
            SkillSource::Sda => label.sda_skill_at_start,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            SkillSource::Maneuver => "maneuver",
            SkillSource::Sda => "sda",
        }
    }
}

/// What the second key of a report row (the `match` column) is, besides the team.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum GroupBy {
    /// One group per match (the default): the `match` column is the match name.
    #[default]
    Match,
    /// All matches of a team together: the `match` column is `all`.
    Team,
    /// Matches with the same tag together: the `match` column is the tag.
    Tag,
    /// By the half the possession started in: the `match` column is `offensive` or
    /// `defensive`.
    Side,
}

/// Which possessions to count, by the half they started in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum SideFilter {
    Offensive,
    Defensive,
    #[default]
    All,
}

/// How tags are taken from match names (the file name without directory and extensions).
#[derive(Clone, Debug, Default)]
pub enum TagRule {
    /// The part of the match name before the first `_` (the whole name without one).
    #[default]
    BeforeUnderscore,
    /// The first capture group of a regular expression (the whole match without groups);
    /// names it does not match get the tag `untagged`.
    Pattern(Regex),
}

impl TagRule {
    /// The tag of a match.
    pub fn tag(&self, match_name: &str) -> String {
        match self {
            TagRule::BeforeUnderscore => match_name
                .split_once('_')
                .map_or(match_name, |(tag, _)| tag)
                .to_owned(),
            TagRule::Pattern(regex) => regex
                .captures(match_name)
                .and_then(|c| c.get(1).or_else(|| c.get(0)))
                .map_or_else(|| UNTAGGED.to_owned(), |m| m.as_str().to_owned()),
        }
    }
}

/// The tag of match names that a `--tag-pattern` does not match.
pub const UNTAGGED: &str = "untagged";

/// Which possessions a report counts and how it groups them.
#[derive(Clone, Debug, Default)]
pub struct ReportOptions {
    pub by: GroupBy,
    /// Only this team (its name or colour, any case).
    pub team: Option<String>,
    pub side: SideFilter,
    pub skill_source: SkillSource,
    pub tags: TagRule,
}

impl ReportOptions {
    /// Whether a possession passes the team and side filters.
    pub fn keeps(&self, label: &PossessionLabel) -> bool {
        let team_ok = self.team.as_ref().is_none_or(|team| {
            label.team.eq_ignore_ascii_case(team) || label.team_color.eq_ignore_ascii_case(team)
        });
        let side_ok = match self.side {
            SideFilter::All => true,
            SideFilter::Offensive => label.side == Side::Offensive,
            SideFilter::Defensive => label.side == Side::Defensive,
        };
        team_ok && side_ok
    }

    /// The group (the `match` column) of a possession.
    pub fn group(&self, label: &PossessionLabel) -> String {
        match self.by {
            GroupBy::Match => label.match_name.clone(),
            GroupBy::Team => "all".to_owned(),
            GroupBy::Tag => self.tags.tag(&label.match_name),
            GroupBy::Side => match label.side {
                Side::Offensive => "offensive",
                Side::Defensive => "defensive",
            }
            .to_owned(),
        }
    }
}

/// Counts for one skill (or all skills) of one team and group; they add up with
/// [`Counts::merge`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Counts {
    pub uses: u64,
    pub successes: u64,
    pub threat_uses: u64,
    pub threat_pass_completed: u64,
}

impl Counts {
    pub fn push(&mut self, label: &PossessionLabel) {
        self.uses += 1;
        self.successes += u64::from(label.kicked());
        if label.threat_at_start {
            self.threat_uses += 1;
            self.threat_pass_completed += u64::from(label.reached_teammate());
        }
    }

    pub fn merge(&mut self, other: &Counts) {
        self.uses += other.uses;
        self.successes += other.successes;
        self.threat_uses += other.threat_uses;
        self.threat_pass_completed += other.threat_pass_completed;
    }
}

/// The `skill` column of the row that sums every skill.
pub const OVERALL: &str = "overall";

/// One row of a report: the JSON, CSV and Parquet outputs have exactly these fields.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReportRow {
    pub team: String,
    /// The group: the match name, the tag, `offensive`/`defensive`, or `all` (see [`GroupBy`]).
    #[serde(rename = "match")]
    pub match_name: String,
    /// `K`, `A-D`, `D-R`, `D-M` or `overall`.
    pub skill: String,
    pub uses: u64,
    pub successes: u64,
    pub threat_uses: u64,
    pub threat_pass_completed: u64,
    /// successes / uses; null without uses.
    pub rate: Option<f64>,
    /// Wilson 95 % interval of `rate`.
    pub rate_ci_low: Option<f64>,
    pub rate_ci_high: Option<f64>,
}

impl ReportRow {
    fn new(team: &str, group: &str, skill: &str, counts: Counts) -> ReportRow {
        let ci = wilson(counts.successes, counts.uses, Z_95);
        ReportRow {
            team: team.to_owned(),
            match_name: group.to_owned(),
            skill: skill.to_owned(),
            uses: counts.uses,
            successes: counts.successes,
            threat_uses: counts.threat_uses,
            threat_pass_completed: counts.threat_pass_completed,
            rate: (counts.uses > 0).then(|| counts.successes as f64 / counts.uses as f64),
            rate_ci_low: ci.map(|c| c.low),
            rate_ci_high: ci.map(|c| c.high),
        }
    }

    pub fn counts(&self) -> Counts {
        Counts {
            uses: self.uses,
            successes: self.successes,
            threat_uses: self.threat_uses,
            threat_pass_completed: self.threat_pass_completed,
        }
    }
}

/// Counts per (team, group) and skill, before they become rows.
pub type GroupedCounts = BTreeMap<(String, String), BTreeMap<Skill, Counts>>;

/// Counts the possessions that pass the filters, per (team, group) and skill.
pub fn count<'a>(
    labels: impl IntoIterator<Item = &'a PossessionLabel>,
    options: &ReportOptions,
) -> GroupedCounts {
    let mut groups = GroupedCounts::new();
    for label in labels {
        if !options.keeps(label) {
            continue;
        }
        groups
            .entry((label.team.clone(), options.group(label)))
            .or_default()
            .entry(options.skill_source.skill(label))
            .or_default()
            .push(label);
    }
    groups
}

/// The report: per (team, group), sorted by team then group, one row for each of the four
/// skills (also unused ones, with zero counts) and an `overall` row.
pub fn report<'a>(
    labels: impl IntoIterator<Item = &'a PossessionLabel>,
    options: &ReportOptions,
) -> Vec<ReportRow> {
    rows(&count(labels, options))
}

/// Rows from grouped counts (see [`report`]).
pub fn rows(groups: &GroupedCounts) -> Vec<ReportRow> {
    let mut out = Vec::with_capacity(groups.len() * (Skill::ALL.len() + 1));
    for ((team, group), skills) in groups {
        let mut overall = Counts::default();
        for skill in Skill::ALL {
            let counts = skills.get(&skill).copied().unwrap_or_default();
            overall.merge(&counts);
            out.push(ReportRow::new(team, group, skill.code(), counts));
        }
        out.push(ReportRow::new(team, group, OVERALL, overall));
    }
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A possession with the given skill, threat, end and kick outcome.
    pub(crate) fn label(
        team: &str,
        match_name: &str,
        skill: Skill,
        threat: bool,
        end: &str,
        target: &str,
        outcome: &str,
    ) -> PossessionLabel {
        PossessionLabel {
            match_name: match_name.into(),
            team: team.into(),
            team_color: if team == "B" { "blue" } else { "yellow" }.into(),
            robot_id: 1,
            t_start_s: 0.0,
            t_end_s: 1.0,
            log_time_start_ns: 0,
            maneuver: skill,
            sda_skill_at_start: Skill::Kick,
            sda_sequence: "K".into(),
            threat_at_start: threat,
            threat_any: threat,
            aligned_at_kick: end == "kick",
            e_at_start: 0.5,
            e_at_kick: if end == "kick" { 0.5 } else { f64::NAN },
            end: end.into(),
            pass_outcome: outcome.into(),
            kick_target: target.into(),
            receiver_team: String::new(),
            receiver_id: None,
            x_start_m: 1.0,
            y_start_m: -0.5,
            x_end_m: 1.5,
            y_end_m: -0.5,
            side: Side::Offensive,
            opponent: if team == "B" { "A" } else { "B" }.into(),
            taken_by_opponent: end == "stolen",
            threat_samples: Vec::new(),
        }
    }

    fn sample() -> Vec<PossessionLabel> {
        use Skill::*;
        vec![
            label("A", "m1", Kick, false, "kick", "pass", "completed"),
            label("A", "m1", Kick, true, "kick", "pass", "intercepted"),
            label("A", "m1", Kick, true, "kick", "shot", "goal"),
            label("A", "m1", DribblingRotate, true, "stolen", "", ""),
            label("A", "m1", DribblingRotate, true, "kick", "clear", "out"),
            label("B", "m1", AlignNonDribbling, false, "out", "", ""),
            label("A", "m2_x", Kick, false, "kick", "pass", "completed"),
        ]
    }

    fn find<'a>(rows: &'a [ReportRow], team: &str, group: &str, skill: &str) -> &'a ReportRow {
        rows.iter()
            .find(|r| r.team == team && r.match_name == group && r.skill == skill)
            .unwrap()
    }

    #[test]
    fn counts_per_team_match_and_skill() {
        let rows = report(&sample(), &ReportOptions::default());
        // Teams A (m1, m2_x) and B (m1): 3 groups × 5 rows.
        assert_eq!(rows.len(), 15);
        let k = find(&rows, "A", "m1", "K");
        assert_eq!(
            k.counts(),
            Counts {
                uses: 3,
                successes: 3,
                threat_uses: 2,
                threat_pass_completed: 1,
            }
        );
        assert_eq!(k.rate, Some(1.0));
        // A clear is not a pass or shot: not a success.
        let dr = find(&rows, "A", "m1", "D-R");
        assert_eq!((dr.uses, dr.successes, dr.threat_uses), (2, 0, 2));
        let overall = find(&rows, "A", "m1", OVERALL);
        assert_eq!(
            (overall.uses, overall.successes, overall.threat_uses),
            (5, 3, 4)
        );
        let unused = find(&rows, "A", "m1", "D-M");
        assert_eq!(
            (unused.uses, unused.rate, unused.rate_ci_low),
            (0, None, None)
        );
        let ci = wilson(3, 5, Z_95).unwrap();
        assert_eq!(overall.rate_ci_low, Some(ci.low));
        assert_eq!(overall.rate_ci_high, Some(ci.high));
    }

    #[test]
    fn groups_and_filters() {
        let mut labels = sample();
        labels[0].side = Side::Defensive;
        let by_team = report(
            &labels,
            &ReportOptions {
                by: GroupBy::Team,
                ..Default::default()
            },
        );
        assert_eq!(find(&by_team, "A", "all", "K").uses, 4);
        let by_tag = report(
            &labels,
            &ReportOptions {
                by: GroupBy::Tag,
                ..Default::default()
            },
        );
        assert_eq!(find(&by_tag, "A", "m2", "K").uses, 1);
        let by_side = report(
            &labels,
            &ReportOptions {
                by: GroupBy::Side,
                ..Default::default()
            },
        );
        assert_eq!(find(&by_side, "A", "defensive", "K").uses, 1);
        assert_eq!(find(&by_side, "A", "offensive", "K").uses, 3);
        let offensive = report(
            &labels,
            &ReportOptions {
                side: SideFilter::Offensive,
                team: Some("a".into()),
                ..Default::default()
            },
        );
        assert!(offensive.iter().all(|r| r.team == "A"));
        assert_eq!(find(&offensive, "A", "m1", "K").uses, 2);
        let by_colour = report(
            &labels,
            &ReportOptions {
                team: Some("BLUE".into()),
                ..Default::default()
            },
        );
        assert!(by_colour.iter().all(|r| r.team == "B"));
        labels[5].sda_skill_at_start = Skill::DribblingMove;
        let sda = report(
            &labels,
            &ReportOptions {
                skill_source: SkillSource::Sda,
                ..Default::default()
            },
        );
        assert_eq!(find(&sda, "A", "m1", "K").uses, 5);
        assert_eq!(find(&sda, "B", "m1", "D-M").uses, 1);
    }

    #[test]
    fn tags() {
        assert_eq!(TagRule::default().tag("rc2024_final"), "rc2024");
        assert_eq!(TagRule::default().tag("final"), "final");
        let rule = TagRule::Pattern(Regex::new(r"-(v\d+)$").unwrap());
        assert_eq!(rule.tag("game-v2"), "v2");
        assert_eq!(rule.tag("game"), UNTAGGED);
        let whole = TagRule::Pattern(Regex::new(r"^\w{2}").unwrap());
        assert_eq!(whole.tag("abc"), "ab");
    }
}
