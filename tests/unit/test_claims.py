"""The report's claims on small synthetic results: every verdict computed, every one can flip.

Each test builds result dicts / tables in memory (or small files), alters the numbers a claim
reads and checks that the verdict and the rendered sentence follow the data.
"""

from __future__ import annotations

import ast
import copy
import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dualspin.analysis import curves, validation
from dualspin.io import write_table
from dualspin.output import badges, report
from dualspin.output import claims as C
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
    words = {str(v) for v in Verdict}
    files = sorted(Path(C.__file__).parent.glob("*.py"))
    assert len(files) > 5  # the package's modules, not only its __init__
    nodes = [n for f in files for n in ast.walk(ast.parse(f.read_text()))]
    for node in nodes:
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
    r = curves.ridge_at_resonance(k2, gamma, rms, valid)
    assert r["at_crossing"] and r["crossings"] == [pytest.approx(0.5)]
    rms[0] = 1e12
    assert not curves.ridge_at_resonance(k2, gamma, rms, valid)["at_crossing"]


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
    err = validation.sampled_extremum_error(y)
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
            write_table(value, path)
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
    assert "\\tilde{T} \\omega_{s}\n```" in md  # the effect formula typeset, below the table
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
    assert not re.search(r"RAW\d+END", html) and "T_tilde" not in html


def _table_rows(md: str) -> list[str]:
    return [line for line in md.splitlines() if line.startswith("|")]


def _pngs(root: Path) -> None:
    png = bytes.fromhex("89504e470d0a1a0a")
    for rel in ("paper_figures/fig3.png", "paper_figures/fig4.png",
                *(f"paper_figures/fig{n}.png" for n in (5, 6, 7, 8)),
                *(f"results/figures/fig_{n}.png" for n in ("epsilon", "validity", "pointing",
                                                           "claims"))):
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_bytes(png)


def test_markdown_tables_hold_no_display_math(tmp_path):
    """GitHub renders $…$ in a cell, but not a display block: long formulas go below."""
    res = results()
    long_expr = " + ".join(f"omega_x**{i}*alpha_dot*C_{i}" for i in range(1, 40))
    next(c for c in res["checks"] if c["equation"] == "8")["formulas"].append(
        {"name": "d|H|^2/dt", "expr": long_expr})
    md = report.render_markdown(res, _write(res, tmp_path))
    rows = _table_rows(md)
    assert rows and not any("$$" in r or "```" in r or "aligned" in r for r in rows)
    for r in rows:  # every inline formula of a cell is closed within the cell
        for cell in re.split(r"(?<!\\)\|", r):
            assert cell.count("$") % 2 == 0, cell
    assert "C_{39}" in md and "<details><summary>d|H|^2/dt" in md  # folded below


def test_report_has_contents_and_numbered_captions(tmp_path):
    res = results()
    paths = _write(res, tmp_path)
    md = report.render_markdown(res, paths)
    assert "[TOC]" not in md and "**Contents**" in md
    assert "- [Equations: the errata](#equations-the-errata)" in md
    captions = re.findall(r"^\*Figure (\d+)\. ", md, re.M)
    assert captions == [str(n) for n in range(1, len(captions) + 1)] and len(captions) >= 9
    _pngs(tmp_path)
    html = report.render_html(res, paths, tmp_path / "results")
    assert '<div class="toc"><span class="toctitle">Contents</span>' in html
    assert html.count("<figcaption><strong>Figure ") == len(captions)


def test_badges_carry_the_verdict_word(tmp_path):
    res = results()
    paths = _write(res, tmp_path)
    rows = report.evaluate(C.claims_for(res), res, report.environment())
    md = report.render_markdown(res, paths)
    for r in rows:
        assert f"| {badges.BADGES[r.outcome.verdict].symbol} **{r.outcome.verdict}** |" in md
    _pngs(tmp_path)
    html = report.render_html(res, paths, tmp_path / "results")
    words = re.findall(r'<span class="badge"[^>]*><span[^>]*>.</span> ([^<]+)</span>', html)
    assert set(words) == {str(r.outcome.verdict) for r in rows} | {"differs", "incomplete"}
    # the word is text of the page (not only a colour): without tags it reads on its own
    text = re.sub(r"<[^>]+>", "", html)
    assert "✓ reproduced" in text and "⊘ not reproducible" in text


def test_errata_are_typeset_side_by_side_with_the_differing_term_marked(tmp_path):
    res = results()
    paths = _write(res, tmp_path)
    _pngs(tmp_path)
    html = report.render_html(res, paths, tmp_path / "results")
    errata = html.split('id="equations-the-errata"')[1].split("<h2")[0]
    assert "_bar" not in errata and not re.search(r"_p\*", errata)  # no raw identifiers
    pair = errata.split('<div class="pair">')[1]
    printed, derived = pair.split('<div class="side-title">derived</div>')
    # Eq 8 prints alpha_dot*omega_z for the derived omega_x*omega_z: that term is marked
    assert re.search(r'class="diff">.*<mo>.</mo></mover>.*&#969;.*<mi>z</mi>', printed)
    assert re.search(r'class="diff">.*&#969;.*<mi>x</mi>', derived)
    md = report.render_markdown(res, paths)
    section = md.split("### Eq 8: differs")[1].split("###")[0]
    assert "\\boxed{\\dot{\\alpha} \\omega_{z}}" in section
    assert "\\boxed{\\omega_{x} \\omega_{z}}" in section


def test_glance_rows_are_the_claims(tmp_path):
    from dualspin.output.figures import claims as fig_claims

    res = results()
    rows = report.evaluate(C.claims_for(res), res, report.environment())
    table = report.claims_table(rows)
    assert [t["key"] for t in table] == [r.claim.key for r in rows]
    assert [t["verdict"] for t in table] == [str(r.outcome.verdict) for r in rows]
    by = {t["key"]: t for t in table}
    assert by["fig4_printed"]["paper"] == -0.25 and by["fig4_printed"]["reproduced"] == -0.241
    assert by["fig4_printed"]["band"] == pytest.approx([-0.27, -0.23])
    assert by["eq63"]["reproduced"] == 1.35 and by["eq63"]["paper"] == 26.5
    info = fig_claims.fig_claims(json.loads(json.dumps(table)), tmp_path / "g.pdf",
                                 tmp_path / "g.png")
    assert info["rows"] == len(rows) and info["keys"] == [r.claim.key for r in rows]
    # the report refuses a claims table (glance figure) that is not its claims
    paths = _write(res, tmp_path)
    stale = [dict(t) for t in table]
    stale[0]["verdict"] = "reproduced" if stale[0]["verdict"] != "reproduced" else "differs"
    with pytest.raises(ValueError, match="claims table"):
        report.render_markdown(res, paths, stale)
    assert "The claims at a glance" not in report.render_markdown(res, paths, table)
    paths["claims_figure"] = str(tmp_path / "results" / "figures" / "fig_claims.png")
    md = report.render_markdown(res, paths, table)
    assert "![Figure 1](figures/fig_claims.png)" in md and "*Figure 1. The claims at a glance" in md
