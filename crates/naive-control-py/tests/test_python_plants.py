"""Linear plants of one's own from the Python API (``nc.plant``, ``plant=`` and ``initial=``)
against the independent reference ``plant_reference.py`` (numpy RK4 written from
``docs/conventions.md``), per initial condition, as ``test_plants.py`` checks study files:
the same outcome, the AST and the energy within ``AST_TOLERANCE``, the divergence time within
it, and per controller the same NAST and counts. Then every refusal: each bad input raises
``ValueError`` naming the keyword and the reason, before anything runs.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

import naive_control as nc
from plant_reference import Law, Plant, circle, runs_of, simulate
from test_plants import (AST_TOLERANCE, DT, FILTERED_PD, LAGGED, LAGGED_POSITION, LEAD,
                         STIFF_FILTERED_PD, UNSTABLE, Controller, builtin_pd,
                         check_monte_carlo, check_study, differences, matrix_law)

BOUND = pytest.mark.timeout(120, method="thread")
"""Each test here takes a few seconds; a hang fails it instead of stalling the run."""


def as_plant(reference: Plant, name: str) -> nc.Plant:
    """The reference's plant given to the package as matrices."""
    settle = None if reference.settle is None else list(reference.settle)
    return nc.plant(reference.a, reference.b[:, None], reference.c, name=name, settle=settle)


def law_of(c: Controller) -> nc.Controller:
    """The package's law of a test controller: the built-in PD at its gains, or the matrix
    law (a full-state one from two columns of ``D``, a position one from one)."""
    if c.name == "pd":
        params = {k: v for k, v in zip(("k1", "k2"), c.law(LAGGED).d * -1.0)}
        return nc.controller("pd", **params)
    law = c.law(LAGGED)
    return nc.state_space(law.a, law.b, law.c[None, :], law.d[None, :], name=c.name)


LAGGED_POINTS = [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [-3.0, 2.0, 0.5], [1.0, -1.0, -2.0],
                 [0.003, 0.0, 0.001], [5e-5, 0.0, 0.0]]
UNSTABLE_POINTS = [[0.2, 0.0], [0.3, -0.2], [0.6, 0.0], [1.0, 0.5], [-0.4, 0.1], [0.45, -0.5]]
LAGGED_LAWS = [builtin_pd(), matrix_law("filtered-pd", FILTERED_PD)]
UNSTABLE_LAWS = [builtin_pd(k1=4.0, k2=3.0), matrix_law("stiff-filtered-pd", STIFF_FILTERED_PD)]


def nominal(plant: Plant, name: str, laws: list[Controller], points, horizon: float,
            **settings) -> nc.Study:
    return nc.nominal([law_of(c) for c in laws], plant=as_plant(plant, name), initial=points,
                      dt=DT, horizon=horizon, **settings)


# ---------------------------------------------------------------------------------------------
# Runs against the reference


@BOUND
def test_a_lagged_plant_of_three_states_runs_as_the_reference():
    study = nominal(LAGGED, "lagged", LAGGED_LAWS, LAGGED_POINTS, 40.0)
    assert {run["outcome"] for run in study.runs()} == {"settled"}
    check_study(study, LAGGED_LAWS, LAGGED, LAGGED_POINTS, 40.0)


@BOUND
def test_initial_points_as_a_numpy_array_are_the_lists():
    as_lists = nominal(LAGGED, "lagged", LAGGED_LAWS, LAGGED_POINTS, 40.0)
    as_array = nominal(LAGGED, "lagged", LAGGED_LAWS, np.array(LAGGED_POINTS), 40.0)
    assert as_array.data["controllers"] == as_lists.data["controllers"]


@BOUND
def test_without_initial_points_a_plant_starts_from_the_papers_circle_in_its_first_two_states():
    study = nc.nominal([law_of(c) for c in LAGGED_LAWS], plant=as_plant(LAGGED, "lagged"),
                       dt=DT, horizon=40.0)
    points = circle(5.0, 20, order=3)
    assert len(study.point("pd")["runs"]) == 20
    check_study(study, LAGGED_LAWS, LAGGED, points, 40.0)


@BOUND
def test_an_unstable_plant_of_two_states_settles_or_diverges_as_the_reference():
    study = nominal(UNSTABLE, "unstable", UNSTABLE_LAWS, UNSTABLE_POINTS, 30.0)
    assert {run["outcome"] for run in study.runs()} == {"settled", "diverged"}
    check_study(study, UNSTABLE_LAWS, UNSTABLE, UNSTABLE_POINTS, 30.0)


def canonical(num: list[float], den: list[float]) -> Plant:
    """The controllable canonical form of conventions §1.10, written out here: ones above the
    diagonal, the last row ``−α`` (den monic), ``B`` the last unit vector, ``C`` the numerator's
    coefficients from the lowest power up."""
    den = np.asarray(den, dtype=float)
    num = np.asarray(num, dtype=float) / den[0]
    den = den / den[0]
    n = len(den) - 1
    a = np.eye(n, k=1)
    a[-1, :] = -den[:0:-1]
    c = np.zeros(n)
    c[:len(num)] = num[::-1]
    return Plant.of(a, np.eye(n)[:, -1:], [c])


LEAD_POINTS = [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [-2.0, 1.0, 0.0], [1.0, 0.0, 3.0]]


@BOUND
def test_a_python_control_transfer_function_is_realised_and_runs_as_the_reference():
    # 20/(2 s³ + 20 s²): the lagged double integrator measured in position, y = q1
    system = control.tf([20.0], [2.0, 20.0, 0.0, 0.0], name="lag-tf")
    plant = nc.plant(system)
    assert (plant.name, plant.order, plant.outputs) == ("lag-tf", 3, 1)
    reference = canonical([20.0], [2.0, 20.0, 0.0, 0.0])
    np.testing.assert_array_equal(plant.A, reference.a)
    np.testing.assert_array_equal(np.asarray(plant.B)[:, 0], reference.b)
    np.testing.assert_array_equal(plant.C, reference.c)
    lead = [matrix_law("lead", LEAD)]
    study = nc.nominal([nc.state_space(LEAD.a, LEAD.b, LEAD.c[None, :], LEAD.d[None, :],
                                       name="lead")],
                       plant=plant, initial=LEAD_POINTS, dt=DT, horizon=60.0)
    check_study(study, lead, reference, LEAD_POINTS, 60.0)
    # C (sI − A)⁻¹ B is the transfer function given (python-control's own evaluation)
    for s in [0.3 + 1.0j, -2.0 + 0.5j, 4.0j]:
        ours = reference.c @ np.linalg.solve(s * np.eye(3) - reference.a, reference.b)
        assert abs(ours[0] - system(s)) < 1e-12 * abs(system(s))


@BOUND
def test_a_python_control_state_space_is_the_plant_of_its_matrices():
    system = control.ss(LAGGED.a, LAGGED.b[:, None], LAGGED.c, np.zeros((2, 1)), name="lagged")
    plant = nc.plant(system)
    assert (plant.name, plant.order, plant.outputs) == ("lagged", 3, 2)
    from_system = nc.nominal(["pd"], plant=plant, initial=LAGGED_POINTS, dt=DT, horizon=40.0)
    from_matrices = nominal(LAGGED, "lagged", LAGGED_LAWS[:1], LAGGED_POINTS, 40.0)
    assert from_system.data["controllers"] == from_matrices.data["controllers"]
    # python-control's generic name says nothing: the default name is used
    assert nc.plant(control.ss(LAGGED.a, LAGGED.b[:, None], LAGGED.c, 0)).name == "plant"
    assert nc.plant(system, name="mine").name == "mine"


@BOUND
def test_a_mass_sweep_on_a_plant_runs_each_point_as_the_reference():
    masses = [0.5, 2.0]
    study = nc.sweep("mass", [law_of(c) for c in LAGGED_LAWS], values=masses,
                     plant=as_plant(LAGGED, "lagged"), initial=LAGGED_POINTS, dt=DT,
                     horizon=40.0)
    found = []
    points = LAGGED_POINTS
    for c in LAGGED_LAWS:
        loops = [(LAGGED.with_mass(m), c.law(LAGGED)) for m in masses for _ in points]
        reference = simulate(loops, np.tile(points, (len(masses), 1)), DT, 40.0)
        (record,) = [r for r in study.data["controllers"] if r["id"] == c.name]
        assert [p["value"] for p in record["points"]] == masses
        for k, (mass, point) in enumerate(zip(masses, record["points"])):
            rows = range(k * len(points), (k + 1) * len(points))
            found += differences(point, reference, rows, points, f"{c.name} at mass {mass}")
    assert not found, "\n".join(found)


@BOUND
def test_a_simulated_run_on_a_plant_is_the_references_trajectory():
    x0 = [-3.0, 2.0, 0.5]
    run = nc.simulate(law_of(LAGGED_LAWS[1]), x0, plant=as_plant(LAGGED, "lagged"), dt=DT,
                      horizon=20.0, full_horizon=True)
    reference = runs_of(LAGGED, FILTERED_PD, [x0], DT, 20.0, record=True)
    assert run.x.shape == (len(reference.t), 3)
    np.testing.assert_allclose(run.t, reference.t, rtol=0, atol=1e-12)
    assert np.max(np.abs(run.x - reference.z[:, 0, :3])) < 1e-9
    np.testing.assert_array_equal(run.q1, run.x[:, 0])
    np.testing.assert_array_equal(run.q2, run.x[:, 1])
    assert np.max(np.abs(run.xc[:, 0] - reference.z[:, 0, 3])) < 1e-9
    assert np.max(np.abs(run.u_applied - reference.f[:, 0])) < 1e-9
    assert run.run["outcome"] == reference.outcome[0] == "settled"
    assert abs(run.run["ast"] - reference.ast[0]) <= AST_TOLERANCE
    # the default start is (5, 0, …, 0)
    default = nc.simulate("pd", plant=as_plant(LAGGED, "lagged"), dt=DT, horizon=5.0,
                          full_horizon=True)
    np.testing.assert_array_equal(default.x[0], [5.0, 0.0, 0.0])


MONTE_CARLO = [
    # (plant, name, laws, points, horizon, key, (row, column), range)
    (LAGGED, "lagged", LAGGED_LAWS, LAGGED_POINTS, 40.0, "plant.a[2][2]", (2, 2), (-6.0, -0.3)),
    (UNSTABLE, "unstable", UNSTABLE_LAWS, UNSTABLE_POINTS, 30.0, "plant.a[1][0]", (1, 0),
     (0.2, 1.2)),
]


@BOUND
@pytest.mark.parametrize("plant, name, laws, points, horizon, key, entry, bounds", MONTE_CARLO,
                         ids=["lag-pole", "unstable"])
def test_a_monte_carlo_over_a_plant_entry_runs_each_sample_as_the_reference(
        plant, name, laws, points, horizon, key, entry, bounds):
    result = nc.montecarlo(samples=10, seed=11,
                           uncertain={key: f"uniform:{bounds[0]!r}:{bounds[1]!r}"},
                           controllers=[law_of(c) for c in laws], plant=as_plant(plant, name),
                           initial=points, dt=DT, horizon=horizon)
    assert len(result["samples"]) == 10
    values = [record["values"][key] for record in result["samples"]]
    assert all(bounds[0] <= v <= bounds[1] for v in values)
    settled = [o["settled"] for s in result["samples"] for o in s["controllers"]]
    assert any(settled) and not all(settled)
    check_monte_carlo(result, key, laws,
                      lambda v, c: (plant.with_a(*entry, v), c.law(plant)), points, horizon)


@BOUND
def test_a_worst_case_point_on_a_plant_entry_is_simulated_as_the_reference():
    value = -0.5
    result = nc.worst_case(uncertain={"plant.a[2][2]": "uniform:-6:-0.3"},
                           at={"plant.a[2][2]": value},
                           controllers=[law_of(c) for c in LAGGED_LAWS],
                           plant=as_plant(LAGGED, "lagged"), initial=LAGGED_POINTS, dt=DT,
                           horizon=40.0)
    for c in LAGGED_LAWS:
        reference = runs_of(LAGGED.with_a(2, 2, value), c.law(LAGGED), LAGGED_POINTS, DT, 40.0)
        worst = result.point(c.name)
        assert worst["point"] == {"plant.a[2][2]": value}
        assert worst["settled"] == int(np.sum(reference.settled))
        assert worst["diverged"] == int(np.sum(reference.outcome == "diverged"))
        nast = reference.nast()
        assert (worst["nast"] is None) == (nast is None)
        if nast is not None:
            assert abs(worst["nast"] - nast) <= AST_TOLERANCE


@BOUND
def test_a_margin_over_a_plant_entry_bounds_where_the_reference_settles():
    # the lag pole a[2][2] (nominal −10, b[2][0] = 10) moved each way: up towards PD's
    # instability (its cubic is stable for −a > k1/k2 = 0.8), down to a lag of lower DC gain,
    # whose far starts settle after 90 % of the horizon
    result = nc.margins(["pd"], keys=["plant.a[2][2]"], plant=as_plant(LAGGED, "lagged"),
                        initial=LAGGED_POINTS, dt=DT, horizon=40.0, tol=0.01)
    (key,) = result["keys"]
    assert (key["key"], key["nominal"]) == ("plant.a[2][2]", -10.0)
    (pd,) = key["controllers"]
    law = builtin_pd().law(LAGGED)
    for side in ("down", "up"):
        margin = pd[side]
        assert margin["bound"] == "found"
        last_settled, first_failed = margin["margin"], margin["first_failure"]
        assert abs(last_settled - first_failed) <= 0.01 * abs(first_failed) + 1e-3
        inside = runs_of(LAGGED.with_a(2, 2, last_settled), law, LAGGED_POINTS, DT, 40.0)
        outside = runs_of(LAGGED.with_a(2, 2, first_failed), law, LAGGED_POINTS, DT, 40.0)
        assert np.all(inside.settled), (side, last_settled, inside.outcome)
        assert not np.all(outside.settled), (side, first_failed)
        # the witness is an initial condition the reference does not settle from there
        witness = LAGGED_POINTS.index(margin["witness"])
        assert not outside.settled[witness]
    assert pd["lower"] < -10.0 < pd["upper"] < -0.8


@BOUND
def test_a_two_state_plant_is_tuned_on_and_the_tuned_law_is_the_plants():
    unstable = as_plant(UNSTABLE, "unstable")
    tuned = nc.tune("pd", plant=unstable, budget=14, seed=2, dt=DT, horizon=30.0,
                    k1=4.0, k2=3.0)
    law = tuned.controller()
    study = nc.nominal([law], plant=unstable, dt=DT, horizon=30.0)
    k1, k2 = law.params["k1"], law.params["k2"]
    reference = runs_of(UNSTABLE, Law.pd(k1, k2), circle(5.0, 20, 2), DT, 30.0)
    found = differences(study.point("pd"), reference, range(20), circle(5.0, 20, 2), "pd")
    assert not found, "\n".join(found)
    # the tuner's figure is the plant's: on the double integrator it would be another
    assert tuned["nast"] == study.point("pd")["nast"]


# ---------------------------------------------------------------------------------------------
# Refusals: each names the keyword and the reason


def refused(call, *words: str) -> str:
    with pytest.raises(ValueError) as error:
        call()
    message = str(error.value)
    for word in words:
        assert word in message, f"{word!r} not in: {message}"
    return message


def test_plant_matrices_of_the_wrong_shape_are_refused_naming_the_matrix():
    refused(lambda: nc.plant([[0, 1]], [[0]], [[1]]), "plant matrix 'a'", "1 × 1 (square)")
    refused(lambda: nc.plant([[0, 1], [0, 0]], [[0, 1], [1, 0]], [[1, 0]]),
            "plant matrix 'b'", "expected 2 × 1")
    refused(lambda: nc.plant([[0, 1], [0, 0]], [[0], [1]], [[1, 0, 0]]),
            "plant matrix 'c'", "expected p × 2")
    refused(lambda: nc.plant(np.zeros((17, 17)), np.ones((17, 1)), np.ones((1, 17))),
            "expected 1 to 16 rows")
    refused(lambda: nc.plant([[0, 1], [0, 0]], [[0], [1]]), "three matrices")


def test_non_finite_entries_and_bad_settled_states_are_refused():
    refused(lambda: nc.plant([[0, np.nan], [0, 0]], [[0], [1]], [[1, 0]]), "a[0][1]",
            "not a finite number")
    refused(lambda: nc.plant([[0, 1], [0, 0]], [[0], [np.inf]], [[1, 0]]), "b[1][0]",
            "not a finite number")
    refused(lambda: nc.plant([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], settle=[0, 2]),
            "settled state '2'", "below the plant's 2 states")
    refused(lambda: nc.plant([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], settle=[1, 1]),
            "named twice")
    refused(lambda: nc.plant([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], settle=[-1]),
            "settled state -1")
    refused(lambda: nc.plant([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], name="my plant"),
            "'my plant' is not a name")


def test_python_control_systems_are_refused_where_a_study_file_refuses_them():
    refused(lambda: nc.plant(control.tf([1.0, 0.0], [1.0, 1.0])), "strictly proper")
    refused(lambda: nc.plant(control.tf([1.0], [1.0, 1.0], dt=0.1)), "plant's system is discrete-time",
            "dt = 0.1", "continuous-time plants only")
    refused(lambda: nc.plant(control.ss([[1.0]], [[1.0]], [[1.0]], 0, dt=True)),
            "discrete-time (an unspecified step)")
    refused(lambda: nc.plant(control.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], [[1]])),
            "D is not zero")
    refused(lambda: nc.plant(control.ss([[0, 1], [0, 0]], [[0, 1], [1, 0]], [[1, 0]],
                                        [[0, 0]])), "plant matrix 'b'", "expected 2 × 1")
    refused(lambda: nc.plant("lagged"), "plant takes the matrices")


def test_initial_points_of_the_wrong_length_are_refused_naming_initial():
    lagged = as_plant(LAGGED, "lagged")
    refused(lambda: nc.nominal(["pd"], plant=lagged, initial=[[5.0, 0.0, 0.0], [5.0, 0.0]]),
            "malformed initial", "point 2 of 2", "it has 2 components",
            "an initial point of this plant has 3")
    refused(lambda: nc.nominal(["pd"], initial=[[5.0, 0.0, 1.0]]), "malformed initial",
            "it has 3 components", "this plant has 2")
    refused(lambda: nc.nominal(["pd"], plant=lagged, initial=[5.0, 0.0, 0.0]), "initial",
            "not one point")
    refused(lambda: nc.nominal(["pd"], plant=lagged, initial=[]), "malformed initial",
            "no initial point")
    refused(lambda: nc.nominal(["pd"], plant=lagged, initial=[[2e6, 0.0, 0.0]]),
            "malformed initial", "point 1 of 1")
    refused(lambda: nc.simulate("pd", [5.0, 0.0], plant=lagged), "q0", "it has 2 components")
    one = nc.plant([[-1.0]], [[1.0]], [[1.0]], name="one")
    refused(lambda: nc.nominal([nc.state_space([[0.0]], [[0.0]], [[0.0]], [[-1.0]])],
                               plant=one), "malformed initial", "plane of the first two",
            "'one' has 1")


def test_a_plant_mode_the_step_does_not_resolve_is_refused_naming_plant():
    fast = nc.plant([[0, 1], [-4e6, 0]], [[0], [1]], [[1, 0], [0, 1]], name="fast")
    for call in [lambda: nc.nominal(["pd"], plant=fast),
                 lambda: nc.sweep("mass", ["pd"], plant=fast),
                 lambda: nc.simulate("pd", [1.0, 0.0], plant=fast),
                 lambda: nc.margins(["pd"], tests=["mass"], plant=fast),
                 lambda: nc.montecarlo(samples=2, uncertain={"mass": "uniform:0.5:2"},
                                       controllers=["pd"], plant=fast)]:
        refused(call, "malformed plant 'fast'", "fastest mode |λ| = 2000 rad/s",
                "not resolved by the step dt = 0.001 s", "try dt ≤ 0.00025 s")
    assert nc.nominal(["pd"], plant=fast, dt=2e-4, horizon=0.5).controllers == ["pd"]


def test_a_law_reading_more_outputs_than_the_plant_has_is_refused_naming_plant():
    position = as_plant(LAGGED_POSITION, "position")
    for call in [lambda: nc.nominal(["pd"], plant=position, initial=LEAD_POINTS),
                 lambda: nc.simulate("pd", [1.0, 0.0, 0.0], plant=position),
                 lambda: nc.worst_case(uncertain={"mass": "uniform:0.5:2"}, controllers=["pd"],
                                       plant=position, initial=LEAD_POINTS)]:
        refused(call, "malformed plant 'position'", "the controller 'pd' cannot run on it")


def test_tests_that_change_the_papers_plant_are_refused_on_a_plant_of_ones_own():
    lagged = as_plant(LAGGED, "lagged")
    refused(lambda: nc.sweep("pole-real", ["pd"], plant=lagged),
            "malformed plant 'lagged'", "the pole-real test cannot run on it")
    refused(lambda: nc.sweep("appendage", ["pd"], plant=lagged),
            "malformed plant 'lagged'", "the appendage test cannot run on it")
    refused(lambda: nc.montecarlo(samples=2, uncertain={"pole_real": "uniform:-1:0"},
                                  controllers=["pd"], plant=lagged), "pole_real")


def test_a_reference_on_a_plant_that_cannot_follow_one_is_refused_naming_plant():
    # the first output is the velocity: the reference's position cannot be subtracted from it
    velocity_first = nc.plant(LAGGED.a, LAGGED.b[:, None], LAGGED.c[::-1], name="swapped")
    refused(lambda: nc.sweep("command-step", ["pd"], plant=velocity_first),
            "malformed plant 'swapped'", "reference")
    refused(lambda: nc.sweep("command-step", ["pd"], plant=as_plant(LAGGED, "lagged"),
                             initial=LAGGED_POINTS), "malformed initial",
            "follows a command from rest")


def test_uncertain_plant_entries_are_checked_against_the_plant_given():
    lagged = as_plant(LAGGED, "lagged")
    refused(lambda: nc.montecarlo(samples=2, uncertain={"plant.a[5][5]": "uniform:-2:-1"},
                                  controllers=["pd"], plant=lagged, dt=DT), "a[5][5]", "3 × 3")
    refused(lambda: nc.montecarlo(samples=2, uncertain={"plant.a[1][1]": "uniform:-2:-1"},
                                  controllers=["pd"], dt=DT), "plant.a[1][1]")
    refused(lambda: nc.margins(["pd"], keys=["plant.c[2][0]"], plant=lagged, dt=DT),
            "plant.c[2][0]")


def test_a_study_file_with_a_plant_of_python_is_refused(tmp_path):
    path = tmp_path / "mc.toml"
    path.write_text('[[controller]]\nid = "pd"\n\n[uncertain]\nmass = { uniform = [0.5, 2.0] }\n')
    refused(lambda: nc.montecarlo(path, samples=2, plant=as_plant(LAGGED, "lagged")),
            "plant is not taken with it")


def test_tuning_on_a_plant_of_other_than_two_states_is_refused_with_the_study_files_reason():
    lagged = as_plant(LAGGED, "lagged")
    refused(lambda: nc.tune("pd", plant=lagged, budget=2),
            "malformed plant 'lagged'", "20 initial conditions (q1, q2)",
            "the plant 'lagged' has 3 states: a plant of one's own is tuned on only when it "
            "has two")
    refused(lambda: nc.tune("pd", objective="integrator", plant=as_plant(UNSTABLE, "u")),
            "malformed plant 'u'", "integrator")
