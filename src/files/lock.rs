//! An advisory lock on an output folder, so two runs into one `--out` cannot mix their files.
//!
//! The lock is `File::try_lock` (flock on Unix, LockFileEx on Windows) on `<dir>/.susp.lock`,
//! held for the whole run and released by the OS when the process ends, however it ends (a
//! SIGKILL included), so a stale lock cannot outlive its run. A second run into the same folder
//! does not wait: it fails at once, naming the folder and the process holding it.
//!
//! A run that ends normally removes the lock file, so the folder holds only what was asked for
//! (on Unix; elsewhere the file stays and is taken over by the next run). Removing it opens a
//! race, closed the usual way: the holder unlinks the file *while* still holding its lock, and a
//! run that has just locked a file checks that the path still names that file (same device and
//! inode) and otherwise starts over, so two runs can never hold locks on two different files of
//! one folder. A killed run leaves its file, which the next run takes over.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Name of the lock file inside the output folder.
pub const LOCK_FILE: &str = ".susp.lock";

/// The held lock; dropping it releases the folder.
#[derive(Debug)]
#[must_use = "the folder is unlocked as soon as the lock is dropped"]
pub struct DirLock {
    file: File,
    path: PathBuf,
}

impl DirLock {
    /// The lock file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for DirLock {
    /// Removes the lock file while the lock is still held (Unix; module doc), then the file's
    /// closing releases the lock.
    fn drop(&mut self) {
        if cfg!(unix) && names_this_file(&self.file, &self.path) {
            // best effort: a file that cannot be removed is taken over by the next run
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// Whether `path` still names the open `file` (same device and inode on Unix; always on other
/// systems, which do not remove the lock file).
fn names_this_file(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        true
    }
}

/// Attempts before [`lock_dir`] gives up on a lock file that keeps being replaced under it.
const LOCK_ATTEMPTS: usize = 100;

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
    let mut attempt = 0;
    let mut file = loop {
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
        // a holder that ended may have removed this file between our open and our lock
        if names_this_file(&file, &path) {
            break file;
        }
        attempt += 1;
        if attempt == LOCK_ATTEMPTS {
            return Err(io_err(io::Error::other(
                "the lock file keeps being replaced by other runs",
            )));
        }
    };
    // Only the holder writes, so a reader sees the holder's pid (or an empty file briefly).
    file.set_len(0)
        .and_then(|()| file.rewind())
        .and_then(|()| writeln!(file, "{}", std::process::id()))
        .map_err(io_err)?;
    Ok(DirLock { file, path })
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

    #[cfg(unix)]
    #[test]
    fn a_released_lock_leaves_no_file_and_a_replaced_one_is_not_trusted() {
        let dir = tempfile::tempdir().unwrap();
        let lock = lock_dir(dir.path()).unwrap();
        let path = lock.path().to_path_buf();
        assert!(path.exists());
        drop(lock);
        assert!(!path.exists(), "the lock file outlived its run");
        // a file whose path now names another file is not the folder's lock any more
        let lock = lock_dir(dir.path()).unwrap();
        let held = lock.file.try_clone().unwrap();
        std::fs::remove_file(&path).unwrap();
        std::fs::write(&path, "").unwrap();
        assert!(!names_this_file(&held, &path));
        // and the holder leaves the newcomer's file alone when it ends
        drop(lock);
        assert!(path.exists());
        // a stale file (a killed run's) is taken over, then removed
        let taken = lock_dir(dir.path()).unwrap();
        drop(taken);
        assert!(!path.exists());
    }
}
