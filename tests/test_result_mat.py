"""`SimulationResult.to_mat` / `from_mat`: the run as a MATLAB file, read back bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.io import loadmat, savemat

from seacrane.errors import SeacraneInputError
from seacrane.loop.metrics import compute_all
from seacrane.loop.result import SIGNALS, SimulationResult
from seacrane.loop.simulate import simulate
from seacrane.study.scenarios import builtin_data, load_scenario


@pytest.fixture(scope="module")
def landing():
    sc = load_scenario("landing").with_simulation(duration=6.0)
    result = simulate(sc)
    return result, compute_all(result)


def test_round_trip_is_bit_exact(landing, tmp_path):
    result, metrics = landing
    path = result.to_mat(tmp_path / "landing.mat", metrics, builtin_data("landing"))
    back = SimulationResult.from_mat(path)
    assert list(back.signals) == list(result.signals)
    for name in result.signals:
        np.testing.assert_array_equal(back[name], result[name], err_msg=name)
    assert (back.scenario_id, back.status, back.message, back.meta) == (
        result.scenario_id, result.status, result.message, result.meta)
    assert back.target_payload_y == result.target_payload_y


def test_what_matlab_sees(landing, tmp_path):
    result, metrics = landing
    path = result.to_mat(tmp_path / "landing.mat", metrics, builtin_data("landing"))
    data = loadmat(path)  # the raw MATLAB view: structs, column vectors
    n = len(result.time)
    assert data["signals"]["sway_theta"][0, 0].shape == (n, 1)
    assert data["units"]["rope_tension"][0, 0][0] == SIGNALS["rope_tension"][0] == "N"
    cells = loadmat(path, simplify_cells=True)
    for k, v in metrics.items():
        got = cells["metrics"][k]
        assert (math.isnan(v) and math.isnan(got)) or got == v, k
    assert cells["info"]["scenario"]["id"] == "landing"
    assert cells["info"]["scenario"]["seed"] == builtin_data("landing")["seed"]
    assert cells["info"]["scenario_id"] == "landing"


def test_a_foreign_mat_file_is_refused(tmp_path):
    savemat(tmp_path / "other.mat", {"x": np.arange(3.0)})
    with pytest.raises(SeacraneInputError, match="not a seacrane result"):
        SimulationResult.from_mat(tmp_path / "other.mat")
    (tmp_path / "text.mat").write_text("not a mat file")
    with pytest.raises(SeacraneInputError, match="not a seacrane result"):
        SimulationResult.from_mat(tmp_path / "text.mat")


def test_seacrane_run_format_mat(tmp_path, capsys):
    from seacrane.cli import main

    assert main(["run", "fig5", "--format", "mat", "--out", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig5.mat", "fig5.metrics.json",
                                                          "fig5.png"]
    back = SimulationResult.from_mat(tmp_path / "fig5.mat")
    ref = simulate(load_scenario("fig5"))
    np.testing.assert_array_equal(back["payload_y"], ref["payload_y"])
    cells = loadmat(tmp_path / "fig5.mat", simplify_cells=True)
    assert cells["info"]["scenario"]["crane"]["rope_length"] == 0.7
    capsys.readouterr()
    assert main(["run", "fig5", "--format", "mat,xlsx", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--format" in err[0] and "csv, npz, mat" in err[0]
