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

Every coefficient, the initial constants, the rates and the linearisation's characteristic
polynomial come from :mod:`dualspin.kbm.generated`, which :mod:`dualspin.audit.kbm_codegen`
writes from the sympy derivation; nothing of Eqs 26-60 is typed here. Speed: the whole-array
path allocates a temporary per operation; for maps :func:`dualspin.kbm.map_rms` runs the same
expressions fused per point (numba), ~9x faster in the same run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import reduce

import numpy as np

from dualspin.errors import ParameterError, is_number
from dualspin.kbm import generated as G
from dualspin.model.scaling import Barred, BarredInitial

VARIANTS = ("printed", "derived", "improved")
PARAMETER_KEYS = ("Ix", "Iy", "Iz", "C", "gamma", "epsilon")
INITIAL_KEYS = ("wx", "wy", "wz", "alpha", "alpha_p")
COEFFICIENT_NAMES = G.COEFFICIENTS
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


def check_inputs(bar, init, variant, max_first_order):
    """Checked parameter and initial arrays and their broadcast shape."""
    if variant not in VARIANTS:
        raise ParameterError("variant", f"must be one of {VARIANTS}, got {variant!r}")
    if max_first_order is not None and not (is_number(max_first_order) and max_first_order > 0):
        raise ParameterError("max_first_order", f"must be a number > 0 or None, got "
                                                f"{max_first_order!r}")
    p, s = _arrays(bar, PARAMETER_KEYS, "bar"), _arrays(init, INITIAL_KEYS, "init")
    shape = _shape(p, s)
    if np.any(p["epsilon"] <= 0.0):
        raise ParameterError("bar.epsilon", "must be > 0 everywhere")
    return p, s, shape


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
    h = eps^2 (Ix - Iz) b^2, r = eps^2 (Ix - Iz) b / Iy::

        x' + k y - G alpha' = 0
        y' - k x + Iy alpha'' - h alpha = 0
        alpha'' + (gamma^2 - h/Iy) alpha + eps y' + r x = 0,

    whose characteristic polynomial is c4 s^4 + c2 s^2 + c0 (s = i nu), c4, c2, c0 generated
    from :func:`dualspin.audit.derivation_kbm.characteristic_coefficients`. The ``improved``
    variant's phase rates.

    Parameters
    ----------
    Ix, Iy, Iz, C : float or array_like
        Barred inertias (Eq 14: tip inertias over ε A, C over A), broadcast together.
    gamma : float or array_like
        γ = sqrt(K_y / Iy) / ω′z, the torsion frequency over the precession rate (Eq 14).
    epsilon : float or array_like
        ε of Eq 14.
    b : float or array_like
        The barred spin rate ω̄z of the rigid spin (Eq 24).

    Returns
    -------
    nu_x, nu_a : ndarray
        The root that tends to 1 and the one that tends to γ as ε → 0 (rates per unit τ);
        NaN where ``ok`` is False.
    ok : ndarray of bool
        False where the roots are not real and positive (unstable linearisation).

    Examples
    --------
    >>> from dualspin import load_case, kbm
    >>> from dualspin.model.scaling import barred, barred_initial
    >>> case = load_case("config/cases/paper_eq63.yaml")
    >>> p, b = barred(case), barred_initial(case).wz
    >>> nu_x, nu_a, ok = kbm.linear_frequencies(p.Ix, p.Iy, p.Iz, p.C, p.gamma, p.epsilon, b)
    >>> round(float(nu_x), 4), round(float(nu_a), 4), bool(ok)
    (1.0262, 0.2965, True)
    """
    c4, c2, c0 = G.characteristic(Ix, Iy, Iz, C, gamma, epsilon, b)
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


def reason_text(flags) -> np.ndarray:
    """The uint8 bit flags of :data:`REASONS` as text.

    Parameters
    ----------
    flags : array_like of uint8
        Bit flags (:attr:`KBMSolution.flags`, the second result of :func:`map_rms`).

    Returns
    -------
    ndarray of str
        Same shape; "" where a flag is 0, else the reasons joined by "; ".
    """
    flags = np.asarray(flags)
    texts = {}
    for v in np.unique(flags):
        if v:
            texts[int(v)] = "; ".join(t for bit, t in REASONS.items() if v & bit)
    width = max((len(t) for t in texts.values()), default=1)
    out = np.full(flags.shape, "", dtype=f"<U{width}")
    for v, t in texts.items():
        out[flags == v] = t
    return out


# -- the solution ------------------------------------------------------------------------
@dataclass
class KBMSolution:
    """Constants, coefficients and evaluation of one KBM variant over a parameter array.

    Made by :func:`solve` (arrays) or :func:`solve_case` (one case); every array has the
    parameter shape S (:attr:`shape`). All quantities are barred (Eq 14).

    Attributes
    ----------
    variant : str
        One of :data:`VARIANTS`: ``printed``, ``derived``, ``improved``.
    constants : dict of ndarray
        a, b, e, beta_x, beta_a, f_x, f_y, gamma, xi1, psi1 (Eqs 22-26, 36-37), the phase
        rates used, nu_precession = dξ/dτ and nu_torsion = dψ/dτ, and epsilon.
    coefficients : dict of ndarray
        Omega_x0..Omega_x5, Omega_y0..Omega_y5, Omega_z0..Omega_z3, A0, A1, A2 (Ã of
        Eq 41) as in Eqs 38-41, plus Omega_x6 (of sin ψ in Ω_x) and Omega_y6 (of cos ψ in
        Ω_y), which Eqs 38-39 lack (0 for ``printed``).
    mask : ndarray of bool
        True where the solution is singular or near-singular (values NaN there).
    flags : ndarray of uint8
        Why, as bits of :data:`REASONS` (text: :attr:`reason`).
    parameters : dict of ndarray
        The inputs Ix, Iy, Iz, C, gamma, epsilon broadcast to the parameter shape.

    Examples
    --------
    >>> import numpy as np
    >>> from dualspin import load_case, kbm
    >>> sol = kbm.solve_case(load_case("config/cases/paper_eq63.yaml"), "derived")
    >>> round(float(sol.constants["gamma"]), 4), round(float(sol.constants["a"]), 4)
    (0.2971, 0.6324)
    >>> {k: round(float(v), 4) for k, v in sol.rms().items()}  # the measure of Figs 3-4
    {'rms_wx': 0.1371, 'rms_wy': 0.4027, 'rms_wz': 0.0319, 'rms_alpha': 0.5664}
    >>> np.round(sol.evaluate(np.array([0.0, 1.0]))["wx_bar"], 4)  # Eq 27 at tau = 0, 1
    array([0.5982, 0.2964])
    """

    variant: str
    constants: dict
    coefficients: dict
    mask: np.ndarray
    flags: np.ndarray = field(repr=False)
    parameters: dict = field(repr=False, default_factory=dict)

    @property
    def shape(self) -> tuple[int, ...]:
        """The parameter shape S of every constant and coefficient."""
        return self.mask.shape

    @property
    def reason(self) -> np.ndarray:
        """Why each point is masked: array of str, "" where the solution is fine."""
        return reason_text(self.flags)

    def _phases(self, tau, rates=None):
        tau = np.asarray(tau, dtype=float)
        c = self.constants
        ex = (...,) + (None,) * tau.ndim
        nx, na = rates if rates is not None else (c["nu_precession"], c["nu_torsion"])
        xi = c["beta_x"][ex] + nx[ex] * tau
        psi = c["beta_a"][ex] + na[ex] * tau
        return xi, psi, ex

    def evaluate(self, tau) -> dict[str, np.ndarray]:
        """The first-order solution, Eqs 27-30, at the times ``tau``.

        Parameters
        ----------
        tau : array_like
            Nondimensional times τ = ω′z t (Eq 14), any shape T.

        Returns
        -------
        dict of ndarray
            ``wx_bar``, ``wy_bar``, ``wz_bar`` (ω̄ of Eq 14), ``alpha_bar`` (ᾱ = α [rad])
            and ``alpha_p_bar`` (dᾱ/dτ, differentiated analytically), each of shape S + T.
        """
        xi, psi, ex = self._phases(tau)
        c = self.constants
        wx, wy, wz, al, alp = G.solution(
            np.cos(xi), np.sin(xi), np.cos(psi), np.sin(psi),
            *(c[n][ex] for n in ("a", "b", "e", "f_x", "f_y", "epsilon", "nu_precession",
                                 "nu_torsion")),
            *(self.coefficients[n][ex] for n in COEFFICIENT_NAMES))
        return {"wx_bar": wx, "wy_bar": wy, "wz_bar": wz, "alpha_bar": al, "alpha_p_bar": alp}

    def unperturbed(self, tau) -> dict[str, np.ndarray]:
        """The unperturbed solution, Eqs 22-25 (ξ = τ + β_x, ψ = γ τ + β_a).

        Parameters
        ----------
        tau : array_like
            Nondimensional times τ (Eq 14), any shape T.

        Returns
        -------
        dict of ndarray
            The keys of :meth:`evaluate`: the form of Eqs 27-30 at ε = 0 with the rates 1
            and γ; NaN where masked.
        """
        c = self.constants
        g = c["gamma"]
        xi, psi, ex = self._phases(tau, (np.ones_like(g), g))
        nan = np.where(self.mask, np.nan, 1.0)[ex]
        values = G.solution(
            np.cos(xi), np.sin(xi), np.cos(psi), np.sin(psi),
            *(c[n][ex] for n in ("a", "b", "e", "f_x", "f_y")), 0.0, 1.0, g[ex],
            *(0.0 for _ in COEFFICIENT_NAMES))
        return {k: v * nan * np.ones_like(xi) for k, v in zip(
            ("wx_bar", "wy_bar", "wz_bar", "alpha_bar", "alpha_p_bar"), values, strict=True)}

    def rms(self) -> dict[str, np.ndarray]:
        """The paper's perturbation measure (Figs 3-4): RMS of the short-term coefficients.

        rms_wx = sqrt((Omega_x0^2 + ... + Omega_x5^2 + Omega_x6^2) / 6): the mean is over the
        six coefficients of Eq 38; the extra Omega_x6 (sin ψ, same frequency as
        Omega_x2 cos ψ) is added in quadrature to the ψ slot, so the measure equals the
        paper's whenever Omega_x6 = 0. Likewise rms_wy (Omega_y0..y6 / 6),
        rms_wz = sqrt(mean(Omega_z0..z3^2)) (4 terms), rms_alpha = sqrt(mean(A0..A2^2)).

        Returns
        -------
        dict of ndarray
            ``rms_wx``, ``rms_wy``, ``rms_wz``, ``rms_alpha`` (barred, dimensionless), shape S.
        """
        k = self.coefficients
        tmp = np.empty(self.shape)

        def root_mean_square(names, slots):
            acc = np.square(k[names[0]], out=np.empty(self.shape))  # an array at shape ()
            for n in names[1:]:
                acc += np.square(k[n], out=tmp)
            acc /= slots
            return np.sqrt(acc, out=acc)

        with np.errstate(over="ignore"):  # squares beyond 1.8e308 give an inf RMS
            return {
                "rms_wx": root_mean_square([f"Omega_x{i}" for i in range(7)], 6),
                "rms_wy": root_mean_square([f"Omega_y{i}" for i in range(7)], 6),
                "rms_wz": root_mean_square([f"Omega_z{i}" for i in range(4)], 4),
                "rms_alpha": root_mean_square(["A0", "A1", "A2"], 3),
            }


def first_order_ratio(sol: KBMSolution) -> np.ndarray:
    """Size of the first-order terms against the zeroth order (Eqs 22-25 vs 38-41), per point.

    :math:`r = ε max|Ω| / Z`, the max over all coefficients of Eqs 38-41
    (Omega_x0..x6, Omega_y0..y6, Omega_z0..z3, A0..A2) and
    :math:`Z = max(a + |f_x|, a + |f_y|, |b|, e)`, the largest zeroth-order amplitude
    (Eqs 22-25) of the barred state, in which the expansion is ordered. Paper case (Eq 63):
    r = 0.020 (printed), 0.011 (derived); it grows like :math:`ε / |γ - 1|^2`
    towards the γ = 1 resonance.

    Parameters
    ----------
    sol : KBMSolution
        A solution of any parameter shape S.

    Returns
    -------
    ndarray
        r, shape S (dimensionless): 0 where every coefficient is 0, inf where only Z is, NaN
        where the solution is masked.

    Examples
    --------
    >>> from dualspin import load_case, kbm
    >>> sol = kbm.solve_case(load_case("config/cases/paper_eq63.yaml"), "derived")
    >>> round(float(kbm.first_order_ratio(sol)), 3)
    0.011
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
    """Constants and coefficients of a KBM variant (Eqs 22-60), broadcast over parameters
    and initial states.

    Singular points are masked (NaN values, ``reason`` set), never raised.

    What it does not check: the barred parameters and states carry neither a rotor torque
    nor beam damping, so this array-level solve always returns the free-rotor (T~ = 0 in
    Eq 10), undamped (c_y = 0 in Eq 11) solution; and it masks, it does not refuse. For a
    dimensional case use :func:`dualspin.kbm.solve_case`, which refuses what the closed
    form does not model (:mod:`dualspin.kbm.validity`).

    Parameters
    ----------
    bar : Barred or mapping
        A :class:`~dualspin.model.scaling.Barred` or a mapping with (array) values for the
        barred parameters of Eq 14: Ix, Iy, Iz, C (inertias over ε A and A), gamma (γ),
        epsilon (ε). All broadcast to one parameter shape S.
    init : BarredInitial or mapping
        A :class:`~dualspin.model.scaling.BarredInitial` or a mapping wx, wy, wz, alpha,
        alpha_p: the barred initial state (ω̄ of Eq 14, ᾱ [rad], alpha_p = dᾱ/dτ).
    variant : {"printed", "derived", "improved"}, optional
        The paper's formulas as printed, the consistent derived solution (default), or the
        derived one with the exact linearised phase rates (see the module docstring).
    max_first_order : float or None, optional
        Points where :func:`first_order_ratio` exceeds it are masked too (reason
        "near_singular"); None masks only the exact zeros of the denominators. The default
        0.5: a first-order expansion is only useful while its first-order terms are small
        against the zeroth order; with a ratio r the omitted second-order terms are of
        relative size ~r², at r = 0.5 already half the first-order correction itself.
        Measured against the full equations (Eq 62 parameters with γ varied, τ in [0, 100],
        ``derived``): r = 0.011 at γ = 0.3 gives a max error of 8 % of the ω̄x, ω̄y
        amplitude, r = 0.18 (γ = 0.8) 34 %, r = 0.81 (γ = 0.9) 220 %, worse than no
        correction. So 0.5 masks where the closed form is no perturbation solution at all
        (:math:`|γ - 1|` below ~0.12 there) and leaves everything of a usable size;
        pass a smaller fraction for a stricter cut.

    Returns
    -------
    KBMSolution
        Of parameter shape S.

    Raises
    ------
    ParameterError
        For an unknown variant or missing or non-numeric inputs.

    Examples
    --------
    Three torsion frequencies of the paper's craft; γ = 1 is the torsion-precession
    resonance:

    >>> import numpy as np
    >>> from dualspin import load_case, kbm
    >>> from dualspin.model.scaling import barred, barred_initial
    >>> case = load_case("config/cases/paper_eq63.yaml")
    >>> bar = {**barred(case).__dict__, "gamma": np.array([0.5, 1.0, 2.0])}
    >>> sol = kbm.solve(bar, barred_initial(case), "derived")
    >>> sol.shape, sol.mask.tolist()
    ((3,), [False, True, False])
    >>> sol.reason.tolist()
    ['', 'gamma=1 resonance', '']
    """
    p, s, shape = check_inputs(bar, init, variant, max_first_order)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return _solve(p, s, variant, shape, max_first_order)


def _constants(p, s):
    """Eqs 22-25 at tau = 0: a, b, e, cos and sin of beta_x and beta_a."""
    acx, asx, ecx, esx = G.initial(s["wx"], s["wy"], s["wz"], s["alpha"], s["alpha_p"],
                                   p["gamma"], p["Iy"])
    a, e = np.sqrt(acx * acx + asx * asx), np.sqrt(ecx * ecx + esx * esx)
    return (a, s["wz"], e, *_unit(acx, asx, a), *_unit(ecx, esx, e))


def _rates(p, variant, b, rates):
    """Phase rates nu_x, nu_a, kappa = (nu_a - gamma)/eps of the variant (and lin_ok)."""
    g, eps = p["gamma"], p["epsilon"]
    xi1, psi1, xi1_e = rates[2:]
    if variant == "improved":
        wx_lin, nu_a, lin_ok = linear_frequencies(p["Ix"], p["Iy"], p["Iz"], p["C"], g, eps, b)
        return wx_lin + eps * xi1_e, nu_a, (nu_a - g) / eps, lin_ok
    return 1.0 + eps * xi1, g + eps * psi1, psi1, None


def _solve(p, s, variant, shape, max_first_order) -> KBMSolution:
    a, b, e, cx, sx, ca, sa = _constants(p, s)
    g = p["gamma"]
    base = (cx, sx, ca, sa, a, b, e, g, p["Ix"], p["Iy"], p["Iz"], p["C"])
    rates = G.rates(a, b, e, g, p["Ix"], p["Iy"], p["Iz"], p["C"])
    nu_x, nu_a, kappa, lin_ok = _rates(p, variant, b, rates)
    flags = _flags(p, variant, nu_a, lin_ok)
    if variant == "printed":
        values = G.printed(*base)
    else:
        values = G.derived(*base, nu_x, nu_a, kappa)
    coefficients = dict(zip(COEFFICIENT_NAMES, values, strict=True))
    constants = {"a": a, "b": b, "e": e, "beta_x": np.arctan2(sx, cx),
                 "beta_a": np.arctan2(sa, ca), "f_x": rates[0], "f_y": rates[1],
                 "gamma": g, "xi1": rates[2], "psi1": rates[3], "nu_precession": nu_x,
                 "nu_torsion": nu_a, "epsilon": p["epsilon"]}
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
            dct[n] = np.asarray(v) if np.shape(v) == shape else np.broadcast_to(v, shape)
    params = {n: np.broadcast_to(v, shape) for n, v in p.items()}
    return KBMSolution(variant, constants, coefficients, mask, flags, params)
