"""Integrator validation and the closed form against the full equations (Figs 5-8).

Later stages only consume trajectories from settings this module has validated: the
settings the pipeline integrates with (``config.integrator``, through ``solve_ivp`` and
through the compiled batch path of the maps) and a study of methods and tolerances, each
against a DOP853 reference 100x tighter. The bounds are those of the error control (see
:func:`verdict`); |H| and T + V must not drift by more than ``drift_bound``.
"""

from __future__ import annotations

import logging
import time
from dataclasses import replace

import numpy as np
import pandas as pd
from scipy.optimize import minimize

from dualspin import kbm
from dualspin.errors import DualspinError, ParameterError, ValidationFailed
from dualspin.model.integrate import (
    BARRED_COLUMNS,
    COLUMNS,
    QUAT_COLUMNS,
    Integrator,
    integrate_counted,
    invariant_drift,
    simulate_tau,
    time_grid,
    trajectory_table,
)
from dualspin.model.parameters import Case
from dualspin.model.scaling import barred, barred_initial, case_from_barred

log = logging.getLogger(__name__)

CONVERGENCE_COLUMNS = ("omega_x", "omega_y", "omega_z", "alpha")  # compared between integrators
COMPARED_SOLUTIONS = ("numerical", *kbm.VARIANTS, "unperturbed")  # the comparison table's order
VISUAL_FRACTION = 0.02  # an error below 2 % of the amplitude is invisible at column width
DEFAULT_TRUST = 1e-2  # trust level of the validity map (config numerical_map.trust)


REFERENCE_FACTOR = 100.0  # the reference runs at rtol / 100 of the tightest run it judges
SCIPY_MIN_RTOL = 1e-13  # solve_ivp clamps rtol below 100 eps ~ 2.2e-14
DOP853_STAGES = 12  # right-hand-side evaluations per step, accepted or rejected (scipy)
DOP853_DENSE = 3  # extra evaluations per accepted step for the dense output (scipy)


def convergence_runs(methods, rtols, used: Integrator) -> list[tuple[str, str, Integrator]]:
    """The runs of :func:`integrator_convergence`: (role, path, integrator), study first.

    ``study``: each method x rtol with atol = rtol / 100 through ``solve_ivp``; ``used``: the
    settings ``used`` through ``solve_ivp``, a ``solve_ivp`` DOP853 twin at the same
    tolerances when ``used`` is another method, and that DOP853 through the batch path.
    """
    runs = [("study", "solve_ivp", Integrator(m, r, r * 1e-2)) for m in methods for r in rtols]
    runs.append(("used", "solve_ivp", used))
    twin = Integrator("DOP853", used.rtol, used.atol)
    if used.method != twin.method:
        runs.append(("used", "solve_ivp", twin))
    runs.append(("used", "batch", twin))
    return runs


def reference_integrator(methods, rtols, used: Integrator) -> Integrator:
    """DOP853 ``REFERENCE_FACTOR`` x tighter than every run of :func:`convergence_runs`."""
    runs = convergence_runs(methods, rtols, used)
    rmin = max(min(i.rtol for _, _, i in runs) / REFERENCE_FACTOR, SCIPY_MIN_RTOL)
    amin = min(i.atol for _, _, i in runs) / REFERENCE_FACTOR
    return Integrator("DOP853", rmin, amin)


def reference_trajectory(
    case: Case, t_end: float, dt: float, reference: Integrator
) -> pd.DataFrame:
    """The reference run of :func:`integrator_convergence` (``solve_ivp``), t in [0, t_end]."""
    t = time_grid(t_end, dt)
    return trajectory_table(case, t, integrate_counted(case, t, reference).y)


def integrator_convergence(
    case: Case,
    methods,
    rtols,
    t_end: float,
    dt: float,
    used: Integrator,
    roles=("study", "used"),
    reference: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """Every run against a DOP853 reference ``REFERENCE_FACTOR`` x tighter than all of them.

    Rows (``role``): ``study``, each method x rtol with atol = rtol / 100 through
    ``solve_ivp``; ``used``, the settings ``used`` through ``solve_ivp`` and, for DOP853 at
    the same tolerances, through :mod:`dualspin.model.batch` (``path`` ``batch``: the fast
    path of the maps), with a ``solve_ivp`` DOP853 twin when ``used`` is another method.
    ``max_rel_diff`` is the largest difference from the reference over t in [0, t_end],
    relative to the reference amplitude of each state (``diff_solve_ivp``: the batch path's
    from its ``solve_ivp`` twin); ``steps`` counts accepted steps (the batch path's:
    accepted and rejected).

    ``roles`` selects the rows (the pipeline's gate runs ``used``, the study ``study``);
    ``reference``, the :func:`reference_trajectory` of :func:`reference_integrator` for these
    settings when already computed (it is the same whichever rows are selected).
    """
    t = time_grid(t_end, dt)
    runs = [r for r in convergence_runs(methods, rtols, used) if r[0] in roles]
    twin = Integrator("DOP853", used.rtol, used.atol)
    if reference is None:
        reference = reference_trajectory(
            case, t_end, dt, reference_integrator(methods, rtols, used)
        )
    ref = reference
    amp = {c: float(np.max(np.abs(ref[c]))) for c in CONVERGENCE_COLUMNS}
    rows, twin_run = [], None
    for role, path, integ in runs:
        tried = np.nan  # accepted + rejected steps, where they are known
        t0 = time.perf_counter()
        if path == "batch":
            from dualspin.model import batch  # the fast extra: only the gate's batch path

            res = batch.solve_batch(
                batch.params_from_cases([case]),
                batch.y0_from_cases([case]),
                t,
                integ.rtol,
                integ.atol,
                until=batch.until_from_cases([case]),
            )
            y = res.require_success()[0]
            steps = tried = int(res.n_steps[0])  # accepted + rejected
            nfev = int(res.nfev[0])
        else:
            y, steps, nfev, starts = integrate_counted(case, t, integ)
            if integ.method == "DOP853":  # 2 evaluations start each segment, then as above
                tried = (nfev - 2 * starts - DOP853_DENSE * steps) / DOP853_STAGES
        secs = time.perf_counter() - t0
        run = trajectory_table(case, t, y)

        def rel_diff(other, run=run):
            return max(
                float(np.max(np.abs(run[c] - other[c]))) / amp[c] for c in CONVERGENCE_COLUMNS
            )

        diff, drift = rel_diff(ref), invariant_drift(run)
        if role == "used" and path == "solve_ivp" and integ == twin:
            twin_run = run
        rows.append(
            {
                "case": case.name,
                "role": role,
                "path": path,
                "method": integ.method,
                "rtol": integ.rtol,
                "atol": integ.atol,
                "steps": steps,
                "steps_tried": tried,
                "nfev": nfev,
                "max_rel_diff": diff,
                "diff_solve_ivp": rel_diff(twin_run) if path == "batch" else np.nan,
                "drift_H": drift["H_norm"],
                "drift_energy": drift["energy"],
                "seconds": secs,
            }
        )
        log.info(
            "%s %s %s %s rtol=%g: %d steps, diff %.3g, drift H %.3g E %.3g",
            case.name,
            role,
            path,
            integ.method,
            integ.rtol,
            steps,
            diff,
            drift["H_norm"],
            drift["energy"],
        )
    return pd.DataFrame(rows)


def verdict(
    table: pd.DataFrame, error_growth: float, drift_bound: float, truth_accuracy: float
) -> dict:
    """Pass/fail of a convergence table (:func:`integrator_convergence`).

    Global error bound: an error-per-step controller keeps each accepted step's local error
    below rtol x the state's scale (atol is 100x smaller and does not bind here); over N
    steps the local errors add, each carried forward by the flow, so the global error is at
    most ``error_growth`` x N x rtol x scale, where ``error_growth`` bounds how much the
    flow amplifies an error over the window (1 for a flow that carries errors without
    growth: this one is conservative, its errors grow linearly in t through the phase, not
    exponentially). Measured on the validation cases over 30 s at rtol 1e-4 ... 1e-11,
    max_rel_diff / (N rtol) is 0.03-0.3 (DOP853), 0.016-0.16 (LSODA), < 0.005 (Radau), and
    max_rel_diff / rtol 66-123, 125-580, 0.3-9: no fixed multiple of rtol fits all methods,
    N x rtol does. The
    difference from a reference 100x tighter is the run's own error to 1 %.

    Checks: every row within its bound; the used settings and the study's tightest rtol
    conserve |H| and T + V to ``drift_bound``; their error is below ``truth_accuracy`` (the
    numerical truth must resolve the closed form's errors it is compared with); the batch
    path tries exactly the steps of ``solve_ivp`` DOP853 (accepted + rejected) and agrees
    with it within the same error bound.
    """
    failures = []
    for r in table.itertuples():
        bound = error_growth * r.steps * r.rtol
        if not r.max_rel_diff <= bound:
            failures.append(
                f"{r.case} {r.path} {r.method} rtol={r.rtol:g}: differs from the reference by "
                f"{r.max_rel_diff:.3g} > error_growth * steps * rtol = {bound:.3g} "
                f"({r.steps} steps)"
            )
    study = table[table.role == "study"]
    drifting = pd.concat([study[study.rtol == study.rtol.min()], table[table.role == "used"]])
    for r in drifting.itertuples():
        for name, v in (("|H|", r.drift_H), ("T + V", r.drift_energy)):
            if not v <= drift_bound:
                failures.append(
                    f"{r.case} {r.role} {r.path} {r.method} rtol={r.rtol:g}: {name} drifts "
                    f"by {v:.3g} > bound {drift_bound:g}"
                )
    for r in table[table.role == "used"].itertuples():
        if not r.max_rel_diff <= truth_accuracy:
            failures.append(
                f"{r.case} used {r.path} {r.method} rtol={r.rtol:g}: error {r.max_rel_diff:.3g}"
                f" > truth_accuracy {truth_accuracy:g}"
            )
    for r in table[table.path == "batch"].itertuples():
        twin = table[
            (table.case == r.case)
            & (table.role == "used")
            & (table.path == "solve_ivp")
            & (table.method == "DOP853")
        ]
        if twin.empty or twin.steps_tried.iloc[0] != r.steps_tried:
            failures.append(
                f"{r.case} batch DOP853 rtol={r.rtol:g}: tries {r.steps_tried} steps, "
                f"solve_ivp {twin.steps_tried.tolist()}"
            )
        bound = error_growth * r.steps * r.rtol
        if not r.diff_solve_ivp <= bound:
            failures.append(
                f"{r.case} batch DOP853 rtol={r.rtol:g}: differs from solve_ivp by "
                f"{r.diff_solve_ivp:.3g} > {bound:.3g}"
            )
    return {
        "ok": not failures,
        "failures": failures,
        "error_growth": error_growth,
        "drift_bound": drift_bound,
        "truth_accuracy": truth_accuracy,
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


def compare(case: Case, num: pd.DataFrame, allow_near_resonance: bool = False) -> pd.DataFrame:
    """The comparison table of a numerical trajectory (``simulate(..., attitude=True)`` with
    pointing columns): KBM (every variant) and unperturbed solutions on its tau grid
    (``allow_near_resonance`` as in :func:`dualspin.kbm.solve_case`, which refuses what the
    closed form does not model)."""
    from dualspin.analysis.pointing import nutation_from_barred, rigid_nutation_angle

    tau = num.tau.to_numpy()
    out = {"tau": tau}
    for v in BARRED_COLUMNS:
        out[f"{v}_numerical"] = num[v].to_numpy()
    for variant in kbm.VARIANTS:
        sol = kbm.solve_case(case, variant, allow_near_resonance=allow_near_resonance)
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
        # converged when the simplex spans <= 1e-12 in both frequencies; no test on the
        # residual, which does not vanish at the minimum (other harmonics) and whose vertex
        # differences there are round-off
        options={"xatol": 1e-12, "fatol": np.inf, "maxiter": 4000},
    )
    if not res.success:
        raise DualspinError(
            f"frequency fit from {tuple(guess)} did not converge after {res.nit} iterations: "
            f"{res.message}"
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
            {"tau": pc.tau, **{v: pc[f"{v}_{s}"] for v in BARRED_COLUMNS}}
        )
    return traj, overlays


def map_point_case(
    case: Case, k1: float, k2: float, mass: float, density: float, model: str
) -> Case:
    """The base case with the tip of shape (k1, k2) (Eq 61), as in the sweeps."""
    from dualspin.model.shapes import tip_inertia

    ix, iy, iz = (float(v) for v in tip_inertia(k1, k2, mass, density, model))
    return replace(case.with_tip(ix, iy, iz), name=f"{case.name}_{model}_k1_{k1:g}_k2_{k2:g}")


def trust_summary(num_df: pd.DataFrame, shape_model: str, trust: float = DEFAULT_TRUST,
                  variants=COMPARED_SOLUTIONS[1:]) -> dict:
    """How much of the tip-shape map the closed form can be trusted on: err below ``trust``.

    Parameters
    ----------
    num_df : pandas.DataFrame
        The validity map (:func:`dualspin.analysis.sweep.numerical_map_chunk`, gathered):
        columns k1, k2, shape_model, status ('' = the full-equation run succeeded) and
        err_<variant>, the relative error of omega_x_bar against the full equations.
    shape_model : str
        The map's tip shape model.
    trust : float
        The trust level: a relative error below it counts as trusted (config
        ``numerical_map.trust``; default :data:`DEFAULT_TRUST`).
    variants : sequence of str
        The solutions to summarise (columns err_<variant>).

    Returns
    -------
    dict
        ``trust``, ``n_failed`` (runs with a status), ``paper_grid_point`` (the grid point
        nearest the Eq 63 tip, (k1, k2) = (0, -0.25)) and per variant ``frac_trusted``,
        ``median_err``, ``max_err`` and ``err_at_paper`` over the successful runs.
    """
    from dualspin.model.shapes import EQ63_ANCHOR

    if not trust > 0:
        raise ParameterError("numerical_map.trust", f"must be > 0, got {trust}")
    missing = [c for c in ("k1", "k2", "shape_model", "status", *(f"err_{v}" for v in variants))
               if c not in num_df.columns]
    if missing:
        raise ParameterError(f"num_df.{missing[0]}", "missing column of the validity map")
    d = num_df[num_df["shape_model"] == shape_model].sort_values(["k1", "k2"])
    if d.empty:
        raise ParameterError("num_df", f"no rows for shape_model {shape_model!r}")
    k1, k2 = d["k1"].to_numpy(dtype=float), d["k2"].to_numpy(dtype=float)
    failed = d["status"].astype(str).to_numpy() != ""
    ik = int(np.argmin(np.hypot(k1 - EQ63_ANCHOR["k1"], k2 - EQ63_ANCHOR["k2"])))
    out = {"shape_model": shape_model, "trust": float(trust), "n_failed": int(failed.sum()),
           "paper_grid_point": {"k1": float(k1[ik]), "k2": float(k2[ik])}, "variants": {}}
    log_trust = float(np.log10(trust))
    for v in variants:
        e = np.where(failed, np.nan, d[f"err_{v}"].to_numpy(dtype=float))
        with np.errstate(divide="ignore", invalid="ignore"):
            lg = np.where(e > 0, np.log10(e), np.nan)
        lv = lg[np.isfinite(lg)]
        out["variants"][v] = {
            "frac_trusted": float(np.mean(lv < log_trust)) if lv.size else float("nan"),
            "median_err": float(10 ** np.median(lv)) if lv.size else float("nan"),
            "max_err": float(10 ** np.max(lv)) if lv.size else float("nan"),
            "err_at_paper": float(10 ** lg[ik]),
        }
    return out


def sampled_extremum_error(y) -> float:
    """Bound on how far the two extrema of a sampled curve fall inside the curve's own.

    Each sampled extremum lies within ``|y''| h**2 / 8`` of the true one; with ``y'' h**2``
    taken as the largest second difference of the samples, both extrema together (a
    peak-to-peak) are off by at most a quarter of it.

    Parameters
    ----------
    y : array_like
        Samples on a uniform grid.

    Returns
    -------
    float
        The bound, in the units of ``y``.
    """
    y = np.asarray(y, dtype=float)
    return float(np.max(np.abs(np.diff(y, 2)))) / (2 * 2)
