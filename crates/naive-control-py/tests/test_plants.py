"""Linear plants of one's own against an independent reference (``plant_reference.py``, numpy
RK4 written from ``docs/conventions.md``), per initial condition.

The reference is checked first against closed forms it does not share code with: the matrix
exponential of an unsaturated loop, scipy's adaptive integration of a saturated one, the settling
time of an exponential decay, a damped oscillation's last inward crossing and the time an
unstable mode passes the divergence bound. Then the engine runs study files (``nc.run``,
``nc.montecarlo``) of the issue's form: a ``[plant]`` with ``state_space = { a, b, c }``,
initial points of the plant's dimension, built-in and matrix laws, a sweep and a Monte Carlo
over a plant entry; and the paper's plant in a file without a ``[plant]`` (the double
integrator, a sweep and a Monte Carlo over its mass, the pole test's unstable plants), which
the reference must match too.

Agreement per initial condition: the same outcome, the AST and the energy within
``AST_TOLERANCE``, the divergence time within it, and per controller the same NAST and counts.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Callable

import naive_control as nc
import numpy as np
import pytest
from scipy import integrate, linalg, optimize

from plant_reference import LATE_FRACTION, SETTLE_RADIUS, Law, Plant, Runs, circle
from plant_reference import runs_of, simulate

BOUND = pytest.mark.timeout(120, method="thread")
"""Each test here takes a few seconds; a hang fails it instead of stalling the run."""

AST_TOLERANCE = 1e-9
"""Seconds. The engine and the reference take the same RK4 steps on the same grid from the same
numbers; only the order in which each rate's terms are summed differs, so their states differ
by a few units in the last place (1e-15 relative), and a crossing time by that divided by the
norm's rate at the settling circle (1e-3 per second or more here): below 1e-11 s, even after an
unstable plant's growth over a few seconds. A different model (a sign, a missed mass, the
saturation elsewhere, a step shifted) moves an AST by 1e-4 s or more. The energies (at most a
few tens) and the divergence times (grid times) are held to the same bound."""

DT = 0.01
"""A coarse step keeps the suite fast; every plant and law here is resolved by it (their
fastest modes are at most 20 rad/s, |λ|·dt ≤ 0.2, conventions §1.9)."""


def pd_gains(**overrides: float) -> tuple[float, float]:
    """The built-in PD's gains as the package reports them (its nominal ones unless
    ``overrides`` set them)."""
    params = nc.controller("pd", **overrides).params
    return params["k1"], params["k2"]


# ---------------------------------------------------------------------------------------------
# The plants (each of its own, none the engine's) and their laws


DOUBLE_INTEGRATOR = Plant.of([[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 1]])
"""The paper's plant as matrices: what a study file without a ``[plant]`` runs."""

LAGGED = Plant.of([[0, 1, 0], [0, 0, 1], [0, 0, -10]], [[0], [0], [10]], [[1, 0, 0], [0, 1, 0]])
"""The double integrator behind a first-order actuator lag of pole −10, measured in position and
velocity; order 3."""

UNSTABLE = Plant.of([[0, 1], [2, 0]], [[0], [1]], [[1, 0], [0, 1]])
"""``q'' = 2 q + f``: open-loop poles ±√2; with |f| ≤ 1 only a bounded region can be brought
back."""

TWO_MASS = Plant.of(
    [[0, 1, 0, 0], [-4, -0.1, 4, 0.1], [0, 0, 0, 1], [8, 0.2, -8, -0.2]],
    [[0], [1], [0], [0]],
    [[1, 0, 0, 0], [0, 1, 0, 0]],
)
"""Masses 1 and 0.5 joined by a spring of stiffness 4 and a damper of 0.1, the force on the
first, position and velocity measured on the first (a flexible mode near 3.5 rad/s); order 4,
settling judged on every state."""

CHAIN = Plant.of(
    [[0, 1, 0, 0, 0, 0], [-2, -0.2, 2, 0.2, 0, 0], [0, 0, 0, 1, 0, 0],
     [2, 0.2, -4, -0.4, 2, 0.2], [0, 0, 0, 0, 0, 1], [0, 0, 2, 0.2, -2, -0.2]],
    [[0], [1], [0], [0], [0], [0]],
    [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 0, 0, 1, 0]],
    settle=[0, 1],
)
"""Three unit masses in a chain (springs 2, dampers 0.2), driven at the first; three outputs,
the first mass's position and velocity and the last one's position; order 6, settling judged
on the first mass only (``settle = [0, 1]``)."""

LAGGED_POSITION = Plant.of([[0, 1, 0], [0, 0, 1], [0, 0, -10]], [[0], [0], [10]], [[1, 0, 0]])
"""The lagged plant measured in position only: one output."""

FILTERED_PD = Law.of([[-5.0]], [[0.0, 5.0]], [[-1.2]], [[-1.0, 0.0]])
"""``xc' = −5 xc + 5 y[1]``, ``u = −y[0] − 1.2 xc``: a PD whose velocity passes a lag."""

STIFF_FILTERED_PD = Law.of([[-5.0]], [[0.0, 5.0]], [[-3.0]], [[-5.0, 0.0]])
"""A filtered PD with gains (5, 3): strong enough to hold the unstable plant."""

CHAIN_LAW = Law.of([[-5.0, 0.0], [0.0, -5.0]], [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0]],
                   [[-1.0, -1.25]], [[0.0, 0.0, -0.1]])
"""PD's gains on the chain's first two outputs, each passed through a lag of pole −5 (order 2),
and a small direct gain on the third."""

LEAD = Law.of([[-4.0]], [[1.0]], [[7.0]], [[-2.0]])
"""``u = −2 y + 7 xc``, ``xc' = −4 xc + y``: ``u/y = −(2 s + 1)/(s + 4)``, a lead from
position alone."""


# ---------------------------------------------------------------------------------------------
# The reference against closed forms


def _rk4_factor(h: float) -> float:
    """RK4's one-step factor on ``x' = λ x``, ``h = λ·dt``: the Taylor series of ``e^h`` to
    its fourth power."""
    return 1 + h + h**2 / 2 + h**3 / 6 + h**4 / 24


UNSATURATED = [
    # (plant, law, an initial state small enough that |u| < 1 throughout, asserted)
    (LAGGED, Law.pd(1.0, 1.25), [0.5, -0.2, 0.1]),
    (TWO_MASS, FILTERED_PD, [0.4, 0.0, 0.5, 0.0]),
    (CHAIN, CHAIN_LAW, [0.3, 0.0, -0.2, 0.0, 0.1, 0.0]),
    (UNSTABLE, STIFF_FILTERED_PD, [0.1, 0.0]),
    (LAGGED_POSITION, LEAD, [0.2, 0.0, 0.0]),
]


def _unsaturated_loop(plant: Plant, law: Law) -> np.ndarray:
    """The closed loop's matrix in ``(x, xc)`` while ``|u| ≤ 1``, written out by blocks from
    ``x' = A x + (B/m)(Cl xc + Dl C x)``, ``xc' = Al xc + Bl C x``."""
    b = plant.b[:, None] / plant.mass
    return np.block([[plant.a + b @ law.d[None, :] @ plant.c, b @ law.c[None, :]],
                     [law.b @ plant.c, law.a]])


def _expm_error(plant: Plant, law: Law, x0: list[float], dt: float) -> float:
    """The largest difference over the joint state, at one grid point in ten, between the
    reference's run and the matrix exponential of the unsaturated closed loop."""
    runs = runs_of(plant, law, [x0], dt, 10.0, record=True)
    assert np.max(np.abs(runs.f)) < 1.0, "the loop saturates: choose a smaller start"
    # e^{M·10 dt} applied again and again: exact to rounding over these hundred-odd products
    ten_steps = linalg.expm(_unsaturated_loop(plant, law) * 10 * dt)
    exact = np.concatenate([x0, np.zeros(law.order)])
    worst = 0.0
    for index in range(0, len(runs.t), 10):
        worst = max(worst, float(np.max(np.abs(runs.z[index, 0] - exact))))
        exact = ten_steps @ exact
    return worst


@BOUND
@pytest.mark.parametrize("plant, law, x0", UNSATURATED,
                         ids=["lagged-pd", "two-mass", "chain", "unstable", "lead"])
def test_the_reference_of_an_unsaturated_loop_is_the_matrix_exponential(plant, law, x0):
    # RK4's error per step is (|λ| dt)^5 / 120 of a mode's amplitude: below 1e-7 of these
    # states of a few tenths for the lag's pole −10 at dt = 0.01, far less for the slower modes;
    # a wrong sign, gain or coupling differs by 1e-3 or more
    coarse = _expm_error(plant, law, x0, DT)
    assert coarse < 1e-6
    # ... and the error is RK4's: halving the step divides it by 2^4 = 16
    fine = _expm_error(plant, law, x0, DT / 2)
    assert 13.0 < coarse / fine < 19.0, (coarse, fine)


@BOUND
def test_the_reference_of_a_saturated_loop_is_scipys_adaptive_integration():
    # The lagged plant with PD from far out: the command saturates for seconds, and where it
    # enters or leaves the saturation the rate has a corner, which RK4 at dt = 1e-3 steps
    # across with a local error of order dt³ (about 1e-7 in the states after it, measured),
    # while DOP853 at 1e-12 resolves the corner by its own step control. A saturation at
    # another level or on the wrong side of the lag differs by 1e-3 or more.
    plant, law, x0, horizon, dt = LAGGED, Law.pd(1.0, 1.25), [5.0, 0.0, 0.0], 20.0, 1e-3
    runs = runs_of(plant, law, [x0], dt, horizon, record=True)
    assert np.mean(np.abs(runs.f[:, 0]) == 1.0) > 0.05

    def rate(_, x):
        # PD is static: the loop's state is the plant's
        return plant.a @ x + plant.b * np.clip(law.d @ (plant.c @ x), -1.0, 1.0)

    exact = integrate.solve_ivp(rate, (0.0, horizon), x0, method="DOP853", rtol=1e-12,
                                atol=1e-12, t_eval=runs.t[::100], dense_output=True)
    assert exact.success
    assert np.max(np.abs(exact.y.T - runs.z[::100, 0])) < 1e-6

    # the settling time from the accurate solution: the last inward crossing of its norm
    def outside(t):
        return np.linalg.norm(exact.sol(t)) - SETTLE_RADIUS

    fine = np.linspace(0.0, horizon, 20001)
    sign = np.array([outside(t) for t in fine]) > 0
    last = np.flatnonzero(sign)[-1]
    crossing = optimize.brentq(outside, fine[last], fine[last + 1], xtol=1e-14)
    # linear interpolation of the norm between grid points errs by about dt²/8 times its
    # curvature over its slope there
    assert runs.outcome[0] == "settled"
    assert abs(runs.ast[0] - crossing) < 1e-5, (runs.ast[0], crossing)


@BOUND
@pytest.mark.parametrize("dt", [0.01, 0.005])
def test_the_reference_settles_an_exponential_decay_at_its_formula(dt):
    # x' = −x + f with u = −0.5 x: x' = −1.5 x while |u| ≤ 1, which holds from x0 = 1.3
    lam, gain, x0 = 1.5, 0.5, 1.3
    plant = Plant.of([[-1.0]], [[1.0]], [[1.0]])
    runs = runs_of(plant, Law.static([-gain]), [[x0]], dt, 10.0)
    assert runs.outcome[0] == "settled"
    # the continuous crossing, and the energy ∫ (gain x)² dt up to it
    crossing = math.log(x0 / SETTLE_RADIUS) / lam
    energy = gain**2 * x0**2 * (1 - math.exp(-2 * lam * crossing)) / (2 * lam)
    # Interpolating the convex norm between grid points puts the crossing late by at most
    # dt² λ / 8 (reached where it falls mid-step, as here at dt = 0.01); RK4's factor exceeds
    # e^{−λ dt} by (λ dt)⁵ / 120 relative per step, which delays it by that many times the
    # steps over λ more. The energy moves by the input's square there, (gain · radius)², times
    # the delay.
    rk4 = 2 * (crossing / dt) * (lam * dt) ** 5 / 120 / lam
    late = dt**2 * lam / 8 + rk4
    assert 0.0 < runs.ast[0] - crossing < late
    assert abs(runs.energy[0] - energy) < late * (gain * SETTLE_RADIUS) ** 2 + 1e-12
    # the discrete closed form: x_n = x0 Rⁿ with RK4's factor R, interpolated between the last
    # point outside and the first inside
    factor = _rk4_factor(-lam * dt)
    n = math.floor(math.log(SETTLE_RADIUS / x0) / math.log(factor))
    before, after = x0 * factor**n, x0 * factor ** (n + 1)
    assert before > SETTLE_RADIUS >= after
    discrete = n * dt + dt * (before - SETTLE_RADIUS) / (before - after)
    assert abs(runs.ast[0] - discrete) < 1e-12


@BOUND
def test_the_reference_judges_the_euclidean_norm_of_the_settled_states():
    # x' = −x in three states from (1.2, 0.4, 0.3): the norm 1.3 decays as e^{−t}; settling on
    # the first state alone (1.2 e^{−t}) ends sooner
    decay = Plant.of(-np.eye(3), [[0], [0], [0]], np.eye(3))
    x0 = [[1.2, 0.4, 0.3]]
    whole = runs_of(decay, Law.static([0.0, 0.0, 0.0]), x0, DT, 10.0)
    first = runs_of(dataclasses.replace(decay, settle=(0,)), Law.static([0.0, 0.0, 0.0]), x0,
                    DT, 10.0)
    for runs, start in [(whole, 1.3), (first, 1.2)]:
        # the interpolation's dt²/8 at most, and RK4's 1e-10 (as for the decay above)
        assert abs(runs.ast[0] - math.log(start / SETTLE_RADIUS)) < DT**2 / 8 + 1e-9


@BOUND
def test_the_reference_takes_the_last_inward_crossing():
    # a damped oscillation judged on its position alone goes in and out of the circle many
    # times: q(t) = e^{−σ t} (cos ω t + σ/ω sin ω t) from (1, 0)
    sigma, omega = 0.2, 2.0
    plant = Plant.of([[0, 1], [-(sigma**2 + omega**2), -2 * sigma]], [[0], [0]], np.eye(2),
                     settle=[0])
    runs = runs_of(plant, Law.static([0.0, 0.0]), [[1.0, 0.0]], DT, 40.0)

    def outside(t):
        return math.exp(-sigma * t) * abs(math.cos(omega * t)
                                          + sigma / omega * math.sin(omega * t)) - SETTLE_RADIUS

    fine = np.linspace(0.0, 40.0, 400001)
    sign = np.array([outside(t) > 0 for t in fine])
    inward = np.flatnonzero(sign[:-1] & ~sign[1:])
    assert len(inward) > 10, "the oscillation enters the circle many times"
    first = optimize.brentq(outside, fine[inward[0]], fine[inward[0] + 1], xtol=1e-14)
    last = optimize.brentq(outside, fine[inward[-1]], fine[inward[-1] + 1], xtol=1e-14)
    assert last - first > 10.0
    assert runs.outcome[0] == "settled"
    assert abs(runs.ast[0] - last) < 1e-4, (runs.ast[0], last)


@BOUND
def test_the_reference_counts_a_late_entry_as_not_settled():
    # x' = −x from 1: the crossing at ln(100) = 4.605 s is inside 90 % of a 6 s horizon
    # (5.4 s) and past 90 % of a 5 s one (4.5 s)
    decay = Plant.of([[-1.0]], [[0.0]], [[1.0]])
    crossing = math.log(1.0 / SETTLE_RADIUS)
    for horizon, settles in [(6.0, True), (5.0, False)]:
        assert (crossing <= LATE_FRACTION * horizon) == settles
        runs = runs_of(decay, Law.static([0.0]), [[1.0]], DT, horizon)
        assert runs.outcome[0] == ("settled" if settles else "not_settled")
        assert np.isnan(runs.ast[0]) != settles
    # a start inside settles at 0 with no energy
    inside = runs_of(decay, Law.static([0.0]), [[0.005]], DT, 5.0)
    assert inside.ast[0] == 0.0 and inside.energy[0] == 0.0


@BOUND
def test_the_reference_diverges_on_the_whole_plant_state():
    # x1' = −x1, x2' = x2 from (1, 1e-3), settling judged on x1 alone: x2 = 1e-3 Rⁿ passes the
    # bound 1e6 at the first n with Rⁿ > 1e9, and the run diverges whatever settle names
    plant = Plant.of([[-1.0, 0.0], [0.0, 1.0]], [[0.0], [0.0]], np.eye(2), settle=[0])
    runs = runs_of(plant, Law.static([0.0, 0.0]), [[1.0, 1e-3]], DT, 40.0)
    factor = _rk4_factor(DT)
    n = math.floor(math.log(1e9) / math.log(factor)) + 1
    assert 1e-3 * factor ** (n - 1) < 1e6 < 1e-3 * factor**n
    assert runs.outcome[0] == "diverged"
    assert abs(runs.diverged_at[0] - n * DT) < 1e-9
    assert np.isnan(runs.ast[0])


@BOUND
def test_the_reference_lays_the_circle_in_the_first_two_states_negating_the_second_half():
    points = circle(5.0, 8, order=3)
    assert points.shape == (8, 3) and np.all(points[:, 2] == 0.0)
    np.testing.assert_array_equal(points[4:], -points[:4] + 0.0)
    angles = np.arctan2(points[:, 1], points[:, 0]) % (2 * math.pi)
    np.testing.assert_allclose(angles, np.arange(8) * math.pi / 4, atol=1e-14)
    np.testing.assert_allclose(np.hypot(points[:, 0], points[:, 1]), 5.0, rtol=1e-15)


# ---------------------------------------------------------------------------------------------
# Study files for the engine


def _number(value: float) -> str:
    return repr(float(value))


def _matrix(matrix) -> str:
    rows = np.atleast_2d(np.asarray(matrix, dtype=float))
    return "[" + ", ".join("[" + ", ".join(_number(v) for v in row) + "]" for row in rows) + "]"


@dataclasses.dataclass(frozen=True)
class Controller:
    """A study file's ``[[controller]]`` (its text and the name results give it) and the
    reference's law for it on a given plant."""

    toml: str
    name: str
    law: Callable[[Plant], Law]


def builtin_pd(**gains: float) -> Controller:
    """``id = "pd"`` (with ``set = { ... }`` when ``gains`` are given): the reference's PD at
    the gains the package reports, reading the plant's first two outputs."""
    text = 'id = "pd"\n'
    if gains:
        text += "set = { " + ", ".join(f"{k} = {_number(v)}" for k, v in gains.items()) + " }\n"
    k1, k2 = pd_gains(**gains)
    return Controller(text, "pd", lambda plant: Law.pd(k1, k2, outputs=plant.outputs))


def matrix_law(name: str, law: Law, measure: str | None = None) -> Controller:
    """``name = NAME``, ``state_space = { a, b, c, d }`` (with ``measure`` when given: the
    paper's plant needs it, a ``[plant]`` does not), the same matrices in the reference."""
    text = f'name = "{name}"\n'
    if measure is not None:
        text += f'measure = "{measure}"\n'
    text += (f"state_space = {{ a = {_matrix(law.a)}, b = {_matrix(law.b)}, "
             f"c = {_matrix(law.c)}, d = {_matrix(law.d)} }}\n")
    return Controller(text, name, lambda plant: law)


def study_file(path, *, controllers: list[Controller], horizon: float, plant: Plant | None = None,
               plant_name: str = "mine", points=None, initial: str | None = None,
               extra: str = "") -> str:
    """A study file at ``path``: the run settings, the plant (none: the paper's), the initial
    points (or the ``initial`` line of ``[initial_conditions]``), the controllers and
    ``extra`` tables; returns its path."""
    text = f"[simulation]\ndt = {_number(DT)}\nhorizon = {_number(horizon)}\n\n"
    if plant is not None:
        text += (f'[plant]\nname = "{plant_name}"\n'
                 f"state_space = {{ a = {_matrix(plant.a)}, b = {_matrix(plant.b[:, None])}, "
                 f"c = {_matrix(plant.c)} }}\n")
        if plant.settle is not None:
            text += "settle = [" + ", ".join(str(i) for i in plant.settle) + "]\n"
        text += "\n"
    text += "[initial_conditions]\n"
    text += (initial if initial is not None else f"points = {_matrix(points)}") + "\n\n"
    for c in controllers:
        text += "[[controller]]\n" + c.toml + "\n"
    text += extra
    path.write_text(text)
    return str(path)


# ---------------------------------------------------------------------------------------------
# Comparison per initial condition


def _close(ours: float | None, theirs: float) -> bool:
    return ours is not None and abs(ours - theirs) <= AST_TOLERANCE


def differences(point: dict[str, Any], reference: Runs, rows, points, label: str) -> list[str]:
    """How the engine's ``point`` (a study point's JSON) differs from the reference's runs
    ``rows`` from ``points``: one line per difference."""
    rows = list(rows)
    points = np.atleast_2d(np.asarray(points, dtype=float))
    found = []
    runs = point["runs"]
    if len(runs) != len(rows):
        return [f"{label}: {len(runs)} runs, the reference {len(rows)}"]
    for i, (run, r) in enumerate(zip(runs, rows)):
        where = f"{label}, initial condition {i} {points[i].tolist()}"
        ast, energy, diverged_at = (float(x[r]) for x in
                                    (reference.ast, reference.energy, reference.diverged_at))
        if "q10" in run and (run["q10"], run["q20"]) != tuple(points[i][:2]):
            found.append(f"{where}: starts at ({run['q10']}, {run['q20']})")
            continue
        outcome = str(reference.outcome[r])
        if run["outcome"] != outcome:
            found.append(f"{where}: {run['outcome']} (AST {run['ast']}), the reference "
                         f"{outcome} (AST {ast}, diverged at {diverged_at})")
            continue
        if outcome == "settled":
            if not _close(run["ast"], ast):
                found.append(f"{where}: AST {run['ast']!r}, the reference {ast!r}")
            if not _close(run["energy"], energy):
                found.append(f"{where}: energy {run['energy']!r}, the reference {energy!r}")
        elif run["ast"] is not None or run["energy"] is not None:
            found.append(f"{where}: {outcome} with AST {run['ast']} and energy {run['energy']}")
        if outcome == "diverged" and not _close(run.get("diverged_at"), diverged_at):
            found.append(f"{where}: diverged at {run.get('diverged_at')}, the reference at "
                         f"{diverged_at}")
    nast = reference.nast(rows)
    if (point["nast"] is None) != (nast is None) or (nast is not None
                                                     and not _close(point["nast"], nast)):
        found.append(f"{label}: NAST {point['nast']!r}, the reference {nast!r}")
    settled = int(np.sum(reference.settled[rows]))
    diverged = int(np.sum(reference.outcome[rows] == "diverged"))
    if (point["settled"], point["diverged"]) != (settled, diverged):
        found.append(f"{label}: {point['settled']} settled and {point['diverged']} diverged, "
                     f"the reference {settled} and {diverged}")
    return found


def check_study(study: nc.Study, controllers: list[Controller], plant: Plant, points,
                horizon: float) -> None:
    """Every controller's only point in ``study`` against the reference per initial
    condition."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    assert study.controllers == [c.name for c in controllers]
    found = []
    for c in controllers:
        reference = runs_of(plant, c.law(plant), points, DT, horizon)
        found += differences(study.point(c.name), reference, range(len(points)), points, c.name)
    assert not found, "\n".join(found)


def _outcomes(study: nc.Study) -> set[str]:
    return {run["outcome"] for run in study.runs()}


# ---------------------------------------------------------------------------------------------
# The paper's plant, written without a [plant]: the harness against what runs today


DOUBLE_INTEGRATOR_POINTS = [[5.0, 0.0], [0.0, 2.0], [-1.0, 0.5], [0.004, -0.003], [3.0, -4.0]]


@BOUND
def test_the_double_integrator_of_a_file_without_a_plant_is_the_references(tmp_path):
    # a 12 s horizon: the far starts settle after 90 % of it (10.8 s), the near ones before
    controllers = [builtin_pd(), matrix_law("filtered-pd", FILTERED_PD, measure="full-state")]
    path = study_file(tmp_path / "double.toml", controllers=controllers, horizon=12.0,
                      points=DOUBLE_INTEGRATOR_POINTS)
    study = nc.run(path)
    assert _outcomes(study) == {"settled", "not_settled"}
    check_study(study, controllers, DOUBLE_INTEGRATOR, DOUBLE_INTEGRATOR_POINTS, 12.0)


@BOUND
def test_a_mass_sweep_of_a_file_without_a_plant_is_the_references(tmp_path):
    masses = [0.5, 1.0, 3.0]
    controllers = [builtin_pd(k1=2.0), matrix_law("filtered-pd", FILTERED_PD,
                                                  measure="full-state")]
    extra = "[sweep]\nmass = [" + ", ".join(_number(m) for m in masses) + "]\n"
    points = DOUBLE_INTEGRATOR_POINTS
    path = study_file(tmp_path / "mass.toml", controllers=controllers, horizon=30.0,
                      points=points, extra=extra)
    study = nc.run(path)
    found = []
    for c in controllers:
        loops = [(DOUBLE_INTEGRATOR.with_mass(m), c.law(DOUBLE_INTEGRATOR))
                 for m in masses for _ in points]
        reference = simulate(loops, np.tile(points, (len(masses), 1)), DT, 30.0)
        study_points = [p for p in study.data["controllers"] if p["id"] == c.name][0]["points"]
        assert [p["value"] for p in study_points] == masses
        for k, (mass, point) in enumerate(zip(masses, study_points)):
            rows = range(k * len(points), (k + 1) * len(points))
            found += differences(point, reference, rows, points, f"{c.name} at mass {mass}")
    assert not found, "\n".join(found)


POLE_REAL = [-1.0, -0.5, 0.5]
"""The paper's ``pole-real`` values: both poles at ``−a`` (conventions §3.3), unstable for the
first two, so that runs from far out diverge."""


@BOUND
def test_the_papers_pole_test_of_a_file_without_a_plant_is_the_references(tmp_path):
    # q2' = f − 2a q2 − a² q1 (conventions §1.1, §3.3): the divergence of the engine's own
    # unstable plant against the reference's, today
    controllers = [builtin_pd(k2=3.0), matrix_law("stiff-filtered-pd", STIFF_FILTERED_PD,
                                                  measure="full-state")]
    extra = "[sweep]\npole_real = [" + ", ".join(_number(a) for a in POLE_REAL) + "]\n"
    points = DOUBLE_INTEGRATOR_POINTS
    path = study_file(tmp_path / "poles.toml", controllers=controllers, horizon=30.0,
                      points=points, extra=extra)
    study = nc.run(path)
    assert _outcomes(study) == {"settled", "diverged"}
    found = []
    for c in controllers:
        loops = [(Plant.of([[0, 1], [-a * a, -2 * a]], [[0], [1]], np.eye(2)),
                  c.law(DOUBLE_INTEGRATOR)) for a in POLE_REAL for _ in points]
        reference = simulate(loops, np.tile(points, (len(POLE_REAL), 1)), DT, 30.0)
        (record,) = [r for r in study.data["controllers"] if r["id"] == c.name]
        assert [p["value"] for p in record["points"]] == POLE_REAL
        for k, (a, point) in enumerate(zip(POLE_REAL, record["points"])):
            rows = range(k * len(points), (k + 1) * len(points))
            found += differences(point, reference, rows, points, f"{c.name} at pole_real {a}")
    assert not found, "\n".join(found)


def check_monte_carlo(result: nc.MonteCarlo, key: str, controllers: list[Controller],
                      loop_at, points, horizon: float) -> None:
    """Each sample's outcome per controller against the reference at the value of ``key`` the
    engine reports it drew: settled or not, the NAST, and the initial condition reported as
    failing among those that do not settle in the reference. ``loop_at(value, controller)``
    is the reference's plant and law at that value."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    samples = result["samples"]
    values = [record["values"][key] for record in samples]
    found = []
    for c in controllers:
        loops = [loop_at(v, c) for v in values for _ in points]
        reference = simulate(loops, np.tile(points, (len(values), 1)), DT, horizon)
        for k, (value, record) in enumerate(zip(values, samples)):
            rows = np.arange(k * len(points), (k + 1) * len(points))
            label = f"{c.name}, sample {record['sample']} at {key} = {value!r}"
            (outcome,) = [o for o in record["controllers"] if o["id"] == c.name]
            nast = reference.nast(rows)
            if outcome["settled"] != (nast is not None):
                found.append(f"{label}: settled {outcome['settled']}, the reference's "
                             f"outcomes {reference.outcome[rows].tolist()}")
            elif nast is not None and not _close(outcome["nast"], nast):
                found.append(f"{label}: NAST {outcome['nast']!r}, the reference {nast!r}")
            elif nast is None:
                failing = [points[i].tolist() for i in range(len(points))
                           if not reference.settled[rows[i]]]
                reported = list(outcome["failure"])
                if not any(reported == p[:len(reported)] for p in failing):
                    found.append(f"{label}: failure {reported}, not among the reference's "
                                 f"failures {failing}")
    assert not found, "\n".join(found)


@BOUND
def test_a_monte_carlo_over_the_mass_of_a_file_without_a_plant_is_the_references(tmp_path):
    # masses up to 4 leave PD too little authority to settle the far starts in 30 s
    controllers = [builtin_pd(), matrix_law("filtered-pd", FILTERED_PD, measure="full-state")]
    extra = "[uncertain]\nmass = { uniform = [0.5, 4.0] }\n"
    points = DOUBLE_INTEGRATOR_POINTS
    path = study_file(tmp_path / "mc.toml", controllers=controllers, horizon=30.0, points=points,
                      extra=extra)
    result = nc.montecarlo(path, samples=8, seed=5)
    assert len(result["samples"]) == 8
    settled = [o["settled"] for s in result["samples"] for o in s["controllers"]]
    assert any(settled) and not all(settled)
    check_monte_carlo(
        result, "mass", controllers,
        lambda mass, c: (DOUBLE_INTEGRATOR.with_mass(mass), c.law(DOUBLE_INTEGRATOR)),
        points, 30.0)


# ---------------------------------------------------------------------------------------------
# Plants of one's own, in the study-file form


@dataclasses.dataclass(frozen=True)
class Case:
    """A plant of one's own, its initial points (of its dimension), horizon and controllers."""

    name: str
    plant: Plant
    points: list
    horizon: float
    controllers: list
    outcomes: frozenset
    """The outcomes the reference gives its runs (asserted, so that each case shows what it
    was chosen for)."""


CASES = [
    # the last two start inside the settling circle, the last within the at-rest bound 1e-4
    # (conventions §1.6): where a swept or sampled lag pole leaves the loop unstable, they leave
    Case("lagged", LAGGED,
         [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [-3.0, 2.0, 0.5], [1.0, -1.0, -2.0],
          [0.003, 0.0, 0.001], [5e-5, 0.0, 0.0]],
         40.0, [builtin_pd(), matrix_law("filtered-pd", FILTERED_PD)],
         frozenset({"settled"})),
    Case("unstable", UNSTABLE,
         [[0.2, 0.0], [0.3, -0.2], [0.6, 0.0], [1.0, 0.5], [-0.4, 0.1], [0.45, -0.5]],
         30.0, [builtin_pd(k1=4.0, k2=3.0), matrix_law("stiff-filtered-pd", STIFF_FILTERED_PD)],
         frozenset({"settled", "diverged"})),
    Case("two-mass", TWO_MASS,
         [[5.0, 0.0, 5.0, 0.0], [0.0, 5.0, 0.0, 5.0], [2.0, 0.0, -1.0, 0.0],
          [-1.0, 1.0, 1.0, -1.0]],
         60.0, [builtin_pd(), matrix_law("filtered-pd", FILTERED_PD)],
         frozenset({"settled"})),
    Case("chain", CHAIN,
         [[5.0, 0.0, 5.0, 0.0, 5.0, 0.0], [0.0, 1.0, 0.0, -1.0, 0.0, 1.0],
          [1.0, 0.0, 0.0, 0.0, -1.0, 0.0]],
         80.0, [builtin_pd(), matrix_law("chain-law", CHAIN_LAW)],
         frozenset({"settled"})),
    Case("position-only", LAGGED_POSITION,
         [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [-2.0, 1.0, 0.0], [1.0, 0.0, 3.0]],
         60.0, [matrix_law("lead", LEAD)],
         frozenset({"settled"})),
]


@BOUND
@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_the_cases_are_what_they_were_chosen_for(case):
    # the reference alone: each case's runs have the outcomes it was chosen for
    found = set()
    for c in case.controllers:
        found |= set(runs_of(case.plant, c.law(case.plant), case.points, DT, case.horizon).outcome)
    assert found == case.outcomes


@BOUND
@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_a_plant_of_ones_own_runs_as_the_reference(case, tmp_path):
    path = study_file(tmp_path / f"{case.name}.toml", controllers=case.controllers,
                      horizon=case.horizon, plant=case.plant, plant_name=case.name,
                      points=case.points)
    study = nc.run(path)
    check_study(study, case.controllers, case.plant, case.points, case.horizon)


@BOUND
def test_a_circle_lies_in_the_plane_of_the_first_two_plant_states(tmp_path):
    controllers = [builtin_pd(), matrix_law("filtered-pd", FILTERED_PD)]
    path = study_file(tmp_path / "circle.toml", controllers=controllers, horizon=40.0,
                      plant=LAGGED, plant_name="lagged",
                      initial="circle = { radius = 5.0, count = 8 }")
    study = nc.run(path)
    points = circle(5.0, 8, order=3)
    for c in study.data["controllers"]:
        starts = [(run["q10"], run["q20"]) for run in c["points"][0]["runs"]]
        np.testing.assert_allclose(starts, points[:, :2], rtol=0, atol=1e-14)
    check_study(study, controllers, LAGGED, points, 40.0)


SWEPT_POLES = [-20.0, -10.0, -4.0, -1.0, -0.5]
"""Values of the lagged plant's ``a[2][2]`` (with ``b[2][0] = 10``): the PD loop's cubic
``s³ − a s² + 10 k2 s + 10 k1`` is stable for ``−a > k1/k2 = 0.8``, so the last value leaves
the unsaturated loop unstable."""


@BOUND
def test_a_sweep_over_a_plant_entry_runs_each_point_as_the_reference(tmp_path):
    controllers = [builtin_pd(), matrix_law("filtered-pd", FILTERED_PD)]
    points = CASES[0].points
    extra = '[sweep]\n"plant.a[2][2]" = [' + ", ".join(_number(v) for v in SWEPT_POLES) + "]\n"
    path = study_file(tmp_path / "sweep.toml", controllers=controllers, horizon=40.0,
                      plant=LAGGED, plant_name="lagged", points=points, extra=extra)
    study = nc.run(path)
    found = []
    for c in controllers:
        loops = [(LAGGED.with_a(2, 2, v), c.law(LAGGED)) for v in SWEPT_POLES for _ in points]
        reference = simulate(loops, np.tile(points, (len(SWEPT_POLES), 1)), DT, 40.0)
        assert set(reference.outcome) != {"settled"}, "some swept plant leaves the loop unsettled"
        (record,) = [r for r in study.data["controllers"] if r["id"] == c.name]
        assert [p["value"] for p in record["points"]] == SWEPT_POLES
        for k, (value, point) in enumerate(zip(SWEPT_POLES, record["points"])):
            rows = range(k * len(points), (k + 1) * len(points))
            found += differences(point, reference, rows, points, f"{c.name} at a[2][2] = {value}")
    assert not found, "\n".join(found)


MONTE_CARLO = [
    # (case, key, (row, column), range): a range where some samples settle and some do not
    (CASES[0], "plant.a[2][2]", (2, 2), (-6.0, -0.3)),
    (CASES[1], "plant.a[1][0]", (1, 0), (0.2, 1.2)),
]


@BOUND
@pytest.mark.parametrize("case, key, entry, bounds", MONTE_CARLO, ids=["lag-pole", "unstable"])
def test_a_monte_carlo_over_a_plant_entry_runs_each_sample_as_the_reference(case, key, entry,
                                                                           bounds, tmp_path):
    extra = f'[uncertain]\n"{key}" = {{ uniform = [{_number(bounds[0])}, {_number(bounds[1])}] }}\n'
    path = study_file(tmp_path / "mc.toml", controllers=case.controllers, horizon=case.horizon,
                      plant=case.plant, plant_name=case.name, points=case.points, extra=extra)
    result = nc.montecarlo(path, samples=10, seed=11)
    assert len(result["samples"]) == 10
    values = [record["values"][key] for record in result["samples"]]
    assert all(bounds[0] <= v <= bounds[1] for v in values)
    settled = [o["settled"] for s in result["samples"] for o in s["controllers"]]
    assert any(settled) and not all(settled)
    check_monte_carlo(result, key, case.controllers,
                      lambda v, c: (case.plant.with_a(*entry, v), c.law(case.plant)),
                      case.points, case.horizon)
