"""Figures 5-8 and Eqs 36-37: the closed form against the integration (the visual fit, the
overestimate of the omega_z variation, the frequency shifts)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from dualspin.analysis.validation import VISUAL_FRACTION, sampled_extremum_error
from dualspin.output.claims.base import Claim, finite, template
from dualspin.verdict import Outcome, Verdict, worst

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
        if not finite(err):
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
        template=template("fit"),
        check=_fit_check(variable),
    )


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
    if not finite(excess, tol) or abs(excess) <= tol:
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
    template=template("fig7"),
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
        if not finite(err, tol):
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
    template=template("eqs_36_37"),
    check=_frequency_check,
)
