# Config validation and helpers shared by all rule files (no rules here).
import hashlib
import os
import sys
from pathlib import Path

import yaml

from snakemake.utils import validate

from dualspin.errors import ParameterError
from dualspin.io import load_config
from dualspin.model.parameters import load_case
from dualspin.output.results import report_inputs


def _stop(message):
    """Bad config or case: one line naming the key and the reason, exit 2, no traceback."""
    print(f"dualspin: error: {message}", file=sys.stderr)
    sys.exit(2)


def _dry_run():
    """Whether the command line asks for a dry run (-n, -np, --dry-run)."""
    for arg in sys.argv[1:]:
        if arg in ("--dry-run", "--dryrun") or (
            arg[:1] == "-" and arg[1:2] != "-" and arg[1:].isalpha() and "n" in arg
        ):
            return True
    return False


def _run_lock():
    """A kernel lock held while this run lives (released even by SIGKILL). Snakemake's own
    lock files outlive a killed run and then refuse every later run; held by nobody, they
    are stale and removed. Held by a live run: a second run stops here with one line."""
    import fcntl

    if not workflow.is_main_process:
        return None
    state = Path(".snakemake")
    state.mkdir(exist_ok=True)
    locks = sorted((state / "locks").glob("*.lock"))
    fd = os.open(state / "dualspin-run.lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        if locks and not _dry_run():
            _stop(
                f"another run is working in {Path.cwd()} (Snakemake's lock is held): "
                "wait for it to end; nothing was started"
            )
        return None
    if locks and not _dry_run():
        for lock in locks:
            lock.unlink(missing_ok=True)
        print(
            "dualspin: note: removed the lock a killed run left behind", file=sys.stderr
        )
    return fd


_RUN_LOCK = _run_lock()


def _config_yaml12():
    """The config as YAML 1.2 reads it (Snakemake's reader is YAML 1.1: 0300 would be 192,
    1e-2 a string), from the same files in the same order, then --config's values."""
    cli = [Path(f).resolve() for f in workflow.overwrite_configfiles]
    files = [f for f in workflow.configfiles if Path(f).resolve() not in cli] + cli
    try:
        return load_config(files, workflow.config_settings.config)
    except ParameterError as exc:
        _stop(f"config: {exc}")


_yaml12 = _config_yaml12()
config.clear()
config.update(_yaml12)
validate(config, schema="../schemas/config.schema.yaml")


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
FIGURES = LIBRARY / "output/figures"


def _figure_modules(name):
    """Module ``name`` of the figures package and the figures modules it imports, transitively."""
    import ast

    todo, seen = [name], set()
    while todo:
        mod = todo.pop()
        if mod in seen:
            continue
        path = FIGURES / f"{mod}.py"
        if not path.exists():
            raise ValueError(f"dualspin.output.figures has no module {mod!r}")
        seen.add(mod)
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                if node.module.startswith("dualspin.output.figures."):
                    todo.append(node.module.rsplit(".", 1)[1])
                elif node.module == "dualspin.output.figures":
                    todo += [a.name for a in node.names]
    return sorted(seen)


def code_digest(*figures):
    """Hash of the library code a job runs: in params, so library edits re-run that job.

    Every module counts except those of the figures package, of which a job counts the
    modules it draws with (``figures``: names in dualspin.output.figures) and what they
    import from the package (:func:`_figure_modules`). Editing one figure module re-runs
    only the rules that draw with it; editing the shared style re-runs every figure.
    """
    h = hashlib.sha256()
    for p in sorted(LIBRARY.rglob("*.py")):
        if FIGURES not in p.parents:
            h.update(p.read_bytes())
    h.update((FIGURES / "__init__.py").read_bytes())
    for mod in sorted({m for f in figures for m in _figure_modules(f)}):
        h.update((FIGURES / f"{mod}.py").read_bytes())
    return h.hexdigest()[:16]


PKG_DIGEST = code_digest()
STYLE = workflow.source_path("../../src/dualspin/output/styles/paper.mplstyle")
CASE_NAME = Path(config["case"]).stem
VALIDATION_CASES = {Path(p).stem: p for p in config["validation_cases"]}
RECORDING_STRIDE = round(config["recording"]["dtau"] / config["paper_case"]["dtau"])
ALL_OUTPUTS = []


scattergather:
    sweep=config["sweep"]["chunks"],
    numerical=config["numerical_map"]["chunks"],


wildcard_constraints:
    case="[A-Za-z0-9_.-]+",


# The pipeline's stages by output directory (group targets in targets.smk).
STAGE_DIRS = {
    "audit": ("results/derivation/",),
    "maps": (
        "results/sweep/",
        "results/pointing/",
        "results/design/",
        "results/robust/",
    ),
    "validation": ("results/validation/",),
    "figures": ("paper_figures/", "results/figures/"),
    "recordings": ("results/rerun/",),
    "maneuvers": ("results/maneuver/",),
    "report": ("results/report.", "results/claims."),
}


def stage_outputs(stage):
    return [p for p in ALL_OUTPUTS if p.startswith(STAGE_DIRS[stage])]


# The design specs of the robust design tool (robust.smk).
ROBUST = config["robust_design"]
ROBUST_SPECS = {Path(p).stem: p for p in ROBUST["specs"]}
ROBUST_CHUNKS = range(1, ROBUST["chunks"] + 1)


def _check_specs():
    """Read and validate every design spec the config names; stop before any job starts."""
    from dualspin.analysis.robust import load_spec, with_confirm_samples

    for i, path in enumerate(ROBUST["specs"]):
        try:
            with_confirm_samples(load_spec(path), ROBUST["confirm_samples"] or None)
        except ParameterError as exc:
            _stop(f"config robust_design.specs[{i}]: design spec {path}: {exc}")


_check_specs()


def spec_base(spec):
    """The base case file a design spec names (relative to the spec's directory)."""
    base = Path(yaml.safe_load(Path(spec).read_text())["base"])
    return str(base if base.is_absolute() else Path(spec).parent / base)


def robust_spec_files(w):
    """The spec and the base case it names."""
    spec = ROBUST_SPECS[w.spec]
    return {"spec": spec, "base": spec_base(spec)}
