"""First-order KBM solution of the nondimensional Eqs 15, 16, 19, 21 re-derived (Eqs 22-60).

The equations are the printed ones (:func:`dualspin.audit.paper.printed_nondim`, which
:func:`dualspin.audit.derivation.nondim_checks` confirms against the Lagrangian at O(eps) and
degree 2 in alpha). The ansatz is Eqs 27-34: the unperturbed amplitudes ``a, b, e`` and the
phases ``xi, psi`` with d xi/d tau = 1 + eps xi1, d psi/d tau = gamma + eps psi1,
da/dtau = eps A1, db/dtau = eps B1, de/dtau = eps E1, and short-term variations
Omega_x, Omega_y, Omega_z, tilde-A (functions of a, b, e, xi, psi).

Method (harmonic balance in exponential form): cos and sin of m xi + n psi are written with
z1 = exp(i xi), z2 = exp(i psi); d/dtau acts as (1 + eps xi1) z1 d/dz1 + (gamma + eps psi1)
z2 d/dz2 (times i) plus the amplitude rates. The O(eps^0) residual fixes f_x, f_y (Eq 26).
At O(eps) every short-term variation is a sum over the harmonics :data:`HARMONICS` with one
unknown cos and one unknown sin coefficient per variable; each harmonic gives 8 linear
equations (cos and sin parts of the four equations). Resonant harmonics are
m xi + n psi = xi (the rates), psi (the tip) and 0 (omega_z); there the secular terms fix
xi1, A1 (at xi), psi1, E1 (at psi) and B1 (at 0) and leave five homogeneous coefficients
free: Omega_x1, Omega_x0 (cos xi, sin xi of Omega_x), tilde-A0, tilde-A1 (cos psi, sin psi of
tilde-A) and Omega_z0. Five initial conditions fix them (:func:`homogeneous_conditions`):
Omega_x(0) = Omega_y(0) = Omega_z(0) = tilde-A(0) = 0 (the paper's constraint) and the tip
rate alpha'(0). The constants a, b, e, beta_x, beta_a come from Eqs 22-25 at tau = 0
(:func:`initial_constants`), so alpha'(0) = -e gamma sin(beta_a) there, and the fifth
condition is d alpha/d tau(0) = alpha'(0) with the solution's own phase rates nu_x, nu_a:
eps (nu_x d/dxi + nu_a d/dpsi) tilde-A(0) = e (nu_a - gamma) sin(beta_a), written with
kappa = (nu_a - gamma)/eps (kappa = psi1 for the derived variant). ``first_order=True``
gives its O(eps^0) form (nu_x = 1, nu_a = gamma, kappa = psi1), the one to compare with
Eqs 47-48.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from dualspin.audit import paper as P
from dualspin.audit import paper_kbm as PK
from dualspin.audit.paper_kbm import a, b, beta_a, beta_x, e

I = sp.I
g, Ix, Iy, Iz, C, eps = P.gamma, P.I_x_bar, P.I_y_bar, P.I_z_bar, P.C_bar, P.epsilon
Dxz = Ix - Iz
Z1, Z2 = sp.symbols("z1 z2")  # exp(i xi), exp(i psi)
_Q = sp.Symbol("q", real=True)  # 1/(gamma^2 - 1) while expanding (keeps Laurent form)
_QSUB = {_Q: 1 / (g**2 - 1)}
XI1, PSI1, A1_RATE, B1_RATE, E1_RATE = sp.symbols("xi1 psi1 A1_rate B1_rate E1_rate",
                                                   real=True)
F_X, F_Y = sp.symbols("f_x f_y", real=True)
NU_X, NU_A, KAPPA = sp.symbols("nu_x nu_a kappa", real=True)
WX0, WY0, WZ0, AL0, ALP0 = sp.symbols("wx_0 wy_0 wz_0 alpha_0 alpha_p_0", real=True)

#: canonical harmonics (m, n) of m xi + n psi (m > 0, or m = 0 and n >= 0)
HARMONICS = ((0, 0), (1, 0), (0, 1), (0, 2), (0, 3), (1, -2), (1, -1), (1, 1), (1, 2))
VARIABLES = ("x", "y", "z", "a")  # Omega_x, Omega_y, Omega_z, tilde-A
EQUATIONS = ("15", "16", "19", "21")

#: paper name -> (variable, 'c' | 's', harmonic); Omega_x6, Omega_y6 are not in Eqs 38-39
PAPER_TERMS = {
    "Omega_x0": ("x", "s", (1, 0)), "Omega_x1": ("x", "c", (1, 0)),
    "Omega_x2": ("x", "c", (0, 1)), "Omega_x3": ("x", "c", (0, 3)),
    "Omega_x4": ("x", "c", (1, 2)), "Omega_x5": ("x", "c", (1, -2)),
    "Omega_x6": ("x", "s", (0, 1)),
    "Omega_y0": ("y", "c", (1, 0)), "Omega_y1": ("y", "s", (1, 0)),
    "Omega_y2": ("y", "s", (0, 1)), "Omega_y3": ("y", "s", (0, 3)),
    "Omega_y4": ("y", "s", (1, 2)), "Omega_y5": ("y", "s", (1, -2)),
    "Omega_y6": ("y", "c", (0, 1)),
    "Omega_z0": ("z", "c", (0, 0)), "Omega_z1": ("z", "c", (0, 2)),
    "Omega_z2": ("z", "c", (1, -1)), "Omega_z3": ("z", "c", (1, 1)),
    "A0": ("a", "c", (0, 1)), "A1": ("a", "s", (0, 1)), "A2": ("a", "c", (1, 0)),
}
EXTRA_TERMS = ("Omega_x6", "Omega_y6")
FREE = ("Omega_x1", "Omega_x0", "A0", "A1", "Omega_z0")  # the homogeneous coefficients
SECULAR = {(1, 0): (XI1, A1_RATE), (0, 1): (PSI1, E1_RATE), (0, 0): (B1_RATE,)}
_SYM = {**PK.COEFFICIENT_SYMBOLS, **{n: sp.Symbol(n, real=True) for n in EXTRA_TERMS}}


# -- exponential (Laurent) form --------------------------------------------------------
def _exp(m: int, n: int) -> sp.Expr:
    return Z1**m * Z2**n


def _cos(h) -> sp.Expr:
    return (_exp(*h) + _exp(-h[0], -h[1])) / 2


def _sin(h) -> sp.Expr:
    return (_exp(*h) - _exp(-h[0], -h[1])) / (2 * I)


def _ddtau(expr: sp.Expr) -> sp.Expr:
    """d/dtau under Eqs 32-34 (phases and amplitudes of the ansatz)."""
    return (I * (1 + eps * XI1) * Z1 * sp.diff(expr, Z1)
            + I * (g + eps * PSI1) * Z2 * sp.diff(expr, Z2)
            + eps * (A1_RATE * sp.diff(expr, a) + B1_RATE * sp.diff(expr, b)
                     + E1_RATE * sp.diff(expr, e)))


def harmonics(expr: sp.Expr, lift: int = 8) -> dict[tuple[int, int], sp.Expr]:
    """Laurent coefficients {(m, n): c} of a polynomial in z1^(+-1), z2^(+-1)."""
    poly = sp.Poly(sp.expand(expr * Z1**lift * Z2**lift), Z1, Z2)
    return {(m - lift, n - lift): c for (m, n), c in poly.terms()}


def trig_parts(hs: dict, h) -> tuple[sp.Expr, sp.Expr]:
    """(cos, sin) coefficients of harmonic h in a real function given by its Laurent dict."""
    neg = (-h[0], -h[1])
    if h == (0, 0):
        return sp.expand(hs.get(h, 0)), sp.Integer(0)
    return (sp.expand(hs.get(h, 0) + hs.get(neg, 0)),
            sp.expand(I * (hs.get(h, 0) - hs.get(neg, 0))))


def _substitute(nd: sp.Expr, wx, wy, wz, al, ddtau) -> sp.Expr:
    """Put (wx, wy, wz, alpha) expressions into a printed nondimensional equation."""
    t = P.tau
    fx, fy, fz, fa = (f(t) for f in (P.omega_x_bar, P.omega_y_bar, P.omega_z_bar,
                                     P.alpha_bar))
    dal = ddtau(al)
    rep_d = {sp.Derivative(fx, t): ddtau(wx), sp.Derivative(fy, t): ddtau(wy),
             sp.Derivative(fz, t): ddtau(wz), sp.Derivative(fa, t): dal,
             sp.Derivative(fa, (t, 2)): ddtau(dal)}
    return nd.xreplace(rep_d).xreplace({fx: wx, fy: wy, fz: wz, fa: al})


# -- unknowns --------------------------------------------------------------------------
def unknown(var: str, kind: str, h) -> sp.Symbol:
    """The unknown cos ('c') or sin ('s') coefficient of harmonic h in variable var."""
    return sp.Symbol(f"{kind}{var}_{h[0]}_{h[1]}", real=True)


def _short_term(var: str) -> sp.Expr:
    out = sp.Integer(0)
    for h in HARMONICS:
        out += unknown(var, "c", h) * _cos(h)
        if h != (0, 0):
            out += unknown(var, "s", h) * _sin(h)
    return out


def _ansatz(fx, fy, short: dict[str, sp.Expr]):
    wx = a * _cos((1, 0)) + fx * _cos((0, 1)) + eps * short["x"]
    wy = a * _sin((1, 0)) + fy * _sin((0, 1)) + eps * short["y"]
    wz = b + eps * short["z"]
    al = e * _cos((0, 1)) + eps * short["a"]
    return wx, wy, wz, al


@lru_cache(maxsize=1)
def zeroth_order() -> dict[str, sp.Expr]:
    """O(eps^0): f_x, f_y solving Eqs 15, 16, 19, 21 with the unperturbed form (Eq 26)."""
    wx, wy, wz, al = _ansatz(F_X, F_Y, dict.fromkeys(VARIABLES, 0))
    nd = P.printed_nondim()
    eqs = []
    for k in EQUATIONS:
        r0 = sp.expand(_substitute(nd[k], wx, wy, wz, al, _ddtau).subs(eps, 0))
        hs = harmonics(r0)
        for h in HARMONICS:
            eqs += [p for p in trig_parts(hs, h) if p != 0]
    (sol,) = sp.solve(eqs, [F_X, F_Y], dict=True)
    return {"f_x": sp.factor(sol[F_X]), "f_y": sp.factor(sol[F_Y])}


def _fxy_q():
    """f_x, f_y with 1/(gamma^2 - 1) written as the symbol q (polynomial bookkeeping)."""
    return e * g**2 * Iy * _Q, e * g**3 * Iy * _Q


@lru_cache(maxsize=1)
def forcing_harmonics() -> dict[str, set]:
    """Harmonics present in the O(eps) forcing (short-term variations set to zero)."""
    wx, wy, wz, al = _ansatz(*_fxy_q(), dict.fromkeys(VARIABLES, 0))
    nd = P.printed_nondim()
    out = {}
    for k in EQUATIONS:
        r1 = sp.diff(_substitute(nd[k], wx, wy, wz, al, _ddtau), eps).subs(eps, 0)
        out[k] = {h for h, c in harmonics(r1).items() if sp.expand(c.subs(_QSUB)) != 0}
    return out


@lru_cache(maxsize=1)
def harmonic_equations() -> dict[tuple, sp.Expr]:
    """O(eps) residual of Eqs 15, 16, 19, 21: {(eq, 'c'|'s', h): linear expression = 0}.

    Linear in the unknown coefficients and the secular rates (q = 1/(gamma^2 - 1) is kept
    as a symbol). Raises if the forcing has a harmonic outside :data:`HARMONICS`.
    """
    wx, wy, wz, al = _ansatz(*_fxy_q(), {v: _short_term(v) for v in VARIABLES})
    nd = P.printed_nondim()
    allowed = set(HARMONICS) | {(-m, -n) for m, n in HARMONICS}
    out = {}
    for k in EQUATIONS:
        r1 = sp.diff(_substitute(nd[k], wx, wy, wz, al, _ddtau), eps).subs(eps, 0)
        hs = harmonics(r1)
        if set(hs) - allowed:
            raise AssertionError(f"Eq {k}: harmonics outside HARMONICS: {set(hs) - allowed}")
        for h in HARMONICS:
            c, s = trig_parts(hs, h)
            out[(k, "c", h)] = c
            if h != (0, 0):
                out[(k, "s", h)] = s
    return out


@lru_cache(maxsize=1)
def first_order_solution() -> dict[sp.Symbol, sp.Expr]:
    """Secular rates and short-term coefficients; the five FREE ones stay as symbols.

    Keys are the rate symbols (xi1, psi1, A1_rate, B1_rate, E1_rate) and every unknown
    coefficient; values are in the base symbols and the free paper symbols (Omega_x1,
    Omega_x0, A0, A1, Omega_z0).
    """
    eqs = harmonic_equations()
    free = {unknown(*PAPER_TERMS[n]): _SYM[n] for n in FREE}
    out = {}
    for h in HARMONICS:
        block = [v.xreplace(free) for k, v in eqs.items() if k[2] == h]
        unk = [unknown(v, k, h) for v in VARIABLES for k in ("c", "s")
               if not (k == "s" and h == (0, 0)) and unknown(v, k, h) not in free]
        unk += list(SECULAR.get(h, ()))
        sols = sp.solve(block, unk, dict=True)
        if len(sols) != 1 or len(sols[0]) != len(unk):
            raise AssertionError(f"harmonic {h}: no unique solution for {unk}: {sols}")
        for u, v in sols[0].items():
            out[u] = sp.factor(v.subs(_QSUB))
    for u, s in free.items():
        out[u] = s
    return out


def rates() -> dict[str, sp.Expr]:
    """Eqs 35-37 derived: xi1, psi1 and the amplitude rates A1, B1, E1."""
    s = first_order_solution()
    return {"xi1": s[XI1], "psi1": s[PSI1], "A1_rate": s[A1_RATE], "B1_rate": s[B1_RATE],
            "E1_rate": s[E1_RATE]}


@lru_cache(maxsize=1)
def particular_coefficients() -> dict[str, sp.Expr]:
    """Paper-named short-term coefficients, the FREE ones left as their symbols.

    Also checks that no unknown outside :data:`PAPER_TERMS` is nonzero (the forms of
    Eqs 38-41 plus Omega_x6 sin(psi) and Omega_y6 cos(psi) are complete).
    """
    s = first_order_solution()
    named = {unknown(*t): n for n, t in PAPER_TERMS.items()}
    stray = [u for u, v in s.items() if u in set().union(*(
        {unknown(var, k, h) for var in VARIABLES for k in "cs"} for h in HARMONICS))
        and u not in named and v != 0]
    if stray:
        raise AssertionError(f"nonzero terms outside Eqs 38-41 + extras: {stray}")
    return {n: s[unknown(*t)] for n, t in PAPER_TERMS.items()}


# -- initial conditions ----------------------------------------------------------------
def initial_constants() -> dict[str, sp.Expr]:
    """(a, b, e, beta_x, beta_a) from the barred initial state (Eqs 22-25 at tau = 0).

    With (wx_0, wy_0, wz_0, alpha_0, alpha_p_0) the barred initial state:
    e cos(beta_a) = alpha_0, e sin(beta_a) = -alpha_p_0 / gamma (Eq 25 and its derivative),
    b = wz_0 (Eq 24), and since f_x cos(beta_a) = gamma^2 Iy alpha_0/(gamma^2 - 1),
    f_y sin(beta_a) = -gamma^2 Iy alpha_p_0/(gamma^2 - 1), Eqs 22-23 give
    a cos(beta_x) = wx_0 - gamma^2 Iy alpha_0/(gamma^2 - 1),
    a sin(beta_x) = wy_0 + gamma^2 Iy alpha_p_0/(gamma^2 - 1). Keys: the right-hand sides
    ``a_cos_beta_x, a_sin_beta_x, e_cos_beta_a, e_sin_beta_a, b`` and ``a, e`` (>= 0).
    """
    k = g**2 * Iy / (g**2 - 1)
    acx, asx = WX0 - k * AL0, WY0 + k * ALP0
    ecx, esx = AL0, -ALP0 / g
    return {"a_cos_beta_x": acx, "a_sin_beta_x": asx, "e_cos_beta_a": ecx,
            "e_sin_beta_a": esx, "b": WZ0, "a": sp.sqrt(acx**2 + asx**2),
            "e": sp.sqrt(ecx**2 + esx**2)}


def _value_at_zero(var: str, coeffs: dict[str, sp.Expr]) -> sp.Expr:
    """Short-term variation `var` at tau = 0 (xi = beta_x, psi = beta_a)."""
    out = sp.Integer(0)
    for n, (v, k, (m, j)) in PAPER_TERMS.items():
        if v == var:
            arg = m * beta_x + j * beta_a
            out += coeffs[n] * (sp.cos(arg) if k == "c" else sp.sin(arg))
    return out


def homogeneous_conditions(coeffs: dict[str, sp.Expr] | None = None,
                           first_order: bool = False) -> list[sp.Expr]:
    """The five initial conditions (expressions = 0) fixing the FREE coefficients.

    Omega_x(0), Omega_y(0), Omega_z(0), tilde-A(0) and
    nu_x d tilde-A/d xi(0) + nu_a d tilde-A/d psi(0) - e kappa sin(beta_a)
    (``first_order``: nu_x = 1, nu_a = gamma, kappa = psi1). ``coeffs`` defaults to the
    coefficient symbols (so the conditions read like Eqs 45, 47, 48, 57, 58).
    """
    c = coeffs if coeffs is not None else dict(_SYM)
    nx, na, kap = (1, g, rates()["psi1"]) if first_order else (NU_X, NU_A, KAPPA)
    # d tilde-A / d xi and d / d psi at 0, from tilde-A = A0 cos psi + A1 sin psi + A2 cos xi
    dxi = -c["A2"] * sp.sin(beta_x)
    dpsi = -c["A0"] * sp.sin(beta_a) + c["A1"] * sp.cos(beta_a)
    return [_value_at_zero("x", c), _value_at_zero("y", c), _value_at_zero("z", c),
            _value_at_zero("a", c), nx * dxi + na * dpsi - e * kap * sp.sin(beta_a)]


@lru_cache(maxsize=2)
def homogeneous_solution(first_order: bool = False) -> dict[str, sp.Expr]:
    """The FREE coefficients solved from :func:`homogeneous_conditions`, in terms of the
    other coefficient symbols (the structure of Eqs 45, 47, 48, 57, 58)."""
    part = particular_coefficients()
    # the relations between the xi-harmonics of Omega_y and the free ones (Eqs 59-60 derived)
    rel = {n: part[n] for n in ("Omega_y0", "Omega_y1")}
    c = dict(_SYM)
    c.update(rel)
    conds = homogeneous_conditions(c, first_order)
    unk = [_SYM[n] for n in FREE]
    (sol,) = sp.solve(conds, unk, dict=True, simplify=False)
    return {n: _tidy(sol[_SYM[n]]) for n in FREE}


def _tidy(expr: sp.Expr) -> sp.Expr:
    """Collect an expression by the coefficient symbols and simplify each factor."""
    d = sp.collect(sp.expand(expr), list(_SYM.values()), evaluate=False)
    one = {sp.sin(t) ** 2 + sp.cos(t) ** 2: 1 for t in (beta_x, beta_a)}
    return sp.Add(*[k * sp.factor(v).xreplace(one) for k, v in d.items()])


@lru_cache(maxsize=2)
def derived_coefficients(first_order: bool = False) -> dict[str, sp.Expr]:
    """Every coefficient of the derived solution in the base symbols (plus nu_x, nu_a,
    kappa unless ``first_order``), including Omega_x6, Omega_y6, xi1, psi1, f_x, f_y."""
    part = particular_coefficients()
    hom = homogeneous_solution(first_order)
    fixed = {n: v for n, v in part.items() if n not in FREE and not (v.free_symbols & {
        _SYM[f] for f in FREE})}
    out = dict(fixed)
    # tilde-A0, tilde-A1 and Omega_z0 need only fixed coefficients
    for n in ("A0", "A1", "Omega_z0"):
        out[n] = hom[n].xreplace({_SYM[k]: v for k, v in fixed.items()})
    dep = {n: v.xreplace({_SYM["A0"]: out["A0"], _SYM["A1"]: out["A1"]})
           for n, v in part.items() if n not in out and n not in ("Omega_x0", "Omega_x1",
                                                                   "Omega_y0", "Omega_y1")}
    out.update(dep)
    for n in ("Omega_x0", "Omega_x1"):
        out[n] = hom[n].xreplace({_SYM[k]: v for k, v in out.items()})
    for n in ("Omega_y0", "Omega_y1"):
        out[n] = part[n].xreplace({_SYM[k]: v for k, v in out.items()})
    zo = zeroth_order()
    r = rates()
    out.update({"f_x": zo["f_x"], "f_y": zo["f_y"], "xi1": r["xi1"], "psi1": r["psi1"]})
    return out


# -- lambdified versions (tests) --------------------------------------------------------
_ARGS = (*PK.BASE_SYMBOLS, NU_X, NU_A, KAPPA)


@lru_cache(maxsize=2)
def lambdified_derived(first_order: bool = False):
    """f(a, b, e, beta_x, beta_a, gamma, Ix, Iy, Iz, C, nu_x, nu_a, kappa) -> dict."""
    co = derived_coefficients(first_order)
    names = sorted(co)
    f = sp.lambdify(_ARGS, [co[n] for n in names], modules="numpy", cse=True)
    return lambda *args: dict(zip(names, f(*args), strict=True))


@lru_cache(maxsize=1)
def lambdified_printed():
    """f(a, b, e, beta_x, beta_a, gamma, Ix, Iy, Iz, C) -> dict of the printed formulas."""
    co = PK.printed_coefficients()
    names = sorted(co)
    f = sp.lambdify(PK.BASE_SYMBOLS, [co[n] for n in names], modules="numpy", cse=True)
    return lambda *args: dict(zip(names, f(*args), strict=True))


# -- exact linearisation (the improved variant's frequencies) ----------------------------
S_LAPLACE = sp.Symbol("s")  # d/dtau -> s in the linear system
_LX, _LY, _LA = sp.symbols("lin_x lin_y lin_alpha")  # barred perturbations


@lru_cache(maxsize=1)
def linearised_system() -> sp.Matrix:
    """3x3 matrix M(s) of the full equations linearised about the rigid spin, barred, exact
    in eps: rows x, y, alpha equations (Lagrange equations of :mod:`dualspin.audit.derivation`),
    columns (x, y, alpha) with x = omega_x_bar, y = omega_y_bar, alpha_bar ~ exp(s tau),
    about omega_x = omega_y = alpha = 0, omega_z_bar = b, I_r (omega_s + omega_z) = A
    omega_z'. Each row is divided by its Eq 14 scale (A eps omega_z'^2; alpha: times Iy_bar).
    """
    from dualspin.audit import derivation as Dv

    eqs = {k: sp.expand(Dv.to_symbols(v)) for k, v in Dv.derived_eom().items()}
    wx, wy, wz, ws = Dv.RATES
    wxd, wyd, wzd, wsd = Dv.RATES_DOT
    d, wzp = sp.Symbol("delta_lin"), sp.Symbol("omega_zp", positive=True)
    x, y, al, xp, yp, alp, alpp = sp.symbols("x y al xp yp alp alpp")
    sub = {wx: d * wzp * eps * x, wy: d * wzp * eps * y, wz: wzp * eps * b,
           ws: P.A * wzp / P.I_r - wzp * eps * b, wxd: d * wzp**2 * eps * xp,
           wyd: d * wzp**2 * eps * yp, wzd: 0, wsd: 0, Dv.ALPHA: d * al,
           Dv.ALPHA_DOT: d * wzp * alp, Dv.ALPHA_DDOT: d * wzp**2 * alpp}
    par = {P.I_x: P.A * eps * Ix, P.I_y: P.A * eps * Iy, P.I_z: P.A * eps * Iz,
           P.C: P.A * C, P.K_y: g**2 * Iy * wzp**2 * P.A * eps, P.T_tilde: 0,
           Dv.C_Y: 0}
    scale = {"omega_x": P.A * eps * wzp**2, "omega_y": P.A * eps * wzp**2,
             "alpha": P.A * eps * Iy * wzp**2}
    rows = []
    s = S_LAPLACE
    for k in ("omega_x", "omega_y", "alpha"):
        lin = sp.diff(eqs[k].xreplace(sub).xreplace(par), d).subs(d, 0)
        lin = sp.expand(sp.cancel(lin / scale[k]))
        rows.append([lin.coeff(xp) * s + lin.coeff(x), lin.coeff(yp) * s + lin.coeff(y),
                     lin.coeff(alpp) * s**2 + lin.coeff(alp) * s + lin.coeff(al)])
    return sp.Matrix(rows)


@lru_cache(maxsize=1)
def characteristic_coefficients() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """(c4, c2, c0) of det M(s) = c4 s^4 + c2 s^2 + c0 (odd powers vanish: checked)."""
    poly = sp.Poly(sp.expand(linearised_system().det(method="berkowitz")), S_LAPLACE)
    c = {m[0]: v for m, v in poly.terms()}
    if any(sp.expand(c.get(k, 0)) != 0 for k in (1, 3)):
        raise AssertionError("the linearised characteristic polynomial is not even in s")
    return tuple(c.get(k, sp.Integer(0)) for k in (4, 2, 0))


def characteristic_closed_form() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """The hand-written (c4, c2, c0) of :func:`dualspin.kbm.linear_frequencies`."""
    D = Dxz
    k = 1 + eps * (C - 1) * b
    G = eps * (D + Iy) * b
    h = eps**2 * D * b**2
    r = eps**2 * D * b / Iy
    return (1 - eps * Iy, g**2 - h / Iy + eps * h + k**2 + k * r * Iy + G * (k * eps + r),
            k**2 * (g**2 - h / Iy) - k * r * h)


@lru_cache(maxsize=1)
def linear_frequency_shifts() -> dict[str, sp.Expr]:
    """O(eps) shifts of the two linearised frequencies (must equal xi1(e = 0) and psi1)."""
    c4, c2, c0 = characteristic_coefficients()
    out = {}
    for name, w0 in (("nu_x1", sp.Integer(1)), ("nu_a1", g)):
        W = w0**2  # P(W) = c4 W^2 - c2 W + c0 with W = nu^2 (s = i nu)
        pw = sp.diff(c4 * W**2 - c2 * W + c0, eps).subs(eps, 0)
        dw = sp.diff(c4 * sp.Symbol("W") ** 2 - c2 * sp.Symbol("W") + c0, sp.Symbol("W"))
        w1 = -pw / dw.subs({sp.Symbol("W"): W, eps: 0})
        out[name] = sp.factor(sp.cancel(w1 / (2 * w0)))
    return out


# -- residuals ---------------------------------------------------------------------------
def _coefficient_values(coeffs: dict[str, sp.Expr], xi1, psi1) -> dict[sp.Symbol, sp.Expr]:
    """Unknown symbols of :func:`harmonic_equations` -> values (0 where a term is absent)."""
    out = {unknown(v, k, h): sp.Integer(0) for v in VARIABLES for k in "cs" for h in HARMONICS}
    for n, t in PAPER_TERMS.items():
        out[unknown(*t)] = coeffs.get(n, sp.Integer(0))
    out.update({XI1: xi1, PSI1: psi1, A1_RATE: 0, B1_RATE: 0, E1_RATE: 0})
    return out


@lru_cache(maxsize=2)
def first_order_residual(which: str = "printed") -> dict[tuple, sp.Expr]:
    """O(eps) residual harmonics {(eq, 'c'|'s', h): expr} of the printed or derived solution.

    The printed solution uses its own xi1, psi1 and coefficients (no Omega_x6, Omega_y6).
    Omega_x0, Omega_x1 and Omega_z0 are kept as free symbols (the homogeneous xi and
    constant terms; Omega_y0, Omega_y1 follow from them by Eqs 59-60), so an empty result
    holds whatever their initial-condition values; the derived solution (the particular
    coefficients with all five homogeneous ones free) must give an empty dict.
    """
    if which == "printed":
        raw = {k: v for k, (_, v) in PK.printed_equations().items()}
        for n in ("Omega_x0", "Omega_x1", "Omega_z0"):
            raw[n] = _SYM[n]
        co = PK.substitute_printed(raw)
        lt = PK.long_term()
        xi1, psi1 = lt["xi1"], lt["psi1"]
    elif which == "derived":
        co = particular_coefficients()
        xi1, psi1 = rates()["xi1"], rates()["psi1"]
    else:
        raise ValueError(f"which must be 'printed' or 'derived', got {which!r}")
    vals = _coefficient_values(co, xi1, psi1)
    out = {}
    for key, expr in harmonic_equations().items():
        r = sp.factor(sp.simplify(expr.xreplace(vals).subs(_QSUB)))
        if r != 0:
            out[key] = r
    return out


def _solution_functions(sol, i):
    """(wx, wy, wz, alpha, d/dtau) of point i of a KBMSolution, as sympy in xi, psi."""
    c = {k: float(np.ravel(v)[i]) for k, v in sol.constants.items()}
    k = {n: float(np.ravel(v)[i]) for n, v in sol.coefficients.items()}
    x, p = PK.xi, PK.psi
    ep = c["epsilon"]
    wx = (c["a"] * sp.cos(x) + c["f_x"] * sp.cos(p) + ep * (
        k["Omega_x0"] * sp.sin(x) + k["Omega_x1"] * sp.cos(x) + k["Omega_x2"] * sp.cos(p)
        + k["Omega_x3"] * sp.cos(3 * p) + k["Omega_x4"] * sp.cos(x + 2 * p)
        + k["Omega_x5"] * sp.cos(x - 2 * p) + k["Omega_x6"] * sp.sin(p)))
    wy = (c["a"] * sp.sin(x) + c["f_y"] * sp.sin(p) + ep * (
        k["Omega_y0"] * sp.cos(x) + k["Omega_y1"] * sp.sin(x) + k["Omega_y2"] * sp.sin(p)
        + k["Omega_y3"] * sp.sin(3 * p) + k["Omega_y4"] * sp.sin(x + 2 * p)
        + k["Omega_y5"] * sp.sin(x - 2 * p) + k["Omega_y6"] * sp.cos(p)))
    wz = c["b"] + ep * (k["Omega_z0"] + k["Omega_z1"] * sp.cos(2 * p)
                        + k["Omega_z2"] * sp.cos(x - p) + k["Omega_z3"] * sp.cos(x + p))
    al = c["e"] * sp.cos(p) + ep * (k["A0"] * sp.cos(p) + k["A1"] * sp.sin(p)
                                    + k["A2"] * sp.cos(x))
    nx, na = c["nu_precession"], c["nu_torsion"]

    def ddtau(f):
        return nx * sp.diff(f, x) + na * sp.diff(f, p)

    return wx, wy, wz, al, ddtau


def solution_residual(sol, n_points: int = 200, seed: int = 0) -> np.ndarray:
    """Max |residual| of Eqs 15, 16, 19, 21 (printed, eps kept as in the solution) over
    random phases (xi, psi), for every point of a (flattened) KBMSolution: shape (n, 4).

    Evaluated with the solution's own eps, rates and coefficients; a first-order-consistent
    solution leaves O(eps^2).
    """
    rng = np.random.default_rng(seed)
    xs, ps = rng.uniform(0, 2 * np.pi, (2, n_points))
    nd = P.printed_nondim()
    out = []
    for i in range(sol.mask.size):
        par = {s: float(np.ravel(sol.parameters[k])[i]) for s, k in (
            (eps, "epsilon"), (g, "gamma"), (Ix, "Ix"), (Iy, "Iy"), (Iz, "Iz"), (C, "C"))}
        wx, wy, wz, al, dd = _solution_functions(sol, i)
        row = []
        for k in EQUATIONS:
            r = _substitute(nd[k], wx, wy, wz, al, dd).xreplace(par)
            f = sp.lambdify((PK.xi, PK.psi), r, modules="numpy")
            row.append(float(np.max(np.abs(f(xs, ps)))))
        out.append(row)
    return np.array(out)


def residual_scaling(bar, init, epsilons=(0.02, 0.01, 0.005)) -> dict[str, list[float]]:
    """Max residual (over Eqs 15-21 and phases) of each variant at each eps (barred fixed)."""
    from dualspin import kbm

    bar = dict(bar.__dict__) if hasattr(bar, "__dict__") else dict(bar)
    out = {}
    for v in kbm.VARIANTS:
        res = []
        for ep in epsilons:
            sol = kbm.solve({**bar, "epsilon": ep}, init, v)
            res.append(float(solution_residual(sol).max()))
        out[v] = res
    return out


def initial_mismatch(case) -> dict[str, dict[str, float]]:
    """(solution at tau = 0 - barred initial state) / eps per variant and variable."""
    from dualspin import kbm
    from dualspin.model.scaling import barred_initial

    ini = barred_initial(case)
    ref = {"wx_bar": ini.wx, "wy_bar": ini.wy, "wz_bar": ini.wz, "alpha_bar": ini.alpha,
           "alpha_p_bar": ini.alpha_p}
    out = {}
    for v in kbm.VARIANTS:
        ev = kbm.solve_case(case, v).evaluate(0.0)
        out[v] = {k: (float(ev[k]) - r) / case.epsilon for k, r in ref.items()}
    return out


def phase_errors(case, tau_end: float = 2000.0, dtau: float = 0.5,
                 window: float = 100.0) -> dict[str, dict[str, float]]:
    """Phase errors [rad] of the xi and psi motions of each variant against the full
    equations (:func:`dualspin.model.integrate.simulate_tau`), averaged over the last ``window``.

    xi: the phase of (wx + i wy)_numerical * conj(wx + i wy)_variant (dominated by the
    a e^{i xi} term); psi: the same with alpha - i alpha'/gamma ~ e e^{i psi}. Both are
    unwrapped along tau; also the max |wx_bar error| over the window.
    """
    from dualspin import kbm
    from dualspin.model.integrate import simulate_tau
    from dualspin.model.scaling import omega_z_prime

    num = simulate_tau(case, tau_end, dtau)
    tau = num.tau.to_numpy()
    sel = tau >= tau_end - window
    zn = num.wx_bar.to_numpy() + 1j * num.wy_bar.to_numpy()
    gam = float(kbm.solve_case(case, "derived").constants["gamma"])
    an = num.alpha_bar.to_numpy() - 1j * num.alpha_dot.to_numpy() / omega_z_prime(case) / gam
    out = {}
    for v in (*kbm.VARIANTS, "unperturbed"):
        sol = kbm.solve_case(case, "derived" if v == "unperturbed" else v)
        ev = sol.unperturbed(tau) if v == "unperturbed" else sol.evaluate(tau)
        zm = ev["wx_bar"] + 1j * ev["wy_bar"]
        am = ev["alpha_bar"] - 1j * ev["alpha_p_bar"] / gam
        out[v] = {
            "xi": float(np.mean(np.unwrap(np.angle(zn * np.conj(zm)))[sel])),
            "psi": float(np.mean(np.unwrap(np.angle(an * np.conj(am)))[sel])),
            "max_wx_error": float(np.max(np.abs(ev["wx_bar"] - num.wx_bar.to_numpy())[sel])),
        }
    return out


# -- verdicts ----------------------------------------------------------------------------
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
        cpart, spart = trig_parts(hs, h)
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


def _case_values(case) -> dict[str, dict[str, float]]:
    from dualspin import kbm

    out = {}
    for v in ("printed", "derived"):
        sol = kbm.solve_case(case, v)
        out[v] = {**{k: float(x) for k, x in sol.coefficients.items()},
                  **{k: float(x) for k, x in sol.constants.items()}}
    return out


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


@lru_cache(maxsize=4)
def kbm_checks(case=None) -> list[dict]:
    """Verdicts on the printed Eqs 22-60 against the re-derived first-order solution.

    Items ``{"equation", "status", "printed", "derived", "evidence", "effect"}`` with status
    confirmed | differs | incomplete | not checkable. ``case`` (optional) adds the values
    of the differing coefficients at that case to ``effect``.
    """
    pr = PK.printed_coefficients()
    raw = {k: v for k, (_, v) in PK.printed_equations().items()}
    der = derived_coefficients(True)
    part = particular_coefficients()
    hom = homogeneous_solution(True)
    res = first_order_residual("printed")
    vals = _case_values(case) if case is not None else None
    out = []

    def at_case(*names):
        if vals is None:
            return ""
        parts = [f"{n}: printed {vals['printed'][n]:.6g}, derived {vals['derived'][n]:.6g}"
                 for n in names]
        return f" At case {case.name!r} (eps = {case.epsilon:g}): " + "; ".join(parts) + "."

    def resid(*keys):
        txt = [f"Eq {k[0]} {'cos' if k[1] == 'c' else 'sin'}({k[2][0]} xi + {k[2][1]} psi): "
               f"{res[k]}" for k in keys if k in res]
        return ("O(eps) residual of the printed solution: " + "; ".join(txt) + ".") if txt else ""

    def item(eq, status, printed, derived, evidence, effect):
        out.append({"equation": eq, "status": status, "printed": str(printed),
                    "derived": str(derived), "evidence": evidence, "effect": effect})

    zo = zeroth_order()
    ok26 = all(sp.simplify(zo[k] - PK.eq26()[k]) == 0 for k in ("f_x", "f_y"))
    item("22-25", "confirmed", PK.unperturbed(),
         "wx = a cos xi + f_x cos psi, wy = a sin xi + f_y sin psi, wz = b, alpha = e cos psi, "
         "xi = tau + beta_x, psi = gamma tau + beta_a",
         "The O(eps^0) parts of Eqs 15, 16, 19, 21 vanish for this form (free a, b, e, phases) "
         "exactly when f_x, f_y are those of Eq 26 (harmonic balance at O(1)). 'omega_z' t' and "
         "'gamma t' are tau and gamma tau (see OCR_FIXES).", "none")
    item("26", "confirmed" if ok26 else "differs", PK.eq26(), zo,
         "f_x, f_y solved from the O(eps^0) harmonic balance of Eqs 15-16 at cos/sin psi.",
         "none")
    item("27-34", "confirmed", PK.ansatz(), "same (with Omega_x6, Omega_y6 added, Eqs 38-39)",
         "standard KBM form; the harmonic content of the O(eps) forcing is "
         f"{ {k: sorted(v) for k, v in forcing_harmonics().items()} } (m, n of m xi + n psi).",
         "none")
    r = rates()
    lt = PK.long_term()
    item("35", "confirmed" if all(r[k] == 0 for k in ("A1_rate", "B1_rate", "E1_rate"))
         else "differs", "A1 = B1 = E1 = 0", {k: r[k] for k in ("A1_rate", "B1_rate", "E1_rate")},
         "secular (resonant) terms: sin(xi) part of the xi solvability condition gives A1 = 0, "
         "sin(psi) part of Eq 19 gives E1 = 0, the constant part of Eq 21 gives B1 = 0.", "none")
    for eq, name in (("36", "xi1"), ("37", "psi1")):
        same = sp.simplify(lt[name] - r[name]) == 0
        item(eq, "confirmed" if same else "differs", lt[name], sp.factor(r[name]),
             f"removing the resonant cos({'xi' if name == 'xi1' else 'psi'}) forcing; the exact "
             "linearisation about the rigid spin has the same O(eps) frequency shift at e = 0 "
             f"({linear_frequency_shifts()['nu_x1' if name == 'xi1' else 'nu_a1']}).", "none")
    x6, y6 = part["Omega_x6"], part["Omega_y6"]
    for eq, var, term, ex in (("38", "Omega_x", "Omega_x6 sin(psi)", x6),
                              ("39", "Omega_y", "Omega_y6 cos(psi)", y6)):
        item(eq, "incomplete", PK.short_term_forms()["wx" if var == "Omega_x" else "wy"],
             f"Eq {eq} + {term}, {term.split()[0]} = {ex} (A1 = tilde-A1)",
             "The homogeneous tip term tilde-A1 sin(psi) (Eq 41, nonzero by Eq 48) forces Eq 16 "
             "at sin(psi) through Iy alpha'', which needs Omega_x6 sin(psi) in Omega_x and "
             "Omega_y6 cos(psi) in Omega_y; no other harmonic is missing. "
             + resid(("16", "s", (0, 1))),
             "zero when tilde-A1 = 0 (e.g. beta_x = beta_a = 0, the paper case); otherwise an "
             "O(eps) residual and an O(eps) error in the rates." + at_case("A1"))
    item("40", "confirmed", PK.short_term_forms()["wz"], "same",
         f"Eq 21 is forced at {sorted(forcing_harmonics()['21'])}; (0, 0) is resonant (B1 = 0, "
         "homogeneous Omega_z0).", "none")
    item("41", "confirmed", PK.short_term_forms()["alpha"], "same",
         f"Eq 19 is forced at {sorted(forcing_harmonics()['19'])}; psi is resonant "
         "(psi1, E1 and the homogeneous A0, A1).", "none")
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
        item(eq, "confirmed" if same else "differs", p, sp.factor(d),
             "particular solution of the harmonic" + (
                 " (relation between the xi terms of Omega_y and Omega_x)"
                 if eq in ("59", "60") else "") + "." + diff + (" " + note if not same else "")
             + (" " + resid(own) if not same else ""),
             "none" if same else _EFFECTS.get(eq, "the printed coefficient is wrong at O(eps).")
             + ("" if same else at_case(name)))
    # Omega_z0 (Eq 45)
    same45 = sp.simplify(hom["Omega_z0"] - raw["Omega_z0"]) == 0
    item("45", "confirmed" if same45 else "differs", raw["Omega_z0"], hom["Omega_z0"],
         "Omega_z(0) = 0 solved for the homogeneous constant Omega_z0.", "none")
    # tilde-A0, tilde-A1 (Eqs 47-48)
    for eq, name in (("47", "A0"), ("48", "A1")):
        same = _same(pr[name], der[name])
        item(eq, "confirmed" if same else "differs", raw[name], hom[name],
             "tilde-A(0) = 0 and the tip rate alpha'(0) solved for the homogeneous A0, A1. "
             f"printed - derived = {sp.factor(sp.simplify(pr[name] - der[name]))}. "
             + _NOTES["47"] + (" Eq 48 is printed as 'A_1' (OCR_FIXES)." if eq == "48" else ""),
             "none when sin(beta_a) = 0 (alpha'(0) = 0, as in the paper case); otherwise an "
             "O(eps) error e psi1 sin(beta_a) in alpha'(0) and the O(eps) phase of the tip."
             + at_case(name))
    # Omega_x2, Omega_y2 (Eqs 49-50)
    for eq, name, resp in (("49", "Omega_x2", "f_x"), ("50", "Omega_y2", "f_y")):
        d0 = part[name].xreplace({_SYM["A0"]: 0})
        same0 = sp.simplify(pr[name] - d0) == 0
        status = "incomplete" if same0 else "differs"
        item(eq, status, pr[name], f"{sp.factor(d0)} + ({resp}/e) A0",
             f"printed - derived particular part = {sp.factor(sp.simplify(pr[name] - d0))}. "
             + _NOTES[eq]
             # a printed particular part that is exact leaves no residual of its own
             + ("" if same0 else " " + resid(("15", "s", (0, 1)), ("16", "c", (0, 1)))),
             "O(eps) error in the cos(psi) / sin(psi) amplitudes of the rates and an O(eps) "
             "initial mismatch through Eqs 57-58." + at_case(name))
    # Omega_x0, Omega_x1 (Eqs 57-58): structure, given the printed form (no x6, y6 terms)
    given = {_SYM["Omega_x6"]: 0, _SYM["Omega_y6"]: 0}
    for eq, name in (("57", "Omega_x0"), ("58", "Omega_x1")):
        structural = hom[name].xreplace(given)
        diff = beta_harmonics(raw[name] - structural)
        lit = ""
        if eq == "58":
            lit_diff = beta_harmonics(PK.omega_x1_ocr_literal() - structural)
            lit = f" The OCR-literal Eq 58 would differ by {lit_diff} instead."
        item(eq, "differs" if diff != 0 else "confirmed", raw[name], structural,
             _NOTES["57"] + " Printed - constraint solution (same coefficient symbols, no "
             f"Omega_x6/Omega_y6 terms) = {diff}." + lit
             + " With the derived coefficients the full expressions differ further (Eqs 49-50, "
             "55-56, 38-39, 47-48).",
             "the printed solution does not meet Omega_x(0) = Omega_y(0) = 0: an O(eps) initial "
             "mismatch of the rates (wx_bar(0) off by eps a (e^2 (Ix - Iz) - 2 Iy/(gamma^2-1))/8 "
             "when beta_x = beta_a = 0)." + at_case(name))
    order = {k: i for i, k in enumerate(
        ["22-25", "26", "27-34", "35", "36", "37", "38", "39", "40", "41",
         *[str(n) for n in range(42, 61)]])}
    return sorted(out, key=lambda d: order[d["equation"]])


def audit(case, tau_window: float = 100.0, tau_long: float = 2000.0) -> dict:
    """Everything the KBM audit reports for one case, JSON-ready.

    checks (:func:`kbm_checks`), the printed solution's O(eps) residual harmonics, the
    residual scaling with eps (barred parameters fixed), the initial mismatch / eps, the
    max error of each variant against the full equations on [0, tau_window], and the phase
    errors at tau_long (:func:`phase_errors`).
    """
    from dualspin import kbm
    from dualspin.model.integrate import simulate_tau
    from dualspin.model.scaling import barred, barred_initial

    num = simulate_tau(case, tau_window, 0.05)
    tau = num.tau.to_numpy()
    errors = {}
    for v in kbm.VARIANTS:
        ev = kbm.solve_case(case, v).evaluate(tau)
        errors[v] = {k: float(np.max(np.abs(ev[k] - num[k].to_numpy())))
                     for k in ("wx_bar", "wy_bar", "wz_bar", "alpha_bar")}
    return {
        "case": case.name,
        "checks": kbm_checks(case),
        "printed_first_order_residual": {
            f"Eq {k[0]} {'cos' if k[1] == 'c' else 'sin'}({k[2][0]} xi + {k[2][1]} psi)": str(v)
            for k, v in first_order_residual("printed").items()},
        "derived_first_order_residual_is_zero": first_order_residual("derived") == {},
        "residual_scaling": {"epsilon": [0.02, 0.01, 0.005],
                             **residual_scaling(barred(case), barred_initial(case))},
        "initial_mismatch_over_eps": initial_mismatch(case),
        "max_error_vs_numerical": {"tau_window": tau_window, **errors},
        "phase_errors": {"tau_end": tau_long, **phase_errors(case, tau_long, 0.5)},
    }


#: a generic regular point (barred; beta_x, beta_a != 0) for checks that need numbers
PROBE_BAR = {"Ix": 4.4, "Iy": 3.5, "Iz": 3.2, "C": 5 / 3, "gamma": 0.3, "epsilon": 0.01}
PROBE_INIT = {"wx": 0.6, "wy": 0.1, "wz": 0.9, "alpha": 0.1, "alpha_p": 0.02}


def numeric_tie(n: int = 50, seed: int = 0) -> dict:
    """Max relative difference of :mod:`dualspin.kbm` from the lambdified symbolic
    coefficients (every variant, random regular points with beta_x, beta_a != 0)."""
    from dualspin import kbm

    rng = np.random.default_rng(seed)
    bar = {"Ix": rng.uniform(1, 6, n), "Iy": rng.uniform(1, 6, n), "Iz": rng.uniform(1, 6, n),
           "C": rng.uniform(0.5, 2, n), "gamma": rng.choice([0.25, 0.6, 1.7], n)
           * rng.uniform(0.8, 1.2, n), "epsilon": rng.uniform(0.002, 0.03, n)}
    ini = {"wx": rng.normal(size=n), "wy": rng.normal(size=n), "wz": rng.normal(size=n),
           "alpha": rng.normal(0, 0.1, n), "alpha_p": rng.normal(0, 0.1, n)}
    worst = 0.0
    for v in kbm.VARIANTS:
        sol = kbm.solve(bar, ini, v, max_first_order=None)
        c = sol.constants
        args = [c["a"], c["b"], c["e"], c["beta_x"], c["beta_a"], bar["gamma"], bar["Ix"],
                bar["Iy"], bar["Iz"], bar["C"]]
        if v == "printed":
            ref = lambdified_printed()(*args)
        else:
            kap = (c["nu_torsion"] - bar["gamma"]) / bar["epsilon"]
            ref = lambdified_derived()(*args, c["nu_precession"], c["nu_torsion"], kap)
        for name, val in ref.items():
            got = sol.coefficients.get(name, c.get(name))
            worst = max(worst, float(np.max(np.abs(got - val) / (1.0 + np.abs(val)))))
    return {"max_rel_diff": worst, "points": n, "variants": list(kbm.VARIANTS),
            "what": "dualspin.kbm coefficients vs lambdified derivation_kbm / paper_kbm "
                    "(|diff| / (1 + |value|))"}


@lru_cache(maxsize=1)
def residual_summary() -> dict[str, str]:
    """Readable residual and initial-condition facts of the three variants (JSON-ready)."""
    from dualspin import kbm

    pr = first_order_residual("printed")
    out = {
        "derived, O(eps) residual of Eqs 15, 16, 19, 21 (symbolic, every harmonic)":
            "0" if first_order_residual("derived") == {} else "NONZERO",
        "printed, O(eps) residual (symbolic)": "; ".join(
            f"Eq {k[0]} {'cos' if k[1] == 'c' else 'sin'}({k[2][0]} xi + {k[2][1]} psi): {v}"
            for k, v in pr.items()),
    }
    eps_list = (0.02, 0.01, 0.005)
    rs = residual_scaling(PROBE_BAR, PROBE_INIT, eps_list)
    for v, r in rs.items():
        slope = np.log2(r[0] / r[-1]) / np.log2(eps_list[0] / eps_list[-1])
        out[f"{v}, max residual at eps = {eps_list} (probe point)"] = (
            ", ".join(f"{x:.3g}" for x in r) + f" (order {slope:.2f})")
    for v in kbm.VARIANTS:
        ev = kbm.solve(PROBE_BAR, PROBE_INIT, v).evaluate(0.0)
        mis = {k: (float(ev[k]) - PROBE_INIT[i]) / PROBE_BAR["epsilon"] for k, i in (
            ("wx_bar", "wx"), ("wy_bar", "wy"), ("wz_bar", "wz"), ("alpha_bar", "alpha"),
            ("alpha_p_bar", "alpha_p"))}
        out[f"{v}, initial mismatch / eps (probe point)"] = ", ".join(
            f"{k} {x:.3g}" for k, x in mis.items())
    out["probe point"] = f"bar {PROBE_BAR}, init {PROBE_INIT}"
    return out
