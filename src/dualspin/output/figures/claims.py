"""The claims at a glance: one row per claim, the paper's value against the reproduced one.

Drawn from the claims table ``results/claims.json`` (rule ``claims``,
:func:`dualspin.output.report.claims_table`); nothing is recomputed here. Each row has its
own x axis in the claim's own quantity: the band of reproduced values the claim's check
counts as agreement (shaded; an open end runs to the axis edge), the paper's value (open
black diamond) and the reproduced value (marker shape and colour by verdict). The verdict's
symbol and word are written at the right of the row, so the figure reads without colour.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from dualspin.errors import ParameterError
from dualspin.output.badges import BADGES
from dualspin.output.figures.style import DOUBLE_COLUMN, save, styled
from dualspin.verdict import CLAIM_VERDICTS, Verdict

ROW_HEIGHT = 0.42  # in, one claim
MARKERS = {Verdict.REPRODUCED: "o", Verdict.DIFFERS: "X", Verdict.NOT_REPRODUCIBLE: "s",
           Verdict.INCONCLUSIVE: "d"}
COLUMNS = ("key", "label", "quantity", "paper", "reproduced", "band", "verdict")
PAD = 0.15  # share of the data range added on each side of a row's x axis


def _finite(x) -> bool:
    return x is not None and math.isfinite(float(x))


def row_limits(values) -> tuple[float, float]:
    """An x range holding every finite value, padded by :data:`PAD` of their range (a single
    value: ±10 % of it, or ±1 at zero)."""
    lo, hi = min(values), max(values)
    pad = PAD * (hi - lo) if hi > lo else (0.1 * abs(lo) if lo else 1.0)
    return lo - pad, hi + pad


@styled
def fig_claims(rows, out_pdf, out_png) -> dict:
    """Draw the claims at a glance.

    Parameters
    ----------
    rows : list of dict
        The claims table, one record per claim with at least ``key``, ``label`` (the Eq /
        Fig it concerns), ``quantity`` (what the numbers are, with unit), ``paper`` and
        ``reproduced`` (numbers or None), ``band`` ([low, high] of agreeing reproduced
        values, either end None for open, or None for a check without a numeric band) and
        ``verdict`` (a claim verdict word).
    out_pdf, out_png : path-like
        Where the figure is written.

    Returns
    -------
    dict
        ``rows``: how many claims were drawn; ``keys``: their keys in order; ``verdicts``:
        the number of rows per verdict.
    """
    if not rows:
        raise ParameterError("rows", "no claim to draw")
    for r in rows:
        missing = [c for c in COLUMNS if c not in r]
        if missing:
            raise ParameterError("rows", f"claim {r.get('key')!r} has no {', '.join(missing)}")
    top, bottom = 0.6, 0.1  # in: the legend, the last row's tick labels
    height = top + bottom + ROW_HEIGHT * len(rows)
    fig = Figure(figsize=(DOUBLE_COLUMN, height), layout="none")
    axes = np.atleast_1d(fig.subplots(len(rows), 1, gridspec_kw={"hspace": 0.0}))
    fig.subplots_adjust(left=0.30, right=0.80, top=1 - top / height, bottom=bottom / height)
    for ax, row in zip(axes, rows, strict=True):
        verdict = Verdict(row["verdict"])
        colour = BADGES[verdict].colour
        band = row["band"] or [None, None]
        finite = [float(x) for x in (row["paper"], row["reproduced"], *band) if _finite(x)]
        lo, hi = row_limits(finite) if finite else (0.0, 1.0)
        ax.set_xlim(lo, hi)
        ax.set_ylim(-1.3, 1.0)  # the row's line at 0, its tick labels below
        ax.spines["bottom"].set_position(("data", 0.0))
        if row["band"] is not None:
            b0 = lo if not _finite(band[0]) else float(band[0])
            b1 = hi if not _finite(band[1]) else float(band[1])
            if b1 <= b0:  # a zero-width band (an exact count) still shows
                b0, b1 = b0 - 0.01 * (hi - lo), b1 + 0.01 * (hi - lo)
            ax.fill_between([b0, b1], -0.45, 0.45, color=colour, alpha=0.25, lw=0, zorder=1)
        if _finite(row["paper"]):
            ax.plot(float(row["paper"]), 0, marker="D", ms=5, mfc="white", mec="black",
                    mew=0.8, ls="none", zorder=4, clip_on=False)
        if _finite(row["reproduced"]):
            ax.plot(float(row["reproduced"]), 0, marker=MARKERS.get(verdict, "o"), ms=6,
                    mfc=colour, mec="black", mew=0.6, ls="none", zorder=5, clip_on=False)
        else:
            ax.text(0.5, 0.75, "no reproduced value", transform=ax.transAxes, ha="center",
                    va="center", fontsize=6, style="italic")
        ax.set_yticks([])
        for side in ("left", "right", "top"):
            ax.spines[side].set_visible(False)
        ax.tick_params(axis="x", direction="out", top=False, labelsize=5.5, length=2, pad=1)
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.xaxis.get_offset_text().set_fontsize(5.5)
        ax.text(-0.03, 0.68, row["label"], transform=ax.transAxes, ha="right", va="center",
                fontsize=6.5, weight="bold")
        ax.text(-0.03, 0.3, row["quantity"], transform=ax.transAxes, ha="right",
                va="center", fontsize=5.5, color="0.3")
        ax.text(1.03, 0.565, f"{BADGES[verdict].symbol} {verdict}", transform=ax.transAxes,
                ha="left", va="center", fontsize=7, color=colour, weight="bold",
                family="DejaVu Sans")  # the text font has no ✓ ✗ ⊘
    handles = [Line2D([], [], marker="D", ms=5, mfc="white", mec="black", ls="none",
                      label="paper"),
               Patch(color="0.6", alpha=0.4, label="agreement band"),
               *(Line2D([], [], marker=MARKERS[v], ms=5, mfc=BADGES[v].colour, mec="black",
                        ls="none", label=str(v)) for v in CLAIM_VERDICTS)]
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), fontsize=6,
               frameon=False, bbox_to_anchor=(0.5, 1.0))
    save(fig, out_pdf, out_png)
    words = [str(Verdict(r["verdict"])) for r in rows]
    return {"rows": len(rows), "keys": [r["key"] for r in rows],
            "verdicts": {str(v): words.count(str(v)) for v in CLAIM_VERDICTS}}
