"""Peak nutation angle over (k1, k2) from the KBM series."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.sweep import nutation_map
from dualspin.io import write_table
from dualspin.model.parameters import load_case

with script_log(snakemake):
    p = snakemake.params
    table = nutation_map(
        load_case(snakemake.input.case),
        p.sweep,
        p.model,
        p.pointing["map_tau_end"],
        p.pointing["map_dtau"],
    )
    write_table(table, snakemake.output.table)
