//! `mocap-interp convert`: a motion written in another format (BVH for
//! Blender and other tools), chosen by the output's name.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use mocap_interp::formats::{DofLayout, names_bvh, read_amc, read_asf, write_motion_file};

use super::interpolate::ensure_not_an_input;
use super::{millis, say};

#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    mocap-interp convert data/131-dance.asf.gz data/131_04-dance.amc.gz 131_04-dance.bvh\n  \
    mocap-interp convert 131-dance.asf 131_04-dance-bs-N20.amc dance-bs-N20.bvh.gz\n\n\
    BVH (a name ending in .bvh or .bvh.gz): one joint per ASF bone, named after it, at the\n  \
    bone's start; centimetres, Y up, Zrotation Yrotation Xrotation, 120 fps (Frame Time\n  \
    0.00833333). Any other name writes AMC in the course's 3-dof layout. A name ending in\n  \
    .gz is gzip-compressed. In Blender: File > Import > Motion Capture (.bvh), scale 0.01.")]
pub struct Args {
    /// Skeleton file (.asf, or .asf.gz).
    pub skeleton: PathBuf,
    /// Motion file (.amc, or .amc.gz).
    pub motion: PathBuf,
    /// Output file: .bvh or .bvh.gz for BVH, any other name for AMC.
    pub output: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    ensure_not_an_input(&args.output, &[&args.skeleton, &args.motion])?;
    let started = Instant::now();
    let skeleton = read_asf(&args.skeleton)?;
    let motion = read_amc(&args.motion, &skeleton)?;
    say!(
        "read {} ({} bones) and {} ({} frames) in {:.1} ms",
        args.skeleton.display(),
        skeleton.bone_count(),
        args.motion.display(),
        motion.frame_count(),
        millis(started.elapsed())
    );
    let write_started = Instant::now();
    write_motion_file(&args.output, &skeleton, &motion, DofLayout::ThreeDof)?;
    let format = match names_bvh(&args.output) {
        true => "BVH: centimetres, Y up, 120 fps",
        false => "AMC",
    };
    say!(
        "wrote {} ({format}) in {:.1} ms (total {:.1} ms)",
        args.output.display(),
        millis(write_started.elapsed()),
        millis(started.elapsed())
    );
    Ok(())
}
