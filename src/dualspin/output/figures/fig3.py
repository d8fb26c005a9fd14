"""Fig 3: rms of the Omega_x coefficients (Eq 38) over the tip shape (k1, k2) of Eq 61."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.colors import LightSource, LogNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from dualspin.errors import ParameterError
from dualspin.output.figures.style import (
    CUT_COLOR,
    DOUBLE_COLUMN,
    HALO,
    colorbar,
    flagged_handle,
    log_levels,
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

CLIP_MEDIAN_MULTIPLE = 10.0  # fig3 default: the surface is cut at 10 x the median rms
CONTOUR_CLIP_MULTIPLE = 100.0  # Fig 3 contour panel saturates at 100 x the surface cut
SURFACE_MAX_LINES = 64  # fig3 surface: at most this many mesh lines per direction
SURFACE_COLOR = "#9DC3E6"


@styled
def fig3(map_df: pd.DataFrame, shape_model: str, variant: str, out_pdf, out_png,
         clip: float | None = None, elev: float = 28.0, azim: float = -128.0) -> dict:
    """Fig 3: rms of the Omega_x coefficients (Eq 38) over the tip shape (k1, k2) of Eq 61.

    (a) the surface as the paper shows it, cut at ``clip`` (the paper's resonance ridge
    "actually extends much higher than shown"); the default cut is ``CLIP_MEDIAN_MULTIPLE`` x
    the median of the valid values (a percentile would land on the ridge's slow 1/(gamma^2-1)^3
    shoulders and flatten everything else); the line k1 = 0 of Fig 4 is drawn on it.
    (b) filled log-scale contours of the uncut values, the resonances gamma = 1 and
    3 gamma = 1 (contours of the gamma column), the line k1 = 0 and the Eq 63 point; flagged
    cells are grey (hatched where the flag covers an area, e.g. not realisable).
    """
    require_columns(map_df, ("k1", "k2", "shape_model", "variant", "gamma", "rms_wx", "flags"),
                    "map_df")
    sel = select_rows(map_df, "map_df", shape_model=shape_model, variant=variant)
    K1, K2, g = regular_grid(sel, ("rms_wx", "gamma", "flags"), "map_df")
    Z = np.where(g["flags"] == "", g["rms_wx"], np.nan)
    flagged = (g["flags"] != "") | ~np.isfinite(Z)
    zmin, zmax = positive_range(Z, "map_df.rms_wx")
    median = float(np.nanmedian(Z))
    if clip is None:
        clip, clip_rule = min(CLIP_MEDIAN_MULTIPLE * median, zmax), (
            f"{CLIP_MEDIAN_MULTIPLE:g} x median")
    elif not clip > 0:
        raise ParameterError("clip", f"must be > 0, got {clip}")
    else:
        clip, clip_rule = float(clip), "given"
    # the contour panel saturates at CONTOUR_CLIP_MULTIPLE x the surface cut: the resonance
    # ridge rises by many decades and would otherwise flatten the off-resonance structure
    levels = log_levels(zmin, min(zmax, CONTOUR_CLIP_MULTIPLE * clip))

    fig = Figure(figsize=(DOUBLE_COLUMN, 3.2))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d", computed_zorder=False)
    ax2 = fig.add_subplot(1, 2, 2)

    Zc = np.minimum(Z, clip)
    counts = min(K1.shape[0], SURFACE_MAX_LINES), min(K1.shape[1], SURFACE_MAX_LINES)
    ax3.plot_surface(K1.T, K2.T, Zc.T, rcount=counts[1], ccount=counts[0], color=SURFACE_COLOR,
                     edgecolor="0.35", linewidth=0.08, shade=True,
                     lightsource=LightSource(azdeg=225, altdeg=60), zorder=1)
    i0 = int(np.argmin(np.abs(K1[:, 0])))
    ax3.plot(K1[i0, :], K2[i0, :], Zc[i0, :], color=CUT_COLOR, lw=1.1, zorder=10,
             label=f"$k_1 = {K1[i0, 0]:g}$")
    ax3.set_zlim(0.0, clip)
    ax3.set_xlabel("$k_1$", labelpad=-5)
    ax3.set_ylabel("$k_2$", labelpad=-5)
    ax3.set_zlabel(r"rms of $\Omega_x$ coefficients", labelpad=-3)
    ax3.tick_params(axis="both", pad=-3, labelsize=6)
    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis.set_major_locator(MaxNLocator(5))
        axis.pane.set_facecolor("white")
        axis.pane.set_edgecolor("0.6")
    ax3.view_init(elev=elev, azim=azim)
    ax3.set_box_aspect((1, 1, 0.75), zoom=1.05)
    ax3.legend(loc="upper right", fontsize=6.5)
    ax3.set_title(f"(a) cut at {clip:.3g} ({clip_rule})", loc="left")

    cf = ax2.contourf(K1, K2, np.minimum(Z, levels[-1]), levels=levels,
                      norm=LogNorm(levels[0], levels[-1]), cmap="viridis", zorder=1)
    handles = [flagged_handle()] if shade_flagged(ax2, K1, K2, flagged) else []
    handles += resonance_curves(ax2, K1, K2, g["gamma"])
    handles.append(ax2.axvline(K1[i0, 0], color=CUT_COLOR, lw=1.0, zorder=4,
                               path_effects=HALO, label=f"$k_1 = {K1[i0, 0]:g}$ (Fig 4)"))
    handles.append(paper_marker(ax2))
    map_axes(ax2)
    ax2.set_title("(b)", loc="left")
    ax2.legend(handles=handles, loc="lower left", fontsize=6, framealpha=0.85, frameon=True,
               edgecolor="none")
    colorbar(fig, cf, ax2, r"rms of $\Omega_x$ coefficients")
    save(fig, out_pdf, out_png)
    reasons = pd.Series(g["flags"][g["flags"] != ""]).value_counts()
    return {
        "shape_model": shape_model,
        "variant": variant,
        "grid": list(K1.shape),
        "clip": clip,
        "clip_rule": clip_rule,
        "n_clipped": int(np.sum(Z > clip)),
        "rms_min": zmin,
        "rms_max": zmax,
        "rms_median": median,
        "resonances_drawn": [h.get_gid() for h in handles if isinstance(h, Line2D)
                             and h.get_gid()],
        "flags": {str(k): int(v) for k, v in reasons.items()},
    }
