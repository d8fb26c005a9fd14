"""Compile the batch integrator's kernel once per run (numba's disk cache).

One short trajectory of the run's case through :func:`dualspin.model.batch.integrate_batch`
(which hands its kernel the same array types for every call), so that the jobs that start
in parallel load the compiled kernel instead of each compiling it.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

import numba
import numpy as np
from _common import script_log

from dualspin.io import write_json
from dualspin.model.batch import integrate_batch, params_from_cases, until_from_cases, y0_from_cases
from dualspin.model.parameters import load_case

with script_log(snakemake):
    cases = [load_case(snakemake.input.case)]
    integrate_batch(params_from_cases(cases), y0_from_cases(cases), np.array([[0.0, 1.0]]),
                    until=until_from_cases(cases))
    write_json({"numba": numba.__version__}, snakemake.output.kernel)
