"""The rope tension a run logs while the hoist accelerates the rope (docs/model.md, "Rope
tension": T = m_p [l(θ̇² + cos²θ δ̇²) − l̈ − u·(p̈_t + g e_z)], l̇ > 0 pays out).

A still ship, the payload hanging still under a trolley held at rest (a Python controller
of zero force), a full-scale crane (30 t trolley, a 30.48 t container) whose hoist lowers
the rope 10 → 20 m at its acceleration limit: l̈ = +0.5 m/s² while it speeds up, then
−0.5 m/s² while it brakes, each held over its control periods. With the rope vertical
T = m_p (g − l̈) exactly: 283.8 kN speeding up, 314.2 kN braking, where a tension that
ignores l̈ logs m_p g = 299.0 kN throughout.
"""

from __future__ import annotations

import numpy as np
import pytest

from seacrane.control.protocol import ControlOutput
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import prepare, simulate
from seacrane.plant.actuator import Limit
from seacrane.plant.dynamics import Mode
from seacrane.study.scenarios import parse_scenario

M_P = 30480.0  # [kg] the ISO 668 maximum gross mass of a 40 ft container
G = 9.81
A_MAX = 0.5  # [m/s²] the hoist's acceleration limit, the l̈ of the constant phases


class _Still:
    """Zero trolley force (and, with ``drives_gantry``, zero gantry force)."""

    def __init__(self, gantry: bool = False) -> None:
        self.drives_gantry = gantry

    def reset(self) -> None:
        pass

    def step(self, m: object) -> ControlOutput:
        return ControlOutput(force=0.0, force_x=0.0)


def _scenario(rope: dict | None = None, step: float = 0.01, **hoist: float):
    d = {
        "id": "hoist-still", "duration": 14.0, "target_payload_y": 0.0, "band_start": 1.0,
        "crane": {"trolley_mass": 30000.0, "payload_mass": M_P, "crane_height": 30.0,
                  "rope_length": 10.0, "gantry_mass": 20000.0},
        "ship": {"kind": "still"},
        # lower 10 -> 20 m from t = 1 s: the servo speeds up at +a_max, brakes at -a_max
        "hoist": {"profile": [[0.0, 10.0], [1.0, 10.0], [11.0, 20.0]], "speed_max": 1.5,
                  "accel_max": A_MAX, "gain": 2.0, "min_length": 10.0},
        "simulation": {"control_period": 0.05, "integrator_step": step},
    }  # fmt: skip
    d["hoist"].update(hoist)
    if rope is not None:
        d["rope"] = rope
    return parse_scenario(d)


def _phases(r) -> list[np.ndarray]:
    """Masks of the samples of each phase of constant l̈ = ±a_max lasting > 1 s, from
    0.5 s after it starts (the elastic wire's axial transient of the step in l̈ decays
    within it: ζω ≈ 18 1/s)."""
    t, ldd = r["time"], r["rope_length_ddot"]
    out = []
    for sign in (1.0, -1.0):
        on = ldd == sign * A_MAX
        edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int), [0]])))
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            if t[b - 1] - t[a] > 1.0:
                out.append((t >= t[a] + 0.5) & (t <= t[b - 1]))
    return out


@pytest.mark.parametrize("gantry", [False, True], ids=["full", "gantry"])
def test_rigid_rope_tension_is_m_p_times_g_minus_the_hoist_acceleration(gantry: bool) -> None:
    """Logged T = m_p (g − l̈) at every sample, l̈ the hoist's of the period (the one the
    RK4 step integrates), to round-off: l̈ = ±0.5 m/s² for seconds each."""
    sc = _scenario()
    assert int(prepare(sc, _Still(gantry)).rp[4]) == (Mode.GANTRY if gantry else Mode.FULL)
    r = simulate(sc, _Still(gantry), engine="interpreted")
    assert r.status == "ok"
    assert np.all(r["sway_theta"] == 0.0) and np.all(r["trolley_y"] == 0.0)  # hangs still
    ldd = r["rope_length_ddot"]
    phases = _phases(r)
    assert len(phases) >= 2 and {np.sign(ldd[w][0]) for w in phases} == {-1.0, 1.0}
    assert sum(int(w.sum()) for w in phases) > 80  # > 4 s of samples at |l̈| = a_max
    tension = r["rope_tension"]
    np.testing.assert_allclose(tension, M_P * (G - ldd), rtol=1e-12, atol=0.0)
    braking = ldd == -A_MAX  # lowering and decelerating at 0.5 m/s²
    assert tension[braking] == pytest.approx(314248.8, rel=1e-12)
    m = compute_all(r)  # the loop's accumulator over the series
    assert m["peak_tension_N"] == pytest.approx(M_P * (G + A_MAX), rel=1e-12)
    assert m["tension_min_N"] == pytest.approx(M_P * (G - A_MAX), rel=1e-12)
    assert m["tension_daf"] == pytest.approx((G + A_MAX) / G, rel=1e-12)


def test_rigid_rope_tension_is_the_stiff_elastic_wires_mean() -> None:
    """The same hoisting on an elastic wire of EA = 1e10 N (ζ = 0.1; axial period 35 ms at
    l = 10 m, integrator step 1 ms: 35 RK4 steps) against the rigid rope (step 10 ms):
    the hoist applies the same l̈ (it servoes the paid-out length), and over each phase of
    constant l̈ = ±a_max the wire's mean tension is the rigid rope's to 2e-5 m_p g
    (measured 4.8e-6; a tension without the −m_p l̈ term is off by a_max/g = 5.1e-2)."""
    rigid = simulate(_scenario(), _Still(), engine="interpreted")
    wire = simulate(_scenario({"stiffness": 1e10, "damping": 0.1}, step=0.001), _Still(),
                    engine="interpreted")  # fmt: skip
    assert rigid.status == "ok" and wire.status == "ok"
    np.testing.assert_array_equal(wire["rope_length_ddot"], rigid["rope_length_ddot"])
    phases = _phases(rigid)
    assert len(phases) >= 2
    for w in phases:
        mean_rigid, mean_wire = rigid["rope_tension"][w].mean(), wire["rope_tension"][w].mean()
        assert abs(mean_wire - mean_rigid) < 2e-5 * M_P * G, (mean_rigid, mean_wire)
        # the wire's own mean is m_p (g − l̈), far from m_p g
        l_ddot = rigid["rope_length_ddot"][w][0]
        assert abs(mean_wire - M_P * G) > 0.9 * M_P * abs(l_ddot)


def test_hoist_power_cap_reads_the_tension_with_the_hoist_acceleration() -> None:
    """The hoist's power limit caps its servo speed at P_max/T, T the tension at the previous
    sample (docs/model.md, "The hoist"): lowering at +0.5 m/s² toward 1.5 m/s under
    P_max = 360 kW, the cap first binds while the rope still accelerates, so that T is
    m_p (g − l̈) = 283.8 kN and the speed reached is P_max/T = 1.269 m/s (a tension without
    l̈ gives 1.204 m/s); the hoist's lag is one period, so l̇ reaches the capped speed v
    within it, l̇_{k+1} = v_k."""
    p_max = 360e3
    r = simulate(_scenario(power_max=p_max), _Still(), engine="interpreted")
    assert r.status == "ok"
    bits = r["hoist_limits"].astype(int)
    capped = np.flatnonzero(((bits & int(Limit.POWER)) != 0) & ((bits & int(Limit.ACCEL)) == 0))
    assert capped.size > 0
    k = capped[0]
    ldd, ld = r["rope_length_ddot"], r["rope_length_dot"]
    assert ldd[k - 1] == A_MAX  # the previous period still accelerated the rope
    assert ld[k + 1] == pytest.approx(p_max / (M_P * (G - A_MAX)), rel=1e-12)
    # at every capped sample, braking included: v_k = P_max / (m_p (g − l̈_{k−1}))
    np.testing.assert_allclose(ld[capped + 1], p_max / (M_P * (G - ldd[capped - 1])),
                               rtol=1e-12)  # fmt: skip
