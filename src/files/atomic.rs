//! Files written whole or not at all: everything goes to a temporary name in the destination's
//! folder and is renamed into place only when complete, so a crash, an error or Ctrl-C never
//! leaves a truncated file under the real name.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::pending::{forget, track};
pub use super::pending::{remove_pending, remove_stale_temp_files};

/// A writer whose data can be made durable before the rename: `File::sync_all` for files; tests
/// put a writer here that fails where a full disk would.
pub trait Durable: Write {
    /// Pushes the written data to the storage device.
    fn sync(&mut self) -> io::Result<()>;
}

impl Durable for File {
    fn sync(&mut self) -> io::Result<()> {
        self.sync_all()
    }
}

/// A file being written under a temporary name; dropped without [`commit`](Self::commit), it is
/// removed. While it exists its temporary name is tracked, so a SIGINT or SIGTERM handler can
/// remove it ([`remove_pending`]).
#[derive(Debug)]
pub struct AtomicFile<W: Durable = File> {
    final_path: PathBuf,
    temp_path: PathBuf,
    writer: Option<BufWriter<W>>,
}

/// The temporary name for `path`: same folder (so the rename is atomic), same extension (so
/// writers that pick a format by extension still work), marked as unfinished, and carrying
/// the writer's process id, `.<stem>.partial-<pid>.<ext>`, so a later run can tell the temp
/// files of a dead process ([`remove_stale_temp_files`]).
pub fn temp_path_for(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match path.extension() {
        Some(ext) => format!(
            ".{stem}.partial-{}.{}",
            std::process::id(),
            ext.to_string_lossy()
        ),
        None => format!(".{stem}.partial-{}", std::process::id()),
    };
    path.with_file_name(name)
}

impl AtomicFile<File> {
    /// Starts writing `path`.
    pub fn create(path: &Path) -> io::Result<Self> {
        let temp_path = temp_path_for(path);
        track(&temp_path);
        let file = File::create(&temp_path).inspect_err(|_| forget(&temp_path))?;
        Ok(Self::with_writer(path, temp_path, file))
    }
}

impl<W: Durable> AtomicFile<W> {
    /// Writes through `inner`, which already writes to the file `temp_path` (tests inject a
    /// failing writer here); commit renames `temp_path` to `final_path`.
    pub fn with_writer(final_path: &Path, temp_path: PathBuf, inner: W) -> Self {
        track(&temp_path);
        Self {
            final_path: final_path.to_path_buf(),
            temp_path,
            writer: Some(BufWriter::new(inner)),
        }
    }

    /// The buffered writer.
    pub fn writer(&mut self) -> &mut BufWriter<W> {
        self.writer.as_mut().expect("the writer lives until commit")
    }

    /// Flushes, syncs and renames the file to its final name.
    pub fn commit(self) -> io::Result<PathBuf> {
        let target = self.final_path.clone();
        self.commit_as(&target)
    }

    /// Flushes and renames the file to `path` instead (e.g. a name marking it as partial).
    /// If any step fails (a full disk at the final flush), the temporary file is removed: a
    /// failed commit leaves nothing behind.
    pub fn commit_as(mut self, path: &Path) -> io::Result<PathBuf> {
        let writer = self.writer.take().expect("commit happens once");
        let finished = writer
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|mut inner| inner.sync())
            .and_then(|()| std::fs::rename(&self.temp_path, path));
        if let Err(e) = finished {
            let _ = std::fs::remove_file(&self.temp_path);
            forget(&self.temp_path);
            return Err(e);
        }
        forget(&self.temp_path);
        Ok(path.to_path_buf())
    }
}

impl<W: Durable> Write for AtomicFile<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer().write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer().write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer().flush()
    }
}

impl<W: Durable> Drop for AtomicFile<W> {
    fn drop(&mut self) {
        if let Some(writer) = self.writer.take() {
            // The buffer is discarded, not flushed: the file is going away.
            let _ = writer.into_parts();
            let _ = std::fs::remove_file(&self.temp_path);
            forget(&self.temp_path);
        }
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> io::Result<PathBuf> {
    let mut file = AtomicFile::create(path)?;
    file.writer().write_all(bytes)?;
    file.commit()
}

/// Renders with `render` into a temporary file of `path`'s extension, then renames it into place
/// (for writers, such as plotters' bitmap backend, that want a path of their own).
pub fn write_with<E>(path: &Path, render: impl FnOnce(&Path) -> Result<(), E>) -> Result<PathBuf, E>
where
    E: From<io::Error>,
{
    let temp = temp_path_for(path);
    track(&temp);
    let rendered = render(&temp);
    let result = match rendered {
        Ok(()) => {
            std::fs::rename(&temp, path).map_err(|e| {
                let _ = std::fs::remove_file(&temp);
                E::from(e)
            })?;
            Ok(path.to_path_buf())
        }
        Err(e) => {
            let _ = std::fs::remove_file(&temp);
            Err(e)
        }
    };
    forget(&temp);
    result
}

/// Checks, before any work, that files can be created in `dir` (creating it if needed).
pub fn ensure_writable_dir(dir: &Path) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let probe = dir.join(format!(".susp-write-test-{}", std::process::id()));
    File::create(&probe)?;
    std::fs::remove_file(&probe)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stores what it is given and fails where a full disk would: on write past `room` bytes,
    /// or on the final sync.
    struct FullDisk {
        room: usize,
        written: usize,
        fail_sync: bool,
    }

    impl Write for FullDisk {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.written + buf.len() > self.room {
                return Err(io::Error::from(io::ErrorKind::StorageFull));
            }
            self.written += buf.len();
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    impl Durable for FullDisk {
        fn sync(&mut self) -> io::Result<()> {
            if self.fail_sync {
                Err(io::Error::from(io::ErrorKind::StorageFull))
            } else {
                Ok(())
            }
        }
    }

    #[test]
    fn a_commit_that_fails_at_the_flush_or_sync_leaves_nothing() {
        for (room, fail_sync) in [(10, false), (1 << 20, true)] {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("a.csv");
            let temp = temp_path_for(&path);
            std::fs::write(&temp, "stand-in for the data").unwrap();
            let disk = FullDisk {
                room,
                written: 0,
                fail_sync,
            };
            let mut f = AtomicFile::with_writer(&path, temp.clone(), disk);
            // small enough to stay in the buffer: only the final flush sees the full disk
            f.write_all(b"x,y\n1,2\n3,4\n").unwrap();
            let err = f.commit().unwrap_err();
            assert_eq!(err.kind(), io::ErrorKind::StorageFull);
            assert!(!temp.exists(), "the temp file is removed (room {room})");
            assert!(!path.exists());
        }
    }

    #[test]
    fn nothing_appears_until_commit_and_drop_cleans_up() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.csv");
        let mut f = AtomicFile::create(&path).unwrap();
        f.writer().write_all(b"x,y\n").unwrap();
        assert!(!path.exists());
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "x,y\n");

        let other = dir.path().join("b.csv");
        let mut g = AtomicFile::create(&other).unwrap();
        g.writer().write_all(b"half").unwrap();
        drop(g);
        assert!(!other.exists());
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(left.len(), 1, "only a.csv remains");
    }
}
