"""Merge the audits into checks.json and the errata table."""

import json
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.audit.errata import merge, render_errata
from dualspin.io import write_json, write_text

with script_log(snakemake):
    eom = json.loads(open(snakemake.input.eom).read())
    kbm = json.loads(open(snakemake.input.kbm).read())
    checks = merge(eom, kbm)
    write_json(checks, snakemake.output.checks)
    write_text(render_errata(checks, eom, kbm), snakemake.output.errata)
