"""One chunk of the numerical validity map (full equations vs KBM)."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.sweep import numerical_map_chunk
from dualspin.io import write_table
from dualspin.model.parameters import load_case

with script_log(snakemake):
    i, n = map(int, snakemake.wildcards.scatteritem.split("-of-"))
    integ = snakemake.params.integrator
    table = numerical_map_chunk(
        load_case(snakemake.input.case),
        snakemake.params.sweep,
        snakemake.params.numerical_map,
        integ["rtol"],
        integ["atol"],
        i,
        n,
        threads=snakemake.threads,
    )
    write_table(table, snakemake.output.table)
