"""Command line of campaigns: ``seacrane campaign run | resume | summary | operability |
weather``.

`add_campaign_parser` adds the ``campaign`` command to the ``seacrane`` parser
(``seacrane.cli``); ``python -m seacrane.campaign.cli run FILE ...`` runs the same commands
on their own (the word ``campaign`` is implied).

Exit status: 0 the campaign completed (diverged or invalid runs are results: they are
counted in the summary), 1 some runs failed with an unexpected error (status ``"error"``)
or a user controller failed (status ``"failed"``: it overran ``controller_timeout`` or its
process exited without reporting; the campaign still completes),
2 bad input (one line naming the field and what is allowed; also a Dask worker running another
seacrane/numba/numpy/pyarrow/Python version), 4 the Dask cluster failed past ``--retries`` (a
chunk whose task kept failing or whose workers kept dying; the chunks on disk are kept),
130 interrupted (the chunks on disk are kept; ``seacrane campaign resume DIR`` finishes the
campaign).

Files written into the results folder: ``manifest.json``, ``chunks/``, ``results.parquet``
(`seacrane.campaign.store`), ``summary.json`` and ``summary.md`` (`seacrane.campaign.stats`),
and for an operability campaign ``operability.json``, ``operability.md``,
``operability-<controller>.png`` (heat map), ``operability.png`` (bar chart), ``limits.csv``
(the allowable sea-state table: limiting H_s per controller, heading and period class, with
its band from the seeds, `seacrane.campaign.operability.LIMITS_COLUMNS`), ``limits.png``
(the limit curves) and, with ``[operability.forecast]``, ``forecast_limits.csv``
(OP_WF = α · OP_LIM).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from seacrane import __version__
from seacrane.errors import SeacraneClusterError, SeacraneInputError
from seacrane.io import check_output_folder

__all__ = ["add_campaign_parser", "check_reports", "report_names", "write_reports",
           "main"]

EXIT_OK, EXIT_RUN_ERRORS, EXIT_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
EXIT_CLUSTER = 4


def _json_clean(obj: Any) -> Any:
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _json_clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_json_clean(v) for v in obj]
    return obj


MAX_WORKERS = max(64, 4 * (os.cpu_count() or 1))
"""Most local worker processes (each holds a compiled loop: ~250 MB)."""


def _workers(value: int | None) -> int | None:
    if value is not None and not 1 <= value <= MAX_WORKERS:
        raise SeacraneInputError(f"--workers: must be an integer in [1, {MAX_WORKERS}], got "
                                 f"{value}")
    return value


SUMMARY_FORMAT = "seacrane-campaign-summary"
OPERABILITY_FORMAT = "seacrane-operability"
"""``format`` (the first key) of ``summary.json`` / ``operability.json``
(`seacrane.io.SEACRANE_JSON_FORMATS`: seacrane knows its own reports by it)."""


def report_names(campaign: Any) -> list[str]:
    """The files `write_reports` writes into a results folder for ``campaign``."""
    names = ["summary.json", "summary.md", "summary.png", "report.html"]
    plan = campaign.operability
    if plan is not None:
        names += ["operability.json", "operability.md", "limits.csv", "operability.png",
                  "limits.png", *[f"operability-{c}.png" for c in campaign.controllers]]
        if plan.forecast is not None:
            names.append("forecast_limits.csv")
    return names


def check_reports(folder: Path, campaign: Any, provenance: Any = None,
                  field: str = "--out") -> None:
    """Refuse (one line naming ``field`` and the file) to write the reports of ``campaign``
    into ``folder`` when one of them is a file seacrane did not write
    (`seacrane.io.check_own_outputs`, as ``run`` and ``tune`` do): ``run --force`` into a
    folder of the user's never replaces their ``summary.md``. A JSON report of an older
    seacrane (no ``format``) is known by the results folder's ``provenance``."""
    from seacrane.io import check_own_outputs, read_input_text

    def older_report(path: Path) -> bool:
        if provenance is None or path.suffix != ".json":
            return False
        try:
            data = json.loads(read_input_text(path, "report"))
        except (SeacraneInputError, ValueError, RecursionError):
            return False
        return isinstance(data, dict) and data.get("provenance") == _json_clean(provenance)

    check_own_outputs(Path(folder), report_names(campaign), field, also_ours=older_report)


def _stored_provenance(folder: Path) -> Any:
    """The provenance of the results folder ``folder``, or None when it holds none."""
    from seacrane.campaign.store import MANIFEST, CampaignStore

    if not (Path(folder) / MANIFEST).exists():
        return None
    with contextlib.suppress(SeacraneInputError):
        return CampaignStore.open(folder).manifest["provenance"]
    return None


def write_reports(store: Any, campaign: Any, echo: bool = True) -> list[Path]:
    """Write the summary (and the operability tables and figures) of a results folder.

    Parameters
    ----------
    store : seacrane.campaign.store.CampaignStore
        The results folder.
    campaign : seacrane.campaign.spec.Campaign
        Its campaign.
    echo : bool
        Print the Markdown to stdout.

    Returns
    -------
    list of Path
        The files written.
    """
    from seacrane.campaign.stats import summary_markdown
    from seacrane.campaign.store import summarise_store
    from seacrane.io import atomic_write_text
    from seacrane.loop.metrics import METRICS

    folder = store.folder
    check_reports(folder, campaign, store.manifest["provenance"])  # never a file of the user's
    summary = summarise_store(store, campaign)
    units = {m: unit for m, (unit, _) in METRICS.items()}
    descriptions = {m: text for m, (_, text) in METRICS.items()}
    done = summary["runs_in_table"]
    size = (f"{done} runs" if summary["complete"] else
            f"{done} of {campaign.n_runs} runs -- INCOMPLETE, resume to finish --")
    head = (f"# Campaign {campaign.id}\n\n" + (f"{campaign.title}\n\n" if campaign.title else "")
            + f"{size} ({campaign.samples} realisations x {len(campaign.controllers)} "
            f"controllers, paired; base scenario {campaign.base}; campaign seed "
            f"{campaign.seed}).\n\n")
    md = (head + summary_markdown(summary, units, campaign.criterion.text, descriptions)
          + _by_choice(store, campaign))
    written = [atomic_write_text(folder / "summary.json", json.dumps(
                   {"format": SUMMARY_FORMAT, **_json_clean(summary)}, indent=1) + "\n"),
               atomic_write_text(folder / "summary.md", md),
               _summary_figure(store, campaign)]
    if echo:
        print(md, end="")
    if campaign.operability is not None and summary["complete"]:
        written += _write_operability(store, campaign, echo)
    from seacrane.io import read_input_text
    from seacrane.study.report import write_campaign_report

    op_json, op_md = folder / "operability.json", folder / "operability.md"
    has_op = campaign.operability is not None and summary["complete"]
    written.append(write_campaign_report(
        folder, md, json.loads(read_input_text(op_json, "report")) if has_op else None,
        read_input_text(op_md, "report") if has_op else ""))  # fmt: skip
    return written


def _summary_figure(store: Any, campaign: Any) -> Path:
    """``summary.png``: the distribution of each criterion metric per controller
    (`seacrane.study.plots.campaign_figure`)."""

    from seacrane.loop.metrics import METRICS
    from seacrane.study.plots import campaign_figure, save_figure

    units = {m: unit for m, (unit, _) in METRICS.items()}
    metrics = campaign.criterion.metrics
    table = store.read_results(columns=["controller", "status", *metrics])
    cols = {n: table.column(n).to_numpy(zero_copy_only=False) for n in table.column_names}
    values = {}
    for ctl in campaign.controllers:
        mask = (cols["controller"] == ctl) & (cols["status"] == "ok")
        values[ctl] = {m: np.asarray(cols[m][mask], dtype=float) for m in metrics}
    fig = campaign_figure(values, campaign.criterion.terms, units,
                          f"Campaign {campaign.id}: {campaign.criterion.text}")
    return save_figure(fig, store.folder / "summary.png")


def _by_choice(store: Any, campaign: Any) -> str:
    """Markdown: the success probability per value of each ``choice`` parameter and per
    controller (e.g. per wave heading), with its Wilson interval."""
    from seacrane.campaign.stats import wilson_interval

    params = [p for p in campaign.parameters if p.dist.kind == "choice"]
    if not params:
        return ""
    table = store.read_results(columns=["controller", "success", *[p.name for p in params]])
    cols = {n: table.column(n).to_numpy(zero_copy_only=False) for n in table.column_names}
    level = campaign.confidence
    out = []
    for p in params:
        out += ["", f"Success by `{p.name}` (P with its {100 * level:g} % Wilson interval; "
                    "runs):", "",
                "| " + p.name + " | " + " | ".join(campaign.controllers) + " |",
                "|---|" + "---|" * len(campaign.controllers)]
        for value in p.dist.values:
            cells = []
            for ctl in campaign.controllers:
                mask = (cols["controller"] == ctl) & (cols[p.name] == value)
                n, k = int(mask.sum()), int(cols["success"][mask].sum())
                if n == 0:
                    cells.append("—")
                    continue
                lo, hi = wilson_interval(k, n, level)
                cells.append(f"{k / n:.3g} [{lo:.3g}, {hi:.3g}] ({n})")
            out.append(f"| {value:g} | " + " | ".join(cells) + " |"
                       if isinstance(value, float) else f"| {value} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def _write_operability(store: Any, campaign: Any, echo: bool) -> list[Path]:
    from seacrane.campaign.operability import (
        FORECAST_COLUMNS,
        LIMITS_COLUMNS,
        combine_headings,
        compute_operability,
        csv_text,
        forecast_rows,
        limits_figure,
        limits_markdown,
        limits_rows,
        operability_bars,
        operability_heatmap,
        operability_markdown,
    )
    from seacrane.io import atomic_write_text
    from seacrane.study.plots import save_figure

    plan = campaign.operability
    metric_cols = sorted({t[0] for c in campaign.criteria for t in c.terms})
    heading_col = ["ship.heading_deg"] if plan.headings_deg else []
    table = store.read_results(columns=["cell", "controller", "success", "status",
                                        *metric_cols, *heading_col])  # fmt: skip
    rows = {n: table.column(n).to_numpy(zero_copy_only=False) for n in table.column_names}
    ran = rows["status"] == "ok"
    criteria = {c.text: ran & np.array([c.evaluate({m: float(rows[m][i]) for m in metric_cols})
                                        for i in range(len(ran))], dtype=bool)
                for c in campaign.criteria}  # fmt: skip
    args = (plan.diagram, plan.cells)
    kw = dict(workable_probability=plan.workable_probability,
              criterion=campaign.criterion.text, level=campaign.confidence)
    result = compute_operability(*args, rows, list(campaign.controllers), criteria=criteria,
                                 **kw)
    if plan.headings_deg:
        per_heading = {}
        for h in plan.headings_deg:
            mask = rows["ship.heading_deg"] == h
            per_heading[h] = compute_operability(
                *args, {k: v[mask] for k, v in rows.items()}, list(campaign.controllers),
                criteria={k: v[mask] for k, v in criteria.items()}, heading=f"{h:g}", **kw)
        best, rose = combine_headings(per_heading, plan.rose)
        results = [*per_heading.values(), best, rose]
    else:
        fixed = [p for p in campaign.parameters if p.name == "ship.heading_deg"]
        label = ""
        if not fixed:
            label = f"{float(campaign.base_data.get('ship', {}).get('heading_deg', 90.0)):g}"
        elif fixed[0].dist.kind == "fixed":
            label = f"{float(fixed[0].dist.value):g}"
        results = [replace(result, heading=label)]
    folder = store.folder
    pooled = ("The tables above pool the runs of every heading (each heading equally "
              "weighted); per heading, best heading and wave rose below.\n"
              if plan.headings_deg else "")
    md = (f"# Operability: {campaign.id}\n\n" + operability_markdown(result) + pooled
          + limits_markdown(results, plan.forecast) + _operability_by_choice(store, campaign))
    record = {"format": OPERABILITY_FORMAT, **result.to_dict(),
              "provenance": store.manifest["provenance"]}
    if plan.headings_deg:
        record["headings"] = {r.heading: r.to_dict()["controllers"] for r in results}
        record["rose"] = dict(zip([f"{h:g}" for h in plan.headings_deg], plan.rose,
                                  strict=True))
    lim = limits_rows(results)
    written = [atomic_write_text(folder / "operability.json",
                                 json.dumps(_json_clean(record), indent=1) + "\n"),
               atomic_write_text(folder / "operability.md", md),
               atomic_write_text(folder / "limits.csv", csv_text(lim, LIMITS_COLUMNS))]
    if plan.forecast is not None:
        written.append(atomic_write_text(folder / "forecast_limits.csv", csv_text(
            forecast_rows(lim, plan.forecast), FORECAST_COLUMNS)))
    for name in campaign.controllers:
        written.append(save_figure(operability_heatmap(result, name),
                                   folder / f"operability-{name}.png"))
    written.append(save_figure(operability_bars(result), folder / "operability.png"))
    written.append(save_figure(limits_figure(results), folder / "limits.png"))
    if echo:
        print("\n" + md, end="")
    return written


def _operability_by_choice(store: Any, campaign: Any) -> str:
    """Markdown: the operability of every controller for each value of each ``choice``
    parameter (e.g. per wave heading), from the runs with that value."""
    from seacrane.campaign.operability import compute_operability

    params = [p for p in campaign.parameters if p.dist.kind == "choice"]
    if not params:
        return ""
    plan = campaign.operability
    table = store.read_results(columns=["cell", "controller", "success",
                                        *[p.name for p in params]])  # fmt: skip
    cols = {n: table.column(n).to_numpy(zero_copy_only=False) for n in table.column_names}
    out = []
    for p in params:
        out += ["", f"Operability by `{p.name}` (occurrence-weighted share of workable sea "
                    "states, from the runs with that value):", "",
                "| " + p.name + " | " + " | ".join(campaign.controllers) + " |",
                "|---|" + "---|" * len(campaign.controllers)]
        for value in p.dist.values:
            mask = cols[p.name] == value
            rows = {k: v[mask] for k, v in cols.items() if k in ("cell", "controller", "success")}
            res = compute_operability(plan.diagram, plan.cells, rows, list(campaign.controllers),
                                      plan.workable_probability, campaign.criterion.text,
                                      campaign.confidence)  # fmt: skip
            cells = [f"{100 * res.controllers[c].operability:.1f} %" for c in campaign.controllers]
            label = f"{value:g}" if isinstance(value, float) else str(value)
            out.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def _finish(run: Any, store: Any, campaign: Any) -> int:
    files = write_reports(store, campaign)
    print(f"\n{run.runs} runs ({run.executed_runs} executed now) in {run.wall_s:.1f} s; "
          f"status {run.status}", file=sys.stderr)
    print(f"wrote {run.results} and {', '.join(p.name for p in files)} in {store.folder}",
          file=sys.stderr)
    return EXIT_RUN_ERRORS if run.status.get("error", 0) or run.status.get("failed", 0) \
        else EXIT_OK


def _announce(campaign: Any, out: Path, args: argparse.Namespace, verb: str) -> None:
    if getattr(args, "cluster", None):
        where = f"a dask-jobqueue {args.cluster} cluster ({args.cluster_config})"
    elif getattr(args, "scheduler_file", None):
        where = f"the Dask scheduler of {args.scheduler_file}"
    elif getattr(args, "scheduler", None):
        where = f"Dask scheduler {args.scheduler}"
    else:
        where = f"{args.workers or os.cpu_count()} local processes"
    print(f"seacrane {__version__}: {verb} campaign {campaign.id}: {campaign.samples} "
          f"realisations x {len(campaign.controllers)} controllers = {campaign.n_runs} runs "
          f"in {campaign.n_chunks} chunks of {campaign.chunk_size} on {where} -> {out}/",
          file=sys.stderr, flush=True)


def _retries(args: argparse.Namespace) -> int:
    value = getattr(args, "retries", None)
    from seacrane.campaign.store import DASK_RETRIES

    if value is None:
        return DASK_RETRIES
    if not 0 <= value <= 100:
        raise SeacraneInputError(f"--retries: must be an integer in [0, 100], got {value}")
    return value


def _check_execution(args: argparse.Namespace) -> list[str]:
    """Check the execution options together (before anything is written); return the Dask
    options given."""
    cluster_kind = getattr(args, "cluster", None)
    given = [n for n, v in (("--scheduler", args.scheduler),
                            ("--scheduler-file", args.scheduler_file),
                            ("--cluster", cluster_kind)) if v]
    if len(given) > 1:
        raise SeacraneInputError(f"{given[1]}: give one of --scheduler, --scheduler-file, "
                                 f"--cluster, not {' and '.join(given)}")
    if getattr(args, "cluster_config", None) and not cluster_kind:
        raise SeacraneInputError("--cluster-config: needs --cluster slurm (or jobqueue-local)")
    if getattr(args, "worker_writes", False) and not given:
        raise SeacraneInputError("--worker-writes: applies to Dask workers (--scheduler, "
                                 "--scheduler-file or --cluster)")
    _retries(args)
    if cluster_kind == "slurm" and not args.cluster_config:
        raise SeacraneInputError("--cluster-config: --cluster slurm needs a configuration "
                                 "file (cores, memory, walltime, queue, account, jobs; "
                                 "docs/campaigns.md)")
    if args.cluster_config:
        from seacrane.campaign.cluster import read_cluster_config

        read_cluster_config(args.cluster_config)
    return given


@contextlib.contextmanager
def _scheduler(args: argparse.Namespace) -> Iterator[Any]:
    """Connect to the Dask scheduler (or start the batch cluster) first: a bad address or
    configuration fails before anything is written."""
    given = _check_execution(args)
    cluster_kind = getattr(args, "cluster", None)
    if not given:
        yield None
        return
    if cluster_kind:
        from seacrane.campaign.cluster import ClusterConfig, jobqueue_cluster, read_cluster_config

        config = (read_cluster_config(args.cluster_config) if args.cluster_config
                  else ClusterConfig(source="(defaults)"))
        client, cluster = jobqueue_cluster(cluster_kind, config)
    else:
        from seacrane.campaign.store import dask_client

        client, cluster = dask_client(args.scheduler, args.workers or os.cpu_count() or 1,
                                      scheduler_file=args.scheduler_file)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _warn_fit(campaign: Any) -> None:
    """The controller-fit warnings (`seacrane.control.linear.fit_warnings`) of the
    campaign's built-in controllers on its first sample (an invalid sample: none)."""
    from seacrane.control.linear import fit_warnings

    try:
        scenario = campaign.scenario(0)
    except SeacraneInputError:
        return
    for line in fit_warnings(scenario, list(campaign.controllers)):
        print(line, file=sys.stderr, flush=True)


def _cmd_run(args: argparse.Namespace, need_operability: bool = False) -> int:
    from seacrane.campaign.spec import load_campaign
    from seacrane.campaign.store import CampaignStore, run_campaign

    workers = _workers(args.workers)
    _check_execution(args)
    campaign = load_campaign(args.file, chunk_size=args.chunk_size)
    if need_operability and campaign.operability is None:
        raise SeacraneInputError(f"{Path(args.file).name}: operability: the campaign has no "
                                 f"[operability] section (a scatter diagram to run over)")
    budget = campaign.check_budget(getattr(args, "force", False))  # before any work
    out = Path(args.out) if args.out else Path("out") / campaign.id
    check_output_folder(out, "--out")
    check_reports(out, campaign, _stored_provenance(out))  # before any work
    _warn_fit(campaign)
    from seacrane.campaign.store import FolderLock

    with FolderLock(out):  # refuse a folder in use before announcing anything
        pass
    args.resume_hint = f"completed chunks are kept; resume with: seacrane campaign resume {out}"
    with _scheduler(args) as client:
        _announce(campaign, out, args, "running")
        print(f"seacrane: {budget}", file=sys.stderr, flush=True)
        run = run_campaign(campaign, out, workers=workers, scheduler=client,
                           runner=args.runner, progress=not args.quiet,
                           force=getattr(args, "force", False), retries=_retries(args),
                           worker_writes=args.worker_writes)
    return _finish(run, CampaignStore.open(out), campaign)


def _cmd_resume(args: argparse.Namespace) -> int:
    from seacrane.campaign.store import CampaignStore, resume_campaign

    workers = _workers(args.workers)
    _check_execution(args)
    store = CampaignStore.open(args.dir)
    campaign = store.campaign()
    check_reports(store.folder, campaign, store.manifest["provenance"], "DIR")
    args.resume_hint = (f"completed chunks are kept; resume with: seacrane campaign resume "
                        f"{args.dir}")
    from seacrane.campaign.store import FolderLock

    with FolderLock(args.dir):  # refuse a folder in use before announcing anything
        pass
    with _scheduler(args) as client:
        _announce(campaign, Path(args.dir), args, "resuming")
        run = resume_campaign(args.dir, workers=workers, scheduler=client,
                              progress=not args.quiet, retries=_retries(args),
                              worker_writes=args.worker_writes)
    return _finish(run, CampaignStore.open(args.dir), campaign)


def _verify_results(store: Any) -> None:
    """``results.parquet`` checked against the chunks (rebuilt from them, with a warning,
    when it differs; `seacrane.campaign.store.CampaignStore.verify_results`)."""
    note = store.verify_results()
    if note is not None:
        print(f"seacrane: warning: {note}", file=sys.stderr)


def _cmd_summary(args: argparse.Namespace) -> int:
    from seacrane.campaign.store import CampaignStore, check_inputs

    store = CampaignStore.open(args.dir)
    check_inputs(store, "summary")
    _verify_results(store)
    write_reports(store, store.campaign())
    return EXIT_OK


def _cmd_operability(args: argparse.Namespace) -> int:
    from seacrane.campaign.store import MANIFEST, CampaignStore

    target = Path(args.file)
    if target.is_dir() and (target / MANIFEST).exists():
        from seacrane.campaign.store import check_inputs

        store = CampaignStore.open(target)
        check_inputs(store, "operability")
        _verify_results(store)
        campaign = store.campaign()
        if campaign.operability is None:
            raise SeacraneInputError(f"{target}: operability: the stored campaign has no "
                                     f"[operability] section")
        if not (target / "results.parquet").exists():
            raise SeacraneInputError(f"{target}: the campaign is incomplete; run "
                                     f"'seacrane campaign resume {target}' first")
        write_reports(store, campaign)
        return EXIT_OK
    return _cmd_run(args, need_operability=True)


def _positive(value: float | None, field: str, low: float, high: float,
              closed_low: bool = False) -> float | None:  # fmt: skip
    if value is None:
        return None
    ok = (low <= value if closed_low else low < value) and value <= high
    if not (math.isfinite(value) and ok):
        raise SeacraneInputError(f"{field}: must be in {'[' if closed_low else '('}{low:g}, "
                                 f"{high:g}], got {value:g}")
    return value


WEATHER_FILES = ("weather.csv", "windows.csv", "weather.md", "weather.png",
                 "weather-windows.png")
"""What ``campaign weather`` writes into ``--out``."""


def _cmd_weather(args: argparse.Namespace) -> int:
    """``campaign weather LIMITS RECORD``: weather windows (`seacrane.campaign.weather`)."""
    from seacrane.campaign import weather as ww
    from seacrane.io import atomic_write_text
    from seacrane.study.plots import save_figure

    t_pop = _positive(args.duration_h, "--duration-h", 0.0, 24.0 * 366)
    t_c = _positive(args.contingency_h, "--contingency-h", 0.0, 24.0 * 366, closed_low=True)
    alpha = _positive(args.alpha, "--alpha", 0.0, 1.0)
    max_gap = _positive(args.max_gap_h, "--max-gap-h", 0.0, 24.0 * 366)
    vessel = _positive(args.vessel_heading_deg, "--vessel-heading-deg", 0.0, 360.0,
                       closed_low=True)
    if vessel is not None and vessel >= 360.0:
        raise SeacraneInputError(f"--vessel-heading-deg: must be in [0, 360), got {vessel:g}")
    heading = ww.parse_heading(args.heading)
    table = ww.read_limits(args.limits)
    controllers = ww.check_controllers(table, args.controller)
    record = ww.read_record(args.record)
    if not np.isfinite(record.period(table.period_kind)).any():
        have = [k for k in ("tp", "tz") if np.isfinite(record.period(k)).any()]
        raise SeacraneInputError(
            f"RECORD: {args.record} has no {table.period_kind} (it has "
            f"{', '.join(have) or 'no period'}); the limits are per {table.period_kind} class "
            f"({table.source}); seacrane does not convert periods silently")
    missing = float(np.mean(~np.isfinite(record.hs)))
    if missing > 0.5:
        print(f"seacrane: warning: {args.record}: {100 * missing:.0f} % of the records have no "
              f"H_s (each is a gap that ends a window); an NDBC real-time file mixes "
              f"10-minute weather rows with the wave rows: use the hourly historical file "
              f"(data/historical/stdmet) or a record of the wave rows only", file=sys.stderr)
    if heading == ww.AUTO:  # resolved per controller, named in the report
        heading_of = {c: ww.resolve_auto(table, c) for c in controllers}
    else:
        heading_of = dict.fromkeys(controllers, heading)
    if heading == "record" and not np.isfinite(record.heading_deg).any():
        raise SeacraneInputError(f"--heading: record: {args.record} has no wave directions "
                                 f"(all missing); give --heading best or a heading in degrees")
    out = Path(args.out) if args.out else Path(table.source).parent / "weather"
    check_output_folder(out, "--out")
    from seacrane.io import check_own_outputs

    check_own_outputs(out, list(WEATHER_FILES))  # never replace a file of the user's
    t_r_s = 3600.0 * (t_pop + (t_c or 0.0))
    stats = {}
    for ctl in controllers:
        valid, work = ww.workable_mask(table, ctl, record, heading=heading_of[ctl],
                                       vessel_heading_deg=vessel or 0.0, alpha=alpha or 1.0)
        stats[ctl] = ww.window_statistics(record.time_s, valid, work, t_r_s,
                                          None if max_gap is None else 3600.0 * max_gap)
    describe = " ".join(dict.fromkeys(ww.heading_description(h, vessel or 0.0, record)
                                      for h in heading_of.values()))
    if (alpha or 1.0) != 1.0:
        describe += f" α = {alpha:g}: workable when H_s ≤ α·OP_LIM."
    title = f"{Path(record.source).name}, limits {Path(table.source).name}"
    out.mkdir(parents=True, exist_ok=True)
    md = ww.weather_markdown(stats, record, table, describe)
    written = [atomic_write_text(out / "weather.csv", ww.weather_csv(stats)),
               atomic_write_text(out / "windows.csv", ww.windows_csv(stats)),
               atomic_write_text(out / "weather.md", md),
               save_figure(ww.weather_figure(stats, title), out / "weather.png"),
               save_figure(ww.windows_figure(stats, title), out / "weather-windows.png")]
    print(md, end="")
    print(f"wrote {', '.join(p.name for p in written)} in {out}", file=sys.stderr)
    return EXIT_OK


def _execution_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=int, metavar="N",
                   help="local worker processes (default: all cores; 1 = in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on a Dask distributed cluster (e.g. tcp://host:8786), or 'local' "
                   "for a local Dask cluster of --workers processes")
    p.add_argument("--scheduler-file", metavar="FILE",
                   help="run on the Dask cluster whose scheduler wrote FILE "
                   "(dask scheduler --scheduler-file FILE)")
    p.add_argument("--cluster", choices=("slurm", "jobqueue-local"),
                   help="start a batch cluster through dask-jobqueue and run on it: 'slurm' "
                   "(sbatch jobs as --cluster-config describes), 'jobqueue-local' (the same "
                   "job scripts run as local processes; for testing)")
    p.add_argument("--cluster-config", metavar="FILE",
                   help="TOML [cluster] table: jobs, cores, processes, memory, walltime, "
                   "queue, account, job_extra_directives, job_script_prologue, ... "
                   "(docs/campaigns.md)")
    p.add_argument("--retries", type=int, metavar="N",
                   help="Dask: how often a chunk is tried again after its task failed or its "
                   "workers died (default 2); past that exit 4 (resumable)")
    p.add_argument("--worker-writes", action="store_true",
                   help="Dask: workers write their chunk files into the results folder "
                   "themselves (it must be on a filesystem shared by client and workers); "
                   "the client only records them")
    p.add_argument("--quiet", action="store_true", help="no progress line")


def add_campaign_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``campaign run | resume | summary | operability`` to a ``seacrane`` parser.

    Parameters
    ----------
    subparsers
        The object returned by ``parser.add_subparsers(...)``; every handler is stored as
        ``func`` (called with the parsed namespace, returns the exit status; raises
        `SeacraneInputError` for bad input).
    """
    camp = subparsers.add_parser(
        "campaign", help="Monte Carlo campaigns and operability over a wave scatter diagram",
        description="Run many paired closed-loop runs drawn from distributions (campaign "
        "TOML, see docs/campaigns.md), with crash-safe chunked results, statistics, and "
        "operability over a wave scatter diagram.",
        epilog="Exit status: 0 ok, 1 some runs failed with an unexpected error, 2 bad input, "
        "4 the Dask cluster failed past --retries, 130 interrupted (after 4 or 130 resume "
        "with 'seacrane campaign resume DIR').")
    sub = camp.add_subparsers(dest="campaign_command", metavar="SUBCOMMAND",
                              parser_class=type(camp))

    def help_and_fail(args: argparse.Namespace) -> int:
        camp.print_help(sys.stderr)
        return EXIT_INPUT

    camp.set_defaults(func=help_and_fail)

    p = sub.add_parser("run", help="run a campaign file into a results folder",
                       description="Run a campaign: every controller on every realisation; "
                       "results in chunks (crash-safe), then results.parquet and summary.")
    p.add_argument("file", metavar="FILE", help="campaign TOML")
    p.add_argument("--out", metavar="DIR", help="results folder (default: out/<campaign id>); "
                   "an existing folder of the same campaign is continued")
    p.add_argument("--chunk-size", type=int, metavar="N",
                   help="samples per result chunk (default: the file's, or ceil(samples/100) "
                   "up to 50)")
    p.add_argument("--runner", default="compiled", choices=("compiled", "interpreted"),
                   help="simulator: 'compiled' (default) or 'interpreted' (a custom runner "
                   "is given from Python, to run_campaign)")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty folder that is not a campaign store (nothing "
                   "there is deleted), and run a campaign estimated above the CPU-time "
                   "budget (24 CPU-hours)")
    _execution_options(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("resume", help="finish an interrupted campaign",
                       description="Run only the chunks that are not on disk yet, then write "
                       "results.parquet and the summary (the campaign comes from the folder's "
                       "manifest).")
    p.add_argument("dir", metavar="DIR", help="results folder")
    _execution_options(p)
    p.set_defaults(func=_cmd_resume)

    p = sub.add_parser("summary", help="statistics of a results folder",
                       description="Per-controller success probability and metric statistics "
                       "with bootstrap intervals, paired differences; writes summary.json/.md "
                       "(and the operability files of an operability campaign).")
    p.add_argument("dir", metavar="DIR", help="results folder")
    p.set_defaults(func=_cmd_summary)

    p = sub.add_parser("operability", help="operability over a wave scatter diagram",
                       description="Run an operability campaign (a campaign file with an "
                       "[operability] section) and write the per-cell success probability, "
                       "limiting Hs per period, operability per controller and the figures; "
                       "given a results folder, only (re)write the analysis.")
    p.add_argument("file", metavar="FILE_OR_DIR", help="campaign TOML or a results folder")
    p.add_argument("--out", metavar="DIR", help="results folder (default: out/<campaign id>)")
    p.add_argument("--chunk-size", type=int, metavar="N", help="samples per result chunk")
    p.add_argument("--runner", default="compiled", choices=("compiled", "interpreted"),
                   help=argparse.SUPPRESS)
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty folder that is not a campaign store, and run "
                   "a campaign estimated above the CPU-time budget (24 CPU-hours)")
    _execution_options(p)
    p.set_defaults(func=_cmd_operability)

    p = sub.add_parser("weather", help="weather windows from a sea-state record and a limit table",
                       description="Workable fraction, workable windows and the expected "
                       "waiting time per month, from an operability study's limits.csv and a "
                       "sea-state record (CSV time,hs,tp[,heading_deg] or an NDBC standard "
                       "meteorological file, plain or .gz). Writes weather.csv, windows.csv, "
                       "weather.md, weather.png and weather-windows.png (docs/campaigns.md).")
    p.add_argument("limits", metavar="LIMITS", help="limits.csv (or the folder that holds it)")
    p.add_argument("record", metavar="RECORD", help="sea-state record: CSV or NDBC stdmet")
    p.add_argument("--duration-h", type=float, required=True, metavar="T_POP",
                   help="planned operation time T_POP [h]")
    p.add_argument("--contingency-h", type=float, default=0.0, metavar="T_C",
                   help="contingency time T_C [h] (default 0); windows must last "
                   "T_R = T_POP + T_C (DNV-ST-N001)")
    p.add_argument("--alpha", type=float, default=1.0, metavar="A",
                   help="alpha factor in (0, 1]: workable when Hs <= A * limit (default 1)")
    p.add_argument("--controller", action="append", metavar="NAME",
                   help="controller of the table (repeatable; default: all)")
    p.add_argument("--heading", default="auto", metavar="auto|best|rose|all|record|DEG",
                   help="heading of the sea states: 'auto' (default: the table's 'best' rows, "
                   "or its only heading), 'best' (best-heading envelope), 'rose' or 'all' "
                   "(the table's rows of that label), 'record' (the record's directions) or "
                   "a fixed heading beta [deg] (180 = head seas)")
    p.add_argument("--vessel-heading-deg", type=float, default=0.0, metavar="PSI",
                   help="compass heading of the bow [deg] for --heading record with an NDBC "
                   "record (beta = PSI - MWD + 180)")
    p.add_argument("--max-gap-h", type=float, metavar="H",
                   help="largest spacing of consecutive records [h] (default 1.5 x the "
                   "median step); a longer one is a gap and ends a window")
    p.add_argument("--out", metavar="DIR", help="output folder (default: weather/ next to "
                   "limits.csv, e.g. in the operability results folder)")
    p.set_defaults(func=_cmd_weather)
    return camp


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line with exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message} (see --help)\n")


def main(argv: list[str] | None = None) -> int:
    """``python -m seacrane.campaign.cli SUBCOMMAND ...`` (= ``seacrane campaign ...``)."""
    parser = _Parser(prog="seacrane")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    add_campaign_parser(sub)
    args = parser.parse_args(["campaign", *(sys.argv[1:] if argv is None else argv)])
    try:
        return int(args.func(args))
    except SeacraneInputError as exc:
        print(f"seacrane: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except SeacraneClusterError as exc:
        print(f"seacrane: error: {exc}", file=sys.stderr)
        return EXIT_CLUSTER
    except KeyboardInterrupt:
        hint = getattr(args, "resume_hint", None) or (
            "completed chunks are kept (seacrane campaign resume DIR)")
        print(f"seacrane: interrupted; {hint}", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
