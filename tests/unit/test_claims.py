"""The report's claims on small synthetic results: every verdict computed, every one can flip.

Each test builds result dicts / tables in memory (or small files), alters the numbers a claim
reads and checks that the verdict and the rendered sentence follow the data.
"""

from __future__ import annotations

import ast
import copy
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dualspin.output import claims as C
from dualspin.output import report
from dualspin.verdict import CLAIM_VERDICTS, Verdict

R, D, NR, INC = Verdict.REPRODUCED, Verdict.DIFFERS, Verdict.NOT_REPRODUCIBLE, Verdict.INCONCLUSIVE
EQUATIONS = ["7", "8", "9", "10", "11", "15", "16", "17", "18", "19", "21", "22-25", "26",
             "27-34", "35", "36", "37", *map(str, range(38, 61))]


def _cut() -> pd.DataFrame:
    k2 = np.round(np.linspace(-0.9, 0.9, 181), 10)
    frames = []
    for shape, gamma in (("box", 1.3 - 0.25 * (k2 + 0.9)),
                         ("eq63_anchored", 0.3 - 0.08 * (k2 + 0.9))):
        # a smooth background with a local minimum near k2 = -0.25 and the resonance ridge
        for variant, shift in (("printed", 0.0), ("derived", -0.064)):
            rms = 0.2 + 0.1 * (k2 + 0.25 - shift) ** 2 + 0.001 / (np.abs(gamma**2 - 1) + 1e-9)
            frames.append(pd.DataFrame({"k1": 0.0, "k2": k2, "shape_model": shape,
                                        "variant": variant, "gamma": gamma, "rms_wx": rms,
                                        "flags": ""}))
    return pd.concat(frames, ignore_index=True)


def _fit() -> pd.DataFrame:
    rows = []
    errs = {"wx_bar": (0.033, 0.031, 0.0002, 0.9), "wy_bar": (0.035, 0.033, 0.0004, 0.93),
            "alpha_bar": (0.005, 0.005, 0.002, 0.14), "wz_bar": (0.12, 0.12, 0.12, 0.98)}
    for v, e in errs.items():
        for s, err in zip(("printed", "derived", "improved", "unperturbed"), e, strict=True):
            p2p = {"printed": 1.0777, "derived": 1.0777, "improved": 1.0774,
                   "unperturbed": 0.0}[s]
            rows.append({"variable": v, "solution": s, "max_abs_err": err,
                         "max_err_rel_amplitude": err, "tau_visual": 22.0,
                         "peak_to_peak": p2p, "peak_to_peak_numerical": 1.0,
                         "peak_to_peak_excess_pct": 100 * (p2p - 1)})
    return pd.DataFrame(rows)


def _comparison() -> pd.DataFrame:
    tau = np.arange(0, 40.25, 0.25)
    wz = 0.5 * np.cos(1.3 * tau)
    return pd.DataFrame({"tau": tau, "wz_bar_numerical": wz, "wz_bar_printed": 1.0777 * wz,
                         "nutation_deg_numerical": 0.338 + 0.06 * np.sin(tau),
                         "nutation_deg_derived": 0.338 + 0.06 * np.sin(tau) + 0.001,
                         "nutation_deg_rigid": 0.3377})


def _frequencies() -> pd.DataFrame:
    eps, gamma = 0.01, 0.297121
    rows = {"numerical": (1.02624, 0.296673), "printed": (1.02538, 0.296613),
            "derived": (1.02538, 0.296613), "improved": (1.02625, 0.296512),
            "unperturbed": (1.0, gamma)}
    df = pd.DataFrame([{"solution": s, "precession": p, "torsion": q, "xi1": (p - 1) / eps,
                        "psi1": (q - gamma) / eps} for s, (p, q) in rows.items()])
    df["precession_err"] = df.precession - rows["numerical"][0]
    df["torsion_err"] = df.torsion - rows["numerical"][1]
    df["epsilon"], df["fit_window"] = eps, 100.0
    return df


def _numerical_map() -> pd.DataFrame:
    k = np.array([-0.6, 0.0, 0.6])
    K1, K2 = np.meshgrid(k, k, indexing="ij")
    df = pd.DataFrame({"k1": K1.ravel(), "k2": K2.ravel(), "shape_model": "box",
                       "gamma": 1.2 - 0.3 * K2.ravel(), "status": ""})
    for v, e in (("printed", 0.014), ("derived", 0.0026), ("improved", 0.0006),
                 ("unperturbed", 0.21)):
        df[f"err_{v}"] = e
    df.loc[df.k2 == 0.6, "err_derived"] = 0.05
    return df


def results() -> dict:
    checks = [{"equation": e, "status": Verdict.CONFIRMED, "printed": "A*omega_x",
               "derived": "A*omega_x", "evidence": "same", "effect": "none"} for e in EQUATIONS]
    for c in checks:
        if c["equation"] == "8":
            c |= {"status": Verdict.DIFFERS, "printed": "alpha_dot*omega_z",
                  "derived": "omega_x*omega_z", "effect": "neither T + V nor |H| conserved",
                  "formulas": [{"name": "d(T+V)/dt", "expr": "T_tilde*omega_s + A*gamma**2"}]}
        if c["equation"] == "38":
            c["status"] = Verdict.INCOMPLETE
    box = {"model": "box", "inertia": [1.35, 1.08, 1.08], "ratio_paper_over_model": 19.6,
           "ratios_consistent": True, "reproduces_eq63": False, "mass_for_eq63_kg": 119.0,
           "density_for_eq63_kg_m3": 1.15}
    minima = [
        {"variant": "printed", "shape": "box", "k2": -0.241, "inertia": [1.34, 1.08, 1.08],
         "gamma": 1.315, "rms": 0.2},
        {"variant": "derived", "shape": "box", "k2": -0.314, "inertia": [1.42, 1.08, 1.08],
         "gamma": 1.318, "rms": 0.25},
        {"variant": "printed", "shape": "eq63_anchored", "k2": -0.297,
         "inertia": [27.4, 21.1, 21.1], "gamma": 0.298, "rms": 0.2},
    ]
    integrators = pd.DataFrame([{"case": "paper_eq63", "method": "DOP853", "rtol": 1e-6,
                                 "atol": 1e-8, "max_rel_diff": 1e-5, "drift_H": 1e-10,
                                 "drift_energy": 1e-10, "seconds": 0.02}])
    return {
        "config": {"figures": {"shape_model": "box", "variant": "derived"},
                   "paper_case": {"figure_tau_end": 40.0, "long_tau_end": 100.0}},
        "checks": checks,
        "eom_audit": {"printed_eom_drift": {"t_end": 20.0, "printed": {"H_norm": 1.5e-5,
                                                                      "energy": 1e-5},
                                            "derived": {"H_norm": 6e-15, "energy": 3e-15}}},
        "tip_inertia": {"paper": {"k1": 0.0, "k2": -0.25, "mass": 20.0, "density": 100.0,
                                  "inertia": [26.5, 21.2, 21.2]}, "models": [box]},
        "minimum": {"paper": {"k2": -0.25, "inertia": [26.5, 21.2, 21.2]}, "minima": minima},
        "cut": _cut(),
        "fit": _fit(),
        "fit_long": _fit(),
        "frequencies": _frequencies(),
        "comparison": _comparison(),
        "slopes": pd.DataFrame({"window": ["fixed"], "variant": ["derived"],
                                "variable": ["wx_bar"], "slope": [1.99]}),
        "integrators": integrators,
        "verdict": {"ok": True, "error_growth": 1.0, "drift_bound": 1e-7, "truth_accuracy": 1e-8},
        "numerical_map": _numerical_map(),
        "pointing_design": {"shape_model": "box", "variant": "derived",
                         "minimum": {"k1": 0.0, "k2": -0.9, "peak_nutation_deg": 0.3376},
                         "local_minima_k2": [], "k2_range": [-0.9, 0.9],
                         "theta_rigid_deg": 0.3377},
        "validity": {"trust": 0.01},
    }


def verdict(key: str, res: dict) -> Verdict:
    claim = next(c for c in C.claims_for(res) if c.key == key)
    return claim.check(res).verdict


# -- nothing typed in ---------------------------------------------------------------------
def test_claims_code_has_no_verdict_status_or_number_literals():
    tree = ast.parse(Path(C.__file__).read_text())
    words = {str(v) for v in Verdict}
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            assert node.value.strip().lower() not in words, f"literal {node.value!r}"
        if isinstance(node, ast.Constant) and type(node.value) in (int, float):
            assert node.value in (0, 1, 2), f"number literal {node.value!r} at line {node.lineno}"


def test_every_verdict_is_reachable():
    seen = set()
    for alter in (lambda r: r, _no_resonance_anywhere, _all_fit):
        res = alter(results())
        seen |= {c.check(res).verdict for c in C.claims_for(res)}
    assert seen == set(CLAIM_VERDICTS)


def _no_resonance_anywhere(res):
    res["cut"] = res["cut"].assign(gamma=0.5)
    return res


def _all_fit(res):
    res["fit"] = res["fit"].assign(max_err_rel_amplitude=0.001)
    return res


def test_every_audited_equation_is_in_exactly_one_group():
    for eq in EQUATIONS:
        groups = [g for g, _ in C.EQUATION_GROUPS
                  if C.equation_range(g)[0] <= C.equation_range(eq)[0] <= C.equation_range(g)[1]]
        assert len(groups) == 1, eq
        assert C.group_of(eq) == groups[0]


# -- each claim flips ---------------------------------------------------------------------
def test_equation_groups_follow_the_statuses():
    res = results()
    assert verdict("eqs_7-11", res) == D
    assert verdict("eqs_15-21", res) == R
    for c in res["checks"]:
        if c["equation"] == "8":
            c["status"] = Verdict.CONFIRMED
        if c["equation"] == "16":
            c["status"] = Verdict.NOT_CHECKABLE
        if c["equation"] == "27-34":
            c["status"] = Verdict.DIFFERS
    assert verdict("eqs_7-11", res) == R
    assert verdict("eqs_15-21", res) == INC
    assert verdict("eqs_22-34", res) == D  # the 27-34 group is counted
    res["checks"] = [c for c in res["checks"] if not c["equation"].startswith("3")]
    assert verdict("eqs_35-37", res) == INC


def test_tip_inertia_flips():
    res = results()
    assert verdict("eq63", res) == NR
    res["tip_inertia"]["models"][0]["reproduces_eq63"] = True
    assert verdict("eq63", res) == R


def test_fig4_minimum_moved_away_differs():
    res = results()
    assert verdict("fig4_printed", res) == R
    assert verdict("fig4_derived", res) == D
    moved = copy.deepcopy(res)
    moved["minimum"]["minima"][0]["k2"] = 0.5
    assert verdict("fig4_printed", moved) == D
    moved["minimum"]["minima"] = [m for m in moved["minimum"]["minima"] if m["shape"] != "box"]
    assert verdict("fig4_printed", moved) == D
    res["minimum"]["minima"][1]["k2"] = -0.245
    assert verdict("fig4_derived", res) == R


def test_fig4_tolerance_is_quoted_digit_plus_spacing():
    assert C.quoted_resolution(-0.25) == pytest.approx(0.01)
    assert C.quoted_resolution(-0.3) == pytest.approx(0.1)
    res = results()
    out = next(c for c in C.claims_for(res) if c.key == "fig4_printed").check(res)
    assert out.values["tol"] == pytest.approx(0.01 + 0.01)


def test_fig3_resonance_flips_and_is_inconclusive_without_crossing():
    res = results()
    assert verdict("fig3_box", res) == R
    assert verdict("fig3_eq63_anchored", res) == INC  # no gamma = 1 on the cut
    far = res["cut"].copy()
    far.loc[(far.shape_model == "box") & (far.k2 == -0.9), "rms_wx"] = 1e12
    res["cut"] = far
    assert verdict("fig3_box", res) == D


def test_ridge_next_to_masked_resonance_counts():
    k2 = np.linspace(0, 1, 11)
    gamma = 1.5 - k2
    rms = 1 / np.abs(gamma**2 - 1 + 1e-9)
    valid = np.abs(gamma - 1) > 0.15  # points near the singularity masked
    r = C.ridge_at_resonance(k2, gamma, rms, valid)
    assert r["at_crossing"] and r["crossings"] == [pytest.approx(0.5)]
    rms[0] = 1e12
    assert not C.ridge_at_resonance(k2, gamma, rms, valid)["at_crossing"]


@pytest.mark.parametrize("variable", ["wx_bar", "wy_bar", "alpha_bar"])
def test_visual_fit_flips(variable):
    res = results()
    expected = R if variable == "alpha_bar" else D
    assert verdict(f"fit_{variable}", res) == expected
    fit = res["fit"]
    mask = (fit.variable == variable) & (fit.solution == "printed")
    fit.loc[mask, "max_err_rel_amplitude"] = 0.5 if expected == R else 0.001
    assert verdict(f"fit_{variable}", res) != expected
    fit.loc[mask, "max_err_rel_amplitude"] = math.nan
    assert verdict(f"fit_{variable}", res) == INC


def test_fig7_negative_excess_differs():
    res = results()
    assert verdict("fig7", res) == R
    fit = res["fit"]
    mask = (fit.variable == "wz_bar") & (fit.solution == "printed")
    fit.loc[mask, "peak_to_peak"] = 0.9
    assert verdict("fig7", res) == D
    fit.loc[mask, "peak_to_peak"] = 1.0 + 1e-6  # within the sampling resolution
    assert verdict("fig7", res) == INC


def test_fig7_tolerance_from_sampling():
    y = np.cos(np.arange(0, 20, 0.5))
    err = C.sampled_extremum_error(y)
    assert err == pytest.approx(2 * 0.5**2 / 8, rel=0.05)  # |y''| h^2 / 8 per extremum, two


def test_frequencies_far_from_eq37_differ():
    res = results()
    assert verdict("eqs_36_37", res) == R
    f = res["frequencies"]
    f.loc[f.solution == "printed", "torsion"] += 0.01 * 0.5  # psi1 off by 0.5
    assert verdict("eqs_36_37", res) == D
    res = results()
    f = res["frequencies"]
    f.loc[f.solution == "printed", "precession"] += 0.01 * 1.0  # xi1 off by 1
    assert verdict("eqs_36_37", res) == D


def test_pointing_edge_is_inconclusive_interior_valid_is_reproduced():
    res = results()
    assert verdict("pointing", res) == INC  # argmin on the grid edge
    res["pointing_design"]["minimum"]["k2"] = 0.05
    res["pointing_design"]["local_minima_k2"] = [0.05]
    assert verdict("pointing", res) == R
    res["pointing_design"]["minimum"]["k2"] = 0.55  # nearest map point: err_derived 5 % > 1 %
    assert verdict("pointing", res) == INC


# -- the report follows the data ----------------------------------------------------------
def _write(res: dict, root: Path) -> dict:
    paths = {}
    for name, value in res.items():
        if name == "config":
            continue
        if isinstance(value, pd.DataFrame):
            path = root / f"{name}.parquet"
            value.to_parquet(path, index=False)
        else:
            path = root / f"{name}.json"
            path.write_text(json.dumps(value))
        paths[name] = str(path)
    paths["rrds"] = [str(root / "rerun" / "paper_eq63.rrd")]
    paths["rrd_root"] = str(root / "results")
    return paths


def _sentence(paths, config, key):
    res = report.load_results(paths, config)
    rows = report.evaluate(C.claims_for(res), res, report.environment())
    return next(r for r in rows if r.claim.key == key)


def test_perturbed_result_file_changes_the_sentence(tmp_path):
    res = results()
    paths = _write(res, tmp_path)
    before = _sentence(paths, res["config"], "fig4_printed")
    data = json.loads(Path(paths["minimum"]).read_text())
    data["minima"][0]["k2"] = 0.5
    Path(paths["minimum"]).write_text(json.dumps(data))
    after = _sentence(paths, res["config"], "fig4_printed")
    assert "k2 = -0.241" in before.sentence and "k2 = 0.500" in after.sentence
    assert (before.outcome.verdict, after.outcome.verdict) == (R, D)


def test_markdown_report_is_generated_from_the_data(tmp_path):
    res = results()
    paths = _write(res, tmp_path)
    md = report.render_markdown(res, paths)
    assert "4 reproduced" not in md or "differs" in md
    assert "k2 = -0.241" in md and "19.6 times larger" in md
    assert "γ = 0.297" in md  # from the frequencies table, unperturbed torsion
    assert "\\tilde{T} \\omega_{s}$" in md  # the effect formula typeset
    assert "as the paper says" not in md
    assert "on the grid's edge" in md  # pointing argmin at k2 = -0.9
    res["pointing_design"]["minimum"]["k2"] = 0.05
    res["pointing_design"]["local_minima_k2"] = [0.05]
    md2 = report.render_markdown(res, paths)
    assert "on the grid's edge" not in md2 and "a design point for pointing" in md2
    counts = report.counts(report.evaluate(C.claims_for(res), res, report.environment()))
    line = next(x for x in md2.splitlines() if x.startswith("**At a glance:**"))
    for v, n in counts.items():
        assert f"{n} {v}" in line


def test_html_report_has_mathml_and_fails_on_missing_image(tmp_path):
    res = results()
    paths = _write(res, tmp_path)
    base = tmp_path / "results"
    with pytest.raises(FileNotFoundError, match="fig3.png"):
        report.render_html(res, paths, base)
    png = bytes.fromhex("89504e470d0a1a0a")
    for rel in ("paper_figures/fig3.png", "paper_figures/fig4.png",
                *(f"paper_figures/fig{n}.png" for n in (5, 6, 7, 8)),
                *(f"results/figures/fig_{n}.png" for n in ("epsilon", "validity", "pointing"))):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_bytes(png)
    html = report.render_html(res, paths, base)
    assert html.startswith("<!DOCTYPE html>") and "data:image/png;base64" in html
    assert '<math xmlns="http://www.w3.org/1998/Math/MathML"' in html
    assert "MATH0END" not in html and "T_tilde" not in html
