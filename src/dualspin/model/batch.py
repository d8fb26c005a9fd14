"""Many full-equation trajectories at once: a compiled DOP853 over a batch of cases.

The integrator is scipy's ``DOP853`` (Dormand-Prince 8(5,3), Hairer-Norsett-Wanner II.4)
re-implemented step for step in Numba: the same tableau (the public attributes ``A``, ``B``,
``C``, ``E3``, ``E5``, ``D``, ``A_EXTRA``, ``C_EXTRA`` of ``scipy.integrate.DOP853``), the
same initial-step rule, the same error norm (the 5th/3rd-order
blend of ``DOP853._estimate_error_norm``), the same step controller (safety 0.9, factors in
[0.2, 10], exponent -1/8, no growth right after a rejection) and the same 7th-order dense
output for the requested times. So "same accuracy as ``solve_ivp(..., method="DOP853")``" is
literal: both take the same steps, up to round-off in the order of summation. The right-hand
side is :func:`dualspin.model.eom.rhs_core` compiled as is (Eqs 7-11 as derived). Trajectories
run in parallel over the batch (``numba.prange``); compiled code is cached on disk
(``cache=True``).

A trajectory that fails is flagged in ``BatchResult.status`` (see ``STATUS``) and its samples
from the failure on are NaN; nothing fails silently. Failures follow scipy's control flow (a
non-finite error estimate rejects the step, the step shrinks until it underflows); the status
then says ``NON_FINITE`` when the last rejected trial was non-finite, ``STEP_TOO_SMALL`` when
it was merely inaccurate (scipy reports both as "Required step size is less than spacing
between numbers").
"""

from __future__ import annotations

import hashlib
import inspect
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from scipy.integrate import DOP853

from dualspin.errors import DualspinError, ParameterError, is_integer, is_number, missing_extra
from dualspin.jit import compile_lock
from dualspin.model import eom
from dualspin.model.parameters import Case
from dualspin.model.scaling import omega_z_prime

try:
    import numba
    from numba.extending import register_jitable
except ModuleNotFoundError as exc:
    raise missing_extra(exc, "fast") from None

N_PARAMS = 9  # A, C, I_r, K_y, Ix, Iy, Iz, T~, c_y (the order of eom.Params)
_TORQUE = 7  # column of T~
N_STATE = 6  # omega_x, omega_y, omega_z, omega_s, alpha, alpha_dot (a compile-time constant)
SUCCESS, STEP_TOO_SMALL, NON_FINITE, MAX_STEPS = 0, 1, 2, 3
STATUS = {
    SUCCESS: "success",
    STEP_TOO_SMALL: "required step size is less than spacing between numbers",
    NON_FINITE: "non-finite right-hand side or state",
    MAX_STEPS: "step budget (max_steps) exhausted",
}

# scipy's DOP853 tableau (public class attributes) and controller constants
# (scipy.integrate._ivp.rk). The stage times C and C_EXTRA do not enter: the equations are
# autonomous. _A is the extended tableau: rows 0-11 the stages (DOP853.A), row 12 the
# solution weights (DOP853.B, the stage f(t + h, y_new)), rows 13-15 the three extra stages of
# the dense output (DOP853.A_EXTRA).
_NS = DOP853.n_stages  # 12 stages; row 12 of K holds f(t + h, y_new)
_N_EXTRA = DOP853.A_EXTRA.shape[0]
_A = np.zeros((_NS + 1 + _N_EXTRA, _NS + 1 + _N_EXTRA))
_A[:_NS, :_NS] = DOP853.A
_A[_NS, :_NS] = DOP853.B
_A[_NS + 1 :] = DOP853.A_EXTRA
_B = np.ascontiguousarray(DOP853.B)
_E3 = np.ascontiguousarray(DOP853.E3)
_E5 = np.ascontiguousarray(DOP853.E5)
_D = np.ascontiguousarray(DOP853.D)
_INTERPOLATOR_POWER = 3 + _D.shape[0]  # 7: the dense output's polynomial order
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_ERROR_EXPONENT = -1.0 / 8.0  # -1 / (error estimator order 7 + 1)
_EPS = float(np.finfo(float).eps)

# Only the kernel is cached on disk (it holds the compiled callees); the helpers are not, so
# that a kernel recompiled for a changed right-hand side never links a stale cached helper.
# The small helpers are inlined into the step loop at Numba IR level (measured 2x faster).
_JIT = {"error_model": "numpy"}
register_jitable(inline="always", **_JIT)(eom.inertia_momentum)
_rhs_core = numba.njit(**_JIT)(eom.rhs_core)


class BatchResult(NamedTuple):
    """States ``y`` (n, 6, m) at the requested times and per-trajectory diagnostics."""

    y: np.ndarray
    status: np.ndarray  # (n,) int8, keys of STATUS
    n_steps: np.ndarray  # (n,) accepted + rejected steps
    nfev: np.ndarray  # (n,) right-hand-side evaluations, counted as solve_ivp does

    @property
    def ok(self) -> np.ndarray:
        """(n,) True where the trajectory reached its last requested time."""
        return self.status == SUCCESS

    def require_success(self) -> np.ndarray:
        """``y`` if every trajectory succeeded, else raise :class:`DualspinError` naming them."""
        bad = np.flatnonzero(~self.ok)
        if bad.size:
            head = ", ".join(f"{i}: {STATUS[int(self.status[i])]}" for i in bad[:5])
            more = f" (+{bad.size - 5} more)" if bad.size > 5 else ""
            raise DualspinError(f"{bad.size} of {self.status.size} trajectories failed: "
                                f"{head}{more}")
        return self.y


@numba.njit(inline="always", **_JIT)
def _rhs(p, y, out):
    _rhs_core(y, p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], out)


@numba.njit(inline="always", **_JIT)
def _rms(v, scale):
    """scipy.integrate._ivp.common.norm(v / scale)."""
    s = 0.0
    for k in range(N_STATE):
        s += (v[k] / scale[k]) ** 2
    return math.sqrt(s / N_STATE)


@numba.njit(inline="always", **_JIT)
def _combine(K, w, rows, out):
    """out = sum_{i < rows} w[i] K[i] (np.dot(K[:rows].T, w[:rows]); components innermost)."""
    out[:] = 0.0
    for i in range(rows):
        wi = w[i]
        if wi != 0.0:  # the tableau is sparse; a zero term adds exactly 0 to a finite sum
            for k in range(N_STATE):
                out[k] += K[i, k] * wi


@numba.njit(inline="always", **_JIT)
def _stage(p, K, s, y, h, tmp):
    """K[s] = f(y + h sum_i A[s, i] K[i]) (the stage loop of scipy's rk_step)."""
    _combine(K, _A[s], s, tmp)
    for k in range(N_STATE):
        tmp[k] = y[k] + tmp[k] * h
    _rhs(p, tmp, K[s])


@numba.njit(inline="always", **_JIT)
def _initial_step(p, y, f, t_span, rtol, atol, scale, tmp, f1):
    """scipy.integrate._ivp.common.select_initial_step for error estimator order 7."""
    for k in range(N_STATE):
        scale[k] = atol + abs(y[k]) * rtol
    d0, d1 = _rms(y, scale), _rms(f, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_span)
    for k in range(N_STATE):
        tmp[k] = y[k] + h0 * f[k]
    _rhs(p, tmp, f1)
    for k in range(N_STATE):
        f1[k] -= f[k]
    d2 = _rms(f1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, t_span)


@numba.njit(inline="always", **_JIT)
def _error_norm(K, h_abs, y, y_new, rtol, atol, w5, w3):
    """DOP853._estimate_error_norm with scale = atol + max(|y|, |y_new|) rtol."""
    _combine(K, _E5, _NS + 1, w5)
    _combine(K, _E3, _NS + 1, w3)
    e5, e3 = 0.0, 0.0
    for k in range(N_STATE):
        sc = atol + max(abs(y[k]), abs(y_new[k])) * rtol
        e5 += (w5[k] / sc) ** 2
        e3 += (w3[k] / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return h_abs * e5 / math.sqrt((e5 + 0.01 * e3) * N_STATE)


@numba.njit(inline="always", **_JIT)
def _dense(p, K, y, y_new, h, tmp, F):
    """DOP853._dense_output_impl: the three extra stages and the interpolant rows F (7, 6)."""
    for s in range(_NS + 1, _A.shape[0]):
        _stage(p, K, s, y, h, tmp)
    for k in range(N_STATE):
        dy = y_new[k] - y[k]
        F[0, k] = dy
        F[1, k] = h * K[0, k] - dy
        F[2, k] = 2.0 * dy - h * (K[_NS, k] + K[0, k])
    for r in range(_D.shape[0]):
        _combine(K, _D[r], _A.shape[0], F[3 + r])
        for k in range(N_STATE):
            F[3 + r, k] *= h


@numba.njit(inline="always", **_JIT)
def _interpolate(F, y, x, out):
    """Dop853DenseOutput._call_impl at the step fraction x, written into out."""
    out[:] = 0.0
    for r in range(F.shape[0] - 1, -1, -1):
        w = x if r % 2 == 0 else 1.0 - x
        for k in range(N_STATE):
            out[k] = (out[k] + F[r, k]) * w
    for k in range(N_STATE):
        out[k] += y[k]


@numba.njit(**_JIT)
def _one(p, y0, t, rtol, atol, max_steps, out):
    """Integrate one trajectory onto the times t (out: (6, m)).

    Returns (status, steps, nfev, j) with j the number of requested times filled in.
    K[0] holds f(t, y) at the current step's start, K[12] f(t + h, y_new).
    """
    m = t.shape[0]
    K = np.empty((_A.shape[0], N_STATE))
    F = np.empty((_INTERPOLATOR_POWER, N_STATE))
    y = y0.copy()
    y_new = np.empty(N_STATE)
    w1 = np.empty(N_STATE)
    w2 = np.empty(N_STATE)
    t_now, t_bound = t[0], t[m - 1]
    _rhs(p, y, K[0])
    nfev, n_steps, j = 1, 0, 0
    for k in range(N_STATE):
        if not (math.isfinite(y[k]) and math.isfinite(K[0, k])):
            return NON_FINITE, n_steps, nfev, j
    if m == 1:
        out[:, 0] = y
        return SUCCESS, n_steps, nfev, 1
    h_abs = _initial_step(p, y, K[0], t_bound - t_now, rtol, atol, w1, w2, K[1])
    nfev += 1
    while t_now < t_bound:
        # RungeKutta._step_impl (max_step = inf)
        min_step = 10.0 * abs(np.nextafter(t_now, np.inf) - t_now)
        h_abs = max(h_abs, min_step)
        rejected, finite = False, True
        while True:
            if h_abs < min_step:
                return (STEP_TOO_SMALL if finite else NON_FINITE), n_steps, nfev, j
            if n_steps >= max_steps:
                return MAX_STEPS, n_steps, nfev, j
            n_steps += 1
            t_new = min(t_now + h_abs, t_bound)
            h = t_new - t_now
            h_abs = abs(h)
            for s in range(1, _NS):
                _stage(p, K, s, y, h, w1)
            _combine(K, _B, _NS, y_new)
            for k in range(N_STATE):
                y_new[k] = y[k] + h * y_new[k]
            _rhs(p, y_new, K[_NS])
            nfev += _NS
            err = _error_norm(K, h_abs, y, y_new, rtol, atol, w1, w2)
            finite = math.isfinite(err)
            if err < 1.0:
                factor = _MAX_FACTOR if err == 0.0 else min(
                    _MAX_FACTOR, _SAFETY * err**_ERROR_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            # a NaN estimate shrinks the step by MIN_FACTOR, as Python's max() does in scipy
            h_abs *= max(_MIN_FACTOR, _SAFETY * err**_ERROR_EXPONENT) if finite else _MIN_FACTOR
            rejected = True
        # solve_ivp with t_eval: the dense output at every requested time in (t_now, t_new]
        # (t[0] itself on the first step, where the interpolant returns y exactly)
        if j < m and t[j] <= t_new:
            _dense(p, K, y, y_new, h, w1, F)
            nfev += _A.shape[0] - _NS - 1
            while j < m and t[j] <= t_new:
                _interpolate(F, y, (t[j] - t_now) / h, w1)
                out[:, j] = w1
                j += 1
        t_now = t_new
        y[:] = y_new
        K[0, :] = K[_NS]
    return SUCCESS, n_steps, nfev, j


@numba.njit(inline="always", **_JIT)
def _switched(p, y0, t, until, rtol, atol, max_steps, out):
    """As :func:`_one` with the torque p[7] on for t < until, then off (two segments, as
    :func:`dualspin.model.integrate.torque_segments`).

    Inlined into the parallel loop: numba optimises each compiled function's module again
    with every callee linked in, so a layer fewer between the loop and :func:`_one` is one
    optimisation of the step loop fewer (the kernel compiles in 15 s instead of 18 s)."""
    m = t.shape[0]
    if until >= t[m - 1]:
        return _one(p, y0, t, rtol, atol, max_steps, out)
    off = p.copy()
    off[_TORQUE] = 0.0
    if until <= t[0]:
        return _one(off, y0, t, rtol, atol, max_steps, out)
    n1 = 0
    while t[n1] < until:
        n1 += 1
    keep = n1 + 1 if t[n1] == until else n1  # samples of the first segment in t
    t1 = np.empty(n1 + 1)
    t1[:n1] = t[:n1]
    t1[n1] = until
    o1 = np.empty((N_STATE, n1 + 1))
    status, steps, nfev, j = _one(p, y0, t1, rtol, atol, max_steps, o1)
    out[:, :min(j, keep)] = o1[:, :min(j, keep)]
    if status != SUCCESS:
        return status, steps, nfev, min(j, keep)
    t2 = np.empty(m - keep + 1)
    t2[0] = until
    t2[1:] = t[keep:]
    o2 = np.empty((N_STATE, t2.shape[0]))
    status, steps2, nfev2, j2 = _one(off, o1[:, n1].copy(), t2, rtol, atol, max_steps - steps, o2)
    filled = max(j2 - 1, 0)
    out[:, keep:keep + filled] = o2[:, 1:1 + filled]
    return status, steps + steps2, nfev + nfev2, keep + filled


_RHS_DIGEST = hashlib.sha256(
    "".join(inspect.getsource(f) for f in (eom.rhs_core, eom.inertia_momentum)).encode()
).hexdigest()


def _make_kernel(rhs_digest: str):
    """The parallel batch loop; it returns the right-hand-side digest it was compiled with.

    Numba's on-disk cache does not notice when a *called* function (``eom.rhs_core``,
    ``eom.inertia_momentum``) changes, but it hashes a kernel's closure variables into the
    cache key. ``rhs_digest`` (SHA-256 of the right-hand side's source) is such a variable, so
    editing Eqs 7-11 recompiles the kernel; :func:`integrate_batch` checks the returned digest.
    """

    @numba.njit(parallel=True, cache=True, **_JIT)
    def kernel(params, y0, t, until, rtol, atol, max_steps, out, status, n_steps, nfev):
        for i in numba.prange(y0.shape[0]):
            # t has one row per case, or one row shared by all
            status[i], n_steps[i], nfev[i], filled = _switched(
                params[i], y0[i], t[i % t.shape[0]], until[i], rtol, atol, max_steps, out[i])
            out[i, :, filled:] = np.nan  # not reached: the trajectory failed
        return rhs_digest

    return kernel


_kernel = _make_kernel(_RHS_DIGEST)


def _array(value, key: str, ndim: tuple[int, ...]) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim not in ndim:
        raise ParameterError(key, f"must have {' or '.join(map(str, ndim))} dimensions, "
                             f"got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ParameterError(key, "must be finite")
    return np.ascontiguousarray(a)


def solve_batch(params, y0, t_eval, rtol: float = 1e-10, atol: float = 1e-12,
                max_steps: int = 10_000_000, threads: int | None = None,
                until=None) -> BatchResult:
    """Integrate the full equations (Eqs 7-11) for n cases at once; failures are flagged.

    ``params`` (n, 9) rows [A, C, I_r, K_y, Ix, Iy, Iz, T~, c_y] in SI units (see
    :func:`params_from_cases`); ``until`` (n,) the times [s] the torques stop (default: never;
    :func:`until_from_cases`); ``y0`` (n, 6) initial states (omega_x, omega_y, omega_z,
    omega_s, alpha, alpha_dot); ``t_eval`` (m,) times [s] shared by all cases or (n, m) one
    row per case (:func:`t_from_tau`), strictly increasing, each row integrated from its
    first to its last time. ``rtol``, ``atol`` and the method are those of
    :class:`dualspin.model.integrate.Integrator`'s default. ``max_steps`` bounds the steps
    (accepted + rejected) per trajectory; ``threads`` caps Numba's thread count for this
    call (default: all). Returns a :class:`BatchResult` with ``y`` of shape (n, 6, m); a
    failed trajectory does not raise, it is flagged in ``status``.
    """
    params = _array(params, "params", (2,))
    y0 = _array(y0, "y0", (2,))
    t = _array(t_eval, "t_eval", (1, 2))
    n = y0.shape[0]
    if params.shape != (n, N_PARAMS):
        raise ParameterError("params", f"must have shape ({n}, {N_PARAMS}), got {params.shape}")
    if y0.shape[1] != N_STATE:
        raise ParameterError("y0", f"must have {N_STATE} columns, got {y0.shape[1]}")
    until = np.full(n, np.inf) if until is None else np.asarray(until, dtype=float)
    if until.shape != (n,) or np.any(np.isnan(until)):
        raise ParameterError("until", f"must be {n} times (inf: never), got shape {until.shape}")
    t = t.reshape(1, -1) if t.ndim == 1 else t
    if t.shape[0] not in (1, n) or t.shape[1] < 1:
        raise ParameterError("t_eval", f"must have shape (m,) or ({n}, m), got {t.shape}")
    if np.any(np.diff(t, axis=1) <= 0):
        raise ParameterError("t_eval", "must be strictly increasing")
    for key, v, lo in (("rtol", rtol, 100 * _EPS), ("atol", atol, 0.0)):
        if not is_number(v) or not lo < v < 1:
            raise ParameterError(key, f"must be a number in ({lo:g}, 1), got {v!r}")
    if not is_integer(max_steps) or max_steps < 1:
        raise ParameterError("max_steps", f"must be a positive integer, got {max_steps!r}")
    top = numba.config.NUMBA_NUM_THREADS
    if threads is not None and (not is_integer(threads) or not 1 <= threads <= top):
        raise ParameterError("threads", f"must be an integer in [1, {top}], got {threads!r}")
    out = np.empty((n, N_STATE, t.shape[1]))
    status = np.empty(n, dtype=np.int8)
    n_steps = np.empty(n, dtype=np.int64)
    nfev = np.empty(n, dtype=np.int64)
    previous = numba.get_num_threads()
    numba.set_num_threads(threads or previous)
    # trajectories differ in cost (gamma, rates, a shared machine): hand them out one by one
    chunksize = numba.set_parallel_chunksize(1)
    args = (params, y0, t, until, float(rtol), float(atol), max_steps, out, status, n_steps,
            nfev)
    if not _kernel.signatures:  # compiled, or loaded from the disk cache, once between processes
        with compile_lock():
            _kernel.compile(tuple(numba.typeof(a) for a in args))
    try:
        compiled_for = _kernel(*args)
    finally:
        numba.set_parallel_chunksize(chunksize)
        numba.set_num_threads(previous)
    if compiled_for != _RHS_DIGEST:
        raise DualspinError("stale compiled kernel: eom.rhs_core changed; clear __pycache__")
    return BatchResult(out, status, n_steps, nfev)


def integrate_batch(params, y0, t_eval, rtol: float = 1e-10, atol: float = 1e-12,
                    return_status: bool = False, **options):
    """States (n, 6, m) of n cases at the times ``t_eval`` (arguments as :func:`solve_batch`).

    Raises :class:`DualspinError` if any trajectory fails, unless ``return_status``: then
    returns ``(y, status)`` and the failed rows of ``y`` are NaN from the failure on.
    """
    res = solve_batch(params, y0, t_eval, rtol, atol, **options)
    return (res.y, res.status) if return_status else res.require_success()


def params_from_cases(cases: Sequence[Case]) -> np.ndarray:
    """(n, 9) parameter rows [A, C, I_r, K_y, Ix, Iy, Iz, T~, c_y] of the cases."""
    return np.array([eom.Params.of(c) for c in cases], dtype=float).reshape(-1, N_PARAMS)


def until_from_cases(cases: Sequence[Case]) -> np.ndarray:
    """(n,) times [s] at which the cases' rotor torques stop (inf: never)."""
    return np.array([c.torque_until for c in cases], dtype=float)


def y0_from_cases(cases: Sequence[Case]) -> np.ndarray:
    """(n, 6) initial states of the cases (:func:`dualspin.model.eom.initial_state`)."""
    return np.array([eom.initial_state(c) for c in cases], dtype=float).reshape(-1, N_STATE)


def t_from_tau(cases: Sequence[Case], tau) -> np.ndarray:
    """(n, m) times t = tau / omega_z' (Eq 14), one row per case, for a shared tau grid."""
    tau = np.asarray(tau, dtype=float).reshape(1, -1)
    wzp = np.array([omega_z_prime(c) for c in cases], dtype=float).reshape(-1, 1)
    return tau / wzp
