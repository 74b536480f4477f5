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


def test_three_d_metrics_on_known_series():
    t = np.arange(0, 10.001, 0.01)
    late = t >= 5
    ex = np.where(late, 0.03 * np.sin(t), 0.4)  # X error
    ey = np.where(late, 0.04 * np.cos(t), 0.4)  # Y error
    ez = np.where(late, 0.01, -0.2)
    delta = np.where(late, 0.002 * np.sin(3 * t), 0.3)
    tension = 9.81 * (1 + 0.1 * np.sin(t) ** 2)
    base = {name: np.zeros(t.size) for name in SIGNALS}
    base.update(time=t, payload_x=0.3 + ex, payload_y=0.5 + ey, payload_z=0.3 + ez,
                payload_z_ref=np.full(t.size, 0.3),
                sway_delta=delta, rope_tension=tension)
    r = SimulationResult("synthetic", base, target_payload_y=0.5,
                         meta={"target_payload_x_m": 0.3, "target_payload_z_m": 0.3,
                               "static_tension_N": 9.81})
    m = metrics.compute_all(r)
    assert m["payload_band_x_m"] == pytest.approx(np.max(np.abs(ex[late])))
    assert m["payload_band_m"] == pytest.approx(np.max(np.abs(ey[late])))
    assert m["payload_band_z_m"] == pytest.approx(0.01)
    assert m["payload_band_radius_m"] == pytest.approx(np.max(np.hypot(ex, ey)[late]))
    assert m["payload_rms_x_m"] == pytest.approx(np.sqrt(np.mean(ex[late] ** 2)))
    assert m["payload_rms_y_m"] == pytest.approx(np.sqrt(np.mean(ey[late] ** 2)))
    assert m["payload_rms_radius_m"] == pytest.approx(
        np.sqrt(np.mean(ex[late] ** 2 + ey[late] ** 2)))
    assert m["delta_band_rad"] == pytest.approx(np.max(np.abs(delta[late])))
    assert m["peak_delta_rad"] == pytest.approx(0.3)
    assert m["peak_tension_N"] == pytest.approx(np.max(tension))
    assert m["tension_daf"] == pytest.approx(np.max(tension) / 9.81)


def test_three_d_metrics_of_an_old_result_are_nan_not_wrong():
    t = np.arange(0, 6, 0.01)
    old = {"rope_tension", "payload_z_ref"}  # signals that came with the 3-D metrics
    base = {name: np.zeros(t.size) for name in SIGNALS if name not in old}
    base["time"] = t
    m = metrics.compute_all(SimulationResult("old", base, target_payload_y=0.0))
    assert math.isnan(m["peak_tension_N"]) and math.isnan(m["payload_band_z_m"])


def test_every_metric_has_a_unit_and_a_definition():
    for name, (unit, text) in metrics.METRICS.items():
        assert unit and len(text) > 10, name
        suffix = {"m": "_m", "rad": "_rad", "s": "_s", "N": "_N", "1": "", "m/s": "_m_per_s",
                  "m/s^2": "_m_per_s2"}[unit]
        assert name.endswith(suffix), name
