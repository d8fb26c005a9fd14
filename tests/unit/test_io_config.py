"""The pipeline's config read as YAML 1.2 (Snakemake's own reader is YAML 1.1)."""

from __future__ import annotations

import doctest
import subprocess
import sys
from pathlib import Path

import pytest

import dualspin.io
from dualspin.errors import ParameterError
from dualspin.io import load_config

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("text, value", [
    ("0300", 300),  # YAML 1.1: octal 192
    ("5:00", "5:00"),  # YAML 1.1: sexagesimal 300
    ("on", "on"),  # YAML 1.1: true
    ("1e-2", 0.01),  # YAML 1.1: a string
    ("0o454", 300),  # YAML 1.2 octal; YAML 1.1: a string
    ("1.0e-2", 0.01),
])
def test_numbers_as_yaml_12(tmp_path, text, value):
    (tmp_path / "c.yaml").write_text(f"a:\n  b: {text}\n")
    got = load_config([tmp_path / "c.yaml"])["a"]["b"]
    assert got == value and type(got) is type(value)


def test_files_merged_in_order_then_overrides(tmp_path):
    (tmp_path / "a.yaml").write_text("x: {p: 1, q: 2}\ny: [1, 2]\n")
    (tmp_path / "b.yaml").write_text("x: {q: 3}\ny: [4]\n")
    assert load_config([tmp_path / "a.yaml", tmp_path / "b.yaml"], {"z": 5}) == {
        "x": {"p": 1, "q": 3}, "y": [4], "z": 5}


@pytest.mark.parametrize("text, reason", [
    ("x: 1\nx: 2\n", "c.yaml:2:1: found duplicate key"),
    ("- 1\n", "must hold a mapping"),
    ("a: &a [1]\nb: *a\nc: {d: [", "c.yaml:3"),
])
def test_bad_config_file_is_one_error_naming_it(tmp_path, text, reason):
    (tmp_path / "c.yaml").write_text(text)
    with pytest.raises(ParameterError, match=reason):
        load_config([tmp_path / "c.yaml"])


def test_docstring_example(monkeypatch):
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner()
    for test in finder.find(dualspin.io.load_config, "load_config",
                            globs={"load_config": load_config}):
        runner.run(test)
    assert runner.summarize(verbose=False).failed == 0


def _dry_run(tmp_path, extra: str):
    (tmp_path / "extra.yaml").write_text(extra)
    cmd = [sys.executable, "-m", "snakemake", "-n", "--quiet", "rules", "--cores", "1",
           "--workflow-profile", "none", "--directory", str(REPO), "--configfile",
           str(REPO / "config/test.yaml"), str(tmp_path / "extra.yaml")]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, timeout=300)


@pytest.mark.slow  # builds the DAG (dry runs)
def test_pipeline_reads_its_config_as_yaml_12(tmp_path):
    """``1e-2`` is a number (YAML 1.1 gave the string '1e-2', which the schema refused); a
    duplicate key stops the run with one line naming the file and the line."""
    ok = _dry_run(tmp_path, "numerical_map:\n  trust: 1e-2\n")
    assert ok.returncode == 0, ok.stderr[-2000:]
    dup = _dry_run(tmp_path, "sweep:\n  mass: 20.0\n  mass: 30.0\n")
    assert dup.returncode == 2, dup.stderr[-2000:]
    (line,) = [x for x in dup.stderr.splitlines() if x.startswith("dualspin:")]
    assert line.startswith("dualspin: error: config: ")
    assert "extra.yaml:3:3: found duplicate key" in line
