//! What is wrong with a spec, and where: [`SpecError`], and the locator
//! that turns a span of the spec's text into its line and column.

#[allow(unused_imports)]
use super::*;

/// A spec that cannot be used, with where in it (or in its data) the problem is.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A problem at a place in the spec.
    #[error("{}:{line}:{column}: {message}", path.display())]
    At {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    /// A data file the spec names is wrong.
    #[error("{}:{line}:{column}: in the file this names: {source}", path.display())]
    Data {
        path: PathBuf,
        line: usize,
        column: usize,
        #[source]
        source: FormatError,
    },
}

/// Line and column (1-based) of a byte offset in a text.
pub(super) fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rsplit('\n')
        .next()
        .map_or(0, |last| last.chars().count())
        + 1;
    (line, column)
}

pub(super) struct Locator<'a> {
    pub(super) path: &'a Path,
    pub(super) text: &'a str,
}

impl Locator<'_> {
    pub(super) fn at<T>(&self, spanned: &Spanned<T>, message: impl fmt::Display) -> SpecError {
        self.at_offset(spanned.span().start, message)
    }

    pub(super) fn at_offset(&self, offset: usize, message: impl fmt::Display) -> SpecError {
        let (line, column) = line_and_column(self.text, offset);
        SpecError::At {
            path: self.path.to_path_buf(),
            line,
            column,
            message: message.to_string(),
        }
    }
}
