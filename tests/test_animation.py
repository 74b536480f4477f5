"""The animation draws the model's geometry: the payload where the model puts it, the rope
from the trolley's suspension point, the ship's outline through the MH-to-reference
transform; and it writes GIF, HTML and (with ffmpeg) MP4 from the command line."""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
import sys

import numpy as np
import pytest

from seacrane.loop.simulate import simulate
from seacrane.plant import _model_generated as gen
from seacrane.study.animation import animation_figure, ship_to_reference
from seacrane.study.scenarios import load_scenario


@pytest.fixture(scope="module")
def run3d():
    sc = load_scenario("harmonic-3d")
    return simulate(sc.with_simulation(duration=6.0))


def test_the_scene_is_the_models_geometry(run3d):
    r = run3d
    h = r.meta["crane_height_m"]
    anim = animation_figure(r)
    try:
        for k in (0, 150, 400, len(r.time) - 1):
            anim.draw(k)
            phi, psi, z = r["ship_roll"][k], r["ship_pitch"][k], r["ship_heave"][k]
            payload = gen.payload_position(r["trolley_y"][k], r["sway_theta"][k],
                                           r["sway_delta"][k], phi, psi, z,
                                           r["rope_length"][k], h, r["gantry_x"][k])
            trolley = gen.trolley_position(r["trolley_y"][k], phi, psi, z, h, r["gantry_x"][k])
            # the MH-to-reference transform of the outline is the model's
            assert np.allclose(ship_to_reference(np.array([r["gantry_x"][k]]),
                                                 np.array([r["trolley_y"][k]]),
                                                 np.array([h]), phi, psi, z),
                               np.array(trolley)[:, None], atol=1e-12)
            for art in anim.lines.values():
                a = art["axis"]  # 1: astern view (Y, Z); 0: beam view (X, Z)
                px, pz = art["payload"].get_data()
                assert px[0] == pytest.approx(payload[a], abs=1e-9)
                assert pz[0] == pytest.approx(payload[2], abs=1e-9)
                rx, rz = art["rope"].get_data()
                assert (rx[0], rz[0]) == pytest.approx((trolley[a], trolley[2]), abs=1e-12)
                assert (rx[1], rz[1]) == pytest.approx((payload[a], payload[2]), abs=1e-9)
    finally:
        import matplotlib.pyplot as plt

        plt.close(anim.fig)


def test_the_payload_is_painted_where_the_model_puts_it(run3d):
    """In the rendered frame, the pixel at the payload's model position has the payload's
    colour (in both views)."""
    import matplotlib.colors as mcolors

    r = run3d
    k = 300
    anim = animation_figure(r)
    try:
        frame = list(anim.frames(np.array([k])))[0]
        height = frame.shape[0]
        colour = np.array(mcolors.to_rgb(next(iter(anim.lines.values()))["payload"]
                                         .get_color())) * 255  # fmt: skip
        for label, art in anim.lines.items():
            ax = anim.front if art["axis"] == 1 else anim.side
            point = (r["payload_y"][k] if art["axis"] == 1 else r["payload_x"][k],
                     r["payload_z"][k])
            x, y = ax.transData.transform(point)
            row, col = int(round(height - y)), int(round(x))
            pixel = frame[row, col].astype(float)
            assert np.max(np.abs(pixel - colour)) < 40, (label, pixel, colour)
    finally:
        import matplotlib.pyplot as plt

        plt.close(anim.fig)


def test_gif_and_html_are_written(run3d, tmp_path):
    from PIL import Image

    from seacrane.study.animation import _frames, animate

    short = dataclasses.replace(run3d, signals={k: v[:201] for k, v in run3d.signals.items()})
    gif = animate(short, tmp_path / "a.gif", fps=10)
    with Image.open(gif) as im:
        assert im.n_frames == len(_frames(short, 10, 1.0)) == 21
        im.seek(10)
        rgb = np.asarray(im.convert("RGB"), dtype=float)
        assert rgb.std() > 20  # not blank
    page = animate(short, tmp_path / "a.html", fps=10).read_text()
    assert page.count("data:image/png;base64,") == 21
    assert "http://" not in page and "https://" not in page  # offline
    from browser import chromium, open_page

    chromium()  # skips, with the reason, where no browser can be had
    shown = open_page(tmp_path / "a.html", 900, 700)
    assert not shown.console, shown.console[:3]
    assert 'data-ready="1"' in shown.dom and "(frame " in shown.dom
    assert shown.screenshot[..., :3].std() > 0.05


def _cli(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "seacrane", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=600)


def test_animate_command(tmp_path):
    run = tmp_path / "run"
    short = tmp_path / "short.toml"
    short.write_text('id = "short"\nduration = 2.0\nband_start = 1.0\n'
                     '[ship]\nkind = "harmonic"\nroll_amplitude = 0.02\n')
    done = _cli("run", str(short), "--out", str(run))
    assert done.returncode == 0, done.stderr
    done = _cli("animate", str(run / "short.npz"), "--out", str(tmp_path / "x.gif"))
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "x.gif").read_bytes()[:6] == b"GIF89a"
    done = _cli("animate", str(short), "--out", str(tmp_path / "x.html"), "--fps", "5")
    assert done.returncode == 0, done.stderr
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"PK\x03\x04 not a zip")
    import zipfile

    bomb = tmp_path / "bomb.npz"
    with zipfile.ZipFile(bomb, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        with z.open("time.npy", "w", force_zip64=True) as member:  # 2 GiB of zeros, packed
            block = bytes(2**24)
            for _ in range(129):
                member.write(block)
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, __header__=np.array([{"a": 1}], dtype=object))
    for args, field in ((["fig4", "--out", str(tmp_path / "x.avi")], "--out"),
                        (["fig4", "--out", str(tmp_path / "x.gif"), "--fps", "0"], "--fps"),
                        (["fig4", "--out", str(tmp_path / "x.gif"), "--speed", "nan"],
                         "--speed"),
                        ([str(bad), "--out", str(tmp_path / "y.gif")], "bad.npz"),
                        ([str(tmp_path), "--out", str(tmp_path / "y.gif")], "scenario"),
                        (["fig4", "--out", "/proc/x.gif"], "--out"),
                        (["fig4", "--out", str(tmp_path / "x.gif"), "--dpi", "5"], "--dpi"),
                        ([str(bomb), "--out", str(tmp_path / "y.gif")], "unpacks to"),
                        ([str(pickled), "--out", str(tmp_path / "y.gif")], "pickled.npz"),
                        (["/dev/zero", "--out", str(tmp_path / "y.gif")], "scenario")):
        done = _cli("animate", *args)
        assert done.returncode == 2, (args, done.stderr)
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and field in lines[0], (args, done.stderr)


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not installed")
def test_mp4_with_ffmpeg(run3d, tmp_path):
    from seacrane.study.animation import animate

    short = dataclasses.replace(run3d, signals={k: v[:101] for k, v in run3d.signals.items()})
    out = animate(short, tmp_path / "a.mp4", fps=10)
    assert out.stat().st_size > 1000
    assert b"ftyp" in out.read_bytes()[:64]


def test_the_player_slider_reaches_every_frame(run3d, tmp_path):
    """The slider runs over 0 … n − 1, the label counts 1 … n, and the last frame (the
    run's last sample) is reachable: ``#frame=last`` opens it, paused."""
    from browser import chromium, open_page

    from seacrane.study.animation import _frames, animate

    short = dataclasses.replace(run3d, signals={k: v[:196] for k, v in run3d.signals.items()})
    frames = _frames(short, 10, 1.0)
    assert frames[-1] == 195 and frames.size == 21  # 0, 10, …, 190 and the last, 195
    page = animate(short, tmp_path / "p.html", fps=10)
    text = page.read_text()
    assert 'min="0" max="20"' in text
    chromium()
    for fragment, shown in (("frame=last", 21), ("frame=1", 1), ("frame=999", 21)):
        dom = open_page(page, 900, 700, fragment).dom
        assert f'data-frame="{shown}"' in dom, fragment
        assert f"(frame {shown} / 21)" in dom, fragment
        assert 'max="20"' in dom
    last = open_page(page, 900, 700, "frame=last").dom
    assert f"t = {short.time[-1]:.2f} s" in last  # the run's end


def test_mp4_without_ffmpeg_is_refused_before_any_work(tmp_path):
    import os

    env = dict(os.environ, PATH=str(tmp_path))  # no ffmpeg on it
    done = subprocess.run([sys.executable, "-m", "seacrane", "animate", "fig6", "--out",
                           str(tmp_path / "x.mp4")], capture_output=True, text=True,
                          timeout=120, env=env)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "ffmpeg" in lines[0] and "animating" not in done.stderr
    assert list(tmp_path.iterdir()) == []


def test_until_and_the_readme_caption_agree_with_the_gif():
    """The README's caption names the command that made docs/figures/oblique.gif: its
    ``--until`` is the GIF's length, its ``--fps`` the GIF's frame rate; ``animate --help``
    gives the same defaults as `animate`."""
    import inspect
    import re
    from pathlib import Path

    from PIL import Image

    from seacrane.cli import build_parser
    from seacrane.study.animation import animate

    root = Path(__file__).resolve().parents[1]
    readme = " ".join((root / "README.md").read_text(encoding="utf-8").split())
    m = re.search(r"`seacrane animate sea-oblique --until (\S+) --fps (\S+) --dpi (\S+) "
                  r"--out oblique\.gif`: the first (\S+) s of the oblique sea \(without "
                  r"`--until`, the whole (\S+) s run; the defaults are (\S+) frames/s at "
                  r"(\S+) dpi\)", readme)
    assert m, "README: the oblique.gif caption"
    until, fps, dpi, first, whole, d_fps, d_dpi = m.groups()
    assert float(until) == float(first)
    assert float(whole) == load_scenario("sea-oblique").simulation.duration
    with Image.open(root / "docs" / "figures" / "oblique.gif") as im:
        durations = []
        for i in range(im.n_frames):
            im.seek(i)
            durations.append(im.info["duration"])
    assert durations[0] == round(1000 / float(fps))
    assert abs(sum(durations[:-1]) / 1000 - float(until)) < 1e-9  # first to last frame
    sub = next(a for a in build_parser()._actions if a.dest == "command").choices["animate"]
    defaults = {a.dest: a.default for a in sub._actions}
    params = inspect.signature(animate).parameters
    assert defaults["fps"] == params["fps"].default == float(d_fps)
    assert defaults["dpi"] == params["dpi"].default == int(d_dpi)
    assert defaults["until"] is params["until"].default is None
    assert "(default 12)" in sub.format_help() and "--until" in sub.format_help()
    script = (root / "scripts" / "docs_figures.py").read_text(encoding="utf-8")
    assert f"fps={float(fps):g}, dpi={dpi}, until={float(until)}" in script
