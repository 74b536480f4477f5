"""`seacrane.workers.process_pool`: workers with one thread each, the parent untouched."""

from __future__ import annotations

import os

from seacrane.workers import SINGLE_THREAD_ENV, process_pool


def _env(name: str) -> tuple[str | None, int]:
    return os.environ.get(name), os.getpid()


def test_workers_get_one_thread_and_the_parent_keeps_its_environment(monkeypatch):
    # numba reads NUMBA_NUM_THREADS at every compilation and refuses a change once its
    # threads run: the parent, which compiles while the pool lives, must not see it
    for name in SINGLE_THREAD_ENV:
        monkeypatch.delenv(name, raising=False)
    with process_pool(2) as pool:
        assert all(os.environ.get(name) is None for name in SINGLE_THREAD_ENV)
        seen = [pool.submit(_env, "NUMBA_NUM_THREADS").result() for _ in range(6)]
        assert {value for value, _ in seen} == {"1"}
        assert os.getpid() not in {pid for _, pid in seen}
    assert all(os.environ.get(name) is None for name in SINGLE_THREAD_ENV)
