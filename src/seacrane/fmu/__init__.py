"""FMI 2.0 co-simulation FMUs of a scenario (optional extra ``fmu``: pythonfmu, fmpy).

`export_fmu` packs one part of a scenario — the closed loop, the plant or the controller
(`seacrane.fmu.slave`) — into an ``.fmu`` that any FMI 2.0 co-simulation master loads
(fmpy, OSP's libcosim, Simulink, Dymola). The FMU's Python slave runs the step API of the
seacrane installed beside the master's Python (pythonfmu's embedded interpreter): the
same compiled loop as ``seacrane run``, nothing re-implemented. The scenario travels in the
FMU as data (its TOML document); files it names (a roll record, an RAO table) are read
from their folder at the time of the export, which must stay where it is.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import uuid
from pathlib import Path

from seacrane.errors import SeacraneInputError
from seacrane.study.scenarios import parse_scenario, scenario_source

__all__ = ["PARTS", "export_fmu"]

PARTS = {"loop": "SeacraneLoop", "plant": "SeacranePlant", "controller": "SeacraneController"}
"""Part → model identifier (the FMU's model name)."""

_BASE = {"loop": "LoopSlave", "plant": "PlantSlave", "controller": "ControllerSlave"}


def export_fmu(scenario: str | Path, out: str | Path, part: str = "loop") -> Path:
    """Write an FMU of ``part`` of ``scenario`` to ``out`` (atomically) and return its path.

    Parameters
    ----------
    scenario : str or Path
        A built-in scenario id or a scenario TOML file.
    out : str or Path
        The ``.fmu`` file to write.
    part : str
        ``"loop"`` (the closed loop), ``"plant"`` or ``"controller"`` (`PARTS`).
    """
    if part not in PARTS:
        raise SeacraneInputError(f"--part: must be one of {', '.join(PARTS)}, got {part!r}")
    out = Path(out)
    if out.suffix != ".fmu":
        raise SeacraneInputError(f"--out: an FMU file name ends in .fmu, got {str(out)!r}")
    try:
        from pythonfmu import FmuBuilder
    except ImportError:
        raise SeacraneInputError(
            "fmu export: needs pythonfmu (pip install 'seacrane[fmu]')") from None
    data, folder = scenario_source(scenario)
    parsed = parse_scenario(data, folder=folder)  # a bad scenario: here, not in the master
    if parsed.user_controller is not None and part != "plant":
        raise SeacraneInputError(
            f"controller.user: a user controller ({parsed.user_controller}) would run inside "
            "the co-simulation master, without the watchdog of seacrane run; export the "
            "plant (--part plant) and give the master your controller, or export a scenario "
            "with a built-in controller")
    config = {"part": part, "scenario": data,
              "folder": str(folder.resolve()) if folder is not None else None}
    name = PARTS[part]
    with tempfile.TemporaryDirectory(prefix="seacrane-fmu-") as tmp:
        work = Path(tmp)
        # a module name of its own: pythonfmu imports the script by name, and a process that
        # exports and loads FMUs holds the modules of the FMUs it loaded
        script = work / f"seacrane_{part}_{uuid.uuid4().hex[:12]}.py"
        script.write_text(
            f'"""seacrane FMU: the {part} of scenario {data.get("id", "")!r}."""\n\n'
            f"from seacrane.fmu.slave import {_BASE[part]}\n\n\n"
            f"class {name}({_BASE[part]}):\n"
            f'    """The {part} of a seacrane scenario (seacrane.fmu.slave)."""\n',
            encoding="utf-8")
        (work / "seacrane_fmu.json").write_text(json.dumps(config, indent=1), encoding="utf-8")
        built = FmuBuilder.build_FMU(script, dest=work / "build",
                                     project_files=[work / "seacrane_fmu.json"])
        out.parent.mkdir(parents=True, exist_ok=True)
        partial = out.with_name(f".{out.name}.partial-{os.getpid()}")
        shutil.copyfile(built, partial)
        os.replace(partial, out)
    return out
