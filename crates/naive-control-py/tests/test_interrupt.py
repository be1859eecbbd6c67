"""Ctrl-C during long work: KeyboardInterrupt within a second, nothing returned."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

CHILD = textwrap.dedent(
    """
    import sys, time
    import naive_control as nc

    class PD:
        states = 0
        def evaluate(self, tau, xc, y):
            return -y[0] - 1.25 * y[1], ()

    laws = {{
        "built-in": ["homogeneous", "csmc", "lqg-of"],
        "python": [nc.python_controller(PD(), name="python-pd")],
    }}["{laws}"]
    print("ready", flush=True)
    try:
        nc.sweep("mass", laws, values=[0.5 + 0.05 * k for k in range(40)], full_horizon=True)
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
        sys.exit(0)
    print("finished", flush=True)
    sys.exit(1)
    """
)


@pytest.mark.parametrize("laws", ["built-in", "python"])
def test_ctrl_c_interrupts_a_long_sweep_within_a_second(laws):
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD.format(laws=laws)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    assert child.stdout.readline().strip() == "ready"
    time.sleep(1.5)  # well into the sweep (about a minute of work)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=30)
    assert child.returncode == 0, (out, err)
    word, at = out.split()
    assert word == "interrupted"
    assert float(at) - sent < 1.0, f"KeyboardInterrupt {float(at) - sent:.2f} s after Ctrl-C"
