"""Atomic file writes (a result file is either the old one or the complete new one) and
the output-folder check every command makes before it starts work."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write_bytes", "atomic_write_text", "check_output_folder"]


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
        os.replace(tmp, target)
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
    if target.exists() and not target.is_dir():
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
