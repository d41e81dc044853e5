//! BVH export (docs/MOCAP.md "BVH export"): a skeleton and a motion as the
//! Biovision hierarchy that Blender, MotionBuilder and game engines import.
//!
//! - **Joints.** One joint per ASF bone, named after it, placed at the bone's
//!   start (its parent's end): `ROOT root`, then every other bone as a
//!   `JOINT` in hierarchy order. A joint's `OFFSET` is its parent bone's
//!   vector (direction × length) in the rest pose, so the root's children sit
//!   at offset 0 (the root has no length); a leaf bone ends in an `End Site`
//!   at its own vector. A bone's end is therefore its child's joint, or its
//!   End Site.
//! - **Channels.** The root has `Xposition Yposition Zposition` (the AMC root
//!   translation) then the three rotations; every joint has the three
//!   rotation channels `Zrotation Yrotation Xrotation` (R = Rz·Ry·Rx, the
//!   common BVH order), bones without dofs included (their angles are 0).
//!   Joint b's rotation is `R_b = C_b · M_b · C_b⁻¹`: the AMC rotation M_b
//!   turned from the bone's ASF axis frame C_b into the rest frame, so that
//!   BVH's `world_b = world_parent · R_b` is the project's forward kinematics
//!   `G_b = G_p · C_b · M_b · C_b⁻¹` ([`crate::kinematics`]).
//! - **Continuity.** Each frame's Euler triple is the equivalent triple
//!   nearest the previous frame's ([`nearest_equivalent_euler`]), so an
//!   importer that interpolates channels does not spin a joint the long way
//!   round where an angle crosses ±180°. (At gimbal lock, Y = ±90° exactly,
//!   the triple is the one the conversion picks.)
//! - **Units and axes.** Centimetres: every length and translation times the
//!   skeleton's [`crate::skeleton::Units::centimetres_per_unit`] (2.54/0.45
//!   in the CMU files). The CMU skeletons are Y up and right-handed (the
//!   course player's ground is y = 0; the root's ty is the hip height), and
//!   BVH is Y up and right-handed too, so the axes carry over unchanged: BVH
//!   X, Y, Z are ASF X, Y, Z. Frame Time is 1/120 s (the CMU capture rate).
//! - **Numbers** are written with eight decimals (10⁻⁸ cm, 10⁻⁸°, so that
//!   reading the file back moves no joint by 10⁻⁶ cm): each frame
//!   is absolute, so nothing accumulates from frame to frame.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use flate2::Compression;
use flate2::write::GzEncoder;
use glam::{DMat3, DVec3};
use rayon::prelude::*;

use super::FormatError;
use crate::motion::{Motion, Pose};
use crate::output::write_atomically;
use crate::rotation::{Axis, euler_to_matrix, matrix_to_euler, nearest_equivalent_euler};
use crate::skeleton::{Channel, ROOT, Skeleton};

/// Every joint's rotation channels, in the order the file declares them and
/// the values follow; the triple is decomposed for `R = Rz · Ry · Rx`, the
/// AMC convention [`matrix_to_euler`] solves.
pub const ROTATION_CHANNELS: [Axis; 3] = [Axis::Z, Axis::Y, Axis::X];

/// Decimals of every number in the file.
const DECIMALS: usize = 8;

/// Frames formatted together on one thread.
const FRAMES_PER_BLOCK: usize = 256;

/// Whether a file name asks for BVH: it ends in `.bvh` or `.bvh.gz` (any case).
pub fn names_bvh(path: &Path) -> bool {
    let Some(name) = path.file_name() else {
        return false;
    };
    let name = name.to_string_lossy().to_ascii_lowercase();
    name.ends_with(".bvh") || name.ends_with(".bvh.gz")
}

/// Writes `motion` on `skeleton` as BVH to `path`, atomically (a temporary
/// file renamed into place; never over an input), gzip-compressed when the
/// name ends in `.gz`.
///
/// # Panics
/// If the motion was not read on this skeleton (a different bone count).
pub fn write_bvh(path: &Path, skeleton: &Skeleton, motion: &Motion) -> Result<(), FormatError> {
    let text = bvh_text(skeleton, motion);
    write_atomically(path, |out| {
        if super::names_gzip(path) {
            let mut compressed = GzEncoder::new(out, Compression::default());
            compressed.write_all(text.as_bytes())?;
            compressed.finish()?;
            Ok(())
        } else {
            out.write_all(text.as_bytes())
        }
    })
    .map_err(FormatError::from)
}

/// The BVH text of `motion` on `skeleton` (see the module docs).
///
/// # Panics
/// If the motion was not read on this skeleton (a different bone count).
pub fn bvh_text(skeleton: &Skeleton, motion: &Motion) -> String {
    assert_eq!(
        motion.bone_count(),
        skeleton.bone_count(),
        "motion and skeleton must have the same bones"
    );
    if skeleton.is_bvh() {
        return same_layout_text(skeleton, motion);
    }
    let scale = skeleton.units.centimetres_per_unit();
    let mut text = String::from("HIERARCHY\n");
    let mut joint_order = Vec::with_capacity(skeleton.bone_count());
    write_joint(&mut text, skeleton, ROOT, 0, scale, &mut joint_order);
    let frame_time = 1.0 / crate::FRAMES_PER_SECOND;
    writeln!(
        text,
        "MOTION\nFrames: {}\nFrame Time: {frame_time:.8}",
        motion.frame_count()
    )
    .expect("writing to a String cannot fail");
    let values = channel_values(skeleton, motion, &joint_order);
    let per_frame = 3 + 3 * joint_order.len();
    text.push_str(&frame_lines(
        motion.frame_count(),
        DECIMALS,
        |frame, out| {
            out.extend_from_slice(&values[frame * per_frame..(frame + 1) * per_frame]);
        },
    ));
    text
}

/// The MOTION section's frame lines, made in parallel blocks of
/// [`FRAMES_PER_BLOCK`] frames: frame `f`'s values are what `values` puts
/// in its buffer, each written with `decimals` decimals.
fn frame_lines(
    frame_count: usize,
    decimals: usize,
    values: impl Fn(usize, &mut Vec<f64>) + Sync,
) -> String {
    let frames: Vec<usize> = (0..frame_count).collect();
    let blocks: Vec<String> = frames
        .par_chunks(FRAMES_PER_BLOCK)
        .map(|block| {
            let mut lines = String::new();
            let mut frame_values = Vec::new();
            for &frame in block {
                frame_values.clear();
                values(frame, &mut frame_values);
                for (index, &value) in frame_values.iter().enumerate() {
                    if index > 0 {
                        lines.push(' ');
                    }
                    push_decimals(&mut lines, value, decimals);
                }
                lines.push('\n');
            }
            lines
        })
        .collect();
    blocks.concat()
}

/// Writes the joint for `bone` and, inside it, its children (or its End
/// Site), recording the order in which the joints appear.
fn write_joint(
    text: &mut String,
    skeleton: &Skeleton,
    bone: usize,
    depth: usize,
    scale: f64,
    joint_order: &mut Vec<usize>,
) {
    joint_order.push(bone);
    let indent = "\t".repeat(depth);
    let this = skeleton.bone(bone);
    let keyword = if bone == ROOT { "ROOT" } else { "JOINT" };
    let offset = this
        .parent
        .map_or(DVec3::ZERO, |parent| rest_vector(skeleton, parent) * scale);
    let rotations = ROTATION_CHANNELS.map(|axis| format!("{}rotation", axis.name().to_uppercase()));
    let channels = match bone {
        ROOT => format!("6 Xposition Yposition Zposition {}", rotations.join(" ")),
        _ => format!("3 {}", rotations.join(" ")),
    };
    let lines = format!(
        "{indent}{keyword} {}\n{indent}{{\n{indent}\tOFFSET {}\n{indent}\tCHANNELS {channels}\n",
        this.name,
        vector_text(offset)
    );
    text.push_str(&lines);
    for &child in &this.children {
        write_joint(text, skeleton, child, depth + 1, scale, joint_order);
    }
    if this.children.is_empty() {
        let end = vector_text(rest_vector(skeleton, bone) * scale);
        let site =
            format!("{indent}\tEnd Site\n{indent}\t{{\n{indent}\t\tOFFSET {end}\n{indent}\t}}\n");
        text.push_str(&site);
    }
    text.push_str(&format!("{indent}}}\n"));
}

/// A bone's vector (direction × length) in the rest pose, ASF units.
fn rest_vector(skeleton: &Skeleton, bone: usize) -> DVec3 {
    let bone = skeleton.bone(bone);
    bone.direction * bone.length
}

fn vector_text(vector: DVec3) -> String {
    let mut text = String::new();
    for (index, value) in vector.to_array().into_iter().enumerate() {
        if index > 0 {
            text.push(' ');
        }
        push_fixed(&mut text, value);
    }
    text
}

/// Every frame's channel values, frame after frame, in the file's order:
/// the root position (cm), then each joint's rotation channels (degrees) in
/// `joint_order`, each triple the one nearest the previous frame's.
fn channel_values(skeleton: &Skeleton, motion: &Motion, joint_order: &[usize]) -> Vec<f64> {
    let scale = skeleton.units.centimetres_per_unit();
    let frames = JointFrames::new(skeleton, joint_order);
    let per_frame = 3 + 3 * joint_order.len();
    let mut values = vec![0.0; motion.frame_count() * per_frame];
    // The principal triples, frame by frame in parallel (the trigonometry
    // is the cost) ...
    values
        .par_chunks_mut(per_frame)
        .enumerate()
        .for_each(|(frame, row)| {
            let pose = motion.pose(frame);
            row[..3].copy_from_slice(&(pose.root_translation() * scale).to_array());
            for (slot, euler) in frames.rotations(pose).enumerate() {
                set_triple(&mut row[3 + 3 * slot..6 + 3 * slot], euler);
            }
        });
    // ... then each made the nearest to the one before it, in frame order.
    for frame in 1..motion.frame_count() {
        let (before, row) =
            values[(frame - 1) * per_frame..(frame + 1) * per_frame].split_at_mut(per_frame);
        for slot in 0..joint_order.len() {
            let channels = 3 + 3 * slot..6 + 3 * slot;
            let reference = triple(&before[channels.clone()]);
            let nearest = nearest_equivalent_euler(triple(&row[channels.clone()]), reference);
            set_triple(&mut row[channels], nearest);
        }
    }
    values
}

/// The `(x, y, z)` angles of three rotation channels in [`ROTATION_CHANNELS`] order.
fn triple(channels: &[f64]) -> DVec3 {
    let mut euler = DVec3::ZERO;
    for (axis, &value) in ROTATION_CHANNELS.iter().zip(channels) {
        euler[axis.index()] = value;
    }
    euler
}

/// Writes `(x, y, z)` angles into three channels in [`ROTATION_CHANNELS`] order.
fn set_triple(channels: &mut [f64], euler: DVec3) {
    for (axis, value) in ROTATION_CHANNELS.iter().zip(channels) {
        *value = euler[axis.index()];
    }
}

/// Each joint's axis frame `C_b` and its inverse, in the file's joint order.
struct JointFrames {
    joints: Vec<(usize, DMat3, DMat3)>,
}

impl JointFrames {
    fn new(skeleton: &Skeleton, joint_order: &[usize]) -> JointFrames {
        let joints = joint_order
            .iter()
            .map(|&bone| {
                let axis = skeleton.bone(bone).axis_matrix();
                (bone, axis, axis.transpose())
            })
            .collect();
        JointFrames { joints }
    }

    /// Each joint's `R_b = C_b · M_b · C_b⁻¹` for `pose`, as the principal
    /// Euler triple `(x, y, z)` of `R = Rz · Ry · Rx`.
    fn rotations<'a>(&'a self, pose: Pose<'a>) -> impl Iterator<Item = DVec3> + 'a {
        self.joints.iter().map(move |&(bone, axis, axis_inverse)| {
            matrix_to_euler(axis * euler_to_matrix(pose.rotation(bone)) * axis_inverse)
        })
    }
}

/// Appends `value` with [`DECIMALS`] decimals; a value that rounds to zero is
/// written `0.00000000`, never `-0.00000000`.
fn push_fixed(text: &mut String, value: f64) {
    push_decimals(text, value, DECIMALS);
}

/// Appends `value` with `decimals` decimals, never as a negative zero.
fn push_decimals(text: &mut String, value: f64, decimals: usize) {
    let half_unit = 0.5 * 10f64.powi(-(decimals as i32));
    let value = if value.abs() <= half_unit { 0.0 } else { value };
    write!(text, "{value:.decimals$}").expect("writing to a String cannot fail");
}

/// A BVH skeleton's motion as BVH with the input's joints, OFFSETs, channel
/// layout, unit, Frame Time and decimals: each joint's channels in its own
/// order, so the output diffs cleanly against the file it was read from.
fn same_layout_text(skeleton: &Skeleton, motion: &Motion) -> String {
    let mut text = String::from("HIERARCHY\n");
    write_bvh_joint(&mut text, skeleton, ROOT, 0);
    writeln!(
        text,
        "MOTION\nFrames: {}\nFrame Time: {}",
        motion.frame_count(),
        skeleton.frame_time
    )
    .expect("writing to a String cannot fail");
    let sources = channel_sources(skeleton, motion);
    text.push_str(&frame_lines(
        motion.frame_count(),
        skeleton.decimals,
        |frame, out| {
            let values = motion.pose(frame).channels();
            out.extend(sources.iter().map(|&source| values[source]));
        },
    ));
    text
}

/// For each channel of the file, in file order, its index in a motion frame.
fn channel_sources(skeleton: &Skeleton, motion: &Motion) -> Vec<usize> {
    let mut sources = Vec::new();
    for (joint, bone) in skeleton.bones().iter().enumerate() {
        for channel in &bone.channels {
            sources.push(match channel {
                Channel::Position(axis) => {
                    let slot = skeleton
                        .translation_slot(joint)
                        .expect("joints with position channels are translated");
                    3 * slot + axis.index()
                }
                Channel::Rotation(axis) => motion.rotation_channel(joint) + axis.index(),
            });
        }
    }
    sources
}

fn write_bvh_joint(text: &mut String, skeleton: &Skeleton, joint: usize, depth: usize) {
    let indent = "\t".repeat(depth);
    let bone = skeleton.bone(joint);
    let keyword = if joint == ROOT { "ROOT" } else { "JOINT" };
    let offset = bvh_vector_text(bone.offset, skeleton.decimals);
    let names: Vec<&str> = bone.channels.iter().map(|channel| channel.name()).collect();
    let mut channels = bone.channels.len().to_string();
    for name in names {
        channels.push(' ');
        channels.push_str(name);
    }
    writeln!(
        text,
        "{indent}{keyword} {}\n{indent}{{\n{indent}\tOFFSET {offset}\n{indent}\tCHANNELS {channels}",
        bone.name
    )
    .expect("writing to a String cannot fail");
    for &child in &bone.children {
        write_bvh_joint(text, skeleton, child, depth + 1);
    }
    for site in skeleton.end_sites.iter().filter(|site| site.joint == joint) {
        let end = bvh_vector_text(site.offset, skeleton.decimals);
        writeln!(
            text,
            "{indent}\tEnd Site\n{indent}\t{{\n{indent}\t\tOFFSET {end}\n{indent}\t}}"
        )
        .expect("writing to a String cannot fail");
    }
    writeln!(text, "{indent}}}").expect("writing to a String cannot fail");
}

fn bvh_vector_text(vector: DVec3, decimals: usize) -> String {
    let mut text = String::new();
    for (index, value) in vector.to_array().into_iter().enumerate() {
        if index > 0 {
            text.push(' ');
        }
        push_decimals(&mut text, value, decimals);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bvh_names_end_in_bvh_or_bvh_gz() {
        for name in ["out.bvh", "a/b/OUT.BVH", "x.bvh.gz", "x.BVH.GZ"] {
            assert!(names_bvh(Path::new(name)), "{name}");
        }
        for name in [
            "out.amc",
            "out.amc.gz",
            "bvh",
            "out.bvh.txt",
            "out.gz",
            "out",
        ] {
            assert!(!names_bvh(Path::new(name)), "{name}");
        }
    }

    #[test]
    fn numbers_have_eight_decimals_and_no_negative_zero() {
        let mut text = String::new();
        for value in [0.0, -0.0, -4e-9, 1.0 / 3.0, -12.5, 1234.000000004] {
            push_fixed(&mut text, value);
            text.push(' ');
        }
        assert_eq!(
            text,
            "0.00000000 0.00000000 0.00000000 0.33333333 -12.50000000 1234.00000000 "
        );
    }
}
