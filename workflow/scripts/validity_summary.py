"""Where the closed form can be trusted: the validity map summarised at the trust level."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.validation import trust_summary
from dualspin.io import read_table, write_json

with script_log(snakemake):
    p = snakemake.params
    summary = trust_summary(read_table(snakemake.input.table), p.shape_model, p.trust)
    write_json(summary, snakemake.output.summary)
