"""The SLURM run of the test session: a sub-DAG of the local run through a real scheduler.

A copy of the session's local run of the test DAG re-runs a sub-DAG with ``snakemake
--executor slurm``: the KBM sweep in 2 chunks instead of the test config's 3 (a scatter and its
gather; the gathered table must not depend on the chunking) with every figure and result that
reads the map, the recording of one validation case (forced) and the report.
"""

from __future__ import annotations

import importlib.util
import re
import shutil
import subprocess
import time
from pathlib import Path

from workflow_run import smk

TIMEOUT_S = 900
# The sub-DAG: the KBM sweep forced in 2 chunks (its gather, the figures reading the map and
# the report follow) and the recording of one validation case forced. The copy's absolute
# source paths (the figure style) differ from the local run's: no re-run for a changed set of
# input files, so only what the forced jobs update runs again.
SUB_DAG = ("--set-scatter", "sweep=2", "--forcerun", "sweep_chunk", "results/rerun/far_box.rrd")
TRIGGERS = ("--rerun-triggers", "mtime", "params", "code")
SUBMITTED = re.compile(r"Job \d+ has been submitted with SLURM jobid (\d+) \(log: (\S+)\)")


def cluster_unavailable() -> str | None:
    """Why no SLURM cluster can run the test here, or None if one can."""
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        return "snakemake-executor-plugin-slurm is not installed (pip install -e '.[test]')"
    if shutil.which("sinfo") is None:
        return "SLURM is not installed (no sinfo); as root, ci/slurm-up.sh installs and starts it"
    res = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True)
    if res.returncode != 0:
        return f"no SLURM controller answers: {res.stderr.strip()[:200]}"
    if not {"idle", "mixed", "allocated"} & set(res.stdout.split()):
        return f"no SLURM node is up (sinfo states: {res.stdout.split()})"
    return None


def run_sub_dag(dest: Path, local: Path) -> None:
    """Copy ``local`` (a finished local run, untouched by tests) to ``dest/run`` and run the
    sub-DAG there through SLURM; Snakemake's output goes to ``dest/log.txt`` and the start
    time (s since the epoch) to ``dest/start.txt``, beside the run directory."""
    wd = dest / "run"
    shutil.copytree(local, wd, symlinks=True)  # outputs, logs and Snakemake's records
    args = ["--executor", "slurm", "--workflow-profile", str(wd / "profiles/slurm"), *SUB_DAG]
    args += TRIGGERS
    args += ["--jobs", "4", "--slurm-init-seconds-before-status-checks", "2"]
    args += ["--seconds-between-status-checks", "1", "--slurm-keep-successful-logs"]
    start = time.time()
    try:
        res = smk(wd, *args, check=False, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired as exc:
        log = exc.stderr or b""
        log = log.decode() if isinstance(log, bytes) else log
        ids = [m.group(1) for m in SUBMITTED.finditer(log)]
        subprocess.run(["scancel", *ids], check=False)
        raise AssertionError(f"SLURM run did not finish in {TIMEOUT_S} s: {log[-3000:]}") from None
    log = res.stdout + res.stderr
    assert res.returncode == 0, log[-5000:]
    (dest / "log.txt").write_text(log)
    (dest / "start.txt").write_text(repr(start))
