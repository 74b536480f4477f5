"""3-D operation: two-axis encoder, 3-D reference, hoist drive, gantry axis, 3-D FSMC."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from seacrane.control.measurement import rope_direction_from_encoder
from seacrane.control.trajectory import compensated_gantry_reference, compensated_reference
from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import simulate, simulate_batch
from seacrane.plant import _model_generated as gen
from seacrane.plant.actuator import HoistParameters, hoist_acceleration, pack_actuator
from seacrane.plant.sensors import SensorParameters, pack_sensors, rope_encoder
from seacrane.study.scenarios import load_scenario, parse_scenario

SENS = pack_sensors(SensorParameters(), None, 100.0)


def test_two_axis_encoder_is_exact_and_inverts():
    rng = np.random.default_rng(0)
    enc, inv = interpreted(rope_encoder), interpreted(rope_direction_from_encoder)
    for _ in range(200):
        th, de = rng.uniform(-1.2, 1.2, 2)
        phi, psi = rng.uniform(-0.5, 0.5, 2)
        a, b = enc(th, de, phi, psi, SENS)
        # the encoder's angles describe the rope direction in the MH frame: R u_s = u
        u = np.array([-math.cos(th) * math.sin(de), math.sin(th), -math.cos(th) * math.cos(de)])
        us = np.array([-math.cos(a) * math.sin(b), math.sin(a), -math.cos(a) * math.cos(b)])
        c, s = math.cos, math.sin
        rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
        ry = np.array([[c(psi), 0, s(psi)], [0, 1, 0], [-s(psi), 0, c(psi)]])
        np.testing.assert_allclose(ry @ rx @ us, u, atol=1e-14)
        np.testing.assert_allclose(inv(a, b, phi, psi), (th, de), atol=1e-12)
    # planar: the paper's θ* = θ − φ, δ* = 0
    a, b = enc(0.3, 0.0, 0.05, 0.0, SENS)
    assert a == pytest.approx(0.25, abs=1e-15) and b == 0.0


def test_gantry_reference_holds_the_suspension_point_and_has_exact_derivatives():
    """Along a smooth roll and pitch, (x_d, y_d) keep the suspension point at (X_d, Y_d)
    in the reference frame, and ẋ_d, ẍ_d are the derivatives of x_d (central differences)."""
    ref, yref = interpreted(compensated_gantry_reference), interpreted(compensated_reference)
    xd_target, yd_target, h = 0.3, 0.5, 1.0

    def motion(t: float) -> tuple[float, ...]:
        return (0.05 * math.sin(1.1 * t), 0.055 * math.cos(1.1 * t), -0.0605 * math.sin(1.1 * t),
                0.04 * math.sin(0.7 * t + 1), 0.028 * math.cos(0.7 * t + 1),
                -0.0196 * math.sin(0.7 * t + 1))  # fmt: skip

    def xd_at(t: float) -> tuple[float, float, float]:
        phi, phid, phidd, psi, psid, psidd = motion(t)
        yd = yref(yd_target, h, phi, phid, phidd)
        return ref(xd_target, h, *yd, phi, phid, phidd, psi, psid, psidd)

    for t in np.linspace(0.3, 9.0, 7):
        phi, _, _, psi, _, _ = motion(t)
        yd = yref(yd_target, h, *motion(t)[:3])[0]
        xd, xd_dot, xd_ddot = xd_at(t)
        X, Y, _ = gen.trolley_position(yd, phi, psi, 0.0, h, xd)
        assert X == pytest.approx(xd_target, abs=1e-14) and Y == pytest.approx(yd_target,
                                                                               abs=1e-14)
        step = 1e-4
        assert xd_dot == pytest.approx((xd_at(t + step)[0] - xd_at(t - step)[0]) / (2 * step),
                                       rel=1e-6, abs=1e-10)
        assert xd_ddot == pytest.approx((xd_at(t + step)[1] - xd_at(t - step)[1]) / (2 * step),
                                        rel=1e-5, abs=1e-9)


def test_hoist_drive_respects_its_limits_and_stops_at_waypoints():
    hoist = HoistParameters(profile=((0.0, 0.9), (0.5, 0.9), (2.5, 0.4), (8.0, 0.4)),
                            speed_max=0.3, accel_max=0.6, gain=5.0)
    ts = 0.01
    ap = pack_actuator(None, 0, None, ts, hoist=hoist)
    acc = interpreted(hoist_acceleration)
    length, rate, lengths = 0.9, 0.0, []
    for k in range(800):
        a = acc(k * ts, length, rate, math.nan, math.nan, ap)
        assert abs(a) <= 0.6 + 1e-12
        length, rate = length + rate * ts + 0.5 * a * ts * ts, rate + a * ts
        assert abs(rate) <= 0.3 + 1e-12
        lengths.append(length)
    lengths = np.array(lengths)
    assert lengths.min() > 0.4 - 0.005  # no overshoot past the waypoint beyond 5 mm
    assert abs(lengths[-1] - 0.4) < 1e-3


@pytest.mark.parametrize(("table", "field"), [
    ({"profile": [[0, 0.7], [1, 0.4]], "speed_max": 0.0}, "hoist.speed_max"),
    ({"profile": [[0, 0.7], [1, 0.4]], "accel_max": -1.0}, "hoist.accel_max"),
    ({"profile": [[0, 0.7], [1, 0.05]]}, "hoist.profile[1][1]"),
    ({"profile": [[0, 0.7], [1, 1.5]]}, "hoist.profile[1][1]"),
    ({"profile": [[0, 0.7], [0, 0.5]]}, "hoist.profile[1][0]"),
    ({"profile": [[0, 0.6]]}, "hoist.profile[0][1]"),
    ({"profile": "down"}, "hoist.profile"),
    ({"speed_max": 0.3}, "hoist.profile"),
])
def test_bad_hoist_names_the_field(table, field):
    data = {"id": "h", "crane": {"rope_length": 0.7}, "hoist": table}
    with pytest.raises(SeacraneInputError, match=field.replace("[", r"\[").replace("]", r"\]")):
        parse_scenario(data)


def test_bad_hoist_from_the_cli_is_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('id = "h"\n[hoist]\nprofile = [[0.0, 0.7], [2.0, 3.0]]\n')
    proc = subprocess.run([sys.executable, "-m", "seacrane.cli", "run", str(bad), "--out",
                           str(tmp_path / "o")], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "hoist.profile[1][1]" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def _short(sid: str, duration: float = 8.0):
    return load_scenario(sid).with_simulation(duration=duration)


@pytest.mark.parametrize("sid", ["sea-oblique", "hoist-transfer", "harmonic-3d"])
def test_three_d_runs_compiled_equal_interpreted(sid):
    sc = _short(sid)
    a, b = simulate(sc, engine="compiled"), simulate(sc, engine="interpreted")
    assert a.status == b.status == "ok"
    ma, mb = compute_all(a), compute_all(b)
    for k, v in ma.items():
        assert (math.isnan(v) and math.isnan(mb[k])) or abs(v - mb[k]) <= 1e-12 * max(
            abs(v), 1e-300), (k, v, mb[k])
    for name in ("gantry_x", "sway_delta", "rope_length", "force_x", "payload_x"):
        np.testing.assert_allclose(a[name], b[name], rtol=0, atol=1e-12, err_msg=name)


def test_three_d_batch_equals_single_runs():
    scs = [_short("sea-oblique", 4.0)] + [_short("hoist-transfer", 4.0)]
    batch = simulate_batch(scs)
    for sc, res in zip(scs, batch, strict=True):
        single = compute_all(simulate(sc))
        for k, v in single.items():
            assert (math.isnan(v) and math.isnan(res[k])) or v == res[k], k


def test_gantry_mode_moves_the_gantry_and_the_planar_controller_does_not():
    sc = _short("sea-oblique")
    three_d = simulate(sc)
    planar = simulate(sc, "fsmc")
    assert np.ptp(three_d["gantry_x"]) > 1e-3 and np.all(planar["gantry_x"] == 0.3)
    assert np.all(planar["force_x"] == 0.0) and np.max(np.abs(three_d["force_x"])) > 0.1


def test_hoisting_follows_the_profile_and_keeps_the_sway_down():
    r = simulate(load_scenario("hoist-transfer"))
    m = compute_all(r)
    assert r.ok
    assert r["rope_length"].min() == pytest.approx(0.4, abs=0.005)
    assert r["rope_length"][-1] == pytest.approx(0.9, abs=0.005)
    assert m["sway_band_rad"] <= 0.01 and m["delta_band_rad"] <= 0.01
    assert m["payload_band_radius_m"] <= 0.02
    assert m["hoist_travel_m"] == pytest.approx(1.0, abs=0.05)


def test_heave_compensation_holds_the_payload_height():
    base = _short("harmonic-3d", 12.0)
    import dataclasses

    on = dataclasses.replace(base, controller_3d=dataclasses.replace(
        base.controller_3d, heave_compensation=True))
    hoist = HoistParameters(profile=((0.0, 0.7),), speed_max=0.5, accel_max=3.0, gain=10.0)
    off_run = simulate(dataclasses.replace(base, hoist=hoist))
    on_run = simulate(dataclasses.replace(on, hoist=hoist))
    z_off = compute_all(off_run)["payload_band_z_m"]
    z_on = compute_all(on_run)["payload_band_z_m"]
    assert z_on * 3 <= z_off, (z_on, z_off)


@pytest.mark.parametrize(("patch", "field"), [
    ({"controller_3d": {"k1": -1.0}}, "controller_3d.k1"),
    ({"controller_3d": {"heave_compensaton": True}}, "controller_3d: unknown key"),
    ({"controller_3d": {"pitch_estimator": {"measurement_noise": 0.0}}},
     "estimator.measurement_noise"),
    ({"crane": {"gantry_mass": -1.0}}, "crane.gantry_mass"),
    ({"simulation": {"gantry_force_limit": 0.0}}, "simulation.gantry_force_limit"),
    ({"ship": {"kind": "harmonic", "pitch_amplitude": 0.6}}, "ship.pitch_amplitude"),
])
def test_bad_three_d_input_names_the_field(patch, field):
    data = {"id": "bad", **patch}
    with pytest.raises(SeacraneInputError, match=field):
        parse_scenario(data)


def test_fsmc_3d_from_compare_names(tmp_path):
    """`fsmc-3d` is a controller name of `run` and `compare` (the gantry becomes actuated)."""
    proc = subprocess.run([sys.executable, "-m", "seacrane.cli", "run", "harmonic-3d",
                           "--controller", "fsmc", "--out", str(tmp_path / "p")],
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    sc = _short("harmonic-3d", 6.0)
    assert np.ptp(simulate(sc, "fsmc-3d")["gantry_x"]) > 0 and np.ptp(
        simulate(sc, "fsmc")["gantry_x"]) == 0


def _landing(**deck):
    from seacrane.study.scenarios import builtin_data

    data = builtin_data("landing")
    return parse_scenario({**data, "landing": {**data["landing"], **deck}})


def test_landing_ends_at_touchdown_with_its_metrics():
    r = simulate(_landing())
    m = compute_all(r)
    assert r.ok and r.message.startswith("landed at t=")
    t = m["touchdown_time_s"]
    assert r.time[-1] == pytest.approx(t) and r["payload_z"][-1] <= r["deck_z"][-1]
    assert r["payload_z"][-2] > r["deck_z"][-2]  # the first sample at or below the deck
    assert m["touchdown_velocity_m_per_s"] == pytest.approx(
        r["payload_z_dot"][-1] - r["deck_z_dot"][-1])
    assert m["touchdown_offset_m"] < 0.02


def test_landing_compiled_equals_interpreted():
    sc = _landing(heave_phase_deg=100.0)
    a = compute_all(simulate(sc, engine="compiled"))
    b = compute_all(simulate(sc, engine="interpreted"))
    for k, v in a.items():
        assert (math.isnan(v) and math.isnan(b[k])) or abs(v - b[k]) <= 1e-12 * max(abs(v),
                                                                                  1e-300), k


@pytest.mark.parametrize(("deck", "text"), [
    ({"height": 0.95}, "overlaps the crane"),
    ({"height": -0.5}, "never lowers the payload to the deck"),
    ({"target_y": 0.7}, "landing.target_y"),
    ({"roll_amplitude": 0.8}, "landing.roll_amplitude"),
    ({"heave_frequency": -1.0}, "landing.heave_frequency"),
])
def test_bad_landing_names_the_field(deck, text):
    with pytest.raises(SeacraneInputError, match=text):
        _landing(**deck)


def test_landing_without_a_hoist_is_refused():
    from seacrane.study.scenarios import builtin_data

    data = {k: v for k, v in builtin_data("landing").items() if k != "hoist"}
    with pytest.raises(SeacraneInputError, match="landing: needs a \\[hoist\\]"):
        parse_scenario(data)


@pytest.mark.parametrize("sid", ["harmonic-3d", "hoist-transfer", "landing"])
def test_froude_scaled_three_d_scenarios_are_similar(sid):
    """Gantry, hoist, landing deck, the 3-D FSMC and its filters all scale: the full-scale
    run is the lab run in scaled units (lengths ×λ, times ×√λ, forces ×λ³)."""
    from seacrane.loop.metrics import METRICS
    from seacrane.study.scaling import froude_scale

    lam = 30.0
    unit = {"m": lam, "rad": 1.0, "s": math.sqrt(lam), "N": lam**3, "1": 1.0,
            "m/s": math.sqrt(lam), "m/s^2": 1.0}  # fmt: skip
    sc = load_scenario(sid).with_simulation(duration=25.0 if sid == "landing" else 10.0)
    lab, full = compute_all(simulate(sc)), compute_all(simulate(froude_scale(sc, lam)))
    for k, v in lab.items():
        if "settle" in k or math.isnan(v) or abs(v) < 1e-6:  # settling: absolute tolerances
            continue
        assert full[k] / unit[METRICS[k][0]] == pytest.approx(v, rel=1e-8), k


def test_lqr_3d_designs_each_axis_on_its_own_linearisation():
    from seacrane.control.dispatch import make_controller

    sc = load_scenario("sea-oblique")
    ctl = make_controller("lqr-3d", sc)
    assert ctl.drives_gantry and ctl.K.shape == (4,) and ctl.K_x.shape == (4,)
    assert not np.allclose(ctl.K, ctl.K_x)  # the gantry's cart carries the bridge too
    short = sc.with_simulation(duration=8.0)
    a = simulate(short, "lqr-3d", engine="compiled")
    b = simulate(short, "lqr-3d", engine="interpreted")
    ma, mb = compute_all(a), compute_all(b)
    for k, v in ma.items():
        assert (math.isnan(v) and math.isnan(mb[k])) or abs(v - mb[k]) <= 1e-12 * max(
            abs(v), 1e-300), k
    full = compute_all(simulate(sc, "lqr-3d"))
    assert full["delta_band_rad"] <= 0.01 and full["payload_band_radius_m"] <= 0.02


def test_hoist_motor_lag_slows_the_rope_and_keeps_its_limits():
    """The winch motor's first-order speed loop (``time_constant``): the rope reaches its
    commanded speed with the lag τ, not within one period."""
    ts, tau = 0.01, 0.2
    acc = interpreted(hoist_acceleration)
    for time_constant, expect_fast in ((0.0, True), (tau, False)):
        hoist = HoistParameters(profile=((0.0, 0.9), (0.01, 0.9), (2.0, 0.5)), speed_max=0.3,
                                accel_max=50.0, gain=5.0, time_constant=time_constant)
        ap = pack_actuator(None, 0, None, ts, hoist=hoist)
        length, rate = 0.9, 0.0
        rates = []
        for k in range(30):
            a = acc(k * ts, length, rate, math.nan, math.nan, ap)
            length, rate = length + rate * ts + 0.5 * a * ts * ts, rate + a * ts
            rates.append(rate)
        target = -0.4 / 1.99
        if expect_fast:
            assert rates[2] == pytest.approx(target, rel=0.05)
        else:  # first order: 1 − e^{−t/τ}-like approach, well short after 0.1 s
            assert abs(rates[10]) < 0.6 * abs(target) and abs(rates[-1]) > 0.6 * abs(target)
    with pytest.raises(SeacraneInputError, match="hoist.time_constant"):
        HoistParameters(profile=((0.0, 0.9),), time_constant=-1.0)
