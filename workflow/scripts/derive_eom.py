"""Equations of motion re-derived and compared with Eqs 7-11, 15-19, 21 (fails on a tie break)."""

import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.audit.errata import eom_audit
from dualspin.io import write_json
from dualspin.model.parameters import load_case

with script_log(snakemake):
    audit = eom_audit(load_case(snakemake.input.case), snakemake.params.t_end)
    logging.info("numeric tie: %s", audit["numeric_tie"])
    write_json(audit, snakemake.output.json)
