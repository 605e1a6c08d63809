//! Tests: cli. The `susp` binary as a user runs it, each test in its own folder: files written,
//! their format, JSON on stdout, exit codes (0 ok, 2 bad input, 1 a failed run), kept partial
//! results, and a closed stdout.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Stdio;

use assert_cmd::Command;

const HEADER: &str = "t,xr,xs,vs,xu,vu,fa,xv,u,fd,acc,susp_defl,tire_defl";
const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// `susp` started in `dir`.
fn susp(dir: &Path) -> Command {
    let mut cmd = Command::cargo_bin("susp").expect("the susp binary is built");
    cmd.current_dir(dir);
    cmd
}

/// `susp simulate --out <dir>/out ARGS`, expected to succeed; returns stdout and stderr.
fn simulate_ok(dir: &Path, args: &[&str]) -> (String, String) {
    let out = dir.join("out");
    let output = susp(dir)
        .arg("simulate")
        .arg("--out")
        .arg(&out)
        .args(args)
        .output()
        .unwrap();
    let stdout = String::from_utf8(output.stdout).unwrap();
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert_eq!(
        output.status.code(),
        Some(0),
        "susp simulate {args:?}\nstdout:\n{stdout}\nstderr:\n{stderr}"
    );
    (stdout, stderr)
}

/// Runs `susp simulate --out <dir>/out ARGS`, expecting exit code `code`; returns stderr.
fn simulate_fails(dir: &Path, args: &[&str], code: i32) -> String {
    let output = susp(dir)
        .arg("simulate")
        .arg("--out")
        .arg(dir.join("out"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert_eq!(
        output.status.code(),
        Some(code),
        "susp simulate {args:?}\nstderr:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

/// The names of the files in `dir` (none if it does not exist).
fn files_in(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    // the run's lock file is removed when it ends (`susp::files::lock`), so every name counts
    let mut names: Vec<String> = entries
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A run's CSV: the header line and the rows as numbers.
fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().expect("a header row").to_string();
    let rows = lines
        .map(|line| {
            line.split(',')
                .map(|v| {
                    v.parse::<f64>()
                        .unwrap_or_else(|_| panic!("bad number in {line}"))
                })
                .collect()
        })
        .collect();
    (header, rows)
}

fn column(header: &str, name: &str) -> usize {
    header.split(',').position(|c| c == name).unwrap()
}

/// Checks the time column: starts at 0 and advances by `step`.
fn assert_time_steps(rows: &[Vec<f64>], step: f64) {
    assert_eq!(rows[0][0], 0.0);
    for (i, pair) in rows.windows(2).enumerate() {
        let dt = pair[1][0] - pair[0][0];
        assert!(
            (dt - step).abs() < 1e-9,
            "row {}: t advances by {dt}",
            i + 1
        );
    }
}

fn write_config(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn simulate_bump_passive_writes_its_csv_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    simulate_ok(dir.path(), &["--road", "bump", "--controller", "passive"]);
    let out = dir.path().join("out");
    assert_eq!(
        files_in(&out),
        [
            "bump-metrics.csv",
            "bump-passive.csv",
            "bump.png",
            "manifest.toml"
        ]
    );

    let (header, rows) = read_csv(&out.join("bump-passive.csv"));
    assert_eq!(header, HEADER);
    assert_eq!(rows.len(), 30_001, "3 s at dt = 1e-4, t = 0 included");
    assert!(rows.iter().all(|r| r.len() == 13));
    assert_time_steps(&rows, 1e-4);
    assert!((rows[30_000][0] - 3.0).abs() < 1e-9);
    // The road is the paper's bump: 0 before 0.2 s, 5 cm at its top (0.45 s).
    let xr = column(&header, "xr");
    assert_eq!(rows[1_000][xr], 0.0);
    assert!((rows[4_500][xr] - 0.05).abs() < 1e-9, "{}", rows[4_500][xr]);
    // Passive: no actuator.
    for name in ["fa", "xv", "u", "fd"] {
        let c = column(&header, name);
        assert!(
            rows.iter().all(|r| r[c] == 0.0),
            "{name} is not 0 in passive"
        );
    }

    let png = std::fs::read(out.join("bump.png")).unwrap();
    assert!(png.starts_with(&PNG_SIGNATURE), "not a PNG");
}

#[test]
fn simulate_two_bumps_and_random_write_their_files() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "--road",
        "two-bumps",
        "--controller",
        "passive",
        "--duration",
        "1",
    ];
    simulate_ok(dir.path(), &args);
    let out = dir.path().join("out");
    assert_eq!(
        files_in(&out),
        [
            "manifest.toml",
            "two-bumps-metrics.csv",
            "two-bumps-passive.csv",
            "two-bumps.png"
        ]
    );
    let (header, rows) = read_csv(&out.join("two-bumps-passive.csv"));
    assert_eq!(header, HEADER);
    assert_eq!(rows.len(), 10_001);
    // The first bump: 5 cm at its top, t = 0.625 s.
    assert!((rows[6_250][column(&header, "xr")] - 0.05).abs() < 1e-9);

    let dir = tempfile::tempdir().unwrap();
    let args = ["--road", "random", "--seed", "7", "--controller", "passive"];
    simulate_ok(dir.path(), &[&args[..], &["--duration", "1"]].concat());
    let out = dir.path().join("out");
    assert_eq!(
        files_in(&out),
        [
            "manifest.toml",
            "random-metrics.csv",
            "random-passive.csv",
            "random.png"
        ]
    );
    let (header, rows) = read_csv(&out.join("random-passive.csv"));
    assert_eq!(header, HEADER);
    assert_eq!(rows.len(), 10_001);
    let xr = column(&header, "xr");
    assert!(rows.iter().any(|r| r[xr] != 0.0), "the random road is flat");
    let png = std::fs::read(out.join("random.png")).unwrap();
    assert!(png.starts_with(&PNG_SIGNATURE));
}

#[test]
fn simulate_fstsmc_writes_both_runs() {
    let dir = tempfile::tempdir().unwrap();
    let (stdout, _) = simulate_ok(
        dir.path(),
        &["--controller", "fstsmc", "--duration", "1", "--every", "5"],
    );
    let out = dir.path().join("out");
    assert_eq!(
        files_in(&out),
        [
            "bump-fstsmc.csv",
            "bump-metrics.csv",
            "bump-passive.csv",
            "bump.png",
            "manifest.toml"
        ]
    );
    let (header, active) = read_csv(&out.join("bump-fstsmc.csv"));
    assert_eq!(header, HEADER);
    assert_eq!(active.len(), 2_001);
    let (fd, fa) = (column(&header, "fd"), column(&header, "fa"));
    assert!(active.iter().any(|r| r[fd] != 0.0), "fd is 0 throughout");
    assert!(active.iter().any(|r| r[fa] != 0.0), "fa is 0 throughout");
    let (_, passive) = read_csv(&out.join("bump-passive.csv"));
    assert!(passive.iter().all(|r| r[fd] == 0.0));
    // The table names both runs.
    assert!(
        stdout.contains("passive") && stdout.contains("fstsmc"),
        "{stdout}"
    );
}

/// The ideal actuator has no valve: its runs record u = 0 and report no valve measure (the
/// force loop's output, computed by the controller, drives nothing), and the header says no
/// force loop runs; the hydraulic actuator's run of the same law has them.
#[test]
fn the_ideal_actuators_runs_have_no_valve_and_no_force_loop() {
    for (actuator, has_valve) in [("ideal", false), ("hydraulic", true)] {
        let dir = tempfile::tempdir().unwrap();
        let config = write_config(dir.path(), &format!("[actuator]\nkind = \"{actuator}\"\n"));
        let config = config.to_str().unwrap();
        let args = ["--config", config, "--controller", "lqr", "--duration", "1"];
        let (table, _) = simulate_ok(dir.path(), &args);
        assert_eq!(table.contains("force loop pid"), has_valve, "{table}");
        assert_eq!(table.contains("no force loop"), !has_valve, "{table}");
        let (header, active) = read_csv(&dir.path().join("out/bump-lqr.csv"));
        let u = column(&header, "u");
        assert_eq!(active.iter().any(|r| r[u] != 0.0), has_valve, "{actuator}");
        let mut json_args = args.to_vec();
        json_args.push("--json");
        let (doc, _) = simulate_ok(dir.path(), &json_args);
        let doc: serde_json::Value = serde_json::from_str(&doc).unwrap();
        let lqr = &doc["metrics"]["lqr"];
        assert!(
            lqr["peak_actuator_force_n"].as_f64().unwrap() > 0.0,
            "{actuator}"
        );
        for key in [
            "rms_valve_v",
            "valve_chatter_v_s",
            "valve_saturation_fraction",
        ] {
            assert_eq!(
                lqr[key].as_f64().unwrap() != 0.0,
                has_valve,
                "{actuator}: {key}"
            );
        }
    }
}

#[test]
fn simulate_json_prints_one_document_with_both_runs() {
    let dir = tempfile::tempdir().unwrap();
    let (stdout, _) = simulate_ok(
        dir.path(),
        &[
            "--controller",
            "fstsmc",
            "--json",
            "--duration",
            "1",
            "--every",
            "100",
        ],
    );
    let doc: serde_json::Value = serde_json::from_str(&stdout)
        .unwrap_or_else(|e| panic!("stdout is not one JSON document: {e}\n{stdout}"));
    assert_eq!(doc["road"], "bump");
    assert_eq!(doc["controllers"], serde_json::json!(["passive", "fstsmc"]));
    for run in ["passive", "fstsmc"] {
        let metrics = doc["metrics"][run]
            .as_object()
            .unwrap_or_else(|| panic!("no metrics for {run}: {doc}"));
        assert!(!metrics.is_empty());
        assert!(
            metrics.values().all(|v| v.is_number()),
            "{run}: every metric is a number: {metrics:?}"
        );
    }
    assert!(doc["improvement_over_passive_percent"].is_object(), "{doc}");
    // the two runs, the metrics, the figure and the manifest
    assert_eq!(doc["files"].as_array().map(Vec::len), Some(5), "{doc}");
}

#[test]
fn every_n_thins_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    simulate_ok(dir.path(), &["--controller", "passive", "--every", "10"]);
    let (_, rows) = read_csv(&dir.path().join("out/bump-passive.csv"));
    assert_eq!(rows.len(), 3_001);
    assert_time_steps(&rows, 1e-3);
}

#[test]
fn the_same_seed_gives_the_same_random_road_and_another_seed_another() {
    let run = |seed: &str| {
        let dir = tempfile::tempdir().unwrap();
        let args = [
            "--road",
            "random",
            "--controller",
            "passive",
            "--duration",
            "0.5",
        ];
        simulate_ok(dir.path(), &[&args[..], &["--seed", seed]].concat());
        std::fs::read(dir.path().join("out/random-passive.csv")).unwrap()
    };
    let a = run("7");
    assert!(a.len() > 1000);
    assert_eq!(a, run("7"), "the same seed gave different CSVs");
    assert_ne!(a, run("8"), "different seeds gave the same CSV");
}

#[test]
fn an_unknown_config_key_is_bad_input_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let config = write_config(dir.path(), "[vehicle]\nms = 290\nspring_rate = 1\n");
    let stderr = simulate_fails(
        dir.path(),
        &[
            "--config",
            config.to_str().unwrap(),
            "--controller",
            "passive",
        ],
        2,
    );
    assert!(stderr.contains("vehicle.spring_rate"), "{stderr}");
    assert!(stderr.contains("case.toml"), "the file is named: {stderr}");
    assert_eq!(files_in(&dir.path().join("out")), Vec::<String>::new());
}

#[test]
fn bad_flags_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let stderr = simulate_fails(dir.path(), &["--road", "gravel"], 2);
    assert!(stderr.contains("gravel"), "{stderr}");
    simulate_fails(dir.path(), &["--controller", "hinf"], 2);
    simulate_fails(dir.path(), &["--every", "0"], 2);
    simulate_fails(dir.path(), &["--dt", "abc"], 2);
    let stderr = simulate_fails(dir.path(), &["--dt", "0"], 2);
    assert!(
        stderr.contains("sim.dt") && stderr.contains("--dt"),
        "{stderr}"
    );
    let stderr = simulate_fails(dir.path(), &["--duration=-1"], 2);
    assert!(stderr.contains("--duration"), "{stderr}");
    assert_eq!(files_in(&dir.path().join("out")), Vec::<String>::new());
}

#[test]
fn a_missing_config_file_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let stderr = simulate_fails(dir.path(), &["--config", "nowhere.toml"], 2);
    assert!(stderr.contains("nowhere.toml"), "{stderr}");
    let stderr = simulate_fails(dir.path(), &["--gains", "no-gains.toml"], 2);
    assert!(stderr.contains("no-gains.toml"), "{stderr}");
    assert_eq!(files_in(&dir.path().join("out")), Vec::<String>::new());
}

#[test]
fn an_out_folder_that_cannot_be_created_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("plain-file");
    std::fs::write(&file, "not a folder").unwrap();
    for out in [file.join("out"), file.clone()] {
        // A run that long would take minutes: the check comes before any work.
        let started = std::time::Instant::now();
        let output = susp(dir.path())
            .args(["simulate", "--controller", "passive", "--duration", "3000"])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8(output.stderr).unwrap();
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("output folder"), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(started.elapsed().as_secs() < 20, "the run started");
    }
    assert_eq!(files_in(dir.path()), ["plain-file"]);
}

#[test]
fn a_divergence_fails_the_run_and_keeps_the_rows_computed() {
    let dir = tempfile::tempdir().unwrap();
    let config = write_config(dir.path(), "[sim]\nmax_displacement = 0.001\n");
    let stderr = simulate_fails(
        dir.path(),
        &[
            "--config",
            config.to_str().unwrap(),
            "--controller",
            "passive",
        ],
        1,
    );
    assert!(stderr.contains("diverged"), "{stderr}");
    assert!(
        stderr.contains("`xs`") || stderr.contains("`xu`"),
        "{stderr}"
    );
    assert!(stderr.contains("t = "), "the time is named: {stderr}");
    assert!(stderr.contains("bump-passive.partial.csv"), "{stderr}");
    let out = dir.path().join("out");
    assert_eq!(files_in(&out), ["bump-passive.partial.csv"]);
    let (header, rows) = read_csv(&out.join("bump-passive.partial.csv"));
    assert_eq!(header, HEADER);
    // The bump starts at 0.2 s: the run went that far and stopped well before its end.
    assert!(
        rows.len() > 2_000 && rows.len() < 30_001,
        "{} rows",
        rows.len()
    );
}

#[test]
fn a_diverging_controller_keeps_the_passive_run_and_its_own_partial_rows() {
    let dir = tempfile::tempdir().unwrap();
    // A force-loop gain far beyond any sensible one, without the valve limit.
    let config = write_config(
        dir.path(),
        "[actuator]\nsaturate = false\n[gains]\nkp = 1e9\nkd = 0\n",
    );
    let stderr = simulate_fails(
        dir.path(),
        &[
            "--config",
            config.to_str().unwrap(),
            "--controller",
            "fstsmc",
        ],
        1,
    );
    assert!(stderr.contains("diverged"), "{stderr}");
    assert!(stderr.contains("t = "), "{stderr}");
    let out = dir.path().join("out");
    assert_eq!(
        files_in(&out),
        ["bump-fstsmc.partial.csv", "bump-passive.csv"]
    );
}

/// A reader that goes away (`susp simulate --json | head -c1`) is not a failure.
#[test]
fn a_closed_stdout_is_not_a_failure() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("susp"))
        .current_dir(dir.path())
        .args(["simulate", "--road", "random", "--json", "--duration", "1"])
        .args(["--every", "100", "--out", "out"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 1];
    stdout.read_exact(&mut first).unwrap();
    assert_eq!(&first, b"{");
    drop(stdout);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// The same with the reader gone before `susp` writes anything, so the write certainly fails
/// with a broken pipe (the JSON is smaller than a pipe's buffer, so closing after the first
/// byte may not make any write fail).
#[cfg(unix)]
#[test]
fn a_stdout_closed_before_the_write_is_not_a_failure() {
    use std::os::fd::OwnedFd;
    use std::os::unix::net::UnixStream;
    for json in [true, false] {
        let dir = tempfile::tempdir().unwrap();
        let (ours, theirs) = UnixStream::pair().unwrap();
        drop(ours);
        let mut cmd = std::process::Command::new(assert_cmd::cargo::cargo_bin("susp"));
        cmd.current_dir(dir.path())
            .args(["simulate", "--controller", "passive", "--duration", "0.5"])
            .args(["--out", "out"]);
        if json {
            cmd.arg("--json");
        }
        let output = cmd
            .stdout(Stdio::from(OwnedFd::from(theirs)))
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        let stderr = String::from_utf8(output.stderr).unwrap();
        assert_eq!(output.status.code(), Some(0), "json {json}: {stderr}");
        assert!(!stderr.contains("panicked"), "json {json}: {stderr}");
        assert!(!stderr.contains("error"), "json {json}: {stderr}");
        // The files were still written.
        assert_eq!(
            files_in(&dir.path().join("out")),
            [
                "bump-metrics.csv",
                "bump-passive.csv",
                "bump.png",
                "manifest.toml"
            ]
        );
    }
}

#[test]
fn each_bad_input_file_is_exit_2_with_the_words_that_say_what_to_fix() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // (flag, file text, words the message must contain)
    let cases: [(&str, &str, &[&str]); 8] = [
        (
            "--config",
            "[vehicle]\nms = \n",
            &["bad.toml", "line 2", "column"],
        ),
        (
            "--config",
            "[vehicle]\nms = \"heavy\"\n",
            &["vehicle.ms", "heavy", "number"],
        ),
        (
            "--config",
            "[vehicle]\nms = nan\n",
            &["vehicle.ms", "nan", "finite"],
        ),
        (
            "--config",
            "[actuator]\ntau = -inf\n",
            &["actuator.tau", "-inf"],
        ),
        (
            "--config",
            "[sim]\ndt = 1e-4\nts = 1.5e-4\n",
            &["sim.ts", "multiple"],
        ),
        (
            "--config",
            "[vehicle]\nms = 0\nkt = -1\n",
            &["vehicle.ms", "vehicle.kt", "2 invalid"],
        ),
        ("--gains", "c = 1.0\n", &["gamma", "missing"]),
        (
            "--gains",
            "c = 1.0\ngamma = 0.1\nmu = 1.0\nk1 = 50.0\nk2 = 5e-4\nkp = 1.0\nki = 1.0\nkd = 1.0\nextra = 2.0\n",
            &["extra", "not a known key"],
        ),
    ];
    for (flag, text, words) in cases {
        let path = d.join("bad.toml");
        std::fs::write(&path, text).unwrap();
        let stderr = simulate_fails(d, &[flag, path.to_str().unwrap()], 2);
        for w in words {
            assert!(
                stderr.contains(w),
                "{flag} {text:?}: `{w}` not in\n{stderr}"
            );
        }
        assert_eq!(
            files_in(&d.join("out")),
            Vec::<String>::new(),
            "nothing written for {text:?}"
        );
    }
    // A config path that cannot be read as a file (a folder).
    let stderr = simulate_fails(d, &["--config", d.to_str().unwrap()], 2);
    assert!(stderr.contains("cannot read the config file"), "{stderr}");
}
