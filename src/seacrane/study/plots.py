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

from seacrane.io import atomic_write_bytes  # noqa: E402
from seacrane.loop.result import SimulationResult  # noqa: E402

__all__ = ["scenario_figure", "three_d_figure", "three_d_comparison_figure",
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
    ax.axhspan(center - half_width, center + half_width, color="tab:green", alpha=0.12,
               label=label)


def scenario_figure(result: SimulationResult, title: str = "") -> plt.Figure:
    """Six panels of one run: (a) trolley and payload position, (b) sway θ, (c) roll and its
    estimate, (d) sliding function s, (e) gain κ, (f) trolley force."""
    t = result.time
    fig, axes = plt.subplots(3, 2, figsize=(11, 8.5), sharex=True)
    (a, b), (c, d), (e, f) = axes
    yd = result.target_payload_y
    a.plot(t, result["trolley_y"], label="trolley y (MH frame)")
    a.plot(t, result["trolley_y_ref"], "--", lw=1, label="trolley reference $y_d$")
    a.plot(t, result["payload_y"], label="payload $Y_p$ (reference frame)")
    _band(a, yd, 0.02, "±0.02 m")
    a.set_ylabel("position [m]")
    a.set_title("(a) trolley and payload position")
    a.legend(fontsize=8, loc="lower right")

    b.plot(t, result["sway_theta"], label="θ (absolute)")
    _band(b, 0.0, 0.01, "±0.01 rad")
    b.set_ylabel("sway angle θ [rad]")
    b.set_title("(b) sway angle")
    b.legend(fontsize=8)

    c.plot(t, result["ship_roll_measured"], color="0.7", lw=0.8, label="measured")
    c.plot(t, result["ship_roll"], label="true φ")
    c.plot(t, result["ship_roll_hat"], "--", label="Kalman estimate $\\hat\\phi$")
    c.set_ylabel("roll φ [rad]")
    c.set_title("(c) MH roll and its estimate")
    c.legend(fontsize=8)

    d.plot(t, result["sliding"])
    d.set_ylabel("sliding function s [m/s]")
    d.set_title("(d) sliding function")

    e.plot(t, result["gain"])
    e.set_ylabel("gain κ [m/s²]")
    e.set_title("(e) switching gain")
    e.set_xlabel("time [s]")

    f.plot(t, result["force"])
    f.set_ylabel("trolley force f [N]")
    f.set_title("(f) control force")
    f.set_xlabel("time [s]")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    if result.status != "ok":
        fig.text(0.5, 0.005, f"DIVERGED: {result.message}", ha="center", color="red")
    fig.suptitle(title or result.scenario_id)
    fig.tight_layout()
    return fig


def comparison_figure(
    results: Sequence[SimulationResult],
    labels: Sequence[str],
    title: str = "",
    ylim: float = 0.1,
) -> plt.Figure:
    """Payload error and sway of several runs overlaid (same time axis).

    Parameters
    ----------
    results, labels : sequence
        The runs and their legend labels.
    title : str
        Figure title.
    ylim : float
        Half-range of the payload-error axis [m] (the transfer itself is off-scale).
    """
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for res, label in zip(results, labels, strict=True):
        a.plot(res.time, res["payload_y"] - res.target_payload_y, label=label)
        b.plot(res.time, res["sway_theta"], label=label)
    _band(a, 0.0, 0.02, "±0.02 m")
    a.set_ylabel("payload error $Y_p - Y_d$ [m]")
    a.set_ylim(-ylim, ylim)
    a.set_title(f"payload error (axis zoomed to ±{ylim:g} m)", fontsize=10)
    b.set_ylabel("sway angle θ [rad]")
    b.set_xlabel("time [s]")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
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
    ax.legend(fontsize=8)
    ax.set_title(f"{result.scenario_id}: roll record replayed by the platform")
    fig.tight_layout()
    return fig


def _after(result: SimulationResult) -> float:
    return float(result.meta.get("band_start_s", 5.0))


def _zoom(ax: plt.Axes, t: Sequence[float], series: Sequence[Sequence[float]], start: float,
          floor: float) -> None:  # fmt: skip
    """y-limits that show ``series`` for t ≥ ``start`` (not the transient), at least
    ±``floor``."""
    import numpy as np

    tt = np.asarray(t)
    late = tt >= start
    peak = max([float(np.nanmax(np.abs(np.asarray(v)[late]))) for v in series if late.any()]
               + [floor])  # fmt: skip
    ax.set_ylim(-1.15 * peak, 1.15 * peak)


def three_d_figure(result: SimulationResult, title: str = "", band_m: float = 0.02,
                   band_rad: float = 0.01) -> plt.Figure:  # fmt: skip
    """Six panels of a 3-D run: (a) the payload error along X and Y and its horizontal radius
    in the reference frame, (b) the sways θ and δ, both zoomed to the window after
    ``band_start`` with the bands (``band_m`` [m], ``band_rad`` [rad]); (c) the rope length
    and its plan, (d) the rope tension against the static m_p g, (e) the ship's heave,
    roll and pitch, (f) the trolley and gantry forces."""
    import numpy as np

    t = result.time
    start = _after(result)
    col = OKABE_ITO
    fig, axes = plt.subplots(3, 2, figsize=(11, 8.5), sharex=True)
    (a, b), (c, d), (e, f) = axes
    ex = result["payload_x"] - float(result.meta.get("target_payload_x_m", 0.0))
    ey = result["payload_y"] - result.target_payload_y
    a.plot(t, ex, color=col[0], label="$X_p - X_d$")
    a.plot(t, ey, color=col[1], ls="--", label="$Y_p - Y_d$")
    a.plot(t, np.hypot(ex, ey), color=col[2], ls=":", lw=1.5, label="radius")
    _band(a, 0.0, band_m, f"±{band_m:g} m")
    a.axvline(start, color="0.5", lw=0.8)
    _zoom(a, t, [ex, ey], start, band_m)
    a.set_ylabel("payload error [m]")
    a.set_title(f"(a) payload error, reference frame (zoomed to t ≥ {start:g} s)")
    b.plot(t, result["sway_theta"], color=col[0], label="θ (trolley plane)")
    b.plot(t, result["sway_delta"], color=col[1], ls="--", label="δ (out of plane)")
    _band(b, 0.0, band_rad, f"±{band_rad:g} rad")
    b.axvline(start, color="0.5", lw=0.8)
    _zoom(b, t, [result["sway_theta"], result["sway_delta"]], start, band_rad)
    b.set_ylabel("sway [rad]")
    b.set_title(f"(b) sway angles (zoomed to t ≥ {start:g} s)")
    deck = result["deck_z"] if "deck_z" in result.signals else None
    if deck is not None and np.all(np.isfinite(deck)):
        c.plot(t, result["payload_z"], color=col[0], label="payload $Z_p$")
        c.plot(t, deck, color=col[1], ls="--", label="deck $Z_{deck}$")
        c.set_ylabel("height [m]")
        c.set_title("(c) landing: payload and deck height" + (
            f" — {result.message}" if result.message else ""))
    else:
        c.plot(t, result["rope_length"], color=col[0], label="rope l")
    if (deck is None or not np.all(np.isfinite(deck))) and "payload_z_ref" in result.signals:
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
    _zoom(f, t, [result["force"], result["force_x"]], min(1.0, start), 1.0)
    f.set_ylabel("force [N]")
    f.set_title("(f) drive forces (t = 0 transient off-scale)")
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
                              title: str = "", band_m: float = 0.02,
                              band_rad: float = 0.01) -> plt.Figure:  # fmt: skip
    """Planar and 3-D side by side: the out-of-plane sway δ and the horizontal payload
    error radius of each run (full range above, zoomed to the bands below)."""
    import numpy as np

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
