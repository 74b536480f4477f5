"""The single-source loop against the commit before it, side by side, in one run.

::

    python benchmarks/bench_single_source.py                 # baseline: the golden commit
    python benchmarks/bench_single_source.py --baseline REV  # another commit
    python benchmarks/bench_single_source.py --quick         # smaller batches

The baseline's ``src`` is exported with ``git archive`` into a temporary folder, and every
measurement runs in a fresh subprocess of the same interpreter for both trees (the two
packages are both called ``seacrane``), with its own empty numba cache. Measured:

* ``first run``: wall time of a fresh process that imports seacrane and runs ``fig5`` with
  an empty numba cache (``seacrane run fig5`` minus writing the files), with the default
  engine (``auto`` here: interpreted while compiling does not pay; the baseline always
  compiles) and with ``engine="compiled"`` (the JIT cost itself);
* ``single``: one compiled fig5 run after warm-up (best of 50), wall and CPU;
* ``batch``: 1 000 (or 200) fig5 runs randomised in rope length, payload mass and roll,
  metrics only, all cores: wall and CPU seconds per run (CPU of all threads);
* ``lqr``, ``pd``, ``zvd``: one fig5 run of each baseline — compiled now, interpreted (the
  old reference path) in the baseline tree.

Every ratio is computed from this one run. The machine is shared: the load average is
printed before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

NEW = r"""
import json, sys, time
import numpy as np
from seacrane.study.scenarios import load_scenario
from seacrane.loop.simulate import simulate, simulate_batch
def make(sc, engine="compiled"):
    return lambda name=None: simulate(sc, name, engine=engine)
def batch(scs):
    return simulate_batch(scs)
"""

OLD = r"""
import json, sys, time
import numpy as np
from seacrane.scenarios import load_scenario
from seacrane.engine import simulate_fast, simulate_batch
from seacrane.compare import make_controller
def make(sc, engine=None):  # one engine: the numba port
    return lambda name=None: simulate_fast(sc, None if name is None else make_controller(name, sc))
def batch(scs):
    return simulate_batch(scs)
"""

BODY = r"""
import dataclasses
mode = sys.argv[1]
n_batch = int(sys.argv[2])
out = {}
if mode in ("first", "first_jit"):
    t = time.perf_counter()
    sc = load_scenario("fig5")
    make(sc, "auto" if mode == "first" else "compiled")()
    out[mode + "_run_s"] = time.perf_counter() - t
else:
    sc = load_scenario("fig5")
    run = make(sc)
    run()
    def best(f, n):
        wall, cpu = 1e9, 1e9
        for _ in range(n):
            t, c = time.perf_counter(), time.process_time()
            f()
            wall = min(wall, time.perf_counter() - t)
            cpu = min(cpu, time.process_time() - c)
        return wall, cpu
    out["single_wall_s"], out["single_cpu_s"] = best(run, 50)
    for name in ("lqr", "pd", "zvd"):
        run(name)
        out[name + "_wall_s"] = best(lambda: run(name), 5 if name else 50)[0]
    rng = np.random.default_rng(7)
    scs = []
    for i in range(n_batch):
        crane = dataclasses.replace(sc.crane, payload_mass=float(rng.uniform(0.5, 1.5)))
        ship = dataclasses.replace(sc.ship, amplitude=float(rng.uniform(0.01, 0.03)),
                                   frequency=float(rng.uniform(0.8, 1.6)))
        scs.append(dataclasses.replace(sc, crane=crane, ship=ship,
                                       rope_length=float(rng.uniform(0.5, 0.9))))
    batch(scs[:8])
    t, c = time.perf_counter(), time.process_time()
    m = batch(scs)
    out["batch_wall_s"] = (time.perf_counter() - t) / n_batch
    out["batch_cpu_s"] = (time.process_time() - c) / n_batch
    out["batch_finite"] = int(sum(np.isfinite(r["payload_band_m"]) for r in m))
print(json.dumps(out))
"""


def _measure(src: Path, code: str, mode: str, n_batch: int) -> dict:
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "PYTHONPATH": str(src), "NUMBA_CACHE_DIR": cache}
        proc = subprocess.run([sys.executable, "-c", code + BODY, mode, str(n_batch)],
                              capture_output=True, text=True, env=env, cwd=src, check=False)
        if proc.returncode != 0:
            raise RuntimeError(proc.stderr[-3000:])
        if mode.startswith("first"):
            return json.loads(proc.stdout.strip().splitlines()[-1])
        # the timings need the cache warm: run again in the same cache
        proc = subprocess.run([sys.executable, "-c", code + BODY, mode, str(n_batch)],
                              capture_output=True, text=True, env=env, cwd=src, check=False)
        if proc.returncode != 0:
            raise RuntimeError(proc.stderr[-3000:])
        return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    golden = json.loads((ROOT / "tests" / "data" / "golden_metrics.json").read_text())
    ap.add_argument("--baseline", default=golden["commit"],
                    help="commit to compare with (default: the golden file's)")
    ap.add_argument("--quick", action="store_true", help="200-run batches")
    args = ap.parse_args(argv)
    n_batch = 200 if args.quick else 1000
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True, cwd=ROOT, check=True).stdout.strip()
    print(f"load average {os.getloadavg()[0]:.2f}; HEAD {head} against {args.baseline[:7]}; "
          f"{os.cpu_count()} cores", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        old_src = Path(tmp) / "old"
        old_src.mkdir()
        archive = subprocess.run(["git", "archive", args.baseline, "src"], cwd=ROOT,
                                 capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(old_src)], input=archive, check=True)
        trees = {"baseline": (old_src / "src", OLD), "this tree": (ROOT / "src", NEW)}
        res = {}
        for label, (src, code) in trees.items():
            print(f"measuring {label} ...", flush=True)
            res[label] = {**_measure(src, code, "first", n_batch),
                          **_measure(src, code, "first_jit", n_batch),
                          **_measure(src, code, "timings", n_batch)}
    old, new = res["baseline"], res["this tree"]
    rows = [
        ("first fig5 run, empty cache, default engine (wall)", "first_run_s", "s"),
        ("first fig5 run, empty cache, compiled: JIT included (wall)", "first_jit_run_s", "s"),
        ("fig5 single run, wall", "single_wall_s", "ms"),
        ("fig5 single run, CPU", "single_cpu_s", "ms"),
        (f"fig5 batch of {n_batch}, wall per run", "batch_wall_s", "ms"),
        (f"fig5 batch of {n_batch}, CPU per run (all threads)", "batch_cpu_s", "ms"),
        ("LQR fig5 run (baseline: interpreted path)", "lqr_wall_s", "ms"),
        ("PD fig5 run (baseline: interpreted path)", "pd_wall_s", "ms"),
        ("ZVD fig5 run (baseline: interpreted path)", "zvd_wall_s", "ms"),
    ]
    print(f"\n| measurement | {args.baseline[:7]} | {head} | baseline / this tree |")
    print("|---|---|---|---|")
    for text, key, unit in rows:
        scale = 1e3 if unit == "ms" else 1.0
        a, b = old[key] * scale, new[key] * scale
        print(f"| {text} | {a:.3g} {unit} | {b:.3g} {unit} | {a / b:.2f}x |")
    print(f"\nbatch runs finite: {old['batch_finite']} / {new['batch_finite']}; "
          f"load average {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
