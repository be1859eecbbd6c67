"""Shared by the tests: the command line to compare against, and the repository's files."""

import json
import os
import pathlib
import subprocess

import pytest

REPOSITORY = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli():
    """Run `naive-control ARGS...`: `(exit code, stdout, stderr)`. The binary is
    `$NAIVE_CONTROL_BIN`, or the release build in the repository's `target/`."""
    binary = pathlib.Path(
        os.environ.get("NAIVE_CONTROL_BIN", REPOSITORY / "target" / "release" / "naive-control")
    )
    assert binary.is_file(), (
        f"no command line at {binary}: build it with `cargo build --release` "
        "or set NAIVE_CONTROL_BIN"
    )

    def run(*args):
        done = subprocess.run(
            [str(binary), *args], capture_output=True, text=True, timeout=600
        )
        return done.returncode, done.stdout, done.stderr

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """The JSON document a successful `naive-control ARGS... --format json` prints."""

    def run(*args):
        code, out, err = cli(*args, "--format", "json")
        assert code == 0, err
        return json.loads(out)

    return run
