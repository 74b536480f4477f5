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

**A moving target (the crane on deck).** Where the crane's origin surges, sways and yaws
(X_b, Y_b, χ in its mean frame n_c), the payload is held at (X_d, Y_d) in n_c by holding
the suspension point at the moving target of the frame h,
(X_h, Y_h) = R_z(χ)ᵀ (X_d − X_b, Y_d − Y_b) (`base_target`, with two derivatives). Eq. (4)
and the gantry reference with a target Y(t), X(t) gain the terms of its rates
(`moving_target_reference`, `moving_target_gantry_reference`):

.. math::

    \\dot y_d \\mathrel{+}= \\frac{\\dot Y}{\\cos\\phi}, \\qquad
    \\ddot y_d \\mathrel{+}= \\frac{\\ddot Y}{\\cos\\phi}
        + \\frac{2\\dot Y\\sin\\phi\\,\\dot\\phi}{\\cos^2\\phi},

and ẋ_d += Ẋ/cos ψ, Ḃ += Ẋ sin ψ/cos²ψ, ẍ_d += Ẍ/cos ψ + Ẋ sin ψ ψ̇/cos²ψ. With a
fixed target the added terms are exactly zero and the references keep their bits.
"""

from __future__ import annotations

import math

from seacrane.jit import jitable

__all__ = ["compensated_reference", "compensated_gantry_reference", "uncompensated_reference",
           "moving_target_reference", "moving_target_gantry_reference",
           "base_target"]  # fmt: skip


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


@jitable
def moving_target_reference(target: float, target_dot: float, target_ddot: float,
                            crane_height: float, roll: float, roll_dot: float,
                            roll_ddot: float) -> tuple[float, float, float]:  # fmt: skip
    """Eq. (4) with a moving target: (y_d [m], ẏ_d [m/s], ÿ_d [m/s²]) that hold the
    suspension point at Y(t) = ``target`` [m] of the frame h, with Ẏ [m/s] and Ÿ [m/s²];
    crane height h [m], roll φ [rad], φ̇ [rad/s], φ̈ [rad/s²]. Equals
    `compensated_reference` (same bits) when Ẏ = Ÿ = 0."""
    yd, yd_dot, yd_ddot = compensated_reference(target, crane_height, roll, roll_dot,
                                                roll_ddot)  # fmt: skip
    s, c = math.sin(roll), math.cos(roll)
    return (yd, yd_dot + target_dot / c,
            yd_ddot + (target_ddot / c + 2.0 * target_dot * s * roll_dot / (c * c)))  # fmt: skip


@jitable
def base_target(target_x: float, target_y: float, base_x: float, base_x_dot: float,
                base_x_ddot: float, base_y: float, base_y_dot: float, base_y_ddot: float,
                yaw: float, yaw_dot: float, yaw_ddot: float) -> tuple:  # fmt: skip
    """The payload target (X_d, Y_d) [m] of the crane's mean frame n_c seen in the frame h
    of a base displaced by (X_b, Y_b) [m] (rates [m/s], accelerations [m/s²]) and yawed by
    χ [rad] (χ̇ [rad/s], χ̈ [rad/s²]): (X_h, Ẋ_h, Ẍ_h, Y_h, Ẏ_h, Ÿ_h) of
    (X_h, Y_h) = R_z(χ)ᵀ (X_d − X_b, Y_d − Y_b) [m, m/s, m/s²]."""
    c, s = math.cos(yaw), math.sin(yaw)
    u, u1, u2 = target_x - base_x, -base_x_dot, -base_x_ddot
    v, v1, v2 = target_y - base_y, -base_y_dot, -base_y_ddot
    xh = c * u + s * v
    yh = -s * u + c * v
    xh1 = c * u1 + s * v1 + yaw_dot * yh
    yh1 = -s * u1 + c * v1 - yaw_dot * xh
    xh2 = c * u2 + s * v2 + yaw_dot * (-s * u1 + c * v1) + yaw_ddot * yh + yaw_dot * yh1
    yh2 = -s * u2 + c * v2 - yaw_dot * (c * u1 + s * v1) - yaw_ddot * xh - yaw_dot * xh1
    return xh, xh1, xh2, yh, yh1, yh2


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


@jitable
def moving_target_gantry_reference(
    target: float, target_dot: float, target_ddot: float, crane_height: float, yd: float,
    yd_dot: float, yd_ddot: float, roll: float, roll_dot: float, roll_ddot: float,
    pitch: float, pitch_dot: float, pitch_ddot: float,
) -> tuple[float, float, float]:  # fmt: skip
    """`compensated_gantry_reference` with a moving target X(t) = ``target`` [m] of the
    frame h, Ẋ [m/s], Ẍ [m/s²]: (x_d [m], ẋ_d [m/s], ẍ_d [m/s²]). Equals it (same bits)
    when Ẋ = Ẍ = 0."""
    xd, xd_dot, xd_ddot = compensated_gantry_reference(
        target, crane_height, yd, yd_dot, yd_ddot, roll, roll_dot, roll_ddot, pitch,
        pitch_dot, pitch_ddot)  # fmt: skip
    sps, cps = math.sin(pitch), math.cos(pitch)
    c2 = cps * cps
    # B gains Ẋ sin ψ/cos²ψ in Ḃ: its term Ḃ ψ̇ of ẍ_d, then d/dt (Ẋ/cos ψ)
    extra = ((target_dot * sps / c2) * pitch_dot + target_ddot / cps
             + target_dot * sps * pitch_dot / c2)  # fmt: skip
    return xd, xd_dot + target_dot / cps, xd_ddot + extra
