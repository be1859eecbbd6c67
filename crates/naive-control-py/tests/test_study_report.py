"""`naive-control report FILE` (conventions §6.9) against an independent reference: the page's
nominal table, sweep, margins and Monte Carlo for a plant of one's own are recomputed by the
numpy RK4 of ``plant_reference.py`` (written from the conventions, not from the engine) and by
the Wilson interval and nearest-rank quantiles written out here from §8.2."""

import json
import math
import pathlib

import numpy as np
import pytest

from plant_reference import Law, Plant, circle, runs_of

# An actuator lag of 0.1 s behind the double integrator: x = (q, q', f), f' = 10 (sat₁(u) − f).
A = [[0, 1, 0], [0, 0, 1], [0, 0, -10]]
B = [[0], [0], [10]]
C = [[1, 0, 0], [0, 1, 0]]
STIFF = [[-2.0, -2.5]]
DT, HORIZON = 0.01, 60.0
RADIUS, COUNT = 2.0, 8

HEAD = f"""
[simulation]
dt = {DT}
horizon = {HORIZON}

[plant]
name = "lagged"
state_space = {{ a = {A}, b = {B}, c = {C} }}
settle = [0, 1, 2]

[initial_conditions]
circle = {{ radius = {RADIUS}, count = {COUNT} }}

[[controller]]
id = "pd"

[[controller]]
name = "stiff"
state_space = {{ d = {STIFF} }}
"""

PLANT = Plant.of(A, B, C)
LAWS = {"pd": Law.pd(1.0, 1.25), "stiff": Law.static(STIFF)}
POINTS = circle(RADIUS, COUNT, 3)


def reference_nast(law: str, mass: float = 1.0, dt: float = DT):
    return runs_of(PLANT.with_mass(mass), LAWS[law], POINTS, dt, HORIZON).nast()


def report(cli, tmp_path: pathlib.Path, name: str, tail: str) -> pathlib.Path:
    study = tmp_path / f"{name}.toml"
    study.write_text(HEAD + tail)
    out = tmp_path / f"{name}-report"
    code, _, err = cli("report", str(study), "--out", str(out), "--margin-tol", "0.05")
    assert code == 0, err
    return out


def close(ours, theirs, tol=1e-9):
    if ours is None or theirs is None:
        return ours is None and theirs is None
    return abs(ours - theirs) <= tol


def test_the_nominal_table_sweep_and_margins_match_the_reference(cli, tmp_path):
    out = report(cli, tmp_path, "swept", '[sweep]\nmass = [0.7, 1.4]\n\n[report]\nmargins = ["mass"]\n')
    nominal = json.loads((out / "nominal.json").read_text())
    half = json.loads((out / "nominal-half-step.json").read_text())
    table = (out / "nominal.md").read_text()
    for at, at_half in zip(nominal["controllers"], half["controllers"]):
        law = at["id"]
        theirs = reference_nast(law)
        ours = at["points"][0]["nast"]
        assert close(ours, theirs), (law, ours, theirs)
        assert close(at_half["points"][0]["nast"], reference_nast(law, dt=DT / 2))
        # the table shows the same number, to two decimals
        row = next(line for line in table.splitlines() if line.startswith(f"| `{law}` |"))
        assert f"| {theirs:.2f} |" in row, row
    sweep = json.loads((out / "sweep.json").read_text())
    for c in sweep["controllers"]:
        for point, mass in zip(c["points"], [0.7, 1.4]):
            assert close(point["nast"], reference_nast(c["id"], mass)), (c["id"], mass)
    # each mass margin is a boundary of the reference too: every run settles at the margin,
    # some run fails at the first failure beyond it
    margins = json.loads((out / "margins.json").read_text())
    for c in margins["controllers"]:
        for m in c["margins"]:
            if m["bound"] != "found":
                continue
            settles = runs_of(PLANT.with_mass(m["margin"]), LAWS[c["id"]], POINTS, DT, HORIZON)
            assert settles.settled.all(), (c["id"], m["side"], m["margin"])
            fails = runs_of(
                PLANT.with_mass(m["first_failure"]), LAWS[c["id"]], POINTS, DT, HORIZON
            )
            assert not fails.settled.all(), (c["id"], m["side"], m["first_failure"])


def wilson(settled: int, n: int, z: float = 1.959963984540054):
    p = settled / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


def nearest_rank(values, q):
    ordered = sorted(values)
    rank = max(1, math.ceil(q * len(ordered)))
    return ordered[rank - 1]


def test_the_montecarlo_matches_the_reference_sample_by_sample(cli, tmp_path):
    out = report(
        cli,
        tmp_path,
        "box",
        "[uncertain]\nmass = { uniform = [0.6, 2.5] }\n\n"
        "[report]\nmargins = []\nsamples = 10\nworst_case = false\n",
    )
    lines = [json.loads(line) for line in (out / "montecarlo.jsonl").read_text().splitlines()]
    samples = [line for line in lines if "sample" in line]
    summary = lines[-1]["summary"]
    assert len(samples) == 10
    for law_index, s in enumerate(summary):
        law = s["id"]
        nasts = []
        for sample in samples:
            mass = sample["values"]["mass"]
            theirs = reference_nast(law, mass)
            outcome = sample["controllers"][law_index]
            assert outcome["id"] == law
            assert close(outcome["nast"], theirs), (law, mass, outcome["nast"], theirs)
            nasts.append(math.inf if theirs is None else theirs)
        settled = sum(1 for n in nasts if n != math.inf)
        assert s["settled"] == settled
        assert s["wilson_95"] == pytest.approx(wilson(settled, len(nasts)), abs=1e-12)
        for q, ours in zip([0.5, 0.9, 0.99], s["nast_quantiles"]):
            theirs = nearest_rank(nasts, q)
            assert (ours is None and theirs == math.inf) or close(ours, theirs)
    # the page's table holds the same probabilities
    page = (out / "index.html").read_text()
    for s in summary:
        assert f"{s['probability']:.3f}" in page
    assert not (out / "worst-case.json").exists()
    assert np.isfinite([s["probability"] for s in summary]).all()
