"""The shipped example scenarios run and give sensible numbers."""

from pathlib import Path

import numpy as np
import pytest

from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import simulate
from seacrane.study.scenarios import load_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_full_scale_example_is_sensible():
    sc = load_scenario(EXAMPLES / "full-scale-mh.toml")
    r = simulate(sc)
    m = compute_all(r)
    assert r.ok
    assert sc.crane.payload_mass == 30480.0 and sc.rope_length == 20.0
    # after the transfer the 40 ft container is held within decimetres of its target in a
    # 3 m beam sea, with sub-degree sway; the trolley drive limit is respected
    assert m["payload_band_m"] < 0.3
    assert m["sway_band_rad"] < 0.01
    assert np.max(np.abs(r["force"])) <= 600000.0
    assert abs(np.mean(r["payload_y"][r.time > 30.0]) - 12.0) < 0.05


def test_the_api_notebook_runs():
    """examples/api.ipynb (run, plot, change, compare, a small campaign) executes top to
    bottom in a fresh kernel with no error (nbclient)."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    pytest.importorskip("pyarrow")
    path = Path(__file__).resolve().parents[1] / "examples" / "api.ipynb"
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream")
    assert "payload_band_m" in text and "P(success)" in text
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 2  # the scenario figure and the comparison


@pytest.mark.parametrize(("name", "rao", "position", "yaw_deg"), [
    ("fpso-deck-crane", "fpso.4", (60.0, 20.0, 25.0), 0.0),
    ("s175-deck-crane", "s175.mat", (30.0, 0.0, 18.0), 90.0),
])
def test_bem_vessel_examples_run_with_the_crane_on_deck(name, rao, position, yaw_deg):
    """Issue 20: a scenario whose rao_file is a WAMIT .4 / MSS .mat runs with the crane at
    a deck position, its motion in all six channels; the designed FSMC holds the payload
    (planar band; re-judged once the model moves in six, see the report)."""
    import math

    from seacrane.plant.ship import CraneOnDeck
    from seacrane.plant.vessel import RAO_DOFS

    sc = load_scenario(EXAMPLES / f"{name}.toml")
    assert isinstance(sc.ship, CraneOnDeck)
    assert sc.ship.position == position and sc.ship.yaw_on_deck == math.radians(yaw_deg)
    assert sc.ship.base.rao.dofs == RAO_DOFS  # read from the BEM file, all six
    k = sc.ship.kinematics(np.arange(0.0, 120.0, 0.5))
    for dof in RAO_DOFS:
        assert np.std(getattr(k, dof)) > 0.0, dof
    # the lever arm: the crane heaves more than the RAO reference point
    assert np.std(k.heave) > 1.5 * np.std(sc.ship.base.kinematics(np.arange(0.0, 120.0, 0.5)).heave)
    r = simulate(sc)
    m = compute_all(r)
    assert r.ok
    # the designed 3-D FSMC keeps the container within the example's own criteria (payload
    # band 0.5 m, sway 0.05 rad) and, following the base's surge, sway and yaw as the
    # example's MRU reads them (`controller.base_compensation`, `[sensors.mru]`), near its
    # target in the crane's mean frame: measured 0.105 / 0.076 m, 0.0031 / 0.0050 rad,
    # horizontal radius 0.124 / 0.107 m, δ 0.0026 / 0.0037 rad (FPSO / S175; the same to 6
    # digits at dt/2). With the true motion instead of the MRU's: radius 0.053 / 0.056 m;
    # without base compensation 0.60 / 0.76 m and δ 0.018 / 0.032 rad. After issues 28-30
    # (the drive's speed window applied last, the filters designed from the MRU's noise,
    # the planned transfer): radius 0.156 / 0.113 m, δ 0.0027 / 0.0047 rad.
    assert m["payload_band_m"] <= sc.criteria.payload_band
    assert m["sway_band_rad"] <= sc.criteria.sway_band
    assert m["delta_band_rad"] < 0.005 and m["payload_band_radius_m"] < 0.2
    assert abs(np.mean(r["payload_y"][r.time > 60.0]) - sc.target_payload_y) < 0.05
