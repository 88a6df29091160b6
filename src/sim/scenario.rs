//! The paper's *passing with marking* scenarios (§4.2, Figs. 8–10) as physics-free set-ups:
//! which cell (experiment, opponent, d_T), which approach ρ uses, and where the ball and the
//! robots start, as a [`Teleport`] any simulator can carry out (this one, or an external one
//! over the simulation protocol). The paper's published counts sit beside each cell.
//!
//! Layout (field frame, m; Division B field, the 9 × 6 m size of the paper's era). The ball
//! starts at the centre. ρ (blue 0) and its teammate ρ₂ (blue 1) play toward +x; the taker T
//! (yellow 0) starts on the line from the ball to ρ₂, so that it blocks the initial pass, at
//! d_T from the ball (centre to centre, the distance of the paper's eq. 2), facing the ball.
//! - EXP1 (Fig. 8): ρ faces the ball and T from −x, its front 75 mm from the ball (the
//!   distance of Fig. 10's real-robot run, the only one the paper gives; read as the gap from
//!   ρ's front to the ball, since as a centre distance it would put the ball inside ρ).
//! - EXP2 (Fig. 9): ρ stands between the ball and T, facing away from T, the ball on its
//!   dribbler; it must get around the ball to face ρ₂.
//! - Table 4: EXP1 against *Clear ball* with T 355 mm from the ball.
//!
//! ρ₂ starts 2 m beyond the ball and gets open inside [`GET_OPEN_AREA`]. Each episode jitters
//! the start poses by a seeded draw (σ 10 mm, 2°: how precisely a robot is placed by a
//! teleport over noisy vision or by hand), so repeated episodes differ as the paper's did.

use nalgebra::Vector2;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::world::{RobotKey, Team};

/// ρ, the robot with the ball.
pub const RHO: RobotKey = RobotKey {
    team: Team::Blue,
    id: 0,
};
/// ρ₂, the teammate that receives the pass.
pub const RHO2: RobotKey = RobotKey {
    team: Team::Blue,
    id: 1,
};
/// T, the taker.
pub const TAKER: RobotKey = RobotKey {
    team: Team::Yellow,
    id: 0,
};

/// Where ρ₂ starts (m, field frame).
pub const RHO2_START: Vector2<f64> = Vector2::new(2.0, 0.0);
/// Gap (m) between ρ's front and the ball in EXP1 and Table 4 (Fig. 10).
pub const RHO_FRONT_GAP_M: f64 = 0.075;
/// Standard deviation of the start positions (m) and headings (rad) per episode.
pub const START_JITTER_M: f64 = 0.01;
pub const START_JITTER_RAD: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// The bounded area in which ρ₂ gets open: x from 1.5 to 3.0 m, y from −1.5 to 1.5 m (1 to
/// 2.5 m beyond T's start in EXP1, wide enough to leave T's shadow, inside the 9 × 6 m field).
pub const GET_OPEN_AREA: Area = Area {
    min: Vector2::new(1.5, -1.5),
    max: Vector2::new(3.0, 1.5),
};

/// An axis-aligned rectangle (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Area {
    pub min: Vector2<f64>,
    pub max: Vector2<f64>,
}

/// Which scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Experiment {
    #[serde(rename = "EXP1")]
    Exp1,
    #[serde(rename = "EXP2")]
    Exp2,
    /// EXP1 against Clear ball at the real-robot distances of Table 4.
    #[serde(rename = "TABLE4")]
    Table4,
}

impl Experiment {
    pub fn name(self) -> &'static str {
        match self {
            Experiment::Exp1 => "EXP1",
            Experiment::Exp2 => "EXP2",
            Experiment::Table4 => "TABLE4",
        }
    }
}

/// The taker's behaviour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Opponent {
    /// Heads for the ball and tries to take hold of it.
    DriveToBall,
    /// Tries to kick the ball out of bounds, going round to ρ's side.
    ClearBall,
}

impl Opponent {
    pub fn name(self) -> &'static str {
        match self {
            Opponent::DriveToBall => "drive-to-ball",
            Opponent::ClearBall => "clear-ball",
        }
    }
}

/// How ρ moves the ball: one skill alone (then a kick once aligned), or the full SDA.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Approach {
    #[serde(rename = "A-D")]
    AlignNonDribbling,
    #[serde(rename = "D-R")]
    DribblingRotate,
    #[serde(rename = "D-M")]
    DribblingMove,
    #[serde(rename = "SDA")]
    Sda,
}

impl Approach {
    pub const ALL: [Approach; 4] = [
        Approach::AlignNonDribbling,
        Approach::DribblingRotate,
        Approach::DribblingMove,
        Approach::Sda,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Approach::AlignNonDribbling => "A-D",
            Approach::DribblingRotate => "D-R",
            Approach::DribblingMove => "D-M",
            Approach::Sda => "SDA",
        }
    }
}

/// One column of the paper's tables: experiment, opponent and the taker's distance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Cell {
    pub experiment: Experiment,
    pub opponent: Opponent,
    /// T's start distance from the ball (m, centre to centre).
    pub d_t_m: f64,
}

impl Cell {
    /// The cell's identity as a number (experiment, opponent, d_T in mm), from which its
    /// episodes are seeded: the same cell meets the same episodes whichever cells run beside
    /// it (`simulate exp2 --opponent clear-ball` and `simulate all` agree on every shared cell).
    pub fn seed_key(&self) -> u64 {
        let mm = (self.d_t_m * 1000.0).round() as u64;
        ((self.experiment as u64) << 40) | ((self.opponent as u64) << 32) | mm
    }
}

/// The paper's count for a cell and approach: (successes, episodes). Tables 2 and 3 ran 100
/// simulated episodes, Table 4 ten real-robot ones; the paper has no SDA row.
pub fn paper_figure(cell: &Cell, approach: Approach) -> Option<(u32, u32)> {
    use Approach::*;
    use Experiment::*;
    use Opponent::*;
    let mm = (cell.d_t_m * 1000.0).round() as i64;
    let row = |a: u32, d_r: u32, d_m: u32| match approach {
        AlignNonDribbling => Some(a),
        DribblingRotate => Some(d_r),
        DribblingMove => Some(d_m),
        Sda => None,
    };
    let (counts, episodes) = match (cell.experiment, cell.opponent, mm) {
        (Exp1, DriveToBall, 260) => (row(15, 4, 35), 100),
        (Exp1, DriveToBall, 360) => (row(11, 2, 48), 100),
        (Exp1, DriveToBall, 460) => (row(2, 0, 53), 100),
        (Exp1, DriveToBall, 860) => (row(1, 14, 97), 100),
        (Exp1, ClearBall, 260) => (row(3, 89, 84), 100),
        (Exp2, DriveToBall, 590) => (row(21, 84, 96), 100),
        (Exp2, ClearBall, 590) => (row(4, 48, 22), 100),
        (Exp2, ClearBall, 690) => (row(8, 85, 18), 100),
        (Table4, ClearBall, 355) => (row(0, 2, 5), 10),
        _ => return None,
    };
    counts.map(|c| (c, episodes))
}

/// The paper's cells of an experiment, in its tables' column order.
pub fn cells(experiment: Experiment) -> Vec<Cell> {
    let cell = |opponent, d_t_mm: f64| Cell {
        experiment,
        opponent,
        d_t_m: d_t_mm / 1000.0,
    };
    match experiment {
        Experiment::Exp1 => vec![
            cell(Opponent::DriveToBall, 260.0),
            cell(Opponent::DriveToBall, 360.0),
            cell(Opponent::DriveToBall, 460.0),
            cell(Opponent::DriveToBall, 860.0),
            cell(Opponent::ClearBall, 260.0),
        ],
        Experiment::Exp2 => vec![
            cell(Opponent::DriveToBall, 590.0),
            cell(Opponent::ClearBall, 590.0),
            cell(Opponent::ClearBall, 690.0),
        ],
        Experiment::Table4 => vec![cell(Opponent::ClearBall, 355.0)],
    }
}

/// Where the ball goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallPlacement {
    pub pos: Vector2<f64>,
    pub vel: Vector2<f64>,
}

/// Where a robot goes, or that it leaves the field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotPlacement {
    pub key: RobotKey,
    pub pos: Vector2<f64>,
    pub theta_rad: f64,
    pub vel: Vector2<f64>,
    pub present: bool,
}

/// A set of placements, as the simulation protocol's `teleport_ball` / `teleport_robot`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Teleport {
    pub ball: Option<BallPlacement>,
    pub robots: Vec<RobotPlacement>,
}

/// Robot geometry the layout needs (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    pub center_to_dribbler_m: f64,
    pub ball_radius_m: f64,
}

/// The start of an episode of `cell`: ball at rest at the centre, ρ, ρ₂ and T placed as the
/// module documentation says, with the episode's jitter drawn from `seed`.
pub fn setup(cell: &Cell, layout: &Layout, seed: u64) -> Teleport {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut jitter = |sigma: f64| -> f64 {
        let n: f64 = StandardNormal.sample(&mut rng);
        n * sigma
    };
    let on_bar = layout.center_to_dribbler_m + layout.ball_radius_m;
    let ball = Vector2::zeros();
    let (rho_pos, rho_theta) = match cell.experiment {
        Experiment::Exp1 | Experiment::Table4 => {
            (Vector2::new(-(on_bar + RHO_FRONT_GAP_M), 0.0), 0.0)
        }
        // Ball on the dribbler (just off the plate), ρ facing −x, away from T.
        Experiment::Exp2 => (Vector2::new(on_bar + 0.0005, 0.0), std::f64::consts::PI),
    };
    let taker_pos = Vector2::new(cell.d_t_m, 0.0);
    let mut place = |key, pos: Vector2<f64>, theta: f64, jittered: bool| {
        let (dx, dy, dt) = if jittered {
            (
                jitter(START_JITTER_M),
                jitter(START_JITTER_M),
                jitter(START_JITTER_RAD),
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        RobotPlacement {
            key,
            pos: pos + Vector2::new(dx, dy),
            theta_rad: theta + dt,
            vel: Vector2::zeros(),
            present: true,
        }
    };
    // In EXP2 the ball sits on ρ's dribbler: ρ keeps its exact pose so the ball starts held.
    let rho_jitter = cell.experiment != Experiment::Exp2;
    let robots = vec![
        place(RHO, rho_pos, rho_theta, rho_jitter),
        place(RHO2, RHO2_START, std::f64::consts::PI, true),
        place(TAKER, taker_pos, std::f64::consts::PI, true),
    ];
    Teleport {
        ball: Some(BallPlacement {
            pos: ball,
            vel: Vector2::zeros(),
        }),
        robots,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAYOUT: Layout = Layout {
        center_to_dribbler_m: 0.073,
        ball_radius_m: 0.0215,
    };

    #[test]
    fn every_cell_of_the_papers_tables_has_its_figures() {
        let all: Vec<Cell> = [Experiment::Exp1, Experiment::Exp2, Experiment::Table4]
            .into_iter()
            .flat_map(cells)
            .collect();
        assert_eq!(all.len(), 9);
        for cell in &all {
            for approach in &Approach::ALL[..3] {
                assert!(
                    paper_figure(cell, *approach).is_some(),
                    "{cell:?} {approach:?}"
                );
            }
            assert_eq!(paper_figure(cell, Approach::Sda), None);
        }
        let exp2_clear_690 = all[7];
        assert_eq!(
            paper_figure(&exp2_clear_690, Approach::DribblingRotate),
            Some((85, 100))
        );
        assert_eq!(
            paper_figure(&all[8], Approach::DribblingMove),
            Some((5, 10))
        );
    }

    #[test]
    fn exp1_places_the_taker_between_the_ball_and_the_receiver() {
        let cell = cells(Experiment::Exp1)[0];
        let t = setup(&cell, &LAYOUT, 7);
        let rho = t.robots[0];
        let taker = t.robots[2];
        assert!((rho.pos.x + 0.1695).abs() < 0.05, "{rho:?}");
        assert!(rho.theta_rad.abs() < 0.1);
        assert!((taker.pos.norm() - 0.26).abs() < 0.05, "{taker:?}");
        assert!(taker.pos.x < RHO2_START.x);
    }

    #[test]
    fn exp2_starts_with_the_ball_on_rhos_dribbler_facing_away_from_the_taker() {
        let cell = cells(Experiment::Exp2)[0];
        let t = setup(&cell, &LAYOUT, 7);
        let rho = t.robots[0];
        assert_eq!(rho.pos, Vector2::new(0.095, 0.0));
        assert_eq!(rho.theta_rad, std::f64::consts::PI);
        assert!(t.robots[2].pos.x > rho.pos.x);
    }

    #[test]
    fn the_same_seed_gives_the_same_start() {
        let cell = cells(Experiment::Exp1)[2];
        assert_eq!(setup(&cell, &LAYOUT, 3), setup(&cell, &LAYOUT, 3));
        assert_ne!(setup(&cell, &LAYOUT, 3), setup(&cell, &LAYOUT, 4));
    }
}
