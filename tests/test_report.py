"""report.html: Markdown as the reports write it, the time series decimated without losing
an extreme, opened on the window after band_start with the criterion band, grid and axes,
the landing's heights and rope length, the figures in the paper's order in a grid with a
lightbox, and a page a fraction of the size of its figures (issue 18)."""

from __future__ import annotations

import base64
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from seacrane.loop.simulate import simulate
from seacrane.study.report import (
    FIGURE_WIDTH_PX,
    MAX_POINTS,
    _bucket_times,
    _minmax,
    figure_order,
    markdown_html,
    run_series,
    write_reproduce_report,
)
from seacrane.study.scenarios import load_scenario


def _floats(b64: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(b64), dtype="<f4")


@pytest.fixture(scope="module")
def runs():
    return {"fig5": simulate(load_scenario("fig5")),
            "landing": simulate(load_scenario("landing"))}


def test_markdown_emphasis_strong_and_code():
    out = markdown_html("*Required* claims must hold; **bold**, `a*b*c` and 2 * 3 * 4.\n")
    assert "<em>Required</em>" in out and "<strong>bold</strong>" in out
    assert "<code>a*b*c</code>" in out and "2 * 3 * 4" in out
    assert "*Required*" not in out


def test_minmax_keeps_every_extreme_within_the_point_budget():
    n = 100_001
    t = np.arange(n) * 0.01
    v = np.sin(t) * 1e-3
    v[31_337], v[77_777] = 5.0, -7.0  # one-sample spikes
    v[50_000:50_010] = np.nan
    k = max(1, -(-n // (MAX_POINTS // 2)))
    d, tt = _minmax(v, k), _bucket_times(t, k)
    assert d.size == tt.size <= MAX_POINTS
    assert np.nanmax(d) == 5.0 and np.nanmin(d) == -7.0
    assert np.all(np.diff(tt) >= 0) and tt[0] == 0.0 and tt[-1] == t[-1]
    assert np.array_equal(_minmax(v[:500], 1), v[:500], equal_nan=True)


def test_series_carry_the_band_and_the_landing_heights(runs):
    fig5, landing = run_series(runs["fig5"]), run_series(runs["landing"])
    names5 = [c["name"] for c in fig5["charts"]]
    names = [c["name"] for c in landing["charts"]]
    assert "payload and deck height" in names and "rope length l" in names
    assert "payload and deck height" not in names5 and "rope length l" not in names5
    chart = next(c for c in landing["charts"] if c["name"] == "payload and deck height")
    assert [line["label"] for line in chart["lines"]] == ["payload Z_p", "deck Z_deck"]
    z = _floats(chart["lines"][0]["v"])
    assert np.nanmax(z) == pytest.approx(np.max(runs["landing"]["payload_z"]), rel=1e-6)
    err = next(c for c in fig5["charts"] if c["name"] == "payload error Y_p − Y_d")
    band = runs["fig5"].meta["criteria_payload_band_m"]
    assert err["band"] == [-band, band]
    assert fig5["band_start"] == runs["fig5"].meta["band_start_s"]
    for run in (fig5, landing):
        assert _floats(run["t"]).size <= MAX_POINTS
        for c in run["charts"]:
            for line in c["lines"]:
                assert _floats(line["v"]).size == _floats(run["t"]).size


def test_figures_in_the_paper_order():
    order = ["fig4", "fig5", "fig5-nocomp", "exp1", "exp3", "landing", "landing-nocomp",
             "sea-oblique", "sea-oblique-planar", "landing-full-scale"]
    names = ["compensation", "exp1", "exp3", "fig4", "fig5", "fig5-nocomp",
             "landing-full-scale", "landing-nocomp", "landing-planar-vs-3d", "landing",
             "oblique", "roll_record", "sea-oblique", "sea-oblique-planar", "summary"]
    got = [p.stem for p in figure_order([Path(f"{n}.png") for n in names], order)]
    assert got == ["fig4", "fig5", "fig5-nocomp", "compensation", "exp1", "exp3",
                   "roll_record", "landing", "landing-planar-vs-3d", "landing-nocomp",
                   "sea-oblique", "sea-oblique-planar", "oblique", "landing-full-scale",
                   "summary"]


def test_report_page_zoom_band_lightbox_and_size(runs, tmp_path):
    import matplotlib.pyplot as plt
    from browser import check_page, chromium, open_page

    from seacrane.study.plots import save_figure, scenario_figure

    for sid, res in runs.items():
        save_figure(scenario_figure(res, sid), tmp_path / f"{sid}.png")
    shutil.copy(tmp_path / "fig5.png", tmp_path / "compensation.png")
    page = write_reproduce_report(tmp_path, "# claims\n\n*Required* claims hold.\n", runs)
    text = page.read_text(encoding="utf-8")
    pngs = sum(p.stat().st_size for p in tmp_path.glob("*.png"))
    assert len(text.encode()) < 0.5 * pngs  # the figures re-encoded, each embedded once
    assert text.count("data:image/png;base64,") == 3
    assert [m for m in re.findall(r'data-name="([^"]+)"', text)] == [
        "fig5.png", "landing.png", "compensation.png"]  # its fig5-nocomp did not run
    for data in re.findall(r"data:image/png;base64,([A-Za-z0-9+/=]+)", text):
        import io

        from PIL import Image

        with Image.open(io.BytesIO(base64.b64decode(data))) as im:
            assert im.width <= FIGURE_WIDTH_PX
    assert not re.search(r"(src|href)=[\"']?(https?:)?//", text)  # offline
    chromium()
    shown = open_page(page, 1300, 1600)
    check_page(shown, ["claims", "timeseries", "charts", "figures", "lightbox"])
    canvases = re.findall(r"<canvas [^>]*>", shown.dom)

    def attr(tag: str, name: str) -> str:
        return re.search(rf'{name}="([^"]*)"', tag).group(1)

    err = next(c for c in canvases if 'data-name="payload error Y_p − Y_d"' in c)
    band = runs["fig5"].meta["criteria_payload_band_m"]
    assert float(attr(err, "data-x0")) == runs["fig5"].meta["band_start_s"]
    assert float(attr(err, "data-x1")) == pytest.approx(runs["fig5"].time[-1])
    y0, y1 = float(attr(err, "data-y0")), float(attr(err, "data-y1"))
    assert -0.05 < y0 < -band and band < y1 < 0.05  # the band and the residual, not the transfer
    assert attr(err, "data-band") == f"{-band:g},{band:g}"
    assert min(int(attr(c, "data-points")) for c in canvases) > 100
    whole = open_page(page, 1300, 1600, "run=landing&view=whole").dom
    names = re.findall(r'<canvas [^>]*data-name="([^"]+)"', whole)
    assert "payload and deck height" in names and "rope length l" in names
    err = next(c for c in re.findall(r"<canvas [^>]*>", whole)
               if 'data-name="payload error Y_p − Y_d"' in c)
    assert float(attr(err, "data-x0")) == 0.0 and float(attr(err, "data-y1")) > 0.3
    box = open_page(page, 1000, 700, "figure=landing.png")
    assert 'data-open="landing.png"' in box.dom
    plt.close("all")
