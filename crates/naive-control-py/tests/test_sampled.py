"""The controller as it is deployed (conventions §3.11): sampled, computed late, quantised.

The independent reference (``sampled_reference.py``, numpy and scipy written from the
conventions) is first checked against the closed form of a sampled linear loop, the matrix
exponential per sample; then the engine runs study files with ``sample_period``,
``sample_phase``, ``computation_delay``, ``adc_bits``/``adc_range`` and ``dac_bits`` in their
``[condition]`` and ``[sweep]``, and each initial condition's AST and energy must agree with the
reference's to ``AST_TOLERANCE``. Jitter is checked for what it promises (the same bits for the
same seed, another path for another), and bad values for the one-line refusal naming the key.
"""

from __future__ import annotations

import dataclasses
import naive_control as nc
import numpy as np
import pytest

from plant_reference import Law, Plant
from sampled_reference import Sampled, quantise, simulate, zoh

BOUND = pytest.mark.timeout(120, method="thread")

AST_TOLERANCE = 1e-9
"""Seconds: the engine and the reference take the same RK4 steps on the same instants, so they
differ by rounding alone (see test_plants.py); a sample or a command shifted by one step moves
an AST by 1e-4 s or more."""

DT = 0.01

DOUBLE_INTEGRATOR = Plant.of([[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 1]])
LAG = Plant.of([[0, 1, 0], [0, 0, 1], [0, 0, -4]], [[0], [0], [4]], [[1, 0, 0], [0, 1, 0]],
               settle=[0, 1])
PD = Law.pd(1.0, 1.25)
LEAD = Law.of([[-5.0]], [[0.0, 5.0]], [[-1.2]], [[-1.0, 0.0]])
POINTS = [[5.0, 0.0], [0.0, 2.0], [-1.0, 0.5], [3.0, -4.0], [0.3, 0.1]]


def _number(value: float) -> str:
    return repr(float(value))


def _matrix(matrix) -> str:
    rows = np.atleast_2d(np.asarray(matrix, dtype=float))
    return "[" + ", ".join("[" + ", ".join(_number(v) for v in row) + "]" for row in rows) + "]"


def _law_toml(name: str, law: Law, measure: bool, dt: float | None = None) -> str:
    """A law by its matrices (``measure``: the paper's plant needs it, a ``[plant]`` not),
    discrete-time of period ``dt`` if given."""
    text = f'[[controller]]\nname = "{name}"\n'
    if measure:
        text += 'measure = "full-state"\n'
    period = "" if dt is None else f", dt = {_number(dt)}"
    return (text + f"state_space = {{ a = {_matrix(law.a)}, b = {_matrix(law.b)}, "
            f"c = {_matrix(law.c)}, d = {_matrix(law.d)}{period} }}\n\n")


def _file(tmp_path, name: str, *, laws: dict[str, Law], condition: str, horizon: float = 40.0,
          plant: Plant | None = None, points=POINTS, sweep: str = "",
          dt: float | None = None) -> str:
    text = f"[simulation]\ndt = {_number(DT)}\nhorizon = {_number(horizon)}\n\n"
    if plant is not None:
        text += (f'[plant]\nname = "mine"\n'
                 f"state_space = {{ a = {_matrix(plant.a)}, b = {_matrix(plant.b[:, None])}, "
                 f"c = {_matrix(plant.c)} }}\n")
        if plant.settle is not None:
            text += "settle = [" + ", ".join(str(i) for i in plant.settle) + "]\n"
        text += "\n"
    text += f"[initial_conditions]\npoints = {_matrix(points)}\n\n"
    for law_name, law in laws.items():
        text += _law_toml(law_name, law, measure=plant is None, dt=dt)
    text += f"[condition]\n{condition}\n"
    if sweep:
        text += f"\n[sweep]\n{sweep}\n"
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return str(path)


def _differences(point, plant, law, sampled, points, horizon, label,
                 discrete: bool = False) -> list[str]:
    found = []
    for i, (run, x0) in enumerate(zip(point["runs"], points)):
        ref = simulate(plant, law, x0, sampled, DT, horizon, discrete=discrete)
        where = f"{label}, initial condition {i} {x0}"
        if run["outcome"] != ref.outcome:
            found.append(f"{where}: {run['outcome']} (AST {run['ast']}), the reference "
                         f"{ref.outcome} (AST {ref.ast})")
            continue
        if ref.outcome == "settled":
            if abs(run["ast"] - ref.ast) > AST_TOLERANCE:
                found.append(f"{where}: AST {run['ast']!r}, the reference {ref.ast!r}")
            if abs(run["energy"] - ref.energy) > AST_TOLERANCE:
                found.append(f"{where}: energy {run['energy']!r}, the reference {ref.energy!r}")
    return found


# ---------------------------------------------------------------------------------------------
# The reference against closed forms


@BOUND
@pytest.mark.parametrize("period", [0.1, 0.037])
def test_the_reference_of_a_sampled_linear_loop_is_the_matrix_exponential(period):
    """Below the saturation the sampled loop of plant and lead law is the discrete system
    ``[x; xc]_{k+1} = [Φ + Γ D C, Γ Cl; Γl C, Φl] [x; xc]_k`` at every sample."""
    plant, law = LAG, LEAD
    phi, gamma = zoh(plant.a, plant.b[:, None], period)
    phi_l, gamma_l = zoh(law.a, law.b, period)
    n = plant.order
    step = np.zeros((n + law.order, n + law.order))
    step[:n, :n] = phi + gamma @ law.d[None, :] @ plant.c
    step[:n, n:] = gamma @ law.c[None, :]
    step[n:, :n] = gamma_l @ plant.c
    step[n:, n:] = phi_l
    x0 = [0.2, -0.1, 0.0]
    # RK4's own error on the lag's pole −4 is (4·dt)^5/120 a step: below 1e-11 at dt/4
    run = simulate(plant, law, x0, Sampled(period), DT / 4, 8.0)
    z = np.concatenate([x0, np.zeros(law.order)])
    worst = 0.0
    for at in run.at_samples:
        worst = max(worst, float(np.max(np.abs(at - z[:n]))))
        command = law.c @ z[n:] + law.d @ (plant.c @ z[:n])
        assert abs(command) < 1.0, "the closed form needs the command unsaturated"
        z = step @ z
    assert worst < 1e-9, worst


def test_the_reference_quantises_mid_tread_and_symmetric():
    values = np.array([-3.0, -0.3, -0.125, 0.0, 0.1, 0.125, 0.3, 3.0])
    assert quantise(values, 3, 1.0).tolist() == [-1.0, -0.25, -0.25, 0.0, 0.0, 0.25, 0.25, 1.0]


# ---------------------------------------------------------------------------------------------
# The engine against the reference


CASES = [
    ("pd", DOUBLE_INTEGRATOR, {"gains": PD}, Sampled(0.1), "sample_period = 0.1"),
    ("off-grid", DOUBLE_INTEGRATOR, {"gains": PD, "lead": LEAD}, Sampled(0.037),
     "sample_period = 0.037"),
    ("late", DOUBLE_INTEGRATOR, {"gains": PD, "lead": LEAD}, Sampled(0.1, phase=0.02, delay=0.065),
     "sample_period = 0.1\nsample_phase = 0.02\ncomputation_delay = 0.065"),
    ("whole-period-late", DOUBLE_INTEGRATOR, {"gains": PD}, Sampled(0.05, delay=0.05),
     "sample_period = 0.05\ncomputation_delay = 0.05"),
    ("converters", DOUBLE_INTEGRATOR, {"gains": PD, "lead": LEAD},
     Sampled(0.02, adc_bits=14, adc_range=8.0, dac_bits=8),
     "sample_period = 0.02\nadc_bits = 14\nadc_range = 8.0\ndac_bits = 8"),
    ("lag-plant", LAG, {"gains": Law.pd(1.0, 1.25), "lead": LEAD}, Sampled(0.05, delay=0.01),
     "sample_period = 0.05\ncomputation_delay = 0.01"),
]


@BOUND
@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_a_sampled_study_runs_as_the_reference(case, tmp_path):
    name, plant, laws, sampled, condition = case
    path = _file(tmp_path, name, laws=laws, condition=condition,
                 plant=None if plant is DOUBLE_INTEGRATOR else plant,
                 points=[p + [0.0] * (plant.order - 2) for p in POINTS])
    study = nc.run(path)
    found = []
    for law_name, law in laws.items():
        found += _differences(study.point(law_name), plant, law, sampled,
                              [p + [0.0] * (plant.order - 2) for p in POINTS], 40.0, law_name)
    assert not found, "\n".join(found)
    assert any(run["outcome"] == "settled" for run in study.runs())
    if sampled.adc_bits is not None:
        # the converters change the runs: the reference without them differs
        plain = dataclasses.replace(sampled, adc_bits=None, dac_bits=None)
        law_name, law = next(iter(laws.items()))
        x0 = POINTS[0] + [0.0] * (plant.order - 2)
        assert abs(simulate(plant, law, x0, plain, DT, 40.0).ast
                   - study.point(law_name)["runs"][0]["ast"]) > 1e-4


@BOUND
def test_a_sweep_of_the_sample_period_runs_each_point_as_the_reference(tmp_path):
    periods = [0.02, 0.1, 0.3, 0.8]
    path = _file(tmp_path, "sweep", laws={"gains": PD}, condition="computation_delay = 0.01",
                 sweep="sample_period = [" + ", ".join(map(str, periods)) + "]")
    study = nc.run(path)
    found = []
    for period in periods:
        found += _differences(study.point("gains", period), DOUBLE_INTEGRATOR, PD,
                              Sampled(period, delay=0.01), POINTS, 40.0, f"Ts = {period}")
    assert not found, "\n".join(found)
    # a slow enough loop no longer settles from every point
    assert study.nast("gains", 0.02) is not None
    assert study.nast("gains", 0.8) is None or study.nast("gains", 0.8) > study.nast("gains", 0.02)


# ---------------------------------------------------------------------------------------------
# Jitter, and the refusals


def _asts(study) -> list:
    return [run["ast"] for run in study.runs()]


@BOUND
def test_jitter_is_seeded(tmp_path):
    def run(jitter: str):
        path = _file(tmp_path, "jitter", laws={"gains": PD},
                     condition=f"sample_period = 0.1\n{jitter}")
        return _asts(nc.run(path))

    plain = run("")
    same = run("jitter = { sigma = 0.01, seed = 5 }")
    assert same == run("jitter = { sigma = 0.01, seed = 5 }")
    assert same != run("jitter = { sigma = 0.01, seed = 6 }")
    assert same != plain
    assert run("jitter = { sigma = 0.0, seed = 5 }") == plain
    # small jitter moves the ASTs a little, not a lot
    assert max(abs(a - b) for a, b in zip(same, plain)) < 0.5


REFUSED = [
    ("sample_period = 0.001", "sample_period", "dt"),
    ("sample_period = 0.1\ncomputation_delay = 0.2", "computation_delay", "[0, sample_period]"),
    ("sample_period = 0.1\nsample_phase = 0.1", "sample_phase", "[0, sample_period)"),
    ("computation_delay = 0.01", "computation_delay", "set sample_period"),
    ("adc_bits = 8", "adc_bits", "adc_range"),
    ("adc_bits = 8.5\nadc_range = 1.0", "adc_bits", "whole number"),
    ("dac_bits = 0", "dac_bits", ""),
    ("sample_period = 0.1\njitter = { sigma = -1.0 }", "jitter", ""),
]


@pytest.mark.parametrize("condition,key,reason", REFUSED, ids=[r[1] for r in REFUSED])
def test_bad_implementation_keys_are_refused_naming_the_key(condition, key, reason, tmp_path,
                                                            cli):
    path = _file(tmp_path, "bad", laws={"gains": PD}, condition=condition)
    code, _, err = cli("run", path)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert key in lines[0] and reason in lines[0], lines[0]


# ---------------------------------------------------------------------------------------------
# Discrete-time laws: a difference equation at the law's own period


LEAD_Z = Law.of([[0.6]], [[0.0, 0.4]], [[-1.1]], [[-1.0, -0.2]])
"""A discrete-time lead, ``xc_{k+1} = 0.6 xc_k + 0.4 q2_k``, ``u_k = −1.1 xc_k − q1_k − 0.2 q2_k``."""


@BOUND
def test_a_discrete_time_law_runs_as_its_difference_equation(tmp_path):
    path = _file(tmp_path, "discrete", laws={"lead-z": LEAD_Z}, condition="", dt=0.05)
    study = nc.run(path)
    found = _differences(study.point("lead-z"), DOUBLE_INTEGRATOR, LEAD_Z, Sampled(0.05),
                         POINTS, 40.0, "lead-z", discrete=True)
    assert not found, "\n".join(found)
    assert study.nast("lead-z") is not None
    # with the condition's period the same, and computed late, as the reference
    path = _file(tmp_path, "late", laws={"lead-z": LEAD_Z}, dt=0.05,
                 condition="sample_period = 0.05\ncomputation_delay = 0.02")
    found = _differences(nc.run(path).point("lead-z"), DOUBLE_INTEGRATOR, LEAD_Z,
                         Sampled(0.05, delay=0.02), POINTS, 40.0, "late", discrete=True)
    assert not found, "\n".join(found)


@BOUND
@pytest.mark.parametrize("period", [0.05, 0.13])
def test_a_continuous_law_sampled_is_its_zoh_discretisation(period, tmp_path):
    """python-control's ``c2d(…, 'zoh')`` of the lead, run as a discrete-time law, gives the
    runs of the continuous lead sampled at the same period: the engine's exact hold of the
    law's states is the zero-order-hold discretisation."""
    control = pytest.importorskip("control")
    continuous = control.ss(LEAD.a, LEAD.b, LEAD.c[None, :], LEAD.d[None, :])
    discrete = control.c2d(continuous, period, method="zoh")
    law = Law.of(discrete.A, discrete.B, discrete.C, discrete.D)
    sampled = nc.run(_file(tmp_path, "sampled", laws={"lead": LEAD},
                           condition=f"sample_period = {period!r}"))
    by_c2d = nc.run(_file(tmp_path, "c2d", laws={"lead": law}, condition="", dt=period))
    a, b = _asts(sampled), _asts(by_c2d)
    assert len(a) == len(b) and all(x is not None for x in a)
    assert max(abs(x - y) for x, y in zip(a, b)) < AST_TOLERANCE
    # and the python-control system itself, through the Python API, is the same law
    from_system = nc.state_space(discrete, measure="full-state", name="lead")
    assert from_system.params["dt"] == period
    runs = nc.nominal([from_system], initial=POINTS, horizon=40.0, dt=DT).runs()
    assert max(abs(r["ast"] - y) for r, y in zip(runs, b)) < AST_TOLERANCE


DISCRETE_REFUSED = [
    ("sample_period = 0.1", 0.05, "sample_period", "the period of the discrete-time law"),
    ("", 0.001, "controller 'lead-z': dt", "resolve"),
    ("", -1.0, "dt", "(0, inf)"),
]


@pytest.mark.parametrize("condition,dt,key,reason", DISCRETE_REFUSED,
                         ids=["mismatch", "below-the-step", "negative"])
def test_a_discrete_law_at_a_period_the_run_cannot_take_is_refused(condition, dt, key, reason,
                                                                   tmp_path, cli):
    path = _file(tmp_path, "bad", laws={"lead-z": LEAD_Z}, condition=condition, dt=dt)
    code, _, err = cli("run", path)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert key in lines[0] and reason in lines[0], lines[0]
