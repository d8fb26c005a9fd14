# Config validation and helpers shared by all rule files (no rules here).
import hashlib
from pathlib import Path

from snakemake.utils import validate

validate(config, schema="../schemas/config.schema.yaml")


def _check_axes():
    """Semantic checks JSON Schema cannot express; stop before any job starts."""
    for group in ("sweep", "numerical_map"):
        for axis in ("k1", "k2", "cut_k2"):
            ax = config[group].get(axis)
            if ax is None:
                continue
            if ax["n"] > 1 and not ax["min"] < ax["max"]:
                raise ValueError(
                    f"config {group}.{axis}: min ({ax['min']}) must be < max ({ax['max']})"
                )
    for key in ("numerical_map", "figures"):
        if config[key]["shape_model"] not in config["sweep"]["shape_models"]:
            raise ValueError(
                f"config {key}.shape_model: {config[key]['shape_model']!r} must be one of "
                f"sweep.shape_models {config['sweep']['shape_models']}"
            )
    ratio = config["recording"]["dtau"] / config["paper_case"]["dtau"]
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ValueError(
            f"config recording.dtau: {config['recording']['dtau']} must be a whole multiple "
            f"of paper_case.dtau ({config['paper_case']['dtau']})"
        )
    if config["validation_cases"][0] != config["case"]:
        raise ValueError("config validation_cases: the first entry must be `case`")


_check_axes()


def _source_digest(root="src/dualspin", exclude=("figures.py",)):
    """Hash of the library sources: in params, so library edits re-run dependent jobs.

    The figures module is left out: figure rules carry their own per-figure digest.
    """
    h = hashlib.sha256()
    for p in sorted(Path(workflow.basedir, root).rglob("*.py")):
        if p.name not in exclude:
            h.update(p.read_bytes())
    return h.hexdigest()[:16]


PKG_DIGEST = _source_digest()
STYLE = workflow.source_path("../../src/dualspin/output/styles/paper.mplstyle")
CASE_NAME = Path(config["case"]).stem
VALIDATION_CASES = {Path(p).stem: p for p in config["validation_cases"]}
RECORDING_STRIDE = round(config["recording"]["dtau"] / config["paper_case"]["dtau"])
ALL_OUTPUTS = []


scattergather:
    sweep=8,
    numerical=8,


def figure_digest(*names, module="src/dualspin/output/figures.py"):
    """Hash of the named functions of the figures module plus its shared (non-figure) code.

    In a figure rule's params, so editing one figure function re-runs only that figure.
    """
    import ast

    src = Path(workflow.basedir, module).read_text()
    tree = ast.parse(src)
    h = hashlib.sha256()
    for node in tree.body:
        name = getattr(node, "name", None)
        is_figure = isinstance(node, ast.FunctionDef) and name.startswith("fig")
        if not is_figure or name in names:
            h.update(ast.get_source_segment(src, node).encode())
    return h.hexdigest()[:16]


wildcard_constraints:
    case="[A-Za-z0-9_.-]+",


# The pipeline's stages by output directory (group targets in targets.smk).
STAGE_DIRS = {
    "audit": ("results/derivation/",),
    "maps": ("results/sweep/", "results/pointing/"),
    "validation": ("results/validation/",),
    "figures": ("paper_figures/", "results/figures/"),
    "recordings": ("results/rerun/",),
    "report": ("results/report.",),
}


def stage_outputs(stage):
    return [p for p in ALL_OUTPUTS if p.startswith(STAGE_DIRS[stage])]
