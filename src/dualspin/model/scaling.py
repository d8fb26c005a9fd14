"""Nondimensionalisation of Eq 14, both ways.

omega_z' = (omega_s + omega_z) I_r / A is the rigid precession frequency. With a free rotor
(T~ = 0) Eq 10 makes I_r (omega_s + omega_z) a constant of the motion, so omega_z' is
constant too; dualspin evaluates it from the initial state (t = 0). With a nonzero rotor
torque it is still the t = 0 value (a fixed time scale), no longer an invariant.
"""

from __future__ import annotations

import math
import sys
from dataclasses import asdict, dataclass, replace

import numpy as np

from dualspin.errors import ParameterError
from dualspin.model.parameters import Case


@dataclass(frozen=True)
class Barred:
    """The nondimensional parameters of Eq 14 (and gamma)."""

    Ix: float
    Iy: float
    Iz: float
    I_r: float
    C: float
    K_y: float
    gamma: float
    omega_z_prime: float
    epsilon: float

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class BarredInitial:
    """Barred initial state: omega_bar (x, y, z), alpha_bar, alpha_bar' (= d alpha / d tau)."""

    wx: float
    wy: float
    wz: float
    alpha: float
    alpha_p: float


def omega_z_prime(case: Case) -> float:
    """Eq 14: omega_z' = (omega_s + omega_z) I_r / A at t = 0 [rad/s]."""
    return (case.omega_s0 + case.omega0[2]) * case.I_r / case.A


def barred(case: Case) -> Barred:
    """Eq 14: barred parameters of a case."""
    wzp = omega_z_prime(case)
    ae = case.A * case.epsilon
    ky = case.K_y / (wzp**2 * ae)
    iy = case.Iy / ae
    return Barred(
        Ix=case.Ix / ae,
        Iy=iy,
        Iz=case.Iz / ae,
        I_r=case.I_r / case.A,
        C=case.C / case.A,
        K_y=ky,
        gamma=float(np.sqrt(ky / iy)),
        omega_z_prime=wzp,
        epsilon=case.epsilon,
    )


def barred_initial(case: Case) -> BarredInitial:
    """Eq 14 applied to the initial state."""
    wzp = omega_z_prime(case)
    s = 1.0 / (wzp * case.epsilon)
    return BarredInitial(
        wx=case.omega0[0] * s,
        wy=case.omega0[1] * s,
        wz=case.omega0[2] * s,
        alpha=case.alpha0,
        alpha_p=case.alpha_dot0 / wzp,
    )


def to_barred(case: Case, t, state):
    """Dimensional (t, [wx, wy, wz, ws, alpha, alpha_dot]) -> (tau, barred state).

    The barred state rows are (wx_bar, wy_bar, wz_bar, ws_bar, alpha_bar, alpha_bar').
    ``state`` has the six variables on its first axis.
    """
    wzp = omega_z_prime(case)
    state = np.asarray(state, dtype=float)
    s = 1.0 / (wzp * case.epsilon)
    out = np.stack(
        [state[0] * s, state[1] * s, state[2] * s, state[3] / wzp, state[4], state[5] / wzp]
    )
    return np.asarray(t, dtype=float) * wzp, out


def from_barred(case: Case, tau, state_bar):
    """Inverse of :func:`to_barred`."""
    wzp = omega_z_prime(case)
    sb = np.asarray(state_bar, dtype=float)
    s = wzp * case.epsilon
    out = np.stack([sb[0] * s, sb[1] * s, sb[2] * s, sb[3] * wzp, sb[4], sb[5] * wzp])
    return np.asarray(tau, dtype=float) / wzp, out


def case_from_barred(
    bar: Barred,
    init: BarredInitial,
    epsilon: float,
    A: float,
    I_r: float,
    L: float = 1.5,
    name: str = "case",
) -> Case:
    """A dimensional case with given barred parameters and barred initial state at ``epsilon``.

    A, I_r and omega_z' (taken from ``bar``) are held fixed; everything else follows from
    Eq 14. Used by the order-of-accuracy study (barred quantities fixed, epsilon varied).
    """
    if not epsilon > 0:
        raise ParameterError("epsilon", f"must be > 0, got {epsilon}")
    wzp = bar.omega_z_prime
    ae = A * epsilon
    wz = init.wz * wzp * epsilon
    omega_s = A * wzp / I_r - wz
    return Case(
        A=A,
        C=bar.C * A,
        I_r=I_r,
        K_y=bar.gamma**2 * bar.Iy * wzp**2 * ae,
        L=L,
        Ix=bar.Ix * ae,
        Iy=bar.Iy * ae,
        Iz=bar.Iz * ae,
        omega0=(init.wx * wzp * epsilon, init.wy * wzp * epsilon, wz),
        omega_s0=omega_s,
        alpha0=init.alpha,
        alpha_dot0=init.alpha_p * wzp,
        epsilon=epsilon,
        name=name,
    )


_DIVISORS = (  # must be normal numbers (not 0 or subnormal): they divide
    "omega_z_prime", "omega_z_prime^2", "Ix", "Iy", "Iz", "I_r", "C", "K_y", "gamma")
_SOURCES = {  # barred quantity of Eq 14 -> the case keys it is computed from
    "omega_z_prime": "initial.omega_s, initial.omega[2], spacecraft.I_r, spacecraft.A",
    "omega_z_prime^2": "initial.omega_s, initial.omega[2], spacecraft.I_r, spacecraft.A",
    "Ix": "tip, spacecraft.A, epsilon",
    "Iy": "tip, spacecraft.A, epsilon",
    "Iz": "tip, spacecraft.A, epsilon",
    "I_r": "spacecraft.I_r, spacecraft.A",
    "C": "spacecraft.C, spacecraft.A",
    "K_y": "spacecraft.K_y, initial.omega_s, spacecraft.A, epsilon",
    "gamma": "spacecraft.K_y, tip, initial.omega_s",
    "wx": "initial.omega[0], initial.omega_s, epsilon",
    "wy": "initial.omega[1], initial.omega_s, epsilon",
    "wz": "initial.omega[2], initial.omega_s, epsilon",
    "alpha_p": "initial.alpha_dot, initial.omega_s",
}


def require_finite(case: Case) -> None:
    """Raise :class:`ParameterError` naming the case keys when an Eq 14 quantity is not a
    finite number (nonzero where it divides): finite inputs can still overflow."""
    floats = {k: np.float64(getattr(case, k)) for k in (
        "A", "C", "I_r", "K_y", "Ix", "Iy", "Iz", "omega_s0", "alpha0", "alpha_dot0", "epsilon")}
    as_numpy = replace(case, **floats, omega0=tuple(np.float64(w) for w in case.omega0))
    with np.errstate(all="ignore"):  # numpy floats: a zero divisor gives inf, not an error
        values = {**barred(as_numpy).as_dict(), **asdict(barred_initial(as_numpy))}
        values["omega_z_prime^2"] = values["omega_z_prime"] ** 2  # K_y of Eq 14 divides by it
    for name, keys in _SOURCES.items():
        v = values[name]
        if not math.isfinite(v) or (name in _DIVISORS and abs(v) < sys.float_info.min):
            raise ParameterError(
                keys.split(",")[0],
                f"gives {name} = {v:g} in Eq 14, not a finite normal number (computed from "
                f"{keys}): magnitudes out of floating-point range",
            )
