"""The conda environment of the rules is generated from the runtime lock."""

from __future__ import annotations

import importlib.util

from workflow_run import REPO

spec = importlib.util.spec_from_file_location("generate", REPO / "workflow/envs/generate.py")
generate = importlib.util.module_from_spec(spec)
spec.loader.exec_module(generate)


def test_pipeline_env_is_generated_from_the_lock():
    lock = (REPO / "requirements.lock").read_text()
    assert (REPO / "workflow/envs/pipeline.yaml").read_text() == generate.render(lock)
    assert generate.main(["--check"]) == 0


def test_every_pin_of_the_lock_is_in_the_env():
    lock = (REPO / "requirements.lock").read_text()
    env = generate.render(lock)
    names = {p.split("==")[0] for p in generate.pins(lock)}
    assert {"numpy", "scipy", "snakemake", "rerun-sdk", "jinja2", "markdown", "tqdm"} <= names
    assert all(f"      - {p}\n" in env for p in generate.pins(lock))
    edited = lock.replace("numpy==", "numpy==0", 1)
    assert generate.render(edited) != env
