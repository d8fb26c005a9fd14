"""Figs 5-8: one barred variable vs tau for each solution and its error against numerical."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from dualspin.errors import ParameterError
from dualspin.output.figures.style import (
    APPROXIMATIONS,
    BARRED_SYMBOLS,
    SINGLE_COLUMN,
    check_variable,
    line_style,
    require_columns,
    save,
    styled,
)


@styled
def fig5_8(pc_df: pd.DataFrame, variable: str, out_pdf, out_png,
           tau_max: float | None = None, solutions=APPROXIMATIONS) -> dict:
    """Figs 5-8: ``variable`` vs tau for each solution (top) and each minus numerical (bottom).

    Solutions are those of ``solutions`` whose column ``{variable}_{solution}`` is in
    ``pc_df`` (``{variable}_numerical`` is required). For wz_bar (Fig 7) the top panel shows
    wz_bar - b with b the unperturbed value (Eq 24), as the paper's Fig 7 is "centered at that
    unperturbed value". Returns the max abs error of each solution over the plotted window.
    """
    check_variable(variable)
    symbol, number = BARRED_SYMBOLS[variable]
    require_columns(pc_df, ("tau", f"{variable}_numerical"), "pc_df")
    d = pc_df.sort_values("tau")
    if tau_max is not None:
        if not tau_max > d["tau"].iloc[0]:
            raise ParameterError("tau_max", f"must exceed the first tau, got {tau_max}")
        d = d[d["tau"] <= tau_max]
    tau = d["tau"].to_numpy(dtype=float)
    ref = d[f"{variable}_numerical"].to_numpy(dtype=float)
    bad = [s for s in solutions if s not in APPROXIMATIONS]
    if bad:
        raise ParameterError("solutions", f"unknown {bad}; choose from {APPROXIMATIONS}")
    present = [s for s in APPROXIMATIONS if s in solutions and f"{variable}_{s}" in d.columns]
    centre = None
    if variable == "wz_bar":
        require_columns(pc_df, ("wz_bar_unperturbed",), "pc_df")
        centre = float(np.median(d["wz_bar_unperturbed"].to_numpy(dtype=float)))

    fig = Figure(figsize=(SINGLE_COLUMN, 3.7))
    top, bot = fig.subplots(2, 1, sharex=True, height_ratios=(1.7, 1.0))
    shift = 0.0 if centre is None else centre
    top.plot(tau, ref - shift, **line_style("numerical"))
    errors = {}
    for s in present:
        vals = d[f"{variable}_{s}"].to_numpy(dtype=float)
        top.plot(tau, vals - shift, **line_style(s))
        bot.plot(tau, vals - ref, **line_style(s))
        errors[s] = float(np.nanmax(np.abs(vals - ref)))
    bot.axhline(0.0, color="black", lw=0.4, zorder=0)
    if centre is None:
        top.set_ylabel(f"${symbol}$")
    else:
        top.set_ylabel(f"${symbol} - b$")
        top.text(0.99, 0.97, f"$b = {centre:.6g}$", transform=top.transAxes, ha="right",
                 va="top", fontsize=6.5)
    bot.set_ylabel(f"${symbol} - {symbol}" + r"^{\rm num}$")
    bot.set_xlabel(r"$\tau$")
    bot.set_xlim(tau[0], tau[-1])
    for ax in (top, bot):
        ax.grid(True)
    fig.legend(*top.get_legend_handles_labels(), loc="outside upper center", ncol=3,
               fontsize=6.5)
    save(fig, out_pdf, out_png)
    return {"figure": number, "variable": variable, "tau_max": float(tau[-1]),
            "centre": centre, "max_abs_err": errors}
