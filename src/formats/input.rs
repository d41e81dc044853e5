//! Reading an input file, bounded: every reader (ASF, AMC, BVH) takes its
//! text from here, line by line, and never holds more than one line.
//!
//! - **Gzip** data (recognised by its magic bytes, whatever the file is
//!   called) is decompressed as it streams in; line numbers are those of the
//!   decompressed text.
//! - **Lines** are at most [`MAX_LINE_BYTES`] long: no skeleton or motion
//!   file has such a line, and a longer one (a file of zeros, `/dev/zero`) is
//!   an error on its line that quotes its first characters only
//!   ([`quote`]), never a 50 MB message.
//! - **Size cap.** An input may hold at most [`max_input_size`] bytes once
//!   decompressed (2 GiB unless raised with the global `--max-input-size`
//!   option or the `MOCAP_INTERP_MAX_INPUT_SIZE` variable): a gzip bomb is an
//!   error that states the cap, not an allocation failure.
//! - **Text.** Invalid UTF-8 is an error on its line; a UTF-8 byte-order
//!   mark is not content; a line's `\r\n` ending is a line ending.
//! - **Hashes.** When [`record_input_hashes`] is on (a `report` run), the
//!   file's bytes are hashed (SHA-256) as they are read, so the reuse key
//!   ([`crate::reuse`]) is made from the bytes that were parsed, never from
//!   a second read (a FIFO gives its bytes once).
//! - **Non-regular files** (a FIFO, a character device) are read once per
//!   run: a second read of the same one is refused, because it would not
//!   give the same bytes.

use std::collections::{HashMap, HashSet};
use std::fmt;
use std::io::{BufRead, BufReader, Cursor, Read};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

use flate2::bufread::MultiGzDecoder;
use sha2::{Digest, Sha256};

use super::FormatError;

/// The longest line (bytes, without its line ending) any reader accepts.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// The decompressed size an input may have unless raised (2 GiB).
pub const DEFAULT_MAX_INPUT_SIZE: u64 = 2 << 30;

/// The environment variable that raises (or lowers) the size cap.
pub const MAX_INPUT_SIZE_VARIABLE: &str = "MOCAP_INTERP_MAX_INPUT_SIZE";

/// Characters of a bad token an error message quotes.
pub const QUOTED_CHARACTERS: usize = 60;

/// The first two bytes of every gzip stream (RFC 1952).
const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// The cap set by [`set_max_input_size`]; 0: not set.
static MAX_INPUT_SIZE: AtomicU64 = AtomicU64::new(0);

/// Whether inputs are hashed as they are read.
static RECORD_HASHES: AtomicBool = AtomicBool::new(false);

/// Sets the size cap (bytes, decompressed) for the rest of the run.
pub fn set_max_input_size(bytes: u64) {
    MAX_INPUT_SIZE.store(bytes.max(1), Ordering::Relaxed);
}

/// The size cap: as set, else from [`MAX_INPUT_SIZE_VARIABLE`], else
/// [`DEFAULT_MAX_INPUT_SIZE`]. (An unreadable variable is reported by the
/// command line before anything is read; here it counts as unset.)
pub fn max_input_size() -> u64 {
    match MAX_INPUT_SIZE.load(Ordering::Relaxed) {
        0 => std::env::var(MAX_INPUT_SIZE_VARIABLE)
            .ok()
            .and_then(|text| parse_size(&text).ok())
            .unwrap_or(DEFAULT_MAX_INPUT_SIZE),
        set => set,
    }
}

/// Reads a size: a whole number of bytes with an optional unit, `K`/`KiB`,
/// `M`/`MiB`, `G`/`GiB`, `T`/`TiB` (powers of 1024; any case), e.g. `4GiB`,
/// `500M`, `1000000`.
pub fn parse_size(text: &str) -> Result<u64, String> {
    let text = text.trim();
    let digits = text
        .find(|c: char| !c.is_ascii_digit())
        .unwrap_or(text.len());
    let (number, unit) = text.split_at(digits);
    let shift = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 0,
        "k" | "kib" => 10,
        "m" | "mib" => 20,
        "g" | "gib" => 30,
        "t" | "tib" => 40,
        _ => {
            return Err(format!(
                "'{}' is not a size (such as 4GiB, 500M or 1000000)",
                quote(text)
            ));
        }
    };
    let number: u64 = number.parse().map_err(|_| {
        format!(
            "'{}' is not a size (such as 4GiB, 500M or 1000000)",
            quote(text)
        )
    })?;
    match number.checked_mul(1 << shift) {
        Some(0) => Err("the size must be above 0".to_string()),
        Some(bytes) => Ok(bytes),
        None => Err(format!("'{}' is too large", quote(text))),
    }
}

/// A size for messages: `2 GiB`, `512 MiB`, `1000 bytes`.
pub fn describe_size(bytes: u64) -> String {
    for (shift, unit) in [(40, "TiB"), (30, "GiB"), (20, "MiB"), (10, "KiB")] {
        if bytes >= 1 << shift && bytes.is_multiple_of(1 << shift) {
            return format!("{} {unit}", bytes >> shift);
        }
    }
    format!("{bytes} bytes")
}

/// At most [`QUOTED_CHARACTERS`] characters of `text`, with `…` where cut.
pub fn quote(text: &str) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(QUOTED_CHARACTERS) {
        Some((at, _)) => format!("{}…", &text[..at]).into(),
        None => text.into(),
    }
}

/// Turns on hashing of every input as it is read (for reuse keys).
pub fn record_input_hashes() {
    RECORD_HASHES.store(true, Ordering::Relaxed);
}

/// The SHA-256 (hex) of the bytes read from `path` (as given), if it was
/// read to its end with hashing on.
pub fn input_hash(path: &Path) -> Option<String> {
    hashes().get(path).cloned()
}

fn hashes() -> MutexGuard<'static, HashMap<PathBuf, String>> {
    static HASHES: OnceLock<Mutex<HashMap<PathBuf, String>>> = OnceLock::new();
    HASHES
        .get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Non-regular files opened so far (by resolved path).
fn special_files_read() -> MutexGuard<'static, HashSet<PathBuf>> {
    static READ: OnceLock<Mutex<HashSet<PathBuf>>> = OnceLock::new();
    READ.get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Where the text comes from.
enum Source<'a> {
    File {
        text: Box<dyn BufRead + Send>,
        /// The hasher, shared with the stream (taken at the end).
        hasher: Arc<Mutex<Option<Sha256>>>,
        gzip: bool,
    },
    Text(&'a [u8]),
}

/// A line of a text file with its 1-based number, and the path for errors.
#[derive(Clone, Copy)]
pub struct SourceLine<'a> {
    pub path: &'a Path,
    pub number: usize,
    pub text: &'a str,
}

impl SourceLine<'_> {
    /// An error pointing at this line.
    pub fn error(&self, message: impl fmt::Display) -> FormatError {
        FormatError::Line {
            path: self.path.to_path_buf(),
            line: self.number,
            message: message.to_string(),
        }
    }

    /// Parses one number token of this line; `what` names it in the error,
    /// which quotes at most [`QUOTED_CHARACTERS`] of the token.
    pub fn number(&self, token: &str, what: impl fmt::Display) -> Result<f64, FormatError> {
        match token.parse::<f64>() {
            Ok(value) if value.is_finite() => Ok(value),
            Ok(_) => Err(self.error(format_args!(
                "{what} must be a finite number, found '{}'",
                quote(token)
            ))),
            Err(_) => Err(self.error(format_args!(
                "{what} must be a number, found '{}'",
                quote(token)
            ))),
        }
    }
}

/// An input's text, one line at a time, bounded (see the module docs).
///
/// ```no_run
/// # fn main() -> Result<(), mocap_interp::formats::FormatError> {
/// use mocap_interp::formats::LineReader;
/// let mut lines = LineReader::open(std::path::Path::new("data/09-run.asf.gz"))?;
/// while let Some(line) = lines.next_content_line()? {
///     println!("{}: {}", line.number, line.text);
/// }
/// lines.finish();
/// # Ok(()) }
/// ```
pub struct LineReader<'a> {
    path: PathBuf,
    source: Source<'a>,
    /// The current line's bytes.
    line: Vec<u8>,
    /// The current line's number (0 before the first).
    number: usize,
    /// Decompressed bytes read so far.
    read: u64,
    cap: u64,
    at_end: bool,
    /// What was wrong with the gzip data, once a read found out.
    damage: Option<String>,
}

/// A hasher shared between the stream that feeds it and the reader.
struct SharedHasher<R> {
    inner: R,
    hasher: Arc<Mutex<Option<Sha256>>>,
}

impl<R: Read> Read for SharedHasher<R> {
    fn read(&mut self, buffer: &mut [u8]) -> std::io::Result<usize> {
        let read = self.inner.read(buffer)?;
        if let Some(hasher) = self
            .hasher
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .as_mut()
        {
            hasher.update(&buffer[..read]);
        }
        Ok(read)
    }
}

impl<'a> LineReader<'a> {
    /// Opens a file for reading (it becomes an input of the run,
    /// [`crate::output::register_input`]).
    pub fn open(path: &Path) -> Result<LineReader<'static>, FormatError> {
        let io_error = |source| FormatError::Io {
            path: path.to_path_buf(),
            source,
        };
        // Before opening: opening a FIFO a second time would wait for a
        // writer that never comes.
        refuse_second_read(path)?;
        let file = std::fs::File::open(path).map_err(io_error)?;
        crate::output::register_input(path);
        let hasher = Arc::new(Mutex::new(
            RECORD_HASHES.load(Ordering::Relaxed).then(Sha256::new),
        ));
        let mut file = SharedHasher {
            inner: file,
            hasher: hasher.clone(),
        };
        let mut head = vec![0u8; GZIP_MAGIC.len()];
        let head_len = read_up_to(&mut file, &mut head).map_err(io_error)?;
        head.truncate(head_len);
        let gzip = head == GZIP_MAGIC;
        let raw = BufReader::with_capacity(1 << 16, Cursor::new(head).chain(file));
        let text: Box<dyn BufRead + Send> = match gzip {
            true => Box::new(BufReader::with_capacity(1 << 16, MultiGzDecoder::new(raw))),
            false => Box::new(raw),
        };
        Ok(LineReader {
            path: path.to_path_buf(),
            source: Source::File { text, hasher, gzip },
            line: Vec::new(),
            number: 0,
            read: 0,
            cap: max_input_size(),
            at_end: false,
            damage: None,
        })
    }

    /// Reads text already in memory; `path` names it in errors.
    pub fn from_text(path: &Path, text: &'a str) -> LineReader<'a> {
        LineReader {
            path: path.to_path_buf(),
            source: Source::Text(text.as_bytes()),
            line: Vec::new(),
            number: 0,
            read: 0,
            cap: u64::MAX,
            at_end: false,
            damage: None,
        }
    }

    /// The file being read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The number of the line [`LineReader::next_line`] returned last.
    pub fn line_number(&self) -> usize {
        self.number
    }

    /// The next line without its line ending, with its 1-based number;
    /// `None` at the end of the file.
    pub fn next_line(&mut self) -> Result<Option<SourceLine<'_>>, FormatError> {
        if !self.fill_line()? {
            return Ok(None);
        }
        let text = std::str::from_utf8(self.current_bytes()).map_err(|_| FormatError::Line {
            path: self.path.clone(),
            line: self.number,
            message: "the file is not text (invalid UTF-8 byte)".to_string(),
        })?;
        Ok(Some(SourceLine {
            path: &self.path,
            number: self.number,
            text,
        }))
    }

    /// The next line that has content once its `#` comment and surrounding
    /// white space are removed (that is what its text holds).
    pub fn next_content_line(&mut self) -> Result<Option<SourceLine<'_>>, FormatError> {
        loop {
            // Checked first, then borrowed again: the borrow checker cannot
            // yet return a borrow from one pass of a loop.
            match self.next_line()? {
                None => return Ok(None),
                Some(line) if content(line.text).is_empty() => continue,
                Some(_) => break,
            }
        }
        let text = std::str::from_utf8(self.current_bytes()).expect("checked by next_line");
        Ok(Some(SourceLine {
            path: &self.path,
            number: self.number,
            text: content(text),
        }))
    }

    fn current_bytes(&self) -> &[u8] {
        let mut bytes = &self.line[..];
        if self.number == 1 && bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
            bytes = &bytes[3..];
        }
        bytes.strip_suffix(b"\r").unwrap_or(bytes)
    }

    /// The error to report for `error`, met while parsing this reader's
    /// text: in gzip data, damage makes garbage before the decoder notices
    /// it, so the rest of the stream is checked and a corrupt or truncated
    /// stream is the error instead (the cap still bounds the check).
    pub fn explain(&mut self, error: FormatError) -> FormatError {
        if let Some(message) = &self.damage {
            return FormatError::File {
                path: self.path.clone(),
                message: message.clone(),
            };
        }
        let Source::File {
            text, gzip: true, ..
        } = &mut self.source
        else {
            return error;
        };
        if matches!(error, FormatError::Io { .. }) || self.at_end {
            return error;
        }
        loop {
            let used = match text.fill_buf() {
                Ok([]) => return error,
                Ok(available) => available.len(),
                Err(problem) if problem.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(problem) => return read_error(&self.path, problem, true),
            };
            text.consume(used);
            self.read += used as u64;
            if self.read > self.cap {
                return error;
            }
        }
    }

    /// Ends the reading: where the whole file was read with hashing on, its
    /// hash is kept for [`input_hash`].
    pub fn finish(self) {
        if let Source::File { hasher, .. } = self.source
            && self.at_end
            && let Some(hasher) = hasher
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner())
                .take()
        {
            hashes().insert(self.path, format!("{:x}", hasher.finalize()));
        }
    }

    /// Reads the next line's bytes into `self.line`; false at the end.
    fn fill_line(&mut self) -> Result<bool, FormatError> {
        self.line.clear();
        if self.at_end {
            return Ok(false);
        }
        let mut found_any = false;
        loop {
            let (available, gzip) = match &mut self.source {
                Source::Text(text) => (Ok(*text), false),
                Source::File { text, gzip, .. } => (text.fill_buf(), *gzip),
            };
            let available = match available {
                Ok(available) => available,
                Err(error) if error.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(error) => {
                    let error = read_error(&self.path, error, gzip);
                    if let FormatError::File { message, .. } = &error {
                        self.damage = Some(message.clone());
                    }
                    return Err(error);
                }
            };
            if available.is_empty() {
                self.at_end = true;
                if found_any {
                    self.number += 1;
                }
                return Ok(found_any);
            }
            found_any = true;
            let (used, complete) = match available.iter().position(|&byte| byte == b'\n') {
                Some(at) => (at + 1, true),
                None => (available.len(), false),
            };
            let content = &available[..used - usize::from(complete)];
            let too_long = self.line.len() + content.len() > MAX_LINE_BYTES;
            if too_long {
                let room = MAX_LINE_BYTES - self.line.len();
                self.line.extend_from_slice(&content[..room.min(256)]);
            } else {
                self.line.extend_from_slice(content);
            }
            self.consume(used);
            self.read += used as u64;
            if too_long {
                return Err(self.line_too_long());
            }
            if self.read > self.cap {
                return Err(self.over_cap());
            }
            if complete {
                self.number += 1;
                return Ok(true);
            }
        }
    }

    fn consume(&mut self, used: usize) {
        match &mut self.source {
            Source::Text(text) => *text = &text[used..],
            Source::File { text, .. } => text.consume(used),
        }
    }

    fn line_too_long(&self) -> FormatError {
        let start = &self.line[..self.line.len().min(256)];
        let begins = match start.iter().all(|&byte| byte == 0) {
            true => "it holds zero bytes: this is not a text file".to_string(),
            false => format!("it begins '{}'", quote(&String::from_utf8_lossy(start))),
        };
        FormatError::Line {
            path: self.path.clone(),
            line: self.number + 1,
            message: format!(
                "the line is longer than {}, which no skeleton or motion file has ({begins})",
                describe_size(MAX_LINE_BYTES as u64),
            ),
        }
    }

    fn over_cap(&self) -> FormatError {
        FormatError::File {
            path: self.path.clone(),
            message: format!(
                "holds more than {} (decompressed), the most mocap-interp reads from one input; \
                 raise the cap with --max-input-size SIZE or {MAX_INPUT_SIZE_VARIABLE}=SIZE",
                describe_size(self.cap)
            ),
        }
    }
}

/// Splits a text (a piece of a file whose first line is `first_line`) into
/// numbered lines with `#` comments and surrounding white space removed,
/// skipping lines that are then empty.
pub(crate) fn content_lines_from<'a>(
    path: &'a Path,
    text: &'a str,
    first_line: usize,
) -> impl Iterator<Item = SourceLine<'a>> + 'a {
    text.lines().enumerate().filter_map(move |(index, raw)| {
        let text = content(raw);
        (!text.is_empty()).then_some(SourceLine {
            path,
            number: first_line + index,
            text,
        })
    })
}

/// A line's content: without its `#` comment and surrounding white space.
fn content(line: &str) -> &str {
    match line.find('#') {
        Some(at) => &line[..at],
        None => line,
    }
    .trim()
}

/// Refuses a second read of one FIFO or device: it would not give the
/// same bytes again (or block).
fn refuse_second_read(path: &Path) -> Result<(), FormatError> {
    // A path that cannot be examined is left to the open, which names why.
    let regular = std::fs::metadata(path).map_or(true, |meta| meta.is_file());
    if regular {
        return Ok(());
    }
    let resolved = crate::output::resolve(path).unwrap_or_else(|_| path.to_path_buf());
    if !special_files_read().insert(resolved) {
        return Err(FormatError::File {
            path: path.to_path_buf(),
            message: "is not a regular file (a FIFO or device) and is read a second time here, \
                      which would not give the same bytes; give a regular file"
                .to_string(),
        });
    }
    Ok(())
}

/// Reads a file's bytes, decompressing gzip data while it streams in, up to
/// the size cap.
pub fn read_file(path: &Path) -> Result<Vec<u8>, FormatError> {
    let mut reader = LineReader::open(path)?;
    let mut bytes = Vec::new();
    while reader.fill_line_raw(&mut bytes)? {}
    reader.finish();
    Ok(bytes)
}

impl LineReader<'_> {
    /// Appends the next chunk of bytes (lines and their endings, unchecked)
    /// to `bytes`; false at the end.
    fn fill_line_raw(&mut self, bytes: &mut Vec<u8>) -> Result<bool, FormatError> {
        let Source::File { text, gzip, .. } = &mut self.source else {
            unreachable!("read_file reads files");
        };
        let available = match text.fill_buf() {
            Ok(available) => available,
            Err(error) if error.kind() == std::io::ErrorKind::Interrupted => return Ok(true),
            Err(error) => return Err(read_error(&self.path, error, *gzip)),
        };
        if available.is_empty() {
            self.at_end = true;
            return Ok(false);
        }
        let used = available.len();
        bytes.extend_from_slice(available);
        text.consume(used);
        self.read += used as u64;
        if self.read > self.cap {
            return Err(self.over_cap());
        }
        Ok(true)
    }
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

/// A failed read: for gzip data, corrupt and truncated data get their own
/// words.
fn read_error(path: &Path, error: std::io::Error, gzip: bool) -> FormatError {
    let message = match error.kind() {
        std::io::ErrorKind::UnexpectedEof if gzip => {
            "the gzip data ends early (the file is truncated)".to_string()
        }
        std::io::ErrorKind::InvalidData | std::io::ErrorKind::InvalidInput if gzip => {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_and_print_in_powers_of_1024() {
        assert_eq!(parse_size("2GiB"), Ok(2 << 30));
        assert_eq!(parse_size("500m"), Ok(500 << 20));
        assert_eq!(parse_size("1000000"), Ok(1_000_000));
        assert!(parse_size("0").is_err() && parse_size("2 GB!").is_err());
        assert!(parse_size("99999999999T").is_err());
        assert_eq!(describe_size(DEFAULT_MAX_INPUT_SIZE), "2 GiB");
        assert_eq!(describe_size(1000), "1000 bytes");
    }

    #[test]
    fn a_quote_keeps_sixty_characters() {
        assert_eq!(quote("short"), "short");
        let long = "é".repeat(100);
        assert_eq!(quote(&long), format!("{}…", "é".repeat(QUOTED_CHARACTERS)));
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_read_once_and_a_second_read_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe.amc");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let writer = {
            let fifo = fifo.clone();
            std::thread::spawn(move || {
                use std::io::Write;
                let mut pipe = std::fs::OpenOptions::new().write(true).open(fifo).unwrap();
                pipe.write_all(b"line one\nline two\n").unwrap();
            })
        };
        let mut lines = LineReader::open(&fifo).unwrap();
        assert_eq!(lines.next_line().unwrap().unwrap().text, "line one");
        assert_eq!(lines.next_line().unwrap().unwrap().text, "line two");
        assert!(lines.next_line().unwrap().is_none());
        lines.finish();
        writer.join().unwrap();
        let error = LineReader::open(&fifo).err().expect("refused").to_string();
        assert!(error.contains("is not a regular file"), "{error}");
    }
}
