"""Drive limits (`[actuator]`, hoist.jerk_max / power_max): applied in the plant's drive,
logged, counted, compiled = interpreted, converged in the step, Froude-scaled."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import simulate
from seacrane.plant.actuator import ActuatorLimits, ActuatorParam, Limit, pack_actuator
from seacrane.study.scaling import froude_scale, scale_limits
from seacrane.study.scenarios import load_scenario

NEW = ("peak_trolley_accel_m_per_s2", "peak_gantry_accel_m_per_s2", "trolley_limit_time_s",
       "gantry_limit_time_s", "hoist_limit_time_s")


def _limited(sid: str, duration: float, **limits: float):
    sc = load_scenario(sid).with_simulation(duration=duration)
    return dataclasses.replace(sc, actuator=ActuatorLimits(**limits))


def _bit_time(run, signal: str, bit: Limit) -> float:
    ts = run.meta["control_period_s"]
    return float(((run[signal].astype(int) & int(bit)) != 0).sum() * ts)


def test_no_limits_packs_no_limits():
    ap = pack_actuator(None, 0, None, 0.01)
    assert ap[ActuatorParam.HAS_LIMITS] == 0.0
    assert not load_scenario("landing").actuator.any
    ap = pack_actuator(None, 0, None, 0.01, limits=ActuatorLimits(gantry_jerk_max=1.0))
    assert ap[ActuatorParam.HAS_LIMITS] == 1.0 and ap[ActuatorParam.GANTRY_JERK_MAX] == 1.0


def test_speed_limit_holds_and_time_at_limit_counts_the_cruise():
    """A 0.5 m transfer at v_max = 0.1 m/s: at the limit for about distance / v_max."""
    run = simulate(_limited("fig5", 8.0, trolley_speed_max=0.1), engine="compiled")
    assert run.ok
    v = run["trolley_y_dot"]
    assert np.max(np.abs(v)) <= 0.1 * (1 + 1e-3)  # the plant state, within the period
    at_speed = _bit_time(run, "trolley_limits", Limit.SPEED)
    assert abs(at_speed - 0.5 / 0.1) < 0.5, at_speed
    m = compute_all(run)
    assert m["trolley_limit_time_s"] == pytest.approx(
        float((run["trolley_limits"] != 0).sum()) * 0.01)
    assert m["trolley_limit_time_s"] >= at_speed
    assert m["gantry_limit_time_s"] == 0.0 and m["hoist_limit_time_s"] == 0.0


def test_acceleration_and_jerk_limits_hold_at_the_samples():
    run = simulate(_limited("fig5", 6.0, trolley_accel_max=2.0, trolley_jerk_max=50.0),
                   engine="compiled")
    assert run.ok
    a = run["trolley_y_ddot"]
    assert np.max(np.abs(a)) <= 2.0 * (1 + 1e-12)
    assert np.max(np.abs(np.diff(a))) / 0.01 <= 50.0 * (1 + 1e-9)
    m = compute_all(run)
    assert m["peak_trolley_accel_m_per_s2"] == pytest.approx(2.0, rel=1e-9)
    assert _bit_time(run, "trolley_limits", Limit.ACCEL) > 0.0
    assert _bit_time(run, "trolley_limits", Limit.JERK) > 0.0
    # the logged acceleration is the plant's at the sample (the force is held over the
    # period; the sway changes ÿ within it): the trolley velocity follows it
    v = run["trolley_y_dot"]
    np.testing.assert_allclose(np.diff(v) / 0.01, a[:-1], atol=0.05)


def test_power_limit_holds_and_commanded_force_stays_visible():
    run = simulate(_limited("fig5", 6.0, trolley_power_max=2.0), engine="compiled")
    f, v = run["force"], run["trolley_y_dot"]
    assert np.max(np.abs(f * v)) <= 2.0 * (1 + 1e-12)
    limited = (run["trolley_limits"].astype(int) & int(Limit.POWER)) != 0
    assert limited.any()
    assert np.all(np.abs(run["force_command"][limited]) > np.abs(f[limited]))


def test_gantry_limits_hold():
    run = simulate(_limited("hoist-transfer", 6.0, gantry_speed_max=0.02,
                            gantry_accel_max=0.1), engine="compiled")
    assert run.ok
    assert np.max(np.abs(run["gantry_x_dot"])) <= 0.02 * (1 + 1e-2)
    assert np.max(np.abs(run["gantry_x_ddot"])) <= 0.1 * (1 + 1e-9)
    assert compute_all(run)["gantry_limit_time_s"] > 0.0
    assert np.any(run["force_x_command"] != run["force_x"])


def test_hoist_jerk_and_power_limits():
    base = load_scenario("hoist-transfer").with_simulation(duration=6.0)
    free = simulate(base, engine="compiled")
    hoist = dataclasses.replace(base.hoist, jerk_max=2.0, power_max=2.0)
    run = simulate(dataclasses.replace(base, hoist=hoist), engine="compiled")
    assert run.ok
    ldd = run["rope_length_ddot"]
    assert np.max(np.abs(np.diff(ldd))) / 0.01 <= 2.0 * (1 + 1e-9)
    assert np.max(np.abs(np.diff(free["rope_length_ddot"]))) / 0.01 > 10.0  # it did bind
    # the servo speed is capped at P / T(previous sample)
    ld, tension = run["rope_length_dot"], run["rope_tension"]
    # (within the jerk's discrete braking: the acceleration ramps down over whole periods)
    assert np.max(np.abs(ld[2:]) * tension[:-2]) <= 2.0 * (1 + 1e-2)
    assert np.max(np.abs(ld * tension)) <= 2.0 * 1.05  # the power itself, within a sample
    assert _bit_time(run, "hoist_limits", Limit.POWER) > 0.0
    assert _bit_time(run, "hoist_limits", Limit.JERK) > 0.0
    assert compute_all(run)["hoist_limit_time_s"] > compute_all(free)["hoist_limit_time_s"]


LIMITED = [("fig5", dict(trolley_speed_max=0.2, trolley_accel_max=3.0, trolley_jerk_max=100.0,
                         trolley_power_max=5.0)),
           ("hoist-transfer", dict(trolley_speed_max=0.2, trolley_accel_max=3.0,
                                   gantry_speed_max=0.05, gantry_accel_max=0.2,
                                   gantry_jerk_max=5.0, gantry_power_max=1.0)),
           ("sea-oblique", dict(trolley_accel_max=2.0, gantry_accel_max=0.5))]


@pytest.mark.parametrize("sid, limits", LIMITED, ids=[c[0] for c in LIMITED])
def test_compiled_equals_interpreted_with_limits(sid, limits):
    sc = _limited(sid, 6.0, **limits)
    a, b = simulate(sc, engine="compiled"), simulate(sc, engine="interpreted")
    assert a.status == b.status == "ok"
    ma, mb = compute_all(a), compute_all(b)
    for k, v in ma.items():
        assert (math.isnan(v) and math.isnan(mb[k])) or abs(v - mb[k]) <= 1e-12 * max(
            abs(v), 1e-300), (k, v, mb[k])
    for name in ("payload_y", "force", "trolley_y_ddot", "trolley_limits", "gantry_limits"):
        np.testing.assert_allclose(a[name], b[name], rtol=0, atol=1e-12, err_msg=name)


def test_new_metrics_converge_in_the_integrator_step():
    sc = _limited("fig5", 8.0, trolley_speed_max=0.2, trolley_accel_max=3.0,
                  trolley_jerk_max=100.0)
    fine = sc.with_simulation(integrator_step=sc.simulation.integrator_step / 2)
    a, b = compute_all(simulate(sc)), compute_all(simulate(fine))
    for k in ("peak_trolley_accel_m_per_s2", "trolley_limit_time_s", "payload_band_m"):
        assert abs(a[k] - b[k]) <= 0.005 * abs(b[k]), (k, a[k], b[k])


def test_froude_scaling_of_limits():
    lim = ActuatorLimits(trolley_speed_max=0.2, trolley_accel_max=3.0, trolley_jerk_max=100.0,
                         trolley_power_max=5.0, gantry_speed_max=0.1)
    s = scale_limits(lim, 25.0)
    assert s.trolley_speed_max == pytest.approx(1.0) and s.gantry_speed_max == pytest.approx(0.5)
    assert s.trolley_accel_max == 3.0 and s.trolley_jerk_max == pytest.approx(20.0)
    assert s.trolley_power_max == pytest.approx(5.0 * 25.0**3.5)
    assert math.isinf(s.gantry_accel_max)
    # a limited run scaled is the same dimensionless run
    sc = _limited("fig5", 6.0, **{k: v for k, v in dataclasses.asdict(lim).items()
                                  if k.startswith("trolley")})
    a, b = simulate(sc), simulate(froude_scale(sc, 25.0))
    assert _bit_time(a, "trolley_limits", Limit.SPEED) > 0.0
    np.testing.assert_array_equal(a["trolley_limits"], b["trolley_limits"])
    np.testing.assert_allclose(b["trolley_y"] / 25.0, a["trolley_y"], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(b["force"] / 25.0**3, a["force"], rtol=1e-6, atol=1e-6)
    hoist = dataclasses.replace(load_scenario("landing").hoist, jerk_max=2.0, power_max=3.0)
    sh = froude_scale(dataclasses.replace(load_scenario("landing"), hoist=hoist), 25.0).hoist
    assert sh.jerk_max == pytest.approx(2.0 / 5.0) and sh.power_max == pytest.approx(
        3.0 * 25.0**3.5)


@pytest.mark.parametrize("line, path", [
    ("[actuator]\ntrolley_accel_max = -1.0", "actuator.trolley_accel_max"),
    ("[actuator]\ngantry_speed_max = 0.0", "actuator.gantry_speed_max"),
    ("[actuator]\ntrolley_power_max = \"fast\"", "actuator.trolley_power_max"),
    ("[actuator]\ntrolley_jerk_max = 1e9", "actuator.trolley_jerk_max"),
    ("[actuator]\ntrolley_speed_max = inf", "actuator.trolley_speed_max"),
])
def test_bad_limits_exit_2_naming_the_field(tmp_path: Path, capsys, line: str, path: str):
    from seacrane.cli import main

    text = (Path(__file__).resolve().parents[1] / "src" / "seacrane" / "builtin_scenarios"
            / "fig5.toml").read_text() + "\n" + line + "\n"
    f = tmp_path / "bad.toml"
    f.write_text(text)
    assert main(["run", str(f), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert path in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_bad_limit_from_the_command_line_is_one_line_exit_2(tmp_path: Path):
    text = (Path(__file__).resolve().parents[1] / "src" / "seacrane" / "builtin_scenarios"
            / "fig5.toml").read_text() + "\n[actuator]\ntrolley_accel_max = -1.0\n"
    f = tmp_path / "bad.toml"
    f.write_text(text)
    p = subprocess.run([sys.executable, "-m", "seacrane", "run", str(f), "--out",
                        str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    assert "actuator.trolley_accel_max" in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_bad_hoist_limits_name_the_field():
    from seacrane.errors import SeacraneInputError
    from seacrane.study.scenarios import builtin_data, parse_scenario
    data = builtin_data("hoist-transfer")
    for key, value in (("jerk_max", 0.0), ("power_max", -5.0), ("jerk_max", 1e7)):
        bad = {**data, "hoist": {**data["hoist"], key: value}}
        with pytest.raises(SeacraneInputError, match=f"hoist.{key}"):
            parse_scenario(bad)


def test_limits_are_fmu_parameters_where_the_scenario_gives_them(tmp_path: Path):
    """The FMU exposes every real field of the scenario file: an [actuator] limit given in
    the file is a parameter (one omitted is none, and not a parameter)."""
    pytest.importorskip("pythonfmu")
    fmpy = pytest.importorskip("fmpy")
    from seacrane.fmu import export_fmu
    from seacrane.study.scenarios import parse_scenario, scenario_source

    src = (Path(__file__).resolve().parents[1] / "src" / "seacrane" / "builtin_scenarios"
           / "fig5.toml").read_text()
    f = tmp_path / "limited.toml"
    f.write_text(src + "\n[actuator]\ntrolley_accel_max = 2.0\n")
    path = export_fmu(str(f), tmp_path / "limited.fmu")
    names = {v.name for v in fmpy.read_model_description(str(path)).modelVariables
             if v.causality == "parameter"}
    assert "actuator.trolley_accel_max" in names and "actuator.trolley_speed_max" not in names
    got = fmpy.simulate_fmu(str(path), start_values={"actuator.trolley_accel_max": 1.0},
                            stop_time=2.0, step_size=0.01, output_interval=0.01)
    data, folder = scenario_source(str(f))
    data["actuator"]["trolley_accel_max"] = 1.0
    ref = simulate(parse_scenario(data, folder=folder).with_simulation(duration=2.0))
    np.testing.assert_allclose(got["trolley_y"][: len(ref.time)], ref["trolley_y"], rtol=0,
                               atol=1e-9)
    assert np.max(np.abs(np.diff(ref["trolley_y_dot"]))) / 0.01 <= 1.0 + 0.05
