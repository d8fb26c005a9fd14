"""Helpers to run the workflow through the Snakemake CLI in a temporary copy of the repo."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
COPY = ("Snakefile", "workflow", "config", "src", "profiles")


def failure(log: str, size: int = 6000) -> str:
    """The part of a Snakemake log that says why the run failed: from the first failed job
    (``Error in rule``, with its log file's text) on, else the log's end."""
    start = log.find("Error in rule")
    part = log[max(start - 600, 0):] if start >= 0 else log[-size:]
    return part[:size]


def copy_workflow(dest: Path) -> Path:
    for name in COPY:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dest / name)
    return dest


def smk(wd: Path, *args, configfile: str | None = "config/test.yaml", check=True, timeout=None):
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        "--cores",
        "2",
        "--directory",
        str(wd),
        "--snakefile",
        str(wd / "Snakefile"),
        "--scheduler",
        "greedy",
        *args,
    ]
    if configfile:
        cmd += ["--configfile", str(wd / configfile)]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=wd, timeout=timeout)
    if check:
        assert res.returncode == 0, failure(res.stdout + res.stderr)
    return res
