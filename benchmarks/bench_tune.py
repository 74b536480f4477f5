"""Benchmark: ``seacrane tune``'s evaluation — 100 candidates × 100 realisations of fig5.

    python benchmarks/bench_tune.py                  # 100 candidates (DE: 20 × 5 generations)
    python benchmarks/bench_tune.py --naive 5        # candidates of the naive contender

Two contenders evaluate the same candidates on the same realisations (fig5, 20 s runs,
the default spreads of a scenario: masses, rope length, a seed per realisation):

* ``tune``: `seacrane.campaign.tune.tune` — the realisations' scenarios parsed once, a
  candidate applied by `dataclasses.replace`, each distinct controller built once, every
  generation one compiled batch of population × realisations runs;
* ``naive``: what one writes without it — per candidate, every realisation's TOML
  document patched with the gains and parsed again, and one `run_batch` per candidate
  with the controller's name (built per run).

Matched accuracy: the naive contender's first candidates are the tune's first ones, and
their objectives must be identical (the bits). Prints CPU and wall time, the time per
candidate and the ratio, and the machine's load, as one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--realisations", type=int, default=100)
    ap.add_argument("--population", type=int, default=20)
    ap.add_argument("--generations", type=int, default=4)
    ap.add_argument("--naive", type=int, default=5, help="candidates of the naive contender")
    args = ap.parse_args()

    from seacrane.campaign import tune as tn
    from seacrane.loop.simulate import run_batch, warm_up

    warm_up()
    problem, sha = tn.load_problem("fig5", "fsmc", args.realisations, 1, 0)
    spec = tn.build_spec("fig5", "fsmc", problem, population=args.population,
                         generations=args.generations, realisations=args.realisations,
                         held_out=1, source_sha256=sha)
    tn.run_candidates(tn._Builder("fsmc"), problem.tuning[:2], [{}])  # compile, if needed
    load0 = os.getloadavg()
    w0, c0 = time.perf_counter(), time.process_time()
    res = tn.tune(spec, problem)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    n_cand = len(res.evaluations)

    # the naive contender on the first candidates (the reference's TV scale is the tune's)
    camp = problem.campaign
    samples = [camp.sample(i) for i in range(args.realisations)]
    ckpt_tv = None
    first = res.evaluations[1:1 + args.naive]  # [0] is the scenario's own gains
    gains = list(spec.gains)
    w1, c1 = time.perf_counter(), time.process_time()
    naive_scores = []
    for e in first:
        values = {g.path: g.from_unit(z) for g, z in zip(gains, e.z, strict=True)}
        # what a tuned file pins (tune.tuned_document): every gain of [controller], so that
        # the auto design does not re-derive the ones that follow K
        evaluated = tn.apply_values(problem.tuning[0], values).controller
        pinned = {name: (list(getattr(evaluated, name)) if isinstance(getattr(evaluated, name),
                                                                      tuple)
                         else getattr(evaluated, name))
                  for name in tn._WRITTEN_GAINS["controller"]}  # fmt: skip
        scs = []
        for s in samples:
            data = camp.scenario_data(s)
            data.setdefault("controller", {}).update(pinned)
            for path, v in values.items():
                section, name = path.split(".")
                data.setdefault(section, {})[name] = v
            from seacrane.study.scenarios import parse_scenario

            scs.append(parse_scenario(data))
        with np.errstate(all="ignore"):
            runs = run_batch(scs, "fsmc")
        if ckpt_tv is None:
            ref = tn.run_candidates(tn._Builder("fsmc"), problem.tuning, [res.before])[0]
            ckpt_tv = float(np.mean([tn._tv(r.metrics) for r in ref]))
        naive_scores.append(tn.objective_value(runs, problem, "success", ckpt_tv).objective)
    wall_n, cpu_n = time.perf_counter() - w1, time.process_time() - c1
    same = naive_scores == [e.score.objective for e in first]
    per_tune = wall / n_cand
    per_naive = wall_n / max(len(first), 1)
    print(json.dumps({
        "candidates": n_cand, "realisations": args.realisations,
        "runs": n_cand * args.realisations,
        "tune_wall_s": round(wall, 2), "tune_cpu_s": round(cpu, 2),
        "tune_wall_per_candidate_s": round(per_tune, 4),
        "naive_candidates": len(first), "naive_wall_s": round(wall_n, 2),
        "naive_cpu_s": round(cpu_n, 2), "naive_wall_per_candidate_s": round(per_naive, 4),
        "ratio_naive_over_tune": round(per_naive / per_tune, 2),
        "objectives_identical": same, "load_average_before": [round(x, 2) for x in load0],
        "load_average_after": [round(x, 2) for x in os.getloadavg()],
        "cpus": os.cpu_count()}, indent=1))


if __name__ == "__main__":
    main()
