"""Window- and sampling-independent peaks of the nutation angle and the pointing error.

The first-order KBM solution (Eqs 27-30 with Eqs 38-41) is a function of two phases,
xi = beta_x + nu_p tau and psi = beta_a + nu_t tau (Eqs 32-33; nu_p = ``nu_precession``,
nu_t = ``nu_torsion`` of :class:`dualspin.kbm.KBMSolution`), with constant amplitudes: every
state is a trigonometric polynomial on the phase torus (xi, psi) in [0, 2 pi)^2 with
harmonics xi, psi, 2 psi, 3 psi, xi +- psi, xi +- 2 psi. So is the angular momentum H
(Eq 4 in platform axes), and the nutation angle theta = angle(z, H) and the pointing error
delta = angle(b, H) - angle(b, z) of a boresight b (:mod:`dualspin.analysis.pointing`) are
smooth functions on the torus. Hence:

* the **peak over all time** of theta (or |delta|) is its maximum over the torus: exactly
  for incommensurate nu_p / nu_t (the orbit is dense on the torus), and the envelope the
  motion approaches over any window that spans whole periods of its slowest beat otherwise;
* a **bound** from the amplitudes alone: |sum of harmonics| <= sum of their amplitudes;
* the **measurement window** of a time-domain check follows from the frequencies: whole
  periods of the slowest beat, sampled finely enough for the fastest harmonic.

All angles are in radians. Signatures (arrays in, arrays out; S is the solution's shape,
e.g. design points x tolerance samples):

``torus_peak(sol, boresight=(1, 0, 0)) -> TorusPeak``
    theta, delta (peak of |delta|) and their resolutions (bounds on the error of the computed
    maxima), arrays of shape S [rad]; also the phases (xi, psi) of the theta peak.
``harmonic_bound(sol) -> Bound``
    theta (and delta, |delta| <= theta) upper bounds from the amplitudes, shape S [rad].
``measurement_window(sol, beats=BEATS, samples_per_period=SAMPLES_PER_PERIOD) -> Window``
    tau_end (whole slowest-beat periods), dtau (resolving the fastest harmonic), and the
    slowest beat and fastest frequencies, shape S [tau units of Eq 14].
``sampled_peak(sol, tau, boresight) -> (theta, delta)``
    the closed form's maxima over the samples ``tau`` (shape S) [rad], for comparison.
``window_deficit(sol, tau, boresight) -> (theta, delta)``
    torus peak minus sampled max: what a window misses of the peak over all time [rad].
``sampling_resolution(peak, dtau) -> theta``
    bound on how far a sampled max at step dtau falls below the max it samples [rad].
``full_peak(params, y0, tau, boresight, rtol, atol) -> FullPeak``
    the same maxima from the full equations (the batched integrator) over ``tau`` [rad],
    shape (n,); ``params`` (n, 9) and ``y0`` (n, 6) as :func:`dualspin.model.batch.solve_batch`.

Scale: theta and delta depend on the direction of H only, so they follow from the barred
solution and the barred parameters (Eq 14): with D = eps (Ix - Iz) (barred inertias),
s = sin alpha, c = cos alpha,

    H / (A eps omega_z') = ((1 - D s^2) wx - D s c wz,  wy + Iy alpha',
                            1/eps + (C + D s^2) wz - D s c wx),

the rotor's inertial momentum I_r (omega_s + omega_z) = A omega_z' (Eq 20, free rotor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dualspin.analysis.pointing import DEFAULT_BORESIGHT
from dualspin.errors import ParameterError, is_integer
from dualspin.kbm import COEFFICIENT_NAMES, KBMSolution
from dualspin.kbm import generated as G

#: harmonics (m, n) of m xi + n psi in the solution's states (Eqs 38-41, Omega_x6, Omega_y6)
HARMONICS = ((1, 0), (0, 1), (0, 2), (0, 3), (1, 1), (1, -1), (1, 2), (1, -2))
#: torus grid (xi, psi) points: 4 x the Nyquist count of the products of two states (theta
#: and delta go with |H|^2, whose harmonics reach 2 in xi and 6 in psi): 4 * 2 * 2, 4 * 2 * 6
N_XI, N_PSI = 16, 48
#: refinement levels of the best cells, each with a step a quarter of the previous
LEVELS = 4
KEEP = 32  # cells kept (refined) per level: the best samples, which may hold the maximum
#: torus samples evaluated at a time (about 8 MB per temporary array)
CHUNK_SAMPLES = 1_000_000
#: whole periods of the slowest beat in a measurement window
BEATS = 2
#: samples per period of the fastest harmonic in a measurement window
SAMPLES_PER_PERIOD = 32


@dataclass(frozen=True)
class TorusPeak:
    """Peaks over the phase torus [rad], shape S; ``*_resolution`` bound the error of the
    computed maximum (true peak in [value, value + resolution]); NaN where masked."""

    theta: np.ndarray
    theta_resolution: np.ndarray
    delta: np.ndarray
    delta_resolution: np.ndarray
    xi: np.ndarray  # phase xi of the theta peak [rad]
    psi: np.ndarray  # phase psi of the theta peak [rad]
    tan2_theta: np.ndarray  # tan^2 of the theta peak (the function maximised)
    tan2_curvature: np.ndarray  # sum_k |c_k| (k . nu)^2 of tan^2 theta's harmonics [1/tau^2]


@dataclass(frozen=True)
class Bound:
    """Upper bounds from the harmonic amplitudes [rad], shape S (pi where none holds)."""

    theta: np.ndarray
    delta: np.ndarray


@dataclass(frozen=True)
class Window:
    """A time-domain measurement window from the frequencies [Eq 14 tau units], shape S."""

    tau_end: np.ndarray  # BEATS whole periods of the slowest beat
    dtau: np.ndarray  # SAMPLES_PER_PERIOD samples per period of the fastest frequency
    slowest_beat: np.ndarray  # its frequency [rad / tau]
    fastest: np.ndarray  # [rad / tau]
    beats: int
    samples_per_period: int


@dataclass(frozen=True)
class FullPeak:
    """Peaks of the full equations over a tau grid [rad], shape (n,); ``status`` nonzero
    (:data:`dualspin.model.batch.STATUS`) where the integration failed (values NaN)."""

    theta: np.ndarray
    delta: np.ndarray
    status: np.ndarray


# -- the closed form on the torus -------------------------------------------------------------
def _flat(sol: KBMSolution, idx=slice(None)) -> dict:
    """Constants, coefficients and barred parameters flattened to (P,), sliced by ``idx``."""
    out = {}
    for src in (sol.constants, sol.coefficients, sol.parameters):
        for k, v in src.items():
            out.setdefault(k, np.broadcast_to(v, sol.shape).reshape(-1)[idx])
    return out


def _unit(boresight) -> np.ndarray:
    b = np.asarray(boresight, dtype=float)
    if b.shape != (3,) or not np.all(np.isfinite(b)) or not np.linalg.norm(b) > 0:
        raise ParameterError("boresight", f"must be 3 finite numbers, not all 0, got {b.tolist()}")
    return b / np.linalg.norm(b)


def _momentum(f: dict, xi, psi):
    """H / (A eps omega_z') (module docstring) at phases xi, psi (arrays broadcasting
    against (P, 1, 1)): (hx, hy, hz)."""
    ex = (slice(None), None, None)
    c = {k: v[ex] for k, v in f.items()}
    wx, wy, wz, al, alp = G.solution(
        np.cos(xi), np.sin(xi), np.cos(psi), np.sin(psi),
        *(c[n] for n in ("a", "b", "e", "f_x", "f_y", "epsilon", "nu_precession",
                         "nu_torsion")),
        *(c[n] for n in COEFFICIENT_NAMES))
    eps = c["epsilon"]
    d = eps * (c["Ix"] - c["Iz"])
    s, co = np.sin(al), np.cos(al)
    hx = (1.0 - d * s * s) * wx - d * s * co * wz
    hy = wy + c["Iy"] * alp
    hz = 1.0 / eps + (c["C"] + d * s * s) * wz - d * s * co * wx
    return hx, hy, hz


def _smooth(f: dict, xi, psi, b: np.ndarray):
    """The smooth functions whose extrema are those of theta and delta: g = tan^2 theta =
    (hx^2 + hy^2) / hz^2 (theta = atan sqrt g, increasing in g; theta itself has a cone
    where H_t = 0) and u = b . H / |H| = cos angle(b, H) (delta = acos u - angle(b, z),
    decreasing in u)."""
    hx, hy, hz = _momentum(f, xi, psi)
    g = (hx * hx + hy * hy) / (hz * hz)
    u = (b[0] * hx + b[1] * hy + b[2] * hz) / np.sqrt(hx * hx + hy * hy + hz * hz)
    return g, u


def _angles(f: dict, xi, psi, b: np.ndarray):
    """theta and delta [rad] at phases xi, psi (arrays broadcasting against (P, 1, 1))."""
    hx, hy, hz = _momentum(f, xi, psi)
    ht = np.hypot(hx, hy)
    theta = np.arctan2(ht, hz)
    hb = b[0] * hx + b[1] * hy + b[2] * hz
    cross = np.sqrt(np.maximum(ht * ht + hz * hz - hb * hb, 0.0))
    return theta, np.arctan2(cross, hb) - _nominal(b)


def _nominal(b: np.ndarray) -> float:
    """angle(b, z) [rad]: the boresight's angle to H in the nominal (nutation-free) spin."""
    return math.acos(max(-1.0, min(1.0, float(b[2]))))


def _torus(n_xi: int, n_psi: int):
    xi = 2 * np.pi * np.arange(n_xi) / n_xi
    psi = 2 * np.pi * np.arange(n_psi) / n_psi
    return np.meshgrid(xi, psi, indexing="ij")


def _orders(n_xi: int, n_psi: int):
    m = np.rint(np.fft.fftfreq(n_xi) * n_xi)[:, None]
    n = np.rint(np.fft.fftfreq(n_psi) * n_psi)[None, :]
    return m, n


def _curvature_bound(amp, m, n, hx, hp):
    """(1/8) sum_k |c_k| (|m| hx + |n| hp)^2: a bound on f(max) - f(nearest sample) for a
    sample grid of steps hx, hp (second-order Taylor about the maximum, gradient 0 there)."""
    return 0.125 * np.sum(amp * (np.abs(m) * hx + np.abs(n) * hp) ** 2, axis=(-2, -1))


def _max_chain(f, sign, which, values, R0, b, hx, hp):
    """Branch and bound for the max of sign * component ``which`` of :func:`_smooth`.

    ``values``: the torus grid samples (P, nx, np) of steps hx, hp, with the curvature
    bound R0 of that grid. The true maximum lies within half a step (per axis) of a sample
    at most R below it; so every cell whose sample is below (best - R) is discarded, and
    the :data:`KEEP` best cells are refined on a 5 x 5 grid of a quarter step (which covers
    the cell), :data:`LEVELS` times. Returns (value, upper bound, xi, psi): the largest
    sample, an upper bound on the true maximum (the largest of every discarded sample + R
    of its level and the final samples + R there) and the phases of the largest sample.
    """
    P = values.shape[0]
    rows = np.arange(P)[:, None]
    v = (sign * values).reshape(P, -1)
    XI, PSI = _torus(values.shape[1], values.shape[2])
    keep = min(KEEP, v.shape[1])
    part = np.argpartition(-v, keep - 1, axis=1)
    top, rest = part[:, :keep], part[:, keep:]
    upper = (np.max(v[rows, rest], axis=1) if rest.shape[1] else np.full(P, -np.inf)) + R0
    cx, cp, cv = XI.reshape(-1)[top], PSI.reshape(-1)[top], v[rows, top]
    off = np.arange(-2, 3) / 4.0
    for level in range(1, LEVELS + 1):
        X = (cx[:, :, None, None] + hx / 4 ** (level - 1) * off[None, None, :, None])
        Y = (cp[:, :, None, None] + hp / 4 ** (level - 1) * off[None, None, None, :])
        X, Y = np.broadcast_arrays(X, Y)
        X, Y = X.reshape(P, -1), Y.reshape(P, -1)
        loc = sign * _smooth(f, X[:, None, :], Y[:, None, :], b)[which][:, 0, :]
        R = R0 / 16**level
        if level < LEVELS:
            part = np.argpartition(-loc, keep - 1, axis=1)
            top, rest = part[:, :keep], part[:, keep:]
            upper = np.maximum(upper, np.max(loc[rows, rest], axis=1) + R)
            cx, cp, cv = X[rows, top], Y[rows, top], loc[rows, top]
        else:
            k = loc.argmax(axis=1)
            cx, cp, cv = X[rows[:, 0], k], Y[rows[:, 0], k], loc[rows[:, 0], k]
            upper = np.maximum(upper, cv + R)
    return cv, upper, cx, cp


def torus_peak(sol: KBMSolution, boresight=DEFAULT_BORESIGHT, n_xi: int = N_XI,
               n_psi: int = N_PSI) -> TorusPeak:
    """Peak over all time of the nutation angle theta and of |delta| [rad], shape S.

    The max over the phase torus (module docstring), computed as follows. theta and delta
    are maximised through smooth functions of H (:func:`_smooth`: tan^2 theta, and
    cos angle(b, H) for both signs of delta), evaluated on an ``n_xi`` x ``n_psi`` torus
    grid (default :data:`N_XI` x :data:`N_PSI`); their Fourier coefficients c_k
    (k = (m, n)) from that grid give the
    curvature bound R(hx, hp) = (1/8) sum |c_k| (|m| hx + |n| hp)^2 on how far any sample
    of a grid of steps hx, hp can fall below the maximum. The grid maximum is refined in
    :data:`LEVELS` levels, each sampling +-1.5 previous steps about the previous maximum at a
    quarter of its step. The returned value is the largest sample (a value of the function,
    so never above the true peak); the true peak is at most the largest of: the final
    level's maximum + R there, and every earlier level's samples farther than one step from
    its maximum + R there (the true peak lies in the refined cell unless one of those is
    larger). The resolution is that upper bound minus the value. It rests on the c_k of the
    grid (aliasing folds harmonics above n_xi/2, n_psi/2 onto lower ones; with the default
    grid those are four times beyond the products of two states).

    ``boresight``: b in platform axes (normalised here). Memory: :data:`CHUNK_SAMPLES`
    torus samples at a time. NaN where the solution is masked.
    """
    for key, v in (("n_xi", n_xi), ("n_psi", n_psi)):
        if not is_integer(v) or v < 8:
            raise ParameterError(key, f"must be an integer >= 8, got {v!r}")
    b = _unit(boresight)
    shape = sol.shape
    P = int(np.prod(shape, dtype=np.int64))
    XI, PSI = _torus(n_xi, n_psi)
    hx, hp = 2 * np.pi / n_xi, 2 * np.pi / n_psi
    m, n = _orders(n_xi, n_psi)
    nu_p = np.broadcast_to(sol.constants["nu_precession"], shape).reshape(-1)
    nu_t = np.broadcast_to(sol.constants["nu_torsion"], shape).reshape(-1)
    out = {k: np.full(P, np.nan) for k in ("theta", "theta_res", "delta", "delta_res", "xi",
                                             "psi", "g", "curv")}
    mask = np.broadcast_to(sol.mask, shape).reshape(-1)
    good = np.flatnonzero(~mask)
    step = max(1, CHUNK_SAMPLES // (n_xi * n_psi))
    for start in range(0, good.size, step):
        idx = good[start : start + step]
        f = _flat(sol, idx)
        g, u = _smooth(f, XI[None], PSI[None], b)
        amp_g = np.abs(np.fft.fft2(g)) / (n_xi * n_psi)
        amp_u = np.abs(np.fft.fft2(u)) / (n_xi * n_psi)
        R_g = _curvature_bound(amp_g, m, n, hx, hp)
        R_u = _curvature_bound(amp_u, m, n, hx, hp)
        g_val, g_up, g_xi, g_psi = _max_chain(f, 1.0, 0, g, R_g, b, hx, hp)
        lo_val, lo_up, *_ = _max_chain(f, -1.0, 1, u, R_u, b, hx, hp)  # -min u
        hi_val, hi_up, *_ = _max_chain(f, 1.0, 1, u, R_u, b, hx, hp)  # max u
        theta = np.arctan(np.sqrt(g_val))
        out["theta"][idx] = theta
        out["theta_res"][idx] = np.arctan(np.sqrt(g_up)) - theta
        nominal = _nominal(b)
        far = np.arccos(np.clip(-lo_val, -1.0, 1.0)) - nominal  # max delta
        far_up = np.arccos(np.clip(-lo_up, -1.0, 1.0)) - nominal
        near = nominal - np.arccos(np.clip(hi_val, -1.0, 1.0))  # max -delta
        near_up = nominal - np.arccos(np.clip(hi_up, -1.0, 1.0))
        out["delta"][idx] = np.maximum(far, near)
        out["delta_res"][idx] = np.maximum(far_up, near_up) - out["delta"][idx]
        out["xi"][idx], out["psi"][idx] = np.mod(g_xi, 2 * np.pi), np.mod(g_psi, 2 * np.pi)
        freq = m * nu_p[idx, None, None] + n * nu_t[idx, None, None]
        out["g"][idx] = g_val
        out["curv"][idx] = np.sum(amp_g * freq**2, axis=(1, 2))
    r = {k: v.reshape(shape) for k, v in out.items()}
    return TorusPeak(r["theta"], r["theta_res"], r["delta"], r["delta_res"], r["xi"],
                     r["psi"], r["g"], r["curv"])


# -- the bound from the amplitudes -------------------------------------------------------------
def _spectra(f: dict, n_xi: int = 4, n_psi: int = 8):
    """Fourier coefficients (P, n_xi, n_psi) of the states on a grid that resolves them
    exactly (harmonics |m| <= 1 < n_xi / 2, |n| <= 3 < n_psi / 2, :data:`HARMONICS`)."""
    XI, PSI = _torus(n_xi, n_psi)
    ex = (slice(None), None, None)
    c = {k: v[ex] for k, v in f.items()}
    wx, wy, wz, al, alp = (np.broadcast_to(v, (len(f["a"]), n_xi, n_psi)) for v in G.solution(
        np.cos(XI), np.sin(XI), np.cos(PSI), np.sin(PSI),
        *(c[n] for n in ("a", "b", "e", "f_x", "f_y", "epsilon", "nu_precession",
                         "nu_torsion")),
        *(c[n] for n in COEFFICIENT_NAMES)))
    norm = n_xi * n_psi
    return {k: np.fft.fft2(v) / norm for k, v in (
        ("wx", wx), ("wz", wz), ("alpha", al), ("ht", wx + 1j * (wy + c["Iy"] * alp)))}


def harmonic_bound(sol: KBMSolution) -> Bound:
    """Upper bounds on theta and |delta| over all time from the amplitudes alone [rad].

    No time grid: with H scaled as in the module docstring, the complex transverse part
    wx + i (wy + Iy alpha') is a sum of harmonics, |.| <= the sum of their complex
    amplitudes (reached when the phases line up: for incommensurate frequencies, in the
    limit); |wx| <= Wx, |wz| <= Wz, |alpha| <= Al likewise, wz >= its mean minus its other
    amplitudes. With S = min(1, Al) >= |sin alpha| the alpha-dependent inertia terms add at
    most |D| (S^2 Wx + S Wz) to |H_t| and take at most |D| (S^2 Wz + S Wx) from H_z, so

        theta <= atan2(|H_t| bound, H_z lower bound)   (pi if that lower bound is <= 0),

    and |delta| <= theta for every boresight (:mod:`dualspin.analysis.pointing`). The
    amplitudes are the states' exact Fourier coefficients (:func:`_spectra`). Vectorised
    over the solution's shape; NaN where masked.
    """
    shape = sol.shape
    P = int(np.prod(shape, dtype=np.int64))
    theta = np.full(P, np.nan)
    mask = np.broadcast_to(sol.mask, shape).reshape(-1)
    good = np.flatnonzero(~mask)
    step = max(1, CHUNK_SAMPLES // 32)
    for start in range(0, good.size, step):
        idx = good[start : start + step]
        f = _flat(sol, idx)
        sp = _spectra(f)
        total = {k: np.sum(np.abs(v), axis=(1, 2)) for k, v in sp.items()}
        wz_mean = sp["wz"][:, 0, 0].real
        wz_low = wz_mean - (total["wz"] - abs(wz_mean))
        S = np.minimum(1.0, total["alpha"])
        d = np.abs(f["epsilon"] * (f["Ix"] - f["Iz"]))
        ht = total["ht"] + d * (S * S * total["wx"] + S * total["wz"])
        cz = f["C"] * np.where(f["C"] >= 0, wz_low, wz_mean + (total["wz"] - abs(wz_mean)))
        hz = 1.0 / f["epsilon"] + cz - d * (S * S * total["wz"] + S * total["wx"])
        theta[idx] = np.where(hz > 0, np.arctan2(ht, hz), np.pi)
    theta = theta.reshape(shape)
    return Bound(theta, theta.copy())


# -- the measurement window --------------------------------------------------------------------
def _beat_orders() -> np.ndarray:
    """(Delta m, Delta n) of every harmonic and every difference of two (signed) harmonics:
    the frequencies of the states and of their products (|H|^2), without (0, 0)."""
    k = np.array([(0, 0), *HARMONICS, *((-m, -n) for m, n in HARMONICS)])
    d = (k[:, None, :] - k[None, :, :]).reshape(-1, 2)
    d = d[(d[:, 0] > 0) | ((d[:, 0] == 0) & (d[:, 1] > 0))]  # one of +-(m, n)
    return np.unique(d, axis=0)


def measurement_window(sol: KBMSolution, beats: int = BEATS,
                       samples_per_period: int = SAMPLES_PER_PERIOD) -> Window:
    """The tau window and step of a time-domain peak measurement, from the frequencies.

    The frequencies are |m nu_p + n nu_t| for every harmonic (m, n) of the states
    (:data:`HARMONICS`) and every difference of two of them, the beats (the frequencies of
    |H|^2 and so of theta). ``tau_end`` = ``beats`` whole periods 2 pi / w of the slowest
    nonzero one (default 2: the maximum of a beat is then met twice, once whatever the
    window's phase); ``dtau`` = 2 pi / (``samples_per_period`` w_max) for the fastest (default
    32: a harmonic's sampled maximum is then within 1 - cos(pi / 32) = 0.48 % of its
    amplitude below the true one, 0.12 % at half the step). NaN where masked; inf where
    two harmonics are exactly commensurate (a zero beat: no finite window spans it).
    Whole beats do not make the window's max the peak over all time: the orbit needs many
    beats to pass the beat maximum at every phase of the other mode; :func:`window_deficit`
    measures what a window misses (closed form).
    """
    for key, v, lo in (("beats", beats, 1), ("samples_per_period", samples_per_period, 4)):
        if not is_integer(v) or v < lo:
            raise ParameterError(key, f"must be an integer >= {lo}, got {v!r}")
    d = _beat_orders()
    nu_p = np.asarray(sol.constants["nu_precession"], float)[..., None]
    nu_t = np.asarray(sol.constants["nu_torsion"], float)[..., None]
    w = np.abs(d[:, 0] * nu_p + d[:, 1] * nu_t)
    with np.errstate(divide="ignore", invalid="ignore"):
        slow = np.min(w, axis=-1)
        fast = np.max(w, axis=-1)
        tau_end = beats * 2 * np.pi / slow
        dtau = 2 * np.pi / (samples_per_period * fast)
    return Window(tau_end, dtau, slow, fast, beats, samples_per_period)


def sampling_resolution(peak: TorusPeak, dtau) -> np.ndarray:
    """Bound on how far a sampled maximum of theta at step ``dtau`` falls below the peak
    it samples [rad]: tan^2 theta falls at most (1/8) sum_k |c_k| (k . nu)^2 dtau^2 below
    its maximum (second-order Taylor in tau about the maximum; c_k the harmonics of
    tan^2 theta on the torus, :func:`torus_peak`), mapped through theta = atan sqrt."""
    g = peak.tan2_theta
    drop = 0.125 * peak.tan2_curvature * np.asarray(dtau, float) ** 2
    return np.arctan(np.sqrt(g)) - np.arctan(np.sqrt(np.maximum(g - drop, 0.0)))


def window_deficit(sol: KBMSolution, tau, boresight=DEFAULT_BORESIGHT,
                   peak: TorusPeak | None = None) -> tuple[np.ndarray, np.ndarray]:
    """How far the closed form's max over the samples ``tau`` stays below its peak over all
    time: (theta, |delta|) torus peak minus sampled max [rad], >= 0 up to the torus
    resolution, shape S. The window's share of a time-domain measurement's error: whole
    beat periods cover the slow phase xi - 3 psi (or whichever beats slowest), but the
    orbit meets the other phase at the beat maximum only at a few values per beat, so the
    deficit falls slowly with the window (paper case, Eq 63: 1.5e-4 deg over 2 beats,
    6e-5 deg over 16). ``peak``: a :func:`torus_peak` of ``sol`` already computed."""
    peak = peak if peak is not None else torus_peak(sol, boresight)
    theta, delta = sampled_peak(sol, tau, boresight)
    return peak.theta - theta, peak.delta - delta


def sampled_peak(sol: KBMSolution, tau, boresight=DEFAULT_BORESIGHT):
    """The closed form's max over the samples ``tau`` of theta and |delta| [rad], shape S."""
    b = _unit(boresight)
    tau = np.asarray(tau, float).reshape(-1)
    shape = sol.shape
    P = int(np.prod(shape, dtype=np.int64))
    theta, delta = np.full(P, np.nan), np.full(P, np.nan)
    good = np.flatnonzero(~np.broadcast_to(sol.mask, shape).reshape(-1))
    step = max(1, CHUNK_SAMPLES // max(tau.size, 1))
    for start in range(0, good.size, step):
        idx = good[start : start + step]
        f = _flat(sol, idx)
        xi = f["beta_x"][:, None, None] + f["nu_precession"][:, None, None] * tau[None, None]
        psi = f["beta_a"][:, None, None] + f["nu_torsion"][:, None, None] * tau[None, None]
        t, d = _angles(f, xi, psi, b)
        theta[idx], delta[idx] = t.max(axis=(1, 2)), np.abs(d).max(axis=(1, 2))
    return theta.reshape(shape), delta.reshape(shape)


# -- the full equations ------------------------------------------------------------------------
#: bytes of integrated states held at a time by :func:`full_peak`
FULL_CHUNK_BYTES = 256_000_000


def full_peak(params, y0, tau, boresight=DEFAULT_BORESIGHT, rtol: float = 1e-10,
              atol: float = 1e-12, threads: int | None = None) -> FullPeak:
    """Peaks of theta and |delta| [rad] of the full equations (Eqs 7-11) over ``tau``.

    ``params`` (n, 9) [A, C, I_r, K_y, Ix, Iy, Iz, T~, c_y] and ``y0`` (n, 6) in SI units
    (:func:`dualspin.model.batch.params_from_cases`, ``y0_from_cases``); ``tau`` (m,) the
    Eq 14 times shared by all rows (each row at t = tau / omega_z' of its own initial state,
    omega_z' = (omega_s + omega_z) I_r / A). For a peak over all time, ``tau`` spans the
    window of :func:`measurement_window` (whole beat periods at a step resolving the fastest
    harmonic); rows measured together share it, so they are measured at the same
    resolution. Integrated by :func:`dualspin.model.batch.solve_batch` in chunks of
    :data:`FULL_CHUNK_BYTES` of states; failed rows are NaN with their status.
    """
    from dualspin.analysis.pointing import nutation_angle, pointing_error
    from dualspin.model import batch, eom

    params = np.atleast_2d(np.asarray(params, float))
    y0 = np.atleast_2d(np.asarray(y0, float))
    tau = np.asarray(tau, float).reshape(-1)
    n = params.shape[0]
    if y0.shape[0] != n:
        raise ParameterError("y0", f"must have one row per params row ({n}), got {y0.shape}")
    b = _unit(boresight)
    wzp = (y0[:, 3] + y0[:, 2]) * params[:, 2] / params[:, 0]
    if not np.all(np.isfinite(wzp) & (wzp > 0)):
        raise ParameterError("y0", "omega_z' = (omega_s + omega_z) I_r / A must be > 0")
    theta, delta = np.full(n, np.nan), np.full(n, np.nan)
    status = np.zeros(n, dtype=np.int8)
    rows = max(1, FULL_CHUNK_BYTES // (6 * 8 * max(tau.size, 1)))
    for s in range(0, n, rows):
        sl = slice(s, min(n, s + rows))
        res = batch.solve_batch(params[sl], y0[sl], tau[None, :] / wzp[sl, None], rtol, atol,
                                threads=threads)
        status[sl] = res.status
        for r, i in enumerate(range(sl.start, sl.stop)):
            if res.status[r]:
                continue
            p = eom.Params(*params[i])
            H = eom.angular_momentum(res.y[r], p)
            theta[i] = float(np.max(nutation_angle(H)))
            delta[i] = float(np.max(np.abs(pointing_error(H, b))))
    return FullPeak(theta, delta, status)
