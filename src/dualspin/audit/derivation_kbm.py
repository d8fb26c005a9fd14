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

#: the derived short-term forms: Eqs 38-41 plus Omega_x6 sin(psi) in Omega_x and
#: Omega_y6 cos(psi) in Omega_y, which the derivation finds (:func:`particular_coefficients`)
EXTRA_TERMS = {"Omega_x6": ("x", "s", (0, 1)), "Omega_y6": ("y", "c", (0, 1))}
TERMS = {n: t for v in VARIABLES for n, t in (*PK.SHORT_TERMS.items(), *EXTRA_TERMS.items())
         if t[0] == v}
FREE = ("Omega_x1", "Omega_x0", "A0", "A1", "Omega_z0")  # the homogeneous coefficients
SECULAR = {(1, 0): (XI1, A1_RATE), (0, 1): (PSI1, E1_RATE), (0, 0): (B1_RATE,)}
SYMBOLS = {**PK.COEFFICIENT_SYMBOLS, **{n: sp.Symbol(n, real=True) for n in EXTRA_TERMS}}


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


def substitute(nd: sp.Expr, wx, wy, wz, al, ddtau) -> sp.Expr:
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
    """Eqs 27-30 (:func:`dualspin.audit.paper_kbm.solution_form`) in exponential form:
    (wx, wy, wz, alpha)."""
    form = PK.solution_form(a, b, e, fx, fy, eps, short,
                            lambda kind, h: _cos(h) if kind == "c" else _sin(h))
    return form["wx"], form["wy"], form["wz"], form["alpha"]


@lru_cache(maxsize=1)
def _zeroth_order_balance() -> dict[tuple, sp.Expr]:
    """O(eps^0) residual {(eq, 'c'|'s', h): expr} of Eqs 15, 16, 19, 21 for the unperturbed
    form (Eqs 22-25) with the forced amplitudes as the symbols f_x, f_y."""
    wx, wy, wz, al = _ansatz(F_X, F_Y, dict.fromkeys(VARIABLES, 0))
    nd = P.printed_nondim()
    out = {}
    for k in EQUATIONS:
        hs = harmonics(sp.expand(substitute(nd[k], wx, wy, wz, al, _ddtau).subs(eps, 0)))
        for h in HARMONICS:
            for kind, part in zip("cs", trig_parts(hs, h), strict=True):
                out[(k, kind, h)] = part
    return out


@lru_cache(maxsize=1)
def zeroth_order() -> dict[str, sp.Expr]:
    """O(eps^0): f_x, f_y solving Eqs 15, 16, 19, 21 with the unperturbed form (Eq 26)."""
    eqs = [p for p in _zeroth_order_balance().values() if p != 0]
    (sol,) = sp.solve(eqs, [F_X, F_Y], dict=True)
    return {"f_x": sp.factor(sol[F_X]), "f_y": sp.factor(sol[F_Y])}


def zeroth_order_residual(fx, fy) -> dict[tuple, sp.Expr]:
    """The nonzero O(eps^0) residual harmonics of Eqs 22-25 with amplitudes fx, fy (empty
    when they solve the O(1) problem, as Eq 26's do)."""
    out = {}
    for key, part in _zeroth_order_balance().items():  # linear in F_X, F_Y
        r = sp.factor(sp.simplify(part.xreplace({F_X: fx, F_Y: fy})))
        if r != 0:
            out[key] = r
    return out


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
        r1 = sp.diff(substitute(nd[k], wx, wy, wz, al, _ddtau), eps).subs(eps, 0)
        out[k] = {h for h, c in harmonics(r1).items() if sp.expand(c.subs(_QSUB)) != 0}
    return out


@lru_cache(maxsize=1)
def _first_order_harmonics() -> dict[str, dict]:
    """Laurent coefficients of the O(eps) residual of each equation with the full ansatz."""
    wx, wy, wz, al = _ansatz(*_fxy_q(), {v: _short_term(v) for v in VARIABLES})
    nd = P.printed_nondim()
    return {k: harmonics(sp.diff(substitute(nd[k], wx, wy, wz, al, _ddtau), eps).subs(eps, 0))
            for k in EQUATIONS}


def forcing_outside() -> dict[str, set]:
    """Harmonics of the O(eps) residual that the ansatz (:data:`HARMONICS`) cannot balance."""
    allowed = set(HARMONICS) | {(-m, -n) for m, n in HARMONICS}
    return {k: set(hs) - allowed for k, hs in _first_order_harmonics().items()
            if set(hs) - allowed}


@lru_cache(maxsize=1)
def harmonic_equations() -> dict[tuple, sp.Expr]:
    """O(eps) residual of Eqs 15, 16, 19, 21: {(eq, 'c'|'s', h): linear expression = 0}.

    Linear in the unknown coefficients and the secular rates (q = 1/(gamma^2 - 1) is kept
    as a symbol). Raises if the forcing has a harmonic outside :data:`HARMONICS`.
    """
    if forcing_outside():
        raise AssertionError(f"harmonics outside HARMONICS: {forcing_outside()}")
    out = {}
    for k, hs in _first_order_harmonics().items():
        for h in HARMONICS:
            c, s = trig_parts(hs, h)
            out[(k, "c", h)] = c
            if h != (0, 0):
                out[(k, "s", h)] = s
    return out


@lru_cache(maxsize=1)
def _harmonic_solutions() -> dict[tuple, dict | None]:
    """Each harmonic's block solved for its unknowns and secular rates (None: not unique)."""
    eqs = harmonic_equations()
    free = {unknown(*TERMS[n]): SYMBOLS[n] for n in FREE}
    out = {}
    for h in HARMONICS:
        block = [v.xreplace(free) for k, v in eqs.items() if k[2] == h]
        unk = [unknown(v, k, h) for v in VARIABLES for k in ("c", "s")
               if not (k == "s" and h == (0, 0)) and unknown(v, k, h) not in free]
        unk += list(SECULAR.get(h, ()))
        sols = sp.solve(block, unk, dict=True)
        out[h] = sols[0] if len(sols) == 1 and len(sols[0]) == len(unk) else None
    return out


def unsolved_harmonics() -> list[tuple]:
    """Harmonics whose secular / short-term block has no unique solution (empty: the rates
    of Eqs 32-34 absorb every resonance)."""
    return [h for h, sol in _harmonic_solutions().items() if sol is None]


@lru_cache(maxsize=1)
def first_order_solution() -> dict[sp.Symbol, sp.Expr]:
    """Secular rates and short-term coefficients; the five FREE ones stay as symbols.

    Keys are the rate symbols (xi1, psi1, A1_rate, B1_rate, E1_rate) and every unknown
    coefficient; values are in the base symbols and the free paper symbols (Omega_x1,
    Omega_x0, A0, A1, Omega_z0).
    """
    if unsolved_harmonics():
        raise AssertionError(f"harmonics without a unique solution: {unsolved_harmonics()}")
    out = {}
    for sol in _harmonic_solutions().values():
        for u, v in sol.items():
            out[u] = sp.factor(v.subs(_QSUB))
    for n in FREE:
        out[unknown(*TERMS[n])] = SYMBOLS[n]
    return out


def derived_terms() -> set[tuple]:
    """(variable, 'c' | 's', harmonic) of every short-term term the derivation leaves nonzero."""
    s = first_order_solution()
    return {(v, k, h) for v in VARIABLES for k in "cs" for h in HARMONICS
            if s.get(unknown(v, k, h), 0) != 0}


def rates() -> dict[str, sp.Expr]:
    """Eqs 35-37 derived: xi1, psi1 and the amplitude rates A1, B1, E1."""
    s = first_order_solution()
    return {"xi1": s[XI1], "psi1": s[PSI1], "A1_rate": s[A1_RATE], "B1_rate": s[B1_RATE],
            "E1_rate": s[E1_RATE]}


@lru_cache(maxsize=1)
def particular_coefficients() -> dict[str, sp.Expr]:
    """Paper-named short-term coefficients, the FREE ones left as their symbols.

    Also checks that no unknown outside :data:`TERMS` is nonzero (the forms of
    Eqs 38-41 plus Omega_x6 sin(psi) and Omega_y6 cos(psi) are complete).
    """
    s = first_order_solution()
    named = {unknown(*t): n for n, t in TERMS.items()}
    stray = [u for u, v in s.items() if u in set().union(*(
        {unknown(var, k, h) for var in VARIABLES for k in "cs"} for h in HARMONICS))
        and u not in named and v != 0]
    if stray:
        raise AssertionError(f"nonzero terms outside Eqs 38-41 + extras: {stray}")
    return {n: s[unknown(*t)] for n, t in TERMS.items()}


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
    return PK.short_term(var, TERMS, coeffs, (beta_x, beta_a))


def short_term_expressions(coeffs: dict) -> dict[str, sp.Expr]:
    """The derived short-term forms x, y, z, a (Eqs 38-41 + extras) in xi, psi."""
    return {v: PK.short_term(v, TERMS, coeffs) for v in VARIABLES}


def homogeneous_conditions(coeffs: dict[str, sp.Expr] | None = None,
                           first_order: bool = False) -> list[sp.Expr]:
    """The five initial conditions (expressions = 0) fixing the FREE coefficients.

    Omega_x(0), Omega_y(0), Omega_z(0), tilde-A(0) and
    nu_x d tilde-A/d xi(0) + nu_a d tilde-A/d psi(0) - e kappa sin(beta_a)
    (``first_order``: nu_x = 1, nu_a = gamma, kappa = psi1). ``coeffs`` defaults to the
    coefficient symbols (so the conditions read like Eqs 45, 47, 48, 57, 58).
    """
    c = coeffs if coeffs is not None else dict(SYMBOLS)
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
    c = dict(SYMBOLS)
    c.update(rel)
    conds = homogeneous_conditions(c, first_order)
    unk = [SYMBOLS[n] for n in FREE]
    (sol,) = sp.solve(conds, unk, dict=True, simplify=False)
    return {n: _tidy(sol[SYMBOLS[n]]) for n in FREE}


def _tidy(expr: sp.Expr) -> sp.Expr:
    """Collect an expression by the coefficient symbols and simplify each factor."""
    d = sp.collect(sp.expand(expr), list(SYMBOLS.values()), evaluate=False)
    one = {sp.sin(t) ** 2 + sp.cos(t) ** 2: 1 for t in (beta_x, beta_a)}
    return sp.Add(*[k * sp.factor(v).xreplace(one) for k, v in d.items()])


@lru_cache(maxsize=2)
def derived_coefficients(first_order: bool = False) -> dict[str, sp.Expr]:
    """Every coefficient of the derived solution in the base symbols (plus nu_x, nu_a,
    kappa unless ``first_order``), including Omega_x6, Omega_y6, xi1, psi1, f_x, f_y."""
    part = particular_coefficients()
    hom = homogeneous_solution(first_order)
    fixed = {n: v for n, v in part.items() if n not in FREE and not (v.free_symbols & {
        SYMBOLS[f] for f in FREE})}
    out = dict(fixed)
    # tilde-A0, tilde-A1 and Omega_z0 need only fixed coefficients
    for n in ("A0", "A1", "Omega_z0"):
        out[n] = hom[n].xreplace({SYMBOLS[k]: v for k, v in fixed.items()})
    dep = {n: v.xreplace({SYMBOLS["A0"]: out["A0"], SYMBOLS["A1"]: out["A1"]})
           for n, v in part.items() if n not in out and n not in ("Omega_x0", "Omega_x1",
                                                                   "Omega_y0", "Omega_y1")}
    out.update(dep)
    for n in ("Omega_x0", "Omega_x1"):
        out[n] = hom[n].xreplace({SYMBOLS[k]: v for k, v in out.items()})
    for n in ("Omega_y0", "Omega_y1"):
        out[n] = part[n].xreplace({SYMBOLS[k]: v for k, v in out.items()})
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
    for n, t in TERMS.items():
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
            raw[n] = SYMBOLS[n]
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
