//! `mocap-interp convert`: a motion written in another format (BVH for
//! Blender and other tools, glTF for engines and the web, AMC), chosen by
//! the output's name.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use mocap_interp::formats::{DofLayout, MotionFormat};
use mocap_interp::skeleton::LengthUnit;

use super::interpolate::ensure_not_an_input;
use super::{millis, read_input, say};

#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    mocap-interp convert data/131-dance.asf.gz data/131_04-dance.amc.gz 131_04-dance.bvh\n  \
    mocap-interp convert 131-dance.asf 131_04-dance-bs-N20.amc dance-bs-N20.bvh.gz\n  \
    mocap-interp convert walk.bvh walk.glb\n\n\
    The input is a BVH file, or an ASF skeleton and its AMC motion (gzip found by its bytes).\n  \
    BVH out (a name ending in .bvh or .bvh.gz): from ASF/AMC one joint per ASF bone, named\n  \
    after it, at the bone's start; centimetres, Y up, Zrotation Yrotation Xrotation, 120 fps\n  \
    (Frame Time 0.00833333); from BVH the input's own joints, OFFSETs and channel layout.\n  \
    glTF out (.glb or .gltf): a node per joint, metres, Y up, one animation sampled at every\n  \
    frame. Any other name writes AMC in the course's 3-dof layout (ASF/AMC input only).\n  \
    A name ending in .gz is gzip-compressed. In Blender: File > Import > Motion Capture (.bvh),\n  \
    scale 0.01.")]
pub struct Args {
    /// The input (a .bvh file, or an .asf skeleton and its .amc motion),
    /// then the output file: .bvh/.bvh.gz, .glb/.gltf, or any other name for AMC.
    #[arg(value_name = "FILES", num_args = 2..=3, required = true)]
    pub files: Vec<PathBuf>,
    /// The length unit of a BVH input (m, cm, mm or in).
    #[arg(long, value_enum, default_value_t = LengthUnit::Cm)]
    pub unit: LengthUnit,
}

pub fn run(args: Args) -> Result<()> {
    let (output, inputs) = args.files.split_last().expect("clap asks for 2 or 3 files");
    let started = Instant::now();
    let (input, used) = read_input(inputs, args.unit)?;
    if used != inputs.len() {
        anyhow::bail!(
            "a BVH input is one file: expected `convert IN.bvh OUT`, found {} files before the output",
            inputs.len()
        );
    }
    let paths: Vec<&std::path::Path> = input.files.iter().map(PathBuf::as_path).collect();
    ensure_not_an_input(output, &paths)?;
    say!(
        "read {} in {:.1} ms",
        input.describe(),
        millis(started.elapsed())
    );
    let write_started = Instant::now();
    let format = MotionFormat::of_path(output, DofLayout::ThreeDof);
    format.write(output, &input.skeleton, &input.motion, None)?;
    let described = match (format, input.skeleton.is_bvh()) {
        (MotionFormat::Bvh, false) => "BVH: centimetres, Y up, 120 fps",
        (MotionFormat::Bvh, true) => "BVH: the input's joints and channel layout",
        (MotionFormat::Gltf(_), _) => "glTF: metres, Y up, every frame",
        (MotionFormat::Amc(_), _) => "AMC",
    };
    say!(
        "wrote {} ({described}) in {:.1} ms (total {:.1} ms)",
        output.display(),
        millis(write_started.elapsed()),
        millis(started.elapsed())
    );
    Ok(())
}
