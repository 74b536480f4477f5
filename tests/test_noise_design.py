"""Filters designed from the sensors (issue 29, part 2; docs/controllers.md, "Designed for
your crane"): r = max(σ², floor), the white-jerk process noise at the filter's bandwidth,
P₀ at the filter's scale; no noise, a given ``[estimator]`` or ``design = "given"``: today's
filters, so the paper's built-ins keep their bits."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest

from seacrane.control.design import (
    C_FILTER_BANDWIDTH,
    R_FLOOR,
    DesignBasis,
    design_estimator,
    design_noisy_estimator,
    filter_bandwidth,
)
from seacrane.control.estimation import RollKalmanParameters
from seacrane.errors import SeacraneInputError
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import simulate
from seacrane.plant.model import CraneParameters
from seacrane.study.scenarios import builtin_data, builtin_ids, parse_scenario, scenario_source

ROOT = Path(__file__).resolve().parents[1]
BARGE = DesignBasis(CraneParameters(trolley_mass=4e4, payload_mass=3.5e4, crane_height=35.0),
                    rope_length=25.0)  # fmt: skip


def _example(name: str, **changes):
    data, folder = scenario_source(ROOT / "examples" / f"{name}.toml")
    data = copy.deepcopy(data)
    for section, values in changes.items():
        if isinstance(values, dict):
            data.setdefault(section, {}).update(values)
        else:
            data[section] = values
    return data, folder


def test_r_is_the_sensor_variance_and_the_floor():
    out = design_noisy_estimator(BARGE, 1e-3)
    assert out["measurement_noise"] == 1e-6
    assert design_noisy_estimator(BARGE, 1e-9)["measurement_noise"] == R_FLOOR
    with pytest.raises(SeacraneInputError, match="noise_std"):
        design_noisy_estimator(BARGE, 0.0)


def test_the_bandwidth_is_todays_at_most_the_motions_multiple():
    ts = BARGE.sample_period
    today = filter_bandwidth(design_estimator(BARGE), 1.0, ts)
    free = design_noisy_estimator(BARGE, 1e-3)
    assert filter_bandwidth(free["process_noise"], free["measurement_noise"], ts) == (
        pytest.approx(today, rel=1e-12))
    assert free["process_noise"][:2] == (0.0, 0.0)  # the white-jerk model
    slow = 0.5  # [rad/s] a ship motion slow enough for the limit to act
    out = design_noisy_estimator(BARGE, 1e-3, slow)
    assert C_FILTER_BANDWIDTH * slow < today
    w = filter_bandwidth(out["process_noise"], out["measurement_noise"], ts)
    assert w == pytest.approx(C_FILTER_BANDWIDTH * slow, rel=1e-12)
    assert out["initial_covariance"] == pytest.approx((1e-6, 1e-6 * w * w, 1e-6 * w**4))
    fast = design_noisy_estimator(BARGE, 1e-3, 100.0)  # a fast motion: today's bandwidth
    assert fast == free
    RollKalmanParameters(**out)  # a valid tuning


def test_noisy_example_gets_the_sensor_filters():
    data, folder = _example("fpso-deck-crane")
    sc = parse_scenario(data, folder=folder)
    sigma = data["sensors"]["roll_noise_std"]
    assert sc.estimator.measurement_noise == sigma**2
    assert sc.estimator.base.measurement_noise == pytest.approx(0.01**2)  # the MRU's 1 cm
    base = sc.estimator.base  # no known peak for the base's motion: today's bandwidth
    todays = filter_bandwidth(design_estimator(DesignBasis.of(sc)), 1.0, 0.01)
    assert filter_bandwidth(base.process_noise, base.measurement_noise, 0.01) == (
        pytest.approx(todays, rel=1e-12))
    roll = filter_bandwidth(sc.estimator.process_noise, sc.estimator.measurement_noise, 0.01)
    assert roll == pytest.approx(min(todays, C_FILTER_BANDWIDTH * 2.0 * math.pi / 10.0))
    pitch = sc.controller_3d.pitch_estimator
    assert pitch is not None and pitch.measurement_noise == sigma**2
    today = RollKalmanParameters(sample_period=0.01,
                                 process_noise=design_estimator(DesignBasis.of(sc)))
    assert sc.controller_3d.heave_estimator == today  # heave and deck: today's
    assert sc.controller_3d.deck_estimator == today


def test_no_noise_or_given_values_keep_todays_filters():
    quiet = {"roll_noise_std": 0.0, "mru": {"highpass_period": 100.0,
                                             "translation_noise_std": 0.0,
                                             "heading_noise_std": 0.0}}  # fmt: skip
    data, folder = _example("fpso-deck-crane", sensors=quiet)
    sc = parse_scenario(data, folder=folder)
    today = RollKalmanParameters(sample_period=0.01,
                                 process_noise=design_estimator(DesignBasis.of(sc)))
    assert sc.estimator == today
    assert sc.controller_3d.pitch_estimator is None
    data, folder = _example("user-crane-barge", estimator={"measurement_noise": 1.0})
    assert parse_scenario(data, folder=folder).estimator.initial_covariance == (1.0, 1.0, 1.0)
    data, folder = _example("user-crane-barge", controller={"design": "given"})
    assert parse_scenario(data, folder=folder).estimator == RollKalmanParameters()


@pytest.mark.parametrize("sid", builtin_ids())
def test_builtins_keep_their_filters(sid):
    """Every built-in's filters are the ones its file gives or today's (the sensor rule
    never applies to them: they give their [estimator], have no sensor noise or use
    design = "given")."""
    data = builtin_data(sid)
    sc = parse_scenario(data)
    given = {k: v for k, v in data.get("estimator", {}).items() if k != "base"}
    assert sc.estimator.measurement_noise == given.get("measurement_noise", 1.0)
    assert sc.estimator.initial_covariance == tuple(given.get("initial_covariance",
                                                              (1.0, 1.0, 1.0)))
    if "base" not in data.get("estimator", {}):
        assert sc.estimator.base is None
    for c3 in (sc.controller_3d, sc.default_3d):
        if c3 is not None:
            for key in ("pitch_estimator", "heave_estimator", "deck_estimator"):
                if key not in data.get("controller_3d", {}):
                    assert getattr(c3, key) is None, (sid, key)


def _metrics(data, folder):
    return compute_all(simulate(parse_scenario(data, folder=folder)))


def test_designed_filters_cut_the_noise_force_and_keep_the_bands():
    """On the issue's crane (80 s, the bands from 60 s): with its 1 mrad roll noise the
    designed filters vary the force less than today's (measured 36.5× against 48.2× the
    noise-free run's) and keep the payload and sway bands within 1.1× the noise-free run's
    (measured 1.09×, 1.08×); the drive's limiter acts less (0.68 s against 1.02 s)."""
    clean = _metrics(*_example("user-crane-barge", duration=80.0,
                               sensors={"roll_noise_std": 0.0}))  # fmt: skip
    today = _metrics(*_example("user-crane-barge", duration=80.0,
                               estimator={"measurement_noise": 1.0}))  # fmt: skip
    designed = _metrics(*_example("user-crane-barge", duration=80.0))
    assert designed["control_tv_N"] < 0.8 * today["control_tv_N"]
    for key in ("payload_band_radius_m", "sway_band_rad"):
        assert designed[key] <= 1.1 * clean[key], key
    assert designed["trolley_limit_time_s"] < today["trolley_limit_time_s"]


@pytest.mark.xfail(strict=True, reason="issue 29's TV goal (<= 2x the noise-free run's) is "
                   "not met by the filters alone: docs/controllers.md, 'Filters from the "
                   "sensors'")  # fmt: skip
def test_the_issues_tv_goal():
    clean = _metrics(*_example("user-crane-barge", duration=80.0,
                               sensors={"roll_noise_std": 0.0}))  # fmt: skip
    designed = _metrics(*_example("user-crane-barge", duration=80.0))
    assert designed["control_tv_N"] <= 2.0 * clean["control_tv_N"]
    assert math.isfinite(designed["control_tv_N"])
