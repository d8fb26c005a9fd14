"""``dualspin design``: search the tip shape for local minima of the perturbation and of the
peak nutation (closed form), confirmed with the full equations."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from dualspin.cli import search, shared
from dualspin.errors import ParameterError


def add(sub) -> None:
    """Declare the ``design`` subcommand and its arguments on ``sub`` (subparsers)."""
    d = sub.add_parser(
        "design", formatter_class=shared.formatter,
        help="search the tip shape for local minima of the perturbation and of the peak "
        "nutation (closed form), confirmed with the full equations",
        description="Search the tip shape (k1, k2) of the case's tip family for local minima "
        "of the paper's perturbation measure (RMS of the Omega_x coefficients) and of the peak "
        "nutation angle, with the closed form where it is valid; confirm the best candidates "
        "with the full equations. Writes design.json, design_grid.parquet, design.pdf/.png "
        "and design_best.rrd (the best design's recording) into --out-dir.")
    search.add_tip_search(d, n=39)
    d.add_argument("--cut-n", type=int, default=381, help="samples of the line k1 = 0")
    d.add_argument("--candidates", type=int, default=3,
                   help="minima per objective and search confirmed with the full equations")
    d.add_argument("--tau-end", type=float, default=200.0,
                   help="tau window of both objectives and of the confirmation")
    d.add_argument("--dtau", type=float, default=0.5, help="step of that window")
    d.add_argument("--no-rrd", action="store_true", help="skip the best design's recording")
    shared.add_live(d)


def run(args: argparse.Namespace) -> None:
    """Run ``dualspin design``: the minima table and the best designs on stdout."""
    from dualspin.analysis.design import STENCIL, minima_table
    from dualspin.model.integrate import time_grid
    from dualspin.output import commands

    if not 1 <= args.candidates <= 20:
        raise ParameterError("--candidates", f"must be in [1, 20], got {args.candidates}")
    samples = len(time_grid(args.tau_end, args.dtau, key="--tau-end", step_key="--dtau"))
    commands.guard_numerical(4 * args.candidates * STENCIL**2, samples, "--tau-end")
    live = shared.live(args)
    if args.no_rrd and live.active:
        raise ParameterError("--no-rrd", "streaming needs the recording; drop --no-rrd")
    paths = commands.DesignPaths.in_dir(args.out_dir, "design", rrd=not args.no_rrd)
    files = [p.name for p in (paths.json, paths.grid, paths.pdf, paths.png, paths.rrd) if p]
    case, tip, (k1, k2), integ = search.tip_search(args, files)
    spec = {"k1": k1, "k2": k2, "cut_n": args.cut_n, "candidates": args.candidates,
            "tau_end": args.tau_end, "dtau": args.dtau}
    t0 = time.perf_counter()
    result = commands.run_design(case, tip, spec, args.variant, integ, paths, live=live)
    table = minima_table(result)
    checked = table[table.verdict != "not checked"]
    cols = ["objective", "search", "k1", "k2", "closed_form", "full_equations",
            "relative_error", "verdict"]
    print(checked[cols].to_string(index=False, float_format=lambda v: f"{v:.5g}"))
    for obj, b in result["best"].items():
        if b:
            print(f"best {obj}: k1 = {b['k1']:.4f}, k2 = {b['k2']:.4f}, full equations "
                  f"{b['full_equations']:.5g} (closed form {b['closed_form']:.5g}, "
                  f"{b['verdict']})")
    shared.summary([Path(args.out_dir) / f for f in files], len(table),
                   time.perf_counter() - t0, " (minima)")
