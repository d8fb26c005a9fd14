"""One case in Basilisk against dualspin: difference table and summary with the verdict."""

import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.peer import study
from dualspin.io import write_json, write_table
from dualspin.model.integrate import Integrator
from dualspin.model.parameters import load_case

with script_log(snakemake):
    integrator = Integrator(**snakemake.params.integrator)
    table, summary = study(load_case(snakemake.input.case), snakemake.params.peer, integrator)
    logging.info(
        "verdict %s: max rate difference %.3e rad/s", summary["verdict"], summary["max_rate_diff"]
    )
    write_table(table, snakemake.output.table)
    write_json(summary, snakemake.output.summary)
