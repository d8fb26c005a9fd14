"""Order of accuracy in epsilon (barred parameters and initial state held fixed)."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.validation import epsilon_slopes, epsilon_study
from dualspin.io import write_table
from dualspin.model.integrate import Integrator
from dualspin.model.parameters import load_case

with script_log(snakemake):
    s = snakemake.params.study
    table = epsilon_study(
        load_case(snakemake.input.case),
        s["epsilons"],
        s["tau_window"],
        s["dtau"],
        Integrator(**snakemake.params.integrator),
    )
    write_table(table, snakemake.output.table)
    write_table(epsilon_slopes(table), snakemake.output.slopes)
