"""One chunk of the KBM map over (k1, k2)."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.sweep import map_chunk
from dualspin.io import write_table
from dualspin.model.parameters import load_case

with script_log(snakemake):
    i, n = map(int, snakemake.wildcards.scatteritem.split("-of-"))
    case = load_case(snakemake.input.case)
    write_table(map_chunk(case, snakemake.params.sweep, i, n), snakemake.output.table)
