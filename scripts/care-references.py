#!/usr/bin/env python3
"""Reference solutions of continuous-time algebraic Riccati equations for the solver's tests.

Writes crates/naive-control/tests/data/care-references.json: for each equation
A'X + XA - X B R^-1 B' X + Q = 0 the data (exact doubles), the stabilizing solution X from
Newton-Kleinman iteration in mpmath at 50 significant digits started from scipy's solution
(rounded to doubles at the end), and the relative Frobenius error of
scipy.linalg.solve_continuous_are from it. The first two equations are the hard cases on which
the solver was once measured less accurate than scipy; the others are seeded random systems of
sizes 2..8, some with large solutions, some with states in units six decades apart.

Needs numpy, scipy and mpmath:  python3 -m venv /tmp/v && /tmp/v/bin/pip install numpy scipy
mpmath && /tmp/v/bin/python scripts/care-references.py [hard-cases.json]
"""

import json
import sys
from pathlib import Path

import mpmath as mp
import numpy as np
import scipy
from scipy.linalg import solve_continuous_are

mp.mp.dps = 50
OUT = Path(__file__).resolve().parent.parent / "crates/naive-control/tests/data/care-references.json"


def mpm(a):
    return mp.matrix([[mp.mpf(float(x)) for x in row] for row in np.atleast_2d(a)])


def residual(a, g, q, x):
    return a.T * x + x * a - x * g * x + q


def lyapunov(ak, rhs):
    """Solves ak' D + D ak + rhs = 0 by Kronecker vectorisation."""
    n = ak.rows
    k = mp.zeros(n * n, n * n)
    for i in range(n):
        for j in range(n):
            for l in range(n):
                # (ak' D)_ij = sum_l ak_li D_lj ; (D ak)_ij = sum_l D_il ak_lj
                k[i * n + j, l * n + j] += ak[l, i]
                k[i * n + j, i * n + l] += ak[l, j]
    v = mp.lu_solve(k, mp.matrix([-rhs[i, j] for i in range(n) for j in range(n)]))
    d = mp.matrix(n, n)
    for i in range(n):
        for j in range(n):
            d[i, j] = (v[i * n + j] + v[j * n + i]) / 2
    return d


def fnorm(m):
    return mp.sqrt(sum(m[i, j] ** 2 for i in range(m.rows) for j in range(m.cols)))


def reference(a, b, q, r, start):
    am, bm, qm, rm = mpm(a), mpm(b), mpm(q), mpm(r)
    g = bm * mp.inverse(rm) * bm.T
    x = mpm(start)
    x = (x + x.T) / 2
    for _ in range(20):
        res = residual(am, g, qm, x)
        if fnorm(res) <= mp.mpf(10) ** -45 * fnorm(x):
            break
        x = x + lyapunov(am - g * x, res)
    res = fnorm(residual(am, g, qm, x)) / fnorm(x)
    assert res < mp.mpf(10) ** -40, res
    # Stabilizing: the closed loop is Hurwitz.
    closed = np.array((am - g * x).tolist(), dtype=float)
    assert np.linalg.eigvals(closed).real.max() < 0
    return x


def relative_error(x, ref):
    return float(fnorm(mpm(x) - ref) / fnorm(ref))


def random_systems():
    rng = np.random.default_rng(20261224)
    systems = []
    for k in range(36):
        n = 2 + k % 7
        m = 1 + (k // 7) % 3
        kind = ["random", "large solution", "badly scaled"][k % 3]
        a = rng.standard_normal((n, n)) / np.sqrt(n)
        b = rng.standard_normal((n, m))
        f = rng.standard_normal((n, n))
        q = f.T @ f / n + 0.1 * np.eye(n)
        f = rng.standard_normal((m, m))
        r = f.T @ f + 0.1 * np.eye(m)
        if kind == "large solution":
            # Unstable modes and a weak input.
            a = a + 0.5 * np.eye(n)
            b = b * 1e-3
        if kind == "badly scaled":
            d = 10.0 ** np.linspace(-3, 3, n)
            a = (a / d[:, None]) * d[None, :]
            b = b / d[:, None]
            q = np.diag(10.0 ** np.linspace(-6, 6, n)) + (q * d[:, None]) * d[None, :] * 1e-3
        q = (q + q.T) / 2
        r = (r + r.T) / 2
        systems.append((f"seed 20261224 #{k}: n={n} m={m} {kind}", a, b, q, r))
    return systems


def main():
    cases = []
    hard = json.load(open(sys.argv[1])) if len(sys.argv) > 1 else {"cases": []}
    for c in hard["cases"]:
        cases.append((c["name"], *(np.array(c[k], dtype=float) for k in "ABQR")))
    cases += random_systems()
    out = []
    for name, a, b, q, r in cases:
        x_scipy = solve_continuous_are(a, b, q, r)
        ref = reference(a, b, q, r, x_scipy)
        err = relative_error(x_scipy, ref)
        print(f"{name}: |X| = {float(fnorm(ref)):.2e}, scipy error {err:.2e}")
        out.append(
            {
                "name": name,
                "A": a.tolist(),
                "B": b.tolist(),
                "Q": q.tolist(),
                "R": r.tolist(),
                "X": [[float(ref[i, j]) for j in range(ref.cols)] for i in range(ref.rows)],
                "scipy_error": err,
            }
        )
    doc = {
        "about": (
            "Continuous-time algebraic Riccati equations A'X + XA - XBR^-1B'X + Q = 0 "
            "(exact doubles). X: stabilizing solution by Newton-Kleinman in mpmath at 50 "
            "digits from scipy's, rounded to doubles; scipy_error: relative Frobenius error "
            f"of scipy {scipy.__version__} solve_continuous_are from it. "
            "Made by scripts/care-references.py."
        ),
        "cases": out,
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
