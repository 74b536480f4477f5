"""The paper's figures as PNG: positions, sway, roll and its estimate, s, κ and the force.

Plotting never computes a reported number; it only draws series of a `SimulationResult`.
Figures are written atomically (rendered to memory, then replaced).
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from seacrane.io import atomic_write_bytes  # noqa: E402
from seacrane.loop.metrics import compute_all  # noqa: E402
from seacrane.loop.result import SimulationResult  # noqa: E402

__all__ = ["criteria", "is_three_d", "scenario_figure", "three_d_figure",
           "three_d_comparison_figure",
           "comparison_figure", "roll_record_figure", "save_figure", "Envelope", "Spread"]

OKABE_ITO = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
"""Colour-blind-safe line colours (Okabe & Ito, 2008)."""


def save_figure(fig: plt.Figure, path: str | Path, dpi: int = 120) -> Path:
    """Render ``fig`` to PNG at ``path`` atomically and close it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return atomic_write_bytes(path, buf.getvalue())


def _band(ax: plt.Axes, center: float, half_width: float, label: str) -> None:
    ax.axhspan(center - half_width, center + half_width, color=BAND_COLOUR, alpha=0.15,
               label=label)


BAND_COLOUR = "#888888"
"""The criterion band's fill: a neutral grey, unlike every line colour."""

STYLES = ("-", "--", "-.", ":")
"""Line styles cycled with `OKABE_ITO`: curves stay apart in grey print too."""

WIDTHS = (2.4, 1.7, 1.4, 1.2)
"""Line widths of overlaid runs: the first widest and underneath, so that identical runs
both show (a dashed line on a solid one)."""


def criteria(result: SimulationResult) -> tuple[float, float]:
    """(payload band [m], sway band [rad]) the run's scenario is judged by
    (``[criteria]``; the paper's 0.02 m and 0.01 rad when the result does not say)."""
    meta = result.meta
    return (float(meta.get("criteria_payload_band_m", 0.02)),
            float(meta.get("criteria_sway_band_rad", 0.01)))  # fmt: skip


def _after(result: SimulationResult) -> float:
    return float(result.meta.get("band_start_s", 5.0))


def _late_peak(t: np.ndarray, series: Sequence[np.ndarray], start: float) -> float:
    """max |x| over t ≥ ``start`` of the finite values of ``series`` (0 if none)."""
    peaks = []
    for v in series:  # a run that stopped early is a prefix of the time axis
        n = min(v.size, t.size)
        keep = (t[:n] >= start) & np.isfinite(v[:n])
        if np.any(keep):
            peaks.append(float(np.max(np.abs(v[:n][keep]))))
    return max(peaks, default=0.0)


def _zoom(ax: plt.Axes, t: Sequence[float], series: Sequence[Sequence[float]], start: float,
          floor: float, unit: str = "") -> None:  # fmt: skip
    """y-limits that show ``series`` for t ≥ ``start`` (not the transient), at least
    ±``floor``; an early peak beyond them is named in a corner note (off-scale)."""
    tt = np.asarray(t, dtype=float)
    arrays = [np.asarray(v, dtype=float) for v in series]
    peak = max(_late_peak(tt, arrays, start), floor)
    ax.set_ylim(-1.2 * peak, 1.2 * peak)
    early = _late_peak(tt, arrays, -np.inf)
    if early > 1.2 * peak:
        peak_text = _si(early, unit.strip()) if unit.strip() else f"{early:.3g}"
        ax.text(0.99, 0.03, f"off-scale before t = {start:g} s: peak {peak_text}",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="0.35")
    ax.axvline(start, color="0.55", lw=0.8, ls=":")


def _moving(values: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(moving mean, 10th and 90th percentiles) over a centred window of ``window``
    samples: what a chattering signal does, without its extremes."""
    from numpy.lib.stride_tricks import sliding_window_view

    if values.size == 0:
        return values.copy(), values.copy(), values.copy()
    w = max(1, min(int(window), values.size))
    pad = np.pad(values, (w // 2, w - 1 - w // 2), mode="edge")
    view = sliding_window_view(pad, w)
    low, high = np.percentile(view, [10.0, 90.0], axis=1)
    return view.mean(axis=1), low, high


def _legend(ax: plt.Axes) -> None:
    """The legend outside the axes, to the right: never on the data."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                  frameon=False)


def _moves(values: np.ndarray) -> bool:
    return bool(np.any(np.isfinite(values)) and np.nanmax(np.abs(values)) > 0.0)


SPREAD_SIGNALS = ("payload_error_x", "payload_error_y", "payload_radius", "sway_theta",
                  "sway_delta", "clearance")
"""The quantities an `Envelope` follows over the realisations of a multi-seed claim: the
payload error along X and Y and its horizontal radius [m], the sways θ and δ [rad] and, in
a landing, the payload's height above the deck Z_p − Z_deck [m]."""


def _quantity(result: SimulationResult, name: str) -> np.ndarray | None:
    """One of `SPREAD_SIGNALS` of ``result`` (None: the run does not have it)."""
    sig = result.signals
    ex = (sig["payload_x"] - float(result.meta.get("target_payload_x_m", 0.0))
          if "payload_x" in sig else None)  # fmt: skip
    ey = sig["payload_y"] - result.target_payload_y if "payload_y" in sig else None
    if name == "payload_error_x":
        return ex
    if name == "payload_error_y":
        return ey
    if name == "payload_radius":
        return None if ex is None or ey is None else np.hypot(ex, ey)
    if name == "clearance":
        gap = _clearance(result)
        return None if gap is None else gap[0]
    return sig.get(name)


@dataclass(frozen=True)
class Spread:
    """What the run of a figure is one of: the min–max envelope over the realisations of a
    multi-seed claim (seeds, or deck phases of a landing), drawn as a shaded band behind
    the run's own curves.

    Parameters
    ----------
    label : str
        The realisations, short (for legends), e.g. ``"seeds 0–19"``.
    own : str
        Which realisation the figure's curves are, e.g. ``"seed 7"``.
    detail : str
        How the realisations were drawn, for the title (may be empty).
    time : numpy.ndarray
        Time axis of the envelope [s] (the longest realisation's).
    low, high : dict
        ``{quantity: min, max over the realisations}`` of `SPREAD_SIGNALS` (NaN where no
        realisation reaches that time).
    touchdowns : tuple of (float, float)
        (time [s], relative vertical velocity [m/s]) of each realisation's touchdown.
    count : int
        Number of realisations.
    """

    label: str
    own: str
    time: np.ndarray
    detail: str = ""
    low: dict = field(default_factory=dict)
    high: dict = field(default_factory=dict)
    touchdowns: tuple = ()
    count: int = 0

    def band(self, name: str) -> tuple[np.ndarray, np.ndarray] | None:
        """(min, max) of ``name`` over the realisations, or None."""
        if name not in self.low:
            return None
        return self.low[name], self.high[name]

    @property
    def caption(self) -> str:
        """What the figure shows, for its title."""
        how = f": {self.detail}" if self.detail else ""
        return f"curves: {self.own}; shaded: min–max over {self.label}{how}"


class Envelope:
    """Accumulates a `Spread` run by run (min and max per sample of `SPREAD_SIGNALS`), so
    that an ensemble keeps two series per quantity, not every run.

    Parameters
    ----------
    label, own, detail : str
        As in `Spread`.
    """

    def __init__(self, label: str, own: str, detail: str = "") -> None:
        self.label, self.own, self.detail = label, own, detail
        self.time = np.zeros(0)
        self.low: dict[str, np.ndarray] = {}
        self.high: dict[str, np.ndarray] = {}
        self.touchdowns: list[tuple[float, float]] = []
        self.count = 0

    def add(self, result: SimulationResult, touchdown: tuple[float, float] | None = None,
            ) -> None:  # fmt: skip
        """Add one realisation (its series; ``touchdown``: its touchdown time [s] and
        relative vertical velocity [m/s], when it has one)."""
        t = np.asarray(result.time, dtype=float)
        if t.size > self.time.size:
            grow = t.size - self.time.size
            self.time = t.copy()
            for store in (self.low, self.high):
                for name, v in store.items():
                    store[name] = np.concatenate([v, np.full(grow, np.nan)])
        n = self.time.size
        for name in SPREAD_SIGNALS:
            v = _quantity(result, name)
            if v is None:
                continue
            pad = np.full(n, np.nan)
            pad[:min(v.size, n)] = np.asarray(v, dtype=float)[:n]
            self.low[name] = np.fmin(self.low.get(name, pad), pad)
            self.high[name] = np.fmax(self.high.get(name, pad), pad)
        if touchdown is not None and all(math.isfinite(x) for x in touchdown):
            self.touchdowns.append((float(touchdown[0]), float(touchdown[1])))
        self.count += 1

    def spread(self) -> Spread:
        """The envelope so far."""
        return Spread(self.label, self.own, self.time, self.detail, dict(self.low),
                      dict(self.high), tuple(self.touchdowns), self.count)  # fmt: skip


def _shade(ax: plt.Axes, spread: Spread | None, name: str, colour: str, what: str,
           gid: str | None = None) -> list[np.ndarray]:  # fmt: skip
    """Shade ``spread``'s band of ``name`` on ``ax``; its (min, max) series (for the zoom),
    or [] without one."""
    band = None if spread is None else spread.band(name)
    if band is None:
        return []
    low, high = band
    n = min(spread.time.size, low.size)
    ax.fill_between(spread.time[:n], low[:n], high[:n], color=colour, alpha=0.2, lw=0,
                    zorder=0, gid=gid,
                    label=f"{what}: min–max over {spread.label}")
    return [low[:n], high[:n]]


def _wrap(text: str, width: int = 120) -> str:
    """``text`` wrapped for a figure title."""
    import textwrap

    return textwrap.fill(text, width)


def _clearance(result: SimulationResult) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """A landing's (Z_p − Z_deck [m], its plan Z_d − Z_deck,rest [m], its rate
    Ż_p − Ż_deck [m/s]); None for a run without a deck."""
    sig = result.signals
    if "deck_z" not in sig or "payload_z" not in sig or sig["deck_z"].size == 0 or not np.all(
            np.isfinite(sig["deck_z"])):  # fmt: skip
        return None
    gap = sig["payload_z"] - sig["deck_z"]
    rest = float(result.meta.get("deck_z_m", math.nan))
    plan = (sig["payload_z_ref"] - rest if "payload_z_ref" in sig and math.isfinite(rest)
            else np.full(gap.size, np.nan))  # fmt: skip
    rate = (sig["payload_z_dot"] - sig["deck_z_dot"]
            if "payload_z_dot" in sig and "deck_z_dot" in sig else np.full(gap.size, np.nan))
    return gap, plan, rate


def _touchdown(result: SimulationResult) -> tuple[float, float, float] | None:
    """(time [s], relative vertical velocity [m/s], offset [m]) of the run's touchdown as
    `seacrane.loop.metrics` reports it; None without one."""
    if _clearance(result) is None or result.time.size == 0:
        return None
    m = compute_all(result)
    td = (m["touchdown_time_s"], m["touchdown_velocity_m_per_s"], m["touchdown_offset_m"])
    return td if math.isfinite(td[0]) else None


def _si(value: float, unit: str) -> str:
    """``value`` with an SI prefix: 3.16e6 N → "3.16 MN"."""
    for factor, prefix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(value) >= factor:
            return f"{value / factor:.3g} {prefix}{unit}"
    return f"{value:.3g} {unit}"


def _force_note(ax: plt.Axes, result: SimulationResult, gantry: bool) -> None:
    """Name the peak drive force(s) with the acceleration they mean for the axis' mass
    (trolley: f_y / m_t; gantry: f_x / (m_g + m_t)) in g, and whether a force limit was set
    (without one the drive is ideal: no actuator limit is modelled)."""
    meta = result.meta
    m_t = float(meta.get("trolley_mass_kg", math.nan))
    g = float(meta.get("gravity_m_per_s2", 9.81))
    if not math.isfinite(m_t) or m_t <= 0.0 or "force" not in result.signals:
        return
    parts = []
    axes = [("f_y", "force", m_t, "m_t", "force_limit_N")]
    if gantry and "force_x" in result.signals:
        m_g = float(meta.get("gantry_mass_kg", math.nan))
        if math.isfinite(m_g):
            axes.append(("f_x", "force_x", m_g + m_t, "m_g + m_t", "gantry_force_limit_N"))
    limits = []
    for sym, name, mass, mass_name, limit in axes:
        v = np.asarray(result[name], dtype=float)
        v = v[np.isfinite(v)]
        if v.size == 0:
            continue
        peak = float(np.max(np.abs(v)))
        if peak == 0.0 and sym == "f_x":
            continue  # a gantry held
        kg = f"{mass:.3g} kg" if mass < 1e3 else f"{mass / 1e3:.3g} t"
        parts.append(f"peak |{sym}| {_si(peak, 'N')} ≈ {peak / mass / g:.2g} g × {mass_name} "
                     f"({kg})")
        limits.append(f"{sym} ≤ {_si(float(meta[limit]), 'N')}" if limit in meta else None)
    if not parts:
        return
    if "voltage" in result.signals:  # the rig's DC-motor drive
        tail = "the rig's DC-motor drive: its voltage clipped to the supply limit"
    elif all(x is None for x in limits) and not meta.get("drive_limits"):
        tail = "no force limit set: an ideal drive (actuator limits not modelled)"
    elif all(x is None for x in limits):
        kinds: dict[str, list[str]] = {}
        for item in str(meta["drive_limits"]).split(", "):  # e.g. "trolley_speed_max"
            axis, _, rest = item.partition("_")
            kinds.setdefault(axis, []).append(rest.removesuffix("_max"))
        tail = "no force limit; drive limits: " + ", ".join(
            f"{axis} {'/'.join(k)}" for axis, k in kinds.items())
    else:
        tail = "limit: " + ", ".join(x for x in limits if x is not None)
    ax.text(0.01, 0.97, "\n".join([*parts, tail]), transform=ax.transAxes, ha="left",
            va="top", fontsize=6.5, color="0.3",
            bbox={"facecolor": "white", "alpha": 0.75, "lw": 0, "pad": 1.5})


def _ship_motion(ax: plt.Axes, result: SimulationResult) -> plt.Axes:
    """Roll and pitch [mrad] on ``ax``, the heave [m] on a twin axis on the right (one
    unit per axis); returns the twin."""
    t = result.time
    col = OKABE_ITO
    ax.plot(t, 1e3 * result["ship_roll"], color=col[0], label="roll φ [mrad]")
    ax.plot(t, 1e3 * result["ship_pitch"], color=col[1], ls="--", label="pitch ψ [mrad]")
    ax.set_ylabel("roll, pitch [mrad]")
    twin = ax.twinx()
    twin.plot(t, result["ship_heave"], color=col[2], ls=":", lw=1.5, label="heave z [m] (right)")
    twin.set_ylabel("heave z [m]", color=col[2])
    twin.tick_params(axis="y", colors=col[2])
    for a in (ax, twin):  # both axes symmetric about 0: their zero lines coincide
        lo, hi = a.get_ylim()
        half = max(abs(lo), abs(hi)) or 1.0
        a.set_ylim(-half, half)
    return twin


def _twin_legend(ax: plt.Axes, twin: plt.Axes) -> None:
    """One legend for ``ax`` and its twin, right of the twin's tick labels."""
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = twin.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper left", bbox_to_anchor=(1.17, 1.0),
              borderaxespad=0.0, frameon=False)


def _panels(count: int, width: float = 14.0, height: float = 2.35) -> tuple[plt.Figure, list]:
    """A figure of ``count`` panels in two columns sharing the time axis (no empty panel:
    an odd count spans the last one over both columns)."""
    rows = (count + 1) // 2
    fig = plt.figure(figsize=(width, height * rows + 0.8))
    grid = fig.add_gridspec(rows, 2)
    axes = []
    for i in range(count):
        r, c = divmod(i, 2)
        span = grid[r, :] if (i == count - 1 and count % 2) else grid[r, c]
        axes.append(fig.add_subplot(span, sharex=axes[0] if axes else None))
    return fig, axes


def _finish(fig: plt.Figure, axes: Sequence[plt.Axes], result: SimulationResult | None,
            title: str) -> plt.Figure:  # fmt: skip
    for ax in axes:
        ax.grid(alpha=0.3)
        _legend(ax)
    for ax in axes:
        ax.ticklabel_format(axis="y", useOffset=False)
        if ax.get_subplotspec().is_last_row():
            ax.set_xlabel("time [s]")
        else:
            ax.tick_params(labelbottom=False)
    if result is not None and result.status != "ok":
        fig.text(0.5, 0.003, f"DIVERGED: {result.message}", ha="center", color="#D55E00")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def is_three_d(result: SimulationResult) -> bool:
    """Whether ``result`` is a 3-D run: its gantry or rope moves, it has out-of-plane sway,
    the ship pitches or heaves, or there is a landing deck."""
    sig = result.signals

    def moves(name: str) -> bool:
        return name in sig and sig[name].size > 0 and _moves(sig[name] - sig[name][0])

    return (any(moves(n) for n in ("gantry_x", "rope_length", "sway_delta", "ship_pitch",
                                    "ship_heave"))
            or _clearance(result) is not None)  # fmt: skip


def scenario_figure(result: SimulationResult, title: str = "",
                    spread: Spread | None = None) -> plt.Figure:  # fmt: skip
    """The panels of one planar run, with the scenario's bands (`criteria`):
    trolley and payload position; the payload error Y_p − Y_d and the sway θ, zoomed to the
    window after ``band_start``; the roll, its measurement and estimate, and the estimation
    error (where the ship moves); the sliding function s and the force, zoomed past the
    t = 0 transient, its peak named with the trolley acceleration it means; the gain κ as
    its moving mean and envelope over the raw trace. A 3-D run (`is_three_d`) gets
    `three_d_figure` instead.

    Parameters
    ----------
    result : SimulationResult
        The run.
    title : str
        Figure title (default: the scenario id).
    spread : Spread, optional
        The run's ensemble (the seeds of a multi-seed claim): the min–max envelope of the
        payload error and the sway is shaded behind the curves, and the title says which
        seed the curves are.
    """
    if is_three_d(result):
        return three_d_figure(result, title, spread=spread)
    t = result.time
    start = _after(result)
    band_m, band_rad = criteria(result)
    col = OKABE_ITO
    rolls = _moves(result["ship_roll"])
    fig, axes = _panels(8 if rolls else 6)
    it = iter(axes)
    yd = result.target_payload_y

    a = next(it)
    a.plot(t, result["trolley_y"], color=col[0], label="trolley y (MH frame)")
    a.plot(t, result["trolley_y_ref"], color=col[4], ls="--", lw=1, label="reference $y_d$")
    a.plot(t, result["payload_y"], color=col[1], ls="-.", label="payload $Y_p$")
    a.axhline(yd, color="0.4", lw=0.8, ls=":", label=f"target $Y_d$ = {yd:g} m")
    a.set_ylabel("position [m]")
    a.set_title("(a) trolley and payload position", fontsize=10)

    b = next(it)
    extra = _shade(b, spread, "payload_error_y", col[1], "$Y_p - Y_d$")
    b.plot(t, result["payload_y"] - yd, color=col[1], label="$Y_p - Y_d$")
    _band(b, 0.0, band_m, f"criterion ±{band_m:g} m")
    _zoom(b, t, [result["payload_y"] - yd, *extra], start, band_m, " m")
    b.set_ylabel("payload error [m]")
    b.set_title(f"(b) payload error, zoomed to t ≥ {start:g} s", fontsize=10)

    c = next(it)
    extra = _shade(c, spread, "sway_theta", col[0], "θ")
    c.plot(t, result["sway_theta"], color=col[0], label="θ (absolute)")
    _band(c, 0.0, band_rad, f"criterion ±{band_rad:g} rad")
    _zoom(c, t, [result["sway_theta"], *extra], start, band_rad, " rad")
    c.set_ylabel("sway θ [rad]")
    c.set_title(f"(c) sway angle, zoomed to t ≥ {start:g} s", fontsize=10)

    if rolls:
        d = next(it)
        d.plot(t, result["ship_roll_measured"], color="0.75", lw=0.7, label="measured")
        d.plot(t, result["ship_roll"], color=col[0], label="true φ")
        d.plot(t, result["ship_roll_hat"], color=col[1], ls="--", label="Kalman $\\hat\\phi$")
        d.set_ylabel("roll φ [rad]")
        d.set_title("(d) MH roll, its measurement and estimate", fontsize=10)
        e = next(it)
        err = result["ship_roll_hat"] - result["ship_roll"]
        e.plot(t, err, color=col[1], label="$\\hat\\phi - \\phi$")
        _zoom(e, t, [err], min(1.0, start), 1e-6, " rad")
        e.set_ylabel("estimation error [rad]")
        e.set_title("(e) roll estimation error (prediction included)", fontsize=10)

    f = next(it)
    f.plot(t, result["sliding"], color=col[0], label="s")
    f.axhline(0.0, color="0.4", lw=0.6)
    _zoom(f, t, [result["sliding"]], start, 1e-4, " m/s")
    f.set_ylabel("sliding function s [m/s]")
    f.set_title("(f) sliding function, past the transfer", fontsize=10)

    g = next(it)
    gain = np.asarray(result["gain"], dtype=float)
    ts = float(result.meta.get("control_period_s", t[1] - t[0] if t.size > 1 else 0.01))
    mean, low, high = _moving(np.nan_to_num(gain, nan=0.0), round(0.25 / ts))
    g.plot(t, gain, color="0.8", lw=0.3, label="κ, raw", zorder=1)
    g.fill_between(t, low, high, color=col[5], alpha=0.45, lw=0, zorder=2,
                   label="0.25 s, 10–90 %")  # fmt: skip
    g.plot(t, mean, color=col[0], lw=1.6, label="0.25 s moving mean", zorder=3)
    g.set_ylabel("gain κ [m/s²]")
    g.set_title("(g) switching gain", fontsize=10)

    h = next(it)
    h.plot(t, result["force_command"], color=col[1], lw=0.5, alpha=0.6, label="command",
           zorder=1)  # fmt: skip
    h.plot(t, result["force"], color=col[0], lw=1.0, label="applied f", zorder=2)
    _zoom(h, t, [result["force"]], start, 0.5, " N")
    _force_note(h, result, gantry=False)
    h.set_ylabel("trolley force [N]")
    h.set_title("(h) control force, past the transfer", fontsize=10)
    for i, ax in enumerate(axes):  # letters in drawing order
        ax.set_title("(" + "abcdefgh"[i] + ")" + ax.get_title()[3:], fontsize=10)
    head = title or result.scenario_id
    return _finish(fig, axes, result,
                   head if spread is None else f"{head}\n{_wrap(spread.caption)}")


def comparison_figure(
    results: Sequence[SimulationResult],
    labels: Sequence[str],
    title: str = "",
    ylim: float | None = None,
) -> plt.Figure:
    """Several runs of one scenario overlaid: the payload error (full transfer, and zoomed
    to the criterion band after ``band_start``), the sway zoomed the same way, and the
    trolley force past the transfer. Each run has its own colour, dash and width: the first
    widest and underneath, so that a later run on the same curve shows on top of it.

    Parameters
    ----------
    results, labels : sequence
        The runs and their legend labels.
    title : str
        Figure title: name the comparison (controllers, scenario, seed).
    ylim : float, optional
        Half-range of the full payload-error axis [m] (default: the run's range).
    """
    band_m, band_rad = criteria(results[0])
    start = _after(results[0])
    fig, axes = _panels(4, height=2.7)
    a, b, c, d = axes

    def style(i: int) -> dict:
        return {"color": OKABE_ITO[i % len(OKABE_ITO)], "ls": STYLES[i % len(STYLES)],
                "lw": WIDTHS[min(i, len(WIDTHS) - 1)], "zorder": 2 + i}  # fmt: skip

    errors = [r["payload_y"] - r.target_payload_y for r in results]
    for i, (res, label) in enumerate(zip(results, labels, strict=True)):
        a.plot(res.time, errors[i], label=label, **style(i))
        b.plot(res.time, errors[i], label=label, **style(i))
        c.plot(res.time, res["sway_theta"], label=label, **style(i))
        d.plot(res.time, res["force"], label=label, **style(i))
    t = max((r.time for r in results), key=len)
    if ylim is not None:
        a.set_ylim(-ylim, ylim)
    a.set_ylabel("payload error [m]")
    a.set_title("(a) payload error $Y_p - Y_d$, whole run", fontsize=10)
    _band(b, 0.0, band_m, f"criterion ±{band_m:g} m")
    _zoom(b, t, errors, start, band_m, " m")
    b.set_ylabel("payload error [m]")
    b.set_title(f"(b) payload error, zoomed to t ≥ {start:g} s", fontsize=10)
    _band(c, 0.0, band_rad, f"criterion ±{band_rad:g} rad")
    _zoom(c, t, [r["sway_theta"] for r in results], start, band_rad, " rad")
    c.set_ylabel("sway θ [rad]")
    c.set_title(f"(c) sway, zoomed to t ≥ {start:g} s", fontsize=10)
    _zoom(d, t, [r["force"] for r in results], start, 0.5, " N")
    d.set_ylabel("trolley force [N]")
    d.set_title("(d) trolley force, past the transfer", fontsize=10)
    from matplotlib.patches import Patch

    for ax in axes:
        ax.grid(alpha=0.3)
    c.set_xlabel("time [s]")
    d.set_xlabel("time [s]")
    handles, names = d.get_legend_handles_labels()
    handles.append(Patch(color=BAND_COLOUR, alpha=0.15))
    names.append(f"criterion: ±{band_m:g} m, ±{band_rad:g} rad")
    fig.suptitle(title)
    fig.tight_layout()
    fig.legend(handles, names, fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 0.95),
               frameon=False)
    return fig


def roll_record_figure(result: SimulationResult) -> plt.Figure:
    """The platform's roll record and what the IMU reported (the paper's Fig. 9(b))."""
    fig, ax = plt.subplots(figsize=(9, 3.5))
    t = result.time
    ax.plot(t, result["ship_roll_measured"], color="0.6", lw=0.7, label="IMU measurement")
    ax.plot(t, result["ship_roll"], label="platform roll φ")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("roll φ [rad]")
    ax.grid(alpha=0.3)
    _legend(ax)
    ax.set_title(f"{result.scenario_id}: roll record replayed by the platform")
    fig.tight_layout()
    return fig


def three_d_figure(result: SimulationResult, title: str = "", band_m: float | None = None,
                   band_rad: float | None = None,
                   spread: Spread | None = None) -> plt.Figure:  # fmt: skip
    """The panels of a 3-D run: (a) the payload error along X and Y and its horizontal
    radius in the reference frame, (b) the sways θ and δ, both zoomed to the window after
    ``band_start`` with the bands (``band_m`` [m], ``band_rad`` [rad]; default the
    scenario's `criteria`); then, in a landing, (c) the payload's height above the moving
    deck Z_p − Z_deck against its plan, (d) its rate with the touchdown marked by its
    relative velocity (the value the landing claims judge), (e) the rope length and its
    plan; otherwise (c) the rope length and its plan, or the trolley and gantry positions
    where the rope is constant; then the rope tension against the static m_p g, the
    ship's roll and pitch [mrad] with its heave [m] on a second axis, and the trolley and
    gantry forces, their peaks named with the acceleration they mean in g.

    Parameters
    ----------
    result : SimulationResult
        The run.
    title : str
        Figure title (default: the scenario id).
    band_m, band_rad : float, optional
        The bands [m], [rad].
    spread : Spread, optional
        The run's ensemble (the seeds or deck phases of a multi-seed claim): its min–max
        envelope is shaded behind the curves, its touchdowns marked, and the title says
        which realisation the curves are.
    """
    t = result.time
    start = _after(result)
    own_m, own_rad = criteria(result)
    band_m = own_m if band_m is None else band_m
    band_rad = own_rad if band_rad is None else band_rad
    col = OKABE_ITO
    landing = _clearance(result)
    rows = 4 if landing is not None else 3
    fig, grid = plt.subplots(rows, 2, figsize=(12.5, 2.85 * rows), sharex=True)
    axes = list(grid.flat)
    it = iter(axes)
    legends: list[tuple[plt.Axes, plt.Axes | None]] = []

    a = next(it)
    ex = _quantity(result, "payload_error_x")
    ey = _quantity(result, "payload_error_y")
    extra = _shade(a, spread, "payload_radius", col[2], "radius")
    a.plot(t, ex, color=col[0], label="$X_p - X_d$")
    a.plot(t, ey, color=col[1], ls="--", label="$Y_p - Y_d$")
    a.plot(t, np.hypot(ex, ey), color=col[2], ls=":", lw=1.5, label="radius")
    _band(a, 0.0, band_m, f"±{band_m:g} m")
    _zoom(a, t, [ex, ey, *extra], start, band_m, " m")
    a.set_ylabel("payload error [m]")
    a.set_title(f"payload error, reference frame (zoomed to t ≥ {start:g} s)")

    b = next(it)
    extra = _shade(b, spread, "sway_delta", col[1], "δ")
    b.plot(t, result["sway_theta"], color=col[0], label="θ (trolley plane)")
    b.plot(t, result["sway_delta"], color=col[1], ls="--", label="δ (out of plane)")
    _band(b, 0.0, band_rad, f"±{band_rad:g} rad")
    _zoom(b, t, [result["sway_theta"], result["sway_delta"], *extra], start, band_rad, " rad")
    b.set_ylabel("sway [rad]")
    b.set_title(f"sway angles (zoomed to t ≥ {start:g} s)")
    legends += [(a, None), (b, None)]

    if landing is not None:
        gap, plan, rate = landing
        touchdown = _touchdown(result)
        c = next(it)
        _shade(c, spread, "clearance", col[0], "$Z_p - Z_{deck}$")
        c.plot(t, gap, color=col[0], label="$Z_p - Z_{deck}$")
        if np.any(np.isfinite(plan)):
            c.plot(t, plan, color=col[4], ls="--", lw=1,
                   label="plan $Z_d - Z_{deck,rest}$")  # fmt: skip
        c.axhline(0.0, color="0.3", lw=0.8, label="deck")
        c.set_ylabel("height above deck [m]")
        c.set_title("payload height above the moving deck")
        d = next(it)
        d.plot(t, rate, color=col[0], label="$\\dot Z_p - \\dot Z_{deck}$")
        d.axhline(0.0, color="0.3", lw=0.6)
        if spread is not None and spread.touchdowns:
            tt, vv = zip(*spread.touchdowns, strict=True)
            d.plot(tt, vv, ls="none", marker="x", ms=4, color="0.45",
                   label=f"touchdowns over {spread.label}")  # fmt: skip
        if touchdown is not None:
            t_td, v_td, off = touchdown
            for ax, y in ((c, 0.0), (d, v_td)):
                ax.plot([t_td], [y], ls="none", marker="v", ms=8, color=col[1], zorder=5,
                        label="touchdown" if ax is c else f"touchdown: {v_td:+.3g} m/s")
            d.text(0.02, 0.96, f"touchdown at t = {t_td:.2f} s: v = {v_td:+.3g} m/s, "
                   f"offset {1e3 * off:.1f} mm", transform=d.transAxes, ha="left",
                   va="top", fontsize=7, color=col[1], zorder=7,
                   bbox={"facecolor": "white", "alpha": 0.8, "lw": 0, "pad": 1.5})
            c.set_title(f"payload height above the moving deck — landed at t = {t_td:.2f} s")
        else:
            c.set_title("payload height above the moving deck — no touchdown")
        late = [rate] + [np.array([v for _, v in spread.touchdowns])] if (
            spread is not None and spread.touchdowns) else [rate]  # fmt: skip
        _zoom(d, t, late, min(start, t[-1] if t.size else start), 0.01, " m/s")
        d.set_ylabel("relative vertical velocity [m/s]")
        d.set_title("closing speed (< 0: closing), touchdown marked")
        e = next(it)
        _rope(e, result)
        legends += [(c, None), (d, None), (e, None)]
    else:
        c = next(it)
        if np.ptp(result["rope_length"]) == 0.0 if t.size else True:  # no hoisting
            c.plot(t, result["trolley_y"], color=col[0], label="trolley y")
            c.plot(t, result["trolley_y_ref"], color=col[0], ls=":", lw=1, label="$y_d$")
            c.plot(t, result["gantry_x"], color=col[1], ls="--", label="gantry x")
            c.plot(t, result["gantry_x_ref"], color=col[1], ls=":", lw=1, label="$x_d$")
            c.set_ylabel("axis position [m]")
            c.set_title("trolley and gantry positions (rope length constant)")
        else:
            _rope(c, result)
        legends.append((c, None))

    f = next(it)
    f.plot(t, result["rope_tension"], color=col[0], label="tension T")
    static = float(result.meta.get("static_tension_N", float("nan")))
    if np.isfinite(static):
        f.axhline(static, color="0.4", ls=":", label="static $m_p g$")
    f.set_ylabel("rope tension [N]")
    f.set_title("rope tension")
    legends.append((f, None))

    g = next(it)
    legends.append((g, _ship_motion(g, result)))
    g.set_title("ship motion: roll and pitch [mrad], heave [m] (right axis)")

    h = next(it)
    h.plot(t, result["force"], color=col[0], label="trolley $f_y$")
    h.plot(t, result["force_x"], color=col[1], ls="--", label="gantry $f_x$")
    _zoom(h, t, [result["force"], result["force_x"]], start, 1.0, " N")
    _force_note(h, result, gantry=True)
    h.set_ylabel("force [N]")
    h.set_title(f"drive forces, zoomed to t ≥ {start:g} s")
    for i, ax in enumerate(axes):
        ax.set_title(f"({'abcdefgh'[i]}) {ax.get_title()}", fontsize=10)
        ax.grid(alpha=0.3)
    for ax in grid[-1]:
        ax.set_xlabel("time [s]")
    legends.append((h, None))
    for ax, twin in legends:
        if twin is None:
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
        else:
            _twin_legend(ax, twin)
    if result.status != "ok":
        fig.text(0.5, 0.005, f"DIVERGED: {result.message}", ha="center", color="red")
    head = title or result.scenario_id
    fig.suptitle(head if spread is None else f"{head}\n{_wrap(spread.caption)}")
    fig.tight_layout()
    return fig


def _rope(ax: plt.Axes, result: SimulationResult) -> None:
    """The rope length and the profile's plan l_ref = h − Z_d (before compensation)."""
    t = result.time
    ax.plot(t, result["rope_length"], color=OKABE_ITO[0], label="rope l")
    if "payload_z_ref" in result.signals and t.size:
        h = float(result.meta.get("crane_height_m", float(result.meta.get(
            "target_payload_z_m", 0.0)) + float(result["rope_length"][0])))  # fmt: skip
        ax.plot(t, h - result["payload_z_ref"], color=OKABE_ITO[1], ls="--", lw=1,
                label="planned $l_{ref}$")
    ax.set_ylabel("rope length [m]")
    ax.set_title("hoist: rope length and its plan")


def three_d_comparison_figure(results: Sequence[SimulationResult], labels: Sequence[str],
                              title: str = "", band_m: float | None = None,
                              band_rad: float | None = None,
                              spreads: Sequence[Spread | None] | None = None,
                              ) -> plt.Figure:  # fmt: skip
    """Planar and 3-D side by side, in two columns: the out-of-plane sway δ and the
    horizontal payload error radius of each run, the whole run above and zoomed below
    (default bands: the first run's `criteria`). The zoomed panels' y-range is set by the
    runs that stay within a few bands after ``band_start``; a run far beyond is left out
    there and named with its peak (it is in full above). Where no run has any δ (a
    landing with no out-of-plane excitation) the first column shows what differs instead:
    the payload's height above the moving deck and its rate, the touchdowns marked.

    Parameters
    ----------
    results, labels : sequence
        The runs and their legend labels.
    title : str
        Figure title.
    band_m, band_rad : float, optional
        The bands [m], [rad].
    spreads : sequence of Spread or None, optional
        Each run's ensemble (`Spread`), shaded behind its curves; the title says which
        realisation the curves are.
    """
    own_m, own_rad = criteria(results[0])
    band_m = own_m if band_m is None else band_m
    band_rad = own_rad if band_rad is None else band_rad
    spreads = list(spreads) if spreads is not None else [None] * len(results)
    start = _after(results[0])
    landing = all(_clearance(r) is not None for r in results) and not any(
        _moves(np.asarray(r["sway_delta"], dtype=float)) for r in results)

    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    styles = ("-", "--", ":", "-.")
    left: list[np.ndarray] = []
    right: list[np.ndarray] = []
    for i, (res, label, spread) in enumerate(zip(results, labels, spreads, strict=True)):
        colour = OKABE_ITO[i % len(OKABE_ITO)]
        kw = {"color": colour, "ls": styles[i % 4], "label": label, "zorder": 2 + i,
              "gid": f"run{i}"}
        radius = _quantity(res, "payload_radius")
        right.append(radius)
        for row in (0, 1):
            _shade(axes[row, 1], spread, "payload_radius", colour, "radius", f"run{i}")
            axes[row, 1].plot(res.time, radius, **kw)
        if landing:
            gap, _, rate = _clearance(res)
            left.append(rate)
            _shade(axes[0, 0], spread, "clearance", colour, "height")
            axes[0, 0].plot(res.time, gap, **kw)
            axes[1, 0].plot(res.time, rate, **kw)
            td = _touchdown(res)
            if spread is not None and spread.touchdowns:
                tt, vv = zip(*spread.touchdowns, strict=True)
                axes[1, 0].plot(tt, vv, ls="none", marker="x", ms=4, color=colour, alpha=0.6,
                                label=f"touchdowns over {spread.label}")  # fmt: skip
            if td is not None:
                axes[0, 0].plot([td[0]], [0.0], ls="none", marker="v", ms=8, color=colour,
                                zorder=6)  # fmt: skip
                axes[1, 0].plot([td[0]], [td[1]], ls="none", marker="v", ms=8, color=colour,
                                zorder=6, label=f"touchdown: {td[1]:+.3g} m/s")  # fmt: skip
        else:
            delta = np.asarray(res["sway_delta"], dtype=float)
            left.append(delta)
            for row in (0, 1):
                _shade(axes[row, 0], spread, "sway_delta", colour, "δ", f"run{i}")
                axes[row, 0].plot(res.time, delta, **kw)
    t = max((r.time for r in results), key=len)
    if landing:
        axes[0, 0].axhline(0.0, color="0.3", lw=0.8)
        axes[0, 0].set_title("payload height above the moving deck $Z_p - Z_{deck}$ [m]",
                             fontsize=10)  # fmt: skip
        axes[1, 0].axhline(0.0, color="0.3", lw=0.6)
        _zoom(axes[1, 0], t, left, start, 0.01, " m/s")
        axes[1, 0].set_title("its rate [m/s] (< 0: closing), touchdowns ▼", fontsize=10)
    else:
        axes[0, 0].set_title("out-of-plane sway δ [rad]")
        _band(axes[1, 0], 0.0, band_rad, f"±{band_rad:g} rad")
        _fit(axes[1, 0], t, left, labels, start, band_rad, " rad", symmetric=True)
        axes[1, 0].set_title(f"δ, zoomed to the band (t ≥ {start:g} s)", fontsize=10)
    axes[0, 1].set_title("horizontal payload error radius [m]")
    _band(axes[1, 1], 0.0, band_m, f"≤ {band_m:g} m")
    _fit(axes[1, 1], t, right, labels, start, band_m, " m", symmetric=False)
    axes[1, 1].set_title(f"radius, zoomed to the band (t ≥ {start:g} s)", fontsize=10)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    handles, names = [], []
    for ax in (axes[0, 1], axes[1, 0], axes[1, 1], axes[0, 0]):
        for hnd, name in zip(*ax.get_legend_handles_labels(), strict=True):
            if name not in names and "min–max" not in name:
                handles.append(hnd)
                names.append(name)
    drawn = [(label, s) for label, s in zip(labels, spreads, strict=True) if s is not None]
    if drawn:
        from matplotlib.patches import Patch

        handles.append(Patch(color="0.55", alpha=0.3, lw=0))
        names.append(f"shaded, in the run's colour: min–max over {drawn[0][1].label}")
        import textwrap

        owns = {s.own for _, s in drawn}
        curves = (f"{owns.pop()} (every run)" if len(owns) == 1 and len(drawn) == len(results)
                  else "; ".join(f"{lb}: {s.own}" for lb, s in drawn))
        how = f" ({drawn[0][1].detail})" if drawn[0][1].detail else ""
        title = f"{title}\n" + textwrap.fill(
            f"curves: {curves}; shaded: min–max over {drawn[0][1].label}{how}", 110)
    axes[0, 1].legend(handles, names, fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _fit(ax: plt.Axes, t: np.ndarray, series: Sequence[np.ndarray], labels: Sequence[str],
         start: float, band: float, unit: str, symmetric: bool) -> None:  # fmt: skip
    """y-limits of a zoomed comparison panel: set by the runs whose peak after ``start``
    stays within 5 bands (at least the band); each run beyond is taken off this panel (its
    curve has ``gid`` ``run<i>``) and named in a corner note with its peak."""
    tt = np.asarray(t, dtype=float)
    peaks = [_late_peak(tt, [np.asarray(v, dtype=float)], start) for v in series]
    inside = [p for p in peaks if p <= 5.0 * band]
    top = 1.2 * max([band, *inside])
    ax.set_ylim(-top if symmetric else 0.0, top)
    off = [i for i, p in enumerate(peaks) if p > top]
    for artist in [*ax.lines, *ax.collections]:
        if artist.get_gid() in {f"run{i}" for i in off}:
            artist.remove()
    if off:
        import textwrap

        note = "; ".join(f"{labels[i]}: peak {_si(peaks[i], unit.strip())}" for i in off)
        ax.text(0.99, 0.97, textwrap.fill(f"not drawn here (off-scale after {start:g} s, in "
                                          f"full above): {note}", 52),
                transform=ax.transAxes,
                ha="right", va="top", fontsize=7, color="0.25",
                bbox={"facecolor": "white", "alpha": 0.8, "lw": 0, "pad": 1.5})
    ax.axvline(start, color="0.55", lw=0.8, ls=":")


def campaign_figure(values: dict[str, dict[str, np.ndarray]],
                    terms: Sequence[tuple[str, str, float]], units: dict[str, str],
                    title: str = "") -> plt.Figure:  # fmt: skip
    """The distribution over a campaign's realisations of each metric of its criterion,
    per controller: empirical CDFs with the criterion's threshold drawn, so that the share
    of runs on the right side of the line reads off the axis.

    Parameters
    ----------
    values : dict
        ``{controller: {metric: values of the completed runs}}``.
    terms : sequence of (metric, op, threshold)
        The campaign's criterion.
    units : dict
        Unit of each metric.
    title : str
        Figure title.
    """
    metrics = list(dict.fromkeys(m for m, _, _ in terms))
    fig, axes = plt.subplots(1, len(metrics), figsize=(6.5 * len(metrics) + 2.5, 3.8),
                             squeeze=False)  # fmt: skip
    for j, metric in enumerate(metrics):
        ax = axes[0, j]
        for i, (ctl, by_metric) in enumerate(values.items()):
            v = np.sort(np.asarray(by_metric.get(metric, []), dtype=float))
            v = v[np.isfinite(v)]
            if v.size == 0:
                continue
            p = np.arange(1, v.size + 1) / v.size
            ax.step(v, p, where="post", color=OKABE_ITO[i % len(OKABE_ITO)],
                    ls=STYLES[i % len(STYLES)], lw=WIDTHS[min(i, len(WIDTHS) - 1)],
                    zorder=2 + i, label=f"{ctl} ({v.size} runs)")  # fmt: skip
        for m, op, threshold in terms:
            if m == metric:
                ax.axvline(threshold, color="0.2", ls="--", lw=1.0,
                           label=f"criterion {op} {threshold:g} {units.get(metric, '')}")
        ax.set_xlabel(f"{metric} [{units.get(metric, '')}]")
        ax.set_ylabel("share of runs ≤ x")
        ax.set_ylim(0.0, 1.02)
        ax.grid(alpha=0.3)
        ax.set_title(f"({'abcdefgh'[j % 8]}) {metric}", fontsize=10)
        _legend(ax)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
