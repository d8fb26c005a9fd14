"""How the audit's formulas and prose are shown: the paper's notation, the marked differences."""

from __future__ import annotations

import re
import unicodedata

import pytest

from dualspin.audit import errata, formulas


def _marked(printed: str, derived: str):
    p, d = formulas.parse(printed), formulas.parse(derived)
    mp, md = formulas.term_marks(p, d)
    terms = (formulas.terms(p), formulas.terms(d))
    return ({str(t) for i, t in enumerate(terms[0]) if i in mp},
            {str(t) for i, t in enumerate(terms[1]) if i in md})


def test_marks_exactly_the_differing_terms():
    # a term missing on the derived side, one with a flipped sign, one only derived has
    got = _marked("A*alpha_ddot + I_x*alpha_dot*omega_z + 2*D*sin(alpha)*omega_x + K_y*alpha",
                  "A*alpha_ddot - 2*D*sin(alpha)*omega_x + I_x*omega_x*omega_z + K_y*alpha")
    assert got == ({"I_x*alpha_dot*omega_z", "2*D*omega_x*sin(alpha)"},
                   {"I_x*omega_x*omega_z", "-2*D*omega_x*sin(alpha)"})


@pytest.mark.parametrize("printed, derived", [
    ("x*(a + b) + c*y", "a*x + b*x + c*y"),  # regrouped
    ("(I_x - I_z)*omega_y + A", "D*omega_y + A"),  # the derivation's D = I_x - I_z
    ("(I_x_bar - I_z_bar)*cos(alpha)**2", "D_bar - D_bar*sin(alpha)**2"),  # cos² = 1 - sin²
])
def test_equal_formulas_mark_nothing(printed, derived):
    assert _marked(printed, derived) == (set(), set())


def test_marked_terms_are_boxed_in_latex_and_outlined_in_mathml():
    p = formulas.parse("a*x + b*y + c*z")
    marks = formulas.term_marks(p, formulas.parse("a*x - b*y + c*z"))[0]
    tex = formulas.latex(p, marks)
    assert tex.count("\\boxed") == 1 and "\\boxed{+ b y}" in tex
    mml = formulas.mathml(p, display=True, marks=marks)
    assert mml.count('class="diff"') == 1
    assert re.search(r'<mrow class="diff"><mo>\+</mo><mrow><mi>b</mi>', mml)


@pytest.mark.parametrize("name, text, tex", [
    ("omega_x_bar", "ω̄<sub>x</sub>", "\\bar{\\omega}_{x}"),
    ("alpha_bar_p", "ᾱ′", "\\bar{\\alpha}'"),
    ("C_bar", "C̄", "\\bar{C}"),
    ("eps", "ε", "\\epsilon"),
    ("psi1", "ψ<sub>1</sub>", "\\psi_{1}"),
    ("wx_bar", "ω̄<sub>x</sub>", "\\bar{\\omega}_{x}"),
])
def test_one_notation_for_text_latex_and_mathml(name, text, tex):
    assert formulas.text_name(name) == unicodedata.normalize("NFC", text)
    assert formulas.latex(formulas.parse(name)) == tex
    mml = formulas.mathml(formulas.parse(name))
    letter = unicodedata.normalize("NFD", text)[0]  # without its accent
    assert f"&#{ord(letter)};" in mml or f">{letter}<" in mml


def test_prose_typesets_the_formulas_and_names_of_a_sentence():
    text = "in alpha_bar_p*omega_z_bar: Eq 8 scaled 1 - C_bar, Eq 16 0 (printed_eom_drift)"
    out = formulas.prose(text, math=lambda e: f"${formulas.latex(e)}$")
    assert out == ("in $\\bar{\\alpha}' \\bar{\\omega}_{z}$: Eq 8 scaled $1 - \\bar{C}$, "
                   "Eq 16 0 (printed\\_eom\\_drift)")
    assert formulas.prose("Eqs 7-11, printed - derived, d(T+V)/dt") == (
        "Eqs 7-11, printed - derived, d(T+V)/dt")  # prose, not formulas
    # prose parentheses stay: (Ix - Iz) is a group of the sentence, its inside a formula
    assert formulas.prose("e^2 (Ix - Iz) - 2", math=lambda e: "$F$") == "e^2 ($F$) - 2"


def _errata(checks):
    drift = {"t_end": 1.0, "method": "DOP853", "rtol": 1e-9,
             "printed": {"H_norm": 1e-5, "energy": 1e-5},
             "derived": {"H_norm": 1e-15, "energy": 1e-15}, "max_abs_diff_barred": {"wx_bar": 1e-3}}
    return errata.render_errata(checks, {"printed_eom_drift": drift, "ocr_fixes": [],
                                         "numeric_tie": {"max_rel_diff": 1e-15}},
                                {"numeric_tie": {"max_rel_diff": 1e-15}})


def test_errata_sets_printed_and_derived_as_formulas_outside_tables():
    long_expr = " + ".join(f"omega_x**{i}*alpha_dot*C_{i}" for i in range(1, 60))
    checks = [
        {"equation": "8", "status": "differs", "printed": "alpha_dot*omega_z + A*omega_y_p",
         "derived": "omega_x*omega_z + A*omega_y_p",
         "evidence": "in alpha_bar_p*omega_z_bar: Eq 8 scaled 1 - C_bar | d",
         "effect": "drift", "formulas": [{"name": "d(T+V)/dt", "expr": long_expr}]},
        {"equation": "7", "status": "confirmed", "printed": "A*x", "derived": "A*x",
         "evidence": "identical", "effect": "none"},
    ]
    md = _errata(checks)
    rows = [line for line in md.splitlines() if line.startswith("|")]
    assert not any("$" in r or "```" in r for r in rows)  # no formula in a table cell
    assert "| [8](#eq-8-differs) | ✗ **differs** | drift |" in md
    assert "### Eq 8: differs" in md
    section = md.split("### Eq 8: differs")[1]
    assert "\\boxed{+ \\dot{\\alpha} \\omega_{z}}" in section  # printed term marked
    assert "\\boxed{+ \\omega_{x} \\omega_{z}}" in section  # derived term marked
    assert "A \\omega'_{y} \\boxed" in section and section.count("\\boxed") == 2
    assert "$\\bar{\\alpha}' \\bar{\\omega}_{z}$" in section and "\\| d" in section
    assert "<details><summary>d(T+V)/dt (59 terms)</summary>" in section
    assert "C_{59}" in section and "…" not in md  # whole, folded, not shortened
    assert "alpha_bar_p" not in md and "omega_z_bar" not in md
    assert "<details><summary>Eq 7: confirmed</summary>" in md
