"""Integrator validation and the closed form against the full equations (Figs 5-8).

Later stages only consume trajectories from settings this module has validated: every
method must agree with a tighter DOP853 reference to within ``agreement_factor * rtol``
(relative to the amplitude), and |H| and T + V must not drift by more than ``drift_bound``
at the tightest tolerance.
"""

from __future__ import annotations

import logging
import time
from dataclasses import replace

import numpy as np
import pandas as pd
from scipy.optimize import minimize

from dualspin import kbm
from dualspin.errors import ValidationFailed
from dualspin.model.integrate import (
    BARRED_COLUMNS,
    COLUMNS,
    QUAT_COLUMNS,
    Integrator,
    invariant_drift,
    simulate,
    simulate_tau,
)
from dualspin.model.parameters import Case
from dualspin.model.scaling import barred, barred_initial, case_from_barred

log = logging.getLogger(__name__)

CONVERGENCE_COLUMNS = ("omega_x", "omega_y", "omega_z", "alpha")  # compared between integrators
COMPARED_SOLUTIONS = ("numerical", *kbm.VARIANTS, "unperturbed")  # the comparison table's order
VISUAL_FRACTION = 0.02  # an error below 2 % of the amplitude is invisible at column width


def integrator_convergence(case: Case, methods, rtols, t_end: float, dt: float) -> pd.DataFrame:
    """Difference of each (method, rtol) run from a DOP853 reference 100x tighter than all."""
    rmin = max(min(rtols) / 100, 1e-13)  # scipy clamps rtol below ~2e-14
    ref = simulate(case, t_end, dt, Integrator("DOP853", rmin, rmin / 100))
    amp = {c: float(np.max(np.abs(ref[c]))) for c in CONVERGENCE_COLUMNS}
    rows = []
    for method in methods:
        for rtol in sorted(rtols, reverse=True):
            t0 = time.perf_counter()
            df = simulate(case, t_end, dt, Integrator(method, rtol, rtol * 1e-2))
            secs = time.perf_counter() - t0
            diff = max(float(np.max(np.abs(df[c] - ref[c]))) / amp[c] for c in CONVERGENCE_COLUMNS)
            drift = invariant_drift(df)
            rows.append(
                {
                    "case": case.name,
                    "method": method,
                    "rtol": rtol,
                    "atol": rtol * 1e-2,
                    "max_rel_diff": diff,
                    "drift_H": drift["H_norm"],
                    "drift_energy": drift["energy"],
                    "seconds": secs,
                }
            )
            log.info(
                "%s %s rtol=%g: diff %.3g, drift H %.3g E %.3g",
                case.name,
                method,
                rtol,
                diff,
                drift["H_norm"],
                drift["energy"],
            )
    return pd.DataFrame(rows)


def verdict(table: pd.DataFrame, agreement_factor: float, drift_bound: float) -> dict:
    """Pass/fail of a convergence table; the tightest rtol carries the drift bound."""
    failures = []
    for r in table.itertuples():
        if r.max_rel_diff > agreement_factor * r.rtol:
            failures.append(
                f"{r.case} {r.method} rtol={r.rtol:g}: differs from the reference by "
                f"{r.max_rel_diff:.3g} > {agreement_factor:g} * rtol"
            )
    tight = table[table.rtol == table.rtol.min()]
    for r in tight.itertuples():
        for name, v in (("|H|", r.drift_H), ("T + V", r.drift_energy)):
            if v > drift_bound:
                failures.append(
                    f"{r.case} {r.method} rtol={r.rtol:g}: {name} drifts by {v:.3g} "
                    f"> bound {drift_bound:g}"
                )
    return {
        "ok": not failures,
        "failures": failures,
        "agreement_factor": agreement_factor,
        "drift_bound": drift_bound,
    }


def require(v: dict) -> None:
    """Raise :class:`ValidationFailed` unless the verdict passed."""
    if not v["ok"]:
        raise ValidationFailed("integrator validation failed: " + "; ".join(v["failures"]))


def comparison_table(
    case: Case, tau_end: float, dtau: float, integrator: Integrator, boresight=(1.0, 0.0, 0.0)
) -> pd.DataFrame:
    """Numerical, KBM (every variant) and unperturbed solutions on one tau grid."""
    from dualspin.analysis.pointing import add_pointing_columns

    num = simulate_tau(case, tau_end, dtau, integrator, attitude=True)
    return compare(case, add_pointing_columns(num, case, boresight=boresight))


def compare(case: Case, num: pd.DataFrame,
            max_first_order: float | None = kbm.MAX_FIRST_ORDER) -> pd.DataFrame:
    """The comparison table of a numerical trajectory (``simulate(..., attitude=True)`` with
    pointing columns): KBM (every variant) and unperturbed solutions on its tau grid
    (``max_first_order`` as in :func:`dualspin.kbm.solve`)."""
    from dualspin.analysis.pointing import nutation_from_barred, rigid_nutation_angle

    tau = num.tau.to_numpy()
    out = {"tau": tau}
    for v in BARRED_COLUMNS:
        out[f"{v}_numerical"] = num[v].to_numpy()
    for variant in kbm.VARIANTS:
        sol = kbm.solve_case(case, variant, max_first_order)
        ev = sol.evaluate(tau)
        for v in BARRED_COLUMNS:
            out[f"{v}_{variant}"] = np.asarray(ev[v])
        if variant == "derived":
            out["nutation_deg_derived"] = np.degrees(
                nutation_from_barred(
                    case,
                    ev["wx_bar"],
                    ev["wy_bar"],
                    ev["wz_bar"],
                    ev["alpha_bar"],
                    ev["alpha_p_bar"],
                )
            )
            un = sol.unperturbed(tau)
            for v in BARRED_COLUMNS:
                out[f"{v}_unperturbed"] = np.asarray(un[v])
    out["nutation_deg_numerical"] = num.nutation_deg.to_numpy()
    out["nutation_deg_rigid"] = np.full(tau.shape, np.degrees(rigid_nutation_angle(case)))
    carried = (*COLUMNS, *QUAT_COLUMNS, "pointing_deg")
    for col in (c for c in carried if c not in ("tau", *BARRED_COLUMNS)):
        out[col] = num[col].to_numpy()
    return pd.DataFrame(out)


def fit_metrics(pc: pd.DataFrame) -> pd.DataFrame:
    """Max error of each solution relative to the numerical amplitude, per variable.

    For wz_bar (Fig 7) the amplitude is the numerical peak-to-peak variation about b, and
    the peak-to-peak of each solution is reported with its over/under-estimate in %.
    ``tau_visual`` is the first tau at which the error exceeds VISUAL_FRACTION of the
    amplitude (the window's end if never): how long the fit looks exact in a figure.
    """
    rows = []
    tau = pc.tau.to_numpy()
    for v in BARRED_COLUMNS:
        ref = pc[f"{v}_numerical"].to_numpy()
        p2p_ref = float(np.ptp(ref))
        amp = p2p_ref if v == "wz_bar" else float(np.max(np.abs(ref)))
        for s in COMPARED_SOLUTIONS[1:]:
            y = pc[f"{v}_{s}"].to_numpy()
            dev = np.abs(y - ref)
            err = float(np.max(dev))
            above = np.flatnonzero(dev > VISUAL_FRACTION * amp)
            p2p = float(np.ptp(y))
            rows.append(
                {
                    "variable": v,
                    "solution": s,
                    "max_abs_err": err,
                    "max_err_rel_amplitude": err / amp if amp > 0 else np.nan,
                    "tau_visual": float(tau[above[0]] if above.size else tau[-1]),
                    "peak_to_peak": p2p,
                    "peak_to_peak_numerical": p2p_ref,
                    "peak_to_peak_excess_pct": 100 * (p2p / p2p_ref - 1) if p2p_ref > 0 else np.nan,
                }
            )
    return pd.DataFrame(rows)


def measured_frequencies(tau, wx, wy, guess: tuple[float, float]) -> tuple[float, float]:
    """Fit wx + i wy = c1 e^{i n1 tau} + c2 e^{i n2 tau} + c3 e^{-i n2 tau} (variable projection).

    The two frequencies (precession n1 ~ 1 + eps xi1, torsion n2 ~ gamma + eps psi1) are
    found by minimising the linear least-squares residual over (n1, n2), from ``guess``.
    """
    z = np.asarray(wx) + 1j * np.asarray(wy)
    tau = np.asarray(tau)

    def resid(nu):
        basis = np.exp(1j * np.outer(tau, [nu[0], nu[1], -nu[1]]))
        c, *_ = np.linalg.lstsq(basis, z, rcond=None)
        return float(np.sum(np.abs(basis @ c - z) ** 2))

    res = minimize(
        resid,
        np.asarray(guess, float),
        method="Nelder-Mead",
        options={"xatol": 1e-12, "fatol": 1e-24, "maxiter": 4000},
    )
    return float(res.x[0]), float(res.x[1])


def frequency_table(case: Case, pc: pd.DataFrame) -> pd.DataFrame:
    """Frequency shifts: KBM (1 + eps xi1, gamma + eps psi1) against the numerical solution.

    Eqs 36-37; each row also carries eps and the tau span of the numerical fit.
    """
    eps = case.epsilon
    tau = pc.tau.to_numpy()
    rows = []
    sols = {v: kbm.solve_case(case, v) for v in kbm.VARIANTS}
    d = sols["derived"].constants
    guess = (1.0 + eps * float(d["xi1"]), float(d["gamma"]) + eps * float(d["psi1"]))
    n1, n2 = measured_frequencies(tau, pc.wx_bar_numerical, pc.wy_bar_numerical, guess)
    gamma = float(d["gamma"])
    rows.append(
        {
            "solution": "numerical",
            "precession": n1,
            "torsion": n2,
            "xi1": (n1 - 1) / eps,
            "psi1": (n2 - gamma) / eps,
        }
    )
    for v, sol in sols.items():
        c = sol.constants
        p = float(c["nu_precession"])
        q = float(c["nu_torsion"])
        rows.append(
            {
                "solution": v,
                "precession": p,
                "torsion": q,
                "xi1": (p - 1) / eps,
                "psi1": (q - gamma) / eps,
            }
        )
    rows.append(
        {"solution": "unperturbed", "precession": 1.0, "torsion": gamma, "xi1": 0.0, "psi1": 0.0}
    )
    df = pd.DataFrame(rows)
    df["precession_err"] = df.precession - n1
    df["torsion_err"] = df.torsion - n2
    df["epsilon"] = eps
    df["fit_window"] = float(tau[-1] - tau[0])  # the tau span the numerical fit covers
    return df


def epsilon_study(
    case: Case, epsilons, tau_window: float, dtau: float, integrator: Integrator
) -> pd.DataFrame:
    """Max error of each solution vs epsilon, barred parameters and initial state fixed.

    Windows: ``fixed`` = tau in [0, tau_window]; ``inverse_eps`` = tau in [0, 1/eps].
    """
    bar, ini = barred(case), barred_initial(case)
    rows = []
    for eps in epsilons:
        c = replace(
            case_from_barred(bar, ini, eps, case.A, case.I_r, case.L),
            name=f"{case.name}_eps{eps:g}",
        )
        t_long = max(tau_window, 1.0 / eps)
        steps = int(round(t_long / dtau))
        num = simulate_tau(c, steps * dtau, dtau, integrator)
        tau = num.tau.to_numpy()
        solved = {v: kbm.solve_case(c, v) for v in kbm.VARIANTS}
        sols = {v: s.evaluate(tau) for v, s in solved.items()}
        sols["unperturbed"] = solved["derived"].unperturbed(tau)
        for window, tmax in (("fixed", tau_window), ("inverse_eps", 1.0 / eps)):
            sel = tau <= tmax + 1e-9
            for s, ev in sols.items():
                for v in BARRED_COLUMNS:
                    err = float(np.max(np.abs(np.asarray(ev[v])[sel] - num[v].to_numpy()[sel])))
                    rows.append(
                        {
                            "epsilon": eps,
                            "window": window,
                            "variant": s,
                            "variable": v,
                            "max_err": err,
                        }
                    )
        log.info("epsilon %g done (tau up to %g)", eps, t_long)
    return pd.DataFrame(rows)


def epsilon_slopes(df: pd.DataFrame) -> pd.DataFrame:
    """Least-squares slope of log(max_err) against log(epsilon)."""
    rows = []
    for (window, variant, variable), g in df.groupby(["window", "variant", "variable"]):
        x, y = np.log(g.epsilon.to_numpy()), np.log(g.max_err.to_numpy())
        slope = float(np.polyfit(x, y, 1)[0]) if np.all(np.isfinite(y)) else np.nan
        rows.append({"window": window, "variant": variant, "variable": variable, "slope": slope})
    return pd.DataFrame(rows)


def recording_inputs(pc: pd.DataFrame) -> tuple[pd.DataFrame, dict[str, pd.DataFrame]]:
    """Split a comparison table into the numerical trajectory and the barred overlays."""
    traj = pc.rename(columns={f"{v}_numerical": v for v in BARRED_COLUMNS})
    traj = traj.rename(columns={"nutation_deg_numerical": "nutation_deg"})
    overlays = {}
    for s in COMPARED_SOLUTIONS[1:]:
        name = s if s == "unperturbed" else f"kbm_{s}"
        overlays[name] = pd.DataFrame(
            {"tau": pc.tau, **{v: pc[f"{v}_{s}"] for v in BARRED_COLUMNS}})
    return traj, overlays


def map_point_case(
    case: Case, k1: float, k2: float, mass: float, density: float, model: str
) -> Case:
    """The base case with the tip of shape (k1, k2) (Eq 61), as in the sweeps."""
    from dualspin.model.shapes import tip_inertia

    ix, iy, iz = (float(v) for v in tip_inertia(k1, k2, mass, density, model))
    return replace(case.with_tip(ix, iy, iz), name=f"{case.name}_{model}_k1_{k1:g}_k2_{k2:g}")
