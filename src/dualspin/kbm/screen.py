"""Closed-form screening fused per point: a bound on the nutation angle over all time.

For every point (barred parameters and initial state, Eq 14) one compiled loop computes the
KBM coefficients (:func:`dualspin.kbm.kernel.coefficients_of`), then from the amplitudes alone
an upper bound on the nutation angle theta = angle(z, H) over all time, which also bounds the
pointing error ``|delta|`` of every boresight (:mod:`dualspin.analysis.pointing`), and the
paper's perturbation measure rms_wx. No time grid and no array temporaries: the bound is
:func:`dualspin.analysis.envelope.harmonic_bound` computed from the coefficients instead of
from a Fourier transform of the sampled solution, equal to it to round-off.

The bound. With H scaled by A eps omega_z' (Eq 20), D = eps (Ix - Iz), s = sin alpha,
c = cos alpha (barred inertias),

    H = ((1 - D s^2) wx - D s c wz,  wy + Iy alpha',  1/eps + (C + D s^2) wz - D s c wx).

The complex transverse part Z = wx + i (wy + Iy alpha') is a sum of harmonics
exp(i (m xi + n psi)) of the two phases (Eqs 27-41): ``|Z|`` <= the sum of the magnitudes of its
complex amplitudes. Likewise ``|wx|`` <= Wx, ``|alpha|`` <= Al (sums of the real harmonics'
amplitudes), wz lies within its mean +- the rest of its amplitudes Wz; with S = min(1, Al),
the alpha-dependent terms add at most ``|D|`` (S^2 Wx + S Wz) to ``|H_t|`` and take at most
``|D|`` (S^2 Wz + S Wx) from H_z, so theta <= atan2(``|H_t|`` bound, H_z lower bound), and pi where
that lower bound is not positive.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from dualspin.errors import ParameterError
from dualspin.kbm import generated as G
from dualspin.kbm import kernel
from dualspin.kbm.closed_form import (
    MAX_FIRST_ORDER,
    VARIANTS,
    check_inputs,
)
from dualspin.kbm.kernel import (
    coefficients_of,
    compile_loop,
    loop_inputs,
    loop_signature,
    numba,
    source_digest,
)

#: the terms of Eqs 38-41 as this module reads them: coefficient -> (variable, cos|sin, (m, n))
#: of Omega_x and Omega_y (the harmonics of Z) and tilde-A; checked against the generated code
EXPECTED_TERMS = {
    "Omega_x0": ("x", "s", (1, 0)), "Omega_x1": ("x", "c", (1, 0)),
    "Omega_x2": ("x", "c", (0, 1)), "Omega_x3": ("x", "c", (0, 3)),
    "Omega_x4": ("x", "c", (1, 2)), "Omega_x5": ("x", "c", (1, -2)),
    "Omega_x6": ("x", "s", (0, 1)), "Omega_y0": ("y", "c", (1, 0)),
    "Omega_y1": ("y", "s", (1, 0)), "Omega_y2": ("y", "s", (0, 1)),
    "Omega_y3": ("y", "s", (0, 3)), "Omega_y4": ("y", "s", (1, 2)),
    "Omega_y5": ("y", "s", (1, -2)), "Omega_y6": ("y", "c", (0, 1)),
    "Omega_z0": ("z", "c", (0, 0)), "Omega_z1": ("z", "c", (0, 2)),
    "Omega_z2": ("z", "c", (1, -1)), "Omega_z3": ("z", "c", (1, 1)),
    "A0": ("a", "c", (0, 1)), "A1": ("a", "s", (0, 1)), "A2": ("a", "c", (1, 0)),
}
if G.TERMS != EXPECTED_TERMS or list(G.COEFFICIENTS) != list(EXPECTED_TERMS):
    raise ImportError("dualspin.kbm.generated has terms other than dualspin.kbm.screen reads")


def _njit(f):
    if numba is None:
        return f
    return numba.njit(error_model="numpy", nogil=True, cache=True, inline="always")(f)


@_njit
def _pair(xc, xs, yc, ys):
    """``|amplitude at +theta|`` + ``|amplitude at -theta|`` of Z = (xc + i yc) cos theta +
    (xs + i ys) sin theta: (``|P - iQ|`` + ``|P + iQ|``) / 2, P = xc + i yc, Q = xs + i ys."""
    u, v, w, z = xc + ys, yc - xs, xc - ys, yc + xs
    return 0.5 * (math.sqrt(u * u + v * v) + math.sqrt(w * w + z * z))


def _bound_point_of(variant: int):
    """(theta bound [rad], rms_wx, flags) of one point of variant ``VARIANTS[variant]`` (a
    closure constant: see :func:`dualspin.kbm.kernel.coefficients_of`), its 11 inputs in one
    tuple; NaN where flagged."""
    coefficients = coefficients_of(variant)

    def bound_point(x, max_first_order):
        Ix, Iy, Iz, C, g, eps, wx, wy, wz, al, alp = x
        k, (a, b, e, f_x, f_y, nu_x, nu_a), flags = coefficients(
            Ix, Iy, Iz, C, g, eps, wx, wy, wz, al, alp, max_first_order)
        if flags:
            return math.nan, math.nan, flags
        A0, A1, A2 = k[18], k[19], k[20]
        # Z = X + i Y, X = wx, Y = wy + Iy alpha'; per harmonic the cos and sin parts of X
        # and Y. (1, 0): wx = (a + eps Omega_x1) cos xi + eps Omega_x0 sin xi; Y adds
        # -Iy eps nu_x A2 sin xi
        xc0, xs0 = a + eps * k[1], eps * k[0]
        yc0, ys0 = eps * k[7], a + eps * k[8] - Iy * eps * nu_x * A2
        # (0, 1): wx = (f_x + eps Omega_x2) cos psi + eps Omega_x6 sin psi;
        # alpha' = -nu_a (e + eps A0) sin psi + nu_a eps A1 cos psi
        xc1, xs1 = f_x + eps * k[2], eps * k[6]
        yc1 = eps * k[13] + Iy * nu_a * eps * A1
        ys1 = f_y + eps * k[9] - Iy * nu_a * (e + eps * A0)
        ht = (_pair(xc0, xs0, yc0, ys0) + _pair(xc1, xs1, yc1, ys1)
              + _pair(eps * k[3], 0.0, 0.0, eps * k[10])  # (0, 3)
              + _pair(eps * k[4], 0.0, 0.0, eps * k[11])  # (1, 2)
              + _pair(eps * k[5], 0.0, 0.0, eps * k[12]))  # (1, -2)
        Wx = (math.sqrt(xc0 * xc0 + xs0 * xs0) + math.sqrt(xc1 * xc1 + xs1 * xs1)
              + eps * (abs(k[3]) + abs(k[4]) + abs(k[5])))
        wz_mean = b + eps * k[14]
        wz_rest = eps * (abs(k[15]) + abs(k[16]) + abs(k[17]))
        Wz = abs(wz_mean) + wz_rest
        Al = math.sqrt((e + eps * A0) ** 2 + (eps * A1) ** 2) + eps * abs(A2)
        S = min(1.0, Al)
        d = abs(eps * (Ix - Iz))
        ht += d * (S * S * Wx + S * Wz)
        wz_low = wz_mean - wz_rest if C >= 0 else wz_mean + wz_rest
        hz = 1.0 / eps + C * wz_low - d * (S * S * Wz + S * Wx)
        theta = math.atan2(ht, hz) if hz > 0 else math.pi
        s_x = (k[0] * k[0] + k[1] * k[1] + k[2] * k[2] + k[3] * k[3] + k[4] * k[4]
               + k[5] * k[5] + k[6] * k[6])
        return theta, math.sqrt(s_x / 6.0), flags

    return _njit(bound_point)


# one per variant, globals of the loop (its closure holds only constants: the variant)
_bound_printed, _bound_derived, _bound_improved = (_bound_point_of(v) for v in range(3))


def _loop_for(variant):
    source = SOURCE_DIGEST

    def loop(Ix, Iy, Iz, C, g, eps, wx, wy, wz, al, alp, max_first_order, theta, rms_wx,
             flags):
        if len(source) == 0:  # never: keeps the sources' digest in the closure (cache key)
            return
        for i in range(flags.shape[0]):
            x = Ix[i], Iy[i], Iz[i], C[i], g[i], eps[i], wx[i], wy[i], wz[i], al[i], alp[i]
            if variant == 0:  # a constant: numba keeps one branch
                point = _bound_printed(x, max_first_order)
            elif variant == 1:
                point = _bound_derived(x, max_first_order)
            else:
                point = _bound_improved(x, max_first_order)
            theta[i], rms_wx[i], flags[i] = point

    return loop


#: digest of the sources the screening loop inlines (this module, the map kernel's
#: coefficients and the generated expressions)
SOURCE_DIGEST = source_digest(sys.modules[__name__], kernel, G)

_compiled = {}


def _kernel(variant: int):
    """The screening loop of a variant: compiled once, for the one signature of
    :func:`dualspin.kbm.kernel.loop_signature` with two outputs (theta_bound, rms_wx), then
    loaded from numba's disk cache; the Python loop without numba."""
    if variant not in _compiled:
        loop = _loop_for(variant)
        _compiled[variant] = (compile_loop(loop, loop_signature(2)) if numba is not None
                              else loop)
    return _compiled[variant]


def screen(bar, init, variant: str = "improved",
           max_first_order: float | None = MAX_FIRST_ORDER) -> tuple[dict, np.ndarray]:
    """Bound on the nutation angle over all time and the perturbation measure, per point.

    Parameters
    ----------
    bar, init, variant, max_first_order
        As in :func:`dualspin.kbm.solve`: barred parameters (``Ix, Iy, Iz, C, gamma,
        epsilon``) and initial state (``wx, wy, wz, alpha, alpha_p``) of Eq 14, arrays
        broadcasting together.

    Returns
    -------
    values : dict of ndarray
        ``theta_bound`` [rad]: an upper bound on the nutation angle angle(z, H) over all time,
        and on the pointing error of every boresight; ``rms_wx`` (barred): the paper's
        measure, RMS of the Omega_x coefficients (Eq 38). NaN where flagged.
    flags : ndarray of uint8
        Bits of :data:`dualspin.kbm.REASONS` (text: :func:`dualspin.kbm.reason_text`).

    Raises
    ------
    ParameterError
        For an unknown variant or bad inputs.

    Examples
    --------
    >>> import numpy as np
    >>> from dualspin import load_case
    >>> from dualspin.kbm.screen import screen
    >>> from dualspin.model.scaling import barred, barred_initial
    >>> case = load_case("config/cases/paper_eq63.yaml")
    >>> values, flags = screen(barred(case).__dict__, barred_initial(case))
    >>> round(float(np.degrees(values["theta_bound"])), 3)
    0.417
    """
    if variant not in VARIANTS:
        raise ParameterError("variant", f"must be one of {VARIANTS}, got {variant!r}")
    p, s, shape = check_inputs(bar, init, variant, max_first_order)
    n = math.prod(shape)
    theta, rms = np.empty(n), np.empty(n)
    flags = np.empty(n, dtype=np.uint8)
    limit = math.inf if max_first_order is None else float(max_first_order)
    _kernel(VARIANTS.index(variant))(*loop_inputs(p, s, shape), limit, theta, rms, flags)
    return ({"theta_bound": theta.reshape(shape), "rms_wx": rms.reshape(shape)},
            flags.reshape(shape))
