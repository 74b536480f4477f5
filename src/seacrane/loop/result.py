"""The result of one closed-loop run: labelled time series with units, saved atomically."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.io import atomic_write_bytes, atomic_write_text

__all__ = ["SIGNALS", "SimulationResult"]

SIGNALS: dict[str, tuple[str, str]] = {
    "time": ("s", "sample time (control instants)"),
    "trolley_y": ("m", "trolley position y along the MH's y_s axis"),
    "sway_theta": ("rad", "absolute payload sway θ in the trolley-travel plane"),
    "sway_delta": ("rad", "absolute lateral payload sway δ"),
    "trolley_y_dot": ("m/s", "trolley velocity ẏ"),
    "sway_theta_dot": ("rad/s", "sway rate θ̇"),
    "sway_delta_dot": ("rad/s", "lateral sway rate δ̇"),
    "ship_roll": ("rad", "true MH roll φ"),
    "ship_roll_measured": ("rad", "roll measurement given to the controller"),
    "ship_roll_hat": ("rad", "Kalman roll estimate φ̂"),
    "ship_pitch": ("rad", "true MH pitch ψ"),
    "ship_heave": ("m", "true MH heave z"),
    "rope_length": ("m", "rope length l"),
    "rope_length_dot": ("m/s", "hoisting rate l̇ (> 0 pays out)"),
    "gantry_x": ("m", "gantry position x along the MH's x_s axis"),
    "gantry_x_dot": ("m/s", "gantry velocity ẋ"),
    "gantry_x_ref": ("m", "gantry reference x_d"),
    "force_x": ("N", "gantry force applied at the sample (after its limits)"),
    "force_x_command": ("N", "gantry force commanded by the controller (0: gantry fixed)"),
    "trolley_y_ddot": ("m/s^2", "trolley acceleration ÿ at the sample under the applied "
                                "force (the model's)"),
    "gantry_x_ddot": ("m/s^2", "gantry acceleration ẍ at the sample (0: gantry fixed)"),
    "rope_length_ddot": ("m/s^2", "hoist acceleration l̈ held over the period"),
    "trolley_limits": ("1", "which trolley drive limits acted at the sample: the sum of 1 "
                            "force, 2 speed, 4 acceleration, 8 jerk, 16 power (0: none; "
                            "seacrane.plant.actuator.Limit)"),
    "gantry_limits": ("1", "which gantry drive limits acted (as trolley_limits)"),
    "hoist_limits": ("1", "which hoist limits acted: 2 speed, 4 acceleration, 8 jerk, "
                          "16 power"),
    "ship_pitch_hat": ("rad", "Kalman pitch estimate ψ̂ (3-D controllers)"),
    "sway_delta_hat": ("rad", "lateral sway estimate δ̂ (3-D controllers)"),
    "trolley_y_ref": ("m", "trolley reference y_d"),
    "payload_x": ("m", "payload position X, reference frame (the crane's mean frame n_c "
                       "where the base surges, sways or yaws)"),
    "payload_y": ("m", "payload position Y, reference frame (n_c likewise)"),
    "payload_z": ("m", "payload position Z, reference frame"),
    "ship_surge": ("m", "the crane origin's surge in its mean frame n_c (0: the base does "
                        "not surge)"),
    "ship_sway": ("m", "the crane origin's sway in n_c"),
    "ship_yaw": ("rad", "the crane's yaw from its mean heading"),
    "payload_z_dot": ("m/s", "payload vertical velocity Ż_p, reference frame (3-D runs)"),
    "deck_z": ("m", "height of the landing deck's spot, reference frame (-inf: no deck)"),
    "deck_z_dot": ("m/s", "its vertical velocity"),
    "deck_x": ("m", "X of the landing deck's spot, reference frame (NaN: no deck)"),
    "deck_y": ("m", "Y of the landing deck's spot, reference frame (NaN: no deck)"),
    "payload_z_ref": ("m", "planned payload height Z_d = h − l_ref, reference frame"),
    "rope_tension": ("N", "rope tension T: rigid rope, from the payload's equation of motion "
                          "(with the hoist's l̈ of the period); elastic ([rope]), the wire's "
                          "max(0, k e + c ė), 0 when slack"),
    "rope_stretch": ("m", "stretch e of an elastic rope: trolley-payload distance minus the "
                          "paid-out length l (0: rigid rope; < 0: slack)"),
    "rope_stretch_dot": ("m/s", "its rate ė"),
    "force_command": ("N", "force commanded by the controller"),
    "force": ("N", "force applied to the trolley at the sample (after limits, delay and "
                   "drive)"),
    "voltage": ("V", "motor terminal voltage held over the sample (rig drive only)"),
    "sliding": ("m/s", "sliding function s"),
    "sliding_dot": ("m/s^2", "estimated rate of the sliding function ṡ"),
    "gain": ("m/s^2", "switching gain κ"),
}
"""Every series a result holds: name → (unit, meaning)."""


@dataclass(frozen=True)
class SimulationResult:
    """Labelled time series of one run.

    Attributes
    ----------
    scenario_id : str
        Which scenario produced it.
    signals : Mapping[str, numpy.ndarray]
        One array per name of `SIGNALS`, all of the length of ``signals["time"]``.
    target_payload_y : float
        Y_d of the run [m].
    status : str
        ``"ok"`` or ``"diverged"``.
    message : str
        Why a run stopped early (empty when it did not).
    meta : dict
        Provenance: seed, steps, package version.
    """

    scenario_id: str
    signals: Mapping[str, np.ndarray]
    target_payload_y: float
    status: str = "ok"
    message: str = ""
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = len(self.signals["time"])
        for name, values in self.signals.items():
            if name not in SIGNALS:
                raise SeacraneInputError(f"result.signals: unknown signal {name!r}")
            if len(values) != n:
                raise SeacraneInputError(
                    f"result.signals[{name!r}]: length {len(values)} != {n} samples"
                )

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(
                f"no signal {name!r}; available: {', '.join(self.signals)}"
            ) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.signals)

    @property
    def time(self) -> np.ndarray:
        """Sample times [s]."""
        return self.signals["time"]

    @property
    def ok(self) -> bool:
        """True when the run reached its end without diverging."""
        return self.status == "ok"

    def to_csv(self, path: str | Path) -> Path:
        """Write all series as CSV (header ``name [unit]``), atomically; return the path."""
        names = list(self.signals)
        buf = io.StringIO()
        buf.write(f"# scenario: {self.scenario_id}; status: {self.status}\n")
        if self.message:
            buf.write(f"# {self.message}\n")
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow([f"{n} [{SIGNALS[n][0]}]" for n in names])
        data = np.column_stack([np.asarray(self.signals[n], dtype=float) for n in names])
        for row in data:
            writer.writerow([repr(float(v)) for v in row])
        return atomic_write_text(path, buf.getvalue())

    def to_npz(self, path: str | Path) -> Path:
        """Write all series and the metadata to a compressed NPZ, atomically."""
        buf = io.BytesIO()
        header = {
            "scenario_id": self.scenario_id,
            "target_payload_y": self.target_payload_y,
            "status": self.status,
            "message": self.message,
            "meta": self.meta,
        }
        np.savez_compressed(
            buf, __header__=np.array(json.dumps(header)), **{k: np.asarray(v) for k, v in
                                                            self.signals.items()}
        )
        return atomic_write_bytes(path, buf.getvalue())

    def to_mat(
        self,
        path: str | Path,
        metrics: Mapping[str, float] | None = None,
        scenario: Mapping[str, Any] | None = None,
    ) -> Path:
        """Write the run as a MATLAB ``.mat`` file (level 5, compressed), atomically.

        The file holds four variables that MATLAB (``load``) and MSS users read directly:

        * ``signals`` — a struct of column vectors, one field per series (SI units);
        * ``units`` — a struct of the same fields, each the unit of its series (``"rad"``);
        * ``metrics`` — a struct of the run's metrics (NaN where undefined), when given;
        * ``info`` — ``scenario_id``, ``status``, ``message``, ``target_payload_y`` [m],
          ``meta`` (the provenance as JSON text) and ``scenario``, the scenario's TOML
          tables as nested structs, when given.

        Parameters
        ----------
        path : str or Path
            The ``.mat`` file to write.
        metrics : mapping of str to float, optional
            Metric name → value (`seacrane.loop.metrics.compute_all`).
        scenario : mapping, optional
            The scenario file's tables (as read from its TOML).
        """
        from scipy.io import savemat

        info: dict[str, Any] = {
            "scenario_id": self.scenario_id,
            "status": self.status,
            "message": self.message,
            "target_payload_y": float(self.target_payload_y),
            "meta": json.dumps(self.meta, sort_keys=True, default=str),
        }
        if scenario is not None:
            info["scenario"] = _matlab_struct(scenario)
        content: dict[str, Any] = {
            "signals": {k: np.asarray(v, dtype=float) for k, v in self.signals.items()},
            "units": {k: SIGNALS[k][0] for k in self.signals},
            "info": info,
        }
        if metrics is not None:
            content["metrics"] = {k: float(v) for k, v in metrics.items()}
        buf = io.BytesIO()
        savemat(buf, content, do_compression=True, oned_as="column")
        return atomic_write_bytes(path, buf.getvalue())

    @classmethod
    def from_mat(cls, path: str | Path) -> SimulationResult:
        """Read a result written by `to_mat` (the series, status, message and metadata)."""
        from scipy.io import loadmat
        from scipy.io.matlab import MatReadError

        try:
            data = loadmat(path, simplify_cells=True)
            info, signals = data["info"], data["signals"]
            return cls(
                scenario_id=str(info["scenario_id"]),
                signals={k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in
                         signals.items()},
                target_payload_y=float(info["target_payload_y"]),
                status=str(info["status"]),
                message=str(info["message"]) if len(info["message"]) else "",
                meta=json.loads(str(info["meta"])),
            )
        except (KeyError, TypeError, ValueError, OSError, MatReadError) as exc:
            raise SeacraneInputError(f"{path}: not a seacrane result .mat file ({exc})"
                                     ) from None  # fmt: skip

    @classmethod
    def from_npz(cls, path: str | Path) -> SimulationResult:
        """Read a result written by `to_npz`."""
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(str(data["__header__"]))
            signals = {k: data[k] for k in data.files if k != "__header__"}
        return cls(signals=signals, **header)


def _matlab_struct(table: Mapping[str, Any]) -> dict[str, Any]:
    """A TOML table as a MATLAB struct: nested tables become structs, lists of numbers
    vectors, other lists cell arrays; keys that are not MATLAB names are made so
    (``a-b`` → ``a_b``)."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        name = "".join(c if c.isalnum() else "_" for c in str(key))
        if not name[:1].isalpha():
            name = "x" + name
        if isinstance(value, Mapping):
            out[name[:63]] = _matlab_struct(value)
        elif isinstance(value, list):
            if all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
                out[name[:63]] = np.asarray(value, dtype=float)
            else:
                cells = np.empty(len(value), dtype=object)
                for i, v in enumerate(value):
                    cells[i] = _matlab_struct(v) if isinstance(v, Mapping) else str(v)
                out[name[:63]] = cells
        elif isinstance(value, bool | int | float | str):
            out[name[:63]] = value
        else:
            out[name[:63]] = str(value)
    return out
