"""Benchmark of the compiled closed loop (`seacrane.loop.simulate`) against its contenders.

One command, all contenders side by side in one process::

    python benchmarks/bench_engine.py           # the full benchmark (a few minutes)
    python benchmarks/bench_engine.py --quick   # smoke mode (shorter runs, smaller batches)

Sections (see docs/performance.md):

* JIT: compilation with an empty numba cache and loading from a warm one, each measured in
  a fresh subprocess; ``seacrane reproduce`` on the fast path with a cold cache.
* (a) the loop interpreted (`simulate(..., engine="interpreted")`: the same source in
  CPython) vs compiled on ``fig5``;
* (b) the same plant and controller with scipy ``solve_ivp`` and with python-control
  ``nlsys`` / ``input_output_response`` (the controller is sampled with a zero-order hold,
  so each control period is one integration), at the loosest tolerance that is as accurate
  as the reference's RK4 against a step-converged solution;
* (c) `simulate_batch` over 1 000 and 10 000 fig5 runs with random rope length, payload
  mass and roll amplitude/frequency (metrics only);
* (d) the fuzzy engine (numba kernel, `FuzzyGainScheduler`, `MamdaniSystem.evaluate`) vs
  scikit-fuzzy ``ControlSystemSimulation.compute()``;
* (e) cranebench's batched campaign (``run_campaign_batch``), when installed.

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

ROWS: list[tuple[str, str, str, str, str]] = []
"""(section, contender, wall, sim-s/s, note) rows of the final table."""


def peak_rss_mib() -> float:
    """Peak resident set size of this process so far [MiB] (Linux: ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def row(section: str, name: str, wall_s: float, sim_s: float | None, note: str = "") -> None:
    """Record one table row; ``wall_s`` [s], ``sim_s`` simulated seconds (None: n/a)."""
    if not math.isfinite(wall_s):
        wall = "-"
    elif wall_s < 1e-6:
        wall = f"{wall_s * 1e9:.0f} ns"
    elif wall_s < 1e-3:
        wall = f"{wall_s * 1e6:.2f} µs"
    elif wall_s < 1.0:
        wall = f"{wall_s * 1e3:.2f} ms"
    else:
        wall = f"{wall_s:.2f} s"
    rate = f"{sim_s / wall_s:,.0f}" if sim_s is not None and wall_s > 0 else "-"
    ROWS.append((section, name, wall, rate, note))
    print(f"  {name}: {wall}  ({rate} sim-s/s) {note}", flush=True)


def best_of(fn: Callable[[], object], repeat: int) -> float:
    """Smallest wall time of ``repeat`` calls [s]."""
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def max_rel(a: dict[str, float], b: dict[str, float]) -> float:
    """Largest relative difference of the finite metrics of ``a`` and ``b``."""
    worst = 0.0
    for k, x in a.items():
        y = b[k]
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
    t_ref = best_of(lambda: simulate(sc, engine="interpreted"), 1 if quick else 3)
    t_fast = best_of(lambda: simulate(sc), 20 if quick else 100)
    dev = max_rel(compute_all(simulate(sc, engine="interpreted")), compute_all(simulate(sc)))
    row("(a)", "simulate, interpreted (same source, CPython)", t_ref, dur)
    row("(a)", "simulate, compiled", t_fast, dur,
        f"{t_ref / t_fast:.0f}x faster; metrics agree to {dev:.1e}")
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


def solve_ivp_integrator(sc: Scenario, rtol: float, atol: float):
    from scipy.integrate import solve_ivp

    rhs = _plant_rhs(sc)

    def integrate(t0: float, t1: float, x0: np.ndarray, force: float) -> np.ndarray:
        sol = solve_ivp(rhs, (t0, t1), x0, method="RK45", rtol=rtol, atol=atol, args=(force,))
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


def bench_integrators(sc: Scenario, t_fast: float, quick: bool) -> None:
    print(f"(b) solve_ivp and python-control on {sc.id} "
          f"({sc.simulation.duration:g} s simulated)", flush=True)
    dur = sc.simulation.duration
    fine = compute_all(simulate(sc.with_simulation(
        integrator_step=sc.simulation.integrator_step / 8)))
    ref = compute_all(simulate(sc))
    fast = compute_all(simulate(sc))
    err_ref = max(max_rel(fine, ref), 1e-12)
    print(f"  RK4 (2 ms) vs step-converged (0.25 ms): {err_ref:.2e} (metrics, max rel.)")
    chosen, err_ivp, t_ivp = None, math.inf, math.nan
    for rtol in ((1e-6,) if quick else (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)):
        t = time.perf_counter()
        res = sampled_loop(sc, solve_ivp_integrator(sc, rtol, rtol * 1e-3))
        wall = time.perf_counter() - t
        err = max_rel(fine, compute_all(res))
        print(f"  solve_ivp RK45 rtol={rtol:g}: {wall:.2f} s, error {err:.2e}", flush=True)
        chosen, err_ivp, t_ivp = rtol, err, wall
        if err <= err_ref:
            break
    row("(b)", f"scipy solve_ivp RK45 (rtol={chosen:g}, per ZOH period)", t_ivp, dur,
        f"error {err_ivp:.1e} vs RK4 {err_ref:.1e}; fast path {t_ivp / t_fast:.0f}x faster")
    try:
        import control  # noqa: F401
    except ImportError:
        row("(b)", "python-control nlsys/input_output_response", math.nan, None,
            "skipped: python-control not installed (pip install control)")
        return
    t = time.perf_counter()
    res = sampled_loop(sc, control_integrator(sc, chosen, chosen * 1e-3))
    wall = time.perf_counter() - t
    err = max_rel(fine, compute_all(res))
    row("(b)", f"python-control nlsys + input_output_response (rtol={chosen:g})", wall, dur,
        f"error {err:.1e}; fast path {wall / t_fast:.0f}x faster")
    print(f"  fast path vs step-converged: {max_rel(fine, fast):.2e}")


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
            f"{sim_s / cpu:,.0f} sim-s per CPU-s; peak RSS {peak_rss_mib():.0f} MiB")
        if n == sizes[0]:
            t = time.perf_counter()
            simulate_batch(scs, workers=1)
            wall1 = time.perf_counter() - t
            row("(c)", f"simulate_batch, {n} runs, 1 thread", wall1, sim_s,
                f"threads give {wall1 / wall:.2f}x")
    n_ref = 3 if quick else 10
    scs = random_fig5(n_ref)
    t = time.perf_counter()
    for sc in scs:
        compute_all(simulate(sc, engine="interpreted"))
    wall = time.perf_counter() - t
    row("(c)", f"interpreted simulate, {n_ref} runs, one core", wall,
        sum(s.simulation.duration for s in scs))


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
    row("(d)", "compiled fuzzy_gain, per evaluation", t_kernel, None,
        f"max rel. deviation from the exact centroid {dev:.1e}")
    row("(d)", "FuzzyGainScheduler (fuzzy_gain interpreted), per evaluation", t_sched, None,
        f"{t_sched / t_kernel:.0f}x the kernel")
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
        row("(d)", f"scikit-fuzzy compute(), {label}, per evaluation", t_sk, None,
            f"kernel {t_sk / t_kernel:,.0f}x faster, scheduler {t_sk / t_sched:,.0f}x; "
            f"skfuzzy deviation from the exact centroid {dev_sk:.1e}")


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
    camp = Campaign(plant="planar", wind="kaimal", controllers={"SMC": BASELINES["SMC"]()})
    design = lhs_design(n=n, seed=20260729)
    t = time.perf_counter()
    run_campaign_batch(camp, design, progress=False)
    wall = time.perf_counter() - t
    row("(e)", f"cranebench run_campaign_batch, planar + Kaimal wind, SMC, {n} runs", wall,
        n * camp.manoeuvre.t_total, "numpy-vectorised RK4 over the ensemble, one core")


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
    t_fast = best_of(lambda: simulate(sc), 20)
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
    print("| section | contender | wall | sim-s/s | note |")
    print("|---|---|---|---|---|")
    for r in ROWS:
        print("| " + " | ".join(r) + " |")
    print(f"\npeak RSS of the benchmark process: {peak_rss_mib():.0f} MiB; "
          f"load average at the end {os.getloadavg()[0]:.2f}")
    if args.json:
        args.json.write_text(json.dumps(ROWS, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
