"""The KBM map fused per point: coefficients and RMS of Eqs 38-60 in one compiled loop.

The same generated expressions as :func:`dualspin.kbm.solve` (:mod:`dualspin.kbm.generated`),
compiled by numba for scalars and looped over the points, so no array temporaries are made.
Without numba (it is an optional dependency) :func:`map_rms` runs the numpy path,
``solve(...).rms()``, which gives the same numbers to round-off.
"""

from __future__ import annotations

import math

import numpy as np

from dualspin.errors import ParameterError
from dualspin.kbm import generated as G
from dualspin.kbm.closed_form import (
    INITIAL_KEYS,
    MAX_FIRST_ORDER,
    PARAMETER_KEYS,
    VARIANTS,
    _inputs,
    solve,
)

try:
    import numba
except ImportError:  # the core install has no numba: numpy path
    numba = None

RMS_KEYS = ("rms_wx", "rms_wy", "rms_wz", "rms_alpha")
# the generated functions _point calls (numba-compiled in place by _kernel)
initial, rates, printed, derived, characteristic = (
    G.initial, G.rates, G.printed, G.derived, G.characteristic)


def _unit(x, y, r):
    """(cos, sin) of the angle of (x, y) with radius r; angle 0 where r = 0."""
    if r == 0.0:
        return 1.0, 0.0
    return x / r, y / r


def _point(Ix, Iy, Iz, C, g, eps, wx, wy, wz, al, alp, variant, max_first_order, out):
    """One point: out[:4] = rms_wx, rms_wy, rms_wz, rms_alpha; returns the flags of
    :data:`dualspin.kbm.REASONS` (the scalar form of ``closed_form._flags`` and the mask
    of :func:`dualspin.kbm.first_order_ratio`)."""
    acx, asx, ecx, esx = initial(wx, wy, wz, al, alp, g, Iy)
    a = math.sqrt(acx * acx + asx * asx)
    e = math.sqrt(ecx * ecx + esx * esx)
    cx, sx = _unit(acx, asx, a)
    ca, sa = _unit(ecx, esx, e)
    b = wz
    f_x, f_y, xi1, psi1, xi1_e = rates(a, b, e, g, Ix, Iy, Iz, C)
    flags = 0
    if g == 0.0:
        flags |= 1
    if g - 1.0 == 0.0 or g + 1.0 == 0.0:
        flags |= 2
    if 3.0 * g - 1.0 == 0.0 or 3.0 * g + 1.0 == 0.0:
        flags |= 4
    if C == 0.0:
        flags |= 8
    if variant == 1:
        nu_x, nu_a, kappa = 1.0 + eps * xi1, g + eps * psi1, psi1
    elif variant == 2:
        c4, c2, c0 = characteristic(Ix, Iy, Iz, C, g, eps, b)
        disc = c2 * c2 - 4.0 * c4 * c0
        big = (c2 + math.sqrt(disc)) / (2.0 * c4) if disc >= 0.0 else math.nan
        small = c0 / (c4 * big)
        if not (c4 > 0.0 and big > 0.0 and small > 0.0):
            flags |= 32
        if abs(g) < 1.0:
            nu_x, nu_a = math.sqrt(big) + eps * xi1_e, math.sqrt(small)
        else:
            nu_x, nu_a = math.sqrt(small) + eps * xi1_e, math.sqrt(big)
        if not 1.0 - eps * Iy > 0.0:
            flags |= 64
        kappa = (nu_a - g) / eps
    if variant != 0 and nu_a == 0.0 and g != 0.0:
        flags |= 16
    if flags:
        for j in range(4):
            out[j] = math.nan
        return flags
    if variant == 0:
        k = printed(cx, sx, ca, sa, a, b, e, g, Ix, Iy, Iz, C)
    else:
        k = derived(cx, sx, ca, sa, a, b, e, g, Ix, Iy, Iz, C, nu_x, nu_a, kappa)
    top = 0.0
    for v in k:
        top = max(top, abs(v))
    zeroth = max(a + abs(f_x), a + abs(f_y), abs(b), e)
    num = eps * top
    ratio = 0.0 if num == 0.0 else num / zeroth
    if not ratio <= max_first_order:
        for j in range(4):
            out[j] = math.nan
        return 128
    sx_, sy_ = 0.0, 0.0
    for j in range(7):
        sx_ += k[j] * k[j]
        sy_ += k[7 + j] * k[7 + j]
    sz_ = k[14] * k[14] + k[15] * k[15] + k[16] * k[16] + k[17] * k[17]
    sa_ = k[18] * k[18] + k[19] * k[19] + k[20] * k[20]
    out[0] = math.sqrt(sx_ / 6.0)
    out[1] = math.sqrt(sy_ / 6.0)
    out[2] = math.sqrt(sz_ / 4.0)
    out[3] = math.sqrt(sa_ / 3.0)
    return 0


def _loop(Ix, Iy, Iz, C, g, eps, wx, wy, wz, al, alp, variant, max_first_order, rms, flags):
    for i in range(Ix.shape[0]):
        flags[i] = _point(Ix[i], Iy[i], Iz[i], C[i], g[i], eps[i], wx[i], wy[i], wz[i], al[i],
                          alp[i], variant, max_first_order, rms[i])


_compiled = None


def _kernel():
    """The numba-compiled loop: compiled on first use, cached on disk by numba.

    The per-point functions are inlined into the loop (numba's ``inline="always"``), so LLVM
    optimises across them; results are bit-identical to calling them (~1.3x faster).
    """
    global _compiled, _point, _unit, initial, rates, printed, derived, characteristic
    if _compiled is None:
        jit = numba.njit(error_model="numpy", nogil=True, cache=True)
        inline = numba.njit(error_model="numpy", nogil=True, cache=True, inline="always")
        initial, rates, printed, derived, characteristic = (
            inline(getattr(G, n)) for n in ("initial", "rates", "printed", "derived",
                                            "characteristic"))
        _unit, _point = inline(_unit), inline(_point)
        _compiled = jit(_loop)
    return _compiled


def map_rms(bar, init, variant: str = "derived", max_first_order: float | None = MAX_FIRST_ORDER,
            compiled: bool | None = None) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """RMS of the short-term coefficients (:meth:`KBMSolution.rms`) and the uint8 flags of
    :data:`dualspin.kbm.REASONS`, over broadcast parameter arrays; NaN where flagged.

    Arguments as :func:`dualspin.kbm.solve`. ``compiled``: None uses the numba loop when
    numba is installed, True requires it, False forces the numpy path.
    """
    if compiled is None:
        compiled = numba is not None
    if compiled and numba is None:
        raise ParameterError("compiled", "needs numba (pip install dualspin[fast])")
    if not compiled:
        sol = solve(bar, init, variant, max_first_order)
        return {k: np.asarray(v) for k, v in sol.rms().items()}, np.asarray(sol.flags)
    p, s, shape = _inputs(bar, init, variant, max_first_order)
    flat = [np.ascontiguousarray(np.broadcast_to(v, shape), dtype=float).ravel()
            for v in (*(p[k] for k in PARAMETER_KEYS), *(s[k] for k in INITIAL_KEYS))]
    n = flat[0].shape[0]
    rms = np.empty((n, 4))
    flags = np.empty(n, dtype=np.uint8)
    limit = math.inf if max_first_order is None else float(max_first_order)
    _kernel()(*flat, VARIANTS.index(variant), limit, rms, flags)
    return ({k: rms[:, j].reshape(shape) for j, k in enumerate(RMS_KEYS)},
            flags.reshape(shape))
