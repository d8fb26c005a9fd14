"""Pointing: the nutation angle theta(tau) and the map of its peak over (k1, k2)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from dualspin.output.figures.style import (
    CUT_COLOR,
    DOUBLE_COLUMN,
    HALO,
    colorbar,
    contour_scale,
    flagged_handle,
    line_style,
    map_axes,
    paper_marker,
    positive_range,
    regular_grid,
    require_columns,
    resonance_curves,
    save,
    select_rows,
    shade_flagged,
    styled,
)
from dualspin.output.solutions import SOLUTIONS


@styled
def fig_pointing(pc_df: pd.DataFrame, nut_df: pd.DataFrame, design_point: dict, out_pdf,
                 out_png, map_df: pd.DataFrame | None = None,
                 tau_max: float | None = None) -> dict:
    """Pointing: nutation angle theta(tau) and the map of its peak over (k1, k2).

    Left, theta from the numerical and the KBM-derived solutions with the rigid-body value.
    Right, peak_nutation_deg for the shape model and variant of ``design_point``
    (:func:`dualspin.analysis.pointing.least_nutation_on_cut`) with the resonance curves
    (from a gamma column of ``nut_df`` or, failing that, of ``map_df``; flagged cells
    hatched) and the design point's minimum along k1 = 0.
    """
    cols = ("tau", "nutation_deg_numerical", "nutation_deg_derived", "nutation_deg_rigid")
    require_columns(pc_df, cols, "pc_df")
    require_columns(nut_df, ("k1", "k2", "shape_model", "variant", "peak_nutation_deg", "flags"),
             "nut_df")
    shape_model, variant = design_point["shape_model"], design_point["variant"]
    minimum = design_point["minimum"]
    d = pc_df.sort_values("tau")
    if tau_max is not None:
        d = d[d["tau"] <= tau_max]
    nut = select_rows(nut_df, "nut_df", shape_model=shape_model, variant=variant)
    has_gamma = "gamma" in nut.columns
    K1, K2, g = regular_grid(
        nut, ("peak_nutation_deg", "flags", *(("gamma",) if has_gamma else ())), "nut_df")
    Z = np.where(g["flags"] == "", g["peak_nutation_deg"], np.nan)
    flagged = (g["flags"] != "") | ~np.isfinite(Z)
    zmin, zmax = positive_range(Z, "nut_df.peak_nutation_deg")


    fig = Figure(figsize=(DOUBLE_COLUMN, 2.9))
    left, right = fig.subplots(1, 2, width_ratios=(1.15, 1.0))
    tau = d["tau"].to_numpy(dtype=float)
    left.plot(tau, d["nutation_deg_numerical"], **line_style("numerical"))
    left.plot(tau, d["nutation_deg_derived"], **line_style("derived"))
    left.plot(tau, d["nutation_deg_rigid"], **line_style("unperturbed", label="rigid body"))
    left.set_xlabel(r"$\tau$")
    left.set_ylabel(r"nutation angle $\theta$ (deg)")
    left.set_xlim(tau[0], tau[-1])
    left.grid(True)
    lo, hi = left.get_ylim()
    left.set_ylim(lo, hi + 0.3 * (hi - lo))  # headroom for the legend
    left.legend(loc="upper center", fontsize=6.5, ncol=3)
    left.set_title("(a) Eq 63 case", loc="left")

    levels, norm = contour_scale(zmin, zmax)
    cf = right.contourf(K1, K2, Z, levels=levels, norm=norm, cmap="viridis", zorder=1)
    handles = [flagged_handle()] if shade_flagged(right, K1, K2, flagged) else []
    if has_gamma:
        handles += resonance_curves(right, K1, K2, g["gamma"])
    elif map_df is not None:
        require_columns(map_df, ("k1", "k2", "shape_model", "gamma"), "map_df")
        gm = select_rows(map_df, "map_df", shape_model=shape_model).drop_duplicates(["k1", "k2"])
        G1, G2, gg = regular_grid(gm, ("gamma",), "map_df")
        handles += resonance_curves(right, G1, G2, gg["gamma"])
        right.set_xlim(K1.min(), K1.max())
        right.set_ylim(K2.min(), K2.max())
    drawn = [h.get_gid() for h in handles if isinstance(h, Line2D)]
    right.axvline(minimum["k1"], color=CUT_COLOR, lw=0.9, zorder=4, path_effects=HALO)
    handles.append(right.plot(
        minimum["k1"], minimum["k2"], marker="o", ms=5, mfc=CUT_COLOR, mec="white", mew=0.8,
        ls="none", zorder=7,
        label=f"min on $k_1 = {minimum['k1']:g}$: $k_2 = {minimum['k2']:.3f}$")[0])
    handles.append(paper_marker(right))
    map_axes(right)
    right.set_title(f"(b) peak $\\theta$, {SOLUTIONS[variant].label}", loc="left")
    right.legend(handles=handles, loc="lower left", fontsize=6, framealpha=0.85, frameon=True,
                 edgecolor="none")
    colorbar(fig, cf, right, r"peak nutation $\theta$ (deg)")
    save(fig, out_pdf, out_png)
    return {"shape_model": shape_model, "variant": variant, "resonances_drawn": drawn}
