"""Command line: exit codes, one-line errors, files written."""

import json
import subprocess
import sys

import pytest

from seacrane.cli import main


def run_cli(*args, cwd=None):
    proc = subprocess.run([sys.executable, "-m", "seacrane.cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)
    return proc.returncode, proc.stdout, proc.stderr


@pytest.mark.parametrize(
    "toml, message",
    [
        ('id = "x"\n[crane\n', "malformed TOML"),
        ('id = "x"\n[crane]\npayload_mass = -1.0\n', "crane.payload_mass: must be in"),
        ('id = "x"\n[crane]\nrope_length = 0\n', "crane.rope_length: must be in"),
        ('id = "x"\n[crane]\nropelength = 0.7\n', "unknown key 'ropelength'"),
    ],
)
def test_bad_scenario_file_one_line_exit_2(tmp_path, toml, message):
    p = tmp_path / "bad.toml"
    p.write_text(toml)
    code, out, err = run_cli("run", str(p), "--out", str(tmp_path / "o"))
    assert code == 2
    assert message in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_bad_roll_csv_exit_2(tmp_path):
    (tmp_path / "roll.csv").write_text("time,roll\n0,0\n0.1,0\n0.05,0\n0.2,nan\n")
    p = tmp_path / "rec.toml"
    p.write_text('id = "rec"\nduration = 0.1\n[ship]\nkind = "recorded"\nfile = "roll.csv"\n')
    code, _, err = run_cli("run", str(p))
    assert code == 2 and "ship.file" in err and "Traceback" not in err


def test_unknown_id_exit_2(capsys):
    assert main(["run", "fig9"]) == 2
    err = capsys.readouterr().err
    assert "unknown scenario id 'fig9'" in err


def test_usage_error_exit_2(capsys):
    with pytest.raises(SystemExit) as info:
        main(["run"])
    assert info.value.code == 2


def test_scenarios_lists_builtins(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    for sid in ("fig4", "fig5", "fig5-nocomp", "fig6", "fig7", "fig8"):
        assert sid in out


def test_help_everywhere():
    for args in ([], ["reproduce"], ["run"], ["scenarios"]):
        code, out, _ = run_cli(*args, "--help")
        assert code == 0 and "usage: seacrane" in out


def test_run_writes_files(tmp_path, capsys):
    p = tmp_path / "short.toml"
    p.write_text('id = "short"\nduration = 2.0\nband_start = 1.0\n[ship]\nkind = "harmonic"\n')
    assert main(["run", str(p), "--out", str(tmp_path)]) == 0
    for ext in ("csv", "npz", "png", "metrics.json"):
        assert (tmp_path / f"short.{ext}").exists()
    metrics = json.loads((tmp_path / "short.metrics.json").read_text())
    assert "payload_band_m" in metrics


def test_diverging_run_exit_1_keeps_results(tmp_path):
    p = tmp_path / "wild.toml"
    p.write_text('id = "wild"\nduration = 5.0\nband_start = 1.0\n[controller]\nk1 = 200.0\n'
                 'k2 = 400.0\nswitching_gain = 5000.0\n')
    code, out, err = run_cli("run", str(p), "--out", str(tmp_path))
    assert code == 1
    assert "diverged" in err and "Traceback" not in err
    assert (tmp_path / "wild.csv").exists()
