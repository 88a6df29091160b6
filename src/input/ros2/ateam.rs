//! The A-Team's `ssl_league_msgs/msg/VisionWrapper` back to an `SSL_WrapperPacket`.
//!
//! SSL-A-Team's `ssl_ros_bridge` (`core/message_conversion.cpp`) restructures vision packets:
//! lengths in metres (`x * 1.0e-3f` in float), robot poses as `geometry_msgs/Pose` with the
//! orientation as a quaternion about +z, pixel coordinates as `Point32`, times as
//! `builtin_interfaces/Time`, and the detection and geometry as 0-or-1 element arrays. Absent
//! optional vision fields are written as 0 there, so a 0 in an optional field is read as absent.
//! The inverse here divides by the same float constant (in double precision, then rounded to
//! float), which gives back the original millimetres to within one float ulp; integer field
//! sizes are rounded to whole millimetres. Not carried by the bridge, so absent here: the
//! packet's `source`, line and arc `type`, camera image sizes, geometry `models`,
//! `boundary_width_goal_line`.

use super::cdr::Msg;
use super::mirror::time_ns;
use crate::proto::{
    SslDetectionBall, SslDetectionFrame, SslDetectionRobot, SslFieldCircularArc,
    SslFieldLineSegment, SslGeometryCameraCalibration, SslGeometryData, SslGeometryFieldSize,
    SslWrapperPacket, Vector2f,
};

/// The bridge's metres-per-millimetre constant, as the float32 it multiplies by.
const MM_TO_M: f32 = 1.0e-3;

/// Millimetres from the bridge's metres.
fn mm(m: f64) -> f32 {
    (m / f64::from(MM_TO_M)) as f32
}

/// Whole millimetres from the bridge's metres (for the integer field sizes).
fn mm_int(m: f64) -> Option<i32> {
    let x = (m / f64::from(MM_TO_M)).round();
    (x.abs() <= f64::from(i32::MAX)).then_some(x as i32)
}

fn float(msg: Msg<'_>, name: &str) -> Result<f32, String> {
    msg.f64(name)
        .map(|x| x as f32)
        .ok_or_else(|| format!("{}: no number field {name}", msg.type_name()))
}

fn sub<'a>(msg: Msg<'a>, name: &str) -> Result<Msg<'a>, String> {
    msg.msg(name)
        .ok_or_else(|| format!("{}: no struct field {name}", msg.type_name()))
}

fn uint(msg: Msg<'_>, name: &str) -> Result<u32, String> {
    msg.u64(name)
        .and_then(|x| u32::try_from(x).ok())
        .ok_or_else(|| format!("{}: no uint32 field {name}", msg.type_name()))
}

/// `Some(x)` unless x is the 0 the bridge writes for an absent optional field.
fn nonzero<T: Default + PartialEq>(x: T) -> Option<T> {
    (x != T::default()).then_some(x)
}

/// A `Point32`/`Point` in metres as millimetres (x, y).
fn point_mm(msg: Msg<'_>) -> Result<(f32, f32), String> {
    Ok((
        mm(f64::from(float(msg, "x")?)),
        mm(f64::from(float(msg, "y")?)),
    ))
}

fn vector_mm(msg: Msg<'_>) -> Result<Vector2f, String> {
    let (x, y) = point_mm(msg)?;
    Ok(Vector2f {
        x: Some(x),
        y: Some(y),
    })
}

/// Seconds of a `builtin_interfaces/Time`.
fn seconds(msg: Msg<'_>, name: &str) -> Result<f64, String> {
    let time = sub(msg, name)?;
    time_ns(time)
        .map(|ns| ns as f64 * 1e-9)
        .ok_or_else(|| format!("{}: {name} is not a time", msg.type_name()))
}

fn ball(msg: Msg<'_>) -> Result<SslDetectionBall, String> {
    let pos = sub(msg, "pos")?;
    let pixel = sub(msg, "pixel")?;
    let (x, y) = point_mm(pos)?;
    Ok(SslDetectionBall {
        confidence: Some(float(msg, "confidence")?),
        area: nonzero(uint(msg, "area")?),
        x: Some(x),
        y: Some(y),
        z: nonzero(mm(pos.f64("z").unwrap_or(0.0))),
        pixel_x: Some(float(pixel, "x")?),
        pixel_y: Some(float(pixel, "y")?),
    })
}

fn robot(msg: Msg<'_>) -> Result<SslDetectionRobot, String> {
    let pose = sub(msg, "pose")?;
    let position = sub(pose, "position")?;
    let q = sub(pose, "orientation")?;
    let pixel = sub(msg, "pixel")?;
    let (x, y) = point_mm(position)?;
    // tf2's axis-angle quaternion about +z: z = sin(θ/2), w = cos(θ/2).
    let yaw = 2.0 * q.f64("z").unwrap_or(0.0).atan2(q.f64("w").unwrap_or(1.0));
    Ok(SslDetectionRobot {
        confidence: Some(float(msg, "confidence")?),
        robot_id: Some(uint(msg, "robot_id")?),
        x: Some(x),
        y: Some(y),
        orientation: Some(yaw as f32),
        pixel_x: Some(float(pixel, "x")?),
        pixel_y: Some(float(pixel, "y")?),
        // The bridge keeps the height in millimetres.
        height: nonzero(float(msg, "height")?),
    })
}

fn detection(msg: Msg<'_>) -> Result<SslDetectionFrame, String> {
    let t_capture_camera = seconds(msg, "t_capture_camera")?;
    Ok(SslDetectionFrame {
        frame_number: Some(uint(msg, "frame_number")?),
        t_capture: Some(seconds(msg, "t_capture")?),
        t_sent: Some(seconds(msg, "t_sent")?),
        t_capture_camera: nonzero(t_capture_camera),
        camera_id: Some(uint(msg, "camera_id")?),
        balls: msg.msgs("balls").map(ball).collect::<Result<_, _>>()?,
        robots_yellow: msg
            .msgs("robots_yellow")
            .map(robot)
            .collect::<Result<_, _>>()?,
        robots_blue: msg
            .msgs("robots_blue")
            .map(robot)
            .collect::<Result<_, _>>()?,
    })
}

fn line(msg: Msg<'_>) -> Result<SslFieldLineSegment, String> {
    Ok(SslFieldLineSegment {
        name: msg.get("name").and_then(|v| match v {
            super::cdr::Value::Str(s) => Some(s.clone()),
            _ => None,
        }),
        p1: Some(vector_mm(sub(msg, "p1")?)?),
        p2: Some(vector_mm(sub(msg, "p2")?)?),
        thickness: Some(mm(msg.f64("thickness").unwrap_or(0.0))),
        r#type: None,
    })
}

fn arc(msg: Msg<'_>) -> Result<SslFieldCircularArc, String> {
    Ok(SslFieldCircularArc {
        name: msg.get("name").and_then(|v| match v {
            super::cdr::Value::Str(s) => Some(s.clone()),
            _ => None,
        }),
        center: Some(vector_mm(sub(msg, "center")?)?),
        radius: Some(mm(msg.f64("radius").unwrap_or(0.0))),
        // Angles are not scaled.
        a1: Some(float(msg, "a1")?),
        a2: Some(float(msg, "a2")?),
        thickness: Some(mm(msg.f64("thickness").unwrap_or(0.0))),
        r#type: None,
    })
}

fn field_size(msg: Msg<'_>) -> Result<SslGeometryFieldSize, String> {
    let int = |name: &str| msg.f64(name).and_then(mm_int);
    let optional = |name: &str| int(name).and_then(nonzero);
    let length = |name: &str| msg.f64(name).map(mm).and_then(nonzero);
    Ok(SslGeometryFieldSize {
        field_length: int("field_length"),
        field_width: int("field_width"),
        goal_width: int("goal_width"),
        goal_depth: int("goal_depth"),
        boundary_width: int("boundary_width"),
        field_lines: msg
            .msgs("field_lines")
            .map(line)
            .collect::<Result<_, _>>()?,
        field_arcs: msg.msgs("field_arcs").map(arc).collect::<Result<_, _>>()?,
        penalty_area_depth: optional("penalty_area_depth"),
        penalty_area_width: optional("penalty_area_width"),
        center_circle_radius: optional("center_circle_radius"),
        line_thickness: optional("line_thickness"),
        goal_center_to_penalty_mark: optional("goal_center_to_penalty_mark"),
        goal_height: optional("goal_height"),
        ball_radius: length("ball_radius"),
        max_robot_radius: length("max_robot_radius"),
        ..Default::default()
    })
}

fn calibration(msg: Msg<'_>) -> Result<SslGeometryCameraCalibration, String> {
    let principal = sub(msg, "principal_point")?;
    let pose = sub(msg, "pose")?;
    let position = sub(pose, "position")?;
    let q = sub(pose, "orientation")?;
    let derived = sub(msg, "derived_camera_world_t")?;
    let axis = |m: Msg<'_>, name: &str| Ok::<f32, String>(mm(f64::from(float(m, name)?)));
    let has_derived = ["x", "y", "z"]
        .iter()
        .any(|a| derived.f64(a).is_some_and(|v| v != 0.0));
    let derived_axis = |name: &str| has_derived.then(|| axis(derived, name)).transpose();
    Ok(SslGeometryCameraCalibration {
        camera_id: Some(uint(msg, "camera_id")?),
        focal_length: Some(float(msg, "focal_length")?),
        principal_point_x: Some(float(principal, "x")?),
        principal_point_y: Some(float(principal, "y")?),
        distortion: Some(float(msg, "distortion")?),
        // The calibration quaternion (q0, q1, q2, q3) is stored as (x, y, z, w).
        q0: Some(float(q, "x")?),
        q1: Some(float(q, "y")?),
        q2: Some(float(q, "z")?),
        q3: Some(float(q, "w")?),
        tx: Some(axis(position, "x")?),
        ty: Some(axis(position, "y")?),
        tz: Some(axis(position, "z")?),
        derived_camera_world_tx: derived_axis("x")?,
        derived_camera_world_ty: derived_axis("y")?,
        derived_camera_world_tz: derived_axis("z")?,
        pixel_image_width: None,
        pixel_image_height: None,
    })
}

fn geometry(msg: Msg<'_>) -> Result<SslGeometryData, String> {
    Ok(SslGeometryData {
        field: Some(field_size(sub(msg, "field")?)?),
        calib: msg
            .msgs("calibration")
            .map(calibration)
            .collect::<Result<_, _>>()?,
        models: None,
    })
}

/// The vision packet of one `VisionWrapper`.
pub fn vision_wrapper(msg: Msg<'_>) -> Result<SslWrapperPacket, String> {
    if msg.get("detection").is_none() || msg.get("geometry").is_none() {
        return Err(format!(
            "{} lacks the detection and geometry arrays of ssl_league_msgs/VisionWrapper",
            msg.type_name()
        ));
    }
    Ok(SslWrapperPacket {
        detection: msg.msgs("detection").next().map(detection).transpose()?,
        geometry: msg.msgs("geometry").next().map(geometry).transpose()?,
        source: None,
    })
}
