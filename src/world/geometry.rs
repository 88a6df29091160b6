//! Field geometry and the ball model, from SSL-Vision geometry packets (the current
//! `SSL_GeometryData` layout of message type 4 and the legacy layout of type 2), or, when a log
//! has none, the standard field of a division.
//!
//! Division sizes are the league rules' (`RoboCup-SSL/ssl-rules:chapters/playingenvironment.adoc`,
//! see `shared/reference/detection-practice.md` §3.4); the ball model defaults are TIGERs'
//! (`Sumatra:config/geometry/DIV_A.txt`, §3.3 there).

use std::collections::BTreeMap;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::frame::Geometry;
use super::units::{m_from_mm, m_from_mm_i32};
use crate::proto::{self, robo_cup2014_legacy};

/// Ball radius (m) by the rules: 43 mm diameter.
pub const BALL_RADIUS_M: f64 = 0.0215;
/// Robot radius (m) the rules assume for distances.
pub const MAX_ROBOT_RADIUS_M: f64 = 0.09;
/// More robots than this on one team means Division A (Division B plays 6 v 6).
pub const DIVISION_B_MAX_ROBOTS: usize = 6;

/// A league division.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Division {
    A,
    B,
}

impl Division {
    /// The division a team size suggests.
    pub fn from_robots_per_team(robots: usize) -> Division {
        if robots > DIVISION_B_MAX_ROBOTS {
            Division::A
        } else {
            Division::B
        }
    }

    /// The standard field of the division.
    pub fn geometry(self) -> Geometry {
        match self {
            Division::A => Geometry {
                field_length_m: 12.0,
                field_width_m: 9.0,
                goal_width_m: 1.8,
                goal_depth_m: 0.18,
                boundary_width_m: 0.3,
                penalty_area_depth_m: 1.8,
                penalty_area_width_m: 3.6,
                ball_radius_m: BALL_RADIUS_M,
                max_robot_radius_m: MAX_ROBOT_RADIUS_M,
                ball_model: BallModel::default(),
            },
            Division::B => Geometry {
                field_length_m: 9.0,
                field_width_m: 6.0,
                goal_width_m: 1.0,
                goal_depth_m: 0.18,
                boundary_width_m: 0.3,
                penalty_area_depth_m: 1.0,
                penalty_area_width_m: 2.0,
                ball_radius_m: BALL_RADIUS_M,
                max_robot_radius_m: MAX_ROBOT_RADIUS_M,
                ball_model: BallModel::default(),
            },
        }
    }
}

/// The straight two-phase ball model: the ball slides with `acc_slide_mps2` until its speed
/// drops below `k_switch` × the speed at the last kick, then rolls with `acc_roll_mps2`.
/// Decelerations are positive magnitudes here (the protocol sends them negative).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BallModel {
    /// Sliding deceleration (m/s²). Default 3.0 where a log's geometry sends none (TIGERs
    /// `DIV_A.txt`); the simulator's `[sim.ball.model]` defaults to 3.9 (ER-Force's model).
    pub acc_slide_mps2: f64,
    /// Rolling deceleration (m/s²). Default 0.26 where a log's geometry sends none (TIGERs
    /// `DIV_A.txt`); the simulator's `[sim.ball.model]` defaults to 0.35 (ER-Force's model).
    pub acc_roll_mps2: f64,
    /// Fraction of the kick speed at which sliding turns into rolling. Default 0.64 where a
    /// log's geometry sends none (TIGERs); the simulator's defaults to 0.69 (ER-Force's model).
    pub k_switch: f64,
}

impl Default for BallModel {
    fn default() -> Self {
        BallModel {
            acc_slide_mps2: 3.0,
            acc_roll_mps2: 0.26,
            k_switch: 0.64,
        }
    }
}

impl BallModel {
    /// The model from a geometry packet's `models`, where its values are usable.
    pub fn from_models(models: &proto::SslGeometryModels) -> Option<BallModel> {
        let straight = models.straight_two_phase.as_ref()?;
        let model = BallModel {
            acc_slide_mps2: straight.acc_slide?.abs(),
            acc_roll_mps2: straight.acc_roll?.abs(),
            k_switch: straight.k_switch?,
        };
        let usable = model.acc_slide_mps2.is_finite()
            && model.acc_roll_mps2.is_finite()
            && model.k_switch.is_finite()
            && (0.0..=1.0).contains(&model.k_switch);
        usable.then_some(model)
    }
}

/// The chip ball model with fixed losses per bounce (`SSL_BallModelChipFixedLoss`): at each
/// landing the horizontal speed is multiplied by `damping_xy_first_hop` (first landing) or
/// `damping_xy_other_hops`, the vertical speed by `damping_z`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChipModel {
    /// Default 0.75 (TIGERs `DIV_A.txt`).
    pub damping_xy_first_hop: f64,
    /// Default 0.95 (TIGERs `DIV_A.txt`).
    pub damping_xy_other_hops: f64,
    /// Default 0.5 (TIGERs `DIV_A.txt`).
    pub damping_z: f64,
}

impl Default for ChipModel {
    fn default() -> Self {
        ChipModel {
            damping_xy_first_hop: 0.75,
            damping_xy_other_hops: 0.95,
            damping_z: 0.5,
        }
    }
}

impl ChipModel {
    /// The model from a geometry packet's `models`, where its values are usable (in [0, 1]).
    pub fn from_models(models: &proto::SslGeometryModels) -> Option<ChipModel> {
        let chip = models.chip_fixed_loss.as_ref()?;
        let model = ChipModel {
            damping_xy_first_hop: chip.damping_xy_first_hop?,
            damping_xy_other_hops: chip.damping_xy_other_hops?,
            damping_z: chip.damping_z?,
        };
        [
            model.damping_xy_first_hop,
            model.damping_xy_other_hops,
            model.damping_z,
        ]
        .iter()
        .all(|d| (0.0..=1.0).contains(d))
        .then_some(model)
    }
}

/// Camera positions (m, world frame) by camera id, from the calibrations' derived world
/// position (`derived_camera_world_tx/ty/tz`, mm). Cameras without a usable position (missing,
/// not finite, or not above the field) are left out.
pub fn camera_positions(
    calib: &[proto::SslGeometryCameraCalibration],
) -> BTreeMap<u32, Vector3<f64>> {
    calib
        .iter()
        .filter_map(|c| {
            let p = Vector3::new(
                m_from_mm(c.derived_camera_world_tx?),
                m_from_mm(c.derived_camera_world_ty?),
                m_from_mm(c.derived_camera_world_tz?),
            );
            (p.iter().all(|v| v.is_finite()) && p.z > 0.0).then_some((c.camera_id?, p))
        })
        .collect()
}

/// A length in mm from the packet if it is there and positive, else the fallback (m).
fn length_or(mm: Option<i32>, fallback_m: f64) -> f64 {
    match mm {
        Some(mm) if mm > 0 => m_from_mm_i32(mm),
        _ => fallback_m,
    }
}

/// Geometry from the current (2014+) field-size message; missing fields come from `fallback`.
pub fn from_field_size(field: &proto::SslGeometryFieldSize, fallback: &Geometry) -> Geometry {
    let radius_or = |mm: Option<f32>, fallback_m: f64| match mm {
        Some(mm) if mm.is_finite() && mm > 0.0 => m_from_mm(mm),
        _ => fallback_m,
    };
    Geometry {
        field_length_m: length_or(field.field_length, fallback.field_length_m),
        field_width_m: length_or(field.field_width, fallback.field_width_m),
        goal_width_m: length_or(field.goal_width, fallback.goal_width_m),
        goal_depth_m: length_or(field.goal_depth, fallback.goal_depth_m),
        boundary_width_m: length_or(field.boundary_width, fallback.boundary_width_m),
        penalty_area_depth_m: length_or(field.penalty_area_depth, fallback.penalty_area_depth_m),
        penalty_area_width_m: length_or(field.penalty_area_width, fallback.penalty_area_width_m),
        ball_radius_m: radius_or(field.ball_radius, fallback.ball_radius_m),
        max_robot_radius_m: radius_or(field.max_robot_radius, fallback.max_robot_radius_m),
        ball_model: fallback.ball_model,
    }
}

/// Geometry from the legacy (pre-2014) field message of type 2. Its defence area is two
/// quarter circles of `defense_radius` joined by `defense_stretch`: depth = radius,
/// width = 2 × radius + stretch.
pub fn from_legacy_field_size(
    field: &robo_cup2014_legacy::geometry::SslGeometryFieldSize,
    fallback: &Geometry,
) -> Geometry {
    let radius = length_or(field.defense_radius, fallback.penalty_area_depth_m);
    let width = match (field.defense_radius, field.defense_stretch) {
        (Some(r), Some(s)) if r > 0 && s >= 0 => m_from_mm_i32(r) * 2.0 + m_from_mm_i32(s),
        _ => fallback.penalty_area_width_m,
    };
    Geometry {
        field_length_m: length_or(field.field_length, fallback.field_length_m),
        field_width_m: length_or(field.field_width, fallback.field_width_m),
        goal_width_m: length_or(field.goal_width, fallback.goal_width_m),
        goal_depth_m: length_or(field.goal_depth, fallback.goal_depth_m),
        boundary_width_m: length_or(field.boundary_width, fallback.boundary_width_m),
        penalty_area_depth_m: radius,
        penalty_area_width_m: width,
        ball_radius_m: fallback.ball_radius_m,
        max_robot_radius_m: fallback.max_robot_radius_m,
        ball_model: fallback.ball_model,
    }
}

/// Where the current geometry came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GeometryOrigin {
    /// A type-4 geometry packet.
    Packet,
    /// A type-2 (legacy layout) geometry packet.
    LegacyPacket,
    /// No packet: the standard field of this division.
    Default(Division),
}

/// The latest geometry and ball model seen in the stream. Type-4 geometry wins over type-2.
#[derive(Clone, Debug, Default)]
pub struct GeometryTracker {
    current: Option<(Geometry, GeometryOrigin)>,
    ball_model: BallModel,
    chip_model: ChipModel,
    cameras: BTreeMap<u32, Vector3<f64>>,
}

impl GeometryTracker {
    /// Takes a type-4 geometry packet.
    pub fn push(&mut self, data: &proto::SslGeometryData) {
        if let Some(field) = &data.field {
            let fallback = self.fallback();
            self.current = Some((from_field_size(field, &fallback), GeometryOrigin::Packet));
        }
        if let Some(model) = data.models.as_ref().and_then(BallModel::from_models) {
            self.ball_model = model;
        }
        if let Some(model) = data.models.as_ref().and_then(ChipModel::from_models) {
            self.chip_model = model;
        }
        self.sync_ball_model();
        self.push_calibrations(&data.calib);
    }

    fn push_calibrations(&mut self, calib: &[proto::SslGeometryCameraCalibration]) {
        self.cameras.extend(camera_positions(calib));
    }

    /// Takes a type-2 geometry packet (ignored once type-4 geometry was seen).
    pub fn push_legacy(&mut self, data: &robo_cup2014_legacy::geometry::SslGeometryData) {
        if matches!(self.current, Some((_, GeometryOrigin::Packet))) {
            return;
        }
        self.push_calibrations(&data.calib);
        if let Some(field) = &data.field {
            let fallback = self.fallback();
            self.current = Some((
                from_legacy_field_size(field, &fallback),
                GeometryOrigin::LegacyPacket,
            ));
        }
    }

    /// Uses the standard field of `division` until a packet arrives.
    pub fn set_default(&mut self, division: Division) {
        if self.current.is_none() {
            self.current = Some((division.geometry(), GeometryOrigin::Default(division)));
        }
        self.sync_ball_model();
    }

    /// The geometry frames carry has the latest ball model.
    fn sync_ball_model(&mut self) {
        if let Some((geometry, _)) = &mut self.current {
            geometry.ball_model = self.ball_model;
        }
    }

    pub fn geometry(&self) -> Option<&Geometry> {
        self.current.as_ref().map(|(g, _)| g)
    }

    pub fn origin(&self) -> Option<GeometryOrigin> {
        self.current.as_ref().map(|(_, o)| *o)
    }

    pub fn ball_model(&self) -> BallModel {
        self.ball_model
    }

    pub fn chip_model(&self) -> ChipModel {
        self.chip_model
    }

    /// Camera positions by id (m), from the calibrations seen so far.
    pub fn cameras(&self) -> &BTreeMap<u32, Vector3<f64>> {
        &self.cameras
    }

    fn fallback(&self) -> Geometry {
        self.geometry()
            .copied()
            .unwrap_or_else(|| Division::A.geometry())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn current_layout_in_metres() {
        let field = proto::SslGeometryFieldSize {
            field_length: Some(9000),
            field_width: Some(6000),
            goal_width: Some(1000),
            goal_depth: Some(180),
            boundary_width: Some(300),
            penalty_area_depth: Some(1000),
            penalty_area_width: Some(2000),
            ball_radius: Some(21.5),
            max_robot_radius: Some(90.0),
            ..Default::default()
        };
        let geometry = from_field_size(&field, &Division::A.geometry());
        assert_eq!(geometry, Division::B.geometry());
    }

    #[test]
    fn legacy_layout_maps_defense_area() {
        let field = robo_cup2014_legacy::geometry::SslGeometryFieldSize {
            field_length: Some(12000),
            field_width: Some(9000),
            goal_width: Some(1800),
            goal_depth: Some(180),
            boundary_width: Some(300),
            defense_radius: Some(1800),
            defense_stretch: Some(500),
            ..Default::default()
        };
        let geometry = from_legacy_field_size(&field, &Division::A.geometry());
        assert_eq!(geometry.field_length_m, 12.0);
        assert_eq!(geometry.penalty_area_depth_m, 1.8);
        assert!((geometry.penalty_area_width_m - 4.1).abs() < 1e-12);
    }

    #[test]
    fn type4_wins_and_models_are_read() {
        let mut tracker = GeometryTracker::default();
        tracker.set_default(Division::B);
        assert_eq!(tracker.origin(), Some(GeometryOrigin::Default(Division::B)));
        let data = proto::SslGeometryData {
            field: Some(proto::SslGeometryFieldSize {
                field_length: Some(12000),
                ..Default::default()
            }),
            models: Some(proto::SslGeometryModels {
                straight_two_phase: Some(proto::SslBallModelStraightTwoPhase {
                    acc_slide: Some(-2.5),
                    acc_roll: Some(-0.3),
                    k_switch: Some(0.6),
                }),
                chip_fixed_loss: None,
            }),
            ..Default::default()
        };
        tracker.push(&data);
        assert_eq!(tracker.chip_model(), ChipModel::default());
        assert_eq!(tracker.origin(), Some(GeometryOrigin::Packet));
        assert_eq!(tracker.geometry().map(|g| g.field_length_m), Some(12.0));
        assert_eq!(tracker.ball_model().acc_slide_mps2, 2.5);
        let legacy = robo_cup2014_legacy::geometry::SslGeometryData {
            field: Some(Default::default()),
            calib: Vec::new(),
        };
        tracker.push_legacy(&legacy);
        assert_eq!(tracker.origin(), Some(GeometryOrigin::Packet));
    }

    #[test]
    fn camera_positions_from_calibration() {
        let calib = |id, z| proto::SslGeometryCameraCalibration {
            camera_id: Some(id),
            derived_camera_world_tx: Some(-4725.0),
            derived_camera_world_ty: Some(-2400.0),
            derived_camera_world_tz: Some(z),
            ..Default::default()
        };
        let cameras = camera_positions(&[calib(0, 6000.0), calib(1, f32::NAN), calib(2, -1.0)]);
        assert_eq!(cameras.len(), 1);
        assert!((cameras[&0] - Vector3::new(-4.725, -2.4, 6.0)).norm() < 1e-9);
    }

    #[test]
    fn division_from_team_size() {
        assert_eq!(Division::from_robots_per_team(11), Division::A);
        assert_eq!(Division::from_robots_per_team(6), Division::B);
    }
}
