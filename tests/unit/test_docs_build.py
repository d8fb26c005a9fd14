"""The docs build's timing: parsed from the build's output, rendered from docs/bench.json."""

import copy
import importlib.util
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))  # docs_build imports fresh_clone, its neighbour
SPEC = importlib.util.spec_from_file_location("docs_build", ROOT / "benchmarks" / "docs_build.py")
docs_build = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(docs_build)

LOG = """\
Running Sphinx v9.0.4
executing 2 notebooks, 2 at a time
tutorials/design: Executed notebook in 13.80 seconds
/x/docs/tutorials/reproduce.md: Executed notebook in 7.25 seconds [mystnb]
notebooks executed in 14.1 s
writing output...
building [html]: targets for 21 source files that are out of date
reading sources... [  1%] guide/layout
reading sources... [100%] tutorials/slurm
looking for now-outdated files... none found
copying assets...
writing output... [  1%] guide/layout
generating indices... genindex py-modindex done
build succeeded.
"""


def _lines():
    times = [1.0, 2.0, 15.0, 16.0, 16.1, 16.2, 16.2, 16.3, 20.0, 20.5, 20.6, 21.0, 25.0, 26.0]
    return list(zip(times, LOG.splitlines(), strict=True))


def test_phases_and_notebook_times_from_the_build_output():
    out = docs_build.phases(_lines(), 27.0)
    assert out["phases"] == {"execute_s": 14.3, "read_s": 4.2, "resolve_s": 0.1,
                             "write_s": 4.4, "finish_s": 2.0, "startup_s": 2.0}
    assert out["notebooks_s"] == {"tutorials/design": 13.8, "tutorials/reproduce": 7.2}
    assert out["notebooks_sum_s"] == 21.1


def test_the_recorded_entry_is_what_the_performance_page_says():
    entry = json.loads((ROOT / "docs" / "bench.json").read_text())["docs_build"]
    text = docs_build.render(entry)
    assert f"commit {entry['commit'][:7]}" in text
    assert f"**{docs_build.duration(entry['wall_s'])}**" in text
    assert f"took {docs_build.duration(entry['setup_s'])} before" in text
    for name, seconds in entry["notebooks_s"].items():
        assert f"{Path(name).name} {docs_build.duration(seconds)}" in text
    met = entry["wall_s"] <= docs_build.GOAL_S and entry["returncode"] == 0
    assert f": {'met' if met else 'not met'})" in text
    fast, slow = copy.deepcopy(entry), copy.deepcopy(entry)
    fast.update(wall_s=docs_build.GOAL_S, returncode=0)
    slow.update(wall_s=docs_build.GOAL_S + 1, returncode=0)
    assert ": met)" in docs_build.render(fast) and ": not met)" in docs_build.render(slow)
    assert ": not met)" in docs_build.render(dict(fast, returncode=1))


def test_the_performance_page_includes_the_rendered_timing():
    page = (ROOT / "docs" / "guide" / "performance.md").read_text()
    assert "{include} ../_generated/docs_build.md" in page
    assert '_write("docs_build.md", _docs_build_text())' in (ROOT / "docs" / "conf.py").read_text()
