"""Fixtures shared by test modules: one local run of the whole DAG on config/test.yaml, and
the SLURM run of a sub-DAG of it.

Both start with the session's first test when a collected test needs them, one after the
other in a thread of the first worker, so that they run beside the unit tests instead of
after them (the workflow tests are collected last); the tests that need them wait for them.
"""

from __future__ import annotations

import fcntl
import os
import shutil
import threading
from pathlib import Path

import pytest
from slurm_run import cluster_unavailable, run_sub_dag
from workflow_run import copy_workflow, smk


def once_per_run(tmp_path_factory, name: str, make) -> Path:
    """``make(path)`` run once per test run, shared by every pytest-xdist worker of the run.

    The first worker to ask builds ``path`` under a file lock; the others wait for it and
    reuse it (or fail with the whole message if building it failed).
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
        pytest.fail(f"{name} failed: {done.read_text()[len('failed: '):]}")
    return path


PRISTINE = "pristine"  # beside the local run: its copy before any test edits a source in it


def _local_run(wd: Path) -> None:
    copy_workflow(wd)
    smk(wd)
    shutil.copytree(wd, wd.parent / f"{wd.name}.{PRISTINE}", symlinks=True)


def _workflow_run(tmp_path_factory) -> Path:
    return once_per_run(tmp_path_factory, "workflow_run", _local_run)


def _slurm_run(tmp_path_factory) -> Path:
    local = _workflow_run(tmp_path_factory)
    pristine = local.parent / f"{local.name}.{PRISTINE}"
    return once_per_run(tmp_path_factory, "slurm_run", lambda dest: run_sub_dag(dest, pristine))


@pytest.fixture(scope="session")
def workflow_run(tmp_path_factory):
    """A temporary copy of the workflow after a local run on config/test.yaml (read only;
    tests may edit a source in it for a dry run and restore it)."""
    return _workflow_run(tmp_path_factory)


@pytest.fixture(scope="session")
def slurm_run(tmp_path_factory):
    """The sub-DAG re-run through SLURM in a copy of the local run: (workdir, log, start)."""
    reason = cluster_unavailable()
    if reason:
        if os.environ.get("DUALSPIN_SLURM_REQUIRED"):
            pytest.fail(f"SLURM was brought up for this run but is unusable: {reason}")
        pytest.skip(reason)
    path = _slurm_run(tmp_path_factory)
    return path / "run", (path / "log.txt").read_text(), float((path / "start.txt").read_text())


def _start_in_background(tmp_path_factory, slurm: bool) -> None:
    try:
        _workflow_run(tmp_path_factory)
        if slurm:
            _slurm_run(tmp_path_factory)
    except BaseException:  # the fixtures report the failure to the tests that need them
        pass


@pytest.fixture(scope="session", autouse=True)
def _shared_runs_started_early(request, tmp_path_factory):
    """Start :func:`workflow_run` (then :func:`slurm_run`) now, in the background, if a
    collected test needs it."""
    def needed(name):
        return any(name in item.fixturenames for item in request.session.items)

    if os.environ.get("PYTEST_XDIST_WORKER", "gw0") == "gw0" and needed("workflow_run"):
        slurm = needed("slurm_run") and cluster_unavailable() is None
        # A worker's first getbasetemp() empties its base directory: made here, not in the
        # thread, where it would race the first test's tmp_path and could delete it.
        tmp_path_factory.getbasetemp()
        threading.Thread(target=_start_in_background, args=(tmp_path_factory, slurm),
                         daemon=True).start()
