"""The paper's printed equations of motion as sympy data (Eqs 7-11, 14, 15-21).

Every equation is transcribed AS PRINTED in Stabb & Schlack (1993), as a left-hand side
with ``= 0`` implied (Eq 10 is stored as ``I_r (omega_s' + omega_z') - T~``). Only OCR and
typesetting slips that are unambiguous are corrected; each correction is listed in
:data:`OCR_FIXES`. Wrong signs or wrong variables that could be the authors' misprints are
kept as printed; :mod:`dualspin.audit.derivation` checks them against the Lagrangian.

Dimensional quantities are functions of the time ``t``; the barred (nondimensional) ones
are functions of ``tau`` (primes of the paper are d/dtau). The printed KBM formulas
(Eqs 22-60) live in :mod:`dualspin.audit.paper_kbm`.
"""

from __future__ import annotations

import sympy as sp

# -- symbols ------------------------------------------------------------------------------
t, tau = sp.symbols("t tau", real=True)
epsilon = sp.Symbol("epsilon", positive=True)
A, C, I_r, I_x, I_y, I_z, K_y = sp.symbols("A C I_r I_x I_y I_z K_y", positive=True)
T_tilde = sp.Symbol("T_tilde", real=True)  # rotor drive torque of Eq 10

omega_x, omega_y, omega_z, omega_s, alpha = (
    sp.Function(n, real=True) for n in ("omega_x", "omega_y", "omega_z", "omega_s", "alpha")
)

# barred parameters of Eq 14, gamma and the precession frequency omega_z'
C_bar, I_r_bar, I_x_bar, I_y_bar, I_z_bar, K_y_bar = sp.symbols(
    "C_bar I_r_bar I_x_bar I_y_bar I_z_bar K_y_bar", positive=True
)
gamma = sp.Symbol("gamma", positive=True)
omega_zp = sp.Symbol("omega_zp", positive=True)  # omega_z' of Eq 14

omega_x_bar, omega_y_bar, omega_z_bar, omega_s_bar, alpha_bar = (
    sp.Function(n, real=True)
    for n in ("omega_x_bar", "omega_y_bar", "omega_z_bar", "omega_s_bar", "alpha_bar")
)

DIMENSIONAL_IDS = ("7", "8", "9", "10", "11")
NONDIMENSIONAL_IDS = ("15", "16", "17", "18", "19", "21")

OCR_FIXES = [
    {
        "equation": "7",
        "printed": r"... + I_r\omega_y(\omega_z + \omega_s) &= 0 \end{split}",
        "read_as": "... + I_r omega_y (omega_z + omega_s) = 0",
        "reason": "typesetting residue: '&' alignment mark and an \\end{split} without "
        "\\begin{split}; no effect on the expression",
    },
    {
        "equation": "8",
        "printed": r"... - I_r\omega_x(\omega_z + \omega_s) &= 0 \end{split}",
        "read_as": "... - I_r omega_x (omega_z + omega_s) = 0",
        "reason": "typesetting residue as in Eq 7; no effect on the expression",
    },
    {
        "equation": "9",
        "printed": r"+ (I_x - I_z)\cos\alpha\sin\alpha(\omega_y\omega_z - \dot{\omega}_x) "
        r"\right] \end{split}",
        "read_as": "+ (I_x - I_z) cos(alpha) sin(alpha) (omega_y omega_z - omega_x')",
        "reason": "stray '\\right]' without a matching '\\left[' (the bracket encloses "
        "nothing); dropped",
    },
    {
        "equation": "9",
        "printed": "Eq 9 split by the OCR into three display blocks, the tag (9) on the last",
        "read_as": "one equation: the sum of its four printed lines = 0",
        "reason": "page layout: the continuation lines start with '+' / '-' and only the "
        "last carries '= 0' and the equation number",
    },
    {
        "equation": "11",
        "printed": r"I_y\ddot{\alpha} + ... (\omega_x\cos\alpha - \omega_z\sin\alpha) "
        r"[new display] \times (\omega_x \sin \alpha + \omega_z \cos \alpha) = 0",
        "read_as": "... + (I_x - I_z)(omega_x cos(alpha) - omega_z sin(alpha))"
        "(omega_x sin(alpha) + omega_z cos(alpha)) = 0",
        "reason": "line break inside a product; the '\\times' continues it",
    },
    {
        "equation": "17",
        "printed": r"\bar{I}_c",
        "read_as": r"\bar{I}_r",
        "reason": "there is no I_c anywhere in the paper; the term is the rotor's momentum "
        "rate, whose inertia is I_r (Eq 9: I_r(omega_z' + omega_s'); Eq 18: I_r)",
    },
    {
        "equation": "17",
        "printed": r"(1/\epsilon\bar{\omega}_z' + \bar{\omega}_z')",
        "read_as": r"(\bar{\omega}_s'/\epsilon + \bar{\omega}_z')",
        "reason": "'(wz'/eps + wz')' would have been typeset (1 + 1/eps) wz'; the printed Eq 9 "
        "term I_r(omega_z' + omega_s') scales to I_r_bar(ws_bar'/eps + wz_bar'), Eq 18 is "
        "eps times this bracket, and Eq 21 follows from Eq 17 by Eq 20 only with ws_bar' here",
    },
    {
        "equation": "19",
        "printed": r"\epsilon \bar{\omega}_{\nu}'",
        "read_as": r"\epsilon \bar{\omega}_y'",
        "reason": "the OCR reads the subscript y as nu or v elsewhere too (Eq 23 omega_v, "
        "Eq 37 f_v, Eq 39 Omega_v3, Fig 6 caption omega_nu); there is no omega_nu; the "
        "dimensional Eq 11 has the term I_y omega_y'",
    },
]


def dimensional_state():
    """(omega_x, omega_y, omega_z, omega_s, alpha) as functions of t."""
    wx, wy, wz, ws, a = (f(t) for f in (omega_x, omega_y, omega_z, omega_s, alpha))
    return wx, wy, wz, ws, a


def barred_state():
    """The barred (omega_x, omega_y, omega_z, omega_s, alpha) as functions of tau."""
    wx, wy, wz, ws, a = (
        f(tau) for f in (omega_x_bar, omega_y_bar, omega_z_bar, omega_s_bar, alpha_bar)
    )
    return wx, wy, wz, ws, a


def printed_eom() -> dict[str, sp.Expr]:
    """Eqs 7-11 as printed (left-hand sides, ``= 0`` implied), keyed by equation number."""
    wx, wy, wz, ws, a = dimensional_state()
    d = sp.Derivative
    wxd, wyd, wzd, wsd = (d(w, t) for w in (wx, wy, wz, ws))
    ad, add = d(a, t), d(a, (t, 2))
    s, c = sp.sin(a), sp.cos(a)
    D = I_x - I_z
    return {
        "7": (A - D * s**2) * wxd
        + (C - A + D * s**2) * wy * wz
        - D * c * s * (wx * wy + wzd)
        - 2 * D * c * s * wx * ad
        + (-I_y + D * (s**2 - c**2)) * wz * ad
        + I_r * wy * (wz + ws),
        "8": A * wyd
        + (A - C - 2 * D * s**2) * wz * ad
        + D * c * s * (wx**2 - wz**2)
        + I_y * add
        - I_r * wx * (wz + ws),
        "9": (C + D * s**2) * wzd
        + I_r * (wzd + wsd)
        + D * s**2 * wz * ad
        + D * c * s * (wy * wz - wxd)
        - 2 * D * c * s * wz * ad
        + (I_y + D * (s**2 - c**2)) * wx * ad,
        "10": I_r * (wsd + wzd) - T_tilde,
        "11": I_y * add
        + I_y * wyd
        + K_y * a
        + D * (wx * c - wz * s) * (wx * s + wz * c),
    }


def printed_nondim() -> dict[str, sp.Expr]:
    """Eqs 15-19 and 21 as printed (``= 0`` implied; primes are d/dtau), OCR-fixed."""
    wx, wy, wz, ws, a = barred_state()
    d = sp.Derivative
    wxp, wyp, wzp, wsp = (d(w, tau) for w in (wx, wy, wz, ws))
    ap, app = d(a, tau), d(a, (tau, 2))
    Db = I_x_bar - I_z_bar
    eps = epsilon
    bracket17 = Db * (2 * wz * a * ap - wx * ap - wxp * a + wzp * a**2) + I_y_bar * wx * ap
    return {
        "15": wxp
        + wy
        + eps
        * (
            (C_bar - 1) * wy * wz
            - Db * (2 * wx * a * ap + wz * ap + wzp * a + a**2 * wxp)
            - I_y_bar * wz * ap
        ),
        "16": wyp - wx + I_y_bar * app + eps * (1 - C_bar) * wx * wz,
        "17": C_bar * wzp + I_r_bar * (wsp / eps + wzp) + eps * bracket17,
        "18": I_r_bar * (wsp + eps * wzp),
        "19": app + gamma**2 * a + eps * wyp,
        "21": C_bar * wzp + eps * bracket17,
    }


def printed_eq20() -> sp.Expr:
    """Eq 20: the rotor's inertial rate omega_r_bar = omega_s_bar + eps omega_z_bar (= const)."""
    _, _, wz, ws, _ = barred_state()
    return ws + epsilon * wz


def printed_eq14() -> dict:
    """Eq 14 as data: parameter substitutions, rate scales and the time scale.

    ``parameters`` maps each dimensional parameter to its barred expression; ``rates`` maps
    each state function to the factor its barred counterpart is multiplied by (omega_x =
    omega_z' eps omega_x_bar, ...); ``time`` is t per tau (t = tau / omega_z', so
    d/dt = omega_z' d/dtau); ``rotor_momentum`` is the definition of omega_z'.
    """
    ae = A * epsilon
    return {
        "parameters": {
            I_x: ae * I_x_bar,
            I_y: ae * I_y_bar,
            I_z: ae * I_z_bar,
            I_r: A * I_r_bar,
            C: A * C_bar,
            K_y: K_y_bar * omega_zp**2 * ae,
        },
        "rates": {
            omega_x: omega_zp * epsilon,
            omega_y: omega_zp * epsilon,
            omega_z: omega_zp * epsilon,
            omega_s: omega_zp,
            alpha: sp.Integer(1),
        },
        "barred": {
            omega_x: omega_x_bar,
            omega_y: omega_y_bar,
            omega_z: omega_z_bar,
            omega_s: omega_s_bar,
            alpha: alpha_bar,
        },
        "time": 1 / omega_zp,
        "rotor_momentum": sp.Eq(I_r * (omega_s(t) + omega_z(t)), A * omega_zp),
    }


def printed_eq17_ocr_literal() -> sp.Expr:
    """Eq 17 read literally from the OCR (``I_c_bar (wz_bar'/eps + wz_bar')``), for the record."""
    wx, wy, wz, ws, a = barred_state()
    fixed = printed_nondim()["17"]
    wzp, wsp = sp.Derivative(wz, tau), sp.Derivative(ws, tau)
    literal = sp.Symbol("I_c_bar", positive=True) * (wzp / epsilon + wzp)
    return fixed - I_r_bar * (wsp / epsilon + wzp) + literal


def printed_gamma() -> sp.Eq:
    """Eq 14: gamma^2 = K_y_bar / I_y_bar."""
    return sp.Eq(gamma**2, K_y_bar / I_y_bar)
