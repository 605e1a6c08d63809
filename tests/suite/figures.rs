//! Tests: `susp figures` and `simulate --signals`, as a user runs them.

use std::path::Path;

use assert_cmd::Command;

fn susp(dir: &Path) -> Command {
    let mut cmd = Command::cargo_bin("susp").expect("the susp binary is built");
    cmd.current_dir(dir);
    cmd
}

/// Every figure of the paper (Figs 3-18): the SVG is well-formed XML 3.5 in wide with a
/// 1050 px view box, the PNG decodes at 1050 px wide with the same height as the SVG's view box.
#[test]
fn figures_writes_every_file_in_both_formats() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    let output = susp(dir.path())
        .args(["figures", "--format", "both", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    let mut names = vec!["fig06-membership".to_string()];
    for (road, n) in [("bump", 3), ("two-bumps", 4), ("random", 5)] {
        let case = 4 * (n - 3) + 7;
        names.push(format!("fig{n:02}-road-{road}"));
        names.push(format!("fig{case:02}-force-{road}"));
        names.push(format!("fig{:02}-body-displacement-{road}", case + 1));
        names.push(format!("fig{:02}-suspension-deflection-{road}", case + 2));
        names.push(format!("fig{:02}-body-accel-{road}", case + 3));
    }
    assert_eq!(names.len(), 16, "Figs 3-18");
    let mut listed: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    let mut expected: Vec<String> = names
        .iter()
        .flat_map(|n| [format!("{n}.png"), format!("{n}.svg")])
        .collect();
    expected.push("manifest.toml".into());
    expected.sort();
    assert_eq!(listed, expected);
    for name in &names {
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
        let root = doc.root_element();
        assert_eq!(root.attribute("width"), Some("3.5in"), "{name}");
        let view: Vec<u32> = root
            .attribute("viewBox")
            .unwrap()
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(view[..3], [0, 0, 1050], "{name}");
        let png = std::fs::read(out.join(format!("{name}.png"))).unwrap();
        let mut reader = png::Decoder::new(png.as_slice()).read_info().unwrap();
        let (w, h) = (reader.info().width, reader.info().height);
        assert_eq!((w, h), (1050, view[3]), "{name}: PNG and SVG sizes");
        let mut buf = vec![0; reader.output_buffer_size()];
        reader.next_frame(&mut buf).expect("PNG data decodes");
    }
    // Figs 8 and 9 of case 1: the active body displacement is under 5 % of passive's, so an
    // enlarged panel is drawn (its caption in the SVG)
    let fig08 = std::fs::read_to_string(out.join("fig08-body-displacement-bump.svg")).unwrap();
    assert!(fig08.contains("Enlarged: fstsmc"));
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

/// `--signals` adds s, phi_hat, m, xi_xi, f_hat, uc: finite for fstsmc at every row, and uc
/// times the nominal Ms (320 kg) is the desired force column (the same computation); empty for
/// passive; without the flag the columns are absent.
#[test]
fn signals_columns_are_finite_for_fstsmc_and_empty_for_passive() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let status = susp(dir.path())
        .args([
            "simulate",
            "--controller",
            "fstsmc",
            "--every",
            "50",
            "--signals",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        status.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let signals = ["s", "phi_hat", "m", "xi_xi", "f_hat", "uc"];
    let (header, rows) = read_csv(&out.join("bump-fstsmc.csv"));
    assert_eq!(header[13..], signals);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let ms = susp::testing::paper_config().vehicle.sprung_mass_kg;
    for r in &rows {
        for s in signals {
            let v: f64 = r[col(s)]
                .parse()
                .unwrap_or_else(|_| panic!("{s} = `{}`", r[col(s)]));
            assert!(v.is_finite(), "{s}");
        }
        let uc: f64 = r[col("uc")].parse().unwrap();
        let fd: f64 = r[col("fd")].parse().unwrap();
        assert_eq!(ms * uc, fd, "Fd = Ms uc bit for bit");
        let xi: f64 = r[col("xi_xi")].parse().unwrap();
        assert!(
            (1.0 / 625.0 - 1e-15..=1.0 + 1e-15).contains(&xi),
            "xi.xi = {xi}"
        );
    }
    // xi.xi > 0 and phi_hat grows from 0 once s != 0
    assert!(
        rows.iter()
            .any(|r| r[col("phi_hat")].parse::<f64>().unwrap() > 0.0)
    );
    let (header, rows) = read_csv(&out.join("bump-passive.csv"));
    assert_eq!(header[13..], signals);
    assert!(rows.iter().all(|r| r[13..].iter().all(String::is_empty)));

    let plain = dir.path().join("plain");
    susp(dir.path())
        .args([
            "simulate",
            "--controller",
            "fstsmc",
            "--every",
            "50",
            "--out",
        ])
        .arg(&plain)
        .assert()
        .success();
    let (header, _) = read_csv(&plain.join("bump-fstsmc.csv"));
    assert_eq!(header.len(), 13);
}
