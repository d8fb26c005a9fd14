"""The docs' notebooks run side by side, a notebook after those it waits for."""

import importlib.util
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SPEC = importlib.util.spec_from_file_location(
    "parallel_notebooks", ROOT / "docs" / "_ext" / "parallel_notebooks.py")
pn = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(pn)

COST = {"a": 0.02, "design": 0.15, "maneuvers": 0.02, "own": 0.02, "reproduce": 0.1}


def _run(names, after, workers):
    """Fake notebooks that sleep: (start, end) per name, finish order, most at once."""
    log, lock, busy, most = {}, threading.Lock(), [0], [0]

    def job(name):
        with lock:
            busy[0] += 1
            most[0] = max(most[0], busy[0])
        start = time.monotonic()
        time.sleep(COST[name])
        with lock:
            busy[0] -= 1
        return start, time.monotonic()

    with ThreadPoolExecutor(workers) as pool:
        order = []
        for name, future in pn.side_by_side(names, after, workers,
                                            lambda n: pool.submit(job, n)):
            log[name] = future.result()
            order.append(name)
    return log, order, most[0]


def test_a_notebook_starts_after_those_it_waits_for():
    after = {"maneuvers": {"design"}}
    log, order, most = _run(list(COST), after, 2)
    assert sorted(order) == sorted(COST)
    assert log["maneuvers"][0] >= log["design"][1]
    assert most == 2


def test_without_waits_every_notebook_may_start_at_once():
    log, _, _ = _run(list(COST), {}, len(COST))
    assert log["maneuvers"][0] < log["design"][1]


def test_one_worker_runs_one_at_a_time():
    _, order, most = _run(list(COST), {"maneuvers": {"design"}}, 1)
    assert most == 1 and order.index("design") < order.index("maneuvers")


def test_a_wait_for_a_cached_notebook_or_a_cycle_does_not_block():
    log, order, _ = _run(["maneuvers", "own"], {"maneuvers": {"design"}}, 2)
    assert sorted(order) == ["maneuvers", "own"]
    log, order, _ = _run(["a", "own"], {"a": {"own"}, "own": {"a"}}, 2)
    assert sorted(order) == ["a", "own"]
