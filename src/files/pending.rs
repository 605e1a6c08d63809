//! The temporary files of this process that are still being written, so that a SIGINT or
//! SIGTERM handler can remove them before the process exits, and the clean-up of temp files
//! left by a process that was killed outright (SIGKILL, a power cut), which no handler sees.
//!
//! Temp names are `.<stem>.partial-<pid>.<ext>` ([`super::atomic::temp_path_for`]); the next
//! run into the same folder removes those whose process no longer runs. Liveness is checked
//! through `/proc/<pid>` (Linux); where there is no `/proc`, stale files are left for the user.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temp files of this process not yet committed or dropped.
static PENDING: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());

fn pending() -> std::sync::MutexGuard<'static, BTreeSet<PathBuf>> {
    // A panic while holding the lock leaves a set that is still valid.
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// Starts tracking `path`.
pub(super) fn track(path: &Path) {
    pending().insert(path.to_path_buf());
}

/// Stops tracking `path` (committed or removed).
pub(super) fn forget(path: &Path) {
    pending().remove(path);
}

/// Removes every temp file this process is still writing; returns how many were removed. For
/// a signal handler about to exit the process: a writer that continues afterwards writes into
/// an unlinked file, which nothing can see.
pub fn remove_pending() -> usize {
    let mut set = pending();
    let removed = set
        .iter()
        .filter(|p| std::fs::remove_file(p).is_ok())
        .count();
    set.clear();
    removed
}

/// The process id in a temp file name `.<stem>.partial-<pid>[.<ext>]`, if it is one.
pub fn temp_file_pid(name: &str) -> Option<u32> {
    if !name.starts_with('.') {
        return None;
    }
    let (_, rest) = name.rsplit_once(".partial-")?;
    let digits = rest.split('.').next()?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// Whether process `pid` may still be running: false only when `/proc` exists and has no
/// entry for it.
fn may_be_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.join("self").exists() || proc.join(pid.to_string()).exists()
}

/// Removes the temp files in `dir` whose writing process has died (not this process's own);
/// returns the paths removed.
pub fn remove_stale_temp_files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let own = std::process::id();
    entries
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter_map(|e| {
            let pid = temp_file_pid(&e.file_name().to_string_lossy())?;
            (pid != own && !may_be_alive(pid)).then(|| e.path())
        })
        .filter(|p| std::fs::remove_file(p).is_ok())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_only_temp_names() {
        assert_eq!(temp_file_pid(".bump-passive.partial-1234.csv"), Some(1234));
        assert_eq!(temp_file_pid(".gains.partial-7"), Some(7));
        assert_eq!(temp_file_pid(".a.b.partial-99.png"), Some(99));
        // the kept rows of a diverged run, and other names, are not temp files
        assert_eq!(temp_file_pid("bump-pid.partial.csv"), None);
        assert_eq!(temp_file_pid("bump.partial-12.csv"), None);
        assert_eq!(temp_file_pid(".x.partial-12a.csv"), None);
        assert_eq!(temp_file_pid(".x.partial-.csv"), None);
    }

    #[test]
    fn removes_the_temp_files_of_dead_processes_only() {
        if !Path::new("/proc/self").exists() {
            eprintln!("skipped: no /proc on this system, liveness cannot be checked");
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        // pid_max on Linux is at most 2^22, so this pid cannot be running
        let dead = dir.path().join(".bump-passive.partial-4294967.csv");
        let own = dir
            .path()
            .join(format!(".bump-fstsmc.partial-{}.csv", std::process::id()));
        let alive = dir.path().join(".bump.partial-1.png"); // init
        let kept = dir.path().join("bump-pid.partial.csv");
        for p in [&dead, &own, &alive, &kept] {
            std::fs::write(p, "x").unwrap();
        }
        assert_eq!(remove_stale_temp_files(dir.path()), vec![dead.clone()]);
        assert!(!dead.exists());
        assert!(own.exists() && alive.exists() && kept.exists());
    }
}
