"""Verdicts on the printed KBM solution (Eqs 22-60), computed from the symbolic comparison
of :mod:`dualspin.audit.paper_kbm` (as printed) with :mod:`dualspin.audit.derivation_kbm`
(re-derived): every status is the outcome of a comparison, never a literal."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from dualspin.audit import derivation_kbm as DK
from dualspin.audit import paper_kbm as PK
from dualspin.audit.derivation_kbm import C, I, Ix, Iy, Iz, g
from dualspin.audit.paper_kbm import a, b, beta_a, beta_x, e
from dualspin.verdict import Verdict

_W1, _W2 = sp.symbols("w1 w2")  # exp(i beta_x), exp(i beta_a)


def beta_harmonics(expr: sp.Expr) -> sp.Expr:
    """An expression in beta_x, beta_a rewritten as a sum of cos/sin(m beta_x + n beta_a)
    with factored coefficients (a canonical form to read differences)."""
    ex = sp.expand_trig(sp.expand(expr))
    ex = ex.xreplace({sp.cos(beta_x): (_W1 + 1 / _W1) / 2,
                      sp.sin(beta_x): (_W1 - 1 / _W1) / (2 * I),
                      sp.cos(beta_a): (_W2 + 1 / _W2) / 2,
                      sp.sin(beta_a): (_W2 - 1 / _W2) / (2 * I)})
    lift = 8
    poly = sp.Poly(sp.expand(ex * _W1**lift * _W2**lift), _W1, _W2)
    hs = {(m - lift, n - lift): c for (m, n), c in poly.terms()}
    out = sp.Integer(0)
    done = set()
    for (m, n) in sorted(hs):
        if (m, n) in done:
            continue
        done |= {(m, n), (-m, -n)}
        h = (m, n) if (m > 0 or (m == 0 and n >= 0)) else (-m, -n)
        cpart, spart = DK.trig_parts(hs, h)
        arg = h[0] * beta_x + h[1] * beta_a
        out += (sp.factor(sp.simplify(cpart)) * sp.cos(arg)
                + sp.factor(sp.simplify(spart)) * sp.sin(arg))
    return out


def _random_points(n: int = 6, seed: int = 3) -> list[dict]:
    rng = np.random.default_rng(seed)
    pts = []
    for _ in range(n):
        pts.append({a: rng.uniform(0.2, 1.0), b: rng.uniform(-1, 1), e: rng.uniform(0.05, 0.3),
                    beta_x: rng.uniform(-3, 3), beta_a: rng.uniform(-3, 3),
                    g: rng.choice([rng.uniform(0.1, 0.3), rng.uniform(0.4, 0.9),
                                   rng.uniform(1.2, 2.5)]),
                    Ix: rng.uniform(1, 5), Iy: rng.uniform(1, 5), Iz: rng.uniform(1, 5),
                    C: rng.uniform(0.5, 2.0)})
    return pts


def _same(p: sp.Expr, d: sp.Expr) -> bool:
    """Numerical identity test at random regular points (relative 1e-9)."""
    f = sp.lambdify(PK.BASE_SYMBOLS, p - d, modules="numpy")
    fd = sp.lambdify(PK.BASE_SYMBOLS, d, modules="numpy")
    for pt in _random_points():
        args = [pt[s] for s in PK.BASE_SYMBOLS]
        if abs(f(*args)) > 1e-9 * (1 + abs(fd(*args))):
            return False
    return True


_NOTES = {
    "47": "The printed Eqs 47-48 make tilde-A(0) = 0 and (d/dxi + gamma d/dpsi) tilde-A(0) = 0. "
    "With e, beta_a from Eq 25 at tau = 0 (alpha'(0) = -e gamma sin beta_a) the derivative of "
    "Eq 30, -e (gamma + eps psi1) sin psi + eps d tilde-A/d tau, then misses alpha'(0) by "
    "-eps e psi1 sin(beta_a); the derived first-order condition "
    "(d/dxi + gamma d/dpsi) tilde-A(0) = e psi1 sin beta_a adds -(f_x/2) sin^2(beta_a) to A0 "
    "and +(f_x/2) sin(beta_a) cos(beta_a) to A1 (f_x/2 = e psi1/gamma). The printed form is "
    "right only if e, beta_a are defined with the perturbed rate (alpha'(0) = "
    "-e (gamma + eps psi1) sin beta_a), which the paper does not state.",
    "49": "The printed Omega_x2 is exactly the particular (forced) part; the cos(psi) part of "
    "Omega_x must also contain the response (f_x/e) A0 = gamma^2 Iy A0/(gamma^2 - 1) to the "
    "homogeneous A0 cos(psi) of tilde-A (through Iy alpha'' in Eq 16), i.e. "
    "Omega_x2 = Eq 49 + (f_x/e) A0 (A0 shifts the tip amplitude e, and f_x is tied to e).",
    "50": "Besides the missing response (f_y/e) A0 = gamma^3 Iy A0/(gamma^2 - 1) (as for Eq 49), "
    "the term 8 b Iy (gamma^2 - 1)(1 - C) in the bracket must be 8 b Iy gamma^2 (gamma^2 - 1) "
    "(1 - C): the particular solution at frequency gamma gives it, and only then does the O(eps) "
    "residual of Eq 15 at sin(psi) vanish (printed residual -2 Iy b e gamma (C - 1)/(gamma^2-1)).",
    "55": "Derived Omega_x5 = (1 - 2 gamma)^2 a e^2 (Ix - Iz)/(16 gamma (gamma - 1)) = -Eq 55. The "
    "equations are invariant under (gamma, psi) -> (-gamma, -psi), which maps xi + 2 psi to "
    "xi - 2 psi: Omega_x5(gamma) = Omega_x4(-gamma) and Omega_y5(gamma) = Omega_y4(-gamma); "
    "Eqs 53-54 (confirmed) then give the derived signs; the printed pair leaves the O(eps) "
    "residual -a e^2 (Ix - Iz)(2 gamma - 1)/2 in the sin(xi - 2 psi) part of Eq 15.",
    "56": "Derived Omega_y5 = -Eq 56, by the symmetry given for Eq 55: "
    "Omega_y5(gamma) = Omega_y4(-gamma), and Eq 54 (confirmed) gives the derived sign.",
    "57": "Solving the printed constraint Omega_x(0) = Omega_y(0) = 0 with the forms 38-39 and "
    "Eqs 59-60 gives Omega_x0 = -X sin bx + Y cos bx - (K/2) sin 2bx and Omega_x1 = -X cos bx "
    "- Y sin bx + K sin^2 bx, K = Omega_x1 - Omega_y1 = a (e^2 (Ix - Iz) + 2 Iy/(gamma^2-1))/4, "
    "X = Omega_x(0) and Y = Omega_y(0) without their xi terms.",
}


_EFFECTS = {
    "55": "wrong sign of the cos(xi - 2 psi) term of Omega_x (small: a e^2 factor), an O(eps) "
    "residual in Eq 15 and, through Eqs 57-58, in the initial values.",
    "56": "wrong sign of the sin(xi - 2 psi) term of Omega_y (small: a e^2 factor).",
}


def residual_status(residual: dict) -> str:
    """confirmed when a residual (harmonic -> expression) is empty, else differs."""
    return Verdict.CONFIRMED if not residual else Verdict.DIFFERS


def form_status(printed: set, derived: set) -> str:
    """Verdict on a printed short-term form (sets of (variable, kind, harmonic) terms):
    incomplete when the derivation needs a term the form lacks, differs when the form has a
    term the derivation finds identically zero, else confirmed."""
    if derived - printed:
        return Verdict.INCOMPLETE
    return Verdict.DIFFERS if printed - derived else Verdict.CONFIRMED


def ansatz_status(outside: dict, unsolved: str) -> str:
    """Eqs 27-34: confirmed when the O(eps) forcing stays in the ansatz's harmonics and the
    secular conditions fix the rates uniquely (``unsolved`` empty), else differs."""
    return Verdict.CONFIRMED if not outside and not unsolved else Verdict.DIFFERS


def _term_text(terms) -> str:
    names = {t: n for n, t in DK.TERMS.items()}
    return ", ".join(names.get(t, f"{t[1]}{t[0]}{t[2]}") for t in sorted(terms)) or "none"


@lru_cache(maxsize=1)
def kbm_checks() -> list[dict]:
    """Verdicts on the printed Eqs 22-60 against the re-derived first-order solution.

    Items ``{"equation", "status", "printed", "derived", "evidence", "effect"}`` with status
    confirmed | differs | incomplete | not checkable, each computed from the symbolic
    comparison.
    """
    pr = PK.printed_coefficients()
    raw = {k: v for k, (_, v) in PK.printed_equations().items()}
    der = DK.derived_coefficients(True)
    part = DK.particular_coefficients()
    hom = DK.homogeneous_solution(True)
    res = DK.first_order_residual("printed")
    out = []

    def resid(*keys):
        txt = [f"Eq {k[0]} {'cos' if k[1] == 'c' else 'sin'}({k[2][0]} xi + {k[2][1]} psi): "
               f"{res[k]}" for k in keys if k in res]
        return ("O(eps) residual of the printed solution: " + "; ".join(txt) + ".") if txt else ""

    def item(eq, status, printed, derived, evidence, effect):
        out.append({"equation": eq, "status": status, "printed": str(printed),
                    "derived": str(derived), "evidence": evidence, "effect": effect})

    zo = DK.zeroth_order()
    ok26 = all(sp.simplify(zo[k] - PK.eq26()[k]) == 0 for k in ("f_x", "f_y"))
    res0 = DK.zeroth_order_residual(PK.eq26()["f_x"], PK.eq26()["f_y"])
    item("22-25", residual_status(res0), PK.unperturbed(),
         "wx = a cos xi + f_x cos psi, wy = a sin xi + f_y sin psi, wz = b, alpha = e cos psi, "
         "xi = tau + beta_x, psi = gamma tau + beta_a",
         "O(eps^0) residual of Eqs 15, 16, 19, 21 for this form with Eq 26's f_x, f_y (free "
         f"a, b, e, phases): {res0 or 0}. 'omega_z' t' and 'gamma t' are tau and gamma tau "
         "(see OCR_FIXES).", "none")
    item("26", Verdict.CONFIRMED if ok26 else Verdict.DIFFERS, PK.eq26(), zo,
         "f_x, f_y solved from the O(eps^0) harmonic balance of Eqs 15-16 at cos/sin psi.",
         "none")
    outside, unsolved = DK.forcing_outside(), DK.unsolved_harmonics()
    item("27-34", ansatz_status(outside, unsolved), PK.ansatz(),
         "same (with Omega_x6, Omega_y6 added, Eqs 38-39)",
         "the harmonic content of the O(eps) forcing is "
         f"{ {k: sorted(v) for k, v in DK.forcing_harmonics().items()} } (m, n of "
         f"m xi + n psi); outside the ansatz: {outside or 'none'}; secular conditions without "
         f"a unique solution for the rates: {unsolved or 'none'}.", "none")
    derived_terms = DK.derived_terms()
    printed_terms = set(PK.SHORT_TERMS.values())
    for eq, var, key in (("38", "x", "wx"), ("39", "y", "wy"), ("40", "z", "wz"),
                         ("41", "a", "alpha")):
        p_t = {t for t in printed_terms if t[0] == var}
        d_t = {t for t in derived_terms if t[0] == var}
        status = form_status(p_t, d_t)
        extra = {n: part[n] for n, t in DK.TERMS.items() if t in d_t - p_t}
        item(eq, status, PK.short_term_forms()[key],
             "same" if status == Verdict.CONFIRMED else
             f"Eq {eq} + " + " + ".join(f"{n} ({v})" for n, v in extra.items()),
             f"Nonzero terms of the derived solution: {_term_text(d_t)}; of Eq {eq}: "
             f"{_term_text(p_t)}; missing from Eq {eq}: {_term_text(d_t - p_t)}; in Eq {eq} "
             f"but zero: {_term_text(p_t - d_t)}. "
             + (resid(("16", "s", (0, 1))) if status != Verdict.CONFIRMED else ""),
             "none" if status == Verdict.CONFIRMED else
             "the missing terms vanish with their coefficients (tilde-A1 = 0, e.g. beta_x = "
             "beta_a = 0); otherwise an O(eps) residual and an O(eps) error in the rates.")
    r = DK.rates()
    lt = PK.long_term()
    rates = ("A1_rate", "B1_rate", "E1_rate")
    item("35", Verdict.CONFIRMED if all(r[k] == 0 for k in rates) else Verdict.DIFFERS,
         "A1 = B1 = E1 = 0", {k: r[k] for k in rates},
         "secular (resonant) terms: sin(xi) part of the xi solvability condition gives A1 = 0, "
         "sin(psi) part of Eq 19 gives E1 = 0, the constant part of Eq 21 gives B1 = 0.", "none")
    for eq, name in (("36", "xi1"), ("37", "psi1")):
        same = sp.simplify(lt[name] - r[name]) == 0
        item(eq, Verdict.CONFIRMED if same else Verdict.DIFFERS, lt[name], sp.factor(r[name]),
             f"removing the resonant cos({'xi' if name == 'xi1' else 'psi'}) forcing; the exact "
             "linearisation about the rigid spin has the same O(eps) frequency shift at e = 0 "
             f"({DK.linear_frequency_shifts()['nu_x1' if name == 'xi1' else 'nu_a1']}).", "none")
    simple = {"42": "Omega_z1", "43": "Omega_z2", "44": "Omega_z3", "46": "A2", "51": "Omega_x3",
              "52": "Omega_y3", "53": "Omega_x4", "54": "Omega_y4", "55": "Omega_x5",
              "56": "Omega_y5", "59": "Omega_y0", "60": "Omega_y1"}
    for eq, name in simple.items():
        d = part[name]
        p = raw[name] if name in ("Omega_y0", "Omega_y1") else pr[name]
        same = sp.simplify(sp.expand(p - d)) == 0
        diff = "" if same else f" printed - derived = {sp.factor(sp.simplify(p - d))}."
        note = _NOTES.get(eq, "")
        # Omega_x terms enter the sin part of Eq 15 through omega_x', Omega_y terms the cos
        # part of Eq 16 through omega_y': each coefficient reports its own equation's residual
        own = ("15", "s", (1, -2)) if name.startswith("Omega_x") else ("16", "c", (1, -2))
        item(eq, Verdict.CONFIRMED if same else Verdict.DIFFERS, p, sp.factor(d),
             "particular solution of the harmonic" + (
                 " (relation between the xi terms of Omega_y and Omega_x)"
                 if eq in ("59", "60") else "") + "." + diff + (" " + note if not same else "")
             + (" " + resid(own) if not same else ""),
             "none" if same else _EFFECTS.get(eq, "the printed coefficient is wrong at O(eps)."))
    # Omega_z0 (Eq 45)
    same45 = sp.simplify(hom["Omega_z0"] - raw["Omega_z0"]) == 0
    item("45", Verdict.CONFIRMED if same45 else Verdict.DIFFERS, raw["Omega_z0"], hom["Omega_z0"],
         "Omega_z(0) = 0 solved for the homogeneous constant Omega_z0.", "none")
    # tilde-A0, tilde-A1 (Eqs 47-48)
    for eq, name in (("47", "A0"), ("48", "A1")):
        same = _same(pr[name], der[name])
        item(eq, Verdict.CONFIRMED if same else Verdict.DIFFERS, raw[name], hom[name],
             "tilde-A(0) = 0 and the tip rate alpha'(0) solved for the homogeneous A0, A1. "
             f"printed - derived = {sp.factor(sp.simplify(pr[name] - der[name]))}. "
             + _NOTES["47"] + (" Eq 48 is printed as 'A_1' (OCR_FIXES)." if eq == "48" else ""),
             "none when sin(beta_a) = 0 (alpha'(0) = 0, as in the paper case); otherwise an "
             "O(eps) error e psi1 sin(beta_a) in alpha'(0) and the O(eps) phase of the tip.")
    # Omega_x2, Omega_y2 (Eqs 49-50)
    for eq, name, resp in (("49", "Omega_x2", "f_x"), ("50", "Omega_y2", "f_y")):
        d0 = part[name].xreplace({DK.SYMBOLS["A0"]: 0})
        same0 = sp.simplify(pr[name] - d0) == 0
        status = Verdict.INCOMPLETE if same0 else Verdict.DIFFERS
        item(eq, status, pr[name], f"{sp.factor(d0)} + ({resp}/e) A0",
             f"printed - derived particular part = {sp.factor(sp.simplify(pr[name] - d0))}. "
             + _NOTES[eq]
             # a printed particular part that is exact leaves no residual of its own
             + ("" if same0 else " " + resid(("15", "s", (0, 1)), ("16", "c", (0, 1)))),
             "O(eps) error in the cos(psi) / sin(psi) amplitudes of the rates and an O(eps) "
             "initial mismatch through Eqs 57-58.")
    # Omega_x0, Omega_x1 (Eqs 57-58): structure, given the printed form (no x6, y6 terms)
    given = {DK.SYMBOLS["Omega_x6"]: 0, DK.SYMBOLS["Omega_y6"]: 0}
    for eq, name in (("57", "Omega_x0"), ("58", "Omega_x1")):
        structural = hom[name].xreplace(given)
        diff = beta_harmonics(raw[name] - structural)
        lit = ""
        if eq == "58":
            lit_diff = beta_harmonics(PK.omega_x1_ocr_literal() - structural)
            lit = f" The OCR-literal Eq 58 would differ by {lit_diff} instead."
        item(eq, Verdict.DIFFERS if diff != 0 else Verdict.CONFIRMED, raw[name], structural,
             _NOTES["57"] + " Printed - constraint solution (same coefficient symbols, no "
             f"Omega_x6/Omega_y6 terms) = {diff}." + lit
             + " With the derived coefficients the full expressions differ further (Eqs 49-50, "
             "55-56, 38-39, 47-48).",
             "the printed solution does not meet Omega_x(0) = Omega_y(0) = 0: an O(eps) initial "
             "mismatch of the rates (wx_bar(0) off by eps a (e^2 (Ix - Iz) - 2 Iy/(gamma^2-1))/8 "
             "when beta_x = beta_a = 0).")
    order = {k: i for i, k in enumerate(
        ["22-25", "26", "27-34", "35", "36", "37", "38", "39", "40", "41",
         *[str(n) for n in range(42, 61)]])}
    return sorted(out, key=lambda d: order[d["equation"]])


