"""Weather windows: workable fraction, window lengths and waiting time from a sea-state record.

Inputs
------
* A **limit table** ``limits.csv`` (written by an operability study,
  `seacrane.campaign.operability`): one row per controller × heading × period class,
  columns ``controller, heading_deg, period_kind, period_s, hs_limit_m, hs_limit_lower_m,
  hs_limit_upper_m, limiting_criterion`` (`read_limits`). ``heading_deg`` is a heading
  class centre [deg] or a label: ``best`` (the best-heading envelope), ``rose`` (wave-rose
  weighted) or ``all`` (every run pooled, for a campaign whose heading is drawn per run);
  ``period_s`` a period class centre [s] of kind ``tp`` or ``tz``; ``hs_limit_m`` the
  operational limit OP_LIM [m] of that class (empty: no workable H_s). Classes without a
  simulated cell are absent.
* A **record** of sea states (`read_record`): a plain CSV ``time,hs,tp[,heading_deg]``
  (or ``tz`` instead of / besides ``tp``; ISO-8601 times, UTC when no offset is given), or an
  NDBC standard meteorological file (``#YY MM DD hh mm ... WVHT DPD APD MWD ...``, optionally
  gzip-compressed as NDBC distributes it; https://www.ndbc.noaa.gov/measdes.shtml#stdmet):
  WVHT → H_s, DPD (dominant period) → T_p, APD (average period) → T_z, MWD (direction the
  waves come from, degrees clockwise from true north) → the heading. Missing values (NDBC
  ``99.00``/``999``/``MM``, an empty or ``nan`` CSV cell) make a record missing.

Rules (explicit choices)
------------------------
* **Period classes, step rule.** A sea state is workable when its H_s ≤ α·OP_LIM of its
  period class; the classes are the table's centres with edges half-way between
  neighbouring centres and the outer classes as wide outside as inside (the scatter
  diagram's rule, `seacrane.campaign.operability`); where two centres are more than 1.5
  class widths (the median spacing) apart, the classes between them are missing from the
  table and each side keeps half a class width (`class_bounds`). A class is ``[lo, hi)``,
  the last ``[lo, hi]``. No interpolation between classes; a period outside the table's
  classes (beyond its ends or in a missing class) is **not workable** (the table says
  nothing there).
* **Headings.** ``auto`` (default): the table's ``best`` rows, or its only heading label;
  ``best``, ``rose``, ``all``: the rows of that label. A fixed heading β [deg] or the record's
  headings (``heading = "record"``): the nearest heading class, within half the spacing to
  its neighbours on the circle (else not workable). A table whose headings all lie in
  [0°, 180°] is read as port/starboard symmetric (β > 180° reads 360° − β), as the RAO tables'
  ``auto`` mode (`docs/sea.md`). The record's NDBC direction MWD (from, compass) becomes the
  seacrane heading (direction of travel relative to the bow, counter-clockwise, 180° = head
  seas) with the vessel's compass heading ψ: β = (ψ − MWD + 180°) mod 360°. A plain CSV's
  ``heading_deg`` is taken as β already.
* **Time.** Each record stands for Δt, the record's step (its median spacing). Two
  records are consecutive when they are at most ``max_gap`` apart (default 1.5 Δt); a
  longer spacing, or a missing record, is a **gap**: it ends a window and its time is
  neither workable nor not workable (it is left out of the workable fraction, but the clock
  runs through it while one waits).
* **Windows** are maximal runs of consecutive workable records; a window starting at record i
  and ending at record j lasts t_j − t_i + Δt. A window is assigned to the month it starts in.
* **Operation.** T_R = T_POP + T_C (DNV-ST-N001, Sec. 2: the operation reference period is
  the planned operation time plus the contingency time); ``alpha`` is the α-factor of a
  forecast-based operation (OP_WF = α·OP_LIM; default 1: hindcast statistics, no forecast
  uncertainty). The operation can start at a record when the conditions stay workable, with
  no gap, for T_R from that record on.
* **Waiting time** from a start instant (every valid record of the month, equally likely):
  the time until the first record from which the operation can start (0 inside a long
  enough window). A start with no such record before the end of the record is *censored*:
  it is counted and left out of the mean (the mean is then a lower bound; the table says so).

The statistics are per calendar month, pooled over the years of the record, and over the
whole record. These are the usual persistence statistics of operational planning (Graham,
C. 1982, "The parameterisation and prediction of wave height and wind speed persistence
statistics for oil industry operational planning purposes", Coastal Engineering 6:303-329;
DNV-ST-N001 "Marine operations and marine warranty", Sec. 2.6, weather-restricted operations).
"""

from __future__ import annotations

import csv
import datetime as _dt
import gzip
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.io import read_input_bytes, read_input_text
from seacrane.validation import shown

__all__ = [
    "LIMIT_COLUMNS",
    "MONTHS",
    "NAMED_HEADINGS",
    "class_bounds",
    "LimitTable",
    "SeaRecord",
    "WindowStats",
    "read_limits",
    "read_record",
    "relative_heading_deg",
    "workable_mask",
    "window_statistics",
    "weather_markdown",
    "weather_csv",
    "windows_csv",
    "weather_figure",
    "windows_figure",
    "heading_description",
    "parse_heading",
    "resolve_auto",
    "check_controllers",
]

LIMIT_COLUMNS = ("controller", "heading_deg", "period_kind", "period_s", "hs_limit_m",
                 "hs_limit_lower_m", "hs_limit_upper_m", "limiting_criterion")
"""The columns of ``limits.csv`` (any order; all required)."""

MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")

BEST = "best"
NAMED_HEADINGS = (BEST, "rose", "all")
"""Heading labels of a limits.csv besides degrees: the best-heading envelope, the wave-rose
weighted result, and all runs pooled (a campaign whose heading varies per run)."""
AUTO = "auto"


# ---------------------------------------------------------------------------------------
# The limit table


def _edges(centres: np.ndarray) -> np.ndarray:
    """Class edges of increasing centres (half-way between neighbours, outer classes as wide
    as their neighbour's half-spacing)."""
    mid = 0.5 * (centres[1:] + centres[:-1])
    return np.concatenate([[centres[0] - (mid[0] - centres[0])], mid,
                           [centres[-1] + (centres[-1] - mid[-1])]])


def class_bounds(centres: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) edges of period classes given by their increasing centres.

    Neighbouring classes meet half-way between their centres, unless the two are more than
    1.5 class widths apart (the median spacing): then the classes between them are missing
    from the table (not simulated) and each side keeps half a class width. The outer
    classes are as wide on the outside as on the inside."""
    c = np.asarray(centres, dtype=float)
    gaps = np.diff(c)
    width = float(np.median(gaps))
    meet = gaps <= 1.5 * width
    lo, hi = np.empty_like(c), np.empty_like(c)
    mid = 0.5 * (c[1:] + c[:-1])
    hi[:-1] = np.where(meet, mid, c[:-1] + width / 2)
    lo[1:] = np.where(meet, mid, c[1:] - width / 2)
    lo[0] = c[0] - (hi[0] - c[0])
    hi[-1] = c[-1] + (c[-1] - lo[-1])
    return lo, hi


@dataclass(frozen=True)
class LimitTable:
    """Operational limits OP_LIM per controller, heading class and period class.

    Attributes
    ----------
    source : str
        The file read.
    period_kind : str
        ``"tp"`` or ``"tz"``: the period the classes are of.
    limits : dict
        ``{controller: {heading: (period centres [s], H_s limits [m] (NaN: none workable))}}``;
        heading is a float [deg] or one of `NAMED_HEADINGS`.
    """

    source: str
    period_kind: str
    limits: dict[str, dict[Any, tuple[np.ndarray, np.ndarray]]]

    @property
    def controllers(self) -> list[str]:
        """Controllers in file order."""
        return list(self.limits)

    def headings(self, controller: str) -> list[float]:
        """The heading classes of ``controller`` in degrees, increasing (labels left out)."""
        return sorted(h for h in self.limits[controller] if not isinstance(h, str))

    def hs_limit(self, controller: str, heading: Any, period_s: np.ndarray) -> np.ndarray:
        """OP_LIM [m] of each period's class (step rule, `class_bounds`), NaN outside the
        classes or when no H_s is workable there. ``heading`` is a key of the table."""
        centres, lims = self.limits[controller][heading]
        period_s = np.asarray(period_s, dtype=float)
        out = np.full(period_s.shape, np.nan)
        lo, hi = class_bounds(centres)
        idx = np.clip(np.searchsorted(centres, period_s), 0, centres.size - 1)
        for k in (idx - 1, idx):  # the class is one of the two nearest centres
            k = np.clip(k, 0, centres.size - 1)
            last = k == centres.size - 1
            inside = (period_s >= lo[k]) & ((period_s < hi[k]) | (last & (period_s == hi[k])))
            take = inside & np.isnan(out) & np.isfinite(period_s)
            out[take] = lims[k[take]]
        return out


def _fail(where: str, column: str, what: str, got: object) -> SeacraneInputError:
    return SeacraneInputError(f"{where}: {column}: must be {what}, got {shown(got)}")


def read_limits(path: str | Path) -> LimitTable:
    """Read and validate a ``limits.csv`` (a file, or a folder that holds one).

    Raises
    ------
    SeacraneInputError
        One line naming the file, line and column.
    """
    p = Path(path)
    if p.is_dir():
        p = p / "limits.csv"
    name = str(p)
    text = read_input_text(p, "LIMITS")  # UTF-8 text: a binary file is one line, not a crash
    rows = list(csv.reader(io.StringIO(text)))
    rows = [(i + 1, r) for i, r in enumerate(rows) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise SeacraneInputError(f"{name}: empty; expected the header "
                                 f"{','.join(LIMIT_COLUMNS)}")
    head_line, header = rows[0]
    header = [h.strip() for h in header]
    missing = [c for c in LIMIT_COLUMNS if c not in header]
    if missing or len(set(header)) != len(header):
        raise SeacraneInputError(f"{name}:{head_line}: header: needs the columns "
                                 f"{','.join(LIMIT_COLUMNS)} once each, got "
                                 f"{shown(','.join(header), 120)}")
    col = {c: header.index(c) for c in LIMIT_COLUMNS}
    kinds: set[str] = set()
    raw: dict[str, dict[Any, dict[float, float]]] = {}
    for line, r in rows[1:]:
        where = f"{name}:{line}"
        if len(r) != len(header):
            raise SeacraneInputError(f"{where}: has {len(r)} fields, the header {len(header)}")
        cell = {c: r[col[c]].strip() for c in LIMIT_COLUMNS}
        ctl = cell["controller"]
        if not ctl:
            raise _fail(where, "controller", "a controller name", ctl)
        heading: Any
        if cell["heading_deg"].lower() in NAMED_HEADINGS:
            heading = cell["heading_deg"].lower()
        else:
            heading = _number(cell["heading_deg"])
            if heading is None or not 0.0 <= heading < 360.0:
                raise _fail(where, "heading_deg", "a heading in [0, 360) deg, 'best', 'rose' "
                            "or 'all'",
                            cell["heading_deg"])
        kind = cell["period_kind"].lower()
        if kind not in ("tp", "tz"):
            raise _fail(where, "period_kind", "'tp' or 'tz'", cell["period_kind"])
        kinds.add(kind)
        if len(kinds) > 1:
            raise _fail(where, "period_kind", f"one kind for the whole table ({min(kinds)} "
                        f"or {max(kinds)})", cell["period_kind"])
        period = _number(cell["period_s"])
        if period is None or not 0.0 < period < 100.0:
            raise _fail(where, "period_s", "a period class centre in (0, 100) s",
                        cell["period_s"])
        if cell["hs_limit_m"] == "" or cell["hs_limit_m"].lower() == "nan":
            limit = math.nan
        else:
            limit = _number(cell["hs_limit_m"])
            if limit is None or not 0.0 <= limit < 100.0:
                raise _fail(where, "hs_limit_m", "an H_s limit in [0, 100) m, or empty (none "
                            "workable)", cell["hs_limit_m"])
        classes = raw.setdefault(ctl, {}).setdefault(heading, {})
        if period in classes:
            raise SeacraneInputError(f"{where}: period_s: {period:g} s repeats a class of "
                                     f"controller {ctl!r}, heading {heading}")
        classes[period] = limit
    if not raw:
        raise SeacraneInputError(f"{name}: no rows after the header")
    limits: dict[str, dict[Any, tuple[np.ndarray, np.ndarray]]] = {}
    for ctl, per_heading in raw.items():
        limits[ctl] = {}
        for heading, classes in per_heading.items():
            if len(classes) < 2:
                raise SeacraneInputError(f"{name}: period_s: controller {ctl!r}, heading "
                                         f"{heading} has {len(classes)} period class; at "
                                         f"least 2 are needed to know the class widths")
            centres = np.array(sorted(classes))
            limits[ctl][heading] = (centres, np.array([classes[c] for c in centres]))
    return LimitTable(name, kinds.pop(), limits)


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


# ---------------------------------------------------------------------------------------
# The record


@dataclass(frozen=True)
class SeaRecord:
    """A time series of sea states (missing values NaN).

    Attributes
    ----------
    time_s : numpy.ndarray
        UTC times [s since 1970-01-01], strictly increasing (int64).
    hs : numpy.ndarray
        Significant wave height [m].
    tp, tz : numpy.ndarray
        Peak and zero up-crossing (NDBC: average) periods [s]; all NaN when absent.
    heading_deg : numpy.ndarray
        For ``kind = "ndbc"``: the direction the waves come from [deg, compass]; for a CSV:
        the seacrane heading β [deg]; all NaN when absent.
    kind : str
        ``"ndbc"`` or ``"csv"``.
    source : str
        The file read.
    """

    time_s: np.ndarray
    hs: np.ndarray
    tp: np.ndarray
    tz: np.ndarray
    heading_deg: np.ndarray
    kind: str
    source: str

    @property
    def step_s(self) -> float:
        """The record's step Δt [s]: the median spacing."""
        if self.time_s.size < 2:
            return math.nan
        return float(np.median(np.diff(self.time_s)))

    def period(self, kind: str) -> np.ndarray:
        """``tp`` or ``tz`` [s]."""
        return self.tp if kind == "tp" else self.tz


MAX_RECORD_BYTES = 32 * 2**20
"""Most bytes a record may have, plain or decompressed (the gzip stream is inflated at most
to this): 350 000 hourly NDBC lines, 40 years. The parse holds the text and its lines, so
this caps the peak memory too: about 220 MiB for a record at the cap (tested: a 0.8 MB
``.gz`` that inflates to 250 MiB took 1.4 GB and 26 s before it was refused)."""


def _record_text(p: Path) -> str:
    data = read_input_bytes(p, "RECORD", MAX_RECORD_BYTES)
    if data[:2] == b"\x1f\x8b":
        try:
            with gzip.GzipFile(fileobj=io.BytesIO(data)) as fh:
                data = fh.read(MAX_RECORD_BYTES + 1)
        except (OSError, EOFError) as exc:
            raise SeacraneInputError(f"RECORD: {p}: not a readable gzip file ({exc})") from None
        if len(data) > MAX_RECORD_BYTES:
            raise SeacraneInputError(f"RECORD: {p}: decompresses to more than "
                                     f"{MAX_RECORD_BYTES} bytes")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SeacraneInputError(f"RECORD: {p}: not UTF-8 text (byte {exc.start})") from None


def read_record(path: str | Path) -> SeaRecord:
    """Read a sea-state record: an NDBC standard meteorological file (a first line starting
    ``#YY`` / ``YY`` / ``#YYYY``; plain or gzip) or a CSV ``time,hs,tp[,tz][,heading_deg]``.

    Raises
    ------
    SeacraneInputError
        One line naming the file, line and column.
    """
    p = Path(path)
    text = _record_text(p)
    lines = text.splitlines()
    for n, line in enumerate(lines):  # blank and comment lines may lead an NDBC header
        cells = line.split()
        if not cells:
            continue
        if cells[0].lstrip("#").upper() in ("YY", "YYYY") or (
                cells[0] == "#" and len(cells) > 1 and cells[1].upper() in ("YY", "YYYY")):
            return _read_ndbc(lines, n, str(p))
        if not line.lstrip().startswith("#"):
            break
    return _read_csv(text, str(p))


_NDBC_MISSING = {"WVHT": 99.0, "DPD": 99.0, "APD": 99.0, "MWD": 999.0}


def _read_ndbc(lines: list[str], at: int, name: str) -> SeaRecord:
    """The NDBC record of ``lines`` whose header is line ``at`` (0-based)."""
    header = lines[at].lstrip().lstrip("#").split()
    up = [h.upper() for h in header]
    need = ["MM", "DD", "HH", "WVHT"]
    year_col = up.index("YY") if "YY" in up else up.index("YYYY")
    missing = [c for c in need if c not in up]
    if missing:
        raise SeacraneInputError(f"{name}:{at + 1}: header: an NDBC stdmet header needs "
                                 f"{', '.join(need)}, got {shown(' '.join(header), 120)}")
    cols = {"MM": up.index("MM"), "DD": up.index("DD"), "hh": up.index("HH")}
    minute = [i for i, h in enumerate(header) if h == "mm"]
    times, values = [], {k: [] for k in _NDBC_MISSING}
    idx = {k: (up.index(k) if k in up else None) for k in _NDBC_MISSING}
    for n, ln in enumerate(lines[at + 1:], start=at + 2):
        if not ln.strip() or ln.lstrip().startswith("#"):
            continue
        f = ln.split()
        if len(f) != len(header):
            raise SeacraneInputError(f"{name}:{n}: has {len(f)} fields, the header "
                                     f"{len(header)}")
        try:
            year = int(f[year_col])
            year = year + 1900 if year < 100 else year
            t = _dt.datetime(year, int(f[cols["MM"]]), int(f[cols["DD"]]), int(f[cols["hh"]]),
                             int(f[minute[0]]) if minute else 0, tzinfo=_dt.UTC)
        except ValueError:
            raise SeacraneInputError(f"{name}:{n}: YY MM DD hh mm: not a valid date and time, "
                                     f"got {shown(' '.join(f[:5]))}") from None
        times.append(int(t.timestamp()))
        for key, col in idx.items():
            if col is None or f[col] == "MM":
                values[key].append(math.nan)
                continue
            v = _number(f[col])
            if v is None:
                raise _fail(f"{name}:{n}", key, "a number or MM", f[col])
            values[key].append(math.nan if v >= _NDBC_MISSING[key] or v < 0 else v)
    arrays = {k: np.array(v, dtype=float) for k, v in values.items()}
    hs, tp, tz = arrays["WVHT"], arrays["DPD"], arrays["APD"]
    tp[tp <= 0] = np.nan
    tz[tz <= 0] = np.nan
    return _ordered(np.array(times, dtype=np.int64), hs, tp, tz, arrays["MWD"], "ndbc", name)


def _parse_time(text: str) -> int | None:
    try:
        t = _dt.datetime.fromisoformat(text.strip().replace("Z", "+00:00"))
    except ValueError:
        return None
    if t.tzinfo is None:
        t = t.replace(tzinfo=_dt.UTC)
    return int(t.timestamp())


def _read_csv(text: str, name: str) -> SeaRecord:
    rows = [(i + 1, r) for i, r in enumerate(csv.reader(io.StringIO(text)))
            if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise SeacraneInputError(f"{name}: empty; expected the header time,hs,tp[,heading_deg]")
    head_line, header = rows[0]
    header = [h.strip().lower() for h in header]
    aliases = {"heading": "heading_deg", "hs_m": "hs", "tp_s": "tp", "tz_s": "tz"}
    header = [aliases.get(h, h) for h in header]
    known = {"time", "hs", "tp", "tz", "heading_deg"}
    if "time" not in header or "hs" not in header or not ({"tp", "tz"} & set(header)) or \
            len(set(header)) != len(header) or set(header) - known:
        raise SeacraneInputError(f"{name}:{head_line}: header: must be time,hs,tp (or tz; "
                                 f"optionally heading_deg), each once, got "
                                 f"{shown(','.join(header), 120)}")
    col = {h: i for i, h in enumerate(header)}
    times: list[int] = []
    vals: dict[str, list[float]] = {k: [] for k in ("hs", "tp", "tz", "heading_deg")}
    bounds = {"hs": (0.0, 100.0, "m"), "tp": (0.0, 100.0, "s"), "tz": (0.0, 100.0, "s"),
              "heading_deg": (0.0, 360.0, "deg")}
    for line, r in rows[1:]:
        where = f"{name}:{line}"
        if len(r) != len(header):
            raise SeacraneInputError(f"{where}: has {len(r)} fields, the header {len(header)}")
        t = _parse_time(r[col["time"]])
        if t is None:
            raise _fail(where, "time", "an ISO-8601 time (e.g. 2012-01-31T13:00, UTC)",
                        r[col["time"]])
        times.append(t)
        for key in vals:
            if key not in col:
                vals[key].append(math.nan)
                continue
            cell = r[col[key]].strip()
            if cell == "" or cell.lower() == "nan":
                vals[key].append(math.nan)
                continue
            v = _number(cell)
            lo, hi, unit = bounds[key]
            closed = key in ("hs", "heading_deg")  # H_s 0 and heading 0 are allowed
            if v is None or not (lo <= v < hi if closed else lo < v < hi):
                raise _fail(where, key, f"a number in {'[' if closed else '('}{lo:g}, {hi:g}) "
                            f"{unit} or empty (missing)", cell)
            vals[key].append(v)  # type: ignore[arg-type]
    a = {k: np.array(v, dtype=float) for k, v in vals.items()}
    return _ordered(np.array(times, dtype=np.int64), a["hs"], a["tp"], a["tz"],
                    a["heading_deg"], "csv", name)


def _ordered(t: np.ndarray, hs: np.ndarray, tp: np.ndarray, tz: np.ndarray, hd: np.ndarray,
             kind: str, name: str) -> SeaRecord:
    """The record in increasing time (NDBC real-time files run backwards); a repeated time is
    refused."""
    if t.size < 2:
        raise SeacraneInputError(f"{name}: has {t.size} records; at least 2 are needed")
    order = np.argsort(t, kind="stable")
    t = t[order]
    dup = np.flatnonzero(np.diff(t) == 0)
    if dup.size:
        when = _dt.datetime.fromtimestamp(int(t[dup[0]]), _dt.UTC).isoformat()
        raise SeacraneInputError(f"{name}: time: {when} appears twice; a record needs one sea "
                                 f"state per time")
    return SeaRecord(t, hs[order], tp[order], tz[order], hd[order], kind, name)


# ---------------------------------------------------------------------------------------
# Workability


def relative_heading_deg(mwd_deg: np.ndarray, vessel_heading_deg: float) -> np.ndarray:
    """seacrane heading β [deg] (travel direction relative to the bow, counter-clockwise,
    180 = head seas) of waves coming from compass direction ``mwd_deg`` onto a vessel whose
    bow points to compass heading ``vessel_heading_deg``: β = (ψ − MWD + 180) mod 360."""
    return np.mod(vessel_heading_deg - np.asarray(mwd_deg, dtype=float) + 180.0, 360.0)


def _heading_class(table: LimitTable, controller: str, beta: np.ndarray) -> np.ndarray:
    """Index into `LimitTable.headings` of each β [deg] (−1: outside every class)."""
    heads = np.array(table.headings(controller))
    beta = np.mod(np.asarray(beta, dtype=float), 360.0)
    if heads.size == 0:
        return np.full(beta.shape, -1)
    symmetric = bool(np.all(heads <= 180.0))
    if symmetric:
        beta = np.where(beta > 180.0, 360.0 - beta, beta)
    if heads.size == 1:
        return np.where(np.isclose(beta, heads[0]), 0, -1)
    if symmetric:  # on [0, 180]: neighbours along the line, the ends mirror onto themselves
        edges = _edges(heads)
        edges[0] = max(edges[0], 0.0) if heads[0] > 0 else -1.0
        edges[-1] = min(edges[-1], 180.0) if heads[-1] < 180 else 181.0
        idx = np.searchsorted(edges, beta, side="right") - 1
        idx = np.where(beta == edges[-1], heads.size - 1, idx)
        ok = (idx >= 0) & (idx < heads.size) & np.isfinite(beta)
        return np.where(ok, idx, -1)
    # full circle: the nearest class within half the gap to the neighbour on that side
    d = np.mod(beta[:, None] - heads[None, :] + 180.0, 360.0) - 180.0  # signed, [-180, 180)
    nearest = np.argmin(np.abs(d), axis=1)
    gaps_up = np.mod(np.roll(heads, -1) - heads, 360.0)
    gaps_dn = np.mod(heads - np.roll(heads, 1), 360.0)
    dn = d[np.arange(beta.size), nearest]
    half = np.where(dn >= 0, gaps_up[nearest], gaps_dn[nearest]) / 2.0
    ok = (np.abs(dn) <= half + 1e-9) & np.isfinite(beta)
    return np.where(ok, nearest, -1)


def workable_mask(table: LimitTable, controller: str, record: SeaRecord, *,
                  heading: str | float = AUTO, vessel_heading_deg: float = 0.0,
                  alpha: float = 1.0) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """(valid, workable) per record for one controller.

    Parameters
    ----------
    table, controller : LimitTable, str
        The limits and the controller (a row of the table).
    record : SeaRecord
        The sea states.
    heading : "auto", "best", "rose", "all", "record" or float
        ``auto``: `resolve_auto`; ``best``, ``rose``, ``all``: the table's rows of that
        label; ``record``: the record's headings (NDBC: made relative with
        ``vessel_heading_deg``); a number: one fixed heading β [deg] (the nearest class).
    vessel_heading_deg : float
        Compass heading of the bow [deg] (NDBC records with ``heading = "record"``).
    alpha : float
        α-factor in (0, 1]: workable when H_s ≤ α·OP_LIM [-].

    Returns
    -------
    valid, workable : numpy.ndarray of bool
        ``valid``: H_s, the period (and the heading when used) are present; ``workable``:
        valid and within the limit.
    """
    period = record.period(table.period_kind)
    valid = np.isfinite(record.hs) & np.isfinite(period)
    limit = np.full(record.hs.shape, np.nan)
    keys = table.limits[controller]
    if heading == AUTO:
        heading = resolve_auto(table, controller)
    if isinstance(heading, str) and heading in NAMED_HEADINGS:
        if heading not in keys:
            raise SeacraneInputError(f"--heading: {table.source} has no {heading!r} rows for "
                                     f"controller {controller!r} (it has "
                                     f"{', '.join(str(k) for k in keys)})")
        limit = table.hs_limit(controller, heading, period)
    else:
        if heading == "record":
            if record.kind == "ndbc":
                beta = relative_heading_deg(record.heading_deg, vessel_heading_deg)
            else:
                beta = record.heading_deg
            valid &= np.isfinite(beta)
        else:
            beta = np.full(record.hs.shape, float(heading))
        heads = table.headings(controller)
        if not heads:
            raise SeacraneInputError(f"--heading: {table.source} has no heading in degrees for "
                                     f"controller {controller!r} (it has "
                                     f"{', '.join(str(k) for k in keys)})")
        cls = _heading_class(table, controller, np.where(np.isfinite(beta), beta, 0.0))
        for k, h in enumerate(heads):
            sel = cls == k
            if sel.any():
                limit[sel] = table.hs_limit(controller, h, period[sel])
    workable = valid & np.isfinite(limit) & (record.hs <= alpha * np.nan_to_num(limit, nan=-1))
    return valid, workable


# ---------------------------------------------------------------------------------------
# Windows and waiting times


@dataclass(frozen=True)
class WindowStats:
    """Weather-window statistics of one controller (index 0-11: the months, 12: all).

    Attributes
    ----------
    t_r_h : float
        Operation reference period T_R = T_POP + T_C [h].
    step_h : float
        The record's step Δt [h].
    valid_h, workable_h : numpy.ndarray
        Valid and workable time per month [h], shape (13,).
    workable_fraction : numpy.ndarray
        workable_h / valid_h [-] (NaN without valid time).
    windows : numpy.ndarray
        Windows ≥ T_R starting in each month [-].
    window_mean_h, window_median_h : numpy.ndarray
        Mean and median length of those windows [h].
    waiting_mean_h : numpy.ndarray
        Expected waiting time until an operation of T_R can start, over the uncensored
        start instants of the month [h].
    censored : numpy.ndarray
        Start instants of the month with no long enough window before the record ends [-].
    starts : numpy.ndarray
        Start instants (valid records) of the month [-].
    all_windows : list of tuple
        Every window (start time [s, UTC epoch], length [h]), of any length.
    years : int
        Distinct calendar years in the record.
    """

    t_r_h: float
    step_h: float
    valid_h: np.ndarray
    workable_h: np.ndarray
    workable_fraction: np.ndarray
    windows: np.ndarray
    window_mean_h: np.ndarray
    window_median_h: np.ndarray
    waiting_mean_h: np.ndarray
    censored: np.ndarray
    starts: np.ndarray
    all_windows: list[tuple[int, float]]
    years: int


def _months(time_s: np.ndarray) -> np.ndarray:
    """Calendar month 0-11 (UTC) of each time."""
    m = time_s.astype("datetime64[s]").astype("datetime64[M]").astype(np.int64)
    return np.mod(m, 12)


def window_statistics(time_s: np.ndarray, valid: np.ndarray, workable: np.ndarray,
                      t_r_s: float, max_gap_s: float | None = None) -> WindowStats:
    """Workable fraction, windows ≥ T_R and the expected waiting time, per month.

    Parameters
    ----------
    time_s : numpy.ndarray
        Strictly increasing record times [s].
    valid, workable : numpy.ndarray of bool
        Per record (`workable_mask`).
    t_r_s : float
        Operation reference period T_R [s], > 0.
    max_gap_s : float, optional
        Largest spacing of consecutive records [s] (default 1.5 × the median spacing).

    Returns
    -------
    WindowStats
    """
    t = np.asarray(time_s, dtype=np.int64)
    n = t.size
    step = float(np.median(np.diff(t)))
    gap = 1.5 * step if max_gap_s is None else float(max_gap_s)
    link = np.diff(t) <= gap  # record i and i+1 are consecutive
    w = np.asarray(workable, bool) & np.asarray(valid, bool)
    # runs of workable, linked records
    windows: list[tuple[int, int]] = []
    i = 0
    while i < n:
        if not w[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and w[j + 1] and link[j]:
            j += 1
        windows.append((i, j))
        i = j + 1
    # the operation can start at record k when the window holding k lasts T_R from t_k on
    can_start = np.zeros(n, dtype=bool)
    for a, b in windows:
        end = t[b] + step
        k = np.arange(a, b + 1)
        can_start[k] = end - t[k] >= t_r_s - 1e-6
    nxt = np.full(n + 1, n, dtype=np.int64)
    for k in range(n - 1, -1, -1):
        nxt[k] = k if can_start[k] else nxt[k + 1]
    month = _months(t)
    starts = np.asarray(valid, bool)
    censored_k = starts & (nxt[:n] == n)
    wait = np.where(nxt[:n] < n, t[np.minimum(nxt[:n], n - 1)] - t, 0).astype(float) / 3600.0
    lengths = np.array([(t[b] - t[a] + step) / 3600.0 for a, b in windows])
    w_month = np.array([month[a] for a, _ in windows], dtype=int)
    long_ = lengths >= t_r_s / 3600.0 - 1e-9 if lengths.size else np.zeros(0, bool)

    def per(sel_rec: np.ndarray | None, sel_win: np.ndarray | None) -> tuple[float, ...]:
        rec = np.ones(n, bool) if sel_rec is None else sel_rec
        win = np.ones(len(windows), bool) if sel_win is None else sel_win
        valid_h = float(np.sum(np.asarray(valid, bool) & rec)) * step / 3600.0
        work_h = float(np.sum(w & rec)) * step / 3600.0
        frac = work_h / valid_h if valid_h > 0 else math.nan
        ln = lengths[win & long_] if lengths.size else np.zeros(0)
        s = starts & rec
        unc = s & ~censored_k
        wmean = float(np.mean(wait[unc])) if unc.any() else math.nan
        return (valid_h, work_h, frac, float(ln.size),
                float(np.mean(ln)) if ln.size else math.nan,
                float(np.median(ln)) if ln.size else math.nan,
                wmean, float(np.sum(s & censored_k)), float(np.sum(s)))

    cols = [per(month == m, w_month == m if lengths.size else None) for m in range(12)]
    cols.append(per(None, None))
    a = np.array(cols, dtype=float).T
    years = np.unique(t.astype("datetime64[s]").astype("datetime64[Y]")).size
    return WindowStats(
        t_r_h=t_r_s / 3600.0, step_h=step / 3600.0, valid_h=a[0], workable_h=a[1],
        workable_fraction=a[2], windows=a[3].astype(int), window_mean_h=a[4],
        window_median_h=a[5], waiting_mean_h=a[6], censored=a[7].astype(int),
        starts=a[8].astype(int),
        all_windows=[(int(t[a_]), float(ln)) for (a_, _), ln in zip(windows, lengths,
                                                                      strict=True)],
        years=int(years))


# ---------------------------------------------------------------------------------------
# Reports


def _f(x: float, fmt: str = ".1f") -> str:
    return "—" if not math.isfinite(x) else format(x, fmt)


def weather_csv(stats: dict[str, WindowStats]) -> str:
    """``weather.csv``: one row per controller × month (``month`` 1-12, ``all``)."""
    out = io.StringIO()
    wr = csv.writer(out, lineterminator="\n")
    wr.writerow(["controller", "month", "valid_h", "workable_h", "workable_fraction",
                 "windows_ge_t_r", "window_mean_h", "window_median_h", "waiting_mean_h",
                 "waiting_censored_starts", "starts", "t_r_h"])
    for ctl, s in stats.items():
        for m in range(13):
            wr.writerow([ctl, m + 1 if m < 12 else "all", f"{s.valid_h[m]:.6g}",
                         f"{s.workable_h[m]:.6g}", f"{s.workable_fraction[m]:.6g}",
                         int(s.windows[m]), f"{s.window_mean_h[m]:.6g}",
                         f"{s.window_median_h[m]:.6g}", f"{s.waiting_mean_h[m]:.6g}",
                         int(s.censored[m]), int(s.starts[m]), f"{s.t_r_h:g}"])
    return out.getvalue()


def windows_csv(stats: dict[str, WindowStats]) -> str:
    """``windows.csv``: every workable window (controller, start UTC, length [h])."""
    out = io.StringIO()
    wr = csv.writer(out, lineterminator="\n")
    wr.writerow(["controller", "start_utc", "month", "length_h", "ge_t_r"])
    for ctl, s in stats.items():
        for t0, ln in s.all_windows:
            when = _dt.datetime.fromtimestamp(t0, _dt.UTC)
            wr.writerow([ctl, when.strftime("%Y-%m-%dT%H:%MZ"), when.month, f"{ln:.6g}",
                         int(ln >= s.t_r_h - 1e-9)])
    return out.getvalue()


def weather_markdown(stats: dict[str, WindowStats], record: SeaRecord, table: LimitTable,
                     describe: str) -> str:  # fmt: skip
    """The Markdown report: per controller a month table."""
    first = next(iter(stats.values()))
    t0 = _dt.datetime.fromtimestamp(int(record.time_s[0]), _dt.UTC)
    t1 = _dt.datetime.fromtimestamp(int(record.time_s[-1]), _dt.UTC)
    lines = [f"# Weather windows: {Path(record.source).name}", "",
             f"Record {record.source} ({record.kind}): {record.time_s.size} records "
             f"{t0:%Y-%m-%d %H:%M} – {t1:%Y-%m-%d %H:%M} UTC, step Δt = "
             f"{first.step_h:g} h, {first.years} calendar year(s). Limits {table.source} "
             f"({table.period_kind.upper()} classes, step rule: workable when H_s ≤ the limit "
             f"of its period class; periods outside the classes are not workable). {describe}",
             "", f"Operation reference period T_R = T_POP + T_C = {first.t_r_h:g} h. Windows are "
             "maximal runs of consecutive workable records (a gap or a missing record ends "
             "one); waiting time = time from a start instant (each valid record of the month) "
             "until the operation can start (T_R workable from then on). '≥' marks a lower "
             "bound: some start instants saw no long enough window before the record ended "
             "(censored; left out of the mean).", ""]
    for ctl, s in stats.items():
        lines += [f"## {ctl}", "",
                  "| month | valid h | workable | windows ≥ T_R | mean / median length h "
                  "| expected waiting h | censored starts |",
                  "|---|---|---|---|---|---|---|"]
        for m in range(13):
            label = MONTHS[m] if m < 12 else "**all**"
            wait = _f(s.waiting_mean_h[m])
            if s.censored[m] and wait != "—":
                wait = "≥ " + wait
            lines.append(
                f"| {label} | {_f(s.valid_h[m], '.0f')} | "
                f"{_f(100 * s.workable_fraction[m])} % | {s.windows[m]} | "
                f"{_f(s.window_mean_h[m])} / {_f(s.window_median_h[m])} | {wait} | "
                f"{s.censored[m]} of {s.starts[m]} |")
        lines.append("")
    return "\n".join(lines)


def weather_figure(stats: dict[str, WindowStats], title: str) -> Any:
    """Per month: the workable fraction (top) and the expected waiting time (bottom), one bar
    per controller."""
    from seacrane.study.plots import OKABE_ITO, plt

    names = list(stats)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9.0, 6.0), sharex=True)
    x = np.arange(12)
    width = 0.8 / max(1, len(names))
    for k, ctl in enumerate(names):
        s = stats[ctl]
        off = (k - (len(names) - 1) / 2) * width
        colour = OKABE_ITO[k % len(OKABE_ITO)]
        ax1.bar(x + off, 100 * s.workable_fraction[:12], width, color=colour, label=ctl)
        wait = np.nan_to_num(s.waiting_mean_h[:12], nan=0.0)
        bars = ax2.bar(x + off, wait, width, color=colour, label=ctl)
        for b, c, v in zip(bars, s.censored[:12], s.waiting_mean_h[:12], strict=True):
            if not math.isfinite(v):
                ax2.text(b.get_x() + b.get_width() / 2, 0.0, "none", ha="center",
                         va="bottom", fontsize=6, rotation=90)
            elif c:
                ax2.text(b.get_x() + b.get_width() / 2, v, "≥", ha="center", va="bottom",
                         fontsize=7)
    ax1.set_ylabel("workable time [%]")
    ax1.set_ylim(0, 105)
    ax1.legend(fontsize=7, ncol=min(4, len(names)), loc="upper center", frameon=False)
    ax2.set_ylabel("expected waiting time [h]")
    ax2.set_xticks(x, list(MONTHS))
    first = next(iter(stats.values()))
    ax1.set_title(f"{title}\nT_R = {first.t_r_h:g} h", fontsize=9)
    for ax in (ax1, ax2):
        ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return fig


def windows_figure(stats: dict[str, WindowStats], title: str) -> Any:
    """Twelve panels, one per month: the distribution (survival function) of the lengths of
    the workable windows starting in that month, one line per controller, T_R marked."""
    from seacrane.study.plots import OKABE_ITO, STYLES, plt

    fig, axes = plt.subplots(3, 4, figsize=(11.0, 7.5), sharex=True, sharey=True)
    first = next(iter(stats.values()))
    longest = max([ln for s in stats.values() for _, ln in s.all_windows] + [first.t_r_h])
    for m, ax in enumerate(axes.flat):
        for k, (ctl, s) in enumerate(stats.items()):
            asc = np.sort([v for t0, v in s.all_windows if _months(np.array([t0]))[0] == m])
            if asc.size:  # windows >= L: a step down at every window length
                xs = np.concatenate([[first.step_h * 0.8], asc, [asc[-1]]])
                ys = np.concatenate([[asc.size], asc.size - np.arange(asc.size), [0]])
                ax.step(xs, ys, where="pre", color=OKABE_ITO[k % len(OKABE_ITO)],
                        ls=STYLES[k % len(STYLES)], label=ctl)
        ax.axvline(first.t_r_h, color="0.4", ls="--", lw=0.8)
        ax.set_title(f"{MONTHS[m]}: ≥ T_R " + ", ".join(f"{c} {int(s.windows[m])}" for c, s in
                                                        stats.items()), fontsize=8)
        ax.set_xscale("log")
        ax.set_xlim(first.step_h * 0.8, longest * 1.25)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("window length L [h]", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("windows ≥ L", fontsize=8)
    axes.flat[0].legend(fontsize=6, frameon=False)
    fig.suptitle(f"{title}: workable windows per month (dashed: T_R = {first.t_r_h:g} h)",
                 fontsize=9)
    fig.tight_layout()
    return fig


def heading_description(heading: str | float, vessel_heading_deg: float,
                        record: SeaRecord) -> str:
    """One sentence on how the headings were chosen."""
    if heading == BEST:
        return "Heading: the best-heading envelope of the table."
    if heading == "rose":
        return "Heading: the table's wave-rose weighted limits."
    if heading == "all":
        return "Heading: the table's limits of all runs pooled (heading drawn per run)."
    if heading == "record":
        if record.kind == "ndbc":
            return (f"Heading: the record's mean wave direction MWD relative to a vessel "
                    f"heading ψ = {vessel_heading_deg:g}° (β = ψ − MWD + 180°).")
        return "Heading: the record's heading_deg (β)."
    return f"Heading: fixed, β = {float(heading):g}°."


def resolve_auto(table: LimitTable, controller: str) -> str | float:
    """The heading ``auto`` stands for: ``best`` when the table has it for ``controller``,
    else its only heading label (a table of one heading, ``rose`` or ``all``)."""
    keys = list(table.limits[controller])
    if BEST in keys:
        return BEST
    if len(keys) == 1:
        return keys[0]
    raise SeacraneInputError(f"--heading: {table.source} has several headings and no 'best' "
                             f"rows for controller {controller!r} "
                             f"({', '.join(str(k) for k in keys)}); choose one, or 'record'")


def parse_heading(text: str) -> str | float:
    """``auto``, ``best``, ``rose``, ``all``, ``record`` or a heading β in [0, 360) deg
    (`--heading`)."""
    low = text.strip().lower()
    if low in (AUTO, "record", *NAMED_HEADINGS):
        return low
    value = _number(low)
    if value is None or not 0.0 <= value < 360.0:
        raise SeacraneInputError(f"--heading: must be auto, best, rose, all, record or a "
                                 f"heading in [0, 360) deg, got {shown(text)}")
    return value


def check_controllers(table: LimitTable, wanted: Sequence[str] | None) -> list[str]:
    """The controllers to assess (all of the table by default)."""
    if not wanted:
        return table.controllers
    for c in wanted:
        if c not in table.limits:
            raise SeacraneInputError(f"--controller: {c!r} is not in {table.source} (it has "
                                     f"{', '.join(table.controllers)})")
    return list(dict.fromkeys(wanted))

