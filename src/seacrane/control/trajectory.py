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

**3-D (roll and pitch).** With R = R_y(ψ)·R_x(φ) the suspension point p_t = R·(x, y, h) +
(0, 0, z) sits at X = x cos ψ + sin ψ·(y sin φ + h cos φ), Y = y cos φ − h sin φ in the
reference frame. Y does not depend on pitch, so eq. (4) still gives y_d; holding X at X_d
gives the gantry reference

.. math::

    x_d = \\frac{X_d - \\sin\\psi\\,A}{\\cos\\psi}, \\qquad A = y_d\\sin\\phi + h\\cos\\phi,

with ẋ_d = B ψ̇ − tan ψ·Ȧ, B = (X_d sin ψ − A)/cos²ψ, and
ẍ_d = Ḃ ψ̇ + B ψ̈ − ψ̇ Ȧ/cos²ψ − tan ψ·Ä (`compensated_gantry_reference`).
"""

from __future__ import annotations

import math

from seacrane.jit import jitable

__all__ = ["compensated_reference", "compensated_gantry_reference", "uncompensated_reference"]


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


@jitable
def compensated_gantry_reference(
    target_payload_x: float, crane_height: float, yd: float, yd_dot: float, yd_ddot: float,
    roll: float, roll_dot: float, roll_ddot: float, pitch: float, pitch_dot: float,
    pitch_ddot: float,
) -> tuple[float, float, float]:  # fmt: skip
    """Roll- and pitch-compensating gantry reference (x_d [m], ẋ_d [m/s], ẍ_d [m/s²]):
    the suspension point held at X_d = ``target_payload_x`` [m] in the reference frame,
    with the trolley on its own reference (y_d [m], ẏ_d [m/s], ÿ_d [m/s²]), crane height
    h [m], roll φ and pitch ψ [rad] with their rates [rad/s] and accelerations [rad/s²]
    (in practice the Kalman predictions)."""
    sph, cph = math.sin(roll), math.cos(roll)
    sps, cps = math.sin(pitch), math.cos(pitch)
    h = crane_height
    a = yd * sph + h * cph
    a_dot = yd_dot * sph + (yd * cph - h * sph) * roll_dot
    a_ddot = (yd_ddot * sph + 2.0 * yd_dot * cph * roll_dot
              + yd * (cph * roll_ddot - sph * roll_dot * roll_dot)
              - h * (sph * roll_ddot + cph * roll_dot * roll_dot))  # fmt: skip
    c2 = cps * cps
    tan = sps / cps
    b = (target_payload_x * sps - a) / c2
    b_dot = ((target_payload_x * cps * pitch_dot - a_dot) / c2
             + 2.0 * sps * (target_payload_x * sps - a) * pitch_dot / (c2 * cps))  # fmt: skip
    xd = (target_payload_x - sps * a) / cps
    xd_dot = b * pitch_dot - tan * a_dot
    xd_ddot = b_dot * pitch_dot + b * pitch_ddot - pitch_dot * a_dot / c2 - tan * a_ddot
    return xd, xd_dot, xd_ddot
