"""Trolley reference that keeps the payload still in the reference frame (paper eq. 4).

With the MH rolled by φ, a trolley at y (MH frame, crane height h) sits at the reference-frame
horizontal position y·cos φ − h·sin φ. Holding that at the target Y_d gives eq. (4),

.. math::

    y_d = \\frac{Y_d + h \\sin\\phi}{\\cos\\phi},

and by the chain rule

.. math::

    \\dot y_d = \\frac{h + Y_d \\sin\\phi}{\\cos^2\\phi}\\,\\dot\\phi, \\qquad
    \\ddot y_d = \\frac{Y_d\\cos^2\\phi + 2\\sin\\phi\\,(h + Y_d\\sin\\phi)}{\\cos^3\\phi}
                 \\,\\dot\\phi^2 + \\frac{h + Y_d \\sin\\phi}{\\cos^2\\phi}\\,\\ddot\\phi .

Without compensation the reference is the constant y_d = Y_d.
"""

from __future__ import annotations

import math

from seacrane.jit import jitable

__all__ = ["compensated_reference", "uncompensated_reference"]


@jitable
def compensated_reference(
    target_payload_y: float,
    crane_height: float,
    roll: float,
    roll_dot: float,
    roll_ddot: float,
) -> tuple[float, float, float]:
    """Roll-compensating trolley reference (y_d, ẏ_d, ÿ_d) of eq. (4).

    Parameters
    ----------
    target_payload_y : float
        Y_d, desired horizontal payload position in the reference frame [m].
    crane_height : float
        h, height of the trolley rail above the MH's centre of gravity [m].
    roll, roll_dot, roll_ddot : float
        φ [rad], φ̇ [rad/s], φ̈ [rad/s²] — in practice the Kalman estimate.

    Returns
    -------
    tuple of float
        y_d [m], ẏ_d [m/s], ÿ_d [m/s²].
    """
    s, c = math.sin(roll), math.cos(roll)
    num = target_payload_y + crane_height * s
    d1 = (crane_height + target_payload_y * s) / (c * c)
    d2 = (target_payload_y * c * c + 2.0 * s * (crane_height + target_payload_y * s)) / (c * c * c)
    return num / c, d1 * roll_dot, d2 * roll_dot * roll_dot + d1 * roll_ddot


def uncompensated_reference(target_payload_y: float) -> tuple[float, float, float]:
    """Constant trolley reference y_d = Y_d with zero derivatives ([m], [m/s], [m/s²])."""
    return float(target_payload_y), 0.0, 0.0
