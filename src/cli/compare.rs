//! `mocap-interp compare`: measures any AMC file (another interpolator's
//! output) against the input with the report's error figures, over all
//! frames or over the frames a schedule interpolates.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use mocap_interp::Keyframes;
use mocap_interp::analysis::{ErrorFigures, Measurement, Spread, measure};
use mocap_interp::candidate::{Candidate, FileCandidate};
use mocap_interp::formats::{file_label, read_motion_for};
use mocap_interp::schedule::Schedule;
use mocap_interp::skeleton::LengthUnit;

use super::{read_input, say};

/// The exit status when the joint-position RMS is above `--max-rms-cm`.
pub const ABOVE_BOUND_STATUS: u8 = 3;

/// A candidate measured, and found above the grader's bound.
#[derive(Debug, thiserror::Error)]
#[error("{file}: the joint-position RMS, {rms:.3} cm, is above --max-rms-cm {bound}")]
pub struct AboveBound {
    file: String,
    rms: f64,
    bound: f64,
}

#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    mocap-interp compare 131-dance.asf 131_04-dance.amc mine.amc -n 20\n  \
    mocap-interp compare 131-dance.asf 131_04-dance.amc mine.amc -n 20 --json --max-rms-cm 2\n  \
    mocap-interp compare walk.bvh walk-mine.bvh -n 10\n\n\
    A BVH input's candidate is a BVH file on the same joints and channel layout; every joint\n  \
    and End Site is measured, in centimetres (--unit says the file's unit).\n\n\
    Exit status: 0 when measured (and within --max-rms-cm), 1 on an error\n  \
    (unreadable file, frame-count or skeleton mismatch), 3 when the joint-position\n  \
    RMS is above --max-rms-cm (after printing the figures).")]
pub struct Args {
    /// The input (a .bvh file, or an .asf skeleton and its .amc motion): what
    /// the candidate is measured against; then the candidate motion, one
    /// frame per input frame (a .bvh for a BVH input; an .amc, 3-dof
    /// `:FORCE-ALL-JOINTS-BE-3DOF` or the ASF's own dofs, for ASF/AMC).
    #[arg(value_name = "FILES", num_args = 2..=3, required = true)]
    pub files: Vec<PathBuf>,
    /// The length unit of BVH files (m, cm, mm or in); figures are in cm.
    #[arg(long, value_enum, default_value_t = LengthUnit::Cm)]
    pub unit: LengthUnit,
    /// Measure over the frames that N interpolates (keyframes 0, N+1,
    /// 2(N+1), …; the frames the report measures for that N) instead of all.
    #[arg(long = "dropped", short = 'n', value_name = "N")]
    pub dropped: Option<usize>,
    /// Measure over the frames between these 0-based keyframes
    /// (comma-separated, increasing) instead of all.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "FRAMES",
        conflicts_with = "dropped"
    )]
    pub keyframes: Vec<usize>,
    /// What to call the candidate (default: its file name without extension).
    #[arg(long)]
    pub label: Option<String>,
    /// Print the figures as one JSON object (a `summary.json` `errors[]`
    /// entry for a motion file: `scheme` null, `label`, `file`, `schedule`).
    #[arg(long)]
    pub json: bool,
    /// Exit with status 3 when the joint-position RMS is above CM centimetres.
    #[arg(long, value_name = "CM", value_parser = parse_bound)]
    pub max_rms_cm: Option<f64>,
}

/// A bound in centimetres: a finite number ≥ 0.
fn parse_bound(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() && value >= 0.0 => Ok(value),
        _ => Err(format!(
            "expected a distance in centimetres ≥ 0, found '{text}'"
        )),
    }
}

/// Which frames are measured.
enum Frames {
    All,
    Uniform(usize),
    Explicit(Vec<usize>),
}

impl Frames {
    fn of(args: &Args) -> Frames {
        match (args.dropped, args.keyframes.is_empty()) {
            (Some(dropped), _) => Frames::Uniform(dropped),
            (None, false) => Frames::Explicit(args.keyframes.clone()),
            (None, true) => Frames::All,
        }
    }

    /// The schedule whose interpolated frames are measured, if any.
    fn keys(&self, frame_count: usize) -> Result<Option<Keyframes>> {
        Ok(match self {
            Frames::All => None,
            Frames::Uniform(dropped) => Some(Keyframes::uniform(frame_count, *dropped)?),
            Frames::Explicit(frames) => {
                Some(Keyframes::explicit(frame_count, frames.clone()).context("--keyframes")?)
            }
        })
    }

    /// How the measured frames are chosen, in words.
    fn describe(&self) -> String {
        match self {
            Frames::All => "all frames".to_string(),
            Frames::Uniform(dropped) => format!(
                "the frames {} interpolates",
                Schedule::Uniform(*dropped).label()
            ),
            Frames::Explicit(frames) => {
                format!("the frames between the {} keyframes given", frames.len())
            }
        }
    }

    fn dropped(&self) -> Option<usize> {
        match self {
            Frames::Uniform(dropped) => Some(*dropped),
            _ => None,
        }
    }
}

/// The two motions compared and their files.
struct Compared {
    skeleton: mocap_interp::Skeleton,
    input: mocap_interp::Motion,
    candidate: mocap_interp::Motion,
    input_file: PathBuf,
    candidate_file: PathBuf,
}

fn read_both(args: &Args) -> Result<Compared> {
    let (candidate_file, inputs) = args.files.split_last().expect("clap asks for 2 or 3 files");
    let (input, used) = read_input(inputs, args.unit)?;
    if used != inputs.len() {
        anyhow::bail!(
            "a BVH input is one file: expected `compare IN.bvh CANDIDATE.bvh`, found {} files before the candidate",
            inputs.len()
        );
    }
    let candidate = read_motion_for(candidate_file, &input.skeleton, args.unit)?;
    let input_file = input.motion_file().to_path_buf();
    Ok(Compared {
        skeleton: input.skeleton,
        input: input.motion,
        candidate,
        input_file,
        candidate_file: candidate_file.clone(),
    })
}

pub fn run(args: Args) -> Result<()> {
    let Compared {
        skeleton,
        input,
        candidate,
        input_file,
        candidate_file,
    } = read_both(&args)?;
    let frames = Frames::of(&args);
    let keys = frames.keys(input.frame_count())?;
    let measured = match &keys {
        Some(keys) => measure(
            &skeleton,
            &input,
            &candidate,
            keys.interpolated_frames().map(|point| point.frame),
        ),
        None => measure(&skeleton, &input, &candidate, 0..input.frame_count()),
    };
    let measured = measured.with_context(|| {
        format!(
            "comparing {} with {}",
            candidate_file.display(),
            input_file.display()
        )
    })?;
    if measured.frames == 0 {
        bail!(nothing_measured(
            &frames,
            input.frame_count(),
            keys.as_ref()
        ));
    }
    let label = args
        .label
        .clone()
        .or_else(|| file_label(&candidate_file))
        .unwrap_or_default();
    let figures = ErrorFigures {
        motion: file_label(&input_file).unwrap_or_default(),
        scheme: Candidate::File(FileCandidate {
            label,
            file: candidate_file.display().to_string(),
            slot: 0,
        }),
        schedule: frames.dropped().map(Schedule::Uniform),
        keyframes: keys
            .as_ref()
            .map(|keys| keys.frames().to_vec())
            .unwrap_or_default(),
        measured,
    };
    if args.json {
        say!("{}", serde_json::to_string(&figures)?);
    } else {
        let files = (&input_file, &candidate_file);
        print_figures(files, &frames, input.frame_count(), &figures.measured);
    }
    let Some(bound) = args.max_rms_cm else {
        return Ok(());
    };
    let rms = figures.measured.joint_position_cm.rms;
    if rms > bound {
        return Err(AboveBound {
            file: candidate_file.display().to_string(),
            rms,
            bound,
        }
        .into());
    }
    if !args.json {
        say!("joint-position RMS {rms:.3} cm is within --max-rms-cm {bound}");
    }
    Ok(())
}

/// Why no frame was measured: which frames the schedule leaves, and why
/// none of them is interpolated.
fn nothing_measured(frames: &Frames, frame_count: usize, keys: Option<&Keyframes>) -> String {
    let keys = keys.map(Keyframes::frames).unwrap_or_default();
    let listed = match keys {
        [first, second, third, .., last] if keys.len() > 4 => {
            format!("{first}, {second}, {third}, …, {last}")
        }
        _ => keys
            .iter()
            .map(|frame| frame.to_string())
            .collect::<Vec<_>>()
            .join(", "),
    };
    let range = |from: usize, to: usize| match from == to {
        true => format!("frame {from}"),
        false => format!("frames {from}–{to}"),
    };
    let mut left = vec![format!("keyframe(s) {listed} are kept as they are")];
    if let (Some(&first), Some(&last)) = (keys.first(), keys.last()) {
        if first > 0 {
            left.push(format!(
                "{} come before the first keyframe",
                range(0, first - 1)
            ));
        }
        if last + 1 < frame_count {
            left.push(format!(
                "{} come after the last keyframe",
                range(last + 1, frame_count - 1)
            ));
        }
    }
    format!(
        "no frame to measure: {} on the {frame_count}-frame motion are none ({}; frames outside \
         the keyframes are copied, not interpolated); a grade over no frame would pass anything, \
         so choose a smaller N or other keyframes",
        frames.describe(),
        left.join("; ")
    )
}

fn print_figures(
    (input_file, candidate_file): (&PathBuf, &PathBuf),
    frames: &Frames,
    frame_count: usize,
    measured: &Measurement,
) {
    say!(
        "{} against {}: {} of {} frames ({})",
        candidate_file.display(),
        input_file.display(),
        measured.frames,
        frame_count,
        frames.describe()
    );
    let spread = |spread: &Spread, unit: &str| {
        let at = match &spread.max_bone {
            Some(bone) => format!("frame {}, {bone}", spread.max_frame),
            None => format!("frame {}", spread.max_frame),
        };
        format!(
            "{:.3}{unit} RMS, {:.2}{unit} at most ({at})",
            spread.rms, spread.max
        )
    };
    say!(
        "joint angle     {}",
        spread(&measured.joint_angle_degrees, "°")
    );
    say!(
        "joint position  {}",
        spread(&measured.joint_position_cm, " cm")
    );
    say!(
        "root position   {}",
        spread(&measured.root_position_cm, " cm")
    );
    say!("worst frame     {}", measured.worst_frame);
    say!("joint angle per bone, worst RMS first:");
    let width = measured
        .bones
        .iter()
        .map(|bone| bone.bone.chars().count())
        .max()
        .unwrap_or(0);
    for bone in &measured.bones {
        say!(
            "  {:<width$}  {:8.3}° RMS  {:8.2}° at most (frame {})",
            bone.bone,
            bone.rms_degrees,
            bone.max_degrees,
            bone.max_frame
        );
    }
}
