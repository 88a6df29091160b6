//! The paper's predicates (§3.1): alignment A (eq. 1) and possession threat P (eq. 2). Pure
//! geometry, no I/O: the offline labeller and the online executor share them.

use nalgebra::Vector2;

use super::LabelConfig;
use crate::world::{Frame, Team};

/// Alignment A (eq. 1): the robot faces the ball and the target, and the ball is close.
///
/// The paper writes `φ̂ · (p_t − p_ρ)̂ < ε_a` with φ the direction from the robot to the ball;
/// its text says the robot is aligned "by less than cos⁻¹(ε_a)", so the intended test is that
/// the two directions agree: the dot product is *greater* than ε_a. That is what we implement.
pub fn aligned(
    robot: Vector2<f64>,
    ball: Vector2<f64>,
    target: Vector2<f64>,
    epsilon_a: f64,
    epsilon_d_m: f64,
) -> bool {
    let to_ball = ball - robot;
    let to_target = target - robot;
    let (Some(phi), Some(goal)) = (to_ball.try_normalize(1e-9), to_target.try_normalize(1e-9))
    else {
        return false;
    };
    phi.dot(&goal) > epsilon_a && to_ball.norm() < epsilon_d_m
}

/// Possession threat P (eq. 2): `d_ρ + d_ρ·M_enter > d_T ∨ d_T < M_exit`, with d_ρ the
/// possessor's and d_T the closest opponent's distance to the ball.
pub fn possession_threat(d_rho_m: f64, d_t_m: f64, m_enter: f64, m_exit_m: f64) -> bool {
    d_rho_m + d_rho_m * m_enter > d_t_m || d_t_m < m_exit_m
}

/// d_T: the distance (m) from `ball` to the nearest robot of `team`'s opponents in `frame`
/// (infinite when there is none).
pub fn nearest_opponent_m(frame: &Frame, team: Team, ball: Vector2<f64>) -> f64 {
    frame
        .team(team.opponent())
        .map(|r| (r.pos - ball).norm())
        .fold(f64::INFINITY, f64::min)
}

/// P (eq. 2) and A (eq. 1) of a robot of `team` at `pos`, the ball at `ball` and the target
/// at `p_t`, against `frame`'s opponents, with `config`'s thresholds (M_enter and M_exit those
/// of the opponent named by `frame`'s referee, [`LabelConfig::threat_for`]): what the
/// executor, the simulator's truth and the validation compute alike.
pub fn threat_and_aligned(
    frame: &Frame,
    team: Team,
    pos: Vector2<f64>,
    ball: Vector2<f64>,
    p_t: Vector2<f64>,
    config: &LabelConfig,
) -> (bool, bool) {
    let d_t = nearest_opponent_m(frame, team, ball);
    let m = config.threat_for(&frame.referee.team_name(team.opponent()));
    let threat = possession_threat((pos - ball).norm(), d_t, m.m_enter, m.m_exit_m);
    let is_aligned = aligned(pos, ball, p_t, config.epsilon_a, config.epsilon_d_m);
    (threat, is_aligned)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    #[test]
    fn alignment_on_each_side_of_its_boundaries() {
        let eps_a = 0.2f64.cos();
        let ball = v(0.1, 0.0);
        // Target straight ahead: aligned.
        assert!(aligned(v(0.0, 0.0), ball, v(3.0, 0.0), eps_a, 0.14));
        // Target 0.19 rad off: aligned; 0.21 rad off: not.
        let at = |a: f64| v(3.0 * a.cos(), 3.0 * a.sin());
        assert!(aligned(v(0.0, 0.0), ball, at(0.19), eps_a, 0.14));
        assert!(!aligned(v(0.0, 0.0), ball, at(0.21), eps_a, 0.14));
        // Target behind: the paper's literal `< ε_a` would call this aligned; the intent not.
        assert!(!aligned(v(0.0, 0.0), ball, v(-3.0, 0.0), eps_a, 0.14));
        // Ball at 0.139 m: close enough; at 0.141 m: not.
        assert!(aligned(
            v(0.0, 0.0),
            v(0.139, 0.0),
            v(3.0, 0.0),
            eps_a,
            0.14
        ));
        assert!(!aligned(
            v(0.0, 0.0),
            v(0.141, 0.0),
            v(3.0, 0.0),
            eps_a,
            0.14
        ));
        // Degenerate: robot on the target.
        assert!(!aligned(v(0.0, 0.0), ball, v(0.0, 0.0), eps_a, 0.14));
    }

    #[test]
    fn threat_on_each_side_of_its_boundaries() {
        // M_exit branch: opponent at 0.49 m is a threat, at 0.51 m (with d_ρ small) is not.
        assert!(possession_threat(0.1, 0.49, 0.5, 0.5));
        assert!(!possession_threat(0.1, 0.51, 0.5, 0.5));
        // M_enter branch: d_ρ = 1.0 → threshold 1.5: opponent at 1.49 threatens, 1.51 not.
        assert!(possession_threat(1.0, 1.49, 0.5, 0.5));
        assert!(!possession_threat(1.0, 1.51, 0.5, 0.5));
        // A robot still 0.6 m from the ball (going for it): the M_enter branch alone decides
        // for an opponent beyond M_exit: 0.6 + 0.6·0.5 = 0.9 m.
        assert!(possession_threat(0.6, 0.85, 0.5, 0.5));
        assert!(!possession_threat(0.6, 0.95, 0.5, 0.5));
        // The M_exit branch alone: d_ρ = 0.2 gives 0.3 m < d_T, but d_T = 0.45 < M_exit.
        assert!(possession_threat(0.2, 0.45, 0.5, 0.5));
        assert!(!possession_threat(0.2, 0.55, 0.5, 0.5));
        // Both branches at once, and a larger gain: d_ρ = 0.4, M_enter = 1 → 0.8 m.
        assert!(possession_threat(0.4, 0.3, 1.0, 0.5));
        assert!(possession_threat(0.4, 0.79, 1.0, 0.5));
        assert!(!possession_threat(0.4, 0.81, 1.0, 0.5));
        // With M_enter = 0 the first branch is d_ρ > d_T.
        assert!(possession_threat(0.8, 0.7, 0.0, 0.5));
        assert!(!possession_threat(0.6, 0.7, 0.0, 0.5));
    }

    #[test]
    fn each_opponent_gets_its_own_threat_values() {
        use crate::events::scenes::{A, C, frame, robot};
        use crate::labels::config::ThreatParams;
        use crate::world::Team;
        // Yellow's A holds the ball (0.1 m from it); blue's C is 0.8 m from the ball. With the
        // defaults (M_exit 0.5 m) that is no threat; against an opponent whose fitted M_exit is
        // 1.0 m it is, and only against that opponent, named by the referee.
        let mut f = frame(
            0.0,
            (0.1, 0.0, 0.0, 0.0),
            vec![robot(A, 0.0, 0.0, 0.0), robot(C, 0.9, 0.0, 0.0)],
            true,
        );
        let mut config = LabelConfig::default();
        config.threat.insert(
            "Fast".to_owned(),
            ThreatParams {
                m_enter: 0.5,
                m_exit_m: 1.0,
            },
        );
        let (pos, ball, target) = (v(0.0, 0.0), v(0.1, 0.0), v(3.0, 0.0));
        let threat = |f: &Frame| threat_and_aligned(f, Team::Yellow, pos, ball, target, &config).0;
        assert!(!threat(&f), "unnamed opponent: defaults");
        f.referee.blue_name = "Fast".to_owned();
        assert!(threat(&f), "Fast: its own M_exit");
        f.referee.blue_name = "Slow".to_owned();
        assert!(!threat(&f), "another name: defaults");
    }
}
