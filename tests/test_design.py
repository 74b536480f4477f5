"""Controllers designed for the described crane (control.design), the linearised crane and
closed loops (control.linear), and the warning when given gains do not fit the crane."""

import copy
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from seacrane.cli import main
from seacrane.control import design as d
from seacrane.control.baselines import LqrParameters, PdParameters, ZvdShaperParameters
from seacrane.control.dispatch import CONTROLLERS
from seacrane.control.linear import (
    closed_loop_poles,
    fit_warning,
    fit_warnings,
    linearize,
    linearize_crane,
)
from seacrane.control.planner import ReferenceSettings
from seacrane.control.smc import SlidingModeParameters
from seacrane.control.smc3d import Smc3dParameters
from seacrane.errors import SeacraneInputError
from seacrane.study.scaling import froude_scale
from seacrane.study.scenarios import builtin_data, builtin_ids, load_scenario, parse_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
USER_CRANE = EXAMPLES / "user-crane-barge.toml"
FIXTURES = [EXAMPLES / f"full-scale-{n}.toml" for n in ("20t", "40t", "60t")]
PAPER_GAINS = {"k1": 1.83, "k2": 2.5, "switching_gain": 45.0, "boundary_layer": 0.3,
               "saturation_width": 0.5}


# ---------------------------------------------------------------------------------------
# the lab crane: the design is the paper's gains and the baseline defaults, bit for bit

def test_lab_design_is_the_paper_and_the_defaults():
    lab = d.DesignBasis(d.LAB_CRANE, d.LAB_ROPE)
    assert SlidingModeParameters(**d.design_smc(lab)) == SlidingModeParameters()
    assert Smc3dParameters(**d.design_smc3d(lab, SlidingModeParameters())) == Smc3dParameters()
    assert LqrParameters(**d.design_lqr(lab)) == LqrParameters()
    assert PdParameters(**d.design_pd(lab)) == PdParameters()
    assert ZvdShaperParameters(**d.design_zvd(lab)) == ZvdShaperParameters()
    assert d.design_estimator(lab) == (0.1, 20.0, 10000.0)
    assert d.design_hoist_gain(lab) == 5.0


def _without_gains(data):
    data = copy.deepcopy(data)
    ctl = data.get("controller", {})
    for key in d.SMC_GAIN_KEYS:
        ctl.pop(key, None)
    data.get("estimator", {}).pop("process_noise", None)
    return data


@pytest.mark.parametrize("sid", builtin_ids())
def test_every_builtin_with_its_gains_removed_is_the_same_scenario(sid):
    # the paper's scenarios write the lab gains out; designed (design = "auto", the
    # default) they are the same to the bit, so every golden metric and reproduce claim
    # holds with the auto design. The built-ins whose rope is not the lab's say
    # design = "given" (their numbers were made with the lab gains).
    data = builtin_data(sid)
    if data.get("controller", {}).get("design") == "given":
        assert data["crane"]["rope_length"] != 0.7
        return
    auto, written = parse_scenario(_without_gains(data)), parse_scenario(data)
    for field in ("controller", "lqr", "pd", "zvd", "estimator", "controller_3d", "hoist",
                  "nominal"):
        assert getattr(auto, field) == getattr(written, field), field


# ---------------------------------------------------------------------------------------
# Froude covariance: the design of the scaled crane is the scaled design

LIMITED_LAB = {
    "id": "lab-limited", "duration": 10.0, "target_payload_y": 0.5,
    "crane": {"gantry_mass": 10.0, "rope_length": 0.6},
    "controller_3d": {},
    # limits that bind: 2 m/s^2 of trolley acceleration, 30 N, a slow gantry, 0.3 m/s
    "actuator": {"trolley_accel_max": 2.0, "trolley_speed_max": 0.3,
                 "gantry_accel_max": 1.0},
    "simulation": {"force_limit": 30.0, "integrator_step": 0.005},
}


@pytest.mark.parametrize("lam", [25.0, 0.3])
def test_design_is_froude_covariant(lam):
    sc = parse_scenario(copy.deepcopy(LIMITED_LAB))
    assert sc.controller.switching_gain < 45.0  # the limits bind
    scaled = froude_scale(sc, lam)
    basis = d.DesignBasis.of(scaled)
    designed = {
        "controller": (d.design_smc(basis), scaled.controller),
        "controller_3d": (d.design_smc3d(basis, scaled.controller), scaled.controller_3d),
        "lqr": (d.design_lqr(basis), scaled.lqr),
        "pd": (d.design_pd(basis), scaled.pd),
        "zvd": (d.design_zvd(basis), scaled.zvd),
    }
    for section, (values, params) in designed.items():
        for key, value in values.items():
            got = getattr(params, key)
            if value is None:
                assert got is None, (section, key)
                continue
            np.testing.assert_allclose(np.asarray(value), np.asarray(got), rtol=1e-9,
                                       err_msg=f"{section}.{key}")
    np.testing.assert_allclose(d.design_estimator(basis), scaled.estimator.process_noise,
                               rtol=1e-9)
    # and the controllers built from them: the LQR gain in scaled units
    from seacrane.control.dispatch import make_controller

    k, k_scaled = make_controller("lqr", sc).K, make_controller("lqr", scaled).K
    units = np.array([lam**2, lam**3, lam**2.5, lam**3.5])  # N/m, N/rad, N s/m, N s/rad
    np.testing.assert_allclose(k_scaled, k * units, rtol=1e-6)


# ---------------------------------------------------------------------------------------
# the rule of a partial specification

def test_given_gains_are_kept_and_the_rest_designed():
    data = builtin_data("fig4")
    data["crane"]["rope_length"] = 2.8  # four times the lab rope: ω0 halves
    data["crane"]["crane_height"] = 3.0
    ctl = data["controller"]
    for key in d.SMC_GAIN_KEYS:
        ctl.pop(key, None)
    ctl["switching_gain"] = 20.0
    sc = parse_scenario(data)
    assert sc.controller.switching_gain == 20.0
    assert sc.controller.k1 == pytest.approx(1.83 / 2)
    assert sc.controller.k2 == pytest.approx(2.5 * 2)
    # λ follows the given K: the s-pole K/λ keeps its ratio to ω0
    assert sc.controller.saturation_width == pytest.approx(0.5 * (20 / 45) * 2)
    assert sc.controller.fuzzy_gain_range == pytest.approx((10 * 20 / 45, 40 * 20 / 45))
    assert sc.lqr.q_position == pytest.approx(1.0 / 16)
    ctl["design"] = "given"
    given = parse_scenario(data)
    assert given.controller == dataclasses.replace(SlidingModeParameters(),
                                                   switching_gain=20.0)  # fmt: skip
    assert given.lqr == LqrParameters() and given.pd == PdParameters()


def test_bad_design_value_exits_2_naming_the_field(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('id = "bad"\n[controller]\ndesign = "automatic"\n')
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "controller.design" in err and "'auto'" in err and len(err.splitlines()) == 1
    with pytest.raises(SeacraneInputError, match="controller.design"):
        parse_scenario({"id": "x", "controller": {"design": 1}})


# ---------------------------------------------------------------------------------------
# full scale: the user's crane and three fixtures hold the payload and the sway

def test_fixtures_are_full_scale_with_limits_and_no_controller():
    for path in [USER_CRANE, *FIXTURES]:
        import tomllib

        data = tomllib.loads(path.read_text())
        assert "controller" not in data and "controller_3d" not in data
        sc = load_scenario(path)
        assert sc.crane.payload_mass >= 15000.0 and sc.rope_length >= 15.0
        assert math.isfinite(sc.actuator.trolley_accel_max)
        assert 1.5 <= sc.ship.spectrum.hs <= 2.5
        assert sc.criteria.payload_band == 1.0 and sc.criteria.sway_band == 0.05


@pytest.mark.parametrize("path, controller", [
    (USER_CRANE, None), (USER_CRANE, "lqr"), (USER_CRANE, "pd"), (USER_CRANE, "zvd"),
    *[(p, None) for p in FIXTURES]])  # fmt: skip
def test_full_scale_default_run_holds_the_bands(path, controller):
    # the documented bands (docs/controllers.md): payload <= 1 m, sway <= 0.05 rad after
    # the transfer; five seeds of each are in benchmarks/design_fixtures.py
    from seacrane.control.dispatch import make_controller
    from seacrane.loop.metrics import compute_all
    from seacrane.loop.simulate import simulate

    sc = load_scenario(path)
    run = simulate(sc, None if controller is None else make_controller(controller, sc),
                   engine="compiled")
    m = compute_all(run)
    assert run.ok
    assert m["payload_band_m"] <= 1.0 and m["sway_band_rad"] <= 0.05
    assert m["payload_band_m"] <= 0.5 * 1.0  # with margin: measured 0.02-0.22 m
    # the trolley's acceleration stays near the drive's limit (the plant does not
    # enforce it yet): the 99th percentile of |ÿ| within 1.1 a_max
    t, v = run.time, run.signals["trolley_y_dot"]
    acc = np.abs(np.diff(v) / np.diff(t))
    assert np.percentile(acc, 99) <= 1.1 * sc.actuator.trolley_accel_max
    assert np.max(np.abs(v)) <= sc.actuator.trolley_speed_max


def test_the_lab_gains_do_not_hold_the_user_crane():
    # what the issue reports: the lab controller on the user's crane
    from seacrane.loop.metrics import compute_all
    from seacrane.loop.simulate import simulate

    data = load_scenario(USER_CRANE)
    # on the paper's step reference (a planned move hides part of it: tests/test_planner.py)
    lab = dataclasses.replace(data, controller=SlidingModeParameters(),
                              reference=ReferenceSettings("step"))
    m = compute_all(simulate(lab, engine="compiled"))
    assert m["sway_band_rad"] > 0.05 or m["payload_band_m"] > 1.0


# ---------------------------------------------------------------------------------------
# the warning of gains that do not fit, and check's poles

def _user_crane_with_lab_gains(tmp_path):
    text = USER_CRANE.read_text()
    gains = "\n".join(f"{k} = {v}" for k, v in PAPER_GAINS.items())
    path = tmp_path / "lab-gains.toml"
    path.write_text(text + f"\n[controller]\n{gains}\n")
    return path


def test_lab_gains_on_the_user_crane_warn_in_check(tmp_path, capsys):
    path = _user_crane_with_lab_gains(tmp_path)
    assert main(["check", str(path)]) == 0
    out, err = capsys.readouterr()
    # the gains' warning, then the compensation scaled to the drive (control.motion)
    lines = [ln for ln in err.splitlines() if "compensation of the ship's motion" not in ln]
    assert len(lines) == 1 and lines[0].startswith("seacrane: warning: fsmc: ")
    assert 'design = "auto"' in lines[0] and "seacrane tune" in lines[0]
    assert "closed-loop poles on the nominal crane" in out
    # the designed controller: poles, no warning of its gains
    assert main(["check", str(USER_CRANE)]) == 0
    out, err = capsys.readouterr()
    assert "fsmc:" not in err and "fsmc: closed-loop poles on the nominal crane" in out


def test_warning_in_compare_names_each_controller(tmp_path, capsys):
    path = _user_crane_with_lab_gains(tmp_path)
    text = path.read_text().replace("duration = 120.0", "duration = 2.0").replace(
        "band_start = 60.0", "band_start = 1.0")
    path.write_text(text)
    assert main(["compare", str(path), "--controllers", "fsmc,lqr", "--engine", "compiled",
                 "--out", str(tmp_path / "out")]) == 0
    err = [ln for ln in capsys.readouterr().err.splitlines() if "warning" in ln]
    assert [ln.split(":")[2].strip() for ln in err] == ["fsmc"]  # the LQR is designed
    assert main(["run", str(path), "--engine", "compiled", "--out", str(tmp_path / "out2")]
                ) == 0  # fmt: skip
    err = [ln for ln in capsys.readouterr().err.splitlines() if "warning" in ln]
    assert len(err) == 1 and "fsmc" in err[0]


def test_nominal_far_from_the_plant_warns():
    sc = load_scenario("fig5")
    heavy = dataclasses.replace(sc, crane=dataclasses.replace(sc.crane, payload_mass=3.0))
    text = fit_warning(heavy, "lqr")
    assert text is not None and "payload mass" in text and "factor 2" in text


def test_no_warning_on_the_paper_scenarios():
    for sid in builtin_ids():
        sc = load_scenario(sid)
        assert fit_warnings(sc) == [], sid
        assert fit_warnings(sc, ["fsmc", "smc", "bl-smc", "lqr", "pd", "zvd"]) == [], sid


# ---------------------------------------------------------------------------------------
# linearisation

@pytest.mark.parametrize("rope", [0.5, 0.7, 25.0])
def test_linearised_crane_is_the_textbook_one(rope):
    from seacrane.control.baselines import linearized_crane
    from seacrane.control.measurement import NominalModel

    crane = dataclasses.replace(d.LAB_CRANE, crane_height=max(1.0, rope + 1))
    plant = linearize_crane(crane, rope)
    A, B = linearized_crane(NominalModel(crane, rope))
    np.testing.assert_allclose(plant.A, A, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(plant.B, B, rtol=1e-7, atol=1e-12)
    assert plant.state_names[0].startswith("trolley_y") and plant.input_names == ("force [N]",)
    # free sway ω² = (g/l)(1 + m_p/m_t)
    w2 = 9.81 / rope * (1 + 1.0 / 4.5)
    assert sorted(abs(plant.poles.imag))[-1] == pytest.approx(math.sqrt(w2), rel=1e-7)


def test_gantry_axis_is_the_planar_crane_with_the_gantry_cart():
    sc = load_scenario("harmonic-3d")
    g = linearize(sc, "gantry")
    mg, mt, mp = sc.crane.gantry_mass, sc.crane.trolley_mass, sc.crane.payload_mass
    cart = mg + mt
    # sway −δ of the planar crane with the cart m_g + m_t
    assert g.A[2, 1] == pytest.approx(-mp * 9.81 / cart, rel=1e-7)
    assert g.A[3, 1] == pytest.approx(-(cart + mp) * 9.81 / (cart * sc.rope_length), rel=1e-7)
    assert g.B[2, 0] == pytest.approx(1 / cart, rel=1e-7)


@pytest.mark.parametrize("name", ["smc", "bl-smc", "fsmc"])
@pytest.mark.parametrize("rope", [0.7, 25.0])
def test_sliding_mode_loop_has_the_eq24_polynomial(name, rope):
    # inside the layer, s obeys ṡ = −(κ/λ)s; the other three poles are the surface
    # dynamics p³ + (k2/l + k1)p² + (g/l)p + g·k1/l (eq. 24); κ = K for the SMC and the
    # fuzzy gain at s = ṡ = 0 (12.5 m/s²) for the FSMC
    data = builtin_data("fig5")
    data["crane"].update(rope_length=rope, crane_height=max(1.0, rope + 1))
    sc = parse_scenario(data)
    p = sc.controller
    poles = np.sort_complex(closed_loop_poles(sc, name, discrete=False))
    kappa = 12.5 if name == "fsmc" else p.switching_gain
    k1, k2, g = p.k1, p.k2, 9.81
    expected = np.sort_complex(np.concatenate([
        np.roots([1.0, k2 / rope + k1, g / rope, g * k1 / rope]),
        [-kappa / p.saturation_width]]))  # fmt: skip
    np.testing.assert_allclose(poles, expected, rtol=1e-6, atol=1e-6)


def test_lqr_closed_loop_is_the_designed_one():
    sc = load_scenario("fig4")
    from seacrane.control.dispatch import make_controller

    ctl = make_controller("lqr", sc)
    z = np.sort_complex(np.linalg.eigvals(ctl.closed_loop_matrix()))
    poles = closed_loop_poles(sc, "lqr")
    np.testing.assert_allclose(np.sort_complex(np.exp(poles * 0.01)), z, rtol=1e-6,
                               atol=1e-8)


def test_to_control_is_a_python_control_state_space():
    control = pytest.importorskip("control")
    plant = linearize(load_scenario("fig4"))
    ss = plant.to_control()
    assert isinstance(ss, control.StateSpace)
    np.testing.assert_allclose(np.sort_complex(control.poles(ss)),
                               np.sort_complex(plant.poles), atol=1e-9)
    assert list(ss.state_labels) == ["trolley_y", "sway_theta", "trolley_y_dot",
                                     "sway_theta_dot"]
    # the LQR gain of python-control's lqr on the same plant equals seacrane's CARE design
    from seacrane.control.baselines import LqrDesign, lqr_gain

    q = LqrParameters(design=LqrDesign.CONTINUOUS)
    K, _, _ = control.lqr(ss, *q.weights)
    np.testing.assert_allclose(np.ravel(K), lqr_gain(q, load_scenario("fig4").nominal, 0.01),
                               rtol=1e-6)


def test_linearize_is_reachable_from_the_control_package():
    import seacrane.control

    assert seacrane.control.linearize is linearize
    with pytest.raises(SeacraneInputError, match="axis"):
        linearize(load_scenario("fig4"), "hoist")
    assert set(CONTROLLERS) >= {"fsmc", "lqr", "pd", "zvd", "fsmc-3d", "lqr-3d"}


def _pole_table() -> str:
    from seacrane.control.linear import format_poles

    rows = ["| crane | controller | continuous (rad/s) | sampled at T_s (rad/s) |",
            "|---|---|---|---|"]
    for label, sid in (("lab (fig4)", "fig4"), ("user crane, auto", str(USER_CRANE))):
        sc = load_scenario(sid)
        for n in ("fsmc", "smc", "lqr", "pd", "zvd"):
            rows.append(f"| {label} | {n} | "
                        f"{format_poles(closed_loop_poles(sc, n, discrete=False))} | "
                        f"{format_poles(closed_loop_poles(sc, n))} |")
    return "\n".join(rows)


def test_docs_pole_table_is_generated():
    # the eq. (24) pole table of docs/controllers.md is what closed_loop_poles gives
    doc = (Path(__file__).resolve().parents[1] / "docs" / "controllers.md").read_text()
    assert _pole_table() in doc
