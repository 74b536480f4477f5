"""Paired controller comparison (`seacrane compare`)."""

import numpy as np
import pytest

from seacrane.cli import main
from seacrane.errors import SeacraneInputError
from seacrane.study.compare import CONTROLLERS, compare, parse_controller_list
from seacrane.study.scenarios import load_scenario


def test_runs_are_paired_and_files_written(tmp_path):
    sc = load_scenario("fig6").with_simulation(duration=6.0)
    metrics, results = compare(sc, ["fsmc", "smc", "lqr", "zvd"], tmp_path)
    # same sea and the same noise draws for every controller
    for r in results.values():
        np.testing.assert_array_equal(r["ship_roll"], results["fsmc"]["ship_roll"])
        np.testing.assert_array_equal(r["ship_roll_measured"] - r["ship_roll"],
                                      results["fsmc"]["ship_roll_measured"]
                                      - results["fsmc"]["ship_roll"])
    assert set(metrics) == {"fsmc", "smc", "lqr", "zvd"}
    for ext in ("csv", "md", "png"):
        assert (tmp_path / f"fig6.compare.{ext}").stat().st_size > 0
    assert "| lqr |" in (tmp_path / "fig6.compare.md").read_text()


def test_smc_differs_from_fsmc_only_in_the_gain(tmp_path):
    sc = load_scenario("fig4").with_simulation(duration=2.0)
    _, r = compare(sc, ["fsmc", "smc"], tmp_path)
    assert np.all(r["smc"]["gain"] == sc.controller.switching_gain)
    assert np.min(r["fsmc"]["gain"]) < sc.controller.switching_gain


def test_controller_list_validation():
    assert parse_controller_list("fsmc, lqr") == ["fsmc", "lqr"]
    with pytest.raises(SeacraneInputError, match="unknown controller 'lqg'"):
        parse_controller_list("fsmc,lqg")
    with pytest.raises(SeacraneInputError, match="named twice"):
        parse_controller_list("fsmc,fsmc")
    assert set(CONTROLLERS) >= {"fsmc", "smc", "lqr", "zvd", "pd", "bl-smc"}


def test_cli_compare(tmp_path, capsys):
    assert main(["compare", "fig4", "--controllers", "fsmc,pd", "--out", str(tmp_path)]) == 0
    assert "| pd |" in capsys.readouterr().out
    assert main(["compare", "fig4", "--controllers", "nope"]) == 2


def test_cli_compare_exp3_acceptance_command(tmp_path, capsys):
    argv = ["compare", "exp3", "--controllers", "fsmc,smc,lqr,zvd", "--out", str(tmp_path)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    for name in ("fsmc", "smc", "lqr", "zvd"):
        assert f"| {name} |" in out
    assert (tmp_path / "exp3.compare.png").stat().st_size > 10_000
