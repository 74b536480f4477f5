"""The compensating references for a crane whose base surges, sways and yaws (issue 20).

The payload is held still in the crane's mean frame n_c: the target seen from the moving
base (`base_target`), eq. (4) and the gantry reference with a moving target, the base's
predicted acceleration in the nominal models, the payload's position measured in n_c.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from seacrane.control.measurement import Meas
from seacrane.control.protocol import OUT_SIZE, Out
from seacrane.control.trajectory import (
    base_target,
    compensated_gantry_reference,
    compensated_reference,
    moving_target_gantry_reference,
    moving_target_reference,
)
from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted
from seacrane.loop.kernel import Status
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import simulate
from seacrane.plant import dynamics, model
from seacrane.plant.dynamics import GRID_ROWS, ShipRow
from seacrane.plant.ship import HarmonicMotion
from seacrane.study.scenarios import load_scenario, parse_scenario

H = 1e-5  # finite-difference step [s]


def _wave(a: float, w: float, p: float):  # type: ignore[no-untyped-def]
    """a·sin(w t + p) with its two derivatives."""
    return lambda t: (a * math.sin(w * t + p), a * w * math.cos(w * t + p),
                      -a * w * w * math.sin(w * t + p))  # fmt: skip


BX, BY, YAW = _wave(0.4, 0.7, 0.3), _wave(0.3, 0.9, -1.0), _wave(0.05, 0.6, 0.8)
ROLL, PITCH = _wave(0.06, 1.1, 0.2), _wave(0.04, 0.8, 1.3)
TX, TY = 0.7, -0.4  # the target in n_c [m]


def _target(t: float) -> tuple:
    return base_target(TX, TY, *BX(t), *BY(t), *YAW(t))


def _diff(f, t: float, i: int, order: int) -> float:  # type: ignore[no-untyped-def]
    if order == 1:
        return (f(t + H)[i] - f(t - H)[i]) / (2 * H)
    return (f(t + H)[i] - 2 * f(t)[i] + f(t - H)[i]) / (H * H)


@pytest.mark.parametrize("t", [0.0, 0.9, 2.7, 5.1])
def test_the_target_seen_from_the_moving_base(t: float) -> None:
    xh, xh1, xh2, yh, yh1, yh2 = _target(t)
    chi = YAW(t)[0]
    # R_z(χ)·(X_h, Y_h) + (X_b, Y_b) is the fixed target
    c, s = math.cos(chi), math.sin(chi)
    assert c * xh - s * yh + BX(t)[0] == pytest.approx(TX, abs=1e-14)
    assert s * xh + c * yh + BY(t)[0] == pytest.approx(TY, abs=1e-14)
    assert xh1 == pytest.approx(_diff(_target, t, 0, 1), abs=1e-8)
    assert yh1 == pytest.approx(_diff(_target, t, 3, 1), abs=1e-8)
    assert xh2 == pytest.approx(_diff(_target, t, 0, 2), abs=2e-4)
    assert yh2 == pytest.approx(_diff(_target, t, 3, 2), abs=2e-4)


def _references(t: float, h: float = 1.3) -> tuple:
    xh, xh1, xh2, yh, yh1, yh2 = _target(t)
    yd = moving_target_reference(yh, yh1, yh2, h, *ROLL(t))
    xd = moving_target_gantry_reference(xh, xh1, xh2, h, *yd, *ROLL(t), *PITCH(t))
    return (*yd, *xd)


@pytest.mark.parametrize("t", [0.0, 1.7, 4.4])
def test_the_references_hold_the_suspension_point_on_the_moving_target(t: float) -> None:
    h = 1.3
    yd, yd1, yd2, xd, xd1, xd2 = _references(t, h)
    phi, psi = ROLL(t)[0], PITCH(t)[0]
    xh, _, _, yh, _, _ = _target(t)
    # the suspension point in h (docs of seacrane.control.trajectory)
    assert yd * math.cos(phi) - h * math.sin(phi) == pytest.approx(yh, abs=1e-14)
    big_x = xd * math.cos(psi) + math.sin(psi) * (yd * math.sin(phi) + h * math.cos(phi))
    assert big_x == pytest.approx(xh, abs=1e-14)
    for i, (v, order) in enumerate(((yd1, 1), (yd2, 2))):
        assert v == pytest.approx(_diff(lambda s: _references(s, h), t, 0, order),
                                  abs=1e-7 if order == 1 else 3e-4), i  # fmt: skip
    assert xd1 == pytest.approx(_diff(lambda s: _references(s, h), t, 3, 1), abs=1e-7)
    assert xd2 == pytest.approx(_diff(lambda s: _references(s, h), t, 3, 2), abs=3e-4)


def test_a_fixed_target_keeps_the_references_bits() -> None:
    rng = np.random.default_rng(4)
    for _ in range(50):
        y, h, r0, r1, r2, q0, q1, q2 = rng.normal(size=8) * [0.5, 1, 0.1, 0.2, 0.3, 0.1, 0.2,
                                                            0.3]  # fmt: skip
        x = float(rng.normal())
        old = compensated_reference(y, h, r0, r1, r2)
        assert moving_target_reference(y, 0.0, 0.0, h, r0, r1, r2) == old
        assert (moving_target_gantry_reference(x, 0.0, 0.0, h, *old, r0, r1, r2, q0, q1, q2)
                == compensated_gantry_reference(x, h, *old, r0, r1, r2, q0, q1, q2))
        assert base_target(x, y, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0) == (
            x, 0.0, 0.0, y, 0.0, 0.0)


def test_the_nominal_feedforward_of_the_base_acceleration_is_the_plant_s() -> None:
    """f = m11·a + w11 with the base's a_y gives the planar plant (base terms included)
    the trolley acceleration a; with a_y = 0 it is the paper's (m11, w11), same bits."""
    rng = np.random.default_rng(11)
    m_t, m_p, g, h, rope = 4.5, 1.0, 9.81, 1.0, 0.8
    pp = np.zeros(dynamics.PLANT_SIZE)
    pp[dynamics.PlantParam.TROLLEY_MASS], pp[dynamics.PlantParam.PAYLOAD_MASS] = m_t, m_p
    pp[dynamics.PlantParam.GRAVITY], pp[dynamics.PlantParam.CRANE_HEIGHT] = g, h
    pp[dynamics.PlantParam.ROPE_LENGTH] = rope
    for _ in range(20):
        y, th, yd, thd, phi, phid, phidd, a_y, acc = rng.normal(size=9) * [
            0.5, 0.1, 0.3, 0.2, 0.05, 0.1, 0.2, 0.5, 1.0]  # fmt: skip
        paper = model.planar_trolley_dynamics(y, th, yd, thd, phi, phid, phidd, rope, m_t, m_p,
                                              g, h)  # fmt: skip
        assert model.planar_base_trolley_dynamics(y, th, yd, thd, phi, phid, phidd, 0.0, rope,
                                                  m_t, m_p, g, h) == paper  # fmt: skip
        m11, w11 = model.planar_base_trolley_dynamics(y, th, yd, thd, phi, phid, phidd, a_y,
                                                      rope, m_t, m_p, g, h)  # fmt: skip
        ship = np.zeros(GRID_ROWS)
        ship[ShipRow.ROLL], ship[ShipRow.ROLL_DOT], ship[ShipRow.ROLL_DDOT] = phi, phid, phidd
        ship[ShipRow.SIN_ROLL], ship[ShipRow.COS_ROLL] = math.sin(phi), math.cos(phi)
        ship[ShipRow.BASE_ACCEL_Y] = a_y
        ydd, _, _, _, _ = interpreted(dynamics._planar_swaying)(
            y, th, yd, thd, m11 * acc + w11, tuple(ship[:15]), pp)  # fmt: skip
        assert ydd == pytest.approx(acc, rel=1e-12, abs=1e-12)
        if abs(a_y) > 0.05:  # and without the base term it would be wrong
            ydd0, _, _, _, _ = interpreted(dynamics._planar_swaying)(
                y, th, yd, thd, paper[0] * acc + paper[1], tuple(ship[:15]), pp)  # fmt: skip
            assert abs(ydd0 - acc) > 1e-3


def test_the_payload_in_the_mean_frame() -> None:
    ship = np.zeros(GRID_ROWS)
    assert dynamics.payload_in_mean_frame(0.3, -0.2, ship) == (0.3, -0.2)  # same bits
    ship[ShipRow.BASE_X], ship[ShipRow.BASE_Y], ship[ShipRow.YAW] = 1.0, -2.0, math.pi / 2
    x, y = dynamics.payload_in_mean_frame(0.3, -0.2, ship)
    assert (x, y) == pytest.approx((1.0 + 0.2, -2.0 + 0.3), abs=1e-15)


def _base_motion(yaw: float = 0.0) -> HarmonicMotion:
    """A lab-scale base in pure translation (and yaw): 3 cm of surge and sway."""
    return HarmonicMotion(surge_amplitude=0.03, surge_frequency=1.9, sway_amplitude=0.03,
                          sway_frequency=1.6, sway_phase=0.7, yaw_amplitude=yaw,
                          yaw_frequency=1.3)  # fmt: skip


def _run(sid: str, motion, base: bool | None, **sim):  # type: ignore[no-untyped-def]
    sc = load_scenario(sid).with_simulation(**sim)
    sc = dataclasses.replace(sc, ship=motion, controller=dataclasses.replace(
        sc.controller, base_compensation=base))  # fmt: skip
    return simulate(sc, engine="compiled")


@pytest.mark.parametrize("yaw", [0.0, 0.02])
def test_base_compensation_holds_the_payload_of_a_translating_base(yaw: float) -> None:
    """The 3-D FSMC on a base that surges, sways (and yaws): without base compensation the
    payload rides with the base (its radius about the target ~ the base's excursion) and
    sways; with it the payload stays near the target and hardly sways."""
    off = compute_all(_run("harmonic-3d", _base_motion(yaw), False, duration=15.0))
    on = compute_all(_run("harmonic-3d", _base_motion(yaw), None, duration=15.0))  # default
    assert off["payload_band_radius_m"] > 0.03  # the base's 3 cm and the sway on top
    assert on["payload_band_radius_m"] < off["payload_band_radius_m"] / 5
    assert on["sway_band_rad"] < off["sway_band_rad"] / 3
    assert on["delta_band_rad"] < off["delta_band_rad"] / 3


def test_without_base_motion_the_switch_changes_no_bit() -> None:
    """The paper's runs and the 3-D ones: the base channels are exactly 0, so base
    compensation on or off gives the same bits."""
    for sid in ("fig5", "harmonic-3d"):
        a = _run(sid, load_scenario(sid).ship, True, duration=4.0)
        b = _run(sid, load_scenario(sid).ship, False, duration=4.0)
        for name in ("trolley_y", "sway_theta", "sway_delta", "force", "payload_x",
                     "payload_y"):  # fmt: skip
            assert np.array_equal(a[name], b[name]), (sid, name)


def test_the_mru_channels_reach_the_controller_and_the_payload_is_logged_in_n_c() -> None:
    """`Meas.BASE_X`, `BASE_Y`, `YAW` are the crane's surge, sway and yaw at the sample;
    the logged payload position is the model's h-frame one turned by χ and shifted."""
    from seacrane.loop.step import StepRunner

    motion = _base_motion(0.02)
    sc = dataclasses.replace(load_scenario("harmonic-3d").with_simulation(duration=1.0),
                             ship=motion)  # fmt: skip
    runner = StepRunner([sc])
    meas = runner.reset()[0]
    for k in range(30):
        t = k * sc.simulation.control_period
        kin = motion.kinematics(t)
        assert meas[Meas.BASE_X] == float(kin.surge)
        assert meas[Meas.BASE_Y] == float(kin.sway)
        assert meas[Meas.YAW] == float(kin.yaw)
        px, py, _ = runner.payload_position()[0]
        state = runner.x[0]
        pos = model.payload_position(state[0], state[1], state[2], float(kin.roll),
                                     float(kin.pitch), float(kin.heave),
                                     state[dynamics.PlantState.ROPE_LENGTH],
                                     dataclasses.replace(sc.crane, gantry_position=state[
                                         dynamics.PlantState.GANTRY_X]))  # fmt: skip
        c, s = math.cos(float(kin.yaw)), math.sin(float(kin.yaw))
        assert px == pytest.approx(float(kin.surge) + c * pos[0] - s * pos[1], abs=1e-12)
        assert py == pytest.approx(float(kin.sway) + s * pos[0] + c * pos[1], abs=1e-12)
        out = np.full((1, OUT_SIZE), math.nan)
        out[0, Out.FORCE_X] = 0.0  # the gantry is driven in this scenario
        meas, _, status = runner.step([1.0], out)
        assert status[0] == int(Status.RUNNING)
        meas = meas[0]


@pytest.mark.parametrize("value", ["yes", 1])
def test_a_bad_base_compensation_names_the_field(value: object) -> None:
    data = {"id": "x", "controller": {"base_compensation": value}}
    with pytest.raises(SeacraneInputError, match="controller.base_compensation"):
        parse_scenario(data)


def _with_mru(sc, **mru):  # type: ignore[no-untyped-def]
    from seacrane.plant.sensors import MruParameters

    return dataclasses.replace(sc, sensors=dataclasses.replace(
        sc.sensors, mru=MruParameters(**mru)))  # fmt: skip


def test_with_an_mru_the_controller_reads_its_filtered_noisy_outputs_at_the_crane() -> None:
    """`[sensors.mru]`: heave, surge, sway and yaw are the MRU's readings of the crane's
    motion (high-passed translations, noise from the run's own ``mru`` stream), causal
    (a longer run reads the same first samples), the same for the same seed."""
    from seacrane.loop.simulate import prepare
    from seacrane.loop.step import StepRunner
    from seacrane.plant.sensors import MRU_LOOP_CHANNELS, MruParameters, mru_filtered
    from seacrane.seeding import random_streams

    motion = _base_motion(0.02)
    sc = _with_mru(dataclasses.replace(load_scenario("harmonic-3d").with_simulation(
        duration=1.0), ship=motion), highpass_period=20.0)  # fmt: skip
    n = sc.simulation.samples + 1
    ts = sc.simulation.control_period
    t = np.arange(n) * ts
    mru = sc.sensors.mru
    clean = mru_filtered(motion, t, MruParameters(highpass_period=20.0))
    noise = random_streams(sc.seed)["mru"].standard_normal((n, 4))
    want = {"surge": clean["surge"] + 0.01 * noise[:, 0],
            "sway": clean["sway"] + 0.01 * noise[:, 1],
            "heave": clean["heave"] + 0.01 * noise[:, 2],
            "yaw": clean["yaw"] + math.radians(0.1) * noise[:, 3]}  # fmt: skip
    truth = motion.kinematics(t)
    assert np.max(np.abs(want["surge"] - truth.surge)) > 1e-3  # filtered and noisy
    runner = StepRunner([sc])
    meas = runner.reset()[0]
    for k in range(40):
        assert meas[Meas.BASE_X] == want["surge"][k]
        assert meas[Meas.BASE_Y] == want["sway"][k]
        assert meas[Meas.HEAVE] == want["heave"][k]
        assert meas[Meas.YAW] == want["yaw"][k]
        out = np.full((1, OUT_SIZE), math.nan)
        out[0, Out.FORCE_X] = 0.0
        meas = runner.step([0.0], out)[0][0]
    assert mru.highpass_period == 20.0 and MRU_LOOP_CHANNELS == ("surge", "sway", "heave", "yaw")
    longer = prepare(sc.with_simulation(duration=2.0), traces=False).draws
    here = prepare(sc, traces=False).draws
    for c in range(4):  # causal: the first second reads the same in a run twice as long
        m = 2 * n
        assert np.array_equal(here[m + c * n : m + (c + 1) * n],
                              longer[2 * (2 * n - 1) + c * (2 * n - 1):][:n])  # fmt: skip


def test_a_real_mru_costs_part_of_the_compensation_not_all() -> None:
    """The MRU's high-pass leads the wave-frequency motion and its noise enters the
    filters: the payload is held less tightly than with the true motion, and still far
    better than without base compensation."""
    ideal = compute_all(_run("harmonic-3d", _base_motion(0.02), None, duration=15.0))
    off = compute_all(_run("harmonic-3d", _base_motion(0.02), False, duration=15.0))
    sc = load_scenario("harmonic-3d").with_simulation(duration=15.0)
    sc = _with_mru(dataclasses.replace(sc, ship=_base_motion(0.02)), highpass_period=20.0,
                   translation_noise_std=0.0005)  # 1:25 of 100 s and (near) 1 cm  # fmt: skip
    real = compute_all(simulate(sc, engine="compiled"))
    assert ideal["payload_band_radius_m"] < real["payload_band_radius_m"]
    assert real["payload_band_radius_m"] < off["payload_band_radius_m"] / 3


@pytest.mark.parametrize(("table", "field"), [
    ({"mru": {"highpass_period": -1.0}}, "sensors.mru.highpass_period"),
    ({"mru": {"position": [0.0, 0.0, 0.0]}}, "sensors.mru"),
    ({"mru": 3}, "sensors.mru"),
    ({"mru": {"translation_noise_std": "x"}}, "sensors.mru.translation_noise_std"),
])  # fmt: skip
def test_a_bad_mru_table_names_its_field(table: dict, field: str) -> None:
    with pytest.raises(SeacraneInputError, match=f"^{field.replace('.', chr(92) + '.')}"):
        parse_scenario({"id": "x", "sensors": table})


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_each_channel_s_base_feedforward_gives_the_gantry_plant_its_acceleration(
        seed: int) -> None:  # fmt: skip
    """The wiring and the sign of the base's acceleration in both channels of the 3-D
    controllers: in the decoupled states of the 4-coordinate (gantry) plant, a force
    u = m11·a + w11 of the channel's nominal model — the trolley's with (y, θ, φ, a_y), the
    gantry's with (x, −δ, −ψ, a_x) and the cart m_g + m_t, as `smc3d_step` and
    `lqr3d_step` call it — gives the plant, base terms included, the acceleration a; with
    the base term left out or of the other sign it does not."""
    from seacrane.control.measurement import NominalModel, nominal_trolley_dynamics, pack_nominal
    from seacrane.plant.dynamics import Mode, PlantParam, PlantState, accelerations
    from seacrane.plant.model import CraneParameters

    rng = np.random.default_rng(seed)
    m_t, m_p, m_g, h, rope, g = 4.5, 1.0, 10.0, 1.0, 0.7, 9.81
    crane = CraneParameters(trolley_mass=m_t, payload_mass=m_p, gravity=g, crane_height=h,
                            gantry_position=0.3, gantry_mass=m_g)  # fmt: skip
    nom_y = pack_nominal(NominalModel(crane, rope))
    nom_x = pack_nominal(NominalModel(dataclasses.replace(crane, trolley_mass=m_t + m_g), rope))
    pp = np.zeros(dynamics.PLANT_SIZE)
    for name, value in (("TROLLEY_MASS", m_t), ("PAYLOAD_MASS", m_p), ("GRAVITY", g),
                        ("CRANE_HEIGHT", h), ("ROPE_LENGTH", rope), ("GANTRY_MASS", m_g),
                        ("GANTRY_POSITION", 0.3)):  # fmt: skip
        pp[PlantParam[name]] = value
    law = interpreted(nominal_trolley_dynamics)
    acc_of = interpreted(accelerations)
    for _ in range(5):
        a_x, a_y, acc = rng.normal(size=3) * [0.5, 0.5, 1.0]
        x = np.zeros(dynamics.PLANT_STATE_SIZE)
        x[PlantState.ROPE_LENGTH] = rope
        x[PlantState.GANTRY_X], x[PlantState.GANTRY_X_DOT] = rng.normal(size=2) * [0.3, 0.2]
        x[PlantState.TROLLEY_Y], x[PlantState.TROLLEY_Y_DOT] = rng.normal(size=2) * [0.3, 0.2]
        ship = np.zeros(GRID_ROWS)
        ship[ShipRow.COS_ROLL] = 1.0
        ship[ShipRow.BASE_ACCEL_X], ship[ShipRow.BASE_ACCEL_Y] = a_x, a_y
        # the gantry channel: θ = 0, no roll; δ and pitch free
        x[PlantState.SWAY_THETA] = x[PlantState.SWAY_THETA_DOT] = 0.0
        x[PlantState.SWAY_DELTA], x[PlantState.SWAY_DELTA_DOT] = rng.normal(size=2) * 0.1
        psi, psi_dot, psi_ddot = rng.normal(size=3) * [0.05, 0.1, 0.2]
        ship[ShipRow.PITCH], ship[ShipRow.PITCH_DOT], ship[ShipRow.PITCH_DDOT] = (
            psi, psi_dot, psi_ddot)  # fmt: skip
        args = (x[PlantState.GANTRY_X], -x[PlantState.SWAY_DELTA], x[PlantState.GANTRY_X_DOT],
                -x[PlantState.SWAY_DELTA_DOT], -psi, -psi_dot, -psi_ddot)  # fmt: skip
        for base, close in ((a_x, True), (0.0, False), (-a_x, False)):
            m11, w11 = law(nom_x, 0, *args, base)
            _, xdd = acc_of(x, ship, 0.0, m11 * acc + w11, 0.0, pp, int(Mode.GANTRY))
            assert (abs(xdd - acc) < 1e-9) == close, (base, xdd, acc)
        # the trolley channel: δ = 0, no pitch; θ and roll free
        ship[ShipRow.PITCH] = ship[ShipRow.PITCH_DOT] = ship[ShipRow.PITCH_DDOT] = 0.0
        x[PlantState.SWAY_DELTA] = x[PlantState.SWAY_DELTA_DOT] = 0.0
        x[PlantState.SWAY_THETA], x[PlantState.SWAY_THETA_DOT] = rng.normal(size=2) * 0.1
        phi, phi_dot, phi_ddot = rng.normal(size=3) * [0.05, 0.1, 0.2]
        ship[ShipRow.ROLL], ship[ShipRow.ROLL_DOT], ship[ShipRow.ROLL_DDOT] = (
            phi, phi_dot, phi_ddot)  # fmt: skip
        ship[ShipRow.SIN_ROLL], ship[ShipRow.COS_ROLL] = math.sin(phi), math.cos(phi)
        ship[ShipRow.BASE_ACCEL_X] = 0.0
        args = (x[PlantState.TROLLEY_Y], x[PlantState.SWAY_THETA], x[PlantState.TROLLEY_Y_DOT],
                x[PlantState.SWAY_THETA_DOT], phi, phi_dot, phi_ddot)  # fmt: skip
        for base, close in ((a_y, True), (0.0, False), (-a_y, False)):
            m11, w11 = law(nom_y, 0, *args, base)
            ydd, _ = acc_of(x, ship, m11 * acc + w11, 0.0, 0.0, pp, int(Mode.GANTRY))
            assert (abs(ydd - acc) < 1e-9) == close, (base, ydd, acc)


def test_the_animation_draws_the_crane_and_the_payload_in_one_frame() -> None:
    """On a base that surges, sways and yaws the logged payload is in n_c; the animation
    moves the crane (trolley, hull, rail) into n_c too, so the rope it draws has the
    rope's length."""
    from seacrane.study.animation import scene

    sc = dataclasses.replace(load_scenario("harmonic-3d").with_simulation(duration=3.0),
                             ship=_base_motion(0.05))  # fmt: skip
    r = simulate(sc, engine="compiled")
    assert np.max(np.abs(r["ship_surge"])) > 0.02 and np.max(np.abs(r["ship_yaw"])) > 0.02
    for k in (0, 77, 150, 299):
        s = scene(r, k)
        rope = math.dist(s.trolley, s.payload)
        assert rope == pytest.approx(float(r["rope_length"][k]), abs=1e-9), k


def test_the_base_filters_have_their_own_tuning() -> None:
    """``[estimator.base]``: the surge, sway and yaw filters' tuning, parsed with the keys
    of ``[estimator]`` and the control period; on a still base it changes no bit, on
    fpso-deck-mru (an MRU's noise in the loop) the tuning matched to the MRU calms the
    gantry force the roll filter's tuning makes chatter."""
    from seacrane.control.estimation import RollKalmanParameters

    sc = parse_scenario({"id": "x", "estimator": {"base": {"measurement_noise": 1e-7,
                                                           "process_noise": [1e-12, 1e-12, 1e-4]}}})
    assert sc.estimator.base == RollKalmanParameters(
        sample_period=sc.simulation.control_period, measurement_noise=1e-7,
        process_noise=(1e-12, 1e-12, 1e-4))  # fmt: skip
    still = load_scenario("harmonic-3d").with_simulation(duration=3.0)
    tuned = dataclasses.replace(still, estimator=dataclasses.replace(
        still.estimator, base=sc.estimator.base))  # fmt: skip
    a, b = simulate(still, engine="compiled"), simulate(tuned, engine="compiled")
    assert np.array_equal(a["force_x"], b["force_x"]) and np.array_equal(a["force"], b["force"])
    mru = load_scenario("fpso-deck-mru").with_simulation(duration=10.0)
    assert mru.estimator.base is not None
    roll_tuned = dataclasses.replace(mru, estimator=dataclasses.replace(mru.estimator,
                                                                        base=None))
    chatter = [np.std(np.diff(simulate(s, engine="compiled")["force_x"][500:]))
               for s in (mru, roll_tuned)]  # fmt: skip
    assert chatter[0] < chatter[1] / 3, chatter


@pytest.mark.parametrize(("table", "field"), [
    ({"base": {"measurement_noise": -1.0}}, "estimator.base.measurement_noise"),
    ({"base": {"foo": 1.0}}, "estimator.base"),
    ({"base": {"base": {}}}, "estimator.base"),
    ({"base": {"process_noise": [1.0, 2.0]}}, "estimator.base.process_noise"),
    ({"base": 3}, "estimator.base"),
])  # fmt: skip
def test_a_bad_base_filter_table_names_its_field(table: dict, field: str) -> None:
    with pytest.raises(SeacraneInputError, match=f"^{field.replace('.', chr(92) + '.')}"):
        parse_scenario({"id": "x", "estimator": table})
