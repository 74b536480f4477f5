"""The compiled fast path (`seacrane.loop.engine`) pinned to the reference loop
(`seacrane.loop.sim`).

A paired design — every built-in scenario plus seeded variations of rope length, payload
mass, roll amplitude and frequency, seeds, noise, force limit, delay, encoders, sea states
(full DOF), SMC/FSMC, sgn/sat, compensation, filters, steps and initial conditions — runs
through both paths; every metric of `compute_all` must agree to 1e-9 relative (with equal
NaN-ness), the status and message must be equal and the signals must agree closely.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import tomllib
import warnings
from importlib import resources

import numpy as np
import pytest

from seacrane.control.fuzzy import FuzzyGainScheduler
from seacrane.loop import engine
from seacrane.loop.metrics import compute_all
from seacrane.loop.sim import simulate
from seacrane.plant.sensors import SensorParameters
from seacrane.plant.ship import RecordedMotion, ShipKinematics
from seacrane.study.scenarios import Scenario, builtin_ids, load_scenario, parse_scenario

pytestmark = pytest.mark.skipif(not engine.NUMBA_AVAILABLE, reason="numba is not installed")

REL = 1e-9


def _toml(sid: str) -> dict:
    text = (resources.files("seacrane") / "builtin_scenarios" / f"{sid}.toml").read_text()
    return tomllib.loads(text)


def _merge(base: dict, changes: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict) and "kind" not in value:
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def _variant(sid: str, name: str, **changes: object) -> Scenario:
    data = _merge(_toml(sid), {"id": name, **changes})
    return parse_scenario(data)


def _random_design() -> list[Scenario]:
    """Seeded variations around fig5 / fig6 / exp1 / a spectral sea (reproducible)."""
    rng = np.random.default_rng(20240601)
    u = lambda lo, hi: float(rng.uniform(lo, hi))  # noqa: E731
    sea_hull = {"length": 120.0, "beam": 40.0, "draught": 6.0, "block_coefficient": 0.8,
                "metacentric_height": 5.0}
    out = [
        _variant("fig5", "v-rope-mass", duration=8.0, seed=int(rng.integers(1000)),
                 crane={"rope_length": u(0.4, 1.0), "payload_mass": u(0.5, 2.5)},
                 ship={"roll_amplitude": u(0.005, 0.04), "roll_frequency": u(0.6, 2.0),
                       "roll_phase": u(0, 6)}),
        _variant("fig6", "v-noise", duration=8.0, seed=int(rng.integers(1000)),
                 sensors={"roll_noise_std": u(0.001, 0.006)}),
        _variant("fig5", "v-smc-sign-limit", duration=8.0,
                 controller={"fuzzy": False, "switching": "sign"},
                 simulation={"force_limit": u(20.0, 60.0)}),
        _variant("fig5", "v-nocomp-filters", duration=7.0,
                 controller={"roll_compensation": False, "velocity_filter_tau": 0.02,
                             "sliding_rate_filter_tau": 0.05},
                 estimator={"prediction_steps": 3}),
        _variant("fig5", "v-fsmc-ranges", duration=7.0,
                 controller={"boundary_layer": 0.5, "sliding_range": [-0.5, 0.4],
                             "sliding_rate_range": [-3.0, 1.0], "fuzzy_gain_range": [5.0, 35.0],
                             "saturation_width": 0.3},
                 estimator={"prediction_steps": 0, "process_noise": [0.05, 10.0, 5000.0]}),
        _variant("fig5", "v-nominal-mismatch", duration=7.0,
                 controller={"nominal": {"rope_length": 0.6, "payload_mass": 1.3}},
                 crane={"gantry_position": 0.4}),
        _variant("fig4", "v-still-initial-sway", duration=7.0, target_payload_y=0.8,
                 simulation={"initial_sway_theta": 0.2, "initial_trolley_y": -0.1}),
        _variant("fig4", "v-still-zero-target", duration=6.0, target_payload_y=0.0,
                 simulation={"initial_sway_theta": -0.1}),
        _variant("fig5", "v-lateral-sway", duration=6.0,  # delta != 0: the full-DOF path
                 simulation={"initial_sway_delta": 0.15}),
        _variant("fig5", "v-steps", duration=7.0,
                 simulation={"control_period": 0.02, "integrator_step": 0.002}),
        _variant("exp1", "v-rig-delay", duration=8.0, seed=int(rng.integers(1000)),
                 rig={"delay_samples": 2, "imu": {"bias": 0.002, "noise_density": 3e-4},
                      "encoders": {"trolley_resolution": 5e-5},
                      "drive": {"coulomb_friction": 1.0, "voltage_limit": 18.0}}),
        _variant("exp1", "v-rig-ideal-sensors", duration=7.0,
                 ship={"kind": "harmonic", "roll_amplitude": 0.03, "roll_frequency": 1.1},
                 rig={"delay_samples": 0,
                      "imu": {"quantisation": 0.0, "noise_density": 0.0},
                      "encoders": {"trolley_resolution": 0.0, "rope_angle_resolution": 0.0}}),
        _variant("fig5", "v-sea-full-dof", duration=7.0, seed=int(rng.integers(1000)),
                 ship={"kind": "sea", "hs": 2.0, "tp": 9.0, "heading_deg": 60.0,
                       "n_components": 40, "model_scale": 25.0,
                       "motions": ["roll", "pitch", "heave"], "hull": sea_hull},
                 crane={"gantry_position": 0.2}),
        _variant("fig5", "v-sea-pm-roll", duration=7.0, seed=int(rng.integers(1000)),
                 ship={"kind": "sea", "spectrum": "pierson-moskowitz", "hs": 3.0, "tp": 11.0,
                       "n_components": 30, "model_scale": 25.0, "hull": sea_hull},
                 controller={"fuzzy": False}),
    ]
    t = np.linspace(0.0, 8.0, 161)
    recorded = RecordedMotion(time=t, roll=0.02 * np.sin(1.3 * t) + 0.005 * np.sin(3.1 * t),
                              heave=0.01 * np.sin(0.7 * t), smoothing=0.0)
    out.append(dataclasses.replace(_variant("fig5", "v-recorded", duration=7.0),
                                   ship=recorded))
    return out


def _diverging() -> Scenario:
    sc = load_scenario("fig4")
    return dataclasses.replace(
        sc, id="v-diverging",
        controller=dataclasses.replace(sc.controller, k1=200.0, k2=400.0, switching_gain=5000.0),
    )


DESIGN = [load_scenario(sid) for sid in builtin_ids()] + _random_design() + [_diverging()]


def _assert_metrics_agree(ref: dict[str, float], fast: dict[str, float], rel: float,
                          label: str) -> None:
    assert list(ref) == list(fast), label
    for name, a in ref.items():
        b = fast[name]
        if math.isnan(a) or math.isnan(b):
            assert math.isnan(a) and math.isnan(b), (label, name, a, b)
            continue
        assert abs(a - b) <= rel * max(abs(a), abs(b)), (label, name, a, b)


@pytest.fixture(scope="module")
def paired() -> list[tuple[Scenario, object, object]]:
    """(scenario, reference result, fast result) for the whole design."""
    return [(sc, simulate(sc), engine.simulate_fast(sc)) for sc in DESIGN]


def test_design_is_large_and_varied():
    assert len(DESIGN) >= 20
    kinds = {type(sc.ship).__name__ for sc in DESIGN}
    assert {"StillShip", "HarmonicRoll", "RecordedMotion"} <= kinds
    assert any(sc.rig is not None for sc in DESIGN)
    assert all(engine.supports(sc) for sc in DESIGN)


def test_every_metric_agrees_with_the_reference(paired):
    for sc, ref, fast in paired:
        _assert_metrics_agree(compute_all(ref), compute_all(fast), REL, sc.id)


def test_status_message_and_signals_agree(paired):
    for sc, ref, fast in paired:
        assert fast.status == ref.status, sc.id
        assert fast.message == ref.message, sc.id
        assert fast.meta == ref.meta, sc.id
        assert fast.scenario_id == ref.scenario_id
        assert fast.target_payload_y == ref.target_payload_y
        assert list(fast.signals) == list(ref.signals), sc.id
        for name in ref.signals:
            a, b = ref[name], fast[name]
            assert a.shape == b.shape, (sc.id, name)
            assert np.array_equal(np.isnan(a), np.isnan(b)), (sc.id, name)
            scale = float(np.nanmax(np.abs(a))) if np.any(np.isfinite(a)) else 0.0
            np.testing.assert_allclose(b, a, rtol=0.0, atol=1e-9 * scale + 1e-15,
                                       err_msg=f"{sc.id}: {name}")


def test_the_diverging_run_stops_where_the_reference_stops(paired):
    sc, ref, fast = next(p for p in paired if p[0].id == "v-diverging")
    assert ref.status == fast.status == "diverged"
    assert fast.message == ref.message
    assert fast.time.size == ref.time.size < sc.simulation.samples + 1


def test_round_off_agreement_where_no_blas_or_pow_is_involved(paired):
    # still ship, ideal sensors: the Kalman filter only sees zeros, so the two paths
    # perform nearly the same IEEE operations and agree to the last bits (bit for bit at
    # some integrator steps; a few ulp at others, from the compiled expression order)
    sc, ref, fast = next(p for p in paired if p[0].id == "fig4")
    for name in ref.signals:
        np.testing.assert_allclose(fast[name], ref[name], rtol=1e-10, atol=1e-9,
                                   err_msg=name)


class _NanRollAfter:
    """Harmonic roll that becomes NaN from ``t_nan`` on (a broken sensor feed)."""

    def __init__(self, t_nan: float) -> None:
        self.t_nan = t_nan

    def kinematics(self, t):
        t = np.asarray(t, dtype=float)
        roll = np.where(t < self.t_nan, 0.02 * np.sin(1.25 * t), np.nan)
        z = np.zeros_like(t)
        return ShipKinematics(roll=roll, roll_dot=np.where(np.isnan(roll), np.nan, 0.0),
                              roll_ddot=z)


def test_non_finite_ship_motion_diverges_like_the_reference():
    sc = dataclasses.replace(load_scenario("fig5").with_simulation(duration=2.0),
                             ship=_NanRollAfter(1.0))
    ref, fast = simulate(sc), engine.simulate_fast(sc)
    assert ref.status == fast.status == "diverged"
    assert fast.message == ref.message
    assert fast.time.size == ref.time.size
    for name in ref.signals:
        np.testing.assert_allclose(fast[name], ref[name], rtol=1e-9, atol=1e-12,
                                   equal_nan=True, err_msg=name)


def test_batch_equals_single_runs(paired):
    scenarios = [sc for sc, _, _ in paired]
    batch = engine.simulate_batch(scenarios, chunk_size=7)  # several chunks
    for (sc, _, fast), metrics in zip(paired, batch, strict=True):
        _assert_metrics_agree(compute_all(fast), metrics, 1e-12, sc.id)
    traced = engine.simulate_batch(scenarios[:6], traces=True, workers=1)
    for (sc, _, fast), res in zip(paired[:6], traced, strict=True):
        assert res.status == fast.status and res.message == fast.message
        for name in fast.signals:
            np.testing.assert_array_equal(res[name], fast[name], err_msg=f"{sc.id}: {name}")


def test_same_seed_is_bit_identical_and_seeds_matter():
    for sid in ("fig6", "exp1"):
        sc = load_scenario(sid).with_simulation(duration=3.0)
        a, b = engine.simulate_fast(sc), engine.simulate_fast(sc)
        for name in a.signals:
            np.testing.assert_array_equal(a[name], b[name], err_msg=name)
        c = engine.simulate_fast(dataclasses.replace(sc, seed=sc.seed + 1))
        assert not np.array_equal(a["ship_roll_measured"], c["ship_roll_measured"])


def test_planar_closed_form_is_the_generated_model_bit_for_bit(monkeypatch):
    for sid in ("fig5", "fig7", "exp1"):
        sc = load_scenario(sid).with_simulation(duration=4.0)
        planar = engine.simulate_fast(sc)
        monkeypatch.setattr(engine, "_PLANAR", False)
        generic = engine.simulate_fast(sc)
        monkeypatch.setattr(engine, "_PLANAR", True)
        for name in planar.signals:
            np.testing.assert_array_equal(planar[name], generic[name], err_msg=name)


def test_fuzzy_kernel_is_the_table1_scheduler():
    for ranges in (((-0.3, 0.3), (-2.0, 2.0), (10.0, 40.0)),
                   ((-0.5, 0.4), (-3.0, 1.0), (5.0, 35.0))):
        sch = FuzzyGainScheduler.from_table1(*ranges)
        fz = engine._fuzzy_tables(sch)
        w = np.empty(int(fz[2]) + 1)
        s_grid = np.concatenate([np.linspace(-0.7, 0.7, 57), sch._in[0][2]])
        sd_grid = np.concatenate([np.linspace(-4.0, 4.0, 41), sch._in[1][2]])
        for s in s_grid:
            for sd in sd_grid:
                assert engine._fuzzy_gain(s, sd, fz, w) == pytest.approx(sch(s, sd),
                                                                         rel=1e-14, abs=0)


def test_smc_variants_given_as_controllers_run_on_the_kernel():
    from seacrane.study.compare import make_controller

    sc = load_scenario("fig5").with_simulation(duration=6.0)
    for name in ("smc", "smc-sign"):
        assert engine.supports(sc, name)
        ref = compute_all(simulate(sc, make_controller(name, sc)))
        _assert_metrics_agree(ref, compute_all(engine.simulate_fast(sc, name)), REL, name)
        _assert_metrics_agree(ref, engine.simulate_batch([sc], name)[0], REL, name)


def test_baselines_and_unknown_configurations_fall_back_to_the_reference():
    from seacrane.study.compare import make_controller

    sc = load_scenario("fig5").with_simulation(duration=1.0)
    assert not engine.supports(sc, "lqr")
    ref = simulate(sc, make_controller("lqr", sc))
    fast = engine.simulate_fast(sc, make_controller("lqr", sc))
    for name in ref.signals:
        np.testing.assert_array_equal(fast[name], ref[name])

    extended = dataclasses.make_dataclass(
        "ExtendedSensors", [("dropout_rate", float, dataclasses.field(default=0.1))],
        bases=(SensorParameters,), frozen=True,
    )
    odd = dataclasses.replace(sc, sensors=extended(roll_noise_std=0.0))
    assert "fast path" in engine.unsupported_reason(odd)
    assert compute_all(engine.simulate_fast(odd)) == compute_all(simulate(odd))
    assert engine.simulate_batch([odd])[0] == compute_all(simulate(odd))


def test_without_numba_the_reference_runs_with_one_warning(monkeypatch):
    sc = load_scenario("fig5").with_simulation(duration=0.5)
    monkeypatch.setattr(engine, "NUMBA_AVAILABLE", False)
    monkeypatch.setattr(engine, "_WARNED", False)
    with pytest.warns(RuntimeWarning, match="numba is not importable"):
        r = engine.simulate_fast(sc)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        engine.simulate_fast(sc)  # warned once per process
    ref = simulate(sc)
    for name in ref.signals:
        np.testing.assert_array_equal(r[name], ref[name])


def test_in_place_harmonic_kinematics_are_the_class_kinematics():
    from seacrane.plant.ship import HarmonicRoll

    motion = HarmonicRoll(amplitude=0.021, frequency=1.37, phase=0.4)
    t = engine._grid(2 * 300 * 5 + 1, 0.002)
    ship = np.empty((7, t.size))
    engine._fill_ship(motion, t, ship)
    kin = motion.kinematics(t)
    for row, name in enumerate(engine._SHIP_ROWS):
        # numpy's float64 sin/cos are the C library's here; allow an ulp elsewhere
        np.testing.assert_allclose(ship[row], np.broadcast_to(getattr(kin, name), t.shape),
                                   rtol=4e-16, atol=1e-300, err_msg=name)
