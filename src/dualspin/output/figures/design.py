"""The design search: the closed-form objectives over (k1, k2) with their judged minima."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from dualspin.output.figures.style import (
    CUT_COLOR,
    DOUBLE_COLUMN,
    HALO,
    RESONANCE_COLOR_ON_DARK,
    colorbar,
    contour_scale,
    flagged_handle,
    map_axes,
    positive_range,
    regular_grid,
    require_columns,
    resonance_curves,
    save,
    shade_flagged,
    styled,
)

VERDICT_MARKERS = {"confirmed": ("o", "white"), "refuted": ("X", "#D55E00"),
                   "inconclusive": ("s", "0.6"), "not checked": (".", "black")}


@styled
def fig_design(grid_df: pd.DataFrame, result: dict, out_pdf, out_png) -> dict:
    """Design search: each objective of the closed form over (k1, k2) with its local minima.

    One panel per objective of ``result["objectives"]`` (log scale when wide), rejected
    points (closed form masked or not realisable) grey and hatched, the resonance curves,
    the line k1 = 0, every local minimum marked by the full-equation verdict (white circle
    confirmed, cross refuted, grey square inconclusive, dot not checked) and the best
    design as a star. Returns the number of minima drawn per objective.
    """
    objectives = list(result["objectives"])
    require_columns(grid_df, ("k1", "k2", "gamma", "flags", *objectives), "grid_df")
    K1, K2, g = regular_grid(grid_df, ("gamma", "flags", *objectives), "grid_df")
    fig = Figure(figsize=(DOUBLE_COLUMN, 3.2))
    axes = fig.subplots(1, len(objectives))
    drawn = {}
    for ax, obj in zip(np.atleast_1d(axes), objectives, strict=True):
        Z = np.where(g["flags"] == "", g[obj], np.nan)
        flagged = (g["flags"] != "") | ~np.isfinite(Z)
        zmin, zmax = positive_range(Z, f"grid_df.{obj}")
        levels, norm = contour_scale(zmin, zmax)
        cf = ax.contourf(K1, K2, Z, levels=levels, norm=norm, cmap="viridis", zorder=1)
        handles = [flagged_handle("rejected")] if shade_flagged(ax, K1, K2, flagged) else []
        handles += resonance_curves(ax, K1, K2, g["gamma"], color=RESONANCE_COLOR_ON_DARK)
        if K1.min() <= 0.0 <= K1.max():
            ax.axvline(0.0, color=CUT_COLOR, lw=0.8, zorder=4, path_effects=HALO)
        seen = set()
        minima = result["minima"].get(obj, [])
        for m in minima:
            word = m.get("full_equations", {}).get("verdict", "not checked")
            marker, face = VERDICT_MARKERS[word]
            h = ax.plot(m["k1"], m["k2"], marker=marker, ms=4.5, mfc=face, mec="black",
                        mew=0.7, ls="none", zorder=7, label=f"minimum, {word}")[0]
            if word not in seen:
                handles.append(h)
                seen.add(word)
        best = result["best"].get(obj)
        if best is not None:
            handles.append(ax.plot(best["k1"], best["k2"], marker="*", ms=10, mfc="#F0E442",
                                   mec="black", mew=0.7, ls="none", zorder=8,
                                   label="best design")[0])
        map_axes(ax)
        ax.set_xlim(K1.min(), K1.max())
        ax.set_ylim(K2.min(), K2.max())
        ax.set_title(result["objectives"][obj], loc="left", fontsize=7)
        ax.legend(handles=handles, loc="lower left", fontsize=5.5, framealpha=0.85,
                  frameon=True, edgecolor="none")
        colorbar(fig, cf, ax, obj.replace("_", " "))
        drawn[obj] = len(minima)
    save(fig, out_pdf, out_png)
    return {"minima_drawn": drawn}
