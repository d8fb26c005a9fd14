"""The first-order KBM solution (Eqs 22-60), numeric and vectorised over parameters and time.

Three variants (:data:`VARIANTS`):

``printed``
    The paper's formulas as printed (Eqs 36-37, 42-60; Eq 58 in the OCR-fixed reading of
    :data:`dualspin.audit.paper_kbm.OCR_FIXES`), i.e. what the authors would have computed.
    Eq 37 is evaluated as gamma^3 Iy / (2 (gamma^2 - 1)) = f_y / (2 e) (no 0/0 at e = 0).
``derived``
    The consistent first-order solution of :mod:`dualspin.audit.derivation_kbm`: Eqs 55-56 with
    the opposite sign, Eq 50 with the factor gamma^2 on its (1 - C) term, tilde-A0 and
    tilde-A1 driving Omega_x2 += (f_x/e) A0, Omega_y2 += (f_y/e) A0 and two terms missing
    from Eqs 38-39, ``Omega_x6 sin(psi)`` in Omega_x and ``Omega_y6 cos(psi)`` in Omega_y
    (Omega_x6 = (f_x/e) A1, Omega_y6 = -(f_y/e) A1), and the homogeneous coefficients
    (Omega_x0, Omega_x1, Omega_y0, Omega_y1, Omega_z0, A0, A1) solved from the initial
    conditions. Phase rates nu_x = 1 + eps xi1, nu_a = gamma + eps psi1 (Eqs 32-33, 36-37).
``improved``
    As ``derived`` but with better phase rates: nu_x, nu_a are the two eigenfrequencies of
    the exact linearisation of the full equations about the rigid spin (omega_x = omega_y =
    alpha = 0, omega_z_bar = b), a biquadratic in the frequency (:func:`linear_frequencies`),
    plus the amplitude-dependent part eps e^2 (Ix - Iz)/4 of xi1 which the linearisation
    cannot see (psi1 has no amplitude dependence at this order).

The constants come from the barred initial state through Eqs 22-25 at tau = 0 with the
unperturbed rates (a cos beta_x = wx_0 - f_x cos beta_a, a sin beta_x = wy_0 - f_y sin beta_a,
b = wz_0, e cos beta_a = alpha_0, -e gamma sin beta_a = alpha'_0) for every variant. The
derived and improved variants then match the initial state exactly: the short-term parts
vanish at tau = 0 and A0, A1 make d alpha/d tau(0) = alpha'_0 with their own rates
(eps (nu_x d/dxi + nu_a d/dpsi) tilde-A(0) = e (nu_a - gamma) sin beta_a). The printed
Eqs 47-48 instead set (d/dxi + gamma d/dpsi) tilde-A(0) = 0, which matches alpha'(0) only
when sin(beta_a) = 0.

Arrays: every parameter and initial value broadcasts to one shape S (the "parameter
shape"); :meth:`KBMSolution.evaluate` with ``tau`` of shape T returns arrays of shape
S + T (parameters of shape S and tau of shape (N,) give (*S, N)). Inputs keep their own
shapes in the arithmetic (scalars stay scalars); outputs are broadcast views.

Speed: coefficients + RMS are ~250 whole-array numpy operations. On a 201 x 201 grid the
arithmetic runs at ~6 million points/s; with glibc's default malloc the freed temporaries
are returned to the OS and re-faulted on every call (~5000 page faults per call), which
can halve that. ``GLIBC_TUNABLES=glibc.malloc.mmap_threshold=268435456:``
``glibc.malloc.trim_threshold=268435456`` in the environment of a sweep process avoids it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import reduce

import numpy as np

from dualspin.errors import ParameterError, SingularParameterError
from dualspin.model.parameters import Case
from dualspin.model.scaling import Barred, BarredInitial, barred, barred_initial

VARIANTS = ("printed", "derived", "improved")
PARAMETER_KEYS = ("Ix", "Iy", "Iz", "C", "gamma", "epsilon")
INITIAL_KEYS = ("wx", "wy", "wz", "alpha", "alpha_p")
COEFFICIENT_NAMES = (
    *(f"Omega_x{i}" for i in range(7)),
    *(f"Omega_y{i}" for i in range(7)),
    *(f"Omega_z{i}" for i in range(4)),
    "A0", "A1", "A2",
)
#: singularity flags (bits) and their reasons
REASONS = {
    1: "gamma=0",
    2: "gamma=1 resonance",
    4: "3*gamma=1 resonance",
    8: "C=0",
    16: "nu_a=0 (zero tip phase rate)",
    32: "complex linearised frequencies (unstable linearisation)",
    64: "1 - eps*Iy <= 0 (singular mass matrix)",
    128: "near_singular",
}
#: default of ``max_first_order`` in :func:`solve` (see there)
MAX_FIRST_ORDER = 0.5


# -- inputs ----------------------------------------------------------------------------
def _arrays(src, keys: tuple[str, ...], what: str) -> dict[str, np.ndarray]:
    if isinstance(src, Barred | BarredInitial):
        src = src.__dict__
    if not isinstance(src, Mapping):
        raise ParameterError(what, f"must be a mapping or a dataclass, got {type(src).__name__}")
    out = {}
    for k in keys:
        if k not in src:
            raise ParameterError(f"{what}.{k}", "missing")
        try:
            v = np.asarray(src[k], dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"{what}.{k}", f"must be numeric, got {src[k]!r}") from None
        if not np.all(np.isfinite(v)):
            raise ParameterError(f"{what}.{k}", "must be finite everywhere")
        out[k] = v
    return out


def _shape(p: dict, q: dict) -> tuple[int, ...]:
    """The common broadcast shape of all inputs (the inputs keep their own shapes, so that
    scalars stay scalars in the arithmetic)."""
    try:
        return np.broadcast_shapes(*(np.shape(v) for v in (*p.values(), *q.values())))
    except ValueError:
        shapes = {n: np.shape(v) for n, v in (*p.items(), *q.items())}
        raise ParameterError("shape", f"parameters do not broadcast together: {shapes}") from None


# -- constants and frequencies ---------------------------------------------------------
def _unit(x, y, r):
    """(cos, sin) of the angle of (x, y) with radius r; angle 0 where r = 0."""
    zero = r == 0.0
    if np.any(zero):
        rs = np.where(zero, 1.0, r)
        return np.where(zero, 1.0, x / rs), np.where(zero, 0.0, y / rs)
    return x / r, y / r


def linear_frequencies(Ix, Iy, Iz, C, gamma, epsilon, b):
    """Eigenfrequencies (nu_x, nu_a) of the exact linearisation about the rigid spin.

    About omega_x = omega_y = alpha = 0, omega_z_bar = b (Eqs 7-11 linearised, then Eq 14,
    exact in eps), with k = 1 + eps (C - 1) b, G = eps (Ix - Iz + Iy) b,
    h = eps^2 (Ix - Iz) b^2, r = eps^2 (Ix - Iz) b / Iy:

        x' + k y - G alpha' = 0
        y' - k x + Iy alpha'' - h alpha = 0
        alpha'' + (gamma^2 - h/Iy) alpha + eps y' + r x = 0,

    whose characteristic polynomial is c4 s^4 + c2 s^2 + c0 (s = i nu) with
    c4 = 1 - eps Iy, c2 = gamma^2 - h/Iy + eps h + k^2 + k r Iy + G (k eps + r),
    c0 = k^2 (gamma^2 - h/Iy) - k r h. nu_x is the root that tends to 1, nu_a the one that
    tends to gamma as eps -> 0. Returns (nu_x, nu_a, ok) with ok False where the roots are
    not real and positive (values NaN there).
    """
    D = Ix - Iz
    k = 1.0 + epsilon * (C - 1.0) * b
    G = epsilon * (D + Iy) * b
    h = epsilon**2 * D * b * b
    r = epsilon**2 * D * b / Iy
    c4 = 1.0 - epsilon * Iy
    c2 = gamma**2 - h / Iy + epsilon * h + k * k + k * r * Iy + G * (k * epsilon + r)
    c0 = k * k * (gamma**2 - h / Iy) - k * r * h
    disc = c2 * c2 - 4.0 * c4 * c0
    with np.errstate(invalid="ignore", divide="ignore"):
        big = (c2 + np.sqrt(disc)) / (2.0 * c4)  # NaN where disc < 0
        small = c0 / (c4 * big)
        ok = (c4 > 0) & (big > 0) & (small > 0)  # False for NaN
        w_big, w_small = np.sqrt(big), np.sqrt(small)
    if not np.all(ok):
        w_big, w_small = np.where(ok, w_big, np.nan), np.where(ok, w_small, np.nan)
    below = np.abs(gamma) < 1.0
    if np.all(below):
        return w_big, w_small, ok
    if not np.any(below):
        return w_small, w_big, ok
    return np.where(below, w_big, w_small), np.where(below, w_small, w_big), ok


def _flags(p, variant, nu_a, lin_ok=None):
    """uint8 bit flags of :data:`REASONS` (exact zeros of the factored denominators)."""
    g, C = p["gamma"], p["C"]
    prod = g * (g - 1.0) * (g + 1.0) * (3.0 * g - 1.0) * (3.0 * g + 1.0) * C
    if variant != "printed":
        prod = prod * nu_a
    if lin_ok is not None:
        prod = prod * np.where(lin_ok & (1.0 - p["epsilon"] * p["Iy"] > 0), 1.0, 0.0)
    if np.all(np.abs(prod) > 0.0):
        return np.zeros(np.shape(prod), dtype=np.uint8)  # fast path: nothing singular
    tests = [g == 0.0, ((g - 1.0) == 0.0) | ((g + 1.0) == 0.0),
             ((3.0 * g - 1.0) == 0.0) | ((3.0 * g + 1.0) == 0.0), C == 0.0,
             (nu_a == 0.0) & (g != 0.0) if variant != "printed" else False]
    if lin_ok is not None:
        tests += [~lin_ok, ~(1.0 - p["epsilon"] * p["Iy"] > 0)]
    f = np.zeros(np.broadcast_shapes(*(np.shape(t) for t in tests)), dtype=np.uint8)
    for bit, t in enumerate(tests):
        if np.any(t):
            f |= np.asarray(t, dtype=np.uint8) << np.uint8(bit)
    return f


# -- the solution ------------------------------------------------------------------------
@dataclass
class KBMSolution:
    """Constants, coefficients and evaluation of one KBM variant over a parameter array.

    ``constants``: a, b, e, beta_x, beta_a, f_x, f_y, gamma, xi1, psi1 (Eqs 22-26, 36-37)
    and the phase rates used, nu_precession = d xi/d tau, nu_torsion = d psi/d tau, and
    epsilon. ``coefficients``: Omega_x0..Omega_x5, Omega_y0..Omega_y5, Omega_z0..Omega_z3,
    A0, A1, A2 (tilde-A of Eq 41) as in Eqs 38-41, plus Omega_x6 (of sin psi in Omega_x)
    and Omega_y6 (of cos psi in Omega_y), which Eqs 38-39 lack (0 for ``printed``).
    ``mask`` is True where the solution is singular (values NaN there); ``reason`` gives
    why ("" elsewhere; several reasons joined by "; "), built from ``flags`` (uint8 bits
    of :data:`REASONS`) only when asked for. ``parameters``: the inputs Ix, Iy, Iz, C,
    gamma, epsilon broadcast to the parameter shape.
    """

    variant: str
    constants: dict
    coefficients: dict
    mask: np.ndarray
    flags: np.ndarray = field(repr=False)
    parameters: dict = field(repr=False, default_factory=dict)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.mask.shape

    @property
    def reason(self) -> np.ndarray:
        """Array of str, "" where the solution is fine (built from :attr:`flags`)."""
        texts = {}
        for v in np.unique(self.flags):
            if v:
                texts[int(v)] = "; ".join(t for bit, t in REASONS.items() if v & bit)
        width = max((len(t) for t in texts.values()), default=1)
        out = np.full(self.shape, "", dtype=f"<U{width}")
        for v, t in texts.items():
            out[self.flags == v] = t
        return out

    def _phases(self, tau, rates=None):
        tau = np.asarray(tau, dtype=float)
        c = self.constants
        ex = (...,) + (None,) * tau.ndim
        nx, na = rates if rates is not None else (c["nu_precession"], c["nu_torsion"])
        xi = c["beta_x"][ex] + nx[ex] * tau
        psi = c["beta_a"][ex] + na[ex] * tau
        return xi, psi, ex

    def evaluate(self, tau) -> dict[str, np.ndarray]:
        """Eqs 27-30 at ``tau``: wx_bar, wy_bar, wz_bar, alpha_bar and alpha_p_bar
        (= d alpha_bar/d tau, differentiated analytically); shape S + tau.shape."""
        xi, psi, ex = self._phases(tau)
        c, k = self.constants, {n: v[ex] for n, v in self.coefficients.items()}
        eps = c["epsilon"][ex]
        a, e, b = c["a"][ex], c["e"][ex], c["b"][ex]
        cx, sx, cp, sp = np.cos(xi), np.sin(xi), np.cos(psi), np.sin(psi)
        c2p, s2p = cp * cp - sp * sp, 2.0 * sp * cp
        c3p, s3p = c2p * cp - s2p * sp, s2p * cp + c2p * sp
        cxp2, sxp2 = cx * c2p - sx * s2p, sx * c2p + cx * s2p  # xi + 2 psi
        cxm2, sxm2 = cx * c2p + sx * s2p, sx * c2p - cx * s2p  # xi - 2 psi
        cxp1, cxm1 = cx * cp - sx * sp, cx * cp + sx * sp  # xi + psi, xi - psi
        om_x = (k["Omega_x0"] * sx + k["Omega_x1"] * cx + k["Omega_x2"] * cp
                + k["Omega_x3"] * c3p + k["Omega_x4"] * cxp2 + k["Omega_x5"] * cxm2
                + k["Omega_x6"] * sp)
        om_y = (k["Omega_y0"] * cx + k["Omega_y1"] * sx + k["Omega_y2"] * sp
                + k["Omega_y3"] * s3p + k["Omega_y4"] * sxp2 + k["Omega_y5"] * sxm2
                + k["Omega_y6"] * cp)
        om_z = k["Omega_z0"] + k["Omega_z1"] * c2p + k["Omega_z2"] * cxm1 + k["Omega_z3"] * cxp1
        at = k["A0"] * cp + k["A1"] * sp + k["A2"] * cx
        dat = (c["nu_precession"][ex] * (-k["A2"] * sx)
               + c["nu_torsion"][ex] * (-k["A0"] * sp + k["A1"] * cp))
        return {
            "wx_bar": a * cx + c["f_x"][ex] * cp + eps * om_x,
            "wy_bar": a * sx + c["f_y"][ex] * sp + eps * om_y,
            "wz_bar": b + eps * om_z,
            "alpha_bar": e * cp + eps * at,
            "alpha_p_bar": -e * c["nu_torsion"][ex] * sp + eps * dat,
        }

    def unperturbed(self, tau) -> dict[str, np.ndarray]:
        """Eqs 22-25 (xi = tau + beta_x, psi = gamma tau + beta_a), same keys as evaluate."""
        c = self.constants
        xi, psi, ex = self._phases(tau, (np.ones_like(c["gamma"]), c["gamma"]))
        e, g = c["e"][ex], c["gamma"][ex]
        nan = np.where(self.mask, np.nan, 1.0)[ex]
        sp = np.sin(psi)
        return {
            "wx_bar": (c["a"][ex] * np.cos(xi) + c["f_x"][ex] * np.cos(psi)) * nan,
            "wy_bar": (c["a"][ex] * np.sin(xi) + c["f_y"][ex] * sp) * nan,
            "wz_bar": c["b"][ex] * nan * np.ones_like(psi),
            "alpha_bar": e * np.cos(psi) * nan,
            "alpha_p_bar": -e * g * sp * nan,
        }

    def rms(self) -> dict[str, np.ndarray]:
        """The paper's perturbation measure: RMS of the short-term coefficients.

        rms_wx = sqrt((Omega_x0^2 + ... + Omega_x5^2 + Omega_x6^2) / 6): the mean is over the
        six coefficients of Eq 38; the extra Omega_x6 (sin psi, same frequency as
        Omega_x2 cos psi) is added in quadrature to the psi slot, so the measure equals the
        paper's whenever Omega_x6 = 0. Likewise rms_wy (Omega_y0..y6 / 6),
        rms_wz = sqrt(mean(Omega_z0..z3^2)) (4 terms), rms_alpha = sqrt(mean(A0..A2^2)).
        """
        k = self.coefficients
        tmp = np.empty(self.shape)

        def root_mean_square(names, slots):
            acc = np.square(k[names[0]])
            for n in names[1:]:
                acc += np.square(k[n], out=tmp)
            acc /= slots
            return np.sqrt(acc, out=acc)

        return {
            "rms_wx": root_mean_square([f"Omega_x{i}" for i in range(7)], 6),
            "rms_wy": root_mean_square([f"Omega_y{i}" for i in range(7)], 6),
            "rms_wz": root_mean_square([f"Omega_z{i}" for i in range(4)], 4),
            "rms_alpha": root_mean_square(["A0", "A1", "A2"], 3),
        }


def first_order_ratio(sol: KBMSolution) -> np.ndarray:
    """Size of the first-order terms against the zeroth order (Eqs 22-25 vs 38-41), per point.

    r = eps max|Omega| / Z, the max over all coefficients of Eqs 38-41 (Omega_x0..x6,
    Omega_y0..y6, Omega_z0..z3, A0..A2) and Z = max(a + |f_x|, a + |f_y|, |b|, e), the
    largest zeroth-order amplitude (Eqs 22-25) of the barred state, in which the expansion
    is ordered. r = 0 where every coefficient is 0, inf where only Z is; NaN where the
    solution is masked. Paper case (Eq 63): r = 0.020 (printed), 0.011 (derived); it grows
    like eps / |gamma - 1|^2 towards the gamma = 1 resonance.
    """
    c = sol.constants
    top = reduce(np.maximum, (np.abs(sol.coefficients[n]) for n in COEFFICIENT_NAMES))
    a = c["a"]
    zeroth = reduce(np.maximum, (a + np.abs(c["f_x"]), a + np.abs(c["f_y"]), np.abs(c["b"]),
                                 c["e"]))
    num = c["epsilon"] * top
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(num == 0.0, 0.0, num / zeroth)


def solve(bar, init, variant: str = "derived",
          max_first_order: float | None = MAX_FIRST_ORDER) -> KBMSolution:
    """Constants and coefficients of a KBM variant, broadcast over parameters and states.

    ``bar``: a :class:`~dualspin.model.scaling.Barred` or a mapping with (array) values for
    Ix, Iy, Iz, C, gamma, epsilon; ``init``: a :class:`~dualspin.model.scaling.BarredInitial` or
    a mapping wx, wy, wz, alpha, alpha_p (barred initial state, alpha_p = d alpha/d tau).
    Singular points are masked (NaN values, ``reason`` set), never raised.

    ``max_first_order``: points where :func:`first_order_ratio` exceeds it are masked too
    (reason "near_singular"); None masks only the exact zeros of the denominators. The
    default 0.5: a first-order expansion is only useful while its first-order terms are
    small against the zeroth order; with a ratio r the omitted second-order terms are of
    relative size ~r^2, at r = 0.5 already half the first-order correction itself. Measured
    against the full equations (Eq 62 parameters with gamma varied, tau in [0, 100],
    ``derived``): r = 0.011 at gamma = 0.3 gives a max error of 8 % of the wx, wy amplitude,
    r = 0.18 (gamma = 0.8) 34 %, r = 0.81 (gamma = 0.9) 220 %, worse than no correction. So
    0.5 masks where the closed form is no perturbation solution at all (|gamma - 1| below
    ~0.12 there) and leaves everything of a usable size; pass a smaller fraction for a
    stricter cut.
    """
    if variant not in VARIANTS:
        raise ParameterError("variant", f"must be one of {VARIANTS}, got {variant!r}")
    if max_first_order is not None and not (
            isinstance(max_first_order, int | float) and not isinstance(max_first_order, bool)
            and max_first_order > 0):
        raise ParameterError("max_first_order", f"must be a number > 0 or None, got "
                                                f"{max_first_order!r}")
    p, s = _arrays(bar, PARAMETER_KEYS, "bar"), _arrays(init, INITIAL_KEYS, "init")
    shape = _shape(p, s)
    if np.any(p["epsilon"] <= 0.0):
        raise ParameterError("bar.epsilon", "must be > 0 everywhere")
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return _solve(p, s, variant, shape, max_first_order)


class _Basics:
    """Per-point quantities shared by the coefficient formulas (Eqs 22-26 at tau = 0)."""

    def __init__(self, p, s):
        g = p["gamma"]
        self.g, self.C, self.Iy, self.eps = g, p["C"], p["Iy"], p["epsilon"]
        self.D = p["Ix"] - p["Iz"]
        self.g2 = g * g
        self.gm, self.gp = g - 1.0, g + 1.0
        self.q = 1.0 / (self.gm * self.gp)  # 1/(gamma^2 - 1)
        self.Iyq = self.Iy * self.q
        self.kf = self.g2 * self.Iyq  # f_x / e = gamma^2 Iy/(gamma^2 - 1)
        acx, asx = s["wx"] - self.kf * s["alpha"], s["wy"] + self.kf * s["alpha_p"]
        ecx, esx = s["alpha"], s["alpha_p"] / -g
        self.a, self.e = np.sqrt(acx * acx + asx * asx), np.sqrt(ecx * ecx + esx * esx)
        self.cx, self.sx = _unit(acx, asx, self.a)  # cos, sin of beta_x
        self.ca, self.sa = _unit(ecx, esx, self.e)  # cos, sin of beta_a
        self.b = s["wz"]
        self.e2 = self.e * self.e
        self.De2 = self.D * self.e2
        self.cc, self.ss = self.cx * self.ca, self.sx * self.sa
        self.cs, self.sc = self.cx * self.sa, self.sx * self.ca
        self.c2a, self.s2a = self.ca * self.ca - self.sa * self.sa, 2.0 * self.sa * self.ca
        self.c3a = self.c2a * self.ca - self.s2a * self.sa
        self.s3a = self.s2a * self.ca + self.c2a * self.sa


def _rates(k: _Basics, p, variant):
    """xi1, psi1 (Eqs 36-37) and the phase rates nu_x, nu_a, kappa of the variant."""
    xi1 = (k.C - 1.0) * k.b + 0.25 * k.De2 - 0.5 * k.Iyq  # Eq 36
    psi1 = 0.5 * k.g * k.kf  # Eq 37: gamma^3 Iy/(2(gamma^2 - 1)) = f_y/(2e)
    if variant == "improved":
        wx_lin, nu_a, lin_ok = linear_frequencies(p["Ix"], k.Iy, p["Iz"], k.C, k.g, k.eps, k.b)
        return xi1, psi1, wx_lin + 0.25 * k.eps * k.De2, nu_a, (nu_a - k.g) / k.eps, lin_ok
    return xi1, psi1, 1.0 + k.eps * xi1, k.g + k.eps * psi1, psi1, None


def _omega_z(k: _Basics):
    """Eqs 42-45 (confirmed by the derivation)."""
    z1 = k.e2 * (2.0 * k.b * k.D + k.kf * (k.Iy - 2.0 * k.D)) * (-0.25 / k.C)
    aec = k.a * k.e * (0.5 / k.C)
    gIy = k.g * k.Iy
    z2 = aec * (k.D - gIy / k.gm)
    z3 = aec * (k.D - gIy / k.gp)
    z0 = -(z1 * k.c2a + z2 * (k.cc + k.ss) + z3 * (k.cc - k.ss))
    return z0, z1, z2, z3


def _tilde_a(k: _Basics, variant, nu_x, nu_a, kappa):
    """Eqs 46-48 (printed), or A0, A1 from tilde-A(0) = 0 and alpha'(0) exact."""
    A2 = -k.a * k.q
    if variant == "printed":
        return -A2 * (k.cc + k.ss / k.g), A2 * (k.sc / k.g - k.cs), A2
    r = nu_x / nu_a
    ek = k.e * kappa / nu_a * k.sa
    return -A2 * (k.cc + r * k.ss) - ek * k.sa, A2 * (r * k.sc - k.cs) + ek * k.ca, A2


def _forced(k: _Basics, variant):
    """Particular coefficients of Omega_x, Omega_y at psi, 3 psi, xi +- 2 psi (Eqs 49-56)."""
    u = k.kf * k.q  # gamma^2 Iy q^2
    t3 = 0.75 * u * k.De2  # 3 e^2 gamma^2 Iy D q^2 / 4
    t4 = k.b * (k.D + k.Iy) * k.q
    b1c = k.b * (1.0 - k.C)
    x2 = -k.e * k.g2 * (u * k.Iyq + b1c * (k.g2 + 1.0) * k.Iyq * k.q - t3 - t4)  # Eq 49
    y2c = b1c * 2.0 * (u if variant != "printed" else k.Iyq * k.q)  # Eq 50 misses gamma^2
    y2 = -k.e * k.g * (0.5 * u * k.Iyq * k.g2 * (3.0 - k.g2) + y2c - t3 - t4)
    x3 = 2.25 * k.g2 * k.kf * k.e * k.De2 / ((3.0 * k.g - 1.0) * (3.0 * k.g + 1.0))
    y3 = x3 / (3.0 * k.g)
    ae2d = k.a * k.De2 / (16.0 * k.g)
    h4, h5 = 1.0 + 2.0 * k.g, 1.0 - 2.0 * k.g
    y4 = ae2d * h4 / k.gp
    x4 = y4 * h4
    y5 = ae2d * h5 / (k.gm if variant != "printed" else -k.gm)  # Eqs 55-56: wrong sign
    x5 = y5 * h5
    return x2, y2, x3, y3, x4, y4, x5, y5


def _xi_terms(k: _Basics, variant, K, x2, y2, x3, y3, x4, y4, x5, y5, x6, y6):
    """Omega_x0, Omega_x1: Eqs 57-58 as printed, or Omega_x(0) = Omega_y(0) = 0 solved."""
    cx, sx = k.cx, k.sx
    c2x, s2x = cx * cx - sx * sx, 2.0 * sx * cx
    cpp, spp = c2x * k.c2a - s2x * k.s2a, s2x * k.c2a + c2x * k.s2a  # 2 beta_x + 2 beta_a
    cpm, spm = c2x * k.c2a + s2x * k.s2a, s2x * k.c2a - c2x * k.s2a  # 2 beta_x - 2 beta_a
    if variant == "printed":
        # Eqs 57-58 as printed (Eq 58 OCR-fixed) with their sin/cos pairs of beta_x +- beta_a
        # and beta_x +- 3 beta_a combined: e.g. (y2 - x2) sin(bx+ba) - (y2 + x2) sin(bx-ba)
        # = 2 (y2 cx sa - x2 sx ca)
        first = 0.125 * k.a * (k.De2 - 2.0 * k.Iyq)  # a[D(g^2-1)e^2 - 2Iy]/2 / [4(g^2-1)]
        x0 = (-first * s2x + y2 * k.cs - x2 * k.sc + y3 * cx * k.s3a - x3 * sx * k.c3a
              + 0.5 * ((x4 - x5 + y4 - y5) * k.s2a + (y4 - x4) * spp + (x5 - y5) * spm))
        x1 = (first * c2x - y2 * k.ss - x2 * k.cc - y3 * sx * k.s3a - x3 * cx * k.c3a
              + 0.5 * ((y4 - x4) * cpp + (y5 - x5) * cpm - (x4 + x5 + y4 + y5) * k.c2a))
        return x0, x1
    # x0 = -X sin bx + Y cos bx - K sin bx cos bx, x1 = -X cos bx - Y sin bx + K sin^2 bx,
    # X, Y = Omega_x(0), Omega_y(0) without their xi terms; written out in bx +- 2 ba
    x0 = (-x2 * k.sc - x6 * k.ss - x3 * sx * k.c3a + y2 * k.cs + y6 * k.cc + y3 * cx * k.s3a
          - K * sx * cx + 0.5 * ((x4 + y4 - x5 - y5) * k.s2a + (y4 - x4) * spp
                                 + (y5 - x5) * spm))
    x1 = (-x2 * k.cc - x6 * k.cs - x3 * cx * k.c3a - y2 * k.ss - y6 * k.sc - y3 * sx * k.s3a
          + K * sx * sx - 0.5 * ((x4 + y4 + x5 + y5) * k.c2a + (x4 - y4) * cpp
                                 + (x5 - y5) * cpm))
    return x0, x1


def _solve(p, s, variant, shape, max_first_order) -> KBMSolution:
    k = _Basics(p, s)
    xi1, psi1, nu_x, nu_a, kappa, lin_ok = _rates(k, p, variant)
    flags = _flags(p, variant, nu_a, lin_ok)
    z0, z1, z2, z3 = _omega_z(k)
    A0, A1, A2 = _tilde_a(k, variant, nu_x, nu_a, kappa)
    x2, y2, x3, y3, x4, y4, x5, y5 = _forced(k, variant)
    if variant == "printed":
        x6 = y6 = np.zeros(())
    else:  # responses to the homogeneous A0 cos(psi), A1 sin(psi) through Iy alpha''
        kA0 = k.kf * A0
        x2 = x2 + kA0
        y2 = y2 + k.g * kA0
        x6 = k.kf * A1
        y6 = -k.g * x6
    K = 0.25 * k.a * (k.De2 + 2.0 * k.Iyq)  # Omega_x1 - Omega_y1 (Eq 60)
    x0, x1 = _xi_terms(k, variant, K, x2, y2, x3, y3, x4, y4, x5, y5, x6, y6)
    y0, y1 = -x0, x1 - K  # Eqs 59-60

    coefficients = dict(zip(COEFFICIENT_NAMES, (
        x0, x1, x2, x3, x4, x5, x6, y0, y1, y2, y3, y4, y5, y6, z0, z1, z2, z3, A0, A1, A2),
        strict=True))
    fx = k.kf * k.e
    constants = {"a": k.a, "b": k.b, "e": k.e, "beta_x": np.arctan2(k.sx, k.cx),
                 "beta_a": np.arctan2(k.sa, k.ca), "f_x": fx, "f_y": k.g * fx,
                 "gamma": k.g, "xi1": xi1, "psi1": psi1, "nu_precession": nu_x,
                 "nu_torsion": nu_a, "epsilon": k.eps}
    del k
    flags = np.broadcast_to(flags, shape)
    if max_first_order is not None:
        raw = KBMSolution(variant, constants, coefficients, flags != 0, flags)
        far = ~(first_order_ratio(raw) <= max_first_order) & (flags == 0)
        if np.any(far):
            flags = flags | np.where(far, np.uint8(128), np.uint8(0))
    mask = flags != 0
    bad = bool(np.any(mask))
    for dct in (coefficients, constants):
        for n, v in dct.items():
            if bad and n not in ("gamma", "epsilon", "b", "e"):
                v = np.where(mask, np.nan, v)
            dct[n] = v if np.shape(v) == shape else np.broadcast_to(v, shape)
    params = {n: np.broadcast_to(v, shape) for n, v in p.items()}
    return KBMSolution(variant, constants, coefficients, mask, flags, params)


def solve_case(case: Case, variant: str = "derived",
               max_first_order: float | None = MAX_FIRST_ORDER) -> KBMSolution:
    """:func:`solve` for one dimensional case (scalar); raises SingularParameterError."""
    sol = solve(barred(case), barred_initial(case), variant, max_first_order)
    if bool(sol.mask):
        raise SingularParameterError(
            f"KBM solution ({variant}) of case {case.name!r} is singular: {sol.reason[()]} "
            f"(gamma = {barred(case).gamma:.12g})")
    return sol
