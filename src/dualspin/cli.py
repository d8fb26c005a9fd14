"""Command line: ``dualspin simulate | check | kbm | design | map | view``.

Every flag, output path and case key is checked before any work starts. Bad input prints
one line ``dualspin: error: <flag or case key>: <reason>`` to stderr and exits 2; Ctrl-C
exits 130 and leaves no output behind (every output of one command is written together
or not at all). Realisability warnings go to stderr, one line each.

A subcommand is a function ``_<name>(args)`` with an ``_add_<name>(sub)`` that declares its
arguments; the shared helpers below (case loading, output paths, time grids, the KBM
guards) give every subcommand the same checks and messages.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import sys
import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

import dualspin
from dualspin.errors import (
    RECEIVED,
    DualspinError,
    KBMRefusal,
    ParameterError,
    ResonanceRefusal,
    interrupted_code,
    interruptible,
)
from dualspin.io import TABLE_SUFFIXES, atomic_paths, check_output_path, save_table

if TYPE_CHECKING:  # scipy and pandas are imported after the flags are checked
    import pandas as pd

    from dualspin.model.parameters import Case

EXIT_USAGE, EXIT_BROKEN_PIPE = 2, 141  # 141 = 128 + SIGPIPE, as the shell reports a tool
# that its reader's exit killed
MAX_ROWS = 2_000_000  # default --max-rows: 2e6 rows x 20 columns x 8 B = 320 MB in memory
MAX_MINUTES = 60.0  # default --max-minutes
PROGRESS_AFTER = 3.0  # show a progress bar on a terminal for runs estimated longer [s]
WATCHDOG_FACTOR, WATCHDOG_FLOOR = 20.0, 120.0  # a run may take 20x its estimate, >= 2 min
KBM_COLUMNS = ("tau", "wx_bar", "wy_bar", "wz_bar", "alpha_bar")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line naming the flag, exit 2
        m = re.match(r"argument ([^:/ ]+)(?:/\S+)?: (.*)", message)
        if m:
            raise ParameterError(m.group(1), m.group(2))
        m = re.match(r"the following arguments are required: (.*)", message)
        if m:
            raise ParameterError(m.group(1).split(", ")[0], "is required")
        m = re.match(r"unrecognized arguments: (\S+)", message)
        if m:
            raise ParameterError(m.group(1), "unrecognized argument")
        raise ParameterError(self.prog, message)


class _Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows defaults, except the uninformative None and False of optional values/switches."""

    def _get_help_string(self, action):
        if action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)


def _formatter(prog):
    return _Formatter(prog, max_help_position=30)


# -- shared argument declarations ---------------------------------------------------------
def _add_case(p) -> None:
    p.add_argument("case", help="case YAML file (see README: 'Using the library with your own "
                   "spacecraft')")


def _add_kbm_guard(p) -> None:
    p.add_argument("--allow-near-resonance", action="store_true",
                   help="evaluate the closed form even where its first-order terms are not small "
                   "against the zeroth order (near the gamma = 1 resonance)")


def _add_limits(p) -> None:
    p.add_argument("--max-rows", type=float, default=MAX_ROWS,
                   help="refuse to start when the output table would have more rows")


# -- shared checks --------------------------------------------------------------------------
def _positive(value: float, flag: str) -> float:
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(flag, f"must be a finite number > 0, got {value}")
    return value


def _rows(end: float, step: float, end_flag: str, step_flag: str, columns: int,
          max_rows: int) -> int:
    """Rows of the grid 0, step, ..., end, refused above ``max_rows`` (before any work)."""
    _positive(end, end_flag)
    _positive(step, step_flag)
    if not (max_rows >= 2 and float(max_rows).is_integer()):
        raise ParameterError("--max-rows", f"must be a whole number >= 2, got {max_rows:g}")
    rows = end / step + 1
    if rows > max_rows:
        size = rows * columns * 8
        raise ParameterError(
            end_flag, f"{end:g} / {step_flag} {step:g} gives {rows:.3g} rows x {columns} columns "
            f"= {_bytes(size)}, above --max-rows {max_rows:.0f}: shorten {end_flag}, raise "
            f"{step_flag} or --max-rows")
    return int(round(rows))


def _tolerances(args) -> None:
    """--rtol and --atol in (0, 1), --rtol not below what the integrators honour."""
    from dualspin.model.integrate import MIN_RTOL

    for flag in ("--rtol", "--atol"):
        v = getattr(args, flag[2:])
        if not 0 < v < 1:
            raise ParameterError(flag, f"must be in (0, 1), got {v}")
    if args.rtol < MIN_RTOL:
        raise ParameterError("--rtol", f"{args.rtol:g} is below {MIN_RTOL:.3g}, the least "
                             "relative tolerance the integrators honour")


def _bytes(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.3g} {unit}"
        n /= 1000
    raise AssertionError


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.2g} s"
    if seconds < 7200:
        return f"{seconds / 60:.2g} min"
    return f"{seconds / 3600:.3g} h"


def watchdog_seconds(estimate: float) -> float:
    """How long a run estimated at ``estimate`` seconds may take before it is stopped."""
    return max(WATCHDOG_FACTOR * estimate, WATCHDOG_FLOOR)


@contextlib.contextmanager
def _watchdog(estimate: float):
    """A run stopped by its deadline: one line with the budget and the estimate."""
    from dualspin.model.integrate import RunTimeExceeded

    try:
        yield
    except RunTimeExceeded as exc:
        raise DualspinError(
            f"{exc} of {_duration(watchdog_seconds(estimate))} (the estimate "
            f"{_duration(estimate)} x {WATCHDOG_FACTOR:g}, at least "
            f"{_duration(WATCHDOG_FLOOR)}); nothing written") from None


def _outputs(args, *flags_suffixes) -> dict[str, Path]:
    """Checked output paths by flag (flags whose value is None are skipped); distinct."""
    out = {}
    for flag, suffixes in flags_suffixes:
        value = getattr(args, flag.lstrip("-").replace("-", "_"))
        if value is None:
            continue
        path = check_output_path(value, flag, suffixes)
        for other, p in out.items():
            if p.resolve() == path.resolve():
                raise ParameterError(flag, f"{value} is also the {other} file")
        out[flag] = path
    return out


def _warn(message: str) -> None:
    print(f"dualspin: warning: {message}", file=sys.stderr)


def _load(args) -> Case:
    """The case, with Eq 14 quantities finite; realisability warnings on stderr."""
    from dualspin.model.parameters import load_case
    from dualspin.model.scaling import require_finite

    case = load_case(args.case)
    require_finite(case)
    for w in case.warnings():
        _warn(w)
    return case


def _kbm_solution(case: Case, variant: str, allow_near_resonance: bool = False,
                  skip_flag: str | None = None):
    """The KBM solution of a case; the library's refusal (naming the case key) with the
    flags that act on it (and ``skip_flag``, which does without it, if the command has one)."""
    from dualspin import kbm

    hint = (f"; pass {skip_flag} to record without the KBM overlays" if skip_flag
            else "; integrate the case with 'dualspin simulate' instead")
    try:
        return kbm.solve_case(case, variant, allow_near_resonance=allow_near_resonance)
    except KBMRefusal as exc:
        raise ParameterError(exc.key, f"{exc.reason}{_opt_in_hint(exc)}{hint}") from None


def _opt_in_hint(exc: KBMRefusal) -> str:
    """The flag of the library's opt-in keyword, if the command line has one."""
    return ("; --allow-near-resonance evaluates it anyway"
            if exc.opt_in == "allow_near_resonance" else "")


def _summary(paths, rows: int, seconds: float, extra: str = "") -> None:
    names = ", ".join(str(p) for p in paths)
    print(f"dualspin: wrote {names}: {rows} rows{extra}, {seconds:.2f} s", file=sys.stderr)


@contextlib.contextmanager
def _progress(total: float, estimate: float, unit: str):
    """A callable t -> None driving a tqdm bar on stderr (only on a terminal, and only for
    runs estimated longer than :data:`PROGRESS_AFTER`); None otherwise."""
    if estimate < PROGRESS_AFTER:
        yield None
        return
    from tqdm import tqdm

    with tqdm(total=total, unit=unit, file=sys.stderr, disable=None, desc="integrating",
              bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} " + unit + " [{elapsed}<{remaining}]"
              ) as bar:
        step = total / 1000
        done = [0.0]

        def update(t: float) -> None:
            if t - done[0] >= step:
                bar.update(t - done[0])
                done[0] = t

        yield update
        bar.update(total - done[0])


# -- simulate -------------------------------------------------------------------------------
def _add_simulate(sub) -> None:
    from dualspin.analysis.pointing import DEFAULT_BORESIGHT
    from dualspin.model.integrate import METHODS, Integrator

    s = sub.add_parser("simulate", help="integrate the full equations of motion of a case",
                       description="Integrate the full equations (Eqs 7-11) on t = 0, dt, ..., "
                       "t_end and write the trajectory table (columns: see README).",
                       formatter_class=_formatter)
    _add_case(s)
    s.add_argument("--t-end", type=float, required=True, help="end time [s]")
    s.add_argument("--dt", type=float, required=True, help="output step [s]")
    s.add_argument("--out", required=True, help=f"trajectory table {TABLE_SUFFIXES}")
    s.add_argument("--method", default=Integrator.method, choices=METHODS,
                   help="solve_ivp method")
    s.add_argument("--rtol", type=float, default=Integrator.rtol, help="relative tolerance")
    s.add_argument("--atol", type=float, default=Integrator.atol, help="absolute tolerance")
    s.add_argument("--boresight", type=float, nargs=3, default=DEFAULT_BORESIGHT,
                   metavar=("BX", "BY", "BZ"), help="payload boresight in platform axes")
    s.add_argument("--rrd", help="also write a Rerun recording (.rrd) of the run, with the KBM "
                   "overlays and errors of the pipeline's recordings")
    s.add_argument("--no-kbm", action="store_true",
                   help="record the numerical solution only (no KBM overlays)")
    _add_kbm_guard(s)
    _add_limits(s)
    s.add_argument("--max-minutes", type=float, default=MAX_MINUTES,
                   help="refuse to start when the estimated run time is longer")
    _add_live(s)


def _add_live(p) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--spawn", action="store_true",
                   help="stream the recording to a new local Rerun Viewer while it runs")
    g.add_argument("--connect", metavar="URL", help="stream the recording to a running viewer "
                   "or server, e.g. rerun+http://127.0.0.1:9876/proxy")
    g.add_argument("--serve", type=int, metavar="PORT", help="serve the recording over gRPC "
                   "on 127.0.0.1:PORT while it runs and afterwards, until interrupted")


def _live(args):
    from dualspin.output.recording import Live

    try:
        live = Live(spawn=args.spawn, connect=args.connect, serve=args.serve)
        live.check()
    except ParameterError as exc:  # Live names its parameters; here they are flags
        raise ParameterError(f"--{exc.key}", exc.reason) from None
    return live


def _simulate(args) -> None:
    from dualspin import kbm
    from dualspin.analysis.pointing import add_pointing_columns
    from dualspin.model.integrate import (
        COLUMNS,
        QUAT_COLUMNS,
        Integrator,
        estimate_seconds,
        invariant_drift,
        simulate,
        time_grid,
    )

    rows = _rows(args.t_end, args.dt, "--t-end", "--dt", len(COLUMNS) + len(QUAT_COLUMNS) + 2,
                 args.max_rows)
    time_grid(args.t_end, args.dt, key="--t-end", step_key="--dt")
    _tolerances(args)
    if not (np.all(np.isfinite(args.boresight)) and np.any(np.asarray(args.boresight) != 0)):
        raise ParameterError("--boresight", "must be a finite nonzero vector")
    _positive(args.max_minutes, "--max-minutes")
    outputs = _outputs(args, ("--out", TABLE_SUFFIXES), ("--rrd", (".rrd",)))
    live = _live(args)
    case = _load(args)
    integ = Integrator(args.method, args.rtol, args.atol)
    with_kbm = ("--rrd" in outputs or live.active) and not args.no_kbm
    if with_kbm:
        for variant in kbm.VARIANTS:
            _kbm_solution(case, variant, args.allow_near_resonance, skip_flag="--no-kbm")
    estimate = estimate_seconds(case, args.t_end, integ)
    if estimate > 60 * args.max_minutes:
        raise ParameterError("--t-end", f"estimated run time {_duration(estimate)} for "
                             f"{args.t_end:g} s of this case is above --max-minutes "
                             f"{args.max_minutes:g}")

    t0 = time.perf_counter()
    deadline = time.monotonic() + watchdog_seconds(estimate)
    if live.active:  # integrated in segments, each recorded and streamed as it is done
        from dualspin.output.recording import record_run

        with _watchdog(estimate), atomic_paths(*outputs.values()) as tmps:
            df = record_run(tmps[1] if "--rrd" in outputs else None, case,
                            time_grid(args.t_end, args.dt), integ,
                            variants=kbm.VARIANTS if with_kbm else (), live=live,
                            boresight=tuple(args.boresight), deadline=deadline)
            _require_finite_table(df, "--out")
            save_table(df, tmps[0], outputs["--out"].suffix)
        _summary(outputs.values(), rows, time.perf_counter() - t0, ", streamed")
        return
    with _watchdog(estimate), _progress(args.t_end, estimate, "s") as progress:
        df = simulate(case, args.t_end, args.dt, integ, attitude=True, progress=progress,
                      deadline=deadline)
    df = add_pointing_columns(df, case, boresight=tuple(args.boresight))
    _require_finite_table(df, "--out")
    with atomic_paths(*outputs.values()) as tmps:
        save_table(df, tmps[0], outputs["--out"].suffix)
        if "--rrd" in outputs:
            _record(tmps[1], case, df, integ, with_kbm, args.allow_near_resonance)
    drift = invariant_drift(df)
    _summary(outputs.values(), rows, time.perf_counter() - t0,
             f", |H| drift {drift['H_norm']:.2g}, energy drift {drift['energy']:.2g}")


def _record(path: Path, case: Case, df: pd.DataFrame, integ, with_kbm: bool,
            allow_near_resonance: bool) -> None:
    """The pipeline's recording of a case (numerical solution with or without overlays)."""
    from dualspin.analysis.validation import compare, recording_inputs
    from dualspin.output.recording import write_recording

    traj, overlays = df, None
    if with_kbm:
        traj, overlays = recording_inputs(
            compare(case, df, allow_near_resonance=allow_near_resonance))
    write_recording(path, case, traj, overlays, properties={"integrator": vars(integ)})


def _require_finite_table(df: pd.DataFrame, flag: str) -> None:
    bad = [c for c in df.columns if not np.all(np.isfinite(df[c].to_numpy(dtype=float)))]
    if bad:
        raise DualspinError(f"{flag}: column {bad[0]} is not finite; nothing written")


# -- check ----------------------------------------------------------------------------------
def _add_check(sub) -> None:
    c = sub.add_parser("check", help="validate a case and print its derived quantities (JSON)",
                       description="Validate a case; print its Eq 14 quantities, gamma, "
                       "omega_z' and warnings as JSON on stdout (warnings also on stderr).",
                       formatter_class=_formatter)
    _add_case(c)


def _check(args) -> None:
    from dualspin.model.parameters import EPSILON_RANGE
    from dualspin.model.scaling import barred, barred_initial

    case = _load(args)
    bar = barred(case)
    k1, k2 = case.k
    resonance = _resonance_warnings(case)
    for w in resonance:
        _warn(w)
    info = {
        "case": case.name,
        "tip_inertia": [case.Ix, case.Iy, case.Iz],
        "k1": k1,
        "k2": k2,
        "omega_z_prime": bar.omega_z_prime,
        "omega_z_prime_evaluated_at": "t = 0 (constant of the motion when rotor_torque = 0)",
        "gamma": bar.gamma,
        "epsilon": {
            "value": case.epsilon,
            "accepted": list(EPSILON_RANGE),
            "tip_inertia_over_A": case.Iy / case.A,
            "note": "a bookkeeping parameter of Eq 14: physical results do not depend on it; "
            "the small parameter is the tip's inertia over A",
        },
        "barred": bar.as_dict(),
        "barred_initial": vars(barred_initial(case)),
        "warnings": case.warnings() + resonance,
    }
    print(json.dumps(info, indent=2, allow_nan=False))


def _resonance_warnings(case: Case) -> list[str]:
    """Where the KBM closed form is singular or refuses the case (gamma = 1, 3 gamma = 1)."""
    from dualspin import kbm

    out = []
    for variant in kbm.VARIANTS:
        try:
            kbm.solve_case(case, variant, allow_unmodelled=True)
        except ResonanceRefusal as exc:
            out.append(f"{exc.reason}{_opt_in_hint(exc)} (checked for 'dualspin kbm')")
    return out


# -- kbm ------------------------------------------------------------------------------------
def _add_kbm(sub) -> None:
    from dualspin import kbm

    k = sub.add_parser("kbm", help="evaluate the closed-form KBM solution of a case",
                       description="Evaluate the first-order KBM solution (Eqs 22-60) on "
                       "tau = 0, dtau, ..., tau_end and write tau, wx_bar, wy_bar, wz_bar, "
                       "alpha_bar (Eq 14 units), or print its constants and coefficients.",
                       formatter_class=_formatter)
    _add_case(k)
    k.add_argument("--variant", default="derived", choices=kbm.VARIANTS,
                   help="printed: the paper's formulas; derived: the consistent re-derivation; "
                   "improved: derived with the exact linearised frequencies")
    k.add_argument("--tau-end", type=float, default=200.0, help="end of the tau grid (Eq 14)")
    k.add_argument("--dtau", type=float, default=0.5, help="step of the tau grid")
    k.add_argument("--out", help=f"table {TABLE_SUFFIXES}: {', '.join(KBM_COLUMNS)}")
    k.add_argument("--coefficients", action="store_true",
                   help="print the constants and coefficients as JSON instead of a table")
    _add_kbm_guard(k)
    _add_limits(k)


def _kbm(args) -> None:
    import pandas as pd

    from dualspin.model.integrate import time_grid

    if args.coefficients == (args.out is not None):
        raise ParameterError("--out", "give either --out FILE or --coefficients")
    if not args.coefficients:
        rows = _rows(args.tau_end, args.dtau, "--tau-end", "--dtau", len(KBM_COLUMNS),
                     args.max_rows)
        tau = time_grid(args.tau_end, args.dtau, key="--tau-end", step_key="--dtau")
    outputs = _outputs(args, ("--out", TABLE_SUFFIXES))
    case = _load(args)
    sol = _kbm_solution(case, args.variant, args.allow_near_resonance)
    if args.coefficients:
        values = {**sol.constants, **sol.coefficients}
        print(json.dumps({k: float(np.asarray(v)) for k, v in values.items()}, indent=2,
                         allow_nan=False))
        return
    t0 = time.perf_counter()
    ev = sol.evaluate(tau)
    df = pd.DataFrame({"tau": tau, **{c: ev[c] for c in KBM_COLUMNS[1:]}})
    _require_finite_table(df, "--out")
    with atomic_paths(outputs["--out"]) as (tmp,):
        save_table(df, tmp, outputs["--out"].suffix)
    _summary(outputs.values(), rows, time.perf_counter() - t0)


# -- design and map -------------------------------------------------------------------------
def _add_tip_search(p, n: int) -> None:
    from dualspin import kbm
    from dualspin.model.shapes import MODEL_NAMES

    _add_case(p)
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


def _tip_search(args, files) -> tuple:
    """Checked axes, tolerances and output paths of design/map; then the case and tip."""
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
    _tolerances(args)
    for name in files:
        check_output_path(Path(args.out_dir) / name, "--out-dir", (Path(name).suffix,))
    case = _load(args)
    tip = TipFamily.of(case, args.mass, args.density, args.model, key="--")
    return case, tip, axes, Integrator("DOP853", args.rtol, args.atol)


def _add_design(sub) -> None:
    d = sub.add_parser(
        "design", formatter_class=_formatter,
        help="search the tip shape for local minima of the perturbation and of the peak "
        "nutation (closed form), confirmed with the full equations",
        description="Search the tip shape (k1, k2) of the case's tip family for local minima "
        "of the paper's perturbation measure (RMS of the Omega_x coefficients) and of the peak "
        "nutation angle, with the closed form where it is valid; confirm the best candidates "
        "with the full equations. Writes design.json, design_grid.parquet, design.pdf/.png "
        "and design_best.rrd (the best design's recording) into --out-dir.")
    _add_tip_search(d, n=39)
    d.add_argument("--cut-n", type=int, default=381, help="samples of the line k1 = 0")
    d.add_argument("--candidates", type=int, default=3,
                   help="minima per objective and search confirmed with the full equations")
    d.add_argument("--tau-end", type=float, default=200.0,
                   help="tau window of both objectives and of the confirmation")
    d.add_argument("--dtau", type=float, default=0.5, help="step of that window")
    d.add_argument("--no-rrd", action="store_true", help="skip the best design's recording")
    _add_live(d)


def _design(args) -> None:
    from dualspin.analysis.design import STENCIL, minima_table
    from dualspin.model.integrate import time_grid
    from dualspin.output import commands

    if not 1 <= args.candidates <= 20:
        raise ParameterError("--candidates", f"must be in [1, 20], got {args.candidates}")
    samples = len(time_grid(args.tau_end, args.dtau, key="--tau-end", step_key="--dtau"))
    commands.guard_numerical(4 * args.candidates * STENCIL**2, samples, "--tau-end")
    live = _live(args)
    if args.no_rrd and live.active:
        raise ParameterError("--no-rrd", "streaming needs the recording; drop --no-rrd")
    paths = commands.DesignPaths.in_dir(args.out_dir, "design", rrd=not args.no_rrd)
    files = [p.name for p in (paths.json, paths.grid, paths.pdf, paths.png, paths.rrd) if p]
    case, tip, (k1, k2), integ = _tip_search(args, files)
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
    _summary([Path(args.out_dir) / f for f in files], len(table), time.perf_counter() - t0,
             " (minima)")


def _add_map(sub) -> None:
    m = sub.add_parser(
        "map", formatter_class=_formatter,
        help="the KBM perturbation map (Figs 3-4) and, with --numerical, the full-equation "
        "validity map over (k1, k2)",
        description="Map the closed form's perturbation measure over the tip shape (Fig 3), "
        "its cut k1 = 0 with the local minima (Fig 4) and, with --numerical, where the closed "
        "form agrees with the full equations (validity map), for the case's tip family.")
    _add_tip_search(m, n=101)
    m.add_argument("--cut-n", type=int, default=1901, help="samples of the line k1 = 0 (Fig 4)")
    m.add_argument("--numerical", action="store_true",
                   help="also integrate the full equations on a --numerical-n grid")
    m.add_argument("--numerical-n", type=int, default=21, help="points per axis (--numerical)")
    m.add_argument("--tau-end", type=float, default=200.0, help="window of --numerical")
    m.add_argument("--dtau", type=float, default=0.5, help="step of that window")


def _map(args) -> None:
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
    case, tip, (k1, k2), integ = _tip_search(args, files)
    t0 = time.perf_counter()
    info = commands.run_map(case, tip, k1, k2, args.cut_n, args.variant, args.out_dir,
                         numerical, integ)
    print(json.dumps(info["fig4"], indent=2, default=str))
    _summary([Path(args.out_dir) / f for f in files], args.n**2, time.perf_counter() - t0,
             " (map points)")


# -- view -----------------------------------------------------------------------------------
def _add_view(sub) -> None:
    v = sub.add_parser("view", help="open a .rrd recording in the Rerun viewer",
                       description="Open a recording written by 'simulate --rrd' or the "
                       "pipeline in the Rerun viewer (or explain how, without a display).",
                       formatter_class=_formatter)
    v.add_argument("rrd", help="recording file (.rrd)")


def _view(args) -> None:
    from dualspin.output.recording import view

    view(args.rrd, key="rrd")


COMMANDS = {  # name -> (declare arguments, run)
    "simulate": (_add_simulate, _simulate),
    "check": (_add_check, _check),
    "kbm": (_add_kbm, _kbm),
    "design": (_add_design, _design),
    "map": (_add_map, _map),
    "view": (_add_view, _view),
}


def build_parser() -> argparse.ArgumentParser:
    """The ``dualspin`` argument parser: every subcommand with its options and defaults.

    Returns
    -------
    argparse.ArgumentParser
        A parser whose errors raise :class:`~dualspin.errors.ParameterError` naming the flag
        (``main`` maps them to one line and exit 2). The documentation's command-line
        reference is generated from it.
    """
    p = _Parser(prog="dualspin", formatter_class=_formatter,
                description="Integrate, check and solve dual-spin satellite cases (Stabb & "
                "Schlack 1993); bad input stops with one line and exit code 2.")
    p.add_argument("--version", action="version", version=f"dualspin {dualspin.__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser,
                           metavar="COMMAND")
    for add, _ in COMMANDS.values():
        add(sub)
    return p


def _error(exc: Exception) -> None:
    """One line on stderr, whatever the message holds (a key typed with a line break)."""
    text = str(exc).replace("\r", "\\r").replace("\n", "\\n")
    with contextlib.suppress(OSError):  # stderr itself gone: nothing left to tell
        print(f"dualspin: error: {text}", file=sys.stderr, flush=True)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A numpy or scipy warning as one ``dualspin: warning:`` line, not its source line."""
    _warn(f"{category.__name__}: {message}".replace("\n", " "))


class _Stdout:
    """sys.stdout whose write errors are :class:`StdoutError` (a broken pipe stays
    BrokenPipeError), so that they are told apart from an output file's."""

    def __init__(self, stream):
        self.stream = stream

    def write(self, text: str) -> int:
        try:
            return self.stream.write(text)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StdoutError(f"stdout: {exc.strerror or exc}") from None

    def flush(self) -> None:
        try:
            self.stream.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StdoutError(f"stdout: {exc.strerror or exc}") from None

    def __getattr__(self, name):
        return getattr(self.stream, name)


class StdoutError(DualspinError):
    """Writing the command's stdout failed (a full disk, a closed descriptor)."""


def _discard_stdout() -> None:
    """Point fd 1 at /dev/null so that the interpreter's final flush cannot fail again."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def _interrupted(exc: BaseException) -> int:
    with contextlib.suppress(OSError):
        print("dualspin: interrupted; no output written", file=sys.stderr)
    return interrupted_code(exc)


def main(argv=None) -> int:
    """Run one command; return its exit status (0, 1 failed, 2 bad input, 130 interrupted,
    141 stdout closed by its reader, 143 terminated)."""
    real_stdout = sys.stdout
    sys.stdout = _Stdout(real_stdout)
    try:
        with interruptible(), warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.showwarning = _show_warning
            args = build_parser().parse_args(argv)
            COMMANDS[args.command][1](args)
            sys.stdout.flush()
    except SystemExit as exc:  # --help, --version
        return exc.code if isinstance(exc.code, int) else 0
    except ParameterError as exc:
        _error(exc)
        return EXIT_USAGE
    except BrokenPipeError:  # the reader went away (`dualspin check c.yaml | head -1`)
        sys.stdout = real_stdout
        _discard_stdout()
        return EXIT_BROKEN_PIPE
    except StdoutError as exc:
        sys.stdout = real_stdout
        _discard_stdout()
        _error(exc)
        return 1
    except DualspinError as exc:
        _error(exc)
        return 1
    except Exception as exc:  # an interrupt that surfaced as another error
        if not RECEIVED:
            raise
        return _interrupted(exc)
    except KeyboardInterrupt as exc:
        return _interrupted(exc)
    finally:
        if isinstance(sys.stdout, _Stdout):
            sys.stdout = real_stdout
    return 0


