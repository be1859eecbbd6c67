"""A command line of one's own (the example `own_cli`: the PTOS law as `ptos`, the double
integrator with Coulomb friction as `coulomb`) against an independent numpy simulation written
from the two laws' and the plant's formulas and the conventions' rules (RK4 at a fixed step,
§1.2; the settling rule of §1.4 and the divergence rule of §1.6, taken from
``coded_reference.judge``), not from the engine: every run's settling time must agree.

    plant:  q1' = q2,  q2' = (f − Fc·tanh(q2/vs)) / m,      Fc = 0.2, vs = 0.01
    PTOS:   u = sat(k2·(g(e) − q2)),  e = −q1,  k2 = √(2·k1/α),  a = 1/m_law,
            g(e) = (k1/k2)·e for |e| ≤ a/k1,  sign(e)·(√(2·α·a·|e|) − a/k2) otherwise
    PD:     u = −k1·q1 − k2·q2 (§2.4)

The mass test changes the plant's true mass as the plant says (both the input and the friction
divided by it), so the reference is given the plant at that mass.
"""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

from coded_reference import judge
from conftest import REPOSITORY
from plant_reference import circle, grid, sat

FRICTION = 0.2
SMOOTHING = 0.01
DT = 0.01
HORIZON = 60.0


@pytest.fixture(scope="module")
def own_cli():
    """Run the example `own_cli` (beside the command line under test, in its `examples`
    folder) with ARGS and `--format json`: the document it prints."""
    binary = pathlib.Path(
        os.environ.get("NAIVE_CONTROL_BIN", REPOSITORY / "target" / "release" / "naive-control")
    )
    example = binary.parent / "examples" / "own_cli"
    assert example.is_file(), (
        f"no {example}: `cargo test --release` builds it, or "
        "`cargo build --release -p naive-control-cli --example own_cli`"
    )

    def run(*args):
        done = subprocess.run([str(example), *args, "--format", "json"], capture_output=True,
                              text=True, timeout=600)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout)

    return run


def coulomb(mass):
    """The plant's rates at true mass ``mass``, on columns."""
    def rates(q1, q2, f):
        return q2, (f - FRICTION * np.tanh(q2 / SMOOTHING)) / mass
    return rates


def rigid(mass):
    """The double integrator's rates at true mass ``mass``."""
    def rates(q1, q2, f):
        return q2, f / mass
    return rates


def ptos(k1, alpha, m):
    """The PTOS command of the states."""
    k2 = math.sqrt(2 * k1 / alpha)
    a = 1.0 / m

    def command(q1, q2):
        e = -q1
        linear = k1 / k2 * e
        braking = np.sign(e) * (np.sqrt(2 * alpha * a * np.abs(e)) - a / k2)
        return k2 * (np.where(np.abs(e) <= a / k1, linear, braking) - q2)
    return command


def pd(k1, k2):
    """The PD command of the states."""
    return lambda q1, q2: -k1 * q1 - k2 * q2


def reference(rates, command, points, horizon=HORIZON):
    """Every run from ``points`` by RK4 at DT to ``horizon``, judged by §1.4-§1.6."""
    times = grid(DT, horizon)
    z = np.array(points, dtype=float)
    energy = np.zeros(len(z))

    def step_rates(z):
        f = sat(command(z[:, 0], z[:, 1]))
        dq1, dq2 = rates(z[:, 0], z[:, 1], f)
        return np.stack([np.broadcast_to(dq1, f.shape), dq2], axis=1), f

    states, energies = [z], [energy]
    with np.errstate(all="ignore"):
        for n in range(len(times) - 1):
            h = times[n + 1] - times[n]
            k1, f1 = step_rates(z)
            k2, f2 = step_rates(z + h / 2 * k1)
            k3, f3 = step_rates(z + h / 2 * k2)
            k4, f4 = step_rates(z + h * k3)
            z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            energy = energy + h / 6 * (f1**2 + 2 * f2**2 + 2 * f3**2 + f4**2)
            states.append(z)
            energies.append(energy)
    return judge(times, np.stack(states), np.stack(energies), 2, [0, 1], horizon)


def assert_runs_agree(point, runs, points):
    """Each run of the engine's ``point`` has the reference's outcome and AST from the same
    start."""
    engine = {(run["q10"], run["q20"]): run for run in point["runs"]}
    assert len(engine) == len(points)
    settled = 0
    for k, (q1, q2) in enumerate(points):
        run = engine[(q1, q2)]
        assert run["outcome"] == runs.outcome[k], (q1, q2, run["outcome"], runs.outcome[k])
        if runs.outcome[k] == "settled":
            settled += 1
            assert abs(run["ast"] - runs.ast[k]) < 1e-9, (q1, q2, run["ast"], runs.ast[k])
    assert settled > 0


@pytest.mark.parametrize("law", ["ptos", "pd"])
@pytest.mark.parametrize("plant", ["coulomb", "rigid"])
def test_nominal_runs_agree_with_the_reference(own_cli, law, plant):
    args = ["nominal", "--controllers", law, "--dt", str(DT), "--horizon", str(HORIZON)]
    if plant == "coulomb":
        args += ["--plant", "coulomb"]
    if law == "ptos":
        args += ["--set", "ptos.k1=2", "--set", "ptos.alpha=0.7"]
    study = own_cli(*args)
    command = ptos(2.0, 0.7, 1.0) if law == "ptos" else pd(1.0, 1.25)
    if law == "pd":
        params = study["controllers"][0]["params"]
        assert (params["k1"], params["k2"]) == (1.0, 1.25), params
    rates = coulomb(1.0) if plant == "coulomb" else rigid(1.0)
    points = [tuple(p) for p in circle(5.0, 20, 2)]
    assert_runs_agree(study["controllers"][0]["points"][0],
                      reference(rates, command, points), points)


def test_the_mass_test_changes_the_plant_as_the_plant_says(own_cli):
    # friction makes the last approach a slow creep: a longer horizon, for runs that settle
    horizon = 200.0
    study = own_cli("sweep", "mass", "--controllers", "ptos", "--plant", "coulomb",
                    "--values", "0.8,2", "--dt", str(DT), "--horizon", str(horizon))
    points = [tuple(p) for p in circle(5.0, 20, 2)]
    for point in study["controllers"][0]["points"]:
        mass = point["value"]
        runs = reference(coulomb(mass), ptos(1.0, 0.8, 1.0), points, horizon)
        assert_runs_agree(point, runs, points)
