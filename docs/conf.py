"""Sphinx configuration of the dualspin documentation (``python3 bootstrap.py docs``).

Pages generated at build time (never committed): the config reference and the case-file
reference from their schemas (:mod:`dualspin.configdoc`), the performance table from
``docs/bench.json`` (``benchmarks/performance_table.py``), the findings of the report page
from a claims table (``_ext/findings.py``: this checkout's ``results/claims.json``, else the
committed ``claims_snapshot.json``), the API pages (autosummary). The
tutorials are MyST notebooks executed at build time, cached in ``_build/.jupyter_cache``:
before Sphinx reads any page, every notebook whose code is not in the cache runs, one kernel
per core side by side, and myst-nb then reads each from the
cache (``_ext/parallel_notebooks.py``); a notebook that fails is left to myst-nb, which runs
it again and fails the build with its traceback.
"""

import importlib.util
import json
import os
import shutil
import sys
from pathlib import Path

os.environ.pop("MPLBACKEND", None)  # notebook kernels inherit it: Agg would drop every figure

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"  # git-ignored; rewritten on every build
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(DOCS / "_ext"))  # this site's own extensions
sys.path.insert(0, str(ROOT / "benchmarks"))  # the timers whose JSON pages render (they share code)

import dualspin  # noqa: E402
from dualspin import configdoc  # noqa: E402

project = "dualspin"
author = "dualspin developers"
copyright = "dualspin developers (MIT licence)"
release = version = dualspin.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinxarg.ext",
    "myst_nb",
    "parallel_notebooks",
]
templates_path = ["_templates"]
exclude_patterns = [
    "_build", "_generated", "jupyter_execute", ".jupyter_cache", "**.ipynb_checkpoints"
]
html_theme = "pydata_sphinx_theme"
html_title = f"dualspin {release}"
html_theme_options = {"navigation_with_keys": False, "show_toc_level": 2}
html_static_path = []
html_extra_path = []

autosummary_generate = True
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types and units
autodoc_default_options = {"member-order": "bysource"}
numpydoc_show_class_members = False  # autosummary lists them; numpydoc would list them twice
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
nb_execution_mode = "cache"  # re-runs only notebooks whose code changed
nb_execution_raise_on_error = True  # a failing cell fails the build
nb_execution_timeout = 120  # per cell [s]
nb_merge_streams = True
# notebooks that wait for others (_ext/parallel_notebooks.py), so that a numba kernel is
# compiled once in a fresh clone: design compiles the batch integrator's, reproduce the KBM
# map's
parallel_notebooks_after = {"tutorials/maneuvers": ["tutorials/design"],
                            "tutorials/recordings": ["tutorials/reproduce"]}
# no intersphinx (needs the network at build time) and no linkcheck


def _write(name: str, text: str) -> None:
    """Write a generated page only when it changed (Sphinx then rebuilds only what changed)."""
    path = GENERATED / name
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")


def _config_reference() -> str:
    text = configdoc.generate(ROOT / configdoc.SCHEMA, ROOT / configdoc.FULL, ROOT / configdoc.TEST)
    text = text.replace((ROOT / configdoc.SCHEMA).as_posix(), configdoc.SCHEMA.as_posix())
    return text.split("\n", 1)[1]  # without the "do not edit" comment of config/README.md


def _case_schema() -> Path | None:
    """The case files' JSON Schema, wherever the library keeps it (None until it exists)."""
    found = sorted(ROOT.glob("workflow/schemas/case*.schema.*"))
    found += sorted((ROOT / "src" / "dualspin").rglob("case*.schema.*"))
    return found[0] if found else None


def _schema_reference(path: Path, validated_by: str) -> str:
    """Every key of a JSON Schema as a table row (what it allows, its description), then
    each object type of its ``$defs``."""
    import yaml

    schema = yaml.safe_load(path.read_text(encoding="utf-8"))

    def table(node) -> list[str]:
        rows = ["| key | allowed | description |", "|---|---|---|"]
        for key_path, sub in configdoc.rows(schema, node):
            desc = " ".join(configdoc.resolve(schema, sub).get("description", "").split())
            rows.append(f"| `{'.'.join(key_path)}` | {configdoc.allowed(schema, sub)} | "
                        f"{desc.replace('|', chr(92) + '|')} |")
        return rows

    lines = [" ".join(schema.get("description", "").split()), "",
             f"Generated from `{path.relative_to(ROOT).as_posix()}`, the schema "
             f"{validated_by} validates with.", "", *table(schema)]
    for name, node in schema.get("$defs", {}).items():
        if node.get("type") == "object":
            lines += ["", f"### `{name}` (shared type)", "", *table(node)]
    return "\n".join(lines) + "\n"


def _case_reference() -> str:
    """The case files' keys, from their schema."""
    path = _case_schema()
    if path is None:
        return (":::{note}\nCase files have no JSON Schema in this version: the keys, their "
                "units and checks are those of {class}`dualspin.Case` and "
                "{func}`dualspin.load_case` below.\n:::\n")
    return _schema_reference(path, "{func}`dualspin.load_case`")


def _design_spec_reference() -> str:
    """The design specs' keys, from their schema."""
    return _schema_reference(ROOT / "src/dualspin/schemas/design.schema.yaml",
                             "{func}`dualspin.analysis.robust.load_spec`")


def _performance_table() -> str:
    spec = importlib.util.spec_from_file_location(
        "performance_table", ROOT / "benchmarks" / "performance_table.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    bench = json.loads((DOCS / "bench.json").read_text(encoding="utf-8"))
    return module.render(bench) + "\n"


def _docs_build_text() -> str:
    """The docs build's own timing, from ``docs/bench.json`` (``benchmarks/docs_build.py``)."""
    spec = importlib.util.spec_from_file_location("docs_build",
                                                  ROOT / "benchmarks" / "docs_build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    bench = json.loads((DOCS / "bench.json").read_text(encoding="utf-8"))
    if "docs_build" not in bench:
        return "Not measured yet: run `benchmarks/docs_build.py`.\n"
    return module.render(bench["docs_build"])


def _duration(seconds: float) -> str:
    minutes, rest = divmod(round(seconds), 60)
    return f"{minutes} min {rest:02d} s" if minutes else f"{rest} s"


def _snakemake_table() -> str:
    """The last full run's wall time and per-rule times, from ``docs/bench.json``."""
    run = json.loads((DOCS / "bench.json").read_text(encoding="utf-8"))["snakemake"]
    m = run["machine"]
    lines = [
        f"The last recorded full reproduction (`snakemake --cores all` on `config/config.yaml`, "
        f"{m['cpu_count']}-core {m['cpu_model']}, Python {m['python']}): **{run['jobs']} jobs in "
        f"{_duration(run['wall_s'])}** wall time, {_duration(run['sum_job_s'])} summed over the "
        "jobs (from its Snakemake log and `benchmark:` files).",
        "",
        "| rule | jobs | total | slowest job | peak memory |",
        "|---|---|---|---|---|",
    ]
    for r in run["rules"]:
        lines.append(f"| `{r['rule']}` | {r['jobs']:.0f} | {r['total_s']:.1f} s | "
                     f"{r['max_s']:.1f} s | {r['max_rss_MiB']:.0f} MiB |")
    return "\n".join(lines) + "\n"


def _findings() -> str:
    """"What the reproduction finds": from this checkout's ``results/claims.json``, else
    from the committed snapshot of a full run's (``_ext/findings.py``)."""
    import findings  # docs/_ext

    return findings.section(ROOT) + "\n"


def _peer_findings() -> str:
    """The Basilisk comparisons of the same claims table, for the peer guide."""
    import findings  # docs/_ext

    return findings.section(ROOT, only="peer") + "\n"


def _results() -> None:
    """The pipeline's report and errata, when a run has made them, ship with the site."""
    extra = GENERATED / "extra"
    shutil.rmtree(extra, ignore_errors=True)
    found = [p for p in (ROOT / "results" / "report.html", ROOT / "results" / "derivation"
                         / "errata.md") if p.is_file()]
    for path in found:
        target = extra / path.relative_to(ROOT)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, target)
    if found:
        html_extra_path.append(str(extra))
        links = [f'<a href="{p.relative_to(ROOT).as_posix()}"><code>'
                 f"{p.relative_to(ROOT).as_posix()}</code></a>" for p in found]
        text = ("This site was built after a reproduction, and its report ships with it: "
                + " and ".join(links) + ".")
    else:
        text = (":::{note}\nThis site was built without pipeline results (a fresh clone): "
                "run `python3 bootstrap.py reproduce`, then open `results/report.html`, or "
                "rebuild the site (`python3 bootstrap.py docs`) to ship the report with it.\n:::")
    _write("report_links.md", text + "\n")


# autosummary rewrites its pages on every build but never removes one whose object is gone
# (a renamed function, a module split into a package): start from none, so a stale page can
# neither fail the -W build nor stay in the site.
shutil.rmtree(DOCS / "reference" / "generated", ignore_errors=True)
_write("config.md", _config_reference())
_write("performance.md", _performance_table())
_write("snakemake.md", _snakemake_table())
_write("docs_build.md", _docs_build_text())
_write("case.md", _case_reference())
_write("design_spec.md", _design_spec_reference())
_write("findings.md", _findings())
_write("peer_findings.md", _peer_findings())
_results()

