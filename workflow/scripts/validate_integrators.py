"""Integrator gate: the settings every integrating rule uses, against a tighter reference.

Runs the ``used`` rows of the convergence table (config.integrator through solve_ivp and
the batch path); a verdict that fails raises before any output is written. The reference
trajectories are written for the method study (integrator_study), which reuses them.
"""

import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

import pandas as pd
from _common import script_log

from dualspin.analysis.validation import (
    integrator_convergence,
    reference_integrator,
    reference_trajectory,
    require,
    verdict,
)
from dualspin.io import write_json, write_table
from dualspin.model.integrate import Integrator
from dualspin.model.parameters import load_case

with script_log(snakemake):
    v = snakemake.params.validation
    used = Integrator(**snakemake.params.integrator)
    reference = reference_integrator(v["methods"], v["rtols"], used)
    tables, references = [], []
    for path in snakemake.input.cases:
        case = load_case(path)
        ref = reference_trajectory(case, v["t_end"], v["dt"], reference)
        tables.append(
            integrator_convergence(
                case, v["methods"], v["rtols"], v["t_end"], v["dt"], used,
                roles=("used",), reference=ref,
            )
        )
        references.append(ref.assign(case=case.name))
    table = pd.concat(tables, ignore_index=True)
    result = verdict(table, v["error_growth"], v["drift_bound"], v["truth_accuracy"])
    logging.info("verdict: %s", result)
    require(result)  # raises before any output is written: later stages never see a failed run
    write_table(table, snakemake.output.table)
    write_table(pd.concat(references, ignore_index=True), snakemake.output.reference)
    write_json(result, snakemake.output.verdict)
