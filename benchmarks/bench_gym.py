"""Environment steps per second of `seacrane.gym`: one environment, a synchronous vector of
single environments (Gymnasium's ``SyncVectorEnv``) and the native vector environment
(`seacrane.gym.env.CraneVectorEnv`, one `StepRunner`), side by side in one process::

    python benchmarks/bench_gym.py            # exp3, 64 cranes, 3 000 steps each
    python benchmarks/bench_gym.py --quick

Every contender steps the same scenario with the same random actions after one warm-up
(compilation and the first reset are not timed; resets inside the timed loop are: the
autoreset of an episode is part of training). Printed: wall and CPU time (all threads),
environment steps per second (one crane advanced one control period is one step) and the
ratios against the single environment, all from this one run, with the commit, the date
and the load average.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import time
from pathlib import Path

import gymnasium
import numpy as np

import seacrane.gym  # noqa: F401


def _timed(env, steps: int, num: int, seed: int) -> tuple[float, float]:
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-0.01, 0.01, size=(steps, num, 1)).astype(np.float32)
    env.reset(seed=seed)
    wall, cpu = time.perf_counter(), time.process_time()
    for a in actions:
        out = env.step(a if num > 1 else a[0])
        if num == 1 and (out[2] or out[3]):
            env.reset()
    return time.perf_counter() - wall, time.process_time() - cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="exp3")
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    steps = 300 if args.quick else args.steps
    n = args.num_envs
    root = Path(__file__).resolve().parents[1]
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root,
                            capture_output=True, text=True).stdout.strip()
    print(f"seacrane gym benchmark: {args.scenario}, commit {commit}, "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, load "
          f"{os.getloadavg()[0]:.2f}, {os.cpu_count()} cores")
    contenders = {
        "single env": (lambda: gymnasium.make("seacrane/Crane-v0", scenario=args.scenario), 1),
        f"SyncVectorEnv x {n}": (lambda: gymnasium.make_vec(
            "seacrane/Crane-v0", num_envs=n, scenario=args.scenario,
            vectorization_mode="sync"), n),
        f"native vector x {n}": (lambda: gymnasium.make_vec(
            "seacrane/Crane-v0", num_envs=n, scenario=args.scenario,
            vectorization_mode="vector_entry_point"), n),
    }
    rows = []
    for name, (make, num) in contenders.items():
        env = make()
        _timed(env, 20, num, 0)  # warm-up: compile, first reset
        wall, cpu = _timed(env, steps, num, 1)
        rows.append((name, wall, cpu, steps * num / wall))
        env.close()
    base = rows[0][3]
    print(f"{'contender':<22} {'wall s':>8} {'CPU s':>8} {'steps/s':>10} {'x single':>9}")
    for name, wall, cpu, rate in rows:
        print(f"{name:<22} {wall:8.2f} {cpu:8.2f} {rate:10.0f} {rate / base:9.1f}")


if __name__ == "__main__":
    main()
