"""Scenario files: built-ins, schema and bad input."""

import math

import numpy as np
import pytest

from seacrane.errors import SeacraneInputError
from seacrane.plant.ship import HarmonicRoll, StillShip
from seacrane.study.scenarios import builtin_ids, load_scenario

PAPER_IDS = ["fig4", "fig5", "fig5-nocomp", "fig6", "fig7", "fig8"]


def test_builtins_are_the_papers_simulation_cases():
    assert set(PAPER_IDS) <= set(builtin_ids())
    for sid in builtin_ids():
        sc = load_scenario(sid)
        assert sc.id == sid


def test_builtins_carry_the_papers_parameters():
    sc = load_scenario("fig5")
    assert (sc.crane.trolley_mass, sc.crane.payload_mass, sc.crane.crane_height) == (4.5, 1, 1)
    assert sc.crane.gravity == 9.81 and sc.rope_length == 0.7
    c = sc.controller
    assert (c.k1, c.k2, c.switching_gain, c.boundary_layer) == (1.83, 2.5, 45.0, 0.3)
    assert c.fuzzy and c.roll_compensation
    assert sc.estimator.process_noise == (0.1, 20.0, 10000.0)
    assert sc.estimator.measurement_noise == 1.0 and sc.estimator.sample_period == 0.01
    assert sc.target_payload_y == 0.5
    assert sc.ship == HarmonicRoll(amplitude=0.02, frequency=1.25)
    assert isinstance(load_scenario("fig4").ship, StillShip)
    assert not load_scenario("fig5-nocomp").controller.roll_compensation
    assert load_scenario("fig6").sensors.roll_noise_std == pytest.approx(0.15 * 0.02)
    for sid, rope in (("fig7", 0.5), ("fig8", 0.85)):
        sc = load_scenario(sid)
        assert sc.rope_length == rope and sc.nominal.rope_length == 0.7


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_minimal_file_and_defaults(tmp_path):
    sc = load_scenario(write(tmp_path, 'id = "mine"\n[ship]\nkind = "harmonic"\n'
                             'roll_amplitude_deg = 2.0\n'))
    assert sc.ship.amplitude == pytest.approx(math.radians(2.0))
    assert sc.nominal.rope_length == sc.rope_length == 0.7


def test_nominal_defaults_to_the_plant_and_can_differ(tmp_path):
    sc = load_scenario(write(tmp_path, 'id = "m"\n[crane]\npayload_mass = 2.0\n'
                             '[controller.nominal]\nrope_length = 0.9\n'))
    assert sc.nominal.crane.payload_mass == 2.0 and sc.nominal.rope_length == 0.9


@pytest.mark.parametrize(
    "text, message",
    [
        ('id = "x"\n[crane\n', "malformed TOML"),
        ('id = "x"\n[crane]\npayload_mass = -1.0\n', "crane.payload_mass: must be in"),
        ('id = "x"\n[crane]\nrope_length = 0.0\n', "crane.rope_length: must be in"),
        ('id = "x"\n[crane]\nrope_length = -0.3\n', "crane.rope_length: must be in"),
        ('id = "x"\n[crane]\npaylod_mass = 1.0\n', "unknown key 'paylod_mass'.*payload_mass"),
        ('id = "x"\ncolour = 1\n', "unknown key 'colour'"),
        ('id = "x"\n[ship]\nkind = "wavy"\n', "ship.kind: must be one of"),
        ('id = "x"\n[controller]\nk1 = "fast"\n', "controller.k1: must be a number"),
        ('id = "x"\n[controller]\nswitching = "tanh"\n', "controller.switching"),
        ('id = "x"\n[controller.nominal]\npayload_mass = 0\n',
         "controller.nominal.payload_mass: must be in"),
        ('id = "x"\n[simulation]\nintegrator_step = 0.003\n', "must divide control_period"),
        ('id = "x"\nseed = -3\n', "seed: must be an integer >= 0"),
        ('id = "x"\nduration = 0\n', "duration: must be in"),
        ('title = "no id"\n', "id: required"),
        ('id = "x"\n[ship]\nkind = "recorded"\nfile = "nope.csv"\n', "cannot read"),
        ('id = "x"\n[estimator]\nprocess_noise = [1, 2]\n', "estimator.process_noise"),
    ],
)
def test_bad_files_give_one_clear_line(tmp_path, text, message):
    with pytest.raises(SeacraneInputError, match=message) as info:
        load_scenario(write(tmp_path, text))
    assert "\n" not in str(info.value)
    assert str(info.value).startswith("s.toml: ")


def test_record_too_short_is_rejected(tmp_path):
    rows = "\n".join(f"{0.1 * i},0.0" for i in range(50))
    write(tmp_path, "time,roll\n" + rows + "\n", "roll.csv")
    p = write(tmp_path, 'id = "x"\nduration = 20.0\n[ship]\nkind = "recorded"\n'
              'file = "roll.csv"\n')
    with pytest.raises(SeacraneInputError, match="record too short"):
        load_scenario(p)


def test_unknown_id_suggests_a_builtin():
    with pytest.raises(SeacraneInputError, match="did you mean 'fig5'"):
        load_scenario("fig55")


def test_builtin_criteria_are_their_claims_thresholds():
    """The bands a built-in's figures draw (``[criteria]``) are the thresholds its claims
    check: every ``<id> payload_band_m … ≤ X`` (or the radius in 3-D) and ``<id>
    sway_band_rad … ≤ X`` (or δ) claim, ``max(a, b)`` forms included."""
    import re

    from seacrane.study.reproduce import CLAIMS

    metric = {"payload_band_m": "payload_band", "payload_band_radius_m": "payload_band",
              "sway_band_rad": "sway_band", "delta_band_rad": "sway_band"}  # fmt: skip
    pattern = re.compile(r"^(?:max\(([\w-]+), ([\w-]+)\)|([\w-]+)) (payload_band_m|"
                         r"payload_band_radius_m|sway_band_rad|delta_band_rad)\b[^≤]* ≤ "
                         r"([0-9.]+) (m|rad)$")  # fmt: skip
    checked = 0
    for claim in CLAIMS:
        m = pattern.match(claim.criterion)
        if m is None or claim.op != "<=":
            continue
        ids = [i for i in m.group(1, 2, 3) if i]
        for sid in ids:
            criteria = load_scenario(sid).criteria
            assert getattr(criteria, metric[m.group(4)]) == float(m.group(5)), (sid, claim)
            checked += 1
    assert checked >= 20


def _fig5_with(**sections: object) -> dict:
    from seacrane.study.scenarios import scenario_source

    data, _ = scenario_source("fig5")
    data = {**data, "controller": dict(data["controller"])}
    for key, value in sections.items():
        if key in {"lqr", "pd", "zvd"}:
            data["controller"][key] = value
        else:
            data[key] = value
    return data


def test_baseline_tuning_sections_reach_the_controllers() -> None:
    from seacrane.control.dispatch import make_controller
    from seacrane.study.scenarios import parse_scenario

    base = parse_scenario(_fig5_with())
    tuned = parse_scenario(_fig5_with(lqr={"q_sway": 40.0}, pd={"kp": 9.0},
                                      zvd={"kd": 12.0}))  # fmt: skip
    assert tuned.lqr.q_sway == 40.0 and tuned.pd.kp == 9.0 and tuned.zvd.kd == 12.0
    for name in ("lqr", "pd", "zvd", "lqr-3d"):
        a = make_controller(name, base).params
        b = make_controller(name, tuned).params
        assert not np.array_equal(a, b), name  # the tuning changed the controller


@pytest.mark.parametrize("sections, message", [
    ({"lqr": {"q_swy": 1.0}}, "controller.lqr: unknown key 'q_swy' (did you mean 'q_sway'?)"),
    ({"pd": {"kp": -1.0}}, "controller.pd.kp: must be in [1e-09, 1e+06] 1/s^2"),
    ({"zvd": {"shaped_mode": "x"}}, "controller.zvd.shaped_mode: must be one of"),
    ({"lqr": {"r_force": "1e-4"}}, "controller.lqr.r_force: must be a number"),
    ({"actuator": {"trolley_power_max": 0.0}}, "actuator.trolley_power_max: must be in"),
    ({"actuator": {"trolley_sped_max": 1.0}}, "did you mean 'trolley_speed_max'"),
])  # fmt: skip
def test_baseline_and_actuator_sections_refuse_bad_input(sections: dict, message: str) -> None:
    from seacrane.study.scenarios import parse_scenario

    with pytest.raises(SeacraneInputError) as err:
        parse_scenario(_fig5_with(**sections))
    assert message in str(err.value)


def test_actuator_limits_default_to_none() -> None:
    from seacrane.study.scenarios import parse_scenario

    sc = parse_scenario(_fig5_with())
    assert not sc.actuator.any
    sc = parse_scenario(_fig5_with(actuator={"trolley_accel_max": 0.8}))
    assert sc.actuator.any and sc.actuator.trolley_accel_max == 0.8
