"""Faults around a real ``dualspin`` process: its stdout closed, full or read by a reader
that leaves; a full disk (a small tmpfs); a busy port; nobody listening; signals at
random moments, during the imports too; a run past its time budget; output names the file
system cannot hold. One line, no traceback, nothing left behind."""

from __future__ import annotations

import os
import random
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from dualspin.cli import main

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "config/cases/paper_eq63.yaml"
ENV = {**os.environ, "PYTHONPATH": str(REPO / "src"), "CI": "1"}


def _run(argv, **kwargs) -> subprocess.CompletedProcess:
    kwargs.setdefault("stdout", subprocess.PIPE)
    return subprocess.run([sys.executable, "-m", "dualspin", *map(str, argv)], env=ENV,
                          stderr=subprocess.PIPE, text=True, timeout=120, **kwargs)


def _errors(stderr: str) -> list[str]:
    assert "Traceback" not in stderr, stderr
    return [line for line in stderr.splitlines() if line.startswith("dualspin: error: ")]


def test_stdout_full(tmp_path):
    with open("/dev/full", "w") as full:
        r = _run(["check", PAPER], stdout=full)
    assert r.returncode == 1
    assert _errors(r.stderr) == ["dualspin: error: stdout: No space left on device"]


def test_stdout_closed():
    r = _run(["check", PAPER], stdout=None, preexec_fn=lambda: os.close(1))
    assert r.returncode == 1
    assert _errors(r.stderr) == ["dualspin: error: stdout: Bad file descriptor"]


def test_reader_gone_exits_quietly():
    """As `yes | head -1`: the writer ends quietly (status 128 + SIGPIPE)."""
    p = subprocess.Popen([sys.executable, "-m", "dualspin", "kbm", str(PAPER),
                          "--coefficients"], env=ENV, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    p.stdout.close()  # before the command has written anything
    err = p.stderr.read()
    assert p.wait(timeout=120) == 141
    assert "Traceback" not in err and "Exception" not in err
    assert not _errors(err)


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


@pytest.mark.parametrize("outputs", [["--out", "x.csv"], ["--out", "x.parquet", "--rrd", "x.rrd"]])
def test_full_disk(small_disk, outputs):
    argv = [a if a.startswith("--") else small_disk / a for a in outputs]
    r = _run(["simulate", PAPER, "--t-end", "20", "--dt", "0.01", *argv])
    errors = _errors(r.stderr)
    assert r.returncode == 1 and len(errors) == 1, r.stderr
    assert str(small_disk / outputs[1]) in errors[0]
    assert "No space left on device; nothing written" in errors[0]
    assert list(small_disk.iterdir()) == []


def test_busy_port_refused_before_work(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        r = _run(["simulate", PAPER, "--t-end", "1", "--dt", "0.5", "--out",
                  tmp_path / "x.csv", "--serve", port])
    assert r.returncode == 2
    assert _errors(r.stderr) == [f"dualspin: error: --serve: cannot serve on 127.0.0.1:{port}: "
                                 "Address already in use"]
    assert "[" not in r.stderr  # no log lines of the Rust side
    assert list(tmp_path.iterdir()) == []


def test_connect_to_nobody_refused_before_work(tmp_path):
    with socket.socket() as s:  # a port that was free a moment ago
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    r = _run(["simulate", PAPER, "--t-end", "1", "--dt", "0.5", "--out", tmp_path / "x.csv",
              "--connect", f"rerun+http://127.0.0.1:{port}/proxy"])
    assert r.returncode == 2
    (line,) = _errors(r.stderr)
    assert line.startswith(f"dualspin: error: --connect: cannot connect to 127.0.0.1:{port}")
    assert list(tmp_path.iterdir()) == []


_RNG = random.Random(24)
DELAYS = sorted(round(_RNG.uniform(0.0, 2.5), 3) for _ in range(6))  # imports take ~0.3-2 s


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("delay", DELAYS)
@pytest.mark.slow  # 12 real runs, each signalled up to 2.5 s after its start
def test_signal_at_any_moment(sig, delay, tmp_path):
    """From the first imports to the integration: exit 130 (SIGINT) or 143 (SIGTERM), one
    line, no traceback, no file left (not even a .part)."""
    import time

    p = subprocess.Popen([sys.executable, "-m", "dualspin", "simulate", str(PAPER), "--t-end",
                          "600", "--dt", "0.01", "--out", str(tmp_path / "x.csv"), "--rrd",
                          str(tmp_path / "x.rrd"), "--no-kbm"], env=ENV,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(delay)
    p.send_signal(sig)
    _, err = p.communicate(timeout=120)
    assert "Traceback" not in err, err
    if p.returncode == -sig:  # before the interpreter ran any of dualspin: the OS's default
        assert err == ""
    else:
        assert p.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143}[sig], err
        assert err.splitlines()[-1] == "dualspin: interrupted; no output written"
    assert list(tmp_path.iterdir()) == []


def test_watchdog_stops_a_run_past_its_budget(tmp_path, monkeypatch, capsys):
    """An estimate wrong by orders of magnitude (faked here) stops the run with one line."""
    import dualspin.cli.shared as cli_shared
    import dualspin.model.integrate as integrate

    monkeypatch.setattr(integrate, "SECONDS_PER_EVAL", 1e-12)
    monkeypatch.setattr(cli_shared, "WATCHDOG_FLOOR", 0.05)
    monkeypatch.setattr(integrate, "DEADLINE_EVERY", 10)
    out = tmp_path / "x.csv"
    assert main(["simulate", str(PAPER), "--t-end", "200", "--dt", "0.01", "--out", str(out)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[-1].startswith("dualspin: error: integration stopped at t = ")
    assert "past its run-time budget" in err[-1] and "nothing written" in err[-1]
    assert list(tmp_path.iterdir()) == []


def test_estimate_bounds_the_stiffest_motion():
    """A large twist or damping makes the case stiff: the estimate follows (it was 0.3 s)."""
    from dataclasses import replace

    from dualspin.model.integrate import estimate_seconds
    from dualspin.model.parameters import load_case

    case = load_case(PAPER)
    base = estimate_seconds(case, 10.0)
    assert estimate_seconds(replace(case, alpha0=1e6), 10.0) > 1e4 * base
    assert estimate_seconds(replace(case, c_y=1e7), 10.0) > 1e4 * base
    assert estimate_seconds(replace(case, alpha0=0.2), 10.0) == base  # small twists: torsion


@pytest.mark.parametrize(("name", "message"), [
    ("a" * 300 + ".csv", "a name of 304 bytes is longer than the 255"),
    ("a\nb.csv", "the path holds a control character"),
])
def test_output_names_the_file_system_refuses(name, message, tmp_path, capsys):
    code = main(["simulate", str(PAPER), "--t-end", "1", "--dt", "0.5", "--out",
                 str(tmp_path / name)])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and err[-1].startswith("dualspin: error: --out: ") and message in err[-1]
    assert list(tmp_path.iterdir()) == []


def test_longest_allowed_name_is_written(tmp_path):
    """The temporary file beside a 255-byte name must fit too."""
    out = tmp_path / ("a" * 251 + ".csv")
    assert main(["simulate", str(PAPER), "--t-end", "1", "--dt", "0.5", "--out", str(out)]) == 0
    assert [p.name for p in tmp_path.iterdir()] == [out.name]


@pytest.mark.parametrize("argv", [
    ["--rtol", "1e-20"],
    ["--boresight", "1e308", "1e308", "1e308"],
])
def test_no_stray_warnings(argv, tmp_path, capsys):
    """scipy's rtol clamp is refused before it warns; a huge boresight is a direction."""
    code = main(["simulate", str(PAPER), "--t-end", "1", "--dt", "0.5", "--out",
                 str(tmp_path / "x.csv"), *argv])
    err = capsys.readouterr().err.splitlines()
    assert all(line.startswith("dualspin: ") for line in err), err
    if argv[0] == "--rtol":
        assert code == 2 and err[-1].startswith("dualspin: error: --rtol: 1e-20 is below 2.22e-14")
    else:
        assert code == 0 and not any("RuntimeWarning" in line for line in err)


def test_library_warning_becomes_one_line(monkeypatch, capsys):
    import warnings

    import dualspin.cli as cli

    def check(args):
        warnings.warn("overflow encountered in multiply\nsecond line", RuntimeWarning,
                      stacklevel=1)

    monkeypatch.setitem(cli.COMMANDS, "check", (cli.COMMANDS["check"][0], check))
    assert main(["check", str(PAPER)]) == 0
    assert capsys.readouterr().err.splitlines() == [
        "dualspin: warning: RuntimeWarning: overflow encountered in multiply second line"]


def test_yaml_12_numbers_reach_the_case(tmp_path, capsys):
    """0300 is three hundred (YAML 1.1: 192), 0o454 is accepted (1.1: a string)."""
    import json

    text = PAPER.read_text().replace("I_r: 200.0", "I_r: 0300").replace("C: 1000.0",
                                                                          "C: 0o1750")
    case = tmp_path / "c.yaml"
    case.write_text(text)
    assert main(["check", str(case)]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["barred"]["I_r"] == pytest.approx(300 / 600)
    assert info["barred"]["C"] == pytest.approx(1000 / 600)
