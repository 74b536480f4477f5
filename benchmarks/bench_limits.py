"""Benchmark of the drive limits (`[actuator]`): the same batch with and without them, side
by side in one process::

    python benchmarks/bench_limits.py           # 200 runs per row
    python benchmarks/bench_limits.py --quick   # 20 runs per row

Contenders, per model (planar ``fig5``, gantry ``sea-oblique``): the scenario as shipped
(no limits: the drives skip the model's response on a flag) and the same scenario with
every trolley (and gantry) limit finite (each control sample evaluates the model's
response, two or three extra right-hand sides, and the clips). Both are compiled batches
(`simulate_batch`, metrics only) after a warm-up; every row prints wall and CPU time, the
run rate and the ratio to the unlimited row, and the limit's share of the run
(``trolley_limit_time_s``): the limits are set so that they act.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from seacrane.loop.simulate import simulate_batch
from seacrane.plant.actuator import ActuatorLimits
from seacrane.study.scenarios import load_scenario

CASES = {
    "fig5": ActuatorLimits(trolley_speed_max=0.3, trolley_accel_max=3.0, trolley_jerk_max=100.0,
                           trolley_power_max=5.0),
    "sea-oblique": ActuatorLimits(trolley_speed_max=0.3, trolley_accel_max=3.0,
                                  trolley_jerk_max=100.0, gantry_speed_max=0.2,
                                  gantry_accel_max=1.0),
}


def _timed(scenarios: list) -> tuple[float, float, list]:
    wall, cpu = time.perf_counter(), time.process_time()
    out = simulate_batch(scenarios)
    return time.perf_counter() - wall, time.process_time() - cpu, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="20 runs per row")
    args = parser.parse_args()
    n = 20 if args.quick else 200
    print(f"{'scenario':<12} {'limits':<8} {'runs':>5} {'wall [s]':>9} {'CPU [s]':>8} "
          f"{'runs/s':>8} {'CPU ratio':>9} {'at limit':>9}")
    for sid, limits in CASES.items():
        base = load_scenario(sid)
        rows = {}
        for label, sc in (("none", base), ("all", dataclasses.replace(base, actuator=limits))):
            batch = [dataclasses.replace(sc, seed=s) for s in range(n)]
            simulate_batch(batch[:2])  # compile (or load) the kernel
            rows[label] = _timed(batch)
        ref_cpu = rows["none"][1]
        for label, (wall, cpu, out) in rows.items():
            share = float(np.nanmean([m["trolley_limit_time_s"] for m in out])
                          / base.simulation.duration)  # fmt: skip
            print(f"{sid:<12} {label:<8} {n:>5} {wall:9.3f} {cpu:8.3f} {n / wall:8.1f} "
                  f"{cpu / ref_cpu:9.3f} {share:9.1%}")


if __name__ == "__main__":
    main()
