"""Local worker processes that die with their parent.

seacrane starts worker processes in two places: a campaign's chunks
(`seacrane.campaign.store`) and reproduce's figures (`seacrane.study.reproduce`). Both use
`process_pool`: a `concurrent.futures.ProcessPoolExecutor` with the ``spawn`` start method
(no fork of a process that holds numba's or BLAS's threads), one BLAS/OpenMP/numba thread
per worker (no oversubscription), and workers that die with the parent: on Linux each
worker asks the kernel for ``SIGKILL`` when its parent exits or is killed
(``PR_SET_PDEATHSIG``), so a ``kill -9`` of the command leaves no orphan behind.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor

__all__ = ["SINGLE_THREAD_ENV", "die_with_parent", "process_pool"]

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
