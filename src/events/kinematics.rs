//! Motion models shared by the detectors and the pass evaluation: how long a ball kicked at a
//! given speed takes to roll a distance (the straight two-phase model of the geometry packet,
//! [`BallModel`]: sliding, then rolling), and how long a robot starting at rest takes to cover
//! a distance under speed and acceleration limits.

use crate::world::geometry::BallModel;

/// Time (s) a ball kicked at `speed` (m/s) needs to roll `distance` (m) under the straight
/// two-phase `model` (sliding, then rolling once the speed falls below `k_switch` × the kick
/// speed); infinite when it stops before.
pub fn ball_travel_s(model: &BallModel, speed: f64, distance: f64) -> f64 {
    if distance <= 0.0 {
        return 0.0;
    }
    if speed <= 0.0 {
        return f64::INFINITY;
    }
    let (slide, roll) = (model.acc_slide_mps2, model.acc_roll_mps2);
    let switch = speed * model.k_switch;
    let slide_len = (speed * speed - switch * switch) / (2.0 * slide);
    let time_at = |v0: f64, decel: f64, d: f64| {
        let disc = v0 * v0 - 2.0 * decel * d;
        (disc >= 0.0).then(|| (v0 - disc.sqrt()) / decel)
    };
    if distance <= slide_len {
        return time_at(speed, slide, distance).unwrap_or(f64::INFINITY);
    }
    let slide_s = (speed - switch) / slide;
    time_at(switch, roll, distance - slide_len).map_or(f64::INFINITY, |rest| slide_s + rest)
}

/// The speed (m/s) of a ball kicked at `speed` once it has rolled `distance` (m) under `model`;
/// `None` when it stops before.
pub fn ball_speed_after(model: &BallModel, speed: f64, distance: f64) -> Option<f64> {
    let (slide, roll) = (model.acc_slide_mps2, model.acc_roll_mps2);
    let switch = speed * model.k_switch;
    let slide_len = (speed * speed - switch * switch) / (2.0 * slide);
    let squared = if distance <= slide_len {
        speed * speed - 2.0 * slide * distance
    } else {
        switch * switch - 2.0 * roll * (distance - slide_len)
    };
    (squared >= 0.0).then(|| squared.sqrt())
}

/// Time (s) a robot at rest needs to cover `distance` (m) accelerating at `accel` (m/s²) up to
/// `max_speed` (m/s).
pub fn robot_travel_s(distance: f64, max_speed: f64, accel: f64) -> f64 {
    let distance = distance.max(0.0);
    let ramp = max_speed * max_speed / (2.0 * accel);
    if distance <= ramp {
        (2.0 * distance / accel).sqrt()
    } else {
        max_speed / accel + (distance - ramp) / max_speed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MODEL: BallModel = BallModel {
        acc_slide_mps2: 3.0,
        acc_roll_mps2: 0.26,
        k_switch: 0.64,
    };

    #[test]
    fn ball_times_by_hand() {
        // 4 m/s: slides until 2.56 m/s over (16 − 6.5536)/6 = 1.5744 m in 0.48 s.
        assert!((ball_travel_s(&MODEL, 4.0, 1.5744) - 0.48).abs() < 1e-3);
        // Then rolls: 1 m more at 2.56 m/s with −0.26 m/s²: (2.56 − √(6.5536 − 0.52))/0.26.
        let roll = (2.56 - (2.56f64 * 2.56 - 0.52).sqrt()) / 0.26;
        assert!((ball_travel_s(&MODEL, 4.0, 2.5744) - (0.48 + roll)).abs() < 1e-9);
        // A 1 m/s ball stops after 0.091 + 0.788 m: it never reaches 2 m.
        assert!(ball_travel_s(&MODEL, 1.0, 2.0).is_infinite());
        assert_eq!(ball_travel_s(&MODEL, 3.0, 0.0), 0.0);
    }

    #[test]
    fn ball_speeds_by_hand() {
        // 4 m/s: 2.56 m/s at the end of the slide (1.5744 m), then √(6.5536 − 0.52) 1 m later.
        let at = |d| ball_speed_after(&MODEL, 4.0, d).unwrap();
        assert!((at(1.5744) - 2.56).abs() < 1e-3);
        assert!((at(2.5744) - (2.56f64 * 2.56 - 0.52).sqrt()).abs() < 1e-3);
        assert!((at(1.0) - (16.0f64 - 6.0).sqrt()).abs() < 1e-12);
        // A 1 m/s ball stops after 0.091 + 0.788 m.
        assert_eq!(ball_speed_after(&MODEL, 1.0, 2.0), None);
    }

    #[test]
    fn robot_times_by_hand() {
        // 3 m/s, 3 m/s²: the ramp is 1.5 m in 1 s; 3 m take 1.5 s.
        assert!((robot_travel_s(1.5, 3.0, 3.0) - 1.0).abs() < 1e-12);
        assert!((robot_travel_s(3.0, 3.0, 3.0) - 1.5).abs() < 1e-12);
        assert!((robot_travel_s(0.375, 3.0, 3.0) - 0.5).abs() < 1e-12);
        assert_eq!(robot_travel_s(-1.0, 3.0, 3.0), 0.0);
    }
}
