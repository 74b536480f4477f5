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
