"""Roll-compensating trolley reference (paper eq. 4)."""

import math

import numpy as np
import pytest

from seacrane.control.trajectory import compensated_reference, uncompensated_reference


@pytest.mark.parametrize("phi", [-0.3, -0.02, 0.0, 0.01, 0.25])
def test_reference_keeps_the_trolley_over_the_target(phi):
    yd, _, _ = compensated_reference(0.5, 1.0, phi, 0.0, 0.0)
    # horizontal trolley position in the reference frame: y cos(phi) - h sin(phi)
    assert yd * math.cos(phi) - 1.0 * math.sin(phi) == pytest.approx(0.5, abs=1e-14)


def test_derivatives_match_finite_differences_along_a_roll_history():
    ydes, h = 0.5, 1.0
    t = np.linspace(0.0, 6.0, 60001)
    phi = 0.2 * np.sin(1.3 * t) + 0.05 * np.cos(2.9 * t)
    phid = 0.2 * 1.3 * np.cos(1.3 * t) - 0.05 * 2.9 * np.sin(2.9 * t)
    phidd = -0.2 * 1.3**2 * np.sin(1.3 * t) - 0.05 * 2.9**2 * np.cos(2.9 * t)
    ref = np.array([compensated_reference(ydes, h, a, b, c) for a, b, c in
                    zip(phi, phid, phidd, strict=True)])
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(ref[:, 0], dt)[5:-5], ref[5:-5, 1], atol=1e-6)
    np.testing.assert_allclose(np.gradient(ref[:, 1], dt)[5:-5], ref[5:-5, 2], atol=1e-5)


def test_uncompensated_is_constant():
    assert uncompensated_reference(0.5) == (0.5, 0.0, 0.0)
