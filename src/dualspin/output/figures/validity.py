"""Where the closed form can be trusted: its error against the full equations over (k1, k2)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from dualspin.errors import ParameterError
from dualspin.output.figures.style import (
    APPROXIMATIONS,
    DARK_HALO,
    DOUBLE_COLUMN,
    RESONANCE_COLOR_ON_DARK,
    RESONANCES,
    SINGLE_COLUMN,
    flagged_handle,
    map_axes,
    paper_marker,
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
def fig_validity(num_df: pd.DataFrame, map_df: pd.DataFrame, summary: dict, out_pdf, out_png,
                 variants=APPROXIMATIONS) -> dict:
    """Where the closed form can be trusted: log10 of err_<variant> over (k1, k2).

    err is the relative error of wx_bar against the numerical solution (see the table
    ``num_df``). One panel per variant (small multiples, one colour scale) with the contour
    err = the trust level of ``summary`` (:func:`dualspin.analysis.validation.trust_summary`,
    which also names the shape model), the resonance curves from the gamma column of
    ``map_df`` (a finer grid) and the Eq 63 point; grid points whose numerical run has a
    non-empty status are grey.
    """
    shape_model, trust = summary["shape_model"], float(summary["trust"])
    if not variants:
        raise ParameterError("variants", "need at least one variant")
    bad = [v for v in variants if v not in APPROXIMATIONS]
    if bad:
        raise ParameterError("variants", f"unknown {bad}; choose from {APPROXIMATIONS}")
    cols = [f"err_{v}" for v in variants]
    require_columns(num_df, ("k1", "k2", "shape_model", "status", *cols), "num_df")
    require_columns(map_df, ("k1", "k2", "shape_model", "gamma"), "map_df")
    num = select_rows(num_df, "num_df", shape_model=shape_model)
    K1, K2, g = regular_grid(num, (*cols, "status"), "num_df")
    gm = select_rows(map_df, "map_df", shape_model=shape_model).drop_duplicates(["k1", "k2"])
    G1, G2, gg = regular_grid(gm, ("gamma",), "map_df")
    failed = g["status"] != ""
    logs = {}
    for v, c in zip(variants, cols, strict=True):
        e = np.where(failed, np.nan, g[c])
        with np.errstate(divide="ignore", invalid="ignore"):
            logs[v] = np.where(e > 0, np.log10(e), np.nan)
    allv = np.concatenate([a[np.isfinite(a)] for a in logs.values()])
    if allv.size == 0:
        raise ParameterError("num_df", "no finite positive errors to plot")
    # errors above 10x the amplitude (at the resonance) saturate the colour scale
    vmin, vmax = np.floor(allv.min()), min(np.ceil(allv.max()), 1.0)
    norm = Normalize(vmin, max(vmax, vmin + 1))
    log_trust = float(np.log10(trust))
    dk1, dk2 = np.diff(K1[:, 0]).min() / 2, np.diff(K2[0, :]).min() / 2

    ncol = 2 if len(variants) > 1 else 1
    nrow = -(-len(variants) // ncol)
    fig = Figure(figsize=(DOUBLE_COLUMN if ncol == 2 else SINGLE_COLUMN, 0.7 + 2.6 * nrow))
    axes = fig.subplots(nrow, ncol, sharex=True, sharey=True, squeeze=False)
    handles = {}
    mesh = None
    for ax, v, letter in zip(axes.ravel(), variants, "abcdefgh", strict=False):
        mesh = ax.pcolormesh(K1, K2, logs[v], shading="nearest", cmap="cividis", norm=norm,
                             zorder=1)
        if shade_flagged(ax, K1, K2, failed):
            handles["failed"] = flagged_handle("numerical run failed")
        if np.nanmin(logs[v]) < log_trust < np.nanmax(logs[v]):
            cs = ax.contour(K1, K2, logs[v], levels=[log_trust], colors="white",
                            linewidths=1.1, zorder=4)
            cs.set_path_effects(DARK_HALO)
            handles["trust"] = Line2D([], [], color="white", lw=1.1, path_effects=DARK_HALO,
                                      label=f"err = {trust:g}")
        res = resonance_curves(ax, G1, G2, gg["gamma"], color=RESONANCE_COLOR_ON_DARK)
        handles.update({h.get_gid(): h for h in res})
        handles["paper"] = paper_marker(ax)
        ax.set_title(f"({letter}) {SOLUTIONS[v].label}", loc="left")
        map_axes(ax)
        ax.set_xlim(K1.min() - dk1, K1.max() + dk1)
        ax.set_ylim(K2.min() - dk2, K2.max() + dk2)
    for ax in axes.ravel()[len(variants):]:
        ax.set_visible(False)
    for ax in axes.ravel():
        ax.label_outer()
    cb = fig.colorbar(mesh, ax=axes.ravel().tolist(), shrink=0.8, pad=0.02)
    cb.set_label(r"$\log_{10}$ relative error of $\bar\omega_x$")
    cb.ax.axhline(log_trust, color="white", lw=1.1, path_effects=DARK_HALO)
    fig.legend(handles=list(handles.values()), loc="outside upper center",
               ncol=len(handles), fontsize=6.5)
    save(fig, out_pdf, out_png)
    return {"shape_model": shape_model, "trust": trust, "shaded_failed": int(failed.sum()),
            "resonances_drawn": [k for k in handles if k in {r[1] for r in RESONANCES}]}
