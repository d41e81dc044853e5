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
pub mod input;

use std::path::{Path, PathBuf};

pub use amc::{
    DofLayout, format_number, parse_amc, read_amc, write_amc, write_amc_file, write_amc_file_with,
    write_amc_with,
};
pub use asf::{parse_asf, read_asf};
pub use bvh::{bvh_text, names_bvh, write_bvh};
pub use input::{LineReader, SourceLine, quote, read_file};

/// Writes a motion in the format its file name asks for: BVH for a name
/// ending in `.bvh` or `.bvh.gz`, AMC (the course's 3-dof layout) for any
/// other; gzip-compressed when the name ends in `.gz`.
pub fn write_motion_file(
    path: &Path,
    skeleton: &crate::Skeleton,
    motion: &crate::Motion,
    layout: DofLayout,
) -> Result<(), FormatError> {
    match names_bvh(path) {
        true => write_bvh(path, skeleton, motion),
        false => write_amc_file_with(path, skeleton, motion, layout),
    }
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
