"""CLI: the kbm subcommand, view, and the simulate --rrd path."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from dualspin import kbm, load_case
from dualspin.cli import main

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "config/cases/paper_eq63.yaml"


def test_kbm_table_matches_library(tmp_path):
    out = tmp_path / "kbm.csv"
    args = ["kbm", str(PAPER), "--variant", "derived", "--tau-end", "200", "--dtau", "0.5"]
    assert main([*args, "--out", str(out)]) == 0
    df = pd.read_csv(out)
    assert list(df.columns) == ["tau", "wx_bar", "wy_bar", "wz_bar", "alpha_bar"]
    assert len(df) == 401 and df.tau.iloc[-1] == 200.0
    ev = kbm.solve_case(load_case(PAPER), "derived").evaluate(df.tau.to_numpy())
    for col in ("wx_bar", "wy_bar", "wz_bar", "alpha_bar"):
        assert np.allclose(df[col], ev[col], rtol=0, atol=1e-15)


def test_kbm_coefficients_json(capsys):
    assert main(["kbm", str(PAPER), "--variant", "printed", "--coefficients"]) == 0
    coef = json.loads(capsys.readouterr().out)
    for key in ("a", "b", "e", "beta_x", "beta_a", "f_x", "f_y", "gamma", "xi1", "psi1",
                "Omega_x0", "Omega_x5", "Omega_y5", "Omega_z3", "A0", "A1", "A2"):
        assert key in coef
    assert coef["gamma"] == pytest.approx(0.2971209, rel=1e-6)
    assert coef["e"] == pytest.approx(0.1) and coef["b"] == pytest.approx(0.8973081, rel=1e-6)


def test_kbm_singular_case_exits_2(tmp_path, capsys):
    """gamma = 1: K_y = omega_z'^2 Iy puts the beam at resonance with the precession."""
    d = yaml.safe_load(PAPER.read_text())
    wzp = (50.0 + 0.15) * 200.0 / 600.0
    d["spacecraft"]["K_y"] = wzp**2 * 21.2
    bad = tmp_path / "resonant.yaml"
    bad.write_text(yaml.safe_dump(d))
    assert main(["kbm", str(bad), "--coefficients"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "gamma" in err[0] and "Traceback" not in err[0]


def test_kbm_bad_variant_exits_2(capsys):
    assert main(["kbm", str(PAPER), "--variant", "second", "--coefficients"]) == 2
    assert "--variant" in capsys.readouterr().err


def test_simulate_writes_recording(tmp_path):
    from dualspin.output.recording import read_scalar_series

    out, rrd = tmp_path / "traj.parquet", tmp_path / "traj.rrd"
    args = ["simulate", str(PAPER), "--t-end", "3", "--dt", "0.01", "--out", str(out)]
    assert main([*args, "--rrd", str(rrd)]) == 0
    df = pd.read_parquet(out)
    assert {"nutation_deg", "pointing_deg"} <= set(df.columns)
    _, wx = read_scalar_series(rrd, "/omega_bar/x/numerical")
    assert np.allclose(wx, df.wx_bar, rtol=0, atol=1e-12)


def test_view_without_display_is_a_clear_error(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", str(tmp_path / "none.rrd")]) == 2
    assert "no such recording" in capsys.readouterr().err
    rrd = tmp_path / "x.rrd"
    rrd.write_bytes(b"")
    assert main(["view", str(rrd)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "rerun --web-viewer" in err[0]
