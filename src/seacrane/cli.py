"""Command line: ``seacrane reproduce | run | compare | animate | check | scenarios |
campaign | tune | fmu``.

Exit status: 0 success, 1 a run diverged (its partial results are still written),
2 bad input (one line on stderr naming the field and what is allowed), 3 an internal error
(a bug: one line; ``--debug`` shows the traceback), 4 a campaign's Dask cluster failed past
its retries (the chunks on disk are kept: ``seacrane campaign resume DIR``), 5 a criterion
of the scenario failed under ``--require-criteria`` (run, compare, reproduce;
`seacrane.study.verdict`), 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import warnings
from pathlib import Path

from seacrane import __version__
from seacrane.errors import SeacraneClusterError, SeacraneInputError, SeacraneWarning
from seacrane.io import check_output_folder
from seacrane.validation import did_you_mean

EXIT_OK, EXIT_DIVERGED, EXIT_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
EXIT_CRITERIA = 5
"""A criterion failed under ``--require-criteria`` (`seacrane.study.verdict.EXIT_CRITERIA`)."""


def _exit(diverged: bool, failed: bool, require: bool) -> int:
    """The status of a command that ran: 1 a run diverged (first), 5 a criterion failed
    under ``--require-criteria``, else 0."""
    if diverged:
        return EXIT_DIVERGED
    return EXIT_CRITERIA if failed and require else EXIT_OK


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line with exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message} (see --help)\n")


def _show_warning(message: Warning | str, category: type[Warning], filename: str,
                  lineno: int, file: object = None, line: str | None = None) -> None:
    """`warnings.showwarning` of the command line: a `SeacraneWarning` as one
    ``seacrane: warning: ...`` line on stderr (other warnings as Python shows them)."""
    if issubclass(category, SeacraneWarning):
        print(f"seacrane: warning: {' '.join(str(message).split())}", file=sys.stderr,
              flush=True)  # fmt: skip
        return
    sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


def _progress(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _warn_fit(scenario: object, names: list[str] | None = None) -> None:
    """One ``seacrane: warning: <controller>: ...`` line on stderr per built-in controller
    whose gains do not fit the scenario's crane (`seacrane.control.linear.fit_warnings`)."""
    from seacrane.control.linear import fit_warnings

    for line in fit_warnings(scenario, names):
        print(line, file=sys.stderr, flush=True)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from seacrane.study.reproduce import default_workers, evaluate_claims, reproduce

    start = time.perf_counter()
    ids = None
    if args.only is not None:
        from seacrane.study.scenarios import builtin_ids

        ids = [i.strip() for i in args.only.split(",") if i.strip()]
        if not ids:
            raise SeacraneInputError(f"--only: give at least one scenario id (built-ins: "
                                     f"{', '.join(builtin_ids())}), got {args.only!r}")
        unknown = [i for i in ids if i not in builtin_ids()]
        if unknown:
            raise SeacraneInputError(
                f"--only: unknown scenario id {unknown[0]!r}"
                f"{did_you_mean(unknown[0], builtin_ids())}; built-ins: {', '.join(builtin_ids())}"
            )
        if len(set(ids)) != len(ids):
            raise SeacraneInputError(f"--only: a scenario id is named twice in {args.only!r}")
    check_output_folder(args.out)
    _progress(f"seacrane {__version__}: reproducing {len(ids) if ids else 'all'} scenarios "
              f"into {args.out}/")
    metrics, results = reproduce(args.out, ids, engine=args.engine, bar=True,
                                 workers=default_workers())
    from seacrane.study.reproduce import THREE_D_CLAIMS

    for what, group in (("of the paper", False), ("of 3-D operation", True)):
        rows = [(c, h) for c, _, h in evaluate_claims(metrics)
                if c.required and c.ran(metrics) and (c in THREE_D_CLAIMS) == group]
        if rows:
            held = sum(h for _, h in rows)
            print(f"{held} of {len(rows)} required claims {what} hold "
                  f"(see {Path(args.out) / 'claims.md'})")
    failed = _print_reproduce_verdicts(results, metrics)
    print(f"wrote {Path(args.out) / 'results.json'} in {time.perf_counter() - start:.1f} s")
    return _exit(not all(r.ok for r in results.values()), failed, args.require_criteria)


def _print_reproduce_verdicts(results: dict, metrics: dict) -> bool:
    """One verdict line per scenario run by ``reproduce`` (its criteria held, and which
    failed; `seacrane.study.verdict`); True when a criterion failed."""
    from seacrane.study.reproduce import FULL_SCALE, full_scale_scenario
    from seacrane.study.scenarios import builtin_ids, load_scenario
    from seacrane.study.verdict import verdict, verdict_summary

    scaled = {f"{sid}-full-scale": sid for sid in FULL_SCALE}
    print("verdict of each scenario's [criteria] (seacrane run SCENARIO: per criterion):")
    width = max((len(k) for k in results), default=0)
    failed = False
    for key in results:
        if key not in scaled and key not in builtin_ids():
            continue  # not a scenario reproduce names (none today)
        sc = full_scale_scenario(scaled[key]) if key in scaled else load_scenario(key)
        judged = verdict(sc, metrics[key])
        failed |= not all(j.passed for j in judged)
        print(f"  {key:<{width}} {verdict_summary(judged)}")
    return failed


def _seed_option(seed: int | None) -> int | None:
    """``--seed`` checked (an integer in [0, 2^63 - 1]); it replaces the scenario file's
    seed before the sea is drawn from it (`load_scenario`)."""
    from seacrane.loop.config import MAX_SEED

    if seed is not None and not 0 <= seed <= MAX_SEED:
        raise SeacraneInputError(f"--seed: must be an integer in [0, 2^63 - 1], got {seed}")
    return seed


def _keep_inputs(folder: Path, names: list[str], scenario: str,
                 controllers: tuple[str, ...] = ()) -> None:
    """Refuse to write ``names`` into ``folder`` when one of them is a file the scenario
    ``scenario`` (or a user controller of ``controllers``) reads: writing would destroy it
    (``--out`` the scenario's folder with ``id = "roll"`` beside ``roll.csv``), or a file
    seacrane did not write (`seacrane.io.check_own_outputs`)."""
    import os

    from seacrane.control.user import is_user_spec, split_spec
    from seacrane.study.scenarios import scenario_inputs

    inputs = scenario_inputs(scenario)
    inputs.update({f"controller {c}": split_spec(c)[0] for c in controllers if is_user_spec(c)})
    for name in names:
        target = folder / name
        if not target.exists():
            continue
        for field, path in inputs.items():
            try:
                same = os.path.samefile(target, path)
            except OSError:
                continue
            if same:
                raise SeacraneInputError(
                    f"--out: writing {name} into {folder} would overwrite {field} "
                    f"({str(path)!r}), an input of the run; choose another --out folder")
    from seacrane.io import check_own_outputs

    check_own_outputs(folder, names)


SUMMARY_LEAD = ("payload_band_radius_m", "sway_band_rad", "delta_band_rad")
"""The metrics `seacrane run` prints first: the horizontal payload error and the sway in
both planes (θ, δ), so that an out-of-plane swing is not hidden below in-plane numbers."""

RUN_FORMATS = ("csv", "npz", "mat")
"""The run files `seacrane run --format` writes."""


def _run_formats(text: str) -> list[str]:
    """``--format``'s list, validated (each of `RUN_FORMATS` once)."""
    items = [f.strip() for f in str(text).split(",")]
    for item in items:
        if item not in RUN_FORMATS:
            from seacrane.validation import did_you_mean

            raise SeacraneInputError(f"--format: unknown format {item!r}"
                                     f"{did_you_mean(item, RUN_FORMATS)}; allowed: "
                                     f"{', '.join(RUN_FORMATS)}")  # fmt: skip
    if len(set(items)) != len(items):
        raise SeacraneInputError(f"--format: each format at most once, got {text!r}")
    return items


def _cmd_run(args: argparse.Namespace) -> int:
    from seacrane.loop.metrics import METRICS, compute_all
    from seacrane.loop.simulate import simulate
    from seacrane.study.plots import save_figure, scenario_figure
    from seacrane.study.scenarios import load_scenario

    formats = _run_formats(args.format)
    if args.controller is not None:  # the name's syntax before any output is made
        from seacrane.control.dispatch import parse_controller_list

        parse_controller_list(args.controller, "--controller")
    scenario = load_scenario(args.scenario, seed=_seed_option(args.seed))
    out = check_output_folder(args.out)
    if args.integrator_step is not None:
        try:
            scenario = scenario.with_simulation(integrator_step=args.integrator_step)
        except SeacraneInputError as exc:
            raise SeacraneInputError(f"--integrator-step: {exc}") from None
    written = [*formats, "png", "metrics.json"]
    _keep_inputs(out, [f"{scenario.id}.{ext}" for ext in written],
                 args.scenario, () if args.controller is None else (args.controller,))
    start = time.perf_counter()
    from seacrane.loop.guarded import (
        ControllerFailedError,
        check_timeout,
        simulate_guarded,
        user_spec,
    )

    spec = user_spec(scenario, args.controller)  # user code: built and run under the watchdog
    if spec is None:
        _warn_fit(scenario, None if args.controller is None else [args.controller])
    limit = check_timeout(getattr(args, "controller_timeout", None))
    controller = None
    if spec is not None:
        try:
            result = simulate_guarded(scenario, spec, engine=args.engine, limit_s=limit)
        except ControllerFailedError as exc:
            print(f"seacrane: controller failed: {exc}; no result written", file=sys.stderr)
            return EXIT_DIVERGED
    elif args.controller is not None:
        from seacrane.control.dispatch import make_controller

        try:
            controller = make_controller(args.controller, scenario)
        except SeacraneInputError as exc:
            raise SeacraneInputError(f"--controller: {str(exc).removeprefix('controller: ')}"
                                     ) from None  # fmt: skip
    if spec is None:
        result = simulate(scenario, controller, engine=args.engine)
    wall = time.perf_counter() - start
    metrics = compute_all(result)
    from seacrane.study.verdict import verdict, verdict_json, verdict_lines

    judged = verdict(scenario, metrics)
    if "csv" in formats:
        result.to_csv(out / f"{scenario.id}.csv")
    if "npz" in formats:
        result.to_npz(out / f"{scenario.id}.npz")
    if "mat" in formats:
        from seacrane.study.scenarios import scenario_source

        result.to_mat(out / f"{scenario.id}.mat", metrics, scenario_source(args.scenario)[0])
    heading = f"{scenario.id}: {scenario.title}"
    if args.controller is not None:  # the title names the scenario's own controller
        heading = (f"{scenario.id} with controller {args.controller} (instead of the "
                   f"scenario's own): {scenario.title}")
    save_figure(scenario_figure(result, heading), out / f"{scenario.id}.png")
    from seacrane.io import atomic_write_text

    atomic_write_text(
        out / f"{scenario.id}.metrics.json",
        json.dumps({**{k: (v if math.isfinite(v) else None) for k, v in metrics.items()},
                    "verdict": verdict_json(judged)}, indent=2)
        + "\n",
    )
    print(f"{heading} ({wall:.2f} s wall)")
    print(f"  controller: {result.meta.get('controller', args.controller)} (recorded in the "
          "run's metadata)")
    width = max(len(name) for name in metrics)
    for name in (*SUMMARY_LEAD, *(n for n in metrics if n not in SUMMARY_LEAD)):
        print(f"  {name:<{width}} {metrics[name]:12.6g} {METRICS[name][0]}")
    for line in verdict_lines(judged):
        print(line)
    print(f"wrote {out / scenario.id}.{{{','.join(written)}}}")
    if not result.ok:
        what = "controller failed" if result.status == "failed" else "run diverged"
        print(f"seacrane: {what}: {result.message}; partial results kept", file=sys.stderr)
        return EXIT_DIVERGED
    return _exit(False, not all(j.passed for j in judged), args.require_criteria)


def _cmd_compare(args: argparse.Namespace) -> int:
    from seacrane.study.compare import compare, parse_controller_list, parse_metric_list
    from seacrane.study.scenarios import load_scenario

    names = parse_controller_list(args.controllers)
    columns = None if args.metrics is None else parse_metric_list(args.metrics)
    scenario = load_scenario(args.scenario, seed=_seed_option(args.seed))
    check_output_folder(args.out)
    _keep_inputs(Path(args.out), [f"{scenario.id}.compare.{ext}" for ext in ("csv", "md", "png")],
                 args.scenario, tuple(names))
    from seacrane.control.dispatch import make_controller
    from seacrane.control.user import is_user_spec
    from seacrane.loop.guarded import ControllerFailedError, build_guarded, check_timeout

    limit = check_timeout(args.controller_timeout)
    for name in names:  # every controller builds before the first run starts (user code
        if is_user_spec(name):  # in a guard process, under the watchdog)
            try:
                build_guarded(scenario, name, limit_s=limit, field="--controllers")
            except ControllerFailedError as exc:
                print(f"seacrane: controller failed: {exc}; nothing run", file=sys.stderr)
                return EXIT_DIVERGED
            continue
        try:
            make_controller(name, scenario)
        except SeacraneInputError as exc:
            raise SeacraneInputError(f"--controllers: {str(exc).removeprefix('controller: ')}"
                                     ) from None  # fmt: skip
    _warn_fit(scenario, names)
    _progress(f"comparing {', '.join(names)} on {scenario.id} (paired, seed {scenario.seed})")
    from seacrane.progress import ProgressBar

    with ProgressBar(len(names), "compare", "runs") as meter:
        def advance(line: str) -> None:
            if "DIVERGED" in line:
                meter.write(line)
            meter.advance(1, note=line.split("]", 1)[-1].split()[0])

        try:
            metrics, results = compare(scenario, names, args.out, progress=advance,
                                 engine=args.engine, columns=columns, controller_timeout=limit)
        except ControllerFailedError as exc:
            print(f"seacrane: controller failed: {exc}; no comparison written",
                  file=sys.stderr)
            return EXIT_DIVERGED
    out = Path(args.out) / f"{scenario.id}.compare"
    print((Path(f"{out}.md")).read_text(), end="")
    from seacrane.study.verdict import verdict, verdict_lines

    failed = False
    for name, m in metrics.items():
        judged = verdict(scenario, m)
        failed |= not all(j.passed for j in judged)
        lines = verdict_lines(judged)
        print(f"{name}: {lines[0]}")
        for line in lines[1:]:
            print(line)
    print(f"wrote {out}.{{csv,md,png}}")
    return _exit(not all(r.ok for r in results.values()), failed, args.require_criteria)


def _cmd_fmu_export(args: argparse.Namespace) -> int:
    import zipfile

    from seacrane.fmu import PARTS, export_fmu

    out = Path(args.out)
    if out.suffix != ".fmu":
        raise SeacraneInputError(f"--out: an FMU file name ends in .fmu, got {str(out)!r}")
    if out.exists() or out.is_symlink():
        ours = out.is_file() and zipfile.is_zipfile(out)
        if ours:
            with zipfile.ZipFile(out) as z:
                ours = "resources/seacrane_fmu.json" in z.namelist()
        if not ours:
            raise SeacraneInputError(f"--out: {str(out)!r} exists and is not an FMU seacrane "
                                     "wrote; remove it or choose another file")
    if not out.parent.is_dir():
        raise SeacraneInputError(f"--out: the folder {str(out.parent)!r} does not exist")
    if not os.access(out.parent, os.W_OK):
        raise SeacraneInputError(f"--out: the folder {str(out.parent)!r} is not writable")
    start = time.perf_counter()
    path = export_fmu(args.scenario, out, part=args.part)
    print(f"wrote {path} ({PARTS[args.part]}, FMI 2.0 co-simulation, "
          f"{path.stat().st_size / 1e6:.2f} MB) in {time.perf_counter() - start:.1f} s")
    return EXIT_OK


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from seacrane.study.reproduce import FULL_SCALE, FULL_SCALE_FACTOR
    from seacrane.study.scenarios import builtin_ids, load_scenario

    full = [f"{sid}-full-scale" for sid in FULL_SCALE]
    width = max(len(sid) for sid in [*builtin_ids(), *full])
    for sid in builtin_ids():
        sc = load_scenario(sid)
        print(f"{sid:<{width}} {sc.paper:<22} {sc.title}")
    for sid, name in zip(FULL_SCALE, full, strict=True):
        print(f"{name:<{width}} {'(reproduce only)':<22} {sid} Froude-scaled "
              f"x{FULL_SCALE_FACTOR:g} to the full-scale ship with a ship-to-shore crane's "
              f"drive limits, made by 'seacrane reproduce' (not an id for run)")
    return EXIT_OK


def _cmd_check(args: argparse.Namespace) -> int:
    """Validate scenario and campaign files (and pack each scenario for the loop) without
    running them."""
    import tomllib

    from seacrane.io import read_input_text
    from seacrane.loop.simulate import prepare
    from seacrane.study.scenarios import builtin_ids, load_scenario

    for name in args.files:
        is_campaign = False
        if name not in builtin_ids() and Path(name).suffix == ".toml":
            try:
                is_campaign = isinstance(tomllib.loads(read_input_text(name, "scenario")).get(
                    "campaign"), dict)
            except (tomllib.TOMLDecodeError, RecursionError):
                pass  # load_scenario reports it
        if is_campaign:
            from seacrane.campaign.spec import load_campaign

            campaign = load_campaign(name)
            invalid = []
            for i in range(min(campaign.samples, 5)):  # the first samples build and pack
                try:
                    prepare(campaign.scenario(i), traces=False)
                except SeacraneInputError as exc:
                    invalid.append(f"sample {i} is invalid ({exc})")
            note = "; " + "; ".join(invalid[:2]) + " (an invalid sample is a row)" if (
                invalid) else ""
            print(f"{name}: ok (campaign {campaign.id}: {campaign.n_runs} runs in "
                  f"{campaign.n_chunks} chunks){note}")
            continue
        scenario = load_scenario(name)
        prepare(scenario, traces=False)
        sim = scenario.simulation
        print(f"{name}: ok (scenario {scenario.id}: {sim.samples} control periods of "
              f"{sim.substeps} RK4 steps, about {sim.memory_bytes / 2**20:.3g} MiB)")
        import numpy as np

        from seacrane.control.linear import closed_loop_poles, format_poles, own_controller_name

        own = own_controller_name(scenario)
        if own is not None:
            try:
                poles = format_poles(closed_loop_poles(scenario, own))
            except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
                poles = f"not available ({type(exc).__name__})"
            print(f"  {own}: closed-loop poles on the nominal crane (linearised, sampled at "
                  f"T_s = {sim.control_period:g} s): {poles} rad/s")
            _warn_fit(scenario)
    return EXIT_OK


def _engine_option(p: argparse.ArgumentParser, default: str = "auto") -> None:
    p.add_argument("--engine", choices=("auto", "compiled", "interpreted"), default=default,
                   help="auto: compiled by numba once that pays (the kernel is cached, or "
                   "the runs add up to more than its compile time), else the same code run "
                   "by CPython; compiled; or interpreted (readable, for debugging). The "
                   f"results are the same bit for bit (default: {default})")


def _require_criteria_option(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--require-criteria", action="store_true",
                   help=f"exit 5 when {what} (the verdict lines: "
                   "[criteria], or its defaults scaled from the lab; docs/inputs.md); "
                   "without it the verdict is printed only. Exit 1 (a run diverged) comes "
                   "first")


def _controller_timeout_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--controller-timeout", type=float, metavar="SECONDS",
                   help="wall-clock limit of each run of a user controller (default: 600 s); "
                   "a run that overruns it is stopped: 'controller failed', exit 1")


def _load_run(source: str) -> object:
    """A finished run (``.npz`` written by ``seacrane run``) or a scenario to run now."""
    path = Path(source)
    if path.suffix.lower() == ".npz":
        from seacrane.io import read_input_bytes
        from seacrane.loop.result import SimulationResult

        data = read_input_bytes(path, "run")
        try:
            import io as _io
            import zipfile

            from seacrane.loop.config import MEMORY_BUDGET_BYTES

            with zipfile.ZipFile(_io.BytesIO(data)) as archive:  # no zip bomb
                size = sum(info.file_size for info in archive.infolist())
            if size > MEMORY_BUDGET_BYTES:
                raise SeacraneInputError(f"{path.name}: unpacks to {size} bytes, more than "
                                         f"the {MEMORY_BUDGET_BYTES} a run may hold")
            return SimulationResult.from_npz(_io.BytesIO(data))
        except SeacraneInputError:
            raise
        except Exception as exc:  # noqa: BLE001 - any damage to the file is bad input
            raise SeacraneInputError(f"{path.name}: not a run written by seacrane run "
                                     f"({type(exc).__name__}: {exc})") from None
    from seacrane.loop.simulate import simulate
    from seacrane.study.scenarios import load_scenario

    return simulate(load_scenario(source))


def _cmd_animate(args: argparse.Namespace) -> int:
    from seacrane.study.animation import animate, check_output, plan_animation

    out = check_output(args.out)  # the format, and ffmpeg for .mp4, before any work
    check_output_folder(out.parent if str(out.parent) else ".")
    for name, value, lo, hi in (("--fps", args.fps, 0.0, 60.0), ("--speed", args.speed, 0.0,
                                                                  100.0)):
        if not (math.isfinite(value) and lo < value <= hi):
            raise SeacraneInputError(f"{name}: must be in ({lo:g}, {hi:g}], got {value:g}")
    if not 30 <= args.dpi <= 300:
        raise SeacraneInputError(f"--dpi: must be in [30, 300], got {args.dpi}")
    if args.until is not None and not (math.isfinite(args.until) and args.until > 0.0):
        raise SeacraneInputError(f"--until: must be a time > 0 s, got {args.until:g}")
    result, frames = plan_animation(_load_run(args.run), args.fps, args.speed, args.dpi,
                                    args.until, Path(args.run).name)
    _progress(f"animating {result.scenario_id} ({result.time[-1]:.4g} s, {frames.size} "
              f"frames) into {out}")
    start = time.perf_counter()
    animate(result, out, fps=args.fps, speed=args.speed, dpi=args.dpi)
    print(f"wrote {out} ({time.perf_counter() - start:.1f} s)")
    return EXIT_OK if result.ok else EXIT_DIVERGED


def _tune_command_line(args: argparse.Namespace, baselines: list[str]) -> str:
    """The tune's command with every option spelled out (tune.md; it reproduces it)."""
    import shlex

    parts = ["seacrane", "tune", args.file, "--controller", args.controller, "--out",
             args.out, "--method", args.method, "--objective", args.objective, "--seed",
             str(args.seed), "--population", str(args.population), "--generations",
             str(args.generations), "--realisations", str(args.realisations), "--held-out",
             str(args.held_out)]
    if args.objective == "cvar":
        parts += ["--alpha", f"{args.alpha:g}"]
    for flag, value in (("--gains", args.gains), ("--bounds", args.bounds)):
        if value is not None:
            parts += [flag, value]
    parts += ["--baselines", ",".join(baselines) if baselines else "none"]
    if args.controller_timeout is not None:
        parts += ["--controller-timeout", f"{args.controller_timeout:g}"]
    if args.force:
        parts += ["--force"]
    return shlex.join(parts)


def _cmd_tune(args: argparse.Namespace) -> int:
    from seacrane.campaign.tune import CHECKPOINT
    from seacrane.control.dispatch import CONTROLLERS, parse_controller_list
    from seacrane.control.user import is_user_spec
    from seacrane.loop.guarded import check_timeout

    start = time.perf_counter()
    if not is_user_spec(args.controller) and args.controller not in CONTROLLERS:
        raise SeacraneInputError(f"--controller: unknown controller {args.controller!r}"
                                 f"{did_you_mean(args.controller, CONTROLLERS)}; allowed: "
                                 f"{', '.join(CONTROLLERS)} or path/to/file.py:name with "
                                 f"TUNABLE")
    if is_user_spec(args.controller):
        parse_controller_list(args.controller, "--controller")  # the file exists
    for name, value, lo, hi in (("--population", args.population, 5, 10000),
                                ("--generations", args.generations, 0, 100000)):
        if not lo <= value <= hi:
            raise SeacraneInputError(f"{name}: must be an integer in [{lo}, {hi}], got {value}")
    limit = check_timeout(args.controller_timeout)
    out = check_output_folder(args.out)
    ckpt = out / CHECKPOINT
    if args.resume and not ckpt.is_file():
        raise SeacraneInputError(f"--resume: {str(out)!r} holds no {CHECKPOINT} to continue")
    if not args.resume and (ckpt.exists() or ckpt.is_symlink()):
        raise SeacraneInputError(f"--out: {str(out)!r} holds the checkpoint of a tune; give "
                                 f"--resume to continue it, or another --out folder")
    if args.baselines is not None and args.baselines.strip() != "none":
        for b in (b.strip() for b in args.baselines.split(",") if b.strip()):
            if not b.endswith(".json"):
                parse_controller_list(b, "--baselines")
            elif not Path(b).is_file():
                raise SeacraneInputError(f"--baselines: no such file {b!r}")
    from seacrane.campaign.tune import ControllerGuard

    # a user controller is imported and run only in its guard process, one for the tune
    with ControllerGuard(limit) as guard:
        return _tune_in(args, out, ckpt, guard, start)


def _tune_baselines(args: argparse.Namespace, campaign: object, kind: str) -> list[str]:
    """The held-out baselines: ``--baselines``, else a campaign's other controllers (none
    for a scenario)."""
    if args.baselines is None:
        controllers = getattr(campaign, "controllers", ())
        return [c for c in controllers if c != args.controller] if kind == "campaign" else []
    if args.baselines.strip() == "none":
        return []
    return [b.strip() for b in args.baselines.split(",") if b.strip()]


def _tune_in(args: argparse.Namespace, out: Path, ckpt: Path, guard: object,
             start: float) -> int:
    from seacrane.campaign.tune import (
        build_spec,
        check_budget,
        failure_text,
        held_out_comparison,
        load_problem,
        output_names,
        tune,
        write_outputs,
    )
    from seacrane.io import check_own_outputs
    from seacrane.progress import ProgressBar

    estimate: list[str] = []

    def budget(campaign: object, kind: str) -> None:  # before the realisations are drawn
        estimate.append(check_budget(
            campaign, args.controller, realisations=args.realisations,  # type: ignore[arg-type]
            held_out=args.held_out, population=args.population,
            generations=args.generations, baselines=_tune_baselines(args, campaign, kind),
            force=args.force))

    problem, sha = load_problem(args.file, args.controller, args.realisations, args.held_out,
                                args.seed, before_draw=budget)
    baselines = _tune_baselines(args, problem.campaign, problem.source_kind)
    spec = build_spec(args.file, args.controller, problem, gains=args.gains,
                      bounds=args.bounds, method=args.method, objective=args.objective,
                      alpha=args.alpha, seed=args.seed, population=args.population,
                      generations=args.generations, realisations=args.realisations,
                      held_out=args.held_out, baselines=baselines, source_sha256=sha,
                      guard=guard)  # type: ignore[arg-type]
    names = output_names(problem.base_id)
    check_own_outputs(out, names)
    command = _tune_command_line(args, baselines)
    gains = ", ".join(g.path for g in spec.gains)
    _progress(f"seacrane {__version__}: tuning {args.controller} ({gains}) on "
              f"{args.realisations} realisations of {args.file} ({spec.method}, population "
              f"{spec.population}, {spec.generations} generations; {estimate[0]}) into "
              f"{out}/")
    args.resume_hint = (f"the finished generations are kept in {ckpt}; continue with: "
                        f"{command} --resume")
    total = (spec.generations + 1) * spec.population * spec.realisations
    with ProgressBar(total, "tune", "runs", enabled=False if args.quiet else None) as bar:
        result = tune(spec, problem, checkpoint=ckpt, resume_from=ckpt if args.resume else None,
                      bar=bar, guard=guard)  # type: ignore[arg-type]
    if result.failed_runs:  # a user controller's: one line, the first with its reason
        _progress("seacrane: warning: " + failure_text("on the tuning set", result.failed_runs,
                                                       result.first_failure))
    held = held_out_comparison(result, guard=guard)  # type: ignore[arg-type]
    if held.get("failed_runs"):
        _progress("seacrane: warning: " + failure_text("on the held-out set",
                                                       held["failed_runs"],
                                                       held["first_failure"]))
    write_outputs(result, held, out, command)
    decision = held["acceptance"]
    if not decision["write"]:  # one line: the start is kept, and why
        _progress(f"seacrane: {decision['rule']}; {names[0]} not written (tune.md says "
                  f"why)")
    b, t = result.before_score, result.tuned_score
    print(f"{'tuned' if decision['write'] else 'best candidate'} "
          f"{', '.join(f'{k} = {v:.4g}' for k, v in result.tuned.items())}")
    print(f"tuning set: objective {b.objective:.4g} -> {t.objective:.4g} (successes "
          f"{b.successes} -> {t.successes} of {t.runs})")
    for label, e in held["controllers"].items():
        s = e["success"]
        print(f"held-out {label}: P(success) {s['estimate']:.3f} [{s['low']:.3f}, "
              f"{s['high']:.3f}] ({s['k']}/{s['n']}), {e['diverged']} diverged")
    if not decision["write"]:  # exit 1 only if the start, kept, diverged (or failed)
        print(f"kept the start; wrote {out / 'tune.md'}, report.html in "
              f"{time.perf_counter() - start:.1f} s")
        before_label = next(iter(k for k in held["controllers"] if k.endswith("(before)")))
        return EXIT_OK if held["controllers"][before_label]["diverged"] == 0 else EXIT_DIVERGED
    print(f"wrote {out / names[0]}, tune.md, report.html in "
          f"{time.perf_counter() - start:.1f} s")
    tuned_label = next(iter(k for k in held["controllers"] if k.endswith("(tuned)")))
    return EXIT_OK if held["controllers"][tuned_label]["diverged"] == 0 else EXIT_DIVERGED


def build_parser() -> argparse.ArgumentParser:
    """The ``seacrane`` argument parser."""
    parser = _Parser(
        prog="seacrane",
        description="Anti-sway control of container cranes on ships at sea: reproduce the "
        "paper 'Fuzzy sliding mode control of an offshore container crane' and run scenarios.",
        epilog="Exit status: 0 ok, 1 a run diverged or a user controller failed (partial "
        "results kept), 2 bad input, 3 an internal error (a bug; --debug shows the "
        "traceback), 4 a campaign's cluster failed, 5 a criterion failed under "
        "--require-criteria (run, compare, reproduce), 130 interrupted.",
    )
    parser.add_argument("--version", action="version", version=f"seacrane {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="on an internal error, print the Python traceback")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    from seacrane.control.dispatch import CONTROLLERS

    builtin_controllers = ", ".join(CONTROLLERS)  # the registry, not a list kept by hand

    p = sub.add_parser("reproduce", help="run every built-in scenario and check the claims",
                       description="Run every built-in scenario; write results.json, "
                       "claims.md, one CSV and one PNG per scenario into --out.")
    p.add_argument("--out", default="out", help="output folder (default: out)")
    p.add_argument("--only", metavar="IDS", help="comma-separated subset of scenario ids")
    _engine_option(p, "compiled")
    _require_criteria_option(p, "a criterion of a built-in scenario's run fails")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("run", help="run one scenario (built-in id or TOML file)",
                       description="Run one scenario and write its CSV, NPZ, PNG and metrics.")
    p.add_argument("scenario", metavar="SCENARIO_ID_OR_TOML")
    p.add_argument("--out", default="out", help="output folder (default: out)")
    p.add_argument("--seed", type=int, help="override the scenario's seed (the sea and the "
                   "sensor noise are drawn from it)")
    p.add_argument("--integrator-step", type=float, metavar="SECONDS",
                   help="override the RK4 step (must divide the control period)")
    p.add_argument("--controller", metavar="NAME",
                   help=f"run another controller: {builtin_controllers}, or a user controller "
                   "path/to/file.py:name (docs/controllers.md)")
    p.add_argument("--format", default="csv,npz", metavar="LIST",
                   help="comma-separated run files to write: csv, npz, mat (MATLAB: signals "
                   "with units, metrics, the scenario; docs/interop.md); default: csv,npz "
                   "(the PNG and the metrics JSON are always written)")
    _engine_option(p)
    _controller_timeout_option(p)
    _require_criteria_option(p, "a criterion of the scenario fails")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("compare", help="compare controllers on one scenario (paired runs)",
                       description="Run several controllers on the same scenario, seed, sea "
                       "and sensor noise; write a metrics table (CSV + Markdown) and an "
                       "overlay figure.")
    p.add_argument("scenario", metavar="SCENARIO_ID_OR_TOML")
    p.add_argument("--controllers", default="fsmc,smc,lqr,zvd",
                   help=f"comma-separated: {builtin_controllers} or path/to/file.py:name "
                   "(default: fsmc,smc,lqr,zvd)")
    p.add_argument("--metrics", metavar="NAMES",
                   help="comma-separated metrics for the table (or 'all'; the CSV has every "
                   "metric); default: the band, settling, sway and effort metrics, plus the "
                   "3-D, hoist and touchdown ones where the scenario has them")
    p.add_argument("--seed", type=int, help="override the scenario's seed (the sea and the "
                   "sensor noise are drawn from it)")
    p.add_argument("--out", default="out", help="output folder (default: out)")
    _engine_option(p)
    _controller_timeout_option(p)
    _require_criteria_option(p, "a criterion of the scenario fails for any controller")
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser("animate", help="animate a run: ship, crane, rope and payload",
                       description="Animate one run: the ship rolling, pitching and heaving "
                       "with the crane, trolley, rope and payload, from astern and from the "
                       "beam, with the payload error and the sway. RUN_OR_SCENARIO is a "
                       ".npz written by 'seacrane run', a built-in id or a scenario TOML "
                       "(run first).")
    p.add_argument("run", metavar="RUN_OR_SCENARIO")
    p.add_argument("--out", required=True, help="output file: .gif, .html (self-contained) "
                   "or .mp4 (needs ffmpeg)")
    p.add_argument("--fps", type=float, default=12.0, help="frames per second (default 12)")
    p.add_argument("--speed", type=float, default=1.0,
                   help="screen time per simulated time (default 1: real time)")
    p.add_argument("--dpi", type=int, default=72, help="frame resolution (default 72)")
    p.add_argument("--until", type=float, metavar="SECONDS",
                   help="animate the run up to this time only (default: the whole run)")
    p.set_defaults(func=_cmd_animate)

    p = sub.add_parser("check", help="validate scenario or campaign files without running",
                       description="Validate scenario and campaign TOML files (every field, "
                       "the files they read, the memory a run needs) without running them; "
                       "exit 0 when all are valid, 2 with one line naming the first bad "
                       "field otherwise.")
    p.add_argument("files", metavar="FILE", nargs="+",
                   help="scenario TOML, built-in scenario id, or campaign TOML")
    p.set_defaults(func=_cmd_check)

    p = sub.add_parser("scenarios", help="list the built-in scenarios",
                       description="List the built-in scenarios with the figure they reproduce.")
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser("fmu", help="FMI 2.0 co-simulation FMUs of a scenario (extra fmu)",
                       description="Export a scenario's closed loop, plant or controller as an "
                       "FMI 2.0 co-simulation FMU (pythonfmu) for fmpy, OSP's libcosim and "
                       "other masters (docs/interop.md).")
    fmu = p.add_subparsers(dest="fmu_command", metavar="COMMAND", parser_class=_Parser)
    p.set_defaults(func=lambda a: (p.print_help(), EXIT_INPUT)[1])
    q = fmu.add_parser("export", help="write an FMU of a scenario",
                       description="Write an FMU of a scenario: the closed loop (outputs named "
                       "as the run CSV's columns), its plant (drive forces in, sensor "
                       "readings out) or its controller (readings in, forces out).")
    q.add_argument("scenario", metavar="SCENARIO_ID_OR_TOML")
    q.add_argument("--out", required=True, metavar="FILE.fmu", help="the FMU to write")
    q.add_argument("--part", default="loop", choices=("loop", "plant", "controller"),
                   help="what the FMU holds (default: loop)")
    q.set_defaults(func=_cmd_fmu_export)

    from seacrane.campaign.cli import add_campaign_parser

    add_campaign_parser(sub)

    p = sub.add_parser(
        "tune", help="optimise a controller's gains over a campaign's realisations",
        description="Optimise the gains of a controller (built-in or a user factory with "
        "TUNABLE) over realisations drawn by a campaign file (or a scenario with the default "
        "spreads: masses, rope, seeds), with common random numbers, and report before, tuned "
        "and baselines on a held-out set of realisations (docs/controllers.md).",
        epilog="Writes ID-tuned.toml, tune.md, tune.json, convergence.png, report.html and "
        "tune-checkpoint.json into --out; ID-tuned.toml only when the tuned gains are not "
        "worse than the start (the scenario's gains) on the held-out set: otherwise it "
        "keeps the start, says why (stderr, tune.md) and exits 0. Exit status: 0 ok, 1 "
        "the tuned controller (or the start, kept) "
        "diverged (or failed) on a held-out realisation, 2 bad input (a tune estimated "
        "above 24 CPU-hours without --force; a checkpoint that is damaged or whose scores "
        "its re-simulation contradicts), 130 interrupted (continue with --resume).")
    p.add_argument("file", metavar="FILE", help="campaign TOML, scenario TOML or built-in id")
    p.add_argument("--controller", required=True, metavar="NAME",
                   help=f"the controller to tune: {builtin_controllers}, or "
                   "path/to/file.py:name (a factory with TUNABLE)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--method", default="de", choices=("de", "cmaes"),
                   help="differential evolution (scipy, default) or CMA-ES (extra 'tune')")
    p.add_argument("--objective", default="success", choices=("success", "cvar"),
                   help="'success': Wilson lower bound of P(success), then force total "
                   "variation (default); 'cvar': CVaR of the payload band")
    p.add_argument("--alpha", type=float, default=0.9,
                   help="CVaR level (default 0.9: the mean of the worst 10 %%)")
    p.add_argument("--seed", type=int, default=0,
                   help="optimiser seed (and the realisations' for a scenario); default 0")
    p.add_argument("--population", type=int, default=20,
                   help="candidates per generation (default 20, at least 5)")
    p.add_argument("--generations", type=int, default=10,
                   help="generations after the initial population (default 10)")
    p.add_argument("--realisations", type=int, default=100,
                   help="tuning realisations (default 100)")
    p.add_argument("--held-out", type=int, default=200,
                   help="held-out realisations the result is reported on (default 200)")
    p.add_argument("--gains", metavar="PATHS",
                   help="tune only these comma-separated gains (default: all of the "
                   "controller's, docs/controllers.md)")
    p.add_argument("--bounds", metavar="SPEC",
                   help="bounds per gain: 'controller.k1=0.5:5,controller.k2=1:20:lin' "
                   "(default: the scenario's value x/÷ 10, log scale)")
    p.add_argument("--baselines", metavar="LIST",
                   help="controllers compared on the held-out set (names, or tune.json of "
                   "an earlier tune on the same realisations); default: a campaign's other "
                   "controllers, none for a scenario; 'none' for none")
    p.add_argument("--resume", action="store_true",
                   help="continue the tune whose checkpoint is in --out")
    p.add_argument("--controller-timeout", type=float, metavar="SECONDS",
                   help="wall-clock limit of each run of a user controller, in [1, 86400] "
                   "(default: 600 s); a run over it is stopped and counted as a failed run "
                   "(the tune goes on)")
    p.add_argument("--force", action="store_true",
                   help="run a tune estimated above the CPU-time budget (24 CPU-hours); "
                   "it overrides nothing else")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_tune)
    return parser


def _terminate(signum: int, frame: object) -> None:
    raise KeyboardInterrupt  # SIGTERM ends a command as Ctrl-C does: kept work, a hint


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if argv is None:  # the command line, in the main thread
        import signal

        signal.signal(signal.SIGTERM, _terminate)
    if args.command is None:
        parser.print_help()
        return EXIT_INPUT
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default", SeacraneWarning)  # each text once per command
            warnings.showwarning = _show_warning
            return int(args.func(args))
    except SeacraneInputError as exc:
        print(f"seacrane: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_INPUT
    except SeacraneClusterError as exc:
        print(f"seacrane: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 4
    except KeyboardInterrupt:
        hint = getattr(args, "resume_hint", None)
        print("seacrane: interrupted" + (f"; {hint}" if hint else ""), file=sys.stderr)
        return 130
    except RecursionError:
        print("seacrane: error: input nested too deeply", file=sys.stderr)
        return EXIT_INPUT
    except OSError as exc:  # the environment (disk full, permissions), not a bug
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"seacrane: error: {where}{exc.strerror or exc} (check the output folder and "
              f"the disk)", file=sys.stderr)
        return EXIT_INPUT
    except MemoryError:
        print("seacrane: error: out of memory; make the run shorter or the step longer",
              file=sys.stderr)
        return EXIT_INPUT
    except Exception as exc:  # noqa: BLE001 - a bug: one line, the traceback on request
        if getattr(args, "debug", False):
            import traceback

            traceback.print_exc()
        text = " ".join(str(exc).split())[:300]
        print(f"seacrane: internal error: {type(exc).__name__}: {text} (a bug; run with "
              f"--debug for the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
