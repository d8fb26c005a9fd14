"""Figures 3-8 of Stabb & Schlack (1993) and the reproduction's extra figures, from tidy tables.

Every function reads tables produced elsewhere (no physics beyond trivial reductions: a
pivot onto the (k1, k2) grid, a max, an argmin, a level crossing), draws one figure in the
package style ``styles/paper.mplstyle`` and writes it twice, as vector PDF and as PNG. It
returns a small dict of what it located or annotated, for the report.

* :func:`fig3`: rms of the Omega_x coefficients over the tip shape (k1, k2) of Eq 61.
* :func:`fig4`: the cut k1 = 0 with its local minima (the paper's k2 = -0.25, Eq 63).
* :func:`fig_validity`: where the closed form agrees with the numerical solution.
* :func:`fig5_8`: Figs 5-8, one barred variable vs tau and the errors of each solution.
* :func:`fig_epsilon`: max error vs epsilon (order of accuracy).
* :func:`fig_pointing`: nutation angle vs tau and the peak-nutation map.

Solutions have one look in every figure and recording (:mod:`dualspin.output.solutions`):
numerical black solid, KBM derived / printed / improved in Okabe-Ito blue / vermillion /
bluish green, unperturbed grey dashed. Figures are built with
:class:`matplotlib.figure.Figure` (no pyplot state); PNG is rendered by Agg. Output bytes
are reproducible: dates and software tags are dropped through ``metadata``, and each file
is written to a temporary file beside it and renamed, so an interrupted run leaves no
half-written figure.
"""

from __future__ import annotations

import functools
import importlib.resources
from pathlib import Path

import numpy as np
import pandas as pd

from dualspin.analysis import curves
from dualspin.errors import ParameterError, missing_extra
from dualspin.io import atomic_path
from dualspin.output.solutions import SOLUTIONS

try:
    import matplotlib.style
    from matplotlib import patheffects
    from matplotlib.colors import LightSource, LogNorm, Normalize
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.ticker import LogFormatterSciNotation, LogLocator, MaxNLocator, NullLocator
except ModuleNotFoundError as exc:
    raise missing_extra(exc, "plots") from None

STYLE = importlib.resources.files("dualspin.output") / "styles" / "paper.mplstyle"
METADATA = {
    "png": {"Software": None},
    "pdf": {"CreationDate": None, "Producer": None},
}
SINGLE_COLUMN = 3.5  # in
DOUBLE_COLUMN = 7.1  # in

LINES = {  # solution -> line style, width, drawing order (colour and label: SOLUTIONS)
    "numerical": {"ls": "-", "lw": 1.8, "zorder": 2},
    "derived": {"ls": "-", "lw": 0.9, "zorder": 5},
    "printed": {"ls": "-.", "lw": 0.9, "zorder": 3},
    "improved": {"ls": (0, (5, 1.5)), "lw": 0.9, "zorder": 4},
    "unperturbed": {"ls": (0, (2.5, 1.5)), "lw": 0.8, "zorder": 1},
}
KBM_VARIANTS = ("derived", "printed", "improved")
APPROXIMATIONS = (*KBM_VARIANTS, "unperturbed")
MARKERS = {"derived": "o", "printed": "s", "improved": "^", "unperturbed": "D"}

BARRED_SYMBOLS = {  # barred variable -> (symbol, paper figure number)
    "wx_bar": (r"\bar\omega_x", 5),
    "wy_bar": (r"\bar\omega_y", 6),
    "wz_bar": (r"\bar\omega_z", 7),
    "alpha_bar": (r"\bar\alpha", 8),
}
RESONANCES = (  # gamma level, key, label, line style: KBM denominators gamma^2 - 1, 9 gamma^2 - 1
    (1.0, "gamma=1", r"$\gamma = 1$", "-"),
    (1.0 / 3.0, "3gamma=1", r"$3\gamma = 1$", "--"),
)
WINDOWS = {"fixed": r"fixed window in $\tau$", "inverse_eps": r"window $\propto 1/\epsilon$"}
PAPER_POINT = {"k1": 0.0, "k2": -0.25}  # Eq 63, the paper's local minimum of Fig 4
CLIP_MEDIAN_MULTIPLE = 10.0  # fig3 default: the surface is cut at 10 x the median rms
CONTOUR_CLIP_MULTIPLE = 100.0  # Fig 3 contour panel saturates at 100 x the surface cut
LOG_RANGE = 50.0  # use a log scale when max / min of a positive quantity exceeds this
SURFACE_MAX_LINES = 64  # fig3 surface: at most this many mesh lines per direction
SURFACE_COLOR = "#9DC3E6"
CUT_COLOR = "#CC79A7"  # the line k1 = 0 and the paper's k2 (Okabe-Ito reddish purple)
RESONANCE_COLOR_ON_DARK = "#E69F00"  # resonance curves over the dark cividis maps
FLAGGED_COLOR = "0.88"
FLAGGED_HATCH = "////"
_HALO = [patheffects.withStroke(linewidth=2.2, foreground="white")]
_DARK_HALO = [patheffects.withStroke(linewidth=2.0, foreground="black")]


# -- plumbing ----------------------------------------------------------------------------
def _styled(func):
    """Run ``func`` inside the package style (rcParams restored afterwards)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with matplotlib.style.context(STYLE):
            return func(*args, **kwargs)

    return wrapper


def _save(fig: Figure, out_pdf, out_png) -> None:
    """Write ``fig`` as PDF and PNG, each atomically, with reproducible bytes."""
    targets = []
    for path, fmt, key in ((out_pdf, "pdf", "out_pdf"), (out_png, "png", "out_png")):
        path = Path(path)
        if path.suffix.lower() != f".{fmt}":
            raise ParameterError(key, f"{path.name}: suffix must be .{fmt}")
        targets.append((path, fmt))
    for path, fmt in targets:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, metadata=METADATA[fmt])


def _require(df: pd.DataFrame, columns, key: str) -> None:
    if not isinstance(df, pd.DataFrame):
        raise ParameterError(key, f"must be a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ParameterError(f"{key}.{missing[0]}", f"missing column (have {list(df.columns)})")


def _select(df: pd.DataFrame, key: str, **equal) -> pd.DataFrame:
    """Rows of ``df`` whose columns equal the given values; an empty selection is an error."""
    mask = np.ones(len(df), dtype=bool)
    for col, value in equal.items():
        mask &= (df[col] == value).to_numpy()
    if not mask.any():
        have = {col: sorted(map(str, df[col].unique())) for col in equal}
        raise ParameterError(key, f"no rows with {equal} (available: {have})")
    return df[mask]


def _flag_strings(df: pd.DataFrame, column: str = "flags") -> np.ndarray:
    """The flag strings ('' = valid, else the reason); a missing flag is an error."""
    missing = int(df[column].isna().sum())
    if missing:
        raise ParameterError(column, f"{missing} missing values: '' marks a valid point")
    return df[column].astype(str).to_numpy()


def _check_variable(variable: str) -> None:
    if variable not in BARRED_SYMBOLS:
        raise ParameterError("variable",
                             f"unknown {variable!r}; choose from {list(BARRED_SYMBOLS)}")


def _grid(df: pd.DataFrame, columns, key: str):
    """Pivot a regular (k1, k2) table: K1, K2 and one 2-D array per column, indexed [i_k1, i_k2]."""
    if df.duplicated(["k1", "k2"]).any():
        raise ParameterError(key, "duplicate (k1, k2) rows: select one shape_model / variant")
    k1 = np.unique(df["k1"].to_numpy(dtype=float))
    k2 = np.unique(df["k2"].to_numpy(dtype=float))
    if len(df) != k1.size * k2.size or k1.size < 2 or k2.size < 2:
        raise ParameterError(
            key, f"not a full regular (k1, k2) grid: {len(df)} rows, {k1.size} x {k2.size} values"
        )
    d = df.sort_values(["k1", "k2"])
    shape = (k1.size, k2.size)
    K1, K2 = np.meshgrid(k1, k2, indexing="ij")
    out = {}
    for col in columns:
        out[col] = (_flag_strings(d, col) if col in ("flags", "status")
                    else d[col].to_numpy(dtype=float)).reshape(shape)
    return K1, K2, out


def _positive_range(values, key: str) -> tuple[float, float]:
    """(min, max) of the finite positive values; none at all is an error."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v) & (v > 0)]
    if v.size == 0:
        raise ParameterError(key, "no finite positive values to plot (all flagged or NaN?)")
    return float(v.min()), float(v.max())


def _log_levels(vmin: float, vmax: float) -> np.ndarray:
    """Contour levels on whole decades spanning [vmin, vmax], about 32 in all (4 to 12 a decade)."""
    lo, hi = np.floor(np.log10(vmin)), np.ceil(np.log10(vmax))
    decades = max(int(hi - lo), 1)
    per_decade = min(max(4, -(-32 // decades)), 12)
    return np.logspace(lo, lo + decades, decades * per_decade + 1)


def _contour_scale(zmin: float, zmax: float):
    """(levels, norm) of a filled contour of a positive quantity: log decades when it spans
    more than LOG_RANGE, else 20 linear bands."""
    if zmax / zmin > LOG_RANGE:
        levels = _log_levels(zmin, zmax)
        return levels, LogNorm(levels[0], levels[-1])
    return np.linspace(zmin, zmax, 21), Normalize(zmin, zmax)


def _colorbar(fig: Figure, mappable, ax, label: str) -> None:
    """Colour bar beside ``ax``; a log scale gets ticks on whole decades."""
    log = isinstance(mappable.norm, LogNorm)
    cb = fig.colorbar(mappable, ax=ax, shrink=0.92, pad=0.02,
                      ticks=LogLocator(numticks=12) if log else None)
    if log:
        cb.ax.yaxis.set_major_formatter(LogFormatterSciNotation())
        cb.ax.yaxis.set_minor_locator(NullLocator())
    cb.set_label(label)
    cb.ax.tick_params(labelsize=6.5)


def _style_kw(name: str, **over) -> dict:
    kw = {"color": SOLUTIONS[name].color, "label": SOLUTIONS[name].label, **LINES[name]}
    kw.update(over)
    return kw


def _shade_flagged(ax, K1, K2, flagged: np.ndarray) -> bool:
    """Grey hatching over flagged grid cells (not realisable, resonance, failed run)."""
    if not flagged.any():
        return False
    ax.contourf(K1, K2, flagged.astype(float), levels=[0.5, 1.5], colors=[FLAGGED_COLOR],
                hatches=[FLAGGED_HATCH], zorder=1.5)
    return True


def _resonance_curves(ax, K1, K2, G, color="black") -> list:
    """Contours gamma = 1 and 3 gamma = 1 of the gamma grid; legend handles of the drawn ones."""
    handles = []
    finite = G[np.isfinite(G)]
    for level, key, label, ls in RESONANCES:
        if finite.size == 0 or not finite.min() < level < finite.max():
            continue
        ax.contour(K1, K2, G, levels=[level], colors=color, linewidths=1.0, linestyles=ls,
                   zorder=3)
        handles.append(Line2D([], [], color=color, lw=1.0, ls=ls, label=label, gid=key))
    return handles


def _flagged_handle(label: str = "flagged") -> Patch:
    return Patch(facecolor=FLAGGED_COLOR, hatch=FLAGGED_HATCH, edgecolor="0.35", lw=0.4,
                 label=label)


def _map_axes(ax) -> None:
    """A (k1, k2) map: k1 across, k2 up, equal scales; NaN cells show the flagged grey."""
    ax.set_facecolor(FLAGGED_COLOR)
    ax.set_xlabel("$k_1$")
    ax.set_ylabel("$k_2$")
    ax.set_aspect("equal", adjustable="box")


def _paper_marker(ax) -> Line2D:
    """The Eq 63 point (k1, k2) = (0, -0.25) as a white star; returns its legend handle."""
    return ax.plot(PAPER_POINT["k1"], PAPER_POINT["k2"], marker="*", ms=7, mfc="white",
                   mec="black", mew=0.6, ls="none", zorder=6,
                   label=r"paper: $(k_1, k_2) = (0, -0.25)$")[0]


# -- Fig 3 --------------------------------------------------------------------------------
@_styled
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
    _require(map_df, ("k1", "k2", "shape_model", "variant", "gamma", "rms_wx", "flags"), "map_df")
    sel = _select(map_df, "map_df", shape_model=shape_model, variant=variant)
    K1, K2, g = _grid(sel, ("rms_wx", "gamma", "flags"), "map_df")
    Z = np.where(g["flags"] == "", g["rms_wx"], np.nan)
    flagged = (g["flags"] != "") | ~np.isfinite(Z)
    zmin, zmax = _positive_range(Z, "map_df.rms_wx")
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
    levels = _log_levels(zmin, min(zmax, CONTOUR_CLIP_MULTIPLE * clip))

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
    handles = [_flagged_handle()] if _shade_flagged(ax2, K1, K2, flagged) else []
    handles += _resonance_curves(ax2, K1, K2, g["gamma"])
    handles.append(ax2.axvline(K1[i0, 0], color=CUT_COLOR, lw=1.0, zorder=4,
                               path_effects=_HALO, label=f"$k_1 = {K1[i0, 0]:g}$ (Fig 4)"))
    handles.append(_paper_marker(ax2))
    _map_axes(ax2)
    ax2.set_title("(b)", loc="left")
    ax2.legend(handles=handles, loc="lower left", fontsize=6, framealpha=0.85, frameon=True,
               edgecolor="none")
    _colorbar(fig, cf, ax2, r"rms of $\Omega_x$ coefficients")
    _save(fig, out_pdf, out_png)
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


# -- Fig 4 --------------------------------------------------------------------------------
@_styled
def fig4(cut_df: pd.DataFrame, minima: dict, shape_model: str, variant: str, out_pdf, out_png,
         others: bool = True, logy: bool | None = None) -> dict:
    """Fig 4: rms of the Omega_x coefficients along k1 = 0 vs k2, with its local minima.

    Every minimum listed in ``minima`` for this shape / variant is marked; the one nearest the
    paper's k2 (``minima["paper"]["k2"]``, -0.25) is annotated with its k2, inertias and gamma;
    the paper's location is a vertical reference line. Crossings of gamma = 1 and 3 gamma = 1
    (from the gamma column) are dotted lines. ``others`` adds the other variants as thin
    lines; ``logy`` None picks a log axis when max / min exceeds ``LOG_RANGE``.
    """
    _require(cut_df, ("k1", "k2", "shape_model", "variant", "gamma", "rms_wx", "flags"), "cut_df")
    if not isinstance(minima, dict) or "minima" not in minima or "paper" not in minima:
        raise ParameterError("minima", "must be a dict with keys 'paper' and 'minima'")
    shape_rows = _select(cut_df, "cut_df", shape_model=shape_model)
    if not np.allclose(shape_rows["k1"].to_numpy(dtype=float), 0.0, rtol=0.0, atol=1e-12):
        raise ParameterError("cut_df.k1", "the cut must have k1 == 0 on every row")
    paper_k2 = float(minima["paper"]["k2"])

    def curve(v):
        d = _select(shape_rows, "cut_df", variant=v).sort_values("k2")
        y = np.where(_flag_strings(d) == "", d["rms_wx"].to_numpy(dtype=float), np.nan)
        return d["k2"].to_numpy(dtype=float), y, d["gamma"].to_numpy(dtype=float)

    x, y, gam = curve(variant)
    ymin, ymax = _positive_range(y, "cut_df.rms_wx")
    if logy is None:
        logy = ymax / ymin > LOG_RANGE

    fig = Figure(figsize=(SINGLE_COLUMN, 2.9))
    ax = fig.add_subplot()
    ax.plot(x, y, **_style_kw(variant, lw=1.3, ls="-", zorder=2))
    if others:
        for v in [v for v in KBM_VARIANTS if v != variant and v in set(shape_rows["variant"])]:
            xo, yo, _ = curve(v)
            ax.plot(xo, yo, **_style_kw(v, lw=0.7, zorder=3))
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
    _save(fig, out_pdf, out_png)
    return {
        "shape_model": shape_model,
        "variant": variant,
        "paper_k2": paper_k2,
        "nearest_minimum": nearest,
        "minima_k2": [float(m["k2"]) for m in mins],
        "logy": bool(logy),
        "resonance_k2": resonance_k2,
    }


# -- validity map -------------------------------------------------------------------------
@_styled
def fig_validity(num_df: pd.DataFrame, map_df: pd.DataFrame, shape_model: str, out_pdf, out_png,
                 variants=APPROXIMATIONS, trust: float = 1e-2) -> dict:
    """Where the closed form can be trusted: log10 of err_<variant> over (k1, k2).

    err is the relative error of wx_bar against the numerical solution (see the table
    ``num_df``). One panel per variant (small multiples, one colour scale) with the contour
    err = ``trust``, the resonance curves from the gamma column of ``map_df`` (a finer grid)
    and the Eq 63 point; grid points whose numerical run has a non-empty status are grey.
    """
    if not variants:
        raise ParameterError("variants", "need at least one variant")
    bad = [v for v in variants if v not in APPROXIMATIONS]
    if bad:
        raise ParameterError("variants", f"unknown {bad}; choose from {APPROXIMATIONS}")
    if not trust > 0:
        raise ParameterError("trust", f"must be > 0, got {trust}")
    cols = [f"err_{v}" for v in variants]
    _require(num_df, ("k1", "k2", "shape_model", "status", *cols), "num_df")
    _require(map_df, ("k1", "k2", "shape_model", "gamma"), "map_df")
    num = _select(num_df, "num_df", shape_model=shape_model)
    K1, K2, g = _grid(num, (*cols, "status"), "num_df")
    gm = _select(map_df, "map_df", shape_model=shape_model).drop_duplicates(["k1", "k2"])
    G1, G2, gg = _grid(gm, ("gamma",), "map_df")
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
    ik = np.unravel_index(np.argmin(np.hypot(K1 - PAPER_POINT["k1"], K2 - PAPER_POINT["k2"])),
                          K1.shape)
    dk1, dk2 = np.diff(K1[:, 0]).min() / 2, np.diff(K2[0, :]).min() / 2

    ncol = 2 if len(variants) > 1 else 1
    nrow = -(-len(variants) // ncol)
    fig = Figure(figsize=(DOUBLE_COLUMN if ncol == 2 else SINGLE_COLUMN, 0.7 + 2.6 * nrow))
    axes = fig.subplots(nrow, ncol, sharex=True, sharey=True, squeeze=False)
    out = {"shape_model": shape_model, "trust": trust,
           "paper_grid_point": {"k1": float(K1[ik]), "k2": float(K2[ik])}, "variants": {}}
    handles = {}
    mesh = None
    for ax, v, letter in zip(axes.ravel(), variants, "abcdefgh", strict=False):
        mesh = ax.pcolormesh(K1, K2, logs[v], shading="nearest", cmap="cividis", norm=norm,
                             zorder=1)
        if _shade_flagged(ax, K1, K2, failed):
            handles["failed"] = _flagged_handle("numerical run failed")
        if np.nanmin(logs[v]) < log_trust < np.nanmax(logs[v]):
            cs = ax.contour(K1, K2, logs[v], levels=[log_trust], colors="white",
                            linewidths=1.1, zorder=4)
            cs.set_path_effects(_DARK_HALO)
            handles["trust"] = Line2D([], [], color="white", lw=1.1, path_effects=_DARK_HALO,
                                      label=f"err = {trust:g}")
        res = _resonance_curves(ax, G1, G2, gg["gamma"], color=RESONANCE_COLOR_ON_DARK)
        handles.update({h.get_gid(): h for h in res})
        handles["paper"] = _paper_marker(ax)
        ax.set_title(f"({letter}) {SOLUTIONS[v].label}", loc="left")
        _map_axes(ax)
        ax.set_xlim(K1.min() - dk1, K1.max() + dk1)
        ax.set_ylim(K2.min() - dk2, K2.max() + dk2)
        valid = np.isfinite(logs[v])
        lv = logs[v][valid]
        out["variants"][v] = {
            "frac_trusted": float(np.mean(lv < log_trust)) if lv.size else float("nan"),
            "median_err": float(10 ** np.median(lv)) if lv.size else float("nan"),
            "max_err": float(10 ** np.max(lv)) if lv.size else float("nan"),
            "err_at_paper": float(10 ** logs[v][ik]),
        }
    for ax in axes.ravel()[len(variants):]:
        ax.set_visible(False)
    for ax in axes.ravel():
        ax.label_outer()
    cb = fig.colorbar(mesh, ax=axes.ravel().tolist(), shrink=0.8, pad=0.02)
    cb.set_label(r"$\log_{10}$ relative error of $\bar\omega_x$")
    cb.ax.axhline(log_trust, color="white", lw=1.1, path_effects=_DARK_HALO)
    fig.legend(handles=list(handles.values()), loc="outside upper center",
               ncol=len(handles), fontsize=6.5)
    out["n_failed"] = int(failed.sum())
    out["resonances_drawn"] = [k for k in handles if k in {r[1] for r in RESONANCES}]
    _save(fig, out_pdf, out_png)
    return out


# -- Figs 5-8 -----------------------------------------------------------------------------
@_styled
def fig5_8(pc_df: pd.DataFrame, variable: str, out_pdf, out_png,
           tau_max: float | None = None, solutions=APPROXIMATIONS) -> dict:
    """Figs 5-8: ``variable`` vs tau for each solution (top) and each minus numerical (bottom).

    Solutions are those of ``solutions`` whose column ``{variable}_{solution}`` is in
    ``pc_df`` (``{variable}_numerical`` is required). For wz_bar (Fig 7) the top panel shows
    wz_bar - b with b the unperturbed value (Eq 24), as the paper's Fig 7 is "centered at that
    unperturbed value". Returns the max abs error of each solution over the plotted window.
    """
    _check_variable(variable)
    symbol, number = BARRED_SYMBOLS[variable]
    _require(pc_df, ("tau", f"{variable}_numerical"), "pc_df")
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
        _require(pc_df, ("wz_bar_unperturbed",), "pc_df")
        centre = float(np.median(d["wz_bar_unperturbed"].to_numpy(dtype=float)))

    fig = Figure(figsize=(SINGLE_COLUMN, 3.7))
    top, bot = fig.subplots(2, 1, sharex=True, height_ratios=(1.7, 1.0))
    shift = 0.0 if centre is None else centre
    top.plot(tau, ref - shift, **_style_kw("numerical"))
    errors = {}
    for s in present:
        vals = d[f"{variable}_{s}"].to_numpy(dtype=float)
        top.plot(tau, vals - shift, **_style_kw(s))
        bot.plot(tau, vals - ref, **_style_kw(s))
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
    _save(fig, out_pdf, out_png)
    return {"figure": number, "variable": variable, "tau_max": float(tau[-1]),
            "centre": centre, "max_abs_err": errors}


# -- order of accuracy --------------------------------------------------------------------
@_styled
def fig_epsilon(eps_df: pd.DataFrame, slopes_df: pd.DataFrame, out_pdf, out_png,
                variable: str = "wx_bar") -> dict:
    """Max error vs epsilon (log-log) per variant, one panel per tau window.

    Slopes come from ``slopes_df`` (shown in the legend); dotted guides of slope 1 and 2 are
    drawn below the data through the largest epsilon.
    """
    _check_variable(variable)
    _require(eps_df, ("epsilon", "window", "variant", "variable", "max_err"), "eps_df")
    _require(slopes_df, ("window", "variant", "variable", "slope"), "slopes_df")
    e = _select(eps_df, "eps_df", variable=variable)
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
                    **_style_kw(v, label=label, lw=1.0))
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
    _save(fig, out_pdf, out_png)
    return {"variable": variable, "slopes": slopes}


# -- pointing -----------------------------------------------------------------------------
@_styled
def fig_pointing(pc_df: pd.DataFrame, nut_df: pd.DataFrame, shape_model: str, variant: str,
                 out_pdf, out_png, map_df: pd.DataFrame | None = None,
                 tau_max: float | None = None) -> dict:
    """Pointing: nutation angle theta(tau) and the map of its peak over (k1, k2).

    Left, theta from the numerical and the KBM-derived solutions with the rigid-body value.
    Right, peak_nutation_deg for ``shape_model`` / ``variant`` with the resonance curves (from
    a gamma column of ``nut_df`` or, failing that, of ``map_df``; flagged cells hatched) and
    the minimum along the grid column nearest k1 = 0, which is returned.
    """
    cols = ("tau", "nutation_deg_numerical", "nutation_deg_derived", "nutation_deg_rigid")
    _require(pc_df, cols, "pc_df")
    _require(nut_df, ("k1", "k2", "shape_model", "variant", "peak_nutation_deg", "flags"),
             "nut_df")
    d = pc_df.sort_values("tau")
    if tau_max is not None:
        d = d[d["tau"] <= tau_max]
    nut = _select(nut_df, "nut_df", shape_model=shape_model, variant=variant)
    has_gamma = "gamma" in nut.columns
    K1, K2, g = _grid(nut, ("peak_nutation_deg", "flags", *(("gamma",) if has_gamma else ())),
                      "nut_df")
    Z = np.where(g["flags"] == "", g["peak_nutation_deg"], np.nan)
    flagged = (g["flags"] != "") | ~np.isfinite(Z)
    zmin, zmax = _positive_range(Z, "nut_df.peak_nutation_deg")

    i0 = int(np.argmin(np.abs(K1[:, 0])))
    col = Z[i0, :]
    if not np.isfinite(col).any():
        raise ParameterError("nut_df", f"no valid peak nutation along k1 = {K1[i0, 0]:g}")
    jmin = int(np.nanargmin(col))
    minimum = {"k1": float(K1[i0, 0]), "k2": float(K2[i0, jmin]),
               "peak_nutation_deg": float(col[jmin])}
    local = [float(K2[i0, j]) for j in curves.local_minima(col)]

    fig = Figure(figsize=(DOUBLE_COLUMN, 2.9))
    left, right = fig.subplots(1, 2, width_ratios=(1.15, 1.0))
    tau = d["tau"].to_numpy(dtype=float)
    left.plot(tau, d["nutation_deg_numerical"], **_style_kw("numerical"))
    left.plot(tau, d["nutation_deg_derived"], **_style_kw("derived"))
    left.plot(tau, d["nutation_deg_rigid"], **_style_kw("unperturbed", label="rigid body"))
    left.set_xlabel(r"$\tau$")
    left.set_ylabel(r"nutation angle $\theta$ (deg)")
    left.set_xlim(tau[0], tau[-1])
    left.grid(True)
    lo, hi = left.get_ylim()
    left.set_ylim(lo, hi + 0.3 * (hi - lo))  # headroom for the legend
    left.legend(loc="upper center", fontsize=6.5, ncol=3)
    left.set_title("(a) Eq 63 case", loc="left")

    levels, norm = _contour_scale(zmin, zmax)
    cf = right.contourf(K1, K2, Z, levels=levels, norm=norm, cmap="viridis", zorder=1)
    handles = [_flagged_handle()] if _shade_flagged(right, K1, K2, flagged) else []
    if has_gamma:
        handles += _resonance_curves(right, K1, K2, g["gamma"])
    elif map_df is not None:
        _require(map_df, ("k1", "k2", "shape_model", "gamma"), "map_df")
        gm = _select(map_df, "map_df", shape_model=shape_model).drop_duplicates(["k1", "k2"])
        G1, G2, gg = _grid(gm, ("gamma",), "map_df")
        handles += _resonance_curves(right, G1, G2, gg["gamma"])
        right.set_xlim(K1.min(), K1.max())
        right.set_ylim(K2.min(), K2.max())
    drawn = [h.get_gid() for h in handles if isinstance(h, Line2D)]
    right.axvline(K1[i0, 0], color=CUT_COLOR, lw=0.9, zorder=4, path_effects=_HALO)
    handles.append(right.plot(
        minimum["k1"], minimum["k2"], marker="o", ms=5, mfc=CUT_COLOR, mec="white", mew=0.8,
        ls="none", zorder=7,
        label=f"min on $k_1 = {minimum['k1']:g}$: $k_2 = {minimum['k2']:.3f}$")[0])
    handles.append(_paper_marker(right))
    _map_axes(right)
    right.set_title(f"(b) peak $\\theta$, {SOLUTIONS[variant].label}", loc="left")
    right.legend(handles=handles, loc="lower left", fontsize=6, framealpha=0.85, frameon=True,
                 edgecolor="none")
    _colorbar(fig, cf, right, r"peak nutation $\theta$ (deg)")
    _save(fig, out_pdf, out_png)
    return {
        "shape_model": shape_model,
        "variant": variant,
        "minimum": minimum,
        "local_minima_k2": local,
        "k2_range": [float(K2.min()), float(K2.max())],
        "resonances_drawn": drawn,
        "theta_rigid_deg": float(np.median(d["nutation_deg_rigid"])),
        "theta_max_numerical_deg": float(d["nutation_deg_numerical"].max()),
        "theta_max_derived_deg": float(d["nutation_deg_derived"].max()),
    }


VERDICT_MARKERS = {"confirmed": ("o", "white"), "refuted": ("X", "#D55E00"),
                   "inconclusive": ("s", "0.6"), "not checked": (".", "black")}


@_styled
def fig_design(grid_df: pd.DataFrame, result: dict, out_pdf, out_png) -> dict:
    """Design search: each objective of the closed form over (k1, k2) with its local minima.

    One panel per objective of ``result["objectives"]`` (log scale when wide), rejected
    points (closed form masked or not realisable) grey and hatched, the resonance curves,
    the line k1 = 0, every local minimum marked by the full-equation verdict (white circle
    confirmed, cross refuted, grey square inconclusive, dot not checked) and the best
    design as a star. Returns the number of minima drawn per objective.
    """
    objectives = list(result["objectives"])
    _require(grid_df, ("k1", "k2", "gamma", "flags", *objectives), "grid_df")
    K1, K2, g = _grid(grid_df, ("gamma", "flags", *objectives), "grid_df")
    fig = Figure(figsize=(DOUBLE_COLUMN, 3.2))
    axes = fig.subplots(1, len(objectives))
    drawn = {}
    for ax, obj in zip(np.atleast_1d(axes), objectives, strict=True):
        Z = np.where(g["flags"] == "", g[obj], np.nan)
        flagged = (g["flags"] != "") | ~np.isfinite(Z)
        zmin, zmax = _positive_range(Z, f"grid_df.{obj}")
        levels, norm = _contour_scale(zmin, zmax)
        cf = ax.contourf(K1, K2, Z, levels=levels, norm=norm, cmap="viridis", zorder=1)
        handles = [_flagged_handle("rejected")] if _shade_flagged(ax, K1, K2, flagged) else []
        handles += _resonance_curves(ax, K1, K2, g["gamma"], color=RESONANCE_COLOR_ON_DARK)
        if K1.min() <= 0.0 <= K1.max():
            ax.axvline(0.0, color=CUT_COLOR, lw=0.8, zorder=4, path_effects=_HALO)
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
        _map_axes(ax)
        ax.set_xlim(K1.min(), K1.max())
        ax.set_ylim(K2.min(), K2.max())
        ax.set_title(result["objectives"][obj], loc="left", fontsize=7)
        ax.legend(handles=handles, loc="lower left", fontsize=5.5, framealpha=0.85,
                  frameon=True, edgecolor="none")
        _colorbar(fig, cf, ax, obj.replace("_", " "))
        drawn[obj] = len(minima)
    _save(fig, out_pdf, out_png)
    return {"minima_drawn": drawn}
