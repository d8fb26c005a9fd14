"""Integrator validation: convergence table, invariant drift and a verdict (fails the rule)."""

import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

import pandas as pd
from _common import script_log

from dualspin.analysis.validation import integrator_convergence, require, verdict
from dualspin.io import write_json, write_table
from dualspin.model.integrate import Integrator
from dualspin.model.parameters import load_case

with script_log(snakemake):
    v = snakemake.params.validation
    used = Integrator(**snakemake.params.integrator)
    table = pd.concat(
        [
            integrator_convergence(
                load_case(p), v["methods"], v["rtols"], v["t_end"], v["dt"], used
            )
            for p in snakemake.input.cases
        ],
        ignore_index=True,
    )
    result = verdict(table, v["error_growth"], v["drift_bound"], v["truth_accuracy"])
    logging.info("verdict: %s", result)
    require(result)  # raises before any output is written: later stages never see a failed run
    write_table(table, snakemake.output.table)
    write_json(result, snakemake.output.verdict)
