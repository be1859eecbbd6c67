"""An independent reference for the engine's runs on a linear plant, written from
``docs/conventions.md`` and not from the engine's code:

    x'  = A x + (B / m) f,        y = C x,        f = sat₁(u)          (§1.1, §1.10)
    xc' = Al xc + Bl y,           u = Cl xc + Dl y                     (§2.16; PD §2.4)

integrated by the classical fourth-order Runge-Kutta method with a fixed step on the joint
state ``(x, xc)`` and the energy ``∫ f² dt`` (§1.2, §1.5), judged by the settling rule of §1.4
(the interpolated last inward crossing of the settling circle, settled only if inside at the
end and entered before the late fraction of the horizon) and the divergence rule of §1.6 (a
whole plant state norm above 1e6, or anything not finite). Every run of a batch advances side
by side as one row of numpy arrays, and each row may have a plant and a law of its own, so a
sweep's points or a Monte Carlo's samples run in one batch.

The loop is linear but for the saturation, so each row's rates are ``z' = M z + G sat₁(K z)``
with the joint matrix ``M``, the command's row ``K`` and the input's column ``G``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence

import numpy as np

SETTLE_RADIUS = 0.01
"""The settling circle's default radius (§1.4)."""

LATE_FRACTION = 0.9
"""A run settles only if it enters the settling circle for the last time before this fraction
of the horizon (§1.4)."""

DIVERGENCE_BOUND = 1e6
"""A run has diverged once the Euclidean norm of its whole plant state exceeds this (§1.6)."""


@dataclasses.dataclass(frozen=True)
class Plant:
    """``x' = A x + (B / mass) f``, ``y = C x``; settling is judged on the norm of the states
    ``settle`` names (every state when None)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    settle: tuple[int, ...] | None = None
    mass: float = 1.0

    @staticmethod
    def of(a, b, c, settle=None, mass=1.0) -> "Plant":
        """A plant from nested lists (as a study file writes them): ``a`` n × n, ``b`` n × 1,
        ``c`` p × n."""
        a = np.array(a, dtype=float)
        b = np.array(b, dtype=float).reshape(-1)
        c = np.array(c, dtype=float)
        n = a.shape[0]
        assert a.shape == (n, n) and b.shape == (n,) and c.ndim == 2 and c.shape[1] == n
        return Plant(a, b, c, None if settle is None else tuple(settle), float(mass))

    @property
    def order(self) -> int:
        """The number of plant states."""
        return self.a.shape[0]

    @property
    def outputs(self) -> int:
        """The number of outputs, the rows of ``C``."""
        return self.c.shape[0]

    @property
    def settled_states(self) -> list[int]:
        """The indices of the states whose norm is judged."""
        return list(range(self.order)) if self.settle is None else list(self.settle)

    def with_a(self, i: int, j: int, value: float) -> "Plant":
        """This plant with ``A[i][j] = value`` (a sweep's or a sample's ``plant.a[i][j]``)."""
        a = self.a.copy()
        a[i, j] = value
        return dataclasses.replace(self, a=a)

    def with_mass(self, mass: float) -> "Plant":
        """This plant with the true mass ``mass``, which scales the input (§1.10)."""
        return dataclasses.replace(self, mass=float(mass))


@dataclasses.dataclass(frozen=True)
class Law:
    """``xc' = A xc + B y``, ``u = C xc + D y`` with ``k`` own states and ``p`` outputs read:
    ``a`` k × k, ``b`` k × p, ``c`` (k,), ``d`` (p,)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray

    @staticmethod
    def of(a, b, c, d) -> "Law":
        """A law from nested lists, as a study file's ``state_space = { a, b, c, d }`` writes
        them (``c`` 1 × k, ``d`` 1 × p)."""
        a = np.array(a, dtype=float)
        k = a.shape[0]
        d = np.array(d, dtype=float).reshape(-1)
        b = np.array(b, dtype=float)
        c = np.array(c, dtype=float).reshape(-1)
        assert a.shape == (k, k) and b.shape == (k, d.size) and c.shape == (k,)
        return Law(a, b, c, d)

    @staticmethod
    def static(d) -> "Law":
        """The static gain ``u = D y``, of order 0."""
        d = np.array(d, dtype=float).reshape(-1)
        return Law(np.zeros((0, 0)), np.zeros((0, d.size)), np.zeros(0), d)

    @staticmethod
    def pd(k1: float, k2: float, outputs: int = 2) -> "Law":
        """The paper's PD, ``u = −k1 y[0] − k2 y[1]`` (§2.4), on a plant of ``outputs``
        outputs (the others not read)."""
        d = np.zeros(outputs)
        d[0], d[1] = -k1, -k2
        return Law.static(d)

    @property
    def order(self) -> int:
        """The number of the law's own states."""
        return self.a.shape[0]


def loop_matrices(plant: Plant, law: Law) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(M, K, G)`` of the joint state ``z = (x, xc)``: ``z' = M z + G sat₁(K z)``."""
    n, k = plant.order, law.order
    assert law.d.size == plant.outputs, "the law reads every output of the plant"
    m = np.zeros((n + k, n + k))
    m[:n, :n] = plant.a
    m[n:, :n] = law.b @ plant.c
    m[n:, n:] = law.a
    command = np.concatenate([law.d @ plant.c, law.c])
    column = np.concatenate([plant.b / plant.mass, np.zeros(k)])
    return m, command, column


def sat(u: np.ndarray) -> np.ndarray:
    """The unit saturation (§1.1)."""
    return np.clip(u, -1.0, 1.0)


@dataclasses.dataclass
class Runs:
    """A batch's results, one entry per run: ``outcome`` ("settled", "not_settled" or
    "diverged"), ``ast`` and ``energy`` (NaN unless settled), ``diverged_at`` (the time of
    divergence, NaN unless diverged); with ``record``, the grid ``t`` (steps + 1), the joint
    states ``z`` (steps + 1, runs, states) and the applied input ``f`` at each grid point."""

    outcome: np.ndarray
    ast: np.ndarray
    energy: np.ndarray
    diverged_at: np.ndarray
    t: np.ndarray | None = None
    z: np.ndarray | None = None
    f: np.ndarray | None = None

    @property
    def settled(self) -> np.ndarray:
        """Which runs settled."""
        return self.outcome == "settled"

    def nast(self, rows: slice | Sequence[int] | None = None) -> float | None:
        """The NAST of the runs ``rows`` (all by default): their largest AST if every one
        settled, else None (§1.5)."""
        rows = slice(None) if rows is None else rows
        if not np.all(self.settled[rows]):
            return None
        return float(np.max(self.ast[rows]))


def grid(dt: float, horizon: float) -> np.ndarray:
    """The integration points ``t_n = n·dt`` up to the horizon, the last step shortened to end
    on it when the horizon is not a multiple of ``dt`` (§1.2)."""
    whole = horizon / dt
    steps = round(whole)
    if abs(whole - steps) > 1e-9 * max(1.0, whole):
        steps = math.floor(whole)
        return np.append(np.arange(steps + 1) * dt, horizon)
    return np.arange(steps + 1) * dt


def simulate(loops: Sequence[tuple[Plant, Law]], initial, dt: float, horizon: float,
             settle_radius: float = SETTLE_RADIUS, record: bool = False) -> Runs:
    """The runs of ``loops[r]`` (a plant and a law) from the plant state ``initial[r]``, the
    law's states at zero (§2.2), by RK4 at the step ``dt`` to ``horizon``. Every plant of a
    batch has the same order and settled states, and every law the same order."""
    initial = np.atleast_2d(np.asarray(initial, dtype=float))
    runs = len(loops)
    plant0, law0 = loops[0]
    n, k = plant0.order, law0.order
    assert initial.shape == (runs, n), f"one initial state of {n} entries per run"
    settle = plant0.settled_states
    assert all(p.settled_states == settle for p, _ in loops)
    parts = [loop_matrices(p, l) for p, l in loops]
    m = np.stack([p[0] for p in parts])
    command = np.stack([p[1] for p in parts])
    column = np.stack([p[2] for p in parts])

    def rates(z):
        f = sat(np.sum(command * z, axis=1))
        return np.matmul(m, z[:, :, None])[:, :, 0] + f[:, None] * column, f

    times = grid(dt, horizon)
    z = np.zeros((runs, n + k))
    z[:, :n] = initial
    energy = np.zeros(runs)
    states, energies, inputs = [z], [energy], []
    # A diverged run's states overflow at last; each row is a run of its own, so that touches
    # no other run, and the run is judged at its first step beyond the bound.
    with np.errstate(over="ignore", invalid="ignore"):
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
        plant_norm = np.sqrt(np.sum(states[:, :, :n] ** 2, axis=2))
        bad = ~np.all(np.isfinite(states), axis=2) | ~np.isfinite(energies)
        bad |= ~(plant_norm <= DIVERGENCE_BOUND)
        radius = np.sqrt(np.sum(states[:, :, settle] ** 2, axis=2))
    diverged = np.any(bad, axis=0)
    diverged_at = np.where(diverged, times[np.argmax(bad, axis=0)], np.nan)

    inside = radius <= settle_radius
    steps = len(times) - 1
    ever_outside = np.any(~inside, axis=0)
    # the last grid point outside the circle; the last inward crossing follows it
    last_out = np.where(ever_outside, steps - np.argmax(~inside[::-1], axis=0), -1)
    rows = np.arange(runs)
    j = np.clip(last_out, 0, steps - 1)
    before, after = radius[j, rows], radius[j + 1, rows]
    with np.errstate(invalid="ignore", divide="ignore"):
        fraction = (before - settle_radius) / (before - after)
    crossing = times[j] + fraction * (times[j + 1] - times[j])
    crossing_energy = energies[j, rows] + fraction * (energies[j + 1, rows] - energies[j, rows])
    ast = np.where(ever_outside, crossing, 0.0)
    ast_energy = np.where(ever_outside, crossing_energy, 0.0)
    settled = ~diverged & inside[-1] & (ast <= LATE_FRACTION * horizon)
    outcome = np.where(diverged, "diverged", np.where(settled, "settled", "not_settled"))
    result = Runs(
        outcome=outcome,
        ast=np.where(settled, ast, np.nan),
        energy=np.where(settled, ast_energy, np.nan),
        diverged_at=diverged_at,
    )
    if record:
        result.t, result.z, result.f = times, states, np.stack(inputs)
    return result


def runs_of(plant: Plant, law: Law, points, dt: float, horizon: float, **settings) -> Runs:
    """The runs of one plant and one law from each of ``points``."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    return simulate([(plant, law)] * len(points), points, dt, horizon, **settings)


def circle(radius: float, count: int, order: int) -> np.ndarray:
    """``count`` (even) points on the circle of ``radius`` in the plane of the first two plant
    states, the others zero, at angles ``2π j / count`` from ``(radius, 0)``, the second half
    the negations of the first (§1.3)."""
    angles = [2 * math.pi * j / count for j in range(count // 2)]
    first = [(radius * math.cos(angle), radius * math.sin(angle)) for angle in angles]
    plane = np.array(first + [(-q1, -q2) for q1, q2 in first]) + 0.0
    points = np.zeros((count, order))
    points[:, :2] = plane
    return points
