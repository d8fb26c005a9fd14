"""Packaging: the core install is light, extras fail with a one-line hint, the locks cover
pyproject, one version source."""

import json
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
CORE = {"numpy", "scipy", "pandas", "pyarrow", "pyyaml", "tqdm"}
HEAVY = ("snakemake", "sympy", "matplotlib", "numba", "rerun", "markdown")
LOCKS = (ROOT / "requirements.lock", ROOT / "requirements" / "dev.txt")

# Run in a fresh interpreter in which the HEAVY packages cannot be imported, as in an install
# without extras. Prints one JSON line with what it found.
_BLOCKED = """
import importlib, json, sys
BLOCKED = set(sys.argv[1].split(","))

class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)

sys.meta_path.insert(0, Block())
out = {}
exec(sys.argv[2], {"out": out})
out["loaded"] = sorted(m for m in BLOCKED if m in sys.modules)
print(json.dumps(out))
"""


def _without_heavy(code: str, blocked=HEAVY) -> dict:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    r = subprocess.run([sys.executable, "-c", _BLOCKED, ",".join(blocked), code],
                       capture_output=True, text=True, env=env, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def _name(requirement: str) -> str:
    """The normalised project name of a requirement string (PEP 503)."""
    return re.sub(r"[-_.]+", "-", re.match(r"[A-Za-z0-9][A-Za-z0-9._-]*", requirement)[0]).lower()


def test_core_install_simulates_without_heavy_packages():
    out = _without_heavy(
        "from dualspin import load_case, simulate\n"
        "from dualspin import kbm\n"
        "import dualspin.analysis.sweep, dualspin.analysis.validation, dualspin.analysis.peer\n"
        "import dualspin.cli, dualspin.configdoc\n"
        "case = load_case('config/cases/paper_eq63.yaml')\n"
        "df = simulate(case, 2.0, 0.5)\n"
        "out['rows'] = len(df)\n"
        "out['finite'] = bool(df.notna().all().all())\n"
        "out['kbm'] = sorted(kbm.solve_case(case).constants)[:1]\n"
    )
    assert out["rows"] == 5 and out["finite"]
    assert out["kbm"]
    assert out["loaded"] == []


def test_the_blocker_blocks():
    out = _without_heavy("from dualspin import load_case, simulate\ntry:\n"
                         "    simulate(load_case('config/cases/paper_eq63.yaml'), 1.0, 0.5)\n"
                         "except ImportError:\n    out['blocked'] = 1\n", blocked=("pandas",))
    assert out == {"blocked": 1, "loaded": []}


@pytest.mark.parametrize(("module", "extra"), [
    ("dualspin.model.batch", "fast"),
    ("dualspin.audit.paper", "audit"),
    ("dualspin.output.figures", "plots"),
    ("dualspin.output.figures.peer", "plots"),
    ("dualspin.output.recording", "rerun"),
])
def test_optional_part_names_its_extra(module, extra):
    out = _without_heavy(
        "from dualspin.errors import MissingExtraError\n"
        f"try:\n    import {module}\n"
        "except MissingExtraError as exc:\n    out['error'] = str(exc)\n"
    )
    assert "error" in out, f"{module} imported without its extra"
    assert f"pip install 'dualspin[{extra}]'" in out["error"]
    assert "\n" not in out["error"]


def test_cli_without_rerun_is_one_line():
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    code = ("import sys\nfrom dualspin.cli import main\n"
            "sys.exit(main(['view', 'x.rrd']))")
    r = subprocess.run([sys.executable, "-c", _BLOCKED, ",".join(HEAVY),
                        f"import sys; sys.argv=['dualspin']\n{code}"],
                       capture_output=True, text=True, env=env, cwd=ROOT, timeout=300)
    assert r.returncode == 1
    assert r.stderr.strip().count("\n") == 0 and "dualspin[rerun]" in r.stderr


def test_core_dependencies_are_the_model_only():
    assert {_name(r) for r in PYPROJECT["project"]["dependencies"]} == CORE


def _extra(name: str, seen=()) -> set[str]:
    """Project names an extra brings in, self-references (dualspin[a,b]) expanded."""
    out = set()
    for r in PYPROJECT["project"]["optional-dependencies"][name]:
        m = re.fullmatch(r"dualspin\[([a-z,]+)\]", r)
        if m:
            for sub in m[1].split(","):
                assert sub not in seen, f"extra {name} refers back to {sub}"
                out |= _extra(sub, (*seen, name))
        else:
            out.add(_name(r))
    return out


def test_all_extra_is_everything():
    extras = PYPROJECT["project"]["optional-dependencies"]
    every = set().union(*(_extra(e) for e in extras if e != "all"))
    assert _extra("all") == every
    assert not every & CORE


def _pins(path: Path) -> dict[str, tuple[str, frozenset]]:
    """name -> (version, hashes) of a lock; every requirement must be pinned with hashes."""
    text = path.read_text()
    pins = {}
    for entry in re.split(r"\n(?=[A-Za-z0-9])", text.split("\n", 1)[1]):
        entry = entry.strip()
        if not entry or entry.startswith("#"):
            continue
        m = re.match(r"([A-Za-z0-9._-]+)(\[[^\]]*\])?==(\S+)", entry)
        assert m, f"{path.name}: not an exact pin: {entry.splitlines()[0]}"
        assert "--hash=sha256:" in entry, f"{path.name}: {m[1]} has no hash"
        pins[_name(m[1])] = (m[3], frozenset(re.findall(r"--hash=sha256:([0-9a-f]{64})", entry)))
    return pins


def test_locks_pin_every_dependency_with_hashes():
    runtime, dev = (_pins(p) for p in LOCKS)
    for name in runtime.keys() & dev.keys():  # installed together: they must agree
        assert runtime[name] == dev[name], f"{name} pinned differently in the two locks"
    for lock in LOCKS:
        assert "uv pip compile" in lock.read_text().split("\n", 3)[1], "header names no command"
    runtime_needs = CORE | _extra("workflow") | _extra("peer")
    assert runtime_needs <= runtime.keys(), runtime_needs - runtime.keys()
    assert _extra("all") - runtime_needs <= dev.keys()
    assert "hatchling" in dev  # the build backend, for the editable install without isolation


def test_docs_name_the_lock_command():
    page = (ROOT / "docs" / "install.md").read_text()
    for lock in LOCKS:
        command = lock.read_text().split("\n", 3)[1].lstrip("# ").strip()
        assert command in page, f"docs/install.md lacks the command that makes {lock.name}"


def test_one_version_source():
    import dualspin

    assert "version" not in PYPROJECT["project"]
    assert PYPROJECT["project"]["dynamic"] == ["version"]
    assert PYPROJECT["tool"]["hatch"]["version"]["path"] == "src/dualspin/__init__.py"
    assert re.fullmatch(r"\d+\.\d+\.\d+", dualspin.__version__)
    assert "version" not in yaml.safe_load((ROOT / "CITATION.cff").read_text())


def test_citation_credits_the_paper():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    paper = cff["references"][0]
    title = (ROOT / "README.md").read_text()
    assert paper["title"] in title.replace("\n", " ")
    assert (paper["volume"], paper["issue"], paper["year"]) == (16, 4, 1993)
    assert [a["family-names"] for a in paper["authors"]] == ["Stabb", "Schlack"]
    assert "MIT" in (ROOT / "LICENSE").read_text().splitlines()[0]
