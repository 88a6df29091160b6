//! `report --timeline FILE.svg|.png`: one panel per match with a lane per team along the log's
//! clock (seconds since its first message): a bar for each possession (start to end), a
//! triangle where it ended with a kick, a star where that kick scored. Drawn as SVG by hand,
//! like [`super::plot`], whose team colours it shares.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::plot::{escape, team_colours};
use crate::labels::PossessionLabel;

const WIDTH: f64 = 720.0;
/// Room for the team names left of the lanes.
const LEFT: f64 = 170.0;
const RIGHT: f64 = 20.0;
const LANE_H: f64 = 22.0;
const LANE_GAP: f64 = 6.0;
/// Title above and axis below each match's lanes.
const TITLE_H: f64 = 26.0;
const AXIS_H: f64 = 34.0;
const LEGEND_H: f64 = 40.0;
/// The narrowest possession bar (px), so that a short possession on a long log stays visible.
const MIN_BAR_W: f64 = 1.5;
/// Axis tick spacings to choose from (s): the smallest that gives at most [`MAX_TICKS`] ticks;
/// beyond the last, it doubles until one does, so a table on any clock gets a bounded axis.
const TICK_STEPS_S: [f64; 8] = [10.0, 30.0, 60.0, 120.0, 300.0, 600.0, 1200.0, 1800.0];
const MAX_TICKS: f64 = 10.0;

/// The tick spacing for an axis `span_s` long.
fn tick_step(span_s: f64) -> f64 {
    let mut step = TICK_STEPS_S
        .into_iter()
        .find(|step| span_s / step <= MAX_TICKS)
        .unwrap_or(TICK_STEPS_S[TICK_STEPS_S.len() - 1]);
    while span_s / step > MAX_TICKS {
        step *= 2.0;
    }
    step
}

/// Where a match's axis starts (s): 0, the log's first message, for `label`'s own tables,
/// whose first possession starts within one match length of it; else (a table on another
/// clock, e.g. Unix time) the first possession's start, whole seconds.
fn axis_origin(first_start_s: f64, last_end_s: f64) -> f64 {
    if (0.0..=last_end_s - first_start_s).contains(&first_start_s) {
        0.0
    } else {
        first_start_s.floor()
    }
}

/// `m:ss` for a tick label.
fn clock(t_s: f64) -> String {
    let s = t_s.round() as i64;
    format!("{}:{:02}", s / 60, s % 60)
}

/// The kick of this possession scored.
fn scored(label: &PossessionLabel) -> bool {
    label.end == "kick" && label.pass_outcome == "goal"
}

/// The SVG document: one panel per match (in name order), one lane per team of that match.
pub fn svg(labels: &[PossessionLabel]) -> String {
    let mut matches: BTreeMap<&str, BTreeMap<&str, Vec<&PossessionLabel>>> = BTreeMap::new();
    for label in labels {
        matches
            .entry(label.match_name.as_str())
            .or_default()
            .entry(label.team.as_str())
            .or_default()
            .push(label);
    }
    let colours = team_colours(labels.iter().map(|l| l.team.as_str()));
    let panel_h = |teams: usize| TITLE_H + teams as f64 * (LANE_H + LANE_GAP) + AXIS_H;
    let height = LEGEND_H + matches.values().map(|t| panel_h(t.len())).sum::<f64>() + 10.0;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height:.0}" viewBox="0 0 {WIDTH} {height:.0}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        out,
        r##"<text x="10" y="18" font-size="14">Possessions per team along the log's clock</text><path d="M420 26l5 9h-10z" fill="black"/><text x="432" y="35">kick</text><path d="{}" fill="#ffc107" stroke="black"/><text x="492" y="35">goal</text>"##,
        star_path(480.0, 30.0)
    );
    let plot_w = WIDTH - LEFT - RIGHT;
    let mut top = LEGEND_H;
    for (match_name, teams) in &matches {
        let times = teams
            .values()
            .flatten()
            .flat_map(|l| [l.t_start_s, l.t_end_s])
            .filter(|t| t.is_finite());
        let (first_s, last_s) = times.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
            (lo.min(t), hi.max(t))
        });
        let (first_s, last_s) = if first_s <= last_s {
            (first_s, last_s)
        } else {
            (0.0, 1.0)
        };
        let origin_s = axis_origin(first_s, last_s);
        let end_s = (last_s - origin_s).max(1.0);
        let step = tick_step(end_s);
        let span_s = (end_s / step).ceil() * step;
        let x_of = |t: f64| LEFT + plot_w * ((t - origin_s) / span_s).clamp(0.0, 1.0);
        let _ = writeln!(
            out,
            r#"<text x="10" y="{:.1}" font-size="13" font-weight="bold">{}</text>"#,
            top + 17.0,
            escape(match_name)
        );
        let lanes_top = top + TITLE_H;
        let lanes_bottom = lanes_top + teams.len() as f64 * (LANE_H + LANE_GAP);
        for (lane, (team, possessions)) in teams.iter().enumerate() {
            let y = lanes_top + lane as f64 * (LANE_H + LANE_GAP);
            let colour = colours.of(team);
            let _ = writeln!(
                out,
                r##"<rect x="{LEFT}" y="{y:.1}" width="{plot_w:.1}" height="{LANE_H}" fill="#f2f2f2"/><text x="{:.1}" y="{:.1}" text-anchor="end">{} ({})</text>"##,
                LEFT - 8.0,
                y + LANE_H / 2.0 + 4.0,
                escape(team),
                possessions.len()
            );
            for p in possessions {
                if !(p.t_start_s.is_finite() && p.t_end_s.is_finite()) {
                    continue;
                }
                let x = x_of(p.t_start_s);
                let w = (x_of(p.t_end_s) - x).max(MIN_BAR_W);
                let _ = writeln!(
                    out,
                    r#"<rect x="{x:.1}" y="{:.1}" width="{w:.1}" height="{:.1}" fill="{colour}"><title>{} {} {:.1}–{:.1} s: {}</title></rect>"#,
                    y + 3.0,
                    LANE_H - 6.0,
                    escape(team),
                    p.maneuver.code(),
                    p.t_start_s,
                    p.t_end_s,
                    escape(&p.end)
                );
            }
            for p in possessions
                .iter()
                .filter(|p| p.end == "kick" && p.t_end_s.is_finite())
            {
                let x = x_of(p.t_end_s);
                if scored(p) {
                    let _ = writeln!(
                        out,
                        r##"<path d="{}" fill="#ffc107" stroke="black"/>"##,
                        star_path(x, y + LANE_H / 2.0)
                    );
                } else {
                    let _ = writeln!(
                        out,
                        r#"<path d="M{:.1} {:.1}l4 7h-8z" fill="black"/>"#,
                        x,
                        y - 3.0
                    );
                }
            }
        }
        // Axis with ticks and m:ss labels.
        let _ = writeln!(
            out,
            r#"<line x1="{LEFT}" y1="{lanes_bottom:.1}" x2="{:.1}" y2="{lanes_bottom:.1}" stroke="black"/>"#,
            LEFT + plot_w
        );
        let ticks = (span_s / step).round() as u32;
        for i in 0..=ticks {
            let t = f64::from(i) * step;
            let x = x_of(origin_s + t);
            let _ = writeln!(
                out,
                r#"<line x1="{x:.1}" y1="{lanes_bottom:.1}" x2="{x:.1}" y2="{:.1}" stroke="black"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                lanes_bottom + 4.0,
                lanes_bottom + 16.0,
                clock(t)
            );
        }
        let caption = if origin_s == 0.0 {
            "min:s since the first message".to_owned()
        } else {
            format!("min:s since t = {origin_s:.0} s (the table's clock)")
        };
        let _ = writeln!(
            out,
            r##"<text x="{:.1}" y="{:.1}" text-anchor="end" fill="#555">{caption}</text>"##,
            LEFT + plot_w,
            lanes_bottom + 29.0
        );
        top += panel_h(teams.len());
    }
    out.push_str("</svg>\n");
    out
}

/// A five-pointed star of outer radius 7 around (x, y).
fn star_path(x: f64, y: f64) -> String {
    let mut d = String::new();
    for i in 0..10 {
        let r = if i % 2 == 0 { 7.0 } else { 3.0 };
        let angle = std::f64::consts::PI * (f64::from(i) / 5.0 - 0.5);
        let _ = write!(
            d,
            "{}{:.1} {:.1}",
            if i == 0 { "M" } else { "L" },
            x + r * angle.cos(),
            y + r * angle.sin()
        );
    }
    d.push('z');
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::labels::Skill;
    use crate::stats::tests::label;

    fn at(mut l: PossessionLabel, t_start_s: f64, t_end_s: f64) -> PossessionLabel {
        l.t_start_s = t_start_s;
        l.t_end_s = t_end_s;
        l
    }

    #[test]
    fn lanes_bars_kicks_and_goals() {
        let labels = vec![
            at(
                label("B", "m1", Skill::Kick, false, "kick", "pass", "intercepted"),
                20.0,
                25.0,
            ),
            at(
                label("A", "m1", Skill::Kick, false, "kick", "pass", "completed"),
                10.0,
                12.0,
            ),
            at(
                label("A", "m1", Skill::DribblingMove, true, "stolen", "", ""),
                50.0,
                53.0,
            ),
            at(
                label(
                    "A",
                    "m1",
                    Skill::AlignNonDribbling,
                    false,
                    "kick",
                    "shot",
                    "goal",
                ),
                100.0,
                101.0,
            ),
            at(
                label("A<&>", "m2", Skill::DribblingRotate, false, "lost", "", ""),
                5.0,
                6.0,
            ),
        ];
        let text = svg(&labels);
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
        // One panel per match, in name order; one lane per team with its possession count.
        let (m1, m2) = (
            text.find(">m1</text>").unwrap(),
            text.find(">m2</text>").unwrap(),
        );
        assert!(m1 < m2);
        assert!(text.contains(">A (3)</text>") && text.contains(">B (1)</text>"));
        assert!(text.contains(">A&lt;&amp;&gt; (1)</text>"));
        assert_eq!(text.matches("</title></rect>").count(), 5);
        // Kicks that did not score: a triangle each; the goal and the legend: a star each.
        assert_eq!(text.matches("l4 7h-8z").count(), 2);
        assert_eq!(text.matches(r##"fill="#ffc107""##).count(), 2);
        // m1 ends at 101 s: 30 s ticks up to 2:00, over the 530 units right of the names,
        // so the possession 10–12 s starts at 170 + 530 × 10/120 = 214.2 and is 8.8 wide.
        assert!(text.contains(">2:00</text>") && !text.contains(">2:30</text>"));
        assert!(
            text.contains(r#"<rect x="214.2" y="69.0" width="8.8""#),
            "{text}"
        );
        // m2 ends at 6 s: 10 s ticks; its 1 s possession is 53 units wide.
        assert!(text.contains(">0:10</text>"));
        assert!(text.contains(r#"width="53.0""#));
    }

    #[test]
    fn a_table_on_another_clock_gets_a_bounded_axis_from_its_first_possession() {
        // A truth table on Unix time: 2 min of possessions 1.76e9 s after time zero. The axis
        // must start at the first possession (whole seconds), not at 0, and keep at most 10
        // ticks (from 0 it would need 1.76e9 / 1800 ≈ 1e6 of them).
        let base = 1_760_612_540.7;
        let labels = vec![
            at(
                label("A", "m", Skill::Kick, false, "kick", "pass", "completed"),
                base,
                base + 2.0,
            ),
            at(
                label("B", "m", Skill::Kick, false, "lost", "", ""),
                base + 100.0,
                base + 101.0,
            ),
        ];
        let text = svg(&labels);
        assert!(text.contains("since t = 1760612540 s"), "{text}");
        // 101.7 s from the origin: 30 s ticks 0:00 … 2:00, five of them.
        assert_eq!(text.matches(r#"text-anchor="middle">"#).count(), 5);
        assert!(text.contains(">2:00</text>") && !text.contains(">2:30</text>"));
        // The first bar starts 0.7 s after the origin: 170 + 530 × 0.7/120 = 173.1.
        assert!(text.contains(r#"<rect x="173.1""#), "{text}");
        assert_eq!(tick_step(1.0e9), 1800.0 * 2f64.powi(16));
    }

    #[test]
    fn clock_labels() {
        assert_eq!(clock(0.0), "0:00");
        assert_eq!(clock(90.0), "1:30");
        assert_eq!(clock(1800.0), "30:00");
    }
}
