"""The paper's figures as PNG: positions, sway, roll and its estimate, s, κ and the force.

Plotting never computes a reported number; it only draws series of a `SimulationResult`.
Figures are written atomically (rendered to memory, then replaced).
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from seacrane.io import atomic_write_bytes  # noqa: E402
from seacrane.loop.result import SimulationResult  # noqa: E402

__all__ = ["criteria", "scenario_figure", "three_d_figure", "three_d_comparison_figure",
           "comparison_figure", "roll_record_figure", "save_figure"]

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
        ax.text(0.99, 0.03, f"off-scale before t = {start:g} s: peak {early:.3g}{unit}",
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


def scenario_figure(result: SimulationResult, title: str = "") -> plt.Figure:
    """The panels of one planar run, with the scenario's bands (`criteria`):
    trolley and payload position; the payload error Y_p − Y_d and the sway θ, zoomed to the
    window after ``band_start``; the roll, its measurement and estimate, and the estimation
    error (where the ship moves); the sliding function s and the force, zoomed past the
    t = 0 transient; the gain κ as its moving mean and envelope over the raw trace."""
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
    b.plot(t, result["payload_y"] - yd, color=col[1], label="$Y_p - Y_d$")
    _band(b, 0.0, band_m, f"criterion ±{band_m:g} m")
    _zoom(b, t, [result["payload_y"] - yd], start, band_m, " m")
    b.set_ylabel("payload error [m]")
    b.set_title(f"(b) payload error, zoomed to t ≥ {start:g} s", fontsize=10)

    c = next(it)
    c.plot(t, result["sway_theta"], color=col[0], label="θ (absolute)")
    _band(c, 0.0, band_rad, f"criterion ±{band_rad:g} rad")
    _zoom(c, t, [result["sway_theta"]], start, band_rad, " rad")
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
    h.set_ylabel("trolley force [N]")
    h.set_title("(h) control force, past the transfer", fontsize=10)
    for i, ax in enumerate(axes):  # letters in drawing order
        ax.set_title("(" + "abcdefgh"[i] + ")" + ax.get_title()[3:], fontsize=10)
    return _finish(fig, axes, result, title or result.scenario_id)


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
                   band_rad: float | None = None) -> plt.Figure:  # fmt: skip
    """Six panels of a 3-D run: (a) the payload error along X and Y and its horizontal radius
    in the reference frame, (b) the sways θ and δ, both zoomed to the window after
    ``band_start`` with the bands (``band_m`` [m], ``band_rad`` [rad]; default the
    scenario's `criteria`); (c) the rope length
    and its plan, (d) the rope tension against the static m_p g, (e) the ship's heave,
    roll and pitch, (f) the trolley and gantry forces."""
    t = result.time
    start = _after(result)
    own_m, own_rad = criteria(result)
    band_m = own_m if band_m is None else band_m
    band_rad = own_rad if band_rad is None else band_rad
    col = OKABE_ITO
    fig, axes = plt.subplots(3, 2, figsize=(12.5, 8.5), sharex=True)
    (a, b), (c, d), (e, f) = axes
    ex = result["payload_x"] - float(result.meta.get("target_payload_x_m", 0.0))
    ey = result["payload_y"] - result.target_payload_y
    a.plot(t, ex, color=col[0], label="$X_p - X_d$")
    a.plot(t, ey, color=col[1], ls="--", label="$Y_p - Y_d$")
    a.plot(t, np.hypot(ex, ey), color=col[2], ls=":", lw=1.5, label="radius")
    _band(a, 0.0, band_m, f"±{band_m:g} m")
    a.axvline(start, color="0.5", lw=0.8)
    _zoom(a, t, [ex, ey], start, band_m, " m")
    a.set_ylabel("payload error [m]")
    a.set_title(f"(a) payload error, reference frame (zoomed to t ≥ {start:g} s)")
    b.plot(t, result["sway_theta"], color=col[0], label="θ (trolley plane)")
    b.plot(t, result["sway_delta"], color=col[1], ls="--", label="δ (out of plane)")
    _band(b, 0.0, band_rad, f"±{band_rad:g} rad")
    b.axvline(start, color="0.5", lw=0.8)
    _zoom(b, t, [result["sway_theta"], result["sway_delta"]], start, band_rad, " rad")
    b.set_ylabel("sway [rad]")
    b.set_title(f"(b) sway angles (zoomed to t ≥ {start:g} s)")
    deck = result["deck_z"] if "deck_z" in result.signals else None
    if deck is not None and np.all(np.isfinite(deck)):
        c.plot(t, result["payload_z"], color=col[0], label="payload $Z_p$")
        c.plot(t, deck, color=col[1], ls="--", label="deck $Z_{deck}$")
        c.set_ylabel("height [m]")
        c.set_title("(c) landing: payload and deck height" + (
            f" — {result.message}" if result.message else ""))
    elif np.ptp(result["rope_length"]) == 0.0:  # no hoisting: the two axes instead
        c.plot(t, result["trolley_y"], color=col[0], label="trolley y")
        c.plot(t, result["trolley_y_ref"], color=col[0], ls=":", lw=1, label="$y_d$")
        c.plot(t, result["gantry_x"], color=col[1], ls="--", label="gantry x")
        c.plot(t, result["gantry_x_ref"], color=col[1], ls=":", lw=1, label="$x_d$")
        c.set_ylabel("axis position [m]")
        c.set_title("(c) trolley and gantry positions (rope length constant)")
    else:
        c.plot(t, result["rope_length"], color=col[0], label="rope l")
    if ((deck is None or not np.all(np.isfinite(deck))) and "payload_z_ref" in result.signals
            and np.ptp(result["rope_length"]) > 0.0):  # fmt: skip
        h = float(result.meta.get("target_payload_z_m", 0.0)) + float(result["rope_length"][0])
        c.plot(t, h - result["payload_z_ref"], color=col[1], ls="--", lw=1,
               label="planned $l_{ref}$")
        c.set_ylabel("rope length [m]")
        c.set_title("(c) hoist")
    d.plot(t, result["rope_tension"], color=col[0], label="tension T")
    static = float(result.meta.get("static_tension_N", float("nan")))
    if np.isfinite(static):
        d.axhline(static, color="0.4", ls=":", label="static $m_p g$")
    d.set_ylabel("rope tension [N]")
    d.set_title("(d) rope tension")
    e.plot(t, result["ship_roll"], color=col[0], label="roll φ [rad]")
    e.plot(t, result["ship_pitch"], color=col[1], ls="--", label="pitch ψ [rad]")
    e.plot(t, result["ship_heave"], color=col[2], ls=":", lw=1.5, label="heave z [m]")
    e.set_ylabel("ship motion")
    e.set_title("(e) ship heave, roll and pitch")
    e.set_xlabel("time [s]")
    f.plot(t, result["force"], color=col[0], label="trolley $f_y$")
    f.plot(t, result["force_x"], color=col[1], ls="--", label="gantry $f_x$")
    _zoom(f, t, [result["force"], result["force_x"]], start, 1.0, " N")
    f.set_ylabel("force [N]")
    f.set_title(f"(f) drive forces, zoomed to t ≥ {start:g} s")
    f.set_xlabel("time [s]")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    if result.status != "ok":
        fig.text(0.5, 0.005, f"DIVERGED: {result.message}", ha="center", color="red")
    fig.suptitle(title or result.scenario_id)
    fig.tight_layout()
    return fig


def three_d_comparison_figure(results: Sequence[SimulationResult], labels: Sequence[str],
                              title: str = "", band_m: float | None = None,
                              band_rad: float | None = None) -> plt.Figure:  # fmt: skip
    """Planar and 3-D side by side: the out-of-plane sway δ and the horizontal payload
    error radius of each run (full range above, zoomed to the bands below; default bands:
    the first run's `criteria`)."""
    own_m, own_rad = criteria(results[0])
    band_m = own_m if band_m is None else band_m
    band_rad = own_rad if band_rad is None else band_rad

    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    styles = ("-", "--", ":", "-.")
    for i, (res, label) in enumerate(zip(results, labels, strict=True)):
        ex = res["payload_x"] - float(res.meta.get("target_payload_x_m", 0.0))
        radius = np.hypot(ex, res["payload_y"] - res.target_payload_y)
        kw = {"color": OKABE_ITO[i % len(OKABE_ITO)], "ls": styles[i % 4], "label": label}
        for row in (0, 1):
            axes[row, 0].plot(res.time, res["sway_delta"], **kw)
            axes[row, 1].plot(res.time, radius, **kw)
    axes[0, 0].set_title("out-of-plane sway δ [rad]")
    axes[0, 1].set_title("horizontal payload error radius [m]")
    _band(axes[1, 0], 0.0, band_rad, f"±{band_rad:g} rad")
    _band(axes[1, 1], 0.0, band_m, f"≤ {band_m:g} m")
    axes[1, 0].set_ylim(-2 * band_rad, 2 * band_rad)
    axes[1, 1].set_ylim(0, 2 * band_m)
    axes[1, 0].set_title("δ, zoomed to the band", fontsize=10)
    axes[1, 1].set_title("radius, zoomed to the band", fontsize=10)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[0, 1].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.suptitle(title)
    fig.tight_layout()
    return fig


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
