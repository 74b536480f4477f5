"""Issue 18, the figures and the landing metric: what a figure shows is what the claim
judges (the touchdown, the spread over seeds, one unit per axis, readable zooms)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from seacrane.loop import metrics
from seacrane.loop.result import SIGNALS, SimulationResult


def _landing_like(payload_follows_deck: bool) -> SimulationResult:
    """A landing run by hand: the deck heaves 0.03 m about 0.15 m; the payload holds its
    planned height 0.4 m (a crane that ignores the deck) or follows the deck's motion."""
    t = np.arange(0.0, 10.001, 0.01)
    deck_z = 0.15 + 0.03 * np.sin(1.1 * t)
    z_ref = np.full(t.size, 0.4)
    payload_z = z_ref + (deck_z - 0.15 if payload_follows_deck else 0.0)
    base = {name: np.zeros(t.size) for name in SIGNALS}
    base.update(time=t, payload_x=np.full(t.size, 0.3), payload_y=np.full(t.size, 0.5),
                payload_z=payload_z, payload_z_ref=z_ref, deck_z=deck_z,
                deck_z_dot=0.033 * np.cos(1.1 * t))  # fmt: skip
    return SimulationResult("synthetic-landing", base, target_payload_y=0.5,
                            meta={"target_payload_x_m": 0.3, "target_payload_z_m": 0.4,
                                  "deck_x_m": 0.3, "deck_y_m": 0.5, "deck_z_m": 0.15})


class TestLandingHeightMetric:
    """`payload_band_z_m` in a landing is the error of the clearance above the moving deck
    (the compensated plan), not of the height planned for a ship at rest."""

    @pytest.mark.parametrize("compiled", [False, True])
    def test_a_payload_that_follows_the_deck_has_no_height_error(self, compiled):
        follows = metrics.compute_all(_landing_like(True), compiled=compiled)
        ignores = metrics.compute_all(_landing_like(False), compiled=compiled)
        assert follows["payload_band_z_m"] == pytest.approx(0.0, abs=1e-12)
        assert follows["payload_rms_z_m"] == pytest.approx(0.0, abs=1e-12)
        late = np.arange(0.0, 10.001, 0.01) >= 5.0
        deck = 0.03 * np.sin(1.1 * np.arange(0.0, 10.001, 0.01))[late]
        assert ignores["payload_band_z_m"] == pytest.approx(np.max(np.abs(deck)))
        assert ignores["payload_rms_z_m"] == pytest.approx(np.sqrt(np.mean(deck**2)))

    def test_no_deck_keeps_the_height_planned_on_a_ship_at_rest(self):
        r = _landing_like(False)
        r.signals["deck_z"][:] = -np.inf
        del r.meta["deck_z_m"]
        assert metrics.compute_all(r)["payload_band_z_m"] == pytest.approx(0.0, abs=1e-12)

    def test_the_compensated_landing_holds_its_height_better(self):
        from seacrane.loop.simulate import simulate
        from seacrane.study.scenarios import load_scenario

        on = metrics.compute_all(simulate(load_scenario("landing")), compiled=True)
        off = metrics.compute_all(simulate(load_scenario("landing-nocomp")), compiled=True)
        assert math.isfinite(on["payload_band_z_m"])
        assert on["payload_band_z_m"] * 10 <= off["payload_band_z_m"], (on, off)
        doc = " ".join((Path(__file__).resolve().parents[1] / "docs" / "controllers.md")
                       .read_text(encoding="utf-8").split())  # fmt: skip
        assert (f"the band is {1e3 * on['payload_band_z_m']:.1f} mm with compensation and "
                f"{1e3 * off['payload_band_z_m']:.0f} mm without") in doc


@pytest.fixture(scope="module")
def landing_runs():
    from seacrane.loop.simulate import simulate
    from seacrane.study.scenarios import load_scenario

    sc = load_scenario("landing")
    return simulate(sc), simulate(sc, "fsmc")


def _texts(fig) -> str:
    parts = [fig._suptitle.get_text() if fig._suptitle else ""]
    for ax in fig.axes:
        parts.append(ax.get_title())
        parts.append(ax.get_ylabel())
        parts += [t.get_text() for t in ax.texts]
        legend = ax.get_legend()
        if legend is not None:
            parts += [t.get_text() for t in legend.get_texts()]
    return "\n".join(parts)


class TestLandingFigure:
    """landing.png shows Z_p − Z_deck, its rate, the touchdown with its velocity, and the
    rope length."""

    def test_touchdown_and_clearance_are_drawn(self, landing_runs):
        import matplotlib.pyplot as plt

        from seacrane.study.plots import three_d_figure

        run, _ = landing_runs
        m = metrics.compute_all(run)
        fig = three_d_figure(run)
        try:
            text = _texts(fig)
            assert "height above deck [m]" in text and "rope length [m]" in text
            assert f"v = {m['touchdown_velocity_m_per_s']:+.3g} m/s" in text
            gap = next(ax for ax in fig.axes if ax.get_ylabel() == "height above deck [m]")
            drawn = [ln for ln in gap.get_lines() if ln.get_label() == "$Z_p - Z_{deck}$"]
            assert np.allclose(drawn[0].get_ydata(), run["payload_z"] - run["deck_z"])
            marker = [ln for ln in gap.get_lines() if ln.get_label() == "touchdown"]
            assert marker[0].get_xdata()[0] == pytest.approx(m["touchdown_time_s"])
        finally:
            plt.close(fig)

    def test_run_draws_the_landing_figure_for_a_3d_run(self, landing_runs):
        """`seacrane run landing` draws `scenario_figure`: a 3-D run gets the 3-D panels."""
        import matplotlib.pyplot as plt

        from seacrane.study.plots import scenario_figure

        fig = scenario_figure(landing_runs[0])
        try:
            assert "height above deck [m]" in _texts(fig)
        finally:
            plt.close(fig)


class TestPlanarVersus3dFigure:
    def test_landing_side_by_side_shows_what_differs(self, landing_runs):
        import matplotlib.pyplot as plt

        from seacrane.study.plots import three_d_comparison_figure

        three_d, planar = landing_runs
        fig = three_d_comparison_figure([planar, three_d], ["planar", "3-D"])
        try:
            for ax in fig.axes:  # no panel of a signal that is 0 in every run
                for ln in ax.get_lines():
                    y = np.asarray(ln.get_ydata(), dtype=float)
                    if y.size > 2:
                        assert np.ptp(y[np.isfinite(y)]) > 0, ax.get_title()
            text = _texts(fig)
            for r in (planar, three_d):
                v = metrics.compute_all(r)["touchdown_velocity_m_per_s"]
                assert f"touchdown: {v:+.3g} m/s" in text
        finally:
            plt.close(fig)

    def test_oblique_zoom_is_set_by_the_runs_that_fit(self):
        import matplotlib.pyplot as plt

        from seacrane.loop.simulate import simulate
        from seacrane.study.plots import three_d_comparison_figure
        from seacrane.study.scenarios import load_scenario

        planar = simulate(load_scenario("sea-oblique-planar"))
        three_d = simulate(load_scenario("sea-oblique"))
        fig = three_d_comparison_figure([planar, three_d], ["planar", "3-D"])
        try:
            zoomed = [ax for ax in fig.axes if "zoomed" in ax.get_title()]
            assert len(zoomed) == 2
            for ax in zoomed:
                labels = {ln.get_label() for ln in ax.get_lines()}
                assert "planar" not in labels and "3-D" in labels  # no wall of lines
                assert any("planar: peak" in t.get_text() for t in ax.texts)
        finally:
            plt.close(fig)


class TestShipMotionUnits:
    def test_angles_and_heave_on_separate_axes(self, landing_runs):
        import matplotlib.pyplot as plt

        from seacrane.study.plots import three_d_figure

        fig = three_d_figure(landing_runs[0])
        try:
            labels = {ax.get_ylabel() for ax in fig.axes}
            assert "roll, pitch [mrad]" in labels and "heave z [m]" in labels
            assert "ship motion" not in labels
            for ax in fig.axes:  # no axis holds both an angle and the heave
                names = " ".join(ln.get_label() for ln in ax.get_lines())
                assert not ("heave" in names and "roll" in names), ax.get_ylabel()
        finally:
            plt.close(fig)


class TestForceAnnotation:
    def test_full_scale_peak_force_is_named_in_g_with_no_limit(self):
        import dataclasses

        import matplotlib.pyplot as plt

        from seacrane.loop.simulate import simulate
        from seacrane.study.plots import three_d_figure
        from seacrane.study.scaling import froude_scale
        from seacrane.study.scenarios import load_scenario

        sc = froude_scale(load_scenario("sea-oblique"), 25.0, "sea-oblique-full-scale")
        run = simulate(dataclasses.replace(sc, simulation=dataclasses.replace(
            sc.simulation, duration=10.0)))  # fmt: skip
        peak = float(np.max(np.abs(run["force"])))
        g = peak / sc.crane.trolley_mass / sc.crane.gravity
        fig = three_d_figure(run)
        try:
            text = _texts(fig)
            assert f"≈ {g:.2g} g × m_t" in text and "no force limit set" in text
        finally:
            plt.close(fig)


    def test_drive_limits_without_a_force_limit_are_named(self):
        """A run with [actuator] limits but no force limit does not say "actuator limits
        not modelled": it names the limits that act."""
        import dataclasses

        import matplotlib.pyplot as plt

        from seacrane.loop.simulate import simulate
        from seacrane.plant.actuator import ActuatorLimits
        from seacrane.study.plots import three_d_figure
        from seacrane.study.scenarios import load_scenario

        sc = load_scenario("harmonic-3d").with_simulation(duration=2.0)
        sc = dataclasses.replace(sc, actuator=ActuatorLimits(trolley_accel_max=2.0,
                                                             gantry_speed_max=1.0))
        fig = three_d_figure(simulate(sc))
        try:
            text = _texts(fig)
            assert "drive limits: trolley accel, gantry speed" in text
            assert "not modelled" not in text
        finally:
            plt.close(fig)


class TestSeedSpread:
    """A multi-seed claim's figure says which seed it draws and shades the spread."""

    def test_envelope_is_the_min_max_over_the_runs(self, landing_runs):
        from seacrane.study.plots import Envelope

        a, b = landing_runs
        env = Envelope("2 runs", "run a")
        env.add(a)
        env.add(b)
        s = env.spread()
        n = min(a.time.size, b.time.size)
        low, high = s.band("sway_theta")
        assert np.array_equal(low[:n], np.minimum(a["sway_theta"][:n], b["sway_theta"][:n]))
        assert np.array_equal(high[:n], np.maximum(a["sway_theta"][:n], b["sway_theta"][:n]))
        assert s.time.size == max(a.time.size, b.time.size) and s.count == 2

    def test_reproduce_figures_name_the_seed_and_shade_the_spread(self, tmp_path,
                                                                   monkeypatch):  # fmt: skip
        import matplotlib.pyplot as plt

        from seacrane.study import plots, reproduce

        seen = {}
        real = plots.three_d_figure

        def spy(result, title="", band_m=None, band_rad=None, spread=None):
            seen[result.scenario_id] = spread
            fig = real(result, title, band_m, band_rad, spread)
            seen[result.scenario_id + ".text"] = _texts(fig)
            seen[result.scenario_id + ".bands"] = sum(
                len(ax.collections) for ax in fig.axes)
            return fig

        monkeypatch.setattr(reproduce, "three_d_figure", spy)
        monkeypatch.setattr(reproduce, "ENSEMBLE_SEEDS", 3)
        reproduce.reproduce(tmp_path, ["sea-oblique"])
        plt.close("all")
        spread = seen["sea-oblique"]
        assert spread is not None and spread.count == 3
        assert "curves: seed 7" in seen["sea-oblique.text"]
        assert "min–max over seeds 0–2" in seen["sea-oblique.text"]
        assert (tmp_path / "sea-oblique.png").stat().st_size > 0


class TestSeedNamed:
    def test_a_figure_seed_outside_the_ensemble_says_so(self):
        from seacrane.study.reproduce import _envelope

        assert _envelope("sea-oblique").own == "seed 7"
        assert "not one of them" in _envelope("exp3").own  # seed 102
        assert "heave 40°" in _envelope("landing").own

    def test_a_rig_run_does_not_claim_an_ideal_drive(self):
        import matplotlib.pyplot as plt

        from seacrane.loop.simulate import simulate
        from seacrane.study.plots import scenario_figure
        from seacrane.study.scenarios import load_scenario

        sc = load_scenario("exp3")
        fig = scenario_figure(simulate(sc.with_simulation(duration=6.0)))
        try:
            text = _texts(fig)
            assert "voltage clipped" in text and "ideal drive" not in text
        finally:
            plt.close(fig)
