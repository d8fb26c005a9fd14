"""The paper's design tool: local minima of the perturbation over the tip shape (k1, k2).

The conclusion of Stabb & Schlack names the closed form's strength: it locates local minima
of the perturbations in parameter space. For one spacecraft (a case) and one family of tips
(shape model, mass and density; Eq 61 fixes the inertias from (k1, k2)), this module

1. evaluates two objectives of the KBM closed form over a (k1, k2) grid: ``rms_wx``, the
   paper's measure (RMS of the Omega_x coefficients of Eq 38, :meth:`KBMSolution.rms`), and
   ``peak_nutation_deg``, the peak nutation angle over the tau window
   (:func:`dualspin.analysis.sweep.peak_nutation`); points where the closed form is
   masked (singular, near-singular, not realisable) are rejected, never searched;
2. finds every local minimum of each objective on the grid (lower than each valid
   neighbour among the eight around it), refines it with Nelder-Mead on the closed form
   within one grid step, and along k1 = 0 (Fig 4's line) finds the minima of the cut;
3. measures each minimum's basin (how much the closed-form objective rises at +-BASIN in
   k) and flags minima on the grid edge or next to the rejected region;
4. confirms the best candidates with the full equations (the batched integrator): both
   objectives are measured on a STENCIL x STENCIL (or, along the cut, STENCIL) sample grid
   spanning +-BASIN about the candidate. The verdict is ``confirmed`` when the full
   equations' least sample is inside the stencil (a local minimum of the true dynamics
   within the basin), ``refuted`` when it is on the stencil's border (the true objective
   keeps falling that way), ``inconclusive`` when a sample could not be evaluated.

The full-equation ``rms_wx`` (:func:`numerical_rms_wx`) reads the same coefficients off the
integrated omega_x_bar: a least-squares fit of the harmonics of Eq 38 (xi, psi, 3 psi,
xi + 2 psi, xi - 2 psi, frequencies refined by variable projection from the closed form's
phase rates); the first-order coefficients are the fitted amplitudes minus the zeroth-order
ones (a, f_x of Eqs 22, 36), divided by epsilon.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from dualspin import kbm
from dualspin.errors import KBMRefusal, ParameterError
from dualspin.model.parameters import Case
from dualspin.model.scaling import barred, barred_initial, omega_z_prime
from dualspin.model.shapes import MODEL_NAMES, tip_inertia
from dualspin.verdict import Verdict

log = logging.getLogger(__name__)

BASIN = 0.05  # half-width in k of a minimum's basin and of its full-equation check
STENCIL = 5  # samples per axis of the full-equation check across the basin
OBJECTIVES = {
    "rms_wx": "RMS of the Omega_x coefficients (Eq 38)",
    "peak_nutation_deg": "peak nutation angle [deg]",
}


@dataclass(frozen=True)
class TipFamily:
    """Tips of one shape model, mass and density; (k1, k2) of Eq 61 pick the inertias."""

    mass: float
    density: float
    model: str = "box"

    @classmethod
    def of(cls, case: Case, mass=None, density=None, model=None,
           key: str = "tip.shape.") -> TipFamily:
        """The case's own tip family (``tip.shape``), each part overridable.

        A case given by inertias has no mass or density: then both must be given
        (``key`` prefixes the name reported, e.g. ``--mass``).
        """
        s = case.shape
        mass = mass if mass is not None else (s.mass if s else None)
        density = density if density is not None else (s.density if s else None)
        model = model if model is not None else (s.model if s else "box")
        for name, v in (("mass", mass), ("density", density)):
            if v is None:
                raise ParameterError(
                    f"{key}{name}", f"case {case.name!r} gives tip inertias, not a shape: give "
                    f"the tip's {name}"
                )
            if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v) \
                    or v <= 0:
                raise ParameterError(f"{key}{name}", f"must be a number > 0, got {v!r}")
        if model not in MODEL_NAMES:
            raise ParameterError(f"{key}model", f"must be one of {MODEL_NAMES}, got {model!r}")
        return cls(float(mass), float(density), model)

    def case_at(self, case: Case, k1: float, k2: float) -> Case:
        """``case`` with the tip of shape (k1, k2)."""
        ix, iy, iz = (float(v) for v in tip_inertia(k1, k2, self.mass, self.density, self.model))
        return replace(case.with_tip(ix, iy, iz), name=f"{case.name}_k1_{k1:.4f}_k2_{k2:.4f}")


# -- the closed form -----------------------------------------------------------------------
def _shapes(k1, k2, tip: TipFamily):
    """Tip inertias at (k1, k2); realisable only where they are finite and below A and C."""
    from dualspin.analysis.sweep import ShapeGrid

    g = ShapeGrid.build(k1, k2, tip.mass, tip.density, tip.model)
    with np.errstate(invalid="ignore"):
        ok = g.realisable & np.isfinite(g.Ix) & np.isfinite(g.Iy) & np.isfinite(g.Iz)
    return replace(g, realisable=ok)


def closed_form(case: Case, tip: TipFamily, k1, k2, variant: str, tau) -> pd.DataFrame:
    """Both objectives of the closed form at the tips (k1, k2) (flattened), with flags.

    ``flags`` is "" where the closed form is valid, else why not (the solution's mask
    reason or "not realisable"); objectives are NaN there.
    """
    from dualspin.analysis.sweep import kbm_map, peak_nutation

    k1, k2 = (a.ravel() for a in np.broadcast_arrays(np.asarray(k1, float), np.asarray(k2, float)))
    grid = _shapes(k1, k2, tip)
    df = kbm_map(case, grid, tip.model, variant)
    peak, _, _ = peak_nutation(case, grid, variant, tau)
    df["peak_nutation_deg"] = peak
    return df


def objective_grid(case: Case, tip: TipFamily, k1_axis, k2_axis, variant: str, tau) -> pd.DataFrame:
    """:func:`closed_form` on the grid k1_axis x k2_axis, one k1 row at a time."""
    frames = [closed_form(case, tip, k, k2_axis, variant, tau) for k in k1_axis]
    return pd.concat(frames, ignore_index=True)


def grid_minima(Z: np.ndarray) -> list[dict]:
    """Local minima of a 2-D array (NaN = rejected): lower than every valid neighbour.

    The 2-D counterpart of Fig 4's rule that also keeps, flagged, minima on the border and
    beside rejected points (the design reports them rather than hiding them).

    Each entry: the indices ``i, j``, ``grid_edge`` (on the array's border) and
    ``next_to_rejected`` (a rejected neighbour among the eight).
    """
    n, m = Z.shape
    out = []
    for i in range(n):
        for j in range(m):
            z = Z[i, j]
            if not np.isfinite(z):
                continue
            nb = Z[max(i - 1, 0) : i + 2, max(j - 1, 0) : j + 2].copy()
            nb[i - max(i - 1, 0), j - max(j - 1, 0)] = np.inf
            valid = np.isfinite(nb) & (nb != np.inf)
            if not valid.any() or not np.all(z < nb[valid]):
                continue
            rejected = ~np.isfinite(nb)
            rejected[i - max(i - 1, 0), j - max(j - 1, 0)] = False
            out.append({"i": i, "j": j, "grid_edge": i in (0, n - 1) or j in (0, m - 1),
                        "next_to_rejected": bool(rejected.any())})
    return out


def _basin_steps(along_cut: bool) -> np.ndarray:
    """Offsets of the basin check: +-BASIN along k2 (the cut), or the eight around a point."""
    if along_cut:
        return np.array([(0.0, BASIN), (0.0, -BASIN)])
    return np.array([(a, b) for a in (-BASIN, 0.0, BASIN) for b in (-BASIN, 0.0, BASIN)
                     if (a, b) != (0.0, 0.0)])


def _entries(case, tip, points: list[dict], objective, variant, tau) -> list[dict]:
    """Minima at the refined points, with closed-form values and basins (one evaluation).

    Each point: k1, k2 (refined), k1_grid, k2_grid (the grid sample, kept if the refined
    point does no better), search, grid_edge, next_to_rejected.
    """
    if not points:
        return []
    P = np.array([(p["k1"], p["k2"]) for p in points])
    G = np.array([(p["k1_grid"], p["k2_grid"]) for p in points])
    cf = closed_form(case, tip, np.concatenate([P[:, 0], G[:, 0]]),
                     np.concatenate([P[:, 1], G[:, 1]]), variant, tau)
    n = len(points)
    rows = [cf.iloc[i] if cf[objective].iloc[i] <= cf[objective].iloc[n + i] else cf.iloc[n + i]
            for i in range(n)]
    steps = [_basin_steps(p["search"] == "k1=0") for p in points]
    B = np.concatenate([np.array([r.k1, r.k2]) + d for r, d in zip(rows, steps, strict=True)])
    around = closed_form(case, tip, B[:, 0], B[:, 1], variant, tau)[objective].to_numpy()
    out, start = [], 0
    for p, row, d in zip(points, rows, steps, strict=True):
        z0 = float(row[objective])
        rise = around[start : start + len(d)] - z0
        start += len(d)
        ok = np.isfinite(rise)
        basin = {
            "radius": BASIN,
            "min_rise": float(np.min(rise[ok])) if ok.any() else np.nan,
            "max_rise": float(np.max(rise[ok])) if ok.any() else np.nan,
            "relative_min_rise": float(np.min(rise[ok]) / z0) if ok.any() else np.nan,
            "rejected_within": bool(not ok.all()),
        }
        out.append({
            "objective": objective,
            "search": p["search"],
            "k1": float(row.k1),
            "k2": float(row.k2),
            "inertia": [float(row.Ix), float(row.Iy), float(row.Iz)],
            "gamma": float(row.gamma),
            "closed_form": {o: float(row[o]) for o in OBJECTIVES},
            "basin": basin,
            "grid_edge": bool(p["grid_edge"]),
            "next_to_rejected": bool(p["next_to_rejected"] or basin["rejected_within"]),
        })
    return sorted(out, key=lambda e: e["closed_form"][objective])


def find_minima(case, tip, grid_df, k1_axis, k2_axis, objective, variant, tau) -> list[dict]:
    """Local minima of ``objective`` over the grid (:func:`grid_minima`), each refined to the
    vertices of the parabolas through it and its neighbours along k1 and k2, with basins."""
    from dualspin.analysis.curves import refine_minimum

    Z = grid_df[objective].to_numpy().reshape(len(k1_axis), len(k2_axis))
    points = []
    for m in grid_minima(Z):
        i, j = m["i"], m["j"]
        x = [float(k1_axis[i]), float(k2_axis[j])]
        if 0 < i < len(k1_axis) - 1 and np.isfinite(Z[i - 1 : i + 2, j]).all():
            x[0] = refine_minimum(k1_axis, Z[:, j], i)[0]
        if 0 < j < len(k2_axis) - 1 and np.isfinite(Z[i, j - 1 : j + 2]).all():
            x[1] = refine_minimum(k2_axis, Z[i, :], j)[0]
        points.append({"k1": x[0], "k2": x[1], "k1_grid": k1_axis[i], "k2_grid": k2_axis[j],
                       "search": "grid", "grid_edge": m["grid_edge"],
                       "next_to_rejected": m["next_to_rejected"]})
    return _entries(case, tip, points, objective, variant, tau)


def cut_minima(case, tip, k2_axis, objective, variant, tau) -> list[dict]:
    """Local minima of ``objective`` along k1 = 0 by Fig 4's rule
    (:func:`dualspin.analysis.curves.local_minima`: interior, valid neighbours), refined."""
    from dualspin.analysis.curves import local_minima, refine_minimum

    z = closed_form(case, tip, 0.0, k2_axis, variant, tau)[objective].to_numpy()
    points = [{"k1": 0.0, "k2": refine_minimum(k2_axis, z, j)[0], "k1_grid": 0.0,
               "k2_grid": k2_axis[j], "search": "k1=0", "grid_edge": False,
               "next_to_rejected": False} for j in local_minima(z)]
    return _entries(case, tip, points, objective, variant, tau)


# -- the full equations ----------------------------------------------------------------------
def harmonic_coefficients(tau, wx_bar, sol: kbm.KBMSolution) -> dict:
    """Omega_x0..Omega_x6 (Eq 38 and the sin psi term) read off a series omega_x_bar(tau).

    ``sol`` is the closed form at the same point (scalar shape): its phases beta_x, beta_a
    and rates are the starting frequencies, its a, f_x the zeroth-order amplitudes. The
    frequencies are refined by minimising the linear least-squares residual
    (variable projection). Amplitudes of 3 psi, xi +- 2 psi are magnitudes (cos and sin
    parts in quadrature).
    """
    c = {k: float(np.asarray(v)) for k, v in sol.constants.items()}
    tau, w = np.asarray(tau, float), np.asarray(wx_bar, float)

    def basis(nu):
        xi = c["beta_x"] + nu[0] * tau
        psi = c["beta_a"] + nu[1] * tau
        th = np.stack([xi, psi, 3 * psi, xi + 2 * psi, xi - 2 * psi])
        return np.concatenate([np.cos(th), np.sin(th)]).T

    def resid(nu):
        b = basis(nu)
        coef, *_ = np.linalg.lstsq(b, w, rcond=None)
        return b @ coef - w

    nu0 = np.array([c["nu_precession"], c["nu_torsion"]])
    res = least_squares(resid, nu0, method="lm", x_scale=1e-3, xtol=1e-13, ftol=1e-15)
    nu = res.x if res.cost <= 0.5 * np.sum(resid(nu0) ** 2) else nu0
    coef, *_ = np.linalg.lstsq(basis(nu), w, rcond=None)
    cs, sn = coef[:5], coef[5:]
    eps = c["epsilon"]
    return {
        "Omega_x0": sn[0] / eps,
        "Omega_x1": (cs[0] - c["a"]) / eps,
        "Omega_x2": (cs[1] - c["f_x"]) / eps,
        "Omega_x3": np.hypot(cs[2], sn[2]) / eps,
        "Omega_x4": np.hypot(cs[3], sn[3]) / eps,
        "Omega_x5": np.hypot(cs[4], sn[4]) / eps,
        "Omega_x6": sn[1] / eps,
        "nu_precession": float(nu[0]),
        "nu_torsion": float(nu[1]),
    }


def numerical_rms_wx(tau, wx_bar, sol: kbm.KBMSolution) -> float:
    """The paper's measure of :meth:`KBMSolution.rms` from a series (six slots, Eq 38)."""
    k = harmonic_coefficients(tau, wx_bar, sol)
    return float(np.sqrt(sum(k[f"Omega_x{i}"] ** 2 for i in range(7)) / 6.0))


def full_equations(case: Case, tip: TipFamily, k1, k2, variant: str, tau, rtol: float,
                   atol: float, threads: int | None = None) -> pd.DataFrame:
    """Both objectives from the full equations (batched DOP853) at the tips (k1, k2).

    ``status`` is "" where measured, else why not (not realisable, closed form masked, so no
    phases to fit against, or the integration failed).
    """
    from dualspin.analysis.pointing import nutation_angle
    from dualspin.model import batch, eom

    k1, k2 = (a.ravel() for a in np.broadcast_arrays(np.asarray(k1, float), np.asarray(k2, float)))
    grid = _shapes(k1, k2, tip)
    n = len(k1)
    rms = np.full(n, np.nan)
    peak = np.full(n, np.nan)
    status = np.where(grid.realisable, "", "not realisable").astype(object)
    idx = np.flatnonzero(grid.realisable)
    cases = [case.with_tip(float(grid.Ix[i]), float(grid.Iy[i]), float(grid.Iz[i])) for i in idx]
    if cases:
        wzp = omega_z_prime(case)  # independent of the tip
        y, st = batch.integrate_batch(batch.params_from_cases(cases), batch.y0_from_cases(cases),
                                      np.asarray(tau) / wzp, rtol=rtol, atol=atol,
                                      return_status=True, threads=threads)
        for r, (i, c) in enumerate(zip(idx, cases, strict=True)):
            if st[r]:
                status[i] = f"integration failed (status {int(st[r])})"
                continue
            H = eom.angular_momentum(y[r], eom.Params.of(c))
            peak[i] = float(np.degrees(np.max(nutation_angle(H))))
            sol = kbm.solve(barred(c), barred_initial(c), variant)
            if bool(sol.mask):
                status[i] = f"closed form masked ({sol.reason[()]})"
                continue
            rms[i] = numerical_rms_wx(tau, y[r, 0] / (wzp * case.epsilon), sol)
    return pd.DataFrame({"k1": k1, "k2": k2, "rms_wx": rms, "peak_nutation_deg": peak,
                         "status": status.astype(str)})


def stencil(k1: float, k2: float, along_cut: bool) -> tuple[np.ndarray, np.ndarray]:
    """Sample points of the full-equation check: (STENCIL,) along k2 or (STENCIL, STENCIL)."""
    d = np.linspace(-BASIN, BASIN, STENCIL)
    if along_cut:
        return np.full(STENCIL, k1), k2 + d
    K1, K2 = np.meshgrid(k1 + d, k2 + d, indexing="ij")
    return K1, K2


def verdict(values: np.ndarray) -> tuple[str, tuple[int, ...]]:
    """confirmed / refuted / inconclusive from full-equation values on a stencil.

    ``confirmed``: the least value is at an interior sample; ``refuted``: on the border;
    ``inconclusive``: a value is missing. Returns the verdict and the least sample's index.
    """
    v = np.asarray(values, float)
    if not np.all(np.isfinite(v)):
        return Verdict.INCONCLUSIVE, ()
    at = np.unravel_index(int(np.argmin(v)), v.shape)
    inside = all(0 < a < s - 1 for a, s in zip(at, v.shape, strict=True))
    return (Verdict.CONFIRMED if inside else Verdict.REFUTED), tuple(int(a) for a in at)


def confirm(case, tip, entries: list[dict], variant, tau, rtol, atol, threads=None) -> None:
    """Add ``full_equations`` (values, closed-form error, verdict) to each entry, in place.

    All stencils are integrated in one batch.
    """
    pts = [stencil(e["k1"], e["k2"], e["search"] == "k1=0") for e in entries]
    if not pts:
        return
    K1 = np.concatenate([p[0].ravel() for p in pts])
    K2 = np.concatenate([p[1].ravel() for p in pts])
    log.info("confirming %d minima: %d full-equation runs", len(entries), len(K1))
    num = full_equations(case, tip, K1, K2, variant, tau, rtol, atol, threads)
    start = 0
    for e, (s1, s2) in zip(entries, pts, strict=True):
        rows = num.iloc[start : start + s1.size]
        start += s1.size
        obj = e["objective"]
        vals = rows[obj].to_numpy().reshape(s1.shape)
        centre = tuple(s // 2 for s in s1.shape)
        word, at = verdict(vals)
        here = {o: float(rows[o].to_numpy().reshape(s1.shape)[centre]) for o in OBJECTIVES}
        e["full_equations"] = {
            **here,
            "closed_form_relative_error": {
                o: (e["closed_form"][o] - here[o]) / here[o] if here[o] else np.nan
                for o in OBJECTIVES
            },
            "verdict": word,
            "least_sample": (
                {"k1": float(s1[at]), "k2": float(s2[at]), obj: float(vals[at])} if at else None
            ),
            "stencil": {"k1": s1.tolist(), "k2": s2.tolist(), obj: vals.tolist()},
            "status": sorted({s for s in rows["status"] if s}),
        }


def design(case: Case, tip: TipFamily, spec: dict, variant: str, integrator: dict,
           threads: int | None = None) -> tuple[dict, pd.DataFrame]:
    """The design search of the module docstring: (result, closed-form grid table).

    ``spec``: k1, k2 ({min, max, n} axes), cut_n (samples of the k1 = 0 line), candidates
    (minima per objective and search to confirm, unflagged ones first), tau_end and dtau
    (the window of both objectives and of the full-equation check). ``integrator``: rtol,
    atol.
    """
    from dualspin.analysis.sweep import axis
    from dualspin.model.integrate import time_grid

    if variant not in kbm.VARIANTS:
        raise ParameterError("variant", f"must be one of {kbm.VARIANTS}, got {variant!r}")
    for key, reason in kbm.unmodelled(case):  # the objectives are the closed form's
        raise KBMRefusal(key, reason)
    k1_axis = axis(spec["k1"], "design.k1")
    k2_axis = axis(spec["k2"], "design.k2")
    n_cut = spec["cut_n"]
    if isinstance(n_cut, bool) or not isinstance(n_cut, int) or n_cut < 3:
        raise ParameterError("design.cut_n", f"must be an integer >= 3, got {n_cut!r}")
    cand = spec["candidates"]
    if isinstance(cand, bool) or not isinstance(cand, int) or cand < 1:
        raise ParameterError("design.candidates", f"must be an integer >= 1, got {cand!r}")
    tau = time_grid(spec["tau_end"], spec["dtau"], key="design.tau_end")
    grid_df = objective_grid(case, tip, k1_axis, k2_axis, variant, tau)
    minima = {}
    for obj in OBJECTIVES:
        found = find_minima(case, tip, grid_df, k1_axis, k2_axis, obj, variant, tau)
        if k1_axis[0] <= 0.0 <= k1_axis[-1]:
            cut_axis = np.linspace(k2_axis[0], k2_axis[-1], n_cut)
            found += cut_minima(case, tip, cut_axis, obj, variant, tau)
        minima[obj] = found
        log.info("%s: %d local minima", obj, len(found))
    def flagged(m):  # unflagged minima first, each group by closed-form value
        return m["grid_edge"] or m["next_to_rejected"]

    chosen = [e for obj in OBJECTIVES for where in ("grid", "k1=0")
              for e in sorted([m for m in minima[obj] if m["search"] == where],
                              key=flagged)[:cand]]
    confirm(case, tip, chosen, variant, tau, integrator["rtol"], integrator["atol"], threads)
    best = {obj: _best([m for m in minima[obj] if "full_equations" in m], obj)
            for obj in OBJECTIVES}
    valid = grid_df["flags"] == ""
    result = {
        "case": case.name,
        "tip": {"mass": tip.mass, "density": tip.density, "model": tip.model},
        "case_k": list(case.k),
        "variant": variant,
        "objectives": OBJECTIVES,
        "window": {"tau_end": float(tau[-1]), "dtau": spec["dtau"]},
        "grid": {"k1": spec["k1"], "k2": spec["k2"], "cut_n": n_cut,
                 "valid_points": int(valid.sum()), "rejected_points": int((~valid).sum()),
                 "rejected_reasons": sorted(set(grid_df.loc[~valid, "flags"]))},
        "basin_radius": BASIN,
        "stencil_samples": STENCIL,
        "case_closed_form": _at_case(case, variant, tau),
        "minima": minima,
        "best": best,
    }
    return result, grid_df


def _best(entries: list[dict], objective: str) -> dict | None:
    """The confirmed minimum with the least full-equation value (any confirmed-or-not if
    none is confirmed), by the full-equation value at its centre."""
    ok = [e for e in entries if np.isfinite(e["full_equations"][objective])]
    conf = [e for e in ok if e["full_equations"]["verdict"] == Verdict.CONFIRMED]
    pool = conf or ok
    if not pool:
        return None
    e = min(pool, key=lambda e: e["full_equations"][objective])
    return {"k1": e["k1"], "k2": e["k2"], "search": e["search"], "inertia": e["inertia"],
            "closed_form": e["closed_form"][objective],
            "full_equations": e["full_equations"][objective],
            "verdict": e["full_equations"]["verdict"]}


def _at_case(case: Case, variant: str, tau) -> dict:
    """Both closed-form objectives at the case's own tip."""
    from dualspin.analysis.sweep import ShapeGrid, kbm_map, peak_nutation

    k1, k2 = case.k
    g = ShapeGrid(np.array([k1]), np.array([k2]), np.array([case.Ix]), np.array([case.Iy]),
                  np.array([case.Iz]), np.array([True]))
    df = kbm_map(case, g, "case", variant)
    peak, _, _ = peak_nutation(case, g, variant, tau)
    return {"k1": k1, "k2": k2, "rms_wx": float(df.rms_wx.iloc[0]),
            "peak_nutation_deg": float(peak[0]), "flags": str(df["flags"].iloc[0])}


def best_case(case: Case, tip: TipFamily, result: dict, objective: str = "rms_wx") -> Case | None:
    """The case with the best design's tip (None when nothing was confirmed or measured)."""
    b = result["best"].get(objective)
    if b is None:
        return None
    return replace(tip.case_at(case, b["k1"], b["k2"]), name=f"{case.name}_best_{objective}")


def minima_table(result: dict) -> pd.DataFrame:
    """One row per minimum: location, closed-form and full-equation values side by side."""
    rows = []
    for obj, entries in result["minima"].items():
        for e in entries:
            fe = e.get("full_equations", {})
            rows.append({
                "objective": obj, "search": e["search"], "k1": e["k1"], "k2": e["k2"],
                "gamma": e["gamma"], "closed_form": e["closed_form"][obj],
                "full_equations": fe.get(obj, np.nan),
                "relative_error": fe.get("closed_form_relative_error", {}).get(obj, np.nan),
                "verdict": fe.get("verdict", "not checked"),
                "basin_min_rise": e["basin"]["min_rise"], "grid_edge": e["grid_edge"],
                "next_to_rejected": e["next_to_rejected"],
            })
    return pd.DataFrame(rows)
