"""The figures: the scenario's own bands, the zoom after band_start, legends off the data,
no empty panel, and no failure on a run that stopped at its first samples."""

from __future__ import annotations

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pytest

from seacrane.loop.simulate import simulate
from seacrane.study.plots import (
    campaign_figure,
    comparison_figure,
    criteria,
    scenario_figure,
    three_d_comparison_figure,
    three_d_figure,
)
from seacrane.study.scenarios import load_scenario


@pytest.fixture(scope="module")
def runs():
    return {sid: simulate(load_scenario(sid)) for sid in ("fig4", "fig6", "sea-oblique")}


def _bands(ax) -> list[float]:
    """Half-heights of the axhspan bands of ``ax``."""
    return [round(p.get_height() / 2, 12) for p in ax.patches if hasattr(p, "get_height")]


def test_bands_are_the_scenarios_criteria(runs):
    r = runs["fig6"]
    assert criteria(r) == (0.04, 0.05)
    fig = scenario_figure(r)
    try:
        titles = {ax.get_title(): ax for ax in fig.axes}
        err = next(ax for t, ax in titles.items() if "payload error" in t)
        sway = next(ax for t, ax in titles.items() if "sway" in t)
        assert 0.04 in _bands(err) and 0.05 in _bands(sway)
        # zoomed to the window after band_start: the band fills most of the axis
        assert err.get_ylim()[1] < 0.2 and sway.get_ylim()[1] < 0.2
    finally:
        plt.close(fig)


def test_no_empty_panel_and_legends_outside(runs):
    for r, fn in ((runs["fig4"], scenario_figure), (runs["sea-oblique"], three_d_figure)):
        fig = fn(r)
        try:
            fig.canvas.draw()
            for ax in fig.axes:
                lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 1]
                assert lines, ax.get_title()
                assert any(np.ptp(np.asarray(ln.get_ydata(), float)) > 0 for ln in lines), (
                    ax.get_title())  # not a flat, empty-looking panel
                legend = ax.get_legend()
                if legend is not None:
                    box, frame = legend.get_window_extent(), ax.get_window_extent()
                    assert box.x0 >= frame.x1 - 1, ax.get_title()  # right of the data
        finally:
            plt.close(fig)
    titles = [ax.get_title() for ax in scenario_figure(runs["fig4"]).axes]
    plt.close("all")
    assert not any("MH roll" in t or "estimation" in t for t in titles)  # a still ship


def test_force_and_sliding_are_not_flattened_by_the_first_spike(runs):
    r = runs["fig4"]
    fig = scenario_figure(r)
    try:
        force = next(ax for ax in fig.axes if "force" in ax.get_title())
        late = np.abs(r["force"][r.time >= 5.0]).max()
        assert force.get_ylim()[1] <= max(2 * late, 0.6) < np.abs(r["force"]).max() / 10
        assert any("off-scale" in t.get_text() for t in force.texts)
    finally:
        plt.close(fig)


@pytest.mark.parametrize("n", [0, 1, 2])
def test_a_run_stopped_at_once_still_draws(runs, n):
    for sid, fn in (("fig4", scenario_figure), ("sea-oblique", three_d_figure)):
        r = runs[sid]
        short = dataclasses.replace(r, signals={k: v[:n] for k, v in r.signals.items()},
                                    status="failed", message="stopped")
        for fig in (fn(short), comparison_figure([short, r], ["a", "b"]),
                    three_d_comparison_figure([short, r], ["a", "b"])):
            fig.canvas.draw()
            plt.close(fig)


def test_comparison_names_every_run_and_its_force():
    sc = load_scenario("fig5")
    rs = [simulate(sc, n) for n in ("fsmc", "smc")]
    fig = comparison_figure(rs, ["fsmc", "smc"], "fig5: fsmc vs smc")
    try:
        assert fig._suptitle.get_text() == "fig5: fsmc vs smc"
        assert any("force" in ax.get_title() for ax in fig.axes)
        styles = {(ln.get_linestyle(), ln.get_linewidth()) for ax in fig.axes[:1]
                  for ln in ax.get_lines()}
        assert len(styles) == 2  # identical runs stay apart: dash and width differ
        assert [t.get_text() for t in fig.legends[0].get_texts()][:2] == ["fsmc", "smc"]
    finally:
        plt.close(fig)


def test_campaign_figure_draws_the_threshold():
    rng = np.random.default_rng(1)
    values = {"fsmc": {"payload_band_m": rng.uniform(0, 0.01, 50)},
              "lqr": {"payload_band_m": rng.uniform(0, 0.004, 50)}}
    fig = campaign_figure(values, [("payload_band_m", "<=", 0.005)], {"payload_band_m": "m"})
    try:
        ax = fig.axes[0]
        assert any(np.allclose(ln.get_xdata(), 0.005) for ln in ax.get_lines())
        assert len([ln for ln in ax.get_lines() if len(ln.get_xdata()) == 50]) == 2
    finally:
        plt.close(fig)
