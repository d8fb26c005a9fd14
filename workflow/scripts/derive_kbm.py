"""The KBM solution re-derived and compared with Eqs 22-60 (fails on a tie break)."""

import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.audit.errata import kbm_audit
from dualspin.io import write_json

with script_log(snakemake):
    audit = kbm_audit()
    logging.info("numeric tie: %s", audit["numeric_tie"])
    write_json(audit, snakemake.output.json)
