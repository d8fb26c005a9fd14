"""Fig 4: the cut k1 = 0 with its local minima (the paper's k2 = -0.25, Eq 63)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from dualspin.analysis import curves
from dualspin.errors import ParameterError
from dualspin.output.figures.style import (
    CUT_COLOR,
    KBM_VARIANTS,
    LOG_RANGE,
    RESONANCES,
    SINGLE_COLUMN,
    flag_strings,
    line_style,
    positive_range,
    require_columns,
    save,
    select_rows,
    styled,
)
from dualspin.output.solutions import SOLUTIONS


@styled
def fig4(cut_df: pd.DataFrame, minima: dict, shape_model: str, variant: str, out_pdf, out_png,
         others: bool = True, logy: bool | None = None) -> dict:
    """Fig 4: rms of the Omega_x coefficients along k1 = 0 vs k2, with its local minima.

    Every minimum listed in ``minima`` for this shape / variant is marked; the one nearest the
    paper's k2 (``minima["paper"]["k2"]``, -0.25) is annotated with its k2, inertias and gamma;
    the paper's location is a vertical reference line. Crossings of gamma = 1 and 3 gamma = 1
    (from the gamma column) are dotted lines. ``others`` adds the other variants as thin
    lines; ``logy`` None picks a log axis when max / min exceeds ``LOG_RANGE``.
    """
    require_columns(cut_df, ("k1", "k2", "shape_model", "variant", "gamma", "rms_wx", "flags"),
                    "cut_df")
    if not isinstance(minima, dict) or "minima" not in minima or "paper" not in minima:
        raise ParameterError("minima", "must be a dict with keys 'paper' and 'minima'")
    shape_rows = select_rows(cut_df, "cut_df", shape_model=shape_model)
    if not np.allclose(shape_rows["k1"].to_numpy(dtype=float), 0.0, rtol=0.0, atol=1e-12):
        raise ParameterError("cut_df.k1", "the cut must have k1 == 0 on every row")
    paper_k2 = float(minima["paper"]["k2"])

    def curve(v):
        d = select_rows(shape_rows, "cut_df", variant=v).sort_values("k2")
        y = np.where(flag_strings(d) == "", d["rms_wx"].to_numpy(dtype=float), np.nan)
        return d["k2"].to_numpy(dtype=float), y, d["gamma"].to_numpy(dtype=float)

    x, y, gam = curve(variant)
    ymin, ymax = positive_range(y, "cut_df.rms_wx")
    if logy is None:
        logy = ymax / ymin > LOG_RANGE

    fig = Figure(figsize=(SINGLE_COLUMN, 2.9))
    ax = fig.add_subplot()
    ax.plot(x, y, **line_style(variant, lw=1.3, ls="-", zorder=2))
    if others:
        for v in [v for v in KBM_VARIANTS if v != variant and v in set(shape_rows["variant"])]:
            xo, yo, _ = curve(v)
            ax.plot(xo, yo, **line_style(v, lw=0.7, zorder=3))
    if logy:
        ax.set_yscale("log")

    resonance_k2 = {}
    for level, key, label, _ in RESONANCES:
        xs = curves.level_crossings(x, gam, level)
        if xs:
            resonance_k2[key] = xs
        for xr in xs:
            ax.axvline(xr, color="0.45", lw=0.6, ls=":", zorder=1)
            ax.annotate(label, (xr, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -8),
                        textcoords="offset points", fontsize=6, color="0.3")
    ax.axvline(paper_k2, color=CUT_COLOR, lw=0.9, ls="--", zorder=4,
               label=f"paper, $k_2 = {paper_k2:g}$")

    mins = [m for m in minima["minima"]
            if m.get("variant") == variant and m.get("shape") == shape_model]
    nearest = min(mins, key=lambda m: abs(float(m["k2"]) - paper_k2)) if mins else None
    if mins:
        ax.plot([m["k2"] for m in mins], [m["rms"] for m in mins], ls="none", marker="o", ms=4,
                mfc="white", mec=SOLUTIONS[variant].color, mew=0.9, zorder=6,
                label="local minima")
        ix, iy, iz = (float(v) for v in nearest["inertia"])
        text = (f"$k_2 = {float(nearest['k2']):.3f}$\n"
                f"$I_x, I_y, I_z = {ix:.1f}, {iy:.1f}, {iz:.1f}$" + r" kg m$^2$")
        if nearest.get("gamma") is not None:
            text += f"\n$\\gamma = {float(nearest['gamma']):.3f}$"
        left_half = float(nearest["k2"]) < 0.5 * (x.min() + x.max())
        ax.annotate(text, (float(nearest["k2"]), float(nearest["rms"])),
                    xytext=(0.72 if left_half else 0.28, 0.55), textcoords="axes fraction",
                    ha="center", va="bottom", fontsize=6.5,
                    arrowprops={"arrowstyle": "->", "lw": 0.6, "color": "0.2", "shrinkB": 3},
                    bbox={"boxstyle": "round,pad=0.25", "fc": "white", "ec": "0.6", "lw": 0.4},
                    zorder=8)
    ax.set_xlabel("$k_2$ (on $k_1 = 0$)")
    ax.set_ylabel(r"rms of $\Omega_x$ coefficients")
    ax.set_xlim(x.min(), x.max())
    ax.grid(True, which="major")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside upper center", ncol=2, fontsize=6.5)
    save(fig, out_pdf, out_png)
    return {
        "shape_model": shape_model,
        "variant": variant,
        "paper_k2": paper_k2,
        "nearest_minimum": nearest,
        "minima_k2": [float(m["k2"]) for m in mins],
        "logy": bool(logy),
        "resonance_k2": resonance_k2,
    }
