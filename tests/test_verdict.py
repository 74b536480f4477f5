"""Issue 29 (1): ``[criteria]``'s new keys, their defaults scaled to the crane, the verdict
that run, compare and reproduce print (`seacrane.study.verdict`), the ``verdict`` object of
``<id>.metrics.json`` and ``--require-criteria`` (exit 5)."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest

from seacrane.cli import main
from seacrane.loop.config import CRITERIA_KEYS, Criteria
from seacrane.study.scenarios import builtin_ids, load_scenario, parse_scenario, scenario_source
from seacrane.study.verdict import (
    CRITERION_METRICS,
    EXIT_CRITERIA,
    verdict,
    verdict_json,
    verdict_lines,
)

BIG = {"id": "big", "duration": 10.0, "target_payload_y": 20.0,
       "crane": {"trolley_mass": 30000.0, "payload_mass": 25000.0, "crane_height": 35.0,
                 "rope_length": 25.0},
       "ship": {"kind": "still"}, "simulation": {"force_limit": 1e6}}  # fmt: skip
"""A 25 t payload on a 25 m rope, moved 20 m (parsed only, never run)."""


def _metrics(**values: float) -> dict[str, float]:
    out = {m: 0.0 for m, _ in CRITERION_METRICS.values()}
    out["transfer_time_bound_s"] = math.nan
    out.update(values)
    return out


def test_defaults_are_the_labs_scaled_to_a_25_m_crane():
    sc = parse_scenario(BIG)
    r = 25.0 / 0.7
    # the bands the figures, the Gym reward and tune read scale with the crane too
    assert sc.criteria.payload_band == pytest.approx(0.02 * r)
    assert sc.criteria.sway_band == 0.01
    assert sc.criteria.defaults == CRITERIA_KEYS
    judged = {j.name: j for j in verdict(sc, _metrics())}
    assert list(judged) == [k for k in CRITERIA_KEYS if k != "touchdown_velocity"]  # no landing
    assert all(j.default and j.passed for j in judged.values())
    assert judged["radius_band"].limit == pytest.approx(0.02 * r)  # lengths × l/0.7
    assert judged["delta_band"].limit == 0.01  # angles unchanged
    assert judged["transfer_time"].limit == pytest.approx(4.0 * math.sqrt(r))  # no bound
    assert judged["overshoot"].limit == pytest.approx(0.01 * 20.0)  # 1 % of the move
    with_bound = {j.name: j for j in verdict(sc, _metrics(transfer_time_bound_s=30.0))}
    assert with_bound["transfer_time"].limit == pytest.approx(33.0)
    lines = verdict_lines(list(judged.values()))
    assert lines[0] == "verdict: 6 of 6 criteria hold"
    assert all("(default, scaled from the lab)" in line for line in lines[1:])


def test_given_criteria_are_used_and_not_called_defaults():
    data = {**BIG, "criteria": {"payload_band": 0.5, "transfer_time": 40.0, "overshoot": 0.0}}
    sc = parse_scenario(data)
    assert sc.criteria.payload_band == 0.5
    judged = {j.name: j for j in verdict(sc, _metrics(transfer_time_s=41.0,
                                                      payload_overshoot_m=0.001))}
    assert not judged["payload_band"].default and judged["sway_band"].default
    # absent, the radius and δ follow the planar bands (their meaning in 3-D before)
    assert judged["radius_band"].limit == 0.5 and judged["radius_band"].default
    assert judged["delta_band"].limit == sc.criteria.sway_band == 0.01
    assert judged["transfer_time"].limit == 40.0 and not judged["transfer_time"].passed
    assert judged["overshoot"].limit == 0.0 and not judged["overshoot"].passed
    text = "\n".join(verdict_lines(list(judged.values())))
    assert "4 of 6 criteria hold (failed: transfer_time, overshoot)" in text
    assert "41 s <= 40 s" in text


def test_nan_fails_and_a_transfer_not_reached_says_so():
    sc = parse_scenario(BIG)
    judged = {j.name: j for j in verdict(sc, _metrics(transfer_time_s=math.nan,
                                                      sway_band_rad=math.nan))}
    assert not judged["transfer_time"].passed and not judged["sway_band"].passed
    text = "\n".join(verdict_lines(list(judged.values())))
    assert "not reached" in text
    js = verdict_json(list(judged.values()))
    assert js["passed"] is False and js["criteria"]["transfer_time"]["measured"] is None


def test_no_move_leaves_out_transfer_and_overshoot():
    sc = parse_scenario({**BIG, "target_payload_y": 0.0})
    assert [j.name for j in verdict(sc, _metrics())] == ["payload_band", "sway_band",
                                                         "delta_band", "radius_band"]


def test_landing_judges_the_touchdown_speed_magnitude():
    sc = load_scenario("landing")
    judged = {j.name: j for j in verdict(sc, _metrics(touchdown_velocity_m_per_s=-0.03))}
    td = judged["touchdown_velocity"]
    assert td.limit == 0.02 and not td.default  # its file gives its claim's threshold
    assert td.measured == pytest.approx(0.03) and not td.passed
    nan = {j.name: j for j in verdict(sc, _metrics(touchdown_velocity_m_per_s=math.nan))}
    assert not nan["touchdown_velocity"].passed
    assert "no touchdown" in "\n".join(verdict_lines(list(nan.values())))
    # absent, the default: 0.02 m/s × √(l/0.7) (landing's controller rope: 0.5 m)
    free = replace(sc, criteria=replace(sc.criteria, touchdown_velocity=None))
    td = {j.name: j for j in verdict(free, _metrics())}["touchdown_velocity"]
    assert td.default and td.limit == pytest.approx(0.02 * math.sqrt(0.5 / 0.7))


def test_froude_scaling_scales_the_given_criteria():
    from seacrane.study.reproduce import full_scale_scenario

    sc = full_scale_scenario("landing")
    assert sc.criteria.touchdown_velocity == pytest.approx(0.1)  # 0.02 m/s × √25
    assert sc.criteria.payload_band == pytest.approx(0.5) and sc.criteria.overshoot is None


def test_paper_builtins_keep_their_criteria():
    """Every paper built-in (the controller's rope 0.7 m) keeps the bands it had: its
    file's, else the lab's 0.02 m and 0.01 rad exactly, in the figures' metadata too."""
    for sid in builtin_ids():
        sc = load_scenario(sid)
        if not sc.paper.startswith("Fig") and not sc.paper.startswith("Exp"):
            continue
        assert sc.nominal.rope_length == 0.7, sid
        table = scenario_source(sid)[0].get("criteria", {})
        assert sc.criteria.payload_band == table.get("payload_band", 0.02), sid
        assert sc.criteria.sway_band == table.get("sway_band", 0.01), sid
    assert load_scenario("fig7").rope_length == 0.5  # a plant rope ≠ the model's: unscaled


@pytest.mark.parametrize("key, value, message", [
    ("delta_band", "0.0", "criteria.delta_band: must be in [1e-06, 1.5] rad"),
    ("radius_band", "-1.0", "criteria.radius_band: must be in"),
    ("transfer_time", '"soon"', "criteria.transfer_time: must be"),
    ("overshoot", "-0.1", "criteria.overshoot: must be in [0, 100] m"),
    ("touchdown_velocity", "nan", "criteria.touchdown_velocity: must be a finite number"),
    ("touchdown_speed", "0.1", "criteria: unknown key 'touchdown_speed'"),
])
def test_bad_criteria_are_one_line_naming_the_field(tmp_path, capsys, key, value, message):
    p = tmp_path / "s.toml"
    p.write_text(f'id = "s"\nduration = 6.0\n[criteria]\n{key} = {value}\n')
    assert main(["check", str(p)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert "Traceback" not in err[0]


def test_criteria_validated_in_python_too():
    with pytest.raises(Exception, match="criteria.delta_band: must be > 0"):
        Criteria(delta_band=0.0)
    with pytest.raises(Exception, match="criteria.defaults: unknown criterion"):
        Criteria(defaults=("speed",))


_STILL = 'id = "s"\nduration = 1.5\nband_start = 1.0\n[ship]\nkind = "still"\n'


def test_run_prints_the_verdict_writes_it_and_require_criteria_exits_5(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text(_STILL)  # a step of 0.5 m, judged after 1 s: the payload is still moving
    assert main(["run", str(p), "--out", str(tmp_path / "o")]) == 0  # information only
    out = capsys.readouterr().out
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("verdict: "))
    assert lines[start - 1].lstrip().startswith("payload_overshoot_m")  # after the metrics
    assert "FAIL  [payload_band_m] (default, scaled from the lab)" in out
    assert "criteria hold (failed: payload_band" in lines[start]
    data = json.loads((tmp_path / "o" / "s.metrics.json").read_text())
    assert data["verdict"]["passed"] is False
    assert data["verdict"]["criteria"]["payload_band"] == {
        "metric": "payload_band_m", "measured": data["payload_band_m"], "limit": 0.02,
        "unit": "m", "passed": False, "default": True}
    assert all(isinstance(v, float | None) for k, v in data.items() if k != "verdict")
    # the same folder again (its metrics.json with the verdict is seacrane's): exit 5
    assert main(["run", str(p), "--out", str(tmp_path / "o"), "--require-criteria"]) == 5
    assert EXIT_CRITERIA == 5


def test_require_criteria_exits_0_when_every_criterion_holds(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text('id = "s"\nduration = 1.5\nband_start = 1.0\ntarget_payload_y = 0.0\n'
                 '[ship]\nkind = "still"\n')  # nothing moves: every band holds
    assert main(["run", str(p), "--out", str(tmp_path / "o"), "--require-criteria"]) == 0
    out = capsys.readouterr().out
    assert "verdict: 4 of 4 criteria hold" in out and "FAIL" not in out


def test_compare_prints_a_verdict_per_controller(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text(_STILL)
    args = ["compare", str(p), "--controllers", "fsmc,smc", "--out", str(tmp_path / "o")]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "fsmc: verdict: " in out and "smc: verdict: " in out
    assert out.count("[payload_band_m]") == 2
    assert main([*args, "--require-criteria"]) == 5


def test_reproduce_prints_a_verdict_per_scenario(tmp_path, capsys, monkeypatch):
    """The command's verdict lines and exit 5 (the runs replaced by given metrics: the
    verdict, not the simulation, is under test here)."""
    import seacrane.study.reproduce as rep

    class Ok:
        ok = True

    def fake(metrics):
        return lambda out, ids, **kw: ({"fig4": metrics}, {"fig4": Ok()})

    monkeypatch.setattr(rep, "reproduce", fake(_metrics()))
    args = ["reproduce", "--only", "fig4", "--out", str(tmp_path / "o"), "--require-criteria"]
    assert main(args) == 0
    assert "  fig4 6 of 6 criteria hold" in capsys.readouterr().out
    monkeypatch.setattr(rep, "reproduce", fake(_metrics(sway_band_rad=0.006)))  # fig4: 0.005
    assert main(args) == 5
    assert "  fig4 5 of 6 criteria hold (failed: sway_band)" in capsys.readouterr().out
