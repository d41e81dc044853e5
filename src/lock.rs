//! The output folder's lock: one `report` run at a time writes into a
//! folder, so two runs never mix their outputs (and the manifest never
//! records one run's key over another's files).
//!
//! The lock is an exclusive advisory lock (`flock`, through `fs4`) on the
//! file `<out>/.mocap-interp.lock`, held for the whole run and released by
//! the operating system when the process ends, however it ends (a killed
//! run holds nothing). The file holds the pid of the run that holds it, for
//! the message a second run gives: "another mocap-interp run is writing to
//! out/ (pid N)". A run that fails leaves no lock file (nor the output
//! folder) where it made them; after a run that succeeded the file stays.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use fs4::fs_std::FileExt;

/// The lock file of an output folder.
pub fn lock_path(out: &Path) -> PathBuf {
    out.join(".mocap-interp.lock")
}

/// Why the output folder cannot be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another run holds the lock.
    #[error("another mocap-interp run is writing to {} ({})", folder_name(out), holder(*pid))]
    Busy { out: PathBuf, pid: Option<u32> },
    /// The lock file cannot be made or locked.
    #[error("{}: cannot lock the output folder ({source})", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Something other than a regular file is where the lock file goes.
    #[error("{}: is not a regular file, so the output folder cannot be locked; move it", path.display())]
    NotAFile { path: PathBuf },
}

fn folder_name(out: &Path) -> String {
    let name = out.display().to_string();
    match name.ends_with('/') {
        true => name,
        false => format!("{name}/"),
    }
}

fn holder(pid: Option<u32>) -> String {
    match pid {
        Some(pid) => format!("pid {pid}"),
        None => "pid unknown".to_string(),
    }
}

/// The held lock of an output folder; released when dropped.
#[derive(Debug)]
pub struct OutputLock {
    file: File,
    path: PathBuf,
    /// The folder, where this run created it.
    created_folder: Option<PathBuf>,
    created_file: bool,
}

impl OutputLock {
    /// Locks `out` (creating it if missing), or says which run holds it.
    pub fn acquire(out: &Path) -> Result<OutputLock, LockError> {
        let path = lock_path(out);
        let io_error = |source| LockError::Io {
            path: path.clone(),
            source,
        };
        let created_folder = (!out.exists()).then(|| out.to_path_buf());
        std::fs::create_dir_all(out).map_err(io_error)?;
        if let Ok(meta) = std::fs::symlink_metadata(&path)
            && !meta.is_file()
        {
            return Err(LockError::NotAFile { path });
        }
        let (mut file, created_file) = match OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(file) => (file, true),
            Err(error) if error.kind() == std::io::ErrorKind::AlreadyExists => {
                let file = OpenOptions::new()
                    .read(true)
                    .write(true)
                    .open(&path)
                    .map_err(io_error)?;
                (file, false)
            }
            Err(error) => return Err(io_error(error)),
        };
        if !FileExt::try_lock_exclusive(&file).map_err(io_error)? {
            let mut text = String::new();
            let _ = file.read_to_string(&mut text);
            return Err(LockError::Busy {
                out: out.to_path_buf(),
                pid: text.trim().parse().ok(),
            });
        }
        file.set_len(0).map_err(io_error)?;
        file.rewind().map_err(io_error)?;
        writeln!(file, "{}", std::process::id()).map_err(io_error)?;
        file.flush().map_err(io_error)?;
        Ok(OutputLock {
            file,
            path,
            created_folder,
            created_file,
        })
    }

    /// Releases the lock. After a failed run, removes the lock file (and
    /// the folder, if it is then empty) where this run created them.
    pub fn release(self, succeeded: bool) {
        if !succeeded && self.created_file {
            let _ = std::fs::remove_file(&self.path);
            if let Some(folder) = &self.created_folder {
                let _ = std::fs::remove_dir(folder);
            }
        }
        let _ = FileExt::unlock(&self.file);
    }
}
