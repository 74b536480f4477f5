"""Atomic file writes (a result file is either the old one or the complete new one) and
the output-folder check every command makes before it starts work."""

from __future__ import annotations

import contextlib
import hashlib
import os
import re
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO

__all__ = [
    "MAX_INPUT_BYTES",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_output_folder",
    "file_sha256",
    "NotRegularFileError",
    "open_regular",
    "read_input_bytes",
    "read_input_text",
    "recorded_inputs",
    "SEACRANE_TOML_MARK",
    "SEACRANE_JSON_FORMATS",
    "toml_text",
]

MAX_INPUT_BYTES = 64 * 2**20
"""The largest input file seacrane reads (scenario, campaign, roll record, RAO and scatter
tables) [bytes]: 64 MiB, far above any real one (a 10 Hz roll record of a day is ~20 MiB)."""

SEACRANE_TOML_MARK = "# Written by seacrane"
"""First line of every TOML file seacrane writes (`written_by_seacrane` knows it by it)."""
SEACRANE_JSON_FORMATS = ("seacrane-tune-checkpoint", "seacrane-tune",
                         "seacrane-campaign-summary", "seacrane-operability")
"""``format`` values of the JSON documents seacrane writes with the format named first."""

_RECORDERS: list[dict[str, str]] = []


class NotRegularFileError(OSError):
    """`open_regular` was given a FIFO, a socket, a device or a folder."""


def open_regular(path: str | Path) -> BinaryIO:
    """Open a file for reading only if it is a regular file (symbolic links followed).

    The file is opened non-blocking and checked with ``fstat`` on the open descriptor, so
    a FIFO (whose ``open`` would wait for a writer), a socket, a device such as
    ``/dev/zero`` (endless) or a folder is never read, even when swapped in after a
    check. Raises `NotRegularFileError` for those, `OSError` when it cannot be opened.
    """
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise NotRegularFileError(f"{os.fspath(path)!r} is not a regular file")
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_input_bytes(path: str | Path, field: str, limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of an input file, read defensively: only a regular file (not a folder,
    FIFO, socket or device such as ``/dev/zero``) of at most ``limit`` bytes. Raises
    `SeacraneInputError` naming ``field`` otherwise."""
    from seacrane.errors import SeacraneInputError

    p = Path(path)
    try:
        info = os.stat(p)
    except OSError as exc:
        raise SeacraneInputError(f"{field}: cannot read {str(p)!r}: "
                                 f"{exc.strerror or exc}") from None  # fmt: skip
    if not stat.S_ISREG(info.st_mode):
        what = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
        raise SeacraneInputError(f"{field}: {str(p)!r} is {what}; give a file")
    if info.st_size > limit:
        raise SeacraneInputError(f"{field}: {str(p)!r} has {info.st_size} bytes, more than "
                                 f"the {limit} allowed")  # fmt: skip
    try:
        with open_regular(p) as fh:
            data = fh.read(limit + 1)
    except NotRegularFileError:  # replaced by a FIFO or a device since the stat
        raise SeacraneInputError(f"{field}: {str(p)!r} is not a regular file; give a file"
                                 ) from None  # fmt: skip
    except OSError as exc:
        raise SeacraneInputError(f"{field}: cannot read {str(p)!r}: "
                                 f"{exc.strerror or exc}") from None  # fmt: skip
    if len(data) > limit:
        raise SeacraneInputError(f"{field}: {str(p)!r} is longer than the {limit} bytes allowed")
    return data


_MAGIC = ((b"MATLAB 7.3 MAT-file", "a MATLAB v7.3 MAT-file"), (b"MATLAB 5.0", "a MAT-file"),
          (b"\x89HDF\r\n\x1a\n", "an HDF5 / NetCDF4 file"), (b"CDF\x01", "a NetCDF file"),
          (b"CDF\x02", "a NetCDF file"), (b"\x1f\x8b", "a gzip file"),
          (b"PK\x03\x04", "a zip file (a spreadsheet?)"), (b"%PDF", "a PDF"),
          (b"\x93NUMPY", "a NumPy .npy file"))  # fmt: skip


def binary_kind(data: bytes) -> str | None:
    """What a binary file looks like from its first bytes ("a MAT-file", "a gzip file",
    …), None when its signature is not one of the few known here."""
    for magic, kind in _MAGIC:
        if data.startswith(magic):
            return kind
    return None


def read_input_text(path: str | Path, field: str, limit: int = MAX_INPUT_BYTES) -> str:
    """The text of an input file, read defensively.

    Only a regular file is read (not a folder, FIFO, socket or device such as
    ``/dev/zero``), of at most ``limit`` bytes (`read_input_bytes`); it must be UTF-8 text
    (a byte-order mark is dropped) without NUL bytes. Every file read while
    `recorded_inputs` is active is recorded with its SHA-256. Raises `SeacraneInputError`
    naming ``field`` otherwise.
    """
    from seacrane.errors import SeacraneInputError

    p = Path(path)
    data = read_input_bytes(p, field, limit)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        kind = binary_kind(data)
        if kind is not None:
            raise SeacraneInputError(f"{field}: {str(p)!r} is not text: it looks like {kind}"
                                     ) from None  # fmt: skip
        raise SeacraneInputError(f"{field}: {str(p)!r} is not UTF-8 text (byte {exc.start})"
                                 ) from None  # fmt: skip
    if "\x00" in text:
        kind = binary_kind(data)
        raise SeacraneInputError(f"{field}: {str(p)!r} is binary (a NUL byte), not text"
                                 + (f": it looks like {kind}" if kind else ""))  # fmt: skip
    for recorder in _RECORDERS:
        recorder[str(p.resolve())] = hashlib.sha256(data).hexdigest()
    return text


@contextlib.contextmanager
def recorded_inputs() -> Iterator[dict[str, str]]:
    """Record every file `read_input_text` reads inside the block: {absolute path: SHA-256}
    (a campaign snapshots the files behind its base scenario with it)."""
    reads: dict[str, str] = {}
    _RECORDERS.append(reads)
    try:
        yield reads
    finally:
        _RECORDERS.remove(reads)


def file_sha256(path: str | Path) -> str | None:
    """SHA-256 of a file's bytes, None when it cannot be read."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def _file_mode() -> int:
    mask = os.umask(0o022)  # read the process umask (and put it back)
    os.umask(mask)
    return 0o666 & ~mask


_FILE_MODE = _file_mode()
"""The mode of a new output file: 0o666 less the umask (as ``open`` gives), read once at
import."""


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder and
    ``os.replace`` (atomic on POSIX and Windows). Parent folders are created."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _FILE_MODE)  # mkstemp makes 0600: give what open() would
        os.replace(tmp, target)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise OSError(exc.errno, exc.strerror, str(target)) from None  # name the file
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def atomic_write_text(path: str | Path, text: str) -> Path:
    """`atomic_write_bytes` for UTF-8 text."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def check_output_folder(path: str | Path, field: str = "--out") -> Path:
    """Make sure ``path`` can take seacrane's output files, before any long work.

    The folder is created when missing (with its parents). Raises `SeacraneInputError`
    naming ``field`` when ``path`` is a file or a device, cannot be created, or is not
    writable (probed with a temporary file of seacrane's own, removed again).
    """
    from seacrane.errors import SeacraneInputError

    target = Path(path)
    try:
        exists, is_dir = target.exists(), target.is_dir()
    except OSError as exc:  # e.g. a name longer than the file system allows
        raise SeacraneInputError(f"{field}: cannot use {str(target)[:80]!r}: "
                                 f"{exc.strerror or exc}") from None  # fmt: skip
    if exists and not is_dir:
        raise SeacraneInputError(f"{field}: {str(target)!r} is not a folder (a file or a "
                                 f"device); give a folder (it is created if missing)")
    try:
        target.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".seacrane-probe.", suffix=".tmp", dir=target)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise SeacraneInputError(f"{field}: cannot write into {str(target)!r} "
                                 f"({exc.strerror or exc}); give a writable folder") from None
    return target


def written_by_seacrane(path: str | Path) -> bool:
    """True when the existing file ``path`` looks like one seacrane writes under its name:
    a run or compare CSV (``# scenario:`` / ``| controller`` first line, or a CSV whose
    header starts with ``controller``), an NPZ with seacrane's ``__header__``, a MATLAB
    file with an ``info`` variable, a PNG drawn by matplotlib, a Markdown table or a
    metrics JSON object of numbers (and its ``verdict`` object). Only the file's first
    64 KiB are read (none of a FIFO, a device or a folder: those are never seacrane's)."""
    import json
    import stat
    import zipfile

    p = Path(path)
    try:
        st = p.lstat()
    except OSError:
        return False
    if not stat.S_ISREG(st.st_mode):
        return False
    try:
        with open(p, "rb") as fh:
            head = fh.read(65536)
    except OSError:
        return False
    suffix = p.suffix.lower()
    if suffix == ".csv":
        first = head.split(b"\n", 1)[0]
        return first.startswith((b"# scenario:", b"controller"))
    if suffix == ".md":
        return head.startswith(b"# ")
    if suffix == ".toml":
        return head.startswith(SEACRANE_TOML_MARK.encode())
    if suffix == ".html":
        return b'<meta name="generator" content="seacrane' in head[:2048]
    if suffix == ".png":
        return head.startswith(b"\x89PNG\r\n\x1a\n") and b"Software\x00Matplotlib" in head
    if suffix == ".npz":
        try:
            with zipfile.ZipFile(p) as z:
                return "__header__.npy" in z.namelist()
        except (zipfile.BadZipFile, OSError):
            return False
    if suffix == ".mat":
        if not head.startswith(b"MATLAB 5.0 MAT-file"):
            return False
        try:
            from scipy.io import whosmat

            return any(name == "info" for name, _, _ in whosmat(str(p)))
        except Exception:  # noqa: BLE001 - any unreadable .mat is not ours
            return False
    if suffix == ".json":
        first = re.match(rb'\{\s*"format":\s*"([a-z-]+)"', head)
        if first is not None and first.group(1).decode() in SEACRANE_JSON_FORMATS:
            return True  # a document of seacrane's own format (it names it first)
        if st.st_size > 65536:
            return False
        try:
            data = json.loads(head.decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            return False
        return isinstance(data, dict) and all(
            v is None or isinstance(v, int | float) or (k == "verdict" and isinstance(v, dict))
            for k, v in data.items())  # fmt: skip
    return False


def check_own_outputs(folder: Path, names: list[str], field: str = "--out",
                      also_ours: Callable[[Path], bool] | None = None) -> None:
    """Refuse (`SeacraneInputError` naming ``field``) to write ``names`` into ``folder``
    when one of them exists and is not a file seacrane wrote (`written_by_seacrane`, or
    ``also_ours``: a caller's own test, e.g. a campaign's JSON reports written before they
    named their format): seacrane never replaces a user's file."""
    from seacrane.errors import SeacraneInputError

    for name in names:
        target = Path(folder) / name
        if (target.exists() or target.is_symlink()) and not written_by_seacrane(target) \
                and not (also_ours is not None and also_ours(target)):
            raise SeacraneInputError(
                f"{field}: {str(target)!r} exists and seacrane did not write it; move it "
                "or choose another --out folder (seacrane never replaces a file of yours)")


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.fullmatch(key) else _toml_string(key)


def _toml_string(text: str) -> str:
    """A TOML basic string: JSON's escapes are TOML's (quote, backslash, control
    characters as \\uXXXX), and DEL, which TOML also wants escaped."""
    import json

    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def _toml_value(value: object, where: str) -> str:
    import math

    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)  # the shortest text that reads back as the same float
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v, where) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(str(k))} = {_toml_value(v, where)}"
                               for k, v in value.items()) + "}"
    raise TypeError(f"toml_text: {where}: cannot write a {type(value).__name__}")


def toml_text(document: dict, header: str = "") -> str:
    """A TOML document (as `tomllib` reads it: tables, strings, numbers, booleans, lists)
    as text; ``tomllib.loads(toml_text(d)) == d`` (tested). Tables become ``[a.b]``
    sections (their plain values first), tables inside lists inline tables; comments
    of a file it was read from are not kept. ``header``: comment lines put first (each
    gets ``# ``)."""
    out = [f"# {line}".rstrip() for line in header.splitlines()]

    def section(table: dict, path: list[str]) -> None:
        plain = [(k, v) for k, v in table.items() if not isinstance(v, dict)]
        tables = [(k, v) for k, v in table.items() if isinstance(v, dict)]
        if path and (plain or not tables):
            out.append("")
            out.append("[" + ".".join(_toml_key(p) for p in path) + "]")
        for key, value in plain:
            where = ".".join([*path, str(key)])
            out.append(f"{_toml_key(str(key))} = {_toml_value(value, where)}")
        for key, value in tables:
            section(value, [*path, str(key)])

    section(document, [])
    return "\n".join(out).lstrip("\n") + "\n"
