"""The audit of the paper: derivation verdicts, their numerical effect, and the errata table.

Ties the numerical code to the symbolic derivation: :func:`eom_audit` fails (raises
:class:`~dualspin.errors.ValidationFailed`) when :mod:`dualspin.model.eom` disagrees with the
lambdified Lagrangian derivation at random states, and :func:`kbm_audit` does the same for
:mod:`dualspin.kbm` against the symbolic KBM coefficients.
"""

from __future__ import annotations

import html

import numpy as np

from dualspin.audit import derivation, formulas
from dualspin.errors import ValidationFailed
from dualspin.model import eom
from dualspin.model.parameters import Case
from dualspin.verdict import EQUATION_VERDICTS, Verdict

TIE_TOLERANCE = 1e-10  # relative; both sides are exact formulas evaluated in double precision
STATUSES = EQUATION_VERDICTS


def _random_eom_points(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        A = rng.uniform(300, 900)
        p = eom.Params(
            A,
            rng.uniform(0.5, 1.9) * A,
            rng.uniform(50, 300),
            rng.uniform(50, 900),
            rng.uniform(1, 40),
            rng.uniform(1, 40),
            rng.uniform(1, 40),
            rng.uniform(-1, 1),
        )
        y = rng.normal(size=6) * [0.2, 0.2, 0.2, 50.0, 0.3, 1.0]
        yield p, y


def eom_tie(n: int = 50, seed: int = 7) -> float:
    """Max relative difference of eom.mass_matrix/forcing/rhs/H/energy from the derivation."""
    lam = derivation.lambdified_eom()
    worst = 0.0
    for p, y in _random_eom_points(n, seed):
        pairs = [
            (eom.mass_matrix(y, p), lam.mass_matrix(y, p)),
            (eom.forcing(y, p), lam.forcing(y, p)),
            (eom.rhs(0.0, y, p), lam.rhs(0.0, y, p)),
            (eom.angular_momentum(y, p), lam.angular_momentum(y, p)),
            (eom.energy(y, p), lam.energy(y, p)),
        ]
        for a, b in pairs:
            a, b = np.asarray(a, float).ravel(), np.asarray(b, float).ravel()
            scale = max(float(np.max(np.abs(b))), 1e-300)
            worst = max(worst, float(np.max(np.abs(a - b))) / scale)
    return worst


def eom_audit(case: Case, t_end: float) -> dict:
    """Verdicts on Eqs 7-11, 15-19, 21, the printed-EOM drift, and the numeric tie."""
    tie = eom_tie()
    if not tie <= TIE_TOLERANCE:
        raise ValidationFailed(
            f"dualspin.model.eom disagrees with the symbolic derivation: max rel diff {tie:.3g}"
        )
    return {
        "checks": derivation.eom_checks() + derivation.nondim_checks(),
        "printed_eom_drift": derivation.printed_eom_drift(case, t_end=t_end),
        "numeric_tie": {
            "max_rel_diff": tie,
            "tolerance": TIE_TOLERANCE,
            "what": "dualspin.model.eom vs lambdified Lagrangian derivation",
        },
        "ocr_fixes": _ocr_fixes(),
    }


def _ocr_fixes() -> list[dict]:
    from dualspin.audit import paper, paper_kbm

    return list(paper.OCR_FIXES) + list(paper_kbm.OCR_FIXES)


def kbm_audit() -> dict:
    """Verdicts on Eqs 22-60 and the numeric tie of dualspin.kbm to the symbolic solution."""
    from dualspin.audit import kbm_numeric, kbm_verdicts

    tie = kbm_numeric.numeric_tie()
    if not tie["max_rel_diff"] <= TIE_TOLERANCE:
        raise ValidationFailed(f"dualspin.kbm disagrees with the symbolic KBM derivation: {tie}")
    return {
        "checks": kbm_verdicts.kbm_checks(),
        "numeric_tie": tie,
        "residuals": kbm_numeric.residual_summary(),
    }


def _key(eq: str):
    """Sort key of an equation id ("7", "22-25", "27-34"): its first number."""
    head = eq.split("-")[0]
    return (int(head) if head.isdigit() else 10**6, eq)


def merge(*audits: dict) -> list[dict]:
    """All verdicts, sorted by equation number; rejects unknown statuses."""
    checks = [c for a in audits for c in a["checks"]]
    for c in checks:
        if c["status"] not in STATUSES:
            raise ValidationFailed(f"equation {c['equation']}: unknown status {c['status']!r}")
    return sorted(checks, key=lambda c: _key(str(c["equation"])))


def _cell(text: str) -> str:
    """Prose for Markdown (a table cell too): whitespace collapsed, markup escaped, names and
    products in the paper's notation (:func:`formulas.prose`), never shortened."""
    return formulas.prose(str(text), math=lambda e: f"${formulas.latex(e)}$")


def _badge(status: str) -> str:
    """A status as symbol and word (readable without colour), the symbol of its verdict."""
    from dualspin.output import badges

    return badges.markdown(status)


def _folded_formulas(check: dict) -> list[str]:
    """Each long formula of a check (e.g. the invariant rates) folded under its name."""
    out = []
    for f in check.get("formulas", ()):
        expr = formulas.parse(str(f["expr"]))
        body = (formulas.markdown_display(expr) if expr is not None
                else formulas.markdown_math(str(f["expr"])))
        n = len(formulas.terms(expr)) if expr is not None else 0
        title = formulas.prose(str(f["name"]), escape=lambda s: html.escape(s, quote=False))
        out += [f"<details><summary>{title} ({n} terms)</summary>", "", body, "",
                "</details>", ""]
    return out


def _equation_section(c: dict) -> list[str]:
    """One equation: printed and derived set one above the other, the differing terms boxed,
    then the evidence and the effect in the paper's notation."""
    title = f"Eq {c['equation']}: {c['status']}"
    lines = [f"### {title}", "", formulas.markdown_pair(str(c["printed"]), str(c["derived"])),
             "", f"**Evidence.** {_cell(c['evidence'])}", ""]
    if c.get("effect") and c["effect"] != "none":
        lines += [f"**Effect.** {_cell(c['effect'])}", ""]
    return lines + _folded_formulas(c)


def render_errata(checks: list[dict], eom: dict, kbm: dict) -> str:
    """``errata.md``: every checked equation, printed beside derived, in the paper's notation.

    A summary table (equation, verdict, effect) first, then each equation that is not
    confirmed with its printed and derived forms as display formulas, the terms in which
    they differ boxed, then the confirmed ones folded. No formula sits in a table cell.
    """
    counts = {s: sum(c["status"] == s for c in checks) for s in STATUSES}
    drift = eom["printed_eom_drift"]
    lines = [
        "# Errata: Stabb & Schlack (1993) re-derived",
        "",
        "Every printed equation was transcribed (`dualspin.audit.paper`,",
        "`dualspin.audit.paper_kbm`) and",
        "derived again with sympy from the Lagrangian (`dualspin.audit.derivation`,",
        "`dualspin.audit.derivation_kbm`). Verdicts: "
        + ", ".join(f"{n} {s}" for s, n in counts.items())
        + ". Formulas are set in the paper's notation; in each printed / derived pair the "
        "terms in which the two differ are boxed.",
        "",
        "## Numerical effect of the equation-of-motion errata (paper case)",
        "",
        f"Integrating the printed Eqs 7-11 as printed over {drift['t_end']:g} s "
        f"({drift['method']}, rtol {drift['rtol']:g}):",
        "",
        "| equations | max rel. drift of abs(H) | max rel. drift of T + V |",
        "|---|---|---|",
        f"| printed Eqs 7-11 | {drift['printed']['H_norm']:.3g} | "
        f"{drift['printed']['energy']:.3g} |",
        f"| derived (dualspin.model.eom) | {drift['derived']['H_norm']:.3g} | "
        f"{drift['derived']['energy']:.3g} |",
        "",
        "Largest difference of the barred states between the two trajectories: "
        + ", ".join(f"{k} {v:.3g}" for k, v in drift["max_abs_diff_barred"].items())
        + ".",
        "",
        f"The library's equations agree with the derivation to "
        f"{eom['numeric_tie']['max_rel_diff']:.2g} (relative) at random states; the KBM "
        f"module agrees with the symbolic KBM coefficients to "
        f"{kbm['numeric_tie']['max_rel_diff']:.2g}.",
        "",
        "## Equation by equation",
        "",
        "| Eq | verdict | effect |",
        "|---|---|---|",
    ]
    for c in checks:
        title = f"Eq {c['equation']}: {c['status']}"
        link = f"[{c['equation']}](#{formulas.github_slug(title)})"
        lines.append(f"| {link} | {_badge(c['status'])} | {_cell(c['effect'])} |")
    bad = [c for c in checks if c["status"] != Verdict.CONFIRMED]
    good = [c for c in checks if c["status"] == Verdict.CONFIRMED]
    if bad:
        lines += ["", "## The errata", ""]
        for c in bad:
            lines += _equation_section(c)
    if good:
        lines += ["", "## Confirmed equations", ""]
        for c in good:
            lines += [f"<details><summary>Eq {c['equation']}: confirmed</summary>", "",
                      *_equation_section(c)[2:], "</details>", ""]
    lines += [
        "",
        "## OCR readings (not errata)",
        "",
        "| Eq | printed (OCR) | read as | reason |",
        "|---|---|---|---|",
    ]
    for f in eom["ocr_fixes"]:
        lines.append(
            f"| {f['equation']} | {_cell(f['printed'])} | "
            f"{_cell(f['read_as'])} | {_cell(f['reason'])} |"
        )
    if kbm.get("residuals"):
        lines += ["", "## Residual of the KBM solutions in the nondimensional equations", ""]
        lines += [f"- {k}: {v}" for k, v in kbm["residuals"].items()]
    return "\n".join(lines) + "\n"
