"""Wave-induced motion of the mobile harbour: RAOs and random time-series synthesis.

* `encounter_frequency`: the deep-water Doppler shift ω_e = ω − ω² U cos β / g.
* `RaoTable`: complex response amplitude operators (RAOs) per degree of freedom on a
  frequency × heading grid, read from / written to CSV, interpolated bilinearly in their
  real and imaginary parts.
* `ParametricHull`: closed-form RAOs from main dimensions (heave and pitch after Jensen,
  Mansour & Olsen 2004; roll as a 1-DOF damped oscillator excited by the effective wave
  slope, with the IMO weather-criterion roll period).
* `WaveInducedMotion`: a `seacrane.plant.ship.ShipMotion` built from a wave spectrum, an RAO
  source and a random generator; its kinematics are an analytic function of time.

Conventions (see ``docs/sea.md``)
--------------------------------
Heading β [deg] is the angle from the MH's +x_s axis to the direction in which the waves
travel, counter-clockwise seen from above (x_s, y_s, z_s right-handed, z_s up):
β = 180° head seas, β = 0° following seas, β = 90° beam seas travelling toward +y_s
(arriving from the −y_s side). The wave elevation at the MH origin (its centre of gravity)
is ζ(t) = Σ a_i cos(ω_e,i t + ε_i); a response is x(t) = Σ a_i |H(ω_i)| cos(ω_e,i t + ε_i +
∠H(ω_i)), i.e. x = Re{H a e^{i(ω_e t + ε)}}: the RAO phase is the lead of the response over
the wave crest at the origin. Units: surge, sway, heave [m/m]; roll, pitch, yaw [rad/m].
Signs follow ``docs/model.md``: surge along +x_s (forward), sway along +y_s (to port),
heave z up, roll φ > 0 lifts the +y_s side, pitch ψ > 0 lowers the +x_s end, yaw > 0
turns the bow to port. In slowly varying waves the MH follows the sea surface: heave → ζ,
roll → +∂ζ/∂y, pitch → −∂ζ/∂x, so the quasi-static RAOs are 1, −i k sin β and +i k cos β.
"""

from __future__ import annotations

import csv
import io
import math
import types
from collections.abc import Iterable, Mapping
from dataclasses import InitVar, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np
from scipy.integrate import trapezoid

from seacrane.errors import SeacraneInputError
from seacrane.io import read_input_text
from seacrane.jit import NUMBA_AVAILABLE, compile_kernel
from seacrane.plant.sea import WaveSpectrum, spectral_moment
from seacrane.plant.ship import ShipKinematics
from seacrane.validation import finite, in_range, non_negative, positive

__all__ = [
    "DOFS",
    "RAO_DOFS",
    "GRAVITY",
    "RaoSource",
    "RaoTable",
    "ParametricHull",
    "WaveInducedMotion",
    "encounter_frequency",
    "imo_roll_period",
    "example_rao_table",
    "EXAMPLE_RAO_RESOURCE",
]

RAO_DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""The motions an `RaoTable` may hold (a BEM file has all six): surge, sway, heave [m/m];
roll, pitch, yaw [rad/m]. Signs: x_s forward, y_s to port, z_s up, rotations right-handed."""

DOFS = RAO_DOFS
"""The motions a `WaveInducedMotion` synthesises: all six (`RAO_DOFS`). A source without
a response in some of them (the `ParametricHull` in surge, sway and yaw, a table without
those columns) gives zero there."""

GRAVITY = 9.81
"""Default acceleration of gravity [m/s²] (the value used by Jensen et al. 2004)."""

EXAMPLE_RAO_RESOURCE = "data/example_rao.csv"
"""Path of the synthetic example RAO table inside the ``seacrane`` package."""

_HEADING_MODES = ("auto", "periodic", "symmetric", "clamp")
_ANTISYMMETRIC = ("sway", "roll", "yaw")
"""Motions of a port–starboard symmetric hull that change sign when the waves are mirrored
about its x_s–z_s plane (β → 360° − β)."""
_CHUNK_ELEMENTS = 1 << 18  # time samples × components evaluated at once (≈ 2 MB per array)


SPECTRAL_BLOCK = 64
"""Time points per block of `spectral_sum_uniform`: each component's phase is evaluated
exactly at the first point of a block and advanced inside it by the angle-addition formula."""


def spectral_sum_uniform(t: np.ndarray, step: float, we: np.ndarray, eps: np.ndarray,
                         coef: np.ndarray, offsets: np.ndarray, phase: np.ndarray,
                         out: np.ndarray) -> None:  # fmt: skip
    """The motion sums of `WaveInducedMotion.kinematics` on a uniform time grid.

    For each degree of freedom d (rows 3d, 3d+1, 3d+2 of ``out``, shape (3·len(DOFS),
    t.size)):
    x = Σ_j Re_j cos θ_j − Im_j sin θ_j, ẋ = −Σ_j ω_j (Re_j sin θ_j + Im_j cos θ_j),
    ẍ = −Σ_j ω_j² (Re_j cos θ_j − Im_j sin θ_j), with θ_j(t) = ω_j t + ε_j, ω_j the
    encounter frequencies ``we`` [rad/s], ε_j the phases ``eps`` [rad] and ``coef``
    (len(DOFS), 6, n) the response rows of `WaveInducedMotion` (Re, Im, ω·Re, ω·Im,
    ω²·Re, ω²·Im).

    ``t`` [s] is uniform with spacing ``step`` [s]. θ_j is evaluated exactly at the
    first point t_a of every block of `SPECTRAL_BLOCK` points (the same argument as the
    direct sum: ω_j·t_a + ε_j), and inside the block as θ_j(t_a) + ω_j·k·step through
    cos(A + B) = cos A cos B − sin A sin B (sin likewise), with cos and sin of ω_j·k·step
    computed once per call into ``offsets`` (2, n, `SPECTRAL_BLOCK`); ``phase``
    (2, `SPECTRAL_BLOCK`) is scratch. One sine and cosine per component and block instead
    of per point, and no error accumulates from block to block: the sums equal the direct
    ones within the rounding of the phases, about eps·max ω_j·max t of the amplitude on a
    simulation's grid and a few 1e-15 at least (both carry
    the rounding of ω_j·t: against a sum in extended precision, 1.1e-14 here and 0.7e-14
    for the direct sum on exp3's grid). Accumulated over j in order, single-threaded: the
    same bits on every call.
    """
    n = we.shape[0]
    count = t.shape[0]
    for j in range(n):
        for k in range(SPECTRAL_BLOCK):
            b = we[j] * (k * step)
            offsets[0, j, k] = math.cos(b)
            offsets[1, j, k] = math.sin(b)
    for r in range(out.shape[0]):
        for i in range(count):
            out[r, i] = 0.0
    for a in range(0, count, SPECTRAL_BLOCK):
        m = min(SPECTRAL_BLOCK, count - a)
        for j in range(n):
            arg = t[a] * we[j] + eps[j]
            ca = math.cos(arg)
            sa = math.sin(arg)
            for k in range(m):
                cb = offsets[0, j, k]
                sb = offsets[1, j, k]
                phase[0, k] = ca * cb - sa * sb
                phase[1, k] = sa * cb + ca * sb
            for d in range(coef.shape[0]):
                re, im = coef[d, 0, j], coef[d, 1, j]
                if re == 0.0 and im == 0.0:  # a degree of freedom without response
                    continue
                wre, wim = coef[d, 2, j], coef[d, 3, j]
                w2re, w2im = coef[d, 4, j], coef[d, 5, j]
                for k in range(m):
                    c = phase[0, k]
                    s = phase[1, k]
                    out[3 * d, a + k] += c * re - s * im
                    out[3 * d + 1, a + k] -= s * wre + c * wim
                    out[3 * d + 2, a + k] -= c * w2re - s * w2im


_spectral_sum_compiled = compile_kernel(spectral_sum_uniform) if NUMBA_AVAILABLE else None


def _uniform_step(flat: np.ndarray) -> float | None:
    """The spacing [s] of ``flat`` if it is a uniform grid of at least two blocks (to 64
    units in the last place of its largest time), else None."""
    count = flat.size
    if count < 2 * SPECTRAL_BLOCK:
        return None
    step = float(flat[-1] - flat[0]) / (count - 1)
    if not step > 0.0:
        return None
    ideal = flat[0] + step * np.arange(count)
    scale = max(abs(float(flat[0])), abs(float(flat[-1])))
    if float(np.max(np.abs(flat - ideal))) > 64.0 * np.finfo(float).eps * scale:
        return None
    return step


def _as_kinematics(out: np.ndarray, shape: tuple[int, ...]) -> ShipKinematics:
    """`ShipKinematics` from the sums (rows: each DOF, its rate, its acceleration),
    in the shape of the times asked for (floats for a scalar)."""
    names = []
    for dof in DOFS:
        names += [dof, f"{dof}_dot", f"{dof}_ddot"]
    if len(shape) == 0:
        values = {name: float(out[i, 0]) for i, name in enumerate(names)}
    else:
        values = {name: out[i].reshape(shape) for i, name in enumerate(names)}
    return ShipKinematics(**values)


# --------------------------------------------------------------------------- helpers


def _sind(deg: np.ndarray) -> np.ndarray:
    """sin of an angle in degrees, exactly 0 / ±1 at multiples of 90°."""
    d = np.mod(np.asarray(deg, dtype=float), 360.0)
    out = np.sin(np.deg2rad(d))
    out = np.where(d == 0.0, 0.0, out)
    out = np.where(d == 90.0, 1.0, out)
    out = np.where(d == 180.0, 0.0, out)
    return np.where(d == 270.0, -1.0, out)


def _cosd(deg: np.ndarray) -> np.ndarray:
    """cos of an angle in degrees, exactly 0 / ±1 at multiples of 90°."""
    return _sind(np.asarray(deg, dtype=float) + 90.0)


def _check_dof(dof: str) -> str:
    if dof not in DOFS:
        raise SeacraneInputError(f"rao.dof: must be one of {', '.join(DOFS)}, got {dof!r}")
    return dof


def encounter_frequency(
    omega: float | np.ndarray,
    speed: float,
    heading: float | np.ndarray,
    gravity: float = GRAVITY,
) -> float | np.ndarray:
    """Frequency of encounter in deep water, ω_e = ω − ω² U cos β / g.

    Parameters
    ----------
    omega : float or ndarray
        Wave (absolute) angular frequency ω [rad/s].
    speed : float
        Forward speed U [m/s] along +x_s, >= 0.
    heading : float or ndarray
        Wave heading β [deg]: 180 head seas, 90 beam seas, 0 following seas.
    gravity : float
        g [m/s²].

    Returns
    -------
    float or ndarray
        ω_e [rad/s], broadcast of ``omega`` and ``heading``. In following seas (cos β > 0)
        ω_e falls to 0 at ω = g/(U cos β) and is negative beyond: the MH overtakes those
        waves. A negative ω_e is kept signed (cos(ω_e t + ε) is still the right signal).
    """
    non_negative("waves.speed", speed, "m/s")
    g = positive("waves.gravity", gravity, "m/s²")
    w = np.asarray(omega, dtype=float)
    we = w - w * w * speed * _cosd(heading) / g
    return float(we) if np.ndim(we) == 0 else we


def imo_roll_period(beam: float, draught: float, length: float, gm: float) -> float:
    """Natural roll period T_φ = 2 C B / √GM of the IMO weather criterion [s].

    C = 0.373 + 0.023 B/d − 0.043 L/100 (IMO Intact Stability Code 2008, MSC.267(85),
    Part A 2.3.4; earlier A.749(18), 3.2). B, d, L in m, GM in m. Equivalent to
    T_φ = 2π k_xx/√(g GM) with the roll radius of gyration k_xx = C B √g / π ≈ 0.4 B (for
    C ≈ 0.4, including added inertia).

    Raises
    ------
    SeacraneInputError
        When a dimension is not positive or C <= 0 (very long, deep hulls).
    """
    b = positive("hull.beam", beam, "m")
    d = positive("hull.draught", draught, "m")
    length_m = positive("hull.length", length, "m")
    g_m = positive("hull.metacentric_height", gm, "m")
    c = 0.373 + 0.023 * b / d - 0.043 * length_m / 100.0
    if c <= 0.0:
        raise SeacraneInputError(
            f"hull.roll_period: the IMO coefficient C = 0.373 + 0.023 B/d - 0.043 L/100 "
            f"must be > 0, got {c:.3g}; give roll_period explicitly"
        )
    return 2.0 * c * b / math.sqrt(g_m)


@runtime_checkable
class RaoSource(Protocol):
    """Anything that gives complex RAOs: ``rao(dof, omega, heading) -> complex array``."""

    def rao(self, dof: str, omega: float | np.ndarray, heading: float | np.ndarray) -> np.ndarray:
        """Complex RAO of ``dof`` at wave frequency ``omega`` [rad/s], heading [deg]."""
        ...


# --------------------------------------------------------------------------- RaoTable


def _check_grid(omega: object, heading: object, values: object,
                where: str | None = None) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """The frequencies, headings and values of an `RaoTable` checked (finite, increasing,
    in range, the right shapes): (ω, β, {dof: read-only complex array}). Messages name
    the API's fields (``rao.omega``, ``rao.values['heave']``) or, with ``where`` (e.g.
    "ship.rao_file: 'x.4'"), the file's: "ship.rao_file: 'x.4': heave"."""
    def label(part: str) -> str:
        if where is None:
            return f"rao.values[{part!r}]" if part in RAO_DOFS else f"rao.{part}"
        return f"{where}: {part}"

    w = np.array(omega, dtype=float)
    h = np.array(heading, dtype=float)
    if w.ndim != 1 or w.size < 2:
        raise SeacraneInputError(
            f"{label('omega')}: need at least 2 frequencies in a 1-D array, got {w.size}"
        )
    if h.ndim != 1 or h.size < 1:
        raise SeacraneInputError(f"{label('heading')}: need at least 1 heading in a 1-D array")
    for name, arr, unit in (("omega", w, "rad/s"), ("heading", h, "deg")):
        if not np.all(np.isfinite(arr)):
            i = int(np.flatnonzero(~np.isfinite(arr))[0])
            raise SeacraneInputError(
                f"{label(name)}: must be finite {unit}, got {arr[i]!r} at index {i}"
            )
        d = np.diff(arr)
        if np.any(d <= 0.0):
            i = int(np.flatnonzero(d <= 0.0)[0]) + 1
            what = "duplicated" if d[i - 1] == 0.0 else "not increasing"
            raise SeacraneInputError(
                f"{label(name)}: must be strictly increasing, {what} at index {i} "
                f"({arr[i]:g} {unit} after {arr[i - 1]:g} {unit})"
            )
    if w[0] < 0.0:
        raise SeacraneInputError(f"{label('omega')}: must be >= 0 rad/s, got {w[0]!r}")
    if h[0] < 0.0 or h[-1] >= 360.0:
        bad = h[0] if h[0] < 0.0 else h[-1]
        raise SeacraneInputError(f"{label('heading')}: must be in [0, 360) deg, got {bad!r}")
    if not isinstance(values, Mapping) or not values:
        raise SeacraneInputError(f"{label('values')}: need a mapping {{dof: complex array}}")
    vals: dict[str, np.ndarray] = {}
    for dof, v in values.items():
        if dof not in RAO_DOFS:
            raise SeacraneInputError(f"{label('dof')}: must be one of {', '.join(RAO_DOFS)}, "
                                     f"got {dof!r}")  # fmt: skip
        a = np.array(v, dtype=complex)
        if a.shape != (w.size, h.size):
            raise SeacraneInputError(
                f"{label(dof)}: must have shape ({w.size}, {h.size}) "
                f"(omega × heading), got {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            i, j = (int(x[0]) for x in np.nonzero(~np.isfinite(a)))
            raise SeacraneInputError(
                f"{label(dof)}: must be finite, got {a[i, j]!r} at "
                f"omega={w[i]:g} rad/s, heading={h[j]:g} deg"
            )
        a.setflags(write=False)
        vals[dof] = a
    return w, h, vals


@dataclass(frozen=True, eq=False)
class RaoTable:
    """Complex RAOs per degree of freedom on a frequency × heading grid.

    Interpolation is bilinear in (ω, β) on the real and imaginary parts (linear in one
    direction when the grid has a single heading). Outside [omega[0], omega[-1]] the
    response is **zero** (no extrapolation): the table must span every frequency with
    significant wave energy. A DOF absent from the table has zero response (`dofs` lists
    those present).

    Headings (``heading_mode``):

    * ``"periodic"``: the table covers the full circle; β is reduced modulo 360° and
      interpolated across the 360°/0° seam.
    * ``"symmetric"``: the table covers [0°, 180°] of a hull symmetric about its x_s–z_s
      plane; β in (180°, 360°) is mirrored to 360° − β, surge, heave and pitch kept and
      sway, roll and yaw sign reversed. Include 0° and 180° in such a table (roll is 0
      there by symmetry).
    * ``"clamp"``: β (mod 360°) outside [heading[0], heading[-1]] takes the nearest end.
    * ``"auto"`` (default): ``"symmetric"`` when all headings lie in [0°, 180°] and the
      table has more than one heading, otherwise ``"periodic"``.

    Parameters
    ----------
    omega : array_like
        Wave frequencies [rad/s], >= 0, strictly increasing, at least 2.
    heading : array_like
        Headings [deg] in [0, 360), strictly increasing, at least 1.
    values : mapping
        ``{dof: complex array of shape (len(omega), len(heading))}`` for dof in `DOFS`;
        heave [m/m], roll and pitch [rad/m].
    speed : float or None
        Forward speed [m/s] the RAOs belong to (checked by `WaveInducedMotion`), or None
        when unknown.
    heading_mode : str
        See above.
    """

    omega: np.ndarray
    heading: np.ndarray
    values: Mapping[str, np.ndarray]
    speed: float | None = None
    heading_mode: str = "auto"

    def __post_init__(self) -> None:
        w, h, vals = _check_grid(self.omega, self.heading, self.values)
        if self.speed is not None:
            object.__setattr__(self, "speed", non_negative("rao.speed", self.speed, "m/s"))
        mode = self.heading_mode
        if mode not in _HEADING_MODES:
            raise SeacraneInputError(
                f"rao.heading_mode: must be one of {', '.join(_HEADING_MODES)}, got {mode!r}"
            )
        if mode == "auto":
            mode = "symmetric" if (h.size > 1 and h[-1] <= 180.0) else "periodic"
        w.setflags(write=False)
        h.setflags(write=False)
        object.__setattr__(self, "omega", w)
        object.__setattr__(self, "heading", h)
        object.__setattr__(self, "values", types.MappingProxyType(vals))
        object.__setattr__(self, "heading_mode", mode)

    # -- queries -------------------------------------------------------------------------

    @property
    def dofs(self) -> tuple[str, ...]:
        """The DOFs present in the table, in `RAO_DOFS` order."""
        return tuple(d for d in RAO_DOFS if d in self.values)

    @property
    def omega_range(self) -> tuple[float, float]:
        """(ω_min, ω_max) [rad/s] covered; the response is zero outside."""
        return float(self.omega[0]), float(self.omega[-1])

    def rao(self, dof: str, omega: float | np.ndarray, heading: float | np.ndarray) -> np.ndarray:
        """Complex RAO of ``dof`` at ``omega`` [rad/s] and ``heading`` [deg].

        Returns a complex array with the broadcast shape of ``omega`` and ``heading``
        (zero outside the table's frequency range, zero for an absent DOF of `RAO_DOFS`).
        """
        if dof not in RAO_DOFS:
            raise SeacraneInputError(f"rao.dof: must be one of {', '.join(RAO_DOFS)}, "
                                     f"got {dof!r}")  # fmt: skip
        w, beta = np.broadcast_arrays(
            np.asarray(omega, dtype=float), np.asarray(heading, dtype=float)
        )
        if dof not in self.values:
            return np.zeros(w.shape, dtype=complex)
        table = self.values[dof]
        hdg, sign = self._map_heading(beta, dof)
        hs, tab = self._heading_axis(table)
        # heading bracket
        if hs.size == 1:
            jh = np.zeros(hdg.shape, dtype=int)
            uh = np.zeros(hdg.shape)
            tab = np.concatenate([tab, tab], axis=1)
        else:
            jh = np.clip(np.searchsorted(hs, hdg, side="right") - 1, 0, hs.size - 2)
            uh = (hdg - hs[jh]) / (hs[jh + 1] - hs[jh])
        # frequency bracket
        wg = self.omega
        inside = (w >= wg[0]) & (w <= wg[-1])
        jw = np.clip(np.searchsorted(wg, w, side="right") - 1, 0, wg.size - 2)
        uw = np.where(inside, (w - wg[jw]) / (wg[jw + 1] - wg[jw]), 0.0)
        v00, v01 = tab[jw, jh], tab[jw, jh + 1]
        v10, v11 = tab[jw + 1, jh], tab[jw + 1, jh + 1]
        lo = v00 * (1.0 - uh) + v01 * uh
        hi = v10 * (1.0 - uh) + v11 * uh
        out = lo * (1.0 - uw) + hi * uw
        return np.where(inside, out * sign, 0.0 + 0.0j)

    def _map_heading(self, beta: np.ndarray, dof: str) -> tuple[np.ndarray, np.ndarray]:
        """Heading used for the lookup and the sign factor per query (roll mirror)."""
        b = np.mod(beta, 360.0)
        sign = np.ones(b.shape)
        h = self.heading
        if self.heading_mode == "symmetric":
            mirror = b > 180.0
            b = np.where(mirror, 360.0 - b, b)
            if dof in _ANTISYMMETRIC:
                sign = np.where(mirror, -1.0, 1.0)
            b = np.clip(b, h[0], h[-1])
        elif self.heading_mode == "clamp":
            b = np.clip(b, h[0], h[-1])
        else:  # periodic
            b = np.where(b < h[0], b + 360.0, b)
        return b, sign

    def _heading_axis(self, table: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.heading_mode == "periodic" and self.heading.size > 1:
            hs = np.append(self.heading, self.heading[0] + 360.0)
            return hs, np.concatenate([table, table[:, :1]], axis=1)
        return self.heading, table

    # -- I/O -----------------------------------------------------------------------------

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        format: str | None = None,  # noqa: A002 - the format of the file, as users say it
        *,
        speed: float | None = None,
        heading_mode: str = "auto",
        ulen: float | None = None,
        period_kind: str | None = None,
        check: bool = True,
        field: str = "rao.file",
    ) -> RaoTable:
        """Read motion RAOs from a seacrane CSV, WAMIT ``.4``, MSS ``.mat`` or Capytaine
        NetCDF file, converted to seacrane's axes, heading, phase and units
        (`seacrane.plant.bem`, ``docs/sea.md`` "RAO files").

        Parameters
        ----------
        path : str or Path
            The file.
        format : {"csv", "wamit", "mss", "capytaine"}, optional
            Default: from the extension (``.csv``, ``.4``, ``.mat``, ``.nc``).
        speed : float, optional
            Forward speed [m/s]: for MSS the speed whose RAOs are read (default the first,
            zero for WAMIT vessels); for CSV the speed the table belongs to.
        heading_mode : str
            See the class docstring.
        ulen : float, optional
            WAMIT's length scale ULEN [m] (default: from the ``.out`` beside the file);
            refused for the other formats (their rotations are in rad/m already).
        period_kind : {"period", "omega"}, optional
            What a WAMIT file's first column holds (default: as its ``.out`` says, else
            period [s]); refused for the other formats.
        check : bool
            Refuse a table no hull has (`bem.check_plausible`: an amplitude above
            `bem.RAO_CAPS` anywhere; a long-wave end off the quasi-static limits, as deg/m
            read as rad/m or a non-dimensional file without ULEN).
        field : str
            The schema path its messages name (a scenario's ``ship.rao_file``).
        """
        from seacrane.plant import bem

        name = str(path)
        kind = bem.format_from_path(path, format, field)
        if kind != "wamit":
            what = {"csv": "a seacrane CSV", "mss": "an MSS .mat (stored in rad/m)",
                    "capytaine": "a Capytaine .nc"}[kind]  # fmt: skip
            for key, value in (("ulen", ulen), ("period_kind", period_kind)):
                if value is not None:
                    raise SeacraneInputError(f"rao.{key}: only for WAMIT .4 files, not "
                                             f"{what} ({name!r})")  # fmt: skip
        if kind == "csv":
            table = cls.from_csv(path, speed=speed, heading_mode=heading_mode, field=field)
        else:
            options: dict[str, object] = {}
            if kind == "wamit":
                options = {"ulen": ulen, "period_kind": period_kind}
            elif kind == "mss":
                options = {"speed": speed}
            elif speed is not None:
                raise SeacraneInputError("rao.speed: a Capytaine file holds one speed; "
                                         "select it when computing the RAOs")  # fmt: skip
            data = bem.read_rao_file(path, kind, field, **options)
            _check_grid(data.omega, data.heading, data.values, f"{field}: {name!r}")
            table = cls(omega=data.omega, heading=data.heading, values=data.values,
                        speed=data.speed, heading_mode=heading_mode)  # fmt: skip
        if check:
            bem.check_plausible(table.omega, table.heading, dict(table.values),
                                f"{name!r}", field)  # fmt: skip
        return table

    @classmethod
    def from_csv(
        cls,
        path: str | Path,
        *,
        speed: float | None = None,
        heading_mode: str = "auto",
        field: str = "rao.file",
    ) -> RaoTable:
        """Read a long-format RAO table (``field``: the schema path messages name).

        The header (after optional ``#`` comment lines) names the columns, in any order,
        either ``omega, heading_deg, dof, amp, phase_deg`` or ``omega, heading_deg, dof,
        re, im``: ω [rad/s], β [deg], dof in {heave, roll, pitch}, the amplitude
        [m/m or rad/m] and phase [deg] (lead over the wave crest at the origin), or the
        real and imaginary parts. For each dof the rows are sorted by ω, then by heading
        (the column order); dofs may be interleaved. Every dof present must have a row
        for every (ω, heading) of the grid.

        Raises
        ------
        SeacraneInputError
            A one-line message naming the file, line and field: unreadable or empty file,
            unrecognised header, wrong cell count, non-numeric or non-finite cell, unknown
            dof, negative amplitude or frequency, heading outside [0, 360), unsorted or
            duplicated frequency / heading, incomplete grid.
        """
        p = Path(path)
        text = read_input_text(p, field)
        return cls._parse(text, str(p), speed=speed, heading_mode=heading_mode, field=field)

    @classmethod
    def _parse(cls, text: str, name: str, *, speed: float | None, heading_mode: str,
               field: str = "rao.file") -> RaoTable:  # fmt: skip
        rows = [
            (lineno, row)
            for lineno, row in enumerate(csv.reader(io.StringIO(text)), start=1)
            if row and any(c.strip() for c in row) and not row[0].lstrip().startswith("#")
        ]
        if not rows:
            raise SeacraneInputError(f"{field}: {name!r} has no header and no data")
        header_line, header_row = rows[0]
        header = [h.strip() for h in header_row]
        polar = {"omega", "heading_deg", "dof", "amp", "phase_deg"}
        cartesian = {"omega", "heading_deg", "dof", "re", "im"}
        if len(set(header)) == len(header) and set(header) == polar:
            form = "amp_phase"
        elif len(set(header)) == len(header) and set(header) == cartesian:
            form = "re_im"
        else:
            raise SeacraneInputError(
                f"{field}: line {header_line} of {name!r}: unrecognised header "
                f"{', '.join(header)!s}; expected omega, heading_deg, dof and either "
                f"amp, phase_deg or re, im"
            )
        if len(rows) == 1:
            raise SeacraneInputError(f"{field}: {name!r} has a header but no data rows")
        col = {h: i for i, h in enumerate(header)}
        number_cols = [h for h in header if h != "dof"]
        entries: dict[str, dict[tuple[float, float], complex]] = {}
        last: dict[str, tuple[float, float, int]] = {}
        for lineno, row in rows[1:]:
            where = f"{field}: line {lineno} of {name!r}"
            if len(row) != len(header):
                raise SeacraneInputError(f"{where}: has {len(row)} cells, expected {len(header)}")
            dof = row[col["dof"]].strip().lower()
            if dof not in RAO_DOFS:
                raise SeacraneInputError(
                    f"{where}, column 'dof': unknown dof {row[col['dof']].strip()!r}; "
                    f"allowed: {', '.join(RAO_DOFS)}"
                )
            num: dict[str, float] = {}
            for h in number_cols:
                cell = row[col[h]].strip()
                try:
                    value = float(cell)
                except ValueError:
                    raise SeacraneInputError(
                        f"{where}, column {h!r}: not a number: {cell!r}"
                    ) from None
                if not math.isfinite(value):
                    raise SeacraneInputError(f"{where}, column {h!r}: must be finite, got {cell!r}")
                num[h] = value
            w, b = num["omega"], num["heading_deg"]
            if w < 0.0:
                raise SeacraneInputError(f"{where}, column 'omega': must be >= 0 rad/s, got {w!r}")
            if not 0.0 <= b < 360.0:
                raise SeacraneInputError(
                    f"{where}, column 'heading_deg': must be in [0, 360) deg, got {b!r}"
                )
            if form == "amp_phase":
                if num["amp"] < 0.0:
                    raise SeacraneInputError(
                        f"{where}, column 'amp': must be >= 0, got {num['amp']!r}"
                    )
                value_c = num["amp"] * complex(
                    math.cos(math.radians(num["phase_deg"])),
                    math.sin(math.radians(num["phase_deg"])),
                )
            else:
                value_c = complex(num["re"], num["im"])
            key = (w, b)
            if dof in last:
                pw, pb, pline = last[dof]
                if key == (pw, pb) or key in entries[dof]:
                    raise SeacraneInputError(
                        f"{where}: duplicated row for dof {dof!r} at omega={w:g} rad/s, "
                        f"heading_deg={b:g} (first on line "
                        f"{pline if key == (pw, pb) else 'earlier'})"
                    )
                if w < pw:
                    raise SeacraneInputError(
                        f"{where}, column 'omega': unsorted frequencies for dof {dof!r}: "
                        f"{w:g} rad/s after {pw:g} rad/s on line {pline}; sort rows by "
                        f"omega, then heading_deg"
                    )
                if w == pw and b < pb:
                    raise SeacraneInputError(
                        f"{where}, column 'heading_deg': unsorted headings for dof {dof!r} "
                        f"at omega={w:g} rad/s: {b:g} deg after {pb:g} deg on line "
                        f"{pline}; sort rows by omega, then heading_deg"
                    )
            entries.setdefault(dof, {})[key] = value_c
            last[dof] = (w, b, lineno)
        omegas = sorted({k[0] for e in entries.values() for k in e})
        headings = sorted({k[1] for e in entries.values() for k in e})
        if len(omegas) < 2:
            raise SeacraneInputError(
                f"{field}: {name!r} needs at least 2 frequencies, got {len(omegas)}"
            )
        values: dict[str, np.ndarray] = {}
        for dof in RAO_DOFS:
            if dof not in entries:
                continue
            e = entries[dof]
            arr = np.empty((len(omegas), len(headings)), dtype=complex)
            for i, w in enumerate(omegas):
                for j, b in enumerate(headings):
                    if (w, b) not in e:
                        raise SeacraneInputError(
                            f"{field}: {name!r}: incomplete grid: no row for dof {dof!r} "
                            f"at omega={w:g} rad/s, heading_deg={b:g} (every dof needs all "
                            f"{len(omegas)} frequencies × {len(headings)} headings)"
                        )
                    arr[i, j] = e[(w, b)]
            values[dof] = arr
        return cls(
            omega=np.array(omegas),
            heading=np.array(headings),
            values=values,
            speed=speed,
            heading_mode=heading_mode,
        )

    def to_csv(
        self, path: str | Path, *, form: str = "re_im", comments: Iterable[str] = ()
    ) -> None:
        """Write the table in long format (rows sorted by dof, ω, heading).

        Parameters
        ----------
        path : str or Path
            Output file.
        form : {"re_im", "amp_phase"}
            Columns ``re, im`` (exact round trip: values written with ``repr``) or
            ``amp, phase_deg``.
        comments : iterable of str
            Lines written first, each prefixed with ``# ``.
        """
        if form not in ("re_im", "amp_phase"):
            raise SeacraneInputError(f"rao.form: must be re_im or amp_phase, got {form!r}")
        buf = io.StringIO()
        for line in comments:
            buf.write(f"# {line}\n")
        writer = csv.writer(buf, lineterminator="\n")
        tail = ["re", "im"] if form == "re_im" else ["amp", "phase_deg"]
        writer.writerow(["omega", "heading_deg", "dof", *tail])
        for dof in self.dofs:
            table = self.values[dof]
            for i, w in enumerate(self.omega):
                for j, b in enumerate(self.heading):
                    v = table[i, j]
                    if form == "re_im":
                        cells = [repr(float(v.real)), repr(float(v.imag))]
                    else:
                        phase = math.degrees(math.atan2(v.imag, v.real))
                        cells = [repr(float(abs(v))), repr(phase)]
                    writer.writerow([repr(float(w)), repr(float(b)), dof, *cells])
        Path(path).write_text(buf.getvalue(), encoding="utf-8")

    @classmethod
    def from_source(
        cls,
        source: RaoSource,
        omega: Iterable[float],
        heading: Iterable[float],
        *,
        speed: float | None = None,
        heading_mode: str = "auto",
    ) -> RaoTable:
        """Tabulate any RAO source (e.g. a `ParametricHull`) on a grid ω [rad/s] × β [deg]."""
        w = np.asarray(list(omega), dtype=float)
        h = np.asarray(list(heading), dtype=float)
        ww, hh = np.meshgrid(w, h, indexing="ij")
        values = {dof: source.rao(dof, ww, hh) for dof in DOFS}
        values = {dof: v for dof, v in values.items()  # no empty surge, sway, yaw columns
                  if dof in ("heave", "roll", "pitch") or np.any(v)}  # fmt: skip
        if speed is None:
            speed = getattr(source, "speed", None)
        return cls(omega=w, heading=h, values=values, speed=speed, heading_mode=heading_mode)


def example_rao_table() -> RaoTable:
    """The synthetic example table shipped in ``seacrane/data/example_rao.csv``.

    It was tabulated from a `ParametricHull` (L = 120 m, B = 40 m, d = 5 m, C_B = 0.85,
    GM = 8 m, ζ_φ = 0.05, zero speed); it is illustrative, not data of a real MH.
    """
    resource = resources.files("seacrane").joinpath(EXAMPLE_RAO_RESOURCE)
    return RaoTable._parse(
        resource.read_text(encoding="utf-8"),
        f"seacrane/{EXAMPLE_RAO_RESOURCE}",
        speed=0.0,
        heading_mode="auto",
    )


# --------------------------------------------------------------------------- ParametricHull


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x)/x with sinc(0) = 1."""
    return np.sinc(np.asarray(x, dtype=float) / np.pi)


def _h3(x: np.ndarray) -> np.ndarray:
    """3 (sin x − x cos x)/x³: the normalised first-moment integral of a wave over a span,
    1 − x²/10 + x⁴/280 − … near 0 (series below |x| < 1e-2 to avoid cancellation)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-2
    xs = np.where(small, 1.0, x)
    exact = 3.0 * (np.sin(xs) - xs * np.cos(xs)) / xs**3
    series = 1.0 - x * x / 10.0 + x**4 / 280.0
    return np.where(small, series, exact)


@dataclass(frozen=True)
class ParametricHull:
    """Closed-form RAOs of a monohull (or barge-like MH) from its main dimensions.

    **Heave and pitch** follow Jensen, Mansour & Olsen (2004), "Estimation of ship
    motions using closed-form expressions", Ocean Engineering 31, 61–85: a homogeneously
    loaded box of length L, draught T and breadth B_b = C_B·B (the breadth that gives the
    right displacement), with sectional added mass ≈ the displaced mass and wave-radiation
    damping from the 2-D amplitude ratio A = 2 sin(k B_b α²/2) e^{−k T α²}. With
    k = ω²/g, α = ω_e/ω = 1 − Fn √(kL) cos β, k_e = |k cos β|, σ = k_e L/2,
    κ = e^{−kT} (Smith correction, depth attenuation of the incident pressure; some
    implementations write e^{−k_e T}):

        H_z = κ · sin σ/σ · N/D,      H_ψ = i·sgn(cos β) · κ · (6/L)(sin σ − σ cos σ)/σ² · N/D,
        N = 1 − kT + i A²/(k B_b α³),  D = 1 − 2kTα² + i A²/(k B_b α|α|).

    |H_z| and |H_ψ| are the published amplitudes; the phases (N/D, and the sign of the
    sin σ/σ-type integrals) follow from the same strip-theory balance
    (C − ω_e²(M + A) + iω_e B) z = κ (C − ω ω_e A + iω B) ζ. The heave natural frequency
    of this model is √(g/(2T)).

    **Roll** is a 1-DOF damped oscillator with natural frequency ω_φ = 2π/T_φ and damping
    ratio ζ_φ, excited by the effective wave slope:

        H_φ = −i · r k sin β · sin σ/σ · h3(k |sin β| B/2) · ω_φ² / (ω_φ² − ω_e² + 2iζ_φ ω_φ ω_e),

    with h3(x) = 3(sin x − x cos x)/x³ (the waterplane average of the slope across the
    beam, the same integral as in the pitch formula, so short waves do not excite roll)
    and sin σ/σ the average along the length. T_φ defaults to the IMO weather-criterion
    estimate `imo_roll_period` (2 C B/√GM); r defaults to the IMO effective wave-slope
    coefficient r = 0.73 + 0.6 OG/d, OG = KG − d (IS Code 2008, Part A 2.3.4), or 0.73
    when KG is not given. This roll model is an engineering estimate (linear, with a
    constant damping ratio); it is not the roll formula of Jensen et al.

    Limits: deep water, linear (small) motions, long-crested waves; a box hull, so bulb,
    flare, bilge keels and the beam averaging of heave/pitch excitation in beam seas are
    ignored (heave in short beam seas is over-estimated for wide hulls); the formulas are
    meant for α > 0 (they are evaluated with |α| in the damping for ω_e <= 0 in fast
    following seas, outside their validation range).

    Parameters
    ----------
    length, beam, draught : float
        L, B, d (= T) [m], > 0.
    block_coefficient : float
        C_B [-], in (0, 1].
    metacentric_height : float
        Transverse GM [m], > 0 (used for the IMO roll period).
    roll_period : float or None
        Natural roll period T_φ [s]; None uses `imo_roll_period`.
    roll_damping_ratio : float
        ζ_φ [-], in (0, 1].
    speed : float
        Forward speed U [m/s], >= 0.
    effective_slope_factor : float or None
        r [-], in (0, 2]; None uses the IMO formula (needs ``vertical_centre_of_gravity``,
        else 0.73).
    vertical_centre_of_gravity : float or None
        KG above the keel [m], >= 0; used only for the IMO r.
    gravity : float
        g [m/s²].
    """

    length: float
    beam: float
    draught: float
    block_coefficient: float
    metacentric_height: float
    roll_period: float | None = None
    roll_damping_ratio: float = 0.05
    speed: float = 0.0
    effective_slope_factor: float | None = None
    vertical_centre_of_gravity: float | None = None
    gravity: float = GRAVITY
    _roll_period: float = field(init=False, repr=False, compare=False)
    _slope: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "length", positive("hull.length", self.length, "m"))
        set_(self, "beam", positive("hull.beam", self.beam, "m"))
        set_(self, "draught", positive("hull.draught", self.draught, "m"))
        set_(
            self,
            "block_coefficient",
            in_range("hull.block_coefficient", self.block_coefficient, 0.0, 1.0, open_lo=True),
        )
        set_(
            self,
            "metacentric_height",
            positive("hull.metacentric_height", self.metacentric_height, "m"),
        )
        set_(
            self,
            "roll_damping_ratio",
            in_range("hull.roll_damping_ratio", self.roll_damping_ratio, 0.0, 1.0, open_lo=True),
        )
        set_(self, "speed", non_negative("hull.speed", self.speed, "m/s"))
        set_(self, "gravity", positive("hull.gravity", self.gravity, "m/s²"))
        if self.roll_period is None:
            period = imo_roll_period(self.beam, self.draught, self.length, self.metacentric_height)
        else:
            period = positive("hull.roll_period", self.roll_period, "s")
            set_(self, "roll_period", period)
        set_(self, "_roll_period", period)
        if self.vertical_centre_of_gravity is not None:
            set_(
                self,
                "vertical_centre_of_gravity",
                non_negative(
                    "hull.vertical_centre_of_gravity", self.vertical_centre_of_gravity, "m"
                ),
            )
        if self.effective_slope_factor is not None:
            r = in_range(
                "hull.effective_slope_factor", self.effective_slope_factor, 0.0, 2.0, open_lo=True
            )
            set_(self, "effective_slope_factor", r)
        elif self.vertical_centre_of_gravity is not None:
            og = self.vertical_centre_of_gravity - self.draught
            r = 0.73 + 0.6 * og / self.draught
            if not 0.0 < r <= 2.0:
                raise SeacraneInputError(
                    f"hull.vertical_centre_of_gravity: gives the IMO slope factor "
                    f"r = 0.73 + 0.6 (KG - d)/d = {r:.3g}, must be in (0, 2]; give "
                    f"effective_slope_factor explicitly"
                )
        else:
            r = 0.73
        set_(self, "_slope", r)

    @property
    def roll_natural_period(self) -> float:
        """Natural roll period T_φ [s] (given or IMO estimate)."""
        return self._roll_period

    @property
    def roll_natural_frequency(self) -> float:
        """ω_φ = 2π/T_φ [rad/s]."""
        return 2.0 * math.pi / self._roll_period

    @property
    def slope_factor(self) -> float:
        """Effective wave-slope factor r [-] in use."""
        return self._slope

    @property
    def heave_natural_frequency(self) -> float:
        """Heave/pitch natural frequency of the box model, √(g/(2T)) [rad/s]."""
        return math.sqrt(self.gravity / (2.0 * self.draught))

    @property
    def omega_range(self) -> None:
        """None: the closed-form RAOs are defined at every frequency."""
        return None

    def rao(self, dof: str, omega: float | np.ndarray, heading: float | np.ndarray) -> np.ndarray:
        """Complex RAO of ``dof`` at wave frequency ``omega`` [rad/s], ``heading`` [deg].

        Heave [m/m], roll and pitch [rad/m]; the broadcast shape of the inputs. At ω = 0
        the limits are returned (heave 1, roll and pitch 0). Surge, sway and yaw are zero:
        the closed forms cover the vertical-plane motions and roll only (a BEM file,
        `RaoTable.from_file`, gives all six).
        """
        _check_dof(dof)
        w, beta = np.broadcast_arrays(
            np.asarray(omega, dtype=float), np.asarray(heading, dtype=float)
        )
        if np.any(~np.isfinite(w)) or np.any(w < 0.0):
            raise SeacraneInputError("hull.omega: must be finite and >= 0 rad/s")
        if dof in ("surge", "sway", "yaw"):
            return np.zeros(w.shape, dtype=complex)
        g, L, T = self.gravity, self.length, self.draught
        cb, sb = _cosd(beta), _sind(beta)
        k = w * w / g
        alpha = 1.0 - self.speed * cb * w / g
        we = w * alpha
        sigma = 0.5 * np.abs(k * cb) * L
        length_avg = _sinc(sigma)
        if dof == "roll":
            wr, zr = self.roll_natural_frequency, self.roll_damping_ratio
            across = _h3(0.5 * k * np.abs(sb) * self.beam)
            osc = wr * wr / (wr * wr - we * we + 2j * zr * wr * we)
            return -1j * self._slope * k * sb * length_avg * across * osc
        bb = self.block_coefficient * self.beam
        amp_ratio = 2.0 * np.sin(0.5 * k * bb * alpha**2) * np.exp(-k * T * alpha**2)
        denom3 = k * bb * alpha**3
        denom2 = k * bb * alpha * np.abs(alpha)
        ok = denom3 != 0.0
        safe3 = np.where(ok, denom3, 1.0)
        safe2 = np.where(ok, denom2, 1.0)
        d3 = np.where(ok, amp_ratio**2 / safe3, 0.0)
        d2 = np.where(ok, amp_ratio**2 / safe2, 0.0)
        ratio = (1.0 - k * T + 1j * d3) / (1.0 - 2.0 * k * T * alpha**2 + 1j * d2)
        kappa = np.exp(-k * T)
        if dof == "heave":
            return kappa * length_avg * ratio
        # pitch: (6/L)(sin σ − σ cos σ)/σ² = k_e · h3(σ)
        return 1j * np.sign(cb) * kappa * np.abs(k * cb) * _h3(sigma) * ratio

    def to_table(
        self, omega: Iterable[float], heading: Iterable[float], heading_mode: str = "auto"
    ) -> RaoTable:
        """Tabulate these RAOs on ω [rad/s] × β [deg] as a `RaoTable` (speed = self.speed)."""
        return RaoTable.from_source(
            self, omega, heading, speed=self.speed, heading_mode=heading_mode
        )


# --------------------------------------------------------------------------- synthesis


@dataclass(frozen=True, kw_only=True, eq=False)
class WaveInducedMotion:
    """MH motion in all six degrees of freedom (`DOFS`) in a long-crested random sea: a
    `ShipMotion` (the motion of the RAO reference point; `seacrane.plant.ship.CraneOnDeck`
    transfers it to the crane).

    The band [ω_min, ω_max] is split into ``n_components`` equal bins of width Δω. Bin i
    gets one frequency ω_i drawn uniformly inside it and one phase ε_i uniform in
    [0, 2π) (drawn in this order, frequencies first, from ``rng``); its wave amplitude is
    a_i = √(2 S(ω_i) Δω). A response is

        x(t) = Σ_i a_i |H_x(ω_i)| cos(ω_e,i t + ε_i + ∠H_x(ω_i)),

    with ω_e,i the encounter frequency, and its derivatives are the exact term-by-term
    derivatives (−ω_e a|H| sin(·), −ω_e² a|H| cos(·)). All component arrays are fixed at
    construction, so ``kinematics(t)`` is a pure function of t: any time grid, any order,
    any chunking gives the same values at the same instants (bit for bit).

    Parameters (keyword only)
    -------------------------
    spectrum : WaveSpectrum
        The sea state (e.g. `seacrane.plant.sea.JonswapSpectrum`).
    rao : RaoSource
        RAOs (`RaoTable`, `ParametricHull`, or anything with ``rao(dof, omega, heading)``).
        If it has a ``speed`` attribute that is not None, it must equal ``speed``.
    heading : float
        Wave heading β [deg] (180 head seas, 90 beam seas).
    rng : numpy.random.Generator
        Source of the random frequencies and phases (the scenario's ``waves`` stream);
        consumed at construction, not stored.
    speed : float
        Forward speed U [m/s], >= 0.
    n_components : int
        Number of wave components (bins), 1 … 100000.
    omega_min, omega_max : float or None
        Band [rad/s]. Defaults 0.5 ω_p and 4 ω_p (0.5 % of the PM energy lies above
        4 ω_p, a negligible part below 0.5 ω_p), each intersected with the RAO source's
        ``omega_range`` when it has one. Widen the band when the RAO peaks outside it.
    gravity : float
        g [m/s²] for the encounter frequency.
    """

    spectrum: WaveSpectrum
    rao: RaoSource = field(repr=False)
    heading: float
    rng: InitVar[np.random.Generator]
    speed: float = 0.0
    n_components: int = 200
    omega_min: float | None = None
    omega_max: float | None = None
    gravity: float = GRAVITY
    frequencies: np.ndarray = field(init=False, repr=False)
    encounter_frequencies: np.ndarray = field(init=False, repr=False)
    wave_amplitudes: np.ndarray = field(init=False, repr=False)
    phases: np.ndarray = field(init=False, repr=False)
    bin_width: float = field(init=False, repr=False)
    _responses: dict = field(init=False, repr=False)
    _coef: np.ndarray = field(init=False, repr=False)

    def __post_init__(self, rng: np.random.Generator) -> None:
        set_ = object.__setattr__
        if not isinstance(self.spectrum, WaveSpectrum):
            raise SeacraneInputError(
                f"waves.spectrum: must be a wave spectrum (density, hs, tp, "
                f"peak_frequency), got {type(self.spectrum).__name__}"
            )
        if not callable(getattr(self.rao, "rao", None)):
            raise SeacraneInputError(
                f"waves.rao: must provide rao(dof, omega, heading), got {type(self.rao).__name__}"
            )
        if not isinstance(rng, np.random.Generator):
            raise SeacraneInputError(
                f"waves.rng: must be a numpy.random.Generator (the scenario's 'waves' "
                f"stream), got {type(rng).__name__}"
            )
        set_(self, "heading", finite("waves.heading", self.heading, "deg"))
        set_(self, "speed", non_negative("waves.speed", self.speed, "m/s"))
        set_(self, "gravity", positive("waves.gravity", self.gravity, "m/s²"))
        n = self.n_components
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 1 <= n <= 100_000:
            raise SeacraneInputError(
                f"waves.n_components: must be an integer in [1, 100000], got {n!r}"
            )
        n = int(n)
        set_(self, "n_components", n)
        src_speed = getattr(self.rao, "speed", None)
        if src_speed is not None and not math.isclose(
            float(src_speed), self.speed, rel_tol=1e-9, abs_tol=1e-9
        ):
            raise SeacraneInputError(
                f"waves.speed: the RAOs are for {float(src_speed):g} m/s, got "
                f"{self.speed:g} m/s; use RAOs computed at the forward speed"
            )
        lo, hi = self._band()
        set_(self, "omega_min", lo)
        set_(self, "omega_max", hi)
        dw = (hi - lo) / n
        u = rng.random(n)
        eps = 2.0 * math.pi * rng.random(n)
        w = lo + (np.arange(n) + u) * dw
        amp = np.sqrt(2.0 * np.asarray(self.spectrum.density(w), dtype=float) * dw)
        we = np.asarray(encounter_frequency(w, self.speed, self.heading, self.gravity))
        responses = {}
        for dof in DOFS:
            h = np.asarray(self.rao.rao(dof, w, self.heading), dtype=complex)
            if h.shape != w.shape or not np.all(np.isfinite(h)):
                raise SeacraneInputError(
                    f"waves.rao: rao({dof!r}, ...) must return finite values, one per "
                    f"frequency ({n}), got shape {h.shape}"
                )
            r = amp * h
            r.setflags(write=False)
            responses[dof] = r
        # per dof rows: Re, Im, ω_e·Re, ω_e·Im, ω_e²·Re, ω_e²·Im
        coef = np.empty((len(DOFS), 6, n))
        for d, dof in enumerate(DOFS):
            c, s = responses[dof].real, responses[dof].imag
            coef[d] = (c, s, we * c, we * s, we * we * c, we * we * s)
        for name, arr in (
            ("frequencies", w),
            ("encounter_frequencies", we),
            ("wave_amplitudes", amp),
            ("phases", eps),
            ("_coef", coef),
        ):
            arr = np.array(arr, dtype=float)
            arr.setflags(write=False)
            set_(self, name, arr)
        set_(self, "bin_width", dw)
        set_(self, "_responses", responses)

    def _band(self) -> tuple[float, float]:
        wp = float(self.spectrum.peak_frequency)
        rng_src = getattr(self.rao, "omega_range", None)
        if self.omega_min is None:
            lo = 0.5 * wp
            if rng_src is not None:
                lo = max(lo, float(rng_src[0]))
        else:
            lo = positive("waves.omega_min", self.omega_min, "rad/s")
        if self.omega_max is None:
            hi = 4.0 * wp
            if rng_src is not None:
                hi = min(hi, float(rng_src[1]))
        else:
            hi = positive("waves.omega_max", self.omega_max, "rad/s")
        lo = max(lo, 1e-9)
        if not hi > lo:
            raise SeacraneInputError(
                f"waves.omega_max: must be > omega_min = {lo:g} rad/s, got {hi:g} rad/s"
            )
        return lo, hi

    # -- time domain ---------------------------------------------------------------------

    def _times(self, t: float | np.ndarray) -> tuple[np.ndarray, tuple[int, ...], int]:
        """Flattened times, the original shape, and the chunk length (rows per block)."""
        tt = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(tt)):
            raise SeacraneInputError("waves.t: must be finite s, got a non-finite time")
        return tt.reshape(-1), tt.shape, max(1, _CHUNK_ELEMENTS // self.n_components)

    def kinematics(self, t: float | np.ndarray) -> ShipKinematics:
        """Heave [m], roll [rad], pitch [rad] and their exact first and second time
        derivatives at ``t`` [s]; every field has the shape of ``t`` (floats for a scalar).
        Each instant is evaluated on its own: the values do not depend on the other times
        asked for, bit for bit. A simulation samples the motion through `grid_kinematics`.
        """
        flat, shape, rows = self._times(t)
        out = np.zeros((3 * len(DOFS), flat.size))
        we, eps, coef = self.encounter_frequencies, self.phases, self._coef
        moving = [d for d in range(len(DOFS)) if np.any(coef[d, :2])]
        for start in range(0, flat.size, rows):
            stop = min(start + rows, flat.size)
            arg = np.multiply.outer(flat[start:stop], we)
            arg += eps
            cos, sin = np.cos(arg), np.sin(arg)
            for d in moving:
                c, s, wc, ws, w2c, w2s = coef[d]
                out[3 * d, start:stop] = (cos * c - sin * s).sum(axis=1)
                out[3 * d + 1, start:stop] = -(sin * wc + cos * ws).sum(axis=1)
                out[3 * d + 2, start:stop] = -(cos * w2c - sin * w2s).sum(axis=1)
        return _as_kinematics(out, shape)

    def grid_kinematics(self, t: np.ndarray) -> ShipKinematics:
        """`kinematics` on a simulation's time grid ``t`` [s], 8–12× faster: on a uniform
        grid of at least ``2 * SPECTRAL_BLOCK`` times the sums run compiled with one sine
        and cosine per component and block (`spectral_sum_uniform`), equal to
        `kinematics` within the rounding of the phases ω·t (about eps·max ω·max t of the
        amplitude: 2e-14 over a 60 s run; tested); otherwise, and without numba,
        `kinematics` itself.
        """
        flat, shape, _ = self._times(t)
        step = _uniform_step(flat) if _spectral_sum_compiled is not None else None
        if step is None:
            return self.kinematics(t)
        out = np.empty((3 * len(DOFS), flat.size))
        offsets = np.empty((2, self.n_components, SPECTRAL_BLOCK))
        phase = np.empty((2, SPECTRAL_BLOCK))
        times = np.ascontiguousarray(flat).view()
        times.flags.writeable = False  # one compiled signature, whoever made the times
        _spectral_sum_compiled(times, step, self.encounter_frequencies, self.phases,
                               self._coef, offsets, phase, out)  # fmt: skip
        return _as_kinematics(out, shape)

    def wave_elevation(self, t: float | np.ndarray) -> float | np.ndarray:
        """Wave elevation ζ(t) = Σ a_i cos(ω_e,i t + ε_i) [m] at the MH origin, as seen
        from the moving MH; the shape of ``t`` [s]."""
        flat, shape, rows = self._times(t)
        out = np.empty((1, flat.size))
        for start in range(0, flat.size, rows):
            stop = min(start + rows, flat.size)
            arg = np.multiply.outer(flat[start:stop], self.encounter_frequencies)
            arg += self.phases
            out[0, start:stop] = (np.cos(arg) * self.wave_amplitudes).sum(axis=1)
        return float(out[0, 0]) if len(shape) == 0 else out[0].reshape(shape)

    # -- statistics ----------------------------------------------------------------------

    def component_responses(self, dof: str) -> np.ndarray:
        """Complex response amplitudes a_i H(ω_i) of ``dof`` (read-only) [m or rad]."""
        return self._responses[_check_dof(dof)]

    def realised_variance(self, dof: str) -> float:
        """Σ ½ |a_i H(ω_i)|²: the variance of this realisation over a long record."""
        return float(0.5 * np.sum(np.abs(self.component_responses(dof)) ** 2))

    def _quadrature_grid(self, n: int = 16385) -> np.ndarray:
        return np.linspace(self.omega_min, self.omega_max, n)

    def variance(self, dof: str) -> float:
        """m0 = ∫ S(ω) |H(ω)|² dω over the band [ω_min, ω_max] [m² or rad²].

        The variance is independent of the frequency variable, so this wave-frequency
        integral is exact for any forward speed (no Jacobian needed).
        """
        _check_dof(dof)
        w = self._quadrature_grid()
        h = np.asarray(self.rao.rao(dof, w, self.heading), dtype=complex)
        return float(trapezoid(np.asarray(self.spectrum.density(w)) * np.abs(h) ** 2, w))

    def significant_amplitude(self, dof: str) -> float:
        """Significant amplitude 2√m0 of ``dof`` [m or rad] (half the significant
        double amplitude 4√m0), m0 from `variance` over the synthesis band."""
        return 2.0 * math.sqrt(self.variance(dof))

    def band_energy_fraction(self) -> float:
        """Fraction of the wave spectrum's m0 inside [ω_min, ω_max] [-]."""
        inside = spectral_moment(self.spectrum, 0, self.omega_min, self.omega_max)
        return inside / spectral_moment(self.spectrum, 0)

    def response_spectrum(
        self, dof: str, omega_e: float | np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Response spectrum S_R over the encounter frequency, restricted to the band.

        S_R(Ω) = Σ_j S(ω_j) |H(ω_j)|² / |dω_e/dω|(ω_j), summed over the wave frequencies
        ω_j in [ω_min, ω_max] with |ω_e(ω_j)| = Ω, dω_e/dω = 1 − 2ωU cos β/g. At zero
        speed this is S(ω)|H(ω)|². In following seas several ω map to one Ω (negative ω_e
        folded onto |ω_e|) and S_R has an integrable singularity where dω_e/dω = 0.

        Parameters
        ----------
        dof : str
            One of `DOFS`.
        omega_e : array_like or None
            Encounter frequencies Ω >= 0 [rad/s]; None gives 4097 points spanning the
            band's |ω_e|.

        Returns
        -------
        (omega_e, density) : tuple of ndarray
            Ω [rad/s] and S_R [m²·s or rad²·s].
        """
        _check_dof(dof)
        c = self.speed * float(_cosd(self.heading)) / self.gravity
        if omega_e is None:
            w = self._quadrature_grid(8193)
            ae = np.abs(w - c * w * w)
            big_omega = np.linspace(ae.min(), ae.max(), 4097)
        else:
            big_omega = np.atleast_1d(np.asarray(omega_e, dtype=float))
        total = np.zeros_like(big_omega)
        roots = []
        if c == 0.0:
            roots.append(big_omega)
        else:
            for sgn in (1.0, -1.0):
                disc = 1.0 - 4.0 * c * sgn * big_omega
                sq = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
                roots += [(1.0 - sq) / (2.0 * c), (1.0 + sq) / (2.0 * c)]
        for r in roots:
            ok = np.isfinite(r) & (r >= self.omega_min) & (r <= self.omega_max)
            rr = np.where(ok, r, self.omega_min)
            jac = np.abs(1.0 - 2.0 * c * rr)
            h = np.asarray(self.rao.rao(dof, rr, self.heading), dtype=complex)
            s = np.asarray(self.spectrum.density(rr)) * np.abs(h) ** 2
            with np.errstate(divide="ignore", invalid="ignore"):
                total += np.where(ok & (jac > 0.0), s / np.where(jac > 0, jac, 1.0), 0.0)
        return big_omega, total
