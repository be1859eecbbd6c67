"""Trajectories and tables: the same runs as the studies'."""

import naive_control as nc
import numpy as np
import pytest


def test_a_simulated_run_is_the_studys_run():
    pd = nc.controller("pd")
    study = nc.nominal(pd)
    first = study.point("pd")["runs"][0]
    traj = nc.simulate(pd, q0=(first["q10"], first["q20"]))
    assert traj.run == first
    assert traj.q1[-1] == first["q1_end"] and traj.q2[-1] == first["q2_end"]
    assert len(traj.t) == len(traj.q1) == len(traj.u) == len(traj.u_applied) == traj.xc.shape[0]
    assert np.all(np.abs(traj.u_applied) <= 1.0)


def test_every_keeps_every_kth_sample_and_the_last():
    traj = nc.simulate("pd", q0=(5.0, 0.0), horizon=10.0, full_horizon=True, every=100)
    assert traj.t[0] == 0.0 and traj.t[-1] == 10.0
    assert np.allclose(np.diff(traj.t), 0.1)


def test_to_pandas_has_a_row_per_run():
    study = nc.sweep("mass", ["pd", "saturation"], values=[0.5, 2.0])
    frame = study.to_pandas()
    assert len(frame) == 2 * 2 * 20
    assert set(frame["controller"]) == {"pd", "saturation"}
    assert sorted(set(frame["value"])) == [0.5, 2.0]
    samples = nc.simulate("pd", horizon=5.0, full_horizon=True).to_pandas()
    assert list(samples.columns)[:3] == ["t", "q1", "q2"]


def test_a_tuning_is_the_command_lines(cli_json):
    ours = nc.tune("pd", budget=30, seed=3, horizon=60.0, dt=2e-3)
    theirs = cli_json("tune", "--controller", "pd", "--budget", "30", "--seed", "3",
                      "--horizon", "60", "--dt", "0.002")
    assert dict(ours) == theirs
    tuned = nc.nominal(ours.controller(), horizon=60.0, dt=2e-3)
    assert tuned.nast("pd") == ours["nast"]


def test_a_start_beyond_the_divergence_bound_is_refused_as_input():
    for q0, named in [((1e20, 0.0), "1e20"), ((0.0, -3e6), "-3e6"), ((float("nan"), 0.0), "NaN")]:
        with pytest.raises(ValueError, match="divergence bound") as refused:
            nc.simulate("pd", q0=q0)
        assert str(refused.value).startswith(f"q0 = {named} is out of range"), refused.value
    # on the bound itself a run is simulated
    assert nc.simulate("pd", q0=(1e6, 0.0), horizon=1.0).q1[0] == 1e6
