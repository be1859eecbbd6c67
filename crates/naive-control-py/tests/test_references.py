"""The package's results against references outside it: python-control's own simulation of
the unsaturated loop, its step-response figures and its LQR gains, and scipy's
Kolmogorov-Smirnov test of the Monte Carlo samples against the declared distributions."""

import control
import naive_control as nc
import numpy as np
import pytest
from scipy import stats

BOUND = pytest.mark.timeout(120, method="thread")
"""Each test here takes well under ten seconds; a hang fails it instead of stalling the run."""

Q0 = (0.5, 0.0)
"""Small enough that the laws below never reach the saturation |u| = 1 (asserted)."""

LOOPS = [
    # (the law, the unsaturated closed loop's matrix in the states (q1, q2, xc...))
    (lambda: nc.controller("pd", k1=1.0, k2=1.25), [[0.0, 1.0], [-1.0, -1.25]]),
    # xc' = -5 xc + 5 q2, u = -q1 - 1.2 xc: a PD whose velocity passes a first-order lag
    (
        lambda: nc.state_space([[-5.0]], [[0.0, 5.0]], [[-1.2]], [[-1.0, 0.0]], name="lagged"),
        [[0.0, 1.0, 0.0], [-1.0, 0.0, -1.2], [0.0, 5.0, -5.0]],
    ),
]


def _initial_response_error(law, closed, dt):
    """The largest difference, over the run and the loop's states, between `nc.simulate` and
    python-control's `initial_response` (the matrix exponential, exact to rounding)."""
    traj = nc.simulate(law, q0=Q0, dt=dt, horizon=20.0, full_horizon=True)
    np.testing.assert_array_equal(traj.u, traj.u_applied)
    assert np.max(np.abs(traj.u)) < 1.0
    order = len(closed)
    system = control.ss(closed, np.zeros((order, 1)), np.eye(order), np.zeros((order, 1)))
    initial = [Q0[0], Q0[1]] + [0.0] * (order - 2)
    theirs = control.initial_response(system, timepts=traj.t, initial_state=initial).states
    ours = np.vstack([traj.q1, traj.q2, traj.xc.T])
    return np.max(np.abs(ours - theirs))


@BOUND
@pytest.mark.parametrize("make, closed", LOOPS, ids=["pd", "lagged-pd"])
def test_an_unsaturated_run_is_python_controls_initial_response(make, closed):
    # RK4's global error is of order dt^4 times the solution's fifth derivative: 1e-14 to 1e-13
    # for these loops at dt = 1e-3 (the errors at the coarser steps below, divided by 16 per
    # halving). A wrong gain, sign or order of states differs by 1e-2 or more.
    assert _initial_response_error(make(), closed, 1e-3) < 1e-11
    # ... and the error is RK4's: halving the step divides it by 2^4 = 16
    coarse, fine = (_initial_response_error(make(), closed, dt) for dt in (0.02, 0.01))
    assert 13.6 < coarse / fine < 18.4, (coarse, fine)


@BOUND
def test_step_figures_are_python_controls_step_info():
    k1, k2 = 0.5, 1.0
    dt, horizon = 1e-3, 40.0
    study = nc.sweep("command-step", nc.controller("pd", k1=k1, k2=k2), dt=dt, horizon=horizon,
                     full_horizon=True)
    run = study.point("pd")["runs"][0]
    # the command k1 (r - q1) - k2 q2 is largest at the start, k1 < 1: the loop stays linear
    assert run["peak_command"] == pytest.approx(k1, abs=1e-12)
    times = np.arange(round(horizon / dt) + 1) * dt
    response = control.step_response(control.tf([k1], [1.0, k2, k1]), timepts=times).outputs
    theirs = control.step_info(response, timepts=times)
    ours = run["step_info"]
    assert set(ours) == set(theirs)
    # a time is a sample's: RK4's 1e-13 could move a threshold's crossing to the next sample
    for key in ("RiseTime", "SettlingTime", "PeakTime"):
        assert abs(ours[key] - theirs[key]) <= dt * 1.001, key
    for key in ("SettlingMin", "SettlingMax", "Overshoot", "Undershoot", "Peak",
                "SteadyStateValue"):
        assert ours[key] == pytest.approx(theirs[key], rel=1e-9, abs=1e-9), key
    assert ours["Overshoot"] > 1.0


def _augmented_lqr_gains(r, m):
    """python-control's LQR for the plant augmented with z' = q1 (conventions §4.3): state
    (z, q1, q2), Q = I3, R = r."""
    a = [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]
    b = [[0.0], [0.0], [1.0 / m]]
    gains, _, _ = control.lqr(a, b, np.eye(3), [[r]])
    return np.asarray(gains)[0]


@BOUND
@pytest.mark.parametrize("id, params", [
    ("lqg-fsf-i", {}),
    ("lqg-of-i", {}),
    ("lqg-fsf-i", {"r": 2.0, "m": 1.3}),
    ("lqg-of-i", {"r": 0.3, "m": 0.8}),
])
def test_the_integral_lqg_gains_are_python_controls_lqr_on_the_augmented_plant(id, params):
    law = nc.controller(id, **params)
    expected = _augmented_lqr_gains(law.params["r"], law.params["m"])
    # u = -(k_z z + k_1 x1 + k_2 x2) in the law's states (z, x1, x2): the command before the
    # saturation is linear in them, so the gains are the exact least-squares solution (to 1e-14
    # relative here, as two Riccati solvers agree on this well-conditioned plant)
    traj = nc.simulate(law, q0=(5.0, 0.0), horizon=10.0, full_horizon=True)
    assert traj.xc.shape[1] == 3
    gains, _, rank, _ = np.linalg.lstsq(traj.xc, -traj.u, rcond=None)
    assert rank == 3
    np.testing.assert_allclose(gains, expected, rtol=1e-11)


SAMPLES = 400

DISTRIBUTIONS = [
    # (key, the declared distribution, scipy's, the same shifted by a tenth of its range)
    ("mass", "uniform:0.5:2", stats.uniform(0.5, 1.5), stats.uniform(0.65, 1.5)),
    ("delay", "log-uniform:0.01:0.3", stats.loguniform(0.01, 0.3),
     stats.loguniform(0.01, 0.3, loc=0.029)),
    ("mass", "normal:1:0.3:0.5:2", stats.truncnorm(-0.5 / 0.3, 1.0 / 0.3, loc=1.0, scale=0.3),
     stats.truncnorm(-0.5 / 0.3, 1.0 / 0.3, loc=1.15, scale=0.3)),
]


@BOUND
@pytest.mark.parametrize("key, declared, reference, shifted", DISTRIBUTIONS,
                         ids=["uniform", "log-uniform", "normal"])
def test_monte_carlo_marginals_pass_kolmogorov_smirnov(key, declared, reference, shifted):
    # a second key, so that each marginal is checked with another drawn beside it
    other = "rate_limit" if key != "rate_limit" else "mass"
    result = nc.montecarlo(samples=SAMPLES, seed=7, controllers=["pd"], dt=1e-2, horizon=60.0,
                           uncertain={key: declared, other: "uniform:0.5:5"})
    values = np.array([record["values"][key] for record in result["samples"]])
    assert len(values) == SAMPLES
    # A Latin hypercube puts one sample in each of the N strata of the distribution's
    # probability, so the Kolmogorov-Smirnov distance to it is at most 1/N; independent draws
    # from the right distribution would be near 0.87/sqrt(N) = 0.04, and the distribution
    # shifted by a tenth of its range is 0.1 away or more.
    fit = stats.kstest(values, reference.cdf)
    assert fit.statistic <= 1.0 / SAMPLES + 1e-12
    assert fit.pvalue > 0.99
    wrong = stats.kstest(values, shifted.cdf)
    assert wrong.statistic > 10.0 / SAMPLES
    assert wrong.pvalue < 1e-3
    others = np.array([record["values"][other] for record in result["samples"]])
    assert stats.kstest(others, stats.uniform(0.5, 4.5).cdf).statistic <= 1.0 / SAMPLES + 1e-12
