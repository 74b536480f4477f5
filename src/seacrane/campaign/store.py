"""Crash-safe campaign results: append-only Parquet chunks, a manifest, resume, Dask.

Layout of a results folder::

    OUT/manifest.json           provenance, the campaign, base scenario and scatter texts,
                                layout (samples, controllers, chunk size), sessions, status
    OUT/chunks/chunk-000042.parquet   one file per *completed* chunk (rows of its samples)
    OUT/results.parquet         the final table: every chunk in run-id order
    OUT/summary.json, summary.md   statistics (seacrane.campaign.stats)

Crash safety. A chunk file is written to a temporary name in ``chunks/`` and renamed
(``os.replace``, atomic) only when complete, so after a ``kill -9`` the folder holds whole
chunks and maybe one stale ``.chunk-*.tmp``. `resume_campaign` deletes seacrane's own
temporaries (names it writes; nothing else), checks every chunk file once (readable, right
campaign hash, right row count, and the SHA-256 of its decoded columns equal to the digest
stored in its metadata when it was written: a flipped byte is caught; a bad chunk is
reported, deleted and redone) and runs only the missing chunk ids: linear in the number of
chunks. The manifest records every chunk's SHA-256 too (``chunk_digests``, written before
the chunk file is renamed into place), and ``provenance.texts_sha256`` covers the stored
texts (manifest and every chunk): an edit of one file is detected, a coordinated edit of
manifest and chunks is not (docs/inputs.md). Every file of the folder is read through the
guarded reader (`seacrane.io.open_regular`: never a FIFO or a device).

Integrity. A lock (``OUT/.seacrane.lock``, ``flock``: released by the kernel when the
holder dies) keeps a second ``run``/``resume`` out of a folder in use; it names the
holder's pid. ``run`` refuses a non-empty folder that is not a campaign store unless
``force``. The manifest records the SHA-256 of every file the campaign reads (the base
scenario file and the roll records and RAO tables it reads, the scatter CSV, every user
controller file) and of the campaign file; ``resume`` and ``summary`` refuse when one
changed (`check_inputs`; special files are never opened: `input_sha256`), and ``summary``
checks ``results.parquet`` against the chunks (`CampaignStore.verify_results`). A
manifest names its runner; only the registry's runners (`seacrane.campaign.spec.RUNNERS`)
are accepted from it, and user controllers are resolved against the campaign file's own
list (`trusted_campaign`), so a results folder never makes seacrane import or run code. Worker
processes die with the parent (``PR_SET_PDEATHSIG`` on Linux).

Rows depend only on the campaign and the sample ids (`seacrane.campaign.spec`), so the
final table of an interrupted and resumed campaign equals that of an uninterrupted one: no
lost and no duplicated rows (`finalize` checks that the run ids are exactly 0 … runs − 1).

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
bounded. On a terminal a progress bar with an ETA goes to stderr (`seacrane.progress`).

pyarrow is an optional dependency (``pip install 'seacrane[campaign]'``), dask.distributed
another (``'seacrane[dask]'``); without them the functions raise `SeacraneInputError`
saying what to install.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import io
import json
import math
import os
import platform
import re
import stat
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
from seacrane.progress import ProgressBar
from seacrane.validation import shown
from seacrane.workers import SINGLE_THREAD_ENV, process_pool

__all__ = [
    "MANIFEST",
    "RESULTS",
    "FORMAT",
    "CampaignStore",
    "CampaignRun",
    "FolderLock",
    "campaign_inputs",
    "check_inputs",
    "input_sha256",
    "trusted_campaign",
    "table_digest",
    "Progress",
    "git_commit",
    "provenance",
    "run_campaign",
    "resume_campaign",
    "dask_client",
    "probe_scheduler",
    "texts_sha256",
    "chunk_file_bytes",
    "CHUNK_DIGESTS",
    "execute",
    "summarise_store",
    "tables_identical",
    "write_chunk_file",
    "DASK_RETRIES",
    "versions",
    "differences",
    "check_worker_versions",
    "VersionMismatchError",
]

FORMAT = "seacrane-campaign/1"
MANIFEST = "manifest.json"
RESULTS = "results.parquet"
CHUNKS = "chunks"
_CHUNK_RE = re.compile(r"^chunk-(\d{6,})\.parquet$")
_META_KEY = b"seacrane"
LOCK = ".seacrane.lock"
CHUNK_DIGESTS = "chunk_digests"
"""Manifest key: {chunk id: SHA-256 of its decoded content (`table_digest`)}, recorded
before the chunk file is renamed into place (absent in folders of older seacranes)."""
SAVE_INTERVAL_S = 1.0
"""Completed chunks are written with their checksums in the manifest in batches, at most
one manifest write per this many seconds (a kill loses at most that much work)."""
_WARNED: set[str] = set()
_ARROW_NAMES = {"float64": "double", "bool": "bool", "int64": "int64", "string": "string"}
"""Arrow's names of the column types a manifest lists."""
_OWN_TEMP_RE = re.compile(r"^\.(?:chunk-\d{6,}\.parquet|manifest\.json|results\.parquet|"
                          r"[\w.-]+\.(?:json|md|csv|png|html|parquet))\.[\w-]+\.tmp$")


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


def table_digest(table: Any) -> str:
    """SHA-256 of a table's decoded content: every column's name, type, validity and
    values, in order (schema metadata aside). Equal for the table written and the table
    read back; a damaged chunk decodes to other values or not at all."""
    pa, _ = _pyarrow()
    h = hashlib.sha256()
    for name in table.column_names:
        col = table.column(name).combine_chunks()
        h.update(name.encode("utf-8") + b"\0" + str(col.type).encode("utf-8") + b"\0")
        h.update(np.asarray(col.is_valid().to_numpy(zero_copy_only=False), dtype=bool).tobytes())
        if pa.types.is_floating(col.type) or pa.types.is_integer(col.type) or \
                pa.types.is_boolean(col.type):
            fill = False if pa.types.is_boolean(col.type) else 0
            values = np.asarray(col.fill_null(fill).to_numpy(zero_copy_only=False))
            h.update(np.ascontiguousarray(values).tobytes())
        else:
            h.update("\x1f".join("" if v is None else str(v)
                                  for v in col.to_pylist()).encode("utf-8"))
    return h.hexdigest()


def texts_sha256(campaign_text: str, base_text: str, scatter_text: str | None,
                 campaign_folder: str | None, base_folder: str | None, chunk_size: int) -> str:
    """SHA-256 of everything a stored campaign is rebuilt from (`CampaignStore.campaign`):
    the campaign, base scenario and scatter texts, the folders their relative paths are
    resolved in, and the chunk size. Recorded in the provenance (``texts_sha256``) of the
    manifest and of every chunk: a manifest whose texts were edited (another crane) is
    refused, and a chunk of other texts is never taken for one of these."""
    doc = [campaign_text, base_text, scatter_text, campaign_folder, base_folder, chunk_size]
    return hashlib.sha256(json.dumps(doc, ensure_ascii=False).encode("utf-8")).hexdigest()


def _campaign_texts_sha256(campaign: Campaign) -> str:
    plan = campaign.operability
    return texts_sha256(campaign.text, campaign.base_text,
                        None if plan is None else plan.scatter_text, campaign.folder,
                        campaign.base_folder, campaign.chunk_size)


def campaign_inputs(campaign: Campaign) -> dict[str, Any]:
    """What a campaign reads from disk, with SHA-256s: the campaign file, the base scenario
    file, every file the base scenario reads (roll records, RAO tables) for the base and
    the first sample, the scatter CSV of an operability campaign and every user
    controller file.

    Returns
    -------
    dict
        ``{"campaign_file": absolute path or None, "files": {absolute path: sha256},
        "kinds": {absolute path: what reads it}}``.
    """
    from seacrane.control.user import is_user_spec, split_spec
    from seacrane.io import read_input_bytes, recorded_inputs

    reads: dict[str, str] = {}
    kinds: dict[str, str] = {}

    def add(path: Path, kind: str) -> None:
        key = str(path.resolve())
        reads[key] = hashlib.sha256(read_input_bytes(path, kind)).hexdigest()
        kinds[key] = kind

    with recorded_inputs() as seen:
        folder = None if campaign.base_folder is None else Path(campaign.base_folder)
        from seacrane.study.scenarios import parse_scenario

        with contextlib.suppress(SeacraneInputError):
            parse_scenario(campaign.base_data, folder=folder)
        with contextlib.suppress(SeacraneInputError):
            campaign.scenario(0)
        reads.update(seen)
        kinds.update(dict.fromkeys(seen, "the base scenario"))
    if campaign.base_folder is not None:
        base = Path(campaign.base_folder) / Path(campaign.base).name
        if base.is_file():
            add(base, "campaign.base")
    plan = campaign.operability
    if plan is not None and campaign.folder is not None and plan.scatter_source != plan.scatter:
        scatter = Path(plan.scatter)
        scatter = scatter if scatter.is_absolute() else Path(campaign.folder) / scatter
        if scatter.is_file():
            add(scatter, "operability.scatter")
    for spec in campaign.controllers:
        if is_user_spec(spec):
            add(split_spec(spec, "campaign.controllers")[0], "campaign.controllers")
    source = None
    if campaign.folder is not None:
        path = Path(campaign.folder) / campaign.source
        if path.is_file():
            source = str(path.resolve())
    return {"campaign_file": source, "files": dict(sorted(reads.items())),
            "kinds": dict(sorted(kinds.items()))}


_SHA_RE = re.compile(r"[0-9a-f]{64}")


def input_sha256(path: str | Path) -> tuple[str | None, str]:
    """``(sha256, "")`` of an input file, or ``(None, why not)``: only a regular file of at
    most `seacrane.io.MAX_INPUT_BYTES` is read, checked with ``os.stat`` first and opened
    non-blocking (a FIFO, a device such as ``/dev/zero`` or a folder is never read)."""
    from seacrane.io import MAX_INPUT_BYTES

    try:
        info = os.stat(path)
    except OSError:
        return None, "is gone"
    if not stat.S_ISREG(info.st_mode):
        return None, "is not a regular file"
    if info.st_size > MAX_INPUT_BYTES:
        return None, f"has {info.st_size} bytes, more than the {MAX_INPUT_BYTES} allowed"
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        return None, "cannot be read"
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):  # replaced since the stat
            return None, "is not a regular file"
        h = hashlib.sha256()
        left = MAX_INPUT_BYTES + 1
        while left > 0:
            block = os.read(fd, min(left, 2**20))
            if not block:
                break
            h.update(block)
            left -= len(block)
        if left <= 0:
            return None, f"is longer than the {MAX_INPUT_BYTES} bytes allowed"
    except OSError:
        return None, "cannot be read"
    finally:
        os.close(fd)
    return h.hexdigest(), ""


def _recorded_inputs(store: CampaignStore) -> dict[str, Any] | None:
    """The manifest's ``inputs``, type-checked (one line naming the field if damaged)."""
    inputs = store.manifest.get("inputs")
    if inputs is None:
        return None  # a store written before inputs were recorded
    where = store.folder / MANIFEST
    if not isinstance(inputs, dict):
        raise SeacraneInputError(f"{where}: inputs: must be a table, got {shown(inputs)}; the "
                                 f"manifest is damaged")
    files = inputs.get("files", {})
    if not isinstance(files, dict):
        raise SeacraneInputError(f"{where}: inputs.files: must be a table of path: sha256, "
                                 f"got {shown(files)}; the manifest is damaged")
    for i, (path, sha) in enumerate(files.items()):
        if not (isinstance(path, str) and os.path.isabs(path) and "\0" not in path) or not (
                isinstance(sha, str) and _SHA_RE.fullmatch(sha)):
            raise SeacraneInputError(f"{where}: inputs.files[{i}]: must be an absolute path "
                                     f"and a SHA-256, got {shown(path)}: {shown(sha)}; the "
                                     f"manifest is damaged")
    source = inputs.get("campaign_file")
    if source is not None and not (isinstance(source, str) and os.path.isabs(source)
                                   and "\0" not in source):
        raise SeacraneInputError(f"{where}: inputs.campaign_file: must be an absolute path or "
                                 f"null, got {shown(source)}; the manifest is damaged")
    kinds = inputs.get("kinds", {})
    return {"campaign_file": source, "files": files,
            "kinds": kinds if isinstance(kinds, dict) else {}}


def check_inputs(store: CampaignStore, command: str = "resume") -> None:
    """Refuse (``command`` names the command in the message) when a file the campaign
    read at ``run`` changed, went away or is no longer a regular file of an input's size
    (`input_sha256`), or the campaign file changed (`campaign_inputs`)."""
    inputs = _recorded_inputs(store)
    if inputs is None:
        return
    for path, sha in inputs["files"].items():
        now, why = input_sha256(path)
        if now != sha:
            kind = inputs["kinds"].get(path)
            by = f"read as {kind}" if isinstance(kind, str) else "read by the campaign"
            raise SeacraneInputError(
                f"{command}: {path} ({by}) {why or 'changed'} since the campaign started "
                f"(sha256 {sha[:12]}…); restore it, or start a new results folder"
            )
    source = inputs["campaign_file"]
    if source is not None and os.path.lexists(source):
        now, why = _text_sha256(source)
        if now != store.manifest["provenance"]["campaign_sha256"]:
            raise SeacraneInputError(
                f"{command}: the campaign file {source} {why or 'changed'} since the campaign "
                f"started; {command} uses the stored campaign only: restore the file, or run "
                f"the new one into a new results folder"
            )


def _text_sha256(path: str) -> tuple[str | None, str]:
    """SHA-256 of a campaign file's text as `seacrane.io.read_input_text` decodes it (a
    byte-order mark dropped), the way `Campaign.sha256` is computed; or (None, why)."""
    from seacrane.io import read_input_text

    if input_sha256(path)[0] is None:
        return input_sha256(path)
    try:
        text = read_input_text(path, "campaign")
    except SeacraneInputError:
        return None, "is no longer UTF-8 text"
    return hashlib.sha256(text.encode("utf-8")).hexdigest(), ""


def trusted_campaign(store: CampaignStore) -> Campaign:
    """The stored campaign, with its user controllers (code) resolved against the campaign
    file's own list, never against the manifest alone.

    A campaign of built-in controllers is the manifest's (`CampaignStore.campaign`). One
    that names user controllers is rebuilt from the campaign file on disk: it must be the
    file the manifest records, outside the results folder, with the stored text
    (SHA-256), and every controller file it lists must be recorded in the manifest with its
    SHA-256 (`check_inputs` compares them). A manifest edited to name other code is
    refused, so a results folder never makes seacrane import code.

    Raises
    ------
    SeacraneInputError
        One line naming the file or the field.
    """
    from seacrane.control.user import is_user_spec, split_spec

    stored = store.campaign()
    users = [c for c in stored.controllers if is_user_spec(c)]
    if not users:
        return stored
    where = store.folder / MANIFEST
    inputs = _recorded_inputs(store)
    source = None if inputs is None else inputs["campaign_file"]
    refuse = (f"resume: {where} names user controllers (code); resume runs them only as the "
              f"campaign file lists them, but ")
    if source is None:
        raise SeacraneInputError(refuse + "it records no campaign file; run the campaign "
                                 "file into a new results folder")
    folder = store.folder.resolve()
    if Path(source).resolve().is_relative_to(folder):
        raise SeacraneInputError(refuse + f"its campaign file {source} lies inside the results "
                                 f"folder")
    now, why = _text_sha256(source)
    if now != store.manifest["provenance"]["campaign_sha256"]:
        raise SeacraneInputError(refuse + f"the campaign file {source} {why or 'changed'}; "
                                 f"restore it, or run it into a new results folder")
    m = store.manifest
    # parsed, not loaded: no controller file is imported before its checksum is compared
    campaign = parse_campaign(m["campaign_text"], source=Path(source).name,
                              folder=Path(source).parent, base_text=m["base_text"],
                              base_folder=m["base_folder"], scatter_text=m["scatter_text"],
                              chunk_size=stored.chunk_size)  # fmt: skip
    files = {} if inputs is None else inputs["files"]
    for spec in campaign.controllers:
        if is_user_spec(spec):
            path = split_spec(spec, "campaign.controllers")[0]
            if path.resolve().is_relative_to(folder):
                raise SeacraneInputError(refuse + f"{path} lies inside the results folder")
            if str(path) not in files:
                raise SeacraneInputError(refuse + f"it records no SHA-256 of {path}; run the "
                                         f"campaign file into a new results folder")
            now, why = input_sha256(path)
            if now != files[str(path)]:
                raise SeacraneInputError(f"resume: {path} (read as campaign.controllers) "
                                         f"{why or 'changed'} since the campaign started; "
                                         f"restore it, or start a new results folder")
    if list(campaign.controllers) != list(stored.controllers):
        raise SeacraneInputError(
            f"resume: {where}: campaign_folder does not resolve the controllers as the "
            f"campaign file {source} does ({shown(list(stored.controllers))}, the file gives "
            f"{shown(list(campaign.controllers))}); the manifest is damaged")
    return campaign


class FolderLock:
    """An exclusive lock on a results folder (``OUT/.seacrane.lock``, ``flock``).

    The kernel drops it when the holder exits or is killed, so it never goes stale; the
    file holds the holder's pid for the message a second process gets.
    """

    def __init__(self, folder: str | Path) -> None:
        self.path = Path(folder) / LOCK
        self.fd: int | None = None

    def acquire(self) -> FolderLock:
        """Take the lock or raise `SeacraneInputError` naming the holder.

        The lock file is opened without following a symbolic link (``O_NOFOLLOW``) and
        non-blocking, and must then be a regular file with one name (not a FIFO, a device,
        a folder or a hard link to another file): only such a file is truncated to hold
        the pid, so a results folder from elsewhere cannot make seacrane empty a file.
        """
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX: no lock
            return self
        self.path.parent.mkdir(parents=True, exist_ok=True)
        flags = (os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0)
                 | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        fix = (f"it must be the regular file seacrane creates; remove {self.path} if no "
               f"seacrane process uses the folder")
        try:
            fd = os.open(self.path, flags, 0o644)
        except OSError as exc:
            what = ("is a symbolic link" if os.path.islink(self.path)
                    else f"cannot be opened ({exc.strerror or exc})")
            raise SeacraneInputError(f"--out: the lock file {self.path} {what}; {fix}"
                                     ) from None  # fmt: skip
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode) or info.st_nlink != 1:
            os.close(fd)
            what = ("is not a regular file (a FIFO, socket or device)"
                    if not stat.S_ISREG(info.st_mode) else
                    f"has {info.st_nlink} names (a hard link to another file)")
            raise SeacraneInputError(f"--out: the lock file {self.path} {what}; {fix}")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            try:
                holder = os.read(fd, 64).decode("ascii", "replace").strip() or "?"
            finally:
                os.close(fd)
            raise SeacraneInputError(
                f"--out: {self.path.parent} is in use by seacrane process {holder} (a campaign "
                f"run or resume); wait for it to finish or stop it"
            ) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode("ascii"))
        self.fd = fd
        return self

    def release(self) -> None:
        """Drop the lock (the file stays)."""
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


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
    """Each metric's name, unit and definition (`seacrane.loop.metrics.METRICS`)."""
    return [{"name": name, "unit": unit, "definition": text}
            for name, (unit, text) in METRICS.items()]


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
        "texts_sha256": _campaign_texts_sha256(campaign),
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


class Progress(ProgressBar):
    """The progress bar of a campaign's runs (`seacrane.progress.ProgressBar`): on a
    terminal, a bar with the ETA measured after the first chunk (which carries the
    workers' compilation); silent when stderr is not a terminal."""

    def __init__(self, total: int, done: int = 0, label: str = "campaign",
                 stream: Any = None, enabled: bool = True) -> None:  # fmt: skip
        super().__init__(total, label, "runs", stream=stream,
                         enabled=None if enabled else False, done=done, done_items=done)


_MANIFEST_SCHEMA: dict[str, tuple[type, ...]] = {
    "campaign_text": (str,), "base_text": (str,), "campaign_folder": (str, type(None)),
    "base_folder": (str, type(None)), "scatter_text": (str, type(None)),
    "sessions": (list,), "provenance": (dict,), "layout": (dict,), "status": (str,),
}
_LAYOUT_SCHEMA = {"samples": int, "chunk_size": int, "n_chunks": int, "runs": int,
                  "controllers": list}  # fmt: skip


def _check_manifest(m: dict[str, Any], path: Path) -> None:
    """Refuse a manifest whose fields are missing or of the wrong type (one line naming the
    field), or whose layout does not follow from its own stored campaign."""
    for key, types in _MANIFEST_SCHEMA.items():
        if not isinstance(m.get(key), types):
            raise SeacraneInputError(f"campaign: {path}: {key}: missing or of the wrong type "
                                     f"({shown(m.get(key))}); the manifest is damaged")
    for key, kind in _LAYOUT_SCHEMA.items():
        value = m["layout"].get(key)
        if isinstance(value, bool) or not isinstance(value, kind):
            raise SeacraneInputError(f"campaign: {path}: layout.{key}: missing or of the wrong "
                                     f"type ({shown(value)}); the manifest is damaged")
    prov = m["provenance"]
    if not isinstance(prov.get("campaign_sha256"), str) or not isinstance(
            prov.get("campaign_file"), str):
        raise SeacraneInputError(f"campaign: {path}: provenance: campaign_sha256 and "
                                 f"campaign_file missing; the manifest is damaged")
    if hashlib.sha256(m["campaign_text"].encode("utf-8")).hexdigest() != prov["campaign_sha256"]:
        raise SeacraneInputError(f"campaign: {path}: campaign_text does not match its "
                                 f"provenance.campaign_sha256; the manifest is damaged")
    columns = m.get("columns")
    if columns is not None and not (isinstance(columns, list) and all(
            isinstance(c, dict) and isinstance(c.get("name"), str)
            and c.get("type") in _ARROW_NAMES for c in columns)):
        raise SeacraneInputError(f"campaign: {path}: columns: must be a list of {{name, type}} "
                                 f"with a type of {', '.join(_ARROW_NAMES)}, got "
                                 f"{shown(columns)}; the manifest is damaged")
    if CHUNK_DIGESTS not in m:
        return  # written before the texts and chunks were anchored (a warning on open)
    anchors = m[CHUNK_DIGESTS]
    if not isinstance(anchors, dict) or not all(
            isinstance(k, str) and k.isdigit() and len(k) < 10 and isinstance(v, str)
            and _SHA_RE.fullmatch(v) for k, v in anchors.items()):
        raise SeacraneInputError(f"campaign: {path}: {CHUNK_DIGESTS}: must be a table of "
                                 f"chunk id: SHA-256, got {shown(anchors)}; the manifest is "
                                 f"damaged")
    if columns is None:
        raise SeacraneInputError(f"campaign: {path}: columns: missing; the manifest is damaged")
    lay = m["layout"]
    scatter = m["scatter_text"]
    want = texts_sha256(m["campaign_text"], m["base_text"], scatter, m["campaign_folder"],
                        m["base_folder"], lay["chunk_size"])
    if prov.get("texts_sha256") != want:
        raise SeacraneInputError(f"campaign: {path}: the stored campaign, base scenario and "
                                 f"scatter texts do not match provenance.texts_sha256 (edited "
                                 f"by hand?); the manifest is damaged: run the campaign file "
                                 f"into a new results folder")


def chunk_file_bytes(chunk_id: int, table: Any, provenance: dict[str, Any],
                     expected_rows: int) -> tuple[bytes, str]:  # fmt: skip
    """The Parquet bytes of chunk ``chunk_id`` (the provenance, the chunk id and the
    SHA-256 of its content in its metadata) and that SHA-256 (`table_digest`)."""
    _, pq = _pyarrow()
    if table.num_rows != expected_rows:
        raise RuntimeError(f"chunk {chunk_id}: {table.num_rows} rows, expected {expected_rows}")
    digest = table_digest(table.replace_schema_metadata(None))
    meta = {"provenance": provenance, "chunk_id": chunk_id, "digest": digest}
    table = table.replace_schema_metadata({_META_KEY: json.dumps(meta).encode("utf-8")})
    buf = io.BytesIO()
    pq.write_table(table, buf, compression="zstd")
    return buf.getvalue(), digest


def write_chunk_file(path: Path, chunk_id: int, table: Any, provenance: dict[str, Any],
                     expected_rows: int) -> tuple[Path, dict[str, Any]]:  # fmt: skip
    """Write chunk ``chunk_id`` to ``path`` atomically (`chunk_file_bytes`: a Dask worker
    writing to the shared results folder itself); return the path and what the manifest
    records (rows, digest, bytes)."""
    data, digest = chunk_file_bytes(chunk_id, table, provenance, expected_rows)
    out = atomic_write_bytes(path, data)
    return out, {"chunk_id": chunk_id, "rows": int(table.num_rows), "digest": digest,
                 "bytes": len(data)}


def _check_chunk_folder(folder: Path) -> None:
    """Refuse a results folder whose ``chunks`` is a symbolic link or not a folder: chunks
    are written, and damaged ones deleted, only inside the results folder."""
    path = folder / CHUNKS
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as exc:
        raise SeacraneInputError(f"campaign: {path}: cannot be read ({exc.strerror})") from None
    if not stat.S_ISDIR(info.st_mode):
        what = "a symbolic link" if stat.S_ISLNK(info.st_mode) else "not a folder"
        raise SeacraneInputError(f"campaign: {path} is {what}; the chunks of a results folder "
                                 f"are a folder of its own (seacrane never writes or deletes "
                                 f"through a link)")


def _read_parquet(path: Path, columns: list[str] | None = None) -> Any:
    """A Parquet file of the results folder read through `seacrane.io.open_regular` (a
    FIFO or a device is never read: `NotRegularFileError`)."""
    from seacrane.io import open_regular

    _, pq = _pyarrow()
    with open_regular(path) as fh:
        return pq.read_table(fh, columns=columns)


class CampaignStore:
    """A results folder (see the module docstring).

    Use `CampaignStore.create` to start or continue a campaign and `CampaignStore.open` to
    read one.
    """

    def __init__(self, folder: str | Path, manifest: dict[str, Any]) -> None:
        self.folder = Path(folder)
        self.manifest = manifest
        self._verified: dict[int, tuple[int, int]] = {}
        self.damaged: list[tuple[int, str]] = []
        """Chunks found damaged (id, reason) and deleted by `completed_chunks`."""
        self._pending: dict[int, bytes] = {}
        self._dirty = False
        self._saved_at = -math.inf

    # -- opening ------------------------------------------------------------------------
    @classmethod
    def open(cls, folder: str | Path) -> CampaignStore:
        """Open an existing results folder."""
        from seacrane.io import read_input_text

        path = Path(folder) / MANIFEST
        if not os.path.lexists(path):
            raise SeacraneInputError(
                f"campaign: {str(folder)!r} is not a campaign results folder (no {MANIFEST})")
        # the guarded reader: a FIFO, a device (a link to /dev/zero) or a huge file is
        # refused in one line, never read
        text = read_input_text(path, "campaign")
        try:
            manifest = json.loads(text)
        except (json.JSONDecodeError, RecursionError) as exc:
            raise SeacraneInputError(f"campaign: {path}: unreadable manifest: "
                                     f"{' '.join(str(exc).split())[:120]}") from None
        if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
            got = manifest.get("format") if isinstance(manifest, dict) else manifest
            raise SeacraneInputError(f"campaign: {path}: format {shown(got)}, "
                                     f"expected {FORMAT!r}")
        _check_manifest(manifest, path)
        _check_chunk_folder(Path(folder))
        if CHUNK_DIGESTS not in manifest and str(Path(folder).resolve()) not in _WARNED:
            _WARNED.add(str(Path(folder).resolve()))
            print(f"seacrane: warning: {path} was written by an older seacrane that did not "
                  f"record the chunks' checksums in the manifest: each chunk is checked "
                  f"against its own checksum only (an edited chunk whose checksum was "
                  f"recomputed is not detected); run the campaign into a new folder to have "
                  f"them anchored", file=sys.stderr)
        return cls(folder, manifest)

    @classmethod
    def create(cls, folder: str | Path, campaign: Campaign, runner: str,
               force: bool = False) -> CampaignStore:  # fmt: skip
        """Start a results folder for ``campaign``, or continue the one already there.

        Raises
        ------
        SeacraneInputError
            The folder holds another campaign, or the same one in other chunks, or it is
            a non-empty folder that is not a campaign store (unless ``force``).
        """
        _pyarrow()
        folder = Path(folder)
        if not force and folder.is_dir() and not (folder / MANIFEST).exists():
            others = [p.name for p in folder.iterdir() if p.name != LOCK]
            if others:
                raise SeacraneInputError(
                    f"--out: {folder} is not empty and not a campaign results folder (it holds "
                    f"{others[0]!r}{' and more' if len(others) > 1 else ''}); give a new or "
                    f"empty folder, or --force to write into it (nothing there is deleted)"
                )
        if (folder / MANIFEST).exists():
            store = cls.open(folder)
            m = store.manifest
            scatter = None if campaign.operability is None else \
                campaign.operability.scatter_text
            if m["provenance"]["campaign_sha256"] != campaign.sha256 or \
                    m["base_text"] != campaign.base_text or m["scatter_text"] != scatter:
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
            "inputs": campaign_inputs(campaign),
            "sessions": [],
            CHUNK_DIGESTS: {},
        }
        store = cls(folder, manifest)
        _check_chunk_folder(folder)
        (folder / CHUNKS).mkdir(parents=True, exist_ok=True)
        store.save_manifest()
        return store

    def campaign(self) -> Campaign:
        """The stored campaign, rebuilt from the stored texts (not the files on disk); the
        manifest's layout must be the one it implies (else the manifest is damaged)."""
        m = self.manifest
        lay = m["layout"]
        if not 1 <= lay["chunk_size"] <= max(1, lay["samples"]):
            raise SeacraneInputError(f"campaign: {self.folder / MANIFEST}: layout.chunk_size "
                                     f"{lay['chunk_size']} is impossible; the manifest is "
                                     f"damaged")  # fmt: skip
        campaign = parse_campaign(
            m["campaign_text"], source=m["provenance"]["campaign_file"],
            folder=m["campaign_folder"], base_text=m["base_text"],
            base_folder=m["base_folder"], scatter_text=m["scatter_text"],
            chunk_size=lay["chunk_size"],
        )
        implied = {"samples": campaign.samples, "chunk_size": campaign.chunk_size,
                   "n_chunks": campaign.n_chunks, "runs": campaign.n_runs,
                   "controllers": list(campaign.controllers)}  # fmt: skip
        for key, value in implied.items():
            if lay.get(key) != value:
                raise SeacraneInputError(
                    f"campaign: {self.folder / MANIFEST}: layout.{key} is {shown(lay.get(key))} "
                    f"but the stored campaign gives {shown(value)}; the manifest is damaged")
        return campaign

    def save_manifest(self) -> None:
        """Write the manifest atomically, then the chunks waiting for it (`write_chunk`)."""
        atomic_write_text(self.folder / MANIFEST, json.dumps(self.manifest, indent=1) + "\n")
        self._saved_at = time.monotonic()
        self._dirty = False
        pending, self._pending = self._pending, {}
        for cid, data in sorted(pending.items()):
            self.record_chunk(cid, atomic_write_bytes(self.chunk_path(cid), data))

    def flush(self) -> None:
        """Write the manifest if chunks or checksums wait for it."""
        if self._dirty or self._pending:
            self.save_manifest()

    @property
    def anchored(self) -> bool:
        """True when the manifest records the chunks' checksums (not a folder of an older
        seacrane)."""
        return CHUNK_DIGESTS in self.manifest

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
        """Delete the half-written temporaries seacrane's own atomic writes leave after a
        kill (``.NAME.XXXX.tmp`` of the files it writes); return them. Other files stay."""
        removed = []
        for folder in (self.folder, self.chunk_folder):
            if folder.is_dir():
                for p in folder.iterdir():
                    if _OWN_TEMP_RE.match(p.name) and p.is_file():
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
        n_chunks = self.manifest["layout"]["n_chunks"]
        for p in sorted(self.chunk_folder.iterdir()):
            m = _CHUNK_RE.match(p.name)
            if not m:
                continue
            cid = int(m.group(1))
            try:
                st = p.stat()
            except OSError:
                continue
            stamp = (st.st_size, st.st_mtime_ns)
            if self._verified.get(cid) == stamp:
                done.add(cid)
                continue
            problem = "beyond the campaign's chunks" if cid >= n_chunks else self._check_chunk(
                p, cid, pq)
            if problem is None:
                self._verified[cid] = stamp
                done.add(cid)
            elif repair:
                self.damaged.append((cid, problem))
                p.unlink(missing_ok=True)
        return done

    def _check_chunk(self, path: Path, cid: int, pq: Any) -> str | None:
        """Why chunk file ``path`` is not chunk ``cid`` of this campaign, or None. Any
        failure to read or decode it (a damaged footer gives undecodable column names)
        makes it a damaged chunk, never an error."""
        try:
            return self._chunk_problem(path, cid, pq)
        except Exception as exc:  # noqa: BLE001 - any undecodable file is redone
            return f"unreadable ({type(exc).__name__})"

    def _chunk_problem(self, path: Path, cid: int, pq: Any) -> str | None:
        from seacrane.io import NotRegularFileError

        prov = self.manifest["provenance"]
        try:
            table = _read_parquet(path)
        except NotRegularFileError:
            return "not a regular file"
        meta = json.loads((table.schema.metadata or {}).get(_META_KEY, b"{}"))
        if not isinstance(meta, dict) or not isinstance(meta.get("provenance"), dict):
            return "no seacrane metadata"
        if meta["provenance"].get("campaign_sha256") != prov["campaign_sha256"] or \
                meta["provenance"].get("texts_sha256") != prov.get("texts_sha256") or \
                meta.get("chunk_id") != cid:
            return "another campaign's or chunk's file"
        columns = self.manifest.get("columns")
        if isinstance(columns, list) and [(f.name, str(f.type)) for f in table.schema] != [
                (c.get("name"), _ARROW_NAMES.get(c.get("type"), c.get("type")))
                for c in columns if isinstance(c, dict)]:
            return "columns differ from the campaign's"
        if table.num_rows != self.expected_rows(cid):
            return f"{table.num_rows} rows, expected {self.expected_rows(cid)}"
        digest = meta.get("digest")
        content = table_digest(table.replace_schema_metadata(None))
        if digest is None or content != digest:
            return "content does not match its checksum"
        if self.anchored:
            anchor = self.manifest[CHUNK_DIGESTS].get(str(cid))
            if anchor is None:
                return "its checksum is not recorded in the manifest"
            if content != anchor:
                return "content does not match the checksum the manifest records"
        return None

    def write_chunk(self, chunk_id: int, table: Any) -> Path:
        """Store one completed chunk: its checksum goes into the manifest, and the chunk
        file is written (atomically: temporary file + rename) right after the manifest
        that records it, so every chunk file on disk has its checksum anchored. Manifest
        writes are batched (at most one per `SAVE_INTERVAL_S`; `flush` writes what
        waits)."""
        data, digest = chunk_file_bytes(chunk_id, table, self.manifest["provenance"],
                                        self.expected_rows(chunk_id))
        if self.anchored:
            self.manifest[CHUNK_DIGESTS][str(chunk_id)] = digest
        self._pending[chunk_id] = data
        if time.monotonic() - self._saved_at >= SAVE_INTERVAL_S:
            self.save_manifest()
        return self.chunk_path(chunk_id)

    def record_chunk(self, chunk_id: int, path: Path, size: int | None = None,
                     digest: str | None = None) -> None:
        """Note a chunk file as verified (written by this process, or by a worker that
        reported its ``size`` and ``digest``: it must be visible here with that size; its
        checksum is anchored in the manifest at the next manifest write, and a chunk whose
        checksum did not reach the manifest before a kill is recomputed)."""
        try:
            st = path.stat()
        except OSError:
            st = None
        if st is None or (size is not None and st.st_size != size):
            raise SeacraneInputError(
                f"--worker-writes: chunk {chunk_id} was written by a worker to {path}, which "
                f"{'is not visible' if st is None else 'has another size'} here; the results "
                f"folder must be on a filesystem shared by the client and every worker")
        self._verified[chunk_id] = (st.st_size, st.st_mtime_ns)
        if digest is not None and self.anchored:
            self.manifest[CHUNK_DIGESTS][str(chunk_id)] = digest
            self._dirty = True
            if time.monotonic() - self._saved_at >= SAVE_INTERVAL_S:
                self.save_manifest()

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
            raise SeacraneInputError(
                f"campaign: {self.folder}: {len(missing)} chunks are missing (first "
                f"{missing[0]}; deleted while this session ran?); run 'seacrane campaign "
                f"resume {self.folder}'")
        target = self.folder / RESULTS
        tmp = self.folder / f".{RESULTS}.{os.getpid()}.tmp"
        writer = None
        expected = 0
        try:
            for cid in range(n_chunks):
                t = _read_parquet(self.chunk_path(cid)).replace_schema_metadata(None)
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

    def verify_results(self) -> str | None:
        """Check ``results.parquet`` against the chunks before it is summarised.

        Every chunk is checked (`completed_chunks`, checksums; nothing is deleted) and the
        table must hold exactly their rows, bit for bit (`tables_identical`). A table that
        differs or cannot be read (a flipped bit, a table copied from another campaign, a
        hand-edited value) is rebuilt from the verified chunks (`finalize`).

        Returns
        -------
        str or None
            What was done when the table was rebuilt (for a warning), else None.

        Raises
        ------
        SeacraneInputError
            The table differs and cannot be rebuilt (a chunk is missing or damaged).
        """
        pa, pq = _pyarrow()
        target = self.folder / RESULTS
        if not target.exists():
            return None  # an incomplete campaign: its verified chunks are summarised
        n_chunks = self.manifest["layout"]["n_chunks"]
        done = self.completed_chunks(repair=False)
        try:
            table = _read_parquet(target).replace_schema_metadata(None)
            why = None
        except Exception as exc:  # noqa: BLE001 - any unreadable table is rebuilt
            table, why = None, f"unreadable ({type(exc).__name__})"
        if why is None and len(done) == n_chunks:
            chunks = pa.concat_tables([_read_parquet(self.chunk_path(c)).replace_schema_metadata(
                None) for c in range(n_chunks)])
            if tables_identical(table, chunks):
                return None
            why = "its rows differ from the chunks'"
        missing = sorted(set(range(n_chunks)) - done)
        if missing:
            what = "damaged" if self.chunk_path(missing[0]).exists() else "missing"
            raise SeacraneInputError(
                f"summary: {target} cannot be checked: chunk {missing[0]} of {n_chunks} is "
                f"{what} ({len(missing)} in all); run 'seacrane campaign resume "
                f"{self.folder}' to recompute them")
        with FolderLock(self.folder):
            self.finalize()
        return f"{target} did not match its chunks ({why or 'unreadable'}); rebuilt from them"

    def read_results(self, columns: list[str] | None = None) -> Any:
        """The final table (`pyarrow.Table`), or the completed chunks if not finalised."""
        pa, pq = _pyarrow()
        from seacrane.io import NotRegularFileError

        target = self.folder / RESULTS
        if target.exists():
            try:
                return _read_parquet(target, columns=columns)
            except NotRegularFileError:
                raise SeacraneInputError(f"campaign: {target} is not a regular file; remove "
                                         f"it and run 'seacrane campaign resume "
                                         f"{self.folder}'") from None
        done = sorted(self.completed_chunks(repair=False))
        if not done:
            raise SeacraneInputError(f"campaign: {self.folder} holds no completed chunk yet")
        tables = [_read_parquet(self.chunk_path(c), columns=columns).replace_schema_metadata(None)
                  for c in done]
        return pa.concat_tables(tables)


# ---------------------------------------------------------------------------------------
# Execution


DASK_WORKER_ENV = {k: "1" for k in SINGLE_THREAD_ENV}
"""Environment of the workers of a local Dask cluster: one BLAS/OpenMP/numba thread each
(Dask gives the parallelism; numba's pool would otherwise take every core per worker)."""


HANDSHAKE_S = 10.0
"""How long a Dask scheduler may take to greet a new connection [s] (it sends its handshake
as soon as it accepts one; `probe_scheduler`)."""
_MAX_HANDSHAKE_BYTES = 65536


def _recv_exactly(sock: Any, n: int, deadline: float) -> bytes | None:
    """``n`` bytes from ``sock`` before ``deadline`` (monotonic), or None (timeout, closed)."""
    data = b""
    while len(data) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        sock.settimeout(left)
        try:
            block = sock.recv(n - len(data))
        except OSError:  # a timeout, a reset
            return None
        if not block:
            return None
        data += block
    return data


def probe_scheduler(address: str, field: str = "--scheduler",
                    timeout: float = HANDSHAKE_S) -> None:
    """Refuse, in bounded time, a TCP address whose peer is not a Dask scheduler.

    A Dask scheduler sends its handshake (a small framed message naming its Python and
    compression) as soon as it accepts a connection; distributed's own client waits for it
    without a time limit, and reads whatever comes as a frame length (an HTTP server's
    ``HTTP/1.1`` is a 3 EiB frame). Here the first bytes are read within ``timeout``
    seconds into a buffer of at most 64 KiB, and the connection is closed again. Addresses
    of other protocols (``tls://``, ``inproc://``, ``ucx://``) are not probed; one that
    cannot be connected to is left to distributed (its connect timeout).

    Raises
    ------
    SeacraneInputError
        One line naming ``field``: the peer sent nothing within ``timeout`` seconds, or
        something that is not a Dask handshake.
    """
    import socket
    import struct

    try:
        from distributed.comm.addressing import parse_address, parse_host_port

        scheme, loc = parse_address(address)
        if scheme != "tcp":
            return
        host, port = parse_host_port(loc)
    except (ValueError, TypeError, ImportError):
        return  # left to distributed's own message
    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection((host, int(port)), timeout=timeout)
    except (OSError, ValueError):
        return  # not reachable (yet): distributed retries for its connect timeout
    not_dask = f"{field}: {address} is not a Dask scheduler: "
    with sock:
        head = _recv_exactly(sock, 8, deadline)
        if head is None:
            raise SeacraneInputError(
                not_dask + f"it accepted the connection but sent no Dask handshake within "
                f"{timeout:g} s (the address of another service?); give the scheduler's "
                f"address (tcp://HOST:8786 by default)")
        size = struct.unpack("<Q", head)[0]
        body = _recv_exactly(sock, size, deadline) if 16 <= size <= _MAX_HANDSHAKE_BYTES \
            else None
        if body is None or b"python" not in body:
            shown_head = head.decode("ascii", "replace")
            shown_head = "".join(c if c.isprintable() else "?" for c in shown_head)
            raise SeacraneInputError(
                not_dask + f"it answered {shown_head!r}, not a Dask handshake (an HTTP "
                f"server or another service?); give the scheduler's address "
                f"(tcp://HOST:8786 by default)")


def _scheduler_file_address(path: str) -> str | None:
    """The ``address`` of a Dask scheduler file (read defensively), or None."""
    from seacrane.io import read_input_text

    text = read_input_text(path, "--scheduler-file")  # a readable text file
    try:
        doc = json.loads(text)
    except (ValueError, RecursionError):
        return None
    address = doc.get("address") if isinstance(doc, dict) else None
    return address if isinstance(address, str) else None


def dask_client(scheduler: str | None, workers: int, scheduler_file: str | None = None
                ) -> tuple[Any, Any]:  # fmt: skip
    """(Client, LocalCluster or None) for a scheduler address, ``"local"``, or a Dask
    scheduler file (``scheduler_file``, as written by ``dask scheduler --scheduler-file``);
    the `SeacraneWorker` plugin is registered on every worker.

    Raises
    ------
    SeacraneInputError
        dask.distributed is not installed, or the scheduler cannot be reached.
    """
    field = "--scheduler-file" if scheduler_file is not None else "--scheduler"
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise SeacraneInputError(
            f"{field}: needs dask.distributed; install it with pip install 'seacrane[dask]'"
        ) from None
    cluster = None
    try:
        if scheduler_file is not None:
            address = _scheduler_file_address(scheduler_file)
            if address is not None:
                probe_scheduler(address, field)
            client = Client(scheduler_file=str(scheduler_file), timeout="20s")
        elif scheduler == "local":
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, env=DASK_WORKER_ENV)
            client = Client(cluster)
        else:
            if isinstance(scheduler, str):
                probe_scheduler(scheduler, field)
            client = Client(scheduler, timeout="20s")
    except (OSError, TimeoutError, ValueError, KeyError) as exc:
        if cluster is not None:
            cluster.close()
        where = scheduler_file if scheduler_file is not None else scheduler
        raise SeacraneInputError(f"{field}: cannot connect to {where!r}: "
                                 f"{' '.join(str(exc).split())[:200]}") from None
    client.register_plugin(SeacraneWorker(), name="seacrane")
    return client, cluster


try:  # the plugin class exists only where distributed does
    from distributed.diagnostics.plugin import WorkerPlugin as _WorkerPlugin
except ImportError:  # pragma: no cover - without the dask extra
    _WorkerPlugin = object


class SeacraneWorker(_WorkerPlugin):  # type: ignore[misc,valid-type]
    """Dask worker plugin: warm up seacrane's kernels once per worker (compiled, or loaded
    from the worker's numba cache) so that the first chunk does not pay for it. Chunks run
    with one numba thread per Dask thread (`_dask_chunk`)."""

    name = "seacrane"

    def setup(self, worker: Any) -> None:  # noqa: D102 - the plugin hook
        from seacrane.loop.simulate import warm_up

        warm_up()


DASK_RETRIES = 2
"""Default retries of a chunk on Dask (`execute`)."""


def _dask_chunk(campaign: Campaign, chunk_id: int, runner: Any,
                client_versions: dict[str, Any] | None = None,
                write: tuple[str, dict[str, Any], int] | None = None) -> Any:  # fmt: skip
    """`run_chunk` on a Dask worker thread, with numba pinned to that one thread.

    ``client_versions``: the client's `seacrane.campaign.cluster.versions`; a worker with
    others refuses the chunk (`VersionMismatchError`). ``write``: (chunk file path,
    provenance, expected rows): the worker writes the chunk file itself
    (`write_chunk_file`) and returns only what the manifest records; else the table."""
    from seacrane.jit import set_threads

    if client_versions is not None:
        diff = differences(client_versions, versions())
        if diff:
            raise VersionMismatchError(", ".join(diff))
    set_threads(1)
    table = run_chunk(campaign, chunk_id, runner)
    if write is None:
        return table
    path, provenance, rows = write
    return write_chunk_file(Path(path), chunk_id, table, provenance, rows)[1]


def execute(
    campaign: Campaign,
    store: CampaignStore,
    *,
    workers: int | None = None,
    scheduler: str | Any | None = None,
    runner: str | Runner = "compiled",
    progress: Progress | None = None,
    on_chunk: Callable[[int], None] | None = None,
    retries: int = DASK_RETRIES,
    worker_writes: bool = False,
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
    retries : int
        Dask only: how often a chunk is tried again after its task failed or the workers
        running it died (`_execute_dask`); past that the run stops with
        `SeacraneClusterError` (the chunks on disk are kept: resume).
    worker_writes : bool
        Dask only: the workers write their chunk files into the (shared) results folder
        themselves; the client only records them.

    Returns
    -------
    int
        Runs executed.
    """
    on_disk = store.completed_chunks()
    todo = [c for c in range(campaign.n_chunks) if c not in on_disk]
    n_workers = workers or os.cpu_count() or 1
    executed = 0

    def count(cid: int, rows: int) -> None:
        nonlocal executed
        executed += rows
        if progress is not None:
            progress.advance(rows)
        if on_chunk is not None:
            on_chunk(cid)

    def done(cid: int, table: Any) -> None:
        if isinstance(table, dict):  # written by a worker: record it
            store.record_chunk(cid, store.chunk_path(cid), table["bytes"], table["digest"])
            count(cid, table["rows"])
            return
        store.write_chunk(cid, table)
        count(cid, table.num_rows)

    if not todo:
        return 0
    if scheduler is not None:
        _execute_dask(campaign, store, todo, scheduler, n_workers, runner, done,
                      retries=retries, worker_writes=worker_writes)
    elif n_workers == 1:
        for cid in todo:
            done(cid, run_chunk(campaign, cid, runner))
    else:
        _execute_pool(campaign, todo, n_workers, runner, done)
    return executed


def _execute_pool(campaign: Campaign, todo: list[int], n_workers: int, runner: Any,
                  done: Callable[[int, Any], None]) -> None:
    from concurrent.futures import FIRST_COMPLETED, wait

    pending: dict[Any, int] = {}
    queue = iter(todo)
    # spawned workers that die with this process, one BLAS/OpenMP/numba thread each
    with process_pool(min(n_workers, len(todo))) as pool:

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


def _execute_dask(campaign: Campaign, store: CampaignStore, todo: list[int], scheduler: Any,
                  n_workers: int, runner: Any, done: Callable[[int, Any], None], *,
                  retries: int = DASK_RETRIES, worker_writes: bool = False) -> None:
    """Chunks on Dask: the workers' versions checked first
    (`seacrane.campaign.cluster.check_worker_versions`), at most 2 × threads in flight.

    Failures: a task that raises is retried by the scheduler (``submit(retries=...)``); a
    task whose workers died (Dask gives up after ``distributed.scheduler.allowed-failures``
    worker deaths with `distributed.KilledWorker`) is resubmitted by this client, up to
    ``retries`` times. A chunk that still fails stops the run with `SeacraneClusterError`
    naming it; the chunks written so far stay (``resume`` finishes the campaign)."""
    if isinstance(scheduler, str):
        client, cluster = dask_client(scheduler, n_workers)
        own = True
    else:
        client, cluster, own = scheduler, None, False
    from seacrane.errors import SeacraneClusterError

    pending: list[Any] = []
    try:
        from distributed import as_completed

        mine = check_worker_versions(client)
        n_threads = sum(client.nthreads().values()) or n_workers
        remote = client.scatter(campaign, broadcast=True, hash=False)
        prefix = f"seacrane-chunk-{campaign.sha256[:12]}-{time.time_ns()}"
        queue = iter(todo)
        keys: dict[str, int] = {}
        attempts: dict[int, int] = {}
        provenance = store.manifest["provenance"]

        def submit(cid: int | None = None) -> Any:
            cid = next(queue, None) if cid is None else cid
            if cid is None:
                return None
            attempts[cid] = attempts.get(cid, 0) + 1
            key = f"{prefix}-{cid}-{attempts[cid]}"
            keys[key] = cid
            write = (str(store.chunk_path(cid)), provenance, store.expected_rows(cid)) \
                if worker_writes else None
            fut = client.submit(_dask_chunk, remote, cid, runner, mine, write, key=key,
                                pure=False, retries=retries)
            pending.append(fut)
            return fut

        first = [f for f in (submit() for _ in range(2 * n_threads)) if f is not None]
        ac = as_completed(first)
        for fut in ac:
            cid = keys.pop(fut.key)
            pending.remove(fut)
            try:
                table = fut.result()
            except VersionMismatchError as exc:
                raise SeacraneInputError(
                    f"--scheduler: a worker runs {exc}; every worker must run the client's "
                    f"seacrane, numba, numpy, pyarrow and Python") from None
            except Exception as exc:  # noqa: BLE001 - any cluster-side failure of a chunk
                if attempts[cid] <= retries and (_is_lost_worker(exc) or _is_lost_data(exc)):
                    if _is_lost_data(exc) and remote.status != "finished":
                        # the campaign's scattered copy died with its last worker (it was
                        # scattered while the cluster had one): scatter it again
                        remote = client.scatter(campaign, broadcast=True, hash=False)
                    print(f"seacrane: warning: chunk {cid}: {type(exc).__name__} (its workers "
                          f"died); resubmitted (attempt {attempts[cid] + 1} of "
                          f"{retries + 1})", file=sys.stderr)
                    ac.add(submit(cid))
                    continue
                text = " ".join(str(exc).split())[:200]
                raise SeacraneClusterError(
                    f"chunk {cid} failed on the cluster after {retries} retries "
                    f"({type(exc).__name__}: {text}); the {len(store.completed_chunks())} "
                    f"chunks on disk are kept: resume with 'seacrane campaign resume "
                    f"{store.folder}' (more attempts: --retries)") from None
            fut.release()
            done(cid, table)
            nxt = submit()
            if nxt is not None:
                ac.add(nxt)
    finally:
        for fut in pending:
            fut.cancel()
        if own:
            client.close()
            if cluster is not None:
                cluster.close()


def _is_lost_data(exc: BaseException) -> bool:
    """A task cancelled because the data it needs died with a worker ("lost dependencies":
    the scattered campaign held by a worker that was killed)."""
    try:
        from distributed.client import FutureCancelledError
    except ImportError:  # pragma: no cover - only reached with distributed
        return False
    return isinstance(exc, FutureCancelledError) and "lost dependencies" in str(exc)


def _is_lost_worker(exc: BaseException) -> bool:
    """A failure of the cluster rather than of the task (its workers died)."""
    try:
        from distributed import KilledWorker
    except ImportError:  # pragma: no cover - only reached with distributed
        return False
    return isinstance(exc, KilledWorker | OSError | TimeoutError)


# ---------------------------------------------------------------------------------------
# Versions of the workers


def versions() -> dict[str, str | None]:
    """What must match between the client and every worker: seacrane (and its git commit
    when known), numba, numpy, pyarrow and Python versions."""
    import numba

    import seacrane

    try:
        import pyarrow

        pa_version: str | None = pyarrow.__version__
    except ImportError:  # pragma: no cover - a campaign needs pyarrow
        pa_version = None
    return {"seacrane": seacrane.__version__, "git_commit": _cached_commit(git_commit),
            "numba": numba.__version__, "numpy": np.__version__, "pyarrow": pa_version,
            "python": platform.python_version()}


_COMMIT: list[str | None] = []


def _cached_commit(fn: Any) -> str | None:
    if not _COMMIT:
        _COMMIT.append(fn())
    return _COMMIT[0]


class VersionMismatchError(RuntimeError):
    """A chunk task ran on a worker whose versions differ from the client's."""


def differences(mine: dict[str, Any], theirs: dict[str, Any]) -> list[str]:
    """``name theirs (client mine)`` for every version that differs (the git commit only
    when both sides know it: an installed wheel has none)."""
    return [f"{k} {theirs.get(k)} (client {mine.get(k)})" for k in mine
            if theirs.get(k) != mine.get(k)
            and not (k == "git_commit" and None in (theirs.get(k), mine.get(k)))]


def check_worker_versions(client: Any, field: str = "--scheduler") -> dict[str, Any]:
    """Refuse (one line naming the first mismatching worker) when a worker runs another
    seacrane, numba, numpy, pyarrow or Python version than this client; return the
    client's versions (each task checks them again)."""
    mine = versions()
    deadline = time.monotonic() + 5.0
    while True:
        try:
            theirs = client.run(versions)
            break
        except OSError:  # a worker went away while asked: ask the others again
            if time.monotonic() > deadline:
                raise
        except Exception as exc:  # noqa: BLE001 - e.g. an old seacrane without `versions`
            raise SeacraneInputError(
                f"{field}: a worker could not report its versions ({type(exc).__name__}: "
                f"{' '.join(str(exc).split())[:120]}); it probably runs another seacrane: "
                f"every worker must run the client's environment") from None
    for address, v in sorted(theirs.items()):
        diff = differences(mine, v)
        if diff:
            raise SeacraneInputError(
                f"{field}: worker {address} runs {', '.join(diff)}; every worker must run the "
                f"client's seacrane, numba, numpy, pyarrow and Python (install the same "
                f"environment on the cluster)")
    return mine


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
             on_chunk: Callable[[int], None] | None, retries: int = DASK_RETRIES,
             worker_writes: bool = False) -> CampaignRun:
    runner_name = runner if isinstance(runner, str) else getattr(runner, "__name__", "custom")
    stale = store.clean_temporaries()
    done_before = store.completed_chunks()
    for cid, why in store.damaged:
        print(f"seacrane: warning: chunk {cid} of {store.folder} is damaged ({why}); it is "
              f"deleted and recomputed", file=sys.stderr)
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
    if scheduler is not None:
        session.update({"retries": retries, "worker_writes": worker_writes})
    store.manifest["sessions"].append(session)
    store.save_manifest()
    prog = Progress(campaign.n_runs, store.completed_runs(done_before), label=campaign.id,
                    enabled=progress)
    t0 = time.perf_counter()
    try:
        executed = execute(campaign, store, workers=workers, scheduler=scheduler,
                           runner=runner, progress=prog, on_chunk=on_chunk, retries=retries,
                           worker_writes=worker_writes)
    finally:
        prog.close()
        store.flush()  # the chunks completed (also when interrupted) with their checksums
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
    force: bool = False,
    retries: int = DASK_RETRIES,
    worker_writes: bool = False,
) -> CampaignRun:
    """Run ``campaign`` into the folder ``out`` (continuing it if it is already there).

    See `execute` for the arguments (``retries`` and ``worker_writes`` apply to Dask);
    ``force`` writes into a non-empty folder that is not a
    campaign store (nothing there is deleted). Returns when ``results.parquet`` is written.
    """
    from seacrane.campaign.spec import resolve_runner

    resolve_runner(runner)  # an unknown name fails before anything is written
    with FolderLock(out):
        store = CampaignStore.create(out, campaign,
                                     runner if isinstance(runner, str) else "custom",
                                     force=force)  # fmt: skip
        if store.manifest["sessions"]:
            check_inputs(store)
        return _session(store, campaign, workers=workers, scheduler=scheduler, runner=runner,
                        progress=progress, kind="run", on_chunk=on_chunk, retries=retries,
                        worker_writes=worker_writes)


def resume_campaign(
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | Any | None = None,
    progress: bool = True,
    runner: str | Runner | None = None,
    retries: int = DASK_RETRIES,
    worker_writes: bool = False,
) -> CampaignRun:
    """Finish the campaign stored in ``out``: run only the chunks not on disk.

    The campaign, base scenario and scatter texts come from the manifest, and the runner of
    the first session is used unless ``runner`` is given.
    """
    from seacrane.campaign.spec import RUNNERS

    store = CampaignStore.open(out)
    _pyarrow()
    if runner is None:
        runner = store.manifest["provenance"].get("runner", "compiled")
        if not isinstance(runner, str) or runner not in RUNNERS:
            raise SeacraneInputError(
                f"resume: {store.folder / MANIFEST} names the runner {shown(runner)}; only "
                f"{', '.join(RUNNERS)} are run from a results folder (pass a custom runner "
                f"to resume_campaign from Python)"
            )
    with FolderLock(out):
        check_inputs(store)
        campaign = trusted_campaign(store)
        return _session(store, campaign, workers=workers, scheduler=scheduler, runner=runner,
                        progress=progress, kind="resume", on_chunk=None, retries=retries,
                        worker_writes=worker_writes)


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

