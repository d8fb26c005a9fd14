"""Integrator study: methods x tolerances against the gate's references; the full table.

The study rows of the convergence table, then the gate's rows of the settings in use; the
verdict over the whole table fails the rule (no table written) when a run breaks its bound.
"""

import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

import pandas as pd
from _common import script_log

from dualspin.analysis.validation import integrator_convergence, require, verdict
from dualspin.io import read_table, write_table
from dualspin.model.integrate import Integrator
from dualspin.model.parameters import load_case

with script_log(snakemake):
    v = snakemake.params.validation
    used = Integrator(**snakemake.params.integrator)
    references = read_table(snakemake.input.reference)
    gate = pd.read_csv(snakemake.input.gate)
    tables = []
    for path in snakemake.input.cases:
        case = load_case(path)
        ref = references[references.case == case.name].drop(columns="case")
        study = integrator_convergence(
            case, v["methods"], v["rtols"], v["t_end"], v["dt"], used,
            roles=("study",), reference=ref.reset_index(drop=True),
        )
        tables += [study, gate[gate.case == case.name]]
    table = pd.concat(tables, ignore_index=True)
    result = verdict(table, v["error_growth"], v["drift_bound"], v["truth_accuracy"])
    logging.info("verdict: %s", result)
    require(result)  # raises before the table is written
    write_table(table, snakemake.output.table)
