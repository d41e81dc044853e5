//! The one place that writes outputs, and what it promises about the user's
//! files (README: "What mocap-interp promises about your files").
//!
//! - **Inputs.** Every file the run reads ([`crate::formats::read_file`],
//!   [`crate::spec::Spec::load`]) or names as an input ([`register_input`])
//!   is an input. No output may be an input or replace one, under any
//!   spelling: an output path is resolved lexically and physically (`..`
//!   through missing folders, symlinked folders and files) before any folder
//!   is created, and an existing output is compared by device and inode too
//!   (hard links, case-insensitive file systems).
//! - **Atomic files.** A regular file is written to a temporary file in its
//!   folder and renamed over the destination once complete; an existing file
//!   keeps its mode. A symlinked output is written through: its final target
//!   is replaced atomically and the link stays. A character device or FIFO is
//!   written into directly (`-o /dev/null` works) and never replaced; a
//!   folder, block device or socket is refused.
//! - **Folders.** A folder output (a video's frames) is built under a
//!   temporary name and swapped in once complete. It replaces an existing
//!   folder only if that holds nothing but files the tool itself names there
//!   (frame PNGs): mocap-interp replaces exactly the paths it names as
//!   outputs and never deletes or changes any other file.
//! - **Hashes of what is written.** With [`record_written_hashes`] on (a
//!   `report` run), each file's size and SHA-256 are taken from its
//!   temporary file, complete, before it is renamed into place (a folder's
//!   files before the folder is swapped in), so the reuse manifest
//!   ([`crate::reuse`]) records what this run wrote, never what is on disk
//!   later ([`written_hash`]).
//! - **Temporary names** are `.mocap-interp-<pid>-<6 letters>.tmp` (files)
//!   and `.mocap-interp-<pid>-<6 letters>.partial` (folders): a fixed length
//!   whatever the output's name, so a name that fits the file system fits
//!   here. They are removed on error and on SIGINT/SIGTERM
//!   ([`remove_temporaries_on_signals`]), and those of a killed run (their
//!   process is gone) by the next run that writes into the same folder.

use std::collections::{HashMap, HashSet};
use std::fs::{File, Metadata, OpenOptions, Permissions};
use std::io::{BufWriter, Write};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard, OnceLock};

/// The longest file name (in bytes) the file systems we write to accept.
pub const LONGEST_FILE_NAME: usize = 255;

/// The prefix of every temporary name; user files never have it with a pid.
const TEMPORARY_PREFIX: &str = ".mocap-interp-";
const TEMPORARY_FILE_SUFFIX: &str = ".tmp";
const TEMPORARY_FOLDER_SUFFIX: &str = ".partial";
/// Random letters in a temporary name.
const RANDOM_LETTERS: usize = 6;

/// An output that cannot be written, or whose writing failed.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output is (or would replace) an input of the run.
    #[error("the output {} is the input {}; inputs are never overwritten", output.display(), input.display())]
    IsInput { output: PathBuf, input: PathBuf },
    /// The output exists and is something mocap-interp does not replace.
    #[error("{}: {reason}", path.display())]
    Refused { path: PathBuf, reason: String },
    /// The file system said no.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The run was interrupted (SIGINT or SIGTERM) while writing.
    #[error("{}: the run is being interrupted", path.display())]
    Interrupted { path: PathBuf },
}

impl OutputError {
    /// The output the error concerns.
    pub fn path(&self) -> &Path {
        match self {
            OutputError::IsInput { output, .. } => output,
            OutputError::Refused { path, .. }
            | OutputError::Io { path, .. }
            | OutputError::Interrupted { path } => path,
        }
    }
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

// ---------------------------------------------------------------- inputs

/// An input of the run: where it physically is, and its identity on disk.
#[derive(Clone, Debug)]
struct Input {
    given: PathBuf,
    resolved: PathBuf,
    identity: Option<Identity>,
}

impl Input {
    /// Whether the input's file is still where it was read, as the same
    /// file: once it is deleted, its inode may be reused by an unrelated
    /// file (a long-lived process, such as the test suite, outlives inputs).
    fn is_still_there(&self) -> bool {
        let now = std::fs::metadata(&self.resolved)
            .ok()
            .and_then(|meta| identity(&meta));
        now.is_some() && now == self.identity
    }
}

/// Device and inode: the same file under any name.
type Identity = (u64, u64);

fn identity(metadata: &Metadata) -> Option<Identity> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        Some((metadata.dev(), metadata.ino()))
    }
    #[cfg(not(unix))]
    {
        let _ = metadata;
        None
    }
}

fn inputs() -> MutexGuard<'static, Vec<Input>> {
    static INPUTS: OnceLock<Mutex<Vec<Input>>> = OnceLock::new();
    INPUTS
        .get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Declares `path` an input of this run: no output may be it or replace it.
pub fn register_input(path: &Path) {
    let identity = std::fs::metadata(path)
        .ok()
        .and_then(|meta| identity(&meta));
    let resolved = resolve(path).unwrap_or_else(|_| path.to_path_buf());
    let mut inputs = inputs();
    let known = inputs
        .iter()
        .any(|input| input.resolved == resolved && input.identity == identity);
    if !known {
        inputs.push(Input {
            given: path.to_path_buf(),
            resolved,
            identity,
        });
    }
}

/// The input `resolved` (or the file `existing`) is, or lies inside, if any.
fn input_at(resolved: &Path, existing: Option<&Metadata>, inside: bool) -> Option<PathBuf> {
    let identity = existing.and_then(identity);
    inputs()
        .iter()
        .find(|input| {
            input.resolved == resolved
                || (inside && input.resolved.starts_with(resolved))
                || (identity.is_some() && input.identity == identity && input.is_still_there())
        })
        .map(|input| input.given.clone())
}

// ------------------------------------------------- hashes of what is written

/// Whether files written are hashed before they are committed.
static RECORD_WRITTEN: AtomicBool = AtomicBool::new(false);

/// Size and SHA-256 (hex) of a written file.
pub type WrittenHash = (u64, String);

/// Files written this run (by where their bytes physically went), hashed.
fn written() -> MutexGuard<'static, HashMap<PathBuf, WrittenHash>> {
    static WRITTEN: OnceLock<Mutex<HashMap<PathBuf, WrittenHash>>> = OnceLock::new();
    WRITTEN
        .get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Turns on hashing of every file written, before it is committed.
pub fn record_written_hashes() {
    RECORD_WRITTEN.store(true, Ordering::Relaxed);
}

/// The size and SHA-256 of `path` as this run wrote it (hashed before it was
/// committed), if it did with hashing on.
pub fn written_hash(path: &Path) -> Option<WrittenHash> {
    let resolved = resolve(path).ok()?;
    written().get(&resolved).cloned()
}

/// Hashes a complete temporary file, to be recorded under `destination`.
/// A file's size and SHA-256 (hex), read in 64 KiB pieces.
pub fn hash_file(path: &Path) -> std::io::Result<WrittenHash> {
    use sha2::{Digest, Sha256};
    use std::io::Read;
    let mut file = File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buffer = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let read = file.read(&mut buffer)?;
        if read == 0 {
            break;
        }
        hasher.update(&buffer[..read]);
        bytes += read as u64;
    }
    Ok((bytes, format!("{:x}", hasher.finalize())))
}

/// Moves the hashes of files written under `from` to the same names
/// under `to` (a folder swapped in).
fn move_written_hashes(from: &Path, to: &Path) {
    let mut written = written();
    let moved: Vec<PathBuf> = written
        .keys()
        .filter(|path| path.starts_with(from))
        .cloned()
        .collect();
    for path in moved {
        let hash = written.remove(&path).expect("listed above");
        let name = path.strip_prefix(from).expect("listed under it");
        written.insert(to.join(name), hash);
    }
}

// ------------------------------------------------------------ resolving

/// Symlinks followed while resolving one path (as the kernel's limit).
const LONGEST_SYMLINK_CHAIN: usize = 40;

/// Where `path` physically leads: absolute, without `.`, `..` or symlinks,
/// also where its tail does not exist yet (`missing/..` is what creating
/// `missing` and going back up gives). A dangling symlink resolves to the
/// path it points at.
pub fn resolve(path: &Path) -> Result<PathBuf, OutputError> {
    let start = std::env::current_dir().map_err(io_error(path))?;
    let mut followed = 0;
    resolve_from(start, path, &mut followed)
}

fn resolve_from(
    mut current: PathBuf,
    path: &Path,
    followed: &mut usize,
) -> Result<PathBuf, OutputError> {
    for component in path.components() {
        match component {
            Component::Prefix(_) | Component::RootDir => {
                current = PathBuf::from(component.as_os_str())
            }
            Component::CurDir => {}
            Component::ParentDir => {
                current.pop();
            }
            Component::Normal(name) => {
                let next = current.join(name);
                match std::fs::symlink_metadata(&next) {
                    Ok(meta) if meta.file_type().is_symlink() => {
                        *followed += 1;
                        if *followed > LONGEST_SYMLINK_CHAIN {
                            return Err(OutputError::Refused {
                                path: path.to_path_buf(),
                                reason: "too many levels of symbolic links".to_string(),
                            });
                        }
                        let target = std::fs::read_link(&next).map_err(io_error(&next))?;
                        current = resolve_from(current, &target, followed)?;
                    }
                    _ => current = next,
                }
            }
        }
    }
    Ok(current)
}

// --------------------------------------------------------- checking files

/// What is at an output path now.
#[derive(Debug)]
enum Existing {
    Nothing,
    /// A regular file, replaced atomically, keeping this mode.
    Regular(Permissions),
    /// A character device or FIFO, written into.
    Special,
}

/// A checked output file: where it physically goes and what is there.
#[derive(Debug)]
pub struct Destination {
    requested: PathBuf,
    resolved: PathBuf,
    existing: Existing,
}

/// Checks that `path` may be written, before anything is created.
pub fn check_file(path: &Path) -> Result<Destination, OutputError> {
    let resolved = resolve(path)?;
    // What the OS opens: also where a "magic" link such as /dev/stdout
    // points at a pipe that has no path.
    let metadata = std::fs::metadata(&resolved)
        .or_else(|_| std::fs::metadata(path))
        .ok();
    if let Some(input) = input_at(&resolved, metadata.as_ref(), false) {
        return Err(OutputError::IsInput {
            output: path.to_path_buf(),
            input,
        });
    }
    let refuse = |reason: &str| OutputError::Refused {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    };
    let existing = match &metadata {
        None => Existing::Nothing,
        Some(meta) if meta.is_file() => Existing::Regular(meta.permissions()),
        Some(meta) if meta.is_dir() => {
            return Err(refuse("is a folder; give a file name for the output"));
        }
        Some(meta) => special_kind(meta).ok_or_else(|| {
            refuse("is a block device or socket; mocap-interp writes only files, character devices and FIFOs")
        })?,
    };
    Ok(Destination {
        requested: path.to_path_buf(),
        resolved,
        existing,
    })
}

#[cfg(unix)]
fn special_kind(meta: &Metadata) -> Option<Existing> {
    use std::os::unix::fs::FileTypeExt;
    let kind = meta.file_type();
    (kind.is_char_device() || kind.is_fifo()).then_some(Existing::Special)
}

#[cfg(not(unix))]
fn special_kind(_meta: &Metadata) -> Option<Existing> {
    None
}

/// Writes a file atomically with `fill` (see the module docs for what
/// happens to an existing file, a symlink or a special file), creating
/// missing parent folders only once the path is checked.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<&mut File>) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    check_file(path)?.write(fill)
}

/// Writes bytes to a file atomically.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomically(path, |out| out.write_all(bytes))
}

/// Writes `bytes` like [`write_bytes_atomically`], unless the file already
/// holds exactly these bytes (then it is left as it is, modification time
/// included); whether it wrote.
pub fn write_bytes_if_changed(path: &Path, bytes: &[u8]) -> Result<bool, OutputError> {
    if std::fs::read(path).is_ok_and(|existing| existing == bytes) {
        return Ok(false);
    }
    write_bytes_atomically(path, bytes)?;
    Ok(true)
}

impl Destination {
    /// Where the bytes physically go (a symlink's final target).
    pub fn resolved(&self) -> &Path {
        &self.resolved
    }

    /// Writes the checked output with `fill`.
    pub fn write(
        self,
        fill: impl FnOnce(&mut BufWriter<&mut File>) -> std::io::Result<()>,
    ) -> Result<(), OutputError> {
        if let Existing::Special = self.existing {
            let mut file = OpenOptions::new()
                .write(true)
                .open(&self.requested)
                .map_err(io_error(&self.requested))?;
            return fill_and_flush(&mut file, fill).map_err(io_error(&self.requested));
        }
        let folder = self
            .resolved
            .parent()
            .unwrap_or(Path::new("/"))
            .to_path_buf();
        let mut temporary = self.temporary_file(&folder)?;
        let filled = fill_and_flush(temporary.as_file_mut(), fill).and_then(|()| {
            match RECORD_WRITTEN.load(Ordering::Relaxed) {
                true => hash_file(temporary.path()).map(Some),
                false => Ok(None),
            }
        });
        // Under the lock, so that a signal finds the file either registered
        // or gone (removed here, or renamed into place complete).
        let mut live = live();
        live.files.remove(temporary.path());
        let hash = match filled {
            Ok(hash) => hash,
            Err(error) => {
                drop(temporary);
                return Err(io_error(&self.requested)(error));
            }
        };
        temporary
            .persist(&self.resolved)
            .map_err(|error| io_error(&self.requested)(error.error))?;
        if let Some(hash) = hash {
            written().insert(self.resolved.clone(), hash);
        }
        Ok(())
    }

    /// A registered temporary file in `folder`, with the mode the output
    /// will have (an existing file's, or what the umask gives a new one).
    fn temporary_file(&self, folder: &Path) -> Result<tempfile::NamedTempFile, OutputError> {
        let mut live = live();
        if live.stopping {
            return Err(OutputError::Interrupted {
                path: self.requested.clone(),
            });
        }
        std::fs::create_dir_all(folder).map_err(io_error(folder))?;
        remove_stale_temporaries(folder);
        let prefix = temporary_prefix();
        let mut builder = temporary_builder(&prefix, TEMPORARY_FILE_SUFFIX);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            // Like File::create: 0666 less the umask (not tempfile's 0600).
            builder.permissions(Permissions::from_mode(0o666));
        }
        let temporary = builder
            .tempfile_in(folder)
            .map_err(io_error(&self.requested))?;
        if let Existing::Regular(permissions) = &self.existing {
            temporary
                .as_file()
                .set_permissions(permissions.clone())
                .map_err(io_error(&self.requested))?;
        }
        live.files.insert(temporary.path().to_path_buf());
        Ok(temporary)
    }
}

fn fill_and_flush(
    file: &mut File,
    fill: impl FnOnce(&mut BufWriter<&mut File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let mut writer = BufWriter::with_capacity(1 << 16, file);
    fill(&mut writer)?;
    writer.flush()
}

/// `.mocap-interp-<pid>-`: how this process's temporary names begin.
fn temporary_prefix() -> String {
    format!("{TEMPORARY_PREFIX}{}-", std::process::id())
}

fn temporary_builder<'a>(prefix: &'a str, suffix: &'static str) -> tempfile::Builder<'a, 'static> {
    let mut builder = tempfile::Builder::new();
    builder
        .prefix(prefix)
        .suffix(suffix)
        .rand_bytes(RANDOM_LETTERS);
    builder
}

// -------------------------------------------------------- checking names

/// Checks a name that becomes file names `<name><suffix>` (the longest
/// suffix given): letters, digits, `-`, `_` and `.`, not empty, not
/// starting with `.`, and short enough for the file system. The spec's
/// graph and video names and `plot --name` all follow this rule.
pub fn check_output_name(name: &str, longest_suffix: &str) -> Result<(), String> {
    let fine = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if !fine {
        return Err(format!(
            "'{name}' must be letters, digits, '-', '_' or '.', and not start with '.' (it names files)"
        ));
    }
    let longest = name.len() + longest_suffix.len();
    if longest > LONGEST_FILE_NAME {
        return Err(format!(
            "'{}…' is too long: {} bytes with '{longest_suffix}', and a file name may have at most {LONGEST_FILE_NAME}",
            &name[..16],
            longest
        ));
    }
    Ok(())
}

// ---------------------------------------------------------------- folders

/// Checks that `folder` may be replaced as a whole by a new one: it is no
/// input and holds none; if it exists it is a folder holding only files
/// `is_own` accepts (an earlier run's output), such as `own_file` says.
pub fn check_replaceable_folder(
    folder: &Path,
    is_own: impl Fn(&str) -> bool,
    own_file: &str,
) -> Result<PathBuf, OutputError> {
    let resolved = resolve(folder)?;
    let metadata = std::fs::metadata(&resolved).ok();
    if let Some(input) = input_at(&resolved, metadata.as_ref(), true) {
        return Err(OutputError::IsInput {
            output: folder.to_path_buf(),
            input,
        });
    }
    let Some(metadata) = metadata else {
        return Ok(resolved);
    };
    let refuse = |reason: String| OutputError::Refused {
        path: folder.to_path_buf(),
        reason,
    };
    if !metadata.is_dir() {
        return Err(refuse("exists and is not a folder".to_string()));
    }
    if std::fs::symlink_metadata(folder).is_ok_and(|meta| meta.file_type().is_symlink()) {
        return Err(refuse(format!(
            "is a symbolic link (to {}); mocap-interp replaces this folder as a whole and never \
             deletes through a link, so remove the link or choose another output folder",
            resolved.display()
        )));
    }
    for entry in std::fs::read_dir(&resolved).map_err(io_error(folder))? {
        let entry = entry.map_err(io_error(folder))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let kind = entry.file_type().map_err(io_error(folder))?;
        if kind.is_symlink() {
            return Err(refuse(format!(
                "holds '{name}', a symbolic link; mocap-interp replaces this folder as a whole \
                 and never deletes through a link, so choose another output folder or move it"
            )));
        }
        if !(kind.is_file() && is_own(&name)) {
            return Err(refuse(format!(
                "holds '{name}', which is not {own_file}; mocap-interp replaces this folder \
                 as a whole and never deletes your files, so choose another output folder or move it"
            )));
        }
        let meta = entry.metadata().map_err(io_error(folder))?;
        if let Some(input) = input_at(&entry.path(), Some(&meta), false) {
            return Err(OutputError::IsInput {
                output: entry.path(),
                input,
            });
        }
    }
    Ok(resolved)
}

/// A folder being built under a temporary name beside its destination;
/// removed unless [`PartialFolder::commit`] swaps it in.
#[derive(Debug)]
pub struct PartialFolder {
    path: PathBuf,
    destination: PathBuf,
    committed: bool,
}

impl PartialFolder {
    /// Starts building `folder` (checked with [`check_replaceable_folder`]).
    pub fn create(
        folder: &Path,
        is_own: impl Fn(&str) -> bool,
        own_file: &str,
    ) -> Result<PartialFolder, OutputError> {
        let destination = check_replaceable_folder(folder, is_own, own_file)?;
        let parent = destination.parent().unwrap_or(Path::new("/"));
        let mut live = live();
        if live.stopping {
            return Err(OutputError::Interrupted {
                path: folder.to_path_buf(),
            });
        }
        std::fs::create_dir_all(parent).map_err(io_error(parent))?;
        remove_stale_temporaries(parent);
        let path = temporary_builder(&temporary_prefix(), TEMPORARY_FOLDER_SUFFIX)
            .tempdir_in(parent)
            .map_err(io_error(parent))?
            .keep();
        live.folders.insert(path.clone());
        Ok(PartialFolder {
            path,
            destination,
            committed: false,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Swaps the complete folder in for the destination (the old one, if
    /// any, goes under a temporary name first and is then removed).
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let parent = self.destination.parent().unwrap_or(Path::new("/"));
        let mut live = live();
        let mut old = None;
        if self.destination.exists() {
            let moved = temporary_builder(&temporary_prefix(), TEMPORARY_FOLDER_SUFFIX)
                .tempdir_in(parent)
                .map_err(io_error(parent))?
                .keep();
            live.folders.insert(moved.clone());
            std::fs::rename(&self.destination, &moved).map_err(io_error(&self.destination))?;
            old = Some(moved);
        }
        std::fs::rename(&self.path, &self.destination).map_err(io_error(&self.destination))?;
        move_written_hashes(&self.path, &self.destination);
        live.folders.remove(&self.path);
        self.committed = true;
        drop(live);
        if let Some(old) = old {
            // The old folder held only an earlier run's frames.
            let _ = std::fs::remove_dir_all(&old);
            live_folders_remove(&old);
        }
        Ok(self.destination.clone())
    }
}

fn live_folders_remove(folder: &Path) {
    live().folders.remove(folder);
}

impl Drop for PartialFolder {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.path);
            live_folders_remove(&self.path);
        }
    }
}

// ---------------------------------------------- temporaries and signals

/// Temporary files and folders that exist now (removed on a signal).
#[derive(Default)]
struct Live {
    files: HashSet<PathBuf>,
    folders: HashSet<PathBuf>,
    /// A signal arrived: no new temporaries.
    stopping: bool,
}

fn live() -> MutexGuard<'static, Live> {
    static LIVE: OnceLock<Mutex<Live>> = OnceLock::new();
    LIVE.get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Removes every temporary file and folder of this process.
fn remove_live_temporaries(live: &mut Live) {
    live.stopping = true;
    for file in live.files.drain() {
        let _ = std::fs::remove_file(file);
    }
    for folder in live.folders.drain() {
        // Writers may still be adding a file; try again until it is gone.
        for _ in 0..20 {
            if std::fs::remove_dir_all(&folder).is_ok() || !folder.exists() {
                break;
            }
        }
    }
}

/// On SIGINT or SIGTERM: removes this process's temporary files and
/// folders and exits with 128 + the signal (130, 143). Outputs already
/// renamed into place are complete; nothing partial is left.
#[cfg(unix)]
pub fn remove_temporaries_on_signals() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new()
        .name("signals".to_string())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // Held until exit: no writer starts or renames meanwhile.
                let mut live = live();
                remove_live_temporaries(&mut live);
                let name = if signal == SIGINT {
                    "SIGINT"
                } else {
                    "SIGTERM"
                };
                eprintln!("interrupted ({name}); partial outputs removed");
                std::process::exit(128 + signal);
            }
        })?;
    Ok(())
}

/// Elsewhere signals are not watched (temporaries are still removed on
/// error, and stale ones by the next run).
#[cfg(not(unix))]
pub fn remove_temporaries_on_signals() -> std::io::Result<()> {
    Ok(())
}

/// The process id in a temporary name of ours, if `name` is one.
fn temporary_owner(name: &str) -> Option<u32> {
    let rest = name.strip_prefix(TEMPORARY_PREFIX)?;
    let rest = rest
        .strip_suffix(TEMPORARY_FILE_SUFFIX)
        .or_else(|| rest.strip_suffix(TEMPORARY_FOLDER_SUFFIX))?;
    let (pid, letters) = rest.split_once('-')?;
    let letters_fine =
        letters.len() == RANDOM_LETTERS && letters.chars().all(|c| c.is_ascii_alphanumeric());
    let pid_fine = !pid.is_empty() && pid.chars().all(|c| c.is_ascii_digit());
    (letters_fine && pid_fine)
        .then(|| pid.parse().ok())
        .flatten()
}

fn process_is_running(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    #[cfg(target_os = "linux")]
    {
        Path::new("/proc").join(pid.to_string()).exists()
    }
    #[cfg(not(target_os = "linux"))]
    {
        false
    }
}

/// Removes the temporaries of killed runs from `folder` (once per folder
/// and process): names of our scheme whose process is gone.
fn remove_stale_temporaries(folder: &Path) {
    static CLEANED: OnceLock<Mutex<HashSet<PathBuf>>> = OnceLock::new();
    let mut cleaned = CLEANED
        .get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if !cleaned.insert(folder.to_path_buf()) {
        return;
    }
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temporary_owner) else {
            continue;
        };
        if process_is_running(pid) {
            continue;
        }
        let path = entry.path();
        let _ = match entry.file_type() {
            Ok(kind) if kind.is_dir() => std::fs::remove_dir_all(&path),
            _ => std::fs::remove_file(&path),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_are_recognised_exactly() {
        assert_eq!(temporary_owner(".mocap-interp-123-aB3dE9.tmp"), Some(123));
        assert_eq!(temporary_owner(".mocap-interp-7-aB3dE9.partial"), Some(7));
        for name in [
            ".mocap-interp-notes.tmp",
            ".mocap-interp--aB3dE9.tmp",
            ".mocap-interp-12-aB3d.tmp",
            ".mocap-interp-12-aB3dE9.txt",
            "mocap-interp-12-aB3dE9.tmp",
            ".graph.png.aB3dE9.tmp",
        ] {
            assert_eq!(temporary_owner(name), None, "{name}");
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_loop_is_an_error_not_a_hang() {
        let dir = tempfile::tempdir().unwrap();
        std::os::unix::fs::symlink("b", dir.path().join("a")).unwrap();
        std::os::unix::fs::symlink("a", dir.path().join("b")).unwrap();
        let error = resolve(&dir.path().join("a")).unwrap_err();
        assert!(error.to_string().contains("symbolic links"), "{error}");
    }

    #[test]
    fn a_missing_folder_then_dot_dot_resolves_lexically() {
        let dir = tempfile::tempdir().unwrap();
        let base = resolve(dir.path()).unwrap();
        let spelled = dir.path().join("missing/../x/./y/../z");
        assert_eq!(resolve(&spelled).unwrap(), base.join("x/z"));
    }
}
