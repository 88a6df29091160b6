//! Tests of the chip fit and tracker ([`super`]): flights recovered from two cameras and from
//! one, false balls left out, flat kicks told apart, bounces.

use super::*;

/// Two cameras 6 m up, 3.15 m apart, as in a Division A grid.
fn cameras() -> [Vector3<f64>; 2] {
    [
        Vector3::new(-1.575, -2.4, 6.0),
        Vector3::new(1.575, -2.4, 6.0),
    ]
}

fn noise(i: usize) -> Vector2<f64> {
    // A fixed ±2 mm pattern (deterministic).
    let a = (i as f64 * 2.399).sin() * 0.002;
    let b = (i as f64 * 1.713).cos() * 0.002;
    Vector2::new(a, b)
}

fn observe(hop: &Hop, until: f64) -> Vec<Projected> {
    let mut out = Vec::new();
    let mut i = 0;
    let mut t = hop.t_ref;
    while t <= until {
        for (k, camera) in cameras().iter().enumerate() {
            let t_cam = t + k as f64 * 0.007;
            out.push(Projected {
                t: t_cam,
                pos: hop.project(t_cam, camera) + noise(i),
                camera: *camera,
            });
            i += 1;
        }
        t += 1.0 / 60.0;
    }
    out
}

/// 3 m/s along +x, 2 m/s up from the ground: apex 0.204 m, landing after 0.408 s.
fn two_camera_chip() -> Hop {
    Hop {
        t_ref: 10.0,
        p_ref: Vector2::new(-0.5, -2.0),
        vel: Vector2::new(3.0, 0.0),
        z_ref: 0.0,
        vz: 2.0,
        index: 0,
    }
}

#[test]
fn a_chip_is_recovered_from_two_cameras() {
    let truth = two_camera_chip();
    let points = observe(&truth, 10.12);
    let fit = fit_flight(&points, 0, 0.002).unwrap();
    let hop = fit.hop;
    assert!(fit.rms_m < 0.004, "rms {}", fit.rms_m);
    assert!(fit.vz_sigma_mps < MAX_VZ_SIGMA_MPS, "{fit:?}");
    assert!((hop.vz - 2.0).abs() < 0.15, "{hop:?}");
    assert!((hop.vel - truth.vel).norm() < 0.1, "{hop:?}");
    assert!((hop.apex_m() - truth.apex_m()).abs() < 0.03);
    assert!(hop.apex_m() > CHIP_APEX_M);
    assert!((hop.landing_t() - truth.landing_t()).abs() < 0.03);
    assert!(fit.chi2_gain >= MIN_CHIP_CHI2_GAIN, "{fit:?}");
}

#[test]
fn a_false_ball_among_a_chips_detections_is_left_out() {
    let truth = two_camera_chip();
    let mut points = observe(&truth, 10.12);
    // A false detection 0.4 m off among them (inside the parallax gate).
    points.insert(
        9,
        Projected {
            pos: points[9].pos + Vector2::new(0.3, 0.25),
            ..points[9]
        },
    );
    assert!(fit_flight(&points, 0, 0.002).unwrap().rms_m > 0.05);
    let fit = fit_flight_robust(&points, 0.002).unwrap();
    assert!(fit.rms_m < 0.004, "rms {}", fit.rms_m);
    assert!((fit.hop.vz - 2.0).abs() < 0.15, "{fit:?}");
}

#[test]
fn a_chip_seen_by_one_camera_from_two_frames_after_the_kick_starts_on_the_ground() {
    // 2.2 m/s along +y, 2.2 m/s up (apex 0.247 m), from 1.8 m beside camera 0; its first
    // detection comes 33 ms after the kick, the ball already 6 cm up.
    let kick = Hop {
        t_ref: 30.0,
        p_ref: Vector2::new(0.2, -3.2),
        vel: Vector2::new(0.0, 2.2),
        z_ref: 0.0,
        vz: 2.2,
        index: 0,
    };
    let camera = cameras()[0];
    let points: Vec<Projected> = (2..18)
        .map(|i| {
            let t = kick.t_ref + f64::from(i) / 60.0;
            Projected {
                t,
                pos: kick.project(t, &camera) + noise(i as usize),
                camera,
            }
        })
        .collect();
    let fit = fit_flight(&points, 0, 0.002).unwrap();
    assert!((fit.hop.apex_m() - kick.apex_m()).abs() < 0.05, "{fit:?}");
    // The hop is referred to its first detection: v_z then is 2.2 − g·33 ms.
    let vz_then = kick.vz - GRAVITY_MPS2 * (fit.hop.t_ref - kick.t_ref);
    assert!((fit.hop.vz - vz_then).abs() < 0.3, "{fit:?}");
}

#[test]
fn a_flat_kick_is_not_a_chip() {
    // On the ground, sliding at 3 m/s² from 5 m/s: the fitted apex stays far below 0.15 m
    // although the model has no deceleration.
    let start = Vector2::new(-1.0, -1.0);
    let mut points = Vec::new();
    for i in 0..8 {
        for (k, camera) in cameras().iter().enumerate() {
            let tau = i as f64 / 60.0 + k as f64 * 0.007;
            let x = 5.0 * tau - 1.5 * tau * tau;
            points.push(Projected {
                t: 20.0 + tau,
                pos: start + Vector2::new(x, 0.2 * x) + noise(2 * i + k),
                camera: *camera,
            });
        }
    }
    let fit = fit_flight(&points, 0, 0.002).unwrap();
    assert!(fit.hop.apex_m() < 0.05, "{fit:?}");
    assert!(fit.chi2_gain < MIN_CHIP_CHI2_GAIN, "{fit:?}");
}

#[test]
fn bounces_follow_the_fixed_loss_model_until_the_ball_rolls() {
    let model = ChipModel::default();
    let hop = Hop {
        t_ref: 0.0,
        p_ref: Vector2::zeros(),
        vel: Vector2::new(2.0, 0.0),
        z_ref: 0.0,
        vz: 3.0,
        index: 0,
    };
    let second = hop.bounce(&model).unwrap();
    let t_land = 2.0 * 3.0 / GRAVITY_MPS2;
    assert!((second.t_ref - t_land).abs() < 1e-9);
    assert!((second.p_ref.x - 2.0 * t_land).abs() < 1e-9);
    assert!((second.vel.x - 1.5).abs() < 1e-9, "xy damping 0.75");
    assert!((second.vz - 1.5).abs() < 1e-9, "z damping 0.5");
    let third = second.bounce(&model).unwrap();
    assert!((third.vel.x - 1.425).abs() < 1e-9, "then 0.95");
    // Hops: 0.459 m, 0.115 m, 0.029 m, then 0.007 m < 1 cm: rolling.
    assert!((third.apex_m() - 0.75f64.powi(2) / (2.0 * GRAVITY_MPS2)).abs() < 1e-9);
    assert!(third.bounce(&model).is_none());
    // The projection of a ball on the ground is the ball itself.
    let ground = Hop { vz: 0.0, ..hop };
    let seen = ground.project(0.0, &cameras()[0]);
    assert!(seen.norm() < 1e-12);
}

/// Detections of `kick` by one camera at 60 Hz from `from` to `to` s after the kick (the ball
/// projected while in the air, on the ground at the kick point before it).
fn one_camera(kick: &Hop, camera: Vector3<f64>, from: i32, to: i32) -> Vec<Projected> {
    (from..to)
        .map(|i| {
            let t = kick.t_ref + f64::from(i) / 60.0 + 0.003;
            let pos = if t < kick.t_ref {
                kick.p_ref
            } else {
                kick.project(t, &camera)
            };
            Projected {
                t,
                pos: pos + noise(i.unsigned_abs() as usize),
                camera,
            }
        })
        .collect()
}

#[test]
fn a_chip_seen_by_one_camera_is_decided_over_its_whole_first_flight() {
    // As the realism log's chip at 491.34 s: 2.22 m/s along the ground, 2.22 m/s up (apex
    // 0.25 m, landing after 0.45 s), kicked 1.75 m from the one camera that sees it, straight
    // towards it: the parallax then lies along the path and looks like a change of speed, and
    // the first 0.3 s do not tell the flight from a ball on the ground.
    let camera = Vector3::new(4.725, 2.4, 6.0);
    let p_ref = Vector2::new(5.668, 0.923);
    let kick = Hop {
        t_ref: 100.0,
        p_ref,
        vel: (camera.xy() - p_ref).normalize() * 2.22,
        z_ref: 0.0,
        vz: 2.216,
        index: 0,
    };
    let points = one_camera(&kick, camera, 2, 60);
    let mut tracker = ChipTracker::default();
    tracker.restart(points[0].t, &points[..2], 0.002);
    let decided = points[2..]
        .iter()
        .position(|p| tracker.ground_point(*p, 0.002))
        .map(|i| points[i + 2].t)
        .expect("the chip is found before it lands");
    let since_kick = decided - kick.t_ref;
    assert!(since_kick > FLIGHT_DETECT_S, "{since_kick}");
    assert!(decided <= kick.landing_t(), "{since_kick}");
    let Some(FlightState::Flying {
        apex_m, height_m, ..
    }) = tracker.state_at(decided, &ChipModel::default())
    else {
        panic!("flying");
    };
    // Found on its way down, below robot height: the apex is what tells it was a chip. With
    // v_z known to MAX_VZ_SIGMA_MPS, the apex v_z²/2g is known to v_z · σ / g.
    assert!(
        height_m < CHIP_APEX_M && apex_m > CHIP_APEX_M,
        "{height_m} {apex_m}"
    );
    let apex_sigma = kick.vz * MAX_VZ_SIGMA_MPS / GRAVITY_MPS2;
    assert!((apex_m - kick.apex_m()).abs() < apex_sigma, "{apex_m}");
}

#[test]
fn a_detection_of_the_ball_resting_before_the_kick_is_not_part_of_the_flight() {
    // A chip kicked 13 ms after the last detection of the ball resting in the dribbler (the
    // realism log's chip at 507.65 s: 1.87 m/s along, 3.79 m/s up, apex 0.73 m).
    let camera = Vector3::new(-4.725, 2.4, 6.0);
    let kick = Hop {
        t_ref: 50.0,
        p_ref: Vector2::new(-5.65, 0.756),
        vel: Vector2::new(0.166f64.cos(), 0.166f64.sin()) * 1.87,
        z_ref: 0.0,
        vz: 3.79,
        index: 0,
    };
    let points = one_camera(&kick, camera, -1, 17);
    assert!(points[0].t < kick.t_ref && points[1].t > kick.t_ref);
    let fit = fit_flight(&points, 0, 0.002).unwrap();
    assert!((fit.hop.apex_m() - kick.apex_m()).abs() < 0.1, "{fit:?}");
    let kick_t = fit.kick_t.unwrap();
    assert!(
        (kick_t - kick.t_ref).abs() <= 2.0 * KICK_TIME_STEP_S,
        "{fit:?}"
    );
    assert!(fit.chi2_gain >= MIN_CHIP_CHI2_GAIN, "{fit:?}");
}
