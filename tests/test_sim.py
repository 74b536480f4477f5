"""Closed-loop simulator: convergence in the step, seeding, divergence, files."""

import dataclasses

import numpy as np
import pytest

from seacrane.loop.metrics import compute_all
from seacrane.loop.result import SimulationResult
from seacrane.loop.simulate import simulate
from seacrane.seeding import STREAMS, random_streams
from seacrane.study.scenarios import load_scenario


@pytest.mark.parametrize("sid", ["fig4", "fig5", "fig6", "fig8", "sea-oblique",
                                 "sea-oblique-planar", "harmonic-3d", "hoist-transfer"])
def test_metrics_converged_in_the_integrator_step(sid):
    sc = load_scenario(sid)
    coarse = compute_all(simulate(sc))
    half = sc.simulation.integrator_step / 2
    fine = compute_all(simulate(sc.with_simulation(integrator_step=half)))
    for name, value in coarse.items():
        if np.isnan(value):
            assert np.isnan(fine[name]), name
            continue
        assert abs(fine[name] - value) <= 0.005 * abs(value) + 1e-12, (name, value, fine[name])


def test_same_seed_same_run_bit_for_bit():
    sc = load_scenario("fig6")
    a, b = simulate(sc), simulate(sc)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    c = simulate(dataclasses.replace(sc, seed=sc.seed + 1))
    assert not np.array_equal(a["ship_roll_measured"], c["ship_roll_measured"])


def test_streams_are_independent_and_stable():
    assert STREAMS[:2] == ("waves", "roll_sensor")
    s = random_streams(11)
    w, r = s["waves"].standard_normal(5), s["roll_sensor"].standard_normal(5)
    assert not np.allclose(w, r)
    np.testing.assert_array_equal(random_streams(11)["roll_sensor"].standard_normal(5), r)


def test_noise_does_not_change_the_sea():
    sc = load_scenario("fig6")
    quiet = simulate(dataclasses.replace(sc, sensors=dataclasses.replace(sc.sensors,
                                                                          roll_noise_std=0.0)))
    noisy = simulate(sc)
    np.testing.assert_array_equal(quiet["ship_roll"], noisy["ship_roll"])
    noise = noisy["ship_roll_measured"] - noisy["ship_roll"]
    assert np.std(noise) == pytest.approx(0.003, rel=0.1)
    assert abs(np.corrcoef(noise[:-1], noise[1:])[0, 1]) < 0.1  # white


def test_payload_position_is_the_reference_frame_geometry():
    r = simulate(load_scenario("fig5"))
    phi, y, th, rope = r["ship_roll"], r["trolley_y"], r["sway_theta"], r["rope_length"]
    expected = y * np.cos(phi) - 1.0 * np.sin(phi) + rope * np.sin(th)  # δ = ψ = 0
    np.testing.assert_allclose(r["payload_y"], expected, atol=1e-12)


def test_divergence_stops_and_keeps_what_was_computed():
    sc = load_scenario("fig4")
    # a controller that pushes the wrong way: negative k2 is refused, so flip the target
    # and remove the force budget through a huge sway initial condition instead
    bad = dataclasses.replace(
        sc, controller=dataclasses.replace(sc.controller, k1=200.0, k2=400.0,
                                           switching_gain=5000.0),
    )
    r = simulate(bad)
    assert r.status == "diverged"
    assert "t=" in r.message
    assert 0 < r.time.size < sc.simulation.samples + 1
    assert np.all(np.isfinite(r["trolley_y"]))


def test_force_limit_is_applied():
    sc = load_scenario("fig4").with_simulation(force_limit=50.0)
    r = simulate(sc)
    assert np.max(np.abs(r["force"])) <= 50.0
    assert np.max(np.abs(r["force_command"])) > 50.0


def test_csv_and_npz_round_trip(tmp_path):
    r = simulate(load_scenario("fig5").with_simulation(duration=1.0))
    r.to_npz(tmp_path / "r.npz")
    back = SimulationResult.from_npz(tmp_path / "r.npz")
    for name in r:
        np.testing.assert_array_equal(back[name], r[name])
    assert back.meta == r.meta
    path = r.to_csv(tmp_path / "r.csv")
    lines = path.read_text().splitlines()
    assert lines[1].startswith("time [s],trolley_y [m]")
    data = np.loadtxt(path, delimiter=",", comments="#", skiprows=2)
    np.testing.assert_array_equal(data[:, 0], r.time)
    assert not list(tmp_path.glob(".*.tmp"))
