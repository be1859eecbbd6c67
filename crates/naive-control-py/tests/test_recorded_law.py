"""Recorded Python laws (``python_controller(..., record=True)``): the runs a law calling Python
gives, bit for bit, and a clear refusal of what a record cannot hold."""

import math

import naive_control as nc
import numpy as np
import pytest

from naive_control import _native

from python_laws import COARSE, PD, FilteredPD


class Saturated:
    """Nested saturations, a sign, a division and the cycle time: every recorded operation."""

    states = 2

    def evaluate(self, tau, xc, y):
        q1, q2 = y
        u = -nc.sat(0.8 * q1 + nc.sat(2.0 * q2, 0.4), 0.9) - 0.05 * nc.sign(q2) + 0.01 * xc[1]
        return u, (q1 / (1.0 + abs(xc[0])) - xc[0], -xc[1] + 0.001 * tau)


def recorded(law, **keywords):
    return nc.python_controller(law, record=True, **keywords)


def test_a_recorded_pd_is_the_built_in_pd_bit_for_bit():
    study = nc.nominal(["pd", recorded(PD(), name="recorded-pd")])
    builtin, mine = study.data["controllers"]
    assert builtin["points"] == mine["points"]
    study = nc.sweep("mass", ["pd", recorded(PD(), name="recorded-pd")], values=[0.5, 2.0])
    builtin, mine = study.data["controllers"]
    assert builtin["points"] == mine["points"]


@pytest.mark.parametrize("law", [FilteredPD, Saturated])
def test_a_recorded_law_gives_the_runs_of_its_evaluate(law):
    calls = nc.python_controller(law(), name="calls")
    record = recorded(law(), name="record")
    study = nc.nominal([calls, record], full_horizon=True, horizon=40.0, **COARSE)
    ours, theirs = (c["points"] for c in study.data["controllers"])
    assert ours == theirs
    a = nc.simulate(calls, q0=(-3.0, 2.0), horizon=20.0, full_horizon=True, **COARSE)
    b = nc.simulate(record, q0=(-3.0, 2.0), horizon=20.0, full_horizon=True, **COARSE)
    assert np.array_equal(a.u, b.u) and np.array_equal(a.xc, b.xc)


def test_a_position_law_is_recorded_on_the_position_alone():
    class Lead:
        states, measure = 1, "position"

        def evaluate(self, tau, xc, y):
            assert len(y) == 1
            return -2.0 * y[0] + 4.0 * xc[0], (-3.0 * xc[0] + y[0],)

    calls, record = nc.python_controller(Lead(), name="a"), recorded(Lead(), name="b")
    study = nc.nominal([calls, record], horizon=30.0, full_horizon=True, **COARSE)
    ours, theirs = (c["points"] for c in study.data["controllers"])
    assert ours == theirs


class Branching:
    states = 0

    def evaluate(self, tau, xc, y):
        return (-1.0 if y[0] > 0 else 1.0), ()


class Tanh:
    states = 0

    def evaluate(self, tau, xc, y):
        return -math.tanh(y[0]) - y[1], ()


class Squared:
    states = 0

    def evaluate(self, tau, xc, y):
        return -y[0] ** 2, ()


class Numpy:
    states = 0

    def evaluate(self, tau, xc, y):
        return float(np.dot([-1.0, -1.25], y)), ()


class Counting:
    """Depends on how often it was called: the record cannot hold that."""

    states = 0
    calls = 0

    def evaluate(self, tau, xc, y):
        self.calls += 1
        return -y[0] - 1.25 * y[1] + 1e-9 * self.calls, ()


class WrongShape:
    states = 1

    def evaluate(self, tau, xc, y):
        return -y[0], ()


@pytest.mark.parametrize("law, words", [
    (Branching, "compared an input"),
    (Tanh, "converted to a number"),
    (Squared, "raised to a power"),
    (Numpy, "converted to a number"),
    (Counting, "its evaluate gives u ="),
    (WrongShape, "returned 0 state rates; the controller has 1 states"),
])
def test_what_a_record_cannot_hold_is_refused_naming_it(law, words):
    with pytest.raises(ValueError, match="cannot be recorded") as caught:
        recorded(law())
    assert words in str(caught.value)


def test_a_law_raising_at_a_check_point_is_refused_with_its_exception():
    class Inverse:
        states = 0

        def evaluate(self, tau, xc, y):
            return -1.0 / y[1], ()  # y[1] is 0 at the first check point

    with pytest.raises(ValueError, match="its evaluate raised at tau = 0") as caught:
        recorded(Inverse())
    assert isinstance(caught.value.__cause__, ZeroDivisionError)


@pytest.mark.parametrize("nodes, outputs, words", [
    ([("tau", 0, 0, 0.0), ("add", 0, 1, 0.0)], [1], "not before it"),
    ([("measured", 2, 0, 0.0)], [0], "measures 2 numbers"),
    ([("power", 0, 0, 0.0)], [0], "unknown operation 'power'"),
    ([("tau", 0, 0, 0.0)], [0, 0], "has 1 (u and its rates)"),
    ([("tau", 0, 0, 0.0)], [3], "an output is node 3"),
    ([("tau", 0, 0, 0.0)] * 10_001, [0], "at most 10000"),
])
def test_a_malformed_record_is_refused(nodes, outputs, words):
    with pytest.raises(ValueError, match="cannot be recorded") as caught:
        _native.python_controller(PD(), "pd-x", 0, record=(nodes, outputs))
    assert words in str(caught.value)


def test_the_helpers_compute_on_numbers_as_the_record_does():
    assert nc.sat(3.0) == 1.0 and nc.sat(-3.0, 0.5) == -0.5 and nc.sat(0.25) == 0.25
    assert math.isnan(nc.sat(math.nan))
    assert (nc.sign(2.0), nc.sign(-0.1), nc.sign(0.0), nc.sign(math.nan)) == (1.0, -1.0, 0.0, 0.0)


BOX = {"mass": "uniform:0.5:2", "delay": "uniform:0.01:0.2"}


def test_a_recorded_law_runs_through_the_robustness_tools_as_the_built_in_law():
    mine = recorded(PD(), name="mine")
    ours = nc.worst_case(uncertain=BOX, controllers=[mine, "pd"], budget=14, horizon=60.0)
    assert ours.point("mine")["point"] == ours.point("pd")["point"]
    assert ours.point("mine")["nast"] == ours.point("pd")["nast"]
    sampled = nc.montecarlo(uncertain=BOX, controllers=[mine, "pd"], samples=4, horizon=60.0)
    for record in sampled["samples"]:
        a, b = record["controllers"]
        assert {**a, "id": None} == {**b, "id": None}
    gain = nc.tune(mine, objective="integrator", budget=12, **COARSE)
    assert gain["gain"] == nc.tune("pd", objective="integrator", budget=12, **COARSE)["gain"]
    assert gain.controller().integrator == gain["gain"]


def test_a_python_laws_exception_in_a_monte_carlo_is_raised_naming_it():
    class Failing:
        states = 0

        def evaluate(self, tau, xc, y):
            if tau > 1.0:
                raise ArithmeticError("out of range")
            return -y[0] - 1.25 * y[1], ()

    with pytest.raises(ArithmeticError, match="out of range") as caught:
        nc.montecarlo(uncertain=BOX, controllers=[Failing()], samples=2, horizon=20.0, dt=1e-2)
    assert "during the Monte Carlo" in " ".join(getattr(caught.value, "__notes__", []))


@pytest.mark.parametrize("call, words", [
    (lambda: nc.worst_case(), "give at least one KEY=DISTRIBUTION"),
    (lambda: nc.worst_case("studies/uncertain-mass-delay.toml", uncertain=BOX),
     "uncertain is not taken with it"),
    (lambda: nc.worst_case(uncertain={"mas": "uniform:1:2"}), "no condition key 'mas'"),
    (lambda: nc.worst_case(uncertain=BOX, set={"pd.k1": 2.0}), "overrides a study file's"),
    (lambda: nc.worst_case(uncertain=BOX, at={"mass": math.nan, "delay": 0.1}), "finite"),
    (lambda: nc.worst_case(uncertain=BOX, budget=3), "budget"),
    (lambda: nc.montecarlo(uncertain={"mass": "uniform:2:1"}, samples=3), "mass"),
    (lambda: nc.tune("pd", objective="integrator", params=["k1"]), "without params"),
    (lambda: nc.tune("pd", integrator=0.1), "only objective integrator starts from a gain"),
    (lambda: nc.tune(recorded(PD()), objective="robust"), "a law written in Python has no"),
])
def test_bad_robustness_input_is_refused(call, words):
    with pytest.raises(ValueError) as caught:
        call()
    assert words in str(caught.value)
