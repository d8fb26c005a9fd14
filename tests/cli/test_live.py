"""Live recordings: a run streamed to a local Rerun gRPC server arrives segment by segment."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from dualspin.cli import main
from dualspin.errors import ParameterError
from dualspin.output.recording import Live

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "config/cases/paper_eq63.yaml"
ENTITY = "/omega_bar/x/numerical"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _rows(path: Path) -> list[int]:
    """Rows per temporal chunk of the numerical omega_x_bar series."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a server's --save file has no footer
        stream = RrdReader(path).stream().filter(content=ENTITY, is_static=False)
        return [c.num_rows for c in stream.to_chunks()]


def _values(path: Path) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        stream = RrdReader(path).stream().filter(content=ENTITY, is_static=False)
        return np.concatenate([np.concatenate(c.to_record_batch().column("Scalars:scalars")
                                              .to_pylist()) for c in stream.to_chunks()])


@pytest.fixture
def server(tmp_path):
    """The rerun binary as a headless gRPC server on 127.0.0.1, saving what it receives."""
    import rerun_cli

    binary = Path(rerun_cli.__file__).parent / "rerun"
    port, saved = _free_port(), tmp_path / "server.rrd"
    proc = subprocess.Popen(
        [str(binary), "--serve-grpc", "--bind", "127.0.0.1", "--port", str(port), "--save",
         str(saved)], env=dict(os.environ, CI="1"), stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)
    try:
        for _ in range(100):
            try:
                socket.create_connection(("127.0.0.1", port), 0.1).close()
                break
            except OSError:
                time.sleep(0.1)
        yield f"rerun+http://127.0.0.1:{port}/proxy", saved
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=10)


def test_simulate_streams_segments_to_a_server(server, tmp_path):
    url, saved = server
    out = tmp_path / "run.csv"
    assert main(["simulate", str(PAPER), "--t-end", "5", "--dt", "0.01", "--out", str(out),
                 "--rrd", str(tmp_path / "run.rrd"), "--connect", url]) == 0
    local = _rows(tmp_path / "run.rrd")
    assert sum(local) == 501 and len(local) == 3  # 200 + 200 + 101 samples, one per segment
    deadline = time.time() + 15
    while time.time() < deadline and not (saved.exists() and sum(_rows(saved)) == 501):
        time.sleep(0.2)
    assert _rows(saved) == local  # every segment arrived as its own chunk
    np.testing.assert_array_equal(_values(saved), _values(tmp_path / "run.rrd"))
    import pandas as pd

    traj = pd.read_csv(out)
    np.testing.assert_allclose(_values(saved), traj["wx_bar"], rtol=0, atol=1e-15)
    paths = set(RrdReader(tmp_path / "run.rrd").stream().collect().schema().entity_paths())
    assert {"/omega_bar/x/kbm_derived", "/omega_bar/x/unperturbed", "/world/spacecraft"} <= paths


def test_stream_without_a_file(server, tmp_path):
    url, saved = server
    out = tmp_path / "run.parquet"
    assert main(["simulate", str(PAPER), "--t-end", "2.5", "--dt", "0.01", "--out", str(out),
                 "--no-kbm", "--connect", url]) == 0
    deadline = time.time() + 15
    while time.time() < deadline and not (saved.exists() and sum(_rows(saved)) == 251):
        time.sleep(0.2)
    assert _rows(saved) == [200, 51]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.parquet", "server.rrd"]


def test_live_destinations_are_checked():
    with pytest.raises(ParameterError, match="^connect: "):
        Live(connect="http://127.0.0.1:9876")
    with pytest.raises(ParameterError, match="^serve: "):
        Live(serve=70000)
    assert not Live().active and Live(serve=9000).active


def test_spawn_without_display_is_one_line(monkeypatch, tmp_path, capsys):
    from dualspin.output.recording import live

    monkeypatch.setattr(live, "headless", lambda: True)
    assert main(["simulate", str(PAPER), "--t-end", "1", "--dt", "0.1", "--out",
                 str(tmp_path / "x.csv"), "--spawn"]) == 2
    err = [e for e in capsys.readouterr().err.splitlines() if "warning" not in e]
    assert len(err) == 1 and err[0].startswith("dualspin: error: --spawn:")
    assert not list(tmp_path.iterdir())
