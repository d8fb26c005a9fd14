"""The paper's checkable claims as data: statement, the results read, the check, the sentence.

Each :class:`Claim` quotes or paraphrases the paper (with its Eq / Fig number), names the
result files and columns it reads (:data:`dualspin.output.results.RESULTS` maps each name to
its rule and file), and
computes an :class:`~dualspin.verdict.Outcome` from those numbers with a tolerance that
follows from the method (said in ``tolerance``). Its ``template`` (Jinja2) turns the outcome's
values into the report's sentence. Nothing here is a verdict, a status or a result typed in:
a test feeds every claim altered results and sees its verdict flip.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from decimal import Decimal

import numpy as np

from dualspin.analysis import curves, peer
from dualspin.analysis import maneuver as mv
from dualspin.analysis.validation import VISUAL_FRACTION
from dualspin.verdict import Outcome, Verdict, worst

STATUS_VERDICT = {
    Verdict.CONFIRMED: Verdict.REPRODUCED,
    Verdict.DIFFERS: Verdict.DIFFERS,
    Verdict.INCOMPLETE: Verdict.DIFFERS,
    Verdict.NOT_CHECKABLE: Verdict.INCONCLUSIVE,
}


@dataclass(frozen=True)
class Claim:
    """One checkable statement of the paper."""

    key: str
    statement: str  # the paper's words (quoted or paraphrased) with the Eq / Fig number
    paper: str  # what the paper gives, short
    reads: tuple[str, ...]  # "<result name>: <column or key>", names from RESULTS
    tolerance: str  # how the tolerance of the check follows from the method
    template: str  # Jinja2 sentence over the outcome's values
    check: Callable[[Mapping], Outcome]
    case: str | None = None  # fills <case> in the RESULTS file names it reads

    @property
    def results_read(self) -> list[str]:
        """Names (keys of RESULTS) of the results the claim reads, in order, no repeats."""
        return list(dict.fromkeys(r.split(":")[0] for r in self.reads))


def _finite(*xs) -> bool:
    return all(x is not None and math.isfinite(float(x)) for x in xs)


# -- Eqs 7-60: the symbolic audit ---------------------------------------------------------
def equation_range(label: str) -> tuple[int, int]:
    """'7-11' -> (7, 11); '26' -> (26, 26)."""
    lo, _, hi = label.partition("-")
    return int(lo), int(hi or lo)


def _first(eq) -> int:
    return equation_range(str(eq))[0]


def _equation_check(eqs: str) -> Callable[[Mapping], Outcome]:
    lo, hi = equation_range(eqs)

    def check(results: Mapping) -> Outcome:
        sub = [c for c in results["checks"] if lo <= _first(c["equation"]) <= hi]
        bad = [c for c in sub if c["status"] != Verdict.CONFIRMED]
        verdict = (worst(STATUS_VERDICT[Verdict(c["status"])] for c in sub) if sub
                   else Verdict.INCONCLUSIVE)  # nothing checked: nothing to say
        return Outcome(verdict, {"n": len(sub), "n_confirmed": len(sub) - len(bad), "bad": bad})

    return check


EQUATION_GROUPS = (  # (equations, what the paper derives there)
    ("7-11", "the equations of motion by Lagrange's equations"),
    ("15-21", "the nondimensional equations of motion (Eq 14 applied to Eqs 7-11)"),
    ("22-34", "the unperturbed solution and the first-order KBM ansatz"),
    ("35-37", "the long-term variations (frequency shifts and amplitudes)"),
    ("38-60", "the short-term variations (forms and coefficients)"),
)


def equation_claim(eqs: str, what: str) -> Claim:
    return Claim(
        key=f"eqs_{eqs}",
        statement=f"Eqs {eqs}: {what}",
        paper="as printed",
        reads=("checks: equation, status",),
        tolerance="exact: printed - derived must simplify to zero (sympy)",
        template=(
            "{% if n %}{{ n_confirmed }} of {{ n }} confirmed"
            "{% for c in bad %}; Eq {{ c.equation }} {{ c.status }}{% endfor %}"
            "{% else %}no equation of this range was checked{% endif %}"
        ),
        check=_equation_check(eqs),
    )


def group_of(equation) -> str | None:
    """The EQUATION_GROUPS range an audited equation belongs to (None if none)."""
    n = _first(equation)
    for eqs, _ in EQUATION_GROUPS:
        lo, hi = equation_range(eqs)
        if lo <= n <= hi:
            return eqs
    return None


# -- Eq 63: the tip inertias --------------------------------------------------------------
def _tip_check(results: Mapping) -> Outcome:
    tip = results["tip_inertia"]
    models = tip["models"]
    ok = any(m["reproduces_eq63"] for m in models)
    box = next((m for m in models if m["model"] == "box"), models[0])
    values = {"paper": tip["paper"], "models": models, "ref": box,
              "ratios": all(m["ratios_consistent"] for m in models)}
    return Outcome(Verdict.REPRODUCED if ok else Verdict.NOT_REPRODUCIBLE, values)


TIP_CLAIM = Claim(
    key="eq63",
    statement="Eq 63: k1 = 0, k2 = -0.25 with the tip mass and density of Eq 62 give the tip "
    "inertias Ix, Iy, Iz",
    paper="Eq 63's inertias",
    reads=("tip_inertia: paper.inertia, models[].inertia, models[].reproduces_eq63",),
    tolerance="the paper prints three significant digits: agreement within half a unit of "
    "the third digit (relative 5e-3, dualspin.model.shapes.eq63_check)",
    template=(
        "paper ({{ paper.inertia | join(', ') }}) kg m²; "
        "{% for m in models %}{{ m.model }}: ({{ m.inertia | map('num', 4) | join(', ') }}) kg m², "
        "×{{ m.ratio_paper_over_model | num }}{{ '; ' if not loop.last }}{% endfor %}. "
        "Ratios Ix:Iy:Iz {{ 'agree' if ratios else 'do not agree' }}; the magnitude needs "
        "m ≈ {{ ref.mass_for_eq63_kg | num }} kg at {{ paper.density | num }} kg/m³ or "
        "ρ ≈ {{ ref.density_for_eq63_kg_m3 | num }} kg/m³ at {{ paper.mass | num }} kg "
        "({{ ref.model }})."
    ),
    check=_tip_check,
)


# -- Fig 4: the local minimum near k2 = -0.25 ---------------------------------------------
def quoted_resolution(value: float) -> float:
    """One unit in the last printed decimal of a value the paper quotes (-0.25 -> 0.01)."""
    return float(Decimal(1).scaleb(Decimal(str(value)).normalize().as_tuple().exponent))


def grid_spacing(x) -> float:
    """Largest spacing of a sampled axis."""
    return float(np.max(np.diff(np.unique(np.asarray(x, dtype=float)))))


def nearest_minimum(minimum: dict, shape: str, variant: str) -> dict | None:
    ms = [m for m in minimum["minima"] if m["shape"] == shape and m["variant"] == variant]
    target = minimum["paper"]["k2"]
    return min(ms, key=lambda m: abs(m["k2"] - target)) if ms else None


def _minimum_check(variant: str) -> Callable[[Mapping], Outcome]:
    def check(results: Mapping) -> Outcome:
        shape = results["config"]["figures"]["shape_model"]
        minimum, cut = results["minimum"], results["cut"]
        target = minimum["paper"]["k2"]
        h = grid_spacing(cut.k2[cut.shape_model == shape])
        tol = quoted_resolution(target) + h
        m = nearest_minimum(minimum, shape, variant)
        values = {"shape": shape, "variant": variant, "target": target, "h": h, "tol": tol,
                  "m": m, "all": [x for x in minimum["minima"] if x["variant"] == variant]}
        if m is None:
            return Outcome(Verdict.DIFFERS, values)
        values["distance"] = abs(m["k2"] - target)
        return Outcome(Verdict.REPRODUCED if values["distance"] <= tol else Verdict.DIFFERS,
                       values)

    return check


def minimum_claim(variant: str, how: str) -> Claim:
    return Claim(
        key=f"fig4_{variant}",
        statement="Fig 4: 'a local minimum in the perturbation amplitude around k2 = -0.25' "
        f"(rms of the ω̄x coefficients along k1 = 0), {how}",
        paper="local minimum around k2 = -0.25",
        reads=("minimum: paper.k2, minima[].k2 (parabola-refined)", "cut: k2"),
        tolerance="one unit in the last decimal the paper quotes plus the cut's grid spacing "
        "(the parabola through three samples places the minimum within one spacing)",
        template=(
            "{% if m %}nearest local minimum ({{ shape }}) at k2 = {{ m.k2 | fix(3) }}, "
            "{{ distance | fix(3) }} from {{ target }} (tolerance {{ tol | num }}), "
            "I = ({{ m.inertia | map('num') | join(', ') }}) kg m², γ = {{ m.gamma | fix(3) }}"
            "{% else %}no interior local minimum on the cut ({{ shape }}){% endif %}"
            "{% set others = all | rejectattr('shape', 'equalto', shape) | list %}"
            "{% for o in others %}; {{ o.shape }}: k2 = {{ o.k2 | fix(3) }}{% endfor %}"
        ),
        check=_minimum_check(variant),
    )


# -- Fig 3: the resonance ridge -----------------------------------------------------------
def ridge_at_resonance(k2, gamma, rms, valid) -> dict:
    """Where rms(k2) peaks and whether that is at a gamma = 1 crossing.

    The peak is at the resonance if no valid sample lies strictly between the largest valid
    rms sample and a crossing of gamma = 1 (so masked points around the singularity and the
    sample spacing are both allowed for).
    """
    order = np.argsort(k2)
    k2, gamma, rms, valid = (np.asarray(a)[order] for a in (k2, gamma, rms, valid))
    crossings = curves.level_crossings(k2, gamma, 1.0)
    good = valid & np.isfinite(rms)
    if not good.any():
        return {"crossings": crossings, "peak": None, "at_crossing": False}
    j = int(np.flatnonzero(good)[np.argmax(rms[good])])
    peak = {"k2": float(k2[j]), "gamma": float(gamma[j]), "rms": float(rms[j])}
    at = False
    for x in crossings:
        lo, hi = sorted((k2[j], x))
        between = good & (k2 > lo) & (k2 < hi)
        at = at or not between.any()
    return {"crossings": crossings, "peak": peak, "at_crossing": at}


def _resonance_check(shape: str) -> Callable[[Mapping], Outcome]:
    def check(results: Mapping) -> Outcome:
        variant = results["config"]["figures"]["variant"]
        cut = results["cut"]
        g = cut[(cut.shape_model == shape) & (cut.variant == variant)]
        r = ridge_at_resonance(g.k2.to_numpy(float), g.gamma.to_numpy(float),
                               g.rms_wx.to_numpy(float), (g["flags"] == "").to_numpy())
        r |= {"shape": shape, "variant": variant,
              "gamma_range": [float(g.gamma.min()), float(g.gamma.max())]}
        if not r["crossings"] or r["peak"] is None:
            return Outcome(Verdict.INCONCLUSIVE, r)
        return Outcome(Verdict.REPRODUCED if r["at_crossing"] else Verdict.DIFFERS, r)

    return check


def resonance_claim(shape: str) -> Claim:
    return Claim(
        key=f"fig3_{shape}",
        statement="Fig 3: 'the region of large perturbation corresponds to a resonance between "
        f"the torsional vibration of the beam and the precession' (γ = 1), shape model {shape}",
        paper="resonance ridge at γ = 1",
        reads=("cut: k2, gamma, rms_wx, flags",),
        tolerance="none beyond the sampling: the largest rms sample must have no valid sample "
        "between it and an interpolated γ = 1 crossing",
        template=(
            "{% if crossings %}γ = 1 at k2 = {{ crossings | map('fix', 3) | join(', ') }}"
            "{% else %}no γ = 1 crossing on the cut (γ ∈ [{{ gamma_range[0] | fix(3) }}, "
            "{{ gamma_range[1] | fix(3) }}]){% endif %}"
            "{% if peak %}; largest rms at k2 = {{ peak.k2 | fix(3) }} "
            "(γ = {{ peak.gamma | fix(3) }})"
            "{% if crossings %}{{ ', next to the crossing' if at_crossing "
            "else ', away from every crossing' }}{% endif %}{% endif %}"
        ),
        check=_resonance_check(shape),
    )


# -- Figs 5-8: the closed form against the integration ------------------------------------
FIT_VARIABLES = {"wx_bar": ("Fig 5", "ω̄x"), "wy_bar": ("Fig 6", "ω̄y"),
                 "alpha_bar": ("Fig 8", "ᾱ")}


def _fit_check(variable: str) -> Callable[[Mapping], Outcome]:
    def check(results: Mapping) -> Outcome:
        g = results["fit"][results["fit"].variable == variable].set_index("solution")
        rows = [{"solution": s, "err": float(r.max_err_rel_amplitude),
                 "tau_visual": float(r.tau_visual)} for s, r in g.iterrows()]
        err = float(g.loc["printed", "max_err_rel_amplitude"])
        values = {"rows": rows, "limit": VISUAL_FRACTION, "err": err,
                  "tau_end": float(results["comparison"].tau.max())}
        if not _finite(err):
            return Outcome(Verdict.INCONCLUSIVE, values)
        return Outcome(Verdict.REPRODUCED if err < VISUAL_FRACTION else Verdict.DIFFERS, values)

    return check


def fit_claim(variable: str) -> Claim:
    fig, sym = FIT_VARIABLES[variable]
    return Claim(
        key=f"fit_{variable}",
        statement=f"{fig} ({sym}): 'Figures 5, 6 and 8 all apparently show that the "
        "perturbation solution gives an exact fit'",
        paper="visually exact fit",
        reads=(f"fit: max_err_rel_amplitude, tau_visual (variable {variable})", "comparison: tau"),
        tolerance="visual: an error below VISUAL_FRACTION of the amplitude is invisible at "
        "column width (dualspin.analysis.validation)",
        template=(
            "max error / amplitude over τ ∈ [0, {{ tau_end | num }}]: "
            "{% for r in rows %}{{ r.solution }} {{ r.err | pct }}{{ ', ' if not loop.last }}"
            "{% endfor %}; below {{ limit | pct }} for "
            "{% for r in rows if r.solution != 'unperturbed' %}{{ r.solution }} τ ≤ "
            "{{ r.tau_visual | num }}{{ ', ' if not loop.last }}{% endfor %}"
        ),
        check=_fit_check(variable),
    )


def sampled_extremum_error(y) -> float:
    """Bound on how far the extrema of samples y fall inside the curve's: ``|y''| h**2 / 8``
    per extremum, with ``y'' h**2`` the largest second difference (so both extrema: / 4)."""
    y = np.asarray(y, dtype=float)
    return float(np.max(np.abs(np.diff(y, 2)))) / (2 * 2)


def _overestimate_check(results: Mapping) -> Outcome:
    pc = results["comparison"]
    fit = results["fit"]
    g = fit[fit.variable == "wz_bar"].set_index("solution")
    num = pc.wz_bar_numerical.to_numpy(float)
    ptp_num = float(np.ptp(num))
    rows = [{"solution": s, "excess": float(r.peak_to_peak / r.peak_to_peak_numerical - 1)}
            for s, r in g.iterrows() if s != "unperturbed"]
    excess = float(g.loc["printed", "peak_to_peak"] / g.loc["printed", "peak_to_peak_numerical"]
                   - 1)
    tol = (sampled_extremum_error(num)
           + sampled_extremum_error(pc.wz_bar_printed.to_numpy(float))) / ptp_num
    values = {"rows": rows, "excess": excess, "tol": tol}
    if not _finite(excess, tol) or abs(excess) <= tol:
        return Outcome(Verdict.INCONCLUSIVE, values)
    return Outcome(Verdict.REPRODUCED if excess > 0 else Verdict.DIFFERS, values)


OVERESTIMATE_CLAIM = Claim(
    key="fig7",
    statement="Fig 7 (ω̄z): 'the perturbation solution actually slightly overestimates the "
    "variation from the rigid-body solution'",
    paper="overestimate",
    reads=("fit: peak_to_peak, peak_to_peak_numerical (variable wz_bar)",
           "comparison: wz_bar_numerical, wz_bar_printed"),
    tolerance="the sampling error of a peak-to-peak: each sampled extremum lies within "
    "|y''| dτ²/8 of the true one, taken from the largest second difference of both series",
    template=(
        "peak-to-peak of KBM against numerical: {% for r in rows %}{{ r.solution }} "
        "{{ r.excess | signed_pct }}{{ ', ' if not loop.last }}{% endfor %} "
        "(sampling resolution ±{{ tol | pct }})"
    ),
    check=_overestimate_check,
)


# -- Eqs 36-37: the frequency shifts -------------------------------------------------------
FREQUENCIES = {"precession": "xi1", "torsion": "psi1"}  # frequency column -> Eq 36/37 symbol


def _frequency_check(results: Mapping) -> Outcome:
    f = results["frequencies"].set_index("solution")
    eps = float(f.epsilon.iloc[0])
    resolution = eps / float(f.fit_window.iloc[0])
    rows, verdicts = [], []
    for freq, sym in FREQUENCIES.items():
        err = abs(float(f.loc["printed", freq] - f.loc["numerical", freq]))
        second = (abs(float(f.loc["improved", freq] - f.loc["derived", freq]))
                  if {"improved", "derived"} <= set(f.index) else float("nan"))
        tol = second + resolution
        rows.append({"frequency": freq, "symbol": sym, "numerical": float(f.loc["numerical", sym]),
                     "printed": float(f.loc["printed", sym]), "err": err, "tol": tol})
        if not _finite(err, tol):
            verdicts.append(Verdict.INCONCLUSIVE)
        else:
            verdicts.append(Verdict.REPRODUCED if err <= tol else Verdict.DIFFERS)
    return Outcome(worst(verdicts), {"rows": rows, "resolution": resolution})


FREQUENCY_CLAIM = Claim(
    key="eqs_36_37",
    statement="Eqs 36-37: 'the frequencies of the unperturbed equations are altered' to "
    "1 + εξ1 (precession) and γ + εψ1 (torsion)",
    paper="ξ1, ψ1 of Eqs 36-37",
    reads=("frequencies: precession, torsion, xi1, psi1, epsilon, fit_window",),
    tolerance="a first-order frequency is right to O(ε²): allowed is the size of the "
    "higher-order terms, |improved - derived| (the improved variant uses the exact linearised "
    "frequencies), plus the fit's resolution ε / (fitted τ span), the shift an unmodelled "
    "O(ε) harmonic can give a least-squares frequency",
    template=(
        "{% for r in rows %}{{ r.symbol }}: fitted to the integration {{ r.numerical | num(4) }}, "
        "Eq {{ '36' if r.symbol == 'xi1' else '37' }} {{ r.printed | num(4) }} "
        "(frequency error {{ r.err | num(2) }}, tolerance {{ r.tol | num(2) }})"
        "{{ '; ' if not loop.last }}{% endfor %}"
    ),
    check=_frequency_check,
)


# -- Conclusions: a design tool for pointing ------------------------------------------------
def _pointing_check(results: Mapping) -> Outcome:
    info = results["pointing_design"]
    m = info["minimum"]
    lo, hi = info["k2_range"]
    edge = m["k2"] in (lo, hi)
    num = results["numerical_map"]
    if "shape_model" in num:
        num = num[num.shape_model == info["shape_model"]]
    trust = float(results["validity"]["trust"])
    col = f"err_{info['variant']}"
    k1_gap = (num.k1 - m["k1"]).abs()
    on_cut = num[k1_gap == k1_gap.min()] if len(num) else num
    values = {"m": m, "edge": edge, "range": [lo, hi], "trust": trust,
              "rigid": info["theta_rigid_deg"], "local": info["local_minima_k2"],
              "variant": info["variant"], "covered": False}
    if len(on_cut):
        j = int(np.argmin(np.abs(on_cut.k2.to_numpy(float) - m["k2"])))
        near = on_cut.iloc[j]
        h1, h2 = (grid_spacing(num[k]) if num[k].nunique() > 1 else math.inf
                  for k in ("k1", "k2"))
        values |= {"near": {"k1": float(near.k1), "k2": float(near.k2), "err": float(near[col])},
                   "covered": (abs(float(near.k2) - m["k2"]) <= h2
                               and abs(float(near.k1) - m["k1"]) <= h1 and _finite(near[col]))}
    valid = values["covered"] and values["near"]["err"] < trust
    values["valid"] = valid
    return Outcome(Verdict.REPRODUCED if valid and not edge else Verdict.INCONCLUSIVE, values)


POINTING_CLAIM = Claim(
    key="pointing",
    statement="Conclusions: the closed form can 'locate local minima of the perturbations in "
    "parameter space, a design tool' for accurate pointing; here the least peak nutation along "
    "k1 = 0",
    paper="a minimum of the perturbation as a design point",
    reads=("pointing_design: minimum, k2_range, local_minima_k2, theta_rigid_deg",
           "numerical_map: k1, k2, err_<variant>", "validity: trust"),
    tolerance="decided only where the validity map (the full equations against the closed "
    "form) has a point within one map spacing whose error is below the map's trust level; a "
    "least value on the edge of the grid is not a minimum",
    template=(
        "least peak nutation of the closed form ({{ variant }}) along k1 = {{ m.k1 | num }}: "
        "k2 = {{ m.k2 | fix(3) }}, {{ m.peak_nutation_deg | fix(4) }}° (rigid tip "
        "{{ rigid | fix(4) }}°); {{ 'on the edge of the grid' if edge else 'inside the grid' }} "
        "k2 ∈ [{{ range[0] | num }}, {{ range[1] | num }}]"
        "{% if local %}, interior local minima at k2 = {{ local | map('fix', 3) | join(', ') }}"
        "{% else %}, no interior local minimum{% endif %}; "
        "{% if covered %}the validity map's nearest point (k1, k2) = ({{ near.k1 | num }}, "
        "{{ near.k2 | num }}) has error {{ near.err | pct }} {{ '<' if valid else '≥' }} "
        "{{ trust | pct }}{% else %}the validity map does not cover it{% endif %}"
    ),
    check=_pointing_check,
)


# -- Beyond the paper: the same craft in Basilisk ------------------------------------------
def _peer_check(case: str) -> Callable[[Mapping], Outcome]:
    def check(results: Mapping) -> Outcome:
        s = results["peer"][case]
        values = {k: s.get(k) for k in ("max_rate_diff", "peer_error", "own_error", "target",
                                        "method", "setting")}
        values["case"] = case
        values["drift"] = s["drift"]
        numbers = [values[k] for k in ("max_rate_diff", "peer_error", "own_error", "target")]
        if not _finite(*numbers):
            return Outcome(Verdict.INCONCLUSIVE, values)
        return Outcome(Verdict(peer.verdict(*(float(x) for x in numbers))), values)

    return check


# -- Beyond the paper: rotor torque and beam damping (dualspin.analysis.maneuver) ----------
def _maneuver_check(result: str, verdict: Callable[[list], dict]) -> Callable[[Mapping], Outcome]:
    def check(results: Mapping) -> Outcome:
        rows = results[result]
        v = verdict(rows)
        return Outcome(Verdict(v["verdict"]), {**v, "rows": rows, "deg": math.degrees(1)})

    return check


def peer_claim(case: str) -> Claim:
    """dualspin's full equations against Basilisk for one case (computed by
    :func:`dualspin.analysis.peer.verdict`)."""
    return Claim(
        key=f"peer_{case}",
        statement=f"{case}: dualspin's full equations agree with the multibody engine "
        "Basilisk (hub + spinning bodies) in the rates",
        paper="(beyond the paper)",
        reads=("peer: max_rate_diff, peer_error, own_error, target, drift",),
        tolerance="agreement within peer.target when both codes are converged below it "
        "(Basilisk: its last refinement change; dualspin: its change at rtol/100); a larger "
        "difference counts only when resolved, above 3 x both codes' errors together",
        template=(
            "max |Δω| {{ max_rate_diff | num(2) }} rad/s (target {{ target | num }}); Basilisk "
            "{{ method }} at {{ setting | num }}, last refinement change {{ peer_error | num(2) }}"
            "; dualspin's own error {{ own_error | num(2) }}; drift of |H|: Basilisk "
            "{{ drift.basilisk.H_norm | num(2) }}, dualspin {{ drift.dualspin.H_norm | num(2) }}"
        ),
        check=_peer_check(case),
        case=case,
    )


def peer_claims(results: Mapping) -> list[Claim]:
    """One claim per case compared with Basilisk (none when the peer check did not run)."""
    return [peer_claim(c) for c in results.get("peer", {})]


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


MANEUVER_CLAIMS = (
    Claim(
        key="spinup_flexible_vs_rigid",
        statement="Beyond the paper: " + mv.STATEMENTS["spinup_flexible_vs_rigid"],
        paper="(not in the paper: its rotor is free)",
        reads=("maneuver_spin_up: torque, theta_full, theta_rigid",),
        tolerance="2 %, the paper's own criterion for closed form against integration",
        template=("rms nutation after the spin-up{% for r in rows %}, {{ (r.theta_full * deg) "
                  "| fix(4) }}° at {{ r.torque | num }} N m{% endfor %}; rigid "
                  "{{ (rows[0].theta_rigid * deg) | fix(4) }}°; largest difference "
                  "{{ max_relative_difference | pct }}"),
        check=_maneuver_check("maneuver_spin_up", mv.verdict_flexible_vs_rigid),
    ),
    Claim(
        key="averaged_vs_full",
        statement="Beyond the paper: " + mv.STATEMENTS["averaged_vs_full"],
        paper="(not in the paper)",
        reads=("maneuver_spin_up: torque, energy_error, theta_error",),
        tolerance="2 % at the smallest torque; the error must not grow as the torque falls",
        template=("relative error of the final nutation energy{% for r in rows %}, "
                  "{{ r.energy_error | num(2) }} at {{ r.torque | num }} N m{% endfor %}; of the "
                  "angle at the smallest torque {{ theta_error_at_smallest_torque | pct }}; "
                  "{{ 'falls' if error_falls_with_torque else 'does not fall' }} with the torque"),
        check=_maneuver_check("maneuver_spin_up", mv.verdict_averaged_vs_full),
    ),
    Claim(
        key="energy_sink",
        statement="Beyond the paper: " + mv.STATEMENTS["energy_sink"],
        paper="(not in the paper: no dissipation)",
        reads=("maneuver_energy_sink: craft, zeta, time_constant_slow, time_constant_full, "
               "grows_slow, grows_full, platform_rate, H_over_A",),
        tolerance="5 % on the time constant (averaging neglects O(zeta) corrections); the "
                  "sign from both the average and the full equations",
        template=("time constants of the nutation energy, averaged vs full{% for r in rows %}; "
                  "{{ r.craft }} zeta {{ r.zeta | num }}: {{ r.time_constant_slow | num(4) }} s "
                  "vs {{ r.time_constant_full | num(4) }} s ({{ 'grows' if r.grows_full else "
                  "'decays' }}){% endfor %}; largest error {{ max_time_constant_error | pct }}"),
        check=_maneuver_check("maneuver_energy_sink", mv.verdict_energy_sink),
    ),
    Claim(
        key="resonance_passage",
        statement="Beyond the paper: " + mv.STATEMENTS["resonance_passage"],
        paper="(not in the paper: gamma is fixed)",
        reads=("maneuver_resonance: torque, sweep_rate, nutation_share, landau_zener_share, "
               "theta_full, theta_rigid, free_torsion_amplitude, gap, torsion_frequency",),
        tolerance="the estimate's own neglected order, the least frequency gap over the "
                  "torsion frequency",
        template=("nutation-like share of the action{% for r in rows %}, "
                  "{{ r.nutation_share | num(2) }} (Landau-Zener {{ r.landau_zener_share | "
                  "num(2) }}) at {{ r.torque | num }} N m{% endfor %}; nutation left "
                  "{{ (rows[0].theta_full * deg) | fix(3) }}°-{{ (rows[-1].theta_full * deg) | "
                  "fix(3) }}° against the rigid craft's "
                  "{{ (rows[0].theta_rigid * deg) | fix(3) }}°, "
                  "free torsion {{ (rows[0].free_torsion_amplitude * deg) | fix(2) }}°-"
                  "{{ (rows[-1].free_torsion_amplitude * deg) | fix(2) }}°"),
        check=_maneuver_check("maneuver_resonance", mv.verdict_resonance),
    ),
)


def claims_for(results: Mapping) -> list[Claim]:
    """The claims the given results can address, in the report's order."""
    shapes = sorted(results["cut"].shape_model.unique())
    return [
        *(equation_claim(eqs, what) for eqs, what in EQUATION_GROUPS),
        TIP_CLAIM,
        minimum_claim("printed", "with the printed coefficients (as the authors computed)"),
        minimum_claim("derived", "with the derived (corrected) coefficients"),
        *(resonance_claim(s) for s in shapes),
        *(fit_claim(v) for v in FIT_VARIABLES),
        OVERESTIMATE_CLAIM,
        FREQUENCY_CLAIM,
        POINTING_CLAIM,
        *(c for c in MANEUVER_CLAIMS if all(r in results for r in c.results_read)),
        *((DESIGN_CLAIM,) if "design" in results else ()),
    ]
