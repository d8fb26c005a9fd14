"""The Basilisk peer comparison: state differences over time and Basilisk's convergence."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from dualspin.output.figures.style import DOUBLE_COLUMN, save, styled

RATE_STYLES = {  # difference column -> (label, Okabe-Ito colour)
    "d_omega_x": (r"$\omega_x$", "#0072B2"),
    "d_omega_y": (r"$\omega_y$", "#D55E00"),
    "d_omega_z": (r"$\omega_z$", "#009E73"),
    "d_omega_s": (r"$\omega_s$", "#CC79A7"),
    "d_alpha_dot": (r"$\dot\alpha$", "#E69F00"),
}
TINY = 1e-18  # floor of the log axis: an exact zero difference is drawn at this level


@styled
def fig_peer(tables: dict[str, pd.DataFrame], summaries: dict[str, dict], out_pdf, out_png):
    """|Basilisk - dualspin| of the rates vs t per case (left panels) and the max rate change
    between successive Basilisk refinements (right). Returns the plotted maxima per case."""
    names = list(tables)
    fig = Figure(figsize=(DOUBLE_COLUMN, 2.2 * len(names)), layout="constrained")
    axes = fig.subplots(len(names), 2, squeeze=False, width_ratios=(2.2, 1))
    info = {}
    for row, name in enumerate(names):
        df, s = tables[name], summaries[name]
        ax, conv = axes[row]
        for col, (label, color) in RATE_STYLES.items():
            ax.semilogy(df["t"], np.maximum(np.abs(df[col]), TINY), color=color, lw=0.8,
                        label=label)
        ax.axhline(s["target"], color="black", ls="--", lw=0.8, label="target")
        ax.set_ylabel(r"|Basilisk $-$ dualspin| [rad/s]")
        ax.set_title(f"{name}: {s['method']} at {s['setting']:g}, verdict {s['verdict']}",
                     fontsize="small")
        rows = [r for r in s["convergence"] if r["max_rate_change"] is not None]
        conv.loglog([r["setting"] for r in rows], [r["max_rate_change"] for r in rows],
                    marker="o", color="black", lw=0.8)
        conv.axhline(s["target"], color="black", ls="--", lw=0.8)
        conv.set_xlabel("RK4 step [s]" if s["method"] == "RK4" else "RKF78 relative tolerance")
        conv.set_ylabel("change [rad/s]")
        conv.invert_xaxis()
        info[name] = {"max_rate_diff": s["max_rate_diff"], "verdict": s["verdict"]}
    axes[-1][0].set_xlabel(r"$t$ [s]")
    axes[0][0].legend(ncol=3, fontsize="x-small", loc="lower right")
    save(fig, out_pdf, out_png)
    return info
