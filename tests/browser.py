"""Open a page in a real headless Chromium (Debian's ``chromium``): the DOM after the
scripts ran, a screenshot, and the console messages. Tests skip, with the reason, where no
browser can be had."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

FLAGS = ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
         "--hide-scrollbars", "--no-first-run", "--disable-extensions",
         "--virtual-time-budget=5000", "--enable-logging=stderr", "--v=0"]


@dataclass(frozen=True)
class Page:
    dom: str
    screenshot: np.ndarray
    console: list[str]


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        exe = shutil.which(name)
        if exe:
            return exe
    pytest.skip("no Chromium here (.ci/run installs Debian's chromium; apt-get install "
                "chromium)")


def open_page(path: Path, width: int = 1300, height: int = 2000, fragment: str = "") -> Page:
    """``path`` (with ``#fragment`` when given) after its scripts ran."""
    import matplotlib.pyplot as plt

    exe = chromium()
    url = Path(path).resolve().as_uri() + (f"#{fragment}" if fragment else "")
    with tempfile.TemporaryDirectory() as profile:
        common = [exe, *FLAGS, f"--user-data-dir={profile}"]
        dom = subprocess.run([*common, "--dump-dom", url], capture_output=True, text=True,
                             timeout=180)
        shot = Path(profile) / "shot.png"
        snap = subprocess.run([*common, f"--window-size={width},{height}",
                               f"--screenshot={shot}", url], capture_output=True, text=True,
                              timeout=180)
        assert shot.exists(), snap.stderr[-2000:]
        image = plt.imread(shot)
    console = [line for line in (dom.stderr + snap.stderr).splitlines() if ":CONSOLE" in line]
    return Page(dom.stdout, image, console)


def check_page(page: Page, ids: list[str]) -> None:
    """No console message, the script finished (``data-ready``) with no error, the
    screenshot is not blank, and every id in ``ids`` is in the page."""
    assert not page.console, page.console[:5]
    assert 'data-ready="1"' in page.dom
    assert '<pre id="errors" hidden=""></pre>' in page.dom
    rgb = page.screenshot[..., :3]
    assert rgb.std() > 0.05 and (rgb.mean(axis=2) < 0.5).mean() > 0.01  # ink on the page
    for i in ids:
        assert f'id="{i}"' in page.dom, i
