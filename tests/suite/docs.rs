//! Tests: the guide's configuration page names every key the case files (and so the reader)
//! know, so the documentation cannot drift from the code; the README's set-up commands are the
//! ones CI runs; every relative link of the README and the guide names a file that exists, and
//! every page of the guide is linked from the README and from the guide's index.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `section -> keys` as the files in `configs/` write them.
fn keys_in_configs() -> BTreeMap<String, Vec<String>> {
    let mut keys: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for entry in std::fs::read_dir("configs").unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        let mut section = String::new();
        for line in text.lines().map(str::trim) {
            if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                section = name.to_string();
            } else if let Some((key, _)) = line.split_once('=') {
                let key = key.trim();
                if !line.starts_with('#') && !key.is_empty() {
                    let list = keys.entry(section.clone()).or_default();
                    if !list.iter().any(|k| k == key) {
                        list.push(key.to_string());
                    }
                }
            }
        }
    }
    keys
}

#[test]
fn the_configuration_page_names_every_key() {
    let page = std::fs::read_to_string("docs/configuration.md").unwrap();
    let keys = keys_in_configs();
    assert!(keys.len() >= 10, "the case files were read: {keys:?}");
    let mut missing = Vec::new();
    for (section, names) in &keys {
        let row = page
            .lines()
            .find(|l| l.starts_with(&format!("| `[{section}]` |")))
            .unwrap_or_else(|| panic!("docs/configuration.md has no config row for [{section}]"));
        for key in names {
            if !row.contains(&format!("`{key}`")) {
                missing.push(format!("[{section}] {key}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "docs/configuration.md lacks {missing:?}"
    );
}

#[test]
fn readme_set_up_commands_are_the_ones_ci_runs() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let ci = std::fs::read_to_string(".ci/run").unwrap();
    let script = std::fs::read_to_string("scripts/test-all.sh").unwrap();
    // The set-up block: the main command and the one test command, nothing else.
    let set_up = readme
        .split("## Set-up on a fresh machine")
        .nth(1)
        .and_then(|s| s.split("```sh\n").nth(1))
        .and_then(|s| s.split("```").next())
        .expect("README has a set-up section with a sh block");
    let commands: Vec<&str> = set_up
        .lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| !l.is_empty())
        .collect();
    assert_eq!(
        commands,
        [
            "cargo run --release -- simulate --road bump",
            "bash scripts/test-all.sh"
        ],
        "the README's set-up is two commands"
    );
    // CI may add `--locked` and an output folder; the command itself is the README's.
    let ci_commands: Vec<String> = ci
        .lines()
        .map(|l| l.trim().replace(" --locked", ""))
        .collect();
    for command in &commands {
        assert!(
            ci_commands.iter().any(|l| l.starts_with(command)),
            "CI runs the README's `{command}`"
        );
    }
    // The test command runs both suites: the Rust crates (in the release profile, whose
    // build the CLI and the wheel reuse) and pytest.
    assert!(
        script.contains("cargo test --locked --release --workspace"),
        "test-all.sh runs cargo test"
    );
    assert!(
        script.contains("python -m pytest"),
        "test-all.sh runs pytest"
    );
}

/// The repository's root.
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The README and every Markdown page under `docs/`, as paths relative to the root.
fn pages() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path.strip_prefix(root()).unwrap().to_path_buf());
            }
        }
    }
    let mut out = vec![PathBuf::from("README.md")];
    walk(&root().join("docs"), &mut out);
    out.sort();
    out
}

/// The targets of the Markdown links and images (`[text](target)`, `![alt](target)`) of
/// `text`, outside fenced code blocks and inline code, without a title.
fn link_targets(text: &str) -> Vec<String> {
    let mut prose = String::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced {
            prose.push_str(line);
            prose.push('\n');
        }
    }
    // Outside inline code: the even pieces between backticks.
    let prose: String = prose.split('`').step_by(2).collect();
    let mut targets = Vec::new();
    let mut rest = prose.as_str();
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let end = rest.find(')').unwrap_or(rest.len());
        let target = rest[..end].split_whitespace().next().unwrap_or("");
        targets.push(target.trim_matches(['<', '>']).to_string());
        rest = &rest[end..];
    }
    targets
}

/// GitHub's anchor of a heading: lower case, spaces as hyphens, other punctuation dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of the headings of a Markdown text (outside fenced code).
fn anchors(text: &str) -> Vec<String> {
    let mut fenced = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            out.push(anchor(line.trim_start_matches('#')));
        }
    }
    out
}

/// The relative links of `text`, a page in the folder `dir`, that name no file, or a heading
/// the file does not have (`page.md#anchor`). Web links (`http://`, `https://`, `mailto:`)
/// are not followed; an anchor on the page itself (`#anchor`) is checked against `text`.
fn broken_links(dir: &Path, text: &str) -> Vec<String> {
    let mut broken = Vec::new();
    for target in link_targets(text) {
        if ["http://", "https://", "mailto:"]
            .iter()
            .any(|p| target.starts_with(p))
        {
            continue;
        }
        if target.is_empty() {
            broken.push(target.clone());
            continue;
        }
        let (file, fragment) = match target.split_once('#') {
            Some((file, fragment)) => (file, Some(fragment)),
            None => (target.as_str(), None),
        };
        let heading_text = if file.is_empty() {
            Some(text.to_string())
        } else {
            let path = dir.join(file);
            if !path.is_file() {
                broken.push(target.clone());
                continue;
            }
            fragment.map(|_| std::fs::read_to_string(&path).unwrap())
        };
        if let (Some(fragment), Some(page)) = (fragment, heading_text)
            && !anchors(&page).iter().any(|a| a == fragment)
        {
            broken.push(target.clone());
        }
    }
    broken
}

#[test]
fn every_relative_link_of_the_readme_and_the_guide_names_a_file() {
    let pages = pages();
    assert!(
        pages.len() >= 10,
        "the README and the guide were read: {pages:?}"
    );
    let mut links = 0;
    let mut broken = Vec::new();
    for page in &pages {
        let text = std::fs::read_to_string(root().join(page)).unwrap();
        links += link_targets(&text).len();
        let dir = root().join(page).parent().unwrap().to_path_buf();
        broken.extend(
            broken_links(&dir, &text)
                .into_iter()
                .map(|l| format!("{}: ({l})", page.display())),
        );
    }
    assert!(links >= 40, "the pages' links were found: {links}");
    assert!(broken.is_empty(), "links to nothing: {broken:?}");
}

#[test]
fn the_link_check_reports_a_link_to_nothing() {
    let docs = root().join("docs");
    let text = "# A page\n\n## Its part\n\n[fine](limit.md) ![fine](figures/limit.png) \
                [fine](../README.md#set-up-on-a-fresh-machine) [fine](#its-part) \
                [web](https://example.org/x) `[code](nothing.md)`\n\
                [gone](no-such-page.md) ![gone](figures/no-such.png) [gone](limit.md#no-such) \
                [gone](#no-such) [gone](figures) [gone]()\n\n```text\n[code](nothing.md)\n```\n";
    assert_eq!(
        broken_links(&docs, text),
        [
            "no-such-page.md",
            "figures/no-such.png",
            "limit.md#no-such",
            "#no-such",
            "figures",
            ""
        ]
    );
}

#[test]
fn every_guide_page_is_linked_from_the_readme_and_the_guide_index() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let index = std::fs::read_to_string(root().join("docs/README.md")).unwrap();
    let from_readme = link_targets(&readme);
    let from_index = link_targets(&index);
    assert!(
        from_readme.iter().any(|l| l == "docs/README.md"),
        "the README links the guide's index"
    );
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(root().join("docs")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if !name.ends_with(".md") || name == "README.md" {
            continue;
        }
        if !from_readme.contains(&format!("docs/{name}")) {
            missing.push(format!("README.md -> docs/{name}"));
        }
        if !from_index.contains(&name) {
            missing.push(format!("docs/README.md -> {name}"));
        }
    }
    assert!(missing.is_empty(), "guide pages not linked: {missing:?}");
}
