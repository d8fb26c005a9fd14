"""Write results/claims.json: every claim's verdict and numbers (the glance figure's table)."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.io import write_json
from dualspin.output.report import build_claims_table

with script_log(snakemake):
    paths = dict(snakemake.input.items())
    paths["peer"] = list(snakemake.input.peer)
    write_json(build_claims_table(paths, snakemake.params.config), snakemake.output.table)
