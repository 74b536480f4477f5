"""One source, compiled or not: the project's numba decorators.

Every piece of the closed loop (plant step, ship sampling, sensors, Kalman filter, eq. 4,
measurement processing, fuzzy scheduler, control laws, actuator, metrics) is a small
function over floats and float arrays decorated with `jitable` (a numba dispatcher). The
kernels (whole run, batch, one control period) are compositions of these functions;
`compile_kernel` compiles a composition, and `interpreted` gives the same composition run
by CPython, every component it calls included (the readable/debug path). There is no
second implementation to keep in sync: tests pin compiled against uncompiled.

Caching. numba keys its on-disk cache on the entry function's own file only, so a kernel
closes over `source_fingerprint` (numba hashes closure contents into the key): a change in
any component recompiles the kernels that use it. When numba has no writable cache location
(a read-only package folder and no writable ``HOME`` or ``NUMBA_CACHE_DIR``), kernels are
compiled without a cache and one `RuntimeWarning` says so; nothing fails.

Without numba (or with ``NUMBA_DISABLE_JIT=1``) every kernel runs interpreted.
"""

from __future__ import annotations

import hashlib
import os
import types
import warnings
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar

__all__ = [
    "NUMBA_AVAILABLE",
    "jitable",
    "interpreted",
    "specialise",
    "composition",
    "prange",
    "compile_kernel",
    "compiled_ready",
    "source_fingerprint",
    "set_threads",
    "thread_count",
]

F = TypeVar("F", bound=Callable[..., Any])

try:  # pragma: no cover - depends on the environment
    import numba

    NUMBA_AVAILABLE = os.environ.get("NUMBA_DISABLE_JIT", "0") in ("", "0")
except ImportError:  # pragma: no cover
    numba = None
    NUMBA_AVAILABLE = False

if NUMBA_AVAILABLE:  # pragma: no branch
    prange = numba.prange
else:  # pragma: no cover
    prange = range

NUMBA_AVAILABLE: bool
"""True when kernels are compiled (numba importable and ``NUMBA_DISABLE_JIT`` unset)."""

_CACHE_WARNED = False


def jitable(fn: F | None = None) -> Any:
    """Mark a component function of the loop.

    With numba this is a lazily compiled ``numba.njit`` dispatcher (``error_model="numpy"``,
    ``nogil``, not cached on its own: a kernel that calls it carries its machine code in
    the kernel's cache entry), compiled without numba's reference counting (``_nrt=False``):
    a component never allocates, it reads and writes the vectors its kernel owns, and an
    atomic reference-count update per array argument per call cost more than the
    arithmetic (40 % of a run, measured). `interpreted` gives the same function run by
    CPython. The function must be numba-compatible: floats, ints, bools, tuples and numpy
    arrays, ``math`` functions, other components, no Python objects, no allocation, no
    recursion.

    Every component is inlined into its caller by LLVM (numba's ``forceinline``: the
    function is marked ``alwaysinline`` and inlined when the kernel's module is linked and
    optimised). A call that is not inlined passes each array argument as a 56-byte struct
    copied onto the stack: in a fig5 run about 80 array arguments per control period,
    measured with ``perf`` as 40 % of the kernel's time in the pushes alone. Inlining at
    LLVM's level leaves the compile time as it was (numba does not type the callee again
    in each caller, as its own IR-level ``inline="always"`` does, which tripled it), and
    floating-point results are unchanged bit for bit (no fast-math).
    """
    def wrap(f: F) -> F:
        if not NUMBA_AVAILABLE:
            return f
        options: dict[str, Any] = {"cache": False, "nogil": True, "error_model": "numpy",
                                   "_nrt": False, "forceinline": True}  # fmt: skip
        return numba.njit(**options)(f)  # type: ignore[no-any-return]

    return wrap if fn is None else wrap(fn)


def _is_component(value: object) -> bool:
    return NUMBA_AVAILABLE and isinstance(value, numba.core.registry.CPUDispatcher)


_TWINS: dict[int, Any] = {}


def interpreted(fn: Any) -> Any:
    """The interpreted twin of a component or composition: the same Python function with
    every component it calls (through its globals or closure) replaced by that component's
    own interpreted twin, recursively. Without numba, ``fn`` itself.

    Globals are taken as they are when the twin is made (numba freezes them at compile
    time too), so compiled and interpreted runs see the same constants.
    """
    if not NUMBA_AVAILABLE:
        return fn
    py = fn.py_func if _is_component(fn) else fn
    if not isinstance(py, types.FunctionType):
        return fn
    key = id(py)
    twin = _TWINS.get(key)
    if twin is not None:
        return twin
    globs = dict(py.__globals__)
    closure = None
    if py.__closure__ is not None:
        closure = tuple(types.CellType(c.cell_contents) for c in py.__closure__)
    twin = types.FunctionType(py.__code__, globs, py.__name__, py.__defaults__, closure)
    twin.__kwdefaults__ = py.__kwdefaults__
    twin.__doc__ = py.__doc__
    twin.__qualname__ = py.__qualname__
    _TWINS[key] = twin
    _KEEP.append(py)  # the id stays valid while the twin exists
    for name in py.__code__.co_names:
        value = globs.get(name)
        if _is_component(value) or (isinstance(value, types.FunctionType) and value is not py
                                     and value.__module__ == py.__module__):  # fmt: skip
            globs[name] = interpreted(value)
    if closure is not None:
        for cell in closure:
            value = cell.cell_contents
            if _is_component(value) or isinstance(value, types.FunctionType):
                cell.cell_contents = interpreted(value)
    return twin


_KEEP: list[Any] = []


def specialise(fn: Any, **globals_: Any) -> Any:
    """A copy of ``fn`` (a plain function or a component) whose global names ``globals_``
    refer to other objects: one source specialised at compile time, e.g. the RK4 scheme
    for a given right-hand side, or the whole-run composition for a given controller.
    (A component passed as an argument or held in a closure instead would keep numba from
    caching the kernel.)"""
    component = _is_component(fn)
    py = fn.py_func if component else fn
    globs = dict(py.__globals__)
    globs.update(globals_)
    # a distinct name per specialisation: numba names machine code after the function's
    # qualified name (and a counter that restarts in every process), so two cached kernels
    # holding different specialisations under one name would be linked to one of them
    tag = "__".join(f"{k}_{getattr(v, '__name__', type(v).__name__)}"
                    for k, v in sorted(globals_.items()))  # fmt: skip
    if len(py.__name__) + len(tag) > 60:  # nested specialisations: keep file names short
        tag = "s" + hashlib.sha256(f"{py.__qualname__}:{tag}".encode()).hexdigest()[:16]
    new = types.FunctionType(py.__code__, globs, f"{py.__name__}__{tag}", py.__defaults__,
                             py.__closure__)  # fmt: skip
    new.__qualname__ = f"{py.__qualname__}__{tag}"
    new.__doc__ = py.__doc__
    if not component:
        return new
    return jitable(new)


def composition(fn: F) -> F:
    """A composition of components called from another kernel (the whole run inside the
    batch kernel): a dispatcher with numba's reference counting (it may allocate), not
    cached on its own."""
    if not NUMBA_AVAILABLE:
        return fn
    return numba.njit(cache=False, nogil=True, error_model="numpy")(fn)  # type: ignore[no-any-return]


def _warn_no_cache(name: str, exc: Exception) -> None:
    global _CACHE_WARNED
    if not _CACHE_WARNED:
        warnings.warn(
            f"seacrane: numba has no writable cache location ({exc}); kernels are compiled "
            f"in every process (set NUMBA_CACHE_DIR to a writable folder to cache them)",
            RuntimeWarning,
            stacklevel=3,
        )
        _CACHE_WARNED = True


def compile_kernel(fn: F, *, parallel: bool = False, cache: bool = True) -> F:
    """Compile a kernel (a composition of `jitable` functions) with numba.

    Returns ``fn`` itself when numba is not available. ``cache=True`` stores the machine
    code on disk; where numba finds no writable cache location the kernel is compiled
    without a cache, with one warning per process.
    """
    if not NUMBA_AVAILABLE:
        return fn
    options = {"nogil": True, "error_model": "numpy", "parallel": parallel}
    if cache:
        try:
            return numba.njit(cache=True, **options)(fn)  # type: ignore[no-any-return]
        except RuntimeError as exc:  # "cannot cache function ...: no locator available"
            _warn_no_cache(getattr(fn, "__qualname__", "kernel"), exc)
    return numba.njit(cache=False, **options)(fn)  # type: ignore[no-any-return]


def compiled_ready(kernel: Any, args: tuple) -> bool:
    """True when calling the compiled ``kernel`` with ``args`` needs no compilation: it is
    compiled in this process (seacrane calls each kernel with one signature, so any
    compiled signature counts), or its machine code for these argument types is stored in
    numba's on-disk cache (probed through the cache index; any doubt answers False).
    Without numba, True (nothing to compile)."""
    if not NUMBA_AVAILABLE:
        return True
    if getattr(kernel, "overloads", None):
        return True  # compiled here (seacrane calls each kernel with one signature)
    try:
        sig = tuple(kernel.typeof_pyval(a) for a in args)
        cache = kernel._cache
        key = cache._index_key(sig, kernel.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # noqa: BLE001 - numba internals moved, no cache: not known ready
        return False


def source_fingerprint(files: Iterable[str | Path]) -> str:
    """SHA-256 over the bytes of ``files`` (the sources a kernel compiles in)."""
    h = hashlib.sha256()
    for f in sorted(str(p) for p in files):
        try:
            h.update(Path(f).read_bytes())
        except OSError:  # pragma: no cover - frozen installs
            h.update(f.encode())
    return h.hexdigest()


def thread_count() -> int:
    """Threads a parallel kernel may use (1 without numba)."""
    return int(numba.config.NUMBA_NUM_THREADS) if NUMBA_AVAILABLE else 1


def set_threads(n: int) -> int:
    """Set the threads of the parallel kernels launched from this thread; return them."""
    n = max(1, min(int(n), thread_count()))
    if NUMBA_AVAILABLE:
        numba.set_num_threads(n)
    return n
