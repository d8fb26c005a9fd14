"""The tip-shape search arguments and checks that ``design`` and ``map`` share."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from dualspin.cli import shared
from dualspin.errors import ParameterError
from dualspin.io import check_output_path


def add_tip_search(p: argparse.ArgumentParser, n: int) -> None:
    """Declare the case, ``--out-dir``, the (k1, k2) grid of ``n`` points per axis, the KBM
    variant, the tip family and the tolerances."""
    from dualspin import kbm
    from dualspin.model.shapes import MODEL_NAMES

    shared.add_case(p)
    p.add_argument("--out-dir", required=True, help="directory for the outputs")
    p.add_argument("--n", type=int, default=n, help="grid points per axis of (k1, k2)")
    p.add_argument("--k1", type=float, nargs=2, default=(-0.95, 0.95), metavar=("MIN", "MAX"),
                   help="range of k1 (Eq 61)")
    p.add_argument("--k2", type=float, nargs=2, default=(-0.95, 0.95), metavar=("MIN", "MAX"),
                   help="range of k2 (Eq 61)")
    p.add_argument("--variant", default="derived", choices=kbm.VARIANTS, help="KBM variant")
    p.add_argument("--mass", type=float, help="tip mass [kg] (default: the case's tip.shape)")
    p.add_argument("--density", type=float,
                   help="tip density [kg/m^3] (default: the case's tip.shape)")
    p.add_argument("--model", choices=MODEL_NAMES,
                   help="tip shape model (default: the case's tip.shape, else box)")
    p.add_argument("--rtol", type=float, default=1e-10, help="relative tolerance (full eqs)")
    p.add_argument("--atol", type=float, default=1e-12, help="absolute tolerance (full eqs)")


def tip_search(args: argparse.Namespace, files) -> tuple:
    """Checked axes, tolerances and output paths (``files`` in ``--out-dir``) of design/map;
    then the case and its tip family.

    Returns
    -------
    tuple
        ``(case, tip, axes, integrator)``: the case, its
        :class:`~dualspin.analysis.design.TipFamily`, the two axes as ``{"min", "max", "n"}``
        and the full equations' integrator.
    """
    from dualspin.analysis.design import TipFamily
    from dualspin.model.integrate import Integrator
    from dualspin.output import commands

    if args.n < 2:
        raise ParameterError("--n", f"must be an integer >= 2, got {args.n}")
    commands.guard_grid(args.n, args.n, "--n")
    axes = []
    for flag, (lo, hi) in (("--k1", args.k1), ("--k2", args.k2)):
        if not -1.0 < lo < hi < 1.0:
            raise ParameterError(flag, f"need -1 < MIN < MAX < 1, got {lo:g} {hi:g}")
        axes.append({"min": lo, "max": hi, "n": args.n})
    if args.cut_n < 3:
        raise ParameterError("--cut-n", f"must be an integer >= 3, got {args.cut_n}")
    commands.guard_grid(args.cut_n, 1, "--cut-n")
    shared.tolerances(args)
    for name in files:
        check_output_path(Path(args.out_dir) / name, "--out-dir", (Path(name).suffix,))
    case = shared.load(args)
    tip = TipFamily.of(case, args.mass, args.density, args.model, key="--")
    return case, tip, axes, Integrator("DOP853", args.rtol, args.atol)


@contextlib.contextmanager
def grid_refusal():
    """Map the library's refusal of a grid masked everywhere (key ``grid``) to the flags that
    choose the grid and the tip family."""
    try:
        yield
    except ParameterError as exc:
        if exc.key != "grid":
            raise
        raise ParameterError("--k1/--k2", f"{exc.reason}; choose other ranges or another tip "
                             "family (--mass, --density, --model)") from None
