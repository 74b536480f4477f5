"""Hostile input files (issue 30): RAO files of every format, rope and payload, weather
records, Gym actions and FMU inputs.

Each case ends in exit 2 with one line naming the field (its schema path) and the file, or
in the documented result — never an internal error, a silently meaningless run or a
memory blow-up.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from seacrane.cli import main
from seacrane.errors import SeacraneInputError
from seacrane.plant.vessel import RaoTable

ROOT = Path(__file__).resolve().parents[1]
MSS = ROOT / "examples" / "vessels" / "mss"
FPSO_RAO = ROOT / "src" / "seacrane" / "builtin_scenarios" / "fpso-rao.csv"


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def _sea(tmp_path: Path, rao_file: str, *extra: str) -> str:
    """A short full-scale crane in a sea through ``rao_file`` (read by ``check``)."""
    lines = ['id = "s"', "duration = 4.0", "band_start = 1.0", "target_payload_y = 0.0",
             "[crane]", "trolley_mass = 30000.0", "payload_mass = 30000.0",
             "crane_height = 30.0", "rope_length = 20.0", "[ship]", 'kind = "sea"',
             "hs = 2.0", "tp = 10.0", "heading_deg = 150.0", "n_components = 50",
             f"rao_file = {rao_file!r}", *extra,
             "[simulation]", "control_period = 0.05", "integrator_step = 0.01"]  # fmt: skip
    path = tmp_path / "s.toml"
    path.write_text("\n".join(lines).replace("'", '"') + "\n")
    return str(path)


def _check(capsys, scenario: str, field: str = "ship.rao_file", file: str | None = None
           ) -> str:  # fmt: skip
    """``check`` of ``scenario`` refused in one line naming ``field`` (and ``file``)."""
    assert main(["check", scenario]) == 2
    line = _one_line(capsys)
    assert line.startswith(f"seacrane: error: s.toml: {field}: "), line
    assert file is None or f"{file}'" in line, line
    assert "rao.file" not in line and "rao.values" not in line and "rao.heading" not in line
    return line


# --------------------------------------------------------------------------- RAO values


def _edited_fpso(tmp_path: Path, dof: str, value: float, name: str = "rao.csv",
                 first_omega: float = 0.0) -> Path:  # fmt: skip
    """The built-in FPSO table (re, im) with ``dof`` set to ``value`` everywhere (and the
    frequencies below ``first_omega`` dropped)."""
    rows = []
    for line in FPSO_RAO.read_text().splitlines():
        cells = line.split(",")
        if len(cells) == 5 and cells[0] != "omega" and not line.startswith("#"):
            if float(cells[0]) < first_omega:
                continue
            if cells[2] == dof:
                cells[3], cells[4] = repr(value), "0.0"
        rows.append(",".join(cells))
    path = tmp_path / name
    path.write_text("\n".join(rows) + "\n")
    return path


@pytest.mark.parametrize("dof, value, unit", [
    ("surge", 1000.0, "m/m"), ("sway", 1e308, "m/m"), ("yaw", 1e308, "rad/m"),
    ("heave", 11.0, "m/m"), ("pitch", 1.5, "rad/m"), ("roll", 3.0, "rad/m"),
])  # fmt: skip
def test_an_rao_no_hull_has_is_refused_in_every_motion(tmp_path, capsys, dof, value, unit):
    """A surge RAO of 1000 m/m ran to "status ok" with the trolley at 1408 m/s; sway and
    yaw at 1e308 ended as "run diverged". Every motion is capped at every frequency."""
    _edited_fpso(tmp_path, dof, value)
    line = _check(capsys, _sea(tmp_path, "rao.csv"), file="rao.csv")
    if dof in ("heave", "roll", "pitch"):  # beyond the cap in long waves too: the likely cause
        assert f"{dof} RAO in long waves" in line
        return
    assert f"'rao.csv': the {dof} RAO at omega=0.03834 rad/s, heading 140 deg is " in line
    assert f"{value:.3g} {unit}" in line and "which no hull has" in line


def test_the_cap_holds_for_a_table_that_starts_at_short_waves(tmp_path, capsys):
    _edited_fpso(tmp_path, "surge", 50.0, first_omega=0.3)
    line = _check(capsys, _sea(tmp_path, "rao.csv", "omega_min = 0.35"), file="rao.csv")
    assert "the surge RAO at omega=0.3" in line and "50 m/m" in line


def test_the_cap_holds_through_the_api():
    table = RaoTable.from_file(FPSO_RAO)
    big = {**table.values, "sway": table.values["sway"] * 0 + 20.0}
    RaoTable(table.omega, table.heading, big)  # the table itself: any numbers
    from seacrane.plant.bem import check_plausible

    with pytest.raises(SeacraneInputError, match=r"^rao\.file: 'x': the sway RAO at omega="):
        check_plausible(table.omega, table.heading, big, "'x'")


# --------------------------------------------------------------------------- WAMIT


def _wamit(tmp_path: Path, out_text: str | None) -> Path:
    shutil.copy(MSS / "fpso.4", tmp_path / "fpso.4")
    if out_text is not None:
        (tmp_path / "fpso.out").write_text(out_text)
    return tmp_path / "fpso.4"


@pytest.mark.parametrize("cell", ["-", "", "abc", "-1.0", "0", "nan"])
def test_a_wamit_out_with_a_bad_length_scale(tmp_path, capsys, cell):
    _wamit(tmp_path, f" Header\n Length scale:  {cell}\n Wave period (sec)\n")
    line = _check(capsys, _sea(tmp_path, "fpso.4"), file="fpso.out")
    assert f"'Length scale: {cell}', not a length > 0 [m]" in line


def test_the_wrong_ulen_hint_names_ship_rao_ulen(tmp_path, capsys):
    _wamit(tmp_path, None)
    line = _check(capsys, _sea(tmp_path, "fpso.4", "rao_ulen = 0.01"), file="fpso.4")
    assert "roll RAO in long waves" in line
    assert "ship.rao_ulen likely too small" in line
    line = _check(capsys, _sea(tmp_path, "fpso.4", "rao_ulen = 100.0"))
    assert "ship.rao_ulen likely too large" in line


def test_wamit_format_on_a_mat_file_says_it_is_a_mat_file(tmp_path, capsys):
    shutil.copy(MSS / "fpso.mat", tmp_path / "fpso.mat")
    line = _check(capsys, _sea(tmp_path, "fpso.mat", 'rao_format = "wamit"',
                               "rao_ulen = 1.0"), file="fpso.mat")  # fmt: skip
    assert "looks like a MAT-file" in line and "UTF-8" not in line


@pytest.mark.parametrize("name, option", [("fpso.mat", "rao_ulen = 1.0"),
                                          ("fpso-rao.csv", "rao_ulen = 1.0"),
                                          ("fpso.mat", 'rao_period_kind = "omega"')])
def test_wamit_options_with_another_format_are_refused_alike(tmp_path, capsys, name, option):
    """``rao_ulen`` with a ``.mat`` was ignored, with a CSV refused: both refused now."""
    shutil.copy(MSS / name if name.endswith(".mat") else FPSO_RAO, tmp_path / name)
    key = option.split(" =")[0]
    line = _check(capsys, _sea(tmp_path, name, option), f"ship.{key}", name)
    assert "only for WAMIT .4 files, not " in line


# --------------------------------------------------------------------------- MSS


def _mss(tmp_path: Path, edit) -> Path:
    """fpso.mat at its first speed, saved again after ``edit(vessel dict)``."""
    from scipy.io import loadmat, savemat

    v = loadmat(MSS / "fpso.mat", squeeze_me=True, struct_as_record=False)["vessel"]
    amp = np.empty(6, dtype=object)
    phase = np.empty(6, dtype=object)
    for k in range(6):
        amp[k] = v.motionRAO.amp[k][:, :, 0]
        phase[k] = v.motionRAO.phase[k][:, :, 0]
    vessel = {"headings": v.headings, "velocities": 0.0,
              "motionRAO": {"w": v.motionRAO.w, "amp": amp, "phase": phase}}
    edit(vessel)
    path = tmp_path / "ship.mat"
    savemat(path, {"vessel": vessel})
    return path


def _complex_amp(v):
    v["motionRAO"]["amp"][2] = v["motionRAO"]["amp"][2] * (1.0 + 0.5j)


def _duplicated_heading(v):
    v["headings"] = np.concatenate([v["headings"][:1], v["headings"][:-1]])


@pytest.mark.parametrize("edit, needle", [
    (_complex_amp, "motionRAO.amp{3} holds complex numbers"),
    (lambda v: v.update(velocities="fast"), "velocities must be a numeric array, got text"),
    (lambda v: v.update(velocities={"u": 1.0}), "velocities must be a numeric array, got a "
                                                "struct"),
    (lambda v: v["motionRAO"].update(w="x"), "motionRAO.w must be a numeric array"),
    (lambda v: v["motionRAO"].update(amp="x"), "motionRAO.amp and phase must hold 6 arrays"),
    (_duplicated_heading, "heading: must be strictly increasing, duplicated"),
])  # fmt: skip
def test_bad_mss_files_are_one_line_naming_the_file(tmp_path, capsys, edit, needle):
    _mss(tmp_path, edit)
    with _NoWarnings():
        line = _check(capsys, _sea(tmp_path, "ship.mat"), file="ship.mat")
    assert needle in line


class _NoWarnings:
    """No raw numpy warning (a ComplexWarning dropped the imaginary part silently)."""

    def __enter__(self):
        import warnings

        self._catch = warnings.catch_warnings()
        self._catch.__enter__()
        warnings.simplefilter("error")

    def __exit__(self, *exc):
        self._catch.__exit__(*exc)
        return False


# --------------------------------------------------------------------------- Capytaine


def _capytaine(tmp_path: Path, labels=("re", "im"), speed=None) -> Path:
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    table = RaoTable.from_file(FPSO_RAO)
    arr = np.stack([np.conj(table.values[d]) for d in table.dofs], axis=-1)
    data = np.stack([arr.real, arr.imag], axis=-1)
    ds = xr.Dataset({"RAO": (("omega", "wave_direction", "radiating_dof", "complex"), data)},
                    coords={"omega": table.omega, "wave_direction": np.radians(table.heading),
                            "radiating_dof": [d.capitalize() for d in table.dofs],
                            "complex": list(labels)})  # fmt: skip
    if speed is not None:
        ds["forward_speed"] = speed
    path = tmp_path / "ship.nc"
    ds.to_netcdf(path, engine="h5netcdf")
    return path


def test_a_capytaine_file_reads(tmp_path):
    table = RaoTable.from_file(_capytaine(tmp_path))
    np.testing.assert_allclose(table.values["roll"], RaoTable.from_file(FPSO_RAO).values["roll"])


@pytest.mark.parametrize("labels, speed, needle", [
    (("real", "imag"), None, "complex must have the labels re and im"),
    (("re", "im"), "fast", "forward_speed must be a finite number [m/s]"),
])  # fmt: skip
def test_bad_capytaine_files_are_one_line(tmp_path, capsys, labels, speed, needle):
    _capytaine(tmp_path, labels, speed)
    line = _check(capsys, _sea(tmp_path, "ship.nc"), file="ship.nc")
    assert needle in line


def test_reader_messages_name_the_scenario_field_not_the_api(tmp_path, capsys):
    """Every message of the readers names ``ship.rao_file`` and the file (the field is
    passed through, not renamed at the boundary)."""
    _capytaine(tmp_path, ("real", "imag"))
    with pytest.raises(SeacraneInputError, match=r"^f: .*ship.nc.*complex must have"):
        RaoTable.from_file(tmp_path / "ship.nc", field="f")
    with pytest.raises(SeacraneInputError, match=r"^rao\.file: .*ship.nc"):
        RaoTable.from_file(tmp_path / "ship.nc")


# --------------------------------------------------------------------------- drive limits

_VIOLENT = """id = "s"
duration = 10.0
band_start = 1.0
target_payload_y = 5.0
[crane]
trolley_mass = 30000.0
payload_mass = 25000.0
crane_height = 20.0
rope_length = 15.0
{gantry}
[ship]
kind = "harmonic"
sway_amplitude = 20.0
sway_frequency = 0.5
surge_amplitude = 20.0
surge_frequency = 0.4
[actuator]
trolley_speed_max = 1.0
gantry_speed_max = 0.5
[simulation]
control_period = 0.01
integrator_step = 0.01
force_limit = 120000.0
gantry_force_limit = 200000.0
"""


@pytest.mark.parametrize("gantry", [False, True], ids=["planar", "gantry"])
def test_speed_limits_hold_whatever_the_base_does(tmp_path, gantry):
    """A base swaying ±20 m at 0.5 rad/s (5 m/s², ten times what the 120 kN drive can
    give a 55 t trolley and payload) dragged the trolley at 10.6 m/s relative to the crane
    under trolley_speed_max = 1 m/s (the force limit was applied after the speed window).
    The speed window wins now: within 1e-3 of v_max (the sway changing a0 within a period),
    1e-2 for the trolley of an actuated gantry (the gantry's limit changes its force after
    the trolley's was set, docs/model.md "Actuator limits")."""
    from seacrane.loop.simulate import simulate
    from seacrane.study.scenarios import load_scenario

    body = _VIOLENT.format(gantry="gantry_mass = 100000.0\ngantry_position = 0.0\n"
                           "[controller_3d]\ntarget_payload_x = 0.0" if gantry else "")
    (tmp_path / "s.toml").write_text(body)
    result = simulate(load_scenario(tmp_path / "s.toml"))
    assert result.status == "ok"
    s = result.signals
    assert float(np.max(np.abs(s["force"]))) > 120000.0  # braking past the force limit
    assert float(np.max(np.abs(s["trolley_y_dot"]))) <= 1.0 * (1.0 + (1e-2 if gantry else 1e-3))
    if gantry:
        assert float(np.max(np.abs(s["gantry_x_dot"]))) <= 0.5 * (1.0 + 1e-3)


# --------------------------------------------------------------------------- rope


@pytest.mark.parametrize("stiffness, refused", [(1.0, True), (3.9e6, True), (4.0e6, False),
                                                (1.9e8, False)])  # fmt: skip
def test_a_rope_the_payload_stretches_past_5_percent_is_refused(tmp_path, capsys,
                                                               stiffness, refused):  # fmt: skip
    """``[rope] stiffness = 1`` with a 20 t payload: a 2 000 km static stretch, exit 0."""
    path = tmp_path / "s.toml"
    path.write_text('id = "s"\nduration = 4.0\nband_start = 1.0\n[crane]\n'
                    'trolley_mass = 30000.0\npayload_mass = 20000.0\ncrane_height = 30.0\n'
                    f'rope_length = 10.0\n[rope]\nstiffness = {stiffness!r}\n'
                    '[simulation]\ncontrol_period = 0.05\nintegrator_step = 0.001\n')
    code = main(["check", str(path)])
    if not refused:
        assert code == 0
        return
    assert code == 2
    line = _one_line(capsys)
    assert line.startswith("seacrane: error: s.toml: rope.stiffness: ")
    assert "crane.payload_mass 20000 kg" in line and "more than 0.05" in line
    if stiffness == 1.0:
        assert "(1.96e+06 m at l = 10 m)" in line
