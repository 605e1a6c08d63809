//! Tests: the record of an output folder (`manifest.toml`, issue 34) and `susp rerun`. Every
//! subcommand that writes a folder records each of its files with the size and SHA-256 that
//! coreutils' `sha256sum` computes independently, the command line, the seeds and the resolved
//! configuration, which reads back with `--config`; the JSON output carries the same block;
//! `susp rerun` reproduces a folder bit for bit and names a file whose bits differ.

use std::path::Path;
use std::process::Command as Process;

use assert_cmd::Command;
use toml::Table;

fn susp(dir: &Path) -> Command {
    let mut cmd = Command::cargo_bin("susp").expect("the susp binary is built");
    cmd.current_dir(dir);
    cmd
}

/// Runs `susp ARGS` in `dir`, expecting exit code `code`; returns stdout and stderr.
fn run(dir: &Path, args: &[&str], code: i32) -> (String, String) {
    let output = susp(dir).args(args).output().unwrap();
    let stdout = String::from_utf8(output.stdout).unwrap();
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert_eq!(
        output.status.code(),
        Some(code),
        "susp {args:?}\nstdout:\n{stdout}\nstderr:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    (stdout, stderr)
}

fn manifest(out: &Path) -> Table {
    let text = std::fs::read_to_string(out.join("manifest.toml")).expect("manifest.toml written");
    text.parse().expect("manifest.toml is TOML")
}

/// The SHA-256 of a file by coreutils, not by the crate `susp` uses.
fn sha256sum(path: &Path) -> String {
    let out = Process::new("sha256sum").arg(path).output().unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()[..64].to_string()
}

/// The manifest lists every other file of the folder, each once, with its true size and hash.
fn check_files(out: &Path) -> Table {
    let m = manifest(out);
    let files = m["files"].as_array().expect("[[files]]");
    let mut listed: Vec<String> = files
        .iter()
        .map(|f| {
            let name = f["path"].as_str().unwrap().to_string();
            let path = out.join(&name);
            let bytes = std::fs::metadata(&path).unwrap().len();
            assert_eq!(f["bytes"].as_integer(), Some(bytes as i64), "{name}");
            assert_eq!(
                f["sha256"].as_str(),
                Some(sha256sum(&path).as_str()),
                "{name}"
            );
            name
        })
        .collect();
    listed.sort();
    let mut present = files_under(out, "");
    present.retain(|n| n != "manifest.toml");
    present.sort();
    assert_eq!(listed, present, "the manifest of {}", out.display());
    m
}

/// The files under `dir`, `/`-separated paths relative to it (`prefix` their folder's).
fn files_under(dir: &Path, prefix: &str) -> Vec<String> {
    let mut names = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let e = e.unwrap();
        let name = format!("{prefix}{}", e.file_name().to_string_lossy());
        if e.file_type().unwrap().is_dir() {
            names.extend(files_under(&e.path(), &format!("{name}/")));
        } else {
            names.push(name);
        }
    }
    names
}

fn seeds(m: &Table) -> Vec<(String, i64)> {
    m["run"]["seeds"]
        .as_table()
        .unwrap()
        .iter()
        .map(|(k, v)| (k.clone(), v.as_integer().unwrap()))
        .collect()
}

#[test]
fn simulate_records_its_build_command_configuration_and_files() {
    let dir = tempfile::tempdir().unwrap();
    let (stdout, _) = run(
        dir.path(),
        &[
            "simulate", "--road", "random", "--seed", "7", "--out", "out",
        ],
        0,
    );
    assert!(stdout.contains("wrote out/manifest.toml"), "{stdout}");
    let m = check_files(&dir.path().join("out"));
    assert_eq!(
        m["susp"]["version"].as_str(),
        Some(env!("CARGO_PKG_VERSION"))
    );
    let commit = m["susp"]["commit"].as_str().unwrap();
    assert!(
        commit.is_empty() || commit.len() == 40 && commit.chars().all(|c| c.is_ascii_hexdigit()),
        "{commit}"
    );
    let command: Vec<&str> = m["run"]["command"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(
        command[1..],
        [
            "simulate", "--road", "random", "--seed", "7", "--out", "out"
        ]
    );
    assert_eq!(seeds(&m), [("road.random.seed".to_string(), 7)]);
    assert_eq!(m["config"]["road"]["random"]["seed"].as_integer(), Some(7));
    assert_eq!(m["run"]["isa"].as_str(), Some("scalar"));
    assert_eq!(m["run"]["lanes"].as_integer(), Some(1));
    assert!(m["run"]["threads"].as_integer().unwrap() >= 1);
    let started = m["run"]["started"].as_str().unwrap();
    assert_eq!(started.len(), 20, "RFC 3339 to the second: {started}");
    assert!(
        started.starts_with("20") && started.ends_with('Z'),
        "{started}"
    );
    assert!(m["run"]["wall_seconds"].as_float().unwrap() > 0.0);
    // the paper's gains, as the run used them
    assert_eq!(m["gains"]["k1"].as_float(), Some(59.4735));
    // the recorded configuration is a configuration: it reads back and runs the same bits
    let config = dir.path().join("recorded.toml");
    std::fs::write(&config, m["config"].as_table().unwrap().to_string()).unwrap();
    run(
        dir.path(),
        &["simulate", "--config", "recorded.toml", "--out", "again"],
        0,
    );
    assert_eq!(
        std::fs::read(dir.path().join("out/random-fstsmc.csv")).unwrap(),
        std::fs::read(dir.path().join("again/random-fstsmc.csv")).unwrap()
    );
}

#[test]
fn the_json_output_carries_the_manifest_as_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let (stdout, _) = run(
        dir.path(),
        &["simulate", "--road", "bump", "--json", "--out", "out"],
        0,
    );
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let recorded = serde_json::to_value(manifest(&dir.path().join("out"))).unwrap();
    assert_eq!(doc["provenance"], recorded);
    assert!(doc["provenance"]["config"]["vehicle"].is_object());
}

#[test]
fn rerun_reproduces_a_folder_and_names_a_file_that_differs() {
    let dir = tempfile::tempdir().unwrap();
    run(
        dir.path(),
        &["simulate", "--road", "bump", "--out", "out"],
        0,
    );
    let (stdout, _) = run(dir.path(), &["rerun", "out", "--out", "again"], 0);
    let verdicts: Vec<&str> = stdout
        .lines()
        .filter(|l| l.contains(".csv") || l.contains(".png"))
        .collect();
    assert_eq!(verdicts.len(), 4, "{stdout}");
    assert!(
        verdicts
            .iter()
            .all(|l| l.trim_start().starts_with("identical")),
        "{stdout}"
    );
    for name in [
        "bump-passive.csv",
        "bump-fstsmc.csv",
        "bump-metrics.csv",
        "bump.png",
    ] {
        assert_eq!(
            std::fs::read(dir.path().join("out").join(name)).unwrap(),
            std::fs::read(dir.path().join("again").join(name)).unwrap(),
            "{name}"
        );
    }
    check_files(&dir.path().join("again"));

    // a record whose hash is not the run's: exit 1, naming the file
    let path = dir.path().join("out/manifest.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let sha = sha256sum(&dir.path().join("out/bump.png"));
    std::fs::write(&path, text.replace(&sha, &"0".repeat(64))).unwrap();
    let (stdout, stderr) = run(dir.path(), &["rerun", "out", "--out", "third"], 1);
    assert!(stdout.contains("DIFFERS  bump.png"), "{stdout}");
    assert!(stdout.contains("identical  bump-fstsmc.csv"), "{stdout}");
    assert!(stderr.contains("bump.png"), "{stderr}");

    // no record, or the recorded folder as --out: bad input
    let (_, stderr) = run(dir.path(), &["rerun", "nowhere", "--out", "x"], 2);
    assert!(stderr.contains("nowhere/manifest.toml"), "{stderr}");
    let (_, stderr) = run(dir.path(), &["rerun", "out", "--out", "out"], 2);
    assert!(stderr.contains("--out"), "{stderr}");
}

#[test]
fn every_subcommand_records_its_folder_and_reruns_to_the_same_bits() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    run(
        d,
        &[
            "tune", "--colony", "8", "--cycles", "2", "--road", "random", "--out", "tune",
        ],
        0,
    );
    let m = check_files(&d.join("tune"));
    assert_eq!(
        seeds(&m),
        [
            ("road.random.seed".to_string(), 0),
            ("tune.seed".to_string(), 1)
        ]
    );
    assert!(m["run"]["lanes"].as_integer().unwrap() >= 1);
    // compare with a gains file: the file goes into the record and is given again
    run(
        d,
        &[
            "compare",
            "--roads",
            "bump,random",
            "--controllers",
            "fstsmc,lqr",
            "--gains",
            "tune/gains.toml",
            "--uncertainty",
            "2",
            "--out",
            "compare",
        ],
        0,
    );
    let m = check_files(&d.join("compare"));
    assert_eq!(
        m["gains_file"]["text"].as_str().unwrap(),
        std::fs::read_to_string(d.join("tune/gains.toml")).unwrap()
    );
    assert_eq!(
        seeds(&m),
        [
            ("road.random.seed".to_string(), 0),
            ("uncertainty.seed".to_string(), 1)
        ]
    );
    run(d, &["response", "--points", "3", "--out", "response"], 0);
    check_files(&d.join("response"));
    run(d, &["figures", "--out", "figures"], 0);
    check_files(&d.join("figures"));
    run(d, &["limit", "--points", "3", "--out", "limit"], 0);
    check_files(&d.join("limit"));
    // a front: its gains files in pareto/ are recorded with their folder
    run(
        d,
        &[
            "tune",
            "--pareto",
            "weighted_rms_accel_m_s2,rms_tire_load_ratio",
            "--evaluations",
            "60",
            "--out",
            "front",
        ],
        0,
    );
    let m = check_files(&d.join("front"));
    assert!(
        m["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f["path"].as_str() == Some("pareto/point-1.toml"))
    );
    for folder in ["tune", "compare", "response", "figures", "limit", "front"] {
        let again = format!("{folder}-again");
        let (stdout, _) = run(d, &["rerun", folder, "--out", &again], 0);
        assert!(
            !stdout.contains("DIFFERS") && !stdout.contains("MISSING"),
            "{stdout}"
        );
        assert!(stdout.contains("identical"), "{stdout}");
    }
}

#[test]
fn report_writes_one_self_contained_page_of_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    run(
        d,
        &[
            "compare", "--roads", "bump", "--format", "both", "--out", "cmp",
        ],
        0,
    );
    let (stdout, _) = run(d, &["report", "cmp"], 0);
    assert!(stdout.contains("wrote cmp/report.html"), "{stdout}");
    let html = std::fs::read_to_string(d.join("cmp/report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // every SVG inlined once (no PNG twice: the SVG of the same figure stands for it)
    let svgs = std::fs::read_dir(d.join("cmp"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "svg")
        })
        .count();
    assert!(svgs >= 2);
    assert_eq!(html.matches("<svg class=\"figure\"").count(), svgs);
    assert_eq!(html.matches("data:image/png;base64,").count(), 0);
    // the tables, the provenance and the configuration
    assert!(html.contains("<h3>compare.md</h3>") && html.contains("<td>fstsmc</td>"));
    let m = manifest(&d.join("cmp"));
    for f in m["files"].as_array().unwrap() {
        assert!(html.contains(f["sha256"].as_str().unwrap()));
    }
    assert!(html.contains("[vehicle]"), "the configuration as TOML");
    assert!(!html.contains("<script") && !html.contains("src=\"http"));

    // a PNG-only folder: the figure inlined as a data: URI
    run(d, &["simulate", "--road", "bump", "--out", "sim"], 0);
    run(d, &["report", "sim"], 0);
    let html = std::fs::read_to_string(d.join("sim/report.html")).unwrap();
    assert_eq!(html.matches("data:image/png;base64,").count(), 1);
    assert!(html.contains("<h3>bump-metrics.csv</h3>"));
    assert!(html.contains("too long to show") || html.contains("Too long to show"));

    let (_, stderr) = run(d, &["report", "nowhere"], 2);
    assert!(stderr.contains("nowhere/manifest.toml"), "{stderr}");
}
