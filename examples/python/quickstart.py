# %% [markdown]
# # naive-control from Python
#
# A notebook-style tour (each `# %%` is a cell in Jupyter or VS Code; `python quickstart.py`
# runs it whole). Install the package from the repository first:
#
#     pip install ./crates/naive-control-py            # add pandas and control for the last cells

# %%
import math

import naive_control as nc
import numpy as np

# %% [markdown]
# ## A built-in law and one of your own
# The paper's PD with a stiffer spring, and a PD whose velocity is filtered by a first-order
# lag, as matrices: `xc' = A xc + B y`, `u = C xc + D y` with `y = (q1, q2)`.

# %%
pd = nc.controller("pd", k1=1.2)
filtered = nc.state_space(
    A=[[-5.0]], B=[[0.0, 5.0]], C=[[-1.2]], D=[[-1.0, 0.0]], measure="full-state", name="filtered-pd"
)

# %% [markdown]
# ## The nominal study: 20 initial conditions on the circle of radius 5

# %%
study = nc.nominal([pd, filtered])
for name in study.controllers:
    print(f"{name}: NAST {study.nast(name):.2f} s")

# %% [markdown]
# ## Off-nominal: a measurement delay

# %%
delays = [0.0, 0.1, 0.2, 0.3]
delayed = nc.sweep("delay", [pd, filtered], values=delays)
for name in delayed.controllers:
    row = [delayed.nast(name, d) for d in delays]
    print(name, ["—" if n is None else f"{n:.1f}" for n in row])

# %% [markdown]
# ## One run, as numpy arrays

# %%
traj = nc.simulate(filtered, q0=(5.0, 0.0), horizon=60.0, full_horizon=True)
print(traj, "peak |u| =", np.max(np.abs(traj.u)), "final q1 =", traj.q1[-1])

# %% [markdown]
# ## Tables (pandas) and python-control systems, when installed

# %%
try:
    frame = study.to_pandas()
    print(frame.groupby("controller")["ast"].describe()[["mean", "max"]])
except ImportError:
    print("pip install pandas for to_pandas()")

try:
    import control

    lead = control.tf([-2.0, -1.0], [0.2, 1.0])  # u/q1 = -(2s + 1)/(0.2s + 1): position only
    print("lead from python-control:", nc.nominal(nc.state_space(lead, name="lead")).nast("lead"))
except ImportError:
    print("pip install control for python-control systems")

# %% [markdown]
# ## A law written in Python
# Any object with `states` and `evaluate(tau, xc, y) -> (u, dxc)`. The engine calls it once per
# run and RK4 stage, which is slow (the GIL is held for each call). `record=True` records its
# arithmetic once (+ - * /, abs, `nc.sat`, `nc.sign`) and runs the record at about a built-in
# law's speed: the same runs, bit for bit.

# %%
class SaturatedPD:
    states = 0
    odd = True  # negating y negates u: mirror-image runs are mirrored, not simulated

    def evaluate(self, tau, xc, y):
        return -nc.sat(0.6 * y[0] + 1.5 * y[1], 0.8), ()


called = nc.python_controller(SaturatedPD(), name="sat-pd")
recorded = nc.python_controller(SaturatedPD(), name="sat-pd-recorded", record=True)
both = nc.nominal([called, recorded])
print("saturated PD in Python: NAST", both.nast("sat-pd"), "s; recorded:", both.nast("sat-pd-recorded"), "s")

# %% [markdown]
# ## A plant written in Python
# Any object with `states`, `derivative(x, f) -> dx` and linear `outputs(x) -> y`: here a
# pendulum hanging down, driven at its pivot by the saturated command. Every study takes it as
# `plant=`, from whole initial states `initial=`; a mass sweep divides its input by the mass.

# %%
class Pendulum:
    states = 2

    def derivative(self, x, f):
        return x[1], -math.sin(x[0]) - 0.2 * x[1] + f

    def outputs(self, x):
        return x[0], x[1]


swing = nc.python_plant(Pendulum())
print("pendulum:", swing, "fastest mode", round(swing.fastest_mode, 6), "rad/s")
upright = nc.nominal(["pd", "homogeneous"], plant=swing, initial=[[3.0, 0.0], [0.0, 2.0], [-1.0, 1.0]])
print("on the pendulum: NAST pd", round(upright.nast("pd"), 3), "s; homogeneous", round(upright.nast("homogeneous"), 3), "s")

# %% [markdown]
# ## The tuner (a short budget here: the default is 300 evaluations)

# %%
tuned = nc.tune("pd", budget=30, seed=1)
print("tuned PD:", tuned["params"], "NAST", round(tuned["nast"], 2), "s")
