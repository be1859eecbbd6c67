#!/usr/bin/env bash
# The Python package's tests (crates/naive-control-py/tests, pytest): builds the abi3 wheel with
# maturin into a virtual environment under target/, installs what the tests import (numpy,
# pandas, python-control, scipy, pytest and pytest-timeout, which bounds the tests that could
# hang) from PyPI, builds the command line the tests compare with,
# and runs them. Run from anywhere; .ci/run runs it after the Rust tests.
set -euo pipefail
cd "$(dirname "$0")/.."
venv="$PWD/target/python-venv"
# A venv's own python reports the venv as its prefix; one copied or moved here from another
# checkout reports that checkout's, and would install there: make it again in place.
if [ ! -x "$venv/bin/python" ] ||
    [ "$("$venv/bin/python" -c 'import sys; print(sys.prefix)' 2>/dev/null)" != "$venv" ]; then
    rm -rf "$venv"
    python3 -m venv "$venv"
fi
# pip, maturin and pytest run as modules of the venv's python: their scripts' first line names
# the interpreter by the absolute path the venv was made at.
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "maturin>=1.7,<2" pytest pytest-timeout numpy pandas control scipy
# the command line as `cargo test --release` builds it (dev-dependencies' features included), so
# that after the Rust tests nothing is compiled again
cargo test --release --quiet --no-run
# the wheel, built as `pip install ./crates/naive-control-py` builds it, into the environment
rm -rf target/python-wheels
"$venv/bin/python" -m maturin build --release --quiet -m crates/naive-control-py/Cargo.toml -o target/python-wheels
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps target/python-wheels/*.whl
NAIVE_CONTROL_BIN="$PWD/target/release/naive-control" "$venv/bin/python" -m pytest -q crates/naive-control-py/tests
