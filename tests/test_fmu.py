"""FMUs of seacrane checked by tools nobody here wrote: fmpy (model-description validation,
`simulate_fmu`, a Gauss–Seidel master on its FMU2Slave API) and OSP's libcosim (through
libcosimpy, on the OSP system structure of examples/osp)."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pythonfmu")
fmpy = pytest.importorskip("fmpy")

from fmpy import extract, read_model_description, simulate_fmu  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from seacrane.errors import SeacraneInputError  # noqa: E402
from seacrane.fmu import export_fmu  # noqa: E402
from seacrane.fmu.slave import COMMANDS, LOOP_OUTPUTS, MEAS_NAMES  # noqa: E402
from seacrane.loop.simulate import simulate  # noqa: E402
from seacrane.study.scenarios import (  # noqa: E402
    load_scenario,
    parse_scenario,
    scenario_source,
)

ROOT = Path(__file__).resolve().parents[1]


def _close(fmu_series: np.ndarray, ref: np.ndarray, name: str) -> None:
    span = float(np.ptp(ref)) or 1.0
    worst = float(np.max(np.abs(fmu_series[: len(ref)] - ref)))
    assert worst <= 1e-9 * span, f"{name}: {worst:.3g} off (range {span:.3g})"


@pytest.mark.parametrize("sid", ["fig5", "harmonic-3d", "landing"])
def test_the_closed_loop_fmu_is_seacrane_run(sid, tmp_path):
    path = export_fmu(sid, tmp_path / f"{sid}.fmu")
    assert validate_fmu(str(path)) == []
    sc = load_scenario(sid)
    ts = sc.simulation.control_period
    got = simulate_fmu(str(path), stop_time=sc.simulation.duration, step_size=ts,
                       output_interval=ts)
    ref = simulate(sc)
    assert set(LOOP_OUTPUTS) | {"force_command"} <= set(got.dtype.names)
    for name in (*LOOP_OUTPUTS, "force_command"):
        _close(got[name], ref[name], name)
    if sid == "landing":  # the run ended at touchdown: the outputs hold to the duration
        assert len(got) == len(ref.time) + round((sc.simulation.duration - ref.time[-1]) / ts)
        assert np.all(got["payload_z"][len(ref.time) - 1:] == ref["payload_z"][-1])


def test_the_seed_is_an_fmu_parameter(tmp_path):
    path = export_fmu("exp3", tmp_path / "exp3.fmu")
    kw = {"stop_time": 2.0, "step_size": 0.01, "output_interval": 0.01}
    a = simulate_fmu(str(path), start_values={"seed": 5}, **kw)
    ref = simulate(load_scenario("exp3").with_simulation(duration=2.0))
    b = simulate_fmu(str(path), **kw)
    _close(b["ship_roll"], ref["ship_roll"], "ship_roll")  # the scenario's own seed
    assert not np.allclose(a["ship_roll"], b["ship_roll"])  # seed 5: another sea


def test_the_scenario_fields_are_fmu_parameters(tmp_path):
    path = export_fmu("fig5", tmp_path / "fig5.fmu")
    names = {v.name for v in read_model_description(str(path)).modelVariables
             if v.causality == "parameter"}
    assert {"crane.rope_length", "controller.k1", "ship.roll_amplitude", "seed"} <= names
    kw = {"stop_time": 6.0, "step_size": 0.01, "output_interval": 0.01}
    got = simulate_fmu(str(path), start_values={"crane.rope_length": 0.5}, **kw)
    data, folder = scenario_source("fig5")
    data["crane"]["rope_length"] = 0.5
    ref = simulate(parse_scenario(data, folder=folder).with_simulation(duration=6.0))
    _close(got["sway_theta"], ref["sway_theta"], "sway_theta")
    with pytest.raises(Exception, match="ExitInitializationMode"):  # refused as in a file
        simulate_fmu(str(path), start_values={"crane.rope_length": -1.0}, **kw)


def _slave(path: Path, name: str, ints: dict[str, int] | None = None):
    md = read_model_description(str(path))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    for key, value in (ints or {}).items():
        slave.setInteger([refs[key]], [value])
    slave.exitInitializationMode()
    return slave, refs


@pytest.mark.parametrize("sid", ["fig5", "exp3"])
def test_plant_and_controller_coupled_gauss_seidel_are_the_closed_loop(sid, tmp_path):
    plant_fmu = export_fmu(sid, tmp_path / "plant.fmu", part="plant")
    ctl_fmu = export_fmu(sid, tmp_path / "controller.fmu", part="controller")
    assert validate_fmu(str(plant_fmu)) == [] and validate_fmu(str(ctl_fmu)) == []
    plant, pr = _slave(plant_fmu, "plant", {"master_delay_samples": 0})
    ctl, cr = _slave(ctl_fmu, "controller")
    sc = load_scenario(sid)
    ts, n = sc.simulation.control_period, round(sc.simulation.duration / sc.simulation.
                                                  control_period)  # fmt: skip
    names = ("trolley_y", "sway_theta", "payload_y")
    rows = []
    for k in range(n):
        rows.append(plant.getReal([pr[v] for v in names]))
        ctl.setReal([cr[m] for m in MEAS_NAMES], plant.getReal([pr[m] for m in MEAS_NAMES]))
        ctl.doStep(k * ts, ts)
        plant.setReal([pr[c] for c in COMMANDS], ctl.getReal([cr[c] for c in COMMANDS]))
        plant.doStep(k * ts, ts)
    rows.append(plant.getReal([pr[v] for v in names]))
    got, ref = np.array(rows), simulate(sc)
    for j, name in enumerate(names):
        _close(got[:, j], ref[name], name)


def test_the_step_size_contract_is_an_fmi_status_not_a_crash(tmp_path):
    path = export_fmu("fig5", tmp_path / "fig5.fmu")
    slave, _ = _slave(path, "fig5")
    with pytest.raises(Exception, match="discard"):
        slave.doStep(0.0, 0.015)  # not a whole number of 0.01 s periods
    slave.doStep(0.0, 0.02)  # the slave is unharmed: two periods
    with pytest.raises(Exception, match="discard"):
        slave.doStep(0.0, 0.01)  # off its clock (it is at 0.02 s)
    with pytest.raises(Exception, match="discard"):
        slave.doStep(0.02, 100.0)  # past the duration
    ctl, _ = _slave(export_fmu("fig5", tmp_path / "c.fmu", part="controller"), "c")
    with pytest.raises(Exception, match="discard"):
        ctl.doStep(0.0, 0.02)  # a controller steps one period at a time


def test_the_default_experiment_is_the_scenario_and_nan_steps_are_refused(tmp_path):
    path = export_fmu("fig5", tmp_path / "fig5.fmu")
    experiment = read_model_description(str(path)).defaultExperiment
    assert (experiment.stopTime, experiment.stepSize) == ("20.0", "0.01")
    got = simulate_fmu(str(path))  # the master's defaults: the whole run
    assert got["time"][-1] == pytest.approx(20.0)
    slave, _ = _slave(path, "nan")
    with pytest.raises(Exception, match="discard"):
        slave.doStep(0.0, float("nan"))
    plant, _ = _slave(export_fmu("exp3", tmp_path / "p.fmu", part="plant"), "p",
                      {"master_delay_samples": 0})
    with pytest.raises(Exception, match="ExitInitializationMode"):
        _slave(tmp_path / "p.fmu", "p2", {"master_delay_samples": -1})


def test_export_refuses_what_it_cannot_build(tmp_path):
    with pytest.raises(SeacraneInputError, match="--part"):
        export_fmu("fig5", tmp_path / "a.fmu", part="rope")
    with pytest.raises(SeacraneInputError, match=r"\.fmu"):
        export_fmu("fig5", tmp_path / "a.zip")
    with pytest.raises(SeacraneInputError, match="scenario"):
        export_fmu("fig55", tmp_path / "a.fmu")
    user = tmp_path / "u.toml"  # a user controller would run unguarded inside the master
    user.write_text(f'id = "u"\n[controller]\nuser = "{ROOT / "examples" / "user_controller.py"}'
                    ':make_kernel_pd"\n')
    with pytest.raises(SeacraneInputError, match="controller.user"):
        export_fmu(user, tmp_path / "u.fmu")
    export_fmu(user, tmp_path / "u-plant.fmu", part="plant")  # the plant alone is fine


_COSIM = textwrap.dedent("""
    import json, sys
    import numpy as np
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    run = CosimExecution.from_osp_config_file(sys.argv[1])
    plant = run.slave_index_from_instance_name("plant")
    refs = {v.name.decode(): v.reference for v in run.slave_variables(plant)}
    names = ["trolley_y", "sway_theta", "payload_y"]
    observer = CosimObserver.create_last_value()
    run.add_observer(observer)
    rows = []
    for _ in range(int(sys.argv[2])):
        run.step(1)
        rows.append(observer.last_real_values(plant, [refs[n] for n in names]))
    json.dump({"names": names, "rows": rows}, open(sys.argv[3], "w"))
""")


def test_the_osp_example_runs_through_libcosim_and_is_seacrane_run(tmp_path):
    pytest.importorskip("libcosimpy")
    case = tmp_path / "osp"
    shutil.copytree(ROOT / "examples" / "osp", case)
    export_fmu("exp3", case / "exp3-plant.fmu", part="plant")
    export_fmu("exp3", case / "exp3-controller.fmu", part="controller")
    xml = (case / "OspSystemStructure.xml").read_text()
    for name in (*MEAS_NAMES, *COMMANDS):  # the structure connects every signal
        assert f'name="{name}"' in xml, name
    sc = load_scenario("exp3")
    n = round(sc.simulation.duration / sc.simulation.control_period)
    out = tmp_path / "cosim.json"
    proc = subprocess.run([sys.executable, "-c", _COSIM, str(case / "OspSystemStructure.xml"),
                           str(n), str(out)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    got = json.loads(out.read_text())
    ref = simulate(sc)
    rows = np.array(got["rows"])
    assert len(rows) == n
    for j, name in enumerate(got["names"]):  # row k: after step k, the sample t_{k+1}
        _close(rows[:, j], ref[name][1:], name)


def test_seacrane_fmu_export_command(tmp_path, capsys):
    from seacrane.cli import main

    out = tmp_path / "fig5.fmu"
    assert main(["fmu", "export", "fig5", "--out", str(out)]) == 0
    assert validate_fmu(str(out)) == []
    assert main(["fmu", "export", "fig5", "--out", str(out), "--part", "plant"]) == 0  # ours
    assert read_model_description(str(out)).coSimulation.modelIdentifier == "SeacranePlant"
    other = tmp_path / "mine.fmu"
    other.write_text("not seacrane's")
    capsys.readouterr()
    for argv, field in ((["fmu", "export", "fig5", "--out", str(other)], "--out"),
                        (["fmu", "export", "fig5", "--out", str(tmp_path / "a.zip")], "--out"),
                        (["fmu", "export", "fig55", "--out", str(out)], "scenario"),
                        (["fmu", "export", "fig5", "--out", str(tmp_path / "no" / "a.fmu")],
                         "--out")):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and field in err[0], err
    assert other.read_text() == "not seacrane's"  # never overwritten


@pytest.mark.parametrize("value", [1e300, math.inf, -math.inf])
def test_a_controller_input_that_is_no_reading_is_discarded_and_named(tmp_path, value):
    """meas.* of 1e300 were taken as readings; now fmi2Discard and a log line naming the
    input (NaN stays a reading not taken)."""
    from fmpy import fmi2

    path = export_fmu("fig5", tmp_path / "c.fmu", part="controller")
    md = read_model_description(str(path))
    messages = []
    callbacks = fmi2.fmi2CallbackFunctions()
    callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(
        lambda env, name, status, category, text: messages.append(text.decode()))
    callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(
        fmi2.defaultCallbacks.allocateMemory)
    callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.defaultCallbacks.freeMemory)
    ctl = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="c")
    refs = {v.name: v.valueReference for v in md.modelVariables}
    ctl.instantiate(callbacks=callbacks, loggingOn=True)
    ctl.setupExperiment(startTime=0.0)
    ctl.enterInitializationMode()
    ctl.exitInitializationMode()
    ctl.setReal([refs["meas.trolley_y"]], [value])
    with pytest.raises(Exception, match="discard"):
        ctl.doStep(0.0, 0.01)
    assert any("input meas.trolley_y: " in m and "not a sensor reading" in m
               for m in messages), messages
    ctl.setReal([refs["meas.trolley_y"]], [0.0])
    ctl.doStep(0.0, 0.01)  # unharmed: the next valid step is taken
