"""Command line: ``dualspin simulate | check | kbm | view``.

Bad input prints one line ``dualspin: error: <key>: <reason>`` to stderr and exits 2.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np
import pandas as pd

from dualspin.errors import DualspinError, ParameterError, SingularParameterError

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line, exit 2
        raise ParameterError("usage", message)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="dualspin", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("simulate", help="integrate the full equations of motion of a case")
    s.add_argument("case", help="case YAML file")
    s.add_argument("--t-end", type=float, required=True, help="end time [s]")
    s.add_argument("--dt", type=float, required=True, help="output step [s]")
    s.add_argument("--out", required=True, help="trajectory table (.csv or .parquet)")
    s.add_argument("--method", default="DOP853", help="solve_ivp method (default DOP853)")
    s.add_argument("--rtol", type=float, default=1e-10)
    s.add_argument("--atol", type=float, default=1e-12)
    s.add_argument(
        "--boresight",
        type=float,
        nargs=3,
        default=(1.0, 0.0, 0.0),
        metavar=("BX", "BY", "BZ"),
        help="payload boresight in platform axes",
    )
    s.add_argument("--rrd", help="also write a Rerun recording of the run")

    c = sub.add_parser("check", help="validate a case and print its derived quantities")
    c.add_argument("case")

    k = sub.add_parser("kbm", help="evaluate the closed-form KBM solution of a case")
    k.add_argument("case")
    k.add_argument("--variant", default="derived")
    k.add_argument("--tau-end", type=float, default=200.0)
    k.add_argument("--dtau", type=float, default=0.5)
    k.add_argument("--out", help="table (.csv/.parquet): tau, wx_bar, wy_bar, wz_bar, alpha_bar")
    k.add_argument(
        "--coefficients",
        action="store_true",
        help="print the constants and coefficients as JSON instead",
    )

    v = sub.add_parser("view", help="open a .rrd recording in the Rerun viewer")
    v.add_argument("rrd")
    return p


def _simulate(args) -> None:
    from dualspin.analysis.pointing import add_pointing_columns
    from dualspin.io import check_table_suffix, write_table
    from dualspin.model.integrate import Integrator, simulate
    from dualspin.model.parameters import load_case

    out = check_table_suffix(args.out)
    if args.rrd is not None and not args.rrd.endswith(".rrd"):
        raise ParameterError("--rrd", f"{args.rrd}: suffix must be .rrd")
    if not np.linalg.norm(args.boresight) > 0:
        raise ParameterError("--boresight", "must be a nonzero vector")
    case = load_case(args.case)
    integ = Integrator(args.method, args.rtol, args.atol)
    df = simulate(case, args.t_end, args.dt, integ, attitude=True)
    df = add_pointing_columns(df, case, boresight=tuple(args.boresight))
    write_table(df, out)
    if args.rrd:
        from dualspin.output.recording import write_recording

        write_recording(args.rrd, case, df, properties={"integrator": vars(integ)})


def _check(args) -> None:
    from dualspin.model.parameters import load_case
    from dualspin.model.scaling import barred, barred_initial

    case = load_case(args.case)
    bar = barred(case)
    k1, k2 = case.k
    info = {
        "case": case.name,
        "tip_inertia": [case.Ix, case.Iy, case.Iz],
        "k1": k1,
        "k2": k2,
        "omega_z_prime": bar.omega_z_prime,
        "omega_z_prime_evaluated_at": "t = 0 (constant of the motion when rotor_torque = 0)",
        "gamma": bar.gamma,
        "barred": bar.as_dict(),
        "barred_initial": vars(barred_initial(case)),
        "warnings": case.warnings(),
    }
    print(json.dumps(info, indent=2))
    for w in info["warnings"]:
        print(f"warning: {w}", file=sys.stderr)


def _kbm(args) -> None:
    from dualspin import kbm
    from dualspin.io import check_table_suffix, write_table
    from dualspin.model.integrate import time_grid
    from dualspin.model.parameters import load_case

    if args.variant not in kbm.VARIANTS:
        raise ParameterError("--variant", f"must be one of {kbm.VARIANTS}, got {args.variant!r}")
    if not args.coefficients and args.out is None:
        raise ParameterError("--out", "give --out FILE or --coefficients")
    case = load_case(args.case)
    sol = kbm.solve_case(case, args.variant)
    if args.coefficients:
        values = {**sol.constants, **sol.coefficients}
        print(json.dumps({k: float(np.asarray(v)) for k, v in values.items()}, indent=2))
        return
    out = check_table_suffix(args.out)
    tau = time_grid(args.tau_end, args.dtau, key="--tau-end")
    ev = sol.evaluate(tau)
    cols = ("wx_bar", "wy_bar", "wz_bar", "alpha_bar")
    write_table(pd.DataFrame({"tau": tau, **{c: ev[c] for c in cols}}), out)


def _view(args) -> None:
    from dualspin.output.recording import view

    view(args.rrd)


def main(argv=None) -> int:
    try:
        args = _parser().parse_args(argv)
        {"simulate": _simulate, "check": _check, "kbm": _kbm, "view": _view}[args.command](args)
    except (ParameterError, SingularParameterError) as exc:
        print(f"dualspin: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except DualspinError as exc:
        print(f"dualspin: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
