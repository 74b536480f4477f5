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
