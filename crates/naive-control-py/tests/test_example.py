"""The notebook-style tour in examples/python runs whole, and its Python law gives the same
NAST called and recorded."""

import subprocess
import sys

from conftest import REPOSITORY


def test_the_quickstart_example_runs_whole():
    done = subprocess.run(
        [sys.executable, str(REPOSITORY / "examples" / "python" / "quickstart.py")],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    line = next(l for l in done.stdout.splitlines() if l.startswith("saturated PD in Python"))
    called, recorded = (float(part.split()[-2]) for part in line.split(";"))
    assert called == recorded
    assert "tuned PD:" in done.stdout
