"""Planned transfers (issue 28): the minimum-time rest-to-rest move with zero residual sway,
tracked by every built-in controller; the compensation held to what the drive gives."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from seacrane.cli import main
from seacrane.control.dispatch import make_controller
from seacrane.control.measurement import ProcParam
from seacrane.control.motion import motion_for, reference_warnings
from seacrane.control.planner import (
    PLAN_INTERVALS,
    PlanParam,
    ReferenceSettings,
    minimum_transfer_time,
    pack_plan,
    plan_move,
    plan_state,
    residual_sway,
)
from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import simulate
from seacrane.study.scenarios import builtin_data, builtin_ids, parse_scenario, scenario_source

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
G = 9.81


# ---------------------------------------------------------------------------------------
# the planner itself

def test_the_minimum_time_of_the_issue_crane():
    # 15 m, a 25 m rope, 0.6 m/s^2 and 3.5 m/s: the LP's minimum time is 12.0 s, shorter
    # than the ZV-shaped bang-bang's (rigid 10 s + half a period, 5 s)
    bound = minimum_transfer_time(15.0, 25.0, G, 3.5, 0.6)
    assert 11.9 < bound < 12.15
    rigid = plan_move(15.0, 25.0, G, 3.5, 0.6, zero_sway=False).duration
    half_period = math.pi * math.sqrt(25.0 / G)
    assert rigid == pytest.approx(10.0, rel=0.02)
    assert bound < rigid + half_period - 2.5


@pytest.mark.parametrize("jerk", [math.inf, 0.4])
def test_the_plan_keeps_the_limits_and_leaves_no_sway(jerk):
    plan = plan_move(-15.0, 25.0, G, 2.0, 0.6, jerk)
    block = pack_plan(plan, 3.0)
    state = interpreted(plan_state)
    h = plan.duration / 4000
    t = np.arange(0.0, plan.duration + 2.0, h)
    p, v, a, th, thd = np.array([state(block, 0, ti, ti) for ti in t]).T
    assert p[0] == 3.0 and p[-1] == pytest.approx(-12.0, abs=1e-12)
    assert np.max(np.abs(a)) <= 0.6 * (1 + 1e-9)
    assert np.max(-v) <= 2.0 * (1 + 1e-3) and np.max(v) <= 1e-9  # no reversal
    if math.isfinite(jerk):
        assert np.max(np.abs(np.diff(a))) / h <= jerk * (1 + 1e-6)
    # the evaluation is exact between the knots: its derivatives and the pendulum
    np.testing.assert_allclose(np.gradient(p, h)[2:-2], v[2:-2], atol=1e-4)
    np.testing.assert_allclose(np.gradient(v, h)[2:-2], a[2:-2], atol=1e-2)  # kinks
    np.testing.assert_allclose(np.gradient(th, h)[2:-2], thd[2:-2], atol=1e-5)
    pendulum = np.gradient(thd, h) + (G / 25.0) * th + a / 25.0
    assert np.max(np.abs(pendulum[2:-2])) < 1e-3
    assert residual_sway(plan, 25.0) < 1e-9
    # a wrong rope leaves sway: the robustness the docs report
    assert 0.01 < residual_sway(plan, 25.0 * 0.85) < 0.2


def test_planner_refuses_what_it_cannot_plan():
    with pytest.raises(SeacraneInputError, match="finite acceleration"):
        plan_move(1.0, 1.0, G, 1.0, math.inf)
    with pytest.raises(SeacraneInputError, match="reference.kind"):
        ReferenceSettings("ramp")
    assert plan_move(0.0, 1.0, G, 1.0, 1.0).duration == 0.0
    assert pack_plan(None, 0.0)[PlanParam.ACTIVE] == 0.0
    assert len(plan_move(1.0, 1.0, G, 1.0, 1.0).accelerations) == PLAN_INTERVALS + 1


# ---------------------------------------------------------------------------------------
# the scenario files: planned by default, the paper's step kept

PAPER = [s for s in builtin_ids() if s.startswith(("fig", "exp"))]


@pytest.mark.parametrize("sid", PAPER)
def test_every_paper_builtin_keeps_the_step(sid):
    assert builtin_data(sid)["reference"]["kind"] == "step"


def test_a_file_without_reference_plans_and_a_bad_kind_is_one_line(tmp_path, capsys):
    data, folder = scenario_source(EXAMPLES / "operator-40t.toml")
    assert parse_scenario(copy.deepcopy(data), folder=folder).reference.planned
    bad = tmp_path / "bad.toml"
    bad.write_text((EXAMPLES / "operator-40t.toml").read_text()
                   + '\n[reference]\nkind = "ramp"\n')
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "reference.kind" in err[0] and "'planned'" in err[0]


def test_the_zvd_shapes_the_rigid_profile_and_3d_moves_end_together():
    sc = _scenario("operator-40t")
    zvd = make_controller("zvd", sc).parameter_vector
    fsmc = make_controller("fsmc", sc).parameter_vector
    off = ProcParam.TROLLEY_PLAN
    assert zvd[off + PlanParam.SWAY_GAIN] == 0.0  # rigid: the shaper cancels the sway
    assert fsmc[off + PlanParam.SWAY_GAIN] == pytest.approx(-1.0 / 25.0)
    assert zvd[off + PlanParam.DURATION] < fsmc[off + PlanParam.DURATION]
    data, folder = scenario_source(EXAMPLES / "operator-40t.toml")
    data = copy.deepcopy(data)
    data["crane"]["gantry_mass"] = 60000.0
    data["controller_3d"] = {"target_payload_x": 4.0}
    data["actuator"].update(gantry_accel_max=0.3, gantry_speed_max=0.75)
    motion = motion_for(parse_scenario(data, folder=folder), gantry=True)
    assert motion.trolley is not None and motion.gantry is not None
    assert motion.trolley.duration == motion.gantry.duration


# ---------------------------------------------------------------------------------------
# the operator's view: still water, the examples' own ship-to-shore drive limits

STILL = ["operator-40t", "full-scale-20t", "full-scale-40t", "full-scale-60t",
         "user-crane-barge"]


def _scenario(name: str, **changes):
    data, folder = scenario_source(EXAMPLES / f"{name}.toml")
    data = copy.deepcopy(data)
    data["ship"] = {"kind": "still"}
    data.pop("sensors", None)
    for key, value in changes.items():
        data[key] = value
    return parse_scenario(data, folder=folder)


@pytest.mark.parametrize("name", STILL)
def test_the_default_design_moves_near_the_minimum_time(name):
    sc = _scenario(name)
    m = compute_all(simulate(sc, engine="compiled"))
    move = abs(sc.target_payload_y - sc.simulation.initial_trolley_y)
    assert m["transfer_time_bound_s"] > 0.0
    assert m["transfer_time_s"] <= 1.1 * m["transfer_time_bound_s"]
    assert m["payload_overshoot_m"] <= 0.01 * move
    assert m["trolley_limit_time_s"] <= 0.5
    # the paper's step on the same crane and design: what the issue measured (slower)
    step = compute_all(simulate(_scenario(name, reference={"kind": "step"}),
                                engine="compiled"))  # fmt: skip
    assert step["transfer_time_s"] > 1.3 * m["transfer_time_s"]


@pytest.mark.parametrize("name", ["lqr", "pd", "smc", "zvd"])
def test_every_builtin_tracks_the_plan(name):
    sc = _scenario("operator-40t")
    m = compute_all(simulate(sc, name, engine="compiled"))
    move = abs(sc.target_payload_y)
    assert m["trolley_limit_time_s"] <= 0.5
    if name == "zvd":  # its shaper's period, and a PD loop capped for the shaped step's
        # first impulse tracking the shaped plan slowly (docs: 3.1x, 6 % overshoot)
        assert m["transfer_time_s"] <= 3.5 * m["transfer_time_bound_s"]
        assert m["payload_overshoot_m"] <= 0.08 * move
        return
    assert m["transfer_time_s"] <= 1.1 * m["transfer_time_bound_s"]
    assert m["payload_overshoot_m"] <= 0.01 * move


# ---------------------------------------------------------------------------------------
# no runaway at the limits: the compensation scaled to what the drive gives

def _rolling(seed: int, compensation: bool):
    data, folder = scenario_source(EXAMPLES / "operator-40t-rolling.toml")
    data = copy.deepcopy(data)
    data["seed"] = seed
    data.setdefault("controller", {})["roll_compensation"] = compensation
    return parse_scenario(data, folder=folder)


def test_rolling_beyond_the_drive_scales_the_compensation_and_warns(capsys):
    sc = _rolling(0, True)
    lines = reference_warnings(sc)
    assert len(lines) == 1 and lines[0].startswith("trolley:")
    assert "1.1 m/s^2" in lines[0] and "0.6 m/s^2" in lines[0]
    assert motion_for(sc).compensation_scale == pytest.approx(0.3 / 1.1, rel=0.02)
    # a need the drive can give is left alone (user-crane-barge: 0.57 of 0.8 m/s^2)
    data, folder = scenario_source(EXAMPLES / "user-crane-barge.toml")
    barge = parse_scenario(data, folder=folder)
    assert reference_warnings(barge) == [] and motion_for(barge).compensation_scale == 1.0
    bands = []
    for seed in range(20):
        on = compute_all(simulate(_rolling(seed, True), engine="compiled"))
        off = compute_all(simulate(_rolling(seed, False), engine="compiled"))
        assert on["payload_band_m"] <= 1.05 * off["payload_band_m"], seed
        bands.append(on["payload_band_m"])
    assert max(bands) < 0.5  # the issue measured 3.36 m, running away


def test_the_cli_run_prints_the_compensation_warning(tmp_path, capsys):
    assert main(["run", str(EXAMPLES / "operator-40t-rolling.toml"), "--out",
                 str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "trolley: the compensation of the ship's motion needs" in err


def test_the_full_scale_oblique_sea_is_no_worse_than_without_compensation():
    from dataclasses import replace

    from seacrane.study.reproduce import full_scale_scenario

    for seed in range(20):
        sc = full_scale_scenario("sea-oblique", seed)
        assert reference_warnings(sc, gantry=True)  # the gantry's 0.3 m/s^2 cannot give it
        on = compute_all(simulate(sc, engine="compiled"))
        off = compute_all(simulate(replace(  # neither roll nor pitch compensated
            sc, controller=replace(sc.controller, roll_compensation=False),
            controller_3d=replace(sc.controller_3d, pitch_compensation=False)),
            engine="compiled"))
        assert on["payload_band_radius_m"] <= 1.05 * off["payload_band_radius_m"], seed


def test_the_plan_follows_the_hoists_rope():
    # planned for the rope the hoist pays out (l θ̈ + 2 l̇ θ̇ + g θ = −a), the move leaves
    # no sway on the true time-varying pendulum; the constant-rope plan would
    from scipy.integrate import solve_ivp

    profile = ((0.0, 0.9), (0.5, 0.9), (2.5, 0.4), (8.0, 0.4))
    state = interpreted(plan_state)

    def residual(plan):
        block = pack_plan(plan, 0.0)

        def rhs(t, z):
            length = np.interp(t, [p[0] for p in profile], [p[1] for p in profile])
            rate = -0.25 if 0.5 <= t < 2.5 else 0.0
            a = state(block, 0, t, t)[2]
            return [z[1], (-a - 2.0 * rate * z[1] - G * z[0]) / length]

        end = plan.duration + 0.5
        sol = solve_ivp(rhs, (0.0, end), [0.0, 0.0], max_step=2e-3, rtol=1e-9, atol=1e-12)
        th, thd = sol.y[:, -1]
        return math.hypot(th, thd / math.sqrt(G / 0.4))

    hoisted = plan_move(0.5, 0.9, G, 2.0, 0.9, rope_profile=profile)
    fixed = plan_move(0.5, 0.9, G, 2.0, 0.9)
    assert residual(hoisted) < 2e-3 < 0.05 < residual(fixed)


def test_hoist_transfer_plans_with_its_hoist():
    data = builtin_data("hoist-transfer")
    planned = compute_all(simulate(parse_scenario(copy.deepcopy(data)), engine="compiled"))
    data["reference"] = {"kind": "step"}
    step = compute_all(simulate(parse_scenario(data), engine="compiled"))
    assert planned["sway_band_rad"] < 0.2 * step["sway_band_rad"]
    assert planned["payload_overshoot_m"] < 0.03 * 0.5 < step["payload_overshoot_m"]
