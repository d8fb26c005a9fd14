"""The equations: the audit's verdicts on Eqs 7-60 in groups, and Eq 63's tip inertias."""

from __future__ import annotations

from collections.abc import Callable, Mapping

from dualspin.output.claims.base import STATUS_VERDICT, Claim, template
from dualspin.verdict import Outcome, Verdict, worst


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
        template=template("equations"),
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
    template=template("eq63"),
    check=_tip_check,
)
