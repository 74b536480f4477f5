"""Progress of long commands: a bar with an honest ETA on a terminal, silence otherwise.

`ProgressBar` draws with tqdm (a small, well-kept library that handles terminals, widths
and redraw rates) but computes its own ETA: work is counted in *cost units* (e.g. RK4 steps
of the runs) rather than in items, since runs differ in length and model, and the rate is
measured from the end of the first item on, because the first item carries the one-off
compilation (which made the first ETA of a plain items-per-second estimate off by about
6×). Until a second item has finished the bar says ``ETA: estimating``.

When the stream is not a terminal (a pipe, a log file, CI) the bar is disabled: nothing is
printed, and the command's own result lines are all that is seen.
"""

from __future__ import annotations

import datetime as _dt
import sys
import time
from typing import Any, TextIO

__all__ = ["ProgressBar", "is_terminal"]


def is_terminal(stream: Any) -> bool:
    """Whether ``stream`` is an interactive terminal."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class ProgressBar:
    """A progress bar over ``total`` cost units, drawn only on a terminal.

    Parameters
    ----------
    total : float
        The work [cost units, > 0]: item counts, or a cost per item given to `advance`.
    label : str
        What is in progress (e.g. the command).
    unit : str
        What one item is, for the counter (e.g. ``"runs"``).
    items : int, optional
        The number of items (for the counter); default ``total``.
    stream : file, optional
        Where to draw (default: stderr).
    enabled : bool, optional
        Force the bar on or off (default: on exactly when ``stream`` is a terminal).
    done : float
        Cost units already done (a resumed campaign), excluded from the rate.
    """

    def __init__(self, total: float, label: str, unit: str = "runs", *,
                 items: int | None = None, stream: TextIO | None = None,
                 enabled: bool | None = None, done: float = 0.0,
                 done_items: int = 0) -> None:  # fmt: skip
        self.stream = sys.stderr if stream is None else stream
        self.enabled = is_terminal(self.stream) if enabled is None else bool(enabled)
        self.total = max(float(total), 1e-300)
        self.done = float(done)
        self.items_total = int(round(total)) if items is None else int(items)
        self.items = int(done_items)
        self._first_end: float | None = None  # when the first item of this process ended
        self._first_done = self.done
        self._t0 = time.perf_counter()
        self._bar: Any = None
        self.shows_notes = True
        """Whether the caller prints its notes through `write` (a command) or not (an API)."""
        if self.enabled:
            import os

            from tqdm import tqdm

            try:
                columns = os.get_terminal_size(self.stream.fileno()).columns
            except (AttributeError, OSError, ValueError):
                columns = 0
            self._bar = tqdm(total=self.items_total, initial=self.items, desc=label,
                             unit=f" {unit}", file=self.stream, dynamic_ncols=columns >= 40,
                             ncols=None if columns >= 40 else 100,
                             mininterval=0.2, leave=True, smoothing=0.0,
                             bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt}"
                                        "{unit} [{elapsed}{postfix}]")  # fmt: skip
            self._bar.set_postfix_str("ETA: estimating", refresh=False)

    def eta_s(self) -> float | None:
        """Seconds left at the rate measured since the first item ended (None before a
        second item has ended)."""
        if self._first_end is None:
            return None
        elapsed = time.perf_counter() - self._first_end
        work = self.done - self._first_done
        if elapsed <= 0.0 or work <= 0.0:
            return None
        return max(self.total - self.done, 0.0) * elapsed / work

    def advance(self, items: int = 1, cost: float | None = None, note: str = "") -> None:
        """Count ``items`` more finished items of ``cost`` units (default: ``items``);
        ``note`` names the last one on the bar."""
        self.done += float(items if cost is None else cost)
        self.items += items
        now = time.perf_counter()
        if self._first_end is None:
            self._first_end, self._first_done = now, self.done
        if self._bar is None:
            return
        eta = self.eta_s()
        text = ("ETA: estimating" if eta is None
                else f"ETA {_dt.timedelta(seconds=round(eta))}")  # fmt: skip
        self._bar.set_postfix_str(f"{text}{', ' + note if note else ''}", refresh=False)
        self._bar.update(items)

    def status(self, text: str) -> None:
        """Show ``text`` on the bar instead of the ETA (a phase that is not counted)."""
        if self._bar is not None:
            self._bar.set_postfix_str(text, refresh=True)

    def restart(self) -> None:
        """Restart the clock (after a phase that is not counted, e.g. compilation)."""
        self._t0 = time.perf_counter()
        self._first_end = None
        if self._bar is not None:
            self._bar.start_t = self._bar._time()
            self._bar.last_print_t = self._bar.start_t
            self._bar.set_postfix_str("ETA: estimating", refresh=True)

    def write(self, line: str) -> None:
        """Print a line above the bar (or plainly, when the bar is off)."""
        if self._bar is not None:
            self._bar.write(line, file=self.stream)
        else:
            print(line, file=self.stream, flush=True)

    def close(self) -> None:
        """Finish the bar."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
