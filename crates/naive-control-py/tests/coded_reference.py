"""An independent reference for the engine's runs on a plant written in code (a Python plant),
written from ``docs/conventions.md`` and not from the engine's code:

    x'  = g(x, f / m),            y = C x,        f = sat₁(u)          (§1.1, §1.10)
    xc' = Al xc + Bl y,           u = Cl xc + Dl y                     (§2.16; PD §2.4)

with ``g`` any (nonlinear) function of the plant state and the input, integrated by the
classical fourth-order Runge-Kutta method with a fixed step on the joint state ``(x, xc)`` and
the energy ``∫ f² dt`` (§1.2, §1.5; ``f`` is the applied ``sat₁(u)``, before the division by
the mass), judged by the settling rule of §1.4 (the interpolated last inward crossing of the
settling circle, settled only if inside at the end and entered before the late fraction of the
horizon) and the divergence rule of §1.6 (a whole plant state norm above 1e6, or anything not
finite, after a step).

``g`` is called on columns: ``g(x, f)`` with ``x`` a tuple of the ``n`` state columns, each a
numpy array with one entry per run, and ``f`` one such array; it returns ``n`` columns (an entry
may be a number, broadcast to every run). A plant object whose ``derivative`` uses only
arithmetic works unchanged on columns, so the same object can be given to the engine and here.

Every run of a batch advances side by side as one row of numpy arrays; each row may have a law
and a mass of its own (a sweep's points or a Monte Carlo's samples run in one batch), all rows
sharing ``g``, ``C`` and the settled states.

From ``plant_reference`` this takes only what does not depend on the plant's rates: the grid,
the saturation, the constants of the rules, the law's matrices, the circle and the result
type. The judging of a run (§1.4-§1.6) is written here again as a function of the recorded
states, because ``plant_reference.simulate`` does it inline; the two are compared on linear
plants (``test_coded_reference.py``), which checks this module's rates and rules together.
"""

from __future__ import annotations

import dataclasses
from typing import Callable, Sequence

import numpy as np

from plant_reference import (DIVERGENCE_BOUND, LATE_FRACTION, SETTLE_RADIUS, Law, Runs, circle,
                             grid, sat)

__all__ = ["CodedPlant", "Law", "Runs", "circle", "judge", "linear_rates", "runs_of",
           "simulate", "SETTLE_RADIUS"]

Rates = Callable[[tuple, np.ndarray], Sequence]


@dataclasses.dataclass(frozen=True)
class CodedPlant:
    """``x' = g(x, f / mass)``, ``y = C x``; settling judged on the norm of the states
    ``settle`` names (every state when None)."""

    g: Rates
    c: np.ndarray
    settle: tuple[int, ...] | None = None
    mass: float = 1.0

    @staticmethod
    def of(g: Rates, c, settle=None, mass: float = 1.0) -> "CodedPlant":
        """A plant of rates ``g`` (on columns, see the module) and output matrix ``c``
        (p × n, nested lists or an array)."""
        c = np.atleast_2d(np.array(c, dtype=float))
        return CodedPlant(g, c, None if settle is None else tuple(settle), float(mass))

    @property
    def order(self) -> int:
        """The number of plant states, the columns of ``C``."""
        return self.c.shape[1]

    @property
    def outputs(self) -> int:
        """The number of outputs, the rows of ``C``."""
        return self.c.shape[0]

    @property
    def settled_states(self) -> list[int]:
        """The indices of the states whose norm is judged."""
        return list(range(self.order)) if self.settle is None else list(self.settle)

    def with_mass(self, mass: float) -> "CodedPlant":
        """This plant with the true mass ``mass``, which divides the input."""
        return dataclasses.replace(self, mass=float(mass))


def linear_rates(a, b) -> Rates:
    """The rates ``A x + B f`` of a linear plant, written on columns (for the validation
    against ``plant_reference`` only)."""
    a = np.array(a, dtype=float)
    b = np.array(b, dtype=float).reshape(-1)

    def g(x, f):
        return [sum(a[i, j] * x[j] for j in range(len(x)) if a[i, j] != 0.0) + b[i] * f
                for i in range(len(x))]

    return g


def _plant_rates(g: Rates, x: np.ndarray, force: np.ndarray) -> np.ndarray:
    """``g`` on the rows of ``x`` (runs × n) and the inputs ``force``: runs × n."""
    runs, n = x.shape
    columns = g(tuple(x[:, i] for i in range(n)), force)
    columns = list(columns)
    assert len(columns) == n, f"g gives {len(columns)} rates for {n} states"
    return np.stack([np.broadcast_to(np.asarray(c, dtype=float), (runs,)) for c in columns],
                    axis=1)


def judge(times: np.ndarray, states: np.ndarray, energies: np.ndarray, order: int,
          settle: Sequence[int], horizon: float, settle_radius: float = SETTLE_RADIUS) -> Runs:
    """The outcome, AST, energy and divergence time of each run from its joint states at the
    grid points ``times`` (``states``: points × runs × joint states, the plant's ``order``
    first; ``energies``: points × runs): §1.4-§1.6 with the whole horizon simulated."""
    steps = len(times) - 1
    runs = states.shape[1]
    settle = list(settle)
    with np.errstate(over="ignore", invalid="ignore"):
        plant_norm = np.sqrt(np.sum(states[:, :, :order] ** 2, axis=2))
        radius = np.sqrt(np.sum(states[:, :, settle] ** 2, axis=2))
    # §1.6: after a step, any integrated quantity not finite or the whole plant state beyond
    # the bound (the start is refused there by the engine, and never is here)
    bad = ~np.all(np.isfinite(states), axis=2) | ~np.isfinite(energies)
    bad |= ~(plant_norm <= DIVERGENCE_BOUND)
    diverged = np.any(bad, axis=0)
    diverged_at = np.where(diverged, times[np.argmax(bad, axis=0)], np.nan)
    # §1.4: the last inward crossing, interpolated linearly in the norm between the last grid
    # point outside and the next one; 0 for a run never outside
    inside = radius <= settle_radius
    ever_outside = np.any(~inside, axis=0)
    last_out = np.where(ever_outside, steps - np.argmax(~inside[::-1], axis=0), 0)
    rows = np.arange(runs)
    j = np.clip(last_out, 0, max(steps - 1, 0))
    before, after = radius[j, rows], radius[np.minimum(j + 1, steps), rows]
    with np.errstate(invalid="ignore", divide="ignore"):
        fraction = (before - settle_radius) / (before - after)
        t0, t1 = times[j], times[np.minimum(j + 1, steps)]
        e0, e1 = energies[j, rows], energies[np.minimum(j + 1, steps), rows]
        crossing = t0 + fraction * (t1 - t0)
        crossing_energy = e0 + fraction * (e1 - e0)
    ast = np.where(ever_outside, crossing, 0.0)
    ast_energy = np.where(ever_outside, crossing_energy, 0.0)
    settled = ~diverged & inside[-1] & (ast <= LATE_FRACTION * horizon)
    outcome = np.where(diverged, "diverged", np.where(settled, "settled", "not_settled"))
    return Runs(outcome=outcome, ast=np.where(settled, ast, np.nan),
                energy=np.where(settled, ast_energy, np.nan), diverged_at=diverged_at)


def simulate(loops: Sequence[tuple[CodedPlant, Law]], initial, dt: float, horizon: float,
             settle_radius: float = SETTLE_RADIUS, record: bool = False) -> Runs:
    """The runs of ``loops[r]`` (a plant and a law) from the plant state ``initial[r]``, the
    law's states at zero (§2.2), by RK4 at the step ``dt`` to ``horizon``. The plants of a
    batch share ``g``, ``C`` and the settled states (their masses may differ); the laws have
    one order and read every output."""
    initial = np.atleast_2d(np.asarray(initial, dtype=float))
    runs = len(loops)
    plant0, law0 = loops[0]
    g, c, n, k = plant0.g, plant0.c, plant0.order, law0.order
    assert initial.shape == (runs, n), f"one initial state of {n} entries per run"
    settle = plant0.settled_states
    for plant, law in loops:
        assert plant.g is g and np.array_equal(plant.c, c)
        assert plant.settled_states == settle and law.order == k
        assert law.d.size == plant.outputs, "the law reads every output of the plant"
    mass = np.array([plant.mass for plant, _ in loops])
    law_a = np.stack([law.a for _, law in loops])            # runs × k × k
    law_b = np.stack([law.b for _, law in loops])            # runs × k × p
    law_c = np.stack([law.c for _, law in loops])            # runs × k
    law_d = np.stack([law.d for _, law in loops])            # runs × p

    def rates(z):
        x, xc = z[:, :n], z[:, n:]
        y = x @ c.T                                          # runs × p
        u = np.sum(law_c * xc, axis=1) + np.sum(law_d * y, axis=1)
        f = sat(u)
        dx = _plant_rates(g, x, f / mass)
        dxc = np.einsum("rij,rj->ri", law_a, xc) + np.einsum("rij,rj->ri", law_b, y)
        return np.concatenate([dx, dxc], axis=1), f

    times = grid(dt, horizon)
    z = np.zeros((runs, n + k))
    z[:, :n] = initial
    energy = np.zeros(runs)
    states, energies, inputs = [z], [energy], []
    # a diverged run's row overflows at last, touching no other row; it is judged at its first
    # step beyond the bound
    with np.errstate(all="ignore"):
        for step in range(len(times) - 1):
            h = times[step + 1] - times[step]
            k1, f1 = rates(z)
            k2, f2 = rates(z + h / 2 * k1)
            k3, f3 = rates(z + h / 2 * k2)
            k4, f4 = rates(z + h * k3)
            z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            energy = energy + h / 6 * (f1**2 + 2 * f2**2 + 2 * f3**2 + f4**2)
            states.append(z)
            energies.append(energy)
            inputs.append(f1)
        inputs.append(rates(z)[1])
    states = np.stack(states)
    energies = np.stack(energies)
    result = judge(times, states, energies, n, settle, horizon, settle_radius)
    if record:
        result.t, result.z, result.f = times, states, np.stack(inputs)
    return result


def runs_of(plant: CodedPlant, law: Law, points, dt: float, horizon: float,
            **settings) -> Runs:
    """The runs of one plant and one law from each of ``points``."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    return simulate([(plant, law)] * len(points), points, dt, horizon, **settings)
