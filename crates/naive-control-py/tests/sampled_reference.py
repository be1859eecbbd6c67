"""An independent reference for a sampled controller, written from ``docs/conventions.md``
§3.11 and not from the engine's code: a linear plant (§1.10) under a linear law (§2.16)
evaluated at the samples ``t_k = φ + k·Ts`` only.

At a sample the measurement ``y = C x`` goes through the ADC, the law computes
``u = Cl xc + Dl y`` and its states take the exact zero-order hold ``xc ← Φ xc + Γ y``; the
command goes through the DAC and applies ``δ`` later, held (0 before the first) through the
unit saturation until the next one applies. The plant is integrated by RK4 on a time axis of
the grid ``n·dt`` and every sample and application instant (one within ``1e-6·dt`` of a grid
point is that point), and settling is judged as §1.4 says on every point of that axis.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy import linalg

from plant_reference import DIVERGENCE_BOUND, LATE_FRACTION, SETTLE_RADIUS, Law, Plant


@dataclasses.dataclass(frozen=True)
class Sampled:
    """The implementation: period, phase, computation delay and the converters' bits (ADC with
    its range ``adc_range``)."""

    period: float
    phase: float = 0.0
    delay: float = 0.0
    adc_bits: int | None = None
    adc_range: float | None = None
    dac_bits: int | None = None


def quantise(value: np.ndarray, bits: int, full_scale: float) -> np.ndarray:
    """Mid-tread, half away from zero, held within ``[-R, R]``, ``Δ = 2R / 2^bits``."""
    quantum = 2.0 * full_scale / 2.0**bits
    scaled = value / quantum
    levels = np.sign(scaled) * np.floor(np.abs(scaled) + 0.5)
    return np.clip(levels * quantum, -full_scale, full_scale)


def zoh(a: np.ndarray, b: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """``(Φ, Γ)`` of ``x' = A x + B u`` with ``u`` held over ``period``."""
    n, m = a.shape[0], b.shape[1]
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = a, b
    e = linalg.expm(block * period)
    return e[:n, :n], e[:n, n:]


def time_axis(dt: float, horizon: float, s: Sampled) -> tuple[np.ndarray, list, list]:
    """The instants the integration lands on, and for each the samples and applications due
    there (as indices of samples)."""
    steps = round(horizon / dt)
    if abs(horizon / dt - steps) > 1e-9 * max(1.0, horizon / dt):
        steps = math.floor(horizon / dt)
        grid = list(np.arange(steps + 1) * dt) + [horizon]
    else:
        grid = list(np.arange(steps + 1) * dt)
    tol = 1e-6 * dt
    samples = []
    k = 0
    while s.phase + k * s.period <= horizon:
        samples.append(s.phase + k * s.period)
        k += 1
    events = [(t, "sample", i) for i, t in enumerate(samples)]
    events += [(t + s.delay, "apply", i) for i, t in enumerate(samples) if t + s.delay <= horizon]

    def snap(t: float) -> float:
        n = round(t / dt)
        return n * dt if abs(n * dt - t) <= tol else t

    times = sorted(set(grid) | {snap(t) for t, _, _ in events})
    merged = []
    for t in times:
        if merged and t - merged[-1] <= tol:
            continue
        merged.append(t)
    due_samples = [[] for _ in merged]
    due_applies = [[] for _ in merged]
    axis = np.array(merged)
    for t, kind, i in events:
        j = int(np.argmin(np.abs(axis - snap(t))))
        (due_samples if kind == "sample" else due_applies)[j].append(i)
    return axis, due_samples, due_applies


@dataclasses.dataclass
class Run:
    """One run's result: outcome, AST and energy (NaN unless settled); with the samples' plant
    states ``at_samples`` (the state at each sample instant)."""

    outcome: str
    ast: float
    energy: float
    at_samples: list


def simulate(plant: Plant, law: Law, x0, s: Sampled, dt: float, horizon: float,
             settle_radius: float = SETTLE_RADIUS, discrete: bool = False) -> Run:
    """The sampled loop from ``x0`` (the law's states at zero); with ``discrete`` the law's
    matrices are a difference equation, ``xc ← A xc + B y``, rather than a differential one."""
    times, due_samples, due_applies = time_axis(dt, horizon, s)
    if discrete:
        phi, gamma = law.a, law.b
    elif law.order:
        phi, gamma = zoh(law.a, law.b, s.period)
    else:
        phi, gamma = np.zeros((0, 0)), np.zeros((0, law.d.size))
    x = np.array(x0, dtype=float)
    xc = np.zeros(law.order)
    energy = 0.0
    held = 0.0
    queued = {}
    column = plant.b / plant.mass
    settle = plant.settled_states
    radius = [float(np.linalg.norm(x[settle]))]
    energies = [0.0]
    at_samples = []
    diverged = False
    for i in range(len(times) - 1):
        for k in due_samples[i]:
            at_samples.append(x.copy())
            y = plant.c @ x
            if s.adc_bits is not None:
                y = quantise(y, s.adc_bits, s.adc_range)
            u = float(law.c @ xc + law.d @ y)
            xc = phi @ xc + gamma @ y
            if s.dac_bits is not None:
                u = float(quantise(np.array(u), s.dac_bits, 1.0))
            queued[k] = u
        for k in sorted(due_applies[i]):
            held = queued.pop(k)
        f = min(1.0, max(-1.0, held))
        h = times[i + 1] - times[i]

        def rate(state):
            return plant.a @ state + column * f

        k1 = rate(x)
        k2 = rate(x + h / 2 * k1)
        k3 = rate(x + h / 2 * k2)
        k4 = rate(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        energy += h / 6 * (f * f + 2 * f * f + 2 * f * f + f * f)
        if not np.all(np.isfinite(x)) or np.linalg.norm(x) > DIVERGENCE_BOUND:
            diverged = True
            break
        radius.append(float(np.linalg.norm(x[settle])))
        energies.append(energy)
    if diverged:
        return Run("diverged", math.nan, math.nan, at_samples)
    radius = np.array(radius)
    inside = radius <= settle_radius
    if not inside[-1]:
        return Run("not_settled", math.nan, math.nan, at_samples)
    if inside.all():
        return Run("settled", 0.0, 0.0, at_samples)
    j = len(inside) - 1 - int(np.argmax(~inside[::-1]))
    fraction = (radius[j] - settle_radius) / (radius[j] - radius[j + 1])
    ast = times[j] + fraction * (times[j + 1] - times[j])
    e = energies[j] + fraction * (energies[j + 1] - energies[j])
    if ast > LATE_FRACTION * horizon:
        return Run("not_settled", math.nan, math.nan, at_samples)
    return Run("settled", float(ast), float(e), at_samples)
