//! Each bone kept to its own ASF dofs: the rotation a bone's dofs can
//! express that is nearest (smallest geodesic angle) to a given rotation,
//! and a motion restricted that way, for standard AMC files that readers
//! following the ASF dofs read as intended (`interpolate --dofs asf`).
//!
//! A bone's rotation is `Rz(rz) · Ry(ry) · Rx(rx)` with its missing axes at
//! 0 (docs/MOCAP.md), so a bone with dofs on axes A before B (in x, y, z order)
//! turns by the quaternion `q_B(b) · q_A(a)`. Written with the half-angle
//! pairs `u = (cos b/2, sin b/2)` and `v = (cos a/2, sin a/2)`, that product
//! is `Σ u_i v_j E_ij` over the orthonormal quaternions `E = [[1, e_A],
//! [e_B, e_B e_A]]`, so its alignment with a target `q` is `uᵀ K v` with
//! `K_ij = q · E_ij`. The nearest rotation maximises `|uᵀ K v|`: exactly the
//! top singular pair of the 2×2 `K` (the geodesic angle is then
//! `2·acos σ_max`). One dof is the same with the single column `(q · 1,
//! q · e_A)`. Each angle is then taken modulo 360° nearest a reference (the
//! previous frame's), so angles stay continuous.

use glam::{DQuat, DVec2, DVec3};

use crate::motion::Motion;
use crate::rotation::{
    euler_to_quat, nearest_equivalent_angle, nearest_equivalent_euler, quat_to_euler,
};
use crate::skeleton::{Dof, ROOT, Skeleton};

/// Below this size a direction is undefined: every choice is equally near
/// (a target a half-turn from every rotation about the axis, or a 2-dof
/// target with equal singular values), and the reference's angle is kept.
const UNDEFINED_DIRECTION: f64 = 1e-12;

/// The Euler triple (degrees, indexed x, y, z; axes without a dof are 0) of
/// the rotation that `dofs` can express nearest `target`, each angle the
/// equivalent (modulo 360°) nearest the same axis of `reference`.
pub fn nearest_in_dofs(target: DQuat, dofs: &[Dof], reference: DVec3) -> DVec3 {
    let mut axes: Vec<usize> = dofs.iter().map(|dof| dof.axis_index()).collect();
    axes.sort_unstable();
    axes.dedup();
    let q = target.normalize();
    let component = |axis: usize| [q.x, q.y, q.z][axis];
    let mut angles = DVec3::ZERO;
    match axes[..] {
        [] => {}
        [a] => {
            let k = DVec2::new(q.w, component(a));
            angles[a] = half_angles_to_degrees(k, reference[a]);
        }
        [a, b] => {
            let (axis_a, axis_b) = (unit(a), unit(b));
            let product = q.xyz().dot(axis_b.cross(axis_a));
            // Columns: the cos and sin of a's half angle; rows: b's.
            let column_cos = DVec2::new(q.w, component(b));
            let column_sin = DVec2::new(component(a), product);
            let v = top_right_singular_vector(column_cos, column_sin, reference[a]);
            let u = column_cos * v.x + column_sin * v.y;
            angles[a] = nearest_equivalent_angle(degrees_of_half_angles(v), reference[a]);
            angles[b] = half_angles_to_degrees(u, reference[b]);
        }
        _ => return nearest_equivalent_euler(quat_to_euler(q), reference),
    }
    angles
}

/// The unit vector of axis 0, 1 or 2.
fn unit(axis: usize) -> DVec3 {
    DVec3::AXES[axis]
}

/// The angle (degrees) whose half angle has cosine and sine along `k`,
/// nearest `reference`; the reference itself where `k` has no direction.
fn half_angles_to_degrees(k: DVec2, reference: f64) -> f64 {
    if k.length() < UNDEFINED_DIRECTION {
        return reference;
    }
    nearest_equivalent_angle(degrees_of_half_angles(k), reference)
}

/// `2·atan2(sin, cos)` in degrees, for a (cos, sin) pair of any length.
fn degrees_of_half_angles(k: DVec2) -> f64 {
    (2.0 * k.y.atan2(k.x)).to_degrees()
}

/// The unit `v` maximising `|K v|` for the 2×2 `K` with these columns: the
/// top eigenvector of `KᵀK`; where both singular values are equal (every `v`
/// is as good), the half angles of `reference_degrees`.
fn top_right_singular_vector(first: DVec2, second: DVec2, reference_degrees: f64) -> DVec2 {
    let (p, s, r) = (first.dot(first), second.dot(second), first.dot(second));
    let (gap_sin, gap_cos) = (2.0 * r, p - s);
    let phi = if gap_sin.hypot(gap_cos) < UNDEFINED_DIRECTION {
        reference_degrees.to_radians() / 2.0
    } else {
        gap_sin.atan2(gap_cos) / 2.0
    };
    DVec2::new(phi.cos(), phi.sin())
}

/// `motion` with every bone kept to its own ASF dofs: a bone with one or two
/// dofs gets the rotation they express nearest its rotation in `motion`
/// (unchanged where its missing axes are already 0), a bone without dofs
/// none; the root and three-dof bones are copied. Angles stay continuous
/// from frame to frame.
///
/// # Panics
/// If `motion` does not have the skeleton's bones.
pub fn restrict_to_asf_dofs(skeleton: &Skeleton, motion: &Motion) -> Motion {
    assert_eq!(motion.bone_count(), skeleton.bone_count());
    let mut restricted = motion.clone();
    for (bone, info) in skeleton.bones().iter().enumerate() {
        if bone == ROOT || info.dofs.len() == 3 {
            continue;
        }
        let missing: Vec<usize> = Dof::ALL
            .iter()
            .filter(|dof| !info.dofs.contains(dof))
            .map(|dof| dof.axis_index())
            .collect();
        let mut reference = motion.pose(0).rotation(bone);
        for frame in 0..motion.frame_count() {
            let rotation = motion.pose(frame).rotation(bone);
            let kept = if info.dofs.is_empty() {
                DVec3::ZERO
            } else if missing.iter().all(|&axis| rotation[axis] == 0.0) {
                rotation
            } else {
                nearest_in_dofs(euler_to_quat(rotation), &info.dofs, reference)
            };
            restricted.set_rotation(frame, bone, kept);
            reference = kept;
        }
    }
    restricted
}
