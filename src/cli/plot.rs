//! `mocap-interp plot`: one joint-angle graph, ad hoc, without a spec.

use std::ops::RangeInclusive;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use mocap_interp::formats::file_label;
use mocap_interp::layout::GRAPH_EXTENSIONS;
use mocap_interp::output::{check_file, check_output_name, register_input};
use mocap_interp::pipeline::write_graph;
use mocap_interp::plot::GraphLabels;
use mocap_interp::plot::series::{SchemeResult, graph_series};
use mocap_interp::rotation::Axis;
use mocap_interp::schedule::Schedule;
use mocap_interp::skeleton::{Dof, LengthUnit, ROOT};
use mocap_interp::{Keyframes, Scheme, interpolate};

use super::{read_input, say};

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  mocap-interp plot data/131-dance.asf data/131_04-dance.amc --joint lfemur --axis x \\\n    --frames 600..800 -n 20 --methods linear-euler,bezier-euler\n  mocap-interp plot walk.bvh --joint LeftUpLeg --axis x --frames 0..200 -n 10 --methods slerp\n\nA BVH joint's axis is its rotation channel about that axis (the value the file holds)."
)]
pub struct Args {
    /// The input: a .bvh file, or an .asf skeleton and its .amc motion.
    #[arg(value_name = "FILES", num_args = 1..=2, required = true)]
    pub files: Vec<PathBuf>,
    /// The length unit of a BVH input (m, cm, mm or in).
    #[arg(long, value_enum, default_value_t = LengthUnit::Cm)]
    pub unit: LengthUnit,
    /// The joint (bone) to plot.
    #[arg(long)]
    pub joint: String,
    /// The rotation axis.
    #[arg(long, value_enum)]
    pub axis: Axis,
    /// Inclusive 0-based frame range, FIRST..LAST.
    #[arg(long, value_parser = parse_range)]
    pub frames: RangeInclusive<usize>,
    /// N: frames dropped between keyframes.
    #[arg(short = 'n', long = "dropped", value_name = "N")]
    pub dropped: usize,
    /// Schemes to compare with the input (comma-separated).
    #[arg(long, value_delimiter = ',', required = true)]
    pub methods: Vec<Scheme>,
    /// Output folder.
    #[arg(long, default_value = "out/graphs")]
    pub out: PathBuf,
    /// Output file stem (default: <motion>-<joint>-<axis>-N<n>).
    #[arg(long)]
    pub name: Option<String>,
}

pub fn parse_range(text: &str) -> Result<RangeInclusive<usize>, String> {
    let (first, last) = text
        .split_once("..")
        .ok_or_else(|| format!("expected FIRST..LAST (e.g. 600..800), found '{text}'"))?;
    let number = |part: &str| {
        part.trim_start_matches('=')
            .parse::<usize>()
            .map_err(|_| format!("expected FIRST..LAST with whole numbers, found '{text}'"))
    };
    let (first, last) = (number(first)?, number(last)?);
    if first > last {
        return Err(format!("the range {first}..{last} runs backwards"));
    }
    Ok(first..=last)
}

/// Checks `--name` (the spec's rule for names) and `--methods` (no repeats).
fn check_arguments(args: &Args) -> Result<()> {
    if let Some(name) = &args.name {
        check_output_name(name, ".png").map_err(|problem| anyhow::anyhow!("--name {problem}"))?;
    }
    for (index, scheme) in args.methods.iter().enumerate() {
        if args.methods[..index].contains(scheme) {
            bail!("--methods lists '{scheme}' twice");
        }
    }
    Ok(())
}

pub fn run(args: Args) -> Result<()> {
    check_arguments(&args)?;
    for file in &args.files {
        register_input(file);
    }
    let (input, used) = read_input(&args.files, args.unit)?;
    if used != args.files.len() {
        bail!("a BVH input is one file: expected `plot IN.bvh --joint …`");
    }
    let motion_file = input.motion_file().to_path_buf();
    let (skeleton, motion) = (input.skeleton, input.motion);
    let joint = skeleton.bone_index(&args.joint).with_context(|| {
        format!(
            "unknown joint '{}' (joints: {})",
            args.joint,
            skeleton.bone_names().collect::<Vec<_>>().join(", ")
        )
    })?;
    let (axis, axis_name) = (args.axis, args.axis.name());
    let dof = Dof::of_axis(axis);
    if (joint != ROOT || skeleton.is_bvh()) && !skeleton.bone(joint).dofs.contains(&dof) {
        match skeleton.is_bvh() {
            true => bail!(
                "joint '{}' has no {}rotation channel",
                args.joint,
                axis_name.to_uppercase()
            ),
            false => bail!("joint '{}' has no {} dof", args.joint, dof.name()),
        }
    }
    if *args.frames.end() >= motion.frame_count() {
        bail!(
            "frames {}..{} are outside the motion (frames 0 to {})",
            args.frames.start(),
            args.frames.end(),
            motion.frame_count() - 1
        );
    }
    let most = motion.frame_count().saturating_sub(2);
    if args.dropped > most {
        bail!(
            "-n {} leaves only keyframe 0 in {} frames, so nothing is interpolated (N must be at most {most})",
            args.dropped,
            motion.frame_count()
        );
    }
    let keys = Keyframes::uniform(motion.frame_count(), args.dropped)?;
    let results: Vec<(Scheme, mocap_interp::Motion)> = args
        .methods
        .iter()
        .map(|&scheme| (scheme, interpolate(&motion, &keys, scheme)))
        .collect();
    let borrowed: Vec<SchemeResult<'_>> = results
        .iter()
        .map(|(scheme, result)| SchemeResult {
            scheme: (*scheme).into(),
            motion: result,
            keys: &keys,
        })
        .collect();
    let series = graph_series(&motion, joint, axis, args.frames.clone(), &borrowed);
    let stem = file_label(&motion_file).unwrap_or_else(|| "motion".to_string());
    let name = args
        .name
        .clone()
        .unwrap_or_else(|| format!("{stem}-{}-{axis_name}-N{}", args.joint, args.dropped));
    for extension in GRAPH_EXTENSIONS {
        check_file(&args.out.join(format!("{name}.{extension}")))?;
    }
    let labels = GraphLabels {
        motion: &stem,
        joint: &args.joint,
        axis: axis_name,
        schedule: &Schedule::Uniform(args.dropped),
        title: None,
    };
    let output = write_graph(&args.out, &name, series, &labels)?;
    say!(
        "wrote {}, {}, {}",
        output.png.display(),
        output.svg.display(),
        output.csv.display()
    );
    Ok(())
}
