"""Order of accuracy: max error of each solution vs epsilon (log-log), per tau window."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from dualspin.errors import ParameterError
from dualspin.output.figures.style import (
    APPROXIMATIONS,
    BARRED_SYMBOLS,
    DOUBLE_COLUMN,
    MARKERS,
    check_variable,
    line_style,
    require_columns,
    save,
    select_rows,
    styled,
)
from dualspin.output.solutions import SOLUTIONS

WINDOWS = {"fixed": r"fixed window in $\tau$", "inverse_eps": r"window $\propto 1/\epsilon$"}


@styled
def fig_epsilon(eps_df: pd.DataFrame, slopes_df: pd.DataFrame, out_pdf, out_png,
                variable: str = "wx_bar") -> dict:
    """Max error vs epsilon (log-log) per variant, one panel per tau window.

    Slopes come from ``slopes_df`` (shown in the legend); dotted guides of slope 1 and 2 are
    drawn below the data through the largest epsilon.
    """
    check_variable(variable)
    require_columns(eps_df, ("epsilon", "window", "variant", "variable", "max_err"), "eps_df")
    require_columns(slopes_df, ("window", "variant", "variable", "slope"), "slopes_df")
    e = select_rows(eps_df, "eps_df", variable=variable)
    s = slopes_df[slopes_df["variable"] == variable]
    windows = [w for w in WINDOWS if w in set(e["window"])]
    if not windows:
        raise ParameterError("eps_df.window", f"no window of {list(WINDOWS)}")
    slopes: dict = {}
    fig = Figure(figsize=(DOUBLE_COLUMN, 2.7))
    axes = fig.subplots(1, len(windows), sharey=True, squeeze=False)[0]
    for ax, w, letter in zip(axes, windows, "ab", strict=False):
        ew = e[e["window"] == w]
        slopes[w] = {}
        for v in [v for v in APPROXIMATIONS if v in set(ew["variant"])]:
            dv = ew[ew["variant"] == v].sort_values("epsilon")
            sv = s[(s["window"] == w) & (s["variant"] == v)]["slope"]
            slope = float(sv.iloc[0]) if len(sv) else None
            slopes[w][v] = slope
            label = SOLUTIONS[v].label + ("" if slope is None else f", slope {slope:.2f}")
            ax.plot(dv["epsilon"], dv["max_err"], marker=MARKERS[v], ms=3.5,
                    **line_style(v, label=label, lw=1.0))
        lo = ew[ew["max_err"] > 0]
        eps_max = float(lo["epsilon"].max())
        y0 = float(lo.loc[lo["epsilon"] == eps_max, "max_err"].min()) / 3.0
        xs = np.array([float(lo["epsilon"].min()), eps_max])
        for p, label in ((1, r"$\propto\epsilon$"), (2, r"$\propto\epsilon^2$")):
            ax.plot(xs, y0 * (xs / eps_max) ** p, color="0.4", ls=":", lw=0.8, zorder=0)
            ax.annotate(label, (xs[0], y0 * (xs[0] / eps_max) ** p), xytext=(-2, 0),
                        textcoords="offset points", ha="right", va="center", fontsize=6.5,
                        color="0.3")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"$\epsilon$")
        ax.set_title(f"({letter}) {WINDOWS[w]}", loc="left")
        ax.grid(True, which="major")
        ax.legend(loc="lower right", fontsize=6)
        ax.margins(x=0.15)
    sym = BARRED_SYMBOLS[variable][0]
    axes[0].set_ylabel(f"max$_\\tau\\,|{sym} - {sym}" + r"^{\rm num}|$")
    save(fig, out_pdf, out_png)
    return {"variable": variable, "slopes": slopes}
