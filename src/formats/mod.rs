//! File formats: the Acclaim/CMU skeleton (`.asf`) and motion (`.amc`) files.
//!
//! This module owns reading text into typed values ([`crate::Skeleton`],
//! [`crate::Motion`]) and writing motions back (AMC, or BVH for other tools),
//! and the error type that says which file, which line and what was expected.
//! Every reader takes its text line by line from [`input`], which bounds
//! what a file can make the tool hold (a line, a decompressed size).

pub mod amc;
pub mod asf;
pub mod bvh;
pub mod bvh_read;
pub mod gltf;
pub mod input;

use std::path::{Path, PathBuf};

pub use amc::{
    DofLayout, format_number, parse_amc, read_amc, write_amc, write_amc_file, write_amc_file_with,
    write_amc_with,
};
pub use asf::{parse_asf, read_asf};
pub use bvh::{bvh_text, names_bvh, write_bvh};
pub use bvh_read::{looks_like_bvh, parse_bvh, read_bvh, rest_height_cm, unit_advice};
pub use input::{LineReader, SourceLine, quote, read_file};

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
        Self::all(layout)
            .into_iter()
            .find(|format| format.name() == name)
    }

    /// Every format (AMC in `layout`), in the order messages list them.
    pub fn all(layout: DofLayout) -> [MotionFormat; 4] {
        [
            MotionFormat::Bvh,
            MotionFormat::Amc(layout),
            MotionFormat::Gltf(GltfContainer::Binary),
            MotionFormat::Gltf(GltfContainer::Json),
        ]
    }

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

/// Reads a whole text file (bounded by the size cap, hashed as read, see
/// [`input`]), turning invalid UTF-8 into an error on its line. For BVH,
/// whose parser takes the text at once.
pub(crate) fn read_text(path: &Path) -> Result<String, FormatError> {
    text_from_bytes(path, read_file(path)?)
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
