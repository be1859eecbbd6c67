"""Type hints of the extension module `naive_control._native` (the Rust engine). Use the
package `naive_control`, which wraps it."""

from typing import Any

VERSION: str

class Controller:
    """A law built at its parameters (built-in or of one's own); immutable."""

    @property
    def name(self) -> str: ...
    @property
    def params(self) -> dict[str, float]: ...
    @property
    def integrator(self) -> float | None: ...
    def with_integrator(self, gain: float) -> Controller: ...
    def with_params(self, params: dict[str, float]) -> Controller: ...
    def matrices(
        self,
    ) -> tuple[list[list[float]], list[list[float]], list[list[float]], list[list[float]]]: ...

class Plant:
    """A plant of one's own, checked; immutable: linear, x' = A x + (B/m) f, y = C x, or
    written in Python, x' = derivative(x, f/m), y = C x (A and B raise AttributeError)."""

    @property
    def name(self) -> str: ...
    @property
    def order(self) -> int: ...
    @property
    def outputs(self) -> int: ...
    @property
    def settle(self) -> list[int]: ...
    @property
    def A(self) -> list[list[float]]: ...
    @property
    def B(self) -> list[list[float]]: ...
    @property
    def C(self) -> list[list[float]]: ...
    @property
    def fastest_mode(self) -> float: ...
    @property
    def recorded(self) -> bool: ...

def plant_matrices(
    name: str,
    a: list[list[float]],
    b: list[list[float]],
    c: list[list[float]],
    settle: list[int],
) -> Plant: ...
def plant_transfer_function(
    name: str, num: list[float], den: list[float], settle: list[int]
) -> Plant: ...
def python_plant(
    name: str,
    object: Any,
    order: int,
    c: list[list[float]],
    settle: list[int],
    odd: bool,
    fastest_mode: float | None,
    record: tuple[list[tuple[str, int, int, float]], list[int]] | None,
) -> Plant: ...
def controller(
    id: str, params: dict[str, float] | None = None, integrator: float | None = None
) -> Controller: ...
def state_space(
    name: str,
    measure: str,
    a: list[list[float]],
    b: list[list[float]],
    c: list[list[float]],
    d: list[list[float]],
    integrator: float | None = None,
    tune: list[tuple[str, tuple[float, float]]] = ...,
    dt: float | None = None,
) -> Controller: ...
def transfer_function(
    name: str,
    num: list[float],
    den: list[float],
    integrator: float | None = None,
    tune: list[tuple[str, tuple[float, float]]] = ...,
    dt: float | None = None,
) -> Controller: ...
def python_controller(
    object: Any,
    name: str,
    states: int,
    measure: str = "full-state",
    integrator: float | None = None,
    odd: bool = False,
    record: tuple[list[tuple[str, int, int, float]], list[int]] | None = None,
) -> Controller: ...
def controller_ids() -> list[str]: ...
def table1_ids() -> list[str]: ...
def suite_ids() -> list[str]: ...
def test_ids() -> list[str]: ...
def nominal(
    controllers: list[Controller],
    *,
    dt: float = 1e-3,
    horizon: float = 200.0,
    full_horizon: bool = False,
    mirror_pairs: bool = True,
    max_steps: float = 1e11,
    max_memory: float = 8.0,
    plant: Plant | None = None,
    initial: list[list[float]] | None = None,
) -> tuple[dict[str, Any], float]: ...
def sweep(
    test: str,
    controllers: list[Controller],
    *,
    values: list[float] | None = None,
    m0: list[float] | None = None,
    seed: int = 0,
    dt: float = 1e-3,
    horizon: float = 200.0,
    full_horizon: bool = False,
    mirror_pairs: bool = True,
    max_steps: float = 1e11,
    max_memory: float = 8.0,
    plant: Plant | None = None,
    initial: list[list[float]] | None = None,
) -> tuple[dict[str, Any], float]: ...
def run_file(
    path: str, *, set: list[str] = ..., max_steps: float = 1e11, max_memory: float = 8.0
) -> dict[str, Any]: ...
def simulate(
    controller: Controller,
    q0: list[float] = ...,
    *,
    dt: float = 1e-3,
    horizon: float = 200.0,
    full_horizon: bool = False,
    every: int = 1,
    max_steps: float = 1e11,
    plant: Plant | None = None,
) -> dict[str, Any]: ...
def tune(
    target: Controller | str,
    *,
    objective: str = "nominal",
    seed: int = 0,
    budget: int | None = None,
    params: list[str] | None = None,
    max_chattering: float | None = None,
    integrator: float | None = None,
    study: str | None = None,
    set: list[str] = ...,
    dt: float = 1e-3,
    horizon: float = 200.0,
    max_steps: float = 1e11,
    plant: Plant | None = None,
) -> dict[str, Any]: ...
def margins(
    controllers: list[Controller],
    *,
    tests: list[str] | None = None,
    m0: list[float] | None = None,
    tol: float = 0.01,
    seed: int = 0,
    dt: float = 1e-3,
    horizon: float = 200.0,
    max_steps: float = 1e11,
    max_memory: float = 8.0,
    plant: Plant | None = None,
    initial: list[list[float]] | None = None,
    keys: list[str] | None = None,
) -> dict[str, Any]: ...
def montecarlo(
    path: str | None,
    samples: int,
    *,
    seed: int = 0,
    set: list[str] = ...,
    uncertain: list[str] = ...,
    controllers: list[Controller] | None = None,
    dt: float | None = None,
    horizon: float | None = None,
    max_steps: float = 1e11,
    max_memory: float = 8.0,
    plant: Plant | None = None,
    initial: list[list[float]] | None = None,
) -> dict[str, Any]: ...
def merge(out: str, parts: list[str]) -> None: ...
def worst_case(
    path: str | None,
    *,
    budget: int = 300,
    seed: int = 0,
    at: list[tuple[str, float]] | None = None,
    set: list[str] = ...,
    uncertain: list[str] = ...,
    controllers: list[Controller] | None = None,
    dt: float | None = None,
    horizon: float | None = None,
    max_steps: float = 1e11,
    max_memory: float = 8.0,
    plant: Plant | None = None,
    initial: list[list[float]] | None = None,
) -> dict[str, Any]: ...
