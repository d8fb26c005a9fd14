"""One rule each: local minima, level crossings, solution colours, strict JSON, formulas."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from dualspin.analysis import curves, sweep
from dualspin.io import to_json, write_json
from dualspin.output.figures import style
from dualspin.output.recording import series
from dualspin.output.solutions import SOLUTIONS

ROOT = Path(__file__).resolve().parents[2]


def test_local_minimum_rule_flat_bottom_counts_once():
    y = np.array([3.0, 1.0, 1.0, 2.0, 0.5, 0.5, 0.5, 4.0, np.nan, 0.0, 1.0])
    assert curves.local_minima(y) == [1, 4]  # first sample of each flat bottom; NaN excluded


def test_sweep_and_figures_use_the_same_minima():
    k2 = np.linspace(-1, 1, 21)
    rms = np.cos(5 * k2) + 0.1 * k2  # minima near k2 = +-0.63
    idx = [m["index"] for m in sweep.local_minima(k2, rms)]
    assert idx == curves.local_minima(rms)
    x, _ = curves.refine_minimum(k2, rms, idx[0])
    assert abs(x - k2[idx[0]]) <= (k2[1] - k2[0]) / 2


def test_level_crossings_interpolate_and_bracket():
    x = np.linspace(0, 1, 11)
    y = 1.5 - x
    assert curves.level_crossings(x, y, 1.0) == [pytest.approx(0.5)]
    assert curves.level_crossings(x, y + 0.04, 1.0) == [pytest.approx(0.54)]
    assert curves.bracketing_samples(x, 0.54) == (5, 6)
    assert curves.level_crossings(x, y, 5.0) == []


def test_recordings_use_the_figures_colours_and_labels():
    for name, sol in SOLUTIONS.items():
        kw = style.line_style(name)
        assert kw["color"] == sol.color and kw["label"] == sol.label
        rgb, label = series.colour(f"kbm_{name}" if name in style.KBM_VARIANTS else name, 0)
        assert tuple(rgb) == sol.rgb and label == sol.label
    assert SOLUTIONS["derived"].rgb == (0, 0x72, 0xB2)


def test_strict_json_nulls_carry_their_reason(tmp_path):
    text = to_json({"a": float("nan"), "b": [np.float64(1.5), np.inf], "c": np.arange(2)})
    data = json.loads(text)  # parses under the strict grammar
    assert "NaN" not in text and "Infinity" not in text
    assert data["a"] is None and data["b"] == [1.5, None] and data["c"] == [0, 1]
    assert set(data["non_finite"]) == {"/a", "/b/1"}
    with pytest.raises(ValueError, match="/0"):
        to_json([float("nan")])
    write_json({"x": 1.0}, tmp_path / "x.json")
    assert json.loads((tmp_path / "x.json").read_text()) == {"x": 1.0}


def test_nan_flag_is_not_valid():
    import pandas as pd

    from dualspin.errors import ParameterError

    with pytest.raises(ParameterError, match="flags"):
        style.flag_strings(pd.DataFrame({"flags": ["", None]}))


def test_formulas_typeset_whole_expressions():
    from dualspin.audit import formulas

    text = "T_tilde*omega_s + alpha_dot*omega_y*omega_z*(-A + C) + omega_x_bar_p*gamma**2"
    tex = formulas.markdown_math(text)
    assert tex.startswith("$") and tex.endswith("$") and "*" not in tex
    assert "\\tilde{T}" in tex and "\\dot{\\alpha}" in tex and "\\bar{\\omega}'_{x}" in tex
    mml = formulas.mathml(formulas.parse(text))
    assert mml.count("<math") == 1 and mml.endswith("</math>") and "<mover" in mml
    assert "&#947;" in mml  # gamma is a symbol, not the Gamma function
    assert formulas.markdown_math("x + (f_x/e) A0") == "`x + (f_x/e) A0`"  # not one expression


def test_errata_columns_are_typeset_and_whole():
    from dualspin.audit import errata

    long_expr = " + ".join(f"omega_x**{i}*alpha_dot*C_{i}" for i in range(1, 60))
    checks = [{"equation": "8", "status": "differs", "printed": long_expr,
               "derived": "alpha_dot*omega_z", "evidence": "a*b_c | d",
               "effect": "drift", "formulas": [{"name": "d(T+V)/dt", "expr": long_expr}]}]
    drift = {"t_end": 1.0, "method": "DOP853", "rtol": 1e-9,
             "printed": {"H_norm": 1e-5, "energy": 1e-5}, "derived": {"H_norm": 1e-15,
                                                                     "energy": 1e-15},
             "max_abs_diff_barred": {"wx_bar": 1e-3}}
    md = errata.render_errata(checks, {"printed_eom_drift": drift, "numeric_tie":
                                       {"max_rel_diff": 1e-15}, "ocr_fixes": []},
                              {"numeric_tie": {"max_rel_diff": 1e-15}})
    row = next(line for line in md.splitlines() if line.startswith("| [8]"))
    assert "$" not in row  # formulas are set below the table, whole and typeset
    section = md.split("### Eq 8: differs")[1]
    assert "…" not in section and section.count("```math") == 3  # printed, derived, effect's
    assert "C_{59}" in section and "\\dot{\\alpha}" in section and "$a b_{c}$ \\| d" in section


def test_every_registered_result_is_an_output_of_its_rule():
    """RESULTS names each file's rule: that rule must declare the file among its outputs."""
    import re

    from dualspin.output.results import RESULTS

    text = "".join(p.read_text() for p in sorted((ROOT / "workflow/rules").glob("*.smk")))
    blocks = dict(re.findall(r"^rule (\w+):\n(.*?)(?=^rule |\Z)", text, re.S | re.M))
    for name, (rule, path) in RESULTS.items():
        assert rule in blocks, f"{name}: no rule {rule!r}"
        outputs = re.findall(r'"([^"]+)"', blocks[rule].split("output:", 1)[1].split("log:", 1)[0])
        patterns = [re.sub(r"\\\{\w+\\\}", "[^/]+", re.escape(o)) for o in outputs]
        file = path.replace("<case>", "paper_eq63").replace("<spec>", "paper_craft")
        assert any(re.fullmatch(q, file) for q in patterns), f"{name}: {file} not made by {rule}"
