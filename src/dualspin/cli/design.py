"""``dualspin design``: a robust design from a design spec, or the tip-shape search of a case.

A design spec (a YAML file with a ``base`` key; :mod:`dualspin.analysis.robust`) is searched
with the closed form over its variables and tolerance samples and its chosen designs are
confirmed with the full equations. A spec of method ``local_minima``, or a case file, runs the
search for local minima of the perturbation and of the peak nutation over the tip shape
(k1, k2) (:mod:`dualspin.analysis.design`), confirmed with the full equations.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from dualspin.cli import search, shared
from dualspin.errors import ParameterError
from dualspin.io import staged_dir


def add(sub) -> None:
    """Declare the ``design`` subcommand and its arguments on ``sub`` (subparsers)."""
    d = sub.add_parser(
        "design", formatter_class=shared.formatter,
        help="a robust design from a design spec (variables, requirements, tolerances), or "
        "the tip-shape search of a case, confirmed with the full equations",
        description="With a design spec (YAML: base case, variables, requirements, "
        "tolerances, objective; see the design-spec reference): search the variables' grid "
        "with the closed form at every tolerance sample, keep the designs that meet every "
        "requirement at the confidence level, and confirm the best robust design, the Pareto "
        "knee and the nominal optimum with the full equations on independent samples. Writes "
        "design.json, design_candidates.parquet, design_samples.parquet, the region, Pareto "
        "and histogram figures (PDF and PNG) and design_worst.rrd into --out-dir. With a "
        "case file (or a spec of method local_minima): search the tip shape (k1, k2) for "
        "local minima of the paper's perturbation measure and of the peak nutation, measured "
        "over whole beat periods, and confirm them with the full equations under a doubled "
        "window and a halved step; the flags below set that search.")
    search.add_tip_search(d, n=39)
    d.add_argument("--cut-n", type=int, default=381, help="samples of the line k1 = 0")
    d.add_argument("--candidates", type=int, default=3,
                   help="minima per objective and search confirmed with the full equations")
    d.add_argument("--tau-end", type=float, default=200.0,
                   help="longest tau window a confirmation may integrate (its window: two "
                   "periods of the slowest beat, from the frequencies)")
    d.add_argument("--dtau", type=float, default=0.5, help="longest step it may take")
    d.add_argument("--no-rrd", action="store_true", help="skip the recording")
    shared.add_live(d)


def _spec_document(path: str):
    """The parsed spec when ``path`` is a design spec (a mapping with ``base``), else None."""
    from dualspin.io import read_yaml

    doc = read_yaml(path)
    return doc if isinstance(doc, dict) and "base" in doc else None


def run(args: argparse.Namespace) -> None:
    """Run ``dualspin design`` on a design spec or a case file."""
    if _spec_document(args.case) is not None:
        from dualspin.analysis.robust import load_spec

        spec = load_spec(args.case)
        if spec.method == "robust":
            return _robust(args, spec)
        _local_minima_flags(args, spec)
    _local_minima(args)


def _local_minima_flags(args: argparse.Namespace, spec) -> None:
    """The tip-shape search's flags from a spec of method local_minima."""
    k1, k2 = spec.raw["variables"]["tip.shape.k1"], spec.raw["variables"]["tip.shape.k2"]
    if k1.get("n", 9) != k2.get("n", 9):
        raise ParameterError("variables.tip.shape.k2.n", "must equal tip.shape.k1's n")
    args.n, args.k1, args.k2 = k1.get("n", 9), (k1["min"], k1["max"]), (k2["min"], k2["max"])
    args.variant = spec.raw.get("variant", "derived")
    for key in ("cut_n", "candidates", "tau_end", "dtau"):
        if key in spec.search:
            setattr(args, key, spec.search[key])
    args.case = str(spec.base_path)


def _robust(args: argparse.Namespace, spec) -> None:
    """The robust design of a spec: progress on a terminal, the answer on stdout."""
    from tqdm import tqdm

    from dualspin.io import check_output_path
    from dualspin.model.integrate import Integrator
    from dualspin.output import commands

    shared.tolerances(args)
    live = shared.live(args)
    if args.no_rrd and live.active:
        raise ParameterError("--no-rrd", "streaming needs the recording; drop --no-rrd")
    names = [p.name for p in commands.robust_paths(".", rrd=not args.no_rrd).values()]
    for name in names:
        check_output_path(Path(args.out_dir) / name, "--out-dir", (Path(name).suffix,))
    t0 = time.perf_counter()
    with staged_dir(args.out_dir, names) as stage, tqdm(
            total=spec.n_candidates, unit="candidates", file=sys.stderr, disable=None,
            desc="searching") as bar:
        result = commands.run_robust(spec, stage, Integrator("DOP853", args.rtol, args.atol),
                                     rrd=not args.no_rrd, live=live, progress=bar.update)
    print(f"{result['feasible']} of {result['candidates']} candidates feasible at the "
          f"{spec.confidence:g} quantile ({result['feasible_nominal']} without tolerances)")
    if result["best"] is None:
        b = result["no_feasible_design"]
        print(f"no feasible design: binding requirement {b['requirement']} ({b['rule']}; "
              f"failed by {b['counts'][b['requirement']]['failed_by']} candidates)")
    for label, conf in result.get("confirmation", {}).items():
        where = ", ".join(f"{k} = {v:.5g}" for k, v in conf["variables"].items())
        extra = (f" ({conf['requirement']} by {conf['by']:.4g})" if conf["by"] is not None
                 else f" ({conf['requirement']})" if conf["requirement"] else "")
        print(f"{label}: {where}: full equations on {conf['samples']} independent samples: "
              f"{conf['verdict']}{extra}")
    shared.summary([Path(args.out_dir) / n for n in names], result["candidates"],
                   time.perf_counter() - t0, " (candidates)")


def _local_minima(args: argparse.Namespace) -> None:
    """The tip-shape search: the minima table and the best designs on stdout."""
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
    optional = [paths.rrd.name] if paths.rrd else []  # no recording without a best design
    with search.grid_refusal(), staged_dir(args.out_dir, files, optional) as stage:
        staged = commands.DesignPaths.in_dir(stage, "design", rrd=not args.no_rrd)
        result = commands.run_design(case, tip, spec, args.variant, integ, staged, live=live)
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
