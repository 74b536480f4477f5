"""Runs of user controllers under the watchdog (``seacrane run`` and ``compare``).

A user controller is user code: it may hang or end its process (``os._exit``). Its build
and its run go to a guard process (`seacrane.workers.guarded_map`) with a wall-clock limit
per run; built-in controllers are compiled kernels and keep their direct path.
"""

from __future__ import annotations

from typing import Any

from seacrane.control.user import is_user_spec
from seacrane.errors import SeacraneInputError
from seacrane.loop.config import Scenario
from seacrane.loop.result import SimulationResult
from seacrane.validation import in_range
from seacrane.workers import DEFAULT_CONTROLLER_TIMEOUT_S, MAX_CONTROLLER_TIMEOUT_S, guarded_map

__all__ = ["ControllerFailedError", "build_guarded", "check_timeout", "simulate_guarded",
           "user_spec"]


class ControllerFailedError(RuntimeError):
    """A user controller's run overran its limit or its process exited without reporting
    (the command exits with status 1, "controller failed")."""


def check_timeout(value: float | None, field: str = "--controller-timeout") -> float:
    """The wall-clock limit per run [s]: `DEFAULT_CONTROLLER_TIMEOUT_S` when None, else in
    [1, `MAX_CONTROLLER_TIMEOUT_S`] (`SeacraneInputError` naming ``field``)."""
    if value is None:
        return DEFAULT_CONTROLLER_TIMEOUT_S
    return in_range(field, value, 1.0, MAX_CONTROLLER_TIMEOUT_S, "s")


def user_spec(scenario: Scenario, controller: str | None) -> str | None:
    """The user controller ``file.py:name`` a run would execute (the given one, else the
    scenario file's ``[controller] user``), None for a built-in controller."""
    if controller is not None:
        return controller if is_user_spec(controller) else None
    return scenario.user_controller


def _build(item: tuple[str, Scenario]) -> str:
    """(In a guard process) the error of building ``spec`` for the scenario, "" if none."""
    from seacrane.control.dispatch import make_controller

    spec, scenario = item
    try:
        make_controller(spec, scenario)
    except SeacraneInputError as exc:
        return str(exc)
    return ""


def _simulate(item: tuple[Scenario, str, str]) -> SimulationResult | str:
    """(In a guard process) the run of ``spec`` on the scenario, or the text of the input
    error that stopped it (a kernel controller numba cannot compile is bad input, exit 2,
    not a failed run)."""
    from seacrane.loop.simulate import simulate

    scenario, spec, engine = item
    try:
        return simulate(scenario, spec, engine=engine)
    except SeacraneInputError as exc:
        return str(exc)


def build_guarded(scenario: Scenario, spec: str, *,
                  limit_s: float = DEFAULT_CONTROLLER_TIMEOUT_S,
                  field: str = "--controller") -> None:
    """Build user controller ``spec`` for the scenario in a guard process (its module is
    imported there, not here): `SeacraneInputError` naming ``field`` when it does not
    build, `ControllerFailedError` when the build overran ``limit_s`` [s] or its process
    exited without reporting."""
    built = guarded_map(_build, [(spec, scenario)], limit_s, what="controller's build")[0]
    if not built.ok:
        raise ControllerFailedError(f"{spec}: {built.reason}")
    if built.value:
        raise SeacraneInputError(f"{field}: {str(built.value).removeprefix('controller: ')}")


def simulate_guarded(scenario: Scenario, spec: str, *, engine: str = "auto",
                     limit_s: float = DEFAULT_CONTROLLER_TIMEOUT_S,
                     field: str = "--controller") -> SimulationResult:
    """`seacrane.loop.simulate.simulate` of user controller ``spec`` in a guard process.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    spec : str
        ``file.py:name``.
    engine : str
        As for `simulate`.
    limit_s : float
        Wall-clock limit of the build and of the run, each [s].
    field : str
        The field a build error names.

    Raises
    ------
    SeacraneInputError
        The controller does not build (bad input).
    ControllerFailedError
        The build or the run overran ``limit_s`` or its process exited without reporting.
    """
    build_guarded(scenario, spec, limit_s=limit_s, field=field)
    got = guarded_map(_simulate, [(scenario, spec, engine)], limit_s)[0]
    if not got.ok:
        raise ControllerFailedError(f"{spec}: {got.reason}")
    if isinstance(got.value, str):
        raise SeacraneInputError(f"{field}: {got.value.removeprefix('controller: ')}")
    result: Any = got.value
    return result
