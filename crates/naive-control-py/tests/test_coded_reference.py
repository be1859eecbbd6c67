"""The reference for plants written in code (``coded_reference.py``) checked alone, without the
engine: on linear rates against ``plant_reference.simulate`` (the matrices' reference, itself
checked against closed forms in ``test_plants.py``) per initial condition to 1e-12 s, and on
nonlinear rates against scipy's adaptive integration (DOP853 at 1e-12) of the same equations,
energy included, and RK4's order in the step.

This file imports neither ``naive_control`` nor anything that does, so it runs before the
package is built.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, optimize

import coded_reference as coded
import plant_reference as linear
from plant_reference import Law

EXACT = 1e-12
"""Seconds (and energy units): the two references take the same RK4 steps on the same grid and
differ only in the order of a rate's terms, a few units in the last place of the states."""

LAGGED = linear.Plant.of([[0, 1, 0], [0, 0, 1], [0, 0, -10]], [[0], [0], [10]],
                         [[1, 0, 0], [0, 1, 0]])
UNSTABLE = linear.Plant.of([[0, 1], [2, 0]], [[0], [1]], [[1, 0], [0, 1]])
CHAIN = linear.Plant.of(
    [[0, 1, 0, 0, 0, 0], [-2, -0.2, 2, 0.2, 0, 0], [0, 0, 0, 1, 0, 0],
     [2, 0.2, -4, -0.4, 2, 0.2], [0, 0, 0, 0, 0, 1], [0, 0, 2, 0.2, -2, -0.2]],
    [[0], [1], [0], [0], [0], [0]],
    [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 0, 0, 1, 0]],
    settle=[0, 1],
)
DECAY = linear.Plant.of([[-1.0]], [[0.0]], [[1.0]])
FILTERED_PD = Law.of([[-5.0]], [[0.0, 5.0]], [[-1.2]], [[-1.0, 0.0]])
STIFF_FILTERED_PD = Law.of([[-5.0]], [[0.0, 5.0]], [[-3.0]], [[-5.0, 0.0]])
CHAIN_LAW = Law.of([[-5.0, 0.0], [0.0, -5.0]], [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0]],
                   [[-1.0, -1.25]], [[0.0, 0.0, -0.1]])


def as_coded(plant: linear.Plant) -> coded.CodedPlant:
    """The linear plant's rates written as code, its ``C`` and settled states; nominal mass."""
    return coded.CodedPlant.of(coded.linear_rates(plant.a, plant.b), plant.c, plant.settle)


CASES = [
    # (plant, law, masses, points, horizon, dt, outcomes the batch must show)
    (LAGGED, Law.pd(1.0, 1.25), [1.0, 0.5, 2.0],
     [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [-3.0, 2.0, 0.5], [0.003, 0.0, 0.001]], 40.0, 0.01,
     {"settled", "not_settled"}),
    (LAGGED, FILTERED_PD, [1.0, 4.0], [[5.0, 0.0, 0.0], [1.0, -1.0, -2.0]], 30.0, 0.01,
     {"settled", "not_settled"}),
    (UNSTABLE, STIFF_FILTERED_PD, [1.0],
     [[0.2, 0.0], [0.3, -0.2], [0.6, 0.0], [1.0, 0.5], [-0.4, 0.1]], 30.0, 0.01,
     {"settled", "diverged"}),
    (CHAIN, CHAIN_LAW, [1.0], [[1.0, 0.0, -0.5, 0.0, 0.2, 0.0], [0.0, 2.0, 0.0, 0.0, 0.0, 0.0]],
     60.0, 0.01, None),
    (DECAY, Law.static([0.0]), [1.0], [[1.0], [0.005]], 5.0, 0.01, {"settled", "not_settled"}),
    (LAGGED, Law.pd(1.0, 1.25), [1.0], [[2.0, 0.0, 0.0], [0.0, -1.0, 0.0]], 12.345, 1e-3,
     {"settled"}),
]


@pytest.mark.parametrize("plant, law, masses, points, horizon, dt, outcomes", CASES,
                         ids=["lagged-pd-mass", "lagged-filtered-late", "unstable-diverges",
                              "chain-settle-subset", "decay-late-and-inside",
                              "lagged-short-last-step"])
def test_on_linear_rates_the_reference_is_the_matrices_reference(plant, law, masses, points,
                                                                 horizon, dt, outcomes):
    points = np.asarray(points, dtype=float)
    tiled = np.tile(points, (len(masses), 1))
    plant_as_code = as_coded(plant)
    ours = coded.simulate([(plant_as_code.with_mass(m), law) for m in masses for _ in points],
                          tiled, dt, horizon, record=True)
    theirs = linear.simulate([(plant.with_mass(m), law) for m in masses for _ in points],
                             tiled, dt, horizon, record=True)
    if outcomes is not None:
        assert set(theirs.outcome.tolist()) == outcomes
    np.testing.assert_array_equal(ours.outcome, theirs.outcome)
    for field in ("ast", "energy", "diverged_at"):
        a, b = getattr(ours, field), getattr(theirs, field)
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
        assert np.all(np.abs(a[~np.isnan(a)] - b[~np.isnan(b)]) <= EXACT), (field, a, b)
    np.testing.assert_array_equal(ours.t, theirs.t)
    # the trajectories themselves, where finite (a diverged run overflows at last)
    finite = np.isfinite(theirs.z) & (np.abs(theirs.z) < 1e6)
    scale = np.maximum(1.0, np.abs(theirs.z))
    assert np.all(np.abs(ours.z - theirs.z)[finite] <= 1e-12 * scale[finite])
    rows = finite[:, :, 0]
    assert np.all(np.abs(ours.f[rows] - theirs.f[rows]) <= 1e-12 * scale[:, :, 0][rows])


# ---------------------------------------------------------------------------------------------
# Nonlinear rates against scipy


def pendulum(x, f):
    """θ'' = −sin θ − 0.2 θ' + f, on columns."""
    theta, omega = x
    return (omega, -np.sin(theta) - 0.2 * omega + f)


PENDULUM = coded.CodedPlant.of(pendulum, np.eye(2))


@pytest.mark.parametrize("mass", [1.0, 2.0])
def test_on_a_pendulum_the_reference_is_scipys_adaptive_integration(mass):
    # PD (2, 2) from θ = 2.5: the command saturates for seconds (RK4 steps across its corners
    # with a local error of order dt³), then the loop decays; with mass 2 the force is halved
    k1, k2, x0, horizon, dt = 2.0, 2.0, [2.5, 0.0], 30.0, 1e-3
    runs = coded.runs_of(PENDULUM.with_mass(mass), Law.pd(k1, k2), [x0], dt, horizon,
                         record=True)
    assert np.mean(np.abs(runs.f[:, 0]) == 1.0) > 0.02

    def rate(_, s):
        theta, omega, _energy = s
        f = min(1.0, max(-1.0, -k1 * theta - k2 * omega))
        return [omega, -math.sin(theta) - 0.2 * omega + f / mass, f * f]

    exact = integrate.solve_ivp(rate, (0.0, horizon), x0 + [0.0], method="DOP853", rtol=1e-12,
                                atol=1e-12, t_eval=runs.t[::100], dense_output=True)
    assert exact.success
    assert np.max(np.abs(exact.y[:2].T - runs.z[::100, 0])) < 1e-6

    def outside(t):
        return float(np.linalg.norm(exact.sol(t)[:2])) - coded.SETTLE_RADIUS

    fine = np.linspace(0.0, horizon, 30001)
    sign = np.array([outside(t) for t in fine]) > 0
    last = np.flatnonzero(sign)[-1]
    crossing = optimize.brentq(outside, fine[last], fine[last + 1], xtol=1e-14)
    assert runs.outcome[0] == "settled"
    assert abs(runs.ast[0] - crossing) < 1e-5, (runs.ast[0], crossing)
    assert abs(runs.energy[0] - exact.sol(crossing)[2]) < 1e-5


def duffing(x, f):
    """q'' = −q − 0.5 q³ + f, on columns (arithmetic only, as a Python plant writes it)."""
    q, v = x
    return (v, -q - 0.5 * q * q * q + f)


DUFFING = coded.CodedPlant.of(duffing, np.eye(2))


def test_the_reference_is_fourth_order_in_the_step_on_a_duffing_loop():
    # unsaturated (|u| < 1 throughout, asserted): the rates are smooth and RK4's global error
    # falls as dt⁴, against DOP853 at 1e-13
    law, x0, horizon = Law.pd(0.5, 1.0), [0.6, 0.0], 10.0

    def rate(_, s):
        q, v = s
        return [v, -q - 0.5 * q**3 - 0.5 * q - 1.0 * v]

    exact = integrate.solve_ivp(rate, (0.0, horizon), x0, method="DOP853", rtol=1e-13,
                                atol=1e-13, dense_output=True)
    errors = []
    for dt in (0.04, 0.02):
        runs = coded.runs_of(DUFFING, law, [x0], dt, horizon, record=True)
        assert np.max(np.abs(runs.f)) < 1.0
        errors.append(np.max(np.abs(exact.sol(runs.t).T - runs.z[:, 0])))
    assert errors[0] < 1e-6
    assert 12.0 < errors[0] / errors[1] < 20.0, errors


def test_the_reference_of_an_odd_plant_mirrors_bit_for_bit():
    points = coded.circle(2.0, 8, order=2)
    runs = coded.runs_of(DUFFING, FILTERED_PD, points, 0.01, 20.0, record=True)
    np.testing.assert_array_equal(runs.z[:, 4:], -runs.z[:, :4] + 0.0)
    np.testing.assert_array_equal(runs.ast[4:], runs.ast[:4])
