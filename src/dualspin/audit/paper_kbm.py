"""The paper's printed KBM solution as sympy data (Eqs 22-26, 27-34, 35-37, 38-41, 42-60).

Everything is transcribed AS PRINTED in Stabb & Schlack (1993); only OCR and typesetting
slips that are unambiguous are corrected, each listed in :data:`OCR_FIXES`. Suspected
misprints of the authors (wrong signs, missing factors, missing terms) are kept as printed;
:mod:`dualspin.audit.derivation_kbm` re-derives the solution and
:mod:`dualspin.audit.kbm_verdicts` gives the verdicts.

Symbols: the barred parameters and ``gamma``, ``epsilon``, ``tau`` are those of
:mod:`dualspin.audit.paper`; the constants of the solution are ``a, b, e, beta_x, beta_a``
(``beta_q`` of the OCR is ``beta_a``); ``xi, psi`` are the phases of Eqs 31-33. The
coefficients of Eqs 38-41 are the symbols :data:`COEFFICIENT_SYMBOLS` (names
``Omega_x0 .. Omega_x5, Omega_y0 .. Omega_y5, Omega_z0 .. Omega_z3, A0, A1, A2`` where
``A0, A1, A2`` are the tilde-A coefficients of Eq 41).
"""

from __future__ import annotations

import sympy as sp

from dualspin.audit.paper import C_bar, I_x_bar, I_y_bar, I_z_bar, epsilon, gamma, tau

a, b, e = sp.symbols("a b e", real=True)
beta_x, beta_a = sp.symbols("beta_x beta_a", real=True)
xi, psi = sp.symbols("xi psi", real=True)
xi1, psi1 = sp.symbols("xi1 psi1", real=True)

#: (a, b, e, beta_x, beta_a, gamma, Ix, Iy, Iz, C): the arguments of every coefficient.
BASE_SYMBOLS = (a, b, e, beta_x, beta_a, gamma, I_x_bar, I_y_bar, I_z_bar, C_bar)

COEFFICIENT_NAMES = (
    *(f"Omega_x{i}" for i in range(6)),
    *(f"Omega_y{i}" for i in range(6)),
    *(f"Omega_z{i}" for i in range(4)),
    "A0", "A1", "A2",
)
COEFFICIENT_SYMBOLS = {n: sp.Symbol(n, real=True) for n in COEFFICIENT_NAMES}
_S = COEFFICIENT_SYMBOLS

OCR_FIXES = [
    {
        "equation": "22-25",
        "printed": r"a\cos(\omega_z' t + \beta_x), f_x\cos(\gamma t + \beta_a), "
        r"e\cos(\gamma t + \beta_a)",
        "read_as": "a cos(tau + beta_x), f_x cos(gamma tau + beta_a), e cos(gamma tau + beta_a)",
        "reason": "omega_z' t = tau by Eq 14 and the barred equations are in tau, so the "
        "'t' multiplying gamma is tau (Eq 31 writes the same phases as tau + beta_x, "
        "gamma tau + beta_a)",
    },
    {
        "equation": "23, 26, 37, 39",
        "printed": r"\bar\omega_v, f_v, \Omega_{v3}",
        "read_as": "omega_y_bar, f_y, Omega_y3",
        "reason": "OCR reads the subscript y as v/nu; Eq 26 defines only f_x and f_y",
    },
    {
        "equation": "33, 45, 47, 48, 57, 58",
        "printed": r"\beta_q",
        "read_as": "beta_a",
        "reason": "OCR of the subscript a; Eq 31 defines psi = gamma tau + beta_a and there "
        "is no other phase constant",
    },
    {
        "equation": "33, 34",
        "printed": r"d\psi/dt, da/dt, db/dt, de/dt",
        "read_as": "d/dtau",
        "reason": "the solution is in tau (Eq 32 has d xi/d tau); d/dt would mix the scales",
    },
    {
        "equation": "48",
        "printed": r"A_1 = \tilde A_2[-\cos\beta_x\sin\beta_q + (1/\gamma)\sin\beta_x\cos\beta_q]",
        "read_as": "tilde-A_1 = ... (the coefficient of sin psi in Eq 41)",
        "reason": "the tilde is lost: A_1 of Eq 34 is the rate da/dtau, which Eq 35 sets to "
        "0; Eq 48 sits between tilde-A_0 (Eq 47) and the Omega coefficients and has the "
        "form that makes tilde-A(0) = 0 with Eq 47",
    },
    {
        "equation": "58",
        "printed": r"- [2(\gamma^2-1)(\Omega_{y3}-\Omega_{x3})]\cos(\beta_x+3\beta_q)  "
        r"(4th line)",
        "read_as": r"- [2(\gamma^2-1)(\Omega_{y2}+\Omega_{x2})]\cos(\beta_x-\beta_q)",
        "reason": "Eq 58 is printed line by line parallel to Eq 57, whose 4th line is "
        r"-[2(gamma^2-1)(Omega_y2+Omega_x2)] sin(beta_x-beta_q); the OCR line repeats the "
        "next line with the opposite sign, so read literally the two would cancel and Eq 58 "
        "would have no beta_x+3beta_a term and no beta_x-beta_a term, while solving the "
        "printed constraint Omega_x(0) = Omega_y(0) = 0 with Eqs 38, 39, 59, 60 gives "
        "exactly -(Omega_y2+Omega_x2)/2 cos(beta_x-beta_a) there (see "
        "kbm_verdicts.kbm_checks, Eq 58). The literal line is kept in "
        "omega_x1_ocr_literal()",
    },
    {
        "equation": "58",
        "printed": r"+ [2(\gamma^2-1)(\Omega_{y4}-\Omega_{x4})]\cos(2\beta_x+2\beta_q)  "
        r"(7th and 8th lines, identical)",
        "read_as": "one such line",
        "reason": "two consecutive identical lines: an OCR duplication (Eq 57 has the term "
        "once, and the printed constraint produces it once)",
    },
]


def trig(kind: str, h: tuple[int, int], phases: tuple = (xi, psi)) -> sp.Expr:
    """cos (``kind`` 'c') or sin ('s') of m xi + n psi, h = (m, n), at ``phases`` (xi, psi)."""
    arg = h[0] * phases[0] + h[1] * phases[1]
    return sp.cos(arg) if kind == "c" else sp.sin(arg)


def solution_form(a, b, e, f_x, f_y, eps, short: dict, trig=trig) -> dict[str, sp.Expr]:
    """Eqs 27-30, the one definition of the solution's form:

        omega_x = a cos xi + f_x cos psi + eps Omega_x,  omega_y = a sin xi + f_y sin psi
        + eps Omega_y,  omega_z = b + eps Omega_z,  alpha = e cos psi + eps tilde-A,

    (Eqs 22-25 at eps = 0), with the short-term variations ``short`` under the keys x, y, z,
    a (Omega_x, Omega_y, Omega_z, tilde-A) and ``trig(kind, (m, n))`` the cos / sin of
    m xi + n psi (:func:`trig`; the derivation passes its exponential form).
    """
    return {
        "wx": a * trig("c", (1, 0)) + f_x * trig("c", (0, 1)) + eps * short["x"],
        "wy": a * trig("s", (1, 0)) + f_y * trig("s", (0, 1)) + eps * short["y"],
        "wz": b + eps * short["z"],
        "alpha": e * trig("c", (0, 1)) + eps * short["a"],
    }


def unperturbed() -> dict[str, sp.Expr]:
    """Eqs 22-25: the unperturbed (rigid, axisymmetric) solution, functions of ``tau``."""
    def at_tau(kind, h):
        return trig(kind, h, (tau + beta_x, gamma * tau + beta_a))

    f = eq26()
    return solution_form(a, b, e, f["f_x"], f["f_y"], 0, dict.fromkeys("xyza", 0), at_tau)


def eq26() -> dict[str, sp.Expr]:
    """Eq 26: the forced amplitudes f_x, f_y of the rates."""
    return {
        "f_x": e * gamma**2 * I_y_bar / (gamma**2 - 1),
        "f_y": e * gamma**3 * I_y_bar / (gamma**2 - 1),
    }


def ansatz() -> dict[str, sp.Expr]:
    """Eqs 27-30 with the short-term variations of Eqs 38-41 (coefficient symbols)."""
    f = eq26()
    return solution_form(a, b, e, f["f_x"], f["f_y"], epsilon,
                         {v: short_term(v) for v in "xyza"})


def long_term() -> dict[str, sp.Expr]:
    """Eqs 35-37 (Eq 32-34 rates): dxi/dtau = 1 + eps xi1, dpsi/dtau = gamma + eps psi1."""
    D = I_x_bar - I_z_bar
    return {
        "A1_rate": sp.Integer(0), "B1_rate": sp.Integer(0), "E1_rate": sp.Integer(0),
        "xi1": b * (C_bar - 1) + e**2 / 4 * D - I_y_bar / (2 * (gamma**2 - 1)),
        "psi1": eq26()["f_y"] / (2 * e),
    }


#: Eqs 38-41, the one definition of the short-term forms: coefficient name ->
#: (variable, 'c' | 's', (m, n)) for the term name * cos|sin(m xi + n psi) of Omega_x ('x'),
#: Omega_y ('y'), Omega_z ('z') or tilde-A ('a')
SHORT_TERMS = {
    "Omega_x0": ("x", "s", (1, 0)), "Omega_x1": ("x", "c", (1, 0)),
    "Omega_x2": ("x", "c", (0, 1)), "Omega_x3": ("x", "c", (0, 3)),
    "Omega_x4": ("x", "c", (1, 2)), "Omega_x5": ("x", "c", (1, -2)),
    "Omega_y0": ("y", "c", (1, 0)), "Omega_y1": ("y", "s", (1, 0)),
    "Omega_y2": ("y", "s", (0, 1)), "Omega_y3": ("y", "s", (0, 3)),
    "Omega_y4": ("y", "s", (1, 2)), "Omega_y5": ("y", "s", (1, -2)),
    "Omega_z0": ("z", "c", (0, 0)), "Omega_z1": ("z", "c", (0, 2)),
    "Omega_z2": ("z", "c", (1, -1)), "Omega_z3": ("z", "c", (1, 1)),
    "A0": ("a", "c", (0, 1)), "A1": ("a", "s", (0, 1)), "A2": ("a", "c", (1, 0)),
}
_FORMS = {"wx": "x", "wy": "y", "wz": "z", "alpha": "a"}


def short_term(var: str, terms: dict = SHORT_TERMS, coeffs: dict | None = None,
               phases: tuple = (xi, psi)) -> sp.Expr:
    """The short-term variation ``var`` (x, y, z, a) of ``terms`` (Eqs 38-41) with the
    coefficients ``coeffs`` (default: the coefficient symbols) at the phases (xi, psi)."""
    coeffs = COEFFICIENT_SYMBOLS if coeffs is None else coeffs
    return sp.Add(*(coeffs[name] * trig(kind, h, phases)
                    for name, (v, kind, h) in terms.items() if v == var))


def short_term_forms() -> dict[str, sp.Expr]:
    """Eqs 38-41: the forms of Omega_x, Omega_y, Omega_z, tilde-A in xi, psi."""
    return {k: short_term(v) for k, v in _FORMS.items()}


def printed_equations() -> dict[str, tuple[str, sp.Expr]]:
    """name -> (equation id, right-hand side AS PRINTED), in terms of other coefficients.

    Eqs 45, 47, 48, 57-60 refer to other coefficients; they stay as symbols here (see
    :func:`printed_coefficients` for everything in the base symbols).
    """
    D = I_x_bar - I_z_bar
    g, Iy, C = gamma, I_y_bar, C_bar
    g2 = g**2 - 1
    fx = eq26()["f_x"]
    bx, ba = beta_x, beta_a
    X = {k[len("Omega_x"):]: v for k, v in _S.items() if k.startswith("Omega_x")}
    Y = {k[len("Omega_y"):]: v for k, v in _S.items() if k.startswith("Omega_y")}
    Z = {k[len("Omega_z"):]: v for k, v in _S.items() if k.startswith("Omega_z")}
    A2 = _S["A2"]
    first = a * (D * g2 * e**2 - 2 * Iy) / 2
    s, c = sp.sin, sp.cos
    k2 = 2 * g2
    eq57 = (
        -first * s(2 * bx)
        + k2 * (X["4"] - X["5"] + Y["4"] - Y["5"]) * s(2 * ba)
        + k2 * (Y["2"] - X["2"]) * s(bx + ba)
        - k2 * (Y["2"] + X["2"]) * s(bx - ba)
        + k2 * (Y["3"] - X["3"]) * s(bx + 3 * ba)
        - k2 * (Y["3"] + X["3"]) * s(bx - 3 * ba)
        + k2 * (Y["4"] - X["4"]) * s(2 * bx + 2 * ba)
        + k2 * (X["5"] - Y["5"]) * s(2 * bx - 2 * ba)
    ) / (4 * g2)
    eq58 = (
        first * c(2 * bx)
        - k2 * (X["4"] + X["5"] + Y["4"] + Y["5"]) * c(2 * ba)
        + k2 * (Y["2"] - X["2"]) * c(bx + ba)
        - k2 * (Y["2"] + X["2"]) * c(bx - ba)
        + k2 * (Y["3"] - X["3"]) * c(bx + 3 * ba)
        - k2 * (Y["3"] + X["3"]) * c(bx - 3 * ba)
        + k2 * (Y["4"] - X["4"]) * c(2 * bx + 2 * ba)
        + k2 * (Y["5"] - X["5"]) * c(2 * bx - 2 * ba)
    ) / (4 * g2)
    return {
        "Omega_z1": ("42", -e / (4 * C * g) * (2 * g * (b * e - fx) * D + g * fx * Iy)),
        "Omega_z2": ("43", a * e / (2 * C * (g - 1)) * ((g - 1) * D - g * Iy)),
        "Omega_z3": ("44", a * e / (2 * C * (g + 1)) * ((g + 1) * D - g * Iy)),
        "Omega_z0": ("45", -(Z["1"] * c(2 * ba) + Z["2"] * c(bx - ba) + Z["3"] * c(bx + ba))),
        "A2": ("46", -a / g2),
        "A0": ("47", -A2 * (c(bx) * c(ba) + s(bx) * s(ba) / g)),
        "A1": ("48", A2 * (-c(bx) * s(ba) + s(bx) * c(ba) / g)),
        "Omega_x2": ("49", -e * g**2 / (4 * g2**3) * (
            4 * Iy**2 * g**2 + 4 * b * Iy * g2 * (g**2 + 1) * (1 - C)
            - 3 * e**2 * g**2 * Iy * g2 * D - 4 * b * g2**2 * (I_x_bar + Iy - I_z_bar))),
        "Omega_y2": ("50", -e * g / (4 * g2**3) * (
            2 * Iy**2 * g**4 * (3 - g**2) + 8 * b * Iy * g2 * (1 - C)
            - 3 * e**2 * g**2 * Iy * g2 * D - 4 * b * g2**2 * (I_x_bar + Iy - I_z_bar))),
        "Omega_x3": ("51", 9 * g**4 * e**3 * Iy * D / (4 * g2 * (9 * g**2 - 1))),
        "Omega_y3": ("52", 3 * g**3 * e**3 * Iy * D / (4 * g2 * (9 * g**2 - 1))),
        "Omega_x4": ("53", (1 + 2 * g) ** 2 / (16 * g * (1 + g)) * a * e**2 * D),
        "Omega_y4": ("54", (1 + 2 * g) / (16 * g * (1 + g)) * a * e**2 * D),
        "Omega_x5": ("55", (1 - 2 * g) ** 2 / (16 * g * (1 - g)) * a * e**2 * D),
        "Omega_y5": ("56", (1 - 2 * g) / (16 * g * (1 - g)) * a * e**2 * D),
        "Omega_x0": ("57", eq57),
        "Omega_x1": ("58", eq58),
        "Omega_y0": ("59", -X["0"]),
        "Omega_y1": ("60", X["1"] - a * (e**2 * D + 2 * Iy / g2) / 4),
    }


def omega_x1_ocr_literal() -> sp.Expr:
    """Eq 58 read literally from the OCR (10 lines, see :data:`OCR_FIXES`), for the record."""
    g2 = gamma**2 - 1
    k2 = 2 * g2
    X = {k[len("Omega_x"):]: v for k, v in _S.items() if k.startswith("Omega_x")}
    Y = {k[len("Omega_y"):]: v for k, v in _S.items() if k.startswith("Omega_y")}
    c, bx, ba = sp.cos, beta_x, beta_a
    fixed = printed_equations()["Omega_x1"][1]
    read_line = -k2 * (Y["2"] + X["2"]) * c(bx - ba) / (4 * g2)
    ocr_lines = (-k2 * (Y["3"] - X["3"]) * c(bx + 3 * ba)
                 + k2 * (Y["4"] - X["4"]) * c(2 * bx + 2 * ba)) / (4 * g2)
    return fixed - read_line + ocr_lines


# order in which printed_equations() can be substituted (each uses only earlier ones)
_ORDER = ("Omega_z1", "Omega_z2", "Omega_z3", "Omega_z0", "A2", "A0", "A1", "Omega_x2",
          "Omega_y2", "Omega_x3", "Omega_y3", "Omega_x4", "Omega_y4", "Omega_x5", "Omega_y5",
          "Omega_x0", "Omega_x1", "Omega_y0", "Omega_y1")


def substitute_printed(raw: dict[str, sp.Expr]) -> dict[str, sp.Expr]:
    """Resolve coefficient symbols in ``raw`` (name -> expr) in the order of the paper."""
    out: dict[str, sp.Expr] = {}
    for name in _ORDER:
        out[name] = raw[name].xreplace({_S[k]: v for k, v in out.items()})
    return out


def printed_coefficients() -> dict[str, sp.Expr]:
    """name -> printed expression in the base symbols (a, b, e, beta_x, beta_a, gamma,
    Ix, Iy, Iz, C bar): Eqs 26, 36, 37 and 42-60 (Eq 58 in the OCR-fixed reading)."""
    raw = {k: v for k, (_, v) in printed_equations().items()}
    out = substitute_printed(raw)
    lt = long_term()
    return {"f_x": eq26()["f_x"], "f_y": eq26()["f_y"], "xi1": lt["xi1"], "psi1": lt["psi1"],
            **out}

