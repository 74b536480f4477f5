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

__all__ = ["scenario_figure", "comparison_figure", "roll_record_figure", "save_figure"]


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
