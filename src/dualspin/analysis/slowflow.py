"""The averaged slow flow of a spin-up or a damped craft: one equation for the nutation energy.

Beyond the paper (T~ = 0, c_y = 0). Exactly, along every solution of the full equations
(:mod:`dualspin.model.eom`): :math:`|H| = H` is constant, the rotor's axial momentum
h_a = I_r (omega_s + omega_z) grows at T~ (Eq 10), and dE/dt = T~ omega_s - c_y alpha'^2.
The least energy the craft can have at given (H, h_a) is that of the steady spin about z
(omega_x = omega_y = alpha = 0, H along z, platform rate Omega_0 = (H - h_a) / C)::

    E_0(H, h_a) = (H - h_a)^2 / (2 C) + h_a^2 / (2 I_r),

(the least when the platform spins slower than H/A, a relative maximum of E otherwise),
and the nutation energy E_n = E - E_0(H, h_a) is an exact function of the state. With
dE_0/dt = T~ (h_a / I_r - Omega_0) it obeys, exactly::

    dE_n/dt = T~ (Omega_0 - omega_z) - c_y alpha'^2.

Averaging the right-hand side over the zero-torque, undamped motion at the current (H, h_a)
-- the nutation mode of the equations linearised about the steady spin, x = (omega_x,
omega_y, alpha, alpha') = Re(a v e^{i lambda t}) -- both terms and E_n itself are quadratic
forms in x (to second order in the nutation, with omega_z from :math:`|H| = H`)::

    E_n             = x.Q x / 2,   Q from E_2 - Omega_0 (H_x^2 + H_y^2) / (2 H)
    Omega_0 - w_z   = x.P x / 2,   P from ((H_x^2 + H_y^2)/(2H) - D alpha w_x + D Omega_0 alpha^2)/C
    alpha'^2        = x.R x / 2,
    H_x^2 + H_y^2   = x.N x / 2,

whose averages over a period are :math:`⟨x^T M x / 2⟩ = |a|^2 Re(v^H M v) / 4`.
Their ratios are amplitude-free, so the slow flow is the linear one-dimensional equation::

    d E_n / dt = (T~ p(h_a) - c_y q(h_a)) E_n,   p = <P>/<Q>, q = <R>/<Q>       (averaged)

with h_a = h_a(0) + T~ min(t, until), i.e. d ln E_n / d h_a = p - (c_y / T~) q during a
spin-up and a time constant 1 / (c_y q) of E_n for a free damped craft. The nutation angle
follows at constant :math:`|H|` from theta_rms^2 = <H_x^2 + H_y^2> / H^2 = n(h_a) E_n / H^2,
n = <N>/<Q>. The sign of E_n near the steady spin is the energy-sink criterion: positive
(dissipation removes nutation) when Omega_0 < H/A, negative (dissipation feeds it) when
the platform spins faster than H/A.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import NamedTuple

import numpy as np
import pandas as pd
from numpy.polynomial import Chebyshev

from dualspin.errors import DualspinError, ParameterError
from dualspin.model import eom
from dualspin.model.parameters import Case

_X, _Y, _ALPHA, _ALPHA_DOT = range(4)  # components of the linear state x


class SteadySpin(NamedTuple):
    """The relative equilibrium at (H, h_a): platform rate Omega_0 about z, alpha = 0."""

    H: float
    h_a: float

    def omega_0(self, p: eom.Params) -> float:
        """The platform's spin rate Omega_0 = (H - h_a) / C [rad/s]."""
        return (self.H - self.h_a) / p.C


def least_energy(p: eom.Params, H, h_a):
    """The steady spin's energy E_0(H, h_a) = (H - h_a)² / (2 C) + h_a² / (2 I_r) [J].

    Parameters
    ----------
    p : eom.Params
        The craft's parameters.
    H, h_a : float or array_like
        The angular momentum's magnitude and the rotor's axial momentum [kg m²/s].

    Returns
    -------
    ndarray
        E_0 [J], the least energy at (H, h_a) when the platform spins slower than H/A.
    """
    H, h_a = np.asarray(H, dtype=float), np.asarray(h_a, dtype=float)
    return (H - h_a) ** 2 / (2.0 * p.C) + h_a**2 / (2.0 * p.I_r)


def nutation_energy(y, p: eom.Params):
    """The nutation energy E_n = E - E_0(H, h_a) [J] of states: exact, no averaging.

    Parameters
    ----------
    y : ndarray
        States of shape (6, ...) (the rows of :mod:`dualspin.model.eom`, SI units).
    p : eom.Params
        The craft's parameters (:meth:`dualspin.model.eom.Params.of`).

    Returns
    -------
    ndarray
        E_n [J], shape ``y.shape[1:]``, with H = :math:`|H|` and h_a of each state.
    """
    H = np.linalg.norm(eom.angular_momentum(y, p), axis=0)
    return eom.energy(y, p) - least_energy(p, H, eom.rotor_momentum(y, p))


def linear_matrix(p: eom.Params, spin: SteadySpin) -> np.ndarray:
    """G of x' = G x: Eqs 7, 8, 11 linearised about the steady spin (with damping c_y).

    Rows of M (omega_x', omega_y', alpha'') = F, M = [[A, 0, 0], [0, A, Iy], [0, Iy, Iy]]:
    F_x = -(H - A W) w_y + W (D + Iy) alpha',  F_y = (H - A W) w_x + D W^2 alpha,
    F_alpha = -D W w_x + (D W^2 - K_y) alpha - c_y alpha', W = Omega_0, D = Ix - Iz.
    ``spin`` and the fields of ``p`` may be arrays broadcasting to a shape S: G then has
    shape S + (4, 4).
    """
    W = np.asarray(spin.omega_0(p), dtype=float)
    H, D = spin.H, p.Ix - p.Iz
    S = np.broadcast_shapes(W.shape, *(np.shape(v) for v in (*p, H)))
    W = np.broadcast_to(W, S)
    F = np.zeros(S + (3, 4))
    F[..., 0, _Y] = -(H - p.A * W)
    F[..., 0, _ALPHA_DOT] = W * (D + p.Iy)
    F[..., 1, _X] = H - p.A * W
    F[..., 1, _ALPHA] = D * W * W
    F[..., 2, _X] = -D * W
    F[..., 2, _ALPHA] = D * W * W - p.K_y
    F[..., 2, _ALPHA_DOT] = -p.c_y
    M = np.zeros(S + (3, 3))
    M[..., 0, 0] = M[..., 1, 1] = p.A
    M[..., 1, 2] = M[..., 2, 1] = M[..., 2, 2] = p.Iy
    acc = np.linalg.inv(M) @ F
    G = np.zeros(S + (4, 4))
    G[..., _X, :], G[..., _Y, :], G[..., _ALPHA_DOT, :] = acc[..., 0, :], acc[..., 1, :], \
        acc[..., 2, :]
    G[..., _ALPHA, _ALPHA_DOT] = 1.0
    return G


def quadratic_forms(p: eom.Params, spin: SteadySpin) -> dict[str, np.ndarray]:
    """Q, P, R, N (4x4, symmetric) of E_n, Omega_0 - omega_z, alpha'^2, H_x^2 + H_y^2
    (shape S + (4, 4) for ``spin`` and fields of ``p`` broadcasting to a shape S)."""
    W = np.asarray(spin.omega_0(p), dtype=float)
    H, D = spin.H, p.Ix - p.Iz
    S = np.broadcast_shapes(W.shape, *(np.shape(v) for v in (*p, H)))
    W = np.broadcast_to(W, S)
    hx = np.zeros(S + (4,))  # H_x = A w_x - D W alpha (first order)
    hx[..., _X], hx[..., _ALPHA] = p.A, -D * W
    hy = np.zeros(S + (4,))  # H_y = A w_y + Iy alpha'
    hy[..., _Y], hy[..., _ALPHA_DOT] = p.A, p.Iy
    N = 2.0 * (hx[..., :, None] * hx[..., None, :] + hy[..., :, None] * hy[..., None, :])
    e2 = np.zeros(S + (4, 4))  # E_2 - D W^2 alpha^2 / 2 with the cross terms of Eq 4
    e2[..., _X, _X] = e2[..., _Y, _Y] = p.A
    e2[..., _Y, _ALPHA_DOT] = e2[..., _ALPHA_DOT, _Y] = p.Iy
    e2[..., _ALPHA_DOT, _ALPHA_DOT] = p.Iy
    e2[..., _ALPHA, _ALPHA] = p.K_y - D * W * W
    w = W[..., None, None]
    H = np.asarray(H, dtype=float)[..., None, None]
    Q = e2 - w * N / (2.0 * H)
    P = N / (2.0 * H)
    P[..., _ALPHA, _X] -= D
    P[..., _X, _ALPHA] -= D
    P[..., _ALPHA, _ALPHA] += 2.0 * D * W
    R = np.zeros(S + (4, 4))
    R[..., _ALPHA_DOT, _ALPHA_DOT] = 2.0
    return {"Q": Q, "P": P / np.asarray(p.C, dtype=float)[..., None, None], "R": R, "N": N}


class Mode(NamedTuple):
    """The nutation mode at a steady spin and the averages of the slow flow per unit E_n
    (arrays of shape S for an array ``spin.h_a`` of shape S)."""

    frequency: float  # lambda [rad/s] (body-frame nutation rate)
    vector: np.ndarray  # v (4,), complex, x = Re(a v e^{i lambda t})
    p: float  # <Omega_0 - omega_z> / E_n [1/(N m s)]
    q: float  # <alpha'^2> / E_n [1/(kg m^2)]
    n: float  # <H_x^2 + H_y^2> / E_n [kg m^2]
    sign: float  # sign of E_n on the mode: +1 sink stabilises, -1 it destabilises


def nutation_mode(p: eom.Params, spin: SteadySpin, strict: bool = True) -> Mode:
    """The undamped nutation mode and its averages per unit nutation energy.

    Of the two oscillations of the linearised motion, the one whose angular momentum
    H_x^2 + H_y^2 per unit :math:`|E_n|` is the larger (the torsion mode carries little H).

    Parameters
    ----------
    p : eom.Params
        The craft's parameters (damping ignored).
    spin : SteadySpin
        The steady spin (H [kg m²/s], h_a [kg m²/s]). ``spin`` and the fields of ``p``
        may be arrays broadcasting together to a shape S.
    strict : bool, optional
        Raise on an unstable linearisation or one without two oscillatory modes (default);
        with False, such entries are NaN instead.

    Returns
    -------
    Mode
        Frequency [rad/s], vector, p [1/(N m s)], q [1/(kg m²)], n [kg m²] and the sign of
        E_n on the mode, each of shape S.

    Raises
    ------
    DualspinError
        If ``strict`` and the linearised motion is unstable or has not two oscillatory
        modes.
    """
    lam, vec = np.linalg.eig(linear_matrix(p._replace(c_y=0.0), spin))
    forms = quadratic_forms(p, spin)
    avg = {name: np.real(np.einsum("...ik,...ij,...jk->...k", np.conj(vec), M, vec))
           for name, M in forms.items()}  # Re(v_k^H M v_k) per eigenvector k
    upper = lam.imag > 0
    unstable = np.any(np.abs(lam.real) > 1e-9 * np.abs(lam), axis=-1)
    not_two = upper.sum(axis=-1) != 2
    if strict and np.any(unstable):
        raise DualspinError(f"linearised motion is unstable at h_a = {spin.h_a}")
    if strict and np.any(not_two):
        raise DualspinError(f"not two oscillatory modes at h_a = {spin.h_a}")
    if np.any(not_two):  # take any upper root; the entry is NaN below
        upper = upper | not_two[..., None]
    weight = np.where(upper, avg["N"] / np.abs(avg["Q"]), -np.inf)
    k = np.argmax(weight, axis=-1)[..., None]

    def pick(a):
        return np.take_along_axis(a, k, axis=-1)[..., 0]

    Q = pick(avg["Q"])
    v = np.take_along_axis(vec, k[..., None, :], axis=-1)[..., 0]
    mode = Mode(pick(lam.imag), v, pick(avg["P"]) / Q, pick(avg["R"]) / Q, pick(avg["N"]) / Q,
                np.sign(Q))
    bad = unstable | not_two
    if strict or not np.any(bad):
        return mode
    nan = np.where(bad, np.nan, 1.0)
    return Mode(mode.frequency * nan, v * nan[..., None], mode.p * nan, mode.q * nan,
                mode.n * nan, mode.sign * nan)


def rate(p: eom.Params, spin: SteadySpin, torque: float) -> float:
    """The averaged flow's rate d ln E_n / dt = T~ p - c_y q [1/s].

    Parameters
    ----------
    p : eom.Params
        The craft's parameters (T~ is not taken from them).
    spin : SteadySpin
        The steady spin the nutation is averaged about.
    torque : float
        The rotor torque T~ [N m] (Eq 10).

    Returns
    -------
    float
        Negative where the nutation decays.
    """
    m = nutation_mode(p, spin)
    return torque * m.p - p.c_y * m.q


def mode_state(case: Case, theta: float) -> Case:
    """The case with its initial state on the nutation mode (no free torsion).

    About its own steady spin (same :math:`|H|` and h_a to first order), with ω_x at its
    peak.

    Parameters
    ----------
    case : Case
        The craft and its initial rates.
    theta : float
        The rms nutation angle [rad].

    Returns
    -------
    Case
        A copy with ``omega0``, ``omega_s0``, ``alpha0`` and ``alpha_dot0`` replaced.
    """
    p = eom.Params.of(case)
    y0 = eom.initial_state(case)
    spin = SteadySpin(float(np.linalg.norm(eom.angular_momentum(y0, p))),
                      float(eom.rotor_momentum(y0, p)))
    m = nutation_mode(p, spin)
    v = m.vector / m.vector[_X]
    N = quadratic_forms(p, spin)["N"]
    # theta_rms^2 = |a|^2 Re(v^H N v) / (4 H^2)
    x = np.real(2.0 * theta * spin.H / math.sqrt(float(np.real(np.conj(v) @ N @ v))) * v)
    W = spin.omega_0(p)
    return replace(case, omega0=(float(x[_X]), float(x[_Y]), W),
                   omega_s0=spin.h_a / case.I_r - W, alpha0=float(x[_ALPHA]),
                   alpha_dot0=float(x[_ALPHA_DOT]))


def slow_flow(case: Case, t, nodes: int = 12) -> pd.DataFrame:
    """The averaged slow flow of a spin-up or a damped craft from the case's initial state.

    While the torque acts, h_a = h_a(0) + T~ t and
    :math:`ln(E_n / E_n(0)) = ∫ (p - (c_y / T̃) q) dh_a`, integrated exactly on
    a Chebyshev interpolant of the integrand (``nodes`` mode evaluations over the h_a range);
    afterwards h_a is fixed and E_n changes at the constant rate -c_y q.

    Parameters
    ----------
    case : Case
        The craft, its rotor torque T~ [N m] (until ``torque_until`` [s]) and beam damping
        c_y [N m s/rad].
    t : array_like
        Strictly increasing times [s], from 0 or later.
    nodes : int, optional
        Chebyshev nodes of the interpolant over the h_a range.

    Returns
    -------
    pandas.DataFrame
        Columns ``t`` [s], ``h_a`` (the rotor's axial momentum [kg m²/s]),
        ``nutation_energy`` (E_n [J]), ``theta_rms`` (rms nutation angle [rad]) and ``rate``
        (d ln E_n / dt [1/s]).

    Raises
    ------
    ParameterError
        If ``t`` is not a strictly increasing 1-D grid of times >= 0.

    Examples
    --------
    The paper's craft with a damped beam, spun up at 5 N m for 100 s:

    >>> from dualspin import load_case
    >>> from dualspin.analysis.slowflow import slow_flow
    >>> flow = slow_flow(load_case("config/cases/spinup_paper.yaml"), [0.0, 100.0, 200.0])
    >>> flow[["t", "h_a", "nutation_energy"]].round(3)
           t      h_a  nutation_energy
    0    0.0  10030.0            5.588
    1  100.0  10530.0            5.194
    2  200.0  10530.0            4.704
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 1 or np.any(np.diff(t) <= 0) or t[0] < 0:
        raise ParameterError("t", "must be a strictly increasing 1-D grid of times >= 0")
    p = eom.Params.of(case)
    y0 = eom.initial_state(case)
    H = float(np.linalg.norm(eom.angular_momentum(y0, p)))
    h0 = float(eom.rotor_momentum(y0, p))
    e0 = float(nutation_energy(y0, p))
    T, c = case.rotor_torque, case.c_y
    on = np.minimum(t, case.torque_until)  # time under torque
    ha = h0 + T * on

    def averages(h):
        m = nutation_mode(p, SteadySpin(H, h))
        return np.stack([m.p, m.q, m.n], axis=-1)

    if T != 0.0 and ha[-1] != h0:
        domain = sorted((h0, float(ha[-1])))
        x = np.polynomial.chebyshev.chebpts1(nodes)
        table = averages(np.polynomial.polyutils.mapdomain(x, [-1.0, 1.0], domain))
        cheb = [Chebyshev(np.polynomial.chebyshev.chebfit(x, table[:, k], nodes - 1),
                          domain=domain) for k in range(3)]
        log_ratio = (cheb[0] - (c / T) * cheb[1]).integ(lbnd=h0)(ha)
        p_t, q_t, n_t = (f(ha) for f in cheb)
    else:
        p_t, q_t, n_t = (np.full(t.shape, v) for v in averages(np.array(h0)))
        log_ratio = -c * q_t * on  # no torque: h_a fixed throughout
    log_ratio = log_ratio - c * q_t * (t - on)  # after the switch: h_a fixed
    en = e0 * np.exp(log_ratio)
    torque = np.where(t < case.torque_until, T, 0.0)
    return pd.DataFrame({
        "t": t, "h_a": ha, "nutation_energy": en, "theta_rms": np.sqrt(n_t * en) / H,
        "rate": torque * p_t - c * q_t,
    })
