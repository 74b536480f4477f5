"""Metrics on hand-made results with known answers."""

import math

import numpy as np
import pytest

from seacrane.loop import metrics
from seacrane.loop.result import SIGNALS, SimulationResult


def make(t, **series):
    n = t.size
    base = {name: np.zeros(n) for name in SIGNALS}
    base["time"] = t
    base.update(series)
    return SimulationResult("synthetic", base, target_payload_y=0.5)


def test_bands_use_the_window_after_five_seconds():
    t = np.arange(0, 10.001, 0.01)
    payload = 0.5 + np.where(t < 5, 0.3, 0.01 * np.sin(t))
    theta = np.where(t < 5, 0.2, 0.004 * np.cos(t))
    r = make(t, payload_y=payload, sway_theta=theta)
    assert metrics.payload_band_m(r) == pytest.approx(np.max(np.abs(0.01 * np.sin(t[t >= 5]))))
    assert metrics.sway_band_rad(r) == pytest.approx(np.max(np.abs(0.004 * np.cos(t[t >= 5]))))
    assert metrics.peak_sway_rad(r) == pytest.approx(0.2)
    assert metrics.rms_sway_rad(r) == pytest.approx(np.sqrt(np.mean(theta**2)))


def test_settle_times():
    t = np.arange(0, 10.001, 0.01)
    trolley = np.minimum(t / 2.0, 1.0) * 0.5  # ramps to 0.5 m at 2 s
    r = make(t, trolley_y=trolley, payload_y=trolley)
    # payload within 0.02 m of 0.5 after 1.92 s; trolley within 2 % (0.01 m) after 1.96 s
    assert metrics.settle_time_s(r) == pytest.approx(1.93, abs=0.006)
    assert metrics.trolley_settle_time_s(r) == pytest.approx(1.97, abs=0.006)
    rolled = make(t, trolley_y=trolley, payload_y=trolley, ship_roll=0.01 * np.sin(t))
    assert math.isnan(metrics.trolley_settle_time_s(rolled))
    never = make(t, payload_y=np.zeros_like(t))
    assert math.isnan(metrics.settle_time_s(never))


def test_force_metrics():
    t = np.arange(5) * 0.01
    f = np.array([0.0, 2.0, -1.0, -1.0, 3.0])
    r = make(t, force=f, force_command=f)
    assert metrics.peak_force_N(r) == 3.0
    assert metrics.control_tv_N(r) == 2 + 3 + 0 + 4


def test_compute_all_names_every_metric():
    t = np.arange(0, 6, 0.01)
    r = make(t, payload_y=np.full_like(t, 0.5))
    out = metrics.compute_all(r)
    assert set(out) == set(metrics.METRICS)
