"""One source, compiled or not: the project's numba decorators.

Every piece of the closed loop (plant step, ship sampling, sensors, Kalman filter, eq. 4,
measurement processing, fuzzy scheduler, control laws, actuator, metrics) is a small
function over floats and float arrays decorated with `jitable`. Called from Python, such a
function *is* the plain Python function (the readable/debug path); called from a compiled
kernel, numba compiles it into the kernel. The kernels (whole run, batch, one control
period) are compositions of these functions; `compile_kernel` compiles a composition, and
the same composition called without compiling is the interpreted path. There is no second
implementation to keep in sync: tests pin compiled against uncompiled.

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
import warnings
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar

__all__ = [
    "NUMBA_AVAILABLE",
    "jitable",
    "prange",
    "compile_kernel",
    "source_fingerprint",
    "set_threads",
    "thread_count",
]

F = TypeVar("F", bound=Callable[..., Any])

try:  # pragma: no cover - depends on the environment
    import numba
    from numba.extending import register_jitable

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


def jitable(fn: F) -> F:
    """Mark a component function: plain Python when called from Python, compiled into a
    kernel when a compiled kernel calls it (``numba.extending.register_jitable``).

    The function must be numba-compatible: floats, ints, bools, tuples and numpy arrays,
    ``math`` functions, no Python objects.
    """
    if numba is None:  # pragma: no cover
        return fn
    return register_jitable(fn)  # type: ignore[no-any-return]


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
