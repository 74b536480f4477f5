"""User controllers named ``path/to/file.py:name`` (CLI, scenario and campaign files).

``name`` in the file is either a controller (a `KernelController` or a Python controller
with ``reset``/``step``) or a factory ``name(scenario) -> controller`` that builds one for
the scenario (its nominal model, target, estimator). A controller *class* is a factory:
its constructor is called with the scenario when it takes one argument, with nothing when
it takes none. The file is user code: seacrane
imports it as the user asked, the way a plugin is loaded (``docs/controllers.md``).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import inspect
import sys
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

from seacrane.errors import SeacraneInputError

__all__ = ["is_user_spec", "split_spec", "user_controller", "user_tunables"]


def is_user_spec(text: object) -> bool:
    """True for ``something.py:name``."""
    return isinstance(text, str) and ".py:" in text


def split_spec(spec: str, field: str = "controller") -> tuple[Path, str]:
    """(file, attribute) of ``file.py:name``; bad syntax raises `SeacraneInputError`."""
    path, sep, name = spec.rpartition(":")
    if not sep or not path.endswith(".py") or not name.isidentifier():
        raise SeacraneInputError(
            f"{field}: must be 'path/to/file.py:name' (name a Python identifier), got {spec!r}"
        )
    return Path(path), name


@functools.lru_cache(maxsize=64)
def _load(path: str, field: str = "controller") -> Any:
    key = "seacrane_user_" + hashlib.sha256(path.encode()).hexdigest()[:16]
    spec = importlib.util.spec_from_file_location(key, path)
    if spec is None or spec.loader is None:
        raise SeacraneInputError(f"{field}: cannot load {path!r} as Python")
    module = importlib.util.module_from_spec(spec)
    sys.modules[key] = module
    try:
        spec.loader.exec_module(module)
    except (SeacraneInputError, KeyboardInterrupt):
        sys.modules.pop(key, None)
        raise
    except BaseException as exc:  # noqa: BLE001 - user code (SystemExit too): one line
        sys.modules.pop(key, None)
        raise SeacraneInputError(
            f"{field}: importing {path!r} failed: {type(exc).__name__}: {exc}"
        ) from None
    return module


def _factory_arguments(factory: Any, scenario: Any, spec: str, field: str) -> tuple:
    """``(scenario,)`` or ``()``: what ``factory`` (a function or a class) is called with.

    A function is called with the scenario; a class with the scenario when its constructor
    takes one argument, with nothing when it takes none.
    """
    if not isinstance(factory, type):
        return (scenario,)
    try:
        signature = inspect.signature(factory)
    except (TypeError, ValueError):  # a builtin or extension type: try the documented form
        return (scenario,)
    for args in ((scenario,), ()):
        try:
            signature.bind(*args)
        except TypeError:
            continue
        return args
    raise SeacraneInputError(
        f"{field}: {spec!r} is a class whose constructor takes neither the scenario nor "
        f"no argument (signature {signature}); give it __init__(self, scenario) or "
        f"__init__(self), or name a factory function")


def _user_object(spec: str, field: str) -> Any:
    path, name = split_spec(spec, field)
    if not path.is_file():
        raise SeacraneInputError(f"{field}: no such file {str(path)!r} (from {spec!r})")
    module = _load(str(path.resolve()), field)
    obj: Any = getattr(module, name, None)
    if obj is None:
        raise SeacraneInputError(f"{field}: {str(path)!r} has no {name!r}")
    return obj


def user_tunables(spec: str, field: str = "--controller") -> dict[str, tuple[float, float, str]]:
    """The ``TUNABLE`` declaration of user factory ``file.py:name``: keyword → (lower,
    upper, ``"log"`` or ``"lin"``), the gains `seacrane tune` may pass to it as keyword
    arguments (``name(scenario, **gains)``); ``{}`` when it declares none.

    Raises
    ------
    SeacraneInputError
        A ``TUNABLE`` that is not such a mapping (one line naming the entry).
    """
    obj = _user_object(spec, field)
    table = getattr(obj, "TUNABLE", None)
    if table is None:
        return {}
    if not isinstance(table, dict):
        raise SeacraneInputError(f"{field}: {spec!r}: TUNABLE must be a dict "
                                 f"{{name: (lower, upper, 'log' | 'lin')}}, got "
                                 f"{type(table).__name__}")
    out: dict[str, tuple[float, float, str]] = {}
    for key, entry in table.items():
        ok = (isinstance(key, str) and key.isidentifier() and isinstance(entry, tuple | list)
              and len(entry) == 3 and entry[2] in ("log", "lin")
              and all(isinstance(v, int | float) and not isinstance(v, bool)
                      for v in entry[:2]))
        if ok:
            lo, hi = float(entry[0]), float(entry[1])
            ok = lo < hi and (entry[2] == "lin" or lo > 0.0) and all(
                abs(v) < 1e300 for v in (lo, hi))
        if not ok:
            raise SeacraneInputError(
                f"{field}: {spec!r}: TUNABLE[{key!r}] must be (lower, upper, 'log' | 'lin') "
                f"with finite lower < upper (lower > 0 for 'log') and a keyword name, got "
                f"{entry!r}")
        out[key] = (lo, hi, str(entry[2]))
    return out


def user_controller(spec: str, scenario: Any, field: str = "controller",
                    gains: dict[str, float] | None = None) -> Any:
    """The controller ``file.py:name`` builds for ``scenario`` (named after the spec);
    ``gains``: keyword arguments of the factory (its ``TUNABLE`` ones, `user_tunables`)."""
    obj = _user_object(spec, field)
    if gains and not callable(obj):
        raise SeacraneInputError(f"{field}: {spec!r} is not a factory; gains need one")
    if isinstance(obj, type) or not (hasattr(obj, "step") and hasattr(obj, "reset")) and (
            callable(obj)):
        # a factory: a function of the scenario, or a class whose constructor takes the
        # scenario or nothing (the class itself has step and reset, but unbound)
        args = _factory_arguments(obj, scenario, spec, field)
        try:
            ctl = obj(*args, **(gains or {}))
        except (SeacraneInputError, KeyboardInterrupt):
            raise
        except BaseException as exc:  # noqa: BLE001 - user code (SystemExit too)
            raise SeacraneInputError(
                f"{field}: {spec!r} failed to build a controller: {type(exc).__name__}: {exc}"
            ) from None
    elif hasattr(obj, "step") and hasattr(obj, "reset"):
        ctl = obj
    else:
        raise SeacraneInputError(f"{field}: {spec!r} is neither a controller nor a factory")
    step_function = getattr(ctl, "step_function", None)
    if step_function is not None and not (isinstance(step_function, types.FunctionType) or (
            hasattr(step_function, "py_func"))):
        raise SeacraneInputError(
            f"{field}: {spec!r} gave a KernelController whose step is "
            f"{type(step_function).__name__}, not a function"
        )
    if not (callable(getattr(ctl, "step", None)) and callable(getattr(ctl, "reset", None))):
        raise SeacraneInputError(
            f"{field}: {spec!r} gave {type(ctl).__name__}, not a controller (needs reset() "
            f"and step(Measurement), or a KernelController)"
        )
    try:
        ctl.name = spec
    except AttributeError:
        pass
    return ctl


UserFactory = Callable[[Any], Any]
