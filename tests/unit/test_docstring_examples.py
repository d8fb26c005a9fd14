"""The Examples sections of the public API's docstrings run, and print what they show."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
MODULES = (
    "dualspin.model.parameters",
    "dualspin.model.integrate",
    "dualspin.kbm.closed_form",
    pytest.param("dualspin.kbm.kernel", marks=pytest.mark.slow),  # compiles the numba loop
    "dualspin.kbm.validity",
    "dualspin.kbm.screen",
    "dualspin.analysis.slowflow",
    "dualspin.analysis.peer",
    "dualspin.output.recording.writer",
    "dualspin.output.badges",
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name, monkeypatch):
    monkeypatch.chdir(REPO)  # the examples read config/cases/*.yaml
    module = importlib.import_module(name)
    tests = doctest.DocTestFinder().find(module)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0, f"{name} has no docstring examples"
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed"

