"""Conclusions: the design tool's minima on k1 = 0, as the full equations judge them."""

from __future__ import annotations

from collections.abc import Mapping

from dualspin.output.claims.base import Claim
from dualspin.verdict import Outcome, Verdict


def _design_check(results: Mapping) -> Outcome:
    """The design tool's minima of the paper's measure on k1 = 0, as the full equations judge
    them: reproduced when one is confirmed, differs when every checked one is refuted."""
    d = results["design"]
    on_cut = [m for m in d["minima"]["rms_wx"] if m["search"] == "k1=0" and "full_equations" in m]
    rows = []
    for m in on_cut:
        fe = m["full_equations"]
        window = fe.get("window") or {}
        rows.append({"k2": m["k2"], "closed_form": m["closed_form"]["rms_wx"],
                     "full_equations": fe["rms_wx"],
                     "error": fe["closed_form_relative_error"]["rms_wx"],
                     "rise": m["basin"]["min_rise"], "verdict": fe["verdict"],
                     "reason": fe.get("reason", ""), "tau_end": window.get("tau_end"),
                     "dtau": window.get("dtau"), "resolution": fe.get("resolution")})
    words = {r["verdict"] for r in rows}
    flat = (d.get("flatness", {}).get("rms_wx", {}).get("k1=0") or {}).get("message")
    values = {"rows": rows, "tip": d["tip"], "radius": d["basin_radius"], "flat": flat,
              "design_points": [r for r in rows if r["verdict"] == Verdict.CONFIRMED]}
    if Verdict.CONFIRMED in words:
        return Outcome(Verdict.REPRODUCED, values)
    if words == {Verdict.REFUTED}:
        return Outcome(Verdict.DIFFERS, values)
    return Outcome(Verdict.INCONCLUSIVE, values)


DESIGN_CLAIM = Claim(
    key="design",
    statement="Conclusions: the closed form 'locates local minima of the perturbations in "
    "parameter space'; here the local minima of the paper's measure along k1 = 0 found with "
    "the closed form and checked with the full equations",
    paper="local minima of the perturbation as design points",
    reads=("design: minima.rms_wx (search k1=0: k2, closed_form, full_equations, basin)",),
    tolerance="a minimum is confirmed when the full equations' 5-point stencil spanning "
    "±0.05 in k2 holds it inside, by more than the measurement resolves, over the window of "
    "two periods of the slowest beat at 32 samples per fastest period, over twice that "
    "window and at half that step (resolution: what those two move the values); refuted "
    "when it is no minimum in one of them; no minimum is named where the closed form's "
    "objective is flat within its resolution (|derived − improved|). The full-equation "
    "measure is the same coefficients read off the integrated ω̄x",
    template=(
        "{% if flat %}{{ flat }}; {% endif %}"
        "{% for r in rows %}k2 = {{ r.k2 | fix(3) }}: closed form {{ r.closed_form | num }}, "
        "full equations {{ r.full_equations | num }} ({{ r.error | pct }}), {{ r.verdict }}"
        "{% if r.tau_end is not none %} (τ ≤ {{ r.tau_end | num }}, Δτ = {{ r.dtau | num }}"
        "{% if r.resolution is not none %}, resolution {{ r.resolution | num(2) }}{% endif %})"
        "{% endif %}{{ '; ' if not loop.last }}{% else %}no minimum on k1 = 0 was checked"
        "{% endfor %} ({{ tip.model }} tip, {{ tip.mass | num }} kg at {{ tip.density | num }} "
        "kg/m³)"
    ),
    check=_design_check,
)
