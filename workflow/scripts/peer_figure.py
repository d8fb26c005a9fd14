"""Draw the Basilisk peer figure from the per-case difference tables and summaries."""

import json
import logging
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.io import read_table, write_json
from dualspin.output.figures.peer import fig_peer

with script_log(snakemake):
    names = [Path(p).stem for p in snakemake.input.summaries]
    summaries = {
        n: json.loads(Path(p).read_text())
        for n, p in zip(names, snakemake.input.summaries, strict=True)
    }
    tables = {n: read_table(p) for n, p in zip(names, snakemake.input.tables, strict=True)}
    info = fig_peer(tables, summaries, snakemake.output.pdf, snakemake.output.png)
    logging.info("fig_peer: %s", info)
    write_json(info, snakemake.output.info)
