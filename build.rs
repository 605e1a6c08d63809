//! Records the commit `susp` is built from, for the manifest every output folder carries:
//! `SUSP_COMMIT` is `git rev-parse HEAD` of the source tree, empty when it is unknown (no git,
//! or a source without its repository). Uncommitted changes are not seen.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_default();
    println!("cargo:rustc-env=SUSP_COMMIT={commit}");
    // run again when HEAD moves: HEAD itself (a checkout), the branch it names (a commit) and
    // packed-refs; paths from git so that a worktree's are right
    let mut watched = vec!["HEAD".to_string(), "packed-refs".to_string()];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watched.push(branch);
    }
    // only the files that exist: cargo counts a missing one as changed at every build (a
    // repository without packed-refs rebuilt the crate each time); a ref that is packed later
    // leaves its loose file, which is watched, so the move is still seen
    for name in watched {
        if let Some(path) = git(&["rev-parse", "--git-path", &name])
            && std::path::Path::new(&path).exists()
        {
            println!("cargo:rerun-if-changed={path}");
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
