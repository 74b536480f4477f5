"""`seacrane tune` never hands back a worse controller (issue 29, part 3).

The start (the scenario's own gains) is always evaluated and a candidate, for every
method and also outside ``--bounds``; the objective orders by passes, then the position
(the transfer time where the scenario transfers, else the payload's rms radius), then the
force's TV; the tuned file is written only when it is not worse than the start on the
held-out seeds, which these tests check by simulating both again.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from seacrane.campaign import tune as tn
from seacrane.cli import main
from seacrane.io import toml_text
from seacrane.loop.simulate import RunSummary
from seacrane.study.scenarios import builtin_data, load_scenario


def _loose(folder: Path) -> Path:
    """fig5 cut to 6 s, judged by a loose criterion (1 m, 1 rad: every sane run passes),
    so that passes cannot tell the candidates apart."""
    data = builtin_data("fig5")
    data.update(id="loose", duration=6.0, band_start=3.0,
                criteria={"payload_band": 1.0, "sway_band": 1.0})
    path = folder / "loose.toml"
    path.write_text(toml_text(data))
    return path


@pytest.fixture(scope="module")
def loose(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _loose(tmp_path_factory.mktemp("never-worse"))


def _argv(source: Path, out: Path, *extra: str) -> list[str]:
    return ["tune", str(source), "--controller", "fsmc", "--out", str(out),
            "--realisations", "6", "--held-out", "6", "--gains",
            "controller.k1,controller.k2", "--baselines", "none", "--quiet", *extra]


def _held_out_keys(source: Path, values: dict[str, float]) -> tuple[int, int, float]:
    """(passes, runs without a transfer, mean transfer time [s]) of the gains ``values``
    on the held-out seeds of `_argv`'s tune, simulated again here."""
    problem, _ = tn.load_problem(str(source), "fsmc", 6, 6, 0)
    runs = tn.run_candidates(tn._Builder("fsmc"), problem.held_out, [values])[0]
    passes = sum(bool(r.ok and problem.criterion.evaluate(r.metrics)) for r in runs)
    times = [r.metrics["transfer_time_s"] for r in runs
             if r.ok and math.isfinite(r.metrics["transfer_time_s"])]
    return passes, len(runs) - len(times), sum(times) / max(len(times), 1)


@pytest.mark.parametrize("seed", ["0", "1"])
def test_a_loose_criterion_never_writes_a_worse_controller(loose, tmp_path, capsys, seed):
    """With every run passing, the old tie-break (least force variation) slowed the
    trolley: the tuned file came back with a longer transfer. Now the transfer time
    comes before the force, and the written file is never worse on the held-out seeds."""
    out = tmp_path / "out"
    assert main(_argv(loose, out, "--population", "8", "--generations", "3",
                      "--seed", seed)) == 0
    doc = json.loads((out / "tune.json").read_text())
    md = (out / "tune.md").read_text()
    decision = doc["held_out"]["acceptance"]
    assert f"Rule: {decision['rule']}." in md
    start = _held_out_keys(loose, doc["before"])
    tuned_file = out / "loose-tuned.toml"
    if decision["write"]:
        assert doc["tuned_file_written"] and tuned_file.is_file()
        sc = load_scenario(tuned_file)
        tuned = _held_out_keys(loose, {"controller.k1": sc.controller.k1,
                                       "controller.k2": sc.controller.k2})
        assert tuned[0] >= start[0]
        if tuned[0] == start[0]:
            assert tuned[1] <= start[1]
            if tuned[1] == start[1]:
                assert tuned[2] <= start[2] * (1.0 + tn.POSITION_TOLERANCE)
    else:
        assert not tuned_file.exists() and not doc["tuned_file_written"]
        assert "kept the start" in capsys.readouterr().err


@pytest.mark.parametrize("method", ["cmaes", "de"])
def test_the_start_competes_outside_the_bounds(loose, tmp_path, capsys, method):
    """Bounds that hold only a sluggish FSMC (k1, k2 a hundredth of the start's): the
    start, outside them, is still a candidate and wins; no tuned file, exit 0."""
    if method == "cmaes":
        pytest.importorskip("cma")
    out = tmp_path / method
    argv = _argv(loose, out, "--method", method, "--population", "5", "--generations", "1",
                 "--bounds", "controller.k1=0.01:0.03,controller.k2=0.01:0.03")
    assert main(argv) == 0
    err = capsys.readouterr().err
    kept = [line for line in err.splitlines() if "kept the start" in line]
    assert len(kept) == 1 and "loose-tuned.toml not written" in kept[0], err
    assert not (out / "loose-tuned.toml").exists()
    doc = json.loads((out / "tune.json").read_text())
    assert doc["start_wins"] and not doc["start_inside_bounds"]
    assert doc["tuned"] == doc["before"] == {"controller.k1": 1.83, "controller.k2": 2.5}
    md = (out / "tune.md").read_text()
    assert "Kept the start; no `loose-tuned.toml` written" in md
    assert "outside the bounds: it competed as it is" in md
    # every candidate the optimiser saw lies inside the bounds, and ranks below the start
    start = doc["tuning"]["before"]
    ckpt = json.loads((out / "tune-checkpoint.json").read_text())
    assert all(0.0 <= z <= 1.0 for e in ckpt["evaluations"] for z in e["z"])
    assert all((-e["successes"], e["unsettled"], e["objective"])
               > (-start["successes"], start["unsettled"], start["objective"])
               for e in ckpt["evaluations"])


def _run(ok: bool, transfer: float, tv: float, radius: float = 0.01) -> RunSummary:
    m = {"payload_band_m": 0.001, "sway_band_rad": 0.0, "control_tv_N": tv,
         "gantry_control_tv_N": 0.0, "transfer_time_s": transfer,
         "payload_rms_radius_m": radius}
    return RunSummary("ok" if ok else "diverged", "", m if ok else {})


def test_position_comes_before_the_force(loose, tmp_path):
    problem, _ = tn.load_problem(str(loose), "fsmc", 2, 1, 0)
    assert problem.position_metric == "transfer_time_s"  # fig5 moves 0.5 m

    def score(runs):
        return tn.objective_value(runs, problem, "success", tv_ref=100.0)

    fast_rough = score([_run(True, 5.0, 1e9)] * 10)
    slow_smooth = score([_run(True, 5.5, 1.0)] * 10)
    never = score([_run(True, 5.0, 1.0)] * 9 + [_run(True, math.nan, 0.0)])
    assert fast_rough.objective < slow_smooth.objective < never.objective
    assert fast_rough.rank("success") < slow_smooth.rank("success") < never.rank("success")
    # within 1 % of transfer time the force decides; a pass still beats everything
    assert score([_run(True, 5.01, 1.0)] * 10).objective < fast_rough.objective
    fail = tn.objective_value([_run(True, 1.0, 0.0)] * 9 + [_run(False, 1.0, 0.0)],
                              problem, "success", tv_ref=100.0)
    assert never.objective < fail.objective
    # a scenario without a move (the trolley starts at the target): the rms radius
    data = builtin_data("fig5")
    data.update(id="still", simulation={**data["simulation"], "initial_trolley_y": 0.5})
    (tmp_path / "still.toml").write_text(toml_text(data))
    still, _ = tn.load_problem(str(tmp_path / "still.toml"), "fsmc", 1, 1, 0)
    assert still.position_metric == "payload_rms_radius_m"
    s = tn.objective_value([_run(True, math.nan, 1e9, 0.001)] * 4, still, "success", 1.0)
    t = tn.objective_value([_run(True, math.nan, 1.0, 0.002)] * 4, still, "success", 1.0)
    assert s.objective < t.objective and (s.unsettled, s.position) == (0, 0.001)


@pytest.mark.parametrize(("tuned", "write", "needle"), [
    ([(True, 5.0, 50.0)] * 3 + [(False, 5.0, 50.0)], False, "fewer passes"),
    ([(True, 5.3, 10.0)] * 4, False, "worse mean transfer time"),
    ([(True, 5.0, 10.0)] * 3 + [(True, math.nan, 1.0)], False, "worse mean transfer time"),
    ([(True, 5.02, 150.0)] * 4, False, "more force variation"),
    ([(True, 5.02, 50.0)] * 4, True, "no more force variation"),
    ([(True, 4.5, 500.0)] * 4, True, "better mean transfer time"),
])
def test_the_held_out_rule(loose, tuned, write, needle):
    problem, _ = tn.load_problem(str(loose), "fsmc", 1, 4, 0)
    result = tn.TuneResult(spec=None, before={}, tuned={}, before_score=None,  # type: ignore[arg-type]
                           tuned_score=None, evaluations=[], best_per_generation=[],  # type: ignore[arg-type]
                           simulated=0, wall_s=0.0, problem=problem)
    start = [_run(True, 5.0, 100.0)] * 4
    d = tn.acceptance(result, start, [_run(*t) for t in tuned])
    assert d["write"] is write and needle in d["rule"], d["rule"]


def test_a_checkpoint_without_the_position_key_is_refused(loose, tmp_path, capsys):
    """A checkpoint of the earlier objective (no ``unsettled``, ``position``) would serve
    scores of another order: refused, one line naming the field."""
    out = tmp_path / "old"
    argv = _argv(loose, out, "--population", "5", "--generations", "0")
    assert main(argv) == 0
    path = out / "tune-checkpoint.json"
    doc = json.loads(path.read_text())
    for e in doc["evaluations"]:
        del e["unsettled"], e["position"]
    path.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main([*argv, "--resume"]) == 2
    err = capsys.readouterr().err
    errors = [line for line in err.splitlines() if line.startswith("seacrane: error")]
    assert len(errors) == 1 and "Traceback" not in err, err
    assert "evaluations[0].unsettled" in errors[0] and "earlier seacrane" in errors[0]
    assert "--resume" in errors[0]


def test_a_kept_start_removes_only_its_own_stale_tuned_file(loose, tmp_path, capsys):
    """A tuned file seacrane wrote into the folder earlier would contradict tune.md's
    "kept the start": it is removed; a file of the user's of that name stops the tune
    before any work (exit 2) and stays."""
    argv = ["--method", "de", "--population", "5", "--generations", "0", "--bounds",
            "controller.k1=0.01:0.03,controller.k2=0.01:0.03"]
    ours, theirs = tmp_path / "ours", tmp_path / "theirs"
    ours.mkdir()
    theirs.mkdir()
    (ours / "loose-tuned.toml").write_text(toml_text({"id": "x"}, "Written by seacrane tune"))
    (theirs / "loose-tuned.toml").write_text('id = "mine"\n')
    assert main(_argv(loose, ours, *argv)) == 0
    assert not (ours / "loose-tuned.toml").exists() and (ours / "tune.md").is_file()
    capsys.readouterr()
    assert main(_argv(loose, theirs, *argv)) == 2
    assert "did not write" in capsys.readouterr().err
    assert (theirs / "loose-tuned.toml").read_text() == 'id = "mine"\n'
