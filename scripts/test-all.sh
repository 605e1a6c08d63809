#!/usr/bin/env bash
# Runs every test suite of a fresh checkout: the Rust crates (cargo test), then the Python
# package: a virtual environment under target/, maturin, pytest, numpy, dask[distributed] and
# FMPy (the FMU tests) from PyPI, the wheel built from susp-py/ and installed, and pytest over susp-py/tests; then
# the browser test of `susp report` (tests/browser: Debian's chromium, installed with apt-get
# when missing, driven by Playwright from PyPI).
# Exits non-zero when anything fails, including a pytest run that collected no test.
#
# Environment: PYTHON (default python3, >= 3.10), VENV (default target/venv),
# CARGO_BUILD_JOBS as usual. The venv is kept and reused: a second run only rebuilds what
# changed.
set -euo pipefail

cd "$(dirname "$0")/.."
root=$(pwd)
python=${PYTHON:-python3}
venv=${VENV:-$root/target/venv}

echo "== Python environment in $venv"
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
# The venv's bin first, so the build backend finds its `maturin` executable; one interpreter
# for pyo3's build script in every cargo call, so pyo3 is not rebuilt between them.
export PATH="$venv/bin:$PATH"
export PYO3_PYTHON="$venv/bin/python"
pip install --quiet --upgrade pip
pip install --quiet "maturin>=1.9,<2" "pytest>=7" "numpy>=1.21" "dask[distributed]>=2024.1" "fmpy>=0.3.20"

echo "== cargo build of every test target, the CLI and the FMUs' library (the test profile)"
# One optimized build serves every step below: the test profile (opt-level 2, debug assertions
# on) of the workspace's libraries, binaries, tests and examples, in one cargo call so that the
# features are unified once. `cargo build` (not `cargo test --no-run`) so that the cdylibs are
# linked too: target/debug/libsusp_fmi.so lands next to target/debug/susp, where `susp fmu`
# takes it from. A separate release build would compile the core a third time (measured in CI:
# about 8 minutes of 2 cores).
cargo build --locked --workspace --profile test --lib --bins --tests --examples
echo "== cargo test --workspace (the core crate and the binding's adapter)"
cargo test --locked --workspace

echo "== pip install ./susp-py (maturin builds the wheel, in the pytest profile)"
# maturin is already in the venv: no isolated build environment to download again. The wheel
# is built in the `pytest` profile of Cargo.toml (the test profile's optimization without its
# harness: `cargo rustc --profile test`, which maturin runs, would build a test binary), which
# compiles faster than the release profile a user's `pip install ./susp-py` builds (opt-level 2
# in many codegen units against 3 in 4); the code is the same.
MATURIN_PEP517_ARGS="--profile pytest" pip install --no-build-isolation --force-reinstall --no-deps ./susp-py

echo "== pytest"
status=0
SUSP_BIN="$root/target/debug/susp" python -m pytest susp-py/tests -q || status=$?
if [ "$status" -eq 5 ]; then
    echo "pytest collected no test: failing" >&2
    exit 1
fi
[ "$status" -eq 0 ] || exit "$status"

echo "== susp report in a browser (Debian's headless Chromium, driven by Playwright)"
# Debian's chromium package (not a downloaded browser); installed here when missing, as root
# or through sudo. Playwright only drives it (executable_path), so it downloads no browser.
chromium=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$chromium" ]; then
    as_root=()
    [ "$(id -u)" -eq 0 ] || as_root=(sudo)
    "${as_root[@]}" apt-get update -q
    DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -q chromium
fi
pip install --quiet "playwright>=1.40"
SUSP_BIN="$root/target/debug/susp" CHROMIUM="$chromium" python -m pytest tests/browser -q || status=$?
if [ "$status" -eq 5 ]; then
    echo "pytest collected no browser test: failing" >&2
    exit 1
fi
exit "$status"
