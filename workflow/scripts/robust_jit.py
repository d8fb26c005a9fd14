"""Compile the robust search's screening kernels once per run (numba's disk cache).

One screened point of each spec's base case per closed-form variant the specs use, with the
argument types of the search (:func:`dualspin.kbm.screen.screen` hands its loop contiguous
float arrays), so that parallel searches load the compiled loop instead of each compiling it.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

import numba
from _common import script_log

from dualspin.analysis.robust import load_spec
from dualspin.io import write_json
from dualspin.kbm.screen import screen
from dualspin.model.scaling import barred, barred_initial

with script_log(snakemake):
    specs = {spec.variant: spec for spec in map(load_spec, snakemake.input.specs)}
    for variant, spec in sorted(specs.items()):
        screen(barred(spec.base).__dict__, barred_initial(spec.base), variant)
    write_json({"variants": sorted(specs), "numba": numba.__version__},
               snakemake.output.kernels)
