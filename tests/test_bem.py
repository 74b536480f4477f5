"""RAO files of the field: WAMIT ``.4``, MSS vessel ``.mat``, Capytaine NetCDF.

The MSS fixtures in ``examples/vessels/mss`` are Fossen's Marine Systems Simulator data (MIT
licence, notice beside them): the same FPSO as WAMIT output and as an MSS vessel struct is a
conversion test in two conventions.
"""

from __future__ import annotations

import math
import shutil
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from seacrane.errors import SeacraneInputError
from seacrane.plant import bem
from seacrane.plant.vessel import RAO_DOFS, RaoTable

MSS = Path(__file__).resolve().parents[1] / "examples" / "vessels" / "mss"
FPSO_4 = MSS / "fpso.4"
FPSO_MAT = MSS / "fpso.mat"
S175 = MSS / "s175.mat"
G = 9.81


@pytest.fixture(scope="module")
def fpso_wamit() -> RaoTable:
    return RaoTable.from_file(FPSO_4)


@pytest.fixture(scope="module")
def fpso_mss() -> RaoTable:
    return RaoTable.from_file(FPSO_MAT)


def test_fixtures_keep_their_licence() -> None:
    licence = (MSS / "LICENSE").read_text()
    assert "MIT License" in licence and "Thor I. Fossen" in licence
    assert "cybergalactic/MSS" in (MSS / "README.md").read_text()


def test_wamit_and_mss_files_of_the_fpso_agree_after_conversion(
        fpso_wamit: RaoTable, fpso_mss: RaoTable) -> None:  # fmt: skip
    """fpso.4 (WAMIT axes, 0–180°, non-dimensional) and fpso.mat (z down, y starboard,
    0–350°): every DOF at every grid frequency and every 10° heading of the circle, to the
    .4 file's printed precision (7 significant digits on Re, Im, modulus and phase)."""
    assert fpso_wamit.dofs == fpso_mss.dofs == RAO_DOFS
    assert fpso_wamit.heading_mode == "symmetric" and fpso_mss.heading_mode == "periodic"
    np.testing.assert_allclose(fpso_wamit.omega, fpso_mss.omega, rtol=1e-6)
    w, b = np.meshgrid(fpso_wamit.omega, np.arange(0.0, 360.0, 10.0), indexing="ij")
    for dof in RAO_DOFS:
        x, y = fpso_wamit.rao(dof, w, b), fpso_mss.rao(dof, w, b)
        scale = float(np.abs(x).max())
        assert scale > 0.0
        assert np.all(np.abs(x - y) <= 3e-6 * np.abs(x) + 1e-6 * scale), dof


def test_wamit_values_at_grid_points_are_the_files(fpso_wamit: RaoTable) -> None:
    rows = np.loadtxt(FPSO_4)
    rng = np.random.default_rng(4)
    for per, beta, mode, mod, pha, re_, im_ in rows[rng.choice(len(rows), 200)]:
        value = fpso_wamit.rao(RAO_DOFS[int(mode) - 1], 2 * math.pi / per, beta)
        assert value == pytest.approx(complex(re_, im_), abs=1e-15)  # ULEN = 1 m (the .out)
        assert abs(value) == pytest.approx(mod, rel=1e-6, abs=1e-12)
        if mod > 1e-6:
            assert math.degrees(np.angle(value)) == pytest.approx(pha, abs=2e-4) or abs(
                abs(math.degrees(np.angle(value)) - pha) - 360.0) < 2e-4


def test_mss_values_at_grid_points_are_the_files_in_seacrane_axes(fpso_mss: RaoTable) -> None:
    from scipy.io import loadmat

    vessel = loadmat(FPSO_MAT, squeeze_me=True, struct_as_record=False)["vessel"]
    signs = {"surge": 1, "sway": -1, "heave": -1, "roll": 1, "pitch": -1, "yaw": -1}
    for d, dof in enumerate(RAO_DOFS):
        amp, phase = vessel.motionRAO.amp[d], vessel.motionRAO.phase[d]
        for i, j in ((3, 2), (20, 9), (40, 30), (57, 35)):
            beta_s = (360.0 - math.degrees(vessel.headings[j])) % 360.0
            expected = signs[dof] * amp[i, j, 0] * np.exp(1j * phase[i, j, 0])
            got = fpso_mss.rao(dof, vessel.motionRAO.w[i], beta_s)
            assert got == pytest.approx(expected, abs=1e-12), (dof, i, j)


@pytest.mark.parametrize("path", [FPSO_4, FPSO_MAT, S175], ids=lambda p: p.name)
def test_long_wave_limits(path: Path) -> None:
    """In the longest waves of each file the hull follows the surface: heave → 1, roll →
    −i k sin β, pitch → +i k cos β (seacrane's quasi-static RAOs, docs/sea.md)."""
    table = RaoTable.from_file(path)
    w0 = table.omega[0]
    k = w0 * w0 / G
    for beta in (0.0, 90.0, 180.0, 270.0):
        assert table.rao("heave", w0, beta) == pytest.approx(1.0, abs=2e-3)
    for beta in (90.0, 270.0):
        expected = -1j * k * math.sin(math.radians(beta))
        assert table.rao("roll", w0, beta) == pytest.approx(expected, rel=0.4)
    for beta in (0.0, 180.0):
        expected = 1j * k * math.cos(math.radians(beta))
        assert table.rao("pitch", w0, beta) == pytest.approx(expected, rel=0.05)


def test_mss_speed_is_selected_and_checked() -> None:
    zero = RaoTable.from_file(S175)
    fast = RaoTable.from_file(S175, speed=5.144444)
    assert zero.speed == 0.0 and fast.speed == pytest.approx(5.144444)
    assert not np.allclose(zero.values["pitch"], fast.values["pitch"])
    with pytest.raises(SeacraneInputError, match=r"rao.speed: .* at speeds 0, 2.57222"):
        RaoTable.from_file(S175, speed=3.0)


def test_wamit_without_ulen_is_refused(tmp_path: Path) -> None:
    alone = tmp_path / "fpso.4"
    shutil.copy(FPSO_4, alone)
    with pytest.raises(SeacraneInputError, match=r"rao.ulen: .* non-dimensional .*fpso.out"):
        RaoTable.from_file(alone)
    assert RaoTable.from_file(alone, ulen=1.0).rao("roll", 0.5, 90.0) != 0


def test_unit_mistakes_are_caught_and_named(tmp_path: Path) -> None:
    alone = tmp_path / "fpso.4"
    shutil.copy(FPSO_4, alone)
    with pytest.raises(SeacraneInputError, match=r"fpso.4.*roll RAO in long waves.*ULEN"):
        RaoTable.from_file(alone, ulen=0.01)  # the rotations 100 times too large
    with pytest.raises(SeacraneInputError, match="ULEN applied twice"):
        RaoTable.from_file(alone, ulen=100.0)
    table = RaoTable.from_file(FPSO_4)
    in_degrees = {d: v * (180 / math.pi if d in ("roll", "pitch", "yaw") else 1.0)
                  for d, v in table.values.items()}  # fmt: skip
    RaoTable(table.omega, table.heading, in_degrees).to_csv(tmp_path / "deg.csv")
    with pytest.raises(SeacraneInputError, match=r"deg.csv.*57.3: deg/m read as rad/m"):
        RaoTable.from_file(tmp_path / "deg.csv")
    assert RaoTable.from_file(tmp_path / "deg.csv", check=False).dofs == RAO_DOFS


@pytest.mark.parametrize("text, message", [
    ("1.0 0.0 1 0.1 0.0 0.1\n", "has 6 columns, a WAMIT .4 line has 7"),
    ("1.0 0.0 x 0.1 0.0 0.1 0.0\n", "not a WAMIT .4 line"),
    ("1.0 nan 1 0.1 0.0 0.1 0.0\n", "must be finite"),
    ("1.0 0.0 1 0.1 0.0 0.1 0.0\n1.0 0.0 1 0.1 0.0 0.1 0.0\n", "a second line for mode 1"),
    ("1.0 0.0 1 0.1 0.0 0.1 0.0\n2.0 0.0 1 0.1 0.0 0.1 0.0\n1.0 0.0 3 0.1 0.0 0.1 0.0\n",
     "incomplete grid: no value of heave"),
    ("-1.0 0.0 1 0.1 0.0 0.1 0.0\n", "holds no motion RAO line"),
])  # fmt: skip
def test_bad_wamit_files(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.4"
    path.write_text(text)
    with pytest.raises(SeacraneInputError, match=message.replace("(", r"\(")):
        RaoTable.from_file(path, ulen=1.0)


def _mat_header() -> bytes:
    return b"MATLAB 5.0 MAT-file, crafted".ljust(116, b" ") + bytes(8) + b"\x00\x01IM"


def test_bad_mat_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    cases = {
        "short.mat": b"MATLAB",
        "text.mat": b"not a mat file".ljust(200, b"."),
        "v73.mat": b"MATLAB 7.3 MAT-file".ljust(200, b" "),
    }
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        with pytest.raises(SeacraneInputError, match="rao.file"):
            RaoTable.from_file(tmp_path / name)
    # a zlib bomb: a compressed element that inflates past the budget is refused unread
    monkeypatch.setattr(bem, "MAX_DECOMPRESSED_BYTES", 1 << 20)
    payload = zlib.compress(bytes(8 << 20))
    bomb = tmp_path / "bomb.mat"
    bomb.write_bytes(_mat_header() + struct.pack("<II", 15, len(payload)) + payload)
    with pytest.raises(SeacraneInputError, match="inflates to more than 1 MiB"):
        RaoTable.from_file(bomb)
    # a valid MAT-file without a vessel struct
    from scipy.io import savemat

    savemat(tmp_path / "other.mat", {"x": np.ones(3)})
    with pytest.raises(SeacraneInputError, match="holds no struct named vessel"):
        RaoTable.from_file(tmp_path / "other.mat")


def test_format_from_extension_and_override(tmp_path: Path) -> None:
    with pytest.raises(SeacraneInputError, match="cannot tell the format .* '.dat'"):
        RaoTable.from_file(tmp_path / "x.dat")
    with pytest.raises(SeacraneInputError, match="rao.format: must be one of"):
        RaoTable.from_file(FPSO_4, "nemoh")
    renamed = tmp_path / "fpso.dat"
    shutil.copy(FPSO_4, renamed)
    shutil.copy(MSS / "fpso.out", tmp_path / "fpso.out")
    assert RaoTable.from_file(renamed, "wamit").omega.size == 58


def _sea_scenario(tmp_path: Path, rao_file: Path, **ship: object) -> Path:
    lines = [f'id = "bem-{rao_file.suffix[1:]}"', "duration = 6.0", "band_start = 1.0",
             "target_payload_y = 0.0", "[crane]", "trolley_mass = 30000.0",
             "payload_mass = 30000.0", "crane_height = 30.0", "rope_length = 20.0",
             "[ship]", 'kind = "sea"', "hs = 2.0", "tp = 10.0", "heading_deg = 150.0",
             "n_components = 100", f"rao_file = {str(rao_file)!r}",
             *(f"{k} = {v!r}" for k, v in ship.items()),
             "[simulation]", "control_period = 0.05", "integrator_step = 0.01"]  # fmt: skip
    path = tmp_path / f"sea-{rao_file.suffix[1:]}.toml"
    path.write_text("\n".join(lines).replace("'", '"') + "\n")
    return path


@pytest.mark.parametrize(("name", "data"), [
    ("short.mat", b"MATLAB"), ("bad.nc", b"x"), ("bad.csv", b"omega,heading_deg,dof\n1,2\n"),
])  # fmt: skip
def test_a_scenario_s_damaged_rao_file_names_ship_rao_file(tmp_path: Path, name: str,
                                                           data: bytes) -> None:  # fmt: skip
    """The readers' messages name the scenario's field, not the API's ``rao.file``."""
    from seacrane.study.scenarios import load_scenario

    (tmp_path / name).write_bytes(data)
    with pytest.raises(SeacraneInputError, match=r"^sea-\w+\.toml: ship\.rao_file: ") as info:
        load_scenario(_sea_scenario(tmp_path, tmp_path / name))
    assert "rao.file" not in str(info.value)
    with pytest.raises(SeacraneInputError, match=r"^rao\.file: "):  # the API's own name
        RaoTable.from_file(tmp_path / name)


@pytest.mark.parametrize("rao_file", [FPSO_4, FPSO_MAT], ids=lambda p: p.name)
def test_a_scenario_reads_bem_files(tmp_path: Path, rao_file: Path) -> None:
    from seacrane.loop.simulate import simulate
    from seacrane.study.scenarios import load_scenario

    sc = load_scenario(_sea_scenario(tmp_path, rao_file))
    assert sc.ship.rao.dofs == RAO_DOFS
    result = simulate(sc)
    assert result.status == "ok"
    assert 0.0 < float(np.max(np.abs(result.signals["ship_roll"]))) < 0.2


def test_scenario_names_its_own_fields(tmp_path: Path) -> None:
    from seacrane.study.scenarios import load_scenario

    alone = tmp_path / "x.4"
    shutil.copy(FPSO_4, alone)
    with pytest.raises(SeacraneInputError, match=r"toml: ship.rao_ulen: "):
        load_scenario(_sea_scenario(tmp_path, alone))
    with pytest.raises(SeacraneInputError, match=r"toml: ship.rao_format: must be one of"):
        load_scenario(_sea_scenario(tmp_path, FPSO_4, rao_format="nemoh"))
    with pytest.raises(SeacraneInputError, match=r"toml: ship.speed: .* at speeds"):
        load_scenario(_sea_scenario(tmp_path, S175, speed=3.0))
    sc = load_scenario(_sea_scenario(tmp_path, alone, rao_ulen=1.0))
    assert sc.ship.rao.omega.size == 58


def test_capytaine_box_barge_read_back(tmp_path: Path) -> None:
    """Capytaine itself on a box barge: its NetCDF export read back, in seacrane's
    conventions (e^{+iωt}: roll in beam seas → −i k, pitch in head seas → −i k)."""
    cpt = pytest.importorskip("capytaine")
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    mesh = cpt.mesh_parallelepiped(size=(40.0, 12.0, 8.0), center=(0.0, 0.0, 0.0),
                                   resolution=(12, 4, 3), name="barge")  # fmt: skip
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)),
                            center_of_mass=(0.0, 0.0, -1.0)).immersed_part()  # fmt: skip
    body.inertia_matrix = body.compute_rigid_body_inertia()
    body.hydrostatic_stiffness = body.compute_hydrostatic_stiffness()
    omega = np.array([0.1, 0.2, 0.6, 1.0])
    test_matrix = xr.Dataset(coords={"omega": omega, "wave_direction": np.radians([0, 90, 180]),
                                     "radiating_dof": list(body.dofs),
                                     "water_depth": [np.inf]})  # fmt: skip
    ds = cpt.BEMSolver().fill_dataset(test_matrix, body)
    ds["RAO"] = cpt.post_pro.rao(ds)
    cpt.export_dataset(tmp_path / "barge.nc", ds, format="netcdf")
    table = RaoTable.from_file(tmp_path / "barge.nc")
    assert table.dofs == RAO_DOFS and table.speed == 0.0
    np.testing.assert_allclose(table.omega, omega)
    raw = ds["RAO"].sel(wave_direction=np.pi / 2, radiating_dof="Roll").values
    np.testing.assert_allclose(table.rao("roll", omega, 90.0), np.conj(raw), rtol=1e-12)
    k = omega[0] ** 2 / G
    assert table.rao("heave", omega[0], 90.0) == pytest.approx(1.0, abs=0.01)
    assert table.rao("roll", omega[0], 90.0) == pytest.approx(-1j * k, rel=0.05)
    assert table.rao("pitch", omega[0], 180.0) == pytest.approx(-1j * k, rel=0.05)
    # the same dataset as NetCDF3 classic (xarray's scipy engine) reads the same
    classic = tmp_path / "barge3.nc"
    xr.open_dataset(tmp_path / "barge.nc", engine="h5netcdf").load().to_netcdf(
        classic, engine="scipy")
    assert np.array_equal(RaoTable.from_file(classic).values["roll"], table.values["roll"])
    (tmp_path / "junk.nc").write_bytes(b"CDF\x01" + b"0" * 60)
    with pytest.raises(SeacraneInputError, match="cannot be read as NetCDF"):
        RaoTable.from_file(tmp_path / "junk.nc")
    (tmp_path / "empty.nc").write_bytes(b"CDF\x01" + bytes(60))  # valid, but no RAO
    with pytest.raises(SeacraneInputError, match="holds no variable RAO"):
        RaoTable.from_file(tmp_path / "empty.nc")
