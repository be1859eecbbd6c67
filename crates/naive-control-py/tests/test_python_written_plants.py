"""Plants written in Python (``nc.python_plant``, ``nc.plant(obj)``) against the independent
reference ``coded_reference.py`` (numpy RK4 of ``x' = g(x, sat₁(u)/m)``, ``y = C x``, written
from ``docs/conventions.md``; checked alone in ``test_coded_reference.py``), per initial
condition: the same outcome, the AST and the energy within ``AST_TOLERANCE``, the divergence
time within it, and per controller the same NAST and counts. Then the plant's attributes, and
every refusal.

The plants: a pendulum (``math.sin``, so not recordable), a Duffing oscillator (arithmetic only:
recorded and not, which must agree bit for bit), a double integrator behind a saturating lag
measured in position and velocity (order 3), each under the built-in PD and a matrix law.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import naive_control as nc
from coded_reference import CodedPlant, Law, circle, runs_of, simulate
from test_plants import AST_TOLERANCE, FILTERED_PD, differences

BOUND = pytest.mark.timeout(120, method="thread")
"""Each test here takes a few seconds; a hang fails it instead of stalling the run."""

DT = 0.01
"""Every plant here is resolved by it: their modes at the origin are at most 10 rad/s
(|λ|·dt ≤ 0.1), and the loops' at most that too (conventions §1.9)."""


# ---------------------------------------------------------------------------------------------
# The plants: each one an object for the engine and its rates on columns for the reference


class Pendulum:
    """θ'' = −sin θ − 0.2 θ' + f, measured in (θ, θ'); ``math.sin``: not recordable."""

    states = 2

    def derivative(self, x, f):
        theta, omega = x
        return (omega, -math.sin(theta) - 0.2 * omega + f)

    def outputs(self, x):
        return (x[0], x[1])


def pendulum_rates(x, f):
    theta, omega = x
    return (omega, -np.sin(theta) - 0.2 * omega + f)


class Duffing:
    """q'' = −q − 0.5 q³ + f, measured in (q, q'): arithmetic only, recordable, and odd
    (g(−x, −f) = −g(x, f) exactly in floating point)."""

    states = 2
    name = "duffing"

    def derivative(self, x, f):
        q, v = x
        return (v, -q - 0.5 * q * q * q + f)

    def outputs(self, x):
        return [x[0], x[1]]


def duffing_rates(x, f):
    # the same arithmetic on numpy columns
    return Duffing().derivative(x, f)


class SaturatingLag:
    """The double integrator behind a first-order lag of pole −10 whose output saturates at
    0.8: ``q' = v``, ``v' = sat(a, 0.8)``, ``a' = 10 (f − a)``; measured ``y = (q, q')``, the lag
    unmeasured; settling judged on ``(q, q')`` (``settle`` on the object)."""

    states = 3
    settle = [0, 1]

    def derivative(self, x, f):
        q, v, a = x
        return (v, nc.sat(a, 0.8), 10.0 * (f - a))

    def outputs(self, x):
        return (x[0], x[1])


def lag_rates(x, f):
    q, v, a = x
    return (v, np.clip(a, -0.8, 0.8), 10.0 * (f - a))


PENDULUM = CodedPlant.of(pendulum_rates, np.eye(2))
DUFFING = CodedPlant.of(duffing_rates, np.eye(2))
LAG = CodedPlant.of(lag_rates, [[1, 0, 0], [0, 1, 0]], settle=[0, 1])

PD_GAINS = (2.0, 2.0)
"""The PD's gains here (given, not the package's defaults)."""


def pd() -> nc.Controller:
    return nc.controller("pd", k1=PD_GAINS[0], k2=PD_GAINS[1])


def filtered_pd() -> nc.Controller:
    law = FILTERED_PD
    return nc.state_space(law.a, law.b, law.c[None, :], law.d[None, :], name="filtered-pd")


LAWS = [("pd", pd, Law.pd(*PD_GAINS)), ("filtered-pd", filtered_pd, FILTERED_PD)]
"""(name, the package's law, the reference's)."""


def check(study: nc.Study, plant: CodedPlant, points, horizon: float, dt: float = DT,
          laws=LAWS) -> None:
    """Every law's only point in ``study`` against the reference per initial condition."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    assert study.controllers == [name for name, _, _ in laws]
    found = []
    for name, _, law in laws:
        reference = runs_of(plant, law, points, dt, horizon)
        found += differences(study.point(name), reference, range(len(points)), points, name)
    assert not found, "\n".join(found)


def runs_key(study: nc.Study) -> list:
    """What a study found per run, for comparisons between two studies."""
    return [(c["id"], [(p.get("value"), p["nast"], p["runs"]) for p in c["points"]])
            for c in study.data["controllers"]]


# ---------------------------------------------------------------------------------------------
# Runs against the reference


PENDULUM_POINTS = circle(1.0, 20, 2)


@BOUND
def test_a_pendulum_under_pd_from_the_circle_of_radius_one_runs_as_the_reference():
    plant = nc.python_plant(Pendulum())
    study = nc.nominal([make() for _, make, _ in LAWS], plant=plant, initial=PENDULUM_POINTS,
                       dt=DT, horizon=30.0)
    assert {run["outcome"] for run in study.runs()} == {"settled"}
    check(study, PENDULUM, PENDULUM_POINTS, 30.0)


@BOUND
def test_a_pendulum_from_far_out_at_the_fine_step_runs_as_the_reference():
    # θ0 = 2.5 rad: the command saturates and gravity nearly matches it; dt = 1e-3
    points = [[2.5, 0.0], [-1.0, 2.0], [0.0, -3.0]]
    study = nc.nominal([pd()], plant=nc.python_plant(Pendulum()), initial=points, dt=1e-3,
                       horizon=25.0)
    check(study, PENDULUM, points, 25.0, dt=1e-3, laws=LAWS[:1])


DUFFING_POINTS = [[2.0, 0.0], [0.0, 2.0], [-1.5, 1.0], [0.5, -2.5], [0.004, 0.003]]


@BOUND
@pytest.mark.parametrize("record", [False, True], ids=["called", "recorded"])
def test_a_duffing_plant_runs_as_the_reference_recorded_or_not(record):
    plant = nc.python_plant(Duffing(), record=record)
    assert plant.recorded is record
    study = nc.nominal([make() for _, make, _ in LAWS], plant=plant, initial=DUFFING_POINTS,
                       dt=DT, horizon=40.0)
    check(study, DUFFING, DUFFING_POINTS, 40.0)


@BOUND
def test_a_recorded_duffing_plant_gives_the_called_ones_results_bit_for_bit():
    studies = [nc.nominal([make() for _, make, _ in LAWS],
                          plant=nc.python_plant(Duffing(), record=record),
                          initial=DUFFING_POINTS, dt=DT, horizon=40.0)
               for record in (False, True)]
    called, recorded = (runs_key(s) for s in studies)
    assert recorded == called
    for name, _, _ in LAWS:
        assert studies[0].nast(name) == studies[1].nast(name)


class Counted(Duffing):
    """The Duffing plant counting the calls of its derivative."""

    calls = 0

    def derivative(self, x, f):
        self.calls += 1
        return super().derivative(x, f)


@BOUND
def test_a_recorded_plant_runs_without_calling_its_derivative():
    obj = Counted()
    plant = nc.python_plant(obj, record=True)
    assert plant.recorded and obj.calls >= 1
    before = obj.calls
    study = nc.nominal([pd()], plant=plant, initial=DUFFING_POINTS, dt=DT, horizon=40.0)
    assert obj.calls == before
    check(study, DUFFING, DUFFING_POINTS, 40.0, laws=LAWS[:1])
    # called, it is called at every stage of every step (the run may stop at 90 % of the
    # horizon, still outside: late and outside, conventions §1.6)
    called = Counted()
    nc.nominal([pd()], plant=nc.python_plant(called), initial=DUFFING_POINTS[:1], dt=DT,
               horizon=1.0)
    assert called.calls >= 4 * 90


LAG_POINTS = [[5.0, 0.0, 0.0], [0.0, 3.0, 0.0], [-3.0, 2.0, 0.5], [1.0, -1.0, -2.0],
              [0.003, 0.0, 0.001]]
LAG_LAWS = [("pd", lambda: nc.controller("pd", k1=1.0, k2=1.25), Law.pd(1.0, 1.25)),
            ("filtered-pd", filtered_pd, FILTERED_PD)]


@BOUND
@pytest.mark.parametrize("record", [False, True], ids=["called", "recorded"])
def test_a_saturating_lag_of_three_states_measured_in_position_and_velocity_runs_as_the_reference(
        record):
    plant = nc.python_plant(SaturatingLag(), record=record)
    assert (plant.order, plant.outputs, list(plant.settle)) == (3, 2, [0, 1])
    np.testing.assert_array_equal(plant.C, [[1, 0, 0], [0, 1, 0]])
    study = nc.nominal([make() for _, make, _ in LAG_LAWS], plant=plant, initial=LAG_POINTS,
                       dt=DT, horizon=40.0)
    assert "settled" in {run["outcome"] for run in study.runs()}
    check(study, LAG, LAG_POINTS, 40.0, laws=LAG_LAWS)


@BOUND
def test_a_mass_sweep_on_a_python_plant_divides_the_input_by_the_mass_as_the_reference():
    masses = [0.5, 2.0, 4.0]
    points = DUFFING_POINTS
    study = nc.sweep("mass", [make() for _, make, _ in LAWS], values=masses,
                     plant=nc.python_plant(Duffing()), initial=points, dt=DT, horizon=40.0)
    found = []
    for name, _, law in LAWS:
        loops = [(DUFFING.with_mass(m), law) for m in masses for _ in points]
        reference = simulate(loops, np.tile(points, (len(masses), 1)), DT, 40.0)
        (record,) = [r for r in study.data["controllers"] if r["id"] == name]
        assert [p["value"] for p in record["points"]] == masses
        for k, (mass, point) in enumerate(zip(masses, record["points"])):
            rows = range(k * len(points), (k + 1) * len(points))
            found += differences(point, reference, rows, points, f"{name} at mass {mass}")
    assert not found, "\n".join(found)
    # the mass matters: the reference's results differ between the masses
    reference = simulate([(DUFFING.with_mass(m), Law.pd(*PD_GAINS)) for m in masses],
                         [points[0]] * len(masses), DT, 40.0)
    assert len(set(np.round(reference.ast, 6).tolist())) == len(masses)


@BOUND
def test_an_odd_plant_declared_odd_gives_the_results_of_one_not_declared():
    points = circle(2.0, 20, 2)
    declared = nc.nominal([make() for _, make, _ in LAWS],
                          plant=nc.python_plant(Duffing(), odd=True), initial=points, dt=DT,
                          horizon=40.0)
    undeclared = nc.nominal([make() for _, make, _ in LAWS],
                            plant=nc.python_plant(Duffing(), odd=False), initial=points, dt=DT,
                            horizon=40.0)
    assert runs_key(declared) == runs_key(undeclared)
    check(declared, DUFFING, points, 40.0)


@BOUND
def test_a_simulated_run_on_a_python_plant_is_the_references_trajectory():
    x0 = [-1.0, 2.0]
    run = nc.simulate(filtered_pd(), x0, plant=nc.python_plant(Pendulum()), dt=DT,
                      horizon=20.0, full_horizon=True)
    reference = runs_of(PENDULUM, FILTERED_PD, [x0], DT, 20.0, record=True)
    assert run.x.shape == (len(reference.t), 2)
    np.testing.assert_allclose(run.t, reference.t, rtol=0, atol=1e-12)
    assert np.max(np.abs(run.x - reference.z[:, 0, :2])) < 1e-9
    assert np.max(np.abs(run.xc[:, 0] - reference.z[:, 0, 2])) < 1e-9
    assert np.max(np.abs(run.u_applied - reference.f[:, 0])) < 1e-9
    assert run.run["outcome"] == reference.outcome[0] == "settled"
    assert abs(run.run["ast"] - reference.ast[0]) <= AST_TOLERANCE


class DampedOscillator:
    """A linear plant written in Python, ``q'' = −q − 0.2 q' + f``, measured in position and
    velocity: the same loop as the matrices ``A = [[0, 1], [−1, −0.2]]``, ``B = (0, 1)``."""

    states = 2

    def derivative(self, x, f):
        q, v = x
        return (v, -q - 0.2 * v + f)

    def outputs(self, x):
        return (x[0], x[1])


@BOUND
def test_a_linear_plant_written_in_python_runs_as_its_matrices_and_the_reference():
    a, b = [[0.0, 1.0], [-1.0, -0.2]], [[0.0], [1.0]]
    laws = [make() for _, make, _ in LAWS]
    written = nc.nominal(laws, plant=nc.python_plant(DampedOscillator(), name="osc"),
                         initial=PENDULUM_POINTS, dt=DT, horizon=30.0)
    matrices = nc.nominal(laws, plant=nc.plant(a, b, np.eye(2), name="osc"),
                          initial=PENDULUM_POINTS, dt=DT, horizon=30.0)
    reference = CodedPlant.of(DampedOscillator().derivative, np.eye(2))
    check(written, reference, PENDULUM_POINTS, 30.0)
    check(matrices, reference, PENDULUM_POINTS, 30.0)
    for name, _, _ in LAWS:
        assert abs(written.nast(name) - matrices.nast(name)) <= AST_TOLERANCE


@BOUND
def test_an_object_with_a_derivative_given_to_plant_is_the_python_plant():
    by_plant = nc.plant(Duffing())
    by_python_plant = nc.python_plant(Duffing())
    assert (by_plant.name, by_plant.order, by_plant.outputs) == ("duffing", 2, 2)
    a = nc.nominal([pd()], plant=by_plant, initial=DUFFING_POINTS, dt=DT, horizon=40.0)
    b = nc.nominal([pd()], plant=by_python_plant, initial=DUFFING_POINTS, dt=DT, horizon=40.0)
    assert runs_key(a) == runs_key(b)
    assert nc.plant(Duffing(), name="spring").name == "spring"


@BOUND
def test_a_monte_carlo_over_the_mass_of_a_python_plant_runs_each_sample_as_the_reference():
    points = DUFFING_POINTS[:3]
    # masses beyond about 4.5 leave PD too little force to settle the far starts in 36 s
    result = nc.montecarlo(samples=6, seed=3, uncertain={"mass": "uniform:0.5:6"},
                           controllers=[pd()], plant=nc.python_plant(Duffing()),
                           initial=points, dt=DT, horizon=40.0)
    samples = result["samples"]
    assert len(samples) == 6
    values = [s["values"]["mass"] for s in samples]
    assert all(0.5 <= v <= 6.0 for v in values)
    reference = simulate([(DUFFING.with_mass(v), Law.pd(*PD_GAINS)) for v in values
                          for _ in points], np.tile(points, (len(values), 1)), DT, 40.0)
    for k, sample in enumerate(samples):
        (outcome,) = sample["controllers"]
        nast = reference.nast(range(k * len(points), (k + 1) * len(points)))
        assert outcome["settled"] == (nast is not None), (values[k], reference.outcome)
        if nast is not None:
            assert abs(outcome["nast"] - nast) <= AST_TOLERANCE


@BOUND
def test_a_worst_case_point_over_the_mass_of_a_python_plant_is_simulated_as_the_reference():
    mass = 1.7
    result = nc.worst_case(uncertain={"mass": "uniform:0.5:2"}, at={"mass": mass},
                           controllers=[pd()], plant=nc.python_plant(Pendulum()),
                           initial=PENDULUM_POINTS[:6], dt=DT, horizon=30.0)
    reference = runs_of(PENDULUM.with_mass(mass), Law.pd(*PD_GAINS), PENDULUM_POINTS[:6], DT,
                        30.0)
    worst = result.point("pd")
    assert worst["settled"] == int(np.sum(reference.settled))
    nast = reference.nast()
    assert (worst["nast"] is None) == (nast is None)
    if nast is not None:
        assert abs(worst["nast"] - nast) <= AST_TOLERANCE


# ---------------------------------------------------------------------------------------------
# The plant's attributes


def test_a_python_plants_attributes_come_from_the_object_or_the_keywords():
    pendulum = nc.python_plant(Pendulum())
    assert (pendulum.name, pendulum.order, pendulum.outputs) == ("Pendulum", 2, 2)
    assert list(pendulum.settle) == [0, 1]
    assert pendulum.recorded is False
    np.testing.assert_array_equal(pendulum.C, np.eye(2))
    # the Jacobian at the origin is [[0, 1], [−1, −0.2]]: |λ|² = det = 1
    # (central differences of sin: an error of h²/6 relative)
    assert abs(pendulum.fastest_mode - 1.0) < 1e-4
    lag = nc.python_plant(SaturatingLag())
    assert lag.name == "SaturatingLag" and list(lag.settle) == [0, 1]
    # [[0, 1, 0], [0, 0, 1], [0, 0, −10]]: the lag's pole
    assert abs(lag.fastest_mode - 10.0) < 1e-5
    assert nc.python_plant(Duffing()).name == "duffing"
    given = nc.python_plant(Duffing(), name="spring", settle=[0], fastest_mode=3.0)
    assert (given.name, list(given.settle), given.fastest_mode) == ("spring", [0], 3.0)
    assert nc.python_plant(Duffing(), record=True).recorded is True

    class Bare:
        def derivative(self, x, f):
            return (x[1], x[2], -x[0] + f)

        def outputs(self, x):
            return (x[0] + 2.0 * x[2],)

    bare = nc.python_plant(Bare(), states=3)
    assert (bare.name, bare.order, bare.outputs) == ("Bare", 3, 1)
    np.testing.assert_array_equal(bare.C, [[1.0, 0.0, 2.0]])


# ---------------------------------------------------------------------------------------------
# Refusals


def refused(call, *words: str, kinds=(ValueError,)) -> BaseException:
    with pytest.raises(kinds) as error:
        call()
    message = str(error.value)
    for word in words:
        assert word in message, f"{word!r} not in: {message}"
    return error.value


def test_an_object_without_a_derivative_is_refused_naming_derivative():
    class NoDerivative:
        states = 2

        def outputs(self, x):
            return (x[0], x[1])

    refused(lambda: nc.python_plant(NoDerivative()), "derivative", kinds=(ValueError, TypeError))


def test_a_derivative_of_the_wrong_length_is_refused_naming_derivative():
    class Short:
        states = 2

        def derivative(self, x, f):
            return (x[1],)

        def outputs(self, x):
            return (x[0], x[1])

    # at construction or from the study: either way a ValueError naming derivative
    def build_and_run():
        plant = nc.python_plant(Short())
        nc.nominal([pd()], plant=plant, initial=[[1.0, 0.0]], dt=DT, horizon=1.0)

    refused(build_and_run, "derivative")


def test_nonlinear_outputs_are_refused_naming_outputs_and_linear():
    class Squared(Duffing):
        def outputs(self, x):
            return (x[0] * x[0], x[1])

    message = str(refused(lambda: nc.python_plant(Squared())))
    assert "outputs" in message and "linear" in message


def test_an_unrecordable_derivative_with_record_is_refused():
    refused(lambda: nc.python_plant(Pendulum(), record=True), "cannot be recorded")


class Breakdown(Exception):
    """Raised by a plant's derivative, to be raised again from the study."""


class Fragile(Duffing):
    """The Duffing plant, raising ``Breakdown`` once armed and beyond q = 1.5 (armed after
    construction, so whatever the package calls at construction is answered)."""

    armed = False

    def derivative(self, x, f):
        if self.armed and x[0] > 1.5:
            raise Breakdown(f"q = {x[0]} beyond 1.5")
        return super().derivative(x, f)


@BOUND
@pytest.mark.parametrize("job", ["nominal", "simulate", "sweep"])
def test_an_exception_in_derivative_is_raised_again_from_the_study_with_a_note(job):
    obj = Fragile()
    plant = nc.python_plant(obj, name="fragile")
    obj.armed = True
    calls = {
        "nominal": lambda: nc.nominal([pd()], plant=plant, initial=[[0.0, 0.5], [2.0, 0.0]],
                                      dt=DT, horizon=5.0),
        "simulate": lambda: nc.simulate(pd(), [2.0, 0.0], plant=plant, dt=DT, horizon=5.0),
        "sweep": lambda: nc.sweep("mass", [pd()], values=[1.0, 2.0], plant=plant,
                                  initial=[[2.0, 0.0]], dt=DT, horizon=5.0),
    }
    with pytest.raises(Breakdown) as error:
        calls[job]()
    assert "beyond 1.5" in str(error.value)
    notes = getattr(error.value, "__notes__", [])
    assert any("fragile" in note for note in notes), notes


def test_a_plant_mode_the_step_does_not_resolve_is_refused_naming_plant():
    class Stiff:
        states = 2

        def derivative(self, x, f):
            return (x[1], -4e6 * x[0] + f)

        def outputs(self, x):
            return (x[0], x[1])

    stiff = nc.python_plant(Stiff(), name="stiff")
    assert abs(stiff.fastest_mode - 2000.0) < 1e-3 * 2000.0
    for call in [lambda: nc.nominal([pd()], plant=stiff, initial=[[1.0, 0.0]], dt=1e-3),
                 lambda: nc.sweep("mass", [pd()], plant=stiff, initial=[[1.0, 0.0]], dt=1e-3),
                 lambda: nc.simulate(pd(), [1.0, 0.0], plant=stiff, dt=1e-3)]:
        refused(call, "plant 'stiff'", "fastest mode", "dt = 0.001")
    # resolved at the step 2e-4 (|λ|·dt = 0.4)
    study = nc.nominal([pd()], plant=stiff, initial=[[1e-3, 0.0]], dt=2e-4, horizon=0.2)
    assert study.controllers == ["pd"]


def test_tests_that_change_the_papers_plant_or_follow_a_reference_are_refused_on_it():
    plant = nc.python_plant(Duffing())
    for test in ("pole-real", "appendage"):
        refused(lambda: nc.sweep(test, [pd()], plant=plant, dt=DT), test)
    refused(lambda: nc.montecarlo(samples=2, uncertain={"pole_real": "uniform:-1:0"},
                                  controllers=[pd()], plant=plant, dt=DT), "pole_real")
    # a command test (a reference) is refused on it as well, though its outputs are (q, q')
    refused(lambda: nc.sweep("command-step", [pd()], plant=plant, dt=DT), "plant", "reference")
