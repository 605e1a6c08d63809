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

echo "== cargo test --release --workspace (the core crate, the binding's adapter, the FMUs' library)"
# In the release profile: the core the tests link is then the one the CLI and the wheel use
# (Cargo.toml unifies the three builds' features), compiled once instead of three times. The
# price: the tests run without debug assertions (the test profile keeps them for `cargo test`).
cargo test --locked --release --workspace
echo "== the release CLI the Python tests compare with, and libsusp_fmi.so, the FMUs' library"
# the default members (not --bin susp): the core, its binary and susp-fmi's cdylib; after the
# tests' build this should only link, and compile susp-fmi's small cdylib (the tests built its
# test harness, not the library; about 1 s). Another recompiled crate means the features
# diverged again.
build_log=$(mktemp)
cargo build --locked --release 2>&1 | tee "$build_log"
recompiled=$(grep '^ *Compiling ' "$build_log" | awk '{print $2}' | grep -v '^susp-fmi$' | tr '\n' ' ' || true)
if [ -n "$recompiled" ]; then
    echo "warning: the release build recompiled what the tests' build had compiled (features differ" \
        "between them; see the feature unification in Cargo.toml): $recompiled" >&2
fi
rm -f "$build_log"

echo "== pip install ./susp-py (maturin builds the wheel)"
# maturin is already in the venv: no isolated build environment to download again, and the
# build is in-tree, so it reuses the release dependencies of target/ the CLI was built with.
pip install --no-build-isolation --force-reinstall --no-deps ./susp-py

echo "== pytest"
status=0
SUSP_BIN="$root/target/release/susp" python -m pytest susp-py/tests -q || status=$?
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
SUSP_BIN="$root/target/release/susp" CHROMIUM="$chromium" python -m pytest tests/browser -q || status=$?
if [ "$status" -eq 5 ]; then
    echo "pytest collected no browser test: failing" >&2
    exit 1
fi
exit "$status"
