//! AMC motion reader and writer.
//!
//! The reader checks every line against the skeleton: bones known, the value
//! count equal to the bone's dof count (3 under `:FORCE-ALL-JOINTS-BE-3DOF`),
//! every bone with dofs present once per frame, frame numbers consecutive.
//! The writer produces the course's `:FORCE-ALL-JOINTS-BE-3DOF` layout, or
//! standard AMC with each bone's own ASF dofs only ([`DofLayout`]).

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use flate2::Compression;
use flate2::write::GzEncoder;
use rayon::prelude::*;

use super::input::content_lines_from;
use super::{FormatError, LineReader, SourceLine, quote};
use crate::motion::{Motion, channel_of_rotation};
use crate::output::write_atomically;
use crate::skeleton::{Dof, ROOT, Skeleton};

/// Values beyond this magnitude are rejected: no motion turns a joint by a
/// billion degrees, and the limit keeps all later arithmetic finite.
pub const MAX_ABS_VALUE: f64 = 1e9;

/// The header keyword for files whose every dof-bearing bone has 3 values.
pub const FORCE_3DOF: &str = ":FORCE-ALL-JOINTS-BE-3DOF";

/// Which values an AMC file holds on each bone line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum DofLayout {
    /// The course's `:FORCE-ALL-JOINTS-BE-3DOF` files: three rotation values
    /// for every bone with dofs (the course's player reads them).
    #[default]
    #[value(name = "3")]
    ThreeDof,
    /// Standard AMC: each bone's own ASF dofs only, as readers that follow
    /// the ASF expect.
    Asf,
}

/// Reads and parses an AMC file against a skeleton, streaming: the text is
/// read a batch of frames at a time ([`BATCH_BYTES`]), so memory holds the
/// motion and two batches, never the whole file.
pub fn read_amc(path: impl AsRef<Path>, skeleton: &Skeleton) -> Result<Motion, FormatError> {
    let mut lines = LineReader::open(path.as_ref())?;
    let motion = read_amc_lines(&mut lines, skeleton, Split::default())
        .map_err(|error| lines.explain(error))?;
    lines.finish();
    Ok(motion)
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

/// What the reader knows about the skeleton's bone lines.
struct BoneLines<'s> {
    skeleton: &'s Skeleton,
    layouts: Vec<BoneLayout>,
    slot_of: HashMap<&'s str, usize>,
    channels_per_frame: usize,
}

/// The frames of one piece of the body, parsed on their own.
struct Piece {
    channels: Vec<f64>,
    frame_count: usize,
    /// The piece's last frame, which the next piece (or the file's end) closes.
    last: Option<OpenFrame>,
    /// For each layout slot, the frame index (within the piece) it was last seen in.
    seen_in_frame: Vec<usize>,
    /// The piece's last content line.
    last_line: usize,
}

/// Pieces smaller than this are not worth a thread of their own.
const MIN_PIECE_BYTES: usize = 256 * 1024;

/// The text read (and then parsed in parallel pieces) at a time.
pub const BATCH_BYTES: usize = 8 << 20;

/// How the body is cut: batches of about `batch_bytes`, each parsed in
/// `pieces` pieces (`None`: as many as are worth a thread).
#[derive(Clone, Copy)]
struct Split {
    batch_bytes: usize,
    pieces: Option<usize>,
}

impl Default for Split {
    fn default() -> Self {
        Split {
            batch_bytes: BATCH_BYTES,
            pieces: None,
        }
    }
}

/// Parses AMC text against a skeleton; `path` is used in error messages only.
///
/// Large bodies are split at frame-number lines and the pieces parsed in
/// parallel; errors are the same as a single pass would give (the first in
/// file order wins).
pub fn parse_amc(path: &Path, text: &str, skeleton: &Skeleton) -> Result<Motion, FormatError> {
    read_amc_lines(
        &mut LineReader::from_text(path, text),
        skeleton,
        Split::default(),
    )
}

/// [`parse_amc`] with the body cut into (at most) `pieces` batches, each
/// parsed in (at most) `pieces` pieces; any number gives the same motion or
/// the same error.
#[doc(hidden)]
pub fn parse_amc_in_pieces(
    path: &Path,
    text: &str,
    skeleton: &Skeleton,
    pieces: usize,
) -> Result<Motion, FormatError> {
    let split = Split {
        batch_bytes: (text.len() / pieces.max(1)).max(1),
        pieces: Some(pieces),
    };
    read_amc_lines(&mut LineReader::from_text(path, text), skeleton, split)
}

/// A stretch of the body's text, beginning with a frame-number line (but
/// the first), and the number of its first line.
struct Batch {
    text: String,
    first_line: usize,
    /// A read error after the batch's text: it comes after the batch's own
    /// errors, as in one pass.
    error: Option<FormatError>,
    /// The line that begins the next batch (a frame number), if any.
    next: Option<(String, usize)>,
}

/// Whether a (trimmed) line is a frame number where the body may be cut.
fn is_cut_line(line: &str) -> bool {
    (1..=18).contains(&line.len()) && line.bytes().all(|byte| byte.is_ascii_digit())
}

/// Reads the next batch: `first` (carried over) and the lines after it,
/// until about `batch_bytes` are read and a frame-number line comes.
fn read_batch(lines: &mut LineReader<'_>, first: (String, usize), batch_bytes: usize) -> Batch {
    let (mut text, first_line) = first;
    text.push('\n');
    let mut batch = Batch {
        text,
        first_line,
        error: None,
        next: None,
    };
    loop {
        match lines.next_line() {
            Ok(None) => return batch,
            Err(error) => {
                batch.error = Some(error);
                return batch;
            }
            Ok(Some(line)) => {
                if batch.text.len() >= batch_bytes && is_cut_line(line.text.trim()) {
                    batch.next = Some((line.text.to_string(), line.number));
                    return batch;
                }
                batch.text.push_str(line.text);
                batch.text.push('\n');
            }
        }
    }
}

/// Reads the AMC header: whether the file is in the forced-3-dof layout,
/// and the body's first line (with its number), if there is one.
fn read_header(lines: &mut LineReader<'_>) -> Result<(bool, Option<(String, usize)>), FormatError> {
    let mut forced_3dof = false;
    while let Some(line) = lines.next_content_line()? {
        if !line.text.starts_with(':') {
            return Ok((forced_3dof, Some((line.text.to_string(), line.number))));
        }
        let keyword = line.text.split_whitespace().next().unwrap_or("");
        match keyword.to_ascii_uppercase().as_str() {
            FORCE_3DOF => forced_3dof = true,
            ":RADIANS" => {
                return Err(
                    line.error("angles in radians (:RADIANS) are not supported; expected :DEGREES")
                );
            }
            _ => {}
        }
    }
    Ok((forced_3dof, None))
}

/// Parses the AMC text `lines` give: the header, then the body a batch at
/// a time, each batch parsed while the next is read.
fn read_amc_lines(
    lines: &mut LineReader<'_>,
    skeleton: &Skeleton,
    split: Split,
) -> Result<Motion, FormatError> {
    let path = &lines.path().to_path_buf();
    let (forced_3dof, body) = read_header(lines)?;
    let layouts = bone_layouts(skeleton, forced_3dof);
    let slot_of = layouts
        .iter()
        .enumerate()
        .map(|(slot, layout)| (skeleton.bone(layout.bone).name.as_str(), slot))
        .collect();
    let bones = BoneLines {
        skeleton,
        layouts,
        slot_of,
        channels_per_frame: 3 + 3 * skeleton.bone_count(),
    };
    let mut assembly = Assembly::new(path, &bones);
    let mut batch = body.map(|first| read_batch(lines, first, split.batch_bytes));
    while let Some(current) = batch.take() {
        let (parsed, next) = rayon::join(
            || assembly.add(&current.text, current.first_line, split.pieces),
            || match (&current.error, current.next.clone()) {
                (None, Some(first)) => Some(read_batch(lines, first, split.batch_bytes)),
                _ => None,
            },
        );
        parsed?;
        if let Some(error) = current.error {
            return Err(error);
        }
        batch = next;
    }
    assembly.finish()
}

/// The motion being put together from parsed pieces, in file order.
struct Assembly<'b, 's> {
    path: &'b Path,
    bones: &'b BoneLines<'s>,
    channels: Vec<f64>,
    frame_count: usize,
    /// The last frame so far, its piece's seen-in-frame slots and its index there.
    open: Option<(OpenFrame, Vec<usize>, usize)>,
    last_line: usize,
}

impl<'b, 's> Assembly<'b, 's> {
    fn new(path: &'b Path, bones: &'b BoneLines<'s>) -> Self {
        Assembly {
            path,
            bones,
            channels: Vec::new(),
            frame_count: 0,
            open: None,
            last_line: 1,
        }
    }

    /// Parses a batch of the body (in parallel pieces) and adds its frames.
    fn add(
        &mut self,
        text: &str,
        first_line: usize,
        pieces: Option<usize>,
    ) -> Result<(), FormatError> {
        let pieces = pieces.unwrap_or_else(|| {
            (text.len() / MIN_PIECE_BYTES).clamp(1, 2 * rayon::current_num_threads())
        });
        let pieces = split_at_frames(text, first_line, pieces);
        let (path, bones) = (self.path, self.bones);
        let parsed: Vec<Result<Piece, FormatError>> = pieces
            .par_iter()
            .map(|&(piece, first_line)| parse_piece(path, piece, first_line, bones))
            .collect();
        for (result, &(piece_text, piece_line)) in parsed.into_iter().zip(&pieces) {
            self.check_seam(piece_text, piece_line)?;
            let piece = result?;
            if self.channels.is_empty() {
                self.channels = piece.channels;
            } else {
                self.channels.extend_from_slice(&piece.channels);
            }
            self.frame_count += piece.frame_count;
            self.last_line = self.last_line.max(piece.last_line);
            if let Some(last) = piece.last {
                self.open = Some((last, piece.seen_in_frame, piece.frame_count - 1));
            }
        }
        Ok(())
    }

    /// A piece after the first begins with its frame-number line, so the
    /// checks where it meets the previous piece come before its own lines.
    fn check_seam(&self, piece_text: &str, piece_line: usize) -> Result<(), FormatError> {
        let Some((previous, seen, index)) = &self.open else {
            return Ok(());
        };
        let number: i64 = piece_text
            .lines()
            .next()
            .unwrap_or("")
            .trim()
            .parse()
            .unwrap_or(i64::MIN);
        let at = SourceLine {
            path: self.path,
            number: piece_line,
            text: "next frame",
        };
        check_complete(&at, previous, seen, *index, self.bones)?;
        if number != previous.number + 1 {
            return Err(at.error(format_args!(
                "frame numbers must be consecutive: expected {}, found {number}",
                previous.number + 1
            )));
        }
        Ok(())
    }

    fn finish(self) -> Result<Motion, FormatError> {
        let Some((last, seen, index)) = &self.open else {
            return Err(FormatError::File {
                path: self.path.to_path_buf(),
                message: "no frames (expected a frame number after the header)".to_string(),
            });
        };
        let end = SourceLine {
            path: self.path,
            number: self.last_line,
            text: "",
        };
        check_complete(&end, last, seen, *index, self.bones)?;
        Ok(Motion::from_channels(
            self.bones.skeleton.bone_count(),
            self.frame_count,
            self.channels,
        ))
    }
}

/// Splits an AMC body into pieces that each begin with a frame-number line
/// (a line of digits only), with the line number each piece starts on.
fn split_at_frames(body: &str, first_line: usize, wanted: usize) -> Vec<(&str, usize)> {
    let wanted = wanted.max(1);
    let mut pieces = Vec::with_capacity(wanted);
    let (mut start, mut start_line) = (0, first_line);
    for index in 1..wanted {
        let target = body.len() * index / wanted;
        if target <= start {
            continue;
        }
        // The next line start after the target (searched as bytes: the
        // target may fall inside a character) that is a frame number.
        let mut at = match body.as_bytes()[target..]
            .iter()
            .position(|&byte| byte == b'\n')
        {
            Some(offset) => target + offset + 1,
            None => break,
        };
        let split = loop {
            if at >= body.len() {
                break None;
            }
            let end = body[at..]
                .find('\n')
                .map_or(body.len(), |offset| at + offset);
            if is_cut_line(body[at..end].trim()) {
                break Some(at);
            }
            at = end + 1;
        };
        let Some(split) = split else { break };
        let piece = &body[start..split];
        pieces.push((piece, start_line));
        start_line += piece.bytes().filter(|&byte| byte == b'\n').count();
        start = split;
    }
    pieces.push((&body[start..], start_line));
    pieces
}

fn parse_piece(
    path: &Path,
    piece: &str,
    first_line: usize,
    bones: &BoneLines<'_>,
) -> Result<Piece, FormatError> {
    let per_frame = bones.channels_per_frame;
    let mut channels: Vec<f64> = Vec::with_capacity(per_frame * (piece.len() / 1200 + 1));
    // For each layout slot, the frame index in which it was last seen.
    let mut seen_in_frame: Vec<usize> = vec![usize::MAX; bones.layouts.len()];
    let mut frame: Option<OpenFrame> = None;
    let mut frame_count = 0usize;
    let mut last_line = first_line;
    for line in content_lines_from(path, piece, first_line) {
        last_line = line.number;
        let mut tokens = line.text.split_ascii_whitespace();
        let name = tokens.next().expect("content lines are not empty");
        if name.starts_with(':') {
            return Err(line.error(format_args!(
                "header keyword '{}' after the frames began",
                quote(name)
            )));
        }
        if name.as_bytes()[0].is_ascii_digit() || name.starts_with('-') {
            // A frame number line.
            let number = name.parse::<i64>().map_err(|_| {
                line.error(format_args!(
                    "expected a frame number, found '{}'",
                    quote(name)
                ))
            })?;
            if let Some(extra) = tokens.next() {
                return Err(line.error(format_args!(
                    "a frame number stands alone on its line; found '{}' after {number}",
                    quote(extra)
                )));
            }
            if let Some(open) = &frame {
                check_complete(&line, open, &seen_in_frame, frame_count - 1, bones)?;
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
                "expected a frame number before the first bone line, found '{}'",
                quote(name)
            )));
        };
        let Some(&slot) = bones.slot_of.get(name) else {
            return Err(unknown_bone(&line, name, bones.skeleton));
        };
        let frame_index = frame_count - 1;
        if seen_in_frame[slot] == frame_index {
            return Err(line.error(format_args!(
                "bone '{name}' appears twice in frame {}",
                open.number
            )));
        }
        seen_in_frame[slot] = frame_index;
        open.bones_seen += 1;
        let layout = &bones.layouts[slot];
        let frame_channels = &mut channels[frame_index * per_frame..(frame_index + 1) * per_frame];
        read_bone_values(&line, name, tokens, &layout.channels, frame_channels)?;
    }
    Ok(Piece {
        channels,
        frame_count,
        last: frame,
        seen_in_frame,
        last_line,
    })
}

/// Reads a bone line's values (after its name) into the frame's channels
/// at `slots`: exactly one finite, bounded number per slot.
fn read_bone_values<'t>(
    line: &SourceLine<'_>,
    name: &str,
    tokens: impl Iterator<Item = &'t str>,
    slots: &[usize],
    frame_channels: &mut [f64],
) -> Result<(), FormatError> {
    let mut found = 0;
    for token in tokens {
        if found < slots.len() {
            let value = line.number(token, format_args!("value {} of '{name}'", found + 1))?;
            if value.abs() > MAX_ABS_VALUE {
                return Err(line.error(format_args!(
                    "value {} of '{name}' is {}, beyond the supported ±{MAX_ABS_VALUE:e}",
                    found + 1,
                    format_number(value)
                )));
            }
            frame_channels[slots[found]] = value;
        }
        found += 1;
    }
    if found != slots.len() {
        return Err(line.error(format_args!(
            "bone '{name}' needs {} values, found {found}",
            slots.len()
        )));
    }
    Ok(())
}

fn unknown_bone(line: &SourceLine<'_>, name: &str, skeleton: &Skeleton) -> FormatError {
    match skeleton.bone_index(name) {
        Some(_) => line.error(format_args!(
            "bone '{name}' has no dof in the skeleton, so it has no line in a motion"
        )),
        None => {
            let names: Vec<&str> = skeleton.bone_names().collect();
            line.error(format_args!(
                "unknown bone '{}' (the skeleton has: {})",
                quote(name),
                names.join(", ")
            ))
        }
    }
}

/// Checks that the frame that just ended (index `frame_index` of its piece)
/// had a line for every dof-bearing bone.
fn check_complete(
    at: &SourceLine<'_>,
    open: &OpenFrame,
    seen_in_frame: &[usize],
    frame_index: usize,
    bones: &BoneLines<'_>,
) -> Result<(), FormatError> {
    if open.bones_seen == bones.layouts.len() {
        return Ok(());
    }
    let missing: Vec<&str> = bones
        .layouts
        .iter()
        .zip(seen_in_frame)
        .filter(|(_, seen)| **seen != frame_index)
        .map(|(layout, _)| bones.skeleton.bone(layout.bone).name.as_str())
        .collect();
    let ended = if at.text.is_empty() {
        "the file ends inside"
    } else {
        "incomplete"
    };
    Err(at.error(format_args!(
        "{ended} frame {} (begun on line {}): no line for {} of {} bones: {}",
        open.number,
        open.line,
        missing.len(),
        bones.layouts.len(),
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
pub fn write_amc(
    out: &mut impl Write,
    skeleton: &Skeleton,
    motion: &Motion,
) -> std::io::Result<()> {
    write_amc_with(out, skeleton, motion, DofLayout::ThreeDof)
}

/// Writes `motion` as AMC text in `layout`: as [`write_amc`], or, for
/// [`DofLayout::Asf`], under `:FULLY-SPECIFIED` and `:DEGREES` only, each
/// bone line with its own dofs in ASF order. That layout leaves out the
/// values of axes a bone has no dof for: keep the motion to the bones' dofs
/// first ([`crate::dofs::restrict_to_asf_dofs`]) so that nothing is lost.
pub fn write_amc_with(
    out: &mut impl Write,
    skeleton: &Skeleton,
    motion: &Motion,
    layout: DofLayout,
) -> std::io::Result<()> {
    assert_eq!(
        motion.bone_count(),
        skeleton.bone_count(),
        "motion and skeleton must have the same bones"
    );
    let (header, forced_3dof): (&[u8], bool) = match layout {
        DofLayout::ThreeDof => (
            b":FULLY-SPECIFIED\n:FORCE-ALL-JOINTS-BE-3DOF\n:DEGREES\n",
            true,
        ),
        DofLayout::Asf => (b":FULLY-SPECIFIED\n:DEGREES\n", false),
    };
    let layouts = bone_layouts(skeleton, forced_3dof);
    out.write_all(header)?;
    // Formatting numbers is the cost: format blocks of frames in parallel,
    // then write them in order.
    const FRAMES_PER_BLOCK: usize = 256;
    let blocks: Vec<String> = (0..motion.frame_count())
        .step_by(FRAMES_PER_BLOCK)
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|first| {
            let last = (first + FRAMES_PER_BLOCK).min(motion.frame_count());
            let mut text = String::with_capacity((last - first) * 2048);
            let mut number = ryu::Buffer::new();
            for frame in first..last {
                let pose = motion.pose(frame);
                writeln!(text, "{}", frame + 1).expect("writing to a String cannot fail");
                for layout in &layouts {
                    text.push_str(&skeleton.bone(layout.bone).name);
                    for &channel in &layout.channels {
                        text.push(' ');
                        push_number(&mut text, &mut number, pose.channels()[channel]);
                    }
                    text.push('\n');
                }
            }
            text
        })
        .collect();
    for block in blocks {
        out.write_all(block.as_bytes())?;
    }
    Ok(())
}

/// The shortest text that reads back as the same f64 (e.g. `20`, `-0.25`,
/// `7.62852e-16`), with −0 written as 0.
pub fn format_number(value: f64) -> String {
    let mut text = String::new();
    push_number(&mut text, &mut ryu::Buffer::new(), value);
    text
}

/// Appends the shortest round-trip form of `value`, without a trailing `.0`
/// and with −0 written as 0.
fn push_number(text: &mut String, buffer: &mut ryu::Buffer, value: f64) {
    debug_assert!(value.is_finite(), "motions hold finite values only");
    let formatted = buffer.format_finite(value + 0.0);
    text.push_str(formatted.strip_suffix(".0").unwrap_or(formatted));
}

/// Writes `motion` to `path` atomically (a temporary file renamed into
/// place), gzip-compressed when the name ends in `.gz`.
pub fn write_amc_file(
    path: &Path,
    skeleton: &Skeleton,
    motion: &Motion,
) -> Result<(), FormatError> {
    write_amc_file_with(path, skeleton, motion, DofLayout::ThreeDof)
}

/// [`write_amc_file`] in `layout` (see [`write_amc_with`]).
pub fn write_amc_file_with(
    path: &Path,
    skeleton: &Skeleton,
    motion: &Motion,
    layout: DofLayout,
) -> Result<(), FormatError> {
    write_atomically(path, |out| {
        if super::names_gzip(path) {
            let mut compressed = GzEncoder::new(out, Compression::default());
            write_amc_with(&mut compressed, skeleton, motion, layout)?;
            compressed.finish()?;
            Ok(())
        } else {
            write_amc_with(out, skeleton, motion, layout)
        }
    })
    .map_err(FormatError::from)
}
