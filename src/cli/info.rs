//! `mocap-interp info`: what a skeleton (and optionally a motion) holds.

use std::path::PathBuf;

use anyhow::Result;
use mocap_interp::FRAMES_PER_SECOND;
use mocap_interp::formats::{format_number, read_amc, read_asf};

use super::say;

#[derive(clap::Args)]
pub struct Args {
    /// Skeleton file (.asf).
    pub skeleton: PathBuf,
    /// Motion file (.amc) to check against the skeleton.
    pub motion: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<()> {
    let skeleton = read_asf(&args.skeleton)?;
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
