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
