"""The elastic wire (``[rope]``): derivation, energy, the rigid limit, slack and snap loads.

Plant-level cases integrate the RK4 source of the loop (`seacrane.plant.dynamics`,
interpreted) with held inputs; run-level cases go through `simulate`. Measured numbers are
in docs/model.md ("The elastic wire").
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from seacrane.cli import main
from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import prepare, simulate
from seacrane.plant import _model_generated as gen
from seacrane.plant import derivation
from seacrane.plant.derivation import canonical_trig
from seacrane.plant.dynamics import (
    GRID_ROWS,
    PLANT_SIZE,
    PLANT_STATE_SIZE,
    SHIP_SOURCE_SIZE,
    Mode,
    PlantParam,
    PlantState,
    ShipRow,
    elastic_sample,
    full_sample,
    rk4_elastic_steps,
    rk4_full_steps,
)
from seacrane.plant.model import ElasticRope, rope_elastic_energy
from seacrane.study.scenarios import BOUNDS, builtin_data, load_scenario, parse_scenario

S = derivation.SYMBOLS
ROOT = Path(__file__).resolve().parents[1]
G = 9.81

# a full-scale crane: 30 t trolley, a 30.48 t container on 20 m of rope, h = 30 m
FULL = {"m_t": 30000.0, "m_p": 30480.0, "l": 20.0, "h": 30.0}

_steps = interpreted(rk4_elastic_steps)
_rigid_steps = interpreted(rk4_full_steps)
_elastic_sample = interpreted(elastic_sample)
_full_sample = interpreted(full_sample)


def _same(a: sp.Expr, b: sp.Expr) -> bool:
    return canonical_trig(sp.expand(a - b)) == 0


def _numerically_same(a: sp.Expr, b: sp.Expr, points: int = 4) -> bool:
    """a = b at random points (angles, rates and lengths in [-1, 1] or (0.5, 2)), to 1e-10 of
    the size of their terms: a strong check of an identity, far faster than a symbolic one."""
    names = sorted({s.name for s in (a - b).free_symbols})
    syms = [S[n] for n in names]
    fa, fb = sp.lambdify(syms, a, "math"), sp.lambdify(syms, b, "math")
    rng = np.random.default_rng(7)
    positive = {"m_g", "m_t", "m_p", "g", "h", "r", "l"}
    for _ in range(points):
        v = [rng.uniform(0.5, 2.0) if n in positive else rng.uniform(-1.0, 1.0) for n in names]
        va, vb = fa(*v), fb(*v)
        if abs(va - vb) > 1e-10 * (1.0 + abs(va) + abs(vb)):
            return False
    return True


# ---------------------------------------------------------------------------------------
# derivation
# ---------------------------------------------------------------------------------------
def test_elastic_euler_lagrange_equals_newton_with_the_tension_on_r() -> None:
    """d/dt ∂L/∂q̇ − ∂L/∂q = Σ m a·∂p/∂q + ∂V/∂q for q = (x, y, θ, δ, r), independently, and
    the generated code is the derivation's M, F and T + V."""
    d = derivation.derive_elastic()
    ddt = lambda e: derivation._ddt(e, derivation._ELASTIC_CHAIN)  # noqa: E731
    parts = ((S["m_g"], derivation.gantry_position_expr()),
             (S["m_t"], derivation.trolley_position_expr()),
             (S["m_p"], derivation.elastic_payload_position_expr()))  # fmt: skip
    for j, q in enumerate(derivation.ELASTIC_Q):
        newton = sum(m * p.applyfunc(lambda e: ddt(ddt(e))).dot(p.diff(q)) for m, p in parts)
        assert _numerically_same(newton + sp.diff(d.potential, q), d.euler_lagrange[j]), j
    # the generated code (`gen.elastic_mass_matrix_and_forcing`, `gen.elastic_energy`)
    # equals the derivation's M, F = Q − (the rest), Q = (f_x, f_y, 0, 0, −T), and T + V
    # at random states
    forcing = list(d.forcing)
    assert all(f.coeff(S["tension"]) == (-1 if j == 4 else 0) for j, f in enumerate(forcing))
    names = [(int(n[1]) - 1, int(n[2]) - 1) for n in derivation.ELASTIC_MASS_NAMES]
    exprs = [d.mass_matrix[i, j] for i, j in names] + forcing
    syms = [S[a] for a in derivation.ELASTIC_ARGS]
    f_sym = sp.lambdify(syms, exprs, "math")
    e_sym = sp.lambdify([S[a] for a in derivation.ELASTIC_ENERGY_ARGS],
                        d.kinetic + d.potential, "math")  # fmt: skip
    rng = np.random.default_rng(3)
    positive = {"r", "m_g", "m_t", "m_p", "g", "h"}
    for _ in range(5):
        v = {a: rng.uniform(0.5, 2.0) if a in positive else rng.uniform(-1.0, 1.0)
             for a in {*derivation.ELASTIC_ARGS, *derivation.ELASTIC_ENERGY_ARGS}}  # fmt: skip
        np.testing.assert_allclose(
            gen.elastic_mass_matrix_and_forcing(*(v[a] for a in derivation.ELASTIC_ARGS)),
            f_sym(*(v[a] for a in derivation.ELASTIC_ARGS)), rtol=1e-11, atol=1e-11)
        args = [v[a] for a in derivation.ELASTIC_ENERGY_ARGS]
        assert gen.elastic_energy(*args) == pytest.approx(e_sym(*args), rel=1e-12, abs=1e-12)


def test_elastic_mass_matrix_structure_and_the_rigid_rows() -> None:
    """E12 = 0, the (θ, δ, r) block is diag(m_p r², m_p r² cos²θ, m_p); at r = l, ṙ = l̇ the
    (x, y, θ, δ) rows are the gantry model's with l̈ = 0 (generated code, random states)."""
    m_el = derivation.derive_elastic().mass_matrix
    r, m_p, theta = S["r"], S["m_p"], S["theta"]
    assert m_el[0, 1] == 0 and m_el[2, 3] == m_el[2, 4] == m_el[3, 4] == 0
    assert _same(m_el[2, 2], m_p * r**2)
    assert _same(m_el[3, 3], m_p * r**2 * sp.cos(theta) ** 2)
    assert m_el[4, 4] == m_p
    rng = np.random.default_rng(11)
    for _ in range(5):
        v = {a: rng.uniform(-1.0, 1.0) for a in derivation.ELASTIC_ARGS}
        v.update({a: rng.uniform(0.5, 2.0) for a in ("r", "m_g", "m_t", "m_p", "g", "h")})
        v.update(l=v["r"], l_dot=v["r_dot"], l_ddot=0.0)
        el = dict(zip((*derivation.ELASTIC_MASS_NAMES, "F1", "F2", "F3", "F4", "F5"),
                      gen.elastic_mass_matrix_and_forcing(
                          *(v[a] for a in derivation.ELASTIC_ARGS)), strict=True))
        ga = dict(zip((*derivation.GANTRY_MASS_NAMES, "F1", "F2", "F3", "F4"),
                      gen.gantry_mass_matrix_and_forcing(
                          *(v[a] for a in derivation.GANTRY_ARGS)), strict=True))
        assert ga["G12"] == 0.0 and ga["G34"] == 0.0
        for a, b in (("E11", "G11"), ("E13", "G13"), ("E14", "G14"), ("E22", "G22"),
                     ("E23", "G23"), ("E24", "G24"), ("E33", "G33"), ("E44", "G44"),
                     ("F1", "F1"), ("F2", "F2"), ("F3", "F3"), ("F4", "F4")):
            assert el[a] == pytest.approx(ga[b], rel=1e-12, abs=1e-12), a


# ---------------------------------------------------------------------------------------
# plant level: the loop's RK4 source with held inputs, a still ship
# ---------------------------------------------------------------------------------------
def _plant(m_t: float, m_p: float, l: float, h: float, ea: float, zeta: float = 0.0  # noqa: E741
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    pp = np.zeros(PLANT_SIZE)
    pp[PlantParam.TROLLEY_MASS], pp[PlantParam.PAYLOAD_MASS] = m_t, m_p
    pp[PlantParam.GRAVITY], pp[PlantParam.CRANE_HEIGHT] = G, h
    pp[PlantParam.ROPE_LENGTH] = l
    pp[PlantParam.ROPE_STIFFNESS], pp[PlantParam.ROPE_DAMPING] = ea, zeta
    sp_ = np.zeros(SHIP_SOURCE_SIZE)  # ShipKind.STILL
    grid = np.zeros((GRID_ROWS, 1))
    grid[ShipRow.COS_ROLL] = 1.0
    x = np.zeros(PLANT_STATE_SIZE)
    x[PlantState.ROPE_LENGTH] = l
    return pp, sp_, grid, x


def _energy(x: np.ndarray, pp: np.ndarray) -> float:
    """T + V of trolley and payload + the wire's elastic energy [J] (gantry held)."""
    l, e = x[PlantState.ROPE_LENGTH], x[PlantState.ROPE_STRETCH]  # noqa: E741
    mech = gen.elastic_energy(0.0, x[0], x[1], x[2], l + e, 0.0, x[3], x[4], x[5],
                              x[PlantState.ROPE_LENGTH_DOT] + x[PlantState.ROPE_STRETCH_DOT],
                              0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, pp[PlantParam.TROLLEY_MASS],
                              pp[PlantParam.PAYLOAD_MASS], G, pp[PlantParam.CRANE_HEIGHT])
    return float(mech + rope_elastic_energy(e, l, pp[PlantParam.ROPE_STIFFNESS]))


def _integrate(x: np.ndarray, pp: np.ndarray, sp_: np.ndarray, grid: np.ndarray, dt: float,
               steps: int, u: float = 0.0, rigid: bool = False) -> None:  # fmt: skip
    (_rigid_steps if rigid else _steps)(x, sp_, grid, 0, steps, dt, u, 0.0, 0.0, pp, pp, 0,
                                        False)  # fmt: skip


def test_energy_is_conserved_with_the_elastic_dof_through_slack_and_snap() -> None:
    """Damping 0, a still ship, no force: a 3-D swing started 5 cm above the unstretched
    point (slack), so the payload falls, is caught and goes slack again. T + V + ½k e₊² is
    conserved to the integrator's accuracy (it is C¹ across the slack transition), and the
    drift falls when the step is halved."""
    drifts = []
    for dt in (2e-3, 1e-3):
        pp, sp_, grid, x = _plant(4.5, 1.0, 0.7, 1.0, 2e3)  # ω = √(EA/(l m_p)) = 53 rad/s
        x[1], x[2], x[3], x[4] = 0.2, 0.1, 0.1, 0.3
        x[PlantState.ROPE_STRETCH] = -0.05
        e0 = _energy(x, pp)
        slack = 0
        tension = []
        for _ in range(round(1.5 / 0.01)):
            _integrate(x, pp, sp_, grid, dt, round(0.01 / dt))
            tension.append(_elastic_sample(x, grid[:, 0], 0.0, 0.0, pp)[3])
        t = np.array(tension)
        slack = int(np.sum((t[:-1] > 0) & (t[1:] <= 0)))
        drifts.append(abs(_energy(x, pp) - e0) / (pp[PlantParam.PAYLOAD_MASS] * G * 0.7))
    assert slack >= 1 and t.max() > 2.0 * G  # it went slack and snapped
    assert drifts[1] < 2e-5, drifts
    assert drifts[0] / drifts[1] > 4.0, drifts


def _rigid_limit_difference(ea: float, dt: float = 2e-3, t_end: float = 2.0
                            ) -> tuple[float, float]:  # fmt: skip
    """max |θ_elastic − θ_rigid| [rad] and max |T_elastic − T_rigid| / (m_p g) over
    ``t_end`` of a full-scale swing under a constant trolley force, the wire starting in
    the rigid rope's quasi-static tension (as `prepare` does)."""
    u = 5e4
    pp, sp_, grid, x = _plant(**FULL, ea=ea)
    x[1] = 0.05
    rigid = x.copy()
    k = ea / FULL["l"]
    x[PlantState.ROPE_STRETCH] = _full_sample(rigid, grid[:, 0], u, pp, 0.0)[3] / k
    d_theta = d_tension = 0.0
    for _ in range(round(t_end / 0.01)):
        _integrate(x, pp, sp_, grid, dt, round(0.01 / dt), u)
        _integrate(rigid, pp, sp_, grid, dt, round(0.01 / dt), u, rigid=True)
        d_theta = max(d_theta, abs(x[1] - rigid[1]))
        t_el = _elastic_sample(x, grid[:, 0], u, 0.0, pp)[3]
        d_tension = max(d_tension, abs(t_el - _full_sample(rigid, grid[:, 0], u, pp, 0.0)[3]))
    return d_theta, d_tension / (FULL["m_p"] * G)


def test_converges_to_the_rigid_model_as_ea_grows() -> None:
    """The sway and the tension of the elastic model approach the rigid model's ∝ 1/EA
    (×10 in EA: the differences fall by 6–14)."""
    diffs = [_rigid_limit_difference(ea) for ea in (1e8, 1e9, 1e10)]
    for (th_a, t_a), (th_b, t_b) in zip(diffs, diffs[1:], strict=False):
        assert 6.0 < th_a / th_b < 14.0, diffs
        assert 6.0 < t_a / t_b < 14.0, diffs
    assert diffs[-1][0] < 1e-5 and diffs[-1][1] < 2e-5, diffs  # EA = 1e10 N


@pytest.mark.parametrize("h_fall", [0.05, 0.3])
def test_free_fall_and_catch_peak_tension_is_the_closed_form(h_fall: float) -> None:
    """A container released at rest with the wire slack by h_f falls h_f, and the wire
    catches it: undamped, T_peak = m g (1 + √(1 + 2 k h_f / (m g))), k = EA/l. The RK4
    peak (every step, ω·dt ≈ 0.013) matches it to 1e-5."""
    ea, dt = 1e8, 1e-3
    pp, sp_, grid, x = _plant(**FULL, ea=ea)
    x[PlantState.ROPE_STRETCH] = -h_fall
    peak = 0.0
    for _ in range(round(1.2 / dt)):
        _integrate(x, pp, sp_, grid, dt, 1)
        peak = max(peak, _elastic_sample(x, grid[:, 0], 0.0, 0.0, pp)[3])
    mg, k = FULL["m_p"] * G, ea / FULL["l"]
    closed = mg * (1.0 + math.sqrt(1.0 + 2.0 * k * h_fall / mg))
    assert peak == pytest.approx(closed, rel=1e-5)  # measured: 3e-7 (0.05 m), 2.3e-6 (0.3 m)
    assert x[0] == 0.0 and x[1] == 0.0  # the trolley and the sway stay put (vertical rope)


# ---------------------------------------------------------------------------------------
# runs
# ---------------------------------------------------------------------------------------
def _lab(**rope: float) -> dict:
    d = builtin_data("fig5")
    d["rope"] = {"stiffness": 2e4, "damping": 0.02, **rope}
    d["duration"] = 3.0
    d["band_start"] = 1.0
    d["simulation"] = {**d.get("simulation", {}), "integrator_step": 0.001}
    return d


def test_no_rope_section_is_the_rigid_rope_and_a_rope_section_the_elastic_mode() -> None:
    rigid = prepare(load_scenario("fig5"))
    assert int(rigid.rp[4]) == Mode.PLANAR and rigid.x[PlantState.ROPE_STRETCH] == 0.0
    still = _lab()
    still["ship"] = {"kind": "still"}
    elastic = prepare(parse_scenario(still))
    assert int(elastic.rp[4]) == Mode.ELASTIC
    # the wire starts in the quasi-static tension: m_p g l / EA hanging at rest
    assert elastic.x[PlantState.ROPE_STRETCH] == pytest.approx(1.0 * G * 0.7 / 2e4, rel=1e-12)
    landing = builtin_data("landing")
    landing["rope"] = {"stiffness": 2e4}
    landing["simulation"] = {**landing.get("simulation", {}), "integrator_step": 0.0005}
    assert int(prepare(parse_scenario(landing)).rp[4]) == Mode.ELASTIC_GANTRY


def test_driven_energy_balance_through_the_loop() -> None:
    """A whole run (still ship, the FSMC moving the trolley, damping 0): the energy changes
    by the work of the held trolley force, E_k − E_0 = Σ f_j (y_{j+1} − y_j), to the
    integrator's accuracy."""
    d = _lab(damping=0.0)
    d["ship"] = {"kind": "still"}
    r = simulate(parse_scenario(d), engine="interpreted")
    assert r.status == "ok"
    crane = load_scenario("fig5").crane
    l = r["rope_length"]  # noqa: E741
    e, ed = r["rope_stretch"], r["rope_stretch_dot"]
    energy = np.array([gen.elastic_energy(0.0, y, th, de, ll + ee, 0.0, yd, thd, ded, eed,
                                          0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                                          crane.trolley_mass, crane.payload_mass, G,
                                          crane.crane_height)
                       for y, th, de, yd, thd, ded, ll, ee, eed in zip(
                           r["trolley_y"], r["sway_theta"], r["sway_delta"],
                           r["trolley_y_dot"], r["sway_theta_dot"], r["sway_delta_dot"], l,
                           e, ed, strict=True)])  # fmt: skip
    energy = energy + rope_elastic_energy(e, l, 2e4)
    work = np.concatenate([[0.0], np.cumsum(r["force"][:-1] * np.diff(r["trolley_y"]))])
    assert np.max(np.abs(work)) > 0.05  # the force did work
    assert np.max(np.abs(energy - energy[0] - work)) < 1e-4 * np.max(np.abs(work))


def test_heave_beyond_g_slackens_the_wire_and_the_snap_is_reported() -> None:
    """Heave z = −A cos ωt with A ω² = 11 m/s² > g: the wire first goes slack when the
    suspension point accelerates downward faster than g (z̈ < −g, near the first crest),
    the catch snaps it (and the rebound may slacken it again); the metrics count what the
    series shows."""
    amplitude, omega = 2.5, 2.1
    d = {"id": "heave-slack", "duration": 10.0, "target_payload_y": 0.0, "band_start": 0.0,
         "crane": {"trolley_mass": FULL["m_t"], "payload_mass": FULL["m_p"],
                   "crane_height": FULL["h"], "rope_length": FULL["l"]},
         "ship": {"kind": "harmonic", "heave_amplitude": amplitude,
                  "heave_frequency": omega, "heave_phase": -math.pi / 2},
         "rope": {"stiffness": 1e8, "damping": 0.02},
         "simulation": {"integrator_step": 0.005}}  # fmt: skip
    r = simulate(parse_scenario(d), engine="interpreted")
    assert r.status == "ok"
    m = compute_all(r)
    t, time = r["rope_tension"], r.time
    assert t.min() == 0.0 == m["tension_min_N"]
    starts = np.flatnonzero((t[:-1] > 0) & (t[1:] <= 0)) + 1
    assert m["slack_events"] == len(starts) >= 3  # the three crests of the run, at least
    z_ddot = amplitude * omega**2 * np.cos(omega * time)
    first = starts[0]
    assert z_ddot[first] < -G + 0.2 and np.all(z_ddot[:first - 1] > -G)
    assert m["slack_time_s"] == pytest.approx(0.01 * np.sum(t <= 0), rel=1e-12)
    assert m["snap_load_peak_N"] == pytest.approx(t[first:].max(), rel=1e-12)
    assert m["tension_daf"] == pytest.approx(t.max() / (FULL["m_p"] * G), rel=1e-12)
    assert m["tension_daf"] > 3.0 and m["peak_tension_N"] == t.max()


def test_rigid_run_reports_no_slack() -> None:
    m = compute_all(simulate(load_scenario("fig5").with_simulation(duration=3.0),
                             engine="interpreted"))  # fmt: skip
    assert m["slack_events"] == 0 and m["slack_time_s"] == 0.0
    assert math.isnan(m["snap_load_peak_N"]) and m["tension_min_N"] > 0


def test_compiled_equals_interpreted_and_every_metric_is_converged_in_the_step() -> None:
    """One compiled kernel (the FSMC with the elastic rope), two checks: compiled =
    interpreted bit for bit on a lab run; and on examples/full-scale-elastic.toml, shortened
    to 60 s, halving the integrator step changes every metric by < 0.5 %."""
    sc = parse_scenario(_lab())
    a, b = simulate(sc, engine="compiled"), simulate(sc, engine="interpreted")
    assert a.status == b.status == "ok"
    assert np.max(np.abs(a["rope_stretch"])) > 0
    for name, values in a.signals.items():
        assert np.array_equal(values, b.signals[name], equal_nan=True), name
    sc = load_scenario(ROOT / "examples" / "full-scale-elastic.toml")
    sc = sc.with_simulation(duration=60.0)
    coarse = compute_all(simulate(sc, engine="compiled"))
    fine = compute_all(simulate(sc.with_simulation(
        integrator_step=sc.simulation.integrator_step / 2), engine="compiled"))
    for name, v in coarse.items():
        if math.isnan(v) and math.isnan(fine[name]):
            continue
        assert abs(v - fine[name]) <= 5e-3 * max(abs(fine[name]), 1e-9), (name, v, fine[name])


def test_a_slack_rope_that_lets_the_payload_reach_the_trolley_stops_the_run() -> None:
    """Heave of 0.4 m at 12 rad/s (58 m/s² ≫ g) throws the payload up to the trolley: the
    run stops there (polar coordinates are singular at r = 0), diverged, with the reason."""
    d = {"id": "collapse", "duration": 3.0, "target_payload_y": 0.0, "band_start": 0.0,
         "ship": {"kind": "harmonic", "heave_amplitude": 0.4, "heave_frequency": 12.0},
         "rope": {"stiffness": 2e3}, "simulation": {"integrator_step": 0.001}}  # fmt: skip
    r = simulate(parse_scenario(d), engine="interpreted")
    assert r.status == "diverged" and "rise to the trolley" in r.message, r.message
    assert r.time[-1] < 1.0 and np.all(np.isfinite(r["rope_stretch"]))


# ---------------------------------------------------------------------------------------
# inputs
# ---------------------------------------------------------------------------------------
def test_bounds_cover_the_rope() -> None:
    assert BOUNDS["rope.stiffness"] == (1.0, 1e11, "N")
    assert BOUNDS["rope.damping"] == (0.0, 1.0, "1")
    with pytest.raises(SeacraneInputError, match=r"^rope\.damping: must be in \[0, 1\]"):
        ElasticRope(1e5, 1.5)


_BAD = [
    ("stiffness = -1.0", "rope.stiffness: must be in [1, 1e+11] N"),
    ("stiffness = nan", "rope.stiffness: must be a finite number"),
    ("stiffness = 'stiff'", "rope.stiffness: must be a number"),
    ("damping = 0.1", "rope.stiffness: required"),
    ("stiffness = 1e3\ndamping = -0.1", "rope.damping: must be in [0, 1]"),
    ("stiffness = 1e3\nstretch = 1", "rope: unknown key 'stretch'"),
    ("stiffness = 1e5", "simulation.integrator_step: must be <= 0.000831 s with "
                        "rope.stiffness 100000 N"),
]


@pytest.mark.parametrize(("rope", "message"), _BAD)
def test_bad_rope_inputs_exit_2_with_one_line_naming_the_field(tmp_path, capsys, rope,
                                                               message) -> None:  # fmt: skip
    path = tmp_path / "bad.toml"
    path.write_text(f'id = "bad"\nduration = 6.0\n[rope]\n{rope}\n', encoding="utf-8")
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
