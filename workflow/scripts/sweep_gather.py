"""Gather sweep chunks into one sorted table."""

import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.sweep import gather
from dualspin.io import read_table, write_table

with script_log(snakemake):
    table = gather([read_table(p) for p in snakemake.input.chunks])
    logging.info("%d rows from %d chunks", len(table), len(snakemake.input.chunks))
    write_table(table, snakemake.output.table)
