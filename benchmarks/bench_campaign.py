"""Benchmark: a 100 000-run campaign — wall time, throughput and peak memory.

    python benchmarks/bench_campaign.py                       # 100 000 runs, best runner
    python benchmarks/bench_campaign.py --runs 2000           # fewer runs, extrapolated
    python benchmarks/bench_campaign.py --runner null         # storage/scheduling only
    python benchmarks/bench_campaign.py --runs 400 --dask     # + the same on a local Dask
                                                              #   cluster, rows compared

The campaign: the Fig. 5 lab set-up, 10 s runs, rope length, payload mass, roll amplitude
and frequency and roll-sensor noise drawn per realisation, a fresh seed per realisation,
two controllers paired (``--controllers``, default FSMC and SMC; every built-in controller,
the baselines included, runs on the compiled kernel), chunks of 50 realisations.

Runners: ``compiled`` (default, `seacrane.loop.simulate.run_batch`), ``interpreted``; ``null``
skips
the simulation (each run returns fixed metrics) and so measures everything else — sampling,
building each scenario, chunk files, the final table and the summary — at the full size.

Memory: the peak resident set size of this process and all its descendants together
(sampled from /proc every 0.25 s; Linux), and ``ru_maxrss`` of this process and of the
largest child. Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))  # so that spawned workers can import "bench_campaign:..."


def campaign_text(runs: int, chunk: int = 50, controllers: str = "fsmc,smc") -> str:
    """The benchmark campaign (runs = realisations × controllers)."""
    names = [c.strip() for c in controllers.split(",") if c.strip()]
    return f"""
[campaign]
id = "bench-{runs}"
title = "benchmark: Fig. 5 under plant uncertainty, paired controllers"
base = "fig5"
seed = 99
samples = {max(1, runs // len(names))}
controllers = {json.dumps(names)}
criterion = "payload_band_m <= 0.005"
chunk_size = {chunk}
bootstrap = 1000

[parameters]
duration = 10.0
"crane.rope_length" = {{ dist = "uniform", low = 0.5, high = 0.85 }}
"crane.payload_mass" = {{ dist = "normal", mean = 1.0, std = 0.15, low = 0.6, high = 1.4 }}
"controller.nominal.rope_length" = 0.7
"controller.nominal.payload_mass" = 1.0
"ship.roll_amplitude" = {{ dist = "uniform", low = 0.01, high = 0.03 }}
"ship.roll_frequency" = {{ dist = "uniform", low = 0.8, high = 1.6 }}
"sensors.roll_noise_std" = {{ dist = "loguniform", low = 1e-4, high = 3e-3 }}
"""


def null_runner(scenarios, controller):  # noqa: ANN001, ANN201 - a Runner
    """Skip the simulation: fixed metrics per run (measures the campaign machinery)."""
    from seacrane.campaign.spec import RunOutcome
    from seacrane.loop.metrics import METRICS

    metrics = {m: 0.001 for m in METRICS}
    return [RunOutcome("ok", "", dict(metrics)) for _ in scenarios]


def _tree_rss_bytes(root: int) -> int:
    """Resident set size of ``root`` and all its descendants [bytes] (Linux /proc)."""
    children: dict[int, list[int]] = {}
    rss: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
            ppid = int(fields[1])
            with open(f"/proc/{entry}/statm") as fh:
                pages = int(fh.read().split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(entry))
        rss[int(entry)] = pages * os.sysconf("SC_PAGE_SIZE")
    total, stack = 0, [root]
    while stack:
        pid = stack.pop()
        total += rss.get(pid, 0)
        stack.extend(children.get(pid, []))
    return total


class PeakMemory:
    """Samples the process tree's RSS in a background thread; ``peak`` in bytes."""

    def __init__(self, interval: float = 0.25) -> None:
        self.interval, self.peak = interval, 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self._stop.is_set():
            if os.path.isdir("/proc"):
                self.peak = max(self.peak, _tree_rss_bytes(os.getpid()))
            self._stop.wait(self.interval)

    def __enter__(self) -> PeakMemory:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()


def _pick_runner(name: str) -> str:
    return "bench_campaign:null_runner" if name == "null" else name


def run_once(runs: int, out: Path, workers: int | None, runner: str, scheduler: str | None,
             chunk: int, controllers: str) -> dict:
    """Run the campaign and its summary; wall times and memory."""
    from seacrane.campaign.cli import write_reports
    from seacrane.campaign.spec import parse_campaign
    from seacrane.campaign.store import CampaignStore, run_campaign

    camp = parse_campaign(campaign_text(runs, chunk, controllers), source=f"bench-{runs}.toml")
    with PeakMemory() as mem:
        t0 = time.perf_counter()
        run = run_campaign(camp, out, workers=workers, scheduler=scheduler, runner=runner,
                           progress=True)
        t1 = time.perf_counter()
        write_reports(CampaignStore.open(out), camp, echo=False)
        t2 = time.perf_counter()
    return {
        "runs": run.runs, "runner": runner, "scheduler": scheduler, "controllers": controllers,
        "workers": workers or os.cpu_count(), "chunk_size": chunk,
        "wall_s_runs": round(t1 - t0, 2), "wall_s_summary": round(t2 - t1, 2),
        "runs_per_s": round(run.runs / (t1 - t0), 2), "status": run.status,
        "peak_rss_tree_MiB": round(mem.peak / 2**20, 1),
        "results_MiB": round((out / "results.parquet").stat().st_size / 2**20, 2),
        "folder": str(out),
    }


def main() -> int:
    """Command line; prints the measurements as JSON."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=100_000)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--runner", default="compiled",
                    choices=["compiled", "interpreted", "null"])
    ap.add_argument("--chunk-size", type=int, default=50)
    ap.add_argument("--controllers", default="fsmc,smc",
                    help="paired controllers (default fsmc,smc; every built-in runs compiled)")
    ap.add_argument("--dask", action="store_true",
                    help="also run on a local Dask cluster and compare the rows")
    ap.add_argument("--out", type=Path, default=None, help="results folder (default: a temp)")
    args = ap.parse_args()

    import pyarrow.parquet as pq

    from seacrane.campaign.store import tables_identical

    runner = _pick_runner(args.runner)
    base = args.out or Path(tempfile.mkdtemp(prefix="seacrane-bench-"))
    report = {"target_runs": 100_000, "machine": {"cpus": os.cpu_count(),
                                                  "python": sys.version.split()[0]}}
    report["local"] = run_once(args.runs, base / "local", args.workers, runner, None,
                               args.chunk_size, args.controllers)
    rate = report["local"]["runs_per_s"]
    report["extrapolated_100000_runs_wall_s"] = round(100_000 / rate, 0)
    if args.dask:
        if runner.startswith("bench_campaign:"):
            sys.exit("--dask: use a real runner (Dask workers do not import this script)")
        report["dask"] = run_once(args.runs, base / "dask", args.workers, runner, "local",
                                  args.chunk_size, args.controllers)
        a = pq.read_table(base / "local" / "results.parquet")
        b = pq.read_table(base / "dask" / "results.parquet")
        report["dask_rows_identical"] = tables_identical(a, b)
    ru_self = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    ru_kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    report["ru_maxrss_MiB"] = {"self": round(ru_self, 1), "largest_child": round(ru_kids, 1)}
    print(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
