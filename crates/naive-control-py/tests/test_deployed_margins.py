"""The suite's tests of the controller as deployed (conventions §3.12) and their margins, Ts*
and bits* (§8.1), against references written from the conventions, not from the engine.

The paper's PD (``u = −k1 q1 − k2 q2``, §2.4) on the double integrator from the 20 initial
conditions of §1.3:

- **Sampled** every ``Ts`` with its command held, the loop is exact per sample: with ``u``
  constant over a period, ``q1 ← q1 + Ts q2 + Ts² u/2`` and ``q2 ← q2 + Ts u``. Between samples
  the state is that parabola, judged against the settling circle on the grid ``n·dt`` (§1.4).
  Its linear part is stable only below the Jury bound ``min(2 k2/k1, 2/k2)``.
- **Quantised** (``b``-bit converters, the measurement over ±10, the command over ±1, the law
  continuous), the loop is integrated by RK4 at ``dt`` with both converters applied at every
  stage (§3.11).

The engine's margin must settle every initial condition in the reference and its first failure
must not, and ``sweep`` must run the tests' default grids.
"""

from __future__ import annotations

import math

import naive_control as nc
import numpy as np
import pytest

BOUND = pytest.mark.timeout(300, method="thread")

K1, K2 = 1.0, 1.25
DT = 1e-3
HORIZON = 200.0
QUANTISED_HORIZON = 60.0
"""The quantised loop's reference takes every RK4 step in Python: a shorter horizon (the PD
settles within 25 s) keeps it to seconds."""
RADIUS = 0.01
LATE_FRACTION = 0.9
POINTS = np.array([[5 * math.cos(math.radians(18 * k)), 5 * math.sin(math.radians(18 * k))]
                   for k in range(10)])
POINTS = np.vstack([POINTS, -POINTS])


def _settles(last_outside: np.ndarray, inside_at_end: np.ndarray, horizon: float) -> bool:
    return bool(np.all(inside_at_end) and np.all(last_outside <= LATE_FRACTION * horizon))


def sampled_pd_settles(period: float) -> bool:
    """Whether every initial condition settles under the PD sampled every ``period``: exact
    per period, the state within a period judged on the grid ``n·dt``."""
    q1, q2 = POINTS[:, 0].copy(), POINTS[:, 1].copy()
    last_outside = np.zeros(len(q1))
    t = 0.0
    steps = max(1, round(period / DT))
    tau = np.arange(1, steps + 1) * (period / steps)
    while True:
        span = tau[tau <= HORIZON - t + 1e-9]
        if span.size == 0:
            break
        u = np.clip(-K1 * q1 - K2 * q2, -1.0, 1.0)
        p1 = q1[:, None] + q2[:, None] * span + 0.5 * u[:, None] * span**2
        p2 = q2[:, None] + u[:, None] * span
        outside = np.hypot(p1, p2) > RADIUS
        for i in np.flatnonzero(outside.any(axis=1)):
            last_outside[i] = t + span[np.flatnonzero(outside[i])[-1]]
        q1, q2 = p1[:, -1], p2[:, -1]
        t += span[-1]
        if np.any(np.hypot(q1, q2) > 1e6):
            return False
    return _settles(last_outside, np.hypot(q1, q2) <= RADIUS, HORIZON)


def _quantise(value: np.ndarray, bits: int, full_scale: float) -> np.ndarray:
    quantum = 2.0 * full_scale / 2.0**bits
    scaled = value / quantum
    return np.clip(np.sign(scaled) * np.floor(np.abs(scaled) + 0.5) * quantum,
                   -full_scale, full_scale)


def quantised_pd_settles(bits: int) -> bool:
    """Whether every initial condition settles under the continuous PD with ``bits``-bit
    converters (±10 in, ±1 out), by RK4 at ``DT`` with both converters at every stage. The
    mirror pairs are the same runs negated, so the first ten points stand for all twenty."""
    x = POINTS[:10].T.copy()

    def rate(state):
        y = _quantise(state, bits, 10.0)
        u = np.clip(_quantise(-K1 * y[0] - K2 * y[1], bits, 1.0), -1.0, 1.0)
        return np.vstack([state[1], u])

    steps = round(QUANTISED_HORIZON / DT)
    last_outside = np.zeros(x.shape[1])
    for n in range(steps):
        k1 = rate(x)
        k2 = rate(x + DT / 2 * k1)
        k3 = rate(x + DT / 2 * k2)
        k4 = rate(x + DT * k3)
        x = x + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        outside = np.hypot(x[0], x[1]) > RADIUS
        last_outside[outside] = (n + 1) * DT
    return _settles(last_outside, np.hypot(x[0], x[1]) <= RADIUS, QUANTISED_HORIZON)


def _margin(test: str, **settings) -> dict:
    found = nc.margins(["pd"], tests=[test], **settings)
    (margin,) = found["controllers"][0]["margins"]
    assert margin["bound"] == "found", margin
    return margin


@BOUND
def test_the_sampled_pd_loses_settling_where_the_exact_sampled_loop_does():
    margin = _margin("sample-period")
    ts, failure = margin["margin"], margin["first_failure"]
    assert margin["side"]["label"] == "Ts*"
    # bisected to 1 %, from the step up
    assert margin["searched"][0] == DT and failure - ts <= 0.01 * ts + 1e-12
    jury = min(2 * K2 / K1, 2 / K2)
    assert ts < jury, (ts, jury)
    assert sampled_pd_settles(ts), ts
    assert not sampled_pd_settles(failure), failure


@BOUND
def test_the_quantised_pd_needs_the_bits_the_rk4_reference_needs():
    margin = _margin("quantization", horizon=QUANTISED_HORIZON)
    bits, failure = margin["margin"], margin["first_failure"]
    assert margin["side"]["label"] == "bits*"
    assert bits == int(bits) and failure == bits - 1, margin
    assert quantised_pd_settles(int(bits)), bits
    assert not quantised_pd_settles(int(failure)), failure


@BOUND
def test_the_deployed_tests_sweep_their_default_grids():
    periods = nc.sweep("sample-period", ["pd"])
    values = [point["value"] for point in periods["controllers"][0]["points"]]
    assert values == [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]
    coarse = nc.sweep("sample-period", ["pd"], dt=0.01, horizon=60.0)
    assert coarse["controllers"][0]["points"][0]["value"] == 0.01
    bits = nc.sweep("quantization", ["pd"])
    values = [point["value"] for point in bits["controllers"][0]["points"]]
    assert values == [6, 8, 10, 12, 14, 16]
    settled = [point["settled"] for point in bits["controllers"][0]["points"]]
    assert settled[-1] == 20
