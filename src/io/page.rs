//! `report.html`: one self-contained page of an output folder, to read on a laptop, print or
//! send: what was run and where its numbers came from (the folder's [`super::manifest`]), its
//! tables (the Markdown and CSV files), its figures (SVG inlined as markup, PNG as `data:`
//! URIs, so nothing is fetched), its files with their SHA-256, and the resolved configuration.
//!
//! The page is built from the folder as it is; it is not itself recorded in the manifest.

use std::fmt::Write as _;
use std::path::Path;

use base64::Engine as _;
use toml::{Table, Value};

/// The name of the page in the folder.
pub const FILE_NAME: &str = "report.html";

/// A CSV with more data rows than this is listed, not shown (a run's trace has 30 001).
pub const MAX_TABLE_ROWS: usize = 400;

/// `text` with the five characters that HTML gives meaning to escaped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A table's rows (the first the header) as an HTML table; numeric cells right-aligned.
fn html_table(rows: &[Vec<String>]) -> String {
    let mut out = String::from("<div class=\"scroll\"><table>\n");
    for (i, row) in rows.iter().enumerate() {
        out.push_str("<tr>");
        for cell in row {
            let tag = if i == 0 { "th" } else { "td" };
            let numeric = i > 0 && cell.trim().parse::<f64>().is_ok();
            let _ = write!(
                out,
                "<{tag}{}>{}</{tag}>",
                if numeric { " class=\"num\"" } else { "" },
                escape(cell.trim())
            );
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table></div>\n");
    out
}

/// The cells of a Markdown table row `| a | b |`.
fn markdown_cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    inner.split('|').map(|c| c.trim().to_string()).collect()
}

/// A Markdown document as susp writes it (headings, paragraphs, pipe tables) in HTML.
pub fn markdown(text: &str) -> String {
    let mut out = String::new();
    let mut table: Vec<Vec<String>> = Vec::new();
    let mut paragraph: Vec<&str> = Vec::new();
    let flush_paragraph = |paragraph: &mut Vec<&str>, out: &mut String| {
        if !paragraph.is_empty() {
            let _ = writeln!(out, "<p>{}</p>", escape(&paragraph.join(" ")));
            paragraph.clear();
        }
    };
    for line in text.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with('|') {
            flush_paragraph(&mut paragraph, &mut out);
            let cells = markdown_cells(trimmed);
            // the alignment row |---|:---:| carries no content
            if !cells
                .iter()
                .all(|c| !c.is_empty() && c.chars().all(|ch| matches!(ch, '-' | ':')))
            {
                table.push(cells);
            }
            continue;
        }
        if !table.is_empty() {
            out.push_str(&html_table(&table));
            table.clear();
        }
        if trimmed.is_empty() {
            flush_paragraph(&mut paragraph, &mut out);
        } else if let Some(heading) = trimmed.strip_prefix('#') {
            flush_paragraph(&mut paragraph, &mut out);
            let level = 1 + heading.chars().take_while(|&c| c == '#').count();
            // the page's own headings are h1 and h2: the document's start at h3
            let h = (level + 2).min(6);
            let _ = writeln!(
                out,
                "<h{h}>{}</h{h}>",
                escape(heading.trim_start_matches('#').trim())
            );
        } else {
            paragraph.push(trimmed);
        }
    }
    flush_paragraph(&mut paragraph, &mut out);
    if !table.is_empty() {
        out.push_str(&html_table(&table));
    }
    out
}

/// A CSV (comma-separated, no quoting, as susp writes them) as rows of cells.
fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// An SVG document as markup to inline: without its XML declaration, scaled to the page.
fn inline_svg(svg: &str) -> String {
    let start = svg.find("<svg").unwrap_or(0);
    svg[start..].replacen("<svg", "<svg class=\"figure\" role=\"img\"", 1)
}

const STYLE: &str = "
:root { color-scheme: light; }
body { font: 16px/1.45 system-ui, -apple-system, 'Segoe UI', 'DejaVu Sans', sans-serif;
       max-width: 62rem; margin: 1.5rem auto; padding: 0 1rem; color: #111; background: #fff; }
h1 { font-size: 1.6rem; margin-bottom: .2rem; }
h2 { font-size: 1.25rem; border-bottom: 1px solid #ccc; margin-top: 2rem; }
h3, h4, h5, h6 { font-size: 1.05rem; }
code, pre { font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: .85rem; }
pre { background: #f6f6f6; padding: .6rem; overflow-x: auto; }
.scroll { overflow-x: auto; margin: .6rem 0; }
table { border-collapse: collapse; font-size: .85rem; }
th, td { border: 1px solid #ccc; padding: .15rem .45rem; text-align: left; white-space: nowrap; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
th { background: #f0f0f0; }
figure { margin: 1rem 0; break-inside: avoid; }
figure .figure, figure img { display: block; width: 100%; max-width: 40rem; height: auto; }
figcaption { font-size: .85rem; color: #444; }
.meta td:first-child { font-weight: 600; }
@media print {
  body { max-width: none; margin: 0; font-size: 11pt; }
  h2 { break-after: avoid; }
  details > summary { display: none; }
  .scroll { overflow: visible; }
}
";

/// A value of the manifest as text.
fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Array(a) => a.iter().map(value_text).collect::<Vec<_>>().join(" "),
        other => other.to_string(),
    }
}

/// The page of the folder `dir` whose manifest is `manifest` (its files in its order; a file
/// gone from the folder is listed as missing).
pub fn page(dir: &Path, manifest: &Table) -> std::io::Result<String> {
    let files: Vec<(String, i64, String)> = manifest
        .get("files")
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .map(|f| {
                    (
                        f.get("path").map(value_text).unwrap_or_default(),
                        f.get("bytes").and_then(Value::as_integer).unwrap_or(0),
                        f.get("sha256").map(value_text).unwrap_or_default(),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let run = manifest.get("run").and_then(Value::as_table);
    let get = |t: Option<&Table>, k: &str| t.and_then(|t| t.get(k)).map(value_text);
    let command = run
        .and_then(|r| r.get("command"))
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .skip(1)
                .map(value_text)
                .collect::<Vec<_>>()
                .join(" ")
        })
        .unwrap_or_default();
    let susp = manifest.get("susp").and_then(Value::as_table);

    let wall = run
        .and_then(|r| r.get("wall_seconds"))
        .and_then(Value::as_float)
        .map_or(String::new(), |s| format!("{s:.2}"));
    let mut body = String::new();
    let title = format!("susp {command}");
    let _ = writeln!(
        body,
        "<h1>{}</h1>\n<p>{} &middot; started {} &middot; {} s</p>",
        escape(&title),
        escape(&dir.display().to_string()),
        escape(&get(run, "started").unwrap_or_default()),
        escape(&wall),
    );

    // tables first: what the run found
    let mut tables = String::new();
    let mut listed_only = Vec::new();
    // the Markdown (written to be read) before the CSV (written to be computed with)
    let mut by_kind: Vec<&(String, i64, String)> = files.iter().collect();
    by_kind.sort_by_key(|(path, _, _)| !path.ends_with(".md"));
    for (path, _, _) in by_kind {
        let file = dir.join(path);
        let ext = Path::new(path).extension().and_then(|e| e.to_str());
        match ext {
            Some("md") => {
                let text = std::fs::read_to_string(&file)?;
                let _ = write!(tables, "<h3>{}</h3>\n{}", escape(path), markdown(&text));
            }
            Some("csv") => {
                let text = std::fs::read_to_string(&file)?;
                let rows = csv_rows(&text);
                if rows.len() > MAX_TABLE_ROWS + 1 {
                    listed_only.push(format!("{path} ({} rows)", rows.len() - 1));
                } else {
                    let _ = write!(tables, "<h3>{}</h3>\n{}", escape(path), html_table(&rows));
                }
            }
            _ => {}
        }
    }
    body.push_str("<h2>Results</h2>\n");
    if tables.is_empty() {
        body.push_str("<p>No table in this folder.</p>\n");
    }
    body.push_str(&tables);
    if !listed_only.is_empty() {
        let _ = writeln!(
            body,
            "<p>Too long to show here (over {MAX_TABLE_ROWS} rows), in the folder: {}.</p>",
            escape(&listed_only.join(", "))
        );
    }

    // figures: an SVG inlined, a PNG without an SVG of the same name as a data: URI
    body.push_str("<h2>Figures</h2>\n");
    let mut figures = 0;
    for (path, _, _) in &files {
        let file = dir.join(path);
        let p = Path::new(path);
        match p.extension().and_then(|e| e.to_str()) {
            Some("svg") => {
                let svg = std::fs::read_to_string(&file)?;
                let _ = writeln!(
                    body,
                    "<figure>{}<figcaption>{}</figcaption></figure>",
                    inline_svg(&svg),
                    escape(path)
                );
                figures += 1;
            }
            Some("png")
                if !files
                    .iter()
                    .any(|(f, _, _)| *f == p.with_extension("svg").to_string_lossy()) =>
            {
                let bytes = std::fs::read(&file)?;
                let data = base64::engine::general_purpose::STANDARD.encode(bytes);
                let _ = writeln!(
                    body,
                    "<figure><img alt=\"{0}\" src=\"data:image/png;base64,{data}\"><figcaption>{0}</figcaption></figure>",
                    escape(path)
                );
                figures += 1;
            }
            _ => {}
        }
    }
    if figures == 0 {
        body.push_str("<p>No figure in this folder.</p>\n");
    }

    // where the numbers came from
    body.push_str("<h2>Provenance</h2>\n<div class=\"scroll\"><table class=\"meta\">\n");
    let mut meta = vec![
        (
            "susp",
            format!(
                "{} (commit {})",
                get(susp, "version").unwrap_or_default(),
                {
                    let c = get(susp, "commit").unwrap_or_default();
                    if c.is_empty() {
                        "unknown".to_string()
                    } else {
                        c
                    }
                }
            ),
        ),
        ("command", command.clone()),
        ("started", get(run, "started").unwrap_or_default()),
        ("wall time [s]", wall.clone()),
        ("threads", get(run, "threads").unwrap_or_default()),
    ];
    if let Some(isa) = get(run, "isa") {
        meta.push((
            "instruction set, lanes",
            format!("{isa}, {}", get(run, "lanes").unwrap_or_default()),
        ));
    }
    let seeds = run
        .and_then(|r| r.get("seeds"))
        .and_then(Value::as_table)
        .map(|s| {
            s.iter()
                .map(|(k, v)| format!("{k} = {}", value_text(v)))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default();
    meta.push((
        "seeds",
        if seeds.is_empty() {
            "none".into()
        } else {
            seeds
        },
    ));
    for (k, v) in &meta {
        let _ = writeln!(
            body,
            "<tr><td>{}</td><td>{}</td></tr>",
            escape(k),
            escape(v)
        );
    }
    body.push_str("</table></div>\n");
    if let Some(gains) = manifest.get("gains").and_then(Value::as_table) {
        let mut rows = vec![vec!["gain".to_string(), "value".to_string()]];
        rows.extend(gains.iter().map(|(k, v)| vec![k.clone(), value_text(v)]));
        body.push_str("<h3>Gains</h3>\n");
        body.push_str(&html_table(&rows));
    }
    let mut rows = vec![vec![
        "file".to_string(),
        "bytes".to_string(),
        "SHA-256".to_string(),
    ]];
    rows.extend(
        files
            .iter()
            .map(|(p, b, s)| vec![p.clone(), b.to_string(), s.clone()]),
    );
    body.push_str("<h3>Files</h3>\n");
    body.push_str(&html_table(&rows));
    if let Some(config) = manifest.get("config").and_then(Value::as_table) {
        let _ = writeln!(
            body,
            "<h2>Configuration</h2>\n<p>Every key, defaults included, as <code>--config</code> reads it.</p>\n<details open><summary>config.toml</summary><pre>{}</pre></details>",
            escape(&config.to_string())
        );
    }

    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n",
        escape(&title)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped() {
        assert_eq!(
            escape(r#"<a href="x">&'</a>"#),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;"
        );
    }

    #[test]
    fn a_markdown_table_becomes_an_html_table() {
        let html =
            markdown("# Title\n\nSome *text*\nsecond line\n\n| a | b |\n|---|--:|\n| x | 1.5 |\n");
        assert!(html.contains("<h3>Title</h3>"), "{html}");
        assert!(html.contains("<p>Some *text* second line</p>"), "{html}");
        assert!(html.contains("<tr><th>a</th><th>b</th></tr>"), "{html}");
        assert!(
            html.contains("<tr><td>x</td><td class=\"num\">1.5</td></tr>"),
            "{html}"
        );
        assert!(!html.contains("---"), "{html}");
    }

    #[test]
    fn an_svg_loses_its_declaration() {
        let svg = inline_svg("<?xml version=\"1.0\"?>\n<svg width=\"1\"></svg>");
        assert_eq!(svg, "<svg class=\"figure\" role=\"img\" width=\"1\"></svg>");
    }
}
