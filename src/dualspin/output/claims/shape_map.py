"""Figures 3 and 4: the perturbation map over the tip shape (the minimum near k2 = -0.25 and
the resonance ridge at gamma = 1)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

from dualspin.analysis.curves import ridge_at_resonance
from dualspin.analysis.sweep import nearest_minimum
from dualspin.output.claims.base import Claim, grid_spacing, quoted_resolution, template
from dualspin.verdict import Outcome, Verdict


# -- Fig 4: the local minimum near k2 = -0.25 ---------------------------------------------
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
        template=template("fig4_minimum"),
        check=_minimum_check(variant),
    )




# -- Fig 3: the resonance ridge -----------------------------------------------------------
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
        template=template("fig3_ridge"),
        check=_resonance_check(shape),
    )
