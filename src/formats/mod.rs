//! File formats: the Acclaim/CMU skeleton (`.asf`) and motion (`.amc`) files.
//!
//! This module owns reading text into typed values ([`crate::Skeleton`],
//! [`crate::Motion`]) and writing motions back, and the error type that says
//! which file, which line and what was expected.

pub mod amc;
pub mod asf;

use std::fmt;
use std::path::{Path, PathBuf};

pub use amc::{format_number, parse_amc, read_amc, write_amc, write_amc_file};
pub use asf::{parse_asf, read_asf};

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
}

impl FormatError {
    /// The file the error concerns.
    pub fn path(&self) -> &Path {
        match self {
            FormatError::Io { path, .. }
            | FormatError::Line { path, .. }
            | FormatError::File { path, .. } => path,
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

/// Reads a whole text file, turning invalid UTF-8 into an error on its line.
pub(crate) fn read_text(path: &Path) -> Result<String, FormatError> {
    let bytes = std::fs::read(path).map_err(|source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    text_from_bytes(path, bytes)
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
