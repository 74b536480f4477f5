"""Crash-safe campaign results: append-only Parquet chunks, a manifest, resume, Dask.

Layout of a results folder::

    OUT/manifest.json           provenance, the campaign, base scenario and scatter texts,
                                layout (samples, controllers, chunk size), sessions, status
    OUT/chunks/chunk-000042.parquet   one file per *completed* chunk (rows of its samples)
    OUT/results.parquet         the final table: every chunk in run-id order
    OUT/summary.json, summary.md   statistics (seacrane.campaign.stats)

Crash safety. A chunk file is written to a temporary name in ``chunks/`` and renamed
(``os.replace``, atomic) only when complete, so after a ``kill -9`` the folder holds whole
chunks and maybe one stale ``.chunk-*.tmp``. `resume_campaign` deletes temporaries, checks
every chunk file (readable, right campaign hash, right row count; a bad one is deleted and
redone) and runs only the missing chunk ids. Rows depend only on the campaign and the sample
ids (`seacrane.campaign.spec`), so the final table of an interrupted and resumed campaign equals
that of an uninterrupted one: no lost and no duplicated rows (`finalize` checks that the run
ids are exactly 0 … runs − 1).

Provenance (the manifest, the Parquet schema metadata of every chunk and of
``results.parquet`` under the key ``seacrane``): package version, git commit (None when
unknown), Python/numpy/pyarrow versions, SHA-256 of the campaign file and of the base
scenario, the campaign seed and the seeding rule, the metric definitions (name, unit,
docstring), the criterion, the runner.

Execution. Chunks run on local processes (`concurrent.futures.ProcessPoolExecutor`, spawn
context, ``workers`` = all cores by default, ``workers = 1`` in-process) or on a Dask
cluster (``scheduler`` = an address, or ``"local"`` for a `distributed.LocalCluster`). Each
task receives the (small) campaign and a chunk id and rebuilds its runs; the parent writes
the chunks as they complete, with at most 2 × workers tasks in flight, so memory stays
bounded. A progress line with ETA goes to stderr.

pyarrow is an optional dependency (``pip install 'seacrane[campaign]'``), dask.distributed
another (``'seacrane[dask]'``); without them the functions raise `SeacraneInputError`
saying what to install.
"""

from __future__ import annotations

import datetime as _dt
import io
import json
import math
import os
import platform
import re
import subprocess
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seacrane import __version__
from seacrane.campaign.spec import Campaign, Runner, parse_campaign, run_chunk
from seacrane.errors import SeacraneInputError
from seacrane.io import atomic_write_bytes, atomic_write_text
from seacrane.loop.metrics import METRICS

__all__ = [
    "MANIFEST",
    "RESULTS",
    "FORMAT",
    "CampaignStore",
    "CampaignRun",
    "Progress",
    "git_commit",
    "provenance",
    "run_campaign",
    "resume_campaign",
    "dask_client",
    "execute",
    "summarise_store",
    "tables_identical",
]

FORMAT = "seacrane-campaign/1"
MANIFEST = "manifest.json"
RESULTS = "results.parquet"
CHUNKS = "chunks"
_CHUNK_RE = re.compile(r"^chunk-(\d{6,})\.parquet$")
_META_KEY = b"seacrane"
_SINGLE_THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                      "NUMBA_NUM_THREADS")


def _pyarrow() -> tuple[Any, Any]:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise SeacraneInputError(
            "campaign: results are stored as Parquet and need pyarrow; install it with "
            "pip install 'seacrane[campaign]'"
        ) from None
    return pa, pq


def _utc() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def git_commit() -> str | None:
    """``git rev-parse HEAD`` of the checkout the package runs from, or None."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=5, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    sha = out.stdout.strip()
    return sha if out.returncode == 0 and re.fullmatch(r"[0-9a-f]{40}", sha) else None


def _metric_definitions() -> list[dict[str, str]]:
    defs = []
    for name, (fn, unit) in METRICS.items():
        doc = (fn.__doc__ or "").strip().splitlines()
        defs.append({"name": name, "unit": unit, "definition": doc[0] if doc else ""})
    return defs


def provenance(campaign: Campaign, runner: str) -> dict[str, Any]:
    """What produced a result file (see the module docstring)."""
    try:
        import pyarrow

        pa_version = pyarrow.__version__
    except ImportError:  # pragma: no cover - only reached without pyarrow
        pa_version = None
    return {
        "seacrane_version": __version__,
        "git_commit": git_commit(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pyarrow": pa_version,
        "campaign_file": campaign.source,
        "campaign_sha256": campaign.sha256,
        "campaign_id": campaign.id,
        "campaign_seed": campaign.seed,
        "base_scenario": {"ref": campaign.base, "id": campaign.base_id,
                          "sha256": campaign.base_sha256},
        "design": campaign.describe(),
        "metrics": _metric_definitions(),
        "runner": runner,
    }


@dataclass
class CampaignRun:
    """What `run_campaign` / `resume_campaign` did.

    Attributes
    ----------
    folder : Path
        The results folder.
    results : Path
        ``results.parquet``.
    runs : int
        Rows of the final table.
    executed_runs : int
        Runs executed in this session (the rest came from chunks already on disk).
    wall_s : float
        Wall time of this session [s].
    status : dict
        Status → number of runs.
    """

    folder: Path
    results: Path
    runs: int
    executed_runs: int
    wall_s: float
    status: dict[str, int]


class Progress:
    """A one-line progress report with ETA on stderr.

    On a terminal the line is rewritten in place (at most every 0.2 s); otherwise a line is
    printed at most every ``interval`` seconds, and at the end.
    """

    def __init__(self, total: int, done: int = 0, label: str = "campaign",
                 stream: Any = None, enabled: bool = True, interval: float = 10.0) -> None:
        self.total, self.done, self.start_done = total, done, done
        self.label, self.enabled, self.interval = label, enabled, interval
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self.last = -math.inf

    def line(self) -> str:
        """The current progress text."""
        elapsed = time.perf_counter() - self.t0
        new = self.done - self.start_done
        rate = new / elapsed if elapsed > 0 else 0.0
        left = self.total - self.done
        eta = "--:--:--" if rate <= 0 else str(_dt.timedelta(seconds=round(left / rate)))
        pct = 100.0 * self.done / self.total if self.total else 100.0
        return (f"{self.label}: {self.done}/{self.total} runs ({pct:.1f} %), "
                f"{rate:.2f} runs/s, elapsed {_dt.timedelta(seconds=round(elapsed))}, "
                f"ETA {eta}")

    def advance(self, n: int) -> None:
        """Count ``n`` more completed runs."""
        self.done += n
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self.last < (0.2 if self.tty else self.interval) and self.done < self.total:
            return
        self.last = now
        end = "" if self.tty else "\n"
        prefix = "\r" if self.tty else ""
        print(f"{prefix}{self.line()}", end=end, file=self.stream, flush=True)

    def close(self) -> None:
        """Finish the line."""
        if self.enabled and self.tty:
            print(file=self.stream, flush=True)


class CampaignStore:
    """A results folder (see the module docstring).

    Use `CampaignStore.create` to start or continue a campaign and `CampaignStore.open` to
    read one.
    """

    def __init__(self, folder: str | Path, manifest: dict[str, Any]) -> None:
        self.folder = Path(folder)
        self.manifest = manifest

    # -- opening ------------------------------------------------------------------------
    @classmethod
    def open(cls, folder: str | Path) -> CampaignStore:
        """Open an existing results folder."""
        path = Path(folder) / MANIFEST
        try:
            manifest = json.loads(path.read_text(encoding="utf-8"))
        except OSError:
            raise SeacraneInputError(
                f"campaign: {str(folder)!r} is not a campaign results folder (no {MANIFEST})"
            ) from None
        except json.JSONDecodeError as exc:
            raise SeacraneInputError(f"campaign: {path}: unreadable manifest: {exc}") from None
        if manifest.get("format") != FORMAT:
            raise SeacraneInputError(f"campaign: {path}: format {manifest.get('format')!r}, "
                                     f"expected {FORMAT!r}")
        return cls(folder, manifest)

    @classmethod
    def create(cls, folder: str | Path, campaign: Campaign, runner: str) -> CampaignStore:
        """Start a results folder for ``campaign``, or continue the one already there.

        Raises
        ------
        SeacraneInputError
            The folder holds another campaign, or the same one in other chunks.
        """
        _pyarrow()
        folder = Path(folder)
        if (folder / MANIFEST).exists():
            store = cls.open(folder)
            m = store.manifest
            if m["provenance"]["campaign_sha256"] != campaign.sha256 or \
                    m["base_text"] != campaign.base_text:
                raise SeacraneInputError(
                    f"--out: {folder} holds the results of another campaign "
                    f"({m['provenance']['campaign_file']}, sha256 "
                    f"{m['provenance']['campaign_sha256'][:12]}…); choose another folder"
                )
            if m["layout"]["chunk_size"] != campaign.chunk_size:
                raise SeacraneInputError(
                    f"--chunk-size: {folder} was started with chunks of "
                    f"{m['layout']['chunk_size']} samples, got {campaign.chunk_size}; "
                    f"use 'seacrane campaign resume {folder}'"
                )
            return store
        manifest = {
            "format": FORMAT,
            "campaign_id": campaign.id,
            "title": campaign.title,
            "created_utc": _utc(),
            "status": "running",
            "provenance": provenance(campaign, runner),
            "layout": {"samples": campaign.samples, "controllers": list(campaign.controllers),
                       "chunk_size": campaign.chunk_size, "n_chunks": campaign.n_chunks,
                       "runs": campaign.n_runs},
            "columns": [{"name": n, "type": t} for n, t in campaign.columns()],
            "campaign_text": campaign.text,
            "campaign_folder": campaign.folder,
            "base_text": campaign.base_text,
            "base_folder": campaign.base_folder,
            "scatter_text": None if campaign.operability is None
            else campaign.operability.scatter_text,
            "sessions": [],
        }
        store = cls(folder, manifest)
        (folder / CHUNKS).mkdir(parents=True, exist_ok=True)
        store.save_manifest()
        return store

    def campaign(self) -> Campaign:
        """The stored campaign, rebuilt from the stored texts (not the files on disk)."""
        m = self.manifest
        return parse_campaign(
            m["campaign_text"], source=m["provenance"]["campaign_file"],
            folder=m["campaign_folder"], base_text=m["base_text"],
            base_folder=m["base_folder"], scatter_text=m["scatter_text"],
            chunk_size=m["layout"]["chunk_size"],
        )

    def save_manifest(self) -> None:
        """Write the manifest atomically."""
        atomic_write_text(self.folder / MANIFEST, json.dumps(self.manifest, indent=1) + "\n")

    # -- chunks -------------------------------------------------------------------------
    @property
    def chunk_folder(self) -> Path:
        """``OUT/chunks``."""
        return self.folder / CHUNKS

    def chunk_path(self, chunk_id: int) -> Path:
        """File of chunk ``chunk_id``."""
        return self.chunk_folder / f"chunk-{chunk_id:06d}.parquet"

    def _file_metadata(self, extra: dict[str, Any]) -> dict[bytes, bytes]:
        meta = {"provenance": self.manifest["provenance"], **extra}
        return {_META_KEY: json.dumps(meta).encode("utf-8")}

    def clean_temporaries(self) -> list[Path]:
        """Delete half-written temporaries left by a killed run; return them."""
        removed = []
        for folder in (self.folder, self.chunk_folder):
            if folder.is_dir():
                for p in folder.iterdir():
                    if p.name.startswith(".") and p.name.endswith(".tmp"):
                        p.unlink(missing_ok=True)
                        removed.append(p)
        return removed

    def expected_rows(self, chunk_id: int) -> int:
        """Rows of a complete chunk."""
        lay = self.manifest["layout"]
        start = chunk_id * lay["chunk_size"]
        n = max(0, min(lay["chunk_size"], lay["samples"] - start))
        return n * len(lay["controllers"])

    def completed_chunks(self, repair: bool = True) -> set[int]:
        """Ids of the valid chunk files; with ``repair``, invalid ones are deleted."""
        _, pq = _pyarrow()
        done: set[int] = set()
        if not self.chunk_folder.is_dir():
            return done
        sha = self.manifest["provenance"]["campaign_sha256"]
        n_chunks = self.manifest["layout"]["n_chunks"]
        for p in sorted(self.chunk_folder.iterdir()):
            m = _CHUNK_RE.match(p.name)
            if not m:
                continue
            cid = int(m.group(1))
            ok = cid < n_chunks
            if ok:
                try:
                    md = pq.read_metadata(p)
                    meta = json.loads((md.metadata or {}).get(_META_KEY, b"{}"))
                    ok = (md.num_rows == self.expected_rows(cid)
                          and meta.get("provenance", {}).get("campaign_sha256") == sha
                          and meta.get("chunk_id") == cid)
                except Exception:  # noqa: BLE001 - any unreadable file is redone
                    ok = False
            if ok:
                done.add(cid)
            elif repair:
                p.unlink(missing_ok=True)
        return done

    def write_chunk(self, chunk_id: int, table: Any) -> Path:
        """Write one completed chunk atomically (temporary file + rename)."""
        _, pq = _pyarrow()
        if table.num_rows != self.expected_rows(chunk_id):
            raise RuntimeError(f"chunk {chunk_id}: {table.num_rows} rows, expected "
                               f"{self.expected_rows(chunk_id)}")
        table = table.replace_schema_metadata(self._file_metadata({"chunk_id": chunk_id}))
        buf = io.BytesIO()
        pq.write_table(table, buf, compression="zstd")
        return atomic_write_bytes(self.chunk_path(chunk_id), buf.getvalue())

    def completed_runs(self, chunks: Iterable[int]) -> int:
        """Rows held by the given chunks."""
        return sum(self.expected_rows(c) for c in chunks)

    # -- the final table ----------------------------------------------------------------
    def finalize(self) -> Path:
        """Concatenate every chunk in run-id order into ``results.parquet`` (atomically).

        Raises
        ------
        RuntimeError
            A chunk is missing or the run ids are not exactly 0 … runs − 1.
        """
        pa, pq = _pyarrow()
        n_chunks = self.manifest["layout"]["n_chunks"]
        done = self.completed_chunks()
        missing = sorted(set(range(n_chunks)) - done)
        if missing:
            raise RuntimeError(f"campaign incomplete: {len(missing)} chunks missing "
                               f"(first {missing[0]}); run 'seacrane campaign resume'")
        target = self.folder / RESULTS
        tmp = self.folder / f".{RESULTS}.{os.getpid()}.tmp"
        writer = None
        expected = 0
        try:
            for cid in range(n_chunks):
                t = pq.read_table(self.chunk_path(cid)).replace_schema_metadata(None)
                ids = t.column("run_id").to_numpy()
                if ids.size and not np.array_equal(ids, np.arange(expected, expected + ids.size)):
                    raise RuntimeError(f"chunk {cid}: run ids out of order or duplicated")
                expected += ids.size
                if writer is None:
                    schema = t.schema.with_metadata(self._file_metadata(
                        {"rows": self.manifest["layout"]["runs"]}))
                    writer = pq.ParquetWriter(tmp, schema, compression="zstd")
                writer.write_table(t)
            if writer is not None:
                writer.close()
                writer = None
            if expected != self.manifest["layout"]["runs"]:
                raise RuntimeError(f"results: {expected} rows, expected "
                                   f"{self.manifest['layout']['runs']}")
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
            os.replace(tmp, target)
        finally:
            if writer is not None:
                writer.close()
            Path(tmp).unlink(missing_ok=True)
        return target

    def read_results(self, columns: list[str] | None = None) -> Any:
        """The final table (`pyarrow.Table`), or the completed chunks if not finalised."""
        pa, pq = _pyarrow()
        target = self.folder / RESULTS
        if target.exists():
            return pq.read_table(target, columns=columns)
        done = sorted(self.completed_chunks(repair=False))
        if not done:
            raise SeacraneInputError(f"campaign: {self.folder} holds no completed chunk yet")
        tables = [pq.read_table(self.chunk_path(c), columns=columns).replace_schema_metadata(None)
                  for c in done]
        return pa.concat_tables(tables)


# ---------------------------------------------------------------------------------------
# Execution


def dask_client(scheduler: str, workers: int) -> tuple[Any, Any]:
    """(Client, LocalCluster or None) for a scheduler address or ``"local"``.

    Raises
    ------
    SeacraneInputError
        dask.distributed is not installed, or the scheduler cannot be reached.
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise SeacraneInputError(
            "--scheduler: needs dask.distributed; install it with pip install 'seacrane[dask]'"
        ) from None
    if scheduler == "local":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        return Client(cluster), cluster
    try:
        return Client(scheduler, timeout="20s"), None
    except (OSError, TimeoutError) as exc:
        raise SeacraneInputError(f"--scheduler: cannot connect to {scheduler!r}: {exc}") from None


def execute(
    campaign: Campaign,
    store: CampaignStore,
    *,
    workers: int | None = None,
    scheduler: str | Any | None = None,
    runner: str | Runner = "compiled",
    progress: Progress | None = None,
    on_chunk: Callable[[int], None] | None = None,
) -> int:
    """Run the chunks that are not on disk yet and store each as it completes.

    Parameters
    ----------
    campaign : Campaign
        The campaign of ``store``.
    store : CampaignStore
        Where chunks go.
    workers : int, optional
        Local processes (default: all cores); 1 runs in this process.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address, ``"local"`` (a LocalCluster of ``workers`` processes) or
        an open Client; None runs locally.
    runner : str or callable
        The runner (`seacrane.campaign.spec.resolve_runner`); a name is sent to the workers.
    progress : Progress, optional
        Progress reporter.
    on_chunk : callable, optional
        Called with each chunk id after it is written (tests use it to interrupt).

    Returns
    -------
    int
        Runs executed.
    """
    todo = [c for c in range(campaign.n_chunks) if c not in store.completed_chunks()]
    n_workers = workers or os.cpu_count() or 1
    executed = 0

    def done(cid: int, table: Any) -> None:
        nonlocal executed
        store.write_chunk(cid, table)
        executed += table.num_rows
        if progress is not None:
            progress.advance(table.num_rows)
        if on_chunk is not None:
            on_chunk(cid)

    if not todo:
        return 0
    if scheduler is not None:
        _execute_dask(campaign, todo, scheduler, n_workers, runner, done)
    elif n_workers == 1:
        for cid in todo:
            done(cid, run_chunk(campaign, cid, runner))
    else:
        _execute_pool(campaign, todo, n_workers, runner, done)
    return executed


def _execute_pool(campaign: Campaign, todo: list[int], n_workers: int, runner: Any,
                  done: Callable[[int, Any], None]) -> None:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    ctx = multiprocessing.get_context("spawn")
    pending: dict[Any, int] = {}
    queue = iter(todo)
    # one BLAS/OpenMP/numba thread per worker process (as Dask workers do for BLAS): no
    # oversubscription.
    # Workers are spawned on demand, so the variables stay set while the pool lives.
    saved = {k: os.environ.get(k) for k in _SINGLE_THREAD_ENV}
    for k in _SINGLE_THREAD_ENV:
        os.environ.setdefault(k, "1")
    try:
        with ProcessPoolExecutor(max_workers=min(n_workers, len(todo)), mp_context=ctx) as pool:
            try:
                def submit() -> None:
                    cid = next(queue, None)
                    if cid is not None:
                        pending[pool.submit(run_chunk, campaign, cid, runner)] = cid

                for _ in range(2 * n_workers):
                    submit()
                while pending:
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in sorted(finished, key=lambda f: pending[f]):
                        cid = pending.pop(fut)
                        done(cid, fut.result())
                        submit()
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)
                raise
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _execute_dask(campaign: Campaign, todo: list[int], scheduler: Any, n_workers: int,
                  runner: Any, done: Callable[[int, Any], None]) -> None:
    if isinstance(scheduler, str):
        client, cluster = dask_client(scheduler, n_workers)
        own = True
    else:
        client, cluster, own = scheduler, None, False
    try:
        from distributed import as_completed

        n_threads = sum(client.nthreads().values()) or n_workers
        remote = client.scatter(campaign, broadcast=True, hash=False)
        prefix = f"seacrane-chunk-{campaign.sha256[:12]}-{time.time_ns()}"
        queue = iter(todo)
        keys: dict[str, int] = {}

        def submit() -> Any:
            cid = next(queue, None)
            if cid is None:
                return None
            key = f"{prefix}-{cid}"
            keys[key] = cid
            return client.submit(run_chunk, remote, cid, runner, key=key, pure=False)

        first = [f for f in (submit() for _ in range(2 * n_threads)) if f is not None]
        ac = as_completed(first)
        for fut in ac:
            cid = keys.pop(fut.key)
            table = fut.result()
            fut.release()
            done(cid, table)
            nxt = submit()
            if nxt is not None:
                ac.add(nxt)
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()


def tables_identical(a: Any, b: Any) -> bool:
    """True when two result tables hold the same rows bit for bit (NaN equals NaN).

    Schemas must be equal (metadata aside); float columns are compared as their IEEE-754
    bit patterns, the others with `pyarrow.Array.equals`.
    """
    pa, _ = _pyarrow()
    if not a.schema.equals(b.schema, check_metadata=False) or a.num_rows != b.num_rows:
        return False
    for name in a.column_names:
        ca, cb = a.column(name).combine_chunks(), b.column(name).combine_chunks()
        if pa.types.is_floating(ca.type):
            if ca.null_count or cb.null_count:
                if not ca.is_null().equals(cb.is_null()):
                    return False
            xa = np.asarray(ca.fill_null(0.0).to_numpy(zero_copy_only=False), dtype=np.float64)
            xb = np.asarray(cb.fill_null(0.0).to_numpy(zero_copy_only=False), dtype=np.float64)
            if not np.array_equal(xa.view(np.int64), xb.view(np.int64)):
                return False
        elif not ca.equals(cb):
            return False
    return True


def _scheduler_name(scheduler: Any) -> str | None:
    if scheduler is None or isinstance(scheduler, str):
        return scheduler
    info = getattr(scheduler, "scheduler", None)
    return str(getattr(info, "address", None) or scheduler)


def _status_counts(store: CampaignStore) -> dict[str, int]:
    table = store.read_results(columns=["status"])
    values, counts = np.unique(np.asarray(table.column("status").to_pylist(), dtype=str),
                               return_counts=True)
    return {str(v): int(c) for v, c in zip(values, counts, strict=True)}


def _session(store: CampaignStore, campaign: Campaign, *, workers: int | None,
             scheduler: Any, runner: Any, progress: bool, kind: str,
             on_chunk: Callable[[int], None] | None) -> CampaignRun:
    runner_name = runner if isinstance(runner, str) else getattr(runner, "__name__", "custom")
    stale = store.clean_temporaries()
    done_before = store.completed_chunks()
    first = store.manifest["sessions"][0] if store.manifest["sessions"] else None
    here = {"seacrane_version": __version__, "git_commit": git_commit(), "runner": runner_name}
    if first is not None and any(first.get(k) != v for k, v in here.items()):
        print(f"seacrane: warning: {store.folder} was started with "
              f"{ {k: first.get(k) for k in here} }, now {here}; rows of the two sessions may "
              f"differ in the last bits", file=sys.stderr)
    session = {"kind": kind, "started_utc": _utc(), **here,
               "scheduler": _scheduler_name(scheduler),
               "workers": workers or os.cpu_count(), "chunks_on_disk": len(done_before),
               "stale_temporaries_removed": len(stale)}
    store.manifest["sessions"].append(session)
    store.save_manifest()
    prog = Progress(campaign.n_runs, store.completed_runs(done_before), label=campaign.id,
                    enabled=progress)
    t0 = time.perf_counter()
    try:
        executed = execute(campaign, store, workers=workers, scheduler=scheduler,
                           runner=runner, progress=prog, on_chunk=on_chunk)
    finally:
        prog.close()
    results = store.finalize()
    wall = time.perf_counter() - t0
    session.update({"finished_utc": _utc(), "executed_runs": executed, "wall_s": wall})
    store.manifest["status"] = "complete"
    store.manifest["completed_utc"] = session["finished_utc"]
    store.save_manifest()
    counts = _status_counts(store)
    return CampaignRun(store.folder, results, campaign.n_runs, executed, wall, counts)


def run_campaign(
    campaign: Campaign,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | Any | None = None,
    runner: str | Runner = "compiled",
    progress: bool = True,
    on_chunk: Callable[[int], None] | None = None,
) -> CampaignRun:
    """Run ``campaign`` into the folder ``out`` (continuing it if it is already there).

    See `execute` for the arguments. Returns when ``results.parquet`` is written.
    """
    store = CampaignStore.create(out, campaign,
                                 runner if isinstance(runner, str) else "custom")
    return _session(store, campaign, workers=workers, scheduler=scheduler, runner=runner,
                    progress=progress, kind="run", on_chunk=on_chunk)


def resume_campaign(
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | Any | None = None,
    progress: bool = True,
    runner: str | Runner | None = None,
) -> CampaignRun:
    """Finish the campaign stored in ``out``: run only the chunks not on disk.

    The campaign, base scenario and scatter texts come from the manifest, and the runner of
    the first session is used unless ``runner`` is given.
    """
    store = CampaignStore.open(out)
    _pyarrow()
    campaign = store.campaign()
    if runner is None:
        runner = store.manifest["provenance"].get("runner", "compiled")
    return _session(store, campaign, workers=workers, scheduler=scheduler, runner=runner,
                    progress=progress, kind="resume", on_chunk=None)


def summarise_store(store: CampaignStore, campaign: Campaign | None = None) -> dict[str, Any]:
    """Statistics of a results folder (`seacrane.campaign.stats.summarise`), with provenance."""
    from seacrane.campaign.stats import summarise

    campaign = campaign or store.campaign()
    metrics = list(campaign.report_metrics)
    table = store.read_results(columns=["sample_id", "controller", "status", "success",
                                        *metrics])
    rows = {name: table.column(name).to_numpy(zero_copy_only=False)
            for name in table.column_names}
    seed = int(np.random.SeedSequence(campaign.seed, spawn_key=(0x5EAC,)).generate_state(1)[0])
    summary = summarise(rows, list(campaign.controllers), metrics, n_boot=campaign.bootstrap,
                        level=campaign.confidence, seed=seed)
    summary["criterion"] = campaign.criterion.text
    summary["complete"] = (store.folder / RESULTS).exists()
    summary["runs_in_table"] = int(table.num_rows)
    summary["provenance"] = store.manifest["provenance"]
    return summary

