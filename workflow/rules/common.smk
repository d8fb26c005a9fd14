# Config validation and helpers shared by all rule files (no rules here).
import functools
import hashlib
import os
import re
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
SCRIPTS = Path(workflow.basedir, "workflow/scripts")
FIGURES = LIBRARY / "output/figures"


@functools.cache
def _module_file(name):
    """The source file of module ``name`` (dualspin.* or a rule script's helper), or None."""
    parts = name.split(".")
    if parts[0] == "dualspin":
        base = LIBRARY.parent.joinpath(*parts)
        for path in (base.with_suffix(".py"), base / "__init__.py"):
            if path.is_file():
                return path
    elif len(parts) == 1 and (SCRIPTS / f"{name}.py").is_file():
        return SCRIPTS / f"{name}.py"
    return None


_FROM = re.compile(r"^[ \t]*from[ \t]+([\w.]+)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)", re.M)
_IMPORT = re.compile(r"^[ \t]*import[ \t]+([^\n]*)", re.M)
_NAMED = re.compile(r"[\"'](dualspin(?:\.\w+)+)[\"']")


@functools.cache
def _imported(path):
    """The modules ``path`` may import, read from its text: every import line at any
    indentation (so also the imports inside functions, and those in docstring examples: a
    superset), each name imported from a package (it may be a submodule), strings that name a
    dualspin module (``importlib.import_module``), and the packages above each of them
    (importing a.b runs a/__init__.py)."""
    text = path.read_text(encoding="utf-8")
    names = set(_NAMED.findall(text))
    for module, imported in _FROM.findall(text):
        names.add(module)
        for item in imported.strip("()").replace("\n", " ").split(","):
            if item.split():
                names.add(f"{module}.{item.split()[0]}")
    for imported in _IMPORT.findall(text):
        names |= {item.split()[0] for item in imported.split(",") if item.split()}
    parts = [n.split(".") for n in names]
    return frozenset(".".join(p[:k]) for p in parts for k in range(1, len(p) + 1))


@functools.cache
def _figure_modules(name):
    """Module ``name`` of the figures package and the figures modules it imports, transitively."""
    todo, seen = [name], set()
    while todo:
        mod = todo.pop()
        if mod in seen:
            continue
        if not (FIGURES / f"{mod}.py").exists():
            raise ValueError(f"dualspin.output.figures has no module {mod!r}")
        seen.add(mod)
        for full in _imported(FIGURES / f"{mod}.py"):
            parts = full.split(".")
            if parts[:3] == ["dualspin", "output", "figures"] and len(parts) == 4:
                todo.append(parts[3])
    return tuple(sorted(seen))


@functools.cache
def code_sources(script, *figures):
    """The source files a rule's job runs: its script in workflow/scripts and every module it
    may import from the package and the scripts' helpers, transitively (:func:`_imported`).

    Of the figures package, only ``figures`` (names of its modules) and the figures modules
    they import count: a rule that imports the package to draw with one figure does not
    depend on the others.
    """
    allowed = {f"dualspin.output.figures.{m}" for f in figures for m in _figure_modules(f)}
    todo, seen = [SCRIPTS / script], set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        for name in _imported(path):
            if name.startswith("dualspin.output.figures.") and name not in allowed:
                continue
            found = _module_file(name)
            if found is not None:
                todo.append(found)
    return tuple(sorted(seen))


@functools.cache
def _file_digest(path):
    """SHA-256 of a file's path (relative to the workflow) and bytes, once per DAG build."""
    h = hashlib.sha256(str(path.relative_to(workflow.basedir)).encode())
    h.update(path.read_bytes())
    return h.digest()


#: the package's data files (templates, styles, schemas): every rule counts them
DATA_FILES = sorted(
    p
    for p in LIBRARY.rglob("*")
    if p.is_file() and p.suffix not in (".py", ".pyc") and "__pycache__" not in p.parts
)


def code_digest(script, *figures):
    """Hash of the code a job runs, in its params, so that an edit re-runs exactly the jobs
    whose script reaches the edited module (:func:`code_sources`), plus the package's data
    files. Editing one figure module re-runs the rules that draw with it; editing the shared
    style re-runs every figure."""
    h = hashlib.sha256()
    for path in [*code_sources(script, *figures), *DATA_FILES]:
        h.update(_file_digest(path))
    return h.hexdigest()[:16]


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
