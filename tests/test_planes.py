"""Both sway planes by default (issue 28, part 4): the scenario's own controller is the 3-D
FSMC where the run leaves the crane's plane and a gantry is declared; ``[controller] kind =
"planar"`` keeps it planar; the runs say when the out-of-plane sway is left alone or a 3-D
controller drives a massless gantry; named controllers are as before."""

from __future__ import annotations

import copy
import warnings
from pathlib import Path

import numpy as np
import pytest

from seacrane.cli import SUMMARY_LEAD, main
from seacrane.control.dispatch import make_controller
from seacrane.control.linear import own_controller_name
from seacrane.errors import SeacraneInputError, SeacraneWarning
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import leaves_plane, simulate
from seacrane.study.scaling import froude_scale
from seacrane.study.scenarios import builtin_data, load_scenario, parse_scenario

ROOT = Path(__file__).resolve().parents[1]


def _pitching(**changes: dict) -> dict:
    """harmonic-3d (roll, pitch 0.015 rad, heave; gantry 10 kg) without its [controller_3d],
    10 s; ``changes`` update its tables."""
    data = copy.deepcopy(builtin_data("harmonic-3d"))
    data.pop("controller_3d")
    data["id"], data["duration"] = "pitching", 10.0
    for table, values in changes.items():
        data.setdefault(table, {}).update(values)
    return data


def _no_gantry(**changes: dict) -> dict:
    data = _pitching(**changes)
    data["crane"].pop("gantry_mass")
    data["id"] = "pitching-no-gantry"
    return data


def _e(value: float) -> str:
    """``8.2e-5`` (two digits, the exponent without its leading zero)."""
    return f"{value:.1e}".replace("e-0", "e-")


def _run(scenario, controller=None):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = simulate(scenario, controller)
    return result, [str(w.message) for w in caught if issubclass(w.category, SeacraneWarning)]


def test_pitching_sea_with_a_gantry_holds_delta_by_default_planar_kind_does_not():
    auto = parse_scenario(_pitching())
    planar = parse_scenario(_pitching(controller={"kind": "planar"}))
    assert leaves_plane(auto.ship, auto.simulation)
    assert auto.controller_3d is None and auto.default_3d is not None
    assert own_controller_name(auto) == "fsmc-3d" and own_controller_name(planar) == "fsmc"
    assert planar.default_3d is None and planar.controller_kind == "planar"
    r3, w3 = _run(auto)
    r2, w2 = _run(planar)
    assert r3.meta["controller"] == "fsmc-3d" and r2.meta["controller"] == "fsmc"
    assert w3 == [] and w2 == []  # a gantry is declared: nothing to tell
    m3, m2 = compute_all(r3), compute_all(r2)
    # measured: delta band 8.1e-5 rad (3-D FSMC) vs 1.9e-3 rad (planar), radius 0.5 vs 15.7 mm
    assert m3["delta_band_rad"] < 0.1 * m2["delta_band_rad"]
    assert m3["payload_band_radius_m"] < 0.5 * m2["payload_band_radius_m"]
    doc = " ".join((ROOT / "docs" / "controllers.md").read_text(encoding="utf-8").split())
    assert (f"δ band {_e(m3['delta_band_rad'])} rad and horizontal radius "
            f"{m3['payload_band_radius_m'] * 1e3:.1f} mm by default against "
            f"{_e(m2['delta_band_rad'])} rad and {m2['payload_band_radius_m'] * 1e3:.1f} mm "
            f'with `kind = "planar"`') in doc
    # the default 3-D FSMC is the one an empty [controller_3d] table gives (same bits)
    declared = parse_scenario({**_pitching(), "controller_3d": {}})
    rd = simulate(declared)
    for name in ("payload_y", "sway_delta", "gantry_x"):
        np.testing.assert_array_equal(rd.signals[name], r3.signals[name])


def test_in_plane_run_or_no_gantry_keeps_the_planar_controller():
    still = parse_scenario(_pitching(ship={"pitch_amplitude": 0.0}))
    assert not leaves_plane(still.ship, still.simulation)
    assert still.default_3d is None and own_controller_name(still) == "fsmc"
    # δ(0) ≠ 0 leaves the plane too (the loop's own test picks the 3-D plant for it)
    swinging = parse_scenario(_pitching(ship={"pitch_amplitude": 0.0},
                                        simulation={"initial_sway_delta": 0.05}))
    assert swinging.default_3d is not None
    assert parse_scenario(_no_gantry()).default_3d is None
    # a user controller or a given [controller_3d] is not touched
    assert load_scenario("sea-oblique").default_3d is None
    assert load_scenario("sea-oblique").controller_3d is not None


def test_out_of_plane_without_gantry_warns_once_with_the_measured_sway():
    sc = parse_scenario(_no_gantry())
    result, texts = _run(sc)
    assert result.meta["controller"] == "fsmc"
    assert len(texts) == 1, texts
    m = compute_all(result)
    text = texts[0]
    assert f"delta_band_rad {m['delta_band_rad']:.3g} rad" in text
    assert f"payload_band_radius_m {m['payload_band_radius_m']:.3g} m" in text
    assert "[crane] gantry_mass" in text and 'kind = "planar"' in text
    # told to keep it planar: no warning; a named controller: no warning either
    assert _run(parse_scenario(_no_gantry(controller={"kind": "planar"})))[1] == []
    assert _run(sc, "fsmc")[1] == []
    # in the plane: nothing to tell
    assert _run(parse_scenario(_no_gantry(ship={"pitch_amplitude": 0.0})))[1] == []


def test_a_3d_controller_on_a_massless_gantry_warns_once_naming_the_assumption():
    sc = parse_scenario(_no_gantry())
    result, texts = _run(sc, "fsmc-3d")
    assert result.meta["controller"] == "fsmc-3d"
    assert len(texts) == 1, texts
    assert "crane.gantry_mass = 0" in texts[0] and "massless" in texts[0]
    assert _run(parse_scenario(_pitching()), "fsmc-3d")[1] == []  # a gantry declared
    # the API's warnings: one per run, and Python's default filter shows a repeated one
    # (the same text from the same line) once
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        for _ in range(2):
            simulate(sc, "fsmc-3d")
    assert len([w for w in caught if issubclass(w.category, SeacraneWarning)]) == 1


def test_named_controllers_are_unchanged_by_the_default_rule():
    """fsmc, fsmc-3d, lqr-3d named (run --controller, compare, campaigns, tune all build
    them with make_controller) are the same controllers whether the rule applies or not."""
    auto = parse_scenario(_pitching())
    planar = parse_scenario(_pitching(controller={"kind": "planar"}))
    assert auto.default_3d is not None
    for name in ("fsmc", "smc", "fsmc-3d", "lqr-3d", "lqr"):
        a, b = make_controller(name, auto), make_controller(name, planar)
        np.testing.assert_array_equal(a.parameter_vector, b.parameter_vector, err_msg=name)
    ra, rb = simulate(auto, "fsmc"), simulate(planar)  # named fsmc = the planar own one
    for name in ("payload_y", "sway_theta", "sway_delta", "force"):
        np.testing.assert_array_equal(ra.signals[name], rb.signals[name])


def test_sea_oblique_planar_keeps_the_planar_fsmc_and_the_scale_keeps_the_rule():
    """sea-oblique-planar is the planar FSMC by kind = "planar" (claim 3-D (a)); without
    the key the rule makes it the 3-D FSMC (docs/controllers.md's numbers)."""
    sc = load_scenario("sea-oblique-planar")
    assert sc.controller_kind == "planar" and sc.own_3d is None
    assert own_controller_name(sc) == "fsmc"
    data = copy.deepcopy(builtin_data("sea-oblique-planar"))
    del data["controller"]["kind"]
    auto = parse_scenario(data)
    assert own_controller_name(auto) == "fsmc-3d"
    m3, m2 = compute_all(simulate(auto)), compute_all(simulate(sc))
    doc = " ".join((ROOT / "docs" / "controllers.md").read_text(encoding="utf-8").split())
    assert (f"with `kind` removed: {m3['delta_band_rad']:.3f} rad and "
            f"{m3['payload_band_radius_m'] * 1e3:.1f} mm against {m2['delta_band_rad']:.3f} "
            f"rad and {m2['payload_band_radius_m']:.2f} m") in doc
    big = froude_scale(parse_scenario(_pitching()), 25.0)
    assert big.default_3d is not None and own_controller_name(big) == "fsmc-3d"


@pytest.mark.parametrize("value", ['"3d"', "3", '"Planar"'])
def test_bad_controller_kind_is_exit_2_naming_the_field(tmp_path, capsys, value):
    p = tmp_path / "bad.toml"
    p.write_text(f'id = "bad"\n[controller]\nkind = {value}\n')
    assert main(["run", str(p), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("seacrane: error: bad.toml: controller.kind: "
                                               "must be one of 'auto', 'planar'"), err


def test_scenario_api_checks_the_kind():
    sc = load_scenario("fig4")
    from dataclasses import replace

    with pytest.raises(SeacraneInputError, match="controller.kind"):
        replace(sc, controller_kind="3d")
    with pytest.raises(SeacraneInputError, match="default_3d"):
        replace(load_scenario("sea-oblique"), default_3d=parse_scenario(_pitching()).default_3d)


def test_run_summary_leads_with_the_radius_and_both_sway_bands_and_warns_on_stderr(
        tmp_path, capsys):  # fmt: skip
    from importlib import resources

    text = (resources.files("seacrane.builtin_scenarios") / "harmonic-3d.toml").read_text()
    text = text.split("[controller_3d]")[0] + "[simulation]\nintegrator_step = 0.005\n"
    text = text.replace("gantry_mass = 10.0", "").replace("duration = 20.0", "duration = 10.0")
    p = tmp_path / "pitching.toml"
    p.write_text(text)
    assert parse_scenario(_no_gantry()).ship == load_scenario(p).ship
    assert main(["run", str(p), "--out", str(tmp_path / "out"), "--format", "csv"]) == 0
    out, err = capsys.readouterr()
    metric_lines = [line.split()[0] for line in out.splitlines() if line.startswith("  ")
                    and not line.startswith("  controller:")]  # fmt: skip
    assert tuple(metric_lines[:3]) == SUMMARY_LEAD
    assert sorted(metric_lines) == sorted(set(metric_lines))  # each metric once
    warned = [line for line in err.splitlines() if line.startswith("seacrane: warning:")]
    assert len(warned) == 1 and "delta_band_rad" in warned[0], err
