"""``dualspin map``: the KBM perturbation map (Figs 3-4) and, with ``--numerical``, the
full-equation validity map over the tip shape (k1, k2)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from dualspin.cli import search, shared
from dualspin.errors import ParameterError
from dualspin.io import staged_dir


def add(sub) -> None:
    """Declare the ``map`` subcommand and its arguments on ``sub`` (subparsers)."""
    m = sub.add_parser(
        "map", formatter_class=shared.formatter,
        help="the KBM perturbation map (Figs 3-4) and, with --numerical, the full-equation "
        "validity map over (k1, k2)",
        description="Map the closed form's perturbation measure over the tip shape (Fig 3), "
        "its cut k1 = 0 with the local minima (Fig 4) and, with --numerical, where the closed "
        "form agrees with the full equations (validity map), for the case's tip family.")
    search.add_tip_search(m, n=101)
    m.add_argument("--cut-n", type=int, default=1901, help="samples of the line k1 = 0 (Fig 4)")
    m.add_argument("--numerical", action="store_true",
                   help="also integrate the full equations on a --numerical-n grid")
    m.add_argument("--numerical-n", type=int, default=21, help="points per axis (--numerical)")
    m.add_argument("--tau-end", type=float, default=200.0, help="window of --numerical")
    m.add_argument("--dtau", type=float, default=0.5, help="step of that window")


def run(args: argparse.Namespace) -> None:
    """Run ``dualspin map``: Fig 4's minima as JSON on stdout."""
    from dualspin.model.integrate import time_grid
    from dualspin.output import commands

    numerical = None
    files = list(commands.MAP_FILES)
    if args.numerical:
        if args.numerical_n < 2:
            raise ParameterError("--numerical-n", f"must be >= 2, got {args.numerical_n}")
        samples = len(time_grid(args.tau_end, args.dtau, key="--tau-end", step_key="--dtau"))
        commands.guard_numerical(args.numerical_n**2, samples, "--numerical-n")
        numerical = {"n": args.numerical_n, "tau_end": args.tau_end, "dtau": args.dtau}
        files += commands.NUMERICAL_MAP_FILES
    case, tip, (k1, k2), integ = search.tip_search(args, files)
    t0 = time.perf_counter()
    with search.grid_refusal(), staged_dir(args.out_dir, files) as stage:
        info = commands.run_map(case, tip, k1, k2, args.cut_n, args.variant, stage,
                                numerical, integ)
    print(json.dumps(info["fig4"], indent=2, default=str))
    shared.summary([Path(args.out_dir) / f for f in files], args.n**2,
                   time.perf_counter() - t0, " (map points)")
