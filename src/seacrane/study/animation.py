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
from collections.abc import Iterator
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

__all__ = ["FORMATS", "Scene", "scene", "ship_to_reference", "animation_figure", "animate"]

FORMATS = (".gif", ".html", ".mp4")
"""Output formats, by file suffix."""

MAX_FRAMES = 600
"""At most this many frames per animation (a longer run is sampled more sparsely: it plays
faster than asked); a GIF holds every frame in memory while it is written."""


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
    trolley = gen.trolley_position(float(result["trolley_y"][k]), roll, pitch, heave, h,
                                   float(result["gantry_x"][k]))  # fmt: skip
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
    moved = {name: ship_to_reference(*pts, roll, pitch, heave) for name, pts in outline.items()}
    return Scene(float(result.time[k]), tuple(trolley), payload, target, moved["hull"],
                 moved["rail"], moved["hull_side"], moved["rail_side"], deck)


def _frames(result: SimulationResult, fps: float, speed: float) -> np.ndarray:
    """Sample indices of the frames: one every 1/(fps) s of screen time at ``speed``× real
    time, at most `MAX_FRAMES`."""
    t = result.time
    if t.size < 2:
        return np.arange(t.size)
    step = max(1, round(speed / (fps * float(t[1] - t[0]))))
    idx = np.arange(0, t.size, step)
    if idx.size > MAX_FRAMES:
        idx = np.linspace(0, t.size - 1, MAX_FRAMES).round().astype(int)
    return idx


class _Animator:
    """The figure and its artists; `draw` moves them to sample k."""

    def __init__(self, result: SimulationResult, title: str, dpi: int = 72) -> None:
        self.result = result
        self.title = title
        self.outline = _outline(result)
        band_m, band_rad = criteria(result)
        col = OKABE_ITO
        h = float(result.meta["crane_height_m"])
        self.fig = plt.figure(figsize=(11, 7.2), dpi=dpi)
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
        self.fig.suptitle(title, fontsize=11, x=0.42, y=0.985)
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
    """The animation's figure and artists, at sample 0 (``.draw(k)`` moves to sample k)."""
    if result.time.size < 2:
        raise SeacraneInputError(f"animate: the run of {result.scenario_id!r} has "
                                 f"{result.time.size} samples; nothing moves ({result.message})")
    need = ("crane_height_m",)
    missing = [m for m in need if m not in result.meta]
    if missing:
        raise SeacraneInputError(
            f"animate: the run has no {missing[0]} in its metadata (written by seacrane "
            f"before the animation existed); rerun the scenario")
    anim = _Animator(result, title or result.scenario_id, dpi)
    anim.draw(0)
    return anim


def animate(result: SimulationResult, out: str | Path, *, fps: float = 15.0,
            speed: float = 1.0, dpi: int = 72, title: str = "") -> Path:  # fmt: skip
    """Write the animation of ``result`` to ``out`` (.gif, .html or .mp4), atomically.

    Parameters
    ----------
    result : SimulationResult
        A run (3-D or planar).
    out : path
        The output file; its suffix picks the format (`FORMATS`).
    fps : float
        Frames per second of the output, in (0, 60].
    speed : float
        Screen time per simulated time: 1 real time, 2 twice as fast; in (0, 100].
    dpi : int
        Resolution of the frames, in [30, 300].
    title : str
        The figure title (default: the scenario id).
    """
    path = Path(out)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise SeacraneInputError(f"--out: must end in {', '.join(FORMATS)}, got {path.name!r}")
    if not (0.0 < fps <= 60.0):
        raise SeacraneInputError(f"--fps: must be in (0, 60], got {fps:g}")
    if not (0.0 < speed <= 100.0):
        raise SeacraneInputError(f"--speed: must be in (0, 100], got {speed:g}")
    if not (30 <= dpi <= 300):
        raise SeacraneInputError(f"--dpi: must be in [30, 300], got {dpi}")
    if suffix == ".mp4":
        import shutil

        if shutil.which("ffmpeg") is None:
            raise SeacraneInputError("--out: MP4 needs ffmpeg, which is not installed here; "
                                     "write a .gif or .html instead")
    anim = animation_figure(result, title, dpi=dpi)
    indices = _frames(result, fps, speed)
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
    play/pause button and a time slider (plain JavaScript, nothing fetched)."""
    import base64
    import html
    import json

    from PIL import Image

    encoded = []
    for f in frames:
        buf = io.BytesIO()
        Image.fromarray(f).quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(
            buf, format="PNG", optimize=False)  # fmt: skip
        encoded.append("data:image/png;base64," + base64.b64encode(buf.getvalue()).decode())
    return _PLAYER.replace("__TITLE__", html.escape(title)).replace(
        "__FRAMES__", json.dumps(encoded)).replace("__FPS__", f"{fps:g}").replace(
        "__COUNT__", str(len(encoded))).replace("__TIMES__", json.dumps(times))  # fmt: skip


_PLAYER = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>__TITLE__</title>
<style>body{font-family:sans-serif;margin:1em}#view{max-width:100%;border:1px solid #ccc}
#bar{display:flex;gap:.6em;align-items:center;margin-top:.4em}#pos{flex:1}</style></head>
<body><h1 style="font-size:1.1em">__TITLE__</h1>
<img id="view" alt="animation frame">
<div id="bar"><button id="play" type="button">pause</button>
<input id="pos" type="range" min="0" max="__COUNT__" value="0" step="1">
<span id="label"></span></div>
<script>
"use strict";
const frames = __FRAMES__;
const times = __TIMES__;
const view = document.getElementById("view"), pos = document.getElementById("pos");
const label = document.getElementById("label"), play = document.getElementById("play");
pos.max = frames.length - 1;
let k = 0, running = true;
function show(i) { k = i; view.src = frames[i]; pos.value = i;
  label.textContent = "t = " + times[i].toFixed(2) + " s (frame " + (i + 1) + " / "
    + frames.length + ")"; }
pos.addEventListener("input", () => { running = false; play.textContent = "play";
  show(Number(pos.value)); });
play.addEventListener("click", () => { running = !running;
  play.textContent = running ? "pause" : "play"; });
setInterval(() => { if (running) show((k + 1) % frames.length); }, 1000 / __FPS__);
show(0);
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
