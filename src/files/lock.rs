//! An advisory lock on an output folder, so two runs into one `--out` cannot mix their files.
//!
//! The lock is `File::try_lock` (flock on Unix, LockFileEx on Windows) on `<dir>/.susp.lock`,
//! held for the whole run and released by the OS when the process ends, however it ends (a
//! SIGKILL included), so a stale lock cannot outlive its run. A second run into the same folder
//! does not wait: it fails at once, naming the folder and the process holding it. The lock file
//! stays in the folder (removing it would let a third run lock a different file).

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Name of the lock file inside the output folder.
pub const LOCK_FILE: &str = ".susp.lock";

/// The held lock; dropping it releases the folder.
#[derive(Debug)]
#[must_use = "the folder is unlocked as soon as the lock is dropped"]
pub struct DirLock {
    _file: File,
    path: PathBuf,
}

impl DirLock {
    /// The lock file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Why a folder could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds the lock.
    #[error(
        "the output folder `{}` is in use by another susp run{}; wait for it to finish or choose another --out",
        dir.display(),
        holder.map(|pid| format!(" (pid {pid})")).unwrap_or_default()
    )]
    Busy {
        /// The folder.
        dir: PathBuf,
        /// The process id the holder wrote into the lock file, if readable.
        holder: Option<u32>,
    },
    /// The lock file could not be opened or locked.
    #[error("cannot lock the output folder `{}`: {source}", dir.display())]
    Io {
        /// The folder.
        dir: PathBuf,
        /// Why.
        source: io::Error,
    },
}

/// Takes the lock on `dir` (which must exist) and writes this process's id into it.
pub fn lock_dir(dir: &Path) -> Result<DirLock, LockError> {
    let path = dir.join(LOCK_FILE);
    let io_err = |source| LockError::Io {
        dir: dir.to_path_buf(),
        source,
    };
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(io_err)?;
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let mut text = String::new();
            let holder = file
                .read_to_string(&mut text)
                .ok()
                .and_then(|_| text.trim().parse().ok());
            return Err(LockError::Busy {
                dir: dir.to_path_buf(),
                holder,
            });
        }
        Err(TryLockError::Error(e)) => return Err(io_err(e)),
    }
    // Only the holder writes, so a reader sees the holder's pid (or an empty file briefly).
    file.set_len(0)
        .and_then(|()| file.rewind())
        .and_then(|()| writeln!(file, "{}", std::process::id()))
        .map_err(io_err)?;
    Ok(DirLock { _file: file, path })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_fails_naming_the_holder_until_the_first_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let first = lock_dir(dir.path()).unwrap();
        // flock locks belong to the open file description, so a second open in the same
        // process conflicts just as another process would.
        let err = lock_dir(dir.path()).unwrap_err();
        assert!(
            matches!(err, LockError::Busy { holder: Some(pid), .. } if pid == std::process::id()),
            "{err}"
        );
        assert!(err.to_string().contains("in use by another susp run"));
        drop(first);
        let again = lock_dir(dir.path()).unwrap();
        assert!(again.path().ends_with(LOCK_FILE));
    }
}
