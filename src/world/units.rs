//! Units: the one place where vision millimetres become metres and log nanoseconds become
//! seconds. Everything inside the world model is SI (m, m/s, rad, s); raw vision is mm.

/// Millimetres per metre (SSL-Vision and geometry packets are in mm). Dividing by it (rather
/// than multiplying by 1e-3) gives the nearest double, e.g. exactly `0.0215` for 21.5 mm.
pub const MM_PER_M: f64 = 1e3;

/// Nanoseconds per second (log receive timestamps are ns since the Unix epoch).
pub const NS_PER_S: f64 = 1e9;

/// A vision or geometry length (mm, `f32` on the wire) in metres.
pub fn m_from_mm(mm: f32) -> f64 {
    f64::from(mm) / MM_PER_M
}

/// An integer geometry length (mm, `i32` on the wire) in metres.
pub fn m_from_mm_i32(mm: i32) -> f64 {
    f64::from(mm) / MM_PER_M
}

/// A duration in nanoseconds as seconds.
pub fn s_from_ns(ns: i64) -> f64 {
    ns as f64 / NS_PER_S
}

/// Seconds as whole nanoseconds (rounded).
pub fn ns_from_s(s: f64) -> i64 {
    (s * NS_PER_S).round() as i64
}

/// An angle wrapped into (-π, π].
pub fn wrap_angle(rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = (rad + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converts_and_wraps() {
        assert_eq!(m_from_mm(1500.0), 1.5);
        assert_eq!(m_from_mm_i32(-4500), -4.5);
        assert_eq!(s_from_ns(1_500_000_000), 1.5);
        assert_eq!(ns_from_s(0.25), 250_000_000);
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap_angle(7.0) - (7.0 - std::f64::consts::TAU)).abs() < 1e-12);
    }
}
