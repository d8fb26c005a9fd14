"""Compile the KBM map kernels once per run (numba's disk cache), before the sweep's jobs.

A one-row map of every variant, with the argument types of the sweep's chunks (parameter
arrays, scalar initial state), so that the parallel chunks load the compiled loops from the
cache instead of each compiling them.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

import numba
from _common import script_log

from dualspin.analysis.sweep import map_chunk
from dualspin.io import write_json
from dualspin.model.parameters import load_case

with script_log(snakemake):
    sweep = snakemake.params.sweep
    tiny = {
        **sweep,
        "k1": {**sweep["k1"], "n": 1},
        "k2": {**sweep["k2"], "n": min(sweep["k2"]["n"], 2)},  # arrays where the map has them
        "shape_models": sweep["shape_models"][:1],
    }
    map_chunk(load_case(snakemake.input.case), tiny, 1, 1)
    write_json({"variants": list(sweep["variants"]), "numba": numba.__version__},
               snakemake.output.kernels)
