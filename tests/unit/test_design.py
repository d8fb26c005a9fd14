"""Design search and map commands: harmonic read-off, minima, verdicts, outputs, guards."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from dualspin import kbm, load_case
from dualspin.analysis import design as D
from dualspin.cli import main
from dualspin.io import read_table
from dualspin.model.integrate import time_grid
from dualspin.model.scaling import barred, barred_initial
from dualspin.verdict import CHECK_VERDICTS

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "config/cases/paper_eq63.yaml"
BOOM = REPO / "config/cases/stiff_boom.yaml"


@pytest.mark.parametrize("path", [PAPER, REPO / "config/cases/far_box.yaml", BOOM])
def test_harmonic_fit_reads_the_closed_form_coefficients_back(path):
    """Fed the closed-form series itself, the fit returns its coefficients (Eq 38)."""
    case = load_case(path)
    sol = kbm.solve(barred(case), barred_initial(case), "derived")
    tau = time_grid(200.0, 0.5)
    got = D.harmonic_coefficients(tau, sol.evaluate(tau)["wx_bar"], sol)
    for i in (0, 1, 2, 6):
        assert got[f"Omega_x{i}"] == pytest.approx(float(sol.coefficients[f"Omega_x{i}"]),
                                                   abs=1e-8)
    for i in (3, 4, 5):
        assert got[f"Omega_x{i}"] == pytest.approx(abs(float(sol.coefficients[f"Omega_x{i}"])),
                                                   abs=1e-8)
    expected = np.sqrt(sum(float(sol.coefficients[f"Omega_x{i}"]) ** 2 for i in range(7)) / 6)
    assert D.numerical_rms_wx(tau, sol.evaluate(tau)["wx_bar"], sol) == pytest.approx(expected,
                                                                                      rel=1e-9)
    # a different series gives different coefficients
    shifted = sol.evaluate(tau)["wx_bar"] + 0.01 * np.cos(3.7 * tau)
    assert D.numerical_rms_wx(tau, shifted, sol) != pytest.approx(expected, rel=1e-3)


def test_verdict_flips_with_the_numbers():
    v = np.array([3.0, 2.0, 1.0, 2.0, 3.0])
    assert D.verdict(v) == ("confirmed", (2,))
    assert D.verdict(np.array([0.5, 2.0, 1.0, 2.0, 3.0])) == ("refuted", (0,))
    assert D.verdict(np.array([3.0, 2.0, np.nan, 2.0, 3.0]))[0] == "inconclusive"
    Z = np.add.outer((np.arange(5) - 2.0) ** 2, (np.arange(5) - 1.0) ** 2)
    assert D.verdict(Z) == ("confirmed", (2, 1))
    assert D.verdict(np.add.outer(np.arange(5.0), np.zeros(5)))[0] == "refuted"


def test_grid_minima_flags_edges_and_rejected_neighbours():
    x = np.linspace(-1, 1, 21)
    X, Y = np.meshgrid(x, x, indexing="ij")
    Z = np.minimum((X - 0.3) ** 2 + (Y + 0.4) ** 2, (X + 1.0) ** 2 + (Y - 0.5) ** 2 + 0.05)
    found = {(m["i"], m["j"]): m for m in D.grid_minima(Z)}
    assert set(found) == {(13, 6), (0, 15)}
    assert not found[(13, 6)]["grid_edge"] and found[(0, 15)]["grid_edge"]
    Z[14, 6] = np.nan
    assert D.grid_minima(Z)[-1]["next_to_rejected"] or any(
        m["next_to_rejected"] for m in D.grid_minima(Z) if (m["i"], m["j"]) == (13, 6))


def test_tip_family_needs_mass_for_an_inertia_case():
    from dualspin.errors import ParameterError

    with pytest.raises(ParameterError, match="tip.shape.mass"):
        D.TipFamily.of(load_case(PAPER))
    assert D.TipFamily.of(load_case(BOOM)) == D.TipFamily(30.0, 400.0, "box")


@pytest.fixture(scope="module")
def paper_design(tmp_path_factory):
    out = tmp_path_factory.mktemp("design")
    args = ["design", str(PAPER), "--mass", "20", "--density", "100", "--out-dir", str(out),
            "--n", "7", "--k1", "-0.9", "0.9", "--k2", "-0.9", "0.9", "--cut-n", "37",
            "--candidates", "2", "--tau-end", "60", "--dtau", "0.5"]
    assert main(args) == 0
    return out


@pytest.mark.slow  # numba compile (maps, batch integrator)
def test_design_paper_case_minimum_on_k1_0_confirmed(paper_design):
    text = (paper_design / "design.json").read_text()
    res = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict JSON: {c}"))
    cut = [m for m in res["minima"]["rms_wx"] if m["search"] == "k1=0" and "full_equations" in m]
    near = min(cut, key=lambda m: abs(m["k2"] + 0.314))
    assert near["k1"] == 0.0 and abs(near["k2"] + 0.314) < 0.01  # the derived Fig 4 minimum
    fe = near["full_equations"]
    assert fe["verdict"] == "confirmed"
    assert abs(fe["closed_form_relative_error"]["rms_wx"]) < 0.1
    assert fe["rms_wx"] == pytest.approx(near["closed_form"]["rms_wx"], rel=0.1)
    assert near["basin"]["min_rise"] > 0 and near["basin"]["radius"] == 0.05
    for name in ("design.pdf", "design.png", "design_grid.parquet", "design_best.rrd"):
        assert (paper_design / name).stat().st_size > 0
    grid = read_table(paper_design / "design_grid.parquet")
    assert len(grid) == 49 and set(D.OBJECTIVES) <= set(grid.columns)
    assert res["best"]["rms_wx"]["verdict"] in CHECK_VERDICTS


@pytest.mark.slow  # numba compile (maps, batch integrator)
def test_design_recording_holds_the_best_design(paper_design):
    from dualspin.output.recording import read_properties, read_scalar_series

    res = json.loads((paper_design / "design.json").read_text())
    props = read_properties(paper_design / "design_best.rrd")
    assert props["design"]["k2"] == pytest.approx(res["best"]["rms_wx"]["k2"])
    tau, _ = read_scalar_series(paper_design / "design_best.rrd", "/omega_bar/x/kbm_derived")
    assert tau[-1] == pytest.approx(60.0)


@pytest.mark.slow  # numba compile (maps, batch integrator)
def test_map_writes_figures_and_tables(tmp_path):
    out = tmp_path / "map"
    args = ["map", str(BOOM), "--out-dir", str(out), "--n", "7", "--cut-n", "41",
            "--numerical", "--numerical-n", "2", "--tau-end", "10"]
    assert main(args) == 0
    for name in ("fig3.png", "fig4.pdf", "fig_validity.png", "kbm_map.parquet",
                 "numerical_map.parquet", "minimum.json", "map.json"):
        assert (out / name).stat().st_size > 0
    num = read_table(out / "numerical_map.parquet")
    assert len(num) == 4 and np.all(np.isfinite(num.err_improved))
    assert len(read_table(out / "kbm_map.parquet")) == 49


@pytest.mark.parametrize(
    "extra, key",
    [
        (["--n", "1000"], "--n"),
        (["--numerical", "--numerical-n", "400", "--tau-end", "2000"], "--numerical-n"),
        (["--k1", "0.5", "-0.5"], "--k1"),
        (["--variant", "second"], "--variant"),
        (["--cut-n", "2"], "--cut-n"),
    ],
)
def test_map_refuses_before_work(tmp_path, capsys, extra, key):
    out = tmp_path / "never"
    assert main(["map", str(BOOM), "--out-dir", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"dualspin: error: {key}:")
    assert not out.exists()


def test_design_refuses_bad_input(tmp_path, capsys):
    assert main(["design", str(PAPER), "--out-dir", str(tmp_path / "d")]) == 2
    assert "--mass" in capsys.readouterr().err
    assert main(["design", str(BOOM), "--out-dir", str(tmp_path / "d"), "--candidates",
                 "0"]) == 2
    assert "--candidates" in capsys.readouterr().err
    assert not (tmp_path / "d").exists()


def _design_result(*verdicts):
    minima = [{"search": "k1=0", "k2": -0.3 + 0.1 * i, "closed_form": {"rms_wx": 0.25},
               "basin": {"min_rise": 1e-3},
               "full_equations": {"rms_wx": 0.26, "verdict": v,
                                  "closed_form_relative_error": {"rms_wx": -0.04}}}
              for i, v in enumerate(verdicts)]
    minima.append({"search": "grid", "k2": 0.0, "closed_form": {"rms_wx": 0.1},
                   "basin": {"min_rise": 1.0}})
    return {"minima": {"rms_wx": minima}, "tip": {"model": "box", "mass": 20.0,
                                                  "density": 100.0}, "basin_radius": 0.05}


def test_design_claim_verdict_follows_the_full_equations():
    from jinja2 import Environment

    from dualspin.output.claims import DESIGN_CLAIM
    from dualspin.output.report import fix, num, pct
    from dualspin.verdict import Verdict

    check = DESIGN_CLAIM.check
    assert check({"design": _design_result("refuted", "confirmed")}).verdict == Verdict.REPRODUCED
    assert check({"design": _design_result("refuted", "refuted")}).verdict == Verdict.DIFFERS
    assert check({"design": _design_result("inconclusive")}).verdict == Verdict.INCONCLUSIVE
    assert check({"design": _design_result()}).verdict == Verdict.INCONCLUSIVE
    env = Environment()
    env.filters.update(num=num, pct=pct, fix=fix)
    text = env.from_string(DESIGN_CLAIM.template).render(
        **check({"design": _design_result("confirmed")}).values)
    assert "k2 = -0.300: closed form 0.25, full equations 0.26" in text and "confirmed" in text
