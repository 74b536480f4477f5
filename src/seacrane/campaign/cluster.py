"""Campaigns on a batch cluster: SLURM through dask-jobqueue, and the worker version check.

``seacrane campaign run FILE --cluster slurm --cluster-config slurm.toml`` starts a
`dask_jobqueue.SLURMCluster` from a small TOML file (`read_cluster_config`), scales it to
``jobs`` batch jobs and runs the campaign on it; ``--cluster jobqueue-local`` runs the same
machinery with dask-jobqueue's local stand-in (the jobs of `dask_jobqueue.local.LocalCluster`:
the worker command of the job script runs as a local process instead of going through
``sbatch``, split as bash splits it; no prologue, no ``#SBATCH`` lines), which is how it is
tested where SLURM is absent. Values that go into the worker command (``python``,
``local_directory``, ``worker_extra_args``) are quoted for bash (`shlex.quote`).
dask-jobqueue is the optional extra ``seacrane[cluster]``.

The configuration file::

    [cluster]
    jobs = 4                 # batch jobs (SLURMCluster.scale(jobs=...))
    cores = 8                # cores per job
    processes = 8            # Dask worker processes per job (default: cores; 1 thread each)
    memory = "16GB"          # memory per job
    walltime = "02:00:00"
    queue = "normal"         # SLURM partition
    account = "proj123"
    job_extra_directives = ["--constraint=haswell"]    # more #SBATCH lines
    job_script_prologue = ["module load python/3.11", "source ~/venvs/seacrane/bin/activate"]
    local_directory = "/tmp"   # worker scratch
    interface = "ib0"          # network interface of the workers
    worker_extra_args = []
    python = "/path/to/python" # the workers' interpreter (default: this one)
    wait_s = 600               # how long to wait for the first worker [s]

Every key is checked (type and range); an unknown key is refused with one line naming
``cluster.KEY``. The job script always exports one BLAS/OpenMP/numba thread per worker
(`seacrane.workers.SINGLE_THREAD_ENV`).

Whatever the cluster, the workers' versions are checked before anything is submitted
(`seacrane.campaign.store.check_worker_versions`).
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import re
import shlex
import shutil
import sys
import tomllib
from dataclasses import dataclass, field
from typing import Any

from seacrane.errors import SeacraneInputError
from seacrane.validation import shown

__all__ = ["CLUSTER_KINDS", "ClusterConfig", "read_cluster_config", "parse_cluster_config",
           "jobqueue_cluster", "job_script"]

CLUSTER_KINDS = ("slurm", "jobqueue-local")


@dataclass(frozen=True)
class ClusterConfig:
    """A dask-jobqueue cluster (see the module docstring for the keys; sizes as SLURM
    takes them: memory a string such as ``"16GB"``, walltime ``"HH:MM:SS"``)."""

    jobs: int = 1
    cores: int = 1
    processes: int | None = None
    memory: str = "4GB"
    walltime: str | None = None
    queue: str | None = None
    account: str | None = None
    job_extra_directives: tuple[str, ...] = ()
    job_script_prologue: tuple[str, ...] = ()
    local_directory: str | None = None
    interface: str | None = None
    worker_extra_args: tuple[str, ...] = ()
    python: str | None = None
    wait_s: float = 600.0
    source: str = field(default="", compare=False)

    def kwargs(self, kind: str) -> dict[str, Any]:
        """Keyword arguments of the dask-jobqueue cluster class of ``kind``.

        dask-jobqueue joins the worker command into one line of the job script, which
        bash runs: ``python``, ``local_directory`` and every ``worker_extra_args`` value
        are quoted for it (`shlex.quote`: a space or ``$(...)`` in them stays one
        literal word); the local stand-in splits that line the same way
        (`_SeacraneLocalJob`). ``job_script_prologue`` holds the user's own shell lines and
        is not quoted.
        """
        from seacrane.workers import SINGLE_THREAD_ENV

        env = [f"export {k}=1" for k in SINGLE_THREAD_ENV]
        kw: dict[str, Any] = {
            "cores": self.cores, "processes": self.processes or self.cores,
            "memory": self.memory, "job_script_prologue": [*self.job_script_prologue, *env],
            "worker_extra_args": [shlex.quote(a) for a in self.worker_extra_args],
            "python": shlex.quote(self.python or sys.executable),
        }
        if self.local_directory is not None:
            kw["local_directory"] = shlex.quote(self.local_directory)
        if self.interface is not None:  # a plain name (checked): also the scheduler's
            kw["interface"] = self.interface
        if kind != "slurm":  # the local stand-in runs the script's last line without a shell
            del kw["job_script_prologue"]
        if kind == "slurm":
            kw["job_extra_directives"] = list(self.job_extra_directives)
            for key in ("walltime", "queue", "account"):
                if getattr(self, key) is not None:
                    kw[key] = getattr(self, key)
        return kw


_STRINGS = ("memory", "walltime", "queue", "account", "local_directory", "interface", "python")
_LISTS = ("job_extra_directives", "job_script_prologue", "worker_extra_args")


def parse_cluster_config(text: str, source: str = "cluster config") -> ClusterConfig:
    """Parse and check a ``[cluster]`` TOML text (one line naming ``cluster.KEY`` if bad)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SeacraneInputError(f"{source}: not valid TOML: {exc}") from None
    other = sorted(set(doc) - {"cluster"})
    if other or not isinstance(doc.get("cluster"), dict):
        raise SeacraneInputError(f"{source}: must hold one [cluster] table"
                                 + (f", got {other[0]!r}" if other else ""))
    sec = doc["cluster"]
    known = {f for f in ClusterConfig.__dataclass_fields__ if f != "source"}
    for key in sec:
        if key not in known:
            raise SeacraneInputError(f"{source}: cluster.{key}: unknown key (allowed: "
                                     f"{', '.join(sorted(known))})")
    values: dict[str, Any] = {}
    for key, lo, hi in (("jobs", 1, 10_000), ("cores", 1, 1024), ("processes", 1, 1024)):
        if key in sec:
            v = sec[key]
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise SeacraneInputError(f"{source}: cluster.{key}: must be an integer in "
                                         f"[{lo}, {hi}], got {shown(v)}")
            values[key] = v
    if "processes" in values and values["processes"] > values.get("cores", 1):
        raise SeacraneInputError(f"{source}: cluster.processes: must be at most cluster.cores "
                                 f"({values.get('cores', 1)}: one thread per worker), got "
                                 f"{values['processes']}")
    for key in _STRINGS:
        if key in sec:
            v = sec[key]
            if not isinstance(v, str) or not v.strip() or "\n" in v or "\0" in v:
                raise SeacraneInputError(f"{source}: cluster.{key}: must be a one-line "
                                         f"string, got {shown(v)}")
            values[key] = v
    if "walltime" in values and not _walltime_ok(values["walltime"]):
        raise SeacraneInputError(f"{source}: cluster.walltime: must be [D-]HH:MM:SS or MM:SS, "
                                 f"got {shown(values['walltime'])}")
    if "memory" in values and not _memory_ok(values["memory"]):
        raise SeacraneInputError(f"{source}: cluster.memory: must be a size such as '16GB' or "
                                 f"'512MiB', got {shown(values['memory'])}")
    processes = values.get("processes", values.get("cores", 1))
    memory = _memory_bytes(values.get("memory", ClusterConfig.memory))
    if memory < processes * MIN_WORKER_MEMORY:
        raise SeacraneInputError(
            f"{source}: cluster.memory: must be at least {MIN_WORKER_MEMORY // 2**20} MiB per "
            f"worker process ({processes} per job: at least "
            f"{processes * MIN_WORKER_MEMORY / 2**30:.3g} GiB; a worker holds the compiled "
            f"loop), got {shown(values.get('memory', ClusterConfig.memory))}")
    if "interface" in values and not re.fullmatch(r"[A-Za-z0-9_.:-]{1,64}", values["interface"]):
        raise SeacraneInputError(f"{source}: cluster.interface: must be a network interface "
                                 f"name such as 'ib0' or 'eth0', got {shown(values['interface'])}")
    for key in _LISTS:
        if key in sec:
            v = sec[key]
            if not isinstance(v, list) or not all(
                    isinstance(s, str) and "\n" not in s and "\0" not in s for s in v):
                raise SeacraneInputError(f"{source}: cluster.{key}: must be a list of one-line "
                                         f"strings, got {shown(v)}")
            values[key] = tuple(v)
    if "wait_s" in sec:
        v = sec["wait_s"]
        if isinstance(v, bool) or not isinstance(v, int | float) or not (
                math.isfinite(v) and 0 < v <= 86_400):
            raise SeacraneInputError(f"{source}: cluster.wait_s: must be a time in (0, 86400] "
                                     f"s, got {shown(v)}")
        values["wait_s"] = float(v)
    return ClusterConfig(**values, source=source)


def _walltime_ok(text: str) -> bool:
    return re.fullmatch(r"(\d+-)?\d{1,3}:\d{2}(:\d{2})?", text.strip()) is not None


_MEMORY_RE = re.compile(r"(\d+(?:\.\d+)?)\s*([KMGT])(i?)(B?)", re.I)


def _memory_ok(text: str) -> bool:
    return _MEMORY_RE.fullmatch(text.strip()) is not None


def _memory_bytes(text: str) -> float:
    """Bytes of a checked size (``16GB`` = 16e9, ``512MiB`` = 512 * 2**20, as Dask reads
    them)."""
    m = _MEMORY_RE.fullmatch(text.strip())
    if m is None:
        return 0.0
    power = "KMGT".index(m.group(2).upper()) + 1
    return float(m.group(1)) * (1024 if m.group(3) else 1000) ** power


MIN_WORKER_MEMORY = 512 * 2**20
"""Least ``memory`` per worker process [bytes]: a Dask worker holding seacrane's compiled
loop takes ~300 MB, and Dask pauses a worker at 80 % of its limit."""


def read_cluster_config(path: str) -> ClusterConfig:
    """`parse_cluster_config` of a file (read defensively: `seacrane.io.read_input_text`)."""
    from seacrane.io import read_input_text

    return parse_cluster_config(read_input_text(path, "--cluster-config"), str(path))


def _jobqueue(kind: str) -> Any:
    try:
        import dask_jobqueue
        import dask_jobqueue.local
    except ImportError:
        raise SeacraneInputError(f"--cluster: {kind} needs dask-jobqueue; install it with "
                                 f"pip install 'seacrane[cluster]'") from None
    return dask_jobqueue.SLURMCluster if kind == "slurm" else _local_cluster_class()


_JOB_FAILURES: list[str] = []
"""Why local stand-in jobs failed to start (`_SeacraneLocalJob`), newest last."""


def _local_cluster_class() -> Any:
    """dask-jobqueue's local stand-in whose jobs split the worker command as bash would
    (`shlex.split`: quoted values with spaces stay one argument; dask-jobqueue's own
    splits at every blank) and record why a job did not start (`_JOB_FAILURES`)."""
    from dask_jobqueue.core import JobQueueCluster
    from dask_jobqueue.local import LocalJob
    from tornado.process import Subprocess

    class _SeacraneLocalJob(LocalJob):  # type: ignore[misc,valid-type]
        async def _submit_job(self, script_filename: str) -> str:
            from seacrane.io import read_input_text

            words = shlex.split(read_input_text(script_filename, "job script"))
            try:
                self.process = Subprocess(words, stdout=Subprocess.STREAM,
                                          stderr=Subprocess.STREAM)
            except OSError as exc:
                _JOB_FAILURES.append(f"cannot start {words[0]!r}: {exc.strerror or exc}")
                raise
            lines = []
            while True:
                try:
                    line = await self.process.stderr.read_until(b"\n")
                except Exception:  # noqa: BLE001 - the worker exited before registering
                    _JOB_FAILURES.append(" ".join("".join(lines).split())[-300:]
                                         or "the worker exited without a word")
                    raise
                lines.append(line.decode("utf-8", "replace"))
                if b"Registered to:" in line:
                    return str(self.process.pid)
                if b"error" in line.lower():
                    _JOB_FAILURES.append(" ".join(lines[-1].split())[:300])
                    raise RuntimeError("worker failed: " + "".join(lines))

        @classmethod
        async def _close_job(cls, job_id: str | None, cancel_command: Any) -> None:
            if job_id is not None:
                with contextlib.suppress(OSError):
                    os.kill(int(job_id), 9)

    class _SeacraneLocalCluster(JobQueueCluster):  # type: ignore[misc,valid-type]
        job_cls = _SeacraneLocalJob

    return _SeacraneLocalCluster


def _check_local(config: ClusterConfig) -> None:
    """What the local stand-in needs on this machine, checked before it starts (one line
    naming ``cluster.python`` / ``cluster.local_directory``)."""
    python = config.python or sys.executable
    found = python if os.sep in python else shutil.which(python)
    if found is None or not (os.path.isfile(found) and os.access(found, os.X_OK)):
        raise SeacraneInputError(f"{config.source}: cluster.python: {python!r} is not an "
                                 f"executable file here (the workers' interpreter; default "
                                 f"this one, {sys.executable})")
    if config.local_directory is not None:
        folder = os.path.abspath(os.path.expanduser(config.local_directory))
        probe = folder
        while not os.path.lexists(probe):  # the nearest existing folder must take it
            probe = os.path.dirname(probe)
        if not os.path.isdir(probe) or not os.access(probe, os.W_OK | os.X_OK):
            raise SeacraneInputError(
                f"{config.source}: cluster.local_directory: {config.local_directory!r} is "
                f"not a writable folder here ({probe!r} "
                f"{'is not a folder' if not os.path.isdir(probe) else 'is not writable'}); "
                f"give the workers' scratch folder")


_QUIET = ("tornado.application", "asyncio", "distributed.deploy.spec", "distributed.core",
          "distributed.scheduler", "distributed.deploy.adaptive", "dask_jobqueue")


@contextlib.contextmanager
def _quiet_start() -> Any:
    """Silence the tracebacks Dask and tornado log while a cluster's jobs start: a job
    that fails is reported once, in one line (`jobqueue_cluster`)."""
    loggers = [logging.getLogger(name) for name in _QUIET]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


def jobqueue_cluster(kind: str, config: ClusterConfig) -> tuple[Any, Any]:
    """(Client, cluster) of a dask-jobqueue cluster of ``config.jobs`` jobs, after the first
    worker has joined (at most ``config.wait_s``).

    Raises
    ------
    SeacraneInputError
        dask-jobqueue missing, the cluster cannot start, a local stand-in job cannot
        start (naming ``cluster.python``), or no worker joined in time.
    """
    import time

    if kind not in CLUSTER_KINDS:
        raise SeacraneInputError(f"--cluster: must be one of {', '.join(CLUSTER_KINDS)}, got "
                                 f"{shown(kind)}")
    cls = _jobqueue(kind)
    if kind == "jobqueue-local":
        _check_local(config)
    from distributed import Client

    _JOB_FAILURES.clear()
    with _quiet_start():
        cluster = cls(**config.kwargs(kind))
        try:
            cluster.scale(jobs=config.jobs)
            client = Client(cluster)
            deadline = time.monotonic() + config.wait_s
            while True:
                try:
                    client.wait_for_workers(1, timeout=min(1.0, config.wait_s))
                    break
                except (TimeoutError, OSError):
                    pass
                if _JOB_FAILURES:
                    client.close()
                    raise SeacraneInputError(
                        f"{config.source}: cluster.python: the worker of the {kind} cluster "
                        f"did not start ({_JOB_FAILURES[0]}); check cluster.python, "
                        f"cluster.local_directory and cluster.worker_extra_args")
                if time.monotonic() > deadline:
                    client.close()
                    raise SeacraneInputError(
                        f"--cluster: no worker of the {kind} cluster joined within "
                        f"{config.wait_s:g} s (cluster.wait_s in {config.source}); check the "
                        f"queue (squeue) and the job logs")
        except BaseException:
            with contextlib.suppress(Exception):
                cluster.close()
            raise
    return client, cluster


def job_script(kind: str, config: ClusterConfig) -> str:
    """The batch script dask-jobqueue would submit for one job (no job is submitted)."""
    cls = _jobqueue(kind)
    cluster = cls(**config.kwargs(kind))
    try:
        return cluster.job_script()
    finally:
        cluster.close()
