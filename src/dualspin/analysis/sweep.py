"""Sweeps over the tip shape (k1, k2) of Eq 61: the KBM map (Figs 3-4) and the numerical map.

The other parameters and the dimensional initial conditions of the base case (Eq 62) are
held fixed; only the tip inertias (and with them gamma and the barred inertias) change.
Chunks are round-robin slices of the flattened task list, so chunk run times balance.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import pandas as pd

from dualspin import kbm
from dualspin.analysis import curves
from dualspin.errors import ParameterError, is_integer
from dualspin.model.parameters import Case
from dualspin.model.scaling import barred, barred_initial
from dualspin.model.shapes import realisable_k, tip_inertia

log = logging.getLogger(__name__)

MAP_COLUMNS = (
    "k1",
    "k2",
    "shape_model",
    "variant",
    "Ix",
    "Iy",
    "Iz",
    "gamma",
    "rms_wx",
    "rms_wy",
    "rms_wz",
    "rms_alpha",
    "flags",
)


def axis(spec: dict, key: str) -> np.ndarray:
    """Grid axis from a config entry {min, max, n}."""
    n = spec["n"]
    if not is_integer(n) or n < 1:
        raise ParameterError(f"{key}.n", f"must be an integer >= 1, got {n!r}")
    if n > 1 and not spec["min"] < spec["max"]:
        raise ParameterError(f"{key}.min", "must be < max")
    if n == 1:
        return np.array([spec["min"]], float)
    ax = np.linspace(spec["min"], spec["max"], n)
    return np.where(np.abs(ax) < 1e-12, 0.0, ax)  # k = 0 exactly, so the k1 = 0 cut exists


@dataclass(frozen=True)
class ShapeGrid:
    """Tip inertias over a (k1, k2) grid for one shape model."""

    k1: np.ndarray
    k2: np.ndarray
    Ix: np.ndarray
    Iy: np.ndarray
    Iz: np.ndarray
    realisable: np.ndarray

    @classmethod
    def build(cls, k1, k2, mass: float, density: float, model: str) -> ShapeGrid:
        k1, k2 = np.broadcast_arrays(np.asarray(k1, float), np.asarray(k2, float))
        ix, iy, iz = tip_inertia(k1, k2, mass, density, model)
        return cls(k1, k2, ix, iy, iz, realisable_k(k1, k2))


def barred_arrays(case: Case, Ix, Iy, Iz) -> dict:
    """Eq 14 for arrays of tip inertias, the rest of ``case`` fixed."""
    bar = barred(case)
    ae = case.A * case.epsilon
    iy = np.asarray(Iy, float) / ae
    with np.errstate(invalid="ignore", divide="ignore"):
        gamma = np.sqrt(bar.K_y / iy)
    return {
        "Ix": np.asarray(Ix, float) / ae,
        "Iy": iy,
        "Iz": np.asarray(Iz, float) / ae,
        "C": np.full(iy.shape, bar.C),
        "gamma": gamma,
        "epsilon": np.full(iy.shape, bar.epsilon),
    }


def kbm_map(case: Case, grid: ShapeGrid, model: str, variant: str) -> pd.DataFrame:
    """The paper's perturbation measure (RMS of the short-term coefficients) over a grid."""
    bar = barred_arrays(case, grid.Ix, grid.Iy, grid.Iz)
    ini = vars(barred_initial(case))
    ok = grid.realisable
    safe = {k: np.where(ok, v, 1.0) for k, v in bar.items()}  # placeholders, masked below
    rms, bits = kbm.map_rms(safe, ini, variant)
    flags = np.where(ok, np.asarray(kbm.reason_text(bits), dtype=object), "not realisable")
    bad = ~ok | (bits != 0)
    df = pd.DataFrame(
        {
            "k1": grid.k1.ravel(),
            "k2": grid.k2.ravel(),
            "shape_model": model,
            "variant": variant,
            "Ix": grid.Ix.ravel(),
            "Iy": grid.Iy.ravel(),
            "Iz": grid.Iz.ravel(),
            "gamma": bar["gamma"].ravel(),
        }
    )
    for key in ("rms_wx", "rms_wy", "rms_wz", "rms_alpha"):
        df[key] = np.where(bad, np.nan, np.broadcast_to(rms[key], bad.shape)).ravel()
    df["flags"] = np.asarray(flags, dtype=str).ravel()
    return df


def map_chunk(case: Case, sweep: dict, i: int, n: int) -> pd.DataFrame:
    """Chunk i of n (1-based) of the KBM map: round-robin over (model, variant, k1 row)."""
    k1 = axis(sweep["k1"], "sweep.k1")
    k2 = axis(sweep["k2"], "sweep.k2")
    tasks = [
        (m, v, j) for m in sweep["shape_models"] for v in sweep["variants"] for j in range(len(k1))
    ]
    frames = []
    mine = tasks[i - 1 :: n]
    for done, (model, variant, j) in enumerate(mine, 1):
        grid = ShapeGrid.build(k1[j], k2, sweep["mass"], sweep["density"], model)
        frames.append(kbm_map(case, grid, model, variant))
        if done % 50 == 0 or done == len(mine):
            log.info("chunk %d/%d: %d of %d rows done", i, n, done, len(mine))
    return pd.concat(frames, ignore_index=True) if frames else empty_map()


def empty_map() -> pd.DataFrame:
    return pd.DataFrame({c: pd.Series(dtype=float) for c in MAP_COLUMNS}).astype(
        {"shape_model": str, "variant": str, "flags": str}
    )


def gather(frames: list[pd.DataFrame]) -> pd.DataFrame:
    """Concatenate chunks into one deterministic, sorted table."""
    df = pd.concat(frames, ignore_index=True)
    keys = [k for k in ("shape_model", "variant", "k1", "k2") if k in df.columns]
    return df.sort_values(keys, ignore_index=True, kind="stable")


def cut(case: Case, sweep: dict) -> pd.DataFrame:
    """Fig 4: the line k1 = 0 on the fine k2 grid, every model and variant."""
    k2 = axis(sweep["cut_k2"], "sweep.cut_k2")
    frames = []
    for model in sweep["shape_models"]:
        grid = ShapeGrid.build(0.0, k2, sweep["mass"], sweep["density"], model)
        for variant in sweep["variants"]:
            frames.append(kbm_map(case, grid, model, variant))
    return gather(frames)


def local_minima(k2: np.ndarray, rms: np.ndarray) -> list[dict]:
    """Interior local minima of rms(k2), refined by a parabola through the three samples."""
    out = []
    for j in curves.local_minima(rms):
        x, y = curves.refine_minimum(k2, rms, j)
        out.append({"k2": x, "rms": y, "index": j})
    return out


def minima_table(case: Case, cut_df: pd.DataFrame, sweep: dict) -> dict:
    """``minimum.json``: every local minimum of rms_wx along k1 = 0, per model and variant."""
    from dualspin.model.shapes import EQ63_ANCHOR

    res = {
        "paper": {"k2": EQ63_ANCHOR["k2"], "inertia": list(EQ63_ANCHOR["inertia"])},
        "minima": [],
    }
    for (model, variant), g in cut_df.groupby(["shape_model", "variant"], sort=True):
        g = g.sort_values("k2")
        for m in local_minima(g.k2.to_numpy(), g.rms_wx.to_numpy()):
            ii = [
                float(v) for v in tip_inertia(0.0, m["k2"], sweep["mass"], sweep["density"], model)
            ]
            bar = barred_arrays(case, *ii)
            res["minima"].append(
                {
                    "variant": variant,
                    "shape": model,
                    "k2": m["k2"],
                    "inertia": ii,
                    "gamma": float(bar["gamma"]),
                    "rms": m["rms"],
                    "distance_to_paper": abs(m["k2"] - EQ63_ANCHOR["k2"]),
                }
            )
    return res


def numerical_map_chunk(
    case: Case,
    sweep: dict,
    spec: dict,
    rtol: float,
    atol: float,
    i: int,
    n: int,
    threads: int = 1,
) -> pd.DataFrame:
    """Chunk i of n of the numerical map: full equations (batched) against each KBM variant.

    Error measure: max over tau in [0, tau_end] of |wx_bar(solution) - wx_bar(numerical)|
    divided by max |wx_bar(numerical)|.
    """
    from dualspin.model import batch
    from dualspin.model.integrate import time_grid
    from dualspin.model.scaling import omega_z_prime

    k1 = axis(spec["k1"], "numerical_map.k1")
    k2 = axis(spec["k2"], "numerical_map.k2")
    K1, K2 = (a.ravel()[i - 1 :: n] for a in np.meshgrid(k1, k2, indexing="ij"))
    model = spec["shape_model"]
    grid = ShapeGrid.build(K1, K2, sweep["mass"], sweep["density"], model)
    tau = time_grid(spec["tau_end"], spec["dtau"], key="numerical_map.tau_end")
    t = tau / omega_z_prime(case)
    cases = [case.with_tip(a, b, c) for a, b, c in zip(grid.Ix, grid.Iy, grid.Iz, strict=True)]
    ok = grid.realisable
    run = [c for c, good in zip(cases, ok, strict=True) if good]
    log.info("chunk %d/%d: integrating %d trajectories", i, n, len(run))
    status = np.where(ok, "", "not realisable").astype(object)
    wx_num = np.full((len(cases), len(tau)), np.nan)
    if run:
        y, st = batch.integrate_batch(
            batch.params_from_cases(run),
            batch.y0_from_cases(run),
            t,
            rtol=rtol,
            atol=atol,
            return_status=True,
            threads=threads,
        )
        idx = np.flatnonzero(ok)
        # omega_z' does not depend on the tip: one Eq 14 scale serves every trajectory
        wx_num[idx] = y[:, 0, :] / (omega_z_prime(case) * case.epsilon)
        for j in np.flatnonzero(st):
            status[idx[j]] = f"integration failed (status {int(st[j])})"
    bar = barred_arrays(
        case, np.where(ok, grid.Ix, 1.0), np.where(ok, grid.Iy, 1.0), np.where(ok, grid.Iz, 1.0)
    )
    ini = vars(barred_initial(case))
    amp = np.nanmax(np.abs(wx_num), axis=1)
    df = pd.DataFrame(
        {
            "k1": K1,
            "k2": K2,
            "shape_model": model,
            "Ix": grid.Ix,
            "Iy": grid.Iy,
            "Iz": grid.Iz,
            "gamma": bar["gamma"],
        }
    )
    for variant in kbm.VARIANTS:
        sol = kbm.solve(bar, ini, variant)
        wx = np.asarray(sol.evaluate(tau)["wx_bar"])
        err = np.max(np.abs(wx - wx_num), axis=1) / amp
        df[f"err_{variant}"] = np.where(np.asarray(sol.mask) | ~ok, np.nan, err)
        if variant == "derived":
            wx0 = np.asarray(sol.unperturbed(tau)["wx_bar"])
            df["err_unperturbed"] = np.where(ok, np.max(np.abs(wx0 - wx_num), axis=1) / amp, np.nan)
            reason = np.asarray(sol.reason, dtype=object)
            status = np.where((status == "") & np.asarray(sol.mask), reason, status)
    df["status"] = status.astype(str)
    log.info("chunk %d/%d done", i, n)
    return df


def peak_nutation(case: Case, grid: ShapeGrid, variant: str, tau) -> tuple:
    """Peak nutation angle [deg] over ``tau`` from the KBM series at every tip of ``grid``.

    H in platform axes follows from the barred rates and alpha, alpha' (Eq 14 back to SI, the
    rotor's inertial momentum constant by Eq 20), so no integration is needed. Returns the
    peak (NaN where the tip is not realisable or the solution is singular), the Eq 14 arrays
    and the KBM solution; shapes are those of the grid.
    """
    from dualspin.analysis.pointing import nutation_angle
    from dualspin.model import eom
    from dualspin.model.scaling import omega_z_prime

    ini = vars(barred_initial(case))
    wzp, eps = omega_z_prime(case), case.epsilon
    ok = grid.realisable
    ix, iy, iz = (np.where(ok, v, 1.0) for v in (grid.Ix, grid.Iy, grid.Iz))
    bar = barred_arrays(case, ix, iy, iz)
    sol = kbm.solve(bar, ini, variant)
    ev = sol.evaluate(tau)
    wz = ev["wz_bar"] * wzp * eps
    state = np.stack(
        [
            ev["wx_bar"] * wzp * eps,
            ev["wy_bar"] * wzp * eps,
            wz,
            case.A * wzp / case.I_r - wz,
            ev["alpha_bar"],
            ev["alpha_p_bar"] * wzp,
        ]
    )
    p = eom.Params(
        case.A, case.C, case.I_r, case.K_y, ix[..., None], iy[..., None], iz[..., None], 0.0
    )
    peak = np.degrees(np.max(nutation_angle(eom.angular_momentum(state, p)), axis=-1))
    bad = ~ok | np.asarray(sol.mask)
    return np.where(bad, np.nan, peak), bar, sol


def nutation_map(case: Case, sweep: dict, model: str, tau_end: float, dtau: float) -> pd.DataFrame:
    """Peak nutation angle over tau in [0, tau_end] from the KBM series, over (k1, k2)."""
    from dualspin.model.integrate import time_grid

    k1 = axis(sweep["k1"], "sweep.k1")
    k2 = axis(sweep["k2"], "sweep.k2")
    tau = time_grid(tau_end, dtau, key="pointing.map_tau_end")
    frames = []
    for variant in sweep["variants"]:
        for k1j in k1:
            grid = ShapeGrid.build(k1j, k2, sweep["mass"], sweep["density"], model)
            peak, bar, sol = peak_nutation(case, grid, variant, tau)
            reason = np.asarray(sol.reason, dtype=object)
            flags = np.where(grid.realisable, reason, "not realisable")
            frames.append(
                pd.DataFrame(
                    {
                        "k1": grid.k1,
                        "k2": grid.k2,
                        "shape_model": model,
                        "variant": variant,
                        "Ix": grid.Ix,
                        "Iy": grid.Iy,
                        "Iz": grid.Iz,
                        "gamma": bar["gamma"],
                        "peak_nutation_deg": peak,
                        "flags": np.asarray(flags, dtype=str),
                    }
                )
            )
        log.info("nutation map: variant %s done", variant)
    return gather(frames)


def random_cases(
    base: Case,
    n: int,
    model: str = "box",
    mass: float = 20.0,
    density: float = 100.0,
    seed: int = 1993,
    max_draws: int = 10_000,
) -> list[Case]:
    """``base`` with n random tip shapes (|k1|, |k2| < 0.9, Eq 61) and random initial rates.

    Draws that are not a valid spacecraft (a tip inertia not below A or C) are skipped, at
    most ``max_draws`` in all (:class:`ParameterError` naming ``base`` when too few are valid).
    """
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(max_draws):
        if len(out) == n:
            break
        ix, iy, iz = (
            float(v) for v in tip_inertia(*rng.uniform(-0.9, 0.9, 2), mass, density, model)
        )
        d = base.to_dict()
        d["tip"] = {"inertia": [ix, iy, iz]}
        d["initial"] = {
            "omega": [rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15), rng.uniform(0.05, 0.3)],
            "omega_s": rng.uniform(30.0, 80.0),
            "alpha": rng.uniform(-0.15, 0.15),
            "alpha_dot": rng.uniform(-0.3, 0.3),
        }
        try:
            out.append(Case.from_dict(d, name=f"random{len(out)}"))
        except ParameterError:
            continue
    if len(out) < n:
        raise ParameterError(
            "base", f"only {len(out)} of {max_draws} random tips give a valid spacecraft, {n} asked"
        )
    return out


def nearest_minimum(minimum: dict, shape: str, variant: str) -> dict | None:
    """The local minimum of a cut's minima table nearest the paper's k2.

    Parameters
    ----------
    minimum : dict
        The minima table (``results/sweep/minimum.json``: ``paper.k2`` and ``minima``, each
        with ``shape``, ``variant`` and ``k2``).
    shape, variant : str
        Tip shape model and KBM variant of the minima looked at.

    Returns
    -------
    dict or None
        That minimum's record; None when the cut has none for this shape and variant.
    """
    ms = [m for m in minimum["minima"] if m["shape"] == shape and m["variant"] == variant]
    target = minimum["paper"]["k2"]
    return min(ms, key=lambda m: abs(m["k2"] - target)) if ms else None
