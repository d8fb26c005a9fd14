# Only used with `snakemake --sdm conda` (ignored in the default local run, which uses the
# pinned virtual environment of bootstrap.py). Versions follow requirements.lock.
channels: [conda-forge, nodefaults]
dependencies:
  - python=3.11
  - numpy=2.4.6
  - scipy=1.17.1
  - pandas=3.0.3
  - pyarrow=26.0.1
  - matplotlib-base=3.10.9
  - sympy=1.14.0
  - numba=0.68.1
  - pyyaml
  - pip
  - pip:
      - rerun-sdk==0.41.0
      - -e ../..
