"""Every Python snippet of README.md and docs/*.md runs as written (in a fresh folder, the
snippets of one document in order, sharing their names)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
_BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def snippets(path: Path) -> list[str]:
    return _BLOCK.findall(path.read_text(encoding="utf-8"))


def test_the_docs_have_snippets():
    assert sum(len(snippets(p)) for p in DOCS) >= 5


@pytest.mark.parametrize("doc", [p for p in DOCS if snippets(p)], ids=lambda p: p.name)
def test_every_snippet_runs(doc, tmp_path, monkeypatch):
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "__snippet__"}
    for i, code in enumerate(snippets(doc)):
        try:
            exec(compile(code, f"{doc.name}[{i}]", "exec"), namespace)  # noqa: S102
        except Exception as exc:  # pragma: no cover - the failure message
            pytest.fail(f"{doc.name}, snippet {i}: {type(exc).__name__}: {exc}")
    assert os.getcwd() == str(tmp_path)
