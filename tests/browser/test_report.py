"""`susp report` in a real browser: Debian's headless Chromium (driven by Playwright) opens the
report.html of a `simulate` folder and of a `compare --format both` folder, from disk with the
network refused, and the test checks that the page loads without a console error, a page error
or a failed request, shows every figure of the folder at a readable size, fits a laptop's
width, prints to PDF, and takes a screenshot (kept under target/ for a look)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

REPO = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("SUSP_BIN", REPO / "target" / "release" / "susp"))
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
# as the machine's notes say: no sandbox as root, no background connections to refuse
FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
SHOTS = REPO / "target" / "report-screenshots"


def susp(*args: str, cwd: Path) -> None:
    done = subprocess.run([str(BIN), *args], cwd=cwd, capture_output=True, text=True, check=False)
    assert done.returncode == 0, f"susp {args}: {done.stderr}"


@pytest.fixture(scope="module")
def folders(tmp_path_factory) -> dict[str, Path]:
    assert BIN.exists(), f"{BIN}: build the release binary first"
    assert Path(CHROMIUM).exists(), f"{CHROMIUM}: Debian's chromium package is not installed"
    d = tmp_path_factory.mktemp("report")
    susp("simulate", "--road", "bump", "--out", "out", cwd=d)
    susp("compare", "--roads", "bump,random", "--uncertainty", "2", "--format", "both",
         "--out", "compare", cwd=d)
    for name in ("out", "compare"):
        susp("report", name, cwd=d)
    return {"simulate": d / "out", "compare": d / "compare"}


def expected_figures(folder: Path) -> set[str]:
    """The figures the page must show: each SVG, and each PNG without an SVG of its name."""
    svgs = {p.name for p in folder.glob("*.svg")}
    pngs = {p.name for p in folder.glob("*.png") if p.with_suffix(".svg").name not in svgs}
    return svgs | pngs


@pytest.mark.parametrize("kind", ["simulate", "compare"])
def test_the_report_loads_cleanly_and_shows_every_figure(folders, kind):
    folder = folders[kind]
    page_path = folder / "report.html"
    assert page_path.exists()
    figures = expected_figures(folder)
    assert figures, "the folder has figures"
    problems: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS, headless=True)
        page = browser.new_page(viewport={"width": 1366, "height": 768})
        page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}")
                if m.type in ("error", "warning") else None)
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
        # anything but the page itself would be a fetch: refuse it, so a leak shows up
        page.route("**/*", lambda route: route.continue_()
                   if route.request.url.startswith("file://") else route.abort())
        page.goto(page_path.as_uri(), wait_until="load")
        shown = page.eval_on_selector_all(
            "figure",
            """els => els.map(f => {
                const g = f.querySelector('svg, img');
                const r = g.getBoundingClientRect();
                return {caption: f.querySelector('figcaption').textContent,
                        tag: g.tagName.toLowerCase(), width: r.width, height: r.height,
                        loaded: g.tagName.toLowerCase() === 'img' ? g.complete && g.naturalWidth > 0 : true};
            })""",
        )
        overflow = page.evaluate("document.documentElement.scrollWidth - window.innerWidth")
        SHOTS.mkdir(parents=True, exist_ok=True)
        shot = page.screenshot(path=str(SHOTS / f"{kind}.png"), full_page=True)
        pdf = page.pdf(format="A4")
        browser.close()
    assert problems == []
    assert {f["caption"] for f in shown} == figures
    for f in shown:
        assert f["loaded"], f
        # at least 300 px wide on a laptop screen, and not squashed
        assert f["width"] >= 300 and f["height"] >= 150, f
    assert overflow <= 0, f"the page is {overflow} px wider than the window"
    assert shot[:8] == b"\x89PNG\r\n\x1a\n" and len(shot) > 10_000
    assert pdf[:5] == b"%PDF-" and len(pdf) > 10_000


def test_the_report_holds_tables_provenance_and_configuration(folders):
    html = (folders["compare"] / "report.html").read_text()
    assert "<table>" in html
    for text in ("Provenance", "Configuration", "compare.md", "uncertainty.seed", "SHA-256"):
        assert text in html, text
    # nothing to fetch: no script, stylesheet or image from anywhere
    for needle in ("<script", "<link", "src=\"http", "href=\"http", "url(http"):
        assert needle not in html, needle
    # the folder stays as the run left it, plus the page
    listed = sorted(p.name for p in folders["simulate"].iterdir())
    assert listed == ["bump-fstsmc.csv", "bump-metrics.csv", "bump-passive.csv", "bump.png",
                      "manifest.toml", "report.html"]
