"""Fixtures shared by test modules: one local run of the whole DAG on config/test.yaml."""

from __future__ import annotations

import pytest
from workflow_run import copy_workflow, smk


@pytest.fixture(scope="session")
def workflow_run(tmp_path_factory):
    """A temporary copy of the workflow after a local run on config/test.yaml."""
    wd = copy_workflow(tmp_path_factory.mktemp("wf"))
    smk(wd)
    return wd
