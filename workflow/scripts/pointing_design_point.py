"""The least peak nutation of the closed form along k1 = 0 (the pointing design point)."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.pointing import least_nutation_on_cut
from dualspin.io import read_table, write_json
from dualspin.model.parameters import load_case

with script_log(snakemake):
    fig = snakemake.params.figures
    point = least_nutation_on_cut(read_table(snakemake.input.table),
                                  load_case(snakemake.input.case), fig["shape_model"],
                                  fig["variant"])
    write_json(point, snakemake.output.json)
