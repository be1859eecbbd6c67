"""naive-control from Python: controllers tuned under ideal conditions, simulated under
non-ideal ones (Rao & Bernstein, "Naive Control of the Double Integrator", 2001).

The studies run in the Rust engine, off the GIL, and can be interrupted with Ctrl-C. Results
carry the fields of the command line's JSON (``docs/conventions.md`` §6), bit for bit::

    import naive_control as nc
    pd = nc.controller("pd", k1=1.2)
    mine = nc.state_space([[0.0]], [[1.0, 0.0]], [[-0.1]], [[-1.0, -1.5]], name="mine")
    study = nc.nominal([pd, mine])
    study.nast("pd"), study.nast("mine")
    traj = nc.simulate(mine, q0=(5.0, 0.0), horizon=60.0)   # numpy arrays traj.t, traj.q1, ...
    nc.tune("homogeneous", objective="robust", seed=1)

A linear plant of one's own (``docs/conventions.md`` §1.10) takes the double integrator's
place in any study with ``plant=``, from whole initial states ``initial=``::

    lagged = nc.plant([[0, 1, 0], [0, 0, 1], [0, 0, -10]], [[0], [0], [10]],
                      [[1, 0, 0], [0, 1, 0]], name="lagged")
    nc.nominal(["pd"], plant=lagged, initial=[[5, 0, 0], [0, 5, 0]])

and so does a plant written in Python, ``derivative(x, f)`` its rates and ``outputs(x)`` its
(linear) outputs::

    class Pendulum:
        states = 2
        def derivative(self, x, f):
            return x[1], -math.sin(x[0]) - 0.2 * x[1] + f
        def outputs(self, x):
            return x[0], x[1]
    nc.nominal(["pd"], plant=nc.python_plant(Pendulum()))

Bad input raises ``ValueError`` with the command line's message, before anything runs.
"""

from __future__ import annotations

import math
import os
import re
from typing import Any, Iterable, Mapping, Sequence, Union

import numpy as np

from . import _native, _record
from ._record import sat, sign
from ._native import Controller, Plant, controller_ids, suite_ids, table1_ids, test_ids

__version__ = _native.VERSION

__all__ = [
    "Controller",
    "Plant",
    "Study",
    "Trajectory",
    "Tuning",
    "WorstCase",
    "controller",
    "Margins",
    "MonteCarlo",
    "controller_ids",
    "margins",
    "merge",
    "montecarlo",
    "nominal",
    "plant",
    "python_controller",
    "python_plant",
    "run",
    "sat",
    "sign",
    "simulate",
    "state_space",
    "suite_ids",
    "sweep",
    "table1_ids",
    "test_ids",
    "transfer_function",
    "tune",
    "worst_case",
]

ControllerLike = Union[Controller, str, Any]


def controller(id: str, integrator: float | None = None, **params: float) -> Controller:
    """The built-in law ``id`` at its nominal parameters with ``params`` set (the names
    ``naive-control list`` gives), with the ad hoc integrator of gain ``integrator`` if given.

    >>> controller("pd", k1=1.2).params["k1"]
    1.2
    """
    return _native.controller(id, {k: float(v) for k, v in params.items()}, integrator)


def _matrix(value: Any) -> list[list[float]]:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = array.reshape(1, 1)
    if array.ndim == 1:
        array = array.reshape(1, -1)
    if array.ndim != 2:
        raise ValueError(f"a matrix has two dimensions, not {array.ndim}")
    return array.tolist()


def _is_transfer_function(system: Any) -> bool:
    return hasattr(system, "num") and hasattr(system, "den") and not hasattr(system, "A")


DEFAULT_NAME = "mine"
"""The name of a law of one's own given none (:func:`state_space`, :func:`transfer_function`)."""

_GENERIC_SYSTEM_NAME = re.compile(r"^sys\[\d*\](\$\w+)*$")
"""python-control's names of systems not named by their maker: ``sys[3]``, and the names it
derives from those for copies and conversions (``sys[3]$copy``, ``sys[3]$converted``)."""


def _system_name(system: Any) -> str | None:
    """The name a python-control system was given by its maker, if any: python-control names
    every system, and a generic name says nothing about the law."""
    name = getattr(system, "name", None)
    if not isinstance(name, str) or _GENERIC_SYSTEM_NAME.match(name):
        return None
    return name


def _check_continuous(system: Any) -> None:
    """Refuse a discrete-time python-control system as a plant: plants run in continuous time
    (RK4 on their rates), so a difference equation read as a differential one would give
    another plant. python-control's ``dt`` is 0 for continuous time, ``None`` for a timebase
    left open (which it treats as continuous), and ``True`` or a positive step for discrete
    time."""
    dt = getattr(system, "dt", 0)
    if dt is None or (dt is not True and dt == 0):
        return
    step = "an unspecified step" if dt is True else f"step dt = {dt!r}"
    raise ValueError(
        f"the plant's system is discrete-time ({step}): naive-control runs continuous-time "
        "plants only; give the plant's continuous-time model (before it was discretised)"
    )


def _system_step(system: Any) -> float | None:
    """A python-control system's sample period: None for continuous time (``dt`` 0 or None);
    a discrete-time system of an unspecified step (``dt = True``) raises ``ValueError``, since
    a difference equation means nothing without its period."""
    dt = getattr(system, "dt", 0)
    if dt is None or (dt is not True and dt == 0):
        return None
    if dt is True or not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ValueError(
            f"the system is discrete-time with dt = {dt!r}: give its sample period in seconds "
            "(control.ss(..., dt=0.01)), the period its difference equation runs at"
        )
    return float(dt)


def state_space(
    A: Any,
    B: Any = None,
    C: Any = None,
    D: Any = None,
    *,
    measure: str | None = None,
    name: str | None = None,
    integrator: float | None = None,
    tune: Mapping[str, tuple[float, float]] | None = None,
    dt: float | None = None,
) -> Controller:
    """A linear law of your own, ``xc' = A xc + B y``, ``u = C xc + D y`` (the law's own
    sign: a PD is ``D = [[-k1, -k2]]``), measuring ``measure``: "full-state" (``y = (q1,
    q2)``) or "position" (``y = q1``); by default what ``D``'s columns say. ``tune`` names the
    entries :func:`tune` may vary and their ranges: ``{"d[0][0]": (-5.0, -0.1)}`` (the entries
    are ``Controller.params``'s names).

    With ``dt`` (seconds) the law is discrete-time, ``xc_{k+1} = A xc_k + B y_k``, ``u_k =
    C xc_k + D y_k``, evaluated every ``dt`` and its command held (conventions §3.11); a
    python-control system with ``dt > 0`` is such a law at its own ``dt``.

    ``A`` may instead be a python-control ``StateSpace`` or ``TransferFunction`` (SISO,
    from ``q1``; continuous-time, or discrete-time with its period), used as it is: for a
    ``K`` designed for ``u = -K y``, pass ``-K``.

    ``name`` is the law's id in results: by default the python-control system's own name when
    its maker gave it one (``control.ss(..., name="lead")``; not python-control's generic
    ``sys[3]``), else "mine". A study refuses two laws of one name.
    """
    if B is None and C is None and D is None:
        if _is_transfer_function(A) or all(hasattr(A, m) for m in "ABCD"):
            step = _system_step(A)
            if dt is None:
                dt = step
            elif step is not None and step != dt:
                raise ValueError(f"dt = {dt!r} differs from the system's own dt = {step!r}")
            if name is None:
                name = _system_name(A)
        if _is_transfer_function(A):
            num, den = A.num[0][0], A.den[0][0]
            return transfer_function(num, den, name=name, integrator=integrator, tune=tune,
                                     dt=dt)
        if all(hasattr(A, m) for m in "ABCD"):
            A, B, C, D = A.A, A.B, A.C, A.D
        else:
            raise ValueError(
                "state_space takes the matrices A, B, C, D, or a python-control StateSpace "
                "or TransferFunction"
            )
    if B is None or C is None or D is None:
        raise ValueError("state_space needs all four matrices A, B, C, D")
    a, b, c, d = (_matrix(m) for m in (A, B, C, D))
    if len(a) == 1 and len(a[0]) == 0:
        a = []
    if measure is None:
        inputs = len(d[0]) if d else 0
        measure = {2: "full-state", 1: "position"}.get(inputs)
        if measure is None:
            raise ValueError(
                f"D has {inputs} columns: 2 for a full-state law, 1 for a position-only one"
            )
    if not a:
        b = []
        c = [[] for _ in c] if c else []
    name = DEFAULT_NAME if name is None else name
    return _native.state_space(name, measure, a, b, c, d, integrator, _ranges(tune), dt)


DEFAULT_PLANT_NAME = "plant"
"""The name of a plant given none (:func:`plant`), as a study file's ``[plant]``."""


def plant(A: Any, B: Any = None, C: Any = None, *, name: str | None = None,
          settle: Sequence[int] | None = None) -> Plant:
    """A linear plant of one's own, ``x' = A x + (B / m) f``, ``y = C x``, with the unit
    saturation, actuator, disturbance, delay and noise acting as on the paper's plant
    (``docs/conventions.md`` §1.10): ``A`` n × n (1 ≤ n ≤ 16), ``B`` n × 1 (a column, or its n
    entries), ``C`` p × n (1 ≤ p ≤ 16), every entry finite (nested lists or numpy arrays).
    ``settle`` names the states whose norm settling is judged on (from 0; default every one).

    ``A`` may instead be an object with ``derivative(x, f)``: a plant written in Python, as
    :func:`python_plant` makes it. It may be a python-control ``StateSpace`` (one input, ``D`` zero) or a SISO
    ``TransferFunction`` ``y/f = num(s)/den(s)`` (strictly proper), realised in controllable
    canonical form as a study file's ``[plant] tf`` is; continuous-time only (a discrete-time
    one raises ``ValueError``). ``name`` (1 to 64 letters, digits, ``-`` or ``_``) defaults to
    the system's own name when its maker gave it one, else "plant".

    Pass it as ``plant=`` to :func:`nominal`, :func:`sweep`, :func:`simulate`, :func:`margins`,
    :func:`montecarlo`, :func:`worst_case` and :func:`tune` (a plant of two states), with
    ``initial=`` whole initial states of its order (default: the paper's circle of 20 points
    in the plane of its first two states). Bad input raises ``ValueError`` with the reason a
    study file's ``[plant]`` gives.

    >>> lagged = plant([[0, 1, 0], [0, 0, 1], [0, 0, -10]], [[0], [0], [10]],
    ...                [[1, 0, 0], [0, 1, 0]], name="lagged")
    >>> (lagged.order, lagged.outputs, lagged.name)
    (3, 2, 'lagged')
    """
    if B is None and C is None and hasattr(A, "derivative"):
        return python_plant(A, name=name, settle=settle)
    settle = [] if settle is None else [_index(i) for i in settle]
    if B is None and C is None:
        system = A
        if _is_transfer_function(system) or all(hasattr(system, m) for m in "ABCD"):
            _check_continuous(system)
            if name is None:
                name = _system_name(system)
        name = DEFAULT_PLANT_NAME if name is None else name
        if _is_transfer_function(system):
            inputs = getattr(system, "ninputs", 1)
            outputs = getattr(system, "noutputs", 1)
            if (inputs, outputs) != (1, 1):
                raise ValueError(f"the plant's transfer function has {inputs} inputs and "
                                 f"{outputs} outputs: a plant has one input, and a transfer "
                                 "function gives it one output (give a StateSpace for more)")
            num = np.asarray(system.num[0][0], dtype=float).ravel().tolist()
            den = np.asarray(system.den[0][0], dtype=float).ravel().tolist()
            return _native.plant_transfer_function(name, num, den, settle)
        if all(hasattr(system, m) for m in "ABCD"):
            d = np.asarray(system.D, dtype=float)
            if d.size and np.any(d != 0):
                raise ValueError("the plant's D is not zero: a plant's input never reaches its "
                                 "outputs directly (y = C x, conventions §1.10)")
            A, B, C = system.A, system.B, system.C
        else:
            raise ValueError("plant takes the matrices A, B, C, or a python-control StateSpace "
                             "or TransferFunction")
    elif B is None or C is None:
        raise ValueError("plant needs the three matrices A, B, C (or one python-control system)")
    name = DEFAULT_PLANT_NAME if name is None else name
    b = np.asarray(B, dtype=float)
    if b.ndim == 1:
        b = b.reshape(-1, 1)
    return _native.plant_matrices(name, _matrix(A), _matrix(b), _matrix(C), settle)


def python_plant(system: Any, *, states: int | None = None, name: str | None = None,
                 settle: Sequence[int] | None = None, odd: bool | None = None,
                 fastest_mode: float | None = None, record: bool = False) -> Plant:
    """A plant written in Python (``docs/conventions.md`` §1.10): ``system.derivative(x, f)``
    returns the rates of its ``states`` states (a sequence of n numbers) at the state ``x`` (a
    tuple of n numbers) under the input ``f``, the saturated command plus any disturbance
    divided by the true mass (the mass test divides it by m, as ``B / m`` on a linear plant);
    ``system.outputs(x)`` returns its p outputs (1 ≤ p ≤ 16), what the sensor measures and the
    laws see (after delay and noise). The outputs must be linear in the state, ``y = C x``: the
    delay line takes their rates as ``C x'``. ``C`` is read from ``outputs`` at the unit states
    and checked at 40 states; the engine then computes ``C x`` itself. A plant has 1 to 16
    states, which start from ``initial=`` (the paper's circle in its first two states by
    default).

    ``states``, ``name``, ``settle`` and ``odd`` default to the object's attributes of those
    names (``states`` must then be one; then the class's name, every state, False).
    ``settle`` names the states whose norm settling is judged on. ``odd`` declares
    ``derivative(-x, -f) == -derivative(x, f)`` exactly, so that the studies mirror one run of
    each mirror pair. ``fastest_mode`` (rad/s) is the plant's fastest mode, which the step must
    resolve (``|λ|·dt ≤ 0.5``); by default the largest ``|λ|`` of the Jacobian of the rates at
    the origin under no force (central differences). A plant that is faster away from the
    origin needs it given.

    The rates are computed by calling ``derivative`` once per RK4 stage for every run still
    going (the GIL held for each call). ``record=True`` instead calls it once on symbolic
    inputs and keeps its arithmetic (``+ - * /``, unary minus, ``abs``, :func:`sat`,
    :func:`sign`), which the engine evaluates without Python and the GIL, on every core (its
    state held at the size 16, a two-state plant takes several times a matrix plant's time);
    the record must give the bits ``derivative`` gives at 40 check points, or
    ``ValueError`` says where it does not, and one that calls ``math`` or numpy, or branches
    on its input, cannot be recorded. An exception ``derivative`` raises stops the study and
    is raised again, with a note naming the plant and the state it was called at.

    A plant written in Python takes the tests that change the sensor, the actuator, the
    exogenous signals and the mass; the paper's pole and appendage tests, a command to follow,
    and a study file are refused.

    >>> class Stiffening:
    ...     states = 2
    ...     def derivative(self, x, f):
    ...         return x[1], -0.1 * x[0] * x[0] * x[0] + f
    ...     def outputs(self, x):
    ...         return x[0], x[1]
    >>> plant = python_plant(Stiffening(), record=True)
    >>> (plant.order, plant.outputs, plant.recorded)
    (2, 2, True)
    >>> nominal("pd", plant=plant, horizon=60.0).nast("pd") > 0
    True
    """
    for method in ("derivative", "outputs"):
        if not callable(getattr(system, method, None)):
            raise ValueError(f"a plant written in Python needs a method {method}(...): "
                             f"{system!r} has none (derivative(x, f) -> dx, outputs(x) -> y)")
    if states is None:
        states = getattr(system, "states", None)
        if states is None:
            raise ValueError(f"a plant written in Python needs its number of states: give "
                             f"states= or a states attribute to {system!r}")
    if isinstance(states, bool) or int(states) != states or not 1 <= int(states) <= 16:
        raise ValueError(f"malformed states {states!r}: a plant has 1 to 16 states")
    states = int(states)
    if name is None:
        name = getattr(system, "name", None) or type(system).__name__
    if settle is None:
        settle = getattr(system, "settle", None)
    settle = [] if settle is None else [_index(i) for i in settle]
    if odd is None:
        odd = bool(getattr(system, "odd", False))
    c = _linear_outputs(system, states, name)
    recorded = None
    if record:
        try:
            recorded = _record.record_plant(system, states)
        except Exception as error:
            raise ValueError(f"the plant '{name}' cannot be recorded: {error}") from error
    if fastest_mode is not None:
        fastest_mode = float(fastest_mode)
    return _native.python_plant(name, system, states, c, settle, bool(odd), fastest_mode,
                                recorded)


def _check_state(k: int, states: int) -> list[float]:
    """State ``k`` of the points the outputs are checked at: within ±5 in each component."""
    return [5.0 * math.sin(0.7 * k + 1.3 * i + 0.4) for i in range(states)]


def _linear_outputs(system: Any, states: int, name: str) -> list[list[float]]:
    """``C`` of ``system.outputs``, read at the unit states and checked to be linear: zero at
    the origin, and ``C x`` to within rounding at 40 states."""

    def outputs(x: list[float]) -> np.ndarray:
        try:
            y = np.asarray(system.outputs(tuple(x)), dtype=float)
        except (TypeError, ValueError) as error:
            raise ValueError(f"the plant '{name}': outputs(x) must return a sequence of "
                             f"numbers ({error})") from error
        if y.ndim != 1 or not 1 <= y.size <= 16:
            raise ValueError(f"the plant '{name}': outputs(x) must return 1 to 16 numbers, "
                             f"not {y.tolist()!r}")
        return y

    at_origin = outputs([0.0] * states)
    if np.any(at_origin != 0):
        raise ValueError(f"the plant '{name}': outputs must be linear in the state, y = C x, "
                         f"but outputs(0) = {at_origin.tolist()}")
    columns = []
    for j in range(states):
        unit = [0.0] * states
        unit[j] = 1.0
        column = outputs(unit)
        if column.size != at_origin.size:
            raise ValueError(f"the plant '{name}': outputs returned {at_origin.size} numbers "
                             f"at the origin and {column.size} at state {unit}")
        columns.append(column)
    c = np.column_stack(columns)
    if not np.all(np.isfinite(c)):
        raise ValueError(f"the plant '{name}': outputs at the unit states are not finite: "
                         f"C = {c.tolist()}")
    for k in range(40):
        x = np.array(_check_state(k, states))
        y = outputs(x.tolist())
        expected = c @ x
        scale = np.abs(c) @ np.abs(x)
        if y.size != expected.size or np.any(np.abs(y - expected) > 1e-12 * scale + 1e-300):
            raise ValueError(f"the plant '{name}': outputs must be linear in the state, y = C "
                             f"x (the delay line takes their rates as C x'): at x = "
                             f"{x.tolist()} outputs gives {y.tolist()} and C x = "
                             f"{expected.tolist()}, with C = {c.tolist()} read at the unit "
                             "states")
    return c.tolist()


def _derivative_lanes(derivative: Any, states: list, forces: list) -> list:
    """The engine's call for the runs side by side: each run's ``derivative(x, f)``."""
    return _each_lane(derivative, zip(states, forces))


def _index(value: Any) -> int:
    if isinstance(value, bool) or int(value) != value or int(value) < 0:
        raise ValueError(f"malformed settled state {value!r}: a state index is a whole number "
                         "from 0")
    return int(value)


def _initial_points(initial: Any) -> list[list[float]]:
    """Whole initial states, one per row (lists or a 2-D numpy array)."""
    rows = list(initial)
    if rows and all(np.ndim(row) == 0 for row in rows):
        raise ValueError("initial takes a sequence of whole initial states, one per point "
                         "(e.g. [[5, 0, 0], [0, 5, 0]] or a 2-D array), not one point")
    points = []
    for k, row in enumerate(rows):
        point = np.asarray(row, dtype=float)
        if point.ndim != 1:
            raise ValueError(f"malformed initial: point {k + 1} of {len(rows)} has "
                             f"{point.ndim} dimensions: each point is one state vector")
        points.append(point.tolist())
    return points


def _problem(plant: Plant | None, initial: Any) -> dict[str, Any]:
    """The keywords giving the engine a plant and initial conditions, where given."""
    given: dict[str, Any] = {}
    if plant is not None:
        if not isinstance(plant, Plant):
            raise ValueError(f"malformed plant {plant!r}: give a Plant made by nc.plant(...)")
        given["plant"] = plant
    if initial is not None:
        given["initial"] = _initial_points(initial)
    return given


def _ranges(tune: Mapping[str, tuple[float, float]] | None) -> list[tuple[str, tuple[float, float]]]:
    if tune is None:
        return []
    ranges = []
    for entry, bounds in tune.items():
        lo, hi = bounds
        ranges.append((str(entry), (float(lo), float(hi))))
    return ranges


def transfer_function(
    num: Sequence[float],
    den: Sequence[float],
    *,
    name: str | None = None,
    integrator: float | None = None,
    tune: Mapping[str, tuple[float, float]] | None = None,
    dt: float | None = None,
) -> Controller:
    """A position-only linear law of your own, ``u/q1 = num(s)/den(s)`` (coefficients from
    the highest power of ``s`` down; proper), realised as matrices whose entries ``tune`` may
    name, as for :func:`state_space`; named ``name`` (default "mine"). With ``dt`` it is
    ``num(z)/den(z)``, a discrete-time law run every ``dt`` seconds."""
    num = np.asarray(num, dtype=float).ravel().tolist()
    den = np.asarray(den, dtype=float).ravel().tolist()
    name = DEFAULT_NAME if name is None else name
    return _native.transfer_function(name, num, den, integrator, _ranges(tune), dt)


def python_controller(law: Any, *, name: str | None = None, states: int | None = None,
                      measure: str | None = None, integrator: float | None = None,
                      odd: bool | None = None, record: bool = False) -> Controller:
    """A law written in Python: ``law.evaluate(tau, xc, y)`` returns ``(u, dxc)``, where
    ``xc`` and ``dxc`` are sequences of the law's ``states`` numbers (its states start at 0)
    and ``y`` is the measurement: ``(q1, q2)``, or ``(q1,)`` when ``measure`` is "position".
    ``states``, ``measure``, ``odd`` and ``name`` default to the object's attributes of those
    names (then 0, "full-state", False and the class's name). ``odd`` declares that negating
    ``xc`` and ``y`` negates ``u`` and ``dxc`` exactly (a law of sums and products of them, as a
    PD): the studies then simulate one run of each mirror pair of initial conditions and mirror
    the other, half the calls. A wrong declaration gives wrong mirrored runs.

    It runs through every study like a built-in law, one Python call per run and RK4 stage
    (slower: the GIL is held for each). An exception it raises stops the study and is raised
    again, with a note naming the run.

    ``record=True`` calls ``evaluate`` once on symbolic inputs and keeps the arithmetic it
    does (``+ - * /``, unary minus, ``abs``, :func:`sat`, :func:`sign`); the engine then
    evaluates that record, at about a built-in law's speed, without Python. The record must
    give the bits ``evaluate`` gives at 40 check points, or ``ValueError`` says where it does
    not. Record only a law whose ``evaluate`` depends on nothing but its arguments; one that
    branches on them, or calls ``math`` or numpy, raises ``ValueError`` naming what it did.
    In a record, a division by zero gives an infinity (the run diverges) rather than raising.

    >>> class PD:
    ...     states = 0
    ...     def evaluate(self, tau, xc, y):
    ...         return -y[0] - 1.25 * y[1], ()
    >>> nominal(PD()).nast("PD") > 0
    True
    >>> nominal(python_controller(PD(), record=True)).nast("PD") == nominal(PD()).nast("PD")
    True
    """
    if name is None:
        name = getattr(law, "name", None) or type(law).__name__
    if states is None:
        states = int(getattr(law, "states", 0))
    if measure is None:
        measure = getattr(law, "measure", "full-state")
    if odd is None:
        odd = bool(getattr(law, "odd", False))
    recorded = None
    if record:
        if not hasattr(law, "evaluate"):
            raise ValueError(f"a Python controller needs a method evaluate(tau, xc, y) -> "
                             f"(u, dxc); {law!r} has none")
        try:
            recorded = _record.record(law, states, 1 if measure == "position" else 2)
        except Exception as error:
            raise ValueError(f"the controller '{name}' cannot be recorded: {error}") from error
    return _native.python_controller(law, name, states, measure, integrator, odd, recorded)


def _evaluate_lanes(evaluate: Any, tau: float, states: list, measurements: list) -> list:
    """The engine's call for the runs side by side: each run's ``evaluate(tau, xc, y)``."""
    return _each_lane(evaluate, ((tau, xc, y) for xc, y in zip(states, measurements)))


def _each_lane(call: Any, arguments: Iterable[tuple]) -> list:
    """``call(*args)`` for each run's arguments, in order. An exception goes on to the engine
    with the index of the run that raised it."""
    lane = 0
    try:
        answers = []
        for lane, args in enumerate(arguments):
            answers.append(call(*args))
        return answers
    except BaseException as error:
        try:
            error._naive_control_lane = lane
        except AttributeError:
            pass
        raise


def _controllers(controllers: Iterable[ControllerLike] | ControllerLike | None,
                 default: Sequence[str]) -> list[Controller]:
    if controllers is None:
        controllers = default
    if isinstance(controllers, (str, Controller)) or hasattr(controllers, "evaluate"):
        controllers = [controllers]

    def one(c: Any) -> Controller:
        if isinstance(c, Controller):
            return c
        if isinstance(c, str):
            return controller(c)
        if hasattr(c, "evaluate"):
            return python_controller(c)
        raise ValueError(
            f"{c!r} is not a controller: give an id, a Controller, or an object with "
            "evaluate(tau, xc, y)"
        )

    laws = [one(c) for c in controllers]
    _check_distinct_names(laws)
    return laws


def _check_distinct_names(laws: Sequence[Controller]) -> None:
    """Refuse two laws of one name: results name each law by it, so the second would be read
    as the first (the engine refuses them too; this says how to name them from Python)."""
    first: dict[str, int] = {}
    for k, law in enumerate(laws):
        if law.name not in first:
            first[law.name] = k
            continue
        which = f"controllers {first[law.name] + 1} and {k + 1}"
        if law.name in controller_ids():
            raise ValueError(
                f"{which} are both the built-in {law.name!r}: results name each controller by "
                "its name, so run each setting of a built-in law in a study of its own"
            )
        raise ValueError(
            f"{which} are both named {law.name!r}: results name each controller by its name, "
            "so give each law a name of its own with name=... (state_space, "
            "transfer_function, python_controller)"
        )


class Study:
    """A study's results: ``data`` is the command line's JSON document as Python objects
    (``docs/conventions.md`` §6.3), with shortcuts to its figures."""

    def __init__(self, data: dict[str, Any], engine_seconds: float | None = None):
        self.data = data
        #: the seconds the engine took to run the study (not counting Python's side)
        self.engine_seconds = engine_seconds

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def __repr__(self) -> str:
        ids = ", ".join(c["id"] for c in self.data["controllers"])
        points = len(self.data["controllers"][0]["points"]) if self.data["controllers"] else 0
        return f"Study({self.data['test']!r}, controllers=[{ids}], points={points})"

    @property
    def test(self) -> str:
        """The experiment's id ("nominal" or a test's)."""
        return self.data["test"]

    @property
    def controllers(self) -> list[str]:
        """The controllers' ids (or names), in the study's order."""
        return [c["id"] for c in self.data["controllers"]]

    def point(self, controller: str, value: float | None = None) -> dict[str, Any]:
        """The results of ``controller`` at the grid point ``value`` (the only point of a
        study without a grid when ``value`` is None)."""
        for c in self.data["controllers"]:
            if c["id"] != controller:
                continue
            points = c["points"]
            if value is None:
                if len(points) != 1:
                    raise ValueError(
                        f"{controller} has {len(points)} points: name one with value="
                    )
                return points[0]
            for p in points:
                if p["value"] == value:
                    return p
            values = ", ".join(str(p["value"]) for p in points)
            raise ValueError(f"{controller} has no point {value} (its points: {values})")
        raise ValueError(f"no controller {controller!r} in the study: {', '.join(self.controllers)}")

    def nast(self, controller: str, value: float | None = None) -> float | None:
        """The NAST (largest settling time over the runs; None unless every run settles) of
        ``controller`` at ``value``."""
        return self.point(controller, value)["nast"]

    def runs(self) -> list[dict[str, Any]]:
        """One row per run: the controller, the grid value and the run's fields."""
        rows = []
        for c in self.data["controllers"]:
            for p in c["points"]:
                for r in p["runs"]:
                    row = {"controller": c["id"], "value": p["value"]}
                    row.update(r)
                    rows.append(row)
        return rows

    def to_pandas(self) -> Any:
        """``runs()`` as a pandas DataFrame (pandas must be installed)."""
        try:
            import pandas
        except ImportError as error:
            raise ImportError("to_pandas needs pandas: pip install pandas") from error
        return pandas.DataFrame(self.runs())


class Trajectory:
    """One recorded run: numpy arrays ``t``, ``q1``, ``q2``, ``u`` (the command), ``u_applied``
    (after the unit saturation) and ``xc`` (the controller's states, one row per sample), and
    ``run``, the run's figures as a study's runs have them."""

    def __init__(self, data: dict[str, Any]):
        self.t: np.ndarray = data["t"]
        self.q1: np.ndarray = data["q1"]
        self.q2: np.ndarray = data["q2"]
        self.u: np.ndarray = data["u"]
        self.u_applied: np.ndarray = data["u_applied"]
        self.xc: np.ndarray = data["xc"]
        #: the plant's whole state, one row per sample (``q1``, ``q2`` its first two columns)
        self.x: np.ndarray = data["x"]
        self.run: dict[str, Any] = data["run"]

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        return f"Trajectory({len(self)} samples, outcome={self.run['outcome']!r})"

    def to_pandas(self) -> Any:
        """The samples as a pandas DataFrame: ``t, q1, q2, xc1, …, u, u_applied``."""
        try:
            import pandas
        except ImportError as error:
            raise ImportError("to_pandas needs pandas: pip install pandas") from error
        columns = {"t": self.t, "q1": self.q1, "q2": self.q2}
        for k in range(self.xc.shape[1]):
            columns[f"xc{k + 1}"] = self.xc[:, k]
        columns["u"] = self.u
        columns["u_applied"] = self.u_applied
        return pandas.DataFrame(columns)


class Tuning(dict):
    """A tuning's result: the command line's ``tune`` JSON as a dict, with the tuned
    controller one call away."""

    def __init__(self, data: dict[str, Any], law: Controller | None = None):
        super().__init__(data)
        self._law = law

    def controller(self) -> Controller:
        """The tuned law: a built-in law at its tuned parameters, or for an integrator's tuning
        the law with the tuned gain. A study file's controller is the file's to build: run
        the file with ``self["set_args"]``."""
        if "gain" in self and self._law is not None:
            return self._law.with_integrator(self["gain"])
        if self._law is not None:
            return self._law.with_params(self["params"])
        if self["id"] not in controller_ids():
            raise ValueError(f"{self['id']!r} is a study file's controller: run the file with "
                             f"set={self.get('set_args')}")
        return controller(self["id"], **self["params"])


def nominal(controllers: Iterable[ControllerLike] | ControllerLike | None = None, *,
            plant: Plant | None = None, initial: Any = None, **settings: Any) -> Study:
    """The nominal study (the 20 initial conditions on the circle of radius 5, the nominal
    plant) of ``controllers`` (Controllers or ids; default the paper's thirteen). Settings:
    ``dt``, ``horizon``, ``full_horizon``, ``mirror_pairs``, ``max_steps``, ``max_memory``
    (GiB), as the command line's flags.

    ``plant`` (from :func:`plant`) runs on a linear plant of one's own instead, and
    ``initial`` gives the initial conditions as whole states of the plant's order (lists or a
    2-D numpy array, one row per point; default: the paper's circle in the plane of the
    first two states, the others zero). A point of another length, a plant mode the step
    ``dt`` does not resolve or a law reading more outputs than the plant has raise
    ``ValueError`` naming ``plant`` or ``initial``, before anything runs."""
    return Study(*_native.nominal(_controllers(controllers, table1_ids()),
                                  **_problem(plant, initial), **settings))


def sweep(test: str, controllers: Iterable[ControllerLike] | ControllerLike | None = None,
          values: Sequence[float] | None = None, *, plant: Plant | None = None,
          initial: Any = None, **settings: Any) -> Study:
    """The test ``test`` (one of ``test_ids()``) over its grid or ``values``, for
    ``controllers`` (default the off-nominal suite). Settings as ``nominal`` (``plant`` and
    ``initial`` included: on a plant of one's own the pole tests and the appendage, which
    change the paper's plant, are refused, and a command test needs a plant that can follow a
    reference), and ``m0`` (appendage masses) and ``seed`` (noise)."""
    values = None if values is None else [float(v) for v in values]
    return Study(
        *_native.sweep(test, _controllers(controllers, suite_ids()), values=values,
                       **_problem(plant, initial), **settings)
    )


def run(path: str, set: Mapping[str, float] | Sequence[str] | None = None,
        **limits: Any) -> Study:
    """The study file at ``path`` (TOML, as ``naive-control run`` reads it), with ``set``
    overrides (``{"NAME.PARAM": VALUE}`` or ``["NAME.PARAM=VALUE", ...]``). Limits:
    ``max_steps``, ``max_memory``."""
    return Study(_native.run_file(str(path), set=_set_items(set), **limits))


def _set_items(set: Mapping[str, float] | Sequence[str] | None) -> list[str]:
    if set is None:
        return []
    if isinstance(set, Mapping):
        return [f"{key}={float(value)!r}" for key, value in set.items()]
    return list(set)


def simulate(controller: ControllerLike, q0: Sequence[float] | None = None, *,
             horizon: float = 200.0, dt: float = 1e-3, every: int = 1,
             full_horizon: bool = False, plant: Plant | None = None,
             **limits: Any) -> Trajectory:
    """One run of ``controller`` from ``q0`` (default ``(5, 0)``) on the nominal plant,
    recorded every ``every`` steps, as ``naive-control simulate`` makes it: it stops once
    settled and quiet, unless ``full_horizon=True``. With ``plant`` (from :func:`plant`) the
    run is on that plant and ``q0`` is its whole initial state (default ``(5, 0, …, 0)``);
    ``Trajectory.x`` holds the whole state."""
    law = _controllers(controller, [])[0]
    given = _problem(plant, None)
    if plant is None:
        q0 = (5.0, 0.0) if q0 is None else q0
        start = [float(q0[0]), float(q0[1])]
    elif q0 is None:
        start = [5.0] + [0.0] * (plant.order - 1)
    else:
        start = np.asarray(q0, dtype=float).ravel().tolist()
    return Trajectory(
        _native.simulate(law, start, dt=dt, horizon=horizon, full_horizon=full_horizon,
                         every=every, **given, **limits)
    )


class Margins(dict):
    """The margins: the command line's ``margins`` JSON as a dict, with shortcuts."""

    def margin(self, controller: str, test: str, m0: float | None = None) -> dict[str, Any]:
        """The margin record of ``controller`` on ``test`` (and appendage mass ``m0``)."""
        for c in self["controllers"]:
            if c["id"] != controller:
                continue
            for m in c["margins"]:
                side = m["side"]
                if side["test"] == test and (m0 is None or side.get("m0") == m0):
                    return m
            raise ValueError(f"{controller} has no margin on {test}")
        raise ValueError(f"no controller {controller!r} among the margins")


def margins(controllers: Iterable[ControllerLike] | ControllerLike | None = None, *,
            tests: Sequence[str] | None = None, tol: float = 0.01, seed: int = 0,
            m0: Sequence[float] | None = None, keys: Sequence[str] | None = None,
            plant: Plant | None = None, initial: Any = None, **settings: Any) -> Margins:
    """Each controller's margin on each one-parameter test (default all of them and the
    off-nominal suite), as ``naive-control margins``: how far the parameter may go before some
    initial condition stops settling, bisected to the relative tolerance ``tol``. Settings:
    ``dt``, ``horizon``, ``max_steps``, ``max_memory``, and ``plant`` and ``initial`` as for
    :func:`nominal` (the pole and appendage tests are not searched on a plant of one's own:
    name the ``tests``). ``keys`` (condition keys, e.g. ``["plant.a[2][2]", "delay"]``)
    searches those keys down and up from their nominal values instead, as ``naive-control
    margins --key``."""
    return Margins(
        _native.margins(_controllers(controllers, suite_ids()),
                        tests=None if tests is None else list(tests),
                        m0=None if m0 is None else [float(m) for m in m0],
                        tol=tol, seed=seed, keys=None if keys is None else list(keys),
                        **_problem(plant, initial), **settings)
    )


class MonteCarlo(dict):
    """A Monte Carlo study: the command line's three parts as a dict: ``montecarlo`` (the
    header), ``samples`` (one record per sample) and ``summary``."""

    def to_pandas(self) -> Any:
        """One row per sample and controller: the sample's values and the controller's
        outcome (pandas must be installed)."""
        try:
            import pandas
        except ImportError as error:
            raise ImportError("to_pandas needs pandas: pip install pandas") from error
        rows = []
        for record in self["samples"]:
            base = {k: v for k, v in record.items() if k != "controllers"}
            for outcome in record["controllers"]:
                row = dict(base)
                row.update(outcome)
                rows.append(row)
        return pandas.DataFrame(rows)


def _uncertain_items(uncertain: Mapping[str, str] | Sequence[str] | None) -> list[str]:
    if uncertain is None:
        return []
    if isinstance(uncertain, Mapping):
        return [f"{key}={value}" for key, value in uncertain.items()]
    return [str(item) for item in uncertain]


def _box(path: str | None, set: Any, uncertain: Any, controllers: Any) -> dict[str, Any]:
    """The keywords naming a Monte Carlo's or a worst case's box and controllers: a study
    file, or the uncertain keys and the controllers (default the off-nominal suite)."""
    box: dict[str, Any] = {"set": _set_items(set), "uncertain": _uncertain_items(uncertain)}
    if path is None:
        box["controllers"] = _controllers(controllers, suite_ids())
    elif controllers is not None:
        box["controllers"] = _controllers(controllers, [])
    return box


def montecarlo(path: str | None = None, samples: int = 100, *, seed: int = 0,
               set: Mapping[str, float] | Sequence[str] | None = None,
               uncertain: Mapping[str, str] | Sequence[str] | None = None,
               controllers: Iterable[ControllerLike] | ControllerLike | None = None,
               plant: Plant | None = None, initial: Any = None,
               **settings: Any) -> MonteCarlo:
    """``samples`` samples (Latin hypercube, ``seed``) of a box of uncertain keys, as
    ``naive-control montecarlo`` runs them: the study file ``path``'s ``[uncertain]`` table,
    its controllers and settings (``set``: overrides of its controllers), or ``uncertain``
    keys (``{"mass": "uniform:0.5:2", "delay": "uniform:0.01:0.3"}``) for ``controllers``
    (Controllers, ids or Python laws; default the off-nominal suite) on the paper's circle,
    with ``dt`` and ``horizon``. Limits: ``max_steps``, ``max_memory`` (GiB).

    ``plant`` and ``initial`` (as for :func:`nominal`) put the keys' study on a plant of
    one's own, whose entries are keys too: ``uncertain={"plant.a[2][2]": "uniform:-12:-8"}``."""
    return MonteCarlo(
        _native.montecarlo(None if path is None else str(path), int(samples), seed=seed,
                           **_box(path, set, uncertain, controllers),
                           **_problem(plant, initial), **settings)
    )


def merge(out: str | os.PathLike[str],
          parts: Iterable[str | os.PathLike[str]]) -> None:
    """Put the parts of a sharded sweep, study file or Monte Carlo (each the output of
    ``naive-control ... --shard I/N``, given in any order) together into the file ``out``,
    byte for byte the output of the unsharded run, as ``naive-control merge OUT PARTS...``
    does. Every part's digests, its points or samples and the coverage of the run by the
    parts are checked first: a part that does not fit raises ``ValueError`` naming it and
    why, and nothing is written; a failure to read or write raises ``OSError``."""
    _native.merge(os.fspath(out), [os.fspath(p) for p in parts])


class WorstCase(dict):
    """A worst-case search: the command line's ``worst-case`` JSON as a dict; per controller
    (``["controllers"]``) the worst point found, re-simulated, and the command that simulates
    it again."""

    def point(self, controller: str) -> dict[str, Any]:
        """The worst point found for ``controller``, with its NAST and failures."""
        for c in self["controllers"]:
            if c["id"] == controller:
                return c
        raise KeyError(f"no controller {controller!r} in this search "
                       f"(it has: {', '.join(c['id'] for c in self['controllers'])})")

    def to_pandas(self) -> Any:
        """One row per controller: its worst point's values, NAST and counts (pandas must be
        installed)."""
        try:
            import pandas
        except ImportError as error:
            raise ImportError("to_pandas needs pandas: pip install pandas") from error
        rows = []
        for c in self["controllers"]:
            row = {"controller": c["id"]}
            row.update(c["point"])
            row.update({k: c[k] for k in ("nast", "settled", "runs", "diverged", "evaluations")})
            rows.append(row)
        return pandas.DataFrame(rows)


def worst_case(path: str | None = None, *, budget: int = 300, seed: int = 0,
               at: Mapping[str, float] | None = None,
               set: Mapping[str, float] | Sequence[str] | None = None,
               uncertain: Mapping[str, str] | Sequence[str] | None = None,
               controllers: Iterable[ControllerLike] | ControllerLike | None = None,
               plant: Plant | None = None, initial: Any = None,
               **settings: Any) -> WorstCase:
    """The worst case over a box of uncertain keys (given as for :func:`montecarlo`), as
    ``naive-control worst-case`` finds it: per controller the point where it settles slowest
    or some initial condition fails, in ``budget`` points (the tuner's search, ``seed``),
    simulated again in full. ``at`` (every key's value) simulates that point instead; it
    searches nothing, so it takes no ``budget`` or ``seed`` of its own. ``plant`` and
    ``initial`` as for :func:`montecarlo`."""
    return WorstCase(
        _native.worst_case(None if path is None else str(path), budget=budget, seed=seed,
                           at=None if at is None else [(k, float(v)) for k, v in at.items()],
                           **_box(path, set, uncertain, controllers),
                           **_problem(plant, initial), **settings)
    )


def tune(id: str | ControllerLike, *, objective: str = "nominal", seed: int = 0,
         budget: int | None = None, params: Sequence[str] | None = None,
         max_chattering: float | None = None, integrator: float | None = None,
         study: str | None = None, dt: float = 1e-3, horizon: float = 200.0,
         plant: Plant | None = None, **start: float) -> Tuning:
    """Tune as ``naive-control tune`` does.

    - ``objective`` "nominal" (NAST) or "robust": the built-in law ``id``'s parameters
      ``params`` (default every tunable one), from its nominal parameters with ``start`` set
      (e.g. ``k1=0.5``); budget 300. ``id`` may be a Controller: a built-in law from its
      parameters, or a law of one's own from :func:`state_space` over the entries its ``tune``
      names. With ``study``, the controller named ``id`` of that study file, from its
      parameters there (``start``: overrides of them), with the file's run settings.
    - ``objective`` "integrator": the gain ``k_I`` of the ad hoc integrator (Fig. 9) around
      ``id`` (a built-in id with ``start`` set, or any Controller, a Python law included), from
      the gain ``integrator`` (default 0.05), for the smallest worst steady-state error over the
      disturbance steps with every nominal run settling; budget 40.

    ``plant`` (from :func:`plant`) tunes a law's own parameters on that plant, from the
    paper's circle: the objective's initial conditions are ``(q1, q2)``, so the plant must
    have two states (as ``naive-control tune --study`` requires of a ``[plant]``).
    """
    given = _problem(plant, None)
    # Which options go with which objective and law is the library's to say (the command
    # line's rules); here only Python's own ways of giving a law are read: an id with its
    # parameters as keywords, or a Controller already built.
    if isinstance(id, str):
        if study is not None:
            return Tuning(_native.tune(id, objective=objective, seed=seed, budget=budget,
                                       params=None if params is None else list(params),
                                       max_chattering=max_chattering, integrator=integrator,
                                       study=str(study),
                                       set=[f"{id}.{k}={float(v)!r}" for k, v in start.items()],
                                       dt=dt, horizon=horizon, **given))
        law = controller(id, **start)
    elif start:
        raise ValueError(f"parameters {sorted(start)} are set on a built-in id; a Controller is "
                         "tuned from its own parameters: set them with "
                         "controller.with_params(...)")
    else:
        law = _controllers(id, [])[0]
    return Tuning(
        _native.tune(law, objective=objective, seed=seed, budget=budget,
                     params=None if params is None else list(params),
                     max_chattering=max_chattering, integrator=integrator,
                     study=None if study is None else str(study), dt=dt, horizon=horizon,
                     **given),
        law,
    )
