"""Figures of a robust design (``dualspin design SPEC.yaml``): the feasible region, the Pareto
front and the requirement histograms, drawn from what the search and the confirmation of
:mod:`dualspin.analysis.robust` computed."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from dualspin.output.figures.style import (
    DOUBLE_COLUMN,
    SINGLE_COLUMN,
    require_columns,
    save,
    styled,
)


def _label(name: str) -> str:
    return name.replace("spacecraft.", "").replace("tip.shape.", "tip ")


@styled
def fig_region(table: pd.DataFrame, result: dict, x: str, y: str, out_pdf, out_png) -> dict:
    """The feasible region over two variables (the other variables at the best design's
    values, or their first grid value): feasible candidates filled, each limited
    requirement's confident bound contoured at its limit, the resonance band (masked
    candidates) hatched, the best robust and the nominal optimum marked."""
    require_columns(table, (x, y, "feasible", "valid_fraction", "gamma"), "table")
    d = table
    ref = (result.get("best") or result.get("nominal_best") or {}).get("variables", {})
    for name in result["variables"]:
        if name not in (x, y):
            vals = np.unique(d[name])
            at = ref.get(name, vals[0])
            d = d[np.isclose(d[name], vals[np.argmin(np.abs(vals - at))])]
    xs, ys = np.unique(d[x]), np.unique(d[y])
    grid = d.pivot_table(index=y, columns=x, values="feasible", aggfunc="max").to_numpy()
    fig = Figure(figsize=(SINGLE_COLUMN, 3.0))
    ax = fig.subplots()
    X, Y = np.meshgrid(xs, ys)
    ax.pcolormesh(X, Y, np.where(grid, 1.0, np.nan), cmap="Greens", vmin=0, vmax=1.5,
                  shading="nearest")
    masked = d.pivot_table(index=y, columns=x, values="valid_fraction").to_numpy() < 1.0
    if masked.any():
        ax.contourf(X, Y, masked.astype(float), levels=[0.5, 1.5], colors="none",
                    hatches=["////"])
    drawn = []
    for k, (name, req) in enumerate(result["requirements"].items()):
        col = f"{name}_confident"
        if col not in d:
            continue
        Z = d.pivot_table(index=y, columns=x, values=col).to_numpy()
        Z = np.where(np.isfinite(Z), Z, np.nanmax(np.where(np.isfinite(Z), Z, np.nan),
                                                   initial=req["limit"]) * 2)
        if np.nanmin(Z) < req["limit"] < np.nanmax(Z):
            cs = ax.contour(X, Y, Z, levels=[req["limit"]], colors=f"C{k}", linewidths=1.0)
            ax.clabel(cs, fmt={req["limit"]: name}, fontsize=6)
            drawn.append(name)
    for key, marker, label in (("best", "*", "best robust"), ("nominal_best", "o", "nominal")):
        b = result.get(key)
        if b:
            ax.plot(b["variables"][x], b["variables"][y], marker, color="k", mfc="w" if
                    marker == "o" else "k", ms=8, label=label, ls="none")
    if any(result.get(k) for k in ("best", "nominal_best")):
        ax.legend(fontsize=6, loc="best")
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(y))
    if np.all(xs > 0) and xs[-1] / xs[0] > 20:
        ax.set_xscale("log")
    ax.set_title(f"feasible (green), masked samples (hatched): {result['feasible']} of "
                 f"{result['candidates']}", fontsize=7)
    save(fig, out_pdf, out_png)
    return {"x": x, "y": y, "contours": drawn}


@styled
def fig_pareto(result: dict, out_pdf, out_png) -> dict:
    """The Pareto front of the two objectives (confident bounds), the knee marked."""
    front = result.get("pareto") or []
    a, b = result["objective"] if len(result["objective"]) == 2 else (result["objective"][0],) * 2
    fig = Figure(figsize=(SINGLE_COLUMN, 2.6))
    ax = fig.subplots()
    if front:
        xs = [p["closed_form"][a]["confident"] for p in front]
        ys = [p["closed_form"][b]["confident"] for p in front]
        ax.plot(xs, ys, "o-", ms=3, color="C0", label="Pareto front")
        k = result.get("knee")
        if k:
            ax.plot(k["closed_form"][a]["confident"], k["closed_form"][b]["confident"], "*",
                    color="C3", ms=9, label="knee")
        ax.legend(fontsize=6)
    else:
        ax.text(0.5, 0.5, "no Pareto front (no feasible design or one objective)",
                ha="center", va="center", transform=ax.transAxes, fontsize=7)
    ax.set_xlabel(f"{a} (confident bound)")
    ax.set_ylabel(f"{b} (confident bound)")
    save(fig, out_pdf, out_png)
    return {"points": len(front)}


@styled
def fig_histograms(samples: pd.DataFrame, closed: pd.DataFrame, limit: float | None,
                   out_pdf, out_png, column: str = "pointing") -> dict:
    """Histograms of a measure over the confirmation's tolerance samples of each confirmed
    design: closed form and full equations, with the requirement's limit as a line."""
    require_columns(samples, ("design", column), "samples")
    require_columns(closed, ("design", column), "closed")
    designs = list(dict.fromkeys(samples["design"]))
    fig = Figure(figsize=(DOUBLE_COLUMN if len(designs) > 1 else SINGLE_COLUMN, 2.6))
    axes = np.atleast_1d(fig.subplots(1, max(1, len(designs))))
    for ax, name in zip(axes, designs, strict=False):
        full = samples.loc[samples.design == name, column].to_numpy()
        cf = closed.loc[closed.design == name, column].to_numpy()
        both = np.concatenate([full[np.isfinite(full)], cf[np.isfinite(cf)]])
        if both.size == 0:
            continue
        lo, hi = both.min(), both.max()
        if limit is not None:  # the requirement line inside the axes
            lo, hi = min(lo, limit), max(hi, limit)
        bins = np.linspace(lo, hi if hi > lo else lo + 1e-9, 31)
        ax.hist(cf[np.isfinite(cf)], bins=bins, histtype="step", color="C1", ls="--",
                lw=1.4, label="closed form", zorder=3)  # dashed: visible where they coincide
        ax.hist(full[np.isfinite(full)], bins=bins, histtype="step", color="C0",
                label="full equations")
        if limit is not None:
            ax.axvline(limit, color="k", ls="--", lw=0.8, label="requirement")
        ax.set_title(name, fontsize=7)
        ax.set_xlabel(column)
        ax.legend(fontsize=6)
    axes[0].set_ylabel("samples")
    save(fig, out_pdf, out_png)
    return {"designs": designs}
