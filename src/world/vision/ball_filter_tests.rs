//! Tests of the ball filter: kicks, occlusions, false balls, the game-ball rule and chips.

use super::*;
use crate::world::vision::camera_bias::CALIBRATION_SIGMA_M;

/// A deterministic pseudo-random N(0, σ) sequence (Box–Muller on a xorshift).
struct Noise(u64);
impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self, sigma: f64) -> f64 {
        let u1 = self.uniform().max(1e-12);
        let u2 = self.uniform();
        sigma * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
    /// An N(0, σ) offset in x, then y.
    fn offset(&mut self, sigma: f64) -> Vector2<f64> {
        let x = self.normal(sigma);
        Vector2::new(x, self.normal(sigma))
    }
}

/// True ball on the two-phase model, kicked at `t_kick` from the origin along +x.
fn truth(t: f64, t_kick: f64, v0: f64) -> (Vector2<f64>, Vector2<f64>) {
    let track = Track {
        t: 0.0,
        pos: Vector2::zeros(),
        vel: Vector2::new(v0, 0.0),
        cov: AxisCov::diagonal(0.0, 0.0),
        v0,
        restart_t: 0.0,
        near_robot: false,
        last_seen: 0.0,
    };
    if t < t_kick {
        return (Vector2::zeros(), Vector2::zeros());
    }
    track.propagate(t - t_kick, &BallModel::default())
}

fn run(
    filter: &mut BallFilter,
    noise: &mut Noise,
    times: impl Iterator<Item = f64>,
    kick: (f64, f64),
    skip: impl Fn(f64) -> bool,
) -> Vec<(f64, BallState, Vector2<f64>, Vector2<f64>)> {
    let mut out = Vec::new();
    for t in times {
        let (pos, vel) = truth(t, kick.0, kick.1);
        if !skip(t) {
            let z = pos + noise.offset(0.002);
            filter.update(seen(t, z));
        }
        if let Some(state) = filter.state_at(t) {
            out.push((t, state, pos, vel));
        }
    }
    out
}

/// A detection of the ball at `pos` (m) at `t` (s), away from robots, camera unknown.
fn seen(t: f64, pos: Vector2<f64>) -> BallMeasurement {
    BallMeasurement {
        t,
        pos,
        near_robot: false,
        camera: None,
        view: None,
    }
}

fn frames(n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(|i| i as f64 / 60.0)
}

#[test]
fn rolling_ball_is_tracked_closely() {
    let mut filter = BallFilter::new(BallFilterConfig::default());
    let mut noise = Noise(7);
    let out = run(&mut filter, &mut noise, frames(240), (0.0, 4.0), |_| false);
    let late: Vec<_> = out.iter().filter(|o| o.0 > 0.3).collect();
    let pos_rmse = (late
        .iter()
        .map(|o| (o.1.pos - o.2).norm_squared())
        .sum::<f64>()
        / late.len() as f64)
        .sqrt();
    let vel_rmse = (late
        .iter()
        .map(|o| (o.1.vel - o.3).norm_squared())
        .sum::<f64>()
        / late.len() as f64)
        .sqrt();
    assert!(pos_rmse < 0.003, "position RMSE {pos_rmse}");
    assert!(vel_rmse < 0.08, "velocity RMSE {vel_rmse}");
}

#[test]
fn kick_is_followed_within_100_ms() {
    let mut filter = BallFilter::new(BallFilterConfig::default());
    let mut noise = Noise(11);
    let out = run(&mut filter, &mut noise, frames(120), (1.0, 5.0), |_| false);
    assert_eq!(filter.stats().restarts, 2, "start and kick");
    for o in out.iter().filter(|o| o.0 >= 1.1) {
        assert!(
            (o.1.vel - o.3).norm() < 0.2,
            "at {}: {:?} vs {:?}",
            o.0,
            o.1.vel,
            o.3
        );
    }
}

#[test]
fn kick_seen_by_two_cameras_at_once_is_followed() {
    // In a camera overlap the ball comes twice, 0.4 ms apart: pairs must join one
    // candidate instead of each pair giving a wild velocity.
    let mut filter = BallFilter::new(BallFilterConfig::default());
    let mut noise = Noise(13);
    let mut last = None;
    for t in frames(60).flat_map(|t| [t, t + 0.0004]) {
        let (pos, vel) = truth(t, 0.5, 3.0);
        filter.update(seen(t, pos + noise.offset(0.002)));
        last = filter.state_at(t).map(|s| (s, vel));
    }
    let (state, vel) = last.unwrap();
    assert!(state.visible);
    assert!((state.vel - vel).norm() < 0.1, "{:?} vs {vel:?}", state.vel);
}

#[test]
fn occlusion_is_bridged_and_marked_invisible() {
    let mut filter = BallFilter::new(BallFilterConfig::default());
    let mut noise = Noise(3);
    let hidden = |t: f64| (1.0..1.3).contains(&t);
    let out = run(&mut filter, &mut noise, frames(120), (0.2, 3.0), hidden);
    for o in out.iter().filter(|o| o.0 < 1.0) {
        eprintln!(
            "T {:.3} {:.4} {:.4} {:?}",
            o.0,
            o.1.vel.x - o.3.x,
            o.1.vel.y - o.3.y,
            o.1.visible
        );
    }
    let during: Vec<_> = out.iter().filter(|o| (1.1..1.3).contains(&o.0)).collect();
    assert!(!during.is_empty());
    for o in &during {
        assert!(!o.1.visible);
        assert!((o.1.pos - o.2).norm() < 0.02, "at {}", o.0);
    }
    assert!(out.iter().filter(|o| o.0 > 1.4).all(|o| o.1.visible));
}

#[test]
fn false_ball_is_rejected() {
    let mut filter = BallFilter::new(BallFilterConfig::default());
    let mut noise = Noise(5);
    for (i, t) in frames(60).enumerate() {
        filter.update(seen(t, noise.offset(0.002)));
        if i == 30 {
            filter.update(seen(t, Vector2::new(1.5, -0.7)));
        }
        let state = filter.state_at(t);
        if i > 2 {
            assert!(state.is_some_and(|s| s.pos.norm() < 0.01), "frame {i}");
        }
    }
    assert_eq!(filter.stats().restarts, 1);
    assert_eq!(
        filter.stats().outliers,
        3,
        "the first two detections and the false ball"
    );
}

fn division_a() -> FieldBounds {
    FieldBounds {
        half_length_m: 6.0,
        half_width_m: 4.5,
        ball_radius_m: 0.0215,
    }
}

#[test]
fn a_ball_resting_outside_never_becomes_the_game_ball() {
    // The game ball rolls at 2 m/s inside the field and is hidden for 0.2 s (behind a
    // robot); a spare ball rests 0.23 m beyond the touch line and is seen every frame.
    let mut filter = BallFilter::new(BallFilterConfig::default());
    filter.set_field(division_a());
    let mut noise = Noise(17);
    let spare = Vector2::new(5.43, -4.73);
    for t in frames(180) {
        let (pos, _) = truth(t, 0.0, 2.0);
        if !(1.0..1.2).contains(&t) {
            filter.update(seen(t, pos + noise.offset(0.002)));
        }
        filter.update(seen(t + 0.004, spare + noise.offset(0.002)));
        if t > 0.1 {
            let state = filter.state_at(t + 0.004).unwrap();
            assert!((state.pos - pos).norm() < 0.05, "at {t}: {:?}", state.pos);
        }
    }
    assert!(filter.stats().rejected_outside > 0);
}

#[test]
fn a_spare_ball_outside_is_not_taken_while_the_game_ball_is_out_elsewhere() {
    // The game ball rolls out over the far touch line (0.44 m/s for 0.5 s) and rests there,
    // hidden now and then for 0.2 s (a robot comes to place it); a spare ball rests beyond
    // the other touch line, 11 m away, and is seen every frame.
    let mut filter = BallFilter::new(BallFilterConfig::default());
    filter.set_field(division_a());
    let mut noise = Noise(23);
    let spare = Vector2::new(5.43, -4.73);
    for (i, t) in frames(300).enumerate() {
        let real = Vector2::new(-5.84, 4.40 + 0.44 * t.min(0.5));
        if i < 30 || i % 60 < 48 {
            filter.update(seen(t, real + noise.offset(0.002)));
        }
        filter.update(seen(t + 0.004, spare + noise.offset(0.002)));
        if i > 12 {
            let state = filter.state_at(t + 0.004).unwrap();
            assert!((state.pos - real).norm() < 0.05, "at {t}: {:?}", state.pos);
        }
    }
    assert!(filter.stats().rejected_outside > 0);
}

#[test]
fn the_filter_returns_to_the_real_ball_at_once() {
    // No game ball for 1 s (picked up after a goal): the spare ball outside is all there is,
    // and it is not taken (no ball rather than the wrong one). Then the real ball is put down
    // inside the field: its second detection starts the track.
    let mut filter = BallFilter::new(BallFilterConfig::default());
    filter.set_field(division_a());
    let spare = Vector2::new(-4.43, -4.62);
    let real = Vector2::new(0.0, 0.0);
    let mut first_real = None;
    for (i, t) in frames(120).enumerate() {
        filter.update(seen(t, spare));
        if i >= 60 {
            first_real.get_or_insert(t);
            filter.update(seen(t + 0.004, real));
        }
        let state = filter.state_at(t + 0.004);
        match first_real {
            None => assert!(state.is_none(), "at {t}: {state:?}"),
            Some(t0) if t >= t0 + 0.02 => {
                let state = state.unwrap();
                assert!(state.pos.norm() < 0.01, "at {t}: {:?}", state.pos);
            }
            Some(_) => {}
        }
    }
    assert!(filter.stats().rejected_outside > 0);
}

#[test]
fn the_real_ball_leaving_the_field_is_followed() {
    let mut filter = BallFilter::new(BallFilterConfig::default());
    filter.set_field(division_a());
    // Rolling out over the goal line at x = 6 m from 0.5 m inside it, at 2 m/s.
    let mut outside = 0;
    for t in frames(90) {
        let pos = Vector2::new(5.5, 0.0) + truth(t, 0.0, 2.0).0;
        outside += usize::from(division_a().outside(pos));
        filter.update(seen(t, pos));
        if t < 0.02 {
            continue;
        }
        let state = filter.state_at(t).unwrap();
        assert!((state.pos - pos).norm() < 0.02, "at {t}");
    }
    assert!(outside > 30, "{outside} frames outside");
}

#[test]
fn lost_after_max_coast() {
    let mut filter = BallFilter::new(BallFilterConfig::default());
    for t in frames(10) {
        filter.update(seen(t, Vector2::zeros()));
    }
    assert!(filter.state_at(0.5).is_some());
    assert!(filter.state_at(1.0).is_none());
}

/// A ball resting at the origin, chipped at `t_kick` along +x (3 m/s) and up (2.5 m/s): the
/// truth (ground point, height) from the fixed-loss model.
fn chip_truth(t: f64, t_kick: f64) -> (Vector2<f64>, f64) {
    use super::super::chip::{FlightState, Hop};
    if t < t_kick {
        return (Vector2::zeros(), 0.0);
    }
    let mut tracker = ChipTracker::default();
    let hop = Hop {
        t_ref: t_kick,
        p_ref: Vector2::zeros(),
        vel: Vector2::new(3.0, 0.0),
        z_ref: 0.0,
        vz: 2.5,
        index: 0,
    };
    tracker.set_hop_for_test(hop);
    match tracker.state_at(t, &ChipModel::default()) {
        Some(FlightState::Flying { pos, height_m, .. }) => (pos, height_m),
        Some(FlightState::Rolling { t: t0, pos, vel }) => {
            // Then it rolls, decelerating at the rolling friction (the bounces took the
            // sliding out of it).
            let speed = vel.norm();
            let tau = (t - t0).min(speed / BallModel::default().acc_roll_mps2);
            let along = speed * tau - 0.5 * BallModel::default().acc_roll_mps2 * tau * tau;
            (pos + vel / speed * along, 0.0)
        }
        None => unreachable!(),
    }
}

#[test]
fn a_chip_seen_by_two_cameras_is_flown_in_3d_without_extra_restarts() {
    let cameras = [
        Vector3::new(-1.575, -2.4, 6.0),
        Vector3::new(1.575, -2.4, 6.0),
    ];
    let mut filter = BallFilter::new(BallFilterConfig::default());
    let mut noise = Noise(23);
    let mut worst_in_flight = 0.0f64;
    let mut highest = 0.0f64;
    let mut restarts_when_found = None;
    for t in frames(150) {
        for (k, camera) in cameras.iter().enumerate() {
            let t_cam = t + k as f64 * 0.006;
            let (ground, z) = chip_truth(t_cam, 0.5);
            let c = camera.xy();
            let seen = c + (ground - c) * (camera.z / (camera.z - z));
            filter.update(BallMeasurement {
                t: t_cam,
                pos: seen + noise.offset(0.002),
                near_robot: false,
                camera: Some(*camera),
                view: None,
            });
        }
        let t_state = t + 0.006;
        if filter.stats().chips == 1 {
            restarts_when_found.get_or_insert(filter.stats().restarts);
        }
        let Some(state) = filter.state_at(t_state) else {
            assert!(t < 0.05, "no ball at {t}");
            continue;
        };
        let (ground, z) = chip_truth(t_state, 0.5);
        highest = highest.max(state.height_m.unwrap());
        // From 0.15 s after the kick the flight is known: ground point and height.
        if (0.65..1.3).contains(&t_state) {
            worst_in_flight = worst_in_flight.max((state.pos - ground).norm());
            assert!(
                (state.height_m.unwrap() - z).abs() < 0.05,
                "at {t_state}: {:?} vs {z}",
                state.height_m
            );
        }
    }
    let stats = filter.stats();
    assert_eq!(stats.chips, 1);
    assert!(highest > 0.15, "apex {highest}");
    assert!(worst_in_flight < 0.03, "{worst_in_flight}");
    // Once the chip is found, no restart through its flight, bounces and roll.
    assert_eq!(Some(stats.restarts), restarts_when_found, "{stats:?}");
}

#[test]
fn a_flat_kick_stays_on_the_ground() {
    let cameras = [
        Vector3::new(-1.575, -2.4, 6.0),
        Vector3::new(1.575, -2.4, 6.0),
    ];
    let mut filter = BallFilter::new(BallFilterConfig::default());
    let mut noise = Noise(29);
    for t in frames(90) {
        for (k, camera) in cameras.iter().enumerate() {
            let t_cam = t + k as f64 * 0.006;
            let (pos, _) = truth(t_cam, 0.5, 5.0);
            filter.update(BallMeasurement {
                t: t_cam,
                pos: pos + noise.offset(0.002),
                near_robot: false,
                camera: Some(*camera),
                view: None,
            });
        }
        if t > 0.05 {
            assert_eq!(filter.state_at(t + 0.006).unwrap().height_m, Some(0.0));
        }
    }
    assert_eq!(filter.stats().chips, 0);
}

#[test]
fn a_resting_ball_seen_40_mm_apart_by_two_cameras_rests_and_its_kick_is_found() {
    // Two cameras whose calibration is not determined yet see the ball 20 mm either side of
    // where it is (40 mm apart), camera 1 8 ms after camera 0; at t = 1 s it is kicked at
    // 2 m/s along +x.
    let mut filter = BallFilter::new(BallFilterConfig::default());
    let mut noise = Noise(17);
    let t_kick = 1.0;
    let mut kick_seen = None;
    for t in frames(90) {
        for (id, t_cam, error_x) in [(0, t, 0.02), (1, t + 0.008, -0.02)] {
            let (pos, _) = truth(t_cam, t_kick, 2.0);
            filter.update(BallMeasurement {
                view: Some(CameraView {
                    id,
                    sigma_m: CALIBRATION_SIGMA_M,
                }),
                ..seen(
                    t_cam,
                    pos + Vector2::new(error_x, 0.0) + noise.offset(0.002),
                )
            });
            let Some(state) = filter.state_at(t_cam) else {
                continue;
            };
            let (pos, vel) = truth(t_cam, t_kick, 2.0);
            if (0.3..t_kick).contains(&t_cam) {
                // At rest: where the cameras agree on average, and still.
                assert!(state.vel.norm() < 0.25, "at {t_cam}: {:?}", state.vel);
                assert!(
                    (state.pos - pos).norm() < 0.01,
                    "at {t_cam}: {:?}",
                    state.pos
                );
            }
            if t_cam >= t_kick && kick_seen.is_none() && state.vel.norm() > 1.0 {
                kick_seen = Some(t_cam);
            }
            if t_cam >= t_kick + 0.1 {
                assert!(
                    (state.vel - vel).norm() < 0.2,
                    "at {t_cam}: {:?}",
                    state.vel
                );
            }
        }
    }
    let kick_seen = kick_seen.expect("the kick shows as a velocity jump");
    assert!(kick_seen - t_kick < 0.05, "kick seen at {kick_seen}");
}

#[test]
fn a_chip_caught_on_its_way_down_is_followed_at_the_robot() {
    // The chip of `chip_truth`, caught by a robot 0.46 s after the kick (0.1 m up, coming
    // down): from then on the ball rests on the robot's dribbler at its ground point then.
    let cameras = [
        Vector3::new(-1.575, -2.4, 6.0),
        Vector3::new(1.575, -2.4, 6.0),
    ];
    let t_catch = 0.96;
    let (caught, _) = chip_truth(t_catch, 0.5);
    let mut filter = BallFilter::new(BallFilterConfig::default());
    let mut noise = Noise(31);
    let mut worst_after = 0.0f64;
    for t in frames(90) {
        for (k, camera) in cameras.iter().enumerate() {
            let t_cam = t + k as f64 * 0.006;
            let (ground, z) = if t_cam < t_catch {
                chip_truth(t_cam, 0.5)
            } else {
                (caught, 0.0)
            };
            let c = camera.xy();
            let seen = c + (ground - c) * (camera.z / (camera.z - z));
            filter.update(BallMeasurement {
                t: t_cam,
                pos: seen + noise.offset(0.002),
                // The catching robot's centre is 0.1 m beyond the catch point.
                near_robot: (caught.x + 0.1 - ground.x).abs() < 0.15,
                camera: Some(*camera),
                view: None,
            });
        }
        let t_state = t + 0.006;
        if t_state > t_catch + 0.02 {
            let state = filter.state_at(t_state).expect("the ball is tracked");
            worst_after = worst_after.max((state.pos - caught).norm());
        }
    }
    assert_eq!(filter.stats().chips, 1);
    // From the second frame after the catch the ball is where the robot holds it (the
    // flight followed on in its 50 mm gate had put it 84 mm off then).
    assert!(worst_after < 0.01, "{worst_after}");
}
