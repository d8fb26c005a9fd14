"""Maneuvers beyond the paper: spin-up, damping (energy sink), passage through resonance.

Every study integrates the full equations (the batch path, all runs of a study in one call)
and evaluates the averaged flow of :mod:`dualspin.analysis.slowflow` on the same times; the
claims' verdicts are computed from the returned numbers by the ``verdict_*`` functions.

The rigid counterpart (tip locked, alpha = 0) of the paper's craft is an axisymmetric rigid
gyrostat, J = diag(A, A, C): an axial rotor torque leaves H_z (platform axes) unchanged, so
its nutation angle is constant and its nutation energy is, in closed form,

    E_n,rigid(h_a) = (H - H_z) [(H + H_z) / (2 A) - (H + H_z - 2 h_a) / (2 C)].

Its initial state is the flexible craft's: the same |H|, the same h_a and the same rms
nutation angle theta (H_perp = theta |H|); each spin-up row states it and the flexible
start's own angle beside it.

The final nutation after a spin-up or a passage is measured over a coast window sized from
the frequencies of the two modes at the final steady spin (:func:`coast_window`): whole
periods of the slowest frequency of |H_perp|^2 and :data:`SAMPLES_PER_PERIOD` samples per
period of its fastest, averaged with a periodic Hann weight (:func:`theta_rms_window`), so a
component that spans no whole number of periods leaks only as (w T)^-3. Halving the step or
doubling the window moves the reported angle by less than :data:`THETA_RTOL`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np
import pandas as pd

from dualspin.analysis import slowflow as sf
from dualspin.errors import ParameterError, is_integer
from dualspin.model import eom
from dualspin.model.batch import integrate_batch, params_from_cases, until_from_cases, y0_from_cases
from dualspin.model.parameters import Case
from dualspin.verdict import Verdict

STATEMENTS = {  # the claims the maneuver studies check, by key
    "spinup_flexible_vs_rigid": "the flexible craft's nutation after a spin-up equals the "
    "rigid craft's (Mazzoleni, Hall & Stabb, JGCD 19(1), 1996)",
    "averaged_vs_full": "the averaged flow's nutation energy and angle at the end of a spin-up "
    "are within 2 % of the full equations', the error falling with the torque",
    "energy_sink": "damping makes the nutation decay when the platform spins slower than H/A "
    "and grow when faster (Iorillo 1965, Likins 1967), the averaged time constant within 5 % "
    "for damping ratios <= 1 %",
    "resonance_passage": "the share of the modal action left nutation-like by a spin-up "
    "through gamma = 1 follows the Landau-Zener estimate",
}


COAST_BEATS = 2  # whole periods of the slowest frequency of |H_perp|^2 in a coast window
SAMPLES_PER_PERIOD = 32  # coast samples per period of its fastest frequency
THETA_RTOL = 1e-5  # stated tolerance (relative) of a coast-window angle: halved step or
# doubled window move it by less (paper case: 3e-6 at most)


@dataclass(frozen=True)
class CoastWindow:
    """The coast a final nutation angle is measured over (:func:`coast_window`).

    Attributes
    ----------
    duration : float
        Window length [s]: ``beats`` whole periods of ``slow``.
    dt : float
        Sample step [s]: at most a ``samples_per_period``-th of the period of ``fast``.
    samples : int
        Samples in the window (its end excluded; each is weighted by the periodic Hann).
    slow, fast : float
        Slowest and fastest frequency of |H_perp|^2 [rad/s]: of 2 w1, 2 w2, w1 + w2, w2 - w1.
    modes : tuple of float
        The two modal frequencies w1 < w2 at the final steady spin [rad/s].
    beats, samples_per_period : int
        The choices the window was sized with.
    """

    duration: float
    dt: float
    samples: int
    slow: float
    fast: float
    modes: tuple[float, float]
    beats: int
    samples_per_period: int

    def times(self, start: float) -> np.ndarray:
        """The window's sample times from ``start`` [s], with its end (``samples + 1``)."""
        return start + self.dt * np.arange(self.samples + 1)


def coast_window(p: eom.Params, spin: sf.SteadySpin, beats: int = COAST_BEATS,
                 samples_per_period: int = SAMPLES_PER_PERIOD) -> CoastWindow:
    """The coast window of a final nutation measurement at the steady spin ``spin``.

    Parameters
    ----------
    p : dualspin.model.eom.Params
        The craft.
    spin : dualspin.analysis.slowflow.SteadySpin
        |H| and the rotor momentum h_a at the end of the maneuver [N m s].
    beats : int, optional
        Whole periods of the slowest frequency of |H_perp|^2 the window spans (>= 1).
    samples_per_period : int, optional
        Samples per period of the fastest (>= 8).

    Returns
    -------
    CoastWindow

    Raises
    ------
    ParameterError
        Keyed ``beats`` or ``samples_per_period`` for a value out of range; keyed ``spin``
        when the two modes have one frequency (a zero beat: no window spans it).
    """
    for key, v, lo in (("beats", beats, 1), ("samples_per_period", samples_per_period, 8)):
        if not is_integer(v) or v < lo:
            raise ParameterError(key, f"must be an integer >= {lo}, got {v!r}")
    w1, w2 = sorted(m["frequency"] for m in modal_actions(np.ones(4), p, spin))
    combos = (2 * w1, 2 * w2, w1 + w2, w2 - w1)
    slow, fast = min(combos), max(combos)
    if not slow > 1e-9 * fast:
        raise ParameterError("spin", f"the two modes have one frequency ({w1:.6g} rad/s) at "
                             f"h_a = {spin.h_a:.6g} N m s: a zero beat, no window spans it")
    duration = beats * 2 * math.pi / slow
    n = math.ceil(samples_per_period * fast * duration / (2 * math.pi))
    return CoastWindow(duration, duration / n, n, slow, fast, (w1, w2), int(beats),
                       int(samples_per_period))


def theta_rms_window(y, p: eom.Params, window: CoastWindow) -> float:
    """rms nutation angle [rad] over the last ``window.samples + 1`` states of ``y`` (the
    window's samples, :meth:`CoastWindow.times`): sqrt of the periodic-Hann-weighted mean
    of H_x^2 + H_y^2, over |H|."""
    Hv = eom.angular_momentum(np.asarray(y)[:, -(window.samples + 1):-1], p)
    w = 1.0 - np.cos(2 * np.pi * np.arange(window.samples) / window.samples)
    mean = float(np.sum(w * (Hv[0] ** 2 + Hv[1] ** 2)) / np.sum(w))
    return math.sqrt(mean) / float(np.linalg.norm(Hv[:, 0]))


def _with_coast(runs: list[Case], samples: int, window: CoastWindow) -> np.ndarray:
    """Per-run time rows: ``samples`` over the torque phase, then the coast window."""
    return np.stack([np.concatenate([np.linspace(0.0, r.torque_until, samples),
                                     window.times(r.torque_until)[1:]]) for r in runs])


def _steady(case: Case) -> tuple[eom.Params, sf.SteadySpin]:
    p = eom.Params.of(case)
    y0 = eom.initial_state(case)
    return p, sf.SteadySpin(float(np.linalg.norm(eom.angular_momentum(y0, p))),
                            float(eom.rotor_momentum(y0, p)))


def rigid_nutation_energy(p: eom.Params, H: float, H_z: float, h_a):
    """E_n of the locked-tip craft at constant H_z (module docstring) [J]."""
    h_a = np.asarray(h_a, dtype=float)
    return (H - H_z) * ((H + H_z) / (2 * p.A) - (H + H_z - 2 * h_a) / (2 * p.C))


def theta_rms(y, p: eom.Params, mask=None) -> float:
    """sqrt(<H_x^2 + H_y^2>) / |H| over the samples (mask) of states y: rms nutation [rad]."""
    Hv = eom.angular_momentum(y, p)
    m = slice(None) if mask is None else mask
    return float(math.sqrt(np.mean(Hv[0, m] ** 2 + Hv[1, m] ** 2)) / np.linalg.norm(Hv[:, 0]))


def _run(cases: list[Case], t: np.ndarray) -> np.ndarray:
    """(n, 6, m) full-equation states on per-case time rows t (n, m)."""
    return integrate_batch(params_from_cases(cases), y0_from_cases(cases), t,
                           until=until_from_cases(cases))


# -- (a), (b): spin-up --------------------------------------------------------------------
def spin_up(case: Case, torques, delta_h: float, theta: float, samples: int = 401,
            beats: int = COAST_BEATS, samples_per_period: int = SAMPLES_PER_PERIOD
            ) -> tuple[pd.DataFrame, list[dict]]:
    """Spin-ups adding ``delta_h`` [N m s] to the rotor at each torque, from the nutation
    mode at rms angle ``theta`` [rad], then a torque-free coast (:func:`coast_window` at the
    final steady spin, ``beats`` and ``samples_per_period``).

    Returns the paths (torque, t, h_a, energy, nutation_energy for the full equations,
    ``_slow`` for the averaged flow, ``_rigid`` for the locked tip; ``samples`` over the
    torque phase, then the coast window's) and per torque the final nutation energies and
    rms angles (full over the coast window, averaged, rigid), the window and the rigid
    counterpart's initial state.
    """
    start = sf.mode_state(case, theta)
    runs = [replace(start, rotor_torque=float(T), torque_until=delta_h / float(T))
            for T in torques]
    p, spin = _steady(start)
    window = coast_window(p, sf.SteadySpin(spin.H, spin.h_a + delta_h), beats,
                          samples_per_period)
    t = _with_coast(runs, samples, window)
    y = _run(runs, t)
    free = coast_window(p, spin, beats, samples_per_period)  # the start, torque-free
    y_free = _run([replace(start, rotor_torque=0.0, torque_until=0.0)], free.times(0.0)[None])
    rigid_start = {"H": spin.H, "h_a": spin.h_a, "theta": theta,
                   "theta_flexible": theta_rms_window(y_free[0], p, free),
                   "basis": "the flexible start's |H|, h_a and rms nutation angle"}
    H_z = spin.H * math.sqrt(1.0 - theta**2)  # rigid: H_perp = theta_rms H, H_z kept
    frames, rows = [], []
    for run, ti, yi in zip(runs, t, y, strict=True):
        slow = sf.slow_flow(run, ti)
        h_a = eom.rotor_momentum(yi, p)
        rigid = rigid_nutation_energy(p, spin.H, H_z, h_a)
        en = sf.nutation_energy(yi, p)
        frames.append(pd.DataFrame({
            "torque": run.rotor_torque, "t": ti, "h_a": h_a, "energy": eom.energy(yi, p),
            "nutation_energy": en, "nutation_energy_slow": slow.nutation_energy.to_numpy(),
            "nutation_energy_rigid": rigid,
            "energy_rigid": sf.least_energy(p, spin.H, h_a) + rigid,
            "theta_slow": slow.theta_rms.to_numpy(),
        }))
        th_full = theta_rms_window(yi, p, window)
        rows.append({
            "torque": run.rotor_torque, "until": run.torque_until,
            "window": asdict(window), "theta_rtol": THETA_RTOL, "rigid_start": rigid_start,
            "theta_initial": theta, "theta_full": th_full,
            "theta_slow": float(slow.theta_rms.iloc[-1]), "theta_rigid": theta,
            "nutation_energy_initial": float(en[0]), "nutation_energy_full": float(en[-1]),
            "nutation_energy_slow": float(slow.nutation_energy.iloc[-1]),
            "nutation_energy_rigid": float(rigid[-1]),
            "energy_error": float(abs(slow.nutation_energy.iloc[-1] / en[-1] - 1.0)),
            "theta_error": float(abs(slow.theta_rms.iloc[-1] / th_full - 1.0)),
        })
    return pd.concat(frames, ignore_index=True), rows


def verdict_flexible_vs_rigid(rows: list[dict], tol: float = 0.02) -> dict:
    """(a) flexible and rigid final nutation within ``tol`` (the 2 % of the paper's own
    closed-form-vs-integration criterion) for every torque."""
    diffs = [abs(r["theta_full"] / r["theta_rigid"] - 1.0) for r in rows]
    return {"verdict": Verdict.REPRODUCED if max(diffs) <= tol else Verdict.DIFFERS,
            "max_relative_difference": max(diffs), "tolerance": tol}


def verdict_averaged_vs_full(rows: list[dict], tol: float = 0.02) -> dict:
    """(b) the averaged flow's final E_n and theta within ``tol`` at the smallest torque, and
    its energy error not larger at a smaller torque (falls as the torque falls)."""
    by_torque = sorted(rows, key=lambda r: abs(r["torque"]))
    errs = [r["energy_error"] for r in by_torque]
    small = by_torque[0]
    within = small["energy_error"] <= tol and small["theta_error"] <= tol
    falls = all(a <= b for a, b in zip(errs, errs[1:], strict=False))
    return {"verdict": Verdict.REPRODUCED if within and falls else Verdict.DIFFERS,
            "energy_error_at_smallest_torque": small["energy_error"],
            "theta_error_at_smallest_torque": small["theta_error"],
            "error_falls_with_torque": falls, "tolerance": tol}


# -- (c): energy sink ---------------------------------------------------------------------
def damping_coefficient(case: Case, zeta: float) -> float:
    """c_y giving the bare torsion oscillator the damping ratio zeta: 2 zeta sqrt(K_y Iy)."""
    return 2.0 * zeta * math.sqrt(case.K_y * case.Iy)


def energy_sink(crafts: dict[str, Case], zetas, theta: float, spans: float = 1.0,
                samples: int = 801, samples_per_period: int = SAMPLES_PER_PERIOD
                ) -> tuple[pd.DataFrame, list[dict]]:
    """Free damped crafts from the nutation mode: the averaged rate of ln|E_n| against the
    full equations' (least-squares slope over the whole run).

    Parameters
    ----------
    crafts : dict of str to Case
        The crafts by name; each is run at every damping ratio of ``zetas``.
    zetas : sequence of float
        Damping ratios of the torsion mode (:func:`damping_coefficient`).
    theta : float
        rms nutation angle of the initial nutation mode [rad].
    spans : float, optional
        Least run length in averaged time constants of the nutation energy; each run spans
        the whole periods of the slowest frequency of |H_perp|^2 that cover it.
    samples : int, optional
        Samples per run in the returned series (for the figure; the fit uses every sample).
    samples_per_period : int, optional
        Fitted samples per period of the fastest frequency of |H_perp|^2 (>= 8).

    Returns
    -------
    series : pandas.DataFrame
        ``samples`` rows per run: craft, zeta, t [s], nutation_energy [J], theta and the
        averaged flow's theta_slow [rad].
    rows : list of dict
        Per run the predicted and fitted rates [1/s] and time constants [s], their relative
        error, and ``fit``: the span the slope was fitted over (``start``, ``end``, step
        ``dt`` [s], ``samples``; sized from ``beats`` periods of ``slow`` covering ``spans``
        time constants and ``samples_per_period`` of ``fast`` [rad/s]).
    """
    runs, meta = [], []
    for name, craft in crafts.items():
        for zeta in zetas:
            run = sf.mode_state(replace(craft, c_y=damping_coefficient(craft, zeta)), theta)
            p, spin = _steady(run)
            predicted = sf.rate(p, spin, 0.0)
            slow = coast_window(p, spin, 1, samples_per_period).slow
            beats = math.ceil(spans / abs(predicted) * slow / (2 * math.pi))
            runs.append(run)
            meta.append((name, zeta, p, spin, predicted,
                         coast_window(p, spin, beats, samples_per_period)))
    m = max(samples, *(w.samples + 1 for *_, w in meta))  # one row length for the batch
    t = np.stack([np.linspace(0.0, w.duration, m) for *_, w in meta])
    y = _run(runs, t)
    shown = np.unique(np.linspace(0, m - 1, samples).round().astype(int))
    frames, rows = [], []
    for run, ti, yi, (name, zeta, p, spin, predicted, w) in zip(runs, t, y, meta, strict=True):
        en = sf.nutation_energy(yi, p)
        measured = float(np.polyfit(ti, np.log(np.abs(en)), 1)[0])
        Hv = eom.angular_momentum(yi[:, shown], p)
        frames.append(pd.DataFrame({
            "craft": name, "zeta": zeta, "t": ti[shown], "nutation_energy": en[shown],
            "theta": np.arctan2(np.hypot(Hv[0], Hv[1]), Hv[2]),
            "theta_slow": sf.slow_flow(run, ti[shown]).theta_rms.to_numpy(),
        }))
        rows.append({
            "craft": name, "zeta": zeta, "c_y": run.c_y,
            "platform_rate": spin.omega_0(p), "H_over_A": spin.H / p.A,
            "nutation_energy_sign": float(np.sign(en[0])),
            "rate_slow": predicted, "rate_full": measured,
            "time_constant_slow": 1.0 / abs(predicted), "time_constant_full": 1.0 / abs(measured),
            "grows_slow": bool(predicted > 0), "grows_full": bool(measured > 0),
            "time_constant_error": abs(predicted / measured - 1.0),
            "fit": {"start": 0.0, "end": float(ti[-1]), "dt": float(ti[1] - ti[0]),
                    "samples": int(m), "spans": float(spans), "beats": w.beats,
                    "slow": w.slow, "fast": w.fast, "samples_per_period": w.samples_per_period},
        })
    return pd.concat(frames, ignore_index=True), rows


def verdict_energy_sink(rows: list[dict], tol: float = 0.05) -> dict:
    """(c) sign of the nutation change right (decay when the platform spins slower than
    H/A, growth when faster; averaged and full agree) and the time constant within ``tol``
    for damping ratios <= 1 %; at least one decaying and one growing craft."""
    small = [r for r in rows if r["zeta"] <= 0.01]
    expected = [r["platform_rate"] > r["H_over_A"] for r in small]
    signs = all(r["grows_full"] == r["grows_slow"] == e
                for r, e in zip(small, expected, strict=True))
    both = {True, False} <= set(expected)
    worst = max(r["time_constant_error"] for r in small)
    ok = signs and both and worst <= tol
    return {"verdict": Verdict.REPRODUCED if ok else Verdict.DIFFERS, "signs_right": signs,
            "decaying_and_growing": both, "max_time_constant_error": worst, "tolerance": tol}


# -- (d): passage through resonance -------------------------------------------------------
def modal_actions(x, p: eom.Params, spin: sf.SteadySpin) -> list[dict]:
    """Linear state x = (w_x, w_y, alpha, alpha') as the two undamped modes at the steady
    spin: per mode (by frequency) its frequency, energy E_k = |c_k|^2 Re(v^H Q v) (x =
    sum c_k v_k e^{i lambda_k t} + c.c.), action E_k / lambda_k, its H share N/|Q| and the
    amplitude of alpha."""
    lam, V = np.linalg.eig(sf.linear_matrix(p._replace(c_y=0.0), spin))
    c = np.linalg.solve(V, np.asarray(x, dtype=complex))
    forms = sf.quadratic_forms(p, spin)
    out = []
    for k in np.argsort(lam.imag):
        if lam[k].imag <= 0:
            continue
        v = V[:, k]
        q = float(np.real(np.conj(v) @ forms["Q"] @ v))
        energy = float(abs(c[k])) ** 2 * q
        out.append({"frequency": float(lam[k].imag), "energy": energy,
                    "action": energy / float(lam[k].imag),
                    "momentum_share": float(np.real(np.conj(v) @ forms["N"] @ v)) / abs(q),
                    "alpha_amplitude": 2.0 * float(abs(c[k] * v[2]))})
    return out


def gamma_momentum(case: Case, gamma: float) -> float:
    """h_a at which gamma^2 = K_y / (omega_z'^2 Iy) with omega_z' = h_a / A (Eq 14)."""
    return case.A * math.sqrt(case.K_y / case.Iy) / gamma


def resonance_passage(case: Case, gammas: tuple[float, float], torques, theta: float,
                      samples: int = 2001, beats: int = COAST_BEATS,
                      samples_per_period: int = SAMPLES_PER_PERIOD
                      ) -> tuple[pd.DataFrame, list[dict]]:
    """Spin-up from gamma = gammas[0] > 1 to gammas[1] < 1 at each torque, from the nutation
    mode: modal actions before and after, against the rigid craft (nutation unchanged) and
    the Landau-Zener estimate of the share of action that stays nutation-like,
    P = exp(-pi Delta^2 / (2 d(omega_z')/dt)), Delta the least gap between the two
    frequencies along the path, d(omega_z')/dt = T~ / A. ``samples`` over the torque phase;
    the final nutation over the coast window of the end modes (:func:`coast_window`: their
    beat is slow, 6.9 s for the paper's craft)."""
    h0, h1 = (gamma_momentum(case, g) for g in gammas)
    start = sf.mode_state(replace(case, omega_s0=h0 / case.I_r - case.omega0[2]), theta)
    p, spin0 = _steady(start)
    grid = np.linspace(h0, h1, 201)
    freqs = np.array([[m["frequency"] for m in modal_actions(np.ones(4), p,
                                                             sf.SteadySpin(spin0.H, h))]
                      for h in grid])
    gap = float(np.min(freqs[:, 1] - freqs[:, 0]))
    y0 = eom.initial_state(start)
    before = modal_actions(y0[[0, 1, 4, 5]], p, spin0)
    total = sum(m["action"] for m in before)
    runs = [replace(start, rotor_torque=float(T), torque_until=(h1 - h0) / float(T))
            for T in torques]
    spin1 = sf.SteadySpin(spin0.H, h1)
    window = coast_window(p, spin1, beats, samples_per_period)
    t = _with_coast(runs, samples, window)
    y = _run(runs, t)
    rows, frames = [], []
    for run, ti, yi in zip(runs, t, y, strict=True):
        after = modal_actions(yi[[0, 1, 4, 5], -1], p, spin1)
        nut = max(after, key=lambda m: m["momentum_share"])
        tor = min(after, key=lambda m: m["momentum_share"])
        rate = run.rotor_torque / p.A
        Hv = eom.angular_momentum(yi, p)
        frames.append(pd.DataFrame({
            "torque": run.rotor_torque, "t": ti, "h_a": eom.rotor_momentum(yi, p),
            "alpha": yi[4], "theta": np.arctan2(np.hypot(Hv[0], Hv[1]), Hv[2])}))
        rows.append({
            "torque": run.rotor_torque, "duration": run.torque_until,
            "sweep_rate": rate, "gap": gap, "torsion_frequency": math.sqrt(p.K_y / p.Iy),
            "nutation_share": nut["action"] / total, "torsion_share": tor["action"] / total,
            "landau_zener_share": math.exp(-math.pi * gap**2 / (2.0 * rate)),
            "theta_full": theta_rms_window(yi, p, window), "theta_rigid": theta,
            "window": asdict(window), "theta_rtol": THETA_RTOL,
            "free_torsion_amplitude": tor["alpha_amplitude"],
        })
    return pd.concat(frames, ignore_index=True), rows


def verdict_resonance(rows: list[dict]) -> dict:
    """(d) the Landau-Zener share against the measured nutation-like share, within the
    estimate's own neglected order: the gap over the mean frequency it treats as small."""
    tol = rows[0]["gap"] / rows[0]["torsion_frequency"]
    worst = float(max(abs(r["nutation_share"] - r["landau_zener_share"]) for r in rows))
    flex = max(abs(r["theta_full"] / r["theta_rigid"] - 1.0) for r in rows)
    return {"verdict": Verdict.REPRODUCED if worst <= tol else Verdict.DIFFERS,
            "max_share_difference": worst, "tolerance": tol,
            "max_flexible_vs_rigid_nutation_difference": flex}


# -- the energy-momentum diagram -------------------------------------------------------
def steady_spin_curves(case: Case, h_a) -> pd.DataFrame:
    """Energies of the locked-tip gyrostat's steady spins at the case's |H| against h_a:
    H along +z (E_0), along -z, and the oblique family H_z = A h_a / (A - C) where
    |H_z| < |H| (NaN elsewhere), the bifurcation curves of the energy-momentum diagram."""
    p, spin = _steady(case)
    h_a = np.asarray(h_a, dtype=float)
    H = spin.H
    plus = sf.least_energy(p, H, h_a)
    minus = (H + h_a) ** 2 / (2 * p.C) + h_a**2 / (2 * p.I_r)
    hz = p.A * h_a / (p.A - p.C)
    oblique = (H**2 - hz**2) / (2 * p.A) + (hz - h_a) ** 2 / (2 * p.C) + h_a**2 / (2 * p.I_r)
    return pd.DataFrame({"h_a": h_a, "E_plus": plus, "E_minus": minus,
                         "E_oblique": np.where(np.abs(hz) < H, oblique, np.nan)})
