"""``simulate --serve``: a viewer's connection (the rerun binary's gRPC client, headless)
receives the whole recording; the served run stops on SIGINT/SIGTERM with its outputs
complete; interrupted while it integrates, it leaves nothing."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "config/cases/paper_eq63.yaml"
ENV = {**os.environ, "PYTHONPATH": str(REPO / "src"), "CI": "1"}
ENTITY = "/omega_bar/x/numerical"

pytestmark = pytest.mark.slow  # real-time runs served over gRPC, stopped by signals


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _values(path: Path) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a downloaded file has no footer
        chunks = RrdReader(path).stream().filter(content=ENTITY, is_static=False).to_chunks()
        parts = [np.concatenate(c.to_record_batch().column("Scalars:scalars").to_pylist())
                 for c in chunks]
    return np.concatenate(parts) if parts else np.array([])


def _serve(tmp_path, port, t_end="5"):
    p = subprocess.Popen([sys.executable, "-m", "dualspin", "simulate", str(PAPER), "--t-end",
                          t_end, "--dt", "0.01", "--out", str(tmp_path / "run.csv"), "--rrd",
                          str(tmp_path / "run.rrd"), "--no-kbm", "--serve", str(port)],
                         env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(p.stderr), daemon=True)
    reader.start()
    return p, lines, reader


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_viewer_connection_receives_the_served_recording(tmp_path, sig):
    import rerun_cli

    binary = Path(rerun_cli.__file__).parent / "rerun"
    port = _free_port()
    p, lines, reader = _serve(tmp_path, port)
    deadline = time.monotonic() + 120
    while not any("serving the recording" in x for x in lines) and time.monotonic() < deadline:
        assert p.poll() is None, lines
        time.sleep(0.05)
    down = tmp_path / "viewer"
    client = subprocess.Popen([str(binary), "download", f"rerun+http://127.0.0.1:{port}/proxy",
                               "-o", str(down)], env=ENV, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        got = np.array([])
        while time.monotonic() < deadline:
            files = list(down.glob("*.rrd")) if down.exists() else []
            if files:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    try:
                        got = _values(files[0])
                    except Exception:  # noqa: BLE001 (a file still being written)
                        got = np.array([])
                if len(got) == 501:
                    break
            time.sleep(0.2)
    finally:
        client.send_signal(signal.SIGTERM)
        client.wait(timeout=10)
    p.send_signal(sig)
    assert p.wait(timeout=60) == 0
    reader.join(timeout=10)
    assert "Traceback" not in "".join(lines)
    assert lines[-1].startswith("dualspin: wrote ") and "501 rows, streamed" in lines[-1]
    np.testing.assert_array_equal(got, _values(tmp_path / "run.rrd"))
    assert sorted(x.name for x in tmp_path.iterdir()) == ["run.csv", "run.rrd", "viewer"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_served_run_interrupted_while_integrating_leaves_nothing(tmp_path, sig):
    p, lines, reader = _serve(tmp_path, _free_port(), t_end="600")
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".*")) and time.monotonic() < deadline:
        time.sleep(0.05)  # past the checks: the temporary outputs exist
    time.sleep(1.0)
    p.send_signal(sig)
    code = p.wait(timeout=60)
    reader.join(timeout=10)
    assert code == {signal.SIGINT: 130, signal.SIGTERM: 143}[sig], lines
    assert "Traceback" not in "".join(lines)
    assert lines[-1] == "dualspin: interrupted; no output written\n"
    assert list(tmp_path.iterdir()) == []


def test_server_gone_mid_run_is_one_line_and_leaves_nothing(tmp_path):
    """The Rust side's own log lines are silenced; its error is the command's one line."""
    import rerun_cli

    binary = Path(rerun_cli.__file__).parent / "rerun"
    port = _free_port()
    server = subprocess.Popen([str(binary), "--serve-grpc", "--bind", "127.0.0.1", "--port",
                               str(port)], env=ENV, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                socket.create_connection(("127.0.0.1", port), 0.1).close()
                break
            except OSError:
                time.sleep(0.1)
        out = tmp_path / "out"
        out.mkdir()
        p = subprocess.Popen([sys.executable, "-m", "dualspin", "simulate", str(PAPER),
                              "--t-end", "600", "--dt", "0.01", "--out", str(out / "run.csv"),
                              "--no-kbm", "--connect", f"rerun+http://127.0.0.1:{port}/proxy"],
                             env={k: v for k, v in ENV.items() if k != "RUST_LOG"},
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        while not list(out.glob(".*")) and time.monotonic() < deadline:
            time.sleep(0.05)  # streaming: the temporary output exists
        time.sleep(1.0)
    finally:
        server.send_signal(signal.SIGTERM)
        server.wait(timeout=10)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 1, err
    assert all(line.startswith("dualspin: ") for line in err.splitlines()), err
    (line,) = [x for x in err.splitlines() if x.startswith("dualspin: error: ")]
    assert line.startswith("dualspin: error: live recording: "), line
    assert list(out.iterdir()) == []
