//! The Skill Decision Algorithm (paper, Algorithm 1): with a low evaluation of the target,
//! move the ball (D-M); else kick when aligned (K); else, under a possession threat, dribble
//! and rotate (D-R); else align without dribbling (A-D).

use super::row::Skill;

/// The skill the SDA chooses for evaluation `e` of the target, alignment `aligned` and
/// possession threat `threat`, with threshold `delta`.
pub fn choose(e: f64, aligned: bool, threat: bool, delta: f64) -> Skill {
    if e <= delta {
        Skill::DribblingMove
    } else if aligned {
        Skill::Kick
    } else if threat {
        Skill::DribblingRotate
    } else {
        Skill::AlignNonDribbling
    }
}

/// Run-length compresses a sequence of choices: `K`, `A-D>K`, `D-R>K>D-R`.
pub fn sequence(choices: &[Skill]) -> String {
    let mut out: Vec<&str> = Vec::new();
    for skill in choices {
        if out.last() != Some(&skill.code()) {
            out.push(skill.code());
        }
    }
    out.join(">")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_branch() {
        // E ≤ δ: D-M, whatever the rest (δ itself included).
        assert_eq!(choose(0.1, true, true, 0.1), Skill::DribblingMove);
        assert_eq!(choose(0.05, false, false, 0.1), Skill::DribblingMove);
        // E > δ and aligned: K.
        assert_eq!(choose(0.11, true, true, 0.1), Skill::Kick);
        // Not aligned, threat: D-R.
        assert_eq!(choose(0.8, false, true, 0.1), Skill::DribblingRotate);
        // Not aligned, no threat: A-D.
        assert_eq!(choose(0.8, false, false, 0.1), Skill::AlignNonDribbling);
    }

    #[test]
    fn sequences_compress_runs() {
        use Skill::*;
        assert_eq!(sequence(&[]), "");
        assert_eq!(sequence(&[Kick, Kick]), "K");
        assert_eq!(
            sequence(&[AlignNonDribbling, AlignNonDribbling, Kick, DribblingRotate]),
            "A-D>K>D-R"
        );
    }
}
