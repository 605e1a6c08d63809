//! Tests: reliability (issue 11). Hostile inputs and environments: endless and non-UTF-8
//! files, signals, a full disk and a full stderr, two runs into one folder, values that need
//! a clear message, and inputs that are valid but almost certainly not meant (warnings).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("susp")
}

/// `susp ARGS` in `dir`, stdout and stderr captured.
fn run_in(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let output = std::process::Command::new(bin())
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    (output.status.code(), stderr_of(&output))
}

fn stderr_of(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// The hidden temp files (`.<stem>.partial-<pid>.<ext>`) left in `dir`.
fn temp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains(".partial-"))
                .collect()
        })
        .unwrap_or_default()
}

/// A gains file with the paper's eight tuned gains.
fn paper_gains_file(dir: &Path) -> PathBuf {
    let g = susp::control::Gains::paper();
    let text: String = susp::control::gains::TUNED_NAMES
        .iter()
        .zip(g.tuned_vector())
        .map(|(k, v)| format!("{k} = {v:?}\n"))
        .collect();
    let path = dir.join("gains.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Case 1: an endless file stops at the 4 MiB cap with exit 2, naming the file and the cap,
/// for the config and the gains alike; bad UTF-8 is named as such.
#[cfg(unix)]
#[test]
fn endless_and_binary_inputs_stop_at_the_cap() {
    let dir = tempfile::tempdir().unwrap();
    for flag in ["--config", "--gains"] {
        let started = Instant::now();
        let (code, stderr) = run_in(dir.path(), &["simulate", flag, "/dev/zero", "--out", "o"]);
        assert_eq!(code, Some(2), "{flag}: {stderr}");
        assert!(stderr.contains("`/dev/zero`"), "{stderr}");
        assert!(stderr.contains("4 MiB cap"), "{stderr}");
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "reading stopped"
        );
    }
    std::fs::write(dir.path().join("bin.toml"), b"a = 1\n\xff\xfe").unwrap();
    let (code, stderr) = run_in(dir.path(), &["simulate", "--config", "bin.toml"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("not UTF-8 text: invalid byte at offset 6"),
        "{stderr}"
    );
}

/// Starts a long simulate into `out` and waits until its first temp file exists.
fn long_simulate(dir: &Path) -> Child {
    let child = std::process::Command::new(bin())
        .current_dir(dir)
        .args(["simulate", "--controller", "passive", "--duration", "600"])
        .args(["--out", "out"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    while temp_files(&dir.join("out")).is_empty() {
        assert!(Instant::now() < deadline, "simulate never started writing");
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

/// Case 2: SIGINT and SIGTERM during simulate remove the temp files and exit 130 / 143.
#[cfg(unix)]
#[test]
fn sigint_and_sigterm_remove_the_temp_files() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let dir = tempfile::tempdir().unwrap();
        let child = long_simulate(dir.path());
        let status = std::process::Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
        let output = child.wait_with_output().unwrap();
        let stderr = stderr_of(&output);
        assert_eq!(output.status.code(), Some(code), "SIG{signal}: {stderr}");
        assert!(stderr.contains(&format!("SIG{signal}")), "{stderr}");
        assert_eq!(temp_files(&dir.path().join("out")), Vec::<String>::new());
    }
}

/// Case 2, SIGKILL: nothing can be done at the time; the next run into the folder removes the
/// temp file of the dead process and says so.
#[cfg(unix)]
#[test]
fn the_next_run_removes_the_temp_files_of_a_killed_run() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = long_simulate(dir.path());
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let out = dir.path().join("out");
    let left = temp_files(&out);
    assert_eq!(left.len(), 1, "a SIGKILL leaves its temp file: {left:?}");
    let (code, stderr) = run_in(
        dir.path(),
        &[
            "simulate",
            "--controller",
            "passive",
            "--duration",
            "0.01",
            "--out",
            "out",
        ],
    );
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains(&left[0]) && stderr.contains("killed"),
        "{stderr}"
    );
    assert_eq!(temp_files(&out), Vec::<String>::new());
}

/// Case 3: a disk that fills during the run (a 64 KiB tmpfs) fails the run with exit 1 and
/// leaves no temp file. Needs root to mount; skipped with a message otherwise.
#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let mount = dir.path().join("small");
    std::fs::create_dir(&mount).unwrap();
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&mount)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipped: mounting a tmpfs needs root");
        return;
    }
    // 0.19 s of passive rows is just over 64 KiB: the disk fills at the final flush.
    let result = std::panic::catch_unwind(|| {
        for duration in ["0.19", "0.5"] {
            let output = std::process::Command::new(bin())
                .current_dir(dir.path())
                .args([
                    "simulate",
                    "--controller",
                    "passive",
                    "--duration",
                    duration,
                ])
                .arg("--out")
                .arg(&mount)
                .output()
                .unwrap();
            let stderr2 = stderr_of(&output);
            assert_eq!(output.status.code(), Some(1), "{duration}: {stderr2}");
            assert!(stderr2.contains("No space left on device"), "{stderr2}");
            assert!(!stderr2.contains("IOError"), "no Debug dump: {stderr2}");
            assert_eq!(temp_files(&mount), Vec::<String>::new(), "{duration}");
        }
    });
    let _ = std::process::Command::new("umount").arg(&mount).status();
    if let Err(panic) = result {
        std::panic::resume_unwind(panic);
    }
}

/// Case 4: a full stderr does not panic; the exit code stays the input's (2). Case 5: a full
/// stdout fails the run (1), naming stdout.
#[cfg(target_os = "linux")]
#[test]
fn full_stderr_and_stdout_keep_their_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let full = || File::options().write(true).open("/dev/full").unwrap();
    let output = std::process::Command::new(bin())
        .current_dir(dir.path())
        .args(["simulate", "--dt", "7"])
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let output = std::process::Command::new(bin())
        .current_dir(dir.path())
        .args(["simulate", "--controller", "passive", "--duration", "0.01"])
        .stdout(full())
        .output()
        .unwrap();
    let stderr = stderr_of(&output);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("cannot write to stdout"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// Case 5: messages that say what to fix.
#[test]
fn messages_say_what_to_fix() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // a negative number is a value, rejected by the rule
    let (code, stderr) = run_in(d, &["simulate", "--dt", "-1e-4"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("`sim.dt` = -0.0001 must be"), "{stderr}");
    assert!(stderr.contains("(set by --dt)"), "{stderr}");
    // a huge number is printed short
    std::fs::write(d.join("big.toml"), "[sim]\nduration = 1e308\n").unwrap();
    let (code, stderr) = run_in(d, &["simulate", "--config", "big.toml"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("`sim.duration` = 1e308 must"), "{stderr}");
    assert!(!stderr.contains("0000000000"), "{stderr}");
    // the class conflict does not echo a long value
    let long = format!("[{}]", vec!["1.0"; 500].join(", "));
    std::fs::write(
        d.join("class.toml"),
        format!("[road.random]\nclass = \"C\"\nphi_n0 = {long}\n"),
    )
    .unwrap();
    let (code, stderr) = run_in(
        d,
        &["simulate", "--road", "random", "--config", "class.toml"],
    );
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("conflicts with `class`"), "{stderr}");
    assert!(stderr.len() < 1000, "{stderr}");
    // a bad config and a bad gains file are both reported
    std::fs::write(d.join("bad-gains.toml"), "[fstsmc]\nk1 = -1\n").unwrap();
    let (code, stderr) = run_in(
        d,
        &[
            "simulate",
            "--config",
            "big.toml",
            "--gains",
            "bad-gains.toml",
        ],
    );
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("big.toml") && stderr.contains("bad-gains.toml"),
        "{stderr}"
    );
    // an unreadable gains file is called the gains file
    let (code, stderr) = run_in(d, &["simulate", "--gains", "missing.toml"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("cannot read the gains file `missing.toml`"),
        "{stderr}"
    );
    // a road error is bad input for tune too, as for simulate
    for cmd in ["simulate", "tune"] {
        let (code, stderr) = run_in(
            d,
            &[cmd, "--road", "random", "--duration", "10000", "--out", "o"],
        );
        assert_eq!(code, Some(2), "{cmd}: {stderr}");
        assert!(stderr.contains("road is too long"), "{stderr}");
    }
}

/// Case 6: valid input that is almost certainly a mistake gets a warning, and the run goes on.
#[test]
fn nonsense_is_not_accepted_in_silence() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let gains = paper_gains_file(d);
    std::fs::write(d.join("late.toml"), "[road.bump]\nt0 = 1e308\n").unwrap();
    let (code, stderr) = run_in(
        d,
        &[
            "simulate",
            "--config",
            "late.toml",
            "--controller",
            "passive",
            "--duration",
            "0.1",
        ],
    );
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("warning: the bump road stays flat"),
        "{stderr}"
    );

    let (code, stderr) = run_in(
        d,
        &[
            "simulate",
            "--controller",
            "passive",
            "--duration",
            "0.1",
            "--gains",
        ]
        .iter()
        .copied()
        .chain([gains.to_str().unwrap()])
        .collect::<Vec<_>>(),
    );
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("is ignored: the passive controller has no gains"),
        "{stderr}"
    );

    let mut text = std::fs::read_to_string(&gains).unwrap();
    text = text.replace("k1 = ", "k1 = 1e6 #");
    std::fs::write(&gains, text).unwrap();
    let (_, stderr) = run_in(
        d,
        &[
            "simulate",
            "--duration",
            "0.1",
            "--gains",
            gains.to_str().unwrap(),
        ],
    );
    assert!(
        stderr.contains("gain `k1` = 1000000 is outside the tuning box"),
        "{stderr}"
    );
    let (_, stderr) = run_in(d, &["simulate"]);
    assert!(
        !stderr.contains("warning"),
        "the paper's run warns of nothing: {stderr}"
    );
}

/// Case 6: a second run into a folder another run holds fails at once with exit 2, naming the
/// holder; nothing of it is written.
#[test]
fn a_second_run_into_a_locked_folder_fails_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let lock = susp::files::lock::lock_dir(&out).unwrap();
    let (code, stderr) = run_in(
        dir.path(),
        &[
            "simulate",
            "--controller",
            "passive",
            "--duration",
            "0.01",
            "--out",
            "out",
        ],
    );
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "in use by another susp run (pid {})",
            std::process::id()
        )),
        "{stderr}"
    );
    assert!(!out.join("bump-passive.csv").exists());
    drop(lock);
    let (code, stderr) = run_in(
        dir.path(),
        &[
            "simulate",
            "--controller",
            "passive",
            "--duration",
            "0.01",
            "--out",
            "out",
        ],
    );
    assert_eq!(code, Some(0), "{stderr}");
}

/// Counts the subnormal numbers among the states and the body acceleration of every step.
#[derive(Default)]
struct Subnormals {
    count: usize,
    steps: usize,
}

impl susp::sim::Observer for Subnormals {
    fn observe(&mut self, s: &susp::sim::Sample) {
        self.steps += 1;
        self.count +=
            s.x.iter()
                .chain([&s.body_accel_m_s2])
                .filter(|v| v.is_subnormal())
                .count();
    }
}

/// Case 7: states that decay toward zero are flushed below 1e-150 instead of becoming
/// subnormal (which made long runs 50-fold slower). A bump of 1e-305 m puts the whole run in
/// the range where, without the flush, the states and their derivatives are subnormal from the
/// first steps; counted, not timed.
#[test]
fn decayed_states_never_become_subnormal() {
    for kind in ["passive", "fstsmc"] {
        let config = susp::config::from_str(&format!(
            "[road.bump]\nh = 1e-305\n[controller]\nkind = \"{kind}\"\n[sim]\nduration = 0.5\n"
        ))
        .unwrap();
        let scenario = config
            .scenario(susp::road::RoadKind::Bump, config.controller)
            .unwrap();
        let mut controller = config.controller(config.controller, &config.gains);
        let mut count = Subnormals::default();
        let metrics = susp::scenario::run(&scenario, &mut controller, &mut count).unwrap();
        assert_eq!(count.steps, 5001);
        assert_eq!(count.count, 0, "{kind}: subnormal values seen");
        // the comfort filter sees accelerations of ~1e-298 m/s^2 and stays normal too
        assert!(metrics.get("a_w_rms").is_none_or(|v| !v.is_subnormal()));
    }
}

/// Case 7, the comfort filter: an impulse decays through the Wk filter (0.4 Hz poles, slow)
/// to exactly zero without passing through subnormal outputs.
#[test]
fn the_comfort_filter_decays_to_zero_not_to_subnormals() {
    let mut wk = susp::metrics::iso2631::WkFilter::new(1000.0).unwrap();
    let mut subnormal = 0usize;
    let mut last = wk.process(1.0);
    // 1000 s at 1 kHz: e^-709 (the subnormal range) is reached after about 300 s
    for _ in 0..1_000_000 {
        last = wk.process(0.0);
        subnormal += usize::from(last.is_subnormal());
    }
    assert_eq!(subnormal, 0);
    assert_eq!(last, 0.0, "the flushed filter is at rest");
}

/// Case 8: Ctrl-C during a long compare sweep ends it cleanly: exit 130, the finished
/// comparison rows are written, the interrupted sweep is left out, and no temp file remains.
#[cfg(unix)]
#[test]
fn an_interrupted_compare_keeps_the_finished_rows() {
    use std::io::{BufRead, BufReader};
    let dir = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new(bin())
        .current_dir(dir.path())
        .args(["compare", "--roads", "bump", "--uncertainty", "1000000"])
        .args(["--out", "out"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the sweep starts once the comparison runs (one per controller) are done
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut seen = String::new();
    while !seen.contains("robustness:") {
        let mut line = String::new();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "{seen}");
        seen.push_str(&line);
    }
    std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{seen}{rest}");
    assert!(rest.contains("robustness sweep is left out"), "{rest}");
    let out = dir.path().join("out");
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + susp::control::ControllerKind::ALL.len(),
        "a header and one finished row per controller"
    );
    assert!(!out.join("robust.csv").exists());
    assert_eq!(temp_files(&out), Vec::<String>::new());
}

/// `susp ARGS` in `dir`, and its peak resident memory [bytes] (`ru_maxrss` of this child alone,
/// from `wait4`), with its exit code and stderr.
#[cfg(target_os = "linux")]
#[allow(
    clippy::zombie_processes,
    reason = "the child is reaped by wait4, not Child::wait"
)]
fn run_with_peak_memory(dir: &Path, args: &[&str]) -> (Option<i32>, String, u64) {
    use std::io::Read;
    let mut child = std::process::Command::new(bin())
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value; wait4 writes both out-parameters.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let reaped = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(reaped, pid, "wait4: {}", std::io::Error::last_os_error());
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    // ru_maxrss is in KiB on Linux
    (code, stderr, usage.ru_maxrss as u64 * 1024)
}

/// Issue 33: a measured profile of real size (100 MB, 4.6 million rows at 5 mm: 23 km) is read,
/// streaming: the run's peak memory grows by about the samples it keeps (16 bytes a row: the
/// time and the height), not by the file's size. The whole file in memory, as the reader once
/// held it, would add 100 MB on top of the samples.
#[cfg(target_os = "linux")]
#[test]
fn a_100_mb_profile_runs_in_about_the_memory_of_its_samples() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let write_profile = |name: &str, rows: usize| {
        let mut f = std::io::BufWriter::new(File::create(dir.path().join(name)).unwrap());
        f.write_all(b"x_m,z_m\n").unwrap();
        for i in 0..rows {
            // 5 mm spacing, a 1 cm sine of 2.3 m wavelength: a row of about 24 bytes
            let x_m = i as f64 * 0.005;
            let z_m = 0.01 * (x_m * std::f64::consts::TAU / 2.3).sin();
            writeln!(f, "{x_m:.3},{z_m:.9}").unwrap();
        }
        f.flush().unwrap();
    };
    let big_rows = 4_600_000;
    write_profile("big.csv", big_rows);
    write_profile("small.csv", 1000);
    let size = std::fs::metadata(dir.path().join("big.csv")).unwrap().len();
    assert!(size >= 100_000_000, "the profile is {size} bytes");
    let peak = |file: &str, out: &str| {
        let config = dir.path().join(format!("{file}.toml"));
        std::fs::write(
            &config,
            format!("[road]\nkind = \"profile\"\n[road.profile]\nfile = {file:?}\nspeed = 20.0\n"),
        )
        .unwrap();
        let config = config.to_str().unwrap().to_owned();
        let (code, stderr, bytes) = run_with_peak_memory(
            dir.path(),
            &[
                "simulate",
                "--config",
                &config,
                "--duration",
                "0.5",
                "--out",
                out,
            ],
        );
        assert_eq!(code, Some(0), "{file}: {stderr}");
        bytes
    };
    let base = peak("small.csv", "small");
    let big = peak("big.csv", "big");
    let samples = 16 * big_rows as u64;
    let growth = big.saturating_sub(base);
    eprintln!(
        "100 MB profile: peak {} MB, base {} MB, growth {} MB for {} MB of samples",
        big / 1_000_000,
        base / 1_000_000,
        growth / 1_000_000,
        samples / 1_000_000
    );
    assert!(
        growth < samples + samples / 4,
        "the run grew by {growth} bytes for {samples} bytes of samples ({size}-byte file)"
    );
}
