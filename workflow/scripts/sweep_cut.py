"""Fig 4 data: the cut k1 = 0 and its local minima."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.sweep import cut, minima_table
from dualspin.io import write_json, write_table
from dualspin.model.parameters import load_case

with script_log(snakemake):
    case = load_case(snakemake.input.case)
    table = cut(case, snakemake.params.sweep)
    write_table(table, snakemake.output.table)
    write_json(minima_table(case, table, snakemake.params.sweep), snakemake.output.minimum)
