"""Local worker processes that die with their parent.

seacrane starts worker processes in two places: a campaign's chunks
(`seacrane.campaign.store`) and reproduce's figures (`seacrane.study.reproduce`). Both use
`process_pool`: a `concurrent.futures.ProcessPoolExecutor` with the ``spawn`` start method
(no fork of a process that holds numba's or BLAS's threads), one BLAS/OpenMP/numba thread
per worker (no oversubscription), and workers that die with the parent: on Linux each
worker asks the kernel for ``SIGKILL`` when its parent exits or is killed
(``PR_SET_PDEATHSIG``), so a ``kill -9`` of the command leaves no orphan behind.

`GuardWorker` runs calls into user code (user controllers) in a long-lived child process
under a wall-clock watchdog: a call that overruns its limit is killed and reported as
failed, a child that exits without reporting (``os._exit`` in user code, a crash) is a
failed call, and the next calls go on in a fresh child; `guarded_map` is its calls over a
sequence.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import pickle
import select
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

__all__ = ["DEFAULT_CONTROLLER_TIMEOUT_S", "MAX_CONTROLLER_TIMEOUT_S", "Guarded", "GuardWorker",
           "SINGLE_THREAD_ENV", "die_with_parent", "guarded_map", "process_pool"]

DEFAULT_CONTROLLER_TIMEOUT_S = 600.0
"""Default wall-clock limit of one run of a user controller [s] (a run of the longest
built-in scenario takes seconds; the first run in a process also compiles the user's step
function)."""
MAX_CONTROLLER_TIMEOUT_S = 86400.0
"""Largest wall-clock limit of one run that may be set [s]."""
STARTUP_LIMIT_S = 120.0
"""Wall-clock limit of a guard process's start (Python, seacrane, the call's modules) [s]."""

SINGLE_THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                     "NUMBA_NUM_THREADS")  # fmt: skip
"""Variables set to 1 in a pool's workers (unless already set)."""


def die_with_parent(parent: int) -> None:
    """A pool worker's initializer: die with the parent (Linux ``PR_SET_PDEATHSIG``: the
    kernel sends SIGKILL when the parent exits or is killed), and exit at once if the
    parent ``parent`` (a process id) is already gone."""
    if sys.platform.startswith("linux"):
        import ctypes
        import signal

        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)
    if os.getppid() != parent:
        os._exit(1)


def _settle(seconds: float) -> None:
    """A first task for every worker: long enough that none is idle (and reused) before
    the next worker is started."""
    time.sleep(seconds)


@contextlib.contextmanager
def process_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A pool of ``workers`` (>= 1) spawned processes that die with this one, each with one
    BLAS/OpenMP/numba thread.

    Every worker is started when the pool opens, with `SINGLE_THREAD_ENV` set to 1 in its
    environment; this process's environment is restored at once (numba reads
    ``NUMBA_NUM_THREADS`` at every compilation and refuses a change once its threads run,
    so it must not see the workers' value). On any exception in the block (Ctrl-C
    included) the queued work is cancelled, the workers are terminated rather than waited
    for, and the block's exception propagates."""
    if workers < 1:
        raise ValueError(f"workers: must be >= 1, got {workers}")
    ctx = multiprocessing.get_context("spawn")
    saved = {k: os.environ.get(k) for k in SINGLE_THREAD_ENV}

    def restore() -> None:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v

    for k in SINGLE_THREAD_ENV:
        os.environ.setdefault(k, "1")
    try:
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                 initializer=die_with_parent,
                                 initargs=(os.getpid(),)) as pool:  # fmt: skip
            # the pool starts a worker per submitted task while none is idle: start them
            # all now, in the environment above
            for _ in range(workers):
                pool.submit(_settle, 0.2)
            restore()
            try:
                yield pool
            except BaseException:
                procs = list((getattr(pool, "_processes", None) or {}).values())
                pool.shutdown(wait=False, cancel_futures=True)  # (forgets its processes)
                for proc in procs:
                    with contextlib.suppress(Exception):
                        proc.terminate()
                raise
    finally:
        restore()


@dataclass(frozen=True)
class Guarded:
    """The outcome of one guarded call.

    Attributes
    ----------
    ok : bool
        The call returned (its value is ``value``).
    value : Any
        What it returned (None unless ``ok``).
    reason : str
        Why it failed: it raised (type and message), overran its limit, or its process
        exited without reporting.
    """

    ok: bool
    value: Any = None
    reason: str = ""


def _send(fd: int, obj: Any) -> None:
    _send_bytes(fd, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def _send_bytes(fd: int, data: bytes) -> None:
    view = memoryview(len(data).to_bytes(8, "little") + data)
    while view:
        view = view[os.write(fd, view):]


def _read_exact(stream: Any, size: int) -> bytes | None:
    data = b""
    while len(data) < size:
        block = stream.read(size - len(data))
        if not block:
            return None
        data += block
    return data


def _guard_main(fd: int) -> None:  # pragma: no cover - runs in the guard process
    """The guard process: read the framed ``(parent pid, func)`` from stdin (``func``'s
    module is imported now, within the start's limit), report ``("ready",)`` on ``fd``,
    then for every framed ``(func, item)`` on stdin report ``("ok", value)`` or
    ``("raised", text)``, until stdin ends."""
    stdin = sys.stdin.buffer
    head = _read_exact(stdin, 8)
    data = None if head is None else _read_exact(stdin, int.from_bytes(head, "little"))
    if data is None:
        return
    parent, _ = pickle.loads(data)
    die_with_parent(parent)
    _send(fd, ("ready",))
    while True:
        size = _read_exact(stdin, 8)
        if size is None:
            break
        data = _read_exact(stdin, int.from_bytes(size, "little"))
        if data is None:
            break
        try:
            func, item = pickle.loads(data)
            msg: tuple = ("ok", func(item))
        except BaseException as exc:  # noqa: BLE001 - user code (SystemExit too): a failed call
            msg = ("raised", f"{type(exc).__name__}: {' '.join(str(exc).split())[:300]}")
        try:
            data = pickle.dumps(msg, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:  # noqa: BLE001 - a value that does not pickle: a failed call
            data = pickle.dumps(("raised", f"its result cannot be sent back: "
                                           f"{type(exc).__name__}: "
                                           f"{' '.join(str(exc).split())[:200]}"))
        _send_bytes(fd, data)
    os.close(fd)


class _Child:
    """One guard process, its request pipe (its stdin) and its report pipe."""

    def __init__(self, func: Callable[[Any], Any]) -> None:
        r, w = os.pipe()
        env = {**os.environ, **{k: os.environ.get(k, "1") for k in SINGLE_THREAD_ENV}}
        code = f"from seacrane.workers import _guard_main; _guard_main({w})"
        try:
            self.proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE,
                                         pass_fds=(w,), env=env)  # fmt: skip
        finally:
            os.close(w)
        self.fd = r
        self.buf = b""
        data = pickle.dumps((os.getpid(), func), protocol=pickle.HIGHEST_PROTOCOL)
        self.write(len(data).to_bytes(8, "little") + data)

    def write(self, data: bytes) -> bool:
        """Send ``data`` to the child's stdin; False when the child is gone."""
        try:
            assert self.proc.stdin is not None
            self.proc.stdin.write(data)
            self.proc.stdin.flush()
        except (BrokenPipeError, ValueError, OSError):
            return False  # the child died: seen as an exit without a report
        return True

    def request(self, func: Callable[[Any], Any], item: Any) -> bool:
        """Send one call (framed); False when the child is gone."""
        data = pickle.dumps((func, item), protocol=pickle.HIGHEST_PROTOCOL)
        return self.write(len(data).to_bytes(8, "little") + data)

    def receive(self, deadline: float) -> tuple | None:
        """The next message, None when the child closed the pipe (it exited), or raise
        TimeoutError at ``deadline`` (`time.monotonic`)."""
        while True:
            if len(self.buf) >= 8:
                size = int.from_bytes(self.buf[:8], "little")
                if len(self.buf) >= 8 + size:
                    data, self.buf = self.buf[8:8 + size], self.buf[8 + size:]
                    return pickle.loads(data)
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError
            ready, _, _ = select.select([self.fd], [], [], left)
            if ready:
                block = os.read(self.fd, 1 << 20)
                if not block:
                    return None
                self.buf += block

    def close(self) -> int:
        """Kill the child (if it still runs) and return its exit status."""
        with contextlib.suppress(OSError):
            os.close(self.fd)
        with contextlib.suppress(OSError, ValueError):
            assert self.proc.stdin is not None
            self.proc.stdin.close()
        if self.proc.poll() is None:
            with contextlib.suppress(OSError):
                self.proc.kill()
        return self.proc.wait()


class GuardWorker:
    """A long-lived guard process for calls into user code, each under a wall-clock limit.

    The process (spawned: a fresh interpreter with one BLAS/OpenMP/numba thread, which
    dies with this process) is started at the first call and kept for the next ones, so
    what the user code compiles or caches (a numba kernel) is done once. A call that
    overruns its limit is killed with its process; one whose process exits without
    reporting (``os._exit`` or a crash in user code) is failed too; in both cases the next
    call starts a fresh process. A call that raises is failed with the exception's type
    and message. Use it as a context manager (or call `close`).

    Parameters
    ----------
    what : str
        What a call is, for the reasons (``"run"``).
    """

    def __init__(self, what: str = "run") -> None:
        self.what = what
        self.child: _Child | None = None
        self.starts = 0

    def __enter__(self) -> GuardWorker:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """End the guard process (if one runs)."""
        if self.child is not None:
            self.child.close()
            self.child = None

    def _start(self, limit_s: float, func: Callable[[Any], Any]) -> _Child:
        child = _Child(func)
        self.starts += 1
        try:
            first = child.receive(time.monotonic() + max(STARTUP_LIMIT_S, limit_s))
        except TimeoutError:
            first = None
        if first != ("ready",):
            status = child.close()
            raise RuntimeError(f"guard process did not start (exit status {status}); "
                               f"is seacrane importable by {sys.executable}?")
        return child

    def call(self, func: Callable[[Any], Any], item: Any, limit_s: float, *,
             what: str | None = None) -> Guarded:
        """``func(item)`` in the guard process, under ``limit_s`` [s] of wall-clock time.

        Parameters
        ----------
        func : callable
            A module-level function (pickled by reference).
        item : Any
            Its picklable argument.
        limit_s : float
            Wall-clock limit of the call [s]; a fresh process's start has its own limit,
            `STARTUP_LIMIT_S` (or ``limit_s`` when longer).
        what : str, optional
            What the call is, for its reason (default: the worker's ``what``).

        Returns
        -------
        Guarded
            The value, or why the call failed.
        """
        what = self.what if what is None else what
        if self.child is None:
            self.child = self._start(limit_s, func)
        child = self.child
        msg: tuple | None
        if not child.request(func, item):
            msg = None
        else:
            try:
                msg = child.receive(time.monotonic() + limit_s)
            except TimeoutError:
                self.close()
                return Guarded(False, reason=f"the {what} exceeded its wall-clock limit of "
                                             f"{limit_s:g} s and was stopped")
        if msg is None:
            self.child = None
            status = child.close()
            return Guarded(False, reason=f"the {what}'s process exited (status {status}) "
                                         f"without reporting a result (os._exit or a crash "
                                         f"in user code)")
        if msg[0] == "ok":
            return Guarded(True, value=msg[1])
        return Guarded(False, reason=str(msg[1]))


def guarded_map(func: Callable[[Any], Any], items: Sequence[Any], limit_s: float, *,
                what: str = "run") -> list[Guarded]:
    """``func(item)`` for each item, in a child process, each call under a wall-clock
    limit.

    The calls run in order in one child process (spawned: a fresh interpreter with one
    BLAS/OpenMP/numba thread, which dies with this process). A call that overruns
    ``limit_s`` is killed; one whose process exits without reporting (``os._exit`` or a
    crash in user code) is failed too; in both cases the remaining calls go on in a fresh
    child. A call that raises is failed with the exception's type and message.

    Parameters
    ----------
    func : callable
        A module-level function (it is pickled by reference into the child).
    items : sequence
        Picklable arguments, one call each.
    limit_s : float
        Wall-clock limit of each call [s]; the child's start has its own limit,
        `STARTUP_LIMIT_S` (or ``limit_s`` when longer).
    what : str
        What a call is, for the reasons (``"run"``).

    Returns
    -------
    list of Guarded
        One per item, in order.
    """
    with GuardWorker(what) as worker:
        return [worker.call(func, item, limit_s) for item in items]
