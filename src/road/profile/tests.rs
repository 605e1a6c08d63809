//! The profile reader and playback, against hand-computed values.

use super::*;

fn load(text: &str, speed: Option<f64>) -> Result<LoadedProfile, ProfileError> {
    ProfileRoad::from_csv_bytes("road.csv", text.as_bytes(), speed, 0.0)
}

#[test]
fn interpolates_linearly_relative_to_the_first_sample_and_holds_the_end() {
    let p = load("x_m,z_m\n10,0.5\n12,0.7\n 13 , 0.4 \n", Some(2.0)).unwrap();
    assert_eq!(p.warnings.len(), 1, "2 m at 2 m/s is coarser than 0.02 m");
    let r = &p.road;
    assert_eq!(r.duration_s(), 1.5);
    assert_eq!(r.height(0.0), 0.0);
    assert_eq!(r.height(-3.0), 0.0);
    assert_eq!(r.height(f64::NAN), 0.0);
    // x = 11 m at t = 0.5 s: halfway between 0 and 0.2
    assert!((r.height(0.5) - 0.1).abs() < 1e-15);
    assert!(
        (r.height(1.0) - 0.2).abs() < 1e-15,
        "a sample is hit exactly"
    );
    assert!((r.height(1.25) - (0.2 - 0.15)).abs() < 1e-15);
    let end = 0.4 - 0.5;
    for t in [1.5, 2.0, 1e9, f64::INFINITY] {
        assert!((r.height(t) - end).abs() < 1e-15, "t {t}");
    }
    let t = load("t_s,z_m\n1.0,2\n1.005,3\n", None).unwrap().road;
    assert!((t.duration_s() - 0.005).abs() < 1e-15);
    assert!((t.height(0.0025) - 0.5).abs() < 1e-12);
}

#[test]
fn fade_in_is_the_raised_cosine_of_the_random_road() {
    let text = "t_s,z_m\n0,0\n0.01,1\n10,1\n";
    let faded = ProfileRoad::from_csv_bytes("f", text.as_bytes(), None, 1.0)
        .unwrap()
        .road;
    assert_eq!(faded.fade_in_s(), 1.0);
    // at 0.5 s the weight is (1 - cos(pi/2)) / 2 = 1/2; after 1 s the raw profile
    assert!((faded.height(0.5) - 0.5).abs() < 1e-12);
    assert!((faded.height(0.25) - 0.5 * (1.0 - (0.25 * std::f64::consts::PI).cos())).abs() < 1e-12);
    assert_eq!(faded.height(1.0), 1.0);
    assert_eq!(faded.height(3.0), 1.0);
}

#[test]
fn coarse_spacing_warns_with_the_coarsest_interval() {
    // at 20 m/s the rule allows 20 / 100 = 0.2 m
    let fine = load("x_m,z_m\n0,0\n0.2,0\n0.4,0\n", Some(20.0)).unwrap();
    assert!(fine.warnings.is_empty(), "{:?}", fine.warnings);
    let coarse = load("x_m,z_m\n0,0\n0.25,0\n0.5,0\n1.5,0\n", Some(20.0)).unwrap();
    assert_eq!(coarse.warnings.len(), 1);
    let ProfileWarning::CoarseSpacing {
        line,
        spacing,
        limit,
        intervals,
        ..
    } = &coarse.warnings[0];
    assert_eq!((*line, *spacing, *limit, *intervals), (5, 1.0, 0.2, 3));
    let msg = coarse.warnings[0].to_string();
    assert!(
        msg.contains("road.csv, line 5") && msg.contains("coarser than 0.2 m"),
        "{msg}"
    );
    // time series: 10 ms allowed
    let t = load("t_s,z_m\n0,0\n0.02,0\n", None).unwrap();
    assert!(t.warnings[0].to_string().contains("coarser than 0.01 s"));
}

/// Every validation error, with the line it names.
#[test]
fn every_bad_file_is_refused_naming_file_line_and_rule() {
    let cases: [(&str, Option<f64>, &str); 14] = [
        (
            "x,z\n0,0\n1,0\n",
            Some(1.0),
            "line 1: header `x,z` must be `x_m,z_m`",
        ),
        (
            "x_mm,z_m\n0,0\n1,0\n",
            Some(1.0),
            "`t_s,z_m` (time [s], height [m]; no speed)",
        ),
        ("x_m,z_m,y_m\n0,0,0\n", Some(1.0), "header `x_m,z_m,y_m`"),
        (
            "x_m,z_m\n0,0\n1,0\n1,0.1\n",
            Some(1.0),
            "line 4: `x_m` = 1 must be greater than 1",
        ),
        (
            "t_s,z_m\n0,0\n2,0\n1,0\n",
            None,
            "line 4: `t_s` = 1 must be greater than 2",
        ),
        (
            "x_m,z_m\n0,0\n1,inf\n",
            Some(1.0),
            "line 3: `z_m` = inf must be finite",
        ),
        (
            "x_m,z_m\n0,0\n\nNaN,1\n",
            Some(1.0),
            "line 4: `x_m` = NaN must be finite",
        ),
        (
            "x_m,z_m\n0,0\n1\n",
            Some(1.0),
            "line 3: column `z_m` is missing",
        ),
        (
            "x_m,z_m\n0,0\n1,\n",
            Some(1.0),
            "line 3: column `z_m` is missing",
        ),
        (
            "x_m,z_m\n0,0\n1,2,3\n",
            Some(1.0),
            "line 3: 3 fields, but each row must have exactly 2",
        ),
        (
            "x_m,z_m\n0,0\n1,0.1mm\n",
            Some(1.0),
            "line 3: `z_m` = `0.1mm` is not a number",
        ),
        (
            "x_m,z_m\n0,0\n",
            Some(1.0),
            "1 data row(s), but a profile needs at least 2",
        ),
        ("x_m,z_m\n0,0\n1,0\n", None, "needs the vehicle speed"),
        ("t_s,z_m\n0,0\n1,0\n", Some(3.0), "give no speed"),
    ];
    for (text, speed, want) in cases {
        let e = load(text, speed).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("road profile road.csv"), "{msg}");
        assert!(msg.contains(want), "{text:?}: {msg}");
    }
    assert!(
        load("", None)
            .unwrap_err()
            .to_string()
            .contains("0 data row(s)")
    );
    for v in [0.0, -1.0, 101.0, f64::NAN] {
        let msg = load("x_m,z_m\n0,0\n1,0\n", Some(v))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("must be finite and in (0, 100] m/s"), "{msg}");
    }
    for fade in [-0.1, f64::INFINITY] {
        let e = ProfileRoad::from_csv_bytes("f.csv", b"t_s,z_m\n0,0\n1,0\n", None, fade);
        assert!(e.unwrap_err().to_string().contains("`fade_in`"));
    }
}

#[test]
fn an_oversized_file_is_refused_from_its_size_before_it_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.csv");
    // sparse: one byte over the cap takes no disk
    let f = std::fs::File::create(&path).unwrap();
    f.set_len(MAX_PROFILE_BYTES + 1).unwrap();
    let e = ProfileRoad::from_csv_file(&path, Some(1.0), 0.0).unwrap_err();
    assert!(matches!(e, ProfileError::TooLarge { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("big.csv: larger than the cap of 2147483648 bytes (2048 MiB)"),
        "{e}"
    );
    let missing = ProfileRoad::from_csv_file(&dir.path().join("none.csv"), Some(1.0), 0.0);
    assert!(
        missing
            .unwrap_err()
            .to_string()
            .contains("none.csv: cannot read it")
    );
}

#[test]
fn a_stream_is_read_up_to_the_cap_and_lines_up_to_theirs() {
    // a reader that grows past the cap (as a file being written could) stops there
    let rows: String = std::iter::once("x_m,z_m\n".to_string())
        .chain((0..10).map(|i| format!("{i},0\n")))
        .collect();
    let cap = rows.len() as u64 - 1;
    let e = ProfileRoad::from_csv_reader("grow.csv", rows.as_bytes(), cap, Some(1.0), 0.0);
    assert!(
        e.unwrap_err()
            .to_string()
            .contains("larger than the cap of"),
        "a stream one byte over the cap"
    );
    let ok = ProfileRoad::from_csv_reader(
        "x.csv",
        b"x_m,z_m\n0,0\n1,0\n".as_slice(),
        16,
        Some(1.0),
        0.0,
    );
    assert!(ok.is_ok(), "exactly at the cap: {ok:?}");
    // an endless line (`/dev/zero`'s zeros) stops at the line cap, naming the line
    let endless = std::io::BufReader::new(std::io::Read::take(std::io::repeat(b'0'), 1 << 40));
    let e = ProfileRoad::from_csv_reader("zeros", endless, u64::MAX, Some(1.0), 0.0).unwrap_err();
    assert!(
        matches!(e, ProfileError::LineTooLong { line: 1, .. }),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("zeros, line 1: longer than 65536 bytes"),
        "{e}"
    );
    // a long row after good ones
    let text = format!("t_s,z_m\n0,0\n1,{}\n", "0".repeat(MAX_LINE_BYTES));
    let e = load(&text, None).unwrap_err();
    assert!(
        matches!(e, ProfileError::LineTooLong { line: 3, .. }),
        "{e}"
    );
}

#[test]
fn fifos_devices_and_directories_are_refused_without_being_read() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.csv");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        // opening a FIFO for reading would block until a writer comes: refused before that
        let e = ProfileRoad::from_csv_file(&fifo, Some(1.0), 0.0).unwrap_err();
        assert!(
            e.to_string()
                .contains("it is a FIFO (named pipe), not a regular file"),
            "{e}"
        );
    }
    for (path, kind) in [
        (std::path::Path::new("/dev/zero"), "a character device"),
        (dir.path(), "a directory"),
    ] {
        let e = ProfileRoad::from_csv_file(path, Some(1.0), 0.0).unwrap_err();
        assert!(matches!(e, ProfileError::NotAFile { .. }), "{e}");
        assert!(e.to_string().contains(kind), "{e}");
    }
}

#[test]
fn rows_are_checked_as_they_come_so_the_first_bad_line_is_named() {
    // line 3 is not finite and line 5 not a number: line 3 is reported
    let e = load("t_s,z_m\n0,0\n1,inf\n2,0\n3,x\n", None).unwrap_err();
    assert!(matches!(e, ProfileError::NonFinite { line: 3, .. }), "{e}");
    // the speed is checked before any row
    let e = load("x_m,z_m\n0,0\n0,0\n", None).unwrap_err();
    assert!(matches!(e, ProfileError::Speed { .. }), "{e}");
}

#[test]
fn written_profile_reads_back_to_the_sampled_heights() {
    let bump = super::super::Bump::default();
    let mut text = Vec::new();
    write_profile_csv(&mut text, &bump, bump.speed_m_s, 0.1, 40).unwrap();
    let samples = parse_csv("mem", &text).unwrap();
    assert_eq!(samples.positions.len(), 40);
    assert_eq!(samples.lines[0], 2);
    for (x, z) in samples.positions.iter().zip(&samples.heights_m) {
        assert_eq!(z.to_bits(), bump.height(x / bump.speed_m_s).to_bits());
    }
    assert_eq!(samples.positions[3], 0.3);
}
