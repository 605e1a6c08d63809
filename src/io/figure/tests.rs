//! Every figure renders to an SVG that parses as XML and a PNG that decodes at its stated
//! size, and draws no text outside the canvas. Set `SUSP_FIGURE_SAMPLES=DIR` to keep the files.

use super::front::{Front, Mark};
use super::robustness::{Robustness, Spread};
use super::style::{Axis, COLUMN_WIDTH_PX, FONT_FAMILY, REFERENCE, Unit};
use super::timeseries::{Pair, Stacked, force_figure, needs_zoom, signal_figure};
use super::*;
use crate::control::fuzzy::FuzzyEstimator;
use plotters::prelude::*;

/// A decaying oscillation after a bump at 0.5 s, `amplitude` [SI], 10 s at 200 Hz.
fn ringing(amplitude: f64, freq_hz: f64) -> Vec<(f64, f64)> {
    (0..=2000)
        .map(|i| {
            let t = i as f64 * 0.005;
            let s = (t - 0.5).max(0.0);
            (
                t,
                amplitude * (-1.2 * s).exp() * (std::f64::consts::TAU * freq_hz * s).sin(),
            )
        })
        .collect()
}

/// Decodes a PNG, checks its size and 300 dpi, and that a band of `band` px along every edge
/// is background (white): nothing, text included, reaches the canvas edge or is cut by it.
fn check_png(bytes: &[u8], (w, h): (u32, u32), band: u32) {
    let decoder = png::Decoder::new(bytes);
    let mut reader = decoder.read_info().expect("a PNG header");
    let info = reader.info();
    assert_eq!((info.width, info.height), (w, h));
    let dims = info.pixel_dims.expect("a pHYs chunk");
    assert_eq!((dims.xppu, dims.unit), (11811, png::Unit::Meter));
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf).expect("PNG data");
    assert_eq!(frame.color_type, png::ColorType::Rgb);
    let px = |x: u32, y: u32| {
        let i = 3 * (y as usize * w as usize + x as usize);
        [buf[i], buf[i + 1], buf[i + 2]]
    };
    for y in 0..h {
        for x in 0..w {
            if x < band || y < band || x >= w - band || y >= h - band {
                assert_eq!(
                    px(x, y),
                    [255, 255, 255],
                    "ink at ({x}, {y}) in the edge band"
                );
            }
        }
    }
}

/// A text's box in SVG user units: (x0, y0, x1, y1).
type TextBox = (f64, f64, f64, f64);

/// Parses the SVG, checks the print size (3.5 in) and view box, and returns the estimated box
/// of every `<text>`: width as plotters lays the string out in DejaVu Sans (`font-size` is the
/// em; plotters' layout size is 1.24 em), ascent 0.93 em and descent 0.24 em (DejaVu Sans
/// metrics) around the baseline that `dy` places, rotations applied.
fn svg_text_boxes(bytes: &[u8], (w, h): (u32, u32)) -> Vec<(String, TextBox)> {
    let text = std::str::from_utf8(bytes).expect("UTF-8 SVG");
    let doc = roxmltree::Document::parse(text).expect("well-formed XML");
    let svg = doc.root_element();
    assert_eq!(svg.tag_name().name(), "svg");
    assert_eq!(svg.attribute("width"), Some("3.5in"));
    assert_eq!(
        svg.attribute("viewBox"),
        Some(format!("0 0 {w} {h}").as_str())
    );
    let num = |n: &roxmltree::Node, a: &str| -> f64 {
        n.attribute(a).and_then(|v| v.parse().ok()).unwrap_or(0.0)
    };
    let mut boxes = Vec::new();
    for n in doc.descendants().filter(|n| n.has_tag_name("text")) {
        let content: String = n.text().unwrap_or("").trim().to_string();
        let (x, y, em) = (num(&n, "x"), num(&n, "y"), num(&n, "font-size"));
        assert!(em >= 33.3 - 1e-9, "text `{content}` at {em} px < 8 pt");
        let width = f64::from(
            (FONT_FAMILY, em * 1.24)
                .into_font()
                .box_size(&content)
                .unwrap()
                .0,
        );
        let baseline = match n.attribute("dy") {
            Some("0.76em") => 0.76 * em,
            Some("0.5ex") => 0.25 * em,
            Some("-0.5ex") => -0.25 * em,
            other => panic!("unexpected dy {other:?}"),
        };
        let (a0, a1) = match n.attribute("text-anchor") {
            Some("middle") => (-width / 2.0, width / 2.0),
            Some("end") => (-width, 0.0),
            _ => (0.0, width),
        };
        let (b0, b1) = (baseline - 0.93 * em, baseline + 0.24 * em);
        // offsets (a, b) from (x, y) before the rotation
        let rotate = |a: f64, b: f64| match n.attribute("transform") {
            Some(t) if t.starts_with("rotate(270") => (b, -a),
            Some(t) if t.starts_with("rotate(90") => (-b, a),
            None => (a, b),
            Some(t) => panic!("unexpected transform {t}"),
        };
        let corners = [
            rotate(a0, b0),
            rotate(a1, b0),
            rotate(a0, b1),
            rotate(a1, b1),
        ];
        let xs = corners.iter().map(|c| x + c.0);
        let ys = corners.iter().map(|c| y + c.1);
        let bx = (
            xs.clone().fold(f64::INFINITY, f64::min),
            ys.clone().fold(f64::INFINITY, f64::min),
            xs.fold(f64::NEG_INFINITY, f64::max),
            ys.fold(f64::NEG_INFINITY, f64::max),
        );
        boxes.push((content, bx));
    }
    boxes
}

/// Renders `figure` both ways and runs every check; returns the SVG text boxes.
fn check<F: Figure>(name: &str, figure: &F) -> Vec<(String, TextBox)> {
    let size = figure.size_px();
    assert_eq!(size.0, COLUMN_WIDTH_PX);
    let png = render(figure, Format::Png).unwrap();
    let svg = render(figure, Format::Svg).unwrap();
    if let Some(dir) = std::env::var_os("SUSP_FIGURE_SAMPLES") {
        let dir = std::path::PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(format!("{name}.png")), &png).unwrap();
        std::fs::write(dir.join(format!("{name}.svg")), &svg).unwrap();
    }
    check_png(&png, size, 4);
    let boxes = svg_text_boxes(&svg, size);
    assert!(!boxes.is_empty(), "{name}: no text at all");
    for (text, (x0, y0, x1, y1)) in &boxes {
        let (w, h) = (f64::from(size.0), f64::from(size.1));
        assert!(
            *x0 >= 0.0 && *y0 >= 0.0 && *x1 <= w && *y1 <= h,
            "{name}: text `{text}` at ({x0:.0}, {y0:.0})-({x1:.0}, {y1:.0}) leaves the {w}x{h} canvas"
        );
    }
    boxes
}

/// A curve of (t [s], value [SI]).
type Curve = Vec<(f64, f64)>;

/// Passive, fstsmc and stsmc body displacements of a bump [m].
fn passive_and_fstsmc() -> (Curve, Curve, Curve) {
    (
        ringing(0.06, 1.2),
        ringing(0.0011, 1.6),
        ringing(0.0014, 1.4),
    )
}

#[test]
fn signal_with_an_enlarged_panel() {
    let (p, f, s) = passive_and_fstsmc();
    let series = [
        Series::of(ControllerKind::Passive, &p),
        Series::of(ControllerKind::Stsmc, &s),
        Series::of(ControllerKind::Fstsmc, &f),
    ];
    let fig = signal_figure(&Axis::new("Body displacement", Unit::Millimetre), &series).unwrap();
    assert_eq!(fig.panels.len(), 2, "1.4 mm against 120 mm needs the zoom");
    assert_eq!(fig.panels[1].series.len(), 2);
    let boxes = check("signal-zoom", &fig);
    // displacements print in mm: the passive peak (~50 mm) gives tick labels like 40
    assert!(boxes.iter().any(|(t, _)| t == "40"), "{boxes:?}");
    assert!(boxes.iter().any(|(t, _)| t == "Body displacement (mm)"));
    // the x axis ends at 10 s and its label is whole
    assert!(boxes.iter().any(|(t, _)| t == "10"));
}

#[test]
fn signal_without_zoom_is_one_panel() {
    let (p, _, _) = passive_and_fstsmc();
    let a = ringing(0.02, 1.5);
    let series = [
        Series::of(ControllerKind::Passive, &p),
        Series::of(ControllerKind::Fstsmc, &a),
    ];
    let fig = signal_figure(
        &Axis::new("Body acceleration", Unit::MetrePerSecond2),
        &series,
    )
    .unwrap();
    assert_eq!(fig.panels.len(), 1);
    let boxes = check("signal", &fig);
    assert!(boxes.iter().any(|(t, _)| t == "Body acceleration (m/s²)"));
    assert!(signal_figure(&Axis::time(), &[]).is_err());
}

#[test]
fn zoom_rule_is_five_percent_of_the_reference_range() {
    let reference = [(0.0, -1.0), (1.0, 1.0)]; // range 2
    let small = [(0.0, 0.0), (1.0, 0.099)];
    let large = [(0.0, 0.0), (1.0, 0.101)];
    assert!(needs_zoom(&reference, &[&small]));
    assert!(!needs_zoom(&reference, &[&small, &large]));
    assert!(!needs_zoom(&reference, &[]));
}

#[test]
fn force_tracking_and_estimate() {
    let fd = ringing(2500.0, 1.5);
    let fa: Vec<(f64, f64)> = fd.iter().map(|&(t, f)| (t, 0.4 * f)).collect();
    let truth = ringing(30.0, 1.5);
    let est = ringing(26.0, 1.45);
    let fig: Stacked = force_figure(
        ControllerKind::Fstsmc,
        Pair {
            reference_label: "desired force Fd",
            reference: &fd,
            label: "actual force Fa",
            points: &fa,
        },
        Some((
            Axis::new("Fuzzy term", Unit::MetrePerSecond2),
            Pair {
                reference_label: "true f",
                reference: &truth,
                label: "estimated f",
                points: &est,
            },
        )),
    );
    assert_eq!(fig.panels.len(), 2);
    let boxes = check("force", &fig);
    assert!(boxes.iter().any(|(t, _)| t == "Actuator force (kN)"));
}

#[test]
fn membership_functions() {
    let fig = membership::Membership::new(FuzzyEstimator::paper(), "Input x (SI units)");
    let boxes = check("membership", &fig);
    for name in membership::SET_NAMES {
        assert!(boxes.iter().any(|(t, _)| t == name));
    }
}

#[test]
fn bode_magnitude() {
    let mag = |f: f64, wn: f64, z: f64| {
        let r = f / wn;
        ((1.0 + (2.0 * z * r).powi(2)) / ((1.0 - r * r).powi(2) + (2.0 * z * r).powi(2))).sqrt()
    };
    let grid: Vec<f64> = (0..=300)
        .map(|i| 10f64.powf(-1.0 + 3.0 * i as f64 / 300.0))
        .collect();
    let passive: Vec<(f64, f64)> = grid.iter().map(|&f| (f, mag(f, 1.2, 0.25))).collect();
    let active: Vec<(f64, f64)> = grid.iter().map(|&f| (f, 0.05 * mag(f, 1.2, 0.9))).collect();
    let asymptote: Vec<(f64, f64)> = grid.iter().map(|&f| (f, 1.0)).collect();
    let fig = bode::Bode {
        y: Axis::new("Transmissibility |xs/xr|", Unit::Dimensionless),
        series: vec![
            Series::of(ControllerKind::Passive, &passive),
            Series::of(ControllerKind::Fstsmc, &active),
        ],
        reference: Some(Series {
            label: "|G| = 1",
            style: REFERENCE,
            points: &asymptote,
        }),
    };
    let boxes = check("bode", &fig);
    assert!(boxes.iter().any(|(t, _)| t == "Frequency (Hz)"));
}

#[test]
fn robustness_intervals() {
    let sample = |m: f64, s: f64| {
        let v: Vec<f64> = (0..200).map(|i| m + s * ((i as f64) * 0.7).sin()).collect();
        Spread::from_samples(&v)
    };
    let fig = Robustness {
        metrics: vec![
            Axis::new("RMS body acceleration", Unit::MetrePerSecond2),
            Axis::new("Peak deflection", Unit::Millimetre),
        ],
        rows: vec![
            (
                ControllerKind::Passive,
                vec![sample(1.8, 0.2), sample(0.050, 0.004)],
            ),
            (
                ControllerKind::Pid,
                vec![sample(0.9, 0.3), sample(0.061, 0.006)],
            ),
            (
                ControllerKind::Stsmc,
                vec![sample(0.5, 0.1), sample(0.072, 0.005)],
            ),
            (ControllerKind::Fstsmc, vec![sample(0.45, 0.08), None]),
        ],
    };
    let boxes = check("robustness", &fig);
    assert!(boxes.iter().any(|(t, _)| t == "fstsmc"));
    let bad = Robustness {
        metrics: fig.metrics.clone(),
        rows: vec![(ControllerKind::Lqr, vec![None])],
    };
    let err = render(&bad, Format::Svg).unwrap_err().to_string();
    assert!(
        err.contains("lqr") && err.contains("1 spreads for 2 metrics"),
        "{err}"
    );
}

#[test]
fn percent_bars_of_compare_with_long_and_cut_bars() {
    use super::bars::{BarPanel, PERCENT_OF_PASSIVE, PercentBars};
    let series: Vec<ControllerKind> = ControllerKind::ALL[1..].to_vec();
    let bars = series.len();
    let groups: Vec<String> = crate::io::report::compare::MAIN_METRICS
        .iter()
        .map(|m| m.1.to_string())
        .collect();
    // values up to past the axis end (a cut bar with its value written beside it), and a
    // missing one (a diverged run)
    let panel = |caption: &str, scale: f64| BarPanel {
        caption: caption.into(),
        values: (0..groups.len())
            .map(|g| {
                (0..bars)
                    .map(|s| (s + g != 3).then_some(scale * (40.0 + 37.0 * (s * g) as f64)))
                    .collect()
            })
            .collect(),
    };
    let fig = PercentBars {
        groups: groups.clone(),
        series,
        panels: vec![
            panel("bump road", 1.0),
            panel("two-bumps road", 1.4),
            panel("random road", 0.6),
        ],
        x_title: PERCENT_OF_PASSIVE.into(),
    };
    let boxes = check("bars", &fig);
    assert!(boxes.iter().any(|(t, _)| t == PERCENT_OF_PASSIVE));
    assert!(boxes.iter().any(|(t, _)| t == "peak tyre load ratio"));
}

#[test]
fn limit_front_with_both_actuators_and_measured_marks() {
    use super::limit::LimitFront;
    use super::style::SeriesStyle;
    let curve = |bound: f64| -> Vec<(f64, f64)> {
        (0..40)
            .map(|i| {
                let x = 0.02 + 0.004 * i as f64;
                (x, bound * 0.03 / x + 0.2)
            })
            .collect()
    };
    let curves: Vec<(Vec<(f64, f64)>, String)> = [0.5, 1.0, 2.0]
        .iter()
        .flat_map(|&f| {
            [
                (
                    curve(f),
                    format!(
                        "ideal actuator, RMS defl ≤ {:.1} mm ({f}× passive)",
                        8.0 * f
                    ),
                ),
                (
                    curve(1.1 * f),
                    format!("hydraulic, RMS u ≤ 3.33 V, defl ≤ {:.1} mm", 8.0 * f),
                ),
            ]
        })
        .collect();
    let fig = LimitFront {
        x: Axis::new("RMS tyre load ratio", Unit::Dimensionless),
        y: Axis::new("RMS body acceleration", Unit::MetrePerSecond2),
        curves: curves
            .iter()
            .map(|(points, label)| Series {
                label,
                style: SeriesStyle::new(RGBColor(0, 90, 180), super::style::Dash::SOLID),
                points,
            })
            .collect(),
        marks: vec![
            Mark {
                label: "passive (RMS defl 8.1 mm)",
                objectives: [0.12, 1.1],
                marker: Marker::Square,
                color: ControllerKind::Passive.style().color,
            },
            Mark {
                label: "fstsmc (RMS defl 12.3 mm)",
                objectives: [0.2, 2.3],
                marker: Marker::Circle,
                color: ControllerKind::Fstsmc.style().color,
            },
        ],
    };
    let boxes = check("limit", &fig);
    assert!(boxes.iter().any(|(t, _)| t.starts_with("hydraulic, RMS u")));
}

#[test]
fn fronts_in_two_and_three_objectives() {
    let front: Vec<[f64; 3]> = (0..15)
        .map(|i| {
            let a = 0.3 + 0.05 * i as f64;
            [a, 0.25 / a, 200.0 + 100.0 * (i as f64 - 7.0).abs()]
        })
        .collect();
    let evaluated: Vec<[f64; 3]> = (0..120)
        .map(|i| {
            let p = front[i % 15];
            let k = 1.0 + 0.02 * (i / 15) as f64 + 0.1 * ((i as f64) * 1.3).sin().abs();
            [p[0] * k, p[1] * k, p[2] * k]
        })
        .collect();
    let marks3 = vec![
        Mark {
            label: "passive",
            objectives: [1.0, 1.0, 900.0],
            marker: Marker::Square,
            color: ControllerKind::Passive.style().color,
        },
        Mark {
            label: "paper gains",
            objectives: [0.6, 0.5, 700.0],
            marker: Marker::Triangle,
            color: ControllerKind::Fstsmc.style().color,
        },
        Mark {
            label: "knee",
            objectives: front[4],
            marker: Marker::Diamond,
            color: RGBColor(240, 200, 0),
        },
    ];
    let f3 = Front {
        axes: [
            Axis::new("Comfort ratio", Unit::Dimensionless),
            Axis::new("Deflection ratio", Unit::Dimensionless),
            Axis::new("RMS force", Unit::Kilonewton),
        ],
        evaluated: &evaluated,
        front: &front,
        marks: marks3.clone(),
        references: Vec::new(),
    };
    check("front3", &f3);
    let long = Front {
        axes: [
            Axis::new(
                "RMS body acceleration ratio to passive",
                Unit::Dimensionless,
            ),
            f3.axes[1].clone(),
            f3.axes[2].clone(),
        ],
        ..f3.clone()
    };
    let err = render(&long, Format::Png).unwrap_err().to_string();
    assert!(
        err.contains("RMS body acceleration ratio to passive"),
        "{err}"
    );
    let two = |p: &[f64; 3]| [p[0], p[1]];
    let (front2, evaluated2): (Vec<[f64; 2]>, Vec<[f64; 2]>) = (
        front.iter().map(two).collect(),
        evaluated.iter().map(two).collect(),
    );
    let f2 = Front {
        axes: [f3.axes[0].clone(), f3.axes[1].clone()],
        evaluated: &evaluated2,
        front: &front2,
        marks: marks3
            .iter()
            .map(|m| Mark {
                label: m.label,
                objectives: two(&m.objectives),
                marker: m.marker,
                color: m.color,
            })
            .collect(),
        references: Vec::new(),
    };
    let boxes = check("front2", &f2);
    assert!(boxes.iter().any(|(t, _)| t == "paper gains"));
    // a dashed reference curve: in the legend and inside the canvas, even beyond the front
    let limit = [(0.3, 0.2), (0.5, 0.4), (1.2, 0.9)];
    let with_limit = Front {
        references: vec![Series {
            label: "H2 limit",
            style: REFERENCE,
            points: &limit,
        }],
        ..f2.clone()
    };
    let boxes = check("front2_limit", &with_limit);
    assert!(boxes.iter().any(|(t, _)| t == "H2 limit"));
    let three_with_limit = Front {
        references: with_limit.references.clone(),
        ..f3.clone()
    };
    let err = render(&three_with_limit, Format::Png)
        .unwrap_err()
        .to_string();
    assert!(err.contains("reference curve"), "{err}");
}

#[test]
fn format_follows_the_extension_and_writes_through_the_caller() {
    assert_eq!(
        Format::from_path(std::path::Path::new("a/fig.SVG")),
        Some(Format::Svg)
    );
    assert_eq!(
        Format::from_path(std::path::Path::new("fig.png")),
        Some(Format::Png)
    );
    assert_eq!(Format::from_path(std::path::Path::new("fig.pdf")), None);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.svg");
    let written = write_figure(&path, b"<svg/>", crate::files::atomic::write_bytes).unwrap();
    assert_eq!(std::fs::read(written).unwrap(), b"<svg/>");
    let err = write_figure(
        &dir.path().join("no/such/x.svg"),
        b"",
        crate::files::atomic::write_bytes,
    )
    .unwrap_err();
    assert!(err.to_string().contains("no/such/x.svg"), "{err}");
}

/// The embedded font has every glyph the figures print (ab_glyph maps a missing one to id 0).
#[test]
fn font_has_the_glyphs_used() {
    use ab_glyph::{Font, FontRef};
    let font = FontRef::try_from_slice(super::style::FONT_BYTES).unwrap();
    for c in "²³⁰¹⁴⁵⁶⁷⁸⁹⁻\u{2212}\u{2013}µ°·±×\u{0302}".chars() {
        assert_ne!(
            font.glyph_id(c).0,
            0,
            "no glyph for {c:?} (U+{:04X})",
            c as u32
        );
    }
}
