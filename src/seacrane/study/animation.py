"""The ship, the crane and the payload in motion: an animation of one run.

Two synchronised views of the reference frame — from astern (Y–Z: the roll and the trolley
plane) and from the beam (X–Z: the pitch and the out-of-plane sway δ) — show the ship's
deck and hull rolling, pitching and heaving about the still water line, the crane's legs
and rail, the trolley, the rope and the payload (and a landing deck where the scenario
has one); a strip below follows the payload error and the sways against the scenario's
bands, with the time.

Every position drawn comes from the model: the trolley from
`seacrane.plant.model.trolley_position` (the ship's attitude and heave applied to the MH
frame), the payload from the run's recorded payload position (the model's
`payload_position` of the state), the deck and crane outline from the same MH-to-reference
transform (`ship_to_reference`). Nothing here computes a reported number.

Outputs: GIF (Pillow, a dependency of matplotlib), a self-contained HTML page (the frames
embedded as PNG, a small JavaScript player: nothing fetched) and MP4 where ffmpeg is
installed. Frames are rendered by blitting: the still background once, then only the
moving artists per frame (about 10× faster than redrawing the figure).
"""

from __future__ import annotations

import io
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from seacrane.errors import SeacraneInputError  # noqa: E402
from seacrane.io import atomic_write_bytes, atomic_write_text  # noqa: E402
from seacrane.loop.result import SimulationResult  # noqa: E402
from seacrane.plant import _model_generated as gen  # noqa: E402
from seacrane.study.plots import OKABE_ITO, criteria  # noqa: E402
from seacrane.study.report import fill_template, html_text, script_json  # noqa: E402

__all__ = ["FORMATS", "Scene", "scene", "ship_to_reference", "animation_figure", "animate",
           "check_output", "check_run", "frame_budget", "plan_animation"]

FORMATS = (".gif", ".html", ".mp4")
"""Output formats, by file suffix."""

MAX_FRAMES = 600
"""At most this many frames per animation (a longer run is sampled more sparsely: it plays
faster than asked); a GIF holds every frame in memory while it is written."""

MAX_PIXELS = 400_000_000
"""At most this many pixels over all frames (frames × width × height): a GIF keeps every
frame (one byte a pixel after quantisation) and the HTML player every PNG until written.
600 frames at the default 72 dpi are 246 million; at 300 dpi about 56 frames fit."""

FIGSIZE_IN = (11.0, 7.2)
"""The animation's figure size [inch]: the frame is ``dpi`` × this, in pixels."""

MAX_TITLE = 200
"""At most this many characters of title (one line above the views)."""

_DRAWN: dict[str, tuple[str, float]] = {
    "trolley_y": ("m", 1e5), "gantry_x": ("m", 1e5), "payload_x": ("m", 1e5),
    "payload_y": ("m", 1e5), "payload_z": ("m", 1e5), "ship_heave": ("m", 1e5),
    "ship_roll": ("rad", 2 * math.pi), "ship_pitch": ("rad", 2 * math.pi),
    "sway_theta": ("rad", 2 * math.pi), "sway_delta": ("rad", 2 * math.pi),
}
"""The signals a frame draws: (unit, the largest magnitude drawn). Each must be finite."""

_META: dict[str, tuple[float, float, bool]] = {
    "crane_height_m": (0.0, 1e4, True), "target_payload_x_m": (-1e5, 1e5, False),
    "target_payload_z_m": (-1e5, 1e5, False), "deck_x_m": (-1e5, 1e5, False),
    "deck_y_m": (-1e5, 1e5, False), "band_start_s": (0.0, 1e7, False),
    "criteria_payload_band_m": (0.0, 1e5, False), "criteria_sway_band_rad": (0.0, 10.0, False),
}
"""Metadata a frame reads: (low, high, required); each a finite number in (low, high]
(band_start in [0, high])."""


def _clean_title(title: str, field: str = "title") -> str:
    """``title`` as one printable line of at most `MAX_TITLE` characters, or
    `SeacraneInputError` naming ``field``."""
    if not isinstance(title, str):
        raise SeacraneInputError(f"{field}: must be a string, got {type(title).__name__}")
    if len(title) > MAX_TITLE:
        raise SeacraneInputError(f"{field}: at most {MAX_TITLE} characters, got {len(title)}")
    if not title.isprintable():
        bad = next(c for c in title if not c.isprintable())
        raise SeacraneInputError(f"{field}: must be printable text (no control characters), "
                                 f"has {bad!r}")
    return title


def check_run(result: SimulationResult, source: str = "run") -> SimulationResult:
    """Refuse, before any work, a run the animation cannot draw truthfully: every array
    one-dimensional, real and of the run's length; ``time`` finite, strictly increasing and
    evenly spaced; every drawn signal (`_DRAWN`) present and finite; the metadata it reads
    (`_META`) finite numbers in range. Raises `SeacraneInputError` naming ``source`` and the
    array (or header field); returns ``result``."""
    where = f"{source}: " if source else ""
    if not isinstance(result.scenario_id, str):
        raise SeacraneInputError(f"{where}__header__.scenario_id: must be a string")
    _clean_title(result.scenario_id, f"{where}__header__.scenario_id")
    if not isinstance(result.meta, Mapping):
        raise SeacraneInputError(f"{where}__header__.meta: must be a JSON object, got "
                                 f"{type(result.meta).__name__}")
    if not isinstance(result.message, str) or not isinstance(result.status, str):
        raise SeacraneInputError(f"{where}__header__.status/message: must be strings")
    y_d = result.target_payload_y
    if isinstance(y_d, bool) or not isinstance(y_d, (int, float)) or not (
            math.isfinite(y_d) and abs(y_d) <= 1e5):
        raise SeacraneInputError(f"{where}__header__.target_payload_y: must be a finite "
                                 f"number of at most 1e5 m, got {str(y_d)[:40]}")
    for name, values in result.signals.items():
        a = np.asarray(values)
        if a.ndim != 1:
            raise SeacraneInputError(f"{where}{name}: must be a 1-D array, has shape {a.shape}")
        if a.dtype.kind not in "fiu":
            raise SeacraneInputError(f"{where}{name}: must hold real numbers, has dtype "
                                     f"{a.dtype}")
    t = np.asarray(result.time, dtype=float)
    if t.size < 2:
        raise SeacraneInputError(f"{where}time: at least 2 samples needed (nothing moves), "
                                 f"has {t.size}")
    bad = ~np.isfinite(t)
    if bad.any():
        k = int(np.argmax(bad))
        raise SeacraneInputError(f"{where}time: must be finite, sample {k} is {t[k]}")
    step = np.diff(t)
    if not np.all(step > 0.0):
        k = int(np.argmax(~(step > 0.0)))
        raise SeacraneInputError(f"{where}time: must increase strictly, sample {k + 1} "
                                 f"({t[k + 1]:.6g} s) is not after sample {k} ({t[k]:.6g} s)")
    dt = float(t[1] - t[0])
    if not np.allclose(step, dt, rtol=1e-6, atol=1e-9 * max(1.0, abs(float(t[-1])))):
        k = int(np.argmax(np.abs(step - dt) > 1e-6 * dt))
        raise SeacraneInputError(f"{where}time: must be evenly spaced (the control instants), "
                                 f"step {k} is {step[k]:.6g} s against {dt:.6g} s")
    for name, (unit, limit) in _DRAWN.items():
        if name not in result.signals:
            raise SeacraneInputError(f"{where}{name}: missing; the animation draws it "
                                     f"(a run written by seacrane run has it)")
        v = np.asarray(result.signals[name], dtype=float)
        bad = ~(np.abs(v) <= limit)  # NaN and ±inf too
        if bad.any():
            k = int(np.argmax(bad))
            raise SeacraneInputError(f"{where}{name}: must be finite and within ±{limit:g} "
                                     f"{unit}, sample {k} is {v[k]}")
    if "deck_z" in result.signals:  # -inf: no deck at that sample
        v = np.asarray(result.signals["deck_z"], dtype=float)
        bad = ~((np.abs(v) <= 1e5) | (v == -np.inf))
        if bad.any():
            k = int(np.argmax(bad))
            raise SeacraneInputError(f"{where}deck_z: must be within ±1e5 m or -inf (no "
                                     f"deck), sample {k} is {v[k]}")
    for key, (lo, hi, required) in _META.items():
        if key not in result.meta:
            if required:
                raise SeacraneInputError(
                    f"{where}__header__.meta.{key}: missing (written by seacrane before the "
                    f"animation existed); rerun the scenario")
            continue
        x = result.meta[key]
        ok = (not isinstance(x, bool) and isinstance(x, (int, float)) and math.isfinite(x)
              and (lo < x <= hi or (key == "band_start_s" and x == 0.0)))
        if not ok and key in ("deck_x_m", "deck_y_m") and isinstance(x, float) and (
                math.isnan(x)):
            continue  # NaN: no landing spot
        if not ok:
            raise SeacraneInputError(f"{where}__header__.meta.{key}: must be a number in "
                                     f"({lo:g}, {hi:g}], got {str(x)[:40]}")
    return result


def check_output(out: str | Path) -> Path:
    """The output file's format, checked before any work: its suffix one of `FORMATS`, and
    ffmpeg installed for ``.mp4``. Raises `SeacraneInputError` naming ``--out``."""
    path = Path(out)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise SeacraneInputError(f"--out: must end in {', '.join(FORMATS)}, got {path.name!r}")
    if suffix == ".mp4":
        import shutil

        if shutil.which("ffmpeg") is None:
            raise SeacraneInputError("--out: MP4 needs ffmpeg, which is not installed here; "
                                     "write a .gif or .html instead")
    return path


def frame_budget(frames: int, dpi: int) -> int:
    """The pixels of ``frames`` frames at ``dpi``; `SeacraneInputError` naming ``--dpi`` when
    they exceed `MAX_PIXELS`."""
    w, h = (int(FIGSIZE_IN[0] * dpi), int(FIGSIZE_IN[1] * dpi))
    total = frames * w * h
    if total > MAX_PIXELS:
        fit = int(math.sqrt(MAX_PIXELS / (frames * FIGSIZE_IN[0] * FIGSIZE_IN[1])))
        raise SeacraneInputError(
            f"--dpi: {frames} frames of {w}×{h} pixels are {total / 1e6:.0f} million pixels, "
            f"more than the {MAX_PIXELS / 1e6:.0f} million allowed; use --dpi {fit} or less, "
            f"or fewer frames (--fps, --until)")
    return total


def ship_to_reference(x_s: np.ndarray, y_s: np.ndarray, z_s: np.ndarray, roll: float,
                      pitch: float, heave: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points of the MH frame (origin at the centre of gravity, z_s up) in the reference
    frame [m]: p = R_y(ψ)·R_x(φ)·p_s + (0, 0, z), the transform of the model's
    `trolley_position` and `payload_position` (roll φ, pitch ψ [rad], heave z [m])."""
    cp, sp = math.cos(roll), math.sin(roll)
    cq, sq = math.cos(pitch), math.sin(pitch)
    y1 = cp * y_s - sp * z_s
    z1 = sp * y_s + cp * z_s
    return cq * x_s + sq * z1, y1, -sq * x_s + cq * z1 + heave


def base_to_mean_frame(x: np.ndarray, y: np.ndarray, z: np.ndarray, surge: float,
                       sway: float, yaw: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points of the base's frame h [m] in the crane's mean frame n_c, where the logged
    payload is (`seacrane.plant.dynamics.payload_in_mean_frame`): turned by the yaw χ
    [rad] and shifted by the surge and sway [m]; the identity for a base that neither
    surges, sways nor yaws."""
    if surge == 0.0 and sway == 0.0 and yaw == 0.0:
        return x, y, z
    c, s = math.cos(yaw), math.sin(yaw)
    return surge + (c * x - s * y), sway + (s * x + c * y), z


def _base(result: SimulationResult, k: int) -> tuple[float, float, float]:
    """(surge [m], sway [m], yaw [rad]) of the base at sample k (zeros in a log that
    predates them)."""
    return tuple(float(result[n][k]) if n in result.signals else 0.0
                 for n in ("ship_surge", "ship_sway", "ship_yaw"))  # type: ignore[return-value]


@dataclass(frozen=True)
class Scene:
    """What one frame draws, in reference-frame coordinates [m].

    Attributes
    ----------
    time : float
        [s].
    trolley, payload, target : tuple of float
        (X, Y, Z) of the trolley (the rope's suspension point), the payload and its target
        (the hanging position, or the landing spot on the deck).
    hull, rail : tuple of ndarray
        (X, Y, Z) of the hull's section outline and of the crane (legs and rail), each a
        closed or open polyline, for the astern view; ``hull_side``, ``rail_side`` for the
        beam view.
    deck : tuple of float or None
        (X, Y, Z) of the landing spot, where the scenario has one.
    """

    time: float
    trolley: tuple[float, float, float]
    payload: tuple[float, float, float]
    target: tuple[float, float, float]
    hull: tuple[np.ndarray, np.ndarray, np.ndarray]
    rail: tuple[np.ndarray, np.ndarray, np.ndarray]
    hull_side: tuple[np.ndarray, np.ndarray, np.ndarray]
    rail_side: tuple[np.ndarray, np.ndarray, np.ndarray]
    deck: tuple[float, float, float] | None


def _outline(result: SimulationResult) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The hull and crane outline in the MH frame, sized from the run (rail height h, the
    trolley's travel, the gantry position)."""
    h = float(result.meta["crane_height_m"])
    y = np.asarray(result["trolley_y"], dtype=float)
    x = np.asarray(result["gantry_x"], dtype=float)
    lo = min(float(np.nanmin(y)), 0.0) - 0.25 * h
    hi = max(float(np.nanmax(y)), 0.0) + 0.25 * h
    half_beam = 0.5 * (hi - lo) + 0.3 * h
    mid = 0.5 * (lo + hi)
    xl = min(float(np.nanmin(x)), 0.0) - 0.6 * h
    xh = max(float(np.nanmax(x)), 0.0) + 0.6 * h
    freeboard, draught = 0.1 * h, -0.35 * h
    x0 = float(np.nanmean(x))
    hull_y = np.array([mid - half_beam, mid + half_beam, mid + 0.8 * half_beam,
                       mid - 0.8 * half_beam, mid - half_beam])
    hull_z = np.array([freeboard, freeboard, draught, draught, freeboard])
    rail_y = np.array([lo, lo, hi, hi])
    rail_z = np.array([freeboard, h, h, freeboard])
    side_x = np.array([xl, xh, xh - 0.1 * (xh - xl), xl + 0.1 * (xh - xl), xl])
    return {
        "hull": (np.full(5, x0), hull_y, hull_z),
        "rail": (np.full(4, x0), rail_y, rail_z),
        "hull_side": (side_x, np.full(5, mid), hull_z),
        "rail_side": (np.array([xl + 0.15 * (xh - xl), xl + 0.15 * (xh - xl),
                                xh - 0.15 * (xh - xl), xh - 0.15 * (xh - xl)]),
                      np.full(4, mid), rail_z),
    }


def scene(result: SimulationResult, k: int,
          outline: dict | None = None) -> Scene:  # fmt: skip
    """The geometry of sample ``k`` of ``result`` (see `Scene`)."""
    outline = _outline(result) if outline is None else outline
    roll = float(result["ship_roll"][k])
    pitch = float(result["ship_pitch"][k])
    heave = float(result["ship_heave"][k])
    h = float(result.meta["crane_height_m"])
    base = _base(result, k)
    trolley = base_to_mean_frame(*gen.trolley_position(float(result["trolley_y"][k]), roll,
                                                       pitch, heave, h,
                                                       float(result["gantry_x"][k])),
                                 *base)  # fmt: skip
    payload = (float(result["payload_x"][k]), float(result["payload_y"][k]),
               float(result["payload_z"][k]))  # fmt: skip
    target = (float(result.meta.get("target_payload_x_m", 0.0)), float(result.target_payload_y),
              float(result.meta.get("target_payload_z_m", 0.0)))  # fmt: skip
    deck = None
    if "deck_z" in result.signals and math.isfinite(float(result["deck_z"][k])):
        deck = (float(result.meta.get("deck_x_m", target[0])),
                float(result.meta.get("deck_y_m", target[1])), float(result["deck_z"][k]))
    if deck is not None:
        target = deck  # a landing: the spot on the deck
    moved = {name: base_to_mean_frame(*ship_to_reference(*pts, roll, pitch, heave), *base)
             for name, pts in outline.items()}  # fmt: skip
    return Scene(float(result.time[k]), tuple(trolley), payload, target, moved["hull"],
                 moved["rail"], moved["hull_side"], moved["rail_side"], deck)


def _frames(result: SimulationResult, fps: float, speed: float) -> np.ndarray:
    """Sample indices of the frames: one every 1/(fps) s of screen time at ``speed``× real
    time, and the run's last sample (the animation ends where the run ends); at most
    `MAX_FRAMES`."""
    t = result.time
    if t.size < 2:
        return np.arange(t.size)
    step = max(1, round(speed / (fps * float(t[1] - t[0]))))
    idx = np.arange(0, t.size, step)
    if idx[-1] != t.size - 1:
        idx = np.append(idx, t.size - 1)
    if idx.size > MAX_FRAMES:
        idx = np.linspace(0, t.size - 1, MAX_FRAMES).round().astype(int)
    return idx


def _until(result: SimulationResult, until: float | None) -> SimulationResult:
    """The run up to ``until`` seconds (all of it for None); `SeacraneInputError` naming
    ``--until`` when that leaves fewer than two samples."""
    if until is None:
        return result
    if not (isinstance(until, (int, float)) and math.isfinite(until)):
        raise SeacraneInputError(f"--until: must be a finite time [s], got {until}")
    keep = int(np.searchsorted(result.time, until, side="right"))
    if keep < 2:
        raise SeacraneInputError(f"--until: must be after the run's second sample "
                                 f"({float(result.time[1]):.4g} s), got {until:g} s")
    if keep == result.time.size:
        return result
    from dataclasses import replace

    return replace(result, signals={k: v[:keep] for k, v in result.signals.items()})


class _Animator:
    """The figure and its artists; `draw` moves them to sample k."""

    def __init__(self, result: SimulationResult, title: str, dpi: int = 72) -> None:
        self.result = result
        self.title = title
        self.outline = _outline(result)
        band_m, band_rad = criteria(result)
        col = OKABE_ITO
        h = float(result.meta["crane_height_m"])
        self.fig = plt.figure(figsize=FIGSIZE_IN, dpi=dpi)
        grid = self.fig.add_gridspec(3, 2, height_ratios=[3, 3, 1.6])
        self.front = self.fig.add_subplot(grid[0:2, 0])
        self.side = self.fig.add_subplot(grid[0:2, 1])
        self.strip = self.fig.add_subplot(grid[2, :])
        self.strip_sway = self.strip.twinx()
        views = ((self.front, 1, "Y (across, astern view) [m]"),
                 (self.side, 0, "X (along, beam view) [m]"))
        first = scene(result, 0, self.outline)
        self.lines: dict[str, dict] = {}
        px = np.asarray(result["payload_x"], dtype=float)
        py = np.asarray(result["payload_y"], dtype=float)
        pz = np.asarray(result["payload_z"], dtype=float)
        hull = self.outline["hull"]
        for ax, axis, label in views:
            horiz = [hull[1], self.outline["hull_side"][0]][axis == 0]
            lo = min(float(np.nanmin(horiz)), float(np.nanmin([px, py][axis == 1]))) - 0.2 * h
            hi = max(float(np.nanmax(horiz)), float(np.nanmax([px, py][axis == 1]))) + 0.2 * h
            span = hi - lo
            ax.set_xlim(lo, hi)
            zlo = min(-0.6 * h, float(np.nanmin(pz)) - 0.1 * h)
            ax.set_ylim(zlo, max(zlo + 0.75 * span, 1.35 * h))
            ax.set_aspect("equal", adjustable="box")
            ax.axhspan(-10 * h, 0.0, color="#56B4E9", alpha=0.25, lw=0)
            ax.axhline(0.0, color="#0072B2", lw=0.8)
            ax.set_xlabel(label)
            ax.set_ylabel("Z (up) [m]")
            ax.grid(alpha=0.25)
            art = {
                "hull": ax.fill([0], [0], color="0.55", alpha=0.9, lw=1, ec="0.2")[0],
                "rail": ax.plot([], [], color="0.25", lw=2.5, solid_capstyle="round")[0],
                "rope": ax.plot([], [], color="0.1", lw=1.2)[0],
                "trolley": ax.plot([], [], "s", color=col[0], ms=9, mec="k")[0],
                "payload": ax.plot([], [], "s", color=col[1], ms=12, mec="k")[0],
                "target": ax.plot([first.target[axis]], [first.target[2]], "o", color=col[2],
                                  ms=22, mew=2, mfc="none", label="payload target")[0],
                "deck": ax.plot([], [], color=col[3], lw=4, label="landing deck")[0],
                "axis": axis,
            }
            self.lines[label] = art
            for name in ("hull", "rail", "rope", "trolley", "payload", "deck", "target"):
                art[name].set_animated(True)
        self.front.set_title("astern view: roll, heave, trolley plane (θ)", fontsize=10)
        self.side.set_title("beam view: pitch, gantry plane (δ)", fontsize=10)
        t = result.time
        ey = py - result.target_payload_y
        ex = px - float(result.meta.get("target_payload_x_m", 0.0))
        radius = np.hypot(ex, ey)
        self.strip.plot(t, radius, color=col[1], lw=1.2, label="payload error radius [m]")
        self.strip.axhspan(0.0, band_m, color="#888888", alpha=0.18,
                           label=f"criterion {band_m:g} m")
        late = t >= float(result.meta.get("band_start_s", 0.0))
        top = max(3 * band_m, float(np.nanmax(radius[late])) * 1.2 if late.any() else band_m)
        self.strip.set_ylim(0.0, top)
        self.strip.set_ylabel("error [m]")
        self.strip.set_xlabel("time [s]")
        sway = np.maximum(np.abs(result["sway_theta"]), np.abs(result["sway_delta"]))
        self.strip_sway.plot(t, sway, color=col[0], lw=0.9, ls="--",
                             label="max(|θ|, |δ|) [rad]")
        self.strip_sway.axhline(band_rad, color=col[0], lw=0.6, ls=":")
        self.strip_sway.set_ylim(0.0, max(3 * band_rad, float(np.nanmax(sway[late])) * 1.2
                                          if late.any() else band_rad))
        self.strip_sway.set_ylabel("sway [rad]")
        self.cursor = self.strip.axvline(0.0, color="k", lw=1.0, animated=True)
        handles = (self.strip.get_legend_handles_labels()[0]
                   + self.strip_sway.get_legend_handles_labels()[0])
        labels = (self.strip.get_legend_handles_labels()[1]
                  + self.strip_sway.get_legend_handles_labels()[1])
        self.strip.legend(handles, labels, fontsize=7, loc="upper left",
                          bbox_to_anchor=(1.1, 1.0), frameon=False)
        self.strip.grid(alpha=0.3)
        self.clock = self.fig.text(0.42, 0.925, "", ha="center", fontsize=10,
                                   family="monospace", animated=True)
        self.fig.suptitle(title, fontsize=11, x=0.42, y=0.985, parse_math=False)
        self.fig.tight_layout(rect=(0, 0, 0.84, 0.9))

    def moving(self) -> list:
        """The artists a frame changes (the rest is drawn once, as the background)."""
        names = ("hull", "rail", "deck", "target", "rope", "trolley", "payload")
        return [art[n] for art in self.lines.values() for n in names] + [self.cursor,
                                                                           self.clock]

    def draw(self, k: int) -> list:
        r = self.result
        s = scene(r, int(k), self.outline)
        for art in self.lines.values():
            a = art["axis"]
            art["hull"].set_xy(np.column_stack([s.hull[a] if a == 1 else s.hull_side[a],
                                                s.hull[2] if a == 1 else s.hull_side[2]]))
            rail = s.rail if a == 1 else s.rail_side
            art["rail"].set_data(rail[a], rail[2])
            art["rope"].set_data([s.trolley[a], s.payload[a]], [s.trolley[2], s.payload[2]])
            art["trolley"].set_data([s.trolley[a]], [s.trolley[2]])
            art["payload"].set_data([s.payload[a]], [s.payload[2]])
            art["target"].set_data([s.target[a]], [s.target[2]])
            if s.deck is not None:
                half = 0.1 * float(r.meta["crane_height_m"])
                art["deck"].set_data([s.deck[a] - half, s.deck[a] + half], [s.deck[2]] * 2)
        self.cursor.set_xdata([s.time, s.time])
        self.clock.set_text(
            f"t = {s.time:6.2f} s   roll {math.degrees(r['ship_roll'][k]):+5.2f}°  "
            f"pitch {math.degrees(r['ship_pitch'][k]):+5.2f}°  heave "
            f"{r['ship_heave'][k]:+.3f} m   θ {r['sway_theta'][k]:+.4f}  "
            f"δ {r['sway_delta'][k]:+.4f} rad")
        return self.moving()

    def frames(self, indices: np.ndarray) -> Iterator[np.ndarray]:
        """RGB frames (H×W×3 uint8) of the samples ``indices``: the still background is
        rendered once, each frame redraws only the moving artists (`moving`)."""
        canvas = self.fig.canvas
        canvas.draw()
        background = canvas.copy_from_bbox(self.fig.bbox)
        for k in indices:
            canvas.restore_region(background)
            for artist in self.draw(int(k)):
                self.fig.draw_artist(artist)
            yield np.asarray(canvas.buffer_rgba())[..., :3].copy()


def animation_figure(result: SimulationResult, title: str = "", dpi: int = 72) -> _Animator:
    """The animation's figure and artists, at sample 0 (``.draw(k)`` moves to sample k).
    The run is checked first (`check_run`)."""
    check_run(result)
    title = _clean_title(title or result.scenario_id)
    anim = _Animator(result, title, dpi)
    anim.draw(0)
    return anim


def plan_animation(result: SimulationResult, fps: float, speed: float, dpi: int,
                   until: float | None = None, source: str = "run"
                   ) -> tuple[SimulationResult, np.ndarray]:  # fmt: skip
    """The run checked (`check_run`, errors naming ``source``), cut at ``until`` [s], and
    the sample indices of its frames (`_frames`) within the pixel budget
    (`frame_budget`): everything the animation refuses, refused before its first frame."""
    result = _until(check_run(result, source), until)
    indices = _frames(result, fps, speed)
    frame_budget(indices.size, dpi)
    return result, indices


def animate(result: SimulationResult, out: str | Path, *, fps: float = 12.0,
            speed: float = 1.0, dpi: int = 72, title: str = "",
            until: float | None = None) -> Path:  # fmt: skip
    """Write the animation of ``result`` to ``out`` (.gif, .html or .mp4), atomically.

    Everything is checked before the first frame is drawn: the options, the run
    (`check_run`), ffmpeg for MP4 (`check_output`) and the frames' size (`frame_budget`).

    Parameters
    ----------
    result : SimulationResult
        A run (3-D or planar).
    out : path
        The output file; its suffix picks the format (`FORMATS`).
    fps : float
        Frames per second of the output, in (0, 60] (the command's default, 12).
    speed : float
        Screen time per simulated time: 1 real time, 2 twice as fast; in (0, 100].
    dpi : int
        Resolution of the frames, in [30, 300].
    title : str
        The figure title (default: the scenario id); printable, at most `MAX_TITLE`
        characters.
    until : float or None
        Animate the run up to this time [s] only (None: the whole run).
    """
    path = check_output(out)
    suffix = path.suffix.lower()
    if not (math.isfinite(fps) and 0.0 < fps <= 60.0):
        raise SeacraneInputError(f"--fps: must be in (0, 60], got {fps:g}")
    if not (math.isfinite(speed) and 0.0 < speed <= 100.0):
        raise SeacraneInputError(f"--speed: must be in (0, 100], got {speed:g}")
    if not (30 <= dpi <= 300):
        raise SeacraneInputError(f"--dpi: must be in [30, 300], got {dpi}")
    result, indices = plan_animation(result, fps, speed, dpi, until)
    title = _clean_title(title or result.scenario_id)
    anim = animation_figure(result, title, dpi=dpi)
    try:
        frames = anim.frames(indices)
        if suffix == ".gif":
            data = _gif(frames, fps)
            return atomic_write_bytes(path, data)
        if suffix == ".html":
            times = [float(result.time[int(k)]) for k in indices]
            return atomic_write_text(path, _html_player(frames, fps, anim.title, times))
        return _mp4(frames, fps, path)
    finally:
        plt.close(anim.fig)


def _gif(frames: Iterator[np.ndarray], fps: float) -> bytes:
    """An endless GIF of the frames (Pillow; each frame quantised to 256 colours)."""
    from PIL import Image

    images = [Image.fromarray(f).quantize(colors=256, method=Image.Quantize.MEDIANCUT)
              for f in frames]  # fmt: skip
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:],
                   duration=round(1000.0 / fps), loop=0, disposal=1)  # fmt: skip
    return buf.getvalue()


def _html_player(frames: Iterator[np.ndarray], fps: float, title: str,
                 times: list[float]) -> str:  # fmt: skip
    """A self-contained page: the frames as embedded PNG images (256 colours), a
    play/pause button and a time slider (plain JavaScript, nothing fetched). The slider
    runs over 0 … n − 1, the label shows frame i + 1 of n; ``#frame=K`` (1 … n, or
    ``last``) in the address opens it paused at frame K; keys ←/→ step, Home/End jump,
    space plays/pauses."""
    import base64

    from PIL import Image

    encoded = []
    for f in frames:
        buf = io.BytesIO()
        Image.fromarray(f).quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(
            buf, format="PNG", optimize=False)  # fmt: skip
        encoded.append("data:image/png;base64," + base64.b64encode(buf.getvalue()).decode())
    return fill_template(_PLAYER, {
        "TITLE": html_text(title), "FRAMES": script_json(encoded),
        "TIMES": script_json(times), "FPS": f"{fps:g}", "LAST": str(len(encoded) - 1)})


_PLAYER = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>__TITLE__</title>
<style>body{font-family:sans-serif;margin:1em}#view{max-width:100%;border:1px solid #ccc}
#bar{display:flex;gap:.6em;align-items:center;margin-top:.4em}#pos{flex:1}
#label{font-variant-numeric:tabular-nums;min-width:16em}</style></head>
<body><h1 style="font-size:1.1em">__TITLE__</h1>
<img id="view" alt="animation frame">
<div id="bar"><button id="play" type="button">pause</button>
<input id="pos" type="range" min="0" max="__LAST__" value="0" step="1" aria-label="frame">
<span id="label"></span></div>
<script>
"use strict";
const frames = __FRAMES__;
const times = __TIMES__;
const view = document.getElementById("view"), pos = document.getElementById("pos");
const label = document.getElementById("label"), play = document.getElementById("play");
const n = frames.length;
let k = 0, running = true;
function show(i) { k = Math.max(0, Math.min(n - 1, i)); view.src = frames[k]; pos.value = k;
  label.textContent = "t = " + times[k].toFixed(2) + " s (frame " + (k + 1) + " / " + n + ")";
  document.body.dataset.frame = String(k + 1); }
function pause() { running = false; play.textContent = "play"; }
pos.addEventListener("input", () => { pause(); show(Number(pos.value)); });
play.addEventListener("click", () => { running = !running;
  play.textContent = running ? "pause" : "play"; });
document.addEventListener("keydown", (e) => {
  const step = {ArrowLeft: -1, ArrowRight: 1}[e.key];
  if (step) { pause(); show(k + step); }
  else if (e.key === "Home") { pause(); show(0); }
  else if (e.key === "End") { pause(); show(n - 1); }
  else if (e.key === " ") { play.click(); } else { return; }
  e.preventDefault(); });
setInterval(() => { if (running) { show((k + 1) % n); } }, 1000 / __FPS__);
const want = /^#frame=(last|[0-9]+)$/.exec(location.hash);
if (want) { pause(); show(want[1] === "last" ? n - 1 : Number(want[1]) - 1); } else { show(0); }
document.body.dataset.ready = "1";
</script></body></html>
"""


def _mp4(frames: Iterator[np.ndarray], fps: float, path: Path) -> Path:
    """H.264 MP4 through ffmpeg (raw RGB frames on its standard input), written next to
    ``path`` and moved into place."""
    import os
    import shutil
    import subprocess

    exe = shutil.which("ffmpeg")
    if exe is None:
        raise SeacraneInputError("--out: MP4 needs ffmpeg, which is not installed here; "
                                 "write a .gif or .html instead")
    first = next(frames)
    h, w = first.shape[:2]
    tmp = path.with_name(f".{path.name}.seacrane-tmp-{os.getpid()}.mp4")
    cmd = [exe, "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s",
           f"{w}x{h}", "-r", f"{fps:g}", "-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
           "-pix_fmt", "yuv420p", "-vcodec", "libx264", str(tmp)]  # fmt: skip
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert proc.stdin is not None
        proc.stdin.write(first.tobytes())
        for f in frames:
            proc.stdin.write(f.tobytes())
        proc.stdin.close()
        err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
        if proc.wait() != 0:
            raise OSError(f"ffmpeg failed: {err.strip()[:300]}")
        os.replace(tmp, path)
    except BaseException:
        proc.kill()
        tmp.unlink(missing_ok=True)
        raise
    return path


def render_frame(result: SimulationResult, k: int, dpi: int = 72) -> np.ndarray:
    """One frame (sample ``k``) as an RGB array, as the animation draws it."""
    anim = animation_figure(result, dpi=dpi)
    try:
        return next(anim.frames(np.array([k])))
    finally:
        plt.close(anim.fig)
