//! The SDA's inputs from one frame: E(p_t), alignment A and possession threat P, computed by
//! the labeller's own functions (`crate::labels::{evaluation, predicates, sda}`), so the
//! executor decides exactly as the labeller judges.

use nalgebra::Vector2;

use super::status::Decision;
use crate::labels::LabelConfig;
use crate::labels::evaluation::{evaluate_pass, evaluate_shot};
use crate::labels::predicates::threat_and_aligned;
use crate::labels::sda;
use crate::world::{BallState, Frame, RobotState};

/// Where the team planner wants the ball: p_t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// A pass to this point (m).
    Point(Vector2<f64>),
    /// A shot at the goal whose x has this sign (+1 or −1); p_t is the goal's centre.
    Goal(f64),
}

impl Target {
    /// p_t on the field of `frame`.
    pub fn point(self, frame: &Frame) -> Vector2<f64> {
        match self {
            Target::Point(p) => p,
            Target::Goal(sign) => Vector2::new(sign * frame.geometry.field_length_m / 2.0, 0.0),
        }
    }
}

/// E(p_t), A and P for `robot` with the ball at `ball`, and the skill the SDA picks.
pub fn decide(
    frame: &Frame,
    robot: &RobotState,
    ball: &BallState,
    target: Target,
    config: &LabelConfig,
) -> Decision {
    let evaluation = match target {
        Target::Point(p) => evaluate_pass(frame, robot.key, p, config),
        Target::Goal(sign) => evaluate_shot(frame, robot.key, sign, config),
    };
    let (threat, is_aligned) = threat_and_aligned(
        frame,
        robot.key.team,
        robot.pos,
        ball.pos,
        target.point(frame),
        config,
    );
    Decision {
        evaluation,
        aligned: is_aligned,
        threat,
        skill: sda::choose(evaluation, is_aligned, threat, config.delta),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::testkit::{ME, frame, opponent, robot, v};
    use crate::labels::Skill;

    #[test]
    fn the_sda_on_its_whole_truth_table() {
        let delta = LabelConfig::default().delta;
        // (E ≤ δ, A, P) → skill, all eight rows of Algorithm 1.
        let rows = [
            (true, false, false, Skill::DribblingMove),
            (true, false, true, Skill::DribblingMove),
            (true, true, false, Skill::DribblingMove),
            (true, true, true, Skill::DribblingMove),
            (false, true, false, Skill::Kick),
            (false, true, true, Skill::Kick),
            (false, false, true, Skill::DribblingRotate),
            (false, false, false, Skill::AlignNonDribbling),
        ];
        for (low, a, p, skill) in rows {
            // E = δ exactly is "low"; just above it is not.
            let e = if low { delta } else { delta + 1e-9 };
            assert_eq!(sda::choose(e, a, p, delta), skill, "E {e} A {a} P {p}");
        }
    }

    #[test]
    fn the_inputs_come_from_the_labellers_predicates() {
        let config = LabelConfig::default();
        // d_ρ = 0.3, opponent at d_T = 0.44: 0.3·1.5 = 0.45 > 0.44 is a threat ...
        let near = frame(
            v(0.0, 0.0),
            vec![robot(ME, 0.0, -0.3, 1.57), opponent(2, -0.44, 0.0)],
        );
        let f_me = near.robot(ME).unwrap();
        let d = decide(
            &near,
            f_me,
            near.ball.as_ref().unwrap(),
            Target::Goal(1.0),
            &config,
        );
        assert!(d.threat);
        // ... at 0.52 m it is not (0.45 < 0.52 and 0.52 > M_exit = 0.5).
        let far = frame(
            v(0.0, 0.0),
            vec![robot(ME, 0.0, -0.3, 1.57), opponent(2, -0.52, 0.0)],
        );
        let f_me = far.robot(ME).unwrap();
        let d = decide(
            &far,
            f_me,
            far.ball.as_ref().unwrap(),
            Target::Goal(1.0),
            &config,
        );
        assert!(!d.threat);
        // A shot's p_t is the centre of the goal at +x, E the labeller's shot evaluation.
        assert_eq!(Target::Goal(1.0).point(&far), v(6.0, 0.0));
        let e = evaluate_shot(&far, ME, 1.0, &config);
        assert_eq!(d.evaluation, e);
    }
}
