"""Recording a Python law or plant: its ``evaluate`` (a plant's ``derivative``) is called once
on symbolic inputs, and the arithmetic it does on them is kept, operation by operation, for the
engine to evaluate without Python (``python_controller(..., record=True)``,
``python_plant(..., record=True)``).

Only what has one exact floating-point meaning is recorded: ``+``, ``-``, ``*``, ``/``, unary
minus and plus, ``abs``, and this module's :func:`sat` and :func:`sign`, on the inputs and on
numbers. Anything else (comparing an input, branching on it, ``**``, a ``math`` or numpy
function) raises :class:`Unrecordable` naming it.
"""

from __future__ import annotations

import numbers
from typing import Any

MAX_NODES = 10_000
"""The most operations (inputs and constants included) a record may have, as the engine's."""

HINT = ("a record may use only + - * /, unary minus, abs, naive_control.sat and "
        "naive_control.sign on its inputs; leave record off for anything else")


class Unrecordable(TypeError):
    """What the law or plant did to a symbolic input that a record cannot hold."""


class _Tape:
    """The nodes recorded so far: ``(operation, a, b, value)``."""

    def __init__(self) -> None:
        self.nodes: list[tuple[str, int, int, float]] = []
        self.constants: dict[str, int] = {}

    def add(self, operation: str, a: int = 0, b: int = 0, value: float = 0.0) -> int:
        if len(self.nodes) >= MAX_NODES:
            raise Unrecordable(f"it does more than {MAX_NODES} operations")
        self.nodes.append((operation, a, b, value))
        return len(self.nodes) - 1

    def node_of(self, value: Any) -> int:
        """The node of a symbol, or of a number as a constant (one node per distinct bits)."""
        if isinstance(value, Symbol):
            if value._tape is not self:
                raise Unrecordable("a value from another law's record was used")
            return value._node
        if isinstance(value, numbers.Real) and not isinstance(value, Symbol):
            number = float(value)
            key = number.hex()
            if key not in self.constants:
                self.constants[key] = self.add("constant", value=number)
            return self.constants[key]
        raise Unrecordable(f"it used {value!r}, which is not a number")


class Symbol:
    """A value the recorded law computes: an input, or an operation on earlier values."""

    __slots__ = ("_tape", "_node")
    # numpy then leaves operators with a Symbol to the Symbol, which refuses ufuncs
    __array_ufunc__ = None

    def __init__(self, tape: _Tape, node: int) -> None:
        self._tape = tape
        self._node = node

    def _operation(self, operation: str, left: Any, right: Any) -> Symbol:
        if not isinstance(left, (Symbol, numbers.Real)) or not isinstance(right, (Symbol, numbers.Real)):
            return NotImplemented
        tape = self._tape
        return Symbol(tape, tape.add(operation, tape.node_of(left), tape.node_of(right)))

    def __add__(self, other: Any) -> Symbol:
        return self._operation("add", self, other)

    def __radd__(self, other: Any) -> Symbol:
        return self._operation("add", other, self)

    def __sub__(self, other: Any) -> Symbol:
        return self._operation("subtract", self, other)

    def __rsub__(self, other: Any) -> Symbol:
        return self._operation("subtract", other, self)

    def __mul__(self, other: Any) -> Symbol:
        return self._operation("multiply", self, other)

    def __rmul__(self, other: Any) -> Symbol:
        return self._operation("multiply", other, self)

    def __truediv__(self, other: Any) -> Symbol:
        return self._operation("divide", self, other)

    def __rtruediv__(self, other: Any) -> Symbol:
        return self._operation("divide", other, self)

    def __neg__(self) -> Symbol:
        return Symbol(self._tape, self._tape.add("negate", self._node))

    def __pos__(self) -> Symbol:
        return self

    def __abs__(self) -> Symbol:
        return Symbol(self._tape, self._tape.add("absolute", self._node))

    def _refuse(self, what: str) -> Any:
        raise Unrecordable(f"it {what} an input; {HINT}")

    def __bool__(self) -> bool:
        return self._refuse("branched on")

    def __float__(self) -> float:
        return self._refuse("converted to a number (a math function does this)")

    def __int__(self) -> int:
        return self._refuse("converted to an integer")

    def __index__(self) -> int:
        return self._refuse("indexed with")

    def __complex__(self) -> complex:
        return self._refuse("converted to a complex number")

    def __lt__(self, other: Any) -> bool:
        return self._refuse("compared")

    __le__ = __gt__ = __ge__ = __lt__

    def __eq__(self, other: Any) -> bool:  # type: ignore[override]
        return self._refuse("compared")

    __ne__ = __eq__
    __hash__ = None  # type: ignore[assignment]

    def __pow__(self, other: Any) -> Symbol:
        return self._refuse("raised to a power (write x * x)")

    __rpow__ = __pow__

    def __floordiv__(self, other: Any) -> Symbol:
        return self._refuse("floor-divided")

    __rfloordiv__ = __mod__ = __rmod__ = __divmod__ = __rdivmod__ = __floordiv__

    def __round__(self, digits: Any = None) -> Any:
        return self._refuse("rounded")

    __trunc__ = __floor__ = __ceil__ = __round__

    def __repr__(self) -> str:
        return f"<naive_control recorded value, node {self._node}>"


def sat(x: Any, limit: Any = 1.0) -> Any:
    """``x`` clipped to ``[-limit, limit]``: ``-limit`` below it, ``limit`` above it, ``x``
    between (and for NaN). On numbers it computes; in a recorded law it is recorded."""
    if isinstance(x, Symbol) or isinstance(limit, Symbol):
        tape = x._tape if isinstance(x, Symbol) else limit._tape
        return Symbol(tape, tape.add("sat", tape.node_of(x), tape.node_of(limit)))
    if x < -limit:
        return -limit
    if x > limit:
        return limit
    return x


def sign(x: Any) -> Any:
    """1.0 for positive ``x``, -1.0 for negative, 0.0 for zero and NaN. On numbers it computes;
    in a recorded law it is recorded."""
    if isinstance(x, Symbol):
        return Symbol(x._tape, x._tape.add("sign", x._node))
    if x > 0:
        return 1.0
    if x < 0:
        return -1.0
    return 0.0


def record(law: Any, states: int, measured: int) -> tuple[list[tuple[str, int, int, float]], list[int]]:
    """The nodes and outputs (``u``, then each state's rate) of ``law.evaluate`` called once on
    symbolic ``tau``, ``xc`` (``states`` values) and ``y`` (``measured`` values)."""
    tape = _Tape()
    tau = Symbol(tape, tape.add("tau"))
    xc = tuple(Symbol(tape, tape.add("state", k)) for k in range(states))
    y = tuple(Symbol(tape, tape.add("measured", k)) for k in range(measured))
    answer = law.evaluate(tau, xc, y)
    try:
        u, rates = answer
        rates = list(rates)
    except (TypeError, ValueError):
        raise Unrecordable(f"evaluate must return (u, dxc), not {answer!r}") from None
    if len(rates) != states:
        raise Unrecordable(f"evaluate returned {len(rates)} state rates; the controller has "
                           f"{states} states")
    return tape.nodes, [tape.node_of(u)] + [tape.node_of(r) for r in rates]


def record_plant(plant: Any, states: int) -> tuple[list[tuple[str, int, int, float]], list[int]]:
    """The nodes and outputs (each state's rate) of ``plant.derivative`` called once on
    symbolic ``x`` (``states`` values, the record's ``state`` inputs) and ``f`` (its
    ``measured`` input 0)."""
    tape = _Tape()
    x = tuple(Symbol(tape, tape.add("state", k)) for k in range(states))
    f = Symbol(tape, tape.add("measured", 0))
    answer = plant.derivative(x, f)
    try:
        rates = list(answer)
    except TypeError:
        raise Unrecordable(f"derivative must return the {states} state rates, not "
                           f"{answer!r}") from None
    if len(rates) != states:
        raise Unrecordable(f"derivative returned {len(rates)} rates; the plant has {states} "
                           "states")
    return tape.nodes, [tape.node_of(r) for r in rates]
