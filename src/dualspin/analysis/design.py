"""The paper's design tool: local minima of the perturbation over the tip shape (k1, k2).

The conclusion of Stabb & Schlack names the closed form's strength: it locates local minima
of the perturbations in parameter space. For one spacecraft (a case) and one family of tips
(shape model, mass and density; Eq 61 fixes the inertias from (k1, k2)), this module

1. evaluates two objectives of the KBM closed form over a (k1, k2) grid, neither of which
   depends on a time window or on where samples fall: ``rms_wx``, the paper's measure (RMS
   of the Omega_x coefficients of Eq 38, :meth:`KBMSolution.rms`), and
   ``peak_nutation_deg``, the peak nutation angle over all time (the max over the closed
   form's phase torus, :func:`dualspin.analysis.envelope.torus_peak`); points where the
   closed form is masked (singular, near-singular, not realisable) are rejected, never
   searched. Each value has a resolution (``<objective>_error``): the difference to the
   other first-order variant (improved against derived: the size of the O(eps^2) error,
   as large as the closed form's measured error, see the README), plus for the peak the
   torus maximum's own resolution;
2. says when an objective is flat (:func:`flatness`): when its least and greatest values
   over the valid grid (or the cut) differ by no more than their resolutions added, no
   minimum of it is resolved, and it lists none (``inconclusive: objective flat to X
   within its resolution Y``);
3. otherwise finds every local minimum of each objective on the grid (lower than each
   valid neighbour among the eight around it), refines it to the vertices of the parabolas
   through its neighbours, and along k1 = 0 (Fig 4's line) finds the minima of the cut;
   measures each minimum's basin (how much the closed-form objective rises at +-BASIN in
   k) and flags minima on the grid edge or next to the rejected region;
4. confirms the best candidates with the full equations (the batched integrator): both
   objectives are measured on a STENCIL x STENCIL (or, along the cut, STENCIL) sample grid
   spanning +-BASIN about the candidate, all at one resolution: over the window of
   :func:`dualspin.analysis.envelope.measurement_window` (whole periods of the slowest
   beat, a step resolving the fastest harmonic; the longest window and the finest step of
   the stencil's points), and again over twice that window and at half that step. A
   candidate is ``confirmed`` when it stays a minimum in all three measurements by more
   than they move the values (:func:`judge`), ``refuted`` when it is no minimum under the
   doubled window or the halved step (a window or a sampling artefact) or the full
   equations keep falling beyond the stencil, ``inconclusive`` otherwise (a minimum by less
   than the measurement resolves, a sample not evaluated, or a window longer than
   ``design.tau_end``).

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
from dualspin.analysis import envelope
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
#: the measurements of a confirmation: (window factor, step factor) on the stencil's window
CHECKS = {"base": (1, 1), "doubled_window": (2, 1), "halved_step": (1, 2)}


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


def _other_variant(variant: str) -> str:
    """The first-order variant the closed form's error is measured against."""
    return "derived" if variant == "improved" else "improved"


def _torus_nutation(case: Case, grid, variant: str):
    """Peak nutation over all time [deg], its resolution [deg] and the measurement window
    (:mod:`dualspin.analysis.envelope`) at every tip of ``grid``; NaN where rejected."""
    from dualspin.analysis.sweep import barred_arrays

    ok = grid.realisable
    ix, iy, iz = (np.where(ok, v, 1.0) for v in (grid.Ix, grid.Iy, grid.Iz))
    sol = kbm.solve(barred_arrays(case, ix, iy, iz), vars(barred_initial(case)), variant)
    peak = envelope.torus_peak(sol)
    window = envelope.measurement_window(sol)
    bad = ~ok | np.asarray(sol.mask)
    out = {"peak": np.degrees(peak.theta), "res": np.degrees(peak.theta_resolution),
           "tau_end": window.tau_end, "dtau": window.dtau}
    return {k: np.where(bad, np.nan, v) for k, v in out.items()}


def closed_form(case: Case, tip: TipFamily, k1, k2, variant: str) -> pd.DataFrame:
    """Both objectives of the closed form at the tips (k1, k2) (flattened), with flags.

    ``flags`` is "" where the closed form is valid, else why not (the solution's mask
    reason or "not realisable"); objectives are NaN there. ``rms_wx_error`` and
    ``peak_nutation_deg_error`` are their resolutions (module docstring: the difference to
    the other variant, plus the torus maxima's resolutions); ``window_tau_end`` and
    ``window_dtau`` the measurement window of the point (Eq 14 tau units).
    """
    from dualspin.analysis.sweep import kbm_map

    k1, k2 = (a.ravel() for a in np.broadcast_arrays(np.asarray(k1, float), np.asarray(k2, float)))
    grid = _shapes(k1, k2, tip)
    df = kbm_map(case, grid, tip.model, variant)
    other = _other_variant(variant)
    rms_other = kbm_map(case, grid, tip.model, other)["rms_wx"].to_numpy()
    mine, theirs = _torus_nutation(case, grid, variant), _torus_nutation(case, grid, other)
    valid = (df["flags"] == "").to_numpy()
    df["peak_nutation_deg"] = np.where(valid, mine["peak"], np.nan)
    df["rms_wx_error"] = np.abs(df["rms_wx"].to_numpy() - rms_other)
    df["peak_nutation_deg_error"] = (np.abs(mine["peak"] - theirs["peak"]) + mine["res"]
                                     + theirs["res"])
    df["window_tau_end"] = mine["tau_end"]
    df["window_dtau"] = mine["dtau"]
    return df


def objective_grid(case: Case, tip: TipFamily, k1_axis, k2_axis, variant: str) -> pd.DataFrame:
    """:func:`closed_form` on the grid k1_axis x k2_axis (k1-major order)."""
    K1, K2 = np.meshgrid(k1_axis, k2_axis, indexing="ij")
    return closed_form(case, tip, K1, K2, variant)


def flatness(values, errors) -> dict:
    """Whether an objective is resolved over a set of points, from its values and their
    resolutions (NaN = rejected).

    X = max - min of the valid values; Y = the resolutions at the least and the greatest
    value added: when X <= Y the extremes cannot be told apart, so no value is resolved
    from any other and no minimum can be named. Returns flat, range X, resolution Y and the
    message ``inconclusive: objective flat to X within its resolution Y`` (or None).
    """
    v, e = np.asarray(values, float).ravel(), np.asarray(errors, float).ravel()
    ok = np.isfinite(v) & np.isfinite(e)  # a value without a resolution is not compared
    if not ok.any():
        return {"flat": False, "range": None, "resolution": None, "message": None}
    lo, hi = np.flatnonzero(ok)[np.argmin(v[ok])], np.flatnonzero(ok)[np.argmax(v[ok])]
    X = float(v[hi] - v[lo])
    Y = float(e[lo] + e[hi])
    flat = X <= Y
    return {"flat": bool(flat), "range": X, "resolution": Y,
            "message": (f"{Verdict.INCONCLUSIVE}: objective flat to {X:.3g} within its resolution "
                        f"{Y:.3g}") if flat else None}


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


def _entries(case, tip, points: list[dict], objective, variant) -> list[dict]:
    """Minima at the refined points, with closed-form values and basins (one evaluation).

    Each point: k1, k2 (refined), k1_grid, k2_grid (the grid sample, kept if the refined
    point does no better), search, grid_edge, next_to_rejected.
    """
    if not points:
        return []
    P = np.array([(p["k1"], p["k2"]) for p in points])
    G = np.array([(p["k1_grid"], p["k2_grid"]) for p in points])
    cf = closed_form(case, tip, np.concatenate([P[:, 0], G[:, 0]]),
                     np.concatenate([P[:, 1], G[:, 1]]), variant)
    n = len(points)
    rows = [cf.iloc[i] if cf[objective].iloc[i] <= cf[objective].iloc[n + i] else cf.iloc[n + i]
            for i in range(n)]
    steps = [_basin_steps(p["search"] == "k1=0") for p in points]
    B = np.concatenate([np.array([r.k1, r.k2]) + d for r, d in zip(rows, steps, strict=True)])
    around = closed_form(case, tip, B[:, 0], B[:, 1], variant)[objective].to_numpy()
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
            "closed_form_error": {o: float(row[f"{o}_error"]) for o in OBJECTIVES},
            "basin": basin,
            "grid_edge": bool(p["grid_edge"]),
            "next_to_rejected": bool(p["next_to_rejected"] or basin["rejected_within"]),
        })
    return sorted(out, key=lambda e: e["closed_form"][objective])


def find_minima(case, tip, grid_df, k1_axis, k2_axis, objective, variant) -> list[dict]:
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
    return _entries(case, tip, points, objective, variant)


def cut_minima(case, tip, cut_df, k2_axis, objective, variant) -> list[dict]:
    """Local minima of ``objective`` along k1 = 0 (``cut_df``: :func:`closed_form` there) by
    Fig 4's rule (:func:`dualspin.analysis.curves.local_minima`: interior, valid
    neighbours), refined."""
    from dualspin.analysis.curves import local_minima, refine_minimum

    z = cut_df[objective].to_numpy()
    points = [{"k1": 0.0, "k2": refine_minimum(k2_axis, z, j)[0], "k1_grid": 0.0,
               "k2_grid": k2_axis[j], "search": "k1=0", "grid_edge": False,
               "next_to_rejected": False} for j in local_minima(z)]
    return _entries(case, tip, points, objective, variant)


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


def check_grids(tau_end: float, dtau: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The sample grid of a confirmation and each measurement's samples on it.

    The window is rounded up to n whole steps (W = n dtau); the grid has step dtau / 2 up
    to 2 W. Returns (tau, {check: indices}) for :data:`CHECKS`: ``base`` (W at dtau),
    ``doubled_window`` (2 W at dtau), ``halved_step`` (W at dtau / 2), so one integration
    serves all three (the integrator's steps do not depend on the output times).
    """
    n = int(np.ceil(tau_end / dtau - 1e-9))
    tau = 0.5 * dtau * np.arange(4 * n + 1)
    return tau, {"base": np.arange(0, 2 * n + 1, 2), "doubled_window": np.arange(0, 4 * n + 1, 2),
                 "halved_step": np.arange(0, 2 * n + 1)}


def full_equations(case: Case, tip: TipFamily, k1, k2, variant: str, tau_end: float,
                   dtau: float, rtol: float, atol: float,
                   threads: int | None = None) -> dict[str, pd.DataFrame]:
    """Both objectives from the full equations (batched DOP853) at the tips (k1, k2), in
    each measurement of :data:`CHECKS` (:func:`check_grids` of ``tau_end``, ``dtau``).

    ``peak_nutation_deg`` is the max of the nutation angle over the samples; ``rms_wx`` the
    paper's measure read off the integrated omega_x_bar (:func:`numerical_rms_wx`). Each
    table's ``status`` is "" where measured, else why not (not realisable, closed form
    masked, so no phases to fit against, or the integration failed).
    """
    from dualspin.analysis.pointing import nutation_angle
    from dualspin.model import batch, eom

    k1, k2 = (a.ravel() for a in np.broadcast_arrays(np.asarray(k1, float), np.asarray(k2, float)))
    grid = _shapes(k1, k2, tip)
    n = len(k1)
    tau, picks = check_grids(tau_end, dtau)
    out = {c: {"rms_wx": np.full(n, np.nan), "peak_nutation_deg": np.full(n, np.nan)}
           for c in CHECKS}
    status = np.where(grid.realisable, "", "not realisable").astype(object)
    idx = np.flatnonzero(grid.realisable)
    cases = [case.with_tip(float(grid.Ix[i]), float(grid.Iy[i]), float(grid.Iz[i])) for i in idx]
    if cases:
        wzp = omega_z_prime(case)  # independent of the tip
        y, st = batch.integrate_batch(batch.params_from_cases(cases), batch.y0_from_cases(cases),
                                      tau / wzp, rtol=rtol, atol=atol, return_status=True,
                                      threads=threads)
        for r, (i, c) in enumerate(zip(idx, cases, strict=True)):
            if st[r]:
                status[i] = f"integration failed (status {int(st[r])})"
                continue
            theta = nutation_angle(eom.angular_momentum(y[r], eom.Params.of(c)))
            sol = kbm.solve(barred(c), barred_initial(c), variant)
            masked = bool(sol.mask)
            if masked:
                status[i] = f"closed form masked ({sol.reason[()]})"
            wx = y[r, 0] / (wzp * case.epsilon)
            for check, sel in picks.items():
                out[check]["peak_nutation_deg"][i] = float(np.degrees(np.max(theta[sel])))
                if not masked:
                    out[check]["rms_wx"][i] = numerical_rms_wx(tau[sel], wx[sel], sol)
    return {c: pd.DataFrame({"k1": k1, "k2": k2, **v, "status": status.astype(str)})
            for c, v in out.items()}


def stencil(k1: float, k2: float, along_cut: bool) -> tuple[np.ndarray, np.ndarray]:
    """Sample points of the full-equation check: (STENCIL,) along k2 or (STENCIL, STENCIL)."""
    d = np.linspace(-BASIN, BASIN, STENCIL)
    if along_cut:
        return np.full(STENCIL, k1), k2 + d
    K1, K2 = np.meshgrid(k1 + d, k2 + d, indexing="ij")
    return K1, K2


def _border(shape) -> np.ndarray:
    inner = np.zeros(shape, dtype=bool)
    inner[tuple(slice(1, s - 1) for s in shape)] = True
    return ~inner


def verdict(values: np.ndarray) -> tuple[str, tuple[int, ...]]:
    """One measurement of a stencil: ``confirmed`` when its least value is at an interior
    sample, ``refuted`` on the border, ``inconclusive`` when a value is missing. Returns the
    word and the least sample's index (:func:`judge` combines three measurements)."""
    v = np.asarray(values, float)
    if not np.all(np.isfinite(v)):
        return Verdict.INCONCLUSIVE, ()
    at = np.unravel_index(int(np.argmin(v)), v.shape)
    inside = all(0 < a < s - 1 for a, s in zip(at, v.shape, strict=True))
    return (Verdict.CONFIRMED if inside else Verdict.REFUTED), tuple(int(a) for a in at)


def margin(values: np.ndarray) -> float:
    """The least border value minus the least interior value of a stencil: > 0 when the
    stencil holds a minimum inside, by that much."""
    v = np.asarray(values, float)
    b = _border(v.shape)
    return float(np.min(v[b]) - np.min(v[~b]))


def judge(measured: dict[str, np.ndarray]) -> dict:
    """The verdict of a candidate from its stencil measured in each of :data:`CHECKS`.

    ``measured``: {check: stencil values}, all at the same points. The resolution of the
    measurement is what refining it moves: r = the largest ``|doubled_window - base|`` and
    ``|halved_step - base|`` over the stencil. Then

    * ``confirmed``: a minimum inside the stencil in every measurement, by a margin
      (:func:`margin`) above r;
    * ``refuted``: no minimum inside under the doubled window (a window artefact: the
      objective rises where the base window ends) or the halved step (a sampling artefact:
      the base samples miss a maximum), or in the base measurement the border is lower by
      more than r (the full equations keep falling that way);
    * ``inconclusive``: a value is missing, or a minimum everywhere but by at most r.

    Returns verdict, reason, resolution r and each check's margin.
    """
    v = {c: np.asarray(measured[c], float) for c in CHECKS}
    if not all(np.all(np.isfinite(x)) for x in v.values()):
        return {"verdict": Verdict.INCONCLUSIVE, "reason": "a stencil sample could not be measured",
                "resolution": None, "margins": None}
    r = float(max(np.max(np.abs(v[c] - v["base"])) for c in ("doubled_window", "halved_step")))
    m = {c: margin(x) for c, x in v.items()}
    out = {"resolution": r, "margins": m}
    why = {"doubled_window": "a window artefact: no minimum inside the stencil over the doubled "
                             "window",
           "halved_step": "a sampling artefact: no minimum inside the stencil at half the step"}
    if m["base"] > 0:
        for c, text in why.items():
            if m[c] <= 0:
                return {**out, "verdict": Verdict.REFUTED, "reason": text}
    if m["base"] < -r:
        return {**out, "verdict": Verdict.REFUTED,
                "reason": "the full equations keep falling beyond the stencil's border"}
    if min(m.values()) > r:
        return {**out, "verdict": Verdict.CONFIRMED,
                "reason": "a minimum inside the stencil in every "
                f"measurement, by at least {min(m.values()):.3g} > resolution {r:.3g}"}
    return {**out, "verdict": Verdict.INCONCLUSIVE, "reason": f"the stencil's margin "
            f"{min(m.values()):.3g} is within the measurement's resolution {r:.3g}"}


def check_window(cf: pd.DataFrame, tau_cap: float, dtau_cap: float) -> dict:
    """The window and step of a stencil's measurements, from its closed-form windows
    (``window_tau_end``, ``window_dtau`` of :func:`closed_form`): the longest window and
    the finest step over its points (so all are measured at one resolution), the step at
    most ``dtau_cap``, the window at most ``tau_cap``. ``ok`` is False (with ``reason``)
    when that cap shortens the window or a point has none (closed form masked there): its
    measurements are then made over what is allowed, but cannot confirm anything."""
    w, d = cf["window_tau_end"].to_numpy(), cf["window_dtau"].to_numpy()
    good = np.isfinite(w) & np.isfinite(d)
    needed = float(np.max(w[good])) if good.any() else np.inf
    dtau = float(min(np.min(d[good]), dtau_cap)) if good.any() else float(dtau_cap)
    out = {"tau_end": float(min(needed, tau_cap)), "dtau": dtau, "needed_tau_end": needed,
           "beats": envelope.BEATS, "samples_per_period": envelope.SAMPLES_PER_PERIOD}
    if not good.all():
        return {**out, "ok": False, "reason": "no measurement window where the closed form "
                "is masked"}
    if needed > tau_cap:
        return {**out, "ok": False, "reason": f"its window ({envelope.BEATS} periods of the "
                f"slowest beat) tau = {needed:.4g} is longer than design.tau_end = {tau_cap:g}"}
    return {**out, "ok": True, "reason": ""}


def confirm(case, tip, entries: list[dict], variant, tau_cap, dtau_cap, rtol, atol,
            threads=None) -> None:
    """Add ``full_equations`` (values, closed-form error, verdict, the window and step
    measured at and the resolution) to each entry, in place (one batch per candidate)."""
    for e in entries:
        obj = e["objective"]
        s1, s2 = stencil(e["k1"], e["k2"], e["search"] == "k1=0")
        win = check_window(closed_form(case, tip, s1, s2, variant), tau_cap, dtau_cap)
        centre = tuple(s // 2 for s in s1.shape)
        log.info("confirming %s minimum at (%.4f, %.4f): %d runs over tau <= %.4g, "
                 "dtau %.3g", obj, e["k1"], e["k2"], s1.size, 2 * win["tau_end"],
                 win["dtau"] / 2)
        num = full_equations(case, tip, s1, s2, variant, win["tau_end"], win["dtau"], rtol,
                             atol, threads)
        vals = {c: t[obj].to_numpy().reshape(s1.shape) for c, t in num.items()}
        judged = judge(vals)
        if not win["ok"]:
            judged = {**judged, "verdict": Verdict.INCONCLUSIVE, "reason": win["reason"]}
        here = {o: float(num["base"][o].to_numpy().reshape(s1.shape)[centre]) for o in OBJECTIVES}
        word, at = verdict(vals["base"])
        e["full_equations"] = {
            "window": {k: v for k, v in win.items() if k not in ("ok", "reason")},
            **here,
            "closed_form_relative_error": {
                o: (e["closed_form"][o] - here[o]) / here[o] if here[o] else np.nan
                for o in OBJECTIVES
            },
            **judged,
            "least_sample": (
                {"k1": float(s1[at]), "k2": float(s2[at]), obj: float(vals["base"][at])}
                if at else None
            ),
            "stencil": {"k1": s1.tolist(), "k2": s2.tolist(), obj: vals["base"].tolist()},
            "checks": {c: {"tau_end": float(win["tau_end"] * CHECKS[c][0]),
                           "dtau": float(win["dtau"] / CHECKS[c][1]), obj: vals[c].tolist()}
                       for c in CHECKS},
            "status": sorted({s for s in num["base"]["status"] if s}),
        }


def design(case: Case, tip: TipFamily, spec: dict, variant: str, integrator: dict,
           threads: int | None = None) -> tuple[dict, pd.DataFrame]:
    """The design search of the module docstring: (result, closed-form grid table).

    ``spec``: k1, k2 ({min, max, n} axes), cut_n (samples of the k1 = 0 line), candidates
    (minima per objective and search to confirm, unflagged ones first), tau_end (the
    longest window a confirmation may integrate; a candidate whose measurement window is
    longer is inconclusive) and dtau (the longest step it may take). ``integrator``: rtol,
    atol. ``result["flatness"][objective][search]`` says where an objective is flat (then
    it lists no minima there); each confirmed-or-not minimum's ``full_equations`` holds the
    window, the step and the resolution it was measured at.
    """
    from dualspin.analysis.sweep import axis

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
    for key in ("tau_end", "dtau"):
        v = spec[key]
        if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v) or v <= 0:
            raise ParameterError(f"design.{key}", f"must be a finite number > 0, got {v!r}")
    grid_df = objective_grid(case, tip, k1_axis, k2_axis, variant)
    cut = k1_axis[0] <= 0.0 <= k1_axis[-1]
    cut_axis = np.linspace(k2_axis[0], k2_axis[-1], n_cut)
    cut_df = closed_form(case, tip, 0.0, cut_axis, variant) if cut else None
    minima, flat = {}, {}
    for obj in OBJECTIVES:
        flat[obj] = {"grid": flatness(grid_df[obj], grid_df[f"{obj}_error"])}
        found = ([] if flat[obj]["grid"]["flat"] else
                 find_minima(case, tip, grid_df, k1_axis, k2_axis, obj, variant))
        if cut:
            flat[obj]["k1=0"] = flatness(cut_df[obj], cut_df[f"{obj}_error"])
            if not flat[obj]["k1=0"]["flat"]:
                found += cut_minima(case, tip, cut_df, cut_axis, obj, variant)
        minima[obj] = found
        log.info("%s: %d local minima%s", obj, len(found), "".join(
            f"; {where} {f['message']}" for where, f in flat[obj].items() if f["flat"]))

    def flagged(m):  # unflagged minima first, each group by closed-form value
        return m["grid_edge"] or m["next_to_rejected"]

    chosen = [e for obj in OBJECTIVES for where in ("grid", "k1=0")
              for e in sorted([m for m in minima[obj] if m["search"] == where],
                              key=flagged)[:cand]]
    confirm(case, tip, chosen, variant, spec["tau_end"], spec["dtau"], integrator["rtol"],
            integrator["atol"], threads)
    best = {obj: _best([m for m in minima[obj] if "full_equations" in m], obj)
            for obj in OBJECTIVES}
    valid = grid_df["flags"] == ""
    result = {
        "case": case.name,
        "tip": {"mass": tip.mass, "density": tip.density, "model": tip.model},
        "case_k": list(case.k),
        "variant": variant,
        "error_variant": _other_variant(variant),
        "objectives": OBJECTIVES,
        "window": {"max_tau_end": float(spec["tau_end"]), "max_dtau": float(spec["dtau"]),
                   "beats": envelope.BEATS,
                   "samples_per_period": envelope.SAMPLES_PER_PERIOD},
        "grid": {"k1": spec["k1"], "k2": spec["k2"], "cut_n": n_cut,
                 "valid_points": int(valid.sum()), "rejected_points": int((~valid).sum()),
                 "rejected_reasons": sorted(set(grid_df.loc[~valid, "flags"]))},
        "flatness": flat,
        "basin_radius": BASIN,
        "stencil_samples": STENCIL,
        "case_closed_form": _at_case(case, variant),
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
    fe = e["full_equations"]
    return {"k1": e["k1"], "k2": e["k2"], "search": e["search"], "inertia": e["inertia"],
            "closed_form": e["closed_form"][objective], "full_equations": fe[objective],
            "verdict": fe["verdict"], "reason": fe["reason"], "window": fe["window"],
            "resolution": fe["resolution"]}


def _at_case(case: Case, variant: str) -> dict:
    """Both closed-form objectives at the case's own tip."""
    from dualspin.analysis.sweep import ShapeGrid, kbm_map

    k1, k2 = case.k
    g = ShapeGrid(np.array([k1]), np.array([k2]), np.array([case.Ix]), np.array([case.Iy]),
                  np.array([case.Iz]), np.array([True]))
    df = kbm_map(case, g, "case", variant)
    peak = _torus_nutation(case, g, variant)
    return {"k1": k1, "k2": k2, "rms_wx": float(df.rms_wx.iloc[0]),
            "peak_nutation_deg": float(peak["peak"][0]),
            "peak_nutation_resolution_deg": float(peak["res"][0]),
            "flags": str(df["flags"].iloc[0])}


def best_case(case: Case, tip: TipFamily, result: dict, objective: str = "rms_wx") -> Case | None:
    """The case with the best design's tip (None when nothing was confirmed or measured)."""
    b = result["best"].get(objective)
    if b is None:
        return None
    return replace(tip.case_at(case, b["k1"], b["k2"]), name=f"{case.name}_best_{objective}")


MINIMA_COLUMNS = ("objective", "search", "k1", "k2", "gamma", "closed_form", "full_equations",
                  "relative_error", "verdict", "tau_end", "dtau", "resolution",
                  "basin_min_rise", "grid_edge", "next_to_rejected")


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
                "tau_end": (fe.get("window") or {}).get("tau_end", np.nan),
                "dtau": (fe.get("window") or {}).get("dtau", np.nan),
                "resolution": fe.get("resolution", np.nan),
                "basin_min_rise": e["basin"]["min_rise"], "grid_edge": e["grid_edge"],
                "next_to_rejected": e["next_to_rejected"],
            })
    return pd.DataFrame(rows, columns=MINIMA_COLUMNS)
