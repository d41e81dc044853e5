//! Rotation math: Euler ↔ matrix ↔ quaternion round trips over a grid that
//! includes gimbal lock, nearest equivalent triples, Double and Bisect.

use glam::{DMat3, DQuat, DVec3};
use mocap_interp::rotation::*;

/// Round trips away from gimbal lock agree to this (degrees of rotation).
const ROUND_TRIP_DEGREES: f64 = 1e-10;
/// Near ry = ±90°, rx and rz come from atan2 of matrix entries of size
/// cos(ry), so their error grows like ε / cos(ry) radians: this many of those.
const GIMBAL_ERROR_ULPS: f64 = 8.0;
/// At exactly ry = ±90° (degenerate branch) the round trip is good to this.
const GIMBAL_ROUND_TRIP_DEGREES: f64 = 1e-6;
/// Matrix entries from two routes agree to this.
const MATRIX_TOLERANCE: f64 = 1e-14;

fn grid() -> impl Iterator<Item = DVec3> {
    let angles: Vec<f64> = (-12..=12).map(|step| step as f64 * 15.0).collect();
    let mut ry_values = angles.clone();
    ry_values.extend([90.0 - 1e-7, -90.0 + 1e-7, 89.999, -89.999]);
    let mut triples = Vec::new();
    for &rx in &angles {
        for &ry in &ry_values {
            for &rz in &angles {
                triples.push(DVec3::new(rx, ry, rz));
            }
        }
    }
    triples.into_iter()
}

#[test]
fn euler_matrix_is_rz_ry_rx() {
    let euler = DVec3::new(10.0, 20.0, 30.0);
    let expected = DMat3::from_rotation_z(30f64.to_radians())
        * DMat3::from_rotation_y(20f64.to_radians())
        * DMat3::from_rotation_x(10f64.to_radians());
    assert!(euler_to_matrix(euler).abs_diff_eq(expected, MATRIX_TOLERANCE));
    // Rx is applied first: the x axis is untouched by Rx, then turned by Ry, Rz.
    let quat_matrix = DMat3::from_quat(euler_to_quat(euler));
    assert!(quat_matrix.abs_diff_eq(expected, MATRIX_TOLERANCE));
}

#[test]
fn euler_quaternion_euler_round_trip_over_a_grid() {
    for euler in grid() {
        let q = euler_to_quat(euler);
        let back = quat_to_euler(q);
        for angle in back.to_array() {
            assert!(
                angle > -180.0 - 1e-9 && angle <= 180.0 + 1e-9,
                "{back} out of (−180°, 180°]"
            );
        }
        let cos_ry = euler.y.to_radians().cos().abs();
        let tolerance = if cos_ry <= GIMBAL_LOCK_COS {
            GIMBAL_ROUND_TRIP_DEGREES
        } else {
            ROUND_TRIP_DEGREES + (GIMBAL_ERROR_ULPS * f64::EPSILON / cos_ry).to_degrees()
        };
        let error = rotation_angle_between(q, euler_to_quat(back));
        assert!(error < tolerance, "{euler} → {back}: {error}°");
        // Compared as rotations: q and −q are the same.
        assert!(rotation_angle_between(q, -euler_to_quat(back)) < tolerance);
    }
}

#[test]
fn gimbal_lock_is_handled_exactly_at_plus_minus_90() {
    for ry in [90.0, -90.0] {
        for rx in [-170.0, -45.0, 0.0, 30.0, 180.0] {
            for rz in [-120.0, 0.0, 60.0] {
                let euler = DVec3::new(rx, ry, rz);
                let back = quat_to_euler(euler_to_quat(euler));
                assert!(back.is_finite());
                assert_eq!(back.z, 0.0, "the degenerate branch sets rz = 0");
                let error = euler_angle_between(euler, back);
                assert!(
                    error < GIMBAL_ROUND_TRIP_DEGREES,
                    "{euler} → {back}: {error}°"
                );
            }
        }
    }
}

#[test]
fn matrix_to_euler_matches_the_formula_branches() {
    let back = matrix_to_euler(euler_to_matrix(DVec3::new(10.0, 20.0, 30.0)));
    assert!((back - DVec3::new(10.0, 20.0, 30.0)).abs().max_element() < 1e-12);
    assert_eq!(matrix_to_euler(DMat3::IDENTITY), DVec3::ZERO);
    // 180° lands on +180, never −180.
    let half_turn = matrix_to_euler(DMat3::from_rotation_x(std::f64::consts::PI));
    assert!(half_turn.x == 180.0 || half_turn.x > 179.999999);
}

#[test]
fn nearest_equivalent_euler_unwraps_and_flips() {
    let reference = DVec3::new(1251.0, 3.0, -987.0);
    let principal = quat_to_euler(euler_to_quat(reference));
    let nearest = nearest_equivalent_euler(principal, reference);
    assert!(
        (nearest - reference).abs().max_element() < 1e-9,
        "{nearest}"
    );
    // The flipped triple (rx+180, 180−ry, rz+180) is the same rotation and is
    // chosen when it is nearer.
    let euler = DVec3::new(10.0, 80.0, 20.0);
    let flipped_reference = DVec3::new(190.0, 100.0, 200.0);
    let nearest = nearest_equivalent_euler(euler, flipped_reference);
    assert!((nearest - flipped_reference).abs().max_element() < 1e-9);
    assert!(euler_angle_between(euler, nearest) < ROUND_TRIP_DEGREES);
    assert_eq!(nearest_equivalent_angle(-170.0, 175.0), 190.0);
    assert_eq!(nearest_equivalent_angle(30.0, 30.0 + 720.0), 750.0);
}

#[test]
fn rotation_angle_between_treats_q_and_minus_q_alike() {
    let a = euler_to_quat(DVec3::new(0.0, 0.0, 0.0));
    let b = euler_to_quat(DVec3::new(0.0, 90.0, 0.0));
    assert!((rotation_angle_between(a, b) - 90.0).abs() < 1e-12);
    assert!((rotation_angle_between(a, -b) - 90.0).abs() < 1e-12);
    assert_eq!(rotation_angle_between(b, b), 0.0);
    assert!(rotation_angle_between(b, -b) < 1e-12);
    let c = euler_to_quat(DVec3::new(180.0, 0.0, 0.0));
    assert!((rotation_angle_between(a, c) - 180.0).abs() < 1e-12);
    // Nearly identical rotations: no NaN from acos(1 + ulp).
    let d = b * DQuat::from_rotation_x(1e-12);
    let angle = rotation_angle_between(b, d);
    assert!(angle.is_finite() && angle < 1e-9);
}

#[test]
fn double_and_bisect_follow_shoemake() {
    let p = euler_to_quat(DVec3::new(0.0, 0.0, 10.0));
    let q = euler_to_quat(DVec3::new(0.0, 0.0, 30.0));
    // Double reflects p through q: 10° → 50° about z.
    let doubled = double(p, q);
    assert!(rotation_angle_between(doubled, euler_to_quat(DVec3::new(0.0, 0.0, 50.0))) < 1e-10);
    // Bisect is the midpoint on the shorter arc, whatever q's sign.
    let mid = euler_to_quat(DVec3::new(0.0, 0.0, 20.0));
    assert!(rotation_angle_between(bisect(p, q), mid) < 1e-10);
    assert!(rotation_angle_between(bisect(p, -q), mid) < 1e-10);
    assert!(rotation_angle_between(bisect(p, q), slerp(p, q, 0.5)) < 1e-10);
}

#[test]
fn slerp_endpoints_and_extrapolation() {
    let p = euler_to_quat(DVec3::new(10.0, -20.0, 5.0));
    let q = euler_to_quat(DVec3::new(-20.0, 30.0, 40.0));
    assert!(rotation_angle_between(slerp(p, q, 0.0), p) < 1e-12);
    assert!(rotation_angle_between(slerp(p, q, 1.0), q) < 1e-10);
    // u = −1/3 goes the other way along the same great circle.
    let total = rotation_angle_between(p, q);
    let back = slerp(p, q, -1.0 / 3.0);
    assert!((rotation_angle_between(p, back) - total / 3.0).abs() < 1e-9);
    assert!((rotation_angle_between(back, q) - total * 4.0 / 3.0).abs() < 1e-9);
}

#[test]
fn axis_orders_compose_in_the_order_written() {
    let angles = DVec3::new(10.0, 20.0, 30.0);
    let xyz = AxisOrder::parse("XYZ").unwrap().matrix(angles);
    assert!(xyz.abs_diff_eq(euler_to_matrix(angles), MATRIX_TOLERANCE));
    let zyx = AxisOrder::parse("zyx").unwrap().matrix(angles);
    let expected = Axis::X.rotation(10.0) * Axis::Y.rotation(20.0) * Axis::Z.rotation(30.0);
    assert!(zyx.abs_diff_eq(expected, MATRIX_TOLERANCE));
    assert_eq!(AxisOrder::parse("XXY"), None);
    assert_eq!(AxisOrder::parse("XY"), None);
    assert_eq!(AxisOrder::parse("XYZW"), None);
    assert_eq!(AxisOrder::parse("YZX").unwrap().to_string(), "YZX");
}
