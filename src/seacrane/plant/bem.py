"""Readers of the hydrodynamic data engineers have: WAMIT ``.4``, MSS vessel ``.mat`` and
Capytaine NetCDF motion RAOs, converted to seacrane's conventions.

Each reader returns an `RaoData` (frequencies, headings and complex RAOs of the six rigid-body
motions in seacrane's axes and units); `seacrane.plant.vessel.RaoTable.from_file` is the one
entry point users call. The conventions of each source and what the conversion does to them
(``docs/sea.md``, "RAO files"):

============  ==============================  ===============================  ===================
source        axes                            heading β                        phase
============  ==============================  ===============================  ===================
seacrane      x_s forward, y_s to port,       direction the waves travel,      lead over the crest
              z_s up (right-handed)           from +x_s toward +y_s [deg];     at the origin:
                                              180° head seas                   x = Re{H a e^{iωt}}
WAMIT ``.4``  the same (WAMIT's global axes)  the same [deg]                   the same (e^{iωt})
MSS ``.mat``  x forward, y to starboard,      from +x toward +y (starboard)    the same (e^{iωt})
              z down                          [rad]: β_s = 2π − β
Capytaine     x, y, z up, as the mesh         from +x toward +y [rad]          e^{−iωt}: the
                                                                               complex conjugate
============  ==============================  ===============================  ===================

Units after conversion: surge, sway, heave [m/m]; roll, pitch, yaw [rad/m]. WAMIT writes
its motion RAOs non-dimensionally: translations ξ/A, rotations ξ·ULEN/A (ULEN the length
scale of its run, printed in the ``.out`` as "Length scale"), so rotations are divided by
ULEN. MSS stores rad/m (it already multiplied WAMIT's rotations by ULEN). The reference
point is each file's own origin (WAMIT's and Capytaine's body origin or rotation centre,
MSS's CO); seacrane puts the RAO reference point at the MH origin.

`check_plausible` compares a table's long-wave end with the quasi-static limits (heave → 1,
rotations → the wave slope k = ω²/g) and names the likely mistake (deg/m read as rad/m, a
non-dimensional file without ULEN) when a table is off by such a factor.
"""

from __future__ import annotations

import io
import math
import re
import struct
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.io import read_input_bytes, read_input_text

__all__ = ["RAO_DOFS", "RAO_FORMATS", "RaoData", "format_from_path", "read_rao_file",
           "read_wamit4", "read_mss_mat", "read_capytaine_nc", "check_plausible"]  # fmt: skip

RAO_DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""The six rigid-body motions in the order of WAMIT's and MSS's mode index 1–6: surge,
sway, heave [m/m]; roll, pitch, yaw [rad/m]."""

RAO_FORMATS = ("csv", "wamit", "mss", "capytaine")
"""The formats `read_rao_file` reads (``csv``: seacrane's own long format)."""

_EXTENSIONS = {".csv": "csv", ".4": "wamit", ".mat": "mss", ".nc": "capytaine"}

MAX_DECOMPRESSED_BYTES = 512 * 2**20
"""Largest decompressed content of a ``.mat`` file read [bytes] (a zlib bomb is refused
before it is inflated)."""

_MSS_SIGNS = (1.0, -1.0, -1.0, 1.0, -1.0, -1.0)
"""MSS (x forward, y starboard, z down) → seacrane (x forward, y port, z up): a half turn
about x, which reverses sway, heave, pitch and yaw."""

_CAPYTAINE_DOFS = {"surge": "surge", "sway": "sway", "heave": "heave", "roll": "roll",
                   "pitch": "pitch", "yaw": "yaw"}  # fmt: skip


@dataclass(frozen=True, eq=False)
class RaoData:
    """Motion RAOs read from a file, in seacrane's conventions.

    Parameters
    ----------
    omega : ndarray
        Wave frequencies [rad/s], increasing.
    heading : ndarray
        Headings [deg] in [0, 360), increasing.
    values : dict
        ``{dof: complex array (len(omega), len(heading))}`` for dofs of `RAO_DOFS`;
        translations [m/m], rotations [rad/m].
    speed : float or None
        Forward speed of the data [m/s] (None: unknown).
    source : str
        What was read (format and file), for messages.
    """

    omega: np.ndarray
    heading: np.ndarray
    values: dict[str, np.ndarray]
    speed: float | None
    source: str


def format_from_path(path: str | Path, format: str | None = None,  # noqa: A002
                     field: str = "rao.file") -> str:  # fmt: skip
    """The reader for ``path``: ``format`` when given, else from the extension
    (``.csv``, ``.4``, ``.mat``, ``.nc``); ``field`` is the schema path messages name."""
    if format is not None:
        if format not in RAO_FORMATS:
            raise SeacraneInputError(f"rao.format: must be one of {', '.join(RAO_FORMATS)}, "
                                     f"got {format!r}")  # fmt: skip
        return format
    ext = Path(path).suffix.lower()
    if ext not in _EXTENSIONS:
        raise SeacraneInputError(
            f"{field}: cannot tell the format of {str(path)!r} from its extension "
            f"{ext or '(none)'!r}; known: .csv (seacrane), .4 (WAMIT), .mat (MSS vessel), "
            f".nc (Capytaine); or give the format")
    return _EXTENSIONS[ext]


def read_rao_file(path: str | Path, format: str, field: str = "rao.file",  # noqa: A002
                  **options: Any) -> RaoData:  # fmt: skip
    """Read a WAMIT, MSS or Capytaine file (``format`` of `RAO_FORMATS` but ``csv``);
    ``field`` is the schema path its messages name (a scenario's ``ship.rao_file``)."""
    readers = {"wamit": read_wamit4, "mss": read_mss_mat, "capytaine": read_capytaine_nc}
    allowed = {"wamit": {"ulen", "period_kind"}, "mss": {"speed"}, "capytaine": set()}
    for key in options:
        if key not in allowed[format]:
            raise SeacraneInputError(
                f"rao.{key}: not an option of the {format} reader (allowed: "
                f"{', '.join(sorted(allowed[format])) or 'none'})")
    return readers[format](path, field=field, **options)


# --------------------------------------------------------------------------- WAMIT


def _wamit_out_header(path: Path, field: str) -> tuple[float | None, str | None]:
    """ULEN and the period kind ("period" or "omega") printed in a WAMIT ``.out`` file."""
    text = read_input_text(path, field)
    match = re.search(r"Length scale:[ \t]*(\S*)", text)
    ulen = None
    if match:
        cell = match.group(1)
        try:
            ulen = float(cell.replace("D", "E").replace("d", "e"))
        except ValueError:
            ulen = math.nan
        if not (math.isfinite(ulen) and ulen > 0.0):
            raise SeacraneInputError(
                f"{field}: {str(path)!r} (the .out beside the .4) gives 'Length scale: "
                f"{cell[:40]}', not a length > 0 [m]; fix it, or give ULEN yourself")
    kind = None
    if re.search(r"Wave period \(sec\)", text):
        kind = "period"
    elif re.search(r"Wave frequency \(rad/s\)", text):
        kind = "omega"
    return ulen, kind


def read_wamit4(path: str | Path, *, ulen: float | None = None,
                period_kind: str | None = None, field: str = "rao.file") -> RaoData:  # fmt: skip
    """Read WAMIT motion RAOs (``.4``: PER, BETA, I, |ξ|, phase [deg], Re, Im per line).

    Parameters
    ----------
    path : str or Path
        The ``.4`` file.
    ulen : float, optional
        WAMIT's length scale ULEN [m]; default: read from the ``.out`` of the same name
        beside the file. Rotations are divided by it. Without either the file is refused
        (its rotations are non-dimensional).
    period_kind : {"period", "omega"}, optional
        What the first column holds: wave period [s] (WAMIT's default) or wave frequency
        [rad/s]; default: as the ``.out`` says, else period.

    Notes
    -----
    Lines with PER <= 0 (WAMIT's zero- and infinite-period limits) and modes above 6
    (other bodies, generalised modes) are skipped; headings are reduced to [0°, 360°).
    """
    p = Path(path)
    text = read_input_text(p, field)
    out = p.with_suffix(".out")
    out_ulen, out_kind = _wamit_out_header(out, field) if out.is_file() else (None, None)
    if ulen is None:
        ulen = out_ulen
    if ulen is None:
        raise SeacraneInputError(
            f"rao.ulen: {str(p)!r} is WAMIT output, whose rotations are non-dimensional "
            f"(ξ·ULEN/A): put its .out beside it ({out.name}) or give ulen [m] (WAMIT's "
            f"length scale)")
    if not (isinstance(ulen, int | float) and math.isfinite(ulen) and ulen > 0.0):
        raise SeacraneInputError(f"rao.ulen: must be a length > 0 [m], got {ulen!r}")
    kind = period_kind or out_kind or "period"
    if kind not in ("period", "omega"):
        raise SeacraneInputError(f"rao.period_kind: must be period or omega, got {kind!r}")
    rows: dict[tuple[float, float, int], complex] = {}
    for lineno, line in enumerate(text.splitlines(), start=1):
        cells = line.split()
        if not cells:
            continue
        where = f"{field}: line {lineno} of {str(p)!r}"
        if len(cells) != 7:
            raise SeacraneInputError(
                f"{where}: has {len(cells)} columns, a WAMIT .4 line has 7 (PER BETA I MOD "
                f"PHA RE IM)")
        try:
            per, beta = float(cells[0].replace("D", "E")), float(cells[1].replace("D", "E"))
            mode = int(cells[2])
            re_, im_ = (float(c.replace("D", "E")) for c in cells[5:7])
        except ValueError:
            raise SeacraneInputError(f"{where}: not a WAMIT .4 line: {line.strip()[:80]!r}"
                                     ) from None  # fmt: skip
        if not all(math.isfinite(v) for v in (per, beta, re_, im_)):
            raise SeacraneInputError(f"{where}: must be finite numbers, got "
                                     f"{line.strip()[:80]!r}")  # fmt: skip
        if per <= 0.0 or not 1 <= mode <= 6:
            continue
        omega = 2.0 * math.pi / per if kind == "period" else per
        heading = beta % 360.0
        key = (omega, heading, mode)
        if key in rows:
            raise SeacraneInputError(
                f"{where}: a second line for mode {mode} at PER={per:g}, BETA={beta:g}")
        scale = 1.0 if mode <= 3 else 1.0 / ulen
        rows[key] = complex(re_, im_) * scale
    if not rows:
        raise SeacraneInputError(f"{field}: {str(p)!r} holds no motion RAO line")
    return _grid(rows, f"WAMIT file {str(p)!r}", speed=0.0, field=field)


def _grid(rows: dict[tuple[float, float, int], complex], source: str,
          speed: float | None, field: str) -> RaoData:  # fmt: skip
    """Arrange (ω, β, mode) → value on a full grid; refuse gaps."""
    omegas = np.array(sorted({k[0] for k in rows}))
    headings = np.array(sorted({k[1] for k in rows}))
    modes = sorted({k[2] for k in rows})
    iw = {w: i for i, w in enumerate(omegas)}
    ih = {h: j for j, h in enumerate(headings)}
    values: dict[str, np.ndarray] = {}
    for mode in modes:
        arr = np.full((omegas.size, headings.size), np.nan, dtype=complex)
        for (w, h, m), v in rows.items():
            if m == mode:
                arr[iw[w], ih[h]] = v
        if np.isnan(arr.real).any():
            i, j = (int(x[0]) for x in np.nonzero(np.isnan(arr.real)))
            raise SeacraneInputError(
                f"{field}: {source}: incomplete grid: no value of {RAO_DOFS[mode - 1]} at "
                f"omega={omegas[i]:g} rad/s, heading={headings[j]:g} deg")
        values[RAO_DOFS[mode - 1]] = arr
    return RaoData(omegas, headings, values, speed, source)


# --------------------------------------------------------------------------- MSS


def _check_mat_size(data: bytes, name: str, field: str) -> None:
    """Refuse a MAT-file whose compressed elements inflate past `MAX_DECOMPRESSED_BYTES`
    (read element by element, each inflated at most to the remaining budget)."""
    if len(data) < 128:
        raise SeacraneInputError(f"{field}: {name!r} is not a MATLAB file (too short)")
    if data[:19] == b"MATLAB 7.3 MAT-file" or data[:8] == b"\x89HDF\r\n\x1a\n":
        raise SeacraneInputError(
            f"{field}: {name!r} is a MATLAB v7.3 (HDF5) file; save it with "
            f"save(..., '-v7') to read it here")
    if not data[:10].startswith(b"MATLAB 5.0"):
        raise SeacraneInputError(f"{field}: {name!r} is not a MATLAB 5/7 MAT-file")
    endian = "<" if data[126:128] == b"IM" else ">"
    budget = MAX_DECOMPRESSED_BYTES
    pos = 128
    while pos + 8 <= len(data):
        kind, nbytes = struct.unpack(endian + "II", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + nbytes]
        if kind == 15:  # miCOMPRESSED
            inflater = zlib.decompressobj()
            try:
                out = inflater.decompress(chunk, budget + 1)
            except zlib.error:
                raise SeacraneInputError(f"{field}: {name!r}: a damaged compressed "
                                         f"element at byte {pos}") from None  # fmt: skip
            if len(out) > budget or inflater.unconsumed_tail:
                raise SeacraneInputError(
                    f"{field}: {name!r} inflates to more than "
                    f"{MAX_DECOMPRESSED_BYTES // 2**20} MiB; not a vessel file")
            budget -= len(out)
        else:
            budget -= nbytes
        pos += 8 + nbytes + (-nbytes % 8 if kind != 15 else 0)


def _field(obj: Any, path: str, name: str, field: str) -> Any:
    node = obj
    for part in path.split("."):
        if not hasattr(node, part):
            raise SeacraneInputError(f"{field}: {name!r} has no {path} (an MSS vessel "
                                     f"struct has vessel.motionRAO.amp/phase/w, "
                                     f"vessel.headings)")  # fmt: skip
        node = getattr(node, part)
    return node


def _real_array(value: Any, what: str, name: str, field: str) -> np.ndarray:
    """``value`` (a MAT-file entry) as a finite real float array, else a one-line refusal
    naming the entry: text, a struct or cell array, complex numbers (their imaginary part
    would be lost) and NaN or inf are refused."""
    arr = np.asarray(value)
    kind = arr.dtype.kind
    if kind == "c":
        raise SeacraneInputError(
            f"{field}: {name!r}: {what} holds complex numbers; MSS stores real amplitudes "
            f"and phases [rad] (amp = |H|, phase = angle H)")
    if kind not in "biuf" or arr.dtype == np.bool_:
        shown = "text" if kind in "US" else ("a struct or cell array" if kind == "O"
                                               else f"{arr.dtype}")  # fmt: skip
        raise SeacraneInputError(f"{field}: {name!r}: {what} must be a numeric array, got "
                                 f"{shown}")  # fmt: skip
    arr = arr.astype(float)
    if not np.all(np.isfinite(arr)):
        raise SeacraneInputError(f"{field}: {name!r}: {what} must be finite numbers, got "
                                 f"{arr[~np.isfinite(arr)].flat[0]!r}")  # fmt: skip
    return arr


def read_mss_mat(path: str | Path, *, speed: float | None = None,
                 field: str = "rao.file") -> RaoData:  # fmt: skip
    """Read the motion RAOs of an MSS vessel struct (``vessel.motionRAO``).

    Parameters
    ----------
    path : str or Path
        A MAT-file (v5/v7) holding a struct ``vessel`` (MSS's ``wamit2vessel`` or
        ``veres2vessel`` output).
    speed : float, optional
        Forward speed [m/s]: one of ``vessel.velocities``; default the first (zero for a
        WAMIT vessel).

    Notes
    -----
    ``motionRAO.amp{k}(freq, heading, speed)`` and ``phase{k}`` [rad] in MSS's axes
    (x forward, y starboard, z down), headings ``vessel.headings`` [rad] from +x toward
    starboard. Converted: sway, heave, pitch, yaw change sign and β_s = 360° − β.
    """
    from scipy.io import loadmat
    from scipy.io.matlab import MatReadError

    p = Path(path)
    name = str(p)
    data = read_input_bytes(p, field)
    _check_mat_size(data, name, field)
    try:
        mat = loadmat(io.BytesIO(data), squeeze_me=True, struct_as_record=False)
    except (MatReadError, ValueError, TypeError, OSError, zlib.error) as exc:
        raise SeacraneInputError(f"{field}: {name!r} cannot be read as a MAT-file ({exc})"
                                 ) from None  # fmt: skip
    if "vessel" not in mat:
        raise SeacraneInputError(f"{field}: {name!r} holds no struct named vessel "
                                 f"(variables: {', '.join(k for k in mat if not k.startswith('__'))})")  # noqa: E501
    vessel = mat["vessel"]
    rao = _field(vessel, "motionRAO", name, field)
    omega = np.atleast_1d(_real_array(_field(rao, "w", name, field), "motionRAO.w", name,
                                      field))  # fmt: skip
    headings = np.atleast_1d(_real_array(_field(vessel, "headings", name, field),
                                         "headings", name, field))  # fmt: skip
    amp_cells, phase_cells = _field(rao, "amp", name, field), _field(rao, "phase", name, field)
    try:
        count = (len(amp_cells), len(phase_cells))
    except TypeError:
        count = (0, 0)
    if count != (6, 6) or isinstance(amp_cells, str | bytes) or isinstance(phase_cells,
                                                                            str | bytes):
        raise SeacraneInputError(f"{field}: {name!r}: motionRAO.amp and phase must hold "
                                 f"6 arrays (one per DOF), got {count[0]}")  # fmt: skip
    amps = [_real_array(a, f"motionRAO.amp{{{k + 1}}}", name, field)
            for k, a in enumerate(amp_cells)]  # fmt: skip
    phases = [_real_array(a, f"motionRAO.phase{{{k + 1}}}", name, field)
              for k, a in enumerate(phase_cells)]  # fmt: skip
    velocities = np.atleast_1d(_real_array(getattr(vessel, "velocities", 0.0), "velocities",
                                           name, field))  # fmt: skip
    if speed is None:
        k = 0
    else:
        close = np.flatnonzero(np.abs(velocities - speed) <= 1e-6 * max(1.0, abs(speed)))
        if close.size == 0:
            raise SeacraneInputError(
                f"rao.speed: {name!r} has RAOs at speeds "
                f"{', '.join(f'{v:g}' for v in velocities)} m/s, not {speed!r}")
        k = int(close[0])
    values: dict[str, np.ndarray] = {}
    for dof, sign, amp, phase in zip(RAO_DOFS, _MSS_SIGNS, amps, phases, strict=True):
        if amp.ndim == 2:
            amp, phase = amp[:, :, None], phase[:, :, None]
        if amp.shape != phase.shape or amp.ndim != 3 or amp.shape[:2] != (
                omega.size, headings.size):  # fmt: skip
            raise SeacraneInputError(
                f"{field}: {name!r}: motionRAO.amp of {dof} has shape {amp.shape}, expected "
                f"(frequencies {omega.size}, headings {headings.size}, speeds)")
        if k >= amp.shape[2]:
            raise SeacraneInputError(f"rao.speed: {name!r} has no RAOs at speed index {k}")
        values[dof] = sign * amp[:, :, k] * np.exp(1j * phase[:, :, k])
    beta = np.mod(360.0 - np.degrees(headings), 360.0)
    beta = np.where(np.isclose(beta, 360.0, atol=1e-9), 0.0, np.round(beta, 9))
    order = np.argsort(beta)
    w_order = np.argsort(omega)
    values = {d: v[np.ix_(w_order, order)] for d, v in values.items()}
    return RaoData(omega[w_order], beta[order], values, float(velocities[k]) if
                   velocities.size else None, f"MSS file {name!r}")  # fmt: skip


# --------------------------------------------------------------------------- Capytaine


def read_capytaine_nc(path: str | Path, *, field: str = "rao.file") -> RaoData:
    """Read the RAOs of a Capytaine dataset written to NetCDF.

    The file holds a variable ``RAO`` (``capytaine.post_pro.rao``) with dimensions
    ``omega`` [rad/s], ``wave_direction`` [rad] and ``radiating_dof`` (named Surge … Yaw,
    any case), complex values split along a dimension ``complex`` (``re``, ``im``: what
    ``capytaine.io.xarray.separate_complex_values`` writes). Capytaine's time factor is
    e^{−iωt}, so the values are conjugated; its axes and wave direction are seacrane's.
    Needs the optional extra ``bem`` (xarray and h5netcdf).
    """
    try:
        import xarray as xr
    except ImportError:
        raise SeacraneInputError(f"{field}: reading Capytaine NetCDF needs xarray and "
                                 "h5netcdf: pip install 'seacrane[bem]'") from None  # fmt: skip
    p = Path(path)
    name = str(p)
    data = read_input_bytes(p, field)  # a regular, bounded file, hashed as read
    try:  # from the bytes read (and hashed), not from the path again
        engine = "scipy" if data[:3] == b"CDF" else "h5netcdf"  # NetCDF3 classic or NetCDF4
        ds = xr.open_dataset(io.BytesIO(data), engine=engine)
    except ImportError:
        raise SeacraneInputError(f"{field}: reading Capytaine NetCDF needs h5netcdf and "
                                 "h5py: pip install 'seacrane[bem]'") from None  # fmt: skip
    except (ValueError, OSError, TypeError) as exc:
        raise SeacraneInputError(f"{field}: {name!r} cannot be read as NetCDF ({exc})"
                                 ) from None  # fmt: skip
    with ds:
        if "RAO" not in ds:
            raise SeacraneInputError(
                f"{field}: {name!r} holds no variable RAO (variables: "
                f"{', '.join(map(str, ds.data_vars))}); compute it with "
                f"capytaine.post_pro.rao and save the dataset")
        rao = ds["RAO"]
        if "complex" in rao.dims:
            labels = [str(c) for c in np.asarray(rao["complex"].values).ravel()] if (
                "complex" in rao.coords) else []  # fmt: skip
            if sorted(labels) != ["im", "re"]:
                raise SeacraneInputError(
                    f"{field}: {name!r}: RAO's dimension complex must have the labels re "
                    f"and im (capytaine.io.xarray.separate_complex_values), got "
                    f"{', '.join(labels)[:80] or 'none'}")
            rao = rao.sel(complex="re") + 1j * rao.sel(complex="im")
        for dim in ("omega", "wave_direction", "radiating_dof"):
            if dim not in rao.dims:
                raise SeacraneInputError(f"{field}: {name!r}: RAO has dimensions "
                                         f"{', '.join(map(str, rao.dims))}, needs {dim}")
        extra = [d for d in rao.dims if d not in ("omega", "wave_direction", "radiating_dof")
                 and rao.sizes[d] > 1]  # fmt: skip
        if extra:
            raise SeacraneInputError(f"{field}: {name!r}: RAO varies along "
                                     f"{', '.join(map(str, extra))}; select one value first")
        others = [d for d in rao.dims if d not in ("omega", "wave_direction",
                                                   "radiating_dof")]  # fmt: skip
        if others:  # of size 1 (checked above): a single wave direction or omega stays
            rao = rao.squeeze(others, drop=True)
        rao = rao.transpose("omega", "wave_direction", "radiating_dof")
        dofs = [str(d).strip().lower() for d in np.atleast_1d(rao["radiating_dof"].values)]
        try:
            omega = np.asarray(rao["omega"].values, dtype=float)
            beta = np.mod(np.degrees(np.asarray(rao["wave_direction"].values, dtype=float)),
                          360.0)  # fmt: skip
            arr = np.conj(np.asarray(rao.values, dtype=complex))
        except (TypeError, ValueError):
            raise SeacraneInputError(f"{field}: {name!r}: RAO, omega and wave_direction "
                                     f"must be numbers") from None  # fmt: skip
        speed = 0.0
        if "forward_speed" in ds:
            raw = np.asarray(ds["forward_speed"].values)
            if raw.dtype.kind not in "biuf" or raw.size == 0 or not np.all(np.isfinite(
                    raw.astype(float))):  # fmt: skip
                raise SeacraneInputError(
                    f"{field}: {name!r}: forward_speed must be a finite number [m/s], got "
                    f"{str(raw.ravel()[:1].tolist())[:60]}")
            speed = float(raw.astype(float).max())
    values: dict[str, np.ndarray] = {}
    for j, dof in enumerate(dofs):
        if dof in _CAPYTAINE_DOFS:
            values[_CAPYTAINE_DOFS[dof]] = arr[:, :, j]
    if not values:
        raise SeacraneInputError(f"{field}: {name!r}: no rigid-body DOF among "
                                 f"{', '.join(dofs)} (expected Surge … Yaw)")  # fmt: skip
    w_order, b_order = np.argsort(omega), np.argsort(beta)
    values = {d: v[np.ix_(w_order, b_order)] for d, v in values.items()}
    return RaoData(omega[w_order], beta[b_order], values, speed, f"Capytaine file {name!r}")


# --------------------------------------------------------------------------- plausibility

LONG_WAVE_OMEGA = 0.25
"""Frequencies below this [rad/s] (wavelengths over 1 km) count as long waves for
`check_plausible`: there a hull of up to ~400 m follows the sea surface."""

_ROTATION_LIMITS = (0.2, 5.0)
"""Accepted band of a rotation RAO over the wave slope k in long waves."""

RAO_CAPS = {"surge": 10.0, "sway": 10.0, "heave": 10.0, "roll": 1.0, "pitch": 1.0, "yaw": 1.0}
"""Largest RAO amplitude accepted at any frequency and heading: translations [m/m],
rotations [rad/m]. Far above any real hull (a resonant heave or roll peak of a real ship
is a few m/m, a few 0.1 rad/m), far below a unit or scale mistake that would drive the
crane at meaningless speeds."""


def check_plausible(omega: np.ndarray, heading: np.ndarray, values: dict[str, np.ndarray],
                    source: str, field: str = "rao.file",
                    ulen_field: str = "rao.ulen") -> None:  # fmt: skip
    """Refuse an RAO table that no hull has: too large anywhere, or off the quasi-static
    limits in long waves.

    In waves much longer than the hull, heave → 1 m/m and roll, pitch → the wave slope
    k = ω²/g times |sin β|, |cos β|. At the table's lowest frequency, when it is below
    `LONG_WAVE_OMEGA`, a heave amplitude outside [0.5, 2] or a rotation outside
    [0.2, 5]·k (at the heading where it is largest) is refused, naming the likely cause:
    a factor ~57 is deg/m read as rad/m, a factor of a length is a non-dimensional WAMIT
    file with a wrong ULEN (``ulen_field``, the option's schema path, named as likely too
    small or too large). Then every amplitude, at every frequency and heading, must be at
    most `RAO_CAPS` (10 m/m for surge, sway and heave, 1 rad/m for roll, pitch and yaw);
    the first one beyond is named with its motion, frequency and heading. A table that
    starts at higher frequencies is checked against the caps only.
    """
    _check_long_waves(omega, heading, values, source, field, ulen_field)
    for dof in RAO_DOFS:
        if dof not in values:
            continue
        amp = np.abs(np.asarray(values[dof]))
        cap = RAO_CAPS[dof]
        bad = ~(amp <= cap)
        if bad.any():
            i, j = (int(x[0]) for x in np.nonzero(bad))
            unit = "m/m" if cap == 10.0 else "rad/m"
            raise SeacraneInputError(
                f"{field}: {source}: the {dof} RAO at omega={float(omega[i]):.4g} rad/s, "
                f"heading {float(heading[j]):g} deg is {float(amp[i, j]):.3g} {unit}, more "
                f"than {cap:g} {unit}, which no hull has: a unit or scale mistake?")


def _check_long_waves(omega: np.ndarray, heading: np.ndarray, values: dict[str, np.ndarray],
                      source: str, field: str, ulen_field: str) -> None:  # fmt: skip
    """The long-wave part of `check_plausible` (first: it names the likely cause)."""
    w0 = float(omega[0])
    if not w0 < LONG_WAVE_OMEGA:
        return
    k = w0 * w0 / 9.81
    rad = np.radians(heading)
    if "heave" in values:
        a = float(np.max(np.abs(values["heave"][0])))
        if not 0.5 <= a <= 2.0:
            raise SeacraneInputError(
                f"{field}: {source}: heave RAO in long waves (omega={w0:.3g} rad/s) is "
                f"{a:.3g} m/m, expected about 1: a unit or scale mistake (heave in cm/m or "
                f"ft/m? a non-dimensional file?)")
    for dof, weight in (("roll", np.abs(np.sin(rad))), ("pitch", np.abs(np.cos(rad)))):
        if dof not in values or weight.max() < 0.5:
            continue
        j = int(np.argmax(weight))
        ratio = float(np.abs(values[dof][0, j]) / (k * weight[j]))
        lo, hi = _ROTATION_LIMITS
        if lo <= ratio <= hi:
            continue
        if abs(ratio / math.degrees(1.0) - 1.0) < 0.15:
            cause = (f"{ratio:.3g}× the wave slope, about 180/π = 57.3: deg/m read as rad/m? "
                     f"seacrane wants rad/m")
        elif ratio > hi:
            cause = (f"{ratio:.3g}× the wave slope: a non-dimensional WAMIT file (ξ·ULEN/A) "
                     f"read without its ULEN or with {ulen_field} likely too small, or "
                     f"deg/m read as rad/m?")
        else:
            cause = (f"{ratio:.3g}× the wave slope: rad/m read as deg/m, or ULEN applied "
                     f"twice ({ulen_field} likely too large)?")
        raise SeacraneInputError(
            f"{field}: {source}: {dof} RAO in long waves (omega={w0:.3g} rad/s, heading "
            f"{heading[j]:g} deg) is {cause}")
