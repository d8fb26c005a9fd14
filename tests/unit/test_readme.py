"""The README is short, starts with the two commands, and types no timing by hand."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
COMMANDS = ("python3 bootstrap.py reproduce", "python3 bootstrap.py test")
BEGIN, END = "<!-- performance table:", "<!-- end of performance table -->"
DURATION = re.compile(r"\b\d+(?:\.\d+)?\s*(?:min|ms|s)\b(?![\w/])")


def test_readme_is_short_and_starts_with_the_two_commands():
    lines = README.splitlines()
    assert len(lines) <= 150
    assert [line.split("#")[0].strip() for line in lines[:2]] == list(COMMANDS)


def test_every_timing_is_in_the_generated_block():
    """Durations appear only in the block rendered from docs/bench.json (whose currency
    tests/unit/test_performance_table.py checks)."""
    head, rest = README.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    for part in (head, tail):
        assert not DURATION.findall(part), DURATION.findall(part)


def test_links_into_the_docs_exist():
    for target in re.findall(r"\]\((docs/[^)#]+)", README):
        assert (ROOT / target).is_file(), target
