"""Controllers written in Python: the same results as the engine's laws, and their
exceptions raised again, naming the run. A coarse step keeps these runs short: a Python law is
called once per run and RK4 stage."""

import naive_control as nc
import pytest

from python_laws import COARSE, PD, FilteredPD


def test_a_python_pd_is_the_built_in_pd_bit_for_bit():
    study = nc.nominal(["pd", nc.python_controller(PD(), name="python-pd")], **COARSE)
    builtin, python = study.data["controllers"]
    assert python["id"] == "python-pd"
    assert builtin["points"] == python["points"]


class OddPD(PD):
    odd = True


def test_an_odd_python_pd_is_mirrored_as_the_built_in_pd():
    study = nc.nominal(["pd", nc.python_controller(OddPD(), name="odd-pd")], **COARSE)
    builtin, python = study.data["controllers"]
    assert builtin["points"] == python["points"]


def test_a_python_pd_in_a_sweep_is_the_built_in_one():
    study = nc.sweep("mass", ["pd", nc.python_controller(PD(), name="python-pd")],
                     values=[0.5, 2.0], horizon=80.0, **COARSE)
    builtin, python = study.data["controllers"]
    assert builtin["points"] == python["points"]


def test_a_python_law_with_states_settles_as_its_matrices():
    matrices = nc.state_space([[-5.0]], [[0.0, 5.0]], [[-1.2]], [[-1.0, 0.0]], name="filtered")
    study = nc.nominal([matrices, nc.python_controller(FilteredPD(), name="python-filtered")],
                       **COARSE)
    ours, theirs = (c["points"][0] for c in study.data["controllers"])
    assert [r["ast"] for r in ours["runs"]] == [r["ast"] for r in theirs["runs"]]
    assert ours["nast"] == theirs["nast"] is not None
    traj = nc.simulate(nc.python_controller(FilteredPD()), horizon=30.0, full_horizon=True,
                       **COARSE)
    assert traj.xc.shape == (len(traj.t), 1)


def test_an_object_with_evaluate_is_taken_as_it_is():
    study = nc.nominal(PD(), horizon=5.0, **COARSE)
    assert study.controllers == ["PD"]


class Failing:
    """Fails in one run only, the one from (5, 0), wherever the runs are scheduled."""

    states = 0
    active = True

    def evaluate(self, tau, xc, y):
        if self.active and tau == 0.0 and y == (5.0, 0.0):
            raise ZeroDivisionError("a deliberate failure")
        return -y[0] - 1.25 * y[1], ()


def test_an_exception_in_evaluate_is_raised_naming_the_run():
    failing = Failing()
    law = nc.python_controller(failing, name="failing")
    with pytest.raises(ZeroDivisionError, match="a deliberate failure") as raised:
        nc.nominal(law, **COARSE)
    notes = " ".join(getattr(raised.value, "__notes__", [])) or str(raised.value.__cause__)
    assert "'failing'" in notes and "first measurement was (5, 0)" in notes
    assert "nominal study" in notes
    # the next study starts clean: the law, no longer failing, settles as the built-in PD
    failing.active = False
    study = nc.nominal(["pd", law], **COARSE)
    assert study.nast("failing") == study.nast("pd") is not None


class WrongShape:
    states = 1

    def evaluate(self, tau, xc, y):
        return 0.0, (1.0, 2.0)


def test_a_wrong_answer_raises_value_error():
    with pytest.raises(ValueError, match="2 state rates; the controller has 1"):
        nc.nominal(nc.python_controller(WrongShape()), horizon=1.0)
    with pytest.raises(ValueError, match="evaluate"):
        nc.python_controller(object(), name="nothing", states=0)
    with pytest.raises(ValueError, match="states"):
        nc.python_controller(PD(), states=99)


def test_an_exception_in_a_margin_search_is_raised():
    failing = Failing()
    with pytest.raises(ZeroDivisionError) as raised:
        nc.margins(nc.python_controller(failing, name="failing"), tests=["mass"], tol=0.2,
                   **COARSE)
    notes = " ".join(getattr(raised.value, "__notes__", [])) or str(raised.value.__cause__)
    assert "during the margins" in notes


def test_a_python_law_is_called_only_for_the_runs_still_going():
    class CountingPD(PD):
        calls = 0

        def evaluate(self, tau, xc, y):
            CountingPD.calls += 1
            return super().evaluate(tau, xc, y)

    study = nc.nominal(nc.python_controller(CountingPD(), name="counted"), **COARSE)
    steps = [run["steps"] for run in study.runs()]
    assert len(set(steps)) > 1, "the runs end at different times"
    assert CountingPD.calls == 4 * sum(steps)  # one call per run and RK4 stage
