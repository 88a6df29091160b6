//! `report --plot FILE.svg|.png`: one SVG, written by hand (no plotting library; PNG through
//! [`super::raster`]), with two panels: per-skill success rates as bars with their Wilson 95 %
//! intervals, one bar per team; and a field map with the point where each possession started
//! (dot) and, for possessions that ended without a kick (stolen, lost, out, stopped), a cross
//! where the ball was lost. The field is Division A (12 m × 9 m) or B (9 m × 6 m), whichever
//! holds every point.

use std::fmt::Write as _;

use crate::labels::PossessionLabel;
use crate::stats::{OVERALL, ReportRow};

/// Team colours, in order of team name (the ten "tab10" colours, told apart by most readers
/// with colour-vision deficiency in pairs of neighbours).
const PALETTE: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// Field length and width (m) of Division B and A, with their 0.3 m boundary.
const DIVISIONS: [(f64, f64); 2] = [(9.0, 6.0), (12.0, 9.0)];
const BOUNDARY_M: f64 = 0.3;

const WIDTH: f64 = 720.0;
const CHART_HEIGHT: f64 = 300.0;
const MARGIN: f64 = 50.0;
const LEGEND_COLUMNS: usize = 4;

/// Text escaped for SVG.
pub(super) fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A colour per team, by team name order, the same in every plot of one run.
pub(super) struct TeamColours<'a> {
    teams: Vec<&'a str>,
}

impl TeamColours<'_> {
    pub(super) fn of(&self, team: &str) -> &'static str {
        let i = self.teams.iter().position(|t| *t == team).unwrap_or(0);
        PALETTE[i % PALETTE.len()]
    }
}

/// Colours for these teams (duplicates allowed).
pub(super) fn team_colours<'a>(teams: impl IntoIterator<Item = &'a str>) -> TeamColours<'a> {
    let mut teams: Vec<&str> = teams.into_iter().collect();
    teams.sort_unstable();
    teams.dedup();
    TeamColours { teams }
}

/// The SVG document. `rows` should hold one group per team (a report `--by team`);
/// `labels` are the possessions drawn on the field map.
pub fn svg(rows: &[ReportRow], labels: &[PossessionLabel]) -> String {
    let colours = team_colours(
        rows.iter()
            .map(|r| r.team.as_str())
            .chain(labels.iter().map(|l| l.team.as_str())),
    );
    let teams = &colours.teams;
    let colour = |team: &str| colours.of(team);
    let (length, width) = DIVISIONS
        .into_iter()
        .find(|(l, w)| {
            labels.iter().all(|p| {
                p.x_start_m.abs() <= l / 2.0 + BOUNDARY_M
                    && p.y_start_m.abs() <= w / 2.0 + BOUNDARY_M
            })
        })
        .unwrap_or(DIVISIONS[1]);
    let scale = (WIDTH - 2.0 * MARGIN) / (length + 2.0 * BOUNDARY_M);
    let map_height = (width + 2.0 * BOUNDARY_M) * scale;
    let legend_rows = teams.len().div_ceil(LEGEND_COLUMNS).max(1);
    let map_top = CHART_HEIGHT + 46.0 + 14.0 * legend_rows as f64;
    let height = map_top + map_height + 60.0;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height:.0}" viewBox="0 0 {WIDTH} {height:.0}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);

    // Panel 1: success rate per skill and team.
    let skills: Vec<&str> = ["K", "A-D", "D-R", "D-M", OVERALL].to_vec();
    let plot_w = WIDTH - 2.0 * MARGIN;
    let plot_h = CHART_HEIGHT - 80.0;
    let top = 40.0;
    let y_of = |rate: f64| top + plot_h * (1.0 - rate);
    let _ = writeln!(
        out,
        r#"<text x="{MARGIN}" y="20" font-size="14">Success rate (pass or shot got off) per skill, with Wilson 95% intervals</text>"#
    );
    for tick in 0..=4 {
        let rate = f64::from(tick) * 0.25;
        let y = y_of(rate);
        let _ = writeln!(
            out,
            r##"<line x1="{MARGIN}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" text-anchor="end">{rate:.2}</text>"##,
            MARGIN + plot_w,
            MARGIN - 6.0,
            y + 4.0
        );
    }
    let group_w = plot_w / skills.len() as f64;
    let bar_w = (group_w * 0.8) / teams.len().max(1) as f64;
    for (s, skill) in skills.iter().enumerate() {
        let x0 = MARGIN + group_w * s as f64 + group_w * 0.1;
        let name = if *skill == OVERALL { "Overall" } else { skill };
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{name}</text>"#,
            x0 + group_w * 0.4,
            top + plot_h + 18.0
        );
        for (t, team) in teams.iter().enumerate() {
            let Some(row) = rows.iter().find(|r| r.team == *team && r.skill == *skill) else {
                continue;
            };
            let (Some(rate), Some(lo), Some(hi)) = (row.rate, row.rate_ci_low, row.rate_ci_high)
            else {
                continue;
            };
            let x = x0 + bar_w * t as f64;
            let cx = x + bar_w / 2.0;
            let _ = writeln!(
                out,
                r#"<rect x="{x:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}" opacity="0.8"><title>{} {name}: {}/{}</title></rect>"#,
                y_of(rate),
                bar_w * 0.9,
                plot_h * rate,
                colour(team),
                escape(team),
                row.successes,
                row.uses
            );
            let _ = writeln!(
                out,
                r#"<path d="M{cx:.1} {:.1}V{:.1}M{:.1} {:.1}h8M{:.1} {:.1}h8" stroke="black" fill="none"/>"#,
                y_of(hi),
                y_of(lo),
                cx - 4.0,
                y_of(hi),
                cx - 4.0,
                y_of(lo)
            );
        }
    }
    for (t, team) in teams.iter().enumerate() {
        // Four teams a row: a tournament's teams stack above the field map.
        let x = MARGIN + 160.0 * (t % LEGEND_COLUMNS) as f64;
        let y = CHART_HEIGHT - 10.0 + 14.0 * (t / LEGEND_COLUMNS) as f64;
        let _ = writeln!(
            out,
            r#"<rect x="{x:.1}" y="{:.1}" width="10" height="10" fill="{}"/><text x="{:.1}" y="{y:.1}">{}</text>"#,
            y - 9.0,
            colour(team),
            x + 14.0,
            escape(team)
        );
    }

    // Panel 2: field map.
    let _ = writeln!(
        out,
        r#"<text x="{MARGIN}" y="{:.1}" font-size="14">Possession starts (dots) and possessions lost without a kick (crosses), {length} m × {width} m field</text>"#,
        map_top - 12.0
    );
    let px = |x: f64| MARGIN + (x + length / 2.0 + BOUNDARY_M) * scale;
    let py = |y: f64| map_top + (width / 2.0 + BOUNDARY_M - y) * scale;
    let _ = writeln!(
        out,
        r##"<rect x="{MARGIN}" y="{map_top:.1}" width="{:.1}" height="{map_height:.1}" fill="#2e7d32"/>"##,
        WIDTH - 2.0 * MARGIN
    );
    let _ = writeln!(
        out,
        r#"<g stroke="white" fill="none" stroke-width="2"><rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}"/><line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}"/><circle cx="{:.1}" cy="{:.1}" r="{:.1}"/></g>"#,
        px(-length / 2.0),
        py(width / 2.0),
        length * scale,
        width * scale,
        px(0.0),
        py(width / 2.0),
        px(0.0),
        py(-width / 2.0),
        px(0.0),
        py(0.0),
        0.5 * scale
    );
    for label in labels {
        if !(label.x_start_m.is_finite() && label.y_start_m.is_finite()) {
            continue;
        }
        let (x, y) = (px(label.x_start_m), py(label.y_start_m));
        let c = colour(&label.team);
        let _ = writeln!(
            out,
            r#"<circle cx="{x:.1}" cy="{y:.1}" r="4" fill="{c}" stroke="white"><title>{} {} {}</title></circle>"#,
            escape(&label.team),
            label.maneuver.code(),
            escape(&label.end)
        );
        if label.end != "kick" && label.x_end_m.is_finite() && label.y_end_m.is_finite() {
            // Where the ball was lost: a cross at the possession's end.
            let _ = writeln!(
                out,
                r#"<path d="M{:.1} {:.1}l12 12m0 -12l-12 12" stroke="{c}" stroke-width="3"/>"#,
                px(label.x_end_m) - 6.0,
                py(label.y_end_m) - 6.0
            );
        }
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::labels::Skill;
    use crate::stats::tests::label;
    use crate::stats::{GroupBy, ReportOptions, report};

    #[test]
    fn svg_has_bars_points_and_crosses() {
        let labels = vec![
            label("A<1>", "m", Skill::Kick, false, "kick", "pass", "completed"),
            label("B", "m", Skill::DribblingMove, true, "stolen", "", ""),
        ];
        let rows = report(
            &labels,
            &ReportOptions {
                by: GroupBy::Team,
                ..Default::default()
            },
        );
        let text = svg(&rows, &labels);
        assert!(text.starts_with("<svg"));
        assert!(text.trim_end().ends_with("</svg>"));
        assert!(text.contains("A&lt;1&gt;"));
        assert!(!text.contains("A<1>"));
        assert_eq!(text.matches("<circle cx").count(), 3); // centre circle + 2 starts
        assert_eq!(text.matches("l12 12m0 -12l-12 12").count(), 1);
        // K of A: one bar; the failed D-M of B has rate 0 and still gets a (flat) bar.
        assert!(text.contains("<title>A&lt;1&gt; K: 1/1</title>"));
        assert!(text.contains("<title>B D-M: 0/1</title>"));
        assert!(text.contains("9 m × 6 m"));
    }
}
