"""Eq 63 checked: the tip inertias each shape model gives at k1 = 0, k2 = -0.25."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.io import write_json
from dualspin.model.shapes import eq63_check

with script_log(snakemake):
    write_json(eq63_check(snakemake.params.mass, snakemake.params.density), snakemake.output.json)
