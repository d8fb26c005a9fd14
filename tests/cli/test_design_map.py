"""``design`` and ``map`` keep the command line's promise: a grid masked everywhere is one
line naming the flags; the outputs appear together or not at all (Ctrl-C, SIGTERM, a full
disk leave nothing, not even the output directory they made)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "config/cases/paper_eq63.yaml"
ENV = {**os.environ, "PYTHONPATH": str(REPO / "src"), "CI": "1"}
SMALL = ["--n", "5", "--cut-n", "11", "--density", "100"]
DESIGN = ["--candidates", "1", "--tau-end", "20"]


def _argv(command, out_dir, mass, *extra):
    return [sys.executable, "-m", "dualspin", command, str(PAPER), "--out-dir", str(out_dir),
            *SMALL, "--mass", str(mass), *extra]


def _errors(stderr: str) -> list[str]:
    assert "Traceback" not in stderr, stderr
    return [line for line in stderr.splitlines() if line.startswith("dualspin: error: ")]


@pytest.mark.slow  # compiles the closed-form map loop
@pytest.mark.parametrize("command, extra", [("map", []), ("design", DESIGN)])
def test_grid_masked_everywhere_is_one_line_and_leaves_nothing(tmp_path, command, extra):
    out = tmp_path / "out"
    r = subprocess.run(_argv(command, out, 1e4, *extra), env=ENV, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 2, r.stderr
    (line,) = _errors(r.stderr)
    assert line.startswith("dualspin: error: --k1/--k2: the closed form is masked at all 25 "
                           "points of the (k1, k2) grid (near_singular)"), line
    assert list(tmp_path.iterdir()) == []


def _staged(out: Path, name: str) -> bool:
    return any(out.glob(f".dualspin-staging-*/{name}"))


@pytest.mark.slow  # compiles the closed-form map loop
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("command, extra, first", [
    ("map", ["--numerical", "--numerical-n", "3", "--tau-end", "400"], "kbm_map.parquet"),
    ("design", DESIGN, "design_grid.parquet"),
])
def test_interrupted_after_the_first_output_leaves_nothing(tmp_path, command, extra, first,
                                                           sig):
    out = tmp_path / "out"
    p = subprocess.Popen(_argv(command, out, 20, *extra), env=ENV, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 300
    while not _staged(out, first) and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    assert p.poll() is None, "the command ended before its first output was staged"
    p.send_signal(sig)
    _, err = p.communicate(timeout=300)
    assert p.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143}[sig], err
    assert "Traceback" not in err
    assert err.splitlines()[-1] == "dualspin: interrupted; no output written"
    assert list(tmp_path.iterdir()) == []


@pytest.fixture
def small_disk(tmp_path):
    """A 64 kB tmpfs (needs root); skipped when it cannot be mounted."""
    mnt = tmp_path / "full"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mnt)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip() or r.returncode}")
    yield mnt
    subprocess.run(["umount", str(mnt)], check=True)


@pytest.mark.slow  # compiles the closed-form map loop
def test_map_on_a_full_disk_is_one_line_and_leaves_nothing(small_disk):
    r = subprocess.run(_argv("map", small_disk / "out", 20), env=ENV, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 1, r.stderr
    (line,) = _errors(r.stderr)
    assert line.startswith(f"dualspin: error: {small_disk / 'out'}/"), line
    assert line.endswith(": cannot write: No space left on device; nothing written"), line
    assert list(small_disk.iterdir()) == []
