"""The paper's statements on Figs 5-8 as numbers: errors, Fig 7's overestimate, frequencies."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.validation import fit_metrics, frequency_table
from dualspin.io import read_table, write_table
from dualspin.model.parameters import load_case

with script_log(snakemake):
    long = read_table(snakemake.input.long)
    write_table(fit_metrics(read_table(snakemake.input.figure)), snakemake.output.fit)
    write_table(fit_metrics(long), snakemake.output.fit_long)
    frequencies = frequency_table(load_case(snakemake.input.case), long)
    write_table(frequencies, snakemake.output.frequencies)
