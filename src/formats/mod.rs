//! File formats: the Acclaim/CMU skeleton (`.asf`) and motion (`.amc`) files.
//!
//! This module owns reading text into typed values ([`crate::Skeleton`],
//! [`crate::Motion`]) and writing motions back (AMC, or BVH for other tools),
//! and the error type that says which file, which line and what was expected.

pub mod amc;
pub mod asf;
pub mod bvh;
pub mod bvh_read;
pub mod gltf;

use std::fmt;
use std::io::{BufReader, Read};

use flate2::bufread::MultiGzDecoder;
use std::path::{Path, PathBuf};

pub use amc::{
    DofLayout, format_number, parse_amc, read_amc, write_amc, write_amc_file, write_amc_file_with,
    write_amc_with,
};
pub use asf::{parse_asf, read_asf};
pub use bvh::{bvh_text, names_bvh, write_bvh};
pub use bvh_read::{looks_like_bvh, parse_bvh, read_bvh, rest_height_cm, unit_advice};

pub use gltf::{GltfContainer, write_gltf};

/// A motion file format, as an output's name asks for it: each has one
/// writer ([`MotionFormat::write`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotionFormat {
    /// AMC in a dof layout (needs an ASF skeleton).
    Amc(DofLayout),
    /// BVH: an ASF skeleton as joints in cm; a BVH skeleton in its own layout.
    Bvh,
    /// glTF 2.0, binary or JSON.
    Gltf(GltfContainer),
}

impl MotionFormat {
    /// The format a file name asks for: `.bvh`/`.bvh.gz` BVH, `.glb`/`.gltf`
    /// glTF, any other AMC in `layout` (gzip-compressed text for `.gz`).
    pub fn of_path(path: &Path, layout: DofLayout) -> MotionFormat {
        match (names_bvh(path), GltfContainer::of_path(path)) {
            (true, _) => MotionFormat::Bvh,
            (false, Some(container)) => MotionFormat::Gltf(container),
            (false, None) => MotionFormat::Amc(layout),
        }
    }

    /// The format an export name stands for (a spec's `exports = [...]`):
    /// `bvh`, `amc` (in `layout`), `glb` or `gltf`.
    pub fn of_name(name: &str, layout: DofLayout) -> Option<MotionFormat> {
        match name {
            "bvh" => Some(MotionFormat::Bvh),
            "amc" => Some(MotionFormat::Amc(layout)),
            "glb" => Some(MotionFormat::Gltf(GltfContainer::Binary)),
            "gltf" => Some(MotionFormat::Gltf(GltfContainer::Json)),
            _ => None,
        }
    }

    /// Every export name, for messages.
    pub const NAMES: [&'static str; 4] = ["bvh", "amc", "glb", "gltf"];

    /// Its short name (and a file's extension): `amc`, `bvh`, `glb` or `gltf`.
    pub fn name(self) -> &'static str {
        match self {
            MotionFormat::Amc(_) => "amc",
            MotionFormat::Bvh => "bvh",
            MotionFormat::Gltf(GltfContainer::Binary) => "glb",
            MotionFormat::Gltf(GltfContainer::Json) => "gltf",
        }
    }

    /// Writes `motion` on `skeleton` to `path` in this format, atomically.
    /// `slerp_keys`: the keyframes of a SLERP result, which glTF writes alone
    /// (the other formats write every frame).
    pub fn write(
        self,
        path: &Path,
        skeleton: &crate::Skeleton,
        motion: &crate::Motion,
        slerp_keys: Option<&[usize]>,
    ) -> Result<(), FormatError> {
        match self {
            MotionFormat::Amc(_) if skeleton.is_bvh() => Err(FormatError::File {
                path: path.to_path_buf(),
                message: "AMC holds motions of ASF skeletons only; write this BVH motion as .bvh, .glb or .gltf".to_string(),
            }),
            MotionFormat::Amc(layout) => write_amc_file_with(path, skeleton, motion, layout),
            MotionFormat::Bvh => write_bvh(path, skeleton, motion),
            MotionFormat::Gltf(container) => {
                write_gltf(path, container, skeleton, motion, slerp_keys)
            }
        }
    }
}

/// Writes a motion in the format its file name asks for ([`MotionFormat::of_path`]),
/// every frame.
pub fn write_motion_file(
    path: &Path,
    skeleton: &crate::Skeleton,
    motion: &crate::Motion,
    layout: DofLayout,
) -> Result<(), FormatError> {
    MotionFormat::of_path(path, layout).write(path, skeleton, motion, None)
}

/// A skeleton file as read: a BVH file is skeleton and motion in one; an ASF
/// file is a skeleton waiting for its AMC motion.
pub enum SkeletonFile {
    Bvh(crate::Skeleton, crate::Motion),
    Asf(crate::Skeleton),
}

/// Reads a skeleton file, BVH or ASF as its text says (a BVH file starts
/// with `HIERARCHY`; gzip found by its bytes). BVH lengths are in `unit`.
pub fn read_skeleton_file(
    path: &Path,
    unit: crate::skeleton::LengthUnit,
) -> Result<SkeletonFile, FormatError> {
    let text = read_text(path)?;
    match looks_like_bvh(&text) {
        true => {
            let (skeleton, motion) = parse_bvh(path, &text, unit.units())?;
            Ok(SkeletonFile::Bvh(skeleton, motion))
        }
        false => Ok(SkeletonFile::Asf(parse_asf(path, &text)?)),
    }
}

/// Reads a motion for `skeleton`: for a BVH skeleton a BVH file on the same
/// joints (the candidate of `compare`, an overlay), for an ASF one an AMC.
pub fn read_motion_for(
    path: &Path,
    skeleton: &crate::Skeleton,
    unit: crate::skeleton::LengthUnit,
) -> Result<crate::Motion, FormatError> {
    if !skeleton.is_bvh() {
        return read_amc(path, skeleton);
    }
    let (other, motion) = read_bvh(path, unit.units())?;
    let same = other.bone_count() == skeleton.bone_count()
        && other
            .bones()
            .iter()
            .zip(skeleton.bones())
            .all(|(a, b)| a.name == b.name && a.parent == b.parent && a.channels == b.channels)
        && other.end_sites.len() == skeleton.end_sites.len();
    if !same {
        return Err(FormatError::File {
            path: path.to_path_buf(),
            message: "its joints or channels differ from the input BVH's (a motion to compare or overlay must have the same hierarchy and channel layout)".to_string(),
        });
    }
    Ok(motion)
}

/// An error while reading or writing a skeleton or motion file.
///
/// Its `Display` form is `path:line: message` (or `path: message` where no
/// single line is to blame), the form compilers use, so editors can jump to it.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A line of the file is not what the format (or the skeleton) allows.
    #[error("{}:{line}: {message}", path.display())]
    Line {
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        message: String,
    },
    /// The file as a whole is wrong (for example it holds no frames).
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    /// An output that may not be written, or whose writing failed.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
}

impl FormatError {
    /// The file the error concerns.
    pub fn path(&self) -> &Path {
        match self {
            FormatError::Io { path, .. }
            | FormatError::Line { path, .. }
            | FormatError::File { path, .. } => path,
            FormatError::Output(error) => error.path(),
        }
    }

    /// The 1-based line the error points at, where there is one.
    pub fn line(&self) -> Option<usize> {
        match self {
            FormatError::Line { line, .. } => Some(*line),
            _ => None,
        }
    }
}

/// The first two bytes of every gzip stream (RFC 1952).
const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// Reads a whole text file, turning invalid UTF-8 into an error on its line.
/// Gzip data (recognised by its magic bytes, whatever the file is called) is
/// decompressed as it is read; line numbers are those of the decompressed text.
pub(crate) fn read_text(path: &Path) -> Result<String, FormatError> {
    text_from_bytes(path, read_file(path)?)
}

/// Reads a file's bytes, decompressing gzip data while it streams in.
pub fn read_file(path: &Path) -> Result<Vec<u8>, FormatError> {
    let io_error = |source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(io_error)?;
    crate::output::register_input(path);
    let size_hint = file.metadata().map(|m| m.len() as usize).unwrap_or(0);
    let mut head = [0u8; GZIP_MAGIC.len()];
    let head_len = read_up_to(&mut file, &mut head).map_err(io_error)?;
    let stream = (&head[..head_len]).chain(file);
    if head[..head_len] != GZIP_MAGIC {
        let mut bytes = Vec::with_capacity(size_hint);
        BufReader::with_capacity(1 << 16, stream)
            .read_to_end(&mut bytes)
            .map_err(io_error)?;
        return Ok(bytes);
    }
    // Text motion data compresses about 3:1; start with room for that.
    let mut bytes = Vec::with_capacity(size_hint.saturating_mul(4));
    MultiGzDecoder::new(BufReader::with_capacity(1 << 16, stream))
        .read_to_end(&mut bytes)
        .map_err(|error| gzip_error(path, error))?;
    Ok(bytes)
}

/// A data file's name without its folder, `.gz` and extension, for titles
/// and default names: `data/131_04-dance.amc.gz` gives `131_04-dance`.
pub fn file_label(path: &Path) -> Option<String> {
    let name = path.file_name()?.to_string_lossy();
    let name = match names_gzip(path) {
        true => &name[..name.len() - ".gz".len()],
        false => &name[..],
    };
    let stem = Path::new(name).file_stem()?.to_string_lossy().into_owned();
    Some(stem)
}

/// Whether a file name asks for gzip output (`.gz`, any case).
pub fn names_gzip(path: &Path) -> bool {
    path.extension()
        .is_some_and(|extension| extension.eq_ignore_ascii_case("gz"))
}

/// Reads until `buffer` is full or the stream ends (a pipe may deliver one
/// byte at a time); returns how many bytes were read.
fn read_up_to(reader: &mut impl Read, buffer: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buffer.len() {
        match reader.read(&mut buffer[filled..]) {
            Ok(0) => break,
            Ok(read) => filled += read,
            Err(error) if error.kind() == std::io::ErrorKind::Interrupted => {}
            Err(error) => return Err(error),
        }
    }
    Ok(filled)
}

/// A failed decompression: corrupt and truncated data get their own words.
fn gzip_error(path: &Path, error: std::io::Error) -> FormatError {
    let message = match error.kind() {
        std::io::ErrorKind::UnexpectedEof => {
            "the gzip data ends early (the file is truncated)".to_string()
        }
        std::io::ErrorKind::InvalidData | std::io::ErrorKind::InvalidInput => {
            format!("the gzip data is corrupt ({error})")
        }
        _ => {
            return FormatError::Io {
                path: path.to_path_buf(),
                source: error,
            };
        }
    };
    FormatError::File {
        path: path.to_path_buf(),
        message,
    }
}

/// Turns file bytes into text, or an error on the line of the first invalid
/// UTF-8 byte.
pub fn text_from_bytes(path: &Path, mut bytes: Vec<u8>) -> Result<String, FormatError> {
    // A UTF-8 byte-order mark (some Windows editors write one) is not content.
    if bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
        bytes.drain(..3);
    }
    String::from_utf8(bytes).map_err(|err| {
        let valid = err.utf8_error().valid_up_to();
        let bytes = err.as_bytes();
        let line = 1 + bytes[..valid].iter().filter(|&&b| b == b'\n').count();
        FormatError::Line {
            path: path.to_path_buf(),
            line,
            message: "the file is not text (invalid UTF-8 byte)".to_string(),
        }
    })
}

/// A line of a text file with its 1-based number, and the path for errors.
#[derive(Clone, Copy)]
pub(crate) struct SourceLine<'a> {
    pub path: &'a Path,
    pub number: usize,
    pub text: &'a str,
}

impl<'a> SourceLine<'a> {
    /// An error pointing at this line.
    pub fn error(&self, message: impl fmt::Display) -> FormatError {
        FormatError::Line {
            path: self.path.to_path_buf(),
            line: self.number,
            message: message.to_string(),
        }
    }

    /// Parses one number token of this line; `what` names it in the error.
    pub fn number(&self, token: &str, what: impl fmt::Display) -> Result<f64, FormatError> {
        match token.parse::<f64>() {
            Ok(value) if value.is_finite() => Ok(value),
            Ok(_) => Err(self.error(format_args!(
                "{what} must be a finite number, found '{token}'"
            ))),
            Err(_) => Err(self.error(format_args!("{what} must be a number, found '{token}'"))),
        }
    }
}

/// Splits a text into numbered lines with `#` comments and surrounding white
/// space removed, skipping lines that are then empty.
pub(crate) fn content_lines<'a>(
    path: &'a Path,
    text: &'a str,
) -> impl Iterator<Item = SourceLine<'a>> + 'a {
    content_lines_from(path, text, 1)
}

/// [`content_lines`] for a piece of a file whose first line is `first_line`.
pub(crate) fn content_lines_from<'a>(
    path: &'a Path,
    text: &'a str,
    first_line: usize,
) -> impl Iterator<Item = SourceLine<'a>> + 'a {
    text.lines().enumerate().filter_map(move |(index, raw)| {
        let without_comment = match raw.find('#') {
            Some(at) => &raw[..at],
            None => raw,
        };
        let trimmed = without_comment.trim();
        (!trimmed.is_empty()).then_some(SourceLine {
            path,
            number: first_line + index,
            text: trimmed,
        })
    })
}
