"""Fast closed loop: the reference loop of `seacrane.loop.sim` compiled with numba, one run or many.

`simulate_fast` gives the `SimulationResult` of `seacrane.loop.sim.simulate` — the same signals,
status, message and metadata — and `simulate_batch` runs many scenarios (different
parameters, seeds, sea states, controllers) in parallel over the cores, returning the
metrics of `seacrane.loop.metrics.compute_all` (or full results with ``traces=True``).

How it is split
---------------
Everything that does not depend on the plant state is computed in numpy *outside* the
compiled kernel, exactly as the reference computes it, and handed in as arrays:

* the ship kinematics on the half-step RK4 grid (``ship.kinematics(t_half)``), so every ship
  kind — still, harmonic, recorded, spectral sea, selected, scaled — works unchanged
  (`StillShip` and `HarmonicRoll` are evaluated in place with the same operations, the
  latter inside the parallel kernel in batch mode: its sin/cos over the grid are the
  largest serial cost otherwise);
* the roll measurement of every sample: the noise draws come from
  ``random_streams(seed)["roll_sensor"]`` in the order and number the reference draws them
  (``rng.standard_normal(n)`` equals ``n`` scalar draws), then the IMU bias and quantisation;
* the controller's constants (Kalman matrices, filter coefficients, the Table-1 scheduler's
  partition tables), read from a `SlidingModeController` built as the reference builds it.

The kernel does the rest, sample by sample, in the reference's order of operations:
encoder quantisation, the Kalman update and prediction (3×3 matrices written out), eq. (4),
backward differences with the filter constants, s and ṡ, the fuzzy gain (a port of the
strong-partition closed form of `seacrane.control.fuzzy.FuzzyGainScheduler`), sat/sgn, m11 and w11,
force limit, delay line, rig drive, the RK4 substeps, divergence checks and logging. The
plant is ``_model_generated.mass_matrix_and_forcing`` and ``model._solve`` compiled from
their own source; when the run stays planar (δ(0) = 0 and no pitch: then δ ≡ 0 exactly) the
kernel uses the same generated expression with its identically-zero terms dropped
(`_planar_acc`; adding a zero is exact, so the bits are the same — pinned by a test) and
evaluates the ship factors once per grid point. The controller's nominal model always has
δ = ψ = z̈ = 0, so m11 and w11 always take the planar form. In batch mode the metrics are
computed in the kernel too, so a 10 000-run batch keeps no traces unless they are asked
for.

Agreement with the reference
----------------------------
The kernel performs the same IEEE operations in the same order (no fast-math), with two
exceptions that differ by at most an ulp: numba evaluates ``x**2`` as ``x*x`` (CPython
calls the C library's ``pow``, which is not correctly rounded: ~0.1 % of squares differ by
an ulp), and numpy's 3×3 products in the Kalman filter go through BLAS, whose summation
order (and FMA use) is its own. The closed loop does not amplify these: over the paired
design of ``tests/test_engine.py`` the metrics agree to ~1e-13 (pinned at 1e-9), and a
still ship with ideal sensors (no Kalman input) is bit-identical.

Fallbacks
---------
The reference path is used, with the same result, when

* numba is not importable (one warning per process);
* a controller other than a plain `SlidingModeController` is given (the
  `seacrane.control.baselines` controllers); the SMC/FSMC variants of `seacrane.study.compare`
  (``fsmc``, ``smc``, ``smc-sign``, ``bl-smc``) run on the kernel;
* the fuzzy variables are not strong partitions (never the case for Table 1);
* the kernel meets a state the reference answers with an exception (a non-finite fuzzy
  input, an encoder value that cannot be rounded) — the reference then raises it;
* a configuration class has fields this engine does not know (a model extension the fast
  path has not been taught yet): the engine refuses to guess.

Compilation is cached on disk (``cache=True``): next to this file in ``__pycache__``, or,
where the package folder is read-only, in numba's user-wide cache folder
(``~/.cache/numba``); ``NUMBA_CACHE_DIR`` overrides both. Numba keys its cache on the
source file of each function only, so every kernel that compiles model code in closes over
a fingerprint of ``_model_generated.py``, ``model.py`` and ``trajectory.py`` (numba hashes
closure contents): a regenerated model is never served stale machine code.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import math
import threading
import warnings
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from seacrane import __version__
from seacrane.control import trajectory as _trajectory
from seacrane.control.measurement import NominalModel
from seacrane.control.smc import SlidingModeController, Switching
from seacrane.loop.metrics import METRICS, compute_all
from seacrane.loop.result import SimulationResult
from seacrane.plant import _model_generated as _gen
from seacrane.plant import model as _model
from seacrane.plant.model import CraneParameters
from seacrane.plant.rig import (
    DriveParameters,
    EncoderParameters,
    ImuParameters,
    ImuRollSensor,
    RigParameters,
)
from seacrane.plant.sensors import SensorParameters
from seacrane.plant.ship import HarmonicRoll, StillShip
from seacrane.seeding import random_streams
from seacrane.study.scenarios import Scenario, SimulationSettings

__all__ = [
    "NUMBA_AVAILABLE",
    "simulate_fast",
    "simulate_batch",
    "supports",
    "unsupported_reason",
    "warm_up",
]

try:  # pragma: no cover - exercised by the environment, not by a test
    import numba
    from numba import njit, prange

    NUMBA_AVAILABLE = True
except ImportError:  # pragma: no cover
    numba = None
    NUMBA_AVAILABLE = False

NUMBA_AVAILABLE: bool
"""True when numba is importable; otherwise every call runs the reference path."""

_WARNED = False

# Status codes of the kernel.
_OK, _BAD_FORCE, _BAD_STATE, _BAD_SWAY, _FALLBACK = 0, 1, 2, 3, 10

# Rows of the log array (the reference's `names`, in order).
_NAMES = (
    "trolley_y", "sway_theta", "sway_delta", "trolley_y_dot", "sway_theta_dot",
    "sway_delta_dot", "ship_roll_measured", "ship_roll_hat", "trolley_y_ref",
    "force_command", "force", "sliding", "sliding_dot", "gain", "voltage",
)  # fmt: skip
_N_LOG = len(_NAMES)
_METRIC_NAMES = tuple(METRICS)
_N_METRICS = len(_METRIC_NAMES)

# Field sets of the configuration classes the kernel implements. A new field means a model
# extension the kernel does not know: fall back instead of silently differing.
_KNOWN_FIELDS: dict[type, frozenset[str]] = {
    Scenario: frozenset({
        "id", "crane", "rope_length", "ship", "controller", "nominal", "estimator", "sensors",
        "target_payload_y", "simulation", "seed", "title", "paper", "rig", "band_start",
    }),
    SimulationSettings: frozenset({
        "duration", "control_period", "integrator_step", "force_limit", "initial_trolley_y",
        "initial_sway_theta", "initial_sway_delta",
    }),
    CraneParameters: frozenset({
        "trolley_mass", "payload_mass", "crane_height", "gantry_position", "gravity",
    }),
    NominalModel: frozenset({"crane", "rope_length"}),
    SensorParameters: frozenset({"roll_noise_std"}),
    RigParameters: frozenset({"drive", "encoders", "imu", "delay_samples"}),
    DriveParameters: frozenset({
        "torque_constant", "resistance", "pulley_radius", "gear_ratio", "voltage_limit",
        "viscous_friction", "coulomb_friction", "friction_velocity",
    }),
    EncoderParameters: frozenset({"trolley_resolution", "rope_angle_resolution"}),
    ImuParameters: frozenset({"noise_density", "bias", "quantisation"}),
}  # fmt: skip

# Layout of the float parameter vector.
_FP = (
    "m_t", "m_p", "g", "h", "x_g", "rope", "ts", "dt", "limit", "res_y", "res_rel",
    "y_target", "h_nom", "l_nom", "mt_nom", "mp_nom", "g_nom", "x_nom", "k1", "k2", "K",
    "eps", "lam", "alpha_v", "alpha_s", "kf_r", "fpv", "bemf", "visc", "coul", "v_s",
    "v_lim", "emf_c", "pulley_r", "y0", "th0", "de0", "band_start", "ts_ctl",
    "t0", "t11", "t17", "t38", "t0_nom", "t11_nom", "t17_nom", "t38_nom", "ship_a",
    "ship_w", "ship_phase",
)  # fmt: skip
_F = {name: i for i, name in enumerate(_FP)}
# Layout of the integer parameter vector.
_IP = (
    "n", "n_sub", "has_limit", "has_drive", "delay", "fuzzy", "sat", "comp", "first_move",
    "planar", "ship_kind",
)
_I = {name: i for i, name in enumerate(_IP)}
# The kernels index these vectors by number; keep the layout and the numbers together.
assert [_F[k] for k in ("m_t", "rope", "ts", "dt", "fpv", "v_s", "y0", "band_start",
                        "ts_ctl", "t0", "t38", "t0_nom", "t38_nom", "ship_a", "ship_phase")] \
    == [0, 5, 6, 7, 26, 30, 34, 37, 38, 39, 42, 43, 46, 47, 49]  # fmt: skip
assert [_I[k] for k in ("n", "n_sub", "has_drive", "first_move", "planar", "ship_kind")] \
    == [0, 1, 3, 8, 9, 10]  # fmt: skip


def _warn_no_numba() -> None:
    global _WARNED
    if not _WARNED:
        warnings.warn(
            "seacrane.loop.engine: numba is not importable; running the reference path",
            RuntimeWarning,
            stacklevel=3,
        )
        _WARNED = True


def _model_fingerprint() -> str:
    """Hash of the sources the kernel compiles in (part of numba's cache key)."""
    h = hashlib.sha256()
    for mod in (_gen, _model, _trajectory):
        try:
            h.update(Path(mod.__file__).read_bytes())
        except OSError:  # pragma: no cover - frozen installs
            h.update(mod.__name__.encode())
    return h.hexdigest()


# --------------------------------------------------------------------------------------
# Kernels
# --------------------------------------------------------------------------------------
#
# Helpers are module-level jitted functions (cached under this file's stamp). The entry
# points are built by factories that close over the model fingerprint: numba's cache key
# hashes closure contents, so a change of the compiled-in model source recompiles them.

if NUMBA_AVAILABLE:
    _FINGERPRINT = _model_fingerprint()
    _jit = functools.partial(njit, cache=True, nogil=True, error_model="numpy")
    _mmf = _jit(_gen.mass_matrix_and_forcing)
    _solve = _jit(_model._solve)
    _eq4 = _jit(_trajectory.compensated_reference)
    _payload = _jit(_gen.payload_position)
    _NAN = math.nan
    _HALF_PI = 0.5 * math.pi

    @_jit
    def _quantise(value: float, resolution: float) -> tuple[float, bool]:
        """round(value / resolution) * resolution, round-half-even as Python's round()."""
        if resolution == 0.0:
            return value, True
        r = value / resolution
        if not math.isfinite(r):
            return _NAN, False
        return np.rint(r) * resolution, True

    @_jit
    def _fuzzy_gain(s: float, s_dot: float, fz: np.ndarray, w: np.ndarray) -> float:
        """Port of `FuzzyGainScheduler.__call__` (strong-partition closed form); NaN if
        no rule fires. ``fz`` packs the tables (see `_fuzzy_tables`), ``w`` is scratch."""
        n0 = int(fz[0])
        n1 = int(fz[1])
        n_out = int(fz[2])
        o0 = 3
        o1 = o0 + 2 * n0 - 1
        od = o1 + 2 * n1 - 1
        ot = od + 2 * n_out - 1
        if s <= fz[o0]:
            i = 0
            u1 = 0.0
        elif s >= fz[o0 + n0 - 1]:
            i = n0 - 2
            u1 = 1.0
        else:
            i = -1
            for q in range(n0):
                if fz[o0 + q] <= s:
                    i += 1
            u1 = (s - fz[o0 + i]) / fz[o0 + n0 + i]
        u0 = 1.0 - u1
        if s_dot <= fz[o1]:
            j = 0
            v1 = 0.0
        elif s_dot >= fz[o1 + n1 - 1]:
            j = n1 - 2
            v1 = 1.0
        else:
            j = -1
            for q in range(n1):
                if fz[o1 + q] <= s_dot:
                    j += 1
            v1 = (s_dot - fz[o1 + j]) / fz[o1 + n1 + j]
        v0 = 1.0 - v1
        for q in range(n_out + 1):
            w[q] = 0.0
        r = i * n1 + j
        k = int(fz[ot + r])
        x = u0 if u0 < v0 else v0
        if x > w[k]:
            w[k] = x
        k = int(fz[ot + r + 1])
        x = u0 if u0 < v1 else v1
        if x > w[k]:
            w[k] = x
        r += n1
        k = int(fz[ot + r])
        x = u1 if u1 < v0 else v0
        if x > w[k]:
            w[k] = x
        k = int(fz[ot + r + 1])
        x = u1 if u1 < v1 else v1
        if x > w[k]:
            w[k] = x
        area = 0.0
        moment = 0.0
        for k in range(n_out - 1):
            wl = w[k]
            wr = w[k + 1]
            if wl <= 0.0 and wr <= 0.0:
                continue
            if wl >= 0.5 and wr >= 0.5:
                ts = 0.5
            elif wl <= wr:
                ts = wl
            else:
                ts = 1.0 - wr
            b = 1.0 - wl
            if ts <= b:
                a0 = wl * ts
                a1 = 0.5 * wl * ts * ts
            else:
                q = 1.0 - ts
                a0 = wl * b + 0.5 * (wl * wl - q * q)
                a1 = 0.5 * wl * b * b + ts * ts * (0.5 - ts / 3.0) - b * b * (0.5 - b / 3.0)
            tau = 1.0 - ts
            b = 1.0 - wr
            if tau <= b:
                b0 = wr * tau
                b1 = 0.5 * wr * tau * tau
            else:
                b0 = wr * b + 0.5 * (wr * wr - ts * ts)
                b1 = 0.5 * wr * b * b + tau * tau * (0.5 - tau / 3.0) - b * b * (0.5 - b / 3.0)
            i0 = a0 + b0
            i1 = a1 + b0 - b1
            h = fz[od + n_out + k]
            area += h * i0
            moment += h * (fz[od + k] * i0 + h * i1)
        if area <= 0.0:
            return _NAN
        return moment / area

    def _make_deriv(fingerprint: str) -> Callable[..., tuple[float, float, float]]:
        def _deriv(
            s0: float, s1: float, s2: float, s3: float, s4: float, s5: float,
            ship: np.ndarray, i: int, u: float, fp: np.ndarray, has_drive: bool,
        ) -> tuple[float, float, float]:  # fmt: skip
            """(ÿ, θ̈, δ̈) at grid point ``i`` for held input ``u`` (force [N] or voltage [V])."""
            _ = fingerprint
            f = u
            if has_drive:  # DriveParameters.trolley_force(u, ẏ)
                f = fp[26] * u - fp[27] * s3 - fp[28] * s3 - fp[29] * math.tanh(s3 / fp[30])
            c = _mmf(
                s0, s1, s2, s3, s4, s5, ship[0, i], ship[1, i], ship[2, i], ship[3, i],
                ship[4, i], ship[5, i], ship[6, i], fp[5], 0.0, 0.0, f,
                fp[0], fp[1], fp[2], fp[3], fp[4],
            )  # fmt: skip
            d3, d4, d5, _, _ = _solve(c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8])
            return d3, d4, d5

        return _deriv

    _deriv = _jit(_make_deriv(_FINGERPRINT))

    def _make_period_generic(fingerprint: str) -> Callable[..., tuple]:
        def _period_generic(
            s0: float, s1: float, s2: float, s3: float, s4: float, s5: float, ship: np.ndarray,
            i0: int, n_sub: int, held: float, fp: np.ndarray, has_drive: bool,
        ) -> tuple[float, float, float, float, float, float]:  # fmt: skip
            """``n_sub`` classic RK4 steps of the full model (sim.simulate's loop)."""
            _ = fingerprint
            dt = fp[7]
            hd = 0.5 * dt
            c6 = dt / 6.0
            for j in range(n_sub):
                i = i0 + 2 * j
                # stage derivatives: kN = (kN0, kN1, kN2, kN3, kN4, kN5)
                k13, k14, k15 = _deriv(s0, s1, s2, s3, s4, s5, ship, i, held, fp, has_drive)
                k20 = s3 + hd * k13
                k21 = s4 + hd * k14
                k22 = s5 + hd * k15
                k23, k24, k25 = _deriv(
                    s0 + hd * s3, s1 + hd * s4, s2 + hd * s5, k20, k21, k22,
                    ship, i + 1, held, fp, has_drive,
                )  # fmt: skip
                k30 = s3 + hd * k23
                k31 = s4 + hd * k24
                k32 = s5 + hd * k25
                k33, k34, k35 = _deriv(
                    s0 + hd * k20, s1 + hd * k21, s2 + hd * k22, k30, k31, k32,
                    ship, i + 1, held, fp, has_drive,
                )  # fmt: skip
                k40 = s3 + dt * k33
                k41 = s4 + dt * k34
                k42 = s5 + dt * k35
                k43, k44, k45 = _deriv(
                    s0 + dt * k30, s1 + dt * k31, s2 + dt * k32, k40, k41, k42,
                    ship, i + 2, held, fp, has_drive,
                )  # fmt: skip
                s0 = s0 + c6 * (s3 + 2.0 * k20 + 2.0 * k30 + k40)
                s1 = s1 + c6 * (s4 + 2.0 * k21 + 2.0 * k31 + k41)
                s2 = s2 + c6 * (s5 + 2.0 * k22 + 2.0 * k32 + k42)
                s3 = s3 + c6 * (k13 + 2.0 * k23 + 2.0 * k33 + k43)
                s4 = s4 + c6 * (k14 + 2.0 * k24 + 2.0 * k34 + k44)
                s5 = s5 + c6 * (k15 + 2.0 * k25 + 2.0 * k35 + k45)
            return s0, s1, s2, s3, s4, s5

        return _period_generic

    _period_generic = _jit(_make_period_generic(_FINGERPRINT))

    @_jit
    def _ship_terms(
        phi: float, phi_dot: float, phi_ddot: float, z_ddot: float, g: float, h: float,
        t0: float, t11: float,
    ) -> tuple[float, float, float, float, float, float, float, float, float, float, float]:
        """The ship-dependent factors of `mass_matrix_and_forcing` when ψ ≡ 0 (one grid
        point; names are the generated temporaries: t0 = m_p + m_t, t11 = l m_p)."""
        t1 = math.cos(phi)
        t4 = math.sin(phi)
        t20 = phi_dot * phi_dot
        t24 = t0 * t4  # t22 * cos(psi), cos(0) = 1
        return (
            t1, t4, g * t24, phi_ddot * (h * t0), t20, t24 * z_ddot, h * phi_ddot,
            t20 * (h * t11), t11 * z_ddot, phi_ddot, phi_dot,
        )  # fmt: skip

    @_jit
    def _planar_acc(
        y: float, theta: float, y_dot: float, theta_dot: float, f: float, tm: tuple,
        t0: float, t11: float, t17: float, t38: float,
    ) -> tuple[float, float, float, float]:  # fmt: skip
        """(ÿ, θ̈, m11, s) of `mass_matrix_and_forcing` + `model._solve` for δ = δ̇ = 0,
        ψ ≡ 0 and a constant rope: the generated expression with its zero terms dropped
        (adding a zero is exact, so the result is the same bits; pinned by a test).
        ``tm`` is `_ship_terms` at the instant; δ̈ is exactly zero."""
        t1, t4, g24, p19, t20, z24, t52, w53, t40, phi_ddot, phi_dot = tm
        t2 = math.cos(theta)
        t5 = math.sin(theta)
        t3 = t1 * t2
        t10 = t3 + t4 * t5
        t12 = t10 * t11
        t13 = t2 * t4
        t36 = t13 - t1 * t5  # = t53
        t54 = t11 * t36
        F1 = f - g24 + p19 - t11 * t36 * (theta_dot * theta_dot) + t20 * (t0 * y) - z24
        F2 = (
            t12 * t52 + t12 * (t20 * y) - w53 * t36 - t38 * t5 - t5 * t40
            + t54 * (phi_ddot * y) + t54 * (phi_dot * (2.0 * y_dot))
        )  # fmt: skip
        M33 = t17 * (t2 * t2)
        det_b = t17 * M33
        a2 = (M33 * t12) / det_b
        b2 = (M33 * F2) / det_b
        m11 = t0 - t12 * a2
        s = F1 - t12 * b2
        y_dd = s / m11
        return y_dd, b2 - a2 * y_dd, m11, s

    @_jit
    def _period_planar(
        y: float, th: float, yd: float, thd: float, ship: np.ndarray, i0: int, n_sub: int,
        held: float, fp: np.ndarray, has_drive: bool,
    ) -> tuple[float, float, float, float]:  # fmt: skip
        """``n_sub`` classic RK4 steps of the planar case (δ ≡ 0, ψ ≡ 0) from grid point
        ``i0``; the ship factors are evaluated once per grid point and shared by the stages
        (and steps) that use them."""
        dt = fp[7]
        hd = 0.5 * dt
        c6 = dt / 6.0
        g = fp[2]
        h = fp[3]
        t0 = fp[39]
        t11 = fp[40]
        t17 = fp[41]
        t38 = fp[42]
        tc = _ship_terms(ship[1, i0], ship[2, i0], ship[3, i0], ship[0, i0], g, h, t0, t11)
        for j in range(n_sub):
            i = i0 + 2 * j
            ta = tc
            tb = _ship_terms(ship[1, i + 1], ship[2, i + 1], ship[3, i + 1], ship[0, i + 1],
                             g, h, t0, t11)  # fmt: skip
            tc = _ship_terms(ship[1, i + 2], ship[2, i + 2], ship[3, i + 2], ship[0, i + 2],
                             g, h, t0, t11)  # fmt: skip
            f = held
            if has_drive:  # DriveParameters.trolley_force(held, stage velocity)
                f = fp[26] * held - fp[27] * yd - fp[28] * yd - fp[29] * math.tanh(yd / fp[30])
            k12, k13, _, _ = _planar_acc(y, th, yd, thd, f, ta, t0, t11, t17, t38)
            k20 = yd + hd * k12
            k21 = thd + hd * k13
            f = held
            if has_drive:
                f = fp[26] * held - fp[27] * k20 - fp[28] * k20 - fp[29] * math.tanh(k20 / fp[30])
            k22, k23, _, _ = _planar_acc(y + hd * yd, th + hd * thd, k20, k21, f, tb,
                                         t0, t11, t17, t38)  # fmt: skip
            k30 = yd + hd * k22
            k31 = thd + hd * k23
            f = held
            if has_drive:
                f = fp[26] * held - fp[27] * k30 - fp[28] * k30 - fp[29] * math.tanh(k30 / fp[30])
            k32, k33, _, _ = _planar_acc(y + hd * k20, th + hd * k21, k30, k31, f, tb,
                                         t0, t11, t17, t38)  # fmt: skip
            k40 = yd + dt * k32
            k41 = thd + dt * k33
            f = held
            if has_drive:
                f = fp[26] * held - fp[27] * k40 - fp[28] * k40 - fp[29] * math.tanh(k40 / fp[30])
            k42, k43, _, _ = _planar_acc(y + dt * k30, th + dt * k31, k40, k41, f, tc,
                                         t0, t11, t17, t38)  # fmt: skip
            y, th, yd, thd = (
                y + c6 * (yd + 2.0 * k20 + 2.0 * k30 + k40),
                th + c6 * (thd + 2.0 * k21 + 2.0 * k31 + k41),
                yd + c6 * (k12 + 2.0 * k22 + 2.0 * k32 + k42),
                thd + c6 * (k13 + 2.0 * k23 + 2.0 * k33 + k43),
            )
        return y, th, yd, thd

    @_jit
    def _pairwise_leaf(a: np.ndarray, lo: int, n: int) -> float:
        """One block (n <= 128) of numpy's pairwise summation."""
        if n < 8:
            res = 0.0
            for q in range(lo, lo + n):
                res += a[q]
            return res
        r0 = a[lo]
        r1 = a[lo + 1]
        r2 = a[lo + 2]
        r3 = a[lo + 3]
        r4 = a[lo + 4]
        r5 = a[lo + 5]
        r6 = a[lo + 6]
        r7 = a[lo + 7]
        q = 8
        while q < n - (n % 8):
            r0 += a[lo + q]
            r1 += a[lo + q + 1]
            r2 += a[lo + q + 2]
            r3 += a[lo + q + 3]
            r4 += a[lo + q + 4]
            r5 += a[lo + q + 5]
            r6 += a[lo + q + 6]
            r7 += a[lo + q + 7]
            q += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while q < n:
            res += a[lo + q]
            q += 1
        return res

    @_jit
    def _pairwise_sum(a: np.ndarray, lo: int, n: int) -> float:
        """numpy's pairwise summation of ``a[lo:lo + n]`` (as ``np.add.reduce``).

        The recursion (halves rounded to a multiple of 8, blocks of <= 128) is run on an
        explicit stack: numba cannot cache recursive functions.
        """
        if n <= 128:
            return _pairwise_leaf(a, lo, n)
        seg_lo = np.empty(128, dtype=np.int64)
        seg_n = np.empty(128, dtype=np.int64)
        seg_op = np.empty(128, dtype=np.int64)  # 0: evaluate the segment, 1: add two values
        vals = np.empty(128)
        top = 0
        nv = 0
        seg_lo[0] = lo
        seg_n[0] = n
        seg_op[0] = 0
        top = 1
        while top > 0:
            top -= 1
            if seg_op[top] == 1:
                right = vals[nv - 1]
                left = vals[nv - 2]
                nv -= 2
                vals[nv] = left + right
                nv += 1
                continue
            slo = seg_lo[top]
            sn = seg_n[top]
            if sn <= 128:
                vals[nv] = _pairwise_leaf(a, slo, sn)
                nv += 1
                continue
            n2 = sn // 2
            n2 -= n2 % 8
            seg_op[top] = 1  # combine after both halves
            top += 1
            seg_lo[top] = slo + n2  # right half, evaluated second
            seg_n[top] = sn - n2
            seg_op[top] = 0
            top += 1
            seg_lo[top] = slo  # left half, evaluated first
            seg_n[top] = n2
            seg_op[top] = 0
            top += 1
        return vals[0]

    @_jit
    def _settle(err: np.ndarray, count: int, ts: float, tol: float) -> float:
        """`seacrane.loop.metrics._settle` on ``err[:count]`` with time k·ts."""
        last_out = -1
        for k in range(count):
            if abs(err[k]) > tol:
                last_out = k
        if last_out < 0:
            return 0.0
        if last_out == count - 1:
            return _NAN
        return (last_out + 1) * ts

    @_jit
    def _max_abs(a: np.ndarray, lo: int, count: int) -> float:
        """np.max(np.abs(a[lo:lo + count])), NaN propagating."""
        m = -np.inf
        for k in range(lo, lo + count):
            v = abs(a[k])
            if math.isnan(v):
                return _NAN
            if v > m:
                m = v
        return m


if NUMBA_AVAILABLE:

    @_jit
    def _harmonic_grid(size: int, half_dt: float, a: float, w: float, phase: float,
                       ship: np.ndarray) -> None:  # fmt: skip
        """`HarmonicRoll.kinematics` on the grid ``k * half_dt`` [s] (``np.arange(size) *
        half_dt``) into the kernel rows of ``ship``: a·sin, a·w·cos, −a·w·w·sin of
        w·t + phase with the same operations (numpy's float64 sin/cos are the C
        library's, as here); heave and pitch rows zero."""
        aw = a * w
        aww = -a * w * w
        for i in range(size):
            arg = w * (i * half_dt) + phase
            sn = math.sin(arg)
            ship[0, i] = 0.0
            ship[1, i] = a * sn
            ship[2, i] = aw * math.cos(arg)
            ship[3, i] = aww * sn
            ship[4, i] = 0.0
            ship[5, i] = 0.0
            ship[6, i] = 0.0


def _make_run_one(fingerprint: str) -> Callable[..., tuple[int, int]]:
    def run_one(
        fp: np.ndarray, ip: np.ndarray, fz: np.ndarray, kal: np.ndarray, ship: np.ndarray,
        meas: np.ndarray, log: np.ndarray, xfinal: np.ndarray, w: np.ndarray,
    ) -> tuple[int, int]:  # fmt: skip
        """One closed-loop run (the loop of `seacrane.loop.sim.simulate`).

        Fills ``log[:, :last + 1]`` (rows `_NAMES`) and ``xfinal`` (the plant state where
        the run stopped) and returns ``(status, last)``: 0 ok, 1 non-finite input,
        2 non-finite state, 3 sway out of range, 10 the reference raises (fall back).
        """
        _ = fingerprint
        ts = fp[6]
        limit = fp[8]
        res_y = fp[9]
        res_rel = fp[10]
        y_target = fp[11]
        h_nom = fp[12]
        k1 = fp[18]
        k2 = fp[19]
        gain_k = fp[20]
        eps = fp[21]
        lam = fp[22]
        alpha_v = fp[23]
        alpha_s = fp[24]
        kf_r = fp[25]
        fpv = fp[26]
        bemf = fp[27]
        visc = fp[28]
        coul = fp[29]
        v_s = fp[30]
        v_lim = fp[31]
        emf_c = fp[32]
        pulley_r = fp[33]
        ts_ctl = fp[38]
        n = ip[0]
        n_sub = ip[1]
        has_limit = ip[2] != 0
        has_drive = ip[3] != 0
        delay = ip[4]
        fuzzy = ip[5] != 0
        sat = ip[6] != 0
        comp = ip[7] != 0
        planar = ip[9] != 0
        a00, a01, a02 = kal[0, 0, 0], kal[0, 0, 1], kal[0, 0, 2]
        a10, a11, a12 = kal[0, 1, 0], kal[0, 1, 1], kal[0, 1, 2]
        a20, a21, a22 = kal[0, 2, 0], kal[0, 2, 1], kal[0, 2, 2]
        x0 = 0.0
        x1 = 0.0
        x2 = 0.0
        p00, p01, p02 = kal[3, 0, 0], kal[3, 0, 1], kal[3, 0, 2]
        p10, p11, p12 = kal[3, 1, 0], kal[3, 1, 1], kal[3, 1, 2]
        p20, p21, p22 = kal[3, 2, 0], kal[3, 2, 1], kal[3, 2, 2]
        started = False
        y_prev = _NAN
        rel_prev = _NAN
        y_dot = 0.0
        rel_dot = 0.0
        s_prev = _NAN
        s_dot = 0.0
        pend = np.zeros(max(delay, 1))
        head = 0
        y_meas_prev = _NAN
        s0 = fp[34]
        s1 = fp[35]
        s2 = fp[36]
        s3 = 0.0
        s4 = 0.0
        s5 = 0.0
        status = 0
        last = n
        for k in range(n + 1):
            i0 = 2 * k * n_sub
            log[0, k] = s0
            log[1, k] = s1
            log[2, k] = s2
            log[3, k] = s3
            log[4, k] = s4
            log[5, k] = s5
            roll_now = ship[1, i0]
            measured = meas[k]
            y_meas, ok1 = _quantise(s0, res_y)
            rel, ok2 = _quantise(s1 - roll_now, res_rel)
            if not (ok1 and ok2 and math.isfinite(y_meas) and math.isfinite(rel)):
                status = 10  # the reference raises here
                last = k
                break

            # Kalman filter, eqs. (7)-(8) (RollKalmanFilter.update)
            z = measured
            if not started and math.isfinite(z):
                x0 = z
                x1 = 0.0
                x2 = 0.0
                started = True
            if started:
                xp0 = a00 * x0 + a01 * x1 + a02 * x2
                xp1 = a10 * x0 + a11 * x1 + a12 * x2
                xp2 = a20 * x0 + a21 * x1 + a22 * x2
                b00 = a00 * p00 + a01 * p10 + a02 * p20
                b01 = a00 * p01 + a01 * p11 + a02 * p21
                b02 = a00 * p02 + a01 * p12 + a02 * p22
                b10 = a10 * p00 + a11 * p10 + a12 * p20
                b11 = a10 * p01 + a11 * p11 + a12 * p21
                b12 = a10 * p02 + a11 * p12 + a12 * p22
                b20 = a20 * p00 + a21 * p10 + a22 * p20
                b21 = a20 * p01 + a21 * p11 + a22 * p21
                b22 = a20 * p02 + a21 * p12 + a22 * p22
                q00 = (b00 * a00 + b01 * a01 + b02 * a02) + kal[2, 0, 0]
                q01 = (b00 * a10 + b01 * a11 + b02 * a12) + kal[2, 0, 1]
                q02 = (b00 * a20 + b01 * a21 + b02 * a22) + kal[2, 0, 2]
                q10 = (b10 * a00 + b11 * a01 + b12 * a02) + kal[2, 1, 0]
                q11 = (b10 * a10 + b11 * a11 + b12 * a12) + kal[2, 1, 1]
                q12 = (b10 * a20 + b11 * a21 + b12 * a22) + kal[2, 1, 2]
                q20 = (b20 * a00 + b21 * a01 + b22 * a02) + kal[2, 2, 0]
                q21 = (b20 * a10 + b21 * a11 + b22 * a12) + kal[2, 2, 1]
                q22 = (b20 * a20 + b21 * a21 + b22 * a22) + kal[2, 2, 2]
                if not math.isfinite(z):  # dropout: coast on the prediction
                    x0, x1, x2 = xp0, xp1, xp2
                    p00, p01, p02 = q00, q01, q02
                    p10, p11, p12 = q10, q11, q12
                    p20, p21, p22 = q20, q21, q22
                else:
                    iv = kf_r + q00
                    g0 = q00 / iv
                    g1 = q10 / iv
                    g2 = q20 / iv
                    innov = z - xp0
                    x0 = xp0 + g0 * innov
                    x1 = xp1 + g1 * innov
                    x2 = xp2 + g2 * innov
                    p00, p01, p02 = q00 - g0 * q00, q01 - g0 * q01, q02 - g0 * q02
                    p10, p11, p12 = q10 - g1 * q00, q11 - g1 * q01, q12 - g1 * q02
                    p20, p21, p22 = q20 - g2 * q00, q21 - g2 * q01, q22 - g2 * q02
            phi = x0
            phi_dot = x1
            phi_ddot = x2
            # trolley reference, eq. (4) with the k-step prediction, or Y_d
            if comp:
                pp0 = kal[1, 0, 0] * x0 + kal[1, 0, 1] * x1 + kal[1, 0, 2] * x2
                pp1 = kal[1, 1, 0] * x0 + kal[1, 1, 1] * x1 + kal[1, 1, 2] * x2
                pp2 = kal[1, 2, 0] * x0 + kal[1, 2, 1] * x1 + kal[1, 2, 2] * x2
                yd, yd_dot, yd_ddot = _eq4(y_target, h_nom, pp0, pp1, pp2)
            else:
                yd = y_target
                yd_dot = 0.0
                yd_ddot = 0.0
            # backward differences, optionally low-passed (MeasurementProcessor.process)
            if math.isnan(y_prev):
                y_dot_raw = 0.0
                rel_dot_raw = 0.0
            else:
                y_dot_raw = (y_meas - y_prev) / ts_ctl
                rel_dot_raw = (rel - rel_prev) / ts_ctl
            y_dot += alpha_v * (y_dot_raw - y_dot)
            rel_dot += alpha_v * (rel_dot_raw - rel_dot)
            y_prev = y_meas
            rel_prev = rel
            theta = rel + phi
            theta_dot = rel_dot + phi_dot
            # s, ṡ and κ, eqs. (11), (13) (SlidingModeController.step)
            e = y_meas - yd
            e_dot = y_dot - yd_dot
            s = e_dot + k1 * e - k2 * theta
            s_dot_raw = 0.0 if math.isnan(s_prev) else (s - s_prev) / ts_ctl
            s_dot += alpha_s * (s_dot_raw - s_dot)
            s_prev = s
            if not fuzzy or abs(s) > eps:
                kappa = gain_k
            else:
                if not (math.isfinite(s) and math.isfinite(s_dot)):
                    status = 10  # the scheduler raises here
                    last = k
                    break
                kappa = _fuzzy_gain(s, s_dot, fz, w)
                if math.isnan(kappa):
                    status = 10
                    last = k
                    break
            # u = m11 (η − κ σ(s)) + w11, eq. (12) (control.control_force)
            if sat:
                r = s / lam
                sigma = 1.0 if r > 1.0 else (-1.0 if r < -1.0 else r)
            else:
                sigma = 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)
            eta = yd_ddot - k1 * e_dot + k2 * theta_dot
            # the nominal model has δ = ψ = z̈ = 0: the planar closed form is exact
            tn = _ship_terms(phi, phi_dot, phi_ddot, 0.0, fp[16], h_nom, fp[43], fp[44])
            _, _, m11, sw = _planar_acc(y_meas, theta, y_dot, theta_dot, 0.0, tn,
                                        fp[43], fp[44], fp[45], fp[46])
            command = m11 * (eta - kappa * sigma) + -sw
            # actuator: limit, delay line, drive
            force = command
            if has_limit:  # min(max(force, -limit), limit)
                if -limit > force:
                    force = -limit
                if limit < force:
                    force = limit
            if delay > 0:
                out = pend[head]
                pend[head] = force
                head += 1
                if head == delay:
                    head = 0
                force = out
            if has_drive:
                v_hat = 0.0 if math.isnan(y_meas_prev) else (y_meas - y_meas_prev) / ts
                volt = force / fpv + emf_c * v_hat / pulley_r
                if -v_lim > volt:
                    volt = -v_lim
                if v_lim < volt:
                    volt = v_lim
                held = volt
                force = fpv * held - bemf * s3 - visc * s3 - coul * math.tanh(s3 / v_s)
                log[14, k] = held
            else:
                held = force
            y_meas_prev = y_meas
            log[6, k] = measured
            log[7, k] = phi
            log[8, k] = yd
            log[9, k] = command
            log[10, k] = force
            log[11, k] = s
            log[12, k] = s_dot
            log[13, k] = kappa
            if k == n:
                break
            if not math.isfinite(held):
                status = 1
                last = k
                break
            # plant: n_sub classic RK4 steps with the held input
            if planar:
                s0, s1, s3, s4 = _period_planar(s0, s1, s3, s4, ship, i0, n_sub, held, fp,
                                                has_drive)
            else:
                s0, s1, s2, s3, s4, s5 = _period_generic(
                    s0, s1, s2, s3, s4, s5, ship, i0, n_sub, held, fp, has_drive
                )
            if not (
                math.isfinite(s0) and math.isfinite(s1) and math.isfinite(s2)
                and math.isfinite(s3) and math.isfinite(s4) and math.isfinite(s5)
            ):  # fmt: skip
                status = 2
                last = k
                break
            if abs(s1) >= _HALF_PI or abs(s2) >= _HALF_PI:
                status = 3
                last = k
                break
        xfinal[0] = s0
        xfinal[1] = s1
        xfinal[2] = s2
        xfinal[3] = s3
        xfinal[4] = s4
        xfinal[5] = s5
        return status, last

    return run_one


def _make_run_metrics(fingerprint: str) -> Callable[..., None]:
    def run_metrics(
        fp: np.ndarray, ip: np.ndarray, ship: np.ndarray, log: np.ndarray, last: int,
        out: np.ndarray, scratch: np.ndarray,
    ) -> None:  # fmt: skip
        """The metrics of `seacrane.loop.metrics.compute_all` (order `_METRIC_NAMES`) from a
        run's log, without building the result."""
        _ = fingerprint
        h = fp[3]
        rope = fp[5]
        ts = fp[6]
        y_target = fp[11]
        n_sub = ip[1]
        first_move = ip[8]
        count = last + 1
        start = fp[37] - 1e-9
        k_band = count
        for k in range(count):
            if k * ts >= start:
                k_band = k
                break
        err = scratch[0]
        for k in range(count):  # payload Y (generated payload_position) minus Y_d
            ph = ship[1, 2 * n_sub * k]
            py = -h * math.sin(ph) + rope * math.sin(log[1, k]) + math.cos(ph) * log[0, k]
            err[k] = py - y_target
        if k_band < count:
            out[0] = _max_abs(err, k_band, count - k_band)
            out[1] = _max_abs(log[1], k_band, count - k_band)
        else:
            out[0] = _NAN
            out[1] = _NAN
        out[2] = _settle(err, count, ts, 0.02)
        if first_move < count or y_target == 0.0:
            out[3] = _NAN
        else:
            for k in range(count):
                err[k] = log[0, k] - y_target
            out[3] = _settle(err, count, ts, abs(0.02 * y_target))
        out[4] = _max_abs(log[1], 0, count)
        sq = scratch[1]
        for k in range(count):
            sq[k] = log[1, k] * log[1, k]
        out[5] = math.sqrt(_pairwise_sum(sq, 0, count) / count)
        out[6] = _max_abs(log[10], 0, count)
        for k in range(count - 1):
            sq[k] = abs(log[9, k + 1] - log[9, k])
        out[7] = _pairwise_sum(sq, 0, count - 1)

    return run_metrics


def _make_payload_positions(fingerprint: str) -> Callable[..., None]:
    def payload_positions(
        y: np.ndarray, theta: np.ndarray, delta: np.ndarray, phi: np.ndarray,
        psi: np.ndarray, z: np.ndarray, rope: float, h: float, x_g: float, out: np.ndarray,
    ) -> None:  # fmt: skip
        """`model.payload_position` over arrays into ``out`` (3, n)."""
        _ = fingerprint
        for k in range(y.shape[0]):
            px, py, pz = _payload(y[k], theta[k], delta[k], phi[k], psi[k], z[k], rope, h, x_g)
            out[0, k] = px
            out[1, k] = py
            out[2, k] = pz

    return payload_positions


def _make_batch(fingerprint: str) -> Callable[..., None]:
    def batch(
        fp: np.ndarray, ip: np.ndarray, fz: np.ndarray, kal: np.ndarray, ship: np.ndarray,
        meas: np.ndarray, logs: np.ndarray, traces: bool, status: np.ndarray,
        last: np.ndarray, xfinal: np.ndarray, metrics: np.ndarray, rows: np.ndarray,
    ) -> None:  # fmt: skip
        """`run_one` and `run_metrics` for the runs ``rows``, in parallel over the runs."""
        _ = fingerprint
        n_max = meas.shape[1]
        for q in prange(rows.shape[0]):
            r = rows[q]
            if ip[r, 10] == 1:  # HarmonicRoll, deferred: fill the grid rows here
                _harmonic_grid(2 * ip[r, 0] * ip[r, 1] + 1, 0.5 * fp[r, 7], fp[r, 47],
                               fp[r, 48], fp[r, 49], ship[r])  # fmt: skip
            w = np.empty(16)
            scratch = np.empty((2, n_max))
            if traces:
                log = logs[r]
            else:
                log = np.empty((15, n_max))
            st, la = _run_one(fp[r], ip[r], fz[r], kal[r], ship[r], meas[r], log, xfinal[r],
                              w)  # fmt: skip
            status[r] = st
            last[r] = la
            if st < 10:
                _run_metrics(fp[r], ip[r], ship[r], log, la, metrics[r], scratch)

    return batch


if NUMBA_AVAILABLE:
    _run_one = _jit(_make_run_one(_FINGERPRINT))
    _run_metrics = _jit(_make_run_metrics(_FINGERPRINT))
    _payload_positions = _jit(_make_payload_positions(_FINGERPRINT))
    _batch = njit(cache=True, parallel=True, nogil=True, error_model="numpy")(
        _make_batch(_FINGERPRINT)
    )


# --------------------------------------------------------------------------------------
# Preparation (numpy, outside the kernel)
# --------------------------------------------------------------------------------------

_PLANAR = True
"""Use the planar closed form when the run stays planar (tests switch it off)."""

_SHIP_ROWS = ("heave_ddot", "roll", "roll_dot", "roll_ddot", "pitch", "pitch_dot", "pitch_ddot")


@dataclasses.dataclass(frozen=True)
class _ControllerConstants:
    """What the kernel needs of a `SlidingModeController`, read from a real one."""

    fp: dict[str, float]
    ip: dict[str, int]
    fz: np.ndarray
    kal: np.ndarray


@dataclasses.dataclass
class _Prepared:
    """One scenario, ready for the kernel."""

    scenario: Scenario
    fp: np.ndarray
    ip: np.ndarray
    fz: np.ndarray
    kal: np.ndarray
    ship: np.ndarray
    meas: np.ndarray
    pitch: np.ndarray
    heave: np.ndarray
    n: int
    n_sub: int
    ts: float
    dt: float


@functools.lru_cache(maxsize=16)
def _grid(size: int, dt: float) -> np.ndarray:
    """The reference's half-step grid ``np.arange(size) * (0.5 * dt)`` [s] (read-only)."""
    t = np.arange(size) * (0.5 * dt)
    t.flags.writeable = False
    return t


@functools.lru_cache(maxsize=16)
def _sample_index(n: int, n_sub: int) -> np.ndarray:
    """Grid index of every control instant (read-only)."""
    idx = 2 * n_sub * np.arange(n + 1)
    idx.flags.writeable = False
    return idx


def _fill_ship(motion: Any, t_half: np.ndarray, ship: np.ndarray) -> Any:
    """Write the kernel rows of ``motion.kinematics(t_half)`` into ``ship`` (7, grid).

    Returns the heave on the grid (an array or a scalar). `StillShip` and `HarmonicRoll`
    are evaluated in place with the operands and order of their ``kinematics`` (numpy's
    float64 sin/cos are the C library's, which the kernel calls too; no temporaries, whose
    page faults would dominate); every other motion goes through its own ``kinematics``.
    """
    kind = type(motion)
    if kind is StillShip:
        ship[...] = 0.0
        return 0.0
    if kind is HarmonicRoll:
        _harmonic_grid(t_half.size, t_half[1] - t_half[0] if t_half.size > 1 else 0.0,
                       motion.amplitude, motion.frequency, motion.phase, ship)
        return 0.0
    kin = motion.kinematics(t_half)
    for row, name in enumerate(_SHIP_ROWS):
        ship[row] = np.broadcast_to(getattr(kin, name), t_half.shape)
    return kin.heave


def _fuzzy_tables(scheduler: Any) -> np.ndarray | None:
    """Pack a strong-partition `FuzzyGainScheduler` for `_fuzzy_gain` (None if not fast)."""
    if not scheduler.is_fast:
        return None
    _, _, cs0, hs0 = scheduler._in[0]
    _, _, cs1, hs1 = scheduler._in[1]
    n0, n1, n_out = len(cs0), len(cs1), scheduler._n_out
    if min(n0, n1, n_out) < 2 or n_out + 1 > 16 or scheduler._n2 != n1:
        return None
    packed = [n0, n1, n_out, *cs0, *hs0, *cs1, *hs1, *scheduler._d, *scheduler._dh,
              *scheduler._table]  # fmt: skip
    return np.asarray(packed, dtype=float)


@functools.lru_cache(maxsize=256)
def _controller_constants(scenario_key: tuple) -> _ControllerConstants | None:
    """Constants of the scenario's controller, built exactly as `sim.build_controller`."""
    params, nominal, estimator = scenario_key
    ctl = SlidingModeController(params, nominal, 0.0, estimator)
    if ctl.scheduler is not None:
        fz = _fuzzy_tables(ctl.scheduler)
        if fz is None:
            return None
    else:
        fz = np.zeros(3)
    kf = ctl.estimator
    kal = np.stack(
        [kf.A, kf._a_pred, kf.Q, np.diag(kf.params.initial_covariance)]
    ).astype(float)
    crane = nominal.crane
    fp = {
        "h_nom": crane.crane_height, "l_nom": nominal.rope_length,
        "mt_nom": crane.trolley_mass, "mp_nom": crane.payload_mass, "g_nom": crane.gravity,
        "x_nom": crane.gantry_position, "k1": params.k1, "k2": params.k2,
        "K": params.switching_gain, "eps": params.boundary_layer,
        "lam": params.saturation_width, "alpha_v": ctl.processor._alpha,
        "alpha_s": ctl._alpha_s, "kf_r": kf.r, "ts_ctl": ctl.sample_period,
        "t0_nom": crane.payload_mass + crane.trolley_mass,
        "t11_nom": nominal.rope_length * crane.payload_mass,
        "t17_nom": nominal.rope_length**2 * crane.payload_mass,
        "t38_nom": crane.gravity * (nominal.rope_length * crane.payload_mass),
    }  # fmt: skip
    ip = {
        "fuzzy": int(ctl.scheduler is not None),
        "sat": int(params.switching is Switching.SATURATION),
        "comp": int(ctl.processor.roll_compensation),
    }
    return _ControllerConstants(fp=fp, ip=ip, fz=fz, kal=kal)


def _field_check(obj: Any) -> str | None:
    known = _KNOWN_FIELDS.get(type(obj))
    if known is None:
        return f"{type(obj).__name__} is not a configuration class the fast path knows"
    names = frozenset(f.name for f in dataclasses.fields(obj))
    if names != known:
        extra = sorted(names ^ known)
        return f"{type(obj).__name__} has fields the fast path does not know: {extra}"
    return None


@functools.lru_cache(maxsize=256)
def _named_controller_fields(
    name: str, params: Any, nominal: NominalModel, target: float, estimator: Any
) -> tuple[Any, NominalModel, Any] | None:
    """(params, nominal, estimator) of the `seacrane.study.compare` controller ``name`` when it is
    a plain SMC/FSMC for these scenario fields, else None (cached: building a controller
    costs more than a run)."""
    from seacrane.study.compare import make_controller

    probe = _ProbeScenario(params, nominal, target, estimator)
    try:
        ctl = make_controller(name, probe)  # type: ignore[arg-type]
    except AttributeError:  # the factory needs more of the scenario: reference path
        return None
    if type(ctl) is not SlidingModeController or ctl.target_payload_y != target:
        return None
    return ctl.params, ctl.nominal, ctl.estimator.params


@dataclasses.dataclass(frozen=True)
class _ProbeScenario:
    """The scenario fields a `seacrane.study.compare` controller factory reads."""

    controller: Any
    nominal: NominalModel
    target_payload_y: float
    estimator: Any


def _as_scenario_controller(scenario: Scenario, controller: Any) -> Scenario | None:
    """The scenario whose own controller equals ``controller``, or None if there is none.

    ``controller`` may be a name of `seacrane.study.compare.CONTROLLERS` or a controller object.
    Only a plain `SlidingModeController` with the Table-1 scheduler its parameters imply and
    the scenario's target is taken (the SMC/FSMC variants); anything else is None.
    """
    if controller is None:
        return scenario
    if isinstance(controller, str):
        fields = _named_controller_fields(controller, scenario.controller, scenario.nominal,
                                          float(scenario.target_payload_y),
                                          scenario.estimator)  # fmt: skip
        if fields is None:
            return None
        params, nominal, estimator = fields
        try:
            return dataclasses.replace(scenario, controller=params, nominal=nominal,
                                       estimator=estimator)  # fmt: skip
        except Exception:  # noqa: BLE001 - any inconsistency: the reference path decides
            return None
    if type(controller) is not SlidingModeController:
        return None
    if controller.target_payload_y != float(scenario.target_payload_y):
        return None
    try:
        sc = dataclasses.replace(
            scenario, controller=controller.params, nominal=controller.nominal,
            estimator=controller.estimator.params,
        )  # fmt: skip
    except Exception:  # noqa: BLE001 - any inconsistency: let the reference path decide
        return None
    const = _controller_constants(_key(sc))
    if const is None:
        return None
    sch = controller.scheduler
    if (sch is None) != (const.ip["fuzzy"] == 0):
        return None
    if sch is not None:
        fz = _fuzzy_tables(sch)
        if fz is None or fz.shape != const.fz.shape or not np.array_equal(fz, const.fz):
            return None
    return sc


def unsupported_reason(scenario: Scenario, controller: Any = None) -> str | None:
    """Why `simulate_fast` would run the reference path for this input, or None.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    controller : object or str, optional
        A controller (or a `seacrane.study.compare.CONTROLLERS` name) given instead of the
        scenario's own: the SMC/FSMC variants run on the kernel, the baselines do not.

    Returns
    -------
    str or None
        A one-line reason, or None when the compiled kernel reproduces the reference.
    """
    if not NUMBA_AVAILABLE:
        return "numba is not importable"
    if controller is not None:
        sc = _as_scenario_controller(scenario, controller)
        if sc is None:
            return "the controller is not a plain SMC/FSMC (baselines run on the reference path)"
        scenario = sc
    objs: list[Any] = [scenario, scenario.simulation, scenario.crane, scenario.nominal,
                       scenario.nominal.crane, scenario.sensors]  # fmt: skip
    if scenario.rig is not None:
        rig = scenario.rig
        objs += [rig, rig.drive, rig.encoders, rig.imu]
    for obj in objs:
        reason = _field_check(obj)
        if reason:
            return reason
    if _controller_constants(_key(scenario)) is None:
        return "the fuzzy variables are not strong partitions"
    return None


def supports(scenario: Scenario, controller: Any = None) -> bool:
    """True when `simulate_fast` runs the compiled kernel for this input."""
    return unsupported_reason(scenario, controller) is None


def _key(scenario: Scenario) -> tuple:
    return (scenario.controller, scenario.nominal, scenario.estimator)


def _prepare(
    scenario: Scenario, ship_out: np.ndarray | None = None, meas_out: np.ndarray | None = None,
    *, defer_harmonic: bool = False,
) -> _Prepared | None:
    """Arrays for the kernel, computed as `sim.simulate` computes them (None: fall back).

    ``ship_out`` (7, >= grid) and ``meas_out`` (>= samples + 1), when given, receive the
    ship kinematics and the roll measurements in place (the batch's chunk buffers). With
    ``defer_harmonic`` a `HarmonicRoll` is only evaluated at the samples here; the batch
    kernel fills its grid rows (`_harmonic_grid`, in parallel).
    """
    const = _controller_constants(_key(scenario))
    if const is None:  # pragma: no cover - caught by unsupported_reason
        return None
    sim = scenario.simulation
    crane = scenario.crane
    ts, n_sub, n = sim.control_period, sim.substeps, sim.samples
    dt = ts / n_sub
    t_half = _grid(2 * n * n_sub + 1, dt)
    ship = np.empty((7, t_half.size)) if ship_out is None else ship_out[:, : t_half.size]
    idx = _sample_index(n, n_sub)
    harmonic = defer_harmonic and type(scenario.ship) is HarmonicRoll
    if harmonic:  # HarmonicRoll.kinematics at the samples only (same operations)
        motion = scenario.ship
        roll = motion.amplitude * np.sin(motion.frequency * t_half[idx] + motion.phase)
        pitch = heave = np.zeros(n + 1)
    else:
        heave_grid = _fill_ship(scenario.ship, t_half, ship)
        roll = ship[1, idx]
        pitch = ship[4, idx]
        heave = np.broadcast_to(heave_grid, t_half.shape)[idx]
    moving = (roll != 0.0) | (pitch != 0.0) | (heave != 0.0)
    first_move = int(np.argmax(moving)) if moving.any() else n + 1

    rig = scenario.rig
    fp = dict.fromkeys(_FP, 0.0)
    fp.update(const.fp)
    fp.update(
        m_t=crane.trolley_mass, m_p=crane.payload_mass, g=crane.gravity,
        h=crane.crane_height, x_g=crane.gantry_position, rope=scenario.rope_length, ts=ts,
        dt=dt, y_target=float(scenario.target_payload_y), y0=sim.initial_trolley_y,
        th0=sim.initial_sway_theta, de0=sim.initial_sway_delta,
        band_start=scenario.band_start, v_s=1.0,
    )  # fmt: skip
    # constant factors of the generated model (computed as the reference computes them)
    rope, m_p = scenario.rope_length, crane.payload_mass
    fp.update(t0=m_p + crane.trolley_mass, t11=rope * m_p, t17=rope**2 * m_p,
              t38=crane.gravity * (rope * m_p))  # fmt: skip
    ip = dict.fromkeys(_IP, 0)
    ip.update(const.ip)
    planar = (
        _PLANAR
        and sim.initial_sway_delta == 0.0
        and (harmonic or not (np.any(ship[4] != 0.0) or np.any(ship[5] != 0.0)
                              or np.any(ship[6] != 0.0)))
    )  # fmt: skip
    if harmonic:
        motion = scenario.ship
        fp.update(ship_a=motion.amplitude, ship_w=motion.frequency, ship_phase=motion.phase)
        ip["ship_kind"] = 1
    ip.update(n=n, n_sub=n_sub, first_move=first_move, planar=int(planar))
    if sim.force_limit is not None:
        fp["limit"] = sim.force_limit
        ip["has_limit"] = 1
    # the roll sensor's draws: one per sample, from its own stream (sensors / rig)
    if rig is None:
        std = scenario.sensors.roll_noise_std
        if std == 0.0:
            meas = roll.copy()
        else:
            rng = random_streams(scenario.seed)["roll_sensor"]
            meas = roll + std * rng.standard_normal(n + 1)
    else:
        imu = ImuRollSensor(rig.imu, 1.0 / ts, random_streams(scenario.seed)["roll_sensor"])
        noisy = roll + rig.imu.bias + imu.sigma * imu.rng.standard_normal(n + 1)
        q = rig.imu.quantisation
        if q != 0.0:
            with np.errstate(all="ignore"):
                ratio = noisy / q
            if not np.all(np.isfinite(ratio)):
                return None  # the reference's round() raises
            meas = np.rint(ratio) * q
        else:
            meas = noisy
        drive = rig.drive
        fp.update(
            res_y=rig.encoders.trolley_resolution, res_rel=rig.encoders.rope_angle_resolution,
            fpv=drive.force_per_volt, bemf=drive.back_emf_damping,
            visc=drive.viscous_friction, coul=drive.coulomb_friction,
            v_s=drive.friction_velocity, v_lim=drive.voltage_limit,
            emf_c=drive.torque_constant * drive.gear_ratio, pulley_r=drive.pulley_radius,
        )  # fmt: skip
        ip.update(has_drive=1, delay=rig.delay_samples)
    if meas_out is not None:
        meas_out[: n + 1] = meas
        meas = meas_out[: n + 1]
    return _Prepared(
        scenario=scenario,
        fp=np.array([fp[k] for k in _FP], dtype=float),
        ip=np.array([ip[k] for k in _IP], dtype=np.int64),
        fz=const.fz,
        kal=const.kal,
        ship=ship,
        meas=meas,
        pitch=pitch,
        heave=np.array(heave, dtype=float),
        n=n,
        n_sub=n_sub,
        ts=ts,
        dt=dt,
    )


def _message(status: int, last: int, ts: float, state: np.ndarray) -> tuple[str, str]:
    """The reference's status and message for a kernel status code."""
    if status == _OK:
        return "ok", ""
    if status == _BAD_FORCE:
        return "diverged", f"controller produced a non-finite force at t={last * ts:.4g} s"
    if status == _BAD_STATE:
        return "diverged", (
            f"state became non-finite between t={last * ts:.4g} s and {(last + 1) * ts:.4g} s"
        )
    return "diverged", (
        f"sway left (-pi/2, pi/2) rad by t={(last + 1) * ts:.4g} s "
        f"(theta={state[1]:.3g}, delta={state[2]:.3g} rad)"
    )


def _result(p: _Prepared, log: np.ndarray, status: int, last: int, state: np.ndarray
            ) -> SimulationResult:  # fmt: skip
    """A `SimulationResult` with the reference's signals, in the reference's order."""
    sc = p.scenario
    count = last + 1
    drive = sc.rig is not None
    signals: dict[str, np.ndarray] = {"time": np.arange(count) * p.ts}
    for row, name in enumerate(_NAMES):
        if name != "voltage" or drive:
            signals[name] = log[row, :count].copy()
    signals["ship_roll"] = p.ship[1, 2 * p.n_sub * np.arange(count)]
    signals["ship_pitch"] = p.pitch[:count].copy()
    signals["ship_heave"] = p.heave[:count].copy()
    signals["rope_length"] = np.full(count, sc.rope_length)
    pos = np.empty((3, count))
    _payload_positions(
        signals["trolley_y"], signals["sway_theta"], signals["sway_delta"],
        signals["ship_roll"], signals["ship_pitch"], signals["ship_heave"],
        float(sc.rope_length), sc.crane.crane_height, sc.crane.gantry_position, pos,
    )  # fmt: skip
    signals["payload_x"] = pos[0]
    signals["payload_y"] = pos[1]
    signals["payload_z"] = pos[2]
    text_status, message = _message(status, last, p.ts, state)
    return SimulationResult(
        scenario_id=sc.id,
        signals=signals,
        target_payload_y=sc.target_payload_y,
        status=text_status,
        message=message,
        meta={
            "seed": sc.seed,
            "control_period_s": p.ts,
            "integrator_step_s": p.dt,
            "duration_s": sc.simulation.duration,
            "band_start_s": sc.band_start,
            "seacrane_version": __version__,
        },
    )


# --------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------


def _controller_object(scenario: Scenario, controller: Any) -> Any:
    if isinstance(controller, str):
        from seacrane.study.compare import make_controller

        return make_controller(controller, scenario)
    return controller


_TLS = threading.local()


def _thread_ship_buffer(size: int) -> np.ndarray:
    """A C-contiguous (7, size) scratch array of this thread for the ship rows (the
    first-touch page faults of a fresh 1 MB array cost more than the run itself)."""
    buf = getattr(_TLS, "ship", None)
    if buf is None or buf.size < 7 * size:
        buf = np.zeros(7 * size)
        _TLS.ship = buf
    return buf[: 7 * size].reshape(7, size)


def _reference_path(scenario: Scenario, controller: Any = None) -> SimulationResult:
    from seacrane.loop.sim import simulate

    return simulate(scenario, controller)


def simulate_fast(scenario: Scenario, controller: Any = None) -> SimulationResult:
    """Run one scenario through the compiled closed loop (same result as `sim.simulate`).

    Parameters
    ----------
    scenario : Scenario
        The validated scenario.
    controller : object or str, optional
        A controller to use instead of the scenario's own, or its name in
        `seacrane.study.compare.CONTROLLERS`: a plain `SlidingModeController` (fsmc, smc,
        smc-sign, bl-smc) runs on the kernel, a `seacrane.control.baselines` controller on the
        reference path.

    Returns
    -------
    SimulationResult
        The signals, status, message and metadata of ``sim.simulate(scenario, controller)``
        (to round-off: every metric agrees to 1e-9 relative).
    """
    reason = unsupported_reason(scenario, controller)
    if reason is not None:
        if not NUMBA_AVAILABLE:
            _warn_no_numba()
        return _reference_path(scenario, _controller_object(scenario, controller))
    scenario = _as_scenario_controller(scenario, controller)
    sim = scenario.simulation
    p = _prepare(scenario, _thread_ship_buffer(2 * sim.samples * sim.substeps + 1))
    if p is None:
        return _reference_path(scenario)
    log = np.empty((_N_LOG, p.n + 1))
    state = np.empty(6)
    w = np.empty(int(p.fz[2]) + 1)
    status, last = _run_one(p.fp, p.ip, p.fz, p.kal, p.ship, p.meas, log, state, w)
    if status >= _FALLBACK:
        return _reference_path(scenario)
    return _result(p, log, int(status), int(last), state)


def simulate_batch(
    scenarios: Iterable[Scenario],
    controller: str | None = None,
    *,
    traces: bool = False,
    workers: int | None = None,
    chunk_size: int | None = None,
    memory_budget: int = 16 * 2**20,
) -> list[dict[str, float]] | list[SimulationResult]:
    """Run many scenarios in parallel; return their metrics (or full results).

    The runs are prepared in chunks (ship kinematics and sensor draws in numpy, as the
    reference computes them) and each chunk is integrated by one parallel kernel (numba
    ``prange`` over the runs, GIL released) while the next chunk is being prepared. Memory
    is bounded by two chunk buffers; without traces only the metrics of each run are kept.

    Parameters
    ----------
    scenarios : iterable of Scenario
        The runs; they may differ in every parameter, seed, ship motion and duration.
    controller : str, optional
        A `seacrane.study.compare.CONTROLLERS` name to run instead of each scenario's own
        controller (paired comparisons); baselines run on the reference path.
    traces : bool
        False (default): return ``compute_all``-style metrics per run. True: return the
        full `SimulationResult` of every run.
    workers : int, optional
        Threads for the kernel (default: numba's default, i.e. all cores).
    chunk_size : int, optional
        Runs per kernel call (default: as many as fit in ``memory_budget``, 8 to 512).
    memory_budget : int
        Bytes of one chunk's input (and trace) buffers the default chunk size aims at [B].

    Returns
    -------
    list of dict or list of SimulationResult
        In the order of ``scenarios``: ``{metric: value}`` with the keys of
        `seacrane.loop.metrics.METRICS` (NaN where a metric does not apply), or the results.
        Runs the kernel cannot take (see `unsupported_reason`) are run on the reference
        path and give the same numbers.
    """
    items = list(scenarios)
    out: list[Any] = [None] * len(items)
    fast: list[int] = []
    for i, sc in enumerate(items):
        if unsupported_reason(sc, controller) is None:
            items[i] = _as_scenario_controller(sc, controller)
            fast.append(i)
        else:
            if not NUMBA_AVAILABLE:
                _warn_no_numba()
            r = _reference_path(sc, _controller_object(sc, controller))
            out[i] = r if traces else compute_all(r)
    if not fast:
        return out
    threads = numba.config.NUMBA_NUM_THREADS if workers is None else int(workers)
    threads = max(1, min(threads, numba.config.NUMBA_NUM_THREADS))
    _run_fast(items, fast, out, traces, chunk_size, memory_budget, threads)
    return out


class _ChunkBuffers:
    """Input, output and (optionally) trace arrays of one chunk, reused across chunks."""

    def __init__(self, cap: int, h: int, n: int, f: int, traces: bool) -> None:
        self.fp = np.zeros((cap, len(_FP)))
        self.ip = np.zeros((cap, len(_IP)), dtype=np.int64)
        self.fz = np.zeros((cap, f))
        self.kal = np.zeros((cap, 4, 3, 3))
        self.ship = np.zeros((cap, 7, h))
        self.meas = np.zeros((cap, n))
        self.logs = np.empty((cap, _N_LOG, n)) if traces else np.empty((1, 1, 1))
        self.status = np.zeros(cap, dtype=np.int64)
        self.last = np.zeros(cap, dtype=np.int64)
        self.xfinal = np.zeros((cap, 6))
        self.metrics = np.zeros((cap, _N_METRICS))
        self.runs: list[tuple[int, _Prepared | None]] = []

    def fill(self, slot: int, sc: Scenario) -> _Prepared | None:
        """Prepare ``sc`` into row ``slot``; None (an empty kernel run) to fall back."""
        p = _prepare(sc, self.ship[slot], self.meas[slot], defer_harmonic=True)
        if p is not None:
            self.fp[slot] = p.fp
            self.ip[slot] = p.ip
            self.fz[slot] = 0.0
            self.fz[slot, : p.fz.size] = p.fz
            self.kal[slot] = p.kal
        else:
            self.ip[slot] = 0
            self.fz[slot] = 0.0
        return p

    def launch(self, m: int, traces: bool, threads: int) -> None:
        """Run the parallel kernel with ``threads`` threads on the prepared rows among the
        first ``m`` (releases the GIL). numba's thread count is per launching thread, so
        it is set here, in the pool thread."""
        numba.set_num_threads(threads)
        rows = np.array([r for r, (_, p) in enumerate(self.runs[:m]) if p is not None],
                        dtype=np.int64)  # fmt: skip
        if rows.size == 0:
            return
        _batch(
            self.fp[:m], self.ip[:m], self.fz[:m], self.kal[:m], self.ship[:m],
            self.meas[:m], self.logs[:m] if traces else self.logs, traces, self.status[:m],
            self.last[:m], self.xfinal[:m], self.metrics[:m], rows,
        )  # fmt: skip

    def collect(self, items: list[Scenario], out: list[Any], traces: bool) -> None:
        """Move this chunk's metrics (or results) into ``out``."""
        for r, (i, p) in enumerate(self.runs):
            if p is None or self.status[r] >= _FALLBACK:
                res = _reference_path(items[i])
                out[i] = res if traces else compute_all(res)
            elif traces:
                out[i] = _result(p, self.logs[r], int(self.status[r]), int(self.last[r]),
                                 self.xfinal[r].copy())  # fmt: skip
            else:
                out[i] = dict(zip(_METRIC_NAMES, self.metrics[r].tolist(), strict=True))
        self.runs = []


def _run_fast(
    items: list[Scenario], fast: list[int], out: list[Any], traces: bool,
    chunk_size: int | None, memory_budget: int, threads: int,
) -> None:  # fmt: skip
    """Chunked, double-buffered batch: prepare chunk k+1 while the kernel runs chunk k."""
    from concurrent.futures import ThreadPoolExecutor

    h = n = f = 1
    for i in fast:
        sim = items[i].simulation
        h = max(h, 2 * sim.samples * sim.substeps + 1)
        n = max(n, sim.samples + 1)
        const = _controller_constants(_key(items[i]))
        f = max(f, const.fz.size if const is not None else 1)
    per_run = 8 * (7 * h + n * (1 + (_N_LOG if traces else 0)))
    if chunk_size is None:  # at least a few runs per thread, within the budget
        cap = min(512, max(8, memory_budget // per_run))
    else:
        cap = chunk_size
    cap = max(1, min(cap, len(fast)))
    buffers = [_ChunkBuffers(cap, h, n, f, traces)]
    if len(fast) > cap:
        buffers.append(_ChunkBuffers(cap, h, n, f, traces))
    with ThreadPoolExecutor(max_workers=1) as pool:
        running = None
        for turn, start in enumerate(range(0, len(fast), cap)):
            buf = buffers[turn % len(buffers)]
            chunk = fast[start : start + cap]
            buf.runs = [(i, buf.fill(slot, items[i])) for slot, i in enumerate(chunk)]
            if running is not None:
                future, prev = running
                future.result()
                prev.collect(items, out, traces)
            running = (pool.submit(buf.launch, len(chunk), traces, threads), buf)
        future, prev = running
        future.result()
        prev.collect(items, out, traces)


def warm_up() -> float:
    """Compile (or load from the on-disk cache) every kernel; return the seconds it took."""
    import time

    start = time.perf_counter()
    if NUMBA_AVAILABLE:
        from seacrane.study.scenarios import load_scenario

        sc = load_scenario("fig5").with_simulation(duration=0.05)
        simulate_fast(sc)
        simulate_batch([sc], workers=1)
        simulate_batch([sc], traces=True, workers=1)
    return time.perf_counter() - start
