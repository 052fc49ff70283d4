"""The README's and the manual's (docs/*.md) Python examples run as written (doctest); the README is the front door."""

import doctest
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
#: Every file of the manual with Python examples; each is run as a doctest (one namespace per file).
DOCS = sorted(p for p in (ROOT / "docs").glob("*.md") if ">>> " in p.read_text())


def test_readme_examples():
    result = doctest.testfile(str(README), module_relative=False, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 10
    assert result.failed == 0


@pytest.mark.parametrize("doc", DOCS, ids=[p.name for p in DOCS])
def test_docs_examples(doc):
    result = doctest.testfile(str(doc), module_relative=False, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 5 and result.failed == 0


def test_the_manual_has_its_examples():
    """The examples moved out of the README still run: the oracle's and the claims' pages have them."""
    assert {"oracle.md", "claims.md", "file-format.md"} <= {p.name for p in DOCS}


def test_readme_quick_start_commands_are_the_ci_commands():
    text = README.read_text()
    ci = (README.parent / ".ci" / "run").read_text()
    test_command = 'python -m pip install ".[test]" && python -m pytest -n 2'
    assert test_command in text and test_command in ci
    assert "python -m pip install . && python -m golemm_verify check" in text


def test_the_readme_is_a_front_door_linking_one_page_per_use():
    text = README.read_text()
    assert len(text.splitlines()) <= 330
    for page in ("oracle", "claims", "learning", "scopes", "development", "file-format", "solver"):
        assert f"](docs/{page}.md)" in text, page
        assert (ROOT / "docs" / f"{page}.md").exists()
    for section in ("## Quick start", "## Checking the claims", "## Judging another implementation", "## Learning",
                    "## Scope modes", "## Layout"):
        assert section in text, section
    assert "docs/scopes.md" in text.split("## Scope modes")[1].split("\n## ")[0]
    # The quick start's times are measured, not hoped: a minute-and-second figure for each command.
    quick = text.split("## Quick start")[1].split("\n## ")[0]
    assert len(re.findall(r"\d+ min \d+ s", quick)) >= 2 and "about a minute" not in quick


def test_the_readme_and_the_oracle_page_cover_one_agent_goal_conventions_and_goal_maps():
    for page in (README, ROOT / "docs" / "oracle.md"):
        text = page.read_text()
        assert "goal_convention" in text and "stay-then-step" in text, page
        assert "one agent" in text.lower() or "one-agent" in text.lower(), page
        assert "raise_on_failure=False" in text and ".judgement" in text, page
    text = README.read_text()
    index_map = text[text.index('{"format": "golemm-verify/index-map"'):]
    assert '"goals":' in index_map.split("```")[0]
    assert '"goals":' in (ROOT / "docs" / "file-format.md").read_text().split("**Index map**")[1].split("```")[1]
