"""Step API: N runs advanced one control period at a time by an external driver.

An external driver (a reinforcement-learning environment, an FMU wrapper, a test bench)
holds the controller: `StepRunner` gives it the measurements of every run, takes one force
command per run, and advances all runs by one control period with the same sensors,
actuator, plant and metrics as `seacrane.loop.simulate` (the `advance` composition,
compiled and parallel over the runs).

>>> from seacrane.study.scenarios import load_scenario       # doctest: +SKIP
>>> runs = StepRunner([load_scenario("fig5")] * 4)           # doctest: +SKIP
>>> meas = runs.reset()            # (4, 13): the `Meas` layout
>>> meas, state, status = runs.step(np.full(4, 10.0))        # 10 N on every trolley
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from seacrane.control.measurement import MEAS_SIZE
from seacrane.control.protocol import OUT_SIZE, Out
from seacrane.errors import SeacraneInputError
from seacrane.loop.config import Scenario
from seacrane.loop.kernel import LOG_ROWS, RunParam, Status
from seacrane.loop.metrics import METRIC_ACC, METRICS, N_METRICS
from seacrane.loop.simulate import _check_engine, _compiled, _plain, prepare
from seacrane.plant.dynamics import GRID_ROWS

__all__ = ["PARALLEL_MIN_RUNS", "StepRunner"]

PARALLEL_MIN_RUNS = 4
"""From this many runs on, `StepRunner.step` advances them in parallel (numba ``prange``);
fewer are advanced one after the other by the compiled `advance`: launching the threads
costs more than one period of a few runs (measured on the 2-core VM under load: a period
of one fig5 run 0.03 ms serial against 0.6-16 ms through the parallel kernel)."""


class StepRunner:
    """Advance N scenarios in lockstep, one control period per `step`.

    Parameters
    ----------
    scenarios : sequence of Scenario
        The runs (equal control periods are not required; each keeps its own clock).
    engine : str
        ``"compiled"`` (default) or ``"interpreted"``.

    Attributes
    ----------
    k : ndarray of int
        The control period each run is at (its measurement is for t = k·T_s).
    status : ndarray of int
        `seacrane.loop.kernel.Status` per run: RUNNING (−1) while it goes on.
    """

    def __init__(self, scenarios: Sequence[Scenario], *, engine: str = "compiled") -> None:
        self.scenarios = list(scenarios)
        if not self.scenarios:
            raise SeacraneInputError("scenarios: give at least one")
        self._compiled = _check_engine(engine)
        self._prepared = [prepare(sc, traces=False) for sc in self.scenarios]
        self.reset()

    @property
    def size(self) -> int:
        """Number of runs."""
        return len(self._prepared)

    def _stack(self, name: str) -> np.ndarray:
        rows = [getattr(p, name) for p in self._prepared]
        width = max(r.shape[-1] for r in rows)
        out = np.zeros((len(rows), *rows[0].shape[:-1], width))
        for i, r in enumerate(rows):
            out[i, ..., : r.shape[-1]] = r
        return out

    def reset(self) -> np.ndarray:
        """Start every run again; return the measurements at t = 0, shape (N, 13), ordered as
        `seacrane.control.measurement.Meas`."""
        n = self.size
        self.k = np.zeros(n, dtype=np.int64)
        self.status = np.full(n, int(Status.RUNNING), dtype=np.int64)
        self.x = np.stack([p.x.copy() for p in self._prepared])
        for name in ("rp", "pp", "sp", "sens", "ap", "mp"):
            setattr(self, f"_{name}", self._stack(name))
        self._ast = self._stack("ast")
        self._draws = self._stack("draws")
        width = max(p.grid.shape[1] for p in self._prepared)
        self._grid = np.zeros((n, GRID_ROWS, width))
        for i, p in enumerate(self._prepared):
            self._grid[i, :, : p.grid.shape[1]] = p.grid
        self._acc = np.zeros((n, METRIC_ACC))
        self._log = np.zeros((n, LOG_ROWS, 1))
        self.meas = np.zeros((n, MEAS_SIZE))
        self._ship_now = np.zeros((n, GRID_ROWS))
        for i in range(n):
            self._start_row(i)
        return self.meas.copy()

    def _start_row(self, i: int) -> None:
        """Run i at t = 0: metrics, ship grid and the first measurement."""
        prep = _compiled("prepare_ship") if self._compiled else _plain("prepare_ship")
        sense = _compiled("sense") if self._compiled else _plain("sense")
        _plain("initial_metrics")(self._acc[i])
        prep(self._sp[i], self._rp[i], self._grid[i])
        sense(0, self.x[i], self._rp[i], self._sp[i], self._grid[i], self._sens[i],
              self._draws[i], self.meas[i], self._ship_now[i])  # fmt: skip

    def restart(self, i: int, scenario: Scenario) -> np.ndarray:
        """Start run ``i`` again as ``scenario`` (another seed of the same scenario, say),
        leaving the other runs where they are; return its measurement at t = 0.

        The new run's packed vectors must fit the rows of the first ones (the same
        scenario with another seed always does); otherwise `SeacraneInputError`.
        """
        p = prepare(scenario, traces=False)
        rows = {"rp": self._rp, "pp": self._pp, "sp": self._sp, "sens": self._sens,
                "ap": self._ap, "mp": self._mp, "ast": self._ast, "draws": self._draws}
        for name, array in rows.items():
            value = getattr(p, name)
            if value.shape[-1] > array.shape[-1]:
                raise SeacraneInputError(
                    f"scenario: run {i} cannot be restarted as {scenario.id!r}: its {name} "
                    f"vector ({value.shape[-1]}) is longer than the runner's "
                    f"({array.shape[-1]}); build a new StepRunner")
        if p.grid.shape[1] > self._grid.shape[2]:
            raise SeacraneInputError(
                f"scenario: run {i} cannot be restarted as {scenario.id!r}: its ship grid "
                "is longer than the runner's; build a new StepRunner")
        for name, array in rows.items():
            value = getattr(p, name)
            array[i] = 0.0
            array[i, ..., : value.shape[-1]] = value
        self._grid[i] = 0.0
        self._grid[i, :, : p.grid.shape[1]] = p.grid
        self._prepared[i] = p
        self.scenarios[i] = scenario
        self.x[i] = p.x
        self.k[i] = 0
        self.status[i] = int(Status.RUNNING)
        self._start_row(i)
        return self.meas[i].copy()

    def step(
        self, force: np.ndarray | Sequence[float], outputs: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Hold ``force[i]`` [N] on run i for one control period (runs that ended stay put).

        Parameters
        ----------
        force : array_like, shape (N,)
            Force commands [N].
        outputs : ndarray, shape (N, 9), optional
            Full controller outputs (`seacrane.control.protocol.Out` layout) to record with
            the command (s, κ, references); default NaN but the force.

        Returns
        -------
        (measurements, state, status) : tuple of ndarray
            Measurements (N, 13) for the next period (`seacrane.control.measurement.Meas`),
            the plant state (N, 12) ordered as `seacrane.plant.dynamics.PlantState`, and the
            status per run.
        """
        f = np.asarray(force, dtype=float).reshape(-1)
        if f.shape != (self.size,):
            raise SeacraneInputError(f"force: must have one command per run ({self.size}), "
                                     f"got shape {np.shape(force)}")
        out = np.full((self.size, OUT_SIZE), math.nan) if outputs is None else np.array(
            outputs, dtype=float)
        out[:, Out.FORCE] = f
        args = (self._rp, self._pp, self._sp, self._grid, self._sens, self._draws, self._ap,
                self._ast, self._mp, self._acc, self._log)
        with np.errstate(all="ignore"):
            if self.size >= PARALLEL_MIN_RUNS or not self._compiled:
                kernel = _compiled("advance_runs") if self._compiled else _plain("advance_runs")
                kernel(out, self.x, self.meas, self._ship_now, self.k, *args, self.status)
            else:  # the same `advance`, one run after the other (no thread launch)
                advance = _compiled("advance")
                for r in np.flatnonzero(self.status == int(Status.RUNNING)):
                    self.status[r] = advance(int(self.k[r]), out[r], self.x[r], self.meas[r],
                                             self._ship_now[r], *(a[r] for a in args))
                    if self.status[r] == int(Status.RUNNING):
                        self.k[r] += 1
        return self.meas.copy(), self.x.copy(), self.status.copy()

    @property
    def done(self) -> np.ndarray:
        """True for the runs that ended (reached their duration or diverged)."""
        return self.status != int(Status.RUNNING)

    def metrics(self) -> list[dict[str, float]]:
        """The metrics of every run so far (`seacrane.loop.metrics.METRICS`)."""
        finish = _plain("metrics_finish")
        out = []
        for i in range(self.size):
            m = np.empty(N_METRICS)
            finish(self._acc[i], self._mp[i], m)
            out.append(dict(zip(METRICS, (float(v) for v in m), strict=True)))
        return out

    def payload_position(self) -> np.ndarray:
        """The payload's position (X, Y, Z) [m] in the reference frame at each run's current
        measurement instant, shape (N, 3): `seacrane.plant.dynamics.sample`, the function
        that gives the runs' logged ``payload_*`` series (`seacrane.loop.kernel`'s
        ``payload_runs``)."""
        out = np.empty((self.size, 3))
        kernel = _compiled("payload_runs") if self._compiled else _plain("payload_runs")
        kernel(self.x, self._ship_now, self._rp, self._pp, out)
        return out

    @property
    def samples(self) -> np.ndarray:
        """n of every run: its measurements are for t_k = k·T_s, k = 0…n (int array)."""
        return self._rp[:, RunParam.SAMPLES].astype(np.int64)

    def sample_period(self, i: int = 0) -> float:
        """T_s of run ``i`` [s]."""
        return float(self._rp[i, RunParam.SAMPLE_PERIOD])
