"""Ctrl-C during long work (a sweep of built-in laws or of a Python law, margins, a Monte
Carlo, a worst-case search, an integrator's tuning): KeyboardInterrupt within a second,
nothing returned."""

import signal
import subprocess
import sys
import textwrap
import time

import pytest

from conftest import REPOSITORY

CHILD = textwrap.dedent(
    """
    import signal, sys, time
    import naive_control as nc

    # Python raises KeyboardInterrupt on SIGINT unless it started with SIGINT ignored, as a
    # shell's background job does; a terminal's Ctrl-C is what is tested here.
    signal.signal(signal.SIGINT, signal.default_int_handler)

    class PD:
        states = 0
        def evaluate(self, tau, xc, y):
            return -y[0] - 1.25 * y[1], ()

    masses = [0.5 + 0.05 * k for k in range(40)]
    work = {{
        "built-in": lambda: nc.sweep("mass", ["homogeneous", "csmc", "lqg-of"], values=masses,
                                     full_horizon=True),
        "python": lambda: nc.sweep("mass", [nc.python_controller(PD(), name="python-pd")],
                                   values=masses, full_horizon=True),
        "margins": lambda: nc.margins(["homogeneous", "csmc", "min-time"]),
        "montecarlo": lambda: nc.montecarlo("{study}", 2000),
        "worst-case": lambda: nc.worst_case(uncertain={{"mass": "uniform:0.5:2"}},
                                            controllers=["homogeneous", "csmc"], budget=5000),
        "integrator": lambda: nc.tune("csmc", objective="integrator", budget=500),
    }}["{work}"]
    print("ready", flush=True)
    try:
        work()
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
        sys.exit(0)
    print("finished", flush=True)
    sys.exit(1)
    """
)


@pytest.mark.parametrize(
    "work", ["built-in", "python", "margins", "montecarlo", "worst-case", "integrator"]
)
def test_ctrl_c_interrupts_long_work_within_a_second(work):
    study = REPOSITORY / "studies" / "uncertain-mass-delay.toml"
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD.format(work=work, study=study)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(1.5)  # well into the work (a minute or more of it)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 0, (out, err)
    word, at = out.split()
    assert word == "interrupted"
    assert float(at) - sent < 1.0, f"KeyboardInterrupt {float(at) - sent:.2f} s after Ctrl-C"
