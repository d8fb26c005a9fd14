"""Faults in the pipeline: a run killed with SIGKILL, then the same command again, completes
with every output equal to an uninterrupted run's; a second run in the same directory stops
with one line while the first one finishes undisturbed; a truncated Parquet result is
reported by the rule that reads it, in one line naming the file.

The uninterrupted run is the session's one local run of the test DAG (``workflow_run``); its
numba kernels are then in the package's disk cache, so the runs here only load them."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from workflow_run import copy_workflow

from dualspin.io import read_table

pytestmark = pytest.mark.slow  # runs the DAG

TARGET = "results/maneuver/claims.json"  # four small jobs, no integrator gate, no numba map
OUTPUTS = ("results/maneuver/claims.json", "results/maneuver/spin_up.json",
           "results/maneuver/energy_sink.json", "results/maneuver/resonance.json",
           "results/maneuver/spin_up.parquet", "results/maneuver/steady_spins.parquet",
           "results/maneuver/resonance.parquet")


def _command(wd: Path, *targets: str) -> list[str]:
    """As the README runs it (the default workflow profile), on the test preset."""
    return [sys.executable, "-m", "snakemake", *targets, "--directory", str(wd),
            "--snakefile", str(wd / "Snakefile"), "--configfile", str(wd / "config/test.yaml"),
            "--cores", "2"]


ENV = {**os.environ, "CI": "1"}


def _run(wd: Path, *targets: str) -> subprocess.CompletedProcess:
    return subprocess.run(_command(wd, *targets), cwd=wd, env=ENV, capture_output=True,
                          text=True, timeout=900)


def _start(wd: Path) -> subprocess.Popen:
    return subprocess.Popen(_command(wd, TARGET), cwd=wd, env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _wait_for(condition, proc, what: str, timeout: float = 300) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert proc.poll() is None, f"the run ended before {what}"
        assert time.monotonic() < deadline, f"no {what} within {timeout} s"
        time.sleep(0.05)


def _read(path: Path):
    return read_table(path) if path.suffix == ".parquet" else json.loads(path.read_text())


def _assert_same_outputs(wd: Path, reference: Path) -> None:
    for name in OUTPUTS:
        got, want = _read(wd / name), _read(reference / name)
        if isinstance(want, pd.DataFrame):
            pd.testing.assert_frame_equal(got, want, check_exact=True)
        else:
            assert got == want, name


def test_killed_run_completes_when_run_again(tmp_path, workflow_run):
    wd = copy_workflow(tmp_path)
    proc = _start(wd)
    incomplete = wd / ".snakemake/incomplete"
    _wait_for(lambda: incomplete.is_dir() and any(incomplete.iterdir()), proc,
              "job started")
    time.sleep(0.5)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=60)
    assert any((wd / ".snakemake/locks").glob("*.lock"))  # what the kill left behind
    again = _run(wd, TARGET)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "dualspin: note: removed the lock a killed run left behind" in again.stderr
    _assert_same_outputs(wd, workflow_run)


def test_second_run_in_the_same_directory_stops_with_one_line(tmp_path, workflow_run):
    wd = copy_workflow(tmp_path)
    first = _start(wd)
    _wait_for(lambda: any((wd / ".snakemake/locks").glob("*.lock")), first, "lock taken")
    second = _run(wd, TARGET)
    assert second.returncode == 2, second.stderr[-3000:]
    lines = [x for x in second.stderr.splitlines() if x.startswith("dualspin: ")]
    assert lines == [f"dualspin: error: another run is working in {wd} (Snakemake's lock "
                     "is held): wait for it to end; nothing was started"]
    assert "Traceback" not in second.stderr and "LockException" not in second.stderr
    _, err = first.communicate(timeout=900)
    assert first.returncode == 0, err[-3000:]
    _assert_same_outputs(wd, workflow_run)


@pytest.mark.usefixtures("workflow_run")  # after it: the kernels it compiled are cached
def test_truncated_parquet_is_one_line_naming_it(tmp_path):
    wd = copy_workflow(tmp_path)
    table = "results/maneuver/spin_up.parquet"
    assert _run(wd, table).returncode == 0
    path = wd / table
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    r = _run(wd, "results/rerun/maneuver/spin_up.rrd")
    assert r.returncode != 0  # the rule's log (shown by the profile) holds the traceback
    (line,) = [x for x in r.stderr.splitlines() if x.startswith("dualspin: error: ")]
    assert line.startswith(f"dualspin: error: {table}: not a readable Parquet table ("), line
    assert line.endswith("the file is damaged or incomplete; delete it and rerun"), line
