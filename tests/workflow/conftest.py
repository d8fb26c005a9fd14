"""Fixtures shared by test modules: one local run of the whole DAG on config/test.yaml."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

import pytest
from workflow_run import copy_workflow, smk


def once_per_run(tmp_path_factory, name: str, make) -> Path:
    """``make(path)`` run once per test run, shared by every pytest-xdist worker of the run.

    The first worker to ask builds ``path`` under a file lock; the others wait for it and
    reuse it (or fail with the same message if building it failed).
    """
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the run's directory, above the workers' own
    path, done = root / name, root / f"{name}.done"
    with open(root / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            path.mkdir()
            try:
                make(path)
            except BaseException as exc:
                done.write_text(f"failed: {exc}")
                raise
            done.write_text("ok")
    if done.read_text() != "ok":
        pytest.fail(f"{name} failed in another worker: {done.read_text()[:3000]}")
    return path


@pytest.fixture(scope="session")
def workflow_run(tmp_path_factory):
    """A temporary copy of the workflow after a local run on config/test.yaml (read only)."""

    def make(wd):
        copy_workflow(wd)
        smk(wd)

    return once_per_run(tmp_path_factory, "workflow_run", make)
