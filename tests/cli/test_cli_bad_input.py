"""Bad input to every subcommand: one line ``dualspin: error: <flag or key>: ...``, exit 2.

The inputs are data: ``tests/data/bad_cases/*.yaml`` (with ``expected.csv``) run through
``check``, ``simulate`` and ``kbm``; ``tests/data/bad_cli.csv`` holds argument sets.
"""

from __future__ import annotations

import csv
import shlex
from pathlib import Path

import pytest
import yaml

from dualspin.cli import main

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests/data"
PAPER = REPO / "config/cases/paper_eq63.yaml"
COMMANDS = {  # subcommand -> arguments after the case file (short, so a valid case is fast)
    "check": [],
    "simulate": ["--t-end", "0.1", "--dt", "0.05", "--out", "{tmp}/x.csv"],
    "kbm": ["--coefficients"],
}


def _rows(name):
    with (DATA / name).open(newline="") as f:
        return list(csv.DictReader(f))


BAD_CASES = [
    pytest.param(r["file"], cmd, r["message"], id=f"{cmd}-{r['file']}")
    for r in _rows("bad_cases/expected.csv")
    for cmd in (r["commands"].split() or COMMANDS)
]
BAD_CLI = [pytest.param(r["args"], r["message"], id=r["args"] or "(none)")
           for r in _rows("bad_cli.csv")]


def run(argv, capsys) -> tuple[int, list[str]]:
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.err.splitlines()


def assert_one_error(code, err, message):
    errors = [line for line in err if line.startswith("dualspin: error: ")]
    assert code == 2, err
    assert len(errors) == 1 and errors[0] == err[-1], err
    assert not any("Traceback" in line for line in err)
    assert message in errors[0], errors[0]


def test_corpus_size():
    """At least 60 bad inputs across all subcommands."""
    assert len(BAD_CASES) + len(BAD_CLI) >= 60
    listed = {r["file"] for r in _rows("bad_cases/expected.csv")}
    assert listed == {p.name for p in (DATA / "bad_cases").glob("*.yaml")}
    assert {shlex.split(r["args"])[0] for r in _rows("bad_cli.csv") if r["args"]} >= {
        "simulate", "kbm", "check", "view"}


@pytest.mark.parametrize(("name", "command", "message"), BAD_CASES)
def test_bad_case(name, command, message, tmp_path, capsys):
    path = DATA / "bad_cases" / name
    extra = [a.format(tmp=tmp_path) for a in COMMANDS[command]]
    code, err = run([command, str(path), *extra], capsys)
    assert_one_error(code, err, message)
    assert not list(tmp_path.iterdir())  # nothing written, not even a .part file


@pytest.fixture
def places(tmp_path):
    (tmp_path / "dir.csv").mkdir()
    d = yaml.safe_load(PAPER.read_text())
    d["rotor_torque"] = 5.0
    torque = tmp_path / "torque.yaml"
    torque.write_text(yaml.safe_dump(d))
    return {"case": PAPER, "tmp": tmp_path, "torque": torque}


@pytest.mark.parametrize(("args", "message"), BAD_CLI)
def test_bad_arguments(args, message, places, capsys):
    argv = [a.format(**places) for a in shlex.split(args)]
    code, err = run(argv, capsys)
    assert_one_error(code, err, message.format(**places))
    assert not list(places["tmp"].glob("x.*")) and not list(places["tmp"].glob(".*part"))
