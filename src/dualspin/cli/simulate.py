"""``dualspin simulate``: integrate the full equations of a case and write its trajectory
table, optionally with its Rerun recording, streamed live."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dualspin.cli import shared
from dualspin.errors import ParameterError
from dualspin.io import TABLE_SUFFIXES, atomic_paths, save_table

if TYPE_CHECKING:
    import pandas as pd

    from dualspin.model.parameters import Case


def add(sub) -> None:
    """Declare the ``simulate`` subcommand and its arguments on ``sub`` (subparsers)."""
    from dualspin.analysis.pointing import DEFAULT_BORESIGHT
    from dualspin.model.integrate import METHODS, Integrator

    s = sub.add_parser("simulate", help="integrate the full equations of motion of a case",
                       description="Integrate the full equations (Eqs 7-11) on t = 0, dt, ..., "
                       "t_end and write the trajectory table (columns: see README).",
                       formatter_class=shared.formatter)
    shared.add_case(s)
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
    shared.add_kbm_guard(s)
    shared.add_limits(s)
    s.add_argument("--max-minutes", type=float, default=shared.MAX_MINUTES,
                   help="refuse to start when the estimated run time is longer")
    shared.add_live(s)


def run(args: argparse.Namespace) -> None:
    """Run ``dualspin simulate``: every check first, then the integration, then the outputs
    written together."""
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

    rows = shared.rows(args.t_end, args.dt, "--t-end", "--dt",
                       len(COLUMNS) + len(QUAT_COLUMNS) + 2, args.max_rows)
    time_grid(args.t_end, args.dt, key="--t-end", step_key="--dt")
    shared.tolerances(args)
    if not (np.all(np.isfinite(args.boresight)) and np.any(np.asarray(args.boresight) != 0)):
        raise ParameterError("--boresight", "must be a finite nonzero vector")
    shared.positive(args.max_minutes, "--max-minutes")
    outputs = shared.outputs(args, ("--out", TABLE_SUFFIXES), ("--rrd", (".rrd",)))
    live = shared.live(args)
    case = shared.load(args)
    integ = Integrator(args.method, args.rtol, args.atol)
    with_kbm = ("--rrd" in outputs or live.active) and not args.no_kbm
    if with_kbm:
        for variant in kbm.VARIANTS:
            shared.kbm_solution(case, variant, args.allow_near_resonance, skip_flag="--no-kbm")
    estimate = estimate_seconds(case, args.t_end, integ)
    if estimate > 60 * args.max_minutes:
        raise ParameterError("--t-end", f"estimated run time {shared.duration(estimate)} for "
                             f"{args.t_end:g} s of this case is above --max-minutes "
                             f"{args.max_minutes:g}")

    t0 = time.perf_counter()
    deadline = time.monotonic() + shared.watchdog_seconds(estimate)
    if live.active:  # integrated in segments, each recorded and streamed as it is done
        from dualspin.output.recording import record_run

        with shared.watchdog(estimate), atomic_paths(*outputs.values()) as tmps:
            df = record_run(tmps[1] if "--rrd" in outputs else None, case,
                            time_grid(args.t_end, args.dt), integ,
                            variants=kbm.VARIANTS if with_kbm else (), live=live,
                            boresight=tuple(args.boresight), deadline=deadline)
            shared.require_finite_table(df, "--out")
            save_table(df, tmps[0], outputs["--out"].suffix)
        shared.summary(outputs.values(), rows, time.perf_counter() - t0, ", streamed")
        return
    with shared.watchdog(estimate), shared.progress(args.t_end, estimate, "s") as progress:
        df = simulate(case, args.t_end, args.dt, integ, attitude=True, progress=progress,
                      deadline=deadline)
    df = add_pointing_columns(df, case, boresight=tuple(args.boresight))
    shared.require_finite_table(df, "--out")
    with atomic_paths(*outputs.values()) as tmps:
        save_table(df, tmps[0], outputs["--out"].suffix)
        if "--rrd" in outputs:
            _record(tmps[1], case, df, integ, with_kbm, args.allow_near_resonance)
    drift = invariant_drift(df)
    shared.summary(outputs.values(), rows, time.perf_counter() - t0,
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
