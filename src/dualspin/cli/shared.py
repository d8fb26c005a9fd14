"""What every subcommand shares: the parser classes, the common arguments, the flag checks
and the mapping of library errors (naming case keys or parameters) to one-line errors naming
flags.

Nothing here imports scipy, pandas or numba at module level: the flag checks run before them.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dualspin.errors import DualspinError, KBMRefusal, ParameterError
from dualspin.io import check_output_path

if TYPE_CHECKING:  # scipy and pandas are imported after the flags are checked
    import pandas as pd

    from dualspin.model.parameters import Case
    from dualspin.output.recording import Live

MAX_ROWS = 2_000_000  # default --max-rows: 2e6 rows x 20 columns x 8 B = 320 MB in memory
MAX_MINUTES = 60.0  # default --max-minutes
PROGRESS_AFTER = 3.0  # show a progress bar on a terminal for runs estimated longer [s]
WATCHDOG_FACTOR, WATCHDOG_FLOOR = 20.0, 120.0  # a run may take 20x its estimate, >= 2 min


class Parser(argparse.ArgumentParser):
    """An argument parser whose own errors raise :class:`~dualspin.errors.ParameterError`
    naming the flag (one line, exit 2), instead of printing the usage and exiting."""

    def error(self, message):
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


class Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows defaults, except the uninformative None and False of optional values/switches."""

    def _get_help_string(self, action):
        if action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)


def formatter(prog: str) -> Formatter:
    """The help formatter of every parser (``formatter_class=formatter``)."""
    return Formatter(prog, max_help_position=30)


# -- shared argument declarations ---------------------------------------------------------
def add_case(p: argparse.ArgumentParser) -> None:
    """Declare the positional case file."""
    p.add_argument("case", help="case YAML file (see README: 'Using the library with your own "
                   "spacecraft')")


def add_kbm_guard(p: argparse.ArgumentParser) -> None:
    """Declare ``--allow-near-resonance`` (the library's ``allow_near_resonance``)."""
    p.add_argument("--allow-near-resonance", action="store_true",
                   help="evaluate the closed form even where its first-order terms are not small "
                   "against the zeroth order (near the gamma = 1 resonance)")


def add_limits(p: argparse.ArgumentParser) -> None:
    """Declare ``--max-rows`` (checked by :func:`rows`)."""
    p.add_argument("--max-rows", type=float, default=MAX_ROWS,
                   help="refuse to start when the output table would have more rows")


def add_live(p: argparse.ArgumentParser) -> None:
    """Declare the live destinations ``--spawn | --connect URL | --serve PORT``."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--spawn", action="store_true",
                   help="stream the recording to a new local Rerun Viewer while it runs")
    g.add_argument("--connect", metavar="URL", help="stream the recording to a running viewer "
                   "or server, e.g. rerun+http://127.0.0.1:9876/proxy")
    g.add_argument("--serve", type=int, metavar="PORT", help="serve the recording over gRPC "
                   "on 127.0.0.1:PORT while it runs and afterwards, until interrupted")


# -- shared checks --------------------------------------------------------------------------
def positive(value: float, flag: str) -> float:
    """``value`` if it is a finite number > 0; else a ParameterError naming ``flag``."""
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(flag, f"must be a finite number > 0, got {value}")
    return value


def rows(end: float, step: float, end_flag: str, step_flag: str, columns: int,
         max_rows: float) -> int:
    """Rows of the grid 0, step, ..., end, refused above ``max_rows`` (before any work).

    Parameters
    ----------
    end, step : float
        End and step of the grid (the unit of the flags: s or tau).
    end_flag, step_flag : str
        The flags the two values came from (named by the refusals).
    columns : int
        Columns of the output table (for the size in the message).
    max_rows : float
        The ``--max-rows`` value: a whole number >= 2.

    Returns
    -------
    int
        The number of rows.
    """
    positive(end, end_flag)
    positive(step, step_flag)
    if not (max_rows >= 2 and float(max_rows).is_integer()):
        raise ParameterError("--max-rows", f"must be a whole number >= 2, got {max_rows:g}")
    n = end / step + 1
    if n > max_rows:
        size = n * columns * 8
        raise ParameterError(
            end_flag, f"{end:g} / {step_flag} {step:g} gives {n:.3g} rows x {columns} columns "
            f"= {human_bytes(size)}, above --max-rows {max_rows:.0f}: shorten {end_flag}, raise "
            f"{step_flag} or --max-rows")
    return int(round(n))


def tolerances(args: argparse.Namespace) -> None:
    """``--rtol`` and ``--atol`` in (0, 1), ``--rtol`` not below what the integrators honour."""
    from dualspin.model.integrate import MIN_RTOL

    for flag in ("--rtol", "--atol"):
        v = getattr(args, flag[2:])
        if not 0 < v < 1:
            raise ParameterError(flag, f"must be in (0, 1), got {v}")
    if args.rtol < MIN_RTOL:
        raise ParameterError("--rtol", f"{args.rtol:g} is below {MIN_RTOL:.3g}, the least "
                             "relative tolerance the integrators honour")


def human_bytes(n: float) -> str:
    """A size in bytes as ``'320 MB'`` (decimal units)."""
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.3g} {unit}"
        n /= 1000
    raise AssertionError


def duration(seconds: float) -> str:
    """A duration [s] as ``'12 s'``, ``'3.5 min'`` or ``'2.1 h'``."""
    if seconds < 120:
        return f"{seconds:.2g} s"
    if seconds < 7200:
        return f"{seconds / 60:.2g} min"
    return f"{seconds / 3600:.3g} h"


def watchdog_seconds(estimate: float) -> float:
    """How long [s] a run estimated at ``estimate`` seconds may take before it is stopped."""
    return max(WATCHDOG_FACTOR * estimate, WATCHDOG_FLOOR)


@contextlib.contextmanager
def watchdog(estimate: float):
    """Map a run stopped by its deadline to one line with the budget and the estimate [s]."""
    from dualspin.model.integrate import RunTimeExceeded

    try:
        yield
    except RunTimeExceeded as exc:
        raise DualspinError(
            f"{exc} of {duration(watchdog_seconds(estimate))} (the estimate "
            f"{duration(estimate)} x {WATCHDOG_FACTOR:g}, at least "
            f"{duration(WATCHDOG_FLOOR)}); nothing written") from None


def outputs(args: argparse.Namespace, *flags_suffixes) -> dict[str, Path]:
    """Checked output paths by flag, from ``(flag, suffixes)`` pairs (flags whose value is
    None are skipped); two flags naming the same file are refused."""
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


def warn(message: str) -> None:
    """One ``dualspin: warning:`` line on stderr."""
    print(f"dualspin: warning: {message}", file=sys.stderr)


def load(args: argparse.Namespace) -> Case:
    """The case of ``args.case``, with Eq 14 quantities finite; realisability warnings on
    stderr."""
    from dualspin.model.parameters import load_case
    from dualspin.model.scaling import require_finite

    case = load_case(args.case)
    require_finite(case)
    for w in case.warnings():
        warn(w)
    return case


def kbm_solution(case: Case, variant: str, allow_near_resonance: bool = False,
                 skip_flag: str | None = None):
    """The KBM solution of a case; the library's refusal (naming the case key) with the
    flags that act on it (and ``skip_flag``, which does without it, if the command has one)."""
    from dualspin import kbm

    hint = (f"; pass {skip_flag} to record without the KBM overlays" if skip_flag
            else "; integrate the case with 'dualspin simulate' instead")
    try:
        return kbm.solve_case(case, variant, allow_near_resonance=allow_near_resonance)
    except KBMRefusal as exc:
        raise ParameterError(exc.key, f"{exc.reason}{opt_in_hint(exc)}{hint}") from None


def opt_in_hint(exc: KBMRefusal) -> str:
    """The flag of the library's opt-in keyword, if the command line has one."""
    return ("; --allow-near-resonance evaluates it anyway"
            if exc.opt_in == "allow_near_resonance" else "")


def live(args: argparse.Namespace) -> Live:
    """The live destinations of ``--spawn/--connect/--serve``, checked before any work (the
    port free, the server reachable); the library's parameter names mapped to the flags."""
    from dualspin.output.recording import Live

    try:
        out = Live(spawn=args.spawn, connect=args.connect, serve=args.serve)
        out.check()
    except ParameterError as exc:  # Live names its parameters; here they are flags
        raise ParameterError(f"--{exc.key}", exc.reason) from None
    return out


def require_finite_table(df: pd.DataFrame, flag: str) -> None:
    """Refuse to write a table with a non-finite value (one line naming ``flag``)."""
    bad = [c for c in df.columns if not np.all(np.isfinite(df[c].to_numpy(dtype=float)))]
    if bad:
        raise DualspinError(f"{flag}: column {bad[0]} is not finite; nothing written")


def summary(paths, n_rows: int, seconds: float, extra: str = "") -> None:
    """The one success line on stderr: the files written, their rows and the time [s]."""
    names = ", ".join(str(p) for p in paths)
    print(f"dualspin: wrote {names}: {n_rows} rows{extra}, {seconds:.2f} s", file=sys.stderr)


@contextlib.contextmanager
def progress(total: float, estimate: float, unit: str):
    """A callable t -> None driving a tqdm bar on stderr (only on a terminal, and only for
    runs estimated longer than :data:`PROGRESS_AFTER` seconds); None otherwise."""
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
