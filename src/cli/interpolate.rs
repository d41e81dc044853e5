//! `mocap-interp interpolate`: the course driver's command, with readable
//! long forms.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use mocap_interp::adaptive::{Budget, select_keys_with_progress, stage_bar};
use mocap_interp::analysis::measure;
use mocap_interp::dofs::restrict_to_asf_dofs;
use mocap_interp::formats::{DofLayout, MotionFormat};
use mocap_interp::output::check_file;
use mocap_interp::skeleton::LengthUnit;
use mocap_interp::{Keyframes, Motion, Scheme, Skeleton, interpolate};

use super::{Input, millis, read_input, say};

#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    mocap-interp interpolate 131-dance.asf 131_04-dance.amc b e 10 131_04-dance-be-N10.amc\n  \
    mocap-interp interpolate 131-dance.asf 131_04-dance.amc --method bezier-slerp -n 20 -o out.amc\n  \
    mocap-interp interpolate 131-dance.asf 131_04-dance.amc --method slerp -n 20 -o out.bvh\n  \
    mocap-interp interpolate walk.bvh --method squad -n 10 -o walk-squad-N10.bvh\n  \
    mocap-interp interpolate walk.bvh --method slerp --keys 40 -o walk-slerp-40.glb\n\n\
    The input is a BVH file, or an ASF skeleton and its AMC motion. The output's name picks\n  \
    its format: .bvh or .bvh.gz writes BVH (from BVH: the input's joints, OFFSETs and channel\n  \
    layout; from ASF/AMC: centimetres, Y up, 120 fps, see `convert`), .glb or .gltf glTF (a\n  \
    SLERP result as its keyframes only, glTF's LINEAR rotation being slerp; other schemes at\n  \
    every frame), any other name AMC; a name ending in .gz is gzip-compressed.\n\n\
    Course flags: l|b = linear or Bezier, e|q = Euler or quaternion\n  \
    (l e = linear-euler, b e = bezier-euler, l q = slerp, b q = bezier-slerp).")]
pub struct Args {
    /// The input: a .bvh file, or a skeleton file (.asf) followed by its motion.
    pub skeleton: PathBuf,
    /// Motion file (.amc) of an ASF skeleton (none after a .bvh).
    pub motion: Option<PathBuf>,
    /// The course driver's arguments: `<l|b> <e|q> <N> <out.amc>`, or just
    /// `<out.amc>` with --method and -n.
    #[arg(value_name = "COURSE_ARGS", num_args = 0..=4, allow_negative_numbers = true)]
    pub rest: Vec<String>,
    /// The interpolation scheme.
    #[arg(long, short = 'm')]
    pub method: Option<Scheme>,
    /// N: frames dropped between keyframes (keyframes are 0, N+1, 2(N+1), …).
    #[arg(long = "dropped", short = 'n', value_name = "N")]
    pub dropped: Option<usize>,
    /// Explicit 0-based keyframes instead of N, for keyframes non-uniform in
    /// time (comma-separated, increasing; frames outside them are copied).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "FRAMES",
        conflicts_with = "dropped"
    )]
    pub keyframes: Vec<usize>,
    /// Adaptive keys: choose K keyframes (the first and last frame included)
    /// where they leave the least joint-position error for the scheme.
    #[arg(long, value_name = "K", conflicts_with_all = ["dropped", "keyframes", "max_error"])]
    pub keys: Option<usize>,
    /// Adaptive keys: the fewest keyframes that keep every joint of every
    /// frame within CM centimetres of the input.
    #[arg(long, value_name = "CM", conflicts_with_all = ["dropped", "keyframes"])]
    pub max_error: Option<f64>,
    /// Write the keyframes used as one comma-separated line (for --keyframes).
    #[arg(long, value_name = "FILE")]
    pub keyframes_out: Option<PathBuf>,
    /// Output motion file: .amc (any name but .bvh), or .bvh / .bvh.gz for BVH.
    #[arg(long, short = 'o')]
    pub output: Option<PathBuf>,
    /// Values per bone line: `3`, the course's :FORCE-ALL-JOINTS-BE-3DOF
    /// (three on every bone); or `asf`, standard AMC with each bone's own
    /// ASF dofs only, the nearest rotation they express (the joint-position
    /// cost of that against the 3-dof result is printed).
    #[arg(long, value_enum, default_value_t = DofLayout::ThreeDof)]
    pub dofs: DofLayout,
    /// The length unit of a BVH input (m, cm, mm or in); figures are in cm.
    #[arg(long, value_enum, default_value_t = LengthUnit::Cm)]
    pub unit: LengthUnit,
}

/// Which frames are keyframes.
#[derive(Debug, PartialEq)]
pub enum Schedule {
    /// Every (N+1)-th frame from 0.
    Uniform(usize),
    /// These frames.
    Explicit(Vec<usize>),
    /// Chosen from the error.
    Adaptive(Budget),
}

/// What to do, once the two argument forms are reconciled.
#[derive(Debug, PartialEq)]
pub struct Request {
    pub scheme: Scheme,
    pub schedule: Schedule,
    pub output: PathBuf,
}

pub fn request(args: &Args) -> Result<Request> {
    match args.rest.as_slice() {
        [kind, representation, dropped, output] => {
            if args.method.is_some()
                || args.dropped.is_some()
                || args.output.is_some()
                || !args.keyframes.is_empty()
                || args.keys.is_some()
                || args.max_error.is_some()
            {
                bail!(
                    "give either the course form `<l|b> <e|q> <N> <out.amc>` or --method/-n/--output, not both"
                );
            }
            let scheme = Scheme::from_course_flags(kind, representation).with_context(|| {
                format!(
                    "expected `l` or `b` (linear or Bezier) then `e` or `q` (Euler or quaternion), found `{kind} {representation}`"
                )
            })?;
            let dropped = dropped.parse::<usize>().map_err(|_| {
                anyhow::anyhow!(
                    "N must be a whole number ≥ 0 (frames dropped between keyframes), found '{dropped}'"
                )
            })?;
            Ok(Request {
                scheme,
                schedule: Schedule::Uniform(dropped),
                output: PathBuf::from(output),
            })
        }
        [] | [_] => {
            let output = match (args.rest.first(), &args.output) {
                (Some(_), Some(_)) => {
                    bail!("the output file is given twice (positional and --output)")
                }
                (Some(path), None) => PathBuf::from(path),
                (None, Some(path)) => path.clone(),
                (None, None) => bail!("no output file: give `<out.amc>` or --output"),
            };
            let scheme = args.method.with_context(|| {
                format!(
                    "no scheme: give --method ({}) or the course form `<l|b> <e|q> <N> <out.amc>`",
                    Scheme::names_in_words()
                )
            })?;
            let schedule = match (args.dropped, args.keys, args.max_error) {
                (Some(dropped), _, _) => Schedule::Uniform(dropped),
                (None, Some(keys), _) => Schedule::Adaptive(Budget::Keys(keys)),
                (None, None, Some(bound)) => Schedule::Adaptive(Budget::MaxErrorCm(bound)),
                (None, None, None) if !args.keyframes.is_empty() => {
                    Schedule::Explicit(args.keyframes.clone())
                }
                (None, None, None) => bail!(
                    "no N: give -n <N> (frames dropped between keyframes), --keyframes <FRAMES>, --keys <K> or --max-error <CM>"
                ),
            };
            Ok(Request {
                scheme,
                schedule,
                output,
            })
        }
        other => bail!(
            "expected `<l|b> <e|q> <N> <out.amc>` after the two input files, found {} argument(s): {}",
            other.len(),
            other.join(" ")
        ),
    }
}

/// Refuses an output path that is, or would replace, one of the inputs
/// (under any spelling), before anything is read or written.
pub(crate) fn ensure_not_an_input(output: &Path, inputs: &[&Path]) -> Result<()> {
    for input in inputs {
        mocap_interp::output::register_input(input);
    }
    mocap_interp::output::check_file(output)?;
    Ok(())
}

/// `result` with every bone kept to its ASF dofs, after saying how far
/// that moves the joints from `result`.
fn kept_to_asf_dofs(skeleton: &Skeleton, result: &Motion) -> Result<Motion> {
    let restricted = restrict_to_asf_dofs(skeleton, result);
    let cost = measure(skeleton, result, &restricted, 0..result.frame_count())?;
    let worst = &cost.joint_position_cm;
    say!(
        "--dofs asf: each bone kept to its ASF dofs moves the joints from the 3-dof result by {:.4} cm RMS, {:.3} cm at most (frame {}, {})",
        worst.rms,
        worst.max,
        worst.max_frame,
        worst.max_bone.as_deref().unwrap_or("")
    );
    Ok(restricted)
}

/// Refuses `--keyframes-out` where it is the output file under another (or
/// the same) spelling: one would overwrite the other. A character device or
/// FIFO (`/dev/null`) may take both.
fn ensure_distinct_outputs(output: &Path, keyframes_out: &Path) -> Result<()> {
    let (first, second) = (check_file(output)?, check_file(keyframes_out)?);
    let metadata = |path: &Path| std::fs::metadata(path).ok();
    let (a, b) = (metadata(first.resolved()), metadata(second.resolved()));
    let special = a.as_ref().is_some_and(|meta| !meta.is_file());
    let same_file = match (&a, &b) {
        (Some(a), Some(b)) => same_identity(a, b),
        _ => false,
    };
    if !special && (first.resolved() == second.resolved() || same_file) {
        bail!(
            "--keyframes-out {} is the output file {}; give each its own name",
            keyframes_out.display(),
            output.display()
        );
    }
    Ok(())
}

#[cfg(unix)]
fn same_identity(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    (a.dev(), a.ino()) == (b.dev(), b.ino())
}

#[cfg(not(unix))]
fn same_identity(_: &std::fs::Metadata, _: &std::fs::Metadata) -> bool {
    false
}

/// Writes the keyframes as one comma-separated line, as `--keyframes` takes them.
fn write_keyframes(path: &Path, keys: &Keyframes) -> Result<()> {
    let line: Vec<String> = keys
        .frames()
        .iter()
        .map(|frame| frame.to_string())
        .collect();
    // The error names the path.
    mocap_interp::output::write_bytes_atomically(path, format!("{}\n", line.join(",")).as_bytes())?;
    say!("wrote the {} keyframes to {}", keys.len(), path.display());
    Ok(())
}

/// The keyframes the request's schedule gives, and how the output lines
/// name the schedule ("N = 20", "adaptive keys within 2 cm").
fn choose_keys(
    skeleton: &Skeleton,
    motion: &Motion,
    request: &Request,
) -> Result<(Keyframes, String)> {
    Ok(match &request.schedule {
        Schedule::Uniform(dropped) => (
            Keyframes::uniform(motion.frame_count(), *dropped)?,
            format!("N = {dropped}"),
        ),
        Schedule::Explicit(frames) => (
            Keyframes::explicit(motion.frame_count(), frames.clone()).context("--keyframes")?,
            "explicit keyframes".to_string(),
        ),
        Schedule::Adaptive(budget) => {
            let selection_started = Instant::now();
            let progress = stage_bar("adaptive keys", 0);
            let selection =
                select_keys_with_progress(skeleton, motion, request.scheme, *budget, &progress);
            progress.finish_and_clear();
            let selection = selection?;
            say!(
                "chose {} keyframes ({:.1}% of the frames) in {:.0} ms: joint-position error {:.3} cm RMS, {:.2} cm at worst; {}",
                selection.keys.len(),
                100.0 * selection.keys.len() as f64 / motion.frame_count() as f64,
                millis(selection_started.elapsed()),
                selection.rms_cm,
                selection.max_cm,
                selection.claim(*budget)
            );
            let setting = match budget {
                Budget::Keys(count) => format!("{count} adaptive keys"),
                Budget::MaxErrorCm(bound) => format!("adaptive keys within {bound} cm"),
            };
            (selection.keys, setting)
        }
    })
}

pub fn run(mut args: Args) -> Result<()> {
    let started = Instant::now();
    let mut paths = vec![args.skeleton.clone()];
    paths.extend(args.motion.clone());
    let (input, used) = read_input(&paths, args.unit)?;
    if used < paths.len() {
        // After a BVH file the second positional is the course form's first argument.
        args.rest.insert(0, paths[1].to_string_lossy().into_owned());
    }
    let request = request(&args)?;
    let inputs: Vec<&Path> = input.files.iter().map(PathBuf::as_path).collect();
    ensure_not_an_input(&request.output, &inputs)?;
    if let Some(path) = &args.keyframes_out {
        ensure_not_an_input(path, &inputs)?;
        ensure_distinct_outputs(&request.output, path)?;
    }
    let format = MotionFormat::of_path(&request.output, args.dofs);
    if input.skeleton.is_bvh() && args.dofs != DofLayout::ThreeDof {
        bail!(
            "--dofs is for AMC output of an ASF skeleton; a BVH output keeps the input's channels"
        );
    }
    let Input {
        skeleton, motion, ..
    } = &input;
    let (skeleton, motion) = (skeleton, motion);
    say!(
        "read {} in {:.1} ms",
        input.describe(),
        millis(started.elapsed())
    );

    let (keys, setting) = choose_keys(skeleton, motion, &request)?;
    if let Some(path) = &args.keyframes_out {
        ensure_not_an_input(path, &inputs)?;
        write_keyframes(path, &keys)?;
    }
    let interpolation_started = Instant::now();
    let result = interpolate(motion, &keys, request.scheme);
    let interpolation_time = interpolation_started.elapsed();
    let first = keys.frames()[0];
    let copied = first + motion.frame_count() - 1 - keys.frames().last().copied().unwrap_or(0);
    say!(
        "{} with {setting}: {}; {} frame(s) outside the keyframes copied; interpolation took {:.2} ms",
        request.scheme,
        keys,
        copied,
        millis(interpolation_time)
    );
    if keys.len() == 1 {
        say!(
            "note: {setting} leaves a single keyframe in {} frames, so the motion is copied unchanged",
            motion.frame_count()
        );
    }

    let result = match args.dofs {
        DofLayout::ThreeDof => result,
        DofLayout::Asf => kept_to_asf_dofs(skeleton, &result)?,
    };
    let write_started = Instant::now();
    let slerp_keys = (request.scheme == Scheme::Slerp && args.dofs == DofLayout::ThreeDof)
        .then(|| keys.frames());
    format.write(&request.output, skeleton, &result, slerp_keys)?;
    say!(
        "wrote {} in {:.1} ms (total {:.1} ms)",
        request.output.display(),
        millis(write_started.elapsed()),
        millis(started.elapsed())
    );
    Ok(())
}
