"""The README's promises: two set-up commands, a valid example scenario."""

import re
import tomllib
from pathlib import Path

from seacrane.study.scenarios import load_scenario, parse_scenario

ROOT = Path(__file__).resolve().parents[1]


def test_first_code_block_holds_the_two_commands():
    text = (ROOT / "README.md").read_text()
    block = re.search(r"```\n(.*?)```", text, re.S).group(1).strip().splitlines()
    assert len(block) == 2
    assert "seacrane reproduce" in block[0]
    assert "pytest" in block[1]
    assert "awk" in (ROOT / ".ci" / "run").read_text()  # .ci/run runs that very line


def test_readme_scenario_is_the_shipped_example_and_valid():
    text = (ROOT / "README.md").read_text()
    toml = re.search(r"```toml\n(.*?)```", text, re.S).group(1)
    assert toml == (ROOT / "examples" / "fig5-heavy.toml").read_text()
    sc = parse_scenario(tomllib.loads(toml))
    assert sc.crane.payload_mass == 2.0 and sc.nominal.crane.payload_mass == 1.0
    assert load_scenario(ROOT / "examples" / "fig5-heavy.toml") == sc
