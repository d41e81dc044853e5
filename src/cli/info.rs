//! `mocap-interp info`: what a skeleton (and optionally a motion) holds.

use std::path::PathBuf;

use anyhow::Result;
use mocap_interp::FRAMES_PER_SECOND;
use mocap_interp::formats::{
    SkeletonFile, format_number, read_amc, read_skeleton_file, rest_height_cm, unit_advice,
};
use mocap_interp::skeleton::LengthUnit;
use mocap_interp::{Motion, Skeleton};

use super::say;

#[derive(clap::Args)]
pub struct Args {
    /// Skeleton file (.asf), or a .bvh file (skeleton and motion).
    pub skeleton: PathBuf,
    /// Motion file (.amc) to check against an ASF skeleton.
    pub motion: Option<PathBuf>,
    /// The length unit of a BVH file (m, cm, mm or in).
    #[arg(long, value_enum, default_value_t = LengthUnit::Cm)]
    pub unit: LengthUnit,
}

pub fn run(args: Args) -> Result<()> {
    let skeleton = match read_skeleton_file(&args.skeleton, args.unit)? {
        SkeletonFile::Bvh(skeleton, motion) => {
            if args.motion.is_some() {
                anyhow::bail!("a BVH file holds its own motion: give it alone");
            }
            return bvh_info(&args, &skeleton, &motion);
        }
        SkeletonFile::Asf(skeleton) => skeleton,
    };
    let moving = skeleton
        .bones()
        .iter()
        .filter(|bone| bone.has_dofs())
        .count();
    say!(
        "skeleton {}{}: {} bones ({} with dofs), {} values per frame; length unit {} (1 unit = {:.4} cm)",
        args.skeleton.display(),
        skeleton
            .name
            .as_deref()
            .map(|name| format!(" ({name})"))
            .unwrap_or_default(),
        skeleton.bone_count(),
        moving,
        skeleton.dof_count(),
        skeleton.units.length,
        skeleton.units.centimetres_per_unit()
    );
    say!(
        "  {:<12} {:<12} {:<17} {:>9}  axis",
        "bone",
        "parent",
        "dofs",
        "length"
    );
    for bone in skeleton.bones() {
        let parent = bone
            .parent
            .map(|parent| skeleton.bone(parent).name.as_str())
            .unwrap_or("-");
        let dofs = if bone.parent.is_none() {
            "tx ty tz rx ry rz".to_string()
        } else if bone.dofs.is_empty() {
            "-".to_string()
        } else {
            bone.dof_names()
        };
        say!(
            "  {:<12} {:<12} {:<17} {:>9.5}  {} {} {} {}",
            bone.name,
            parent,
            dofs,
            bone.length,
            format_number(bone.axis.x),
            format_number(bone.axis.y),
            format_number(bone.axis.z),
            bone.axis_order
        );
    }
    if let Some(path) = &args.motion {
        let motion = read_amc(path, &skeleton)?;
        say!(
            "motion {}: {} frames, {:.3} s at {} fps",
            path.display(),
            motion.frame_count(),
            motion.duration_seconds(FRAMES_PER_SECOND),
            FRAMES_PER_SECOND
        );
    }
    Ok(())
}

/// What a BVH file holds: its joints (parent, OFFSET, channels, rotation
/// order), End Sites, frames and rest height.
fn bvh_info(args: &Args, skeleton: &Skeleton, motion: &Motion) -> Result<()> {
    let channels: usize = skeleton
        .bones()
        .iter()
        .map(|bone| bone.channels.len())
        .sum();
    say!(
        "BVH {}: {} joints, {} End Sites, {channels} channels per frame; lengths in {} (1 unit = {} cm); rest height {:.1} cm",
        args.skeleton.display(),
        skeleton.bone_count(),
        skeleton.end_sites.len(),
        args.unit.words(),
        args.unit.centimetres(),
        rest_height_cm(skeleton)
    );
    if let Some(advice) = unit_advice(skeleton, args.unit) {
        say!("note: {advice}");
    }
    let width = skeleton
        .bone_names()
        .map(|name| name.chars().count())
        .max()
        .unwrap_or(5)
        .max(5);
    say!(
        "  {:<width$} {:<width$} {:>32}  rotation  channels",
        "joint",
        "parent",
        "offset"
    );
    for bone in skeleton.bones() {
        let parent = bone
            .parent
            .map_or("-", |parent| skeleton.bone(parent).name.as_str());
        let offset = format!(
            "{} {} {}",
            format_number(bone.offset.x),
            format_number(bone.offset.y),
            format_number(bone.offset.z)
        );
        let names: Vec<&str> = bone.channels.iter().map(|channel| channel.name()).collect();
        let order = match bone.dofs.is_empty() {
            true => "-".to_string(),
            false => bone
                .dofs
                .iter()
                .map(|dof| dof.name()[1..].to_uppercase())
                .collect::<String>(),
        };
        say!(
            "  {:<width$} {:<width$} {offset:>32}  {order:<8}  {}",
            bone.name,
            parent,
            names.join(" ")
        );
    }
    say!(
        "motion: {} frames, Frame Time {} s ({:.3} s, {:.2} fps)",
        motion.frame_count(),
        skeleton.frame_time,
        motion.frame_count() as f64 * skeleton.frame_time,
        1.0 / skeleton.frame_time
    );
    Ok(())
}
