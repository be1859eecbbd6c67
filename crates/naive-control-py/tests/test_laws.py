"""Laws of one's own: matrices, transfer functions and python-control systems."""

import control
import naive_control as nc
import numpy as np
import pytest


def test_a_pd_as_matrices_settles_as_the_built_in_pd():
    k1, k2 = 1.0, 1.25
    builtin = nc.controller("pd", k1=k1, k2=k2)
    matrices = nc.state_space(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[-k1, -k2]],
                              name="pd-matrices")
    study = nc.nominal([builtin, matrices])
    assert study.nast("pd-matrices") == pytest.approx(study.nast("pd"), rel=1e-12)


def test_a_python_control_state_space_round_trips():
    a = [[-5.0]]
    b = [[0.0, 5.0]]
    c = [[-1.2]]
    d = [[-1.0, 0.0]]
    system = control.ss(a, b, c, d)
    law = nc.state_space(system, name="filtered")
    assert law.params == {"a[0][0]": -5.0, "b[0][0]": 0.0, "b[0][1]": 5.0, "c[0][0]": -1.2,
                          "d[0][0]": -1.0, "d[0][1]": 0.0}
    from_lists = nc.state_space(a, b, c, d, name="filtered-lists")
    study = nc.nominal([law, from_lists])
    assert study.nast("filtered") == study.nast("filtered-lists")
    assert study.nast("filtered") is not None
    back = control.ss(*law.matrices())
    for ours, theirs in zip((back.A, back.B, back.C, back.D), (system.A, system.B, system.C, system.D)):
        np.testing.assert_array_equal(ours, theirs)


def test_a_python_control_transfer_function_is_a_position_law():
    lead = control.tf([-2.0, -1.0], [0.2, 1.0])
    from_control = nc.state_space(lead, name="lead")
    direct = nc.transfer_function([-2.0, -1.0], [0.2, 1.0], name="lead-direct")
    study = nc.nominal([from_control, direct], horizon=60.0)
    assert study.data["controllers"][0]["points"] == study.data["controllers"][1]["points"]


def test_bad_laws_raise_value_error():
    with pytest.raises(ValueError, match="b"):
        nc.state_space([[0.0]], [[1.0]], [[1.0]], [[-1.0, -1.0]])
    with pytest.raises(ValueError, match="built-in"):
        nc.state_space([[0.0]], [[0.0, 1.0]], [[1.0]], [[-1.0, -1.0]], name="pd")
    with pytest.raises(ValueError, match="finite"):
        nc.state_space([[np.nan]], [[0.0, 1.0]], [[1.0]], [[-1.0, -1.0]])
    with pytest.raises(ValueError, match="measure"):
        nc.state_space([[0.0]], [[0.0, 1.0]], [[1.0]], [[-1.0, -1.0]], measure="velocity")
    with pytest.raises(ValueError):
        nc.controller("pd", k9=1.0)


BOUND = pytest.mark.timeout(60, method="thread")
"""Refusals come before any work: a hang fails the test instead of stalling the run."""

LAGGED = ([[-5.0]], [[0.0, 5.0]], [[-1.2]], [[-1.0, 0.0]])


@BOUND
def test_a_python_control_systems_own_name_names_the_law():
    named = control.ss(*LAGGED, name="lagged")
    assert nc.state_space(named).name == "lagged"
    assert nc.state_space(control.tf([-2.0, -1.0], [0.2, 1.0], name="lead")).name == "lead"
    assert nc.state_space(named, name="chosen").name == "chosen"
    # python-control's generic names, and those it derives from them, are not the maker's
    generic = control.ss(*LAGGED)
    assert generic.name.startswith("sys[")
    assert nc.state_space(generic).name == "mine"
    assert nc.state_space(generic.copy()).name == "mine"
    assert nc.state_space(control.tf([-2.0, -1.0], [0.2, 1.0])).name == "mine"
    # the name is judged as any law's
    with pytest.raises(ValueError, match="'pd' is a built-in"):
        nc.state_space(control.ss(*LAGGED, name="pd"))


class _PD:
    states = 0

    def evaluate(self, tau, xc, y):
        return -y[0] - 1.25 * y[1], ()


@BOUND
def test_two_laws_of_one_name_are_refused_by_every_study():
    first = nc.state_space(control.ss(*LAGGED))
    second = nc.transfer_function([-2.0, -1.0], [0.2, 1.0])
    assert first.name == second.name == "mine"
    twice = [first, "pd", second]
    mass = {"mass": "uniform:0.5:2"}
    calls = {
        "nominal": lambda laws: nc.nominal(laws),
        "sweep": lambda laws: nc.sweep("mass", laws, values=[1.0]),
        "margins": lambda laws: nc.margins(laws, tests=["mass"]),
        "montecarlo": lambda laws: nc.montecarlo(samples=4, uncertain=mass, controllers=laws),
        "worst_case": lambda laws: nc.worst_case(uncertain=mass, controllers=laws),
    }
    for what, call in calls.items():
        with pytest.raises(ValueError, match=r"controllers 1 and 3 are both named 'mine'.*name="):
            call(twice)
        with pytest.raises(ValueError, match="both the built-in 'pd'.*study of its own"):
            call(["pd", nc.controller("pd", k1=2.0)])
    with pytest.raises(ValueError, match="both named '_PD'"):
        nc.nominal([_PD(), _PD()])
    # the engine refuses them too, when the package's own check is passed by
    laws = [first, second]
    engine = {
        "nominal": lambda: nc._native.nominal(laws),
        "sweep": lambda: nc._native.sweep("mass", laws, values=[1.0]),
        "margins": lambda: nc._native.margins(laws, tests=["mass"]),
        "montecarlo": lambda: nc._native.montecarlo(None, 4, uncertain=["mass=uniform:0.5:2"],
                                                    controllers=laws),
        "worst_case": lambda: nc._native.worst_case(None, uncertain=["mass=uniform:0.5:2"],
                                                    controllers=laws),
    }
    for what, call in engine.items():
        with pytest.raises(ValueError, match="controllers 1 and 2 are both named 'mine'"):
            call()
    # one of each name runs
    named = nc.state_space(control.ss(*LAGGED), name="lagged")
    assert nc.nominal([named, second], horizon=60.0).controllers == ["lagged", "mine"]


@BOUND
@pytest.mark.parametrize("system,dt", [
    (control.tf([1.0], [1.0, -0.5], 0.1), 0.1),
    (control.ss([[0.5]], [[0.0, 1.0]], [[1.0]], [[-1.0, -1.0]], 0.01), 0.01),
    (control.sample_system(control.tf([-2.0, -1.0], [0.2, 1.0]), 0.05), 0.05),
], ids=["tf", "ss", "sampled"])
def test_a_discrete_time_system_is_a_law_of_its_period(system, dt):
    law = nc.state_space(system)
    assert law.params["dt"] == dt
    with pytest.raises(ValueError, match="differs from the system's own dt"):
        nc.state_space(system, dt=2 * dt)


def test_a_discrete_time_system_of_unspecified_step_is_refused():
    with pytest.raises(ValueError, match="discrete-time with dt = True: give its sample period"):
        nc.state_space(control.tf([1.0], [1.0, -0.5], True))


@BOUND
def test_a_system_of_unspecified_timebase_is_taken_as_continuous():
    open_timebase = control.ss(*LAGGED, dt=None)
    assert open_timebase.dt is None
    law = nc.state_space(open_timebase, name="open")
    continuous = nc.state_space(*LAGGED, name="continuous")
    assert law.params == continuous.params
