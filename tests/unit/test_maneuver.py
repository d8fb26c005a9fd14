"""Maneuver studies and their verdicts: each verdict flips when fed other numbers."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pandas as pd
import pytest

from dualspin import load_case
from dualspin.analysis import maneuver as mv

PAPER = Path(__file__).parents[2] / "config" / "cases" / "paper_eq63.yaml"
THETA = math.radians(0.3)


@pytest.fixture(scope="module")
def paper():
    return load_case(PAPER)


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_spin_up_study_and_its_verdicts(paper):
    paths, rows = mv.spin_up(paper, [20.0, 50.0], 1000.0, THETA, samples=201)
    assert set(paths.torque) == {20.0, 50.0}
    for r in rows:  # the rigid closed form starts where the flexible craft starts
        assert r["nutation_energy_rigid"] != r["nutation_energy_full"]
    assert mv.verdict_flexible_vs_rigid(rows)["verdict"] == "reproduced"
    assert mv.verdict_averaged_vs_full(rows)["verdict"] == "reproduced"
    far = [dict(r, theta_full=1.05 * r["theta_rigid"]) for r in rows]
    assert mv.verdict_flexible_vs_rigid(far)["verdict"] == "differs"
    big = [dict(r, energy_error=0.03) for r in rows]
    assert mv.verdict_averaged_vs_full(big)["verdict"] == "differs"
    rising = [dict(r, energy_error=1e-3 / r["torque"]) for r in rows]  # larger at small T
    assert mv.verdict_averaged_vs_full(rising)["verdict"] == "differs"


def test_rigid_nutation_energy_keeps_the_angle(paper):
    """Locked tip: d E_n,rigid / d h_a = (H - H_z) / C, the torque's work at constant H_z."""
    p, spin = mv._steady(paper)
    H_z = spin.H * math.cos(THETA)
    h, dh = spin.h_a, 1.0
    de = (mv.rigid_nutation_energy(p, spin.H, H_z, h + dh)
          - mv.rigid_nutation_energy(p, spin.H, H_z, h - dh)) / (2 * dh)
    assert de == pytest.approx((spin.H - H_z) / p.C, rel=1e-9)


def _sink_rows():
    return [
        {"zeta": 0.01, "platform_rate": 0.15, "H_over_A": 17.0, "grows_slow": False,
         "grows_full": False, "time_constant_error": 1e-3},
        {"zeta": 0.01, "platform_rate": 5.0, "H_over_A": 2.0, "grows_slow": True,
         "grows_full": True, "time_constant_error": 1e-3},
    ]


def test_energy_sink_verdict_flips():
    rows = _sink_rows()
    assert mv.verdict_energy_sink(rows)["verdict"] == "reproduced"
    wrong_sign = [rows[0], dict(rows[1], grows_full=False)]
    assert mv.verdict_energy_sink(wrong_sign)["verdict"] == "differs"
    slow_tau = [rows[0], dict(rows[1], time_constant_error=0.06)]
    assert mv.verdict_energy_sink(slow_tau)["verdict"] == "differs"
    assert mv.verdict_energy_sink([rows[0]])["verdict"] == "differs"  # no growing craft


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_energy_sink_study_decays_and_grows(paper):
    wz = 5.0
    H = 0.4 * paper.A * wz
    counter = replace(paper, omega0=(0.0, 0.0, wz), omega_s0=(H - paper.C * wz) / paper.I_r - wz)
    series, rows = mv.energy_sink({"paper": paper, "counter": counter}, [0.01], THETA, spans=0.3,
                             samples=301)
    assert [r["grows_full"] for r in rows] == [False, True]
    assert mv.verdict_energy_sink(rows)["verdict"] == "reproduced"
    for r in rows:  # the fitted span: whole slow periods covering 0.3 time constants
        f = r["fit"]
        period, fast_period = 2 * math.pi / f["slow"], 2 * math.pi / f["fast"]
        assert f["start"] == 0.0 and f["spans"] == 0.3 and f["samples_per_period"] == 32
        assert f["end"] == pytest.approx(f["beats"] * period, rel=1e-12)
        assert 0.3 * r["time_constant_slow"] <= f["end"] < 0.3 * r["time_constant_slow"] + period
        assert f["dt"] <= fast_period / 32 and f["samples"] >= 301
        assert f["dt"] == pytest.approx(f["end"] / (f["samples"] - 1), rel=1e-12)
    assert len(series) == 2 * 301  # the figure's samples per run


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_resonance_passage_conserves_action_when_slow(paper):
    """A slow passage is adiabatic: the total modal action is kept and moves to the
    torsion-like branch (Landau-Zener share ~ 0); the rigid craft keeps its nutation."""
    _, rows = mv.resonance_passage(paper, (1.3, 0.8), [20.0], THETA, samples=501)
    r = rows[0]
    assert r["nutation_share"] + r["torsion_share"] == pytest.approx(1.0, abs=1e-3)
    assert r["nutation_share"] < 1e-2 and r["landau_zener_share"] < 1e-2
    assert r["theta_full"] < 0.7 * r["theta_rigid"]
    assert mv.verdict_resonance(rows)["verdict"] == "reproduced"
    assert mv.verdict_resonance([dict(r, landau_zener_share=0.5)])["verdict"] == "differs"


def test_report_claims_read_the_study_rows():
    from dualspin.output import claims as C
    from dualspin.verdict import Verdict

    sink = {c.key: c for c in C.MANEUVER_CLAIMS}["energy_sink"]
    rows = _sink_rows()
    assert sink.check({"maneuver_energy_sink": rows}).verdict == Verdict.REPRODUCED
    flipped = [rows[0], dict(rows[1], grows_full=False)]
    assert sink.check({"maneuver_energy_sink": flipped}).verdict == Verdict.DIFFERS
    assert sink not in C.claims_for({"cut": pd.DataFrame({"shape_model": []})})
