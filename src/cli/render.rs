//! `mocap-interp render`: one motion, or an overlay of two, rendered ad hoc
//! (what the course player shows when two motions are loaded).

use std::ops::RangeInclusive;
use std::path::PathBuf;

use anyhow::{Result, bail};
use mocap_interp::camera::CameraMode;
use mocap_interp::formats::read_motion_for;
use mocap_interp::pipeline::{VIDEO_SIZE, video_progress_bar};
use mocap_interp::render::Renderer;
use mocap_interp::skeleton::LengthUnit;
use mocap_interp::video::{Overlay, VideoRequest, check_video_outputs, make_video};

use super::{read_input, say};

#[derive(clap::Args)]
#[command(
    after_help = "Example:\n  mocap-interp render data/135-martialArts.asf data/135_06-martialArts.amc \\\n    --overlay out/martial-bs-N40.amc --out out/videos/my-overlay\n\nWrites <out>/frame-00000.png … and <out>.mp4; the first motion is red, the overlay green.\nA BVH input: mocap-interp render walk.bvh --overlay walk-slerp-N10.bvh --out out/videos/walk"
)]
pub struct Args {
    /// The motion drawn red: a .bvh file, or an .asf skeleton and its .amc motion.
    #[arg(value_name = "FILES", num_args = 1..=2, required = true)]
    pub files: Vec<PathBuf>,
    /// A second motion for the same skeleton (an .amc, or a .bvh on the same
    /// joints), drawn green over the first.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
    /// The length unit of BVH files (m, cm, mm or in).
    #[arg(long, value_enum, default_value_t = LengthUnit::Cm)]
    pub unit: LengthUnit,
    /// Output folder for the PNG sequence (the MP4 goes beside it).
    #[arg(long)]
    pub out: PathBuf,
    /// Inclusive 0-based frame range, FIRST..LAST (default: all frames).
    #[arg(long, value_parser = super::plot::parse_range)]
    pub frames: Option<RangeInclusive<usize>>,
    /// Render every K-th frame.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub stride: u64,
    /// Do not write the MP4.
    #[arg(long)]
    pub no_mp4: bool,
    /// The camera: `course` (the course player's fixed camera) or `follow`
    /// (its angles, following the root smoothly, both skeletons in view).
    #[arg(long, default_value = "course", value_parser = parse_camera)]
    pub camera: CameraMode,
}

fn parse_camera(name: &str) -> Result<CameraMode, String> {
    CameraMode::parse(name).ok_or_else(|| format!("'{name}': expected course or follow"))
}

fn label(path: &std::path::Path) -> String {
    path.file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

pub fn run(args: Args) -> Result<()> {
    for input in args.files.iter().chain(&args.overlay) {
        mocap_interp::output::register_input(input);
    }
    check_video_outputs(&args.out, !args.no_mp4)?;
    let (input, used) = read_input(&args.files, args.unit)?;
    if used != args.files.len() {
        bail!("a BVH input is one file: expected `render IN.bvh [--overlay OUT.bvh] --out DIR`");
    }
    let motion_file = input.motion_file().to_path_buf();
    let (skeleton, motion) = (input.skeleton, input.motion);
    let overlay = args
        .overlay
        .as_ref()
        .map(|path| read_motion_for(path, &skeleton, args.unit))
        .transpose()?;
    let frame_count = match &overlay {
        Some(other) => motion.frame_count().min(other.frame_count()),
        None => motion.frame_count(),
    };
    if let Some(other) = &overlay
        && other.frame_count() != motion.frame_count()
    {
        say!(
            "note: the motions have {} and {} frames; rendering the first {frame_count}",
            motion.frame_count(),
            other.frame_count()
        );
    }
    let frames = args.frames.clone().unwrap_or(0..=frame_count - 1);
    if *frames.end() >= frame_count {
        bail!(
            "frames {}..{} are outside the motion (frames 0 to {})",
            frames.start(),
            frames.end(),
            frame_count - 1
        );
    }
    let overlay_label = args.overlay.as_deref().map(label).unwrap_or_default();
    let request = VideoRequest {
        folder: args.out.clone(),
        skeleton: &skeleton,
        input: &motion,
        input_label: &label(&motion_file),
        overlay: overlay.as_ref().map(|other| Overlay::Motion {
            motion: other,
            label: &overlay_label,
        }),
        frames: frames.step_by(args.stride as usize).collect(),
        motion_fps: 1.0 / skeleton.frame_time,
        write_mp4: !args.no_mp4,
        camera: args.camera,
        crop: None,
    };
    let mut renderer = Renderer::new(VIDEO_SIZE.0, VIDEO_SIZE.1)?;
    let bar = video_progress_bar(&label(&args.out), request.frames.len());
    let output = make_video(&mut renderer, &request, &bar)?;
    bar.finish();
    say!(
        "wrote {} frames to {}/{} on {} at {:.0} frames/s",
        output.frames,
        output.folder.display(),
        output
            .mp4
            .as_ref()
            .map(|path| format!(" and {}", path.display()))
            .unwrap_or_default(),
        renderer.adapter(),
        output.frames_per_second()
    );
    Ok(())
}
