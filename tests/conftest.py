"""Fixtures shared by test modules: one local run of the whole DAG on config/test.yaml.

The run starts with the session's first test when a collected test needs it, in a thread of
the first worker, so that the DAG runs beside the unit tests instead of after them (the
workflow tests are collected last); the tests that need it wait for it.
"""

from __future__ import annotations

import fcntl
import os
import threading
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


def _local_run(wd: Path) -> None:
    copy_workflow(wd)
    smk(wd)


@pytest.fixture(scope="session")
def workflow_run(tmp_path_factory):
    """A temporary copy of the workflow after a local run on config/test.yaml (read only)."""
    return once_per_run(tmp_path_factory, "workflow_run", _local_run)


def _start_in_background(tmp_path_factory) -> None:
    try:
        once_per_run(tmp_path_factory, "workflow_run", _local_run)
    except BaseException:  # the fixture reports the failure to the tests that need it
        pass


@pytest.fixture(scope="session", autouse=True)
def _local_run_started_early(request, tmp_path_factory):
    """Start :func:`workflow_run` now, in the background, if a collected test needs it."""
    first_worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0") == "gw0"
    if first_worker and any("workflow_run" in item.fixturenames
                            for item in request.session.items):
        threading.Thread(target=_start_in_background, args=(tmp_path_factory,),
                         daemon=True).start()
