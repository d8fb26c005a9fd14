"""One case on one tau window: numerical vs every KBM variant vs the unperturbed solution."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.validation import comparison_table
from dualspin.io import write_table
from dualspin.model.integrate import Integrator
from dualspin.model.parameters import load_case

with script_log(snakemake):
    p = snakemake.params
    table = comparison_table(
        load_case(snakemake.input.case),
        p.tau_end,
        p.dtau,
        Integrator(**p.integrator),
        tuple(p.boresight),
    )
    write_table(table, snakemake.output.table)
