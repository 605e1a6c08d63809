//! What the Python package may allocate: the memory this process can still take, and the
//! check every call that allocates in proportion to its input makes before it starts, so a
//! run too large for the machine raises `MemoryError` instead of aborting the interpreter.
//!
//! The allocation itself is fallible as well (`try_reserve`), since the estimate is a bound
//! from outside: under overcommit an allocation can succeed and the process still be killed
//! later, and an address-space limit (`ulimit -v`, `resource.setrlimit`) is only seen when an
//! allocation fails.

use std::path::{Path, PathBuf};

/// Memory this process can still take [bytes], and where the bound comes from: the least of
/// the cgroup's `memory.max` less its `memory.current` (cgroup v2, the limit of a container or
/// a systemd unit), the address-space limit (`RLIMIT_AS`) less the address space in use
/// (`/proc/self/limits`, `VmSize` of `/proc/self/status`) and the system's `MemAvailable`
/// (`/proc/meminfo`). `None` where none of them can be read (not Linux).
pub fn available_bytes() -> Option<(u64, &'static str)> {
    [
        cgroup_headroom().map(|b| (b, "the cgroup's memory.max less memory.current")),
        address_space_headroom().map(|b| (b, "the address-space limit (RLIMIT_AS) less VmSize")),
        proc_value("/proc/meminfo", "MemAvailable:").map(|b| (b, "MemAvailable")),
    ]
    .into_iter()
    .flatten()
    .min_by_key(|&(bytes, _)| bytes)
}

/// `memory.max - memory.current` of this process's cgroup (v2); `None` without a limit.
fn cgroup_headroom() -> Option<u64> {
    let cgroup = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    // the v2 line is `0::/path`
    let path = cgroup.lines().find_map(|l| l.strip_prefix("0::"))?;
    let dir = Path::new("/sys/fs/cgroup").join(path.trim_start_matches('/'));
    let read = |name: &str| -> Option<u64> {
        std::fs::read_to_string(dir.join(name))
            .ok()?
            .trim()
            .parse()
            .ok()
    };
    // `max` (no limit) does not parse
    let max = read("memory.max")?;
    Some(max.saturating_sub(read("memory.current")?))
}

/// The soft `RLIMIT_AS` less the address space in use; `None` when unlimited.
fn address_space_headroom() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    // `Max address space   <soft>   <hard>   bytes`; `unlimited` does not parse
    let soft: u64 = line["Max address space".len()..]
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    let used = proc_value("/proc/self/status", "VmSize:")?;
    Some(soft.saturating_sub(used))
}

/// A `Key:   N kB` line of a `/proc` file, in bytes.
fn proc_value(file: impl Into<PathBuf>, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(file.into()).ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kib: u64 = line[key.len()..].split_whitespace().next()?.parse().ok()?;
    Some(kib * 1024)
}

/// `4.2 GB`, `310 MB`, `12 kB` (decimal units, as `free -h --si` and the figures).
pub fn describe(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.0} MB", b / 1e6)
    } else {
        format!("{:.0} kB", (b / 1e3).ceil())
    }
}

/// Fails with a `MemoryError` message when `need_bytes` exceed what [`available_bytes`] says
/// this process can take; `what` says what needs it (and which arguments to change).
pub fn check(what: &str, need_bytes: u64) -> Result<(), String> {
    match available_bytes() {
        Some((free, source)) if need_bytes > free => Err(format!(
            "{what} need {} but about {} are available ({source}; nothing was run)",
            describe(need_bytes),
            describe(free)
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_available_memory_is_read_on_linux_and_a_huge_need_is_refused() {
        if cfg!(target_os = "linux") {
            let (free, source) = available_bytes().expect("/proc/meminfo is there on Linux");
            assert!(free > 0, "{source}");
            let e = check("the test's arrays", u64::MAX).unwrap_err();
            assert!(
                e.starts_with("the test's arrays need 18446744073.7 GB"),
                "{e}"
            );
            assert!(e.contains("are available"), "{e}");
            assert!(check("a byte", 1).is_ok());
        }
        assert_eq!(describe(4_160_000_104), "4.2 GB");
        assert_eq!(describe(310_000_000), "310 MB");
        assert_eq!(describe(1), "1 kB");
    }
}
