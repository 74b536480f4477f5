"""Benchmark of the compiled closed loop (`seacrane.loop.simulate`) against its contenders.

One command, all contenders side by side in one process::

    python benchmarks/bench_engine.py           # the full benchmark (a few minutes)
    python benchmarks/bench_engine.py --quick   # smoke mode (shorter runs, smaller batches)

Sections (see docs/performance.md):

* JIT: compilation with an empty numba cache and loading from a warm one, each measured in
  a fresh subprocess; ``seacrane reproduce`` on the fast path with a cold cache.
* (a) the loop interpreted (`simulate(..., engine="interpreted")`: the same source in
  CPython) vs compiled on ``fig5``;
* (b) the same plant and controller (sampled with a zero-order hold: each control period
  is one integration) with a plain Python fixed-step RK4 (the engine's method and step),
  scipy ``solve_ivp`` and python-control ``nlsys`` / ``input_output_response``, at matched
  accuracy: every contender's metric error against a 1e-12 reference (``solve_ivp``
  DOP853, rtol 1e-12) is within 2x of the compiled engine's (the loosest tolerance that
  gets there), and both errors are printed;
* (c) `simulate_batch` over 1 000 and 10 000 fig5 runs with random rope length, payload
  mass and roll amplitude/frequency (metrics only);
* (d) the fuzzy gain like for like: a Python call against a Python call (`FuzzyGainScheduler`,
  i.e. ``fuzzy_gain`` interpreted, against scikit-fuzzy ``ControlSystemSimulation.compute()``),
  and the compiled kernel's figure on its own row;
* (e) cranebench's batched campaign (``run_campaign_batch``) at the same control step
  (10 ms) and integrator step as fig5 (10 ms), beside a compiled seacrane batch, when
  installed.

Every row gives wall and CPU time (CPU of all threads); every ratio is computed from this
one run.

python-control, scikit-fuzzy and cranebench are benchmark dependencies only; a missing one
is reported and skipped. Units: wall time in seconds or milliseconds, throughput in
simulated seconds per wall-clock second (sim-s/s), peak RSS in MiB.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from seacrane.control.measurement import Measurement
from seacrane.loop.config import Scenario
from seacrane.loop.metrics import compute_all
from seacrane.loop.result import SimulationResult
from seacrane.loop.simulate import scenario_controller, simulate, simulate_batch, warm_up
from seacrane.plant.model import accelerations_scalar, payload_position
from seacrane.plant.sensors import RollSensor
from seacrane.plant.ship import HarmonicRoll
from seacrane.seeding import random_streams
from seacrane.study.scenarios import load_scenario

ROWS: list[tuple[str, str, str, str, str, str]] = []
"""(section, contender, wall, CPU, sim-s/s, note) rows of the final table."""


def peak_rss_mib() -> float:
    """Peak resident set size of this process so far [MiB] (Linux: ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "-"
    if seconds < 1e-6:
        return f"{seconds * 1e9:.0f} ns"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.2f} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


def row(section: str, name: str, wall_s: float, sim_s: float | None, note: str = "",
        cpu_s: float = math.nan) -> None:  # fmt: skip
    """Record one table row; ``wall_s``, ``cpu_s`` [s], ``sim_s`` simulated seconds."""
    rate = f"{sim_s / wall_s:,.0f}" if sim_s is not None and wall_s > 0 else "-"
    ROWS.append((section, name, _duration(wall_s), _duration(cpu_s), rate, note))
    print(f"  {name}: {_duration(wall_s)} wall, {_duration(cpu_s)} CPU ({rate} sim-s/s) "
          f"{note}", flush=True)


def best_of(fn: Callable[[], object], repeat: int) -> float:
    """Smallest wall time of ``repeat`` calls [s]."""
    return timed(fn, repeat)[0]


def timed(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """(wall, CPU) of the fastest of ``repeat`` calls [s] (CPU of all threads)."""
    best = (math.inf, math.inf)
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        w = time.perf_counter() - t
        if w < best[0]:
            best = (w, time.process_time() - c)
    return best


COMPARED = ("payload_band_m", "sway_band_rad", "settle_time_s", "peak_sway_rad",
            "rms_sway_rad", "peak_force_N", "control_tv_N")
"""The planar metrics every contender's sampled loop gives (it records no tension, gantry
or hoist signals)."""


def max_rel(a: dict[str, float], b: dict[str, float]) -> float:
    """Largest relative difference of the `COMPARED` metrics of ``a`` and ``b``."""
    worst = 0.0
    for k in COMPARED:
        x, y = a[k], b[k]
        if math.isfinite(x) and math.isfinite(y) and x != 0.0:
            worst = max(worst, abs(x - y) / abs(x))
        elif math.isfinite(x) != math.isfinite(y):
            return math.inf
    return worst


# --------------------------------------------------------------------------------------
# JIT compilation and `seacrane reproduce`
# --------------------------------------------------------------------------------------


def _subprocess_seconds(code: str, cache_dir: str) -> float:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, env=env,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def bench_jit(quick: bool) -> None:
    print("JIT compilation (fresh subprocesses)", flush=True)
    code = ("import time; t = time.perf_counter(); import seacrane.loop.simulate as E; "
            "E.warm_up(); print(time.perf_counter() - t)")
    bare = "import seacrane.loop.simulate"
    with tempfile.TemporaryDirectory() as cache:
        base = _subprocess_seconds(bare, cache)
        cold = _subprocess_seconds(code, cache)
        warm = _subprocess_seconds(code, cache)
        row("JIT", "python + import seacrane.loop.simulate", base, None)
        row("JIT", "import + warm_up, empty numba cache (compile)", cold, None,
            f"compile ≈ {cold - base:.1f} s")
        row("JIT", "import + warm_up, warm cache (load)", warm, None,
            f"load ≈ {warm - base:.2f} s")
        if not quick:
            repro = ("import tempfile, seacrane.study.reproduce as R; "
                     "R.reproduce(tempfile.mkdtemp())")
            with tempfile.TemporaryDirectory() as cache2:
                t_fast = _subprocess_seconds(repro, cache2)
            row("JIT", "reproduce (all built-ins, compiled, empty cache)", t_fast, None,
                "figures and CSVs included")
            ref = ("import tempfile, seacrane.study.reproduce as R; "
                   "R.reproduce(tempfile.mkdtemp(), engine='interpreted')")
            t_ref = _subprocess_seconds(ref, cache)
            row("JIT", "reproduce (all built-ins, interpreted)", t_ref, None)


# --------------------------------------------------------------------------------------
# (a) reference vs fast, one run
# --------------------------------------------------------------------------------------


def bench_single(sc: Scenario, quick: bool) -> tuple[float, float]:
    print(f"(a) one run of {sc.id} ({sc.simulation.duration:g} s simulated)", flush=True)
    dur = sc.simulation.duration
    warm_up()
    t_ref, c_ref = timed(lambda: simulate(sc, engine="interpreted"), 1 if quick else 3)
    t_fast, c_fast = timed(lambda: simulate(sc, engine="compiled"), 20 if quick else 100)
    dev = max_rel(compute_all(simulate(sc, engine="interpreted")),
                  compute_all(simulate(sc, engine="compiled")))
    row("(a)", "simulate, interpreted (same source, CPython)", t_ref, dur, cpu_s=c_ref)
    row("(a)", "simulate, compiled", t_fast, dur,
        f"{t_ref / t_fast:.0f}x faster; metrics agree to {dev:.1e}", cpu_s=c_fast)
    return t_ref, t_fast


# --------------------------------------------------------------------------------------
# (b) the same loop with solve_ivp and python-control
# --------------------------------------------------------------------------------------


def _plant_rhs(sc: Scenario) -> Callable[[float, np.ndarray, float], list[float]]:
    crane, rope, ship = sc.crane, sc.rope_length, sc.ship
    args = (crane.trolley_mass, crane.payload_mass, crane.gravity, crane.crane_height,
            crane.gantry_position)

    def rhs(t: float, x: np.ndarray, force: float) -> list[float]:
        k = ship.kinematics(t)
        a = accelerations_scalar(x[0], x[1], x[2], x[3], x[4], x[5], k.heave_ddot, k.roll,
                                 k.roll_dot, k.roll_ddot, k.pitch, k.pitch_dot, k.pitch_ddot,
                                 rope, 0.0, 0.0, force, *args)
        return [x[3], x[4], x[5], a[0], a[1], a[2]]

    return rhs


def sampled_loop(sc: Scenario, integrate: Callable[[float, float, np.ndarray, float],
                                                   np.ndarray]) -> SimulationResult:
    """`sim.simulate`'s sampled loop (ideal sensors and actuator) with another integrator.

    ``integrate(t0, t1, x0, force) -> x1`` advances the plant over one control period with
    the force held. Only the signals the metrics need are kept.
    """
    sim = sc.simulation
    ts, n = sim.control_period, sim.samples
    ctl = scenario_controller(sc)
    sensor = RollSensor(sc.sensors, random_streams(sc.seed)["roll_sensor"])
    x = np.array([sim.initial_trolley_y, sim.initial_sway_theta, sim.initial_sway_delta,
                  0.0, 0.0, 0.0])
    t = np.arange(n + 1) * ts
    kin = sc.ship.kinematics(t)
    roll = np.broadcast_to(kin.roll, t.shape)
    states = np.empty((n + 1, 6))
    force = np.empty(n + 1)
    command = np.empty(n + 1)
    for k in range(n + 1):
        states[k] = x
        out = ctl.step(Measurement(time=k * ts, trolley_y=x[0],
                                   rope_angle_rel=x[1] - roll[k],
                                   roll=sensor.measure(float(roll[k]))))
        f = out.force
        if sim.force_limit is not None:
            f = min(max(f, -sim.force_limit), sim.force_limit)
        command[k], force[k] = out.force, f
        if k < n:
            x = integrate(k * ts, (k + 1) * ts, x, f)
    pitch = np.broadcast_to(kin.pitch, t.shape)
    heave = np.broadcast_to(kin.heave, t.shape)
    _, py, _ = payload_position(states[:, 0], states[:, 1], states[:, 2], roll, pitch, heave,
                                np.full(n + 1, sc.rope_length), sc.crane)
    signals = {"time": t, "trolley_y": states[:, 0], "sway_theta": states[:, 1],
               "sway_delta": states[:, 2], "ship_roll": np.array(roll),
               "ship_pitch": np.array(pitch), "ship_heave": np.array(heave),
               "payload_y": np.asarray(py), "force": force, "force_command": command}
    return SimulationResult(sc.id, signals, sc.target_payload_y,
                            meta={"band_start_s": sc.band_start})


def solve_ivp_integrator(sc: Scenario, rtol: float, atol: float, one_step: bool = False):
    """``solve_ivp`` RK45 over each control period; ``one_step``: a single step per period
    (``first_step`` = T_s with tolerances that accept it: the engine's step count, for
    matched accuracy where tolerances alone cannot loosen it that far)."""
    from scipy.integrate import solve_ivp

    rhs = _plant_rhs(sc)

    def integrate(t0: float, t1: float, x0: np.ndarray, force: float) -> np.ndarray:
        extra = {"first_step": t1 - t0} if one_step else {}
        sol = solve_ivp(rhs, (t0, t1), x0, method="RK45", rtol=rtol, atol=atol, args=(force,),
                        **extra)
        return sol.y[:, -1]

    return integrate


def control_integrator(sc: Scenario, rtol: float, atol: float):
    import control as ct

    rhs = _plant_rhs(sc)
    plant = ct.nlsys(lambda t, x, u, params: rhs(t, x, float(u[0])), None, inputs=1,
                     outputs=6, states=6, name="crane-on-ship")

    def integrate(t0: float, t1: float, x0: np.ndarray, force: float) -> np.ndarray:
        resp = ct.input_output_response(plant, timepts=np.array([t0, t1]),
                                        inputs=np.array([[force, force]]),
                                        initial_state=x0, solve_ivp_method="RK45",
                                        solve_ivp_kwargs={"rtol": rtol, "atol": atol})
        return np.asarray(resp.states)[:, -1]

    return integrate


def rk4_integrator(sc: Scenario, steps: int):
    """A plain Python fixed-step RK4 (``steps`` steps per control period): the engine's
    method and step, written the obvious way."""
    rhs = _plant_rhs(sc)

    def integrate(t0: float, t1: float, x0: np.ndarray, force: float) -> np.ndarray:
        h = (t1 - t0) / steps
        x, t = np.asarray(x0, dtype=float), t0
        for _ in range(steps):
            k1 = np.asarray(rhs(t, x, force))
            k2 = np.asarray(rhs(t + h / 2, x + h / 2 * k1, force))
            k3 = np.asarray(rhs(t + h / 2, x + h / 2 * k2, force))
            k4 = np.asarray(rhs(t + h, x + h * k3, force))
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += h
        return x

    return integrate


def _reference(sc: Scenario) -> dict[str, float]:
    """Metrics of the sampled loop integrated by DOP853 at rtol 1e-12 (the 1e-12 reference)."""
    from scipy.integrate import solve_ivp

    rhs = _plant_rhs(sc)

    def integrate(t0: float, t1: float, x0: np.ndarray, force: float) -> np.ndarray:
        return solve_ivp(rhs, (t0, t1), x0, method="DOP853", rtol=1e-12, atol=1e-15,
                         args=(force,)).y[:, -1]

    return compute_all(sampled_loop(sc, integrate))


def bench_integrators(sc: Scenario, t_fast: float, quick: bool) -> None:
    print(f"(b) matched accuracy on {sc.id} ({sc.simulation.duration:g} s simulated)",
          flush=True)
    dur = sc.simulation.duration
    exact = _reference(sc)
    (t_eng, c_eng) = timed(lambda: simulate(sc, engine="compiled"), 20)
    err_eng = max(max_rel(exact, compute_all(simulate(sc, engine="compiled"))), 1e-15)
    print(f"  compiled engine (RK4, {sc.simulation.integrator_step * 1e3:g} ms) against the "
          f"1e-12 reference: {err_eng:.2e} (metrics, max rel.)")
    row("(b)", f"seacrane compiled (RK4, {sc.simulation.integrator_step * 1e3:g} ms step)",
        t_eng, dur, f"error {err_eng:.1e}", cpu_s=c_eng)
    steps = sc.simulation.substeps
    t, c = time.perf_counter(), time.process_time()
    res = sampled_loop(sc, rk4_integrator(sc, steps))
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    err = max_rel(exact, compute_all(res))
    row("(b)", "plain Python fixed-step RK4 (same step)", wall, dur,
        f"error {err:.1e} vs engine {err_eng:.1e}; engine {wall / t_eng:.0f}x faster",
        cpu_s=cpu)
    chosen, err_ivp, t_ivp, c_ivp = None, math.inf, math.nan, math.nan
    for rtol in ((1e-3, 1e-4) if quick else (1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6,
                                               1e-6, 1e-7, 1e-8)):
        t, c = time.perf_counter(), time.process_time()
        res = sampled_loop(sc, solve_ivp_integrator(sc, rtol, rtol * 1e-3))
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        err = max_rel(exact, compute_all(res))
        print(f"  solve_ivp RK45 rtol={rtol:g}: {wall:.2f} s, error {err:.2e}", flush=True)
        chosen, err_ivp, t_ivp, c_ivp = rtol, err, wall, cpu
        if err <= 2.0 * err_eng:
            break
    ratio = err_ivp / err_eng
    if 0.5 <= ratio <= 2.0:
        matched = f"matched: {ratio:.2g}x the engine's error"
    elif ratio < 0.5:
        matched = (f"the loosest tolerance tried is already {1 / ratio:.0f}x more accurate "
                   f"than the engine")
    else:
        matched = f"NOT matched: {ratio:.0f}x the engine's error at the tightest tried"
    row("(b)", f"scipy solve_ivp RK45 (rtol={chosen:g}, per ZOH period)", t_ivp, dur,
        f"error {err_ivp:.1e} vs engine {err_eng:.1e} ({matched}); engine "
        f"{t_ivp / t_eng:.0f}x faster", cpu_s=c_ivp)
    if ratio < 0.5:  # the other way round: the engine refined to solve_ivp's accuracy
        for n_sub in (2, 4, 8, 16, 32, 64):
            fine_sc = sc.with_simulation(
                integrator_step=sc.simulation.control_period / n_sub)
            simulate(fine_sc, engine="compiled")
            e_fine = max_rel(exact, compute_all(simulate(fine_sc, engine="compiled")))
            if e_fine <= 2.0 * err_ivp or n_sub == 64:
                w_fine, c_fine = timed(lambda s=fine_sc: simulate(s, engine="compiled"), 10)
                row("(b)", f"seacrane compiled at solve_ivp's accuracy ({n_sub} RK4 steps per "
                    f"period)", w_fine, dur, f"error {e_fine:.1e} vs solve_ivp {err_ivp:.1e} "
                    f"({e_fine / err_ivp:.2g}x); {t_ivp / w_fine:.0f}x faster than it",
                    cpu_s=c_fine)
                break
    if ratio < 0.5:  # tolerances cannot make it as loose as the engine: fix its steps
        t, c = time.perf_counter(), time.process_time()
        res = sampled_loop(sc, solve_ivp_integrator(sc, 1.0, 1.0, one_step=True))
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        err = max_rel(exact, compute_all(res))
        row("(b)", "scipy solve_ivp RK45, one step per control period", wall, dur,
            f"error {err:.1e} vs engine {err_eng:.1e} ({err / err_eng:.2g}x); engine "
            f"{wall / t_eng:.0f}x faster", cpu_s=cpu)
    try:
        import control  # noqa: F401
    except ImportError:
        row("(b)", "python-control nlsys/input_output_response", math.nan, None,
            "skipped: python-control not installed (pip install control)")
        return
    t, c = time.perf_counter(), time.process_time()
    res = sampled_loop(sc, control_integrator(sc, chosen, chosen * 1e-3))
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    err = max_rel(exact, compute_all(res))
    row("(b)", f"python-control nlsys + input_output_response (rtol={chosen:g})", wall, dur,
        f"error {err:.1e} vs engine {err_eng:.1e}; engine {wall / t_eng:.0f}x faster",
        cpu_s=cpu)


# --------------------------------------------------------------------------------------
# (c) batches
# --------------------------------------------------------------------------------------


def random_fig5(n: int, seed: int = 7) -> list[Scenario]:
    """fig5 with rope length 0.5-0.9 m, payload 0.5-2 kg, roll 0.01-0.03 rad at 0.8-1.6
    rad/s, one seed per run."""
    base = load_scenario("fig5")
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        out.append(dataclasses.replace(
            base, id=f"fig5-r{i}", seed=i, rope_length=float(rng.uniform(0.5, 0.9)),
            crane=dataclasses.replace(base.crane, payload_mass=float(rng.uniform(0.5, 2.0))),
            ship=HarmonicRoll(amplitude=float(rng.uniform(0.01, 0.03)),
                              frequency=float(rng.uniform(0.8, 1.6))),
        ))
    return out


def bench_batch(quick: bool) -> None:
    sizes = (100, 1000) if quick else (1000, 10000)
    print(f"(c) batches of fig5 variations: {sizes}", flush=True)
    simulate_batch(random_fig5(8))
    for n in sizes:
        scs = random_fig5(n)
        sim_s = sum(s.simulation.duration for s in scs)
        t, c = time.perf_counter(), time.process_time()
        metrics = simulate_batch(scs)
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        ok = sum(math.isfinite(m["peak_sway_rad"]) for m in metrics)
        row("(c)", f"simulate_batch, {n} runs, all cores", wall, sim_s,
            f"{ok}/{n} finite; CPU {cpu / n * 1e3:.2f} ms/run (all threads) = "
            f"{sim_s / cpu:,.0f} sim-s per CPU-s; peak RSS {peak_rss_mib():.0f} MiB",
            cpu_s=cpu)
        if n == sizes[0]:
            t, c = time.perf_counter(), time.process_time()
            simulate_batch(scs, workers=1)
            wall1, cpu1 = time.perf_counter() - t, time.process_time() - c
            row("(c)", f"simulate_batch, {n} runs, 1 thread", wall1, sim_s,
                f"threads give {wall1 / wall:.2f}x", cpu_s=cpu1)
    n_ref = 3 if quick else 10
    scs = random_fig5(n_ref)
    t, c = time.perf_counter(), time.process_time()
    for sc in scs:
        compute_all(simulate(sc, engine="interpreted"))
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    row("(c)", f"interpreted simulate, {n_ref} runs, one core", wall,
        sum(s.simulation.duration for s in scs), cpu_s=cpu)


# --------------------------------------------------------------------------------------
# (d) the fuzzy engine vs scikit-fuzzy
# --------------------------------------------------------------------------------------


def bench_fuzzy(quick: bool) -> None:
    import numba

    from seacrane.control.fuzzy import FuzzyGainScheduler, fuzzy_gain, table1_gain_system

    print("(d) fuzzy gain k̂(s, ṡ) of Table 1", flush=True)
    system = table1_gain_system()
    sch = FuzzyGainScheduler(system)
    fz = sch.packed
    rng = np.random.default_rng(3)
    m = 20000 if quick else 200000
    s = rng.uniform(-0.35, 0.35, m)
    sd = rng.uniform(-2.2, 2.2, m)
    gain_fn = fuzzy_gain

    @numba.njit(cache=False)
    def many(s, sd, fz, out):  # pragma: no cover - compiled
        w = np.empty(int(fz[2]) + 1)
        for i in range(s.size):
            out[i] = gain_fn(s[i], sd[i], fz, 0, w, 0)

    out = np.empty(m)
    many(s[:10], sd[:10], fz, out[:10])
    t_kernel = best_of(lambda: many(s, sd, fz, out), 5) / m
    k = 2000 if quick else 20000
    t_sched = best_of(lambda: [sch(a, b) for a, b in zip(s[:k].tolist(), sd[:k].tolist(),
                                                          strict=True)], 3) / k
    k2 = 300 if quick else 2000
    exact = [system.evaluate(a, b) for a, b in zip(s[:k2], sd[:k2], strict=True)]
    t_exact = best_of(lambda: [system.evaluate(a, b) for a, b in zip(s[:200], sd[:200],
                                                                      strict=True)], 1) / 200
    dev = float(np.max(np.abs(out[:k2] - exact) / np.abs(exact)))
    row("(d)", "compiled fuzzy_gain kernel, per evaluation (on its own: not a Python call)",
        t_kernel, None, f"max rel. deviation from the exact centroid {dev:.1e}")
    row("(d)", "FuzzyGainScheduler (fuzzy_gain interpreted: a Python call), per evaluation",
        t_sched, None, f"{t_sched / t_kernel:.0f}x the compiled kernel")
    row("(d)", "MamdaniSystem.evaluate (general exact), per evaluation", t_exact, None)
    try:
        import skfuzzy
        from skfuzzy import control as ctrl
    except ImportError:
        row("(d)", "scikit-fuzzy compute()", math.nan, None, "skipped: not installed")
        return
    k3 = 50 if quick else 300
    for label, (ns, nsd, ng) in (("fine universes 6001/4001/20001 pts", (6001, 4001, 20001)),
                                  ("coarse universes 61/41/301 pts", (61, 41, 301))):
        s_ant = ctrl.Antecedent(np.linspace(-0.3, 0.3, ns), "s")
        sd_ant = ctrl.Antecedent(np.linspace(-2.0, 2.0, nsd), "s_dot")
        g = ctrl.Consequent(np.linspace(10.0, 40.0, ng), "gain", defuzzify_method="centroid")
        for var, fv in ((s_ant, system.inputs[0]), (sd_ant, system.inputs[1]),
                        (g, system.output)):
            for st in fv.sets:
                var[st.label] = skfuzzy.trimf(var.universe, [st.a, st.b, st.c])
        rules = [ctrl.Rule(s_ant[a] & sd_ant[b], g[c]) for (a, b), c in system.rules.items()]
        sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)
        vals = []
        t = time.perf_counter()
        for a, b in zip(np.clip(s[:k3], -0.3, 0.3), np.clip(sd[:k3], -2.0, 2.0), strict=True):
            sim.input["s"] = float(a)
            sim.input["s_dot"] = float(b)
            sim.compute()
            vals.append(sim.output["gain"])
        t_sk = (time.perf_counter() - t) / k3
        dev_sk = float(np.max(np.abs(np.array(vals) - out[:k3]) / out[:k3]))
        row("(d)", f"scikit-fuzzy compute() (a Python call), {label}, per evaluation", t_sk,
            None, f"Python call vs Python call: FuzzyGainScheduler {t_sk / t_sched:,.0f}x "
            f"faster; skfuzzy deviation from the exact centroid {dev_sk:.1e}")


# --------------------------------------------------------------------------------------
# (e) cranebench
# --------------------------------------------------------------------------------------


def bench_cranebench(quick: bool) -> None:
    print("(e) cranebench batched campaign", flush=True)
    try:
        from cranebench.batch import run_campaign_batch
        from cranebench.controllers import BASELINES
        from cranebench.runner import Campaign
        from cranebench.uncertainty import lhs_design
    except ImportError:
        row("(e)", "cranebench run_campaign_batch", math.nan, None,
            "skipped: cranebench not installed (pip install cranebench)")
        return
    n = 20 if quick else 100
    camp = Campaign(plant="planar", wind="kaimal", controllers={"SMC": BASELINES["SMC"]()},
                    dt=0.01, control_dt=0.01)
    design = lhs_design(n=n, seed=20260729)
    t, c = time.perf_counter(), time.process_time()
    run_campaign_batch(camp, design, progress=False)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    sim = n * camp.manoeuvre.t_total
    row("(e)", f"cranebench run_campaign_batch, planar + Kaimal wind, SMC, {n} runs, "
        f"10 ms control and integrator step", wall, sim,
        f"numpy-vectorised RK4 over the ensemble; {sim / cpu:,.0f} sim-s per CPU-s",
        cpu_s=cpu)
    scs = random_fig5(n)
    simulate_batch(scs[:4])
    t, c = time.perf_counter(), time.process_time()
    simulate_batch(scs, workers=1)
    wall_s, cpu_s = time.perf_counter() - t, time.process_time() - c
    sim_s = sum(x.simulation.duration for x in scs)
    row("(e)", f"seacrane simulate_batch, fig5 variations, FSMC, {n} runs, 10 ms steps, "
        f"1 thread", wall_s, sim_s,
        f"{sim_s / cpu_s:,.0f} sim-s per CPU-s: {(sim_s / cpu_s) / (sim / cpu):.1f}x "
        f"cranebench's (different cranes and disturbances: a throughput comparison only)",
        cpu_s=cpu_s)


# --------------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smoke mode: short and small")
    ap.add_argument("--json", type=Path, help="also write the rows as JSON here")
    ap.add_argument("--sections", default="jit,a,b,c,d,e",
                    help="comma-separated subset of jit,a,b,c,d,e (default: all)")
    args = ap.parse_args(argv)
    import numba

    print(f"seacrane engine benchmark ({'quick' if args.quick else 'full'}); python "
          f"{platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, "
          f"{os.cpu_count()} cores, numba threads {numba.get_num_threads()}, "
          f"load average {os.getloadavg()[0]:.2f}", flush=True)
    from seacrane.jit import NUMBA_AVAILABLE

    if not NUMBA_AVAILABLE:
        print("numba is not importable: nothing to benchmark")
        return 1
    want = set(args.sections.split(","))
    if "jit" in want:
        bench_jit(args.quick)
    sc = load_scenario("fig5")
    if args.quick:
        sc = sc.with_simulation(duration=6.0)
    warm_up()
    t_fast = best_of(lambda: simulate(sc, engine="compiled"), 20)
    if "a" in want:
        _, t_fast = bench_single(sc, args.quick)
    if "b" in want:
        short = sc if not args.quick else sc.with_simulation(duration=2.0)
        bench_integrators(short, t_fast * short.simulation.duration / sc.simulation.duration,
                          args.quick)
    if "c" in want:
        bench_batch(args.quick)
    if "d" in want:
        bench_fuzzy(args.quick)
    if "e" in want:
        bench_cranebench(args.quick)
    print()
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True, cwd=Path(__file__).resolve().parents[1],
                          check=False).stdout.strip() or "unknown"  # fmt: skip
    print(f"commit {head}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    print("| section | contender | wall | CPU | sim-s/s | note |")
    print("|---|---|---|---|---|---|")
    for r in ROWS:
        print("| " + " | ".join(r) + " |")
    print(f"\npeak RSS of the benchmark process: {peak_rss_mib():.0f} MiB; "
          f"load average at the end {os.getloadavg()[0]:.2f}")
    if args.json:
        args.json.write_text(json.dumps(ROWS, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
