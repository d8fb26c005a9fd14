# Config validation and helpers shared by all rule files (no rules here).
import hashlib
import sys
from pathlib import Path

from snakemake.utils import validate

from dualspin.errors import ParameterError
from dualspin.model.parameters import load_case

validate(config, schema="../schemas/config.schema.yaml")


def _stop(message):
    """Bad config or case: one line naming the key and the reason, exit 2, no traceback."""
    print(f"dualspin: error: {message}", file=sys.stderr)
    sys.exit(2)


def _check_axes():
    """Semantic checks JSON Schema cannot express; stop before any job starts."""
    for group in ("sweep", "numerical_map"):
        for axis in ("k1", "k2", "cut_k2"):
            ax = config[group].get(axis)
            if ax is None:
                continue
            if ax["n"] > 1 and not ax["min"] < ax["max"]:
                _stop(
                    f"config {group}.{axis}: min ({ax['min']}) must be < max ({ax['max']})"
                )
    for key in ("numerical_map", "figures"):
        if config[key]["shape_model"] not in config["sweep"]["shape_models"]:
            _stop(
                f"config {key}.shape_model: {config[key]['shape_model']!r} must be one of "
                f"sweep.shape_models {config['sweep']['shape_models']}"
            )
    ratio = config["recording"]["dtau"] / config["paper_case"]["dtau"]
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        _stop(
            f"config recording.dtau: {config['recording']['dtau']} must be a whole multiple "
            f"of paper_case.dtau ({config['paper_case']['dtau']})"
        )
    if config["validation_cases"][0] != config["case"]:
        _stop("config validation_cases: the first entry must be `case`")


_check_axes()


def _check_cases():
    """Read and validate every case the config names; stop before any job starts."""
    named = [("case", config["case"])]
    named += [
        (f"validation_cases[{i}]", p) for i, p in enumerate(config["validation_cases"])
    ]
    named += [(f"peer.cases[{i}]", p) for i, p in enumerate(config["peer"]["cases"])]
    for key, path in named:
        try:
            load_case(path)
        except ParameterError as exc:
            _stop(f"config {key}: case file {path}: {exc}")


_check_cases()


LIBRARY = Path(workflow.basedir, "src/dualspin")
FIGURES_MODULE = LIBRARY / "output/figures.py"


def _reached(src, function):
    """Source of ``function`` in module ``src`` and of all module-level code it can run.

    Every statement that is not a definition counts (imports, constants), and so does every
    function or class definition reached by name from ``function`` or those statements.
    """
    import ast

    tree = ast.parse(src)
    defs = {
        n.name: n
        for n in tree.body
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef)
    }
    if function not in defs:
        raise ValueError(f"{FIGURES_MODULE.name} has no function {function!r}")
    keep = [n for n in tree.body if n not in defs.values()] + [defs[function]]
    todo, seen = list(keep), {function}
    while todo:
        for node in ast.walk(todo.pop()):
            name = getattr(node, "id", None)
            if name in defs and name not in seen:
                seen.add(name)
                keep.append(defs[name])
                todo.append(defs[name])
    keep.sort(key=lambda n: n.lineno)
    # whole lines of each kept node (ast.get_source_segment re-splits the source per call)
    lines = src.splitlines(keepends=True)
    return "".join("".join(lines[n.lineno - 1 : n.end_lineno]) for n in keep)


def code_digest(figure=None):
    """Hash of the library code a job runs: in params, so library edits re-run that job.

    Every module counts whole except the figures module, of which only figure rules run a
    part: with ``figure``, the function of that name and the module-level code it reaches
    (:func:`_reached`). Editing one figure function so re-runs only the rules that draw it.
    """
    h = hashlib.sha256()
    for p in sorted(LIBRARY.rglob("*.py")):
        if p != FIGURES_MODULE:
            h.update(p.read_bytes())
    if figure is not None:
        h.update(_reached(FIGURES_MODULE.read_text(), figure).encode())
    return h.hexdigest()[:16]


PKG_DIGEST = code_digest()
STYLE = workflow.source_path("../../src/dualspin/output/styles/paper.mplstyle")
CASE_NAME = Path(config["case"]).stem
VALIDATION_CASES = {Path(p).stem: p for p in config["validation_cases"]}
RECORDING_STRIDE = round(config["recording"]["dtau"] / config["paper_case"]["dtau"])
ALL_OUTPUTS = []


scattergather:
    sweep=8,
    numerical=8,


wildcard_constraints:
    case="[A-Za-z0-9_.-]+",


# The pipeline's stages by output directory (group targets in targets.smk).
STAGE_DIRS = {
    "audit": ("results/derivation/",),
    "maps": ("results/sweep/", "results/pointing/", "results/design/"),
    "validation": ("results/validation/",),
    "figures": ("paper_figures/", "results/figures/"),
    "recordings": ("results/rerun/",),
    "maneuvers": ("results/maneuver/",),
    "report": ("results/report.",),
}


def stage_outputs(stage):
    return [p for p in ALL_OUTPUTS if p.startswith(STAGE_DIRS[stage])]
