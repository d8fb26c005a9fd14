"""The figures' common look and plumbing: style, sizes, one look per solution, saving.

Every figure module of :mod:`dualspin.output.figures` draws in the package style
``styles/paper.mplstyle`` (:func:`styled`), builds a :class:`matplotlib.figure.Figure`
(no pyplot state) and writes it twice with :func:`save`, as vector PDF and as PNG, with
reproducible bytes (dates and software tags dropped through ``METADATA``) and atomically
(a temporary file beside the target, renamed), so an interrupted run leaves no
half-written figure. Tables are checked and pivoted onto the (k1, k2) grid here
(:func:`require_columns`, :func:`select_rows`, :func:`regular_grid`); nothing here
computes a result.
"""

from __future__ import annotations

import functools
import importlib.resources
from pathlib import Path

import matplotlib.style
import numpy as np
import pandas as pd
from matplotlib import patheffects
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullLocator

from dualspin.errors import ParameterError
from dualspin.io import atomic_path
from dualspin.model.shapes import EQ63_ANCHOR
from dualspin.output.solutions import SOLUTIONS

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
PAPER_POINT = {k: EQ63_ANCHOR[k] for k in ("k1", "k2")}  # Eq 63, the minimum of Fig 4
LOG_RANGE = 50.0  # use a log scale when max / min of a positive quantity exceeds this
CUT_COLOR = "#CC79A7"  # the line k1 = 0 and the paper's k2 (Okabe-Ito reddish purple)
RESONANCE_COLOR_ON_DARK = "#E69F00"  # resonance curves over the dark cividis maps
FLAGGED_COLOR = "0.88"
FLAGGED_HATCH = "////"
HALO = [patheffects.withStroke(linewidth=2.2, foreground="white")]
DARK_HALO = [patheffects.withStroke(linewidth=2.0, foreground="black")]


def styled(func):
    """Run ``func`` inside the package style (rcParams restored afterwards)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with matplotlib.style.context(STYLE):
            return func(*args, **kwargs)

    return wrapper


def save(fig: Figure, out_pdf, out_png) -> None:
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


def require_columns(df: pd.DataFrame, columns, key: str) -> None:
    if not isinstance(df, pd.DataFrame):
        raise ParameterError(key, f"must be a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ParameterError(f"{key}.{missing[0]}", f"missing column (have {list(df.columns)})")


def select_rows(df: pd.DataFrame, key: str, **equal) -> pd.DataFrame:
    """Rows of ``df`` whose columns equal the given values; an empty selection is an error."""
    mask = np.ones(len(df), dtype=bool)
    for col, value in equal.items():
        mask &= (df[col] == value).to_numpy()
    if not mask.any():
        have = {col: sorted(map(str, df[col].unique())) for col in equal}
        raise ParameterError(key, f"no rows with {equal} (available: {have})")
    return df[mask]


def flag_strings(df: pd.DataFrame, column: str = "flags") -> np.ndarray:
    """The flag strings ('' = valid, else the reason); a missing flag is an error."""
    missing = int(df[column].isna().sum())
    if missing:
        raise ParameterError(column, f"{missing} missing values: '' marks a valid point")
    return df[column].astype(str).to_numpy()


def check_variable(variable: str) -> None:
    if variable not in BARRED_SYMBOLS:
        raise ParameterError("variable",
                             f"unknown {variable!r}; choose from {list(BARRED_SYMBOLS)}")


def regular_grid(df: pd.DataFrame, columns, key: str):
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
        out[col] = (flag_strings(d, col) if col in ("flags", "status")
                    else d[col].to_numpy(dtype=float)).reshape(shape)
    return K1, K2, out


def positive_range(values, key: str) -> tuple[float, float]:
    """(min, max) of the finite positive values; none at all is an error."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v) & (v > 0)]
    if v.size == 0:
        raise ParameterError(key, "no finite positive values to plot (all flagged or NaN?)")
    return float(v.min()), float(v.max())


def log_levels(vmin: float, vmax: float) -> np.ndarray:
    """Contour levels on whole decades spanning [vmin, vmax], about 32 in all (4 to 12 a decade)."""
    lo, hi = np.floor(np.log10(vmin)), np.ceil(np.log10(vmax))
    decades = max(int(hi - lo), 1)
    per_decade = min(max(4, -(-32 // decades)), 12)
    return np.logspace(lo, lo + decades, decades * per_decade + 1)


def contour_scale(zmin: float, zmax: float):
    """(levels, norm) of a filled contour of a positive quantity: log decades when it spans
    more than LOG_RANGE, else 20 linear bands."""
    if zmax / zmin > LOG_RANGE:
        levels = log_levels(zmin, zmax)
        return levels, LogNorm(levels[0], levels[-1])
    return np.linspace(zmin, zmax, 21), Normalize(zmin, zmax)


def colorbar(fig: Figure, mappable, ax, label: str) -> None:
    """Colour bar beside ``ax``; a log scale gets ticks on whole decades."""
    log = isinstance(mappable.norm, LogNorm)
    cb = fig.colorbar(mappable, ax=ax, shrink=0.92, pad=0.02,
                      ticks=LogLocator(numticks=12) if log else None)
    if log:
        cb.ax.yaxis.set_major_formatter(LogFormatterSciNotation())
        cb.ax.yaxis.set_minor_locator(NullLocator())
    cb.set_label(label)
    cb.ax.tick_params(labelsize=6.5)


def line_style(name: str, **over) -> dict:
    kw = {"color": SOLUTIONS[name].color, "label": SOLUTIONS[name].label, **LINES[name]}
    kw.update(over)
    return kw


def shade_flagged(ax, K1, K2, flagged: np.ndarray) -> bool:
    """Grey hatching over flagged grid cells (not realisable, resonance, failed run)."""
    if not flagged.any():
        return False
    ax.contourf(K1, K2, flagged.astype(float), levels=[0.5, 1.5], colors=[FLAGGED_COLOR],
                hatches=[FLAGGED_HATCH], zorder=1.5)
    return True


def resonance_curves(ax, K1, K2, G, color="black") -> list:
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


def flagged_handle(label: str = "flagged") -> Patch:
    return Patch(facecolor=FLAGGED_COLOR, hatch=FLAGGED_HATCH, edgecolor="0.35", lw=0.4,
                 label=label)


def map_axes(ax) -> None:
    """A (k1, k2) map: k1 across, k2 up, equal scales; NaN cells show the flagged grey."""
    ax.set_facecolor(FLAGGED_COLOR)
    ax.set_xlabel("$k_1$")
    ax.set_ylabel("$k_2$")
    ax.set_aspect("equal", adjustable="box")


def paper_marker(ax) -> Line2D:
    """The Eq 63 point (k1, k2) = (0, -0.25) as a white star; returns its legend handle."""
    return ax.plot(PAPER_POINT["k1"], PAPER_POINT["k2"], marker="*", ms=7, mfc="white",
                   mec="black", mew=0.6, ls="none", zorder=6,
                   label=r"paper: $(k_1, k_2) = (0, -0.25)$")[0]
