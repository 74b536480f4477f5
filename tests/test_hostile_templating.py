"""Hostile content in the pages seacrane writes and in the runs `seacrane animate` reads
(issue 18): strings that reach ``report.html`` or the animation player stay text, a
placeholder in a title is not expanded, and a crafted ``.npz`` (bad time vector, non-finite
or absurd signal, damaged header, a frame budget blown by ``--dpi``) ends in exit 2 with one
line naming the array or field, before any frame is drawn: never exit 3, never minutes.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from seacrane.cli import main
from seacrane.loop.simulate import simulate
from seacrane.study.scenarios import load_scenario

HOSTILE = '"><img src=x onerror=alert(1)><!--<script>alert(2)</script>'
"""Markup that must arrive as text wherever a name or message enters a page."""


@pytest.fixture(scope="module")
def run():
    """A short 3-D run with a landing deck (every signal the animation draws)."""
    return simulate(load_scenario("landing").with_simulation(duration=2.0))


def _operability(name: str) -> dict:
    return {"hs_edges_m": [0.0, 1.0, 2.0], "period_edges_s": [4.0, 6.0],
            "occurrence": [[0.5], [0.5]], "period_kind": "tz", "criterion": "x < 1",
            "workable_probability": 0.9,
            "controllers": {name: {"success": [[1.0], [None]], "ci_low": [[0.8], [None]],
                                   "ci_high": [[1.0], [None]], "runs": [[5], [0]],
                                   "operability": 0.5, "expected_success": 0.5}}}


class TestTemplating:
    """Every string that enters a page is escaped for its context; the player's
    placeholders are filled in one pass."""

    def test_heatmap_controller_name_is_text_in_attributes_and_headings(self):
        from seacrane.study.report import heatmap_section

        name = f"ctl.py:{HOSTILE}"
        out = heatmap_section(_operability(name))
        assert "<img" not in out and "<script" not in out and "<!--" not in out
        assert 'aria-label="success probability, ctl.py:&quot;&gt;&lt;img src=x' in out
        assert 'data-controller="ctl.py:&quot;&gt;&lt;img' in out

    def test_heatmap_page_in_a_browser_has_no_injected_element(self, tmp_path):
        from browser import check_page, chromium, open_page

        from seacrane.study.report import write_campaign_report

        chromium()
        page = write_campaign_report(tmp_path, f"# campaign {HOSTILE}\n\ntext\n",
                                     _operability(f"ctl.py:{HOSTILE}"))
        shown = open_page(page, 900, 700)
        check_page(shown, ["summary", "operability"])
        assert "<img src=\"x\"" not in shown.dom and "onerror=\"" not in shown.dom
        assert "alert(" not in "".join(shown.console)

    def test_series_json_cannot_end_or_change_its_script_element(self, run):
        from seacrane.study.report import timeseries_section

        hostile = dataclasses.replace(run, status="diverged", message=HOSTILE)
        out = timeseries_section({f"id{HOSTILE}": hostile})
        body = out.split('<script id="series-data" type="application/json">', 1)[1]
        data, rest = body.split("</script>", 1)
        assert rest == "</section>"  # the element ends where seacrane ends it
        assert "<" not in data and ">" not in data  # no </script>, no <!--
        parsed = json.loads(data)
        assert parsed[f"id{HOSTILE}"]["message"] == HOSTILE  # the text, intact
        assert "<option value=\"id&quot;&gt;&lt;img" in out

    def test_script_json_escapes_line_separators_and_refuses_nan(self):
        from seacrane.study.report import script_json

        assert script_json("a\u2028b\u2029</script>") == '"a\\u2028b\\u2029\\u003c/script\\u003e"'
        with pytest.raises(ValueError):
            script_json([float("nan")])

    def test_a_title_holding_a_placeholder_stays_text(self):
        from seacrane.study.animation import _html_player

        frames = iter([np.zeros((4, 4, 3), np.uint8), np.full((4, 4, 3), 200, np.uint8)])
        title = "__FRAMES__ __TIMES__ __FPS__ __LAST__ <b>"
        page = _html_player(frames, 10.0, title, [0.0, 0.1])
        assert page.count("data:image/png;base64,") == 2  # the frame list, once
        assert f"<title>{title.replace('<b>', '&lt;b&gt;')}</title>" in page
        assert "<b>" not in page

    def test_markup_in_the_markdown_tables_is_text(self):
        from seacrane.study.report import markdown_html

        out = markdown_html(f"# t\n\n| a | b |\n|---|---|\n| `{HOSTILE}` | **{HOSTILE}** |\n")
        assert "<img" not in out and "<script" not in out and "<!--" not in out

    def test_a_title_with_mathtext_or_control_characters(self, run, tmp_path):
        from seacrane.errors import SeacraneInputError
        from seacrane.study.animation import animate

        short = dataclasses.replace(run, signals={k: v[:21] for k, v in run.signals.items()})
        out = animate(short, tmp_path / "m.gif", fps=5, title=r"$\frac{1}{$ 50 % _^")
        assert out.read_bytes()[:6] == b"GIF89a"  # drawn as text, not parsed as TeX
        for title, what in (("bell\a", "control"), ("x" * 201, "at most 200")):
            with pytest.raises(SeacraneInputError, match=what):
                animate(short, tmp_path / "t.gif", title=title)
        assert not (tmp_path / "t.gif").exists()


def _npz(path: Path, result, signals: dict | None = None, header: dict | None = None,
         drop: tuple = ()) -> Path:
    """``result`` written as ``seacrane run`` writes it, with ``signals`` replaced (or
    added), ``header`` fields replaced and the arrays ``drop`` left out."""
    result.to_npz(path)
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    head = json.loads(str(arrays.pop("__header__")))
    head.update(header or {})
    arrays.update(signals or {})
    for name in drop:
        arrays.pop(name)
    np.savez(path, __header__=np.array(json.dumps(head)), **arrays)
    return path


def _animate(capsys, *args: str) -> tuple[int, list[str]]:
    code = main(["animate", *args])
    return code, capsys.readouterr().err.strip().splitlines()


def _refused(capsys, npz: Path, out: Path, field: str, *extra: str) -> None:
    start = time.perf_counter()
    code, lines = _animate(capsys, str(npz), "--out", str(out), *extra)
    assert code == 2, lines
    assert len(lines) == 1 and field in lines[0], lines
    assert npz.name in lines[0], lines  # which file
    assert time.perf_counter() - start < 20.0  # before any frame
    assert not out.exists()


class TestCraftedNpz:
    """A crafted run for ``animate``: every array and header field is checked before any
    work."""

    def test_all_nan_time(self, run, tmp_path, capsys):
        n = run.time.size
        npz = _npz(tmp_path / "nan.npz", run, {"time": np.full(n, np.nan)})
        _refused(capsys, npz, tmp_path / "o.gif", "time: must be finite")

    def test_decreasing_time_is_refused_at_once(self, run, tmp_path):
        npz = _npz(tmp_path / "down.npz", run, {"time": run.time[::-1].copy()})
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "seacrane", "animate", str(npz), "--out",
                               str(tmp_path / "o.gif")], capture_output=True, text=True,
                              timeout=120)
        assert done.returncode == 2, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and "down.npz: time: must increase strictly" in lines[0]
        assert time.perf_counter() - start < 60.0
        assert not (tmp_path / "o.gif").exists()

    def test_uneven_or_repeated_time(self, run, tmp_path, capsys):
        t = run.time.copy()
        t[5:] += 0.5 * (t[1] - t[0])
        _refused(capsys, _npz(tmp_path / "uneven.npz", run, {"time": t}), tmp_path / "o.gif",
                 "time: must be evenly spaced")
        t = run.time.copy()
        t[7] = t[6]
        _refused(capsys, _npz(tmp_path / "flat.npz", run, {"time": t}), tmp_path / "o.gif",
                 "time: must increase strictly")

    def test_shape_and_dtype(self, run, tmp_path, capsys):
        n = run.time.size
        _refused(capsys, _npz(tmp_path / "shape.npz", run,
                              {"sway_theta": np.zeros((n, 2))}), tmp_path / "o.gif",
                 "sway_theta: must be a 1-D array")
        _refused(capsys, _npz(tmp_path / "str.npz", run,
                              {"ship_roll": np.array(["a"] * n)}), tmp_path / "o.gif",
                 "ship_roll: must hold real numbers")
        _refused(capsys, _npz(tmp_path / "cplx.npz", run,
                              {"force": np.zeros(n, complex)}), tmp_path / "o.gif",
                 "force: must hold real numbers")

    def test_a_drawn_signal_missing(self, run, tmp_path, capsys):
        _refused(capsys, _npz(tmp_path / "nopitch.npz", run, drop=("ship_pitch",)),
                 tmp_path / "o.html", "ship_pitch: missing")

    def test_damaged_header(self, run, tmp_path, capsys):
        for name, header, field in (
                ("meta.npz", {"meta": [1, 2]}, "__header__.meta"),
                ("id.npz", {"scenario_id": 5}, "__header__.scenario_id"),
                ("esc.npz", {"scenario_id": "x\x1b[2Jy"}, "__header__.scenario_id"),
                ("yd.npz", {"target_payload_y": "far"}, "__header__.target_payload_y")):
            _refused(capsys, _npz(tmp_path / name, run, header=header), tmp_path / "o.gif",
                     field)
        for value in ("tall", None, -1.0, 1e30):
            meta = dict(run.meta, crane_height_m=value)
            _refused(capsys, _npz(tmp_path / "h.npz", run, header={"meta": meta}),
                     tmp_path / "o.gif", "__header__.meta.crane_height_m")
        meta = dict(run.meta, band_start_s="soon")
        _refused(capsys, _npz(tmp_path / "b.npz", run, header={"meta": meta}),
                 tmp_path / "o.gif", "__header__.meta.band_start_s")

    def test_the_frames_pixel_budget(self, run, tmp_path, capsys):
        # 2 s at 60 fps: 121 frames of 3300 x 2160 pixels at 300 dpi, 860 million pixels
        npz = _npz(tmp_path / "big.npz", run)
        code, lines = _animate(capsys, str(npz), "--out", str(tmp_path / "o.gif"), "--dpi",
                               "300", "--fps", "60")
        assert code == 2 and len(lines) == 1 and lines[0].startswith("seacrane: error: --dpi:")
        assert "million pixels" in lines[0] and not (tmp_path / "o.gif").exists()


class TestSignals:
    """A signal the animation draws must be finite and of a drawable size (``deck_z`` may
    be -inf: no deck)."""

    @pytest.mark.parametrize(("name", "value"), [("payload_y", np.inf),
                                                 ("ship_roll", np.nan),
                                                 ("trolley_y", -np.inf),
                                                 ("payload_z", 1e300),
                                                 ("sway_delta", 1e3),
                                                 ("deck_z", np.inf),
                                                 ("deck_z", np.nan)])
    def test_non_finite_or_absurd(self, run, tmp_path, capsys, name, value):
        v = np.asarray(run[name], dtype=float).copy()
        v[3] = value
        npz = _npz(tmp_path / "sig.npz", run, {name: v})
        _refused(capsys, npz, tmp_path / "o.gif", f"{name}: must be")

    def test_no_deck_is_drawn(self, run, tmp_path, capsys):
        v = np.full(run.time.size, -np.inf)  # a run without a landing deck
        npz = _npz(tmp_path / "nodeck.npz", run, {"deck_z": v})
        code, lines = _animate(capsys, str(npz), "--out", str(tmp_path / "o.gif"), "--fps",
                               "5")
        assert code == 0, lines
        assert (tmp_path / "o.gif").read_bytes()[:6] == b"GIF89a"

    def test_an_undrawn_signal_may_be_nan(self, run, tmp_path, capsys):
        # a controller without a sliding function leaves it NaN: not drawn, not refused
        npz = _npz(tmp_path / "nan-s.npz", run,
                   {"sliding": np.full(run.time.size, np.nan)})
        code, lines = _animate(capsys, str(npz), "--out", str(tmp_path / "o.html"), "--fps",
                               "5")
        assert code == 0, lines
