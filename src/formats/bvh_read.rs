//! BVH input (MOCAP.md "BVH input", docs/bvh-gltf.md): a Biovision
//! hierarchy as a [`Skeleton`] (joints with OFFSETs, channels and rotation
//! orders; End Sites as points) and a [`Motion`] on it.
//!
//! - **Hierarchy.** `ROOT name { … }`, `JOINT name { … }` and
//!   `End Site { OFFSET x y z }`, braces on their own lines or not; a name
//!   is the rest of its line (Mixamo's `mixamorig:Hips` included). Joints
//!   are numbered in file order, the root 0.
//! - **Channels.** Any subset and order of the six, on any joint. Rotation
//!   channels apply in the order listed (`Zrotation Xrotation Yrotation` is
//!   R = Rz·Rx·Ry); position channels replace that joint's OFFSET components
//!   for the frame. The root always has a translation (its OFFSET where it
//!   has no position channels).
//! - **Motion.** `Frames: F`, `Frame Time: s` (any spacing, tabs), then F
//!   lines of every channel's value in file order. CRLF, tabs and a
//!   byte-order mark are read as text editors show them.
//! - **Errors** name the file and line: unbalanced braces, an unknown
//!   channel, a frame line with too few or too many values, fewer or more
//!   frame lines than `Frames:`, a non-finite value, a duplicate joint name,
//!   no joint at all.
//!
//! Lengths stay in the file's unit; [`crate::skeleton::Units`] says how many
//! centimetres that is (cm unless the caller says otherwise).

use std::collections::HashSet;
use std::path::Path;

use glam::DVec3;

use super::{FormatError, SourceLine, quote, read_text};
use crate::motion::{Motion, MotionLayout};
use crate::rotation::{Axis, AxisOrder};
use crate::skeleton::{Bone, Channel, Dof, EndSite, LengthUnit, Skeleton, Units};

/// Whether a text is BVH: its first word is `HIERARCHY`.
pub fn looks_like_bvh(text: &str) -> bool {
    text.trim_start_matches('\u{feff}')
        .split_whitespace()
        .next()
        .is_some_and(|word| word.eq_ignore_ascii_case("HIERARCHY"))
}

/// Reads a BVH file (plain or gzip, found by its bytes) whose lengths are in
/// `units`.
pub fn read_bvh(path: &Path, units: Units) -> Result<(Skeleton, Motion), FormatError> {
    parse_bvh(path, &read_text(path)?, units)
}

/// Parses BVH text; `path` is only used in errors.
pub fn parse_bvh(path: &Path, text: &str, units: Units) -> Result<(Skeleton, Motion), FormatError> {
    let mut lines = text.lines().enumerate().map(|(index, raw)| SourceLine {
        path,
        number: index + 1,
        text: raw.trim(),
    });
    let hierarchy = Hierarchy::parse(path, &mut lines)?;
    let frames = FrameHeader::parse(path, &mut lines, hierarchy.motion_line)?;
    let skeleton = Skeleton::from_joints(
        None,
        units,
        hierarchy.joints,
        hierarchy.end_sites,
        frames.frame_time,
    );
    let mut lines = lines.peekable();
    let mut skeleton = skeleton;
    while lines.next_if(|line| line.text.is_empty()).is_some() {}
    if let Some(first) = lines.peek() {
        skeleton.decimals = match most_decimals(first.text) {
            0 => skeleton.decimals,
            found => found,
        };
    }
    let motion = read_frames(path, &skeleton, &frames, lines)?;
    Ok((skeleton, motion))
}

/// The most digits after a decimal point among a line's numbers (at most 17).
fn most_decimals(line: &str) -> usize {
    line.split_ascii_whitespace()
        .filter_map(|token| {
            let mantissa = token.split(['e', 'E']).next()?;
            Some(
                mantissa
                    .split_once('.')
                    .map_or(0, |(_, digits)| digits.len()),
            )
        })
        .max()
        .unwrap_or(0)
        .min(17)
}

/// The joints and End Sites of the `HIERARCHY` section.
struct Hierarchy {
    joints: Vec<Bone>,
    end_sites: Vec<EndSite>,
    /// The line of `MOTION`.
    motion_line: usize,
}

/// What an open brace belongs to.
#[derive(Clone, Copy)]
enum Block {
    Joint(usize),
    EndSite(usize),
}

/// A `ROOT`/`JOINT`/`End Site` line waiting for its `{`.
enum Pending {
    Joint { name: String, line: usize },
    EndSite { line: usize },
}

impl Hierarchy {
    fn parse<'a>(
        path: &Path,
        lines: &mut impl Iterator<Item = SourceLine<'a>>,
    ) -> Result<Hierarchy, FormatError> {
        let mut parser = HierarchyParser::default();
        let mut saw_header = false;
        for line in lines.by_ref() {
            let text = line.text.trim_start_matches('\u{feff}');
            if text.is_empty() {
                continue;
            }
            if !saw_header {
                if !first_word_is(text, "HIERARCHY") {
                    return Err(line.error("a BVH file starts with HIERARCHY"));
                }
                saw_header = true;
                continue;
            }
            if first_word_is(text, "MOTION") {
                return parser.finish(&line);
            }
            parser.line(&line, text)?;
        }
        Err(FormatError::File {
            path: path.to_path_buf(),
            message: match saw_header {
                true => "the file ends before its MOTION section".to_string(),
                false => "the file is empty (a BVH file starts with HIERARCHY)".to_string(),
            },
        })
    }
}

#[derive(Default)]
struct HierarchyParser {
    joints: Vec<Bone>,
    end_sites: Vec<EndSite>,
    names: HashSet<String>,
    open: Vec<(Block, usize)>,
    pending: Option<Pending>,
}

fn first_word_is(text: &str, word: &str) -> bool {
    text.split_whitespace()
        .next()
        .is_some_and(|first| first.eq_ignore_ascii_case(word))
}

impl HierarchyParser {
    fn line(&mut self, line: &SourceLine<'_>, text: &str) -> Result<(), FormatError> {
        let mut words = text.split_whitespace();
        let keyword = words.next().unwrap_or_default();
        let rest: Vec<&str> = words.collect();
        match keyword.to_ascii_uppercase().as_str() {
            "ROOT" | "JOINT" => self.joint_line(line, keyword, &rest),
            "END" => self.end_site_line(line, &rest),
            "{" => self.open_brace(line, &rest),
            "}" => self.close_brace(line, &rest),
            "OFFSET" => self.offset_line(line, &rest),
            "CHANNELS" => self.channels_line(line, &rest),
            _ => Err(line.error(format_args!(
                "expected ROOT, JOINT, End Site, OFFSET, CHANNELS, a brace or MOTION, found '{}'",
                quote(keyword)
            ))),
        }
    }

    /// Splits off a trailing `{` (a brace on the keyword's own line).
    fn opens_here<'w>(rest: &[&'w str]) -> (Vec<&'w str>, bool) {
        match rest.split_last() {
            Some((&"{", before)) => (before.to_vec(), true),
            _ => (rest.to_vec(), false),
        }
    }

    fn joint_line(
        &mut self,
        line: &SourceLine<'_>,
        keyword: &str,
        rest: &[&str],
    ) -> Result<(), FormatError> {
        self.expect_no_pending(line)?;
        let is_root = keyword.eq_ignore_ascii_case("ROOT");
        if is_root && !self.joints.is_empty() {
            return Err(line.error("a second ROOT (a BVH file has one)"));
        }
        if !is_root && self.joints.is_empty() {
            return Err(line.error("a JOINT before the ROOT"));
        }
        if !is_root && self.open.is_empty() {
            return Err(line.error("a JOINT outside the ROOT's braces (unbalanced braces)"));
        }
        if self.inside_end_site() {
            return Err(line.error("an End Site holds only its OFFSET"));
        }
        let (name_words, opens) = Self::opens_here(rest);
        if name_words.is_empty() {
            return Err(line.error(format_args!("{keyword} needs a name")));
        }
        let name = name_words.join(" ");
        if !self.names.insert(name.clone()) {
            return Err(line.error(format_args!("a second joint named '{}'", quote(&name))));
        }
        self.pending = Some(Pending::Joint {
            name,
            line: line.number,
        });
        if opens {
            self.open_brace(line, &[])?;
        }
        Ok(())
    }

    fn end_site_line(&mut self, line: &SourceLine<'_>, rest: &[&str]) -> Result<(), FormatError> {
        self.expect_no_pending(line)?;
        let (words, opens) = Self::opens_here(rest);
        if !matches!(words.as_slice(), [site] if site.eq_ignore_ascii_case("Site")) {
            return Err(line.error("expected 'End Site'"));
        }
        if self.current_joint().is_none() || self.inside_end_site() {
            return Err(line.error("an End Site must be inside a joint's braces"));
        }
        self.pending = Some(Pending::EndSite { line: line.number });
        if opens {
            self.open_brace(line, &[])?;
        }
        Ok(())
    }

    fn expect_no_pending(&self, line: &SourceLine<'_>) -> Result<(), FormatError> {
        match &self.pending {
            Some(Pending::Joint { line: at, .. } | Pending::EndSite { line: at }) => Err(line
                .error(format_args!(
                    "expected '{{' to open the block begun on line {at}"
                ))),
            None => Ok(()),
        }
    }

    fn inside_end_site(&self) -> bool {
        matches!(self.open.last(), Some((Block::EndSite(_), _)))
    }

    fn current_joint(&self) -> Option<usize> {
        self.open.iter().rev().find_map(|(block, _)| match block {
            Block::Joint(joint) => Some(*joint),
            Block::EndSite(_) => None,
        })
    }

    fn open_brace(&mut self, line: &SourceLine<'_>, rest: &[&str]) -> Result<(), FormatError> {
        if !rest.is_empty() {
            return Err(line.error("expected nothing after '{'"));
        }
        let block = match self.pending.take() {
            Some(Pending::Joint { name, .. }) => Block::Joint(self.add_joint(name)),
            Some(Pending::EndSite { .. }) => {
                let joint = self
                    .current_joint()
                    .expect("checked when the End Site was read");
                self.end_sites.push(EndSite {
                    joint,
                    offset: DVec3::ZERO,
                });
                Block::EndSite(self.end_sites.len() - 1)
            }
            None => return Err(line.error("a '{' that opens no ROOT, JOINT or End Site")),
        };
        self.open.push((block, line.number));
        Ok(())
    }

    fn add_joint(&mut self, name: String) -> usize {
        let parent = self.current_joint();
        let index = self.joints.len();
        if let Some(parent) = parent {
            self.joints[parent].children.push(index);
        }
        self.joints.push(Bone {
            name,
            id: None,
            direction: DVec3::ZERO,
            length: 0.0,
            axis: DVec3::ZERO,
            axis_order: AxisOrder::XYZ,
            dofs: Vec::new(),
            limits: Vec::new(),
            parent,
            children: Vec::new(),
            rotation_order: AxisOrder::XYZ,
            offset: DVec3::ZERO,
            channels: Vec::new(),
        });
        index
    }

    fn close_brace(&mut self, line: &SourceLine<'_>, rest: &[&str]) -> Result<(), FormatError> {
        self.expect_no_pending(line)?;
        if !rest.is_empty() {
            return Err(line.error("expected nothing after '}'"));
        }
        match self.open.pop() {
            Some(_) => Ok(()),
            None => Err(line.error("a '}' with no open block (unbalanced braces)")),
        }
    }

    fn offset_line(&mut self, line: &SourceLine<'_>, rest: &[&str]) -> Result<(), FormatError> {
        let [x, y, z] = rest else {
            return Err(line.error(format_args!(
                "OFFSET needs three numbers, found {}",
                rest.len()
            )));
        };
        let offset = DVec3::new(
            line.number(x, "OFFSET x")?,
            line.number(y, "OFFSET y")?,
            line.number(z, "OFFSET z")?,
        );
        match self.open.last() {
            Some((Block::Joint(joint), _)) => {
                let joint = &mut self.joints[*joint];
                joint.offset = offset;
                joint.length = offset.length();
                joint.direction = offset.normalize_or_zero();
            }
            Some((Block::EndSite(site), _)) => self.end_sites[*site].offset = offset,
            None => return Err(line.error("an OFFSET outside any joint")),
        }
        Ok(())
    }

    fn channels_line(&mut self, line: &SourceLine<'_>, rest: &[&str]) -> Result<(), FormatError> {
        let Some((Block::Joint(joint), _)) = self.open.last() else {
            return Err(line.error("CHANNELS belong inside a ROOT or JOINT"));
        };
        let joint = *joint;
        let Some((count, names)) = rest.split_first() else {
            return Err(line.error("CHANNELS needs a count and the channel names"));
        };
        let count: usize = count.parse().map_err(|_| {
            line.error(format_args!(
                "CHANNELS needs a count (0 to 6) first, found '{}'",
                quote(count)
            ))
        })?;
        if names.len() != count {
            return Err(line.error(format_args!(
                "CHANNELS {count} lists {} channel names",
                names.len()
            )));
        }
        let mut channels = Vec::with_capacity(count);
        for name in names {
            let channel = Channel::parse(name).ok_or_else(|| {
                line.error(format_args!(
                    "unknown channel '{}' (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)", quote(name)
                ))
            })?;
            if channels.contains(&channel) {
                return Err(line.error(format_args!("channel '{}' is listed twice", quote(name))));
            }
            channels.push(channel);
        }
        let bone = &mut self.joints[joint];
        if !bone.channels.is_empty() {
            return Err(line.error(format_args!(
                "a second CHANNELS line for joint '{}'",
                bone.name
            )));
        }
        bone.rotation_order = rotation_order(&channels);
        bone.dofs = channels
            .iter()
            .filter_map(|channel| match channel {
                Channel::Rotation(axis) => Some(Dof::of_axis(*axis)),
                Channel::Position(_) => None,
            })
            .collect();
        bone.channels = channels;
        Ok(())
    }

    fn finish(self, motion: &SourceLine<'_>) -> Result<Hierarchy, FormatError> {
        if let Some(Pending::Joint { line, .. } | Pending::EndSite { line }) = self.pending {
            return Err(motion.error(format_args!(
                "MOTION before the '{{' of the block begun on line {line}"
            )));
        }
        if let Some((_, opened)) = self.open.last() {
            return Err(motion.error(format_args!(
                "MOTION before the '}}' closing the block opened on line {opened} (unbalanced braces)"
            )));
        }
        if self.joints.is_empty() {
            return Err(motion.error("the HIERARCHY holds no joint (expected a ROOT)"));
        }
        Ok(Hierarchy {
            joints: self.joints,
            end_sites: self.end_sites,
            motion_line: motion.number,
        })
    }
}

/// The order a joint's rotation channels compose in: listed `a1 a2 a3`
/// means `R = R_a1 · R_a2 · R_a3`, so `a3` applies first; axes without a
/// channel (angle 0) come before them.
fn rotation_order(channels: &[Channel]) -> AxisOrder {
    let listed: Vec<Axis> = channels
        .iter()
        .filter_map(|channel| match channel {
            Channel::Rotation(axis) => Some(*axis),
            Channel::Position(_) => None,
        })
        .collect();
    let mut order: Vec<Axis> = [Axis::X, Axis::Y, Axis::Z]
        .into_iter()
        .filter(|axis| !listed.contains(axis))
        .collect();
    order.extend(listed.iter().rev());
    AxisOrder([order[0], order[1], order[2]])
}

/// `Frames:` and `Frame Time:`, and where they are.
struct FrameHeader {
    count: usize,
    count_line: usize,
    frame_time: f64,
}

impl FrameHeader {
    fn parse<'a>(
        path: &Path,
        lines: &mut impl Iterator<Item = SourceLine<'a>>,
        motion_line: usize,
    ) -> Result<FrameHeader, FormatError> {
        let mut count = None;
        for line in lines.by_ref() {
            if line.text.is_empty() {
                continue;
            }
            let (key, value) = line.text.split_once(':').ok_or_else(|| {
                line.error(match count {
                    None => "expected 'Frames: F' after MOTION",
                    Some(_) => "expected 'Frame Time: seconds' after Frames",
                })
            })?;
            let key: Vec<&str> = key.split_whitespace().collect();
            let value = value.trim();
            match (count, key.as_slice()) {
                (None, [frames]) if frames.eq_ignore_ascii_case("Frames") => {
                    let frames: usize = value.parse().map_err(|_| {
                        line.error(format_args!(
                            "Frames must be a whole number, found '{}'",
                            quote(value)
                        ))
                    })?;
                    count = Some((frames, line.number));
                }
                (Some((frames, count_line)), [frame, time])
                    if frame.eq_ignore_ascii_case("Frame") && time.eq_ignore_ascii_case("Time") =>
                {
                    let frame_time = line.number(value, "Frame Time")?;
                    if frame_time <= 0.0 {
                        return Err(line.error(format_args!(
                            "Frame Time must be above 0 seconds, found '{}'",
                            quote(value)
                        )));
                    }
                    return Ok(FrameHeader {
                        count: frames,
                        count_line,
                        frame_time,
                    });
                }
                (None, _) => return Err(line.error("expected 'Frames: F' after MOTION")),
                (Some(_), _) => {
                    return Err(line.error("expected 'Frame Time: seconds' after Frames"));
                }
            }
        }
        Err(FormatError::File {
            path: path.to_path_buf(),
            message: format!(
                "the MOTION section (line {motion_line}) ends before its Frames and Frame Time lines"
            ),
        })
    }
}

/// Where each of a frame line's values goes in a motion frame, and the
/// frame every line starts from (OFFSETs in the translation slots).
struct FrameLayout {
    destination: Vec<usize>,
    template: Vec<f64>,
}

impl FrameLayout {
    fn of(skeleton: &Skeleton) -> FrameLayout {
        let translations = skeleton.translated.len();
        let mut template = vec![0.0; 3 * (translations + skeleton.bone_count())];
        for (slot, &joint) in skeleton.translated.iter().enumerate() {
            template[3 * slot..3 * slot + 3]
                .copy_from_slice(&skeleton.bone(joint).offset.to_array());
        }
        let mut destination = Vec::new();
        for (joint, bone) in skeleton.bones().iter().enumerate() {
            for channel in &bone.channels {
                destination.push(match channel {
                    Channel::Position(axis) => {
                        let slot = skeleton
                            .translation_slot(joint)
                            .expect("joints with position channels are translated");
                        3 * slot + axis.index()
                    }
                    Channel::Rotation(axis) => 3 * (translations + joint) + axis.index(),
                });
            }
        }
        FrameLayout {
            destination,
            template,
        }
    }
}

fn read_frames<'a>(
    path: &Path,
    skeleton: &Skeleton,
    header: &FrameHeader,
    lines: impl Iterator<Item = SourceLine<'a>>,
) -> Result<Motion, FormatError> {
    let layout = FrameLayout::of(skeleton);
    let per_frame = layout.template.len();
    let mut channels = Vec::with_capacity(header.count * per_frame);
    let mut read = 0;
    let mut last_line = header.count_line;
    for line in lines {
        if line.text.is_empty() {
            continue;
        }
        if read == header.count {
            return Err(line.error(format_args!(
                "more frame lines than the {} that Frames (line {}) declares",
                header.count, header.count_line
            )));
        }
        channels.extend_from_slice(&layout.template);
        let row = read * per_frame;
        let mut values = line.text.split_ascii_whitespace();
        for (index, &slot) in layout.destination.iter().enumerate() {
            let Some(token) = values.next() else {
                return Err(line.error(format_args!(
                    "frame {} has {index} values, expected {} (one per channel)",
                    read + 1,
                    layout.destination.len()
                )));
            };
            channels[row + slot] = frame_value(&line, token, read, index)?;
        }
        if values.next().is_some() {
            let found = layout.destination.len() + 1 + values.count();
            return Err(line.error(format_args!(
                "frame {} has {found} values, expected {} (one per channel)",
                read + 1,
                layout.destination.len()
            )));
        }
        read += 1;
        last_line = line.number;
    }
    if read != header.count {
        return Err(FormatError::Line {
            path: path.to_path_buf(),
            line: header.count_line,
            message: format!(
                "Frames says {} but the file holds {read} frame lines (the last on line {last_line})",
                header.count
            ),
        });
    }
    Ok(Motion::from_channels_with(
        skeleton.bone_count(),
        MotionLayout::of(skeleton),
        read,
        channels,
    ))
}

/// One frame value: a finite number.
fn frame_value(
    line: &SourceLine<'_>,
    token: &str,
    frame: usize,
    index: usize,
) -> Result<f64, FormatError> {
    match token.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        _ => line.number(
            token,
            format_args!("frame {} value {}", frame + 1, index + 1),
        ),
    }
}

/// The skeleton's height in its rest pose (every rotation 0, every joint at
/// its OFFSET), in centimetres: the spread of its points along Y.
pub fn rest_height_cm(skeleton: &Skeleton) -> f64 {
    let rest = Motion::zeros_with(skeleton.bone_count(), MotionLayout::of(skeleton), 1);
    let mut rest = rest;
    for (slot, &joint) in skeleton.translated.iter().enumerate() {
        rest.set_translation(0, slot, skeleton.bone(joint).offset);
    }
    let points = crate::Kinematics::new(skeleton).joint_positions(rest.pose(0));
    let (low, high) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), point| {
            (low.min(point.y), high.max(point.y))
        });
    (high - low) * skeleton.units.centimetres_per_unit()
}

/// Rest heights a human skeleton has, in centimetres (1 m to 2.5 m).
pub const PLAUSIBLE_HEIGHT_CM: std::ops::RangeInclusive<f64> = 100.0..=250.0;

/// One line for a BVH skeleton whose rest height is implausible in the unit
/// it was read in: the height, and the unit it is likely in and how to say
/// so; `None` when the height is plausible (or no unit makes it so).
pub fn unit_advice(skeleton: &Skeleton, unit: LengthUnit) -> Option<String> {
    let height = rest_height_cm(skeleton);
    if PLAUSIBLE_HEIGHT_CM.contains(&height) || height == 0.0 {
        return None;
    }
    let in_units = height / unit.centimetres();
    let likely = LengthUnit::ALL
        .into_iter()
        .filter(|other| *other != unit)
        .min_by(|a, b| {
            let off = |u: &LengthUnit| ((in_units * u.centimetres()) / 170.0).ln().abs();
            off(a).total_cmp(&off(b))
        })?;
    let likely_height = in_units * likely.centimetres();
    let shown = |cm: f64| match cm >= 100.0 {
        true => format!("{:.2} m", cm / 100.0),
        false => format!("{cm:.1} cm"),
    };
    Some(match PLAUSIBLE_HEIGHT_CM.contains(&likely_height) {
        true => format!(
            "the skeleton stands {} tall read in {}; it is likely in {} ({}): give --unit {} (spec: unit = \"{}\")",
            shown(height),
            unit.words(),
            likely.words(),
            shown(likely_height),
            likely.name(),
            likely.name()
        ),
        false => format!(
            "the skeleton stands {} tall read in {}, outside 1 to 2.5 m; if that is not its size give --unit m, cm, mm or in",
            shown(height),
            unit.words()
        ),
    })
}
