"""Numerical integration of the full equations: the reference truth for everything else."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from dualspin.errors import DualspinError, ParameterError, is_number
from dualspin.model import eom
from dualspin.model.parameters import Case
from dualspin.model.scaling import omega_z_prime, to_barred

if TYPE_CHECKING:  # pandas and scipy are imported where used: the command line starts fast
    import pandas as pd

METHODS = ("DOP853", "RK45", "Radau", "LSODA", "BDF")
STATE_COLUMNS = ("omega_x", "omega_y", "omega_z", "omega_s", "alpha", "alpha_dot")  # Eqs 7-11
BARRED_COLUMNS = ("wx_bar", "wy_bar", "wz_bar", "alpha_bar")  # Eq 14 scaling
COLUMNS = ("t", "tau", *STATE_COLUMNS, *BARRED_COLUMNS, "H_norm", "energy")
QUAT_COLUMNS = ("q_x", "q_y", "q_z", "q_w")
# Cost of DOP853 measured on the Eq 63 case: ~43 right-hand-side evaluations per radian of
# the fastest motion at rtol = 1e-10, scaling as rtol^(-1/8) (an order-8 method), at
# ~5e-5 s per evaluation (measured 4.4e-5 to 4.8e-5 s over gamma = 0.3 to 3).
EVALS_PER_RADIAN = 43.0
MIN_RTOL = 100 * np.finfo(float).eps  # solve_ivp raises a smaller rtol to this, with a warning
SECONDS_PER_EVAL = 5e-5


@dataclass(frozen=True)
class Integrator:
    """solve_ivp settings."""

    method: str = "DOP853"
    rtol: float = 1e-10
    atol: float = 1e-12

    def __post_init__(self):
        if self.method not in METHODS:
            raise ParameterError(
                "integrator.method", f"must be one of {METHODS}, got {self.method!r}"
            )
        for key in ("rtol", "atol"):
            v = getattr(self, key)
            if not is_number(v) or not 0 < v < 1:
                raise ParameterError(f"integrator.{key}", f"must be a number in (0, 1), got {v!r}")
        if self.rtol < MIN_RTOL:
            raise ParameterError("integrator.rtol", f"{self.rtol:g} is below {MIN_RTOL:.3g}, "
                                 "the least relative tolerance the integrators honour")


def time_grid(t_end: float, dt: float, key: str = "t_end", step_key: str = "dt") -> np.ndarray:
    """t = 0, dt, ..., t_end inclusive; t_end must be a whole number of steps. ``key`` and
    ``step_key`` name the two inputs in errors."""
    for k, v in ((key, t_end), (step_key, dt)):
        if not is_number(v) or not np.isfinite(v) or v <= 0:
            raise ParameterError(k, f"must be a finite number > 0, got {v!r}")
    n = t_end / dt
    steps = round(n)
    if steps < 1 or abs(n - steps) > 1e-6 * max(1.0, n):
        raise ParameterError(key, f"{t_end} is not a whole number of steps dt = {dt}")
    return np.linspace(0.0, steps * dt, steps + 1)


def fastest_rate(case: Case, t_end: float) -> float:
    """An upper bound [rad/s or 1/s] of the fastest motion of a case over [0, t_end]: the
    precession omega_z' = h / A (Eq 14; the rotor's axial momentum h = I_r (omega_s +
    omega_z) changes at the rate T~ by Eq 10, so its largest value over the run counts),
    the torsion frequency sqrt(K_y / Iy), the twist rate the torsion energy allows,
    sqrt(alpha_dot0^2 + (K_y / Iy) alpha0^2) (sin alpha in Eqs 7-11 turns that fast), the
    beam's damping rate c_y / Iy and the body rate |omega|."""
    h0 = case.I_r * (case.omega_s0 + case.omega0[2])
    h_end = h0 + case.rotor_torque * min(t_end, case.torque_until)
    precession = max(abs(h0), abs(h_end)) / case.A
    torsion = math.sqrt(case.K_y / case.Iy)
    twist = math.hypot(case.alpha_dot0, torsion * case.alpha0)
    return max(precession, torsion, twist, case.c_y / case.Iy, math.hypot(*case.omega0))


def estimate_seconds(case: Case, t_end: float, integrator: Integrator = Integrator()) -> float:
    """Rough run time [s] of :func:`integrate_state` over [0, t_end]: :func:`fastest_rate`
    sets the step count (calibrated for DOP853, see :data:`EVALS_PER_RADIAN`)."""
    evals = t_end * fastest_rate(case, t_end) * EVALS_PER_RADIAN
    return evals * (1e-10 / integrator.rtol) ** 0.125 * SECONDS_PER_EVAL


class RunTimeExceeded(DualspinError):
    """An integration ran past its deadline (see ``deadline`` of :func:`integrate_state`)."""


def torque_segments(case: Case, t_eval: np.ndarray) -> list[tuple[eom.Params, np.ndarray]]:
    """[(params, times)]: the torque acts while t < ``case.torque_until``, then is off.

    The switch is a discontinuity of the right-hand side, so an integration of a case whose
    torque stops inside (t_eval[0], t_eval[-1]) runs in two segments, the switch time ending
    the first and starting the second.
    """
    p, u = eom.Params.of(case), case.torque_until
    if u <= t_eval[0]:
        return [(p.torque_off(), t_eval)]
    if u >= t_eval[-1]:
        return [(p, t_eval)]
    return [(p, np.append(t_eval[t_eval < u], u)),
            (p.torque_off(), np.insert(t_eval[t_eval > u], 0, u))]


def join_segments(t_eval: np.ndarray, until: float, first: np.ndarray, second: np.ndarray):
    """States on ``t_eval`` from the two segments of :func:`torque_segments` (last axis time)."""
    keep = first.shape[-1] if np.any(t_eval == until) else first.shape[-1] - 1
    return np.concatenate([first[..., :keep], second[..., 1:]], axis=-1)


def integrate_state(
    case: Case,
    t_eval,
    integrator: Integrator = Integrator(),
    attitude: bool = False,
    progress: Callable[[float], None] | None = None,
    y0: np.ndarray | None = None,
    deadline: float | None = None,
) -> np.ndarray:
    """States at the times ``t_eval`` (6 or 10 rows, see :mod:`dualspin.model.eom`).

    ``progress``, if given, is called with the time of every right-hand-side evaluation
    (it does not change the result). ``y0``: the state at ``t_eval[0]`` (6 or 10 rows as
    ``attitude``) instead of the case's initial state at t = 0. ``deadline``: a
    ``time.monotonic()`` value; past it the integration stops with
    :class:`RunTimeExceeded` (checked every :data:`DEADLINE_EVERY` evaluations)."""
    return _integrate(case, t_eval, integrator, attitude, progress, y0=y0,
                      deadline=deadline).y


class Counted(NamedTuple):
    """States and the solver's work, summed over the torque segments."""

    y: np.ndarray
    steps: int  # accepted steps
    nfev: int  # right-hand-side evaluations
    segments: int  # solve_ivp calls


def integrate_counted(case: Case, t_eval, integrator: Integrator = Integrator()) -> Counted:
    """States at ``t_eval`` (6 rows) with the accepted steps and evaluations it took."""
    return _integrate(case, t_eval, integrator, dense=True)


DEADLINE_EVERY = 500  # right-hand-side evaluations between two looks at the clock


def _integrate(case, t_eval, integrator, attitude=False, progress=None, dense=False,
               y0=None, deadline=None) -> Counted:
    from scipy.integrate import solve_ivp

    t_eval = np.asarray(t_eval, dtype=float)
    if y0 is None:
        y0 = eom.initial_state(case)
        if attitude:
            y0 = np.concatenate([y0, [0.0, 0.0, 0.0, 1.0]])
    fun = eom.rhs
    if progress is not None or deadline is not None:
        calls = [0]

        def fun(t, y, p):
            if progress is not None:
                progress(t)
            calls[0] += 1
            if deadline is not None and calls[0] % DEADLINE_EVERY == 0 \
                    and time.monotonic() > deadline:
                raise RunTimeExceeded(f"integration stopped at t = {t:.4g} s of "
                                      f"{t_eval[-1]:.4g} s: past its run-time budget")
            return eom.rhs(t, y, p)

    parts, steps, nfev = [], 0, 0
    for p, t in torque_segments(case, t_eval):
        sol = solve_ivp(
            fun,
            (float(t[0]), float(t[-1])),
            y0,
            method=integrator.method,
            t_eval=t,
            rtol=integrator.rtol,
            atol=integrator.atol,
            args=(p,),
            dense_output=dense,
        )
        if not sol.success:
            raise DualspinError(f"integration failed ({integrator.method}): {sol.message}")
        parts.append(sol.y)
        steps += len(sol.sol.ts) - 1 if dense else 0
        nfev += int(sol.nfev)
        y0 = sol.y[:, -1]
    y = parts[0] if len(parts) == 1 else join_segments(t_eval, case.torque_until, *parts)
    if attitude:
        y[6:10] /= np.linalg.norm(y[6:10], axis=0)
    return Counted(y, steps, nfev, len(parts))


def trajectory_table(case: Case, t, y) -> pd.DataFrame:
    """Tidy table of a trajectory: SI states, Eq 14 barred states and the invariants."""
    import pandas as pd

    p = eom.Params.of(case)
    tau, yb = to_barred(case, t, y[:6])
    H = eom.angular_momentum(y, p)
    data = {
        "t": t,
        "tau": tau,
        **dict(zip(STATE_COLUMNS, y[:6], strict=True)),
        **dict(zip(BARRED_COLUMNS, yb[[0, 1, 2, 4]], strict=True)),
        "H_norm": np.sqrt(np.sum(H**2, axis=0)),
        "energy": eom.energy(y, p),
    }
    if y.shape[0] >= 10:
        data.update(dict(zip(QUAT_COLUMNS, y[6:10], strict=True)))
    return pd.DataFrame(data)


def simulate(
    case: Case,
    t_end: float,
    dt: float,
    integrator: Integrator = Integrator(),
    attitude: bool = False,
    progress: Callable[[float], None] | None = None,
    deadline: float | None = None,
) -> pd.DataFrame:
    """Integrate the full equations of motion (Eqs 7-11) of a case on t = 0, dt, ..., t_end.

    Parameters
    ----------
    case : Case
        The spacecraft, its tip and the initial state (:func:`~dualspin.load_case`).
    t_end : float
        End time [s], a whole number of steps ``dt``.
    dt : float
        Output sampling step [s] (the integrator chooses its own steps).
    integrator : Integrator, optional
        ``solve_ivp`` method and tolerances (default DOP853, rtol 1e-10, atol 1e-12).
    attitude : bool, optional
        Also integrate the platform's attitude quaternion (columns ``q_x`` ... ``q_w``).
    progress : callable, optional
        Called with the time [s] of every right-hand-side evaluation (does not change the
        result).
    deadline : float, optional
        A ``time.monotonic()`` value [s]; an integration still running past it stops with
        :class:`RunTimeExceeded` (see :func:`integrate_state`).

    Returns
    -------
    pandas.DataFrame
        One row per time: ``t`` [s], ``tau`` = ω′z t (Eq 14), the states ``omega_x``,
        ``omega_y``, ``omega_z``, ``omega_s`` [rad/s], ``alpha`` [rad], ``alpha_dot``
        [rad/s], the barred states ``wx_bar``, ``wy_bar``, ``wz_bar`` = ω/(ε ω′z) and
        ``alpha_bar`` (Eq 14), the invariants ``H_norm`` = :math:`|H|` [kg m²/s] and
        ``energy`` = T + V [J] (constant with a free rotor and an undamped beam).

    Raises
    ------
    ParameterError
        If ``t_end`` or ``dt`` is not a finite number > 0 or ``t_end`` is not a whole number
        of steps.
    DualspinError
        If the integrator fails.

    Examples
    --------
    >>> from dualspin import load_case, simulate
    >>> case = load_case("config/cases/paper_eq63.yaml")
    >>> traj = simulate(case, t_end=1.0, dt=0.5)
    >>> traj[["t", "tau", "wx_bar", "alpha"]].round(4)
         t      tau  wx_bar   alpha
    0  0.0   0.0000  0.5982  0.1000
    1  0.5   8.3583 -0.3921 -0.0779
    2  1.0  16.7167 -0.0853  0.0217
    >>> drift = invariant_drift(traj)  # relative, of |H| and T + V
    >>> bool(drift["H_norm"] < 1e-9 and drift["energy"] < 1e-9)
    True
    """
    t = time_grid(t_end, dt)
    return trajectory_table(case, t, integrate_state(case, t, integrator, attitude, progress,
                                                     deadline=deadline))


def simulate_tau(
    case: Case,
    tau_end: float,
    dtau: float,
    integrator: Integrator = Integrator(),
    attitude: bool = False,
) -> pd.DataFrame:
    """As :func:`simulate`, on the nondimensional grid τ = 0, dτ, ..., τ_end (Eq 14).

    Parameters
    ----------
    case : Case
        The case to integrate.
    tau_end : float
        End of the window in τ = ω′z t, a whole number of steps ``dtau``.
    dtau : float
        Output step in τ.
    integrator : Integrator, optional
        ``solve_ivp`` method and tolerances.
    attitude : bool, optional
        Also integrate the attitude quaternion.

    Returns
    -------
    pandas.DataFrame
        The trajectory table of :func:`simulate`, its ``tau`` column the exact grid values.
    """
    tau = time_grid(tau_end, dtau, key="tau_end", step_key="dtau")
    t = tau / omega_z_prime(case)
    df = trajectory_table(case, t, integrate_state(case, t, integrator, attitude))
    df["tau"] = tau  # exact grid values, free of the t -> tau round trip
    return df


def simulate_segments(case: Case, t, integrator: Integrator = Integrator(), segment: int = 200,
                      deadline: float | None = None):
    """Yield the trajectory table (with attitude) on the times ``t`` [s], ``segment`` samples
    at a time, each segment integrated from the last state of the one before
    (``deadline``: see :func:`integrate_state`).

    Restarting the adaptive step at segment boundaries makes the result differ from one
    :func:`integrate_state` call at the level of the tolerances.
    """
    t = np.asarray(t, dtype=float)
    if isinstance(segment, bool) or not isinstance(segment, int) or segment < 1:
        raise ParameterError("segment", f"must be an integer >= 1, got {segment!r}")
    y = None
    start = 0
    while start < len(t):
        stop = min(start + segment, len(t))
        ts = t[max(start - 1, 0) : stop]  # from the previous segment's last time
        ys = y[:, None] if len(ts) == 1 else integrate_state(case, ts, integrator, True, y0=y,
                                                             deadline=deadline)
        y = ys[:, -1].copy()
        keep = slice(1, None) if start > 0 else slice(None)
        yield trajectory_table(case, ts[keep], ys[:, keep])
        start = stop


def invariant_drift(df: pd.DataFrame) -> dict[str, float]:
    """Max relative drift of the invariants from their initial values.

    Parameters
    ----------
    df : pandas.DataFrame
        A trajectory table (:func:`simulate`).

    Returns
    -------
    dict
        ``{"H_norm": ..., "energy": ...}``: max over the samples of
        :math:`|x - x_0| / |x_0|` for :math:`|H|` and T + V (dimensionless).
    """
    out = {}
    for col in ("H_norm", "energy"):
        v = df[col].to_numpy()
        out[col] = float(np.max(np.abs(v - v[0])) / abs(v[0]))
    return out
