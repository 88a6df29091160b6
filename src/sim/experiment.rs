//! Batches of episodes: the paper's cells × approaches × N episodes, run on all cores with
//! rayon (each episode a pure function of its spec, results collected in spec order, so the
//! rows are identical for any thread count), and summarised as the paper's tables with Wilson
//! 95 % intervals and the paper's counts beside ours.

use rayon::prelude::*;
use serde::Serialize;

use super::episode::{EpisodeResult, EpisodeSpec, mix};
use super::judge::Outcome;
use super::scenario::{Approach, Cell, Experiment, Opponent, paper_figure};
use crate::stats::proportion::{Z_95, wilson};

/// The episodes of `cells` × `approaches`, `episodes` each, seeded from `seed`.
pub fn episode_specs(
    cells: &[Cell],
    approaches: &[Approach],
    episodes: u32,
    seed: u64,
) -> Vec<EpisodeSpec> {
    let mut specs = Vec::with_capacity(cells.len() * approaches.len() * episodes as usize);
    for cell in cells {
        for &approach in approaches {
            for index in 0..episodes {
                // The cell and the index, not the approach, pick the seed: every approach
                // meets the same start poses and noise draws (paired comparison). The cell by
                // its identity, not its place in `cells`, so that a cell's episodes do not
                // depend on which other cells run.
                let seed = mix(mix(mix(seed) ^ cell.seed_key()) ^ u64::from(index));
                specs.push(EpisodeSpec {
                    cell: *cell,
                    approach,
                    index,
                    seed,
                });
            }
        }
    }
    specs
}

/// Runs every spec (in parallel on the current rayon pool), calling `done` after each; the
/// answers come back in spec order.
pub fn run_all<T, F>(specs: &[EpisodeSpec], run: F, done: &(dyn Fn() + Sync)) -> Vec<T>
where
    T: Send,
    F: Fn(&EpisodeSpec) -> T + Sync,
{
    specs
        .par_iter()
        .map(|spec| {
            let result = run(spec);
            done();
            result
        })
        .collect()
}

/// One row of the results: a cell and approach.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub experiment: Experiment,
    pub opponent: Opponent,
    pub d_t_mm: u32,
    pub approach: Approach,
    pub episodes: u32,
    pub successes: u32,
    pub steals: u32,
    pub rate: f64,
    pub ci_low: f64,
    pub ci_high: f64,
    pub paper_successes: Option<u32>,
    pub paper_episodes: Option<u32>,
}

/// The rows of `results`, one per (cell, approach) in the order they first appear.
pub fn summarise(results: &[EpisodeResult]) -> Vec<Row> {
    let mut rows: Vec<Row> = Vec::new();
    for result in results {
        let spec = &result.spec;
        let d_t_mm = (spec.cell.d_t_m * 1000.0).round() as u32;
        let index = rows.iter().position(|r| {
            r.experiment == spec.cell.experiment
                && r.opponent == spec.cell.opponent
                && r.d_t_mm == d_t_mm
                && r.approach == spec.approach
        });
        let row = match index {
            Some(i) => &mut rows[i],
            None => {
                let paper = paper_figure(&spec.cell, spec.approach);
                rows.push(Row {
                    experiment: spec.cell.experiment,
                    opponent: spec.cell.opponent,
                    d_t_mm,
                    approach: spec.approach,
                    episodes: 0,
                    successes: 0,
                    steals: 0,
                    rate: 0.0,
                    ci_low: 0.0,
                    ci_high: 0.0,
                    paper_successes: paper.map(|p| p.0),
                    paper_episodes: paper.map(|p| p.1),
                });
                rows.last_mut().expect("just pushed")
            }
        };
        row.episodes += 1;
        row.successes += u32::from(result.outcome == Outcome::Success);
        row.steals += u32::from(result.outcome.is_steal());
    }
    for row in &mut rows {
        let ci = wilson(u64::from(row.successes), u64::from(row.episodes), Z_95)
            .expect("every row has episodes");
        row.rate = f64::from(row.successes) / f64::from(row.episodes);
        row.ci_low = ci.low;
        row.ci_high = ci.high;
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scenario::cells;

    fn result(spec: EpisodeSpec, outcome: Outcome) -> EpisodeResult {
        EpisodeResult {
            spec,
            outcome,
            duration_s: 1.0,
            kicks: 1,
        }
    }

    #[test]
    fn specs_pair_approaches_on_the_same_seeds() {
        let cells = cells(Experiment::Exp2);
        let specs = episode_specs(&cells, &Approach::ALL, 5, 42);
        assert_eq!(specs.len(), 3 * 4 * 5);
        assert_eq!(
            specs[0].seed, specs[5].seed,
            "A-D and D-R share episode 0's seed"
        );
        assert_ne!(specs[0].seed, specs[1].seed);
        assert_ne!(specs[0].seed, specs[20].seed, "another cell, another seed");
        assert_eq!(specs, episode_specs(&cells, &Approach::ALL, 5, 42));
    }

    #[test]
    fn a_cell_meets_the_same_episodes_whatever_runs_beside_it() {
        // EXP2's Clear ball 690 mm cell, run alone, with its experiment, and after every
        // cell of EXP1 and EXP2: the same seeds (it used to take its seed from its place in
        // the list, so `--opponent clear-ball` ran other episodes than `all`).
        let exp2 = cells(Experiment::Exp2);
        let mut all = cells(Experiment::Exp1);
        all.extend(exp2.iter().copied());
        let seeds = |list: &[Cell]| {
            episode_specs(list, &[Approach::DribblingRotate], 3, 1)
                .into_iter()
                .filter(|s| s.cell == exp2[2])
                .map(|s| s.seed)
                .collect::<Vec<_>>()
        };
        let alone = seeds(&exp2[2..]);
        assert_eq!(alone.len(), 3);
        assert_eq!(alone, seeds(&exp2));
        assert_eq!(alone, seeds(&all));
        // Cells that differ in one field only get different seeds.
        let keys: std::collections::BTreeSet<u64> = all.iter().map(Cell::seed_key).collect();
        assert_eq!(keys.len(), all.len());
    }

    #[test]
    fn rows_count_successes_and_steals_with_wilson_intervals() {
        let cell = cells(Experiment::Exp1)[0];
        let specs = episode_specs(&[cell], &[Approach::DribblingMove], 10, 1);
        let outcomes = [
            Outcome::Success,
            Outcome::Success,
            Outcome::Success,
            Outcome::Success,
            Outcome::Success,
            Outcome::Success,
            Outcome::Success,
            Outcome::Stolen,
            Outcome::BallOut,
            Outcome::Timeout,
        ];
        let results: Vec<_> = specs
            .iter()
            .zip(outcomes)
            .map(|(s, o)| result(*s, o))
            .collect();
        let rows = summarise(&results);
        assert_eq!(rows.len(), 1);
        let row = &rows[0];
        assert_eq!((row.episodes, row.successes, row.steals), (10, 7, 2));
        assert_eq!(row.d_t_mm, 260);
        // Wilson 7/10 at 95 % (stats::proportion's hand-checked case): 0.3968–0.8922.
        assert!((row.ci_low - 0.3968).abs() < 5e-5 && (row.ci_high - 0.8922).abs() < 5e-5);
        assert_eq!(
            (row.paper_successes, row.paper_episodes),
            (Some(35), Some(100))
        );
    }
}
