"""The simulated test rig: drive, encoders, IMU, delay."""

import dataclasses
import math

import numpy as np
import pytest

from seacrane.errors import SeacraneInputError
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import simulate
from seacrane.plant.rig import DriveParameters, ImuParameters, RigParameters
from seacrane.plant.sensors import ImuRollSensor, quantise
from seacrane.study.scenarios import load_scenario, parse_scenario


def test_drive_inverts_its_own_model():
    d = DriveParameters(viscous_friction=0.0, coulomb_friction=0.0)
    for force, v in ((10.0, 0.0), (-35.0, 0.3), (120.0, -0.2)):
        assert d.trolley_force(d.voltage_for(force, v), v) == pytest.approx(force)
    assert d.voltage_for(1e6, 0.0) == d.voltage_limit
    assert d.voltage_for(-1e6, 0.0) == -d.voltage_limit


def test_drive_losses():
    d = DriveParameters()
    # at zero voltage a moving trolley is braked by back-EMF, viscous and Coulomb friction
    f = d.trolley_force(0.0, 0.1)
    expected = -(d.back_emf_damping + d.viscous_friction) * 0.1 - d.coulomb_friction * math.tanh(
        0.1 / d.friction_velocity
    )
    assert f == pytest.approx(expected, rel=1e-9)
    assert d.force_per_volt == pytest.approx(10 * 0.06 / (0.02 * 1.0))


def test_quantise():
    assert quantise(0.123456, 0.001) == pytest.approx(0.123)
    assert quantise(-0.0016, 0.001) == pytest.approx(-0.002)
    assert quantise(0.3, 0.0) == 0.3


def test_imu_noise_density_bias_and_quantisation():
    p = ImuParameters(noise_density=2e-4, bias=0.001, quantisation=1e-5)
    sensor = ImuRollSensor(p, 100.0, np.random.default_rng(0))
    samples = np.array([sensor.measure(0.01) for _ in range(20000)])
    assert np.mean(samples) == pytest.approx(0.011, abs=2e-5)
    assert np.std(samples) == pytest.approx(2e-4 * math.sqrt(50.0), rel=0.03)
    np.testing.assert_allclose(samples / 1e-5, np.round(samples / 1e-5), atol=1e-6)


def rig_scenario(**rig):
    return parse_scenario({"id": "r", "ship": {"kind": "harmonic"}, "rig": rig})


def test_rig_section_parses_and_validates():
    sc = rig_scenario(delay_samples=2, drive={"voltage_limit": 12.0})
    assert sc.rig.delay_samples == 2 and sc.rig.drive.voltage_limit == 12.0
    with pytest.raises(SeacraneInputError, match="rig.drive.resistance: must be in"):
        rig_scenario(drive={"resistance": 0.0})
    with pytest.raises(SeacraneInputError, match="rig.delay_samples"):
        rig_scenario(delay_samples=-1)
    with pytest.raises(SeacraneInputError, match="unknown key 'volts'"):
        rig_scenario(drive={"volts": 3.0})


def test_delay_shifts_the_applied_force_by_one_sample():
    base = load_scenario("fig4")
    ideal_rig = RigParameters(
        drive=DriveParameters(viscous_friction=0.0, coulomb_friction=0.0, voltage_limit=1e6),
        encoders=dataclasses.replace(RigParameters().encoders, trolley_resolution=0.0,
                                     rope_angle_resolution=0.0),
        imu=ImuParameters(noise_density=0.0, quantisation=0.0),
        delay_samples=1,
    )
    r = simulate(dataclasses.replace(base, rig=ideal_rig).with_simulation(duration=0.05))
    drive = ideal_rig.drive
    # sample 0 applies the empty delay line (0 N); sample k applies the command of k-1,
    # turned into a voltage at the encoder's backward-difference velocity
    assert r["voltage"][0] == pytest.approx(0.0, abs=1e-12)
    for k in (1, 2, 3):
        v_hat = (r["trolley_y"][k] - r["trolley_y"][k - 1]) / 0.01
        expected = drive.voltage_for(r["force_command"][k - 1], v_hat)
        assert r["voltage"][k] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("sid", ["exp1", "exp3", "exp4-long"])
def test_rig_runs_converged_in_the_integrator_step(sid):
    # the default rig: quantised encoders, Coulomb friction, IMU noise, delay
    sc = load_scenario(sid)
    a = compute_all(simulate(sc))
    b = compute_all(simulate(sc.with_simulation(integrator_step=sc.simulation.integrator_step / 2)))
    for name, value in a.items():
        if np.isnan(value):
            assert np.isnan(b[name])
            continue
        assert abs(b[name] - value) <= 0.005 * abs(value) + 1e-12, (name, value, b[name])
