"""The KBM map fused per point: coefficients and RMS of Eqs 38-60 in one compiled loop.

The same generated expressions as :func:`dualspin.kbm.solve` (:mod:`dualspin.kbm.generated`),
compiled by numba for scalars and looped over the points, so no array temporaries are made.
The loop body has no branch: the singular cases of :data:`dualspin.kbm.REASONS` become bit
flags and selects, the variant is a compile-time constant, and every tuple index is static,
so LLVM vectorises the loop (four points per AVX2 instruction). The loop takes one argument
layout (:data:`LOOP_SIGNATURE`: every input a 1-d contiguous array over the points), so each
variant is compiled once, whatever mix of scalars and arrays a caller has, and loaded from
numba's disk cache afterwards; :func:`compile_loop` holds a file lock while it compiles, so
that concurrent processes (test workers, pipeline jobs) do not compile the same loop twice.
The values equal those of the numpy path, ``solve(...).rms()``, to round-off (numba
evaluates x**3 as x*x*x, numpy calls pow); :func:`map_rms` runs that path without numba (an
optional dependency).
"""

from __future__ import annotations

import hashlib
import math
import sys
from pathlib import Path

import numpy as np

from dualspin.errors import ParameterError
from dualspin.jit import compile_lock
from dualspin.kbm import generated as G
from dualspin.kbm.closed_form import (
    INITIAL_KEYS,
    MAX_FIRST_ORDER,
    PARAMETER_KEYS,
    VARIANTS,
    check_inputs,
    solve,
)

try:
    import numba
except ImportError:  # the core install has no numba: numpy path
    numba = None

RMS_KEYS = ("rms_wx", "rms_wy", "rms_wz", "rms_alpha")


def source_digest(*modules) -> str:
    """SHA-256 of the source files of ``modules``: a compiled loop's closure constant.

    numba's disk cache keys a function by its own bytecode and its closure variables, not by
    the functions it inlines (:func:`coefficients_of`, :mod:`dualspin.kbm.generated`). A loop
    that holds the digest of those sources in its closure is compiled again when one of them
    changes, instead of loading a stale loop from the cache.
    """
    h = hashlib.sha256()
    for module in modules:
        h.update(Path(module.__file__).read_bytes())
    return h.hexdigest()
N_INPUTS = len(PARAMETER_KEYS) + len(INITIAL_KEYS)  # the loop's inputs, 11


def loop_signature(n_outputs: int):
    """The one numba signature a compiled loop over the points is compiled for.

    Parameters
    ----------
    n_outputs : int
        Number of float64 output arrays before the flags.

    Returns
    -------
    numba.core.typing.templates.Signature
        ``void(inputs..., max_first_order, outputs..., flags)``: the :data:`N_INPUTS` inputs
        (``PARAMETER_KEYS`` then ``INITIAL_KEYS``, barred, Eq 14) as read-only 1-d contiguous
        float64 arrays over the points (writable ones convert; :func:`loop_inputs`), the
        first-order limit (float64), ``n_outputs`` 1-d contiguous float64 arrays and the flags
        (uint8 array).
    """
    t = numba.types
    inputs = [t.Array(t.float64, 1, "C", readonly=True)] * N_INPUTS
    return t.void(*inputs, t.float64, *[t.float64[::1]] * n_outputs, t.uint8[::1])


#: signature of the compiled map loop (:func:`loop_signature` with the four ``RMS_KEYS``
#: outputs), the only one it is compiled for; None without numba
LOOP_SIGNATURE = None if numba is None else loop_signature(len(RMS_KEYS))
#: the variable of each coefficient in generated order, as _abs_max and _squares index them
LAYOUT = "x" * 7 + "y" * 7 + "z" * 4 + "a" * 3
if "".join(G.TERMS[n][0] for n in G.COEFFICIENTS) != LAYOUT:
    raise ImportError("dualspin.kbm.generated orders its coefficients differently from "
                      "dualspin.kbm.kernel.LAYOUT")


def _inline(f):
    """f compiled by numba where it is first called from compiled code and inlined there
    (``inline="always"``: LLVM optimises and vectorises across the calls); f without numba."""
    if numba is None:
        return f
    return numba.njit(error_model="numpy", nogil=True, cache=True, inline="always")(f)


initial, rates, printed, derived, characteristic = (
    _inline(f) for f in (G.initial, G.rates, G.printed, G.derived, G.characteristic))


@_inline
def _nanmax(x, y):
    """np.maximum(x, y): NaN propagates."""
    return x if (x >= y or x != x) else y


@_inline
def _abs_max(k):
    """max |k| over the 21 coefficients of :data:`dualspin.kbm.generated.COEFFICIENTS`; NaN is
    caught by the sums of squares in :func:`coefficients_of` (the builtin max is one maxpd per
    pair, and no branch in numba's IR)."""
    x = max(max(max(abs(k[0]), abs(k[1])), max(abs(k[2]), abs(k[3]))),
             max(max(abs(k[4]), abs(k[5])), abs(k[6])))
    y = max(max(max(abs(k[7]), abs(k[8])), max(abs(k[9]), abs(k[10]))),
             max(max(abs(k[11]), abs(k[12])), abs(k[13])))
    z = max(max(abs(k[14]), abs(k[15])), max(abs(k[16]), abs(k[17])))
    a = max(max(abs(k[18]), abs(k[19])), abs(k[20]))
    return max(max(x, y), max(z, a))


@_inline
def _squares(k):
    """Sums of squares of the coefficients of Omega_x (0-6), Omega_y (7-13), Omega_z (14-17)
    and tilde-A (18-20), added in the order of ``KBMSolution.rms``."""
    return (k[0] * k[0] + k[1] * k[1] + k[2] * k[2] + k[3] * k[3] + k[4] * k[4] + k[5] * k[5]
            + k[6] * k[6],
            k[7] * k[7] + k[8] * k[8] + k[9] * k[9] + k[10] * k[10] + k[11] * k[11]
            + k[12] * k[12] + k[13] * k[13],
            k[14] * k[14] + k[15] * k[15] + k[16] * k[16] + k[17] * k[17],
            k[18] * k[18] + k[19] * k[19] + k[20] * k[20])


def coefficients_of(variant: int):
    """The coefficients of one point of variant ``VARIANTS[variant]``, for compiled callers.

    The variant is a constant of the returned function's closure, so numba removes the other
    variants' branches before it inlines the generated expressions: a loop compiles only its
    own variant's (a third of the compile time of a variant passed as an argument).

    Parameters
    ----------
    variant : int
        Index of the variant in :data:`dualspin.kbm.VARIANTS`.

    Returns
    -------
    callable
        ``coefficients(Ix, Iy, Iz, C, g, eps, wx, wy, wz, al, alp, max_first_order)`` of
        scalars (barred, Eq 14), inlined into compiled callers: the 21 coefficients of
        :data:`dualspin.kbm.generated.COEFFICIENTS` (Eqs 38-41), the zeroth-order amplitudes
        and rates ``a, b, e, f_x, f_y, nu_x, nu_a`` (Eqs 22-37) and the flags of
        :data:`dualspin.kbm.REASONS` (the scalar form of ``closed_form._flags`` and of the
        mask of :func:`dualspin.kbm.first_order_ratio`; 0 where the solution is fine).
    """
    def coefficients(Ix, Iy, Iz, C, g, eps, wx, wy, wz, al, alp, max_first_order):
        acx, asx, ecx, esx = initial(wx, wy, wz, al, alp, g, Iy)
        a = math.sqrt(acx * acx + asx * asx)
        e = math.sqrt(ecx * ecx + esx * esx)
        cx, sx = (1.0, 0.0) if a == 0.0 else (acx / a, asx / a)  # beta_x = 0 where a = 0
        ca, sa = (1.0, 0.0) if e == 0.0 else (ecx / e, esx / e)
        b = wz
        f_x, f_y, xi1, psi1, xi1_e = rates(a, b, e, g, Ix, Iy, Iz, C)
        flags = (np.uint8(g == 0.0)
                 | np.uint8(g - 1.0 == 0.0 or g + 1.0 == 0.0) << 1
                 | np.uint8(3.0 * g - 1.0 == 0.0 or 3.0 * g + 1.0 == 0.0) << 2
                 | np.uint8(C == 0.0) << 3)
        if variant == 0:
            nu_x, nu_a = 1.0 + eps * xi1, g + eps * psi1
            k = printed(cx, sx, ca, sa, a, b, e, g, Ix, Iy, Iz, C)
        else:
            if variant == 1:
                nu_x, nu_a, kappa = 1.0 + eps * xi1, g + eps * psi1, psi1
            else:
                c4, c2, c0 = characteristic(Ix, Iy, Iz, C, g, eps, b)
                big = (c2 + math.sqrt(c2 * c2 - 4.0 * c4 * c0)) / (2.0 * c4)  # NaN if complex
                small = c0 / (c4 * big)
                flags |= np.uint8(not (c4 > 0.0 and big > 0.0 and small > 0.0)) << 5
                flags |= np.uint8(not 1.0 - eps * Iy > 0.0) << 6
                below = abs(g) < 1.0
                nu_x = (math.sqrt(big) if below else math.sqrt(small)) + eps * xi1_e
                nu_a = math.sqrt(small) if below else math.sqrt(big)
                kappa = (nu_a - g) / eps
            flags |= np.uint8(nu_a == 0.0 and g != 0.0) << 4
            k = derived(cx, sx, ca, sa, a, b, e, g, Ix, Iy, Iz, C, nu_x, nu_a, kappa)
        s_x, s_y, s_z, s_a = _squares(k)
        total = s_x + s_y + s_z + s_a  # NaN iff a coefficient is NaN
        num = eps * _abs_max(k)
        zeroth = _nanmax(_nanmax(a + abs(f_x), a + abs(f_y)), _nanmax(abs(b), e))
        ratio = 0.0 if num == 0.0 else num / zeroth
        if not flags:
            flags = np.uint8(total != total or not ratio <= max_first_order) << 7
        return k, (a, b, e, f_x, f_y, nu_x, nu_a), flags

    return _inline(coefficients)


def _point_of(variant: int):
    """One point of variant ``VARIANTS[variant]`` (a closure constant), its 11 inputs in one
    tuple: rms_wx, rms_wy, rms_wz, rms_alpha and the flags of :func:`coefficients_of`; the
    RMS values are NaN where flagged."""
    coefficients = coefficients_of(variant)

    def point(x, max_first_order):
        Ix, Iy, Iz, C, g, eps, wx, wy, wz, al, alp = x
        k, _, flags = coefficients(Ix, Iy, Iz, C, g, eps, wx, wy, wz, al, alp,
                                   max_first_order)
        if flags:
            return math.nan, math.nan, math.nan, math.nan, flags
        s_x, s_y, s_z, s_a = _squares(k)
        return (math.sqrt(s_x / 6.0), math.sqrt(s_y / 6.0), math.sqrt(s_z / 4.0),
                math.sqrt(s_a / 3.0), flags)

    return _inline(point)


# one per variant, globals of the loop (a closure may hold only constants numba can key its
# disk cache by: the variant, not a compiled function)
_point_printed, _point_derived, _point_improved = (_point_of(v) for v in range(3))
if VARIANTS != ("printed", "derived", "improved"):
    raise ImportError("dualspin.kbm.kernel has one point function per variant of "
                      "('printed', 'derived', 'improved')")


def loop_for(variant: int):
    """The uncompiled loop over the points of one variant, for numba to compile.

    The variant is a constant of the closure, so that LLVM removes the other variants'
    branches. :func:`compiled_loop` compiles it once per variant for :data:`LOOP_SIGNATURE`
    with the disk cache; compile it yourself (``numba.njit(LOOP_SIGNATURE,
    error_model="numpy")(loop_for(v))``) to time the compilation or inspect the code without
    the cache, and call the result through :func:`run_loop`.

    Parameters
    ----------
    variant : int
        Index of the variant in :data:`dualspin.kbm.VARIANTS`.

    Returns
    -------
    callable
        ``loop(Ix, Iy, Iz, C, gamma, eps, wx, wy, wz, alpha, alpha_p, max_first_order,
        rms_wx, rms_wy, rms_wz, rms_alpha, flags)``: each input a 1-d contiguous float64 array
        over the points (barred, Eq 14; :func:`loop_inputs`), ``max_first_order`` a float;
        fills the five output arrays in place.
    """

    source = SOURCE_DIGEST

    def loop(Ix, Iy, Iz, C, g, eps, wx, wy, wz, al, alp, max_first_order,
             rms_wx, rms_wy, rms_wz, rms_alpha, flags):
        if len(source) == 0:  # never: keeps the sources' digest in the closure (cache key)
            return
        for i in range(flags.shape[0]):
            x = Ix[i], Iy[i], Iz[i], C[i], g[i], eps[i], wx[i], wy[i], wz[i], al[i], alp[i]
            if variant == 0:  # a constant: numba keeps one branch
                point = _point_printed(x, max_first_order)
            elif variant == 1:
                point = _point_derived(x, max_first_order)
            else:
                point = _point_improved(x, max_first_order)
            rms_wx[i], rms_wy[i], rms_wz[i], rms_alpha[i], flags[i] = point

    return loop


def compile_loop(loop, signature):
    """A loop compiled by numba for one signature only, through the disk cache.

    Compiled (or loaded from numba's cache) at once, under a file lock shared by the processes
    that use this source tree, so that concurrent processes compile a loop once between them.

    Parameters
    ----------
    loop : callable
        Python function numba can compile in nopython mode (:func:`loop_for`).
    signature : numba signature
        E.g. :data:`LOOP_SIGNATURE` (:func:`loop_signature`).

    Returns
    -------
    numba dispatcher
        With the one overload of ``signature``; arguments of other types raise ``TypeError``
        instead of compiling another copy.
    """
    with compile_lock():
        return numba.njit(signature, error_model="numpy", nogil=True, cache=True)(loop)


#: digest of the sources the map loop inlines (this module and the generated coefficients)
SOURCE_DIGEST = source_digest(sys.modules[__name__], G)

_compiled = {}


def compiled_loop(variant: str):
    """The compiled loop of :func:`loop_for` that :func:`map_rms` runs for a variant.

    Compiled once per variant for :data:`LOOP_SIGNATURE` (loaded from numba's disk cache
    after the first process), then kept for the process.

    Parameters
    ----------
    variant : str
        One of :data:`dualspin.kbm.VARIANTS`.

    Returns
    -------
    numba dispatcher
        ``loop_for(VARIANTS.index(variant))`` compiled for :data:`LOOP_SIGNATURE`.

    Raises
    ------
    ParameterError
        For an unknown variant, or without numba.
    """
    if variant not in VARIANTS:
        raise ParameterError("variant", f"must be one of {VARIANTS}, got {variant!r}")
    if numba is None:
        raise ParameterError("compiled", "needs numba (pip install dualspin[fast])")
    if variant not in _compiled:
        _compiled[variant] = compile_loop(loop_for(VARIANTS.index(variant)), LOOP_SIGNATURE)
    return _compiled[variant]


def map_rms(bar, init, variant: str = "derived", max_first_order: float | None = MAX_FIRST_ORDER,
            compiled: bool | None = None) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The perturbation measure of Figs 3-4 over broadcast parameter arrays, fused per point.

    The RMS of the short-term coefficients (:meth:`~dualspin.kbm.KBMSolution.rms`, Eqs 38-41)
    and the flags of :data:`dualspin.kbm.REASONS`, without building a
    :class:`~dualspin.kbm.KBMSolution`: the generated expressions compiled by numba into one
    loop over the points (the numpy path of :func:`~dualspin.kbm.solve` without numba). Equal
    to the numpy path to round-off.

    Parameters
    ----------
    bar, init, variant, max_first_order
        As in :func:`dualspin.kbm.solve` (barred parameters and initial state of Eq 14).
    compiled : bool or None, optional
        None uses the numba loop when numba is installed, True requires it, False forces the
        numpy path.

    Returns
    -------
    rms : dict of ndarray
        ``rms_wx``, ``rms_wy``, ``rms_wz``, ``rms_alpha`` (barred, dimensionless), of the
        broadcast parameter shape; NaN where flagged.
    flags : ndarray of uint8
        Bits of :data:`dualspin.kbm.REASONS` (0 where the solution is fine; text:
        :func:`dualspin.kbm.reason_text`).

    Raises
    ------
    ParameterError
        For ``compiled=True`` without numba, an unknown variant or bad inputs.

    Examples
    --------
    >>> import numpy as np
    >>> from dualspin import load_case, kbm
    >>> from dualspin.model.scaling import barred, barred_initial
    >>> case = load_case("config/cases/paper_eq63.yaml")
    >>> bar = {**barred(case).__dict__, "gamma": np.array([0.5, 1.0, 2.0])}
    >>> rms, flags = kbm.map_rms(bar, barred_initial(case), "derived")
    >>> np.round(rms["rms_wx"], 4)
    array([0.7481,    nan, 0.2672])
    >>> kbm.reason_text(flags).tolist()
    ['', 'gamma=1 resonance', '']
    """
    if compiled is None:
        compiled = numba is not None
    if compiled and numba is None:
        raise ParameterError("compiled", "needs numba (pip install dualspin[fast])")
    if not compiled:
        sol = solve(bar, init, variant, max_first_order)
        return {k: np.asarray(v) for k, v in sol.rms().items()}, np.asarray(sol.flags)
    return run_loop(compiled_loop(variant), bar, init, variant, max_first_order)


def run_loop(loop, bar, init, variant: str, max_first_order: float | None):
    """Checked inputs through a compiled loop of :func:`loop_for`, as :func:`map_rms` runs it.

    Every input is a 1-d contiguous array over the points (:func:`loop_inputs`), so that the
    loop always gets the argument types of :data:`LOOP_SIGNATURE`.

    Parameters
    ----------
    loop : callable
        ``loop_for(VARIANTS.index(variant))`` compiled by numba.
    bar, init, variant, max_first_order
        As in :func:`map_rms` (barred parameters and initial state of Eq 14).

    Returns
    -------
    rms : dict of ndarray
        ``rms_wx``, ``rms_wy``, ``rms_wz``, ``rms_alpha`` (barred, dimensionless), of the
        broadcast parameter shape; NaN where flagged.
    flags : ndarray of uint8
        Bits of :data:`dualspin.kbm.REASONS`.

    Raises
    ------
    ParameterError
        For an unknown variant or bad inputs.
    """
    p, s, shape = check_inputs(bar, init, variant, max_first_order)
    n = math.prod(shape)
    rms = np.empty((len(RMS_KEYS), n))
    flags = np.empty(n, dtype=np.uint8)
    limit = math.inf if max_first_order is None else float(max_first_order)
    loop(*loop_inputs(p, s, shape), limit, *rms, flags)
    return ({k: rms[j].reshape(shape) for j, k in enumerate(RMS_KEYS)},
            flags.reshape(shape))


def loop_inputs(p: dict, s: dict, shape: tuple[int, ...]) -> list[np.ndarray]:
    """The inputs of a compiled loop over the points, in the layout of :func:`loop_signature`.

    Parameters
    ----------
    p, s : dict of ndarray
        Barred parameters (``PARAMETER_KEYS``) and initial state (``INITIAL_KEYS``) of
        Eq 14, dimensionless, float64, broadcasting to ``shape`` (as
        :func:`dualspin.kbm.closed_form.check_inputs` returns them).
    shape : tuple of int
        The broadcast shape of the points.

    Returns
    -------
    list of ndarray
        :data:`N_INPUTS` 1-d contiguous float64 arrays of ``prod(shape)`` points (C order of
        ``shape``): an input of the full shape and C order as a flat view of it, any other
        broadcast into a new array.
    """
    n = math.prod(shape)
    values = [np.asarray(v, dtype=np.float64)
              for v in (*(p[k] for k in PARAMETER_KEYS), *(s[k] for k in INITIAL_KEYS))]
    flat = [v.shape == shape and v.flags.c_contiguous for v in values]
    # the broadcast ones in one block (one allocation: fewer page faults per call)
    block = iter(np.empty((flat.count(False), n)))
    out = []
    for v, is_flat in zip(values, flat, strict=True):
        if is_flat:
            out.append(v.reshape(n))
        else:
            row = next(block)
            row.reshape(shape)[...] = v
            out.append(row)
    return out
