"""``dualspin kbm``: evaluate the closed-form KBM solution of a case (a table on a tau grid,
or its constants and coefficients as JSON)."""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from dualspin.cli import shared
from dualspin.errors import ParameterError
from dualspin.io import TABLE_SUFFIXES, atomic_paths, save_table

KBM_COLUMNS = ("tau", "wx_bar", "wy_bar", "wz_bar", "alpha_bar")


def add(sub) -> None:
    """Declare the ``kbm`` subcommand and its arguments on ``sub`` (subparsers)."""
    from dualspin import kbm

    k = sub.add_parser("kbm", help="evaluate the closed-form KBM solution of a case",
                       description="Evaluate the first-order KBM solution (Eqs 22-60) on "
                       "tau = 0, dtau, ..., tau_end and write tau, wx_bar, wy_bar, wz_bar, "
                       "alpha_bar (Eq 14 units), or print its constants and coefficients.",
                       formatter_class=shared.formatter)
    shared.add_case(k)
    k.add_argument("--variant", default="derived", choices=kbm.VARIANTS,
                   help="printed: the paper's formulas; derived: the consistent re-derivation; "
                   "improved: derived with the exact linearised frequencies")
    k.add_argument("--tau-end", type=float, default=200.0, help="end of the tau grid (Eq 14)")
    k.add_argument("--dtau", type=float, default=0.5, help="step of the tau grid")
    k.add_argument("--out", help=f"table {TABLE_SUFFIXES}: {', '.join(KBM_COLUMNS)}")
    k.add_argument("--coefficients", action="store_true",
                   help="print the constants and coefficients as JSON instead of a table")
    shared.add_kbm_guard(k)
    shared.add_limits(k)


def run(args: argparse.Namespace) -> None:
    """Run ``dualspin kbm``."""
    import pandas as pd

    from dualspin.model.integrate import time_grid

    if args.coefficients == (args.out is not None):
        raise ParameterError("--out", "give either --out FILE or --coefficients")
    if not args.coefficients:
        rows = shared.rows(args.tau_end, args.dtau, "--tau-end", "--dtau", len(KBM_COLUMNS),
                           args.max_rows)
        tau = time_grid(args.tau_end, args.dtau, key="--tau-end", step_key="--dtau")
    outputs = shared.outputs(args, ("--out", TABLE_SUFFIXES))
    case = shared.load(args)
    sol = shared.kbm_solution(case, args.variant, args.allow_near_resonance)
    if args.coefficients:
        values = {**sol.constants, **sol.coefficients}
        print(json.dumps({k: float(np.asarray(v)) for k, v in values.items()}, indent=2,
                         allow_nan=False))
        return
    t0 = time.perf_counter()
    ev = sol.evaluate(tau)
    df = pd.DataFrame({"tau": tau, **{c: ev[c] for c in KBM_COLUMNS[1:]}})
    shared.require_finite_table(df, "--out")
    with atomic_paths(outputs["--out"]) as (tmp,):
        save_table(df, tmp, outputs["--out"].suffix)
    shared.summary(outputs.values(), rows, time.perf_counter() - t0)
