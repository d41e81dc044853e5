//! AMC motion reader and writer.
//!
//! The reader checks every line against the skeleton: bones known, the value
//! count equal to the bone's dof count (3 under `:FORCE-ALL-JOINTS-BE-3DOF`),
//! every bone with dofs present once per frame, frame numbers consecutive.
//! The writer produces the course's `:FORCE-ALL-JOINTS-BE-3DOF` layout.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use super::{FormatError, SourceLine, content_lines, read_text};
use crate::motion::{Motion, channel_of_rotation};
use crate::output::write_atomically;
use crate::skeleton::{Dof, ROOT, Skeleton};

/// Values beyond this magnitude are rejected: no motion turns a joint by a
/// billion degrees, and the limit keeps all later arithmetic finite.
pub const MAX_ABS_VALUE: f64 = 1e9;

/// The header keyword for files whose every dof-bearing bone has 3 values.
pub const FORCE_3DOF: &str = ":FORCE-ALL-JOINTS-BE-3DOF";

/// Reads and parses an AMC file against a skeleton.
pub fn read_amc(path: impl AsRef<Path>, skeleton: &Skeleton) -> Result<Motion, FormatError> {
    let path = path.as_ref();
    let text = read_text(path)?;
    parse_amc(path, &text, skeleton)
}

/// Where one value of a bone line goes in a frame's channels.
struct BoneLayout {
    bone: usize,
    /// Channel index for each value on the line, in line order.
    channels: Vec<usize>,
}

/// How each bone line maps onto channels, for plain or forced-3-dof files.
fn bone_layouts(skeleton: &Skeleton, forced_3dof: bool) -> Vec<BoneLayout> {
    skeleton
        .bones()
        .iter()
        .enumerate()
        .filter(|(_, bone)| bone.has_dofs())
        .map(|(index, bone)| {
            let channels = if index == ROOT {
                skeleton
                    .root
                    .order
                    .iter()
                    .map(|channel| channel.channel_index())
                    .collect()
            } else {
                let dofs: Vec<Dof> = if forced_3dof {
                    bone.forced_3dof_order().to_vec()
                } else {
                    bone.dofs.clone()
                };
                dofs.iter()
                    .map(|dof| channel_of_rotation(index) + dof.axis_index())
                    .collect()
            };
            BoneLayout {
                bone: index,
                channels,
            }
        })
        .collect()
}

/// A frame being read: its number, first line and which bones it has had.
struct OpenFrame {
    number: i64,
    line: usize,
    bones_seen: usize,
}

/// Parses AMC text against a skeleton; `path` is used in error messages only.
pub fn parse_amc(path: &Path, text: &str, skeleton: &Skeleton) -> Result<Motion, FormatError> {
    let mut lines = content_lines(path, text).peekable();
    // Header: keywords up to the first frame number.
    let mut forced_3dof = false;
    while let Some(line) = lines.peek() {
        if !line.text.starts_with(':') {
            break;
        }
        let keyword = line.text.split_whitespace().next().unwrap_or("");
        match keyword.to_ascii_uppercase().as_str() {
            FORCE_3DOF => forced_3dof = true,
            ":RADIANS" => {
                return Err(line.error("angles in radians (:RADIANS) are not supported; expected :DEGREES"));
            }
            _ => {}
        }
        lines.next();
    }

    let layouts = bone_layouts(skeleton, forced_3dof);
    let layout_of: HashMap<&str, usize> = layouts
        .iter()
        .enumerate()
        .map(|(slot, layout)| (skeleton.bone(layout.bone).name.as_str(), slot))
        .collect();
    let per_frame = 3 + 3 * skeleton.bone_count();
    let mut channels: Vec<f64> = Vec::with_capacity(per_frame * (text.len() / 1200 + 1));
    // For each layout slot, the frame index in which it was last seen.
    let mut seen_in_frame: Vec<usize> = vec![usize::MAX; layouts.len()];
    let mut frame: Option<OpenFrame> = None;
    let mut frame_count = 0usize;
    let mut last_line = 0;

    for line in lines {
        last_line = line.number;
        let mut tokens = line.text.split_ascii_whitespace();
        let first = tokens.next().expect("content lines are not empty");
        if first.starts_with(':') {
            return Err(line.error(format_args!(
                "header keyword '{first}' after the frames began"
            )));
        }
        if first.as_bytes()[0].is_ascii_digit() || first.starts_with('-') {
            // A frame number line.
            let number = first.parse::<i64>().map_err(|_| {
                line.error(format_args!("expected a frame number, found '{first}'"))
            })?;
            if let Some(extra) = tokens.next() {
                return Err(line.error(format_args!(
                    "a frame number stands alone on its line; found '{extra}' after {number}"
                )));
            }
            if let Some(open) = &frame {
                check_complete(&line, open, frame_count - 1, &seen_in_frame, &layouts, skeleton)?;
                if number != open.number + 1 {
                    return Err(line.error(format_args!(
                        "frame numbers must be consecutive: expected {}, found {number}",
                        open.number + 1
                    )));
                }
            }
            frame = Some(OpenFrame {
                number,
                line: line.number,
                bones_seen: 0,
            });
            frame_count += 1;
            channels.resize(frame_count * per_frame, 0.0);
            continue;
        }
        let Some(open) = frame.as_mut() else {
            return Err(line.error(format_args!(
                "expected a frame number before the first bone line, found '{first}'"
            )));
        };
        let Some(&slot) = layout_of.get(first) else {
            return Err(unknown_bone(&line, first, skeleton));
        };
        let frame_index = frame_count - 1;
        if seen_in_frame[slot] == frame_index {
            return Err(line.error(format_args!(
                "bone '{first}' appears twice in frame {}",
                open.number
            )));
        }
        seen_in_frame[slot] = frame_index;
        open.bones_seen += 1;
        let layout = &layouts[slot];
        let frame_channels = &mut channels[frame_index * per_frame..(frame_index + 1) * per_frame];
        let mut found = 0;
        for token in tokens {
            if found < layout.channels.len() {
                let value = line.number(token, format_args!("value {} of '{first}'", found + 1))?;
                if value.abs() > MAX_ABS_VALUE {
                    return Err(line.error(format_args!(
                        "value {} of '{first}' is {value}, beyond the supported ±{MAX_ABS_VALUE:e}",
                        found + 1
                    )));
                }
                frame_channels[layout.channels[found]] = value;
            }
            found += 1;
        }
        if found != layout.channels.len() {
            return Err(line.error(format_args!(
                "bone '{first}' needs {} values, found {found}",
                layout.channels.len()
            )));
        }
    }

    let Some(open) = frame else {
        return Err(FormatError::File {
            path: path.to_path_buf(),
            message: "no frames (expected a frame number after the header)".to_string(),
        });
    };
    let end = SourceLine {
        path,
        number: last_line,
        text: "",
    };
    check_complete(&end, &open, frame_count - 1, &seen_in_frame, &layouts, skeleton)?;
    Ok(Motion::from_channels(skeleton.bone_count(), frame_count, channels))
}

fn unknown_bone(line: &SourceLine<'_>, name: &str, skeleton: &Skeleton) -> FormatError {
    match skeleton.bone_index(name) {
        Some(_) => line.error(format_args!(
            "bone '{name}' has no dof in the skeleton, so it has no line in a motion"
        )),
        None => {
            let names: Vec<&str> = skeleton.bone_names().collect();
            line.error(format_args!(
                "unknown bone '{name}' (the skeleton has: {})",
                names.join(", ")
            ))
        }
    }
}

/// Checks that the frame that just ended had a line for every dof-bearing bone.
fn check_complete(
    at: &SourceLine<'_>,
    open: &OpenFrame,
    frame_index: usize,
    seen_in_frame: &[usize],
    layouts: &[BoneLayout],
    skeleton: &Skeleton,
) -> Result<(), FormatError> {
    if open.bones_seen == layouts.len() {
        return Ok(());
    }
    let missing: Vec<&str> = layouts
        .iter()
        .zip(seen_in_frame)
        .filter(|(_, seen)| **seen != frame_index)
        .map(|(layout, _)| skeleton.bone(layout.bone).name.as_str())
        .collect();
    let ended = if at.text.is_empty() {
        "the file ends inside".to_string()
    } else {
        "incomplete".to_string()
    };
    Err(at.error(format_args!(
        "{ended} frame {} (begun on line {}): no line for {} of {} bones: {}",
        open.number,
        open.line,
        missing.len(),
        layouts.len(),
        missing.join(", ")
    )))
}

/// Writes `motion` as AMC text in the course's `:FORCE-ALL-JOINTS-BE-3DOF`
/// layout: the header `:FULLY-SPECIFIED`, `:FORCE-ALL-JOINTS-BE-3DOF`,
/// `:DEGREES` (the course's reader skips to `:DEGREES`, so the keyword must
/// come before it); frames numbered from 1; the root line in the ASF root
/// order; then every bone with dofs, in skeleton order, with three values:
/// its own dofs in ASF order, then the missing ones in the order rx, ry, rz.
/// Numbers use the shortest form that reads back to the same f64.
pub fn write_amc(out: &mut impl Write, skeleton: &Skeleton, motion: &Motion) -> std::io::Result<()> {
    assert_eq!(
        motion.bone_count(),
        skeleton.bone_count(),
        "motion and skeleton must have the same bones"
    );
    let layouts = bone_layouts(skeleton, true);
    let mut text = String::with_capacity(64 * 1024);
    let mut number = ryu::Buffer::new();
    out.write_all(b":FULLY-SPECIFIED\n:FORCE-ALL-JOINTS-BE-3DOF\n:DEGREES\n")?;
    for (frame, pose) in motion.poses().enumerate() {
        text.clear();
        writeln!(text, "{}", frame + 1).expect("writing to a String cannot fail");
        for layout in &layouts {
            text.push_str(&skeleton.bone(layout.bone).name);
            for &channel in &layout.channels {
                text.push(' ');
                push_number(&mut text, &mut number, pose.channels()[channel]);
            }
            text.push('\n');
        }
        out.write_all(text.as_bytes())?;
    }
    Ok(())
}

/// Appends the shortest round-trip form of `value`, without a trailing `.0`
/// and with −0 written as 0.
fn push_number(text: &mut String, buffer: &mut ryu::Buffer, value: f64) {
    debug_assert!(value.is_finite(), "motions hold finite values only");
    let formatted = buffer.format_finite(value + 0.0);
    text.push_str(formatted.strip_suffix(".0").unwrap_or(formatted));
}

/// Writes `motion` to `path` atomically (a temporary file renamed into place).
pub fn write_amc_file(path: &Path, skeleton: &Skeleton, motion: &Motion) -> Result<(), FormatError> {
    write_atomically(path, |out| write_amc(out, skeleton, motion)).map_err(|source| {
        FormatError::Io {
            path: path.to_path_buf(),
            source,
        }
    })
}
