//! The schemes: golden numbers on hand-checkable motions, and the
//! properties docs/MOCAP.md demands (keys exact, copies, C¹, constant speed, …).
#![allow(clippy::needless_range_loop)] // curves are indexed by key number, as in the formulas

use crate::util::*;
use glam::{DQuat, DVec3};
use mocap_interp::interpolation::euler::{BezierCurve, LinearCurve};
use mocap_interp::interpolation::quaternion::{BezierSlerpCurve, SlerpCurve, SquadCurve};
use mocap_interp::interpolation::{ChannelCurve, Curve, KeySpacing, RotationCurve};
use mocap_interp::rotation::{euler_to_quat, rotation_angle_between, slerp};
use mocap_interp::{Keyframes, Motion, Scheme, interpolate};

/// Golden values are exact fractions; f64 arithmetic gets within this.
const GOLDEN_TOLERANCE: f64 = 1e-12;
/// Two rotations closer than this (degrees) are the same for these tests.
const SAME_ROTATION_DEGREES: f64 = 1e-9;

fn assert_close(actual: f64, expected: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= GOLDEN_TOLERANCE * expected.abs().max(1.0),
        "{what}: expected {expected}, got {actual}"
    );
}

/// A motion whose root tx and arm rz take the given values at frames
/// 0, 3, 6, 9 (N = 2) and are 0 in between (so interpolation must fill them).
fn keyed_motion(key_values: &[f64], frame_count: usize) -> Motion {
    let frames: Vec<TinyFrame> = (0..frame_count)
        .map(|frame| {
            let value = if frame % 3 == 0 && frame / 3 < key_values.len() {
                key_values[frame / 3]
            } else {
                -1234.0 // a dropped frame: must never leak into the result
            };
            TinyFrame {
                root: [value, 0.0, 0.0, 0.0, 0.0, 0.0],
                arm: [0.0, 0.0, value],
                hand: [0.0, 0.0],
            }
        })
        .collect();
    tiny_motion(&frames)
}

const KEYS: [f64; 4] = [0.0, 10.0, 40.0, 90.0];

/// [`keyed_motion`] of [`KEYS`] over 10 frames, interpolated at N = 2.
fn keyed_result(scheme: Scheme) -> Motion {
    let motion = keyed_motion(&KEYS, 10);
    interpolate(&motion, &Keyframes::uniform(10, 2).unwrap(), scheme)
}

/// Root tx and arm rz of `result` are `expected`, frame by frame.
fn assert_tx_and_arm_rz(result: &Motion, expected: &[f64]) {
    for (frame, &value) in expected.iter().enumerate() {
        assert_close(
            result.pose(frame).root_translation().x,
            value,
            &format!("tx at frame {frame}"),
        );
        assert_close(
            result.pose(frame).rotation(ARM).z,
            value,
            &format!("arm rz at frame {frame}"),
        );
    }
}

#[test]
fn linear_euler_golden_numbers() {
    let result = keyed_result(Scheme::LinearEuler);
    let expected = [
        0.0,
        10.0 / 3.0,
        20.0 / 3.0,
        10.0,
        20.0,
        30.0,
        40.0,
        170.0 / 3.0,
        220.0 / 3.0,
        90.0,
    ];
    assert_tx_and_arm_rz(&result, &expected);
}

/// Control points by hand: a0 = −20/3, a1 = 50/3, b1 = 10/3, a2 = 160/3,
/// b2 = 80/3, b3 = 250/3; Bernstein sums at t = 1/3, 2/3 give these.
const BEZIER_EXPECTED: [f64; 10] = [
    0.0,
    -50.0 / 27.0,
    80.0 / 27.0,
    10.0,
    160.0 / 9.0,
    250.0 / 9.0,
    40.0,
    1550.0 / 27.0,
    2080.0 / 27.0,
    90.0,
];

#[test]
fn bezier_euler_golden_numbers() {
    let curve = BezierCurve::new(&KEYS);
    let controls = [
        [0.0, -20.0 / 3.0, 10.0 / 3.0, 10.0],
        [10.0, 50.0 / 3.0, 80.0 / 3.0, 40.0],
        [40.0, 160.0 / 3.0, 250.0 / 3.0, 90.0],
    ];
    for (segment, expected) in controls.iter().enumerate() {
        for (index, &value) in expected.iter().enumerate() {
            assert_close(
                curve.segment(segment)[index],
                value,
                &format!("segment {segment} control {index}"),
            );
        }
    }
    let result = keyed_result(Scheme::BezierEuler);
    assert_tx_and_arm_rz(&result, &BEZIER_EXPECTED);
}

#[test]
fn bezier_slerp_about_one_axis_matches_bezier_euler() {
    // About a single axis every Double, Bisect and slerp stays on one great
    // circle and is linear in the angle, so Bezier SLERP of rz equals the
    // Euler Bezier of rz: the same golden numbers.
    let result = keyed_result(Scheme::BezierSlerp);
    for (frame, &value) in BEZIER_EXPECTED.iter().enumerate() {
        let rotation = result.pose(frame).rotation(ARM);
        assert_close(rotation.z, value, &format!("arm rz at frame {frame}"));
        assert_close(rotation.x, 0.0, "arm rx");
        assert_close(rotation.y, 0.0, "arm ry");
        // Root translation is Bezier Euler under Bezier SLERP.
        assert_close(
            result.pose(frame).root_translation().x,
            value,
            &format!("tx at frame {frame}"),
        );
    }
}

#[test]
fn slerp_from_0_to_90_degrees_about_y() {
    let frames: Vec<TinyFrame> = [0.0, 999.0, 999.0, 90.0]
        .iter()
        .map(|&ry| TinyFrame {
            root: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            arm: [0.0, ry, 0.0],
            hand: [0.0, 0.0],
        })
        .collect();
    let motion = tiny_motion(&frames);
    let keys = Keyframes::uniform(4, 2).unwrap();
    for scheme in [
        Scheme::Slerp,
        Scheme::BezierSlerp,
        Scheme::LinearEuler,
        Scheme::BezierEuler,
    ] {
        let result = interpolate(&motion, &keys, scheme);
        for (frame, expected) in [(1, 30.0), (2, 60.0)] {
            let rotation = result.pose(frame).rotation(ARM);
            assert_close(
                rotation.y,
                expected,
                &format!("{scheme} ry at frame {frame}"),
            );
            assert_close(rotation.x, 0.0, &format!("{scheme} rx at frame {frame}"));
            assert_close(rotation.z, 0.0, &format!("{scheme} rz at frame {frame}"));
        }
    }
}

#[test]
fn slerp_golden_numbers_on_two_axes() {
    // From identity to 90° about X then... the midpoint of identity and a
    // rotation R is the rotation about R's axis by half R's angle.
    let target = DVec3::new(40.0, 30.0, 20.0);
    let frames: Vec<TinyFrame> = [DVec3::ZERO, DVec3::splat(7.0), target]
        .iter()
        .map(|&arm| TinyFrame {
            arm: arm.to_array(),
            ..TinyFrame::default()
        })
        .collect();
    let motion = tiny_motion(&frames);
    let result = interpolate(&motion, &Keyframes::uniform(3, 1).unwrap(), Scheme::Slerp);
    let (axis, angle) = euler_to_quat(target).to_axis_angle();
    let expected = DQuat::from_axis_angle(axis, angle / 2.0);
    let actual = euler_to_quat(result.pose(1).rotation(ARM));
    assert!(rotation_angle_between(actual, expected) < SAME_ROTATION_DEGREES);
}

fn all_schemes_on(motion: &Motion, dropped: usize) -> Vec<(Scheme, Keyframes, Motion)> {
    let keys = Keyframes::uniform(motion.frame_count(), dropped).unwrap();
    Scheme::ALL
        .iter()
        .map(|&scheme| (scheme, keys.clone(), interpolate(motion, &keys, scheme)))
        .collect()
}

#[test]
fn keys_and_trailing_frames_are_copied_exactly_on_cmu_data() {
    for (index, (_, amc, _)) in CMU_MOTIONS.iter().enumerate() {
        let (_, motion) = read_cmu(index);
        for dropped in [6, 20, 40] {
            for (scheme, keys, result) in all_schemes_on(&motion, dropped) {
                let last_key = *keys.frames().last().unwrap();
                for frame in keys
                    .frames()
                    .iter()
                    .copied()
                    .chain(last_key + 1..motion.frame_count())
                {
                    assert_eq!(
                        result.pose(frame).channels(),
                        motion.pose(frame).channels(),
                        "{amc} {scheme} N={dropped}: frame {frame} must be copied exactly"
                    );
                }
                for pose in result.poses() {
                    assert!(pose.channels().iter().all(|value| value.is_finite()));
                }
            }
        }
    }
}

#[test]
fn n_zero_reproduces_the_input() {
    let (_, motion) = read_cmu(3);
    for (scheme, _, result) in all_schemes_on(&motion, 0) {
        assert_eq!(result, motion, "{scheme} with N = 0");
    }
}

#[test]
fn the_assignments_example_schedule() {
    // 30 frames, N = 6: keyframes 0, 7, 14, 21, 28; frame 29 copied.
    let keys = Keyframes::uniform(30, 6).unwrap();
    assert_eq!(keys.frames(), &[0, 7, 14, 21, 28]);
    assert_eq!(keys.interpolated_count(), 24);
    let points: Vec<_> = keys.interpolated_frames().collect();
    assert_eq!(points.first().unwrap().frame, 1);
    assert_eq!(points.last().unwrap().frame, 27);
    assert!(points.iter().all(|point| point.frame != 29));
    assert_eq!(points[0].t, 1.0 / 7.0);
    assert_eq!(points[5].t, 6.0 / 7.0);
}

#[test]
fn frame_counts_with_and_without_a_final_keyframe() {
    // L − 1 a multiple of N + 1 (the last frame is a key) and not.
    for frame_count in [10, 11, 12] {
        let motion = keyed_motion(&KEYS, frame_count);
        let keys = Keyframes::uniform(frame_count, 2).unwrap();
        assert_eq!(keys.frames(), &[0, 3, 6, 9]);
        for scheme in Scheme::ALL {
            let result = interpolate(&motion, &keys, scheme);
            for frame in 10..frame_count {
                assert_eq!(
                    result.pose(frame).channels(),
                    motion.pose(frame).channels(),
                    "{scheme}: frame {frame} copied"
                );
            }
            assert_close(
                result.pose(8).root_translation().x,
                if scheme.info().translation.curve == BezierCurve::NAME {
                    2080.0 / 27.0
                } else {
                    220.0 / 3.0
                },
                "frame 8",
            );
        }
    }
}

#[test]
fn n_at_least_the_frame_count_copies_everything() {
    let (_, motion) = read_cmu(3);
    let frame_count = motion.frame_count();
    for dropped in [frame_count - 1, frame_count, 10 * frame_count, usize::MAX] {
        let keys = Keyframes::uniform(frame_count, dropped).unwrap();
        assert_eq!(keys.frames(), &[0]);
        for scheme in Scheme::ALL {
            assert_eq!(interpolate(&motion, &keys, scheme), motion);
        }
    }
    // N = L − 2: keys 0 and L − 1, one segment; the Beziers are straight lines.
    let keys = Keyframes::uniform(frame_count, frame_count - 2).unwrap();
    assert_eq!(keys.frames(), &[0, frame_count - 1]);
    let linear = interpolate(&motion, &keys, Scheme::LinearEuler);
    let bezier = interpolate(&motion, &keys, Scheme::BezierEuler);
    let slerped = interpolate(&motion, &keys, Scheme::Slerp);
    let bezier_slerped = interpolate(&motion, &keys, Scheme::BezierSlerp);
    for frame in 0..frame_count {
        for (a, b) in linear
            .pose(frame)
            .channels()
            .iter()
            .zip(bezier.pose(frame).channels())
        {
            assert!(
                (a - b).abs() < 1e-9,
                "two keys: Bezier Euler is the straight line"
            );
        }
        for bone in 0..motion.bone_count() {
            let angle = rotation_angle_between(
                euler_to_quat(slerped.pose(frame).rotation(bone)),
                euler_to_quat(bezier_slerped.pose(frame).rotation(bone)),
            );
            assert!(
                angle < 1e-9,
                "two keys: Bezier SLERP is the slerp (frame {frame}, bone {bone}: {angle}°)"
            );
        }
    }
}

#[test]
fn bezier_euler_is_c1_at_interior_keys() {
    let keys = [3.0, -20.0, 45.0, 44.0, 120.0, -7.0];
    let curve = BezierCurve::new(&keys);
    assert_passes_through_keys(&curve, &keys);
    assert_c1_at_interior_keys("Bezier Euler", &curve, &keys, &uniform_frames(keys.len()));
    for n in 1..keys.len() - 1 {
        // And exactly: p_n − b_n = a_n − p_n.
        let incoming = keys[n] - curve.segment(n - 1)[2];
        let outgoing = curve.segment(n)[1] - keys[n];
        assert!((incoming - outgoing).abs() < 1e-12);
    }
}

/// What the key checks need of a curve's values: how far apart two are,
/// and the velocity between two of them a time step apart.
trait KeyValue: Copy {
    /// The distance between two values (degrees, for rotations).
    fn distance(a: Self, b: Self) -> f64;
    /// The velocity from `key` to `near`, `step` later in time (earlier
    /// where negative): per unit of time, as a vector (rotations: the
    /// rotation vector in the key's frame).
    fn velocity(key: Self, near: Self, step: f64) -> DVec3;
    /// Whether a value is well-formed (a rotation: unit length).
    fn is_sound(self) -> bool;
}

impl KeyValue for f64 {
    fn distance(a: f64, b: f64) -> f64 {
        (a - b).abs()
    }
    fn velocity(key: f64, near: f64, step: f64) -> DVec3 {
        DVec3::new((near - key) / step, 0.0, 0.0)
    }
    fn is_sound(self) -> bool {
        self.is_finite()
    }
}

impl KeyValue for DQuat {
    fn distance(a: DQuat, b: DQuat) -> f64 {
        rotation_angle_between(a, b)
    }
    fn velocity(key: DQuat, near: DQuat, step: f64) -> DVec3 {
        let relative = key.conjugate() * near;
        let relative = if relative.w < 0.0 {
            -relative
        } else {
            relative
        };
        relative.to_scaled_axis() / step
    }
    fn is_sound(self) -> bool {
        (self.length() - 1.0).abs() < 1e-14
    }
}

/// Keys one time unit apart: frames 0, 1, 2, …
fn uniform_frames(count: usize) -> Vec<usize> {
    (0..count).collect()
}

/// Every segment starts at its key and ends at the next one (within
/// [`SAME_ROTATION_DEGREES`]), and every value along it is sound.
fn assert_passes_through_keys<V: KeyValue>(curve: &dyn Curve<Value = V>, keys: &[V]) {
    for n in 0..keys.len() - 1 {
        assert!(V::distance(curve.evaluate(n, 0.0), keys[n]) < SAME_ROTATION_DEGREES);
        assert!(V::distance(curve.evaluate(n, 1.0), keys[n + 1]) < SAME_ROTATION_DEGREES);
        for i in 0..=20 {
            assert!(curve.evaluate(n, i as f64 / 20.0).is_sound(), "segment {n}");
        }
    }
}

/// C¹ in time: at every interior key (keys at `frames`), the velocity per
/// frame arriving equals the velocity leaving.
fn assert_c1_at_interior_keys<V: KeyValue>(
    name: &str,
    curve: &dyn Curve<Value = V>,
    keys: &[V],
    frames: &[usize],
) {
    let h = 1e-6;
    for n in 1..frames.len() - 1 {
        let key = frames[n] as f64;
        let (before, t_before) = segment_at(frames, key - h);
        let t_after = h / (frames[n + 1] as f64 - key);
        let incoming = V::velocity(keys[n], curve.evaluate(before, t_before), -h);
        let outgoing = V::velocity(keys[n], curve.evaluate(n, t_after), h);
        assert!(
            (incoming - outgoing).length() < 1e-4 * incoming.length().max(1.0),
            "{name} at key {n}: {incoming} vs {outgoing} per frame"
        );
    }
}

fn random_rotations(count: usize, seed: u64) -> Vec<DQuat> {
    // A small deterministic generator: the tests need spread, not quality.
    let mut state = seed;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 360.0 - 180.0
    };
    (0..count)
        .map(|_| euler_to_quat(DVec3::new(next(), next() / 2.0, next())))
        .collect()
}

#[test]
fn slerp_is_unit_constant_speed_and_takes_the_shorter_arc() {
    let rotations = random_rotations(40, 7);
    for pair in rotations.windows(2) {
        let (from, to) = (pair[0], -pair[1]); // the far sign: must still go short
        let total = rotation_angle_between(from, to);
        assert!(total <= 180.0);
        let steps = 10;
        let points: Vec<DQuat> = (0..=steps)
            .map(|i| slerp(from, to, i as f64 / steps as f64))
            .collect();
        for (i, point) in points.iter().enumerate() {
            assert!((point.length() - 1.0).abs() < 1e-14, "unit length");
            let travelled = rotation_angle_between(from, *point);
            assert!(
                (travelled - total * i as f64 / steps as f64).abs() < 1e-9,
                "constant speed along the shorter arc: {travelled} of {total}"
            );
        }
        for step in points.windows(2) {
            let angle = rotation_angle_between(step[0], step[1]);
            assert!((angle - total / steps as f64).abs() < 1e-9);
        }
    }
}

#[test]
fn bezier_slerp_passes_through_its_keys() {
    let keys = random_rotations(12, 99);
    assert_passes_through_keys(&BezierSlerpCurve::new(&keys), &keys);
}

#[test]
fn bezier_slerp_is_c1_at_interior_keys() {
    let keys = random_rotations(8, 5);
    let curve = BezierSlerpCurve::new(&keys);
    assert_c1_at_interior_keys("Bezier SLERP", &curve, &keys, &uniform_frames(keys.len()));
}

#[test]
fn squad_passes_through_its_keys_and_is_c1_at_interior_keys() {
    let keys = random_rotations(10, 17);
    let curve = SquadCurve::new(&keys);
    assert_passes_through_keys(&curve, &keys);
    assert_c1_at_interior_keys("SQUAD", &curve, &keys, &uniform_frames(keys.len()));
}

/// The rotations as keys, every `period`-th one from the second on given as
/// −q (the same rotation: q ≡ −q), so the schemes must make the signs agree.
fn with_signs_flipped(rotations: impl Iterator<Item = DQuat>, period: usize) -> Vec<DQuat> {
    rotations
        .enumerate()
        .map(|(n, q)| if n % period == 1 { -q } else { q })
        .collect()
}

#[test]
fn squad_reproduces_constant_angular_velocity_on_uniform_keys() {
    // Keys along one rotation at constant speed about a tilted axis, with
    // their signs scrambled (q ≡ −q): every point in between is on it too.
    let axis = DVec3::new(1.0, 2.0, -0.5).normalize();
    let start = euler_to_quat(DVec3::new(20.0, -35.0, 50.0));
    let at = |time: f64| start * DQuat::from_axis_angle(axis, 0.7 * time);
    let keys = with_signs_flipped((0..7).map(|n| at(n as f64)), 3);
    let curve = SquadCurve::new(&keys);
    for n in 0..keys.len() - 1 {
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            let angle = rotation_angle_between(curve.evaluate(n, t), at(n as f64 + t));
            assert!(angle < 1e-9, "segment {n} t = {t}: {angle}°");
        }
    }
}

#[test]
fn squad_with_two_keys_is_the_slerp() {
    let keys = random_rotations(2, 3);
    let (squad, slerped) = (SquadCurve::new(&keys), SlerpCurve::new(&keys));
    for i in 0..=10 {
        let t = i as f64 / 10.0;
        let angle = rotation_angle_between(squad.evaluate(0, t), slerped.evaluate(0, t));
        assert!(angle < SAME_ROTATION_DEGREES, "t = {t}: {angle}°");
    }
}

#[test]
fn degenerate_rotations_never_give_nan() {
    let base = euler_to_quat(DVec3::new(10.0, 20.0, 30.0));
    let half_turn = base * DQuat::from_rotation_y(std::f64::consts::PI);
    let gimbal = euler_to_quat(DVec3::new(30.0, 90.0, -40.0));
    let cases: Vec<Vec<DQuat>> = vec![
        vec![base, base, base, base],           // identical keys
        vec![base, -base, base, -base],         // opposite hemispheres, same rotation
        vec![base, half_turn, base, half_turn], // 180° apart
        vec![
            gimbal,
            gimbal * DQuat::from_rotation_x(1e-12),
            gimbal,
            -gimbal,
        ],
        vec![DQuat::IDENTITY, half_turn],
        vec![base, base * DQuat::from_rotation_z(1e-15), half_turn],
    ];
    for keys in cases {
        let slerp_curve = SlerpCurve::new(&keys);
        let bezier_curve = BezierSlerpCurve::new(&keys);
        let squad_curve = SquadCurve::new(&keys);
        for n in 0..keys.len() - 1 {
            for i in 0..=12 {
                let t = i as f64 / 12.0;
                for q in [
                    slerp_curve.evaluate(n, t),
                    bezier_curve.evaluate(n, t),
                    squad_curve.evaluate(n, t),
                ] {
                    assert!(q.is_finite() && (q.length() - 1.0).abs() < 1e-12, "{q:?}");
                    let euler = mocap_interp::rotation::quat_to_euler(q);
                    assert!(euler.is_finite());
                }
            }
        }
    }
}

#[test]
fn degenerate_motions_never_give_nan() {
    let frames: Vec<TinyFrame> = (0..13)
        .map(|frame| {
            let flip = if frame % 2 == 0 { 0.0 } else { 180.0 };
            TinyFrame {
                root: [0.0, 0.0, 0.0, 0.0, 90.0, 0.0], // gimbal lock throughout
                arm: [flip, 0.0, 0.0],                 // 180° between keys
                hand: [1251.0, -987.0],                // far outside (−180°, 180°]
            }
        })
        .collect();
    let motion = tiny_motion(&frames);
    for dropped in [0, 1, 2, 3, 11] {
        for (scheme, _, result) in all_schemes_on(&motion, dropped) {
            for pose in result.poses() {
                assert!(
                    pose.channels().iter().all(|value| value.is_finite()),
                    "{scheme} N={dropped}"
                );
            }
        }
    }
}

#[test]
fn explicit_keyframes_use_the_same_schemes() {
    let motion = keyed_motion(&KEYS, 10);
    // Keys 0, 3, 6, 9 given explicitly reproduce the uniform schedule.
    let explicit = Keyframes::explicit(10, vec![0, 3, 6, 9]).unwrap();
    let uniform = Keyframes::uniform(10, 2).unwrap();
    assert_eq!(explicit, uniform);
    // Frames before the first explicit key are copied.
    let late = Keyframes::explicit(10, vec![3, 9]).unwrap();
    let result = interpolate(&motion, &late, Scheme::LinearEuler);
    for frame in 0..=3 {
        assert_eq!(result.pose(frame).channels(), motion.pose(frame).channels());
    }
    assert_close(
        result.pose(6).root_translation().x,
        50.0,
        "halfway from 10 to 90",
    );
    assert!(Keyframes::explicit(10, vec![0, 0]).is_err());
    assert!(Keyframes::explicit(10, vec![0, 10]).is_err());
    assert!(Keyframes::explicit(10, vec![]).is_err());
}

#[test]
fn scheme_names_and_course_flags() {
    for scheme in Scheme::ALL {
        assert_eq!(scheme.name().parse::<Scheme>().unwrap(), scheme);
        if let Some((kind, representation)) = scheme.course_flags() {
            assert_eq!(
                Scheme::from_course_flags(kind, representation),
                Some(scheme)
            );
        }
    }
    let course: Vec<(&str, &str)> = Scheme::ALL
        .iter()
        .filter_map(|scheme| scheme.course_flags())
        .collect();
    assert_eq!(course, [("l", "e"), ("b", "e"), ("l", "q"), ("b", "q")]);
    assert_eq!(
        Scheme::from_course_flags("b", "q"),
        Some(Scheme::BezierSlerp)
    );
    assert_eq!(
        Scheme::Squad.course_flags(),
        None,
        "SQUAD has no course flags"
    );
    // The pairings the report's findings compare, derived from the registry.
    use Scheme::*;
    let counterparts: Vec<_> = Scheme::ALL
        .iter()
        .map(|scheme| {
            (
                scheme.quaternion_counterpart(),
                scheme.linear_counterpart(),
                scheme.rotation_alternative_of(),
            )
        })
        .collect();
    assert_eq!(
        counterparts,
        [
            (Some(Slerp), None, None),
            (Some(BezierSlerp), Some(LinearEuler), None),
            (None, None, None),
            (None, Some(Slerp), None),
            (None, Some(Slerp), Some(BezierSlerp)),
        ]
    );
    let error = "bezier_slerp".parse::<Scheme>().unwrap_err();
    assert_eq!(
        error.to_string(),
        "unknown scheme 'bezier_slerp' (expected linear-euler, bezier-euler, slerp, bezier-slerp or squad)"
    );
}

#[test]
fn quaternion_outputs_stay_continuous_with_the_input_angles() {
    // The hand's rx runs far outside (−180°, 180°]; the quaternion schemes'
    // output picks the triple nearest the previous frame, so no 360° jumps.
    let frames: Vec<TinyFrame> = (0..21)
        .map(|frame| TinyFrame {
            hand: [1000.0 + 10.0 * frame as f64, 0.0],
            ..TinyFrame::default()
        })
        .collect();
    let motion = tiny_motion(&frames);
    let keys = Keyframes::uniform(21, 4).unwrap();
    // About one axis each quaternion scheme equals its Euler counterpart.
    for (quaternion, euler) in [
        (Scheme::Slerp, Scheme::LinearEuler),
        (Scheme::BezierSlerp, Scheme::BezierEuler),
    ] {
        let result = interpolate(&motion, &keys, quaternion);
        let reference = interpolate(&motion, &keys, euler);
        for frame in 0..21 {
            let rx = result.pose(frame).rotation(HAND).x;
            let expected = reference.pose(frame).rotation(HAND).x;
            assert!(expected > 990.0);
            assert!(
                (rx - expected).abs() < 1e-9,
                "{quaternion} frame {frame}: {rx} vs {expected}"
            );
        }
    }
}

/// Uneven keys for the interval-aware rule: short intervals next to long ones.
const UNEVEN_KEYS: [usize; 8] = [0, 3, 10, 12, 30, 31, 60, 64];

/// Segment and t of frame `frame` on keys `keys` (inside the keyed range).
fn segment_at(keys: &[usize], frame: f64) -> (usize, f64) {
    let segment = keys
        .windows(2)
        .position(|pair| frame <= pair[1] as f64)
        .unwrap();
    let (start, end) = (keys[segment] as f64, keys[segment + 1] as f64);
    (segment, (frame - start) / (end - start))
}

#[test]
fn uneven_rule_gives_the_uniform_formulas_on_uniform_keys() {
    let frames = [0, 7, 14, 21, 28, 35];
    let spacing = KeySpacing::at_frames(&frames);
    let values = [3.0, -1.5, 7.25, 40.0, 39.0, -12.0];
    let rotations = random_rotations(frames.len(), 8);
    let (uniform, timed) = (
        BezierCurve::new(&values),
        BezierCurve::timed(&values, &spacing),
    );
    let (uniform_q, timed_q) = (
        BezierSlerpCurve::new(&rotations),
        BezierSlerpCurve::timed(&rotations, &spacing),
    );
    let (squad, timed_squad) = (
        SquadCurve::new(&rotations),
        SquadCurve::timed(&rotations, &spacing),
    );
    for n in 0..frames.len() - 1 {
        for i in 0..=8 {
            let t = i as f64 / 8.0;
            assert_eq!(uniform.evaluate(n, t), timed.evaluate(n, t), "bit for bit");
            assert_eq!(uniform_q.evaluate(n, t), timed_q.evaluate(n, t));
            assert_eq!(squad.evaluate(n, t), timed_squad.evaluate(n, t));
        }
    }
}

#[test]
fn a_channel_linear_in_time_is_reproduced_on_uneven_keys() {
    let spacing = KeySpacing::at_frames(&UNEVEN_KEYS);
    let line = |frame: f64| 2.0 - 3.5 * frame;
    let values: Vec<f64> = UNEVEN_KEYS.iter().map(|&k| line(k as f64)).collect();
    let curve = BezierCurve::timed(&values, &spacing);
    let linear = LinearCurve::through(&values, &spacing);
    // Interior segments: between the second and the second-to-last key.
    let (first, last) = (UNEVEN_KEYS[1], UNEVEN_KEYS[UNEVEN_KEYS.len() - 2]);
    for frame in first..=last {
        let (segment, t) = segment_at(&UNEVEN_KEYS, frame as f64);
        let expected = line(frame as f64);
        assert!(
            (curve.evaluate(segment, t) - expected).abs() < 1e-9,
            "frame {frame}"
        );
        assert!((linear.evaluate(segment, t) - expected).abs() < 1e-9);
    }
}

#[test]
fn a_rotation_at_constant_angular_velocity_is_reproduced_on_uneven_keys() {
    let axis = DVec3::new(-0.3, 1.0, 0.6).normalize();
    let start = euler_to_quat(DVec3::new(-40.0, 25.0, 110.0));
    // 2.5° of rotation per frame; q and −q mixed among the keys.
    let at = |frame: f64| start * DQuat::from_axis_angle(axis, 2.5f64.to_radians() * frame);
    let keys = with_signs_flipped(UNEVEN_KEYS.iter().map(|&k| at(k as f64)), 2);
    let spacing = KeySpacing::at_frames(&UNEVEN_KEYS);
    let bezier = BezierSlerpCurve::timed(&keys, &spacing);
    let squad = SquadCurve::timed(&keys, &spacing);
    let slerped = SlerpCurve::through(&keys, &spacing);
    let (first, last) = (UNEVEN_KEYS[1], UNEVEN_KEYS[UNEVEN_KEYS.len() - 2]);
    for frame in 0..=*UNEVEN_KEYS.last().unwrap() {
        let (segment, t) = segment_at(&UNEVEN_KEYS, frame as f64);
        let expected = at(frame as f64);
        let squad_off = rotation_angle_between(squad.evaluate(segment, t), expected);
        assert!(squad_off < 1e-9, "SQUAD, frame {frame}: {squad_off}°");
        let slerp_off = rotation_angle_between(slerped.evaluate(segment, t), expected);
        assert!(slerp_off < 1e-9, "SLERP, frame {frame}: {slerp_off}°");
        if (first..=last).contains(&frame) {
            let off = rotation_angle_between(bezier.evaluate(segment, t), expected);
            assert!(off < 1e-9, "Bezier SLERP, frame {frame}: {off}°");
        }
    }
}

#[test]
fn the_smooth_schemes_are_c1_in_time_at_uneven_interior_keys() {
    let spacing = KeySpacing::at_frames(&UNEVEN_KEYS);
    let values = [10.0, -20.0, 35.0, 30.0, -5.0, 0.0, 60.0, 58.0];
    let rotations = random_rotations(UNEVEN_KEYS.len(), 21);
    let scalar = BezierCurve::timed(&values, &spacing);
    assert_c1_at_interior_keys("Bezier Euler", &scalar, &values, &UNEVEN_KEYS);
    let bezier = BezierSlerpCurve::timed(&rotations, &spacing);
    assert_c1_at_interior_keys("Bezier SLERP", &bezier, &rotations, &UNEVEN_KEYS);
    let squad = SquadCurve::timed(&rotations, &spacing);
    assert_c1_at_interior_keys("SQUAD", &squad, &rotations, &UNEVEN_KEYS);
}
