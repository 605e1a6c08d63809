//! Tests: no text of any figure that a subcommand writes lies outside its canvas. Every
//! subcommand writes its figures as SVG (`--format svg`), and each `<text>` element's box is
//! measured with the metrics of the font the figures embed (DejaVu Sans, read here with
//! ab_glyph from `assets/fonts/`, not through plotters' layout): the advance widths of its
//! glyphs at the element's `font-size` (the em), the ink of their outlines above and below
//! the baseline that `dy` places (`ex` the height of the glyph `x`), the anchor and the
//! rotation.

use std::path::{Path, PathBuf};

use ab_glyph::{Font, FontRef};
use assert_cmd::Command;

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The font's metrics per em.
struct Metrics<'a> {
    font: FontRef<'a>,
    em: f32,
}

impl Metrics<'_> {
    fn new() -> Self {
        let font = FontRef::try_from_slice(FONT).expect("the embedded font parses");
        let em = font.units_per_em().expect("a units-per-em");
        Self { font, em }
    }

    /// Advance width of `text` [em], kerning left out (it only narrows).
    fn width(&self, text: &str) -> f64 {
        let units: f32 = text
            .chars()
            .map(|c| self.font.h_advance_unscaled(self.font.glyph_id(c)))
            .sum();
        f64::from(units / self.em)
    }

    /// The ink of `text` above and below the baseline [em], each positive when on its side:
    /// the extremes of its glyphs' outlines (a text without ink has none).
    fn ink(&self, text: &str) -> (f64, f64) {
        let (mut top, mut bottom) = (0.0f32, 0.0f32);
        for c in text.chars() {
            if let Some(outline) = self.font.outline(self.font.glyph_id(c)) {
                top = top.max(outline.bounds.max.y);
                bottom = bottom.max(-outline.bounds.min.y);
            }
        }
        (f64::from(top / self.em), f64::from(bottom / self.em))
    }

    /// The `ex` unit [em]: the height of the glyph `x`.
    fn ex(&self) -> f64 {
        let outline = self
            .font
            .outline(self.font.glyph_id('x'))
            .expect("an outline of x");
        f64::from((outline.bounds.max.y - outline.bounds.min.y) / self.em)
    }
}

/// (x0, y0, x1, y1) in SVG user units.
type TextBox = (f64, f64, f64, f64);

/// Every text of the SVG at `path` with its box, and the canvas (width, height) of its view box.
fn text_boxes(path: &Path, m: &Metrics) -> (Vec<(String, TextBox)>, (f64, f64)) {
    let svg = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
    let view: Vec<f64> = doc
        .root_element()
        .attribute("viewBox")
        .expect("a viewBox")
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(view[..2], [0.0, 0.0], "{}", path.display());
    let num = |n: &roxmltree::Node, a: &str| -> f64 {
        n.attribute(a)
            .unwrap_or_else(|| panic!("{}: a text without {a}", path.display()))
            .parse()
            .unwrap()
    };
    let mut boxes = Vec::new();
    for n in doc.descendants().filter(|n| n.has_tag_name("text")) {
        let content: String = n
            .descendants()
            .filter(|d| d.is_text())
            .filter_map(|d| d.text())
            .collect();
        let content = content.trim().to_string();
        let (x, y, em) = (num(&n, "x"), num(&n, "y"), num(&n, "font-size"));
        let baseline = em
            * match n.attribute("dy") {
                None => 0.0,
                Some(d) if d.ends_with("em") => d.trim_end_matches("em").parse::<f64>().unwrap(),
                Some(d) if d.ends_with("ex") => {
                    d.trim_end_matches("ex").parse::<f64>().unwrap() * m.ex()
                }
                Some(d) => panic!("{}: dy {d} in an unknown unit", path.display()),
            };
        let width = m.width(&content) * em;
        let (a0, a1) = match n.attribute("text-anchor") {
            Some("middle") => (-width / 2.0, width / 2.0),
            Some("end") => (-width, 0.0),
            _ => (0.0, width),
        };
        let (above, below) = m.ink(&content);
        let (b0, b1) = (baseline - above * em, baseline + below * em);
        let rotate = |a: f64, b: f64| match n.attribute("transform") {
            None => (a, b),
            Some(t) if t.starts_with("rotate(270") => (b, -a),
            Some(t) if t.starts_with("rotate(90") => (-b, a),
            Some(t) => panic!("{}: transform {t}", path.display()),
        };
        let corners = [
            rotate(a0, b0),
            rotate(a1, b0),
            rotate(a0, b1),
            rotate(a1, b1),
        ];
        let xs = corners.iter().map(|c| x + c.0);
        let ys = corners.iter().map(|c| y + c.1);
        boxes.push((
            content,
            (
                xs.clone().fold(f64::INFINITY, f64::min),
                ys.clone().fold(f64::INFINITY, f64::min),
                xs.fold(f64::NEG_INFINITY, f64::max),
                ys.fold(f64::NEG_INFINITY, f64::max),
            ),
        ));
    }
    (boxes, (view[2], view[3]))
}

/// The SVG files of `dir`.
fn svgs(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    files.sort();
    files
}

fn run(dir: &Path, args: &[&str]) {
    let output = Command::cargo_bin("susp")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    assert_eq!(
        output.status.code(),
        Some(0),
        "susp {args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn the_measure_sees_a_text_past_the_edge() {
    // the check itself: a label that reaches past the right edge is caught, one inside is not
    let m = Metrics::new();
    let dir = tempfile::tempdir().unwrap();
    let label = "% of passive (lower is better)";
    let width = m.width(label) * 35.0;
    assert!(width > 300.0 && width < 900.0, "{width}");
    for (x, inside) in [(1050.0 - width - 1.0, true), (1050.0 - width + 5.0, false)] {
        let path = dir.path().join("t.svg");
        std::fs::write(
            &path,
            format!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1050 400"><text x="{x}" y="100" dy="0.76em" font-size="35">{label}</text></svg>"#
            ),
        )
        .unwrap();
        let (boxes, _) = text_boxes(&path, &m);
        assert_eq!(boxes[0].1.2 <= 1050.0, inside, "{:?}", boxes[0]);
    }
}

#[test]
fn no_text_of_any_figure_leaves_its_canvas() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let svg = ["--format", "svg"];
    let runs: [&[&str]; 9] = [
        &["simulate", "--road", "bump", "--out", "simulate"],
        &[
            "simulate",
            "--road",
            "random",
            "--controller",
            "lqr",
            "--signals",
            "--out",
            "simulate-random",
        ],
        &["compare", "--uncertainty", "2", "--out", "compare"],
        &["tune", "--colony", "8", "--cycles", "2", "--out", "tune"],
        &[
            "tune",
            "--pareto",
            "weighted_rms_accel_m_s2,rms_tire_load_ratio",
            "--evaluations",
            "60",
            "--out",
            "pareto",
        ],
        // three objectives: the front drawn as its three pairwise projections
        &[
            "tune",
            "--pareto",
            "weighted_rms_accel_m_s2,rms_tire_load_ratio,peak_susp_defl_m",
            "--evaluations",
            "60",
            "--out",
            "pareto3",
        ],
        &[
            "limit",
            "--points",
            "3",
            "--limit-plant",
            "hydraulic",
            "--out",
            "limit",
        ],
        &["response", "--points", "4", "--out", "response"],
        &["figures", "--out", "figures"],
    ];
    let m = Metrics::new();
    let mut figures = 0;
    let mut kinds = Vec::new();
    for args in runs {
        let args: Vec<&str> = args.iter().chain(&svg).copied().collect();
        run(d, &args);
        let out = d.join(args[args.iter().position(|a| *a == "--out").unwrap() + 1]);
        let files = svgs(&out);
        assert!(!files.is_empty(), "susp {args:?} wrote no SVG");
        for path in files {
            let (boxes, (w, h)) = text_boxes(&path, &m);
            assert!(!boxes.is_empty(), "{}: no text", path.display());
            for (text, (x0, y0, x1, y1)) in &boxes {
                assert!(
                    *x0 >= 0.0 && *y0 >= 0.0 && *x1 <= w && *y1 <= h,
                    "{}: `{text}` at ({x0:.0}, {y0:.0})-({x1:.0}, {y1:.0}) leaves the {w}x{h} canvas",
                    path.display()
                );
            }
            figures += 1;
            kinds.push(path.file_name().unwrap().to_string_lossy().into_owned());
        }
    }
    // every kind: the runs, the overlaid comparison, the bars, the robustness intervals, the
    // convergence, the limit front, the Bode plot, and the paper's figures
    for kind in [
        "bump.svg",
        "random.svg",
        "compare-bump.svg",
        "compare-bars.svg",
        "compare-robust.svg",
        "convergence.svg",
        "pareto.svg",
        "limit.svg",
        "response.svg",
        "fig06-membership.svg",
        "fig07-force-bump.svg",
        "fig08-body-displacement-bump.svg",
    ] {
        assert!(
            kinds.iter().any(|k| k == kind),
            "{kind} not checked: {kinds:?}"
        );
    }
    // 2 of simulate, 5 of compare, 1 each of tune, the two fronts, limit and response, 16 of
    // figures
    assert_eq!(figures, 28, "{kinds:?}");
}
