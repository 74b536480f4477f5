"""One closed loop, written once: compiled = interpreted = the golden numbers of main.

* Every built-in scenario and every `seacrane compare` controller on fig5 and exp3 run
  compiled and interpreted (the same source in CPython): every metric agrees to 1e-12.
* The same runs reproduce ``tests/data/golden_metrics.json``, taken on main before the
  single-source loop (commit in the file), to 1e-9.
* Batch = single runs; the step API driven by a controller = the whole-run kernel; a
  Python controller = the same law as a kernel controller; user controllers, failures.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from seacrane.control.dispatch import CONTROLLERS, make_controller
from seacrane.control.measurement import Measurement
from seacrane.jit import NUMBA_AVAILABLE
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import run_batch, scenario_controller, simulate, simulate_batch
from seacrane.loop.step import PARALLEL_MIN_RUNS, StepRunner
from seacrane.study.scenarios import builtin_ids, load_scenario

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = json.loads((ROOT / "tests" / "data" / "golden_metrics.json").read_text())
USER = ROOT / "examples" / "user_controller.py"
CASES = [(sid, None) for sid in builtin_ids()] + [
    (sid, name) for sid in ("fig5", "exp3") for name in CONTROLLERS
]


def _golden(sid: str, name: str | None) -> dict:
    return GOLDEN["scenarios"][sid] if name is None else GOLDEN["compare"][sid][name]


def _close(a: float, b: float | None, rel: float) -> bool:
    if b is None or math.isnan(a) or (b is not None and math.isnan(b)):
        return (b is None or math.isnan(b)) and math.isnan(a)
    return abs(a - b) <= rel * max(abs(b), 1e-300)


@pytest.fixture(scope="module")
def runs():
    """Every case, compiled and interpreted (about 20 s interpreted in all)."""
    out = {}
    for sid, name in CASES:
        sc = load_scenario(sid)
        out[sid, name] = (simulate(sc, name, engine="compiled"),
                          simulate(sc, name, engine="interpreted"))
    return out


def test_golden_cases_cover_every_builtin_and_controller():
    """The golden file holds every scenario and controller of its commit (the paper's);
    those added since (beyond the paper) are pinned compiled = interpreted only."""
    assert {sid for sid, _ in CASES} >= set(GOLDEN["scenarios"])
    assert set(GOLDEN["compare"]["fig5"]) <= set(CONTROLLERS)
    paper = {"fsmc", "smc", "smc-sign", "bl-smc", "lqr", "pd", "zvd"}
    assert paper <= set(GOLDEN["compare"]["fig5"])


@pytest.mark.parametrize("sid, name", CASES)
def test_compiled_equals_interpreted(runs, sid, name):
    compiled, plain = runs[sid, name]
    assert compiled.status == plain.status == "ok"
    mc, mi = compute_all(compiled), compute_all(plain)
    for metric, v in mc.items():
        assert _close(v, mi[metric], 1e-12), (metric, v, mi[metric])
    np.testing.assert_allclose(compiled["payload_y"], plain["payload_y"], rtol=0, atol=1e-12)


@pytest.mark.parametrize("sid, name", CASES)
def test_compiled_and_interpreted_are_bit_identical(runs, sid, name):
    # what lets ``engine="auto"`` choose by speed alone: both give the same bits
    compiled, plain = runs[sid, name]
    assert compiled.signals.keys() == plain.signals.keys()
    for signal, values in compiled.signals.items():
        assert np.array_equal(values, plain.signals[signal], equal_nan=True), signal


@pytest.mark.parametrize("sid, name", CASES)
def test_golden_metrics_reproduced(runs, sid, name):
    if (sid not in GOLDEN["scenarios"] if name is None else name not in GOLDEN["compare"][sid]):
        pytest.skip("added after the golden commit (beyond the paper)")
    m = compute_all(runs[sid, name][0])
    for metric, ref in _golden(sid, name).items():
        assert _close(m[metric], ref, 1e-9), (metric, m[metric], ref)


def test_batch_equals_single_runs_for_every_controller():
    scs = [load_scenario(s).with_simulation(duration=6.0) for s in ("fig5", "fig6", "exp3")]
    for name in ("fsmc", "lqr", "pd", "zvd"):
        single = [compute_all(simulate(sc, name)) for sc in scs]
        batch = simulate_batch(scs, name, workers=2)
        traces = simulate_batch(scs, name, traces=True, chunk_size=2)
        for a, b, r in zip(single, batch, traces, strict=True):
            assert a == pytest.approx(b, rel=0, abs=0, nan_ok=True)
            assert compute_all(r) == pytest.approx(a, rel=0, abs=0, nan_ok=True)


def test_in_kernel_metrics_equal_compute_all_of_the_traces():
    sc = load_scenario("exp3")
    summary = run_batch([sc])[0]
    assert summary.ok
    assert summary.metrics == pytest.approx(compute_all(simulate(sc)), rel=1e-15, nan_ok=True)


def test_same_seed_same_run_bit_for_bit_compiled_and_batch():
    sc = load_scenario("fig6")
    a, b = simulate(sc), simulate_batch([sc, sc], traces=True)
    for r in b:
        for name in a:
            np.testing.assert_array_equal(a[name], r[name], err_msg=name)


@pytest.mark.parametrize(("engine", "size"), [("compiled", 2), ("interpreted", 2),
                                              ("compiled", PARALLEL_MIN_RUNS)])
def test_step_api_driven_by_the_fsmc_is_the_whole_run_kernel(engine, size):
    # size 2: the runs one after the other; PARALLEL_MIN_RUNS: the parallel kernel
    sc = load_scenario("exp3").with_simulation(duration=8.0)
    ref = simulate(sc)
    runs = StepRunner([sc] + [sc.with_simulation(duration=4.0)] * (size - 1), engine=engine)
    meas = runs.reset()
    ctls = [scenario_controller(sc) for _ in range(size)]
    states = []
    while not runs.done[0]:
        states.append(runs.x[0].copy())
        force = [c.step(Measurement(*m)).force for c, m in zip(ctls, meas, strict=True)]
        meas, _, status = runs.step(force)
    s = np.array(states)
    assert len(s) == len(ref.time) and list(status) == [0] * size
    for j, name in enumerate(("trolley_y", "sway_theta", "sway_delta", "trolley_y_dot",
                              "sway_theta_dot")):
        np.testing.assert_allclose(s[:, j], ref[name], rtol=0, atol=1e-12, err_msg=name)
    assert runs.metrics()[0] == pytest.approx(compute_all(ref), rel=1e-12, nan_ok=True)


class _DelegatingPython:
    """A plain Python controller (not a KernelController) around the FSMC."""

    def __init__(self, inner):
        self.inner = inner

    def reset(self):
        self.inner.reset()

    def step(self, m):
        return self.inner.step(m)


def test_python_controller_has_the_semantics_of_the_builtins():
    sc = load_scenario("exp3").with_simulation(duration=6.0)
    kernel = simulate(sc)
    python = simulate(sc, _DelegatingPython(scenario_controller(sc)))
    assert python.status == "ok"
    for name in kernel:
        np.testing.assert_allclose(python[name], kernel[name], rtol=0, atol=1e-12,
                                   err_msg=name)


def test_user_kernel_controller_compiled_interpreted_python_and_batch():
    sc = load_scenario("fig5").with_simulation(duration=8.0)
    spec = f"{USER}:make_kernel_pd"
    compiled = simulate(sc, spec, engine="compiled")
    plain = simulate(sc, spec, engine="interpreted")
    python = simulate(sc, f"{USER}:make_python_pd")
    assert compiled.status == plain.status == python.status == "ok"
    assert compiled.meta["controller"] == spec
    for r in (plain, python):
        np.testing.assert_allclose(r["trolley_y"], compiled["trolley_y"], rtol=0, atol=1e-12)
    batch = simulate_batch([sc, sc], spec)
    assert batch[0] == pytest.approx(compute_all(compiled), rel=1e-12, nan_ok=True)
    # the law matters: the user PD is not the FSMC
    assert compute_all(compiled)["control_tv_N"] != compute_all(simulate(sc))["control_tv_N"]


def _bad_controllers(tmp_path):
    path = tmp_path / "bad.py"
    path.write_text(textwrap.dedent("""
        import numpy as np

        class Boom:
            def __init__(self):
                self.k = 0
            def reset(self):
                self.k = 0
            def step(self, m):
                self.k += 1
                if self.k > 150:
                    raise RuntimeError("sensor fusion lost")
                return 1.0

        class Shape:
            def reset(self):
                pass
            def step(self, m):
                return np.zeros(3)

        class Late:
            def reset(self):
                pass
            def step(self, m):
                return float("nan") if m.time > 0.5 else 0.0

        boom, shape, late = Boom(), Shape(), Late()
    """))
    return path


@pytest.mark.parametrize("name, status, text, kept", [
    ("boom", "failed", "failed at t=1.5 s: raised RuntimeError: sensor fusion lost", 150),
    ("shape", "failed", "failed at t=0 s: returned an array of shape (3,)", 0),
    ("late", "diverged", "produced a non-finite force at t=0.51 s", 52),
])
def test_failing_user_controller_is_one_line_with_time_and_keeps_the_data(
        tmp_path, name, status, text, kept):
    path = _bad_controllers(tmp_path)
    spec = f"{path}:{name}"
    r = simulate(load_scenario("fig5"), spec)
    assert r.status == status and text in r.message and spec in r.message
    assert len(r.time) == kept
    proc = subprocess.run([sys.executable, "-m", "seacrane.cli", "run", "fig5", "--controller",
                           spec, "--out", str(tmp_path / "out")], capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and text in lines[0] and "Traceback" not in proc.stderr
    assert (tmp_path / "out" / "fig5.csv").exists()


def test_user_controller_from_a_scenario_and_a_campaign_file(tmp_path):
    import shutil

    from seacrane.campaign.spec import load_campaign, run_chunk

    shutil.copy(USER, tmp_path / "ctl.py")
    (tmp_path / "s.toml").write_text(
        'id = "u"\nduration = 6.0\n[ship]\nkind = "harmonic"\n'
        '[controller]\nuser = "ctl.py:make_kernel_pd"\n'
    )
    from seacrane.study.scenarios import load_scenario as load

    sc = load(str(tmp_path / "s.toml"))
    assert sc.user_controller == f"{(tmp_path / 'ctl.py').resolve()}:make_kernel_pd"
    r = simulate(sc)
    assert r.ok and r.meta["controller"] == sc.user_controller
    (tmp_path / "c.toml").write_text(textwrap.dedent("""
        [campaign]
        id = "u"
        base = "s.toml"
        samples = 3
        controllers = ["fsmc", "ctl.py:make_kernel_pd"]
        criterion = "payload_band_m <= 0.05"
        [parameters]
        "crane.payload_mass" = { dist = "uniform", low = 0.8, high = 1.2 }
    """))
    camp = load_campaign(tmp_path / "c.toml")
    rows = run_chunk(camp, 0).to_pylist()
    assert {r["status"] for r in rows} == {"ok"} and len(rows) == 2  # a chunk: 1 sample


def test_layouts_are_consistent_with_the_python_records():
    from seacrane.control.measurement import EST_SIZE, PROC_STATE, Est, Meas, Measurement, ProcState
    from seacrane.control.protocol import OUT_SIZE, ControlOutput, Out
    from seacrane.loop.kernel import SIGNAL_NAMES
    from seacrane.loop.result import SIGNALS

    assert [m.name.lower() for m in Meas] == list(Measurement.__dataclass_fields__)
    assert [o.name.lower() for o in Out] == list(ControlOutput.__dataclass_fields__)
    assert OUT_SIZE == len(Out) and EST_SIZE == len(Est)
    from seacrane.control.estimation import KALMAN_STATE_SIZE

    assert ProcState.KALMAN + 17 == ProcState.BASE_X_KALMAN and KALMAN_STATE_SIZE == 17
    assert ProcState.YAW_KALMAN + KALMAN_STATE_SIZE + 1 == ProcState.BASE_ACTIVE + 1 == PROC_STATE
    assert set(SIGNAL_NAMES) <= set(SIGNALS)


def test_every_builtin_controller_is_a_kernel_controller():
    from seacrane.control.dispatch import is_builtin

    sc = load_scenario("fig5")
    for name in CONTROLLERS:
        assert is_builtin(make_controller(name, sc)), name


@pytest.mark.skipif(not NUMBA_AVAILABLE, reason="numba is not importable")
def test_compiled_kernels_inline_every_component(tmp_path):
    # the components are inlined by LLVM (forceinline): a call left between two of them
    # copies every array argument onto the stack (40 % of a fig5 run, measured). The
    # machine code of a planar and of a 3-D run kernel defines no function but the
    # kernel's own (and its Python and C wrappers). A fresh cache: a kernel loaded from
    # numba's cache carries no IR.
    code = textwrap.dedent(r"""
        import re
        from seacrane.loop import simulate as S
        from seacrane.study.scenarios import load_scenario
        for sid in ("fig5", "harmonic-3d"):
            sc = load_scenario(sid).with_simulation(duration=0.1)
            S.simulate(sc, engine="compiled")
            p = S.prepare(sc, None)
            kernel = S._kind_compiled(p.kind, int(p.rp[S.RunParam.MODE]), "run")
            (ir,) = kernel.inspect_llvm().values()
            defined = [d.strip('"') for d in re.findall(r"^define .*?@(\S+?)\(", ir, re.M)]
            ours = [d for d in defined if "seacrane" in d]
            assert ours, sid
            name = kernel.py_func.__name__
            print(sid, len(ours), [d for d in ours if name not in d])
    """)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600, env=env, cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 2 and all(line.endswith(" []") for line in lines), proc.stdout


@pytest.mark.skipif(not NUMBA_AVAILABLE, reason="numba is not importable")
def test_no_writable_cache_location_still_runs_with_one_warning(tmp_path):
    # numba finds no cache locator (as for a read-only package, no HOME, no
    # NUMBA_CACHE_DIR): every kernel compiles without a cache, one warning, no error
    code = textwrap.dedent("""
        import warnings
        warnings.simplefilter("always")
        from numba.core import caching
        caching.CacheImpl._locator_classes = []
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            from seacrane.loop.simulate import simulate
            from seacrane.study.scenarios import load_scenario
            r = simulate(load_scenario("fig5").with_simulation(duration=0.5))
        cache = [x for x in w if "no writable cache location" in str(x.message)]
        print(r.status, len(cache))
    """)
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path / "nohome")}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600, env=env, cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == ["ok", "1"], proc.stdout + proc.stderr[-2000:]


@pytest.mark.skipif(not NUMBA_AVAILABLE, reason="numba is not importable")
def test_cached_kernels_of_different_laws_do_not_mix(tmp_path):
    # The LQR and the FSMC batch kernels compiled in two processes, then both loaded from
    # the disk cache in a third: each must run its own law (numba names machine code after
    # the function; every specialisation carries its own name).
    code = textwrap.dedent("""
        import sys
        from seacrane.loop.simulate import run_batch, simulate
        from seacrane.study.scenarios import load_scenario
        sc = load_scenario("fig5").with_simulation(duration=3.0)
        names = sys.argv[1].split(",")
        for name in names:
            batch = run_batch([sc, sc], name)[0]
            single = simulate(sc, name, engine="interpreted")
            ok = batch.ok and abs(batch.metrics["control_tv_N"] - __import__(
                "seacrane.loop.metrics", fromlist=["x"]).compute_all(single)["control_tv_N"]
            ) <= 1e-9 * batch.metrics["control_tv_N"]
            print(name, batch.status, ok)
    """)
    env = {**__import__("os").environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    outs = []
    for names in ("lqr", "fsmc", "fsmc,lqr,pd,zvd"):
        proc = subprocess.run([sys.executable, "-c", code, names], capture_output=True,
                              text=True, timeout=600, env=env)  # fmt: skip
        assert proc.returncode == 0, proc.stderr[-2000:]
        outs.append(proc.stdout.split())
    assert outs[-1] == ["fsmc", "ok", "True", "lqr", "ok", "True", "pd", "ok", "True",
                        "zvd", "ok", "True"], outs


@pytest.mark.parametrize("engine", ["compiled", "interpreted"])
def test_failing_user_kernel_controller(tmp_path, engine):
    (tmp_path / "k.py").write_text(textwrap.dedent("""
        import numpy as np
        from seacrane.control.protocol import KernelController

        def raising(params, state, meas, out):
            if meas[0] > 0.5:
                raise ValueError("lost the roll sensor")
            out[0] = 0.0

        def untyped(params, state, meas, out):
            out[0] = meas[1] + object()

        def make_raising(sc):
            return KernelController(raising, np.zeros(3), np.zeros(2))

        def make_untyped(sc):
            return KernelController(untyped, np.zeros(3), np.zeros(2))
    """))

    def run(name):
        return subprocess.run([sys.executable, "-m", "seacrane.cli", "run", "fig5",
                               "--controller", f"{tmp_path / 'k.py'}:{name}", "--engine",
                               engine, "--out", str(tmp_path / name)],
                              capture_output=True, text=True, timeout=600)  # fmt: skip

    proc = run("make_raising")
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert "failed at t=0.51 s: raised ValueError: lost the roll sensor" in line
    assert (tmp_path / "make_raising" / "fig5.csv").exists()
    proc = run("make_untyped")
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    if engine == "compiled":  # numba cannot type it: bad input
        assert proc.returncode == 2 and "does not compile with numba" in proc.stderr
    else:  # CPython runs it and it raises at the first sample
        assert proc.returncode == 1 and "failed at t=0 s: raised TypeError" in proc.stderr


def _varied():
    """Cases off the paper's planar path: lateral sway, pitch and heave from a sea state,
    a recorded-roll rig run with other encoders, the sgn switching, a force limit."""
    import dataclasses

    from seacrane.study.scenarios import parse_scenario

    fig5 = load_scenario("fig5").with_simulation(duration=6.0)
    exp3 = load_scenario("exp3").with_simulation(duration=6.0)
    sea = parse_scenario({
        "id": "sea-3d", "duration": 6.0, "seed": 4,
        "ship": {"kind": "sea", "hs": 3.0, "tp": 9.0, "heading_deg": 135.0,
                 "motions": ["roll", "pitch", "heave"], "model_scale": 25.0,
                 "hull": {"length": 120.0, "beam": 40.0, "draught": 5.0,
                          "block_coefficient": 0.85, "metacentric_height": 8.0}},
        "crane": {"gantry_position": 0.3},
    })  # fmt: skip
    rig = dataclasses.replace(exp3.rig, encoders=dataclasses.replace(
        exp3.rig.encoders, trolley_resolution=1e-4), delay_samples=2)
    return {
        "lateral-sway": (fig5.with_simulation(initial_sway_delta=0.05), None),
        "sea-pitch-heave": (sea, None),
        "sea-pitch-heave-lqr": (sea, "lqr"),
        "rig-encoders-delay": (dataclasses.replace(exp3, rig=rig), "smc-sign"),
        "force-limit-zvd": (fig5.with_simulation(force_limit=20.0), "zvd"),
        "harmonic-roll-pitch-heave": (parse_scenario({
            "id": "h3", "duration": 6.0, "target_payload_y": 0.5,
            "crane": {"gantry_position": 0.3},
            "ship": {"kind": "harmonic", "roll_amplitude": 0.02, "roll_frequency": 1.25,
                     "pitch_amplitude_deg": 1.0, "pitch_frequency": 0.9,
                     "pitch_phase_deg": 30.0, "heave_amplitude": 0.01,
                     "heave_frequency": 0.8}}), None),  # fmt: skip
    }


@pytest.mark.parametrize("case", list(_varied()))
def test_compiled_equals_interpreted_off_the_planar_path(case):
    sc, name = _varied()[case]
    a, b = simulate(sc, name, engine="compiled"), simulate(sc, name, engine="interpreted")
    assert a.status == b.status == "ok", (a.message, b.message)
    if case.startswith(("lateral", "sea", "harmonic")):
        assert np.max(np.abs(a["sway_delta"])) > 1e-6  # the full model was in play
    for metric, v in compute_all(a).items():
        assert _close(v, compute_all(b)[metric], 1e-12), (metric, v)
    for signal in ("trolley_y", "sway_theta", "sway_delta", "payload_x", "payload_z"):
        np.testing.assert_allclose(a[signal], b[signal], rtol=0, atol=1e-12, err_msg=signal)


def test_auto_engine_interprets_until_compiling_pays(monkeypatch):
    # engine="auto": a kernel that is not ready (not compiled here, not in the disk cache)
    # is interpreted while the interpreted time booked on it stays within the compile
    # budget; past it, or once the kernel is ready, the run is compiled. Same bits either way.
    import seacrane.loop.simulate as sim

    sc = load_scenario("fig5").with_simulation(duration=2.0)
    used: list[str] = []
    real_plain, real_compiled = sim._kind_plain, sim._kind_compiled

    def plain(kind, mode, name):
        used.append("interpreted")
        return real_plain(kind, mode, name)

    monkeypatch.setattr(sim, "_kind_plain", plain)
    monkeypatch.setattr(sim, "_INTERPRETED_SPENT", {})
    monkeypatch.setattr(sim, "compiled_ready", lambda kernel, args: False)
    estimate = sim.interpreted_estimate_s(200, 1, 1)
    monkeypatch.setattr(sim, "COMPILE_BUDGET_S", 2.5 * estimate)
    first = simulate(sc)
    assert used == ["interpreted"]
    spent = dict(sim._INTERPRETED_SPENT)
    assert list(spent) == [(0, 1)] and spent[0, 1] > 0.0
    # the budget left is below one more estimate: compiled, nothing booked
    sim._INTERPRETED_SPENT[0, 1] = 2.0 * estimate
    second = simulate(sc)
    assert used == ["interpreted"] and sim._INTERPRETED_SPENT[0, 1] == 2.0 * estimate
    monkeypatch.setattr(sim, "compiled_ready", lambda kernel, args: True)
    sim._INTERPRETED_SPENT.clear()
    third = simulate(sc)
    assert used == ["interpreted"] and not sim._INTERPRETED_SPENT
    for name, values in first.signals.items():
        assert np.array_equal(values, second[name], equal_nan=True), name
        assert np.array_equal(values, third[name], equal_nan=True), name
    assert real_compiled is sim._kind_compiled


@pytest.mark.skipif(not NUMBA_AVAILABLE, reason="numba is not importable")
def test_compiled_ready_sees_this_process_and_the_disk_cache(tmp_path):
    (tmp_path / "tiny_kernel.py").write_text(textwrap.dedent("""
        from seacrane.jit import compile_kernel, compiled_ready

        def twice(x):
            return 2.0 * x

        kernel = compile_kernel(twice)
    """))
    code = textwrap.dedent("""
        from tiny_kernel import kernel, compiled_ready
        before = compiled_ready(kernel, (1.5,))
        kernel(1.5)
        print(before, compiled_ready(kernel, (1.5,)))
    """)
    env = {**__import__("os").environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
           "PYTHONPATH": str(tmp_path)}  # fmt: skip
    outs = []
    for _ in range(2):
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              timeout=300, env=env, cwd=tmp_path)  # fmt: skip
        assert proc.returncode == 0, proc.stderr[-2000:]
        outs.append(proc.stdout.split())
    # first process: not ready, then compiled here; second: in the disk cache before any call
    assert outs == [["False", "True"], ["True", "True"]], outs
