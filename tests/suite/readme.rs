//! The numbers of the README and of the user guide are measured: this regenerates the comparison
//! table (every road and controller with the default settings, as `susp compare` runs them) and
//! compares it, cell by cell, with the whole table of docs/comparison.md and with the README's
//! headline rows, so a change that moves a number fails until the pages are regenerated. The
//! guide's Layout page is checked against the tree.

use susp::comparison::compare_runs;
use susp::control::ControllerKind;
use susp::io::report::fmt_num;
use susp::road::RoadKind;
use susp::robust::RoadScenarios;

/// The comparison table's columns: (metric key, header).
const COLUMNS: [(&str, &str); 6] = [
    ("rms_body_accel_m_s2", "RMS body accel"),
    ("weighted_rms_accel_m_s2", "a_w (ISO 2631)"),
    ("vdv_m_s175", "VDV"),
    ("peak_body_disp_m", "peak body disp"),
    ("peak_susp_defl_m", "peak susp defl"),
    ("rms_tire_load_ratio", "RMS tyre load"),
];

/// A passive value as the pages print it: four significant digits, trailing zeros dropped.
fn passive_cell(v: f64) -> String {
    let text = fmt_num(v);
    if text.contains('.') && !text.contains('e') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// A page of the repository, `path` relative to its root (`README.md`, `docs/layout.md`).
fn page(path: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path))
        .unwrap_or_else(|e| panic!("{path} is readable: {e}"))
}

/// The rows of the table under `header` in the page `path` (the lines starting with `| ` after
/// it).
fn table_rows(path: &str, header: &str) -> Vec<String> {
    let text = page(path);
    let start = text
        .find(header)
        .unwrap_or_else(|| panic!("{path} has the table header `{header}`"));
    text[start..]
        .lines()
        .skip(2) // header and separator
        .take_while(|l| l.starts_with("| "))
        .map(str::to_string)
        .collect()
}

#[test]
fn the_comparison_tables_are_what_compare_measures() {
    let config = susp::testing::paper_config();
    let roads: Vec<RoadScenarios> = RoadKind::ALL
        .iter()
        .map(|&r| config.road_scenarios(r).unwrap())
        .collect();
    let kinds = ControllerKind::ALL;
    let cells = compare_runs(
        &config.controller_design(),
        &roads,
        &kinds.map(susp::comparison::Entrant::plain),
        &|_| config.gains,
        &Default::default(),
    );
    let mut expected = Vec::new();
    for road in RoadKind::ALL {
        let passive = cells
            .iter()
            .find(|c| c.road == road && c.entrant.kind == ControllerKind::Passive)
            .and_then(|c| c.outcome.as_ref().ok())
            .expect("passive settles");
        for kind in kinds {
            let m = cells
                .iter()
                .find(|c| c.road == road && c.entrant.kind == kind)
                .and_then(|c| c.outcome.as_ref().ok())
                .unwrap_or_else(|| panic!("{kind} on {road} settles"));
            let mut row = format!("| {road} | {kind} |");
            for (key, _) in COLUMNS {
                let info = susp::metrics::info(key).unwrap();
                let cell = if kind == ControllerKind::Passive {
                    passive_cell((info.get)(m))
                } else {
                    let p = info
                        .improvement_percent((info.get)(passive), (info.get)(m))
                        .unwrap();
                    format!("{p:+.0}%")
                };
                row.push_str(&format!(" {cell} |"));
            }
            expected.push(row);
        }
    }
    let header = format!(
        "| road | controller | {} |",
        COLUMNS.map(|c| c.1).join(" | ")
    );
    // The guide's page holds the whole table.
    let actual = table_rows("docs/comparison.md", &header);
    assert_eq!(
        actual.len(),
        expected.len(),
        "the table of docs/comparison.md has one row per road and controller"
    );
    for (a, e) in actual.iter().zip(&expected) {
        assert_eq!(
            a, e,
            "a row of docs/comparison.md differs from what compare measures"
        );
    }
    // The README's headline holds some of its rows, each as measured, in the table's order.
    let headline = table_rows("README.md", &header);
    assert!(
        !headline.is_empty(),
        "the README's headline comparison has rows"
    );
    let mut rest = expected.iter();
    for row in &headline {
        assert!(
            rest.any(|e| e == row),
            "the README's headline row `{row}` is not a row of what compare measures (or is out of order)"
        );
    }
}

#[test]
fn the_layout_page_names_every_module_and_nothing_that_is_gone() {
    let text = page("docs/layout.md");
    assert!(
        text.starts_with("# Layout\n"),
        "docs/layout.md is the Layout page"
    );
    let block = text.as_str();
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut names: Vec<String> = std::fs::read_dir(&src)
        .unwrap()
        .map(|e| e.unwrap())
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            if e.path().is_dir() {
                format!("src/{name}/")
            } else {
                format!("src/{name}")
            }
        })
        .collect();
    names.sort();
    for name in &names {
        assert!(
            block.contains(name.as_str()),
            "docs/layout.md does not name `{name}`"
        );
    }
    for word in block.split_whitespace().filter(|w| w.starts_with("src/")) {
        let word = word.trim_end_matches([',', '.', ';', ')', ':']);
        assert!(
            src.parent().unwrap().join(word).exists(),
            "docs/layout.md names `{word}`, which is not in the tree"
        );
    }
}

/// The top-level modules in the order of the Layout page's list (`src/main.rs` and `src/lib.rs`
/// aside): each may use only those after it.
fn layered_modules() -> Vec<String> {
    let text = page("docs/layout.md");
    let block = text
        .split("```text\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("docs/layout.md has its list in a ```text block");
    let mut order = Vec::new();
    for line in block.lines() {
        // the paths of a row are its words before the two-space gap to the description
        let paths = line.split("  ").next().unwrap_or("");
        for word in paths.split_whitespace().filter(|w| w.starts_with("src/")) {
            let name = word
                .trim_end_matches(',')
                .trim_start_matches("src/")
                .trim_end_matches('/')
                .trim_end_matches(".rs");
            if name != "main" && name != "lib" {
                order.push(name.to_string());
            }
        }
    }
    order
}

/// The top-level modules the library code of `path` (a file or a folder under `src/`) names
/// as `crate::<module>`, test modules and comments aside.
fn modules_used(path: &std::path::Path, modules: &[String]) -> Vec<(String, String)> {
    let mut files = vec![path.to_path_buf()];
    let mut used = Vec::new();
    while let Some(file) = files.pop() {
        if file.is_dir() {
            files.extend(std::fs::read_dir(&file).unwrap().map(|e| e.unwrap().path()));
            continue;
        }
        if file.extension().is_none_or(|e| e != "rs") || file.file_name().unwrap() == "tests.rs" {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap();
        let mut code = String::new();
        let mut lines = text.lines().peekable();
        while let Some(line) = lines.next() {
            let trimmed = line.trim();
            if trimmed == "#[cfg(test)]" {
                // an inline test module ends the library code; `mod tests;` is a file skipped above
                match lines.peek().map(|l| l.trim()) {
                    Some(next) if next.starts_with("mod ") && next.ends_with('{') => break,
                    _ => continue,
                }
            }
            if !trimmed.starts_with("//") {
                code.push_str(line);
                code.push('\n');
            }
        }
        let mut push = |name: &str| {
            if modules.iter().any(|m| m == name) {
                used.push((name.to_string(), file.display().to_string()));
            }
        };
        for (at, _) in code.match_indices("crate::") {
            let rest = &code[at + "crate::".len()..];
            if let Some(group) = rest.strip_prefix('{') {
                // `use crate::{a::x, b::{y, z}}`: the first word of each path
                let group = &group[..group.find(';').unwrap_or(group.len())];
                let mut depth = 0;
                let mut word_start = true;
                let mut word = String::new();
                for c in group.chars() {
                    match c {
                        '{' => depth += 1,
                        '}' => depth -= 1,
                        _ => {}
                    }
                    if c.is_alphanumeric() || c == '_' {
                        if word_start {
                            word.push(c);
                        }
                    } else {
                        if depth == 0 && c == ':' && !word.is_empty() {
                            push(&word);
                        }
                        word_start = depth == 0 && (c == ',' || c.is_whitespace() || c == '{');
                        word.clear();
                    }
                }
            } else {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                push(&name);
            }
        }
    }
    used
}

#[test]
fn every_module_uses_only_those_the_layout_page_lists_below_it() {
    let order = layered_modules();
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut wrong = Vec::new();
    for (rank, module) in order.iter().enumerate() {
        let path = if src.join(module).is_dir() {
            src.join(module)
        } else {
            src.join(format!("{module}.rs"))
        };
        assert!(
            path.exists(),
            "docs/layout.md lists `{module}`, which is not under src/"
        );
        for (used, file) in modules_used(&path, &order) {
            let below = order[rank + 1..].contains(&used);
            if used != *module && !below {
                wrong.push(format!("{file} uses crate::{used}, listed above {module}"));
            }
        }
    }
    wrong.sort();
    wrong.dedup();
    assert!(
        wrong.is_empty(),
        "imports against the layering of docs/layout.md (no import cycle):\n{}",
        wrong.join("\n")
    );
}
