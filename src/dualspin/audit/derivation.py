"""Symbolic derivation of the equations of motion (Eqs 4, 6 -> 7-11) and of their scaling
(Eq 14 -> 15-21), compared term by term with the printed equations of :mod:`dualspin.audit.paper`.

Lagrange's equations for quasi-coordinates (torque-free platform, rotor angle cyclic with
drive torque T~, tip rotation alpha an ordinary coordinate):

    d/dt (dT/d omega) + omega x dT/d omega = 0          platform rates   (Eqs 7-9)
    d/dt (dT/d omega_s) = T~                             rotor            (Eq 10)
    d/dt (dL/d alpha') - dL/d alpha = -c_y alpha'        tip rotation     (Eq 11)

with L = T - V and the beam's torsional damping c_y as generalised force (the paper has
c_y = 0: its comparisons and its Eq 14 scaling set c_y = 0).

Expressions come in two forms: *function form* (states are functions of t or tau, as in
:mod:`dualspin.audit.paper`) and *symbol form* (every state and derivative a plain symbol, e.g.
``omega_x_dot``, ``alpha_ddot``; barred: ``omega_x_bar_p``, ``alpha_bar_pp``), which is the
form the comparisons, the scaling and lambdify work in.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from dualspin.audit import paper as P
from dualspin.errors import DualspinError
from dualspin.model import eom
from dualspin.model.integrate import (
    Integrator,
    invariant_drift,
    simulate,
    time_grid,
    trajectory_table,
)
from dualspin.model.parameters import Case
from dualspin.verdict import Verdict

COORDINATES = ("omega_x", "omega_y", "omega_z", "rotor", "alpha")
EQUATION_OF = {"7": "omega_x", "8": "omega_y", "9": "omega_z", "10": "rotor", "11": "alpha"}
DIMENSIONAL_OF = {"15": "7", "16": "8", "17": "9", "18": "10", "19": "11", "21": "9"}
C_Y = sp.Symbol("c_y", nonnegative=True)  # torsional damping of the beam (not in the paper)
PARAMS = (P.A, P.C, P.I_r, P.K_y, P.I_x, P.I_y, P.I_z, P.T_tilde, C_Y)  # order of eom.Params
D = sp.Symbol("D", real=True)  # I_x - I_z, the tip's inertia difference of Eqs 7-11
D_bar = sp.Symbol("D_bar", real=True)  # I_x_bar - I_z_bar
_delta = sp.Symbol("delta", positive=True)  # bookkeeping for the order in alpha
PAPER_INTEGRATOR = Integrator("DOP853", 1e-12, 1e-14)  # settings of the drift comparison

# -- symbol form -------------------------------------------------------------------------
_RATE_NAMES = ("omega_x", "omega_y", "omega_z", "omega_s")
RATES = sp.symbols(" ".join(_RATE_NAMES), real=True)
RATES_DOT = sp.symbols(" ".join(n + "_dot" for n in _RATE_NAMES), real=True)
ALPHA, ALPHA_DOT, ALPHA_DDOT = sp.symbols("alpha alpha_dot alpha_ddot", real=True)
STATE = (*RATES, ALPHA, ALPHA_DOT)  # order of eom's state vector y
ACCELERATIONS = (*RATES_DOT, ALPHA_DDOT)  # order of eom's qdd (columns of M)

BARRED = sp.symbols(" ".join(n + "_bar" for n in _RATE_NAMES), real=True)
BARRED_P = sp.symbols(" ".join(n + "_bar_p" for n in _RATE_NAMES), real=True)
ALPHA_BAR, ALPHA_BAR_P, ALPHA_BAR_PP = sp.symbols("alpha_bar alpha_bar_p alpha_bar_pp", real=True)

_SIN, _COS = sp.symbols("sin_alpha cos_alpha", real=True)


def _function_to_symbol_map() -> dict:
    out = {}
    funcs = (P.omega_x, P.omega_y, P.omega_z, P.omega_s)
    for f, s, sd in zip(funcs, RATES, RATES_DOT, strict=True):
        out[sp.Derivative(f(P.t), P.t)] = sd
        out[f(P.t)] = s
    a = P.alpha(P.t)
    out[sp.Derivative(a, (P.t, 2))] = ALPHA_DDOT
    out[sp.Derivative(a, P.t)] = ALPHA_DOT
    out[a] = ALPHA
    bfuncs = (P.omega_x_bar, P.omega_y_bar, P.omega_z_bar, P.omega_s_bar)
    for f, s, sp_ in zip(bfuncs, BARRED, BARRED_P, strict=True):
        out[sp.Derivative(f(P.tau), P.tau)] = sp_
        out[f(P.tau)] = s
    b = P.alpha_bar(P.tau)
    out[sp.Derivative(b, (P.tau, 2))] = ALPHA_BAR_PP
    out[sp.Derivative(b, P.tau)] = ALPHA_BAR_P
    out[b] = ALPHA_BAR
    return out


_F2S = _function_to_symbol_map()


def to_symbols(expr: sp.Expr) -> sp.Expr:
    """Function form -> symbol form (Derivative(alpha(t), (t, 2)) -> alpha_ddot, ...)."""
    return sp.sympify(expr).xreplace(_F2S)


# -- 2a: the Lagrangian and its equations ------------------------------------------------
def kinetic_energy() -> sp.Expr:
    """Eq 4 with omega_2 of Eq 3 (theta(L, t) = alpha): T in function form."""
    wx, wy, wz, ws, a = P.dimensional_state()
    ad = sp.Derivative(a, P.t)
    s, c = sp.sin(a), sp.cos(a)
    w = sp.Matrix([wx, wy, wz])
    w2 = sp.Matrix([wx * c - wz * s, wy + ad, wz * c + wx * s])
    Is, I2 = sp.diag(P.A, P.A, P.C), sp.diag(P.I_x, P.I_y, P.I_z)
    return (
        (w.T * (Is - I2) * w)[0] / 2 + P.I_r * (ws + wz) ** 2 / 2 + (w2.T * I2 * w2)[0] / 2
    )


def potential_energy() -> sp.Expr:
    """Eq 6: V = K_y alpha^2 / 2."""
    return P.K_y * P.alpha(P.t) ** 2 / 2


@lru_cache(maxsize=1)
def derived_eom() -> dict[str, sp.Expr]:
    """Lagrange's equations (left-hand sides, ``= 0``), function form, keyed by coordinate."""
    T, V = kinetic_energy(), potential_energy()
    wx, wy, wz, ws, a = P.dimensional_state()
    ad = sp.Derivative(a, P.t)
    w = sp.Matrix([wx, wy, wz])
    h = sp.Matrix([sp.diff(T, v) for v in (wx, wy, wz)])
    platform = h.diff(P.t) + w.cross(h)
    rotor = sp.diff(sp.diff(T, ws), P.t) - P.T_tilde
    tip = sp.diff(sp.diff(T, ad), P.t) - sp.diff(T - V, a) + C_Y * ad
    return {
        "omega_x": platform[0], "omega_y": platform[1], "omega_z": platform[2],
        "rotor": rotor, "alpha": tip,
    }


@lru_cache(maxsize=1)
def derived_system() -> tuple[sp.Matrix, sp.Matrix]:
    """(M, f) with M qdd = f from :func:`derived_eom` (symbol form, rows as COORDINATES)."""
    eqs = [sp.expand(to_symbols(derived_eom()[k])) for k in COORDINATES]
    M, f = sp.linear_eq_to_matrix(eqs, ACCELERATIONS)
    return M.applyfunc(sp.factor), f.applyfunc(sp.expand)


@lru_cache(maxsize=1)
def derived_invariants() -> tuple[sp.Matrix, sp.Expr]:
    """(H, T + V): H = dT/d omega (includes the rotor and the tip), symbol form."""
    T = kinetic_energy()
    wx, wy, wz, _, _ = P.dimensional_state()
    H = sp.Matrix([to_symbols(sp.diff(T, v)) for v in (wx, wy, wz)])
    return H.applyfunc(sp.expand), sp.expand(to_symbols(T + potential_energy()))


# -- canonical polynomial form and term lists --------------------------------------------
_STATE_GENS = (*ACCELERATIONS, *RATES, ALPHA_DOT, ALPHA)
_BARRED_GENS = (*BARRED_P, *BARRED, ALPHA_BAR_PP, ALPHA_BAR_P, ALPHA_BAR)


def _canonical(expr: sp.Expr, barred: bool = False) -> dict[tuple, sp.Expr]:
    """State monomial -> coefficient; coefficients in D = I_x - I_z (D_bar if barred) and
    sin/cos of alpha, with cos^2 = 1 - sin^2 applied, so that equal expressions give equal
    dicts."""
    if barred:
        e = sp.expand(sp.sympify(expr).subs(P.I_x_bar, D_bar + P.I_z_bar))
        return sp.Poly(e, *_BARRED_GENS).as_dict() if e != 0 else {}
    e = sp.sympify(expr).xreplace({sp.sin(ALPHA): _SIN, sp.cos(ALPHA): _COS})
    e = sp.expand(e.subs(P.I_x, D + P.I_z))
    if e == 0:
        return {}
    by_cos = sp.Poly(e, _COS).as_dict()
    e = sp.expand(sp.Add(*[c * _COS ** (k % 2) * (1 - _SIN**2) ** (k // 2)
                           for (k,), c in by_cos.items()]))
    return sp.Poly(e, *_STATE_GENS).as_dict() if e != 0 else {}


def _monomial(mono: tuple, barred: bool) -> sp.Expr:
    gens = _BARRED_GENS if barred else _STATE_GENS
    return sp.Mul(*[g**p for g, p in zip(gens, mono, strict=True)])


def _coeff(c: sp.Expr) -> sp.Expr:
    return sp.sympify(c).xreplace({_SIN: sp.sin(ALPHA), _COS: sp.cos(ALPHA)})


def _display(terms: dict[tuple, sp.Expr], barred: bool = False) -> sp.Expr:
    """sum of (coefficient) x (state monomial), coefficients in D or D_bar."""
    return sp.Add(*[_coeff(c) * _monomial(m, barred) for m, c in terms.items()])


def _term_rows(first: sp.Expr, second: sp.Expr, barred: bool) -> list[tuple]:
    """(monomial, coefficient in first, coefficient in second) where they differ."""
    c1, c2 = _canonical(first, barred), _canonical(second, barred)
    rows = []
    for m in set(c1) | set(c2):
        a, b = c1.get(m, sp.Integer(0)), c2.get(m, sp.Integer(0))
        if sp.expand(a - b) != 0:
            rows.append((_monomial(m, barred), _coeff(a), _coeff(b)))
    return sorted(rows, key=lambda r: str(r[0]))


def term_differences(first: sp.Expr, second: sp.Expr, barred: bool = False,
                     labels: tuple[str, str] = ("printed", "derived")) -> list[dict]:
    """State monomials whose coefficients differ: [{"term", labels[0], labels[1]}] (strings,
    coefficients in D = I_x - I_z, or D_bar = I_x_bar - I_z_bar)."""
    return [{"term": str(m), labels[0]: str(a), labels[1]: str(b)}
            for m, a, b in _term_rows(first, second, barred)]


# -- comparison of the printed Eqs 7-11 with the derived equations -----------------------
def _acceleration_row(expr_sym: sp.Expr) -> sp.Matrix:
    e = sp.expand(expr_sym)
    return sp.Matrix([[e.coeff(q) for q in ACCELERATIONS]])


def _combination(printed_sym: sp.Expr) -> sp.Matrix:
    """Constants c with acceleration part of printed = sum_j c_j (row j of M).

    Proposed by a numeric solve at a fixed point, rounded to rationals, then verified
    symbolically (raises if the printed acceleration terms are no such combination).
    """
    M, _ = derived_system()
    row = _acceleration_row(printed_sym)
    point = {P.A: 600, P.C: 1000, P.I_r: 200, P.I_x: 26, P.I_y: 21, P.I_z: 19,
             ALPHA: sp.Rational(3, 10)}
    Mn = np.array(M.subs(point).evalf(), dtype=float)
    rn = np.array(row.subs(point).evalf(), dtype=float).ravel()
    cn = np.linalg.solve(Mn.T, rn)
    c = sp.Matrix([[sp.nsimplify(round(v, 9), rational=True) for v in cn]])
    check = (row - c * M).applyfunc(lambda e: sp.simplify(sp.expand_trig(e)))
    if any(e != 0 for e in check):
        raise DualspinError(f"printed acceleration terms are no constant combination: {row}")
    return c


class Comparison(NamedTuple):
    """A printed equation against the derived one(s)."""

    equation: str
    combination: dict[str, sp.Expr]  # coordinate -> coefficient (nonzero ones)
    printed: sp.Expr  # symbol form
    derived: sp.Expr  # symbol form, the matching combination of derived equations
    residual: dict[tuple, sp.Expr]  # canonical terms of printed - derived
    differences: list[dict]

    def residual_expr(self) -> sp.Expr:
        """printed - derived as one expression (symbol form, D written out)."""
        return _display(self.residual).subs(D, P.I_x - P.I_z)


@lru_cache(maxsize=1)
def compare_dimensional() -> dict[str, Comparison]:
    """Each printed Eq 7-11 against the derived equations, undamped as the paper's."""
    derived = {k: to_symbols(v).subs(C_Y, 0) for k, v in derived_eom().items()}
    out = {}
    for eq, expr in P.printed_eom().items():
        ps = to_symbols(expr)
        c = _combination(ps)
        comb = {k: c[j] for j, k in enumerate(COORDINATES) if c[j] != 0}
        ds = sp.Add(*[v * derived[k] for k, v in comb.items()])
        out[eq] = Comparison(eq, comb, ps, ds, _canonical(ps - ds), term_differences(ps, ds))
    return out


# -- 2b: nondimensional form -------------------------------------------------------------
_SCALE = {  # the factor each equation is divided by after Eq 14
    "omega_x": P.A * P.epsilon * P.omega_zp**2,
    "omega_y": P.A * P.epsilon * P.omega_zp**2,
    "omega_z": P.A * P.epsilon * P.omega_zp**2,
    "rotor": P.A * P.omega_zp**2,
    "alpha": P.A * P.epsilon * P.I_y_bar * P.omega_zp**2,
}


def _eq14_substitution() -> dict:
    eq14 = P.printed_eq14()
    k = 1 / eq14["time"]  # d/dt = omega_z' d/dtau
    sub = dict(eq14["parameters"])
    funcs = (P.omega_x, P.omega_y, P.omega_z, P.omega_s)
    for f, s, sd, b, bp in zip(funcs, RATES, RATES_DOT, BARRED, BARRED_P, strict=True):
        sub[s] = eq14["rates"][f] * b
        sub[sd] = eq14["rates"][f] * k * bp
    sub[ALPHA] = ALPHA_BAR
    sub[ALPHA_DOT] = k * ALPHA_BAR_P
    sub[ALPHA_DDOT] = k**2 * ALPHA_BAR_PP
    sub[P.T_tilde] = 0  # free rotor (the paper's assumption before Eq 14)
    sub[C_Y] = 0  # no damping (the paper's assumption)
    return sub


_LIFT = 4  # clears eps^-k, k <= 4, before the polynomial truncation


def _orders(expr: sp.Expr, alpha_order: int) -> sp.Poly:
    """expr (barred symbol form) with sin/cos expanded, as a polynomial in eps and delta
    (delta counts the degree in alpha_bar, alpha_bar', alpha_bar''), after x eps^4."""
    u = sp.Dummy("u")
    x = _delta * ALPHA_BAR
    e = sp.sympify(expr).xreplace({
        sp.sin(ALPHA_BAR): sp.sin(u).series(u, 0, alpha_order + 1).removeO().subs(u, x),
        sp.cos(ALPHA_BAR): sp.cos(u).series(u, 0, alpha_order + 1).removeO().subs(u, x),
        ALPHA_BAR: x,
        ALPHA_BAR_P: _delta * ALPHA_BAR_P,
        ALPHA_BAR_PP: _delta * ALPHA_BAR_PP,
    })
    return sp.Poly(sp.expand(e * P.epsilon**_LIFT), P.epsilon, _delta)


def truncate(expr: sp.Expr, eps_order: int = 1, alpha_order: int = 2) -> sp.Expr:
    """Keep eps^k, k <= eps_order, and total degree <= alpha_order in (alpha_bar,
    alpha_bar', alpha_bar''), sin/cos expanded (the paper keeps terms to alpha^2, Eq 12)."""
    poly = _orders(expr, alpha_order)
    kept = sp.Add(*[c * P.epsilon**i for (i, j), c in poly.as_dict().items()
                    if i <= eps_order + _LIFT and j <= alpha_order])
    return sp.expand(kept / P.epsilon**_LIFT)


def scale(expr_sym: sp.Expr, coordinate: str) -> sp.Expr:
    """Eq 14 applied to a dimensional equation (symbol form) and divided by its scale,
    with I_r (omega_s + omega_z) = A omega_z' and K_y_bar = gamma^2 I_y_bar; untruncated."""
    e = sp.sympify(expr_sym).xreplace(_eq14_substitution()) / _SCALE[coordinate]
    # undifferentiated omega_s_bar from the definition of omega_z' (Eq 14)
    rotor = to_symbols(P.printed_eq14()["rotor_momentum"]).xreplace(_eq14_substitution())
    ws = sp.solve(rotor, BARRED[3])[0]
    ky = sp.solve(P.printed_gamma(), P.K_y_bar)[0]
    e = e.xreplace({BARRED[3]: ws, P.K_y_bar: ky})
    return sp.expand(e)


def nondimensionalise(expr_sym: sp.Expr, coordinate: str, alpha_order: int = 2) -> sp.Expr:
    """:func:`scale` then :func:`truncate` at O(eps): the paper's recipe for Eqs 15-19."""
    return truncate(scale(expr_sym, coordinate), 1, alpha_order)


def leading_order(expr_sym: sp.Expr, coordinate: str) -> str:
    """'eps^k alpha^m' of the lowest-order part of a dimensional term after Eq 14."""
    poly = _orders(scale(expr_sym, coordinate), alpha_order=6)
    i, j = min(poly.as_dict())
    return f"eps^{i - _LIFT} alpha^{j}"


def _order(term: sp.Expr, coordinate: str) -> str:
    term = term.subs(D, P.I_x - P.I_z).xreplace({_SIN: sp.sin(ALPHA), _COS: sp.cos(ALPHA)})
    return leading_order(term, coordinate)


def eq20_substitution() -> dict:
    """Eq 20 differentiated, solved for omega_s_bar' (= -eps omega_z_bar'), symbol form."""
    rate = to_symbols(sp.diff(P.printed_eq20(), P.tau))
    return {BARRED_P[3]: sp.solve(rate, BARRED_P[3])[0]}


def _nondim_set(dimensional: dict[str, sp.Expr], alpha_order: int = 2) -> dict[str, sp.Expr]:
    out = {nd: nondimensionalise(dimensional[dim], EQUATION_OF[dim], alpha_order)
           for nd, dim in DIMENSIONAL_OF.items() if nd != "21"}
    out["21"] = truncate(out["17"].xreplace(eq20_substitution()), 1, alpha_order)
    return out


@lru_cache(maxsize=2)
def nondim_derived(alpha_order: int = 2) -> dict[str, sp.Expr]:
    """The derived equations in Eq 14 form at O(eps), keyed as Eqs 15-19, 21."""
    return _nondim_set({dim: to_symbols(derived_eom()[c]) for dim, c in EQUATION_OF.items()},
                       alpha_order)


@lru_cache(maxsize=1)
def nondim_of_printed() -> dict[str, sp.Expr]:
    """The printed Eqs 7-11 put through the same Eq 14 scaling; keyed as Eqs 15-19, 21."""
    return _nondim_set({k: to_symbols(v) for k, v in P.printed_eom().items()})


def _is_zero(expr: sp.Expr) -> bool:
    return sp.expand(expr) == 0


# -- 2d: structured verdicts --------------------------------------------------------------
def _fmt(rows: list[dict]) -> str:
    keys = [k for k in (rows[0] if rows else {}) if k != "term"]
    return "; ".join(r["term"] + ": " + ", ".join(f"{k} {r[k]}" for k in keys) for r in rows)


@lru_cache(maxsize=1)
def _printed_nondim_symbols() -> dict[str, sp.Expr]:
    return {k: to_symbols(v) for k, v in P.printed_nondim().items()}


@lru_cache(maxsize=1)
def _eom_checks() -> tuple[dict, ...]:
    comp = compare_dimensional()
    nd_pr, nd_der, nd_paper = nondim_of_printed(), nondim_derived(), _printed_nondim_symbols()
    nd_of = {v: k for k, v in DIMENSIONAL_OF.items() if k != "21"}
    out = []
    for eq in P.DIMENSIONAL_IDS:
        c = comp[eq]
        coord = EQUATION_OF[eq]
        if c.combination == {coord: 1}:
            form = f"the plain Lagrange equation of {coord}"
        else:
            form = "the combination " + " + ".join(f"{v}*[{k}]" for k, v in c.combination.items())
        if eq == "9":
            form += (" (its I_r(omega_z' + omega_s') is part of dT/d omega_z: Eq 9 is the "
                     "z-component of dH/dt + omega x H = 0 with the rotor momentum in H, not "
                     "Eq 10 added to a platform-only equation)")
        nd = nd_of[eq]
        formulas = []
        if not c.residual:
            status, effect = Verdict.CONFIRMED, "none"
            evidence = (f"printed - derived = 0 identically (derived shown with D = I_x - I_z); "
                        f"the printed equation is {form}.")
        else:
            status = Verdict.DIFFERS
            resid = sp.expand(_display(c.residual))
            orders = "; ".join(f"{term}: {_order(term, coord)}"
                               for term in sorted(sp.Add.make_args(resid), key=str))
            evidence = (f"the acceleration terms make the printed equation {form}, but "
                        f"printed - derived = {_display(c.residual)} (D = I_x - I_z); "
                        f"coefficients of the differing monomials: {_fmt(c.differences)}; "
                        f"order of each term of printed - derived after Eq 14: {orders}.")
            nd_ok = _is_zero(nd_der[nd] - nd_paper[nd])
            via = term_differences(nd_pr[nd], nd_paper[nd], True, (f"Eq {eq} scaled", f"Eq {nd}"))
            rates = invariant_rates()
            formulas = [{"name": "d(T+V)/dt", "expr": str(rates["printed_energy"])},
                        {"name": "d|H|^2/dt", "expr": str(rates["printed_H_squared"])}]
            effect = ("integrated as printed, Eqs 7-11 conserve neither T + V nor |H|: along "
                      "their solutions d(T+V)/dt and d|H|^2/dt are the nonzero formulas given "
                      "(invariant_rates; numbers in printed_eom_drift). The "
                      f"printed Eq {nd} "
                      f"{'matches' if nd_ok else 'does NOT match'} the derived equation at "
                      f"O(eps), alpha^2, while the printed Eq {eq} put through Eq 14 differs "
                      f"from it in {_fmt(via) or 'nothing'}")
            effect += (f": the misprint is in the dimensional Eq {eq}; the KBM solution, built "
                       f"on Eq {nd}, is unaffected." if nd_ok and via else ".")
        out.append({
            "equation": eq, "status": status,
            "printed": str(c.printed), "derived": str(_display(_canonical(c.derived))),
            "evidence": evidence, "effect": effect, "formulas": formulas,
        })
    return tuple(out)


def eom_checks() -> list[dict]:
    """Verdicts on the printed Eqs 7-11 against the Lagrangian; deterministic."""
    return [dict(c) for c in _eom_checks()]


@lru_cache(maxsize=1)
def _nondim_checks() -> tuple[dict, ...]:
    paper = _printed_nondim_symbols()
    der, der3, via_pr = nondim_derived(), nondim_derived(3), nondim_of_printed()
    out = []
    for eq in P.NONDIMENSIONAL_IDS:
        dim = DIMENSIONAL_OF[eq]
        coord = EQUATION_OF[dim]
        diffs = term_differences(paper[eq], der[eq], barred=True)
        pr_diffs = term_differences(via_pr[eq], paper[eq], True, (f"Eq {dim} scaled", f"Eq {eq}"))
        if not diffs:
            status = Verdict.CONFIRMED
        elif all(r["printed"] == "0" for r in diffs):
            status = Verdict.INCOMPLETE
        else:
            status = Verdict.DIFFERS
        how = (f"Eq 14 put into the derived {coord} equation, divided by {_SCALE[coord]}, "
               "with I_r(omega_s + omega_z) = A omega_z' and K_y_bar = gamma^2 I_y_bar, "
               "truncated at O(eps) and total degree 2 in (alpha, alpha', alpha'')")
        if eq == "21":
            how += ", then Eq 20 (omega_s_bar' = -eps omega_z_bar')"
        dropped = sp.expand(der3[eq] - der[eq])
        evidence = (f"{how}: printed - derived "
                    f"{'= 0' if not diffs else 'differs in ' + _fmt(diffs)}. First dropped "
                    f"terms (alpha^3, O(eps)): {dropped if dropped != 0 else 'none'}. The "
                    f"printed dimensional Eq {dim} scaled the same way ")
        evidence += (f"gives the printed Eq {eq}." if not pr_diffs else
                     f"differs from Eq {eq} in {_fmt(pr_diffs)}.")
        if eq == "17":
            lit = to_symbols(P.printed_eq17_ocr_literal())
            evidence += (" Read literally from the OCR (I_c_bar(omega_z_bar'/eps + "
                         "omega_z_bar')) it would "
                         f"{'' if _is_zero(lit - der[eq]) else 'not '}match the derivation. "
                         "Printed Eq 17 with Eq 20 ")
            p17_to_21 = truncate(paper["17"].xreplace(eq20_substitution()))
            evidence += ("gives" if _is_zero(p17_to_21 - paper["21"]) else "does not give")
            evidence += " the printed Eq 21."
        if not diffs and pr_diffs:
            effect = (f"the nondimensional Eq {eq} is right; the misprint is on the "
                      f"dimensional side (Eq {dim}); the KBM solution is unaffected")
        elif not diffs:
            effect = "none"
        else:
            effect = f"the KBM solution built on Eq {eq} inherits the differing terms"
        out.append({
            "equation": eq, "status": status,
            "printed": str(paper[eq]), "derived": str(der[eq]),
            "evidence": evidence, "effect": effect,
        })
    return tuple(out)


def nondim_checks() -> list[dict]:
    """Verdicts on the printed Eqs 15-19 and 21 against the scaled derivation."""
    return [dict(c) for c in _nondim_checks()]


# -- lambdified equations (tests, 2c) ------------------------------------------------------
class LambdifiedEOM(NamedTuple):
    """Numeric versions of the symbolic equations; each takes (y, p: eom.Params)."""

    mass_matrix: object  # (y, p) -> (5, 5)
    forcing: object  # (y, p) -> (5,)
    rhs: object  # (t, y, p) -> dy/dt (6,)
    angular_momentum: object  # (y, p) -> (3,)
    energy: object  # (y, p) -> float


def _rhs_from(M: sp.Matrix, f: sp.Matrix):
    mfun = sp.lambdify((STATE, PARAMS), M, modules="numpy", cse=True)
    ffun = sp.lambdify((STATE, PARAMS), f, modules="numpy", cse=True)

    def mass(y, p):
        return np.asarray(mfun(tuple(y[:6]), tuple(p)), dtype=float)

    def force(y, p):
        return np.asarray(ffun(tuple(y[:6]), tuple(p)), dtype=float).ravel()

    def rhs(t, y, p):
        qdd = np.linalg.solve(mass(y, p), force(y, p))
        return np.array([qdd[0], qdd[1], qdd[2], qdd[3], y[5], qdd[4]])

    return mass, force, rhs


@lru_cache(maxsize=1)
def lambdified_eom() -> LambdifiedEOM:
    """Numeric functions of the symbolically derived M, f, dy/dt, H and T + V."""
    M, f = derived_system()
    mass, force, rhs = _rhs_from(M, f)
    H, E = derived_invariants()
    hfun = sp.lambdify((STATE, PARAMS), H, modules="numpy", cse=True)
    efun = sp.lambdify((STATE, PARAMS), E, modules="numpy", cse=True)
    return LambdifiedEOM(
        mass, force, rhs,
        lambda y, p: np.asarray(hfun(tuple(y[:6]), tuple(p)), dtype=float).ravel(),
        lambda y, p: float(efun(tuple(y[:6]), tuple(p))),
    )


@lru_cache(maxsize=1)
def printed_system() -> tuple[sp.Matrix, sp.Matrix]:
    """(M, f) of the printed Eqs 7-11 (symbol form, rows 7, 8, 9, 10, 11)."""
    eqs = [sp.expand(to_symbols(P.printed_eom()[k])) for k in P.DIMENSIONAL_IDS]
    M, f = sp.linear_eq_to_matrix(eqs, ACCELERATIONS)
    return M, f


@lru_cache(maxsize=1)
def _printed_rhs_core():
    """Closed-form accelerations of the printed Eqs 7-11, lambdified with cse."""
    M, f = printed_system()
    qdd = M.LUsolve(f)
    fun = sp.lambdify((STATE, PARAMS), [*qdd[:4], ALPHA_DOT, qdd[4]], modules="math", cse=True)
    return fun


def printed_rhs(case: Case):
    """dy/dt of the printed Eqs 7-11 for a case: a function (t, y) -> array (6,)."""
    fun = _printed_rhs_core()
    p = tuple(eom.Params.of(case))

    def rhs(t, y):
        return np.array(fun(tuple(y), p))

    return rhs


def printed_eom_drift(case: Case, t_end: float = 120.0, dt: float = 0.05,
                      integrator: Integrator = PAPER_INTEGRATOR) -> dict:
    """Integrate the printed Eqs 7-11 and the derived equations; invariant drifts.

    Returns the max relative drift of |H| and T + V
    (:func:`dualspin.model.integrate.invariant_drift`) for both, and the largest difference of
    the barred states between the two trajectories,
    on the grid t = 0, dt, ..., t_end.
    """
    t = time_grid(t_end, dt)
    sol = solve_ivp(printed_rhs(case), (0.0, float(t[-1])), eom.initial_state(case),
                    method=integrator.method, t_eval=t, rtol=integrator.rtol,
                    atol=integrator.atol)
    if not sol.success:
        raise DualspinError(f"integration of the printed equations failed: {sol.message}")
    printed = trajectory_table(case, t, sol.y)
    derived = simulate(case, t_end, dt, integrator)
    cols = ("wx_bar", "wy_bar", "wz_bar", "alpha_bar")
    return {
        "case": case.name, "t_end": float(t[-1]), "dt": dt, "method": integrator.method,
        "rtol": integrator.rtol, "atol": integrator.atol, "nfev_printed": int(sol.nfev),
        "printed": invariant_drift(printed),
        "derived": invariant_drift(derived),
        "max_abs_diff_barred": {
            c: float(np.max(np.abs(printed[c].to_numpy() - derived[c].to_numpy())))
            for c in cols
        },
    }


@lru_cache(maxsize=1)
def invariant_rates() -> dict[str, sp.Expr]:
    """d(T+V)/dt and d|H|^2/dt along solutions of the printed Eqs 7-11 (symbol form).

    Both sets share M (same acceleration terms), so on a solution of the printed set the
    derived left-hand sides equal minus the residuals R = printed - derived. The power
    balance sum_j E_j v_j = d(T+V)/dt - T~ omega_s + c_y alpha'^2 (v = omega, omega_s, alpha')
    and H . (dH/dt + omega x H) = d|H|^2/dt / 2 then give the rates below; for the derived
    equations ("derived_*") d(T+V)/dt - (T~ omega_s - c_y alpha'^2) and d|H|^2/dt vanish
    identically, with any torque and damping; the printed rates are those of the undamped
    equations (the paper's).
    """
    H, E = derived_invariants()
    damped = [to_symbols(derived_eom()[k]) for k in COORDINATES]
    derived = [e.subs(C_Y, 0) for e in damped]
    printed = [to_symbols(P.printed_eom()[k]) for k in P.DIMENSIONAL_IDS]
    v = (*RATES, ALPHA_DOT)
    dots = (*RATES_DOT, ALPHA_DOT, ALPHA_DDOT)
    e_rate = sum(sp.diff(E, q) * qd for q, qd in zip(STATE, dots, strict=True))
    power = sum(e * vj for e, vj in zip(damped, v, strict=True))
    h_rate = 2 * sum(H[i] * damped[i] for i in range(3))
    h2 = sum(h**2 for h in H)
    h2_rate = sum(sp.diff(h2, q) * qd for q, qd in zip(STATE, dots, strict=True))
    resid = [pr - de for pr, de in zip(printed, derived, strict=True)]
    return {
        "derived_energy": sp.simplify(
            power + P.T_tilde * RATES[3] - C_Y * ALPHA_DOT**2 - e_rate),
        "derived_H_squared": sp.simplify(h_rate - h2_rate),
        "printed_energy": _display(_canonical(
            -sum(r * vj for r, vj in zip(resid, v, strict=True)) + P.T_tilde * RATES[3])),
        "printed_H_squared": _display(_canonical(-2 * sum(H[i] * resid[i] for i in range(3)))),
    }
