//! One module per command; each has `Args` (clap) and `run`.

pub mod compare;
pub mod convert;
pub mod info;
pub mod interpolate;
pub mod plot;
pub mod render;
pub mod report;

use std::io::Write;

/// Prints to stdout like `println!`, but a closed pipe (`| head`) ends the
/// output quietly instead of panicking.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::cli::write_line(format_args!($($arg)*))
    };
}
pub(crate) use say;

pub fn write_line(text: std::fmt::Arguments<'_>) {
    let mut stdout = std::io::stdout().lock();
    if let Err(error) = writeln!(stdout, "{text}")
        && error.kind() == std::io::ErrorKind::BrokenPipe
    {
        std::process::exit(0);
    }
}

/// The exit status for a failed command: 3 for a candidate measured above
/// `compare --max-rms-cm`, 1 for every other error.
pub fn exit_status(error: &anyhow::Error) -> std::process::ExitCode {
    match error.downcast_ref::<compare::AboveBound>() {
        Some(_) => std::process::ExitCode::from(compare::ABOVE_BOUND_STATUS),
        None => std::process::ExitCode::FAILURE,
    }
}

/// Milliseconds of a duration, for printing.
pub fn millis(duration: std::time::Duration) -> f64 {
    duration.as_secs_f64() * 1e3
}

/// An error and its causes, each said once (a cause that its error's own
/// message already quotes is not repeated), with control characters from
/// user text (file contents, paths) escaped so they cannot reach the terminal.
pub fn error_message(error: &anyhow::Error) -> String {
    let mut message = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if message.contains(&text) {
            continue;
        }
        if !message.is_empty() {
            message.push_str(": ");
        }
        message.push_str(&text);
    }
    escape_controls(&message)
}

/// `text` with every control character written as an escape (`\u{1b}`).
pub fn escape_controls(text: &str) -> String {
    text.chars()
        .map(|c| match c.is_control() {
            true => c.escape_default().to_string(),
            false => c.to_string(),
        })
        .collect()
}

/// The input motion of a command: a BVH file (skeleton and motion in one),
/// or an ASF skeleton and its AMC motion.
pub struct Input {
    pub skeleton: mocap_interp::Skeleton,
    pub motion: mocap_interp::Motion,
    /// The files read: the BVH, or the ASF and the AMC.
    pub files: Vec<std::path::PathBuf>,
}

impl Input {
    /// The motion's own file (the BVH, or the AMC).
    pub fn motion_file(&self) -> &std::path::Path {
        self.files.last().expect("an input has a file")
    }

    /// "read a.bvh (31 joints, 4 End Sites, 1200 frames)" or the ASF/AMC form.
    pub fn describe(&self) -> String {
        let frames = self.motion.frame_count();
        match self.skeleton.is_bvh() {
            true => format!(
                "{} ({} joints, {} End Sites, {frames} frames, {:.2} s)",
                self.files[0].display(),
                self.skeleton.bone_count(),
                self.skeleton.end_sites.len(),
                frames as f64 * self.skeleton.frame_time
            ),
            false => format!(
                "{} ({} bones) and {} ({frames} frames, {:.2} s at 120 fps)",
                self.files[0].display(),
                self.skeleton.bone_count(),
                self.files[1].display(),
                self.motion
                    .duration_seconds(mocap_interp::FRAMES_PER_SECOND)
            ),
        }
    }
}

/// Reads the input motion from the leading positional paths: a BVH file
/// alone, or an ASF then an AMC. Returns it and how many paths it took. For
/// BVH, says in one line (stderr) when the skeleton's height is implausible
/// in `unit`, naming the likely unit.
pub fn read_input(
    paths: &[std::path::PathBuf],
    unit: mocap_interp::skeleton::LengthUnit,
) -> anyhow::Result<(Input, usize)> {
    use mocap_interp::formats::{SkeletonFile, read_amc, read_skeleton_file, unit_advice};
    let Some(first) = paths.first() else {
        anyhow::bail!("no input: give a .bvh file, or an .asf skeleton and its .amc motion");
    };
    match read_skeleton_file(first, unit)? {
        SkeletonFile::Bvh(skeleton, motion) => {
            if let Some(advice) = unit_advice(&skeleton, unit) {
                eprintln!(
                    "note: {}: {advice}",
                    escape_controls(&first.display().to_string())
                );
            }
            let files = vec![first.clone()];
            Ok((
                Input {
                    skeleton,
                    motion,
                    files,
                },
                1,
            ))
        }
        SkeletonFile::Asf(skeleton) => {
            let Some(second) = paths.get(1) else {
                anyhow::bail!(
                    "{}: an ASF skeleton needs its AMC motion file after it",
                    first.display()
                );
            };
            let motion = read_amc(second, &skeleton)?;
            let files = vec![first.clone(), second.clone()];
            Ok((
                Input {
                    skeleton,
                    motion,
                    files,
                },
                2,
            ))
        }
    }
}
