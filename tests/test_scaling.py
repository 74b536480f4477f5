"""Froude scaling: a scaled scenario gives the same dimensionless response."""

import dataclasses
import math

import numpy as np
import pytest

from seacrane.errors import SeacraneInputError
from seacrane.loop.simulate import simulate
from seacrane.plant.rig import RigParameters
from seacrane.study.scaling import froude_scale
from seacrane.study.scenarios import load_scenario


@pytest.mark.parametrize("sid, lam", [("fig5", 25.0), ("fig6", 40.0), ("fig8", 0.5)])
def test_scaled_run_is_the_same_dimensionless_run(sid, lam):
    sc = load_scenario(sid).with_simulation(duration=8.0)
    a = simulate(sc)
    b = simulate(froude_scale(sc, lam))
    c = math.sqrt(lam)
    assert b.ok and a.time.size == b.time.size
    np.testing.assert_allclose(b.time / c, a.time, rtol=1e-12, atol=1e-12)
    for name in ("sway_theta", "ship_roll", "ship_roll_hat", "gain"):
        np.testing.assert_allclose(b[name], a[name], rtol=1e-6, atol=1e-9, err_msg=name)
    for name in ("trolley_y", "payload_y", "trolley_y_ref"):
        np.testing.assert_allclose(b[name] / lam, a[name], rtol=1e-6, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(b["sliding"] / c, a["sliding"], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(b["force"] / lam**3, a["force"], rtol=1e-6, atol=1e-6)


def test_rig_scenarios_are_not_scaled():
    sc = dataclasses.replace(load_scenario("fig5"), rig=RigParameters())
    with pytest.raises(SeacraneInputError, match="rig: a scenario with a \\[rig\\]"):
        froude_scale(sc, 25.0)
    with pytest.raises(SeacraneInputError, match="scale.factor: must be > 0"):
        froude_scale(load_scenario("fig5"), 0.0)
