"""Input and output at the edges: bounded YAML 1.2 input (case files, design specs, the
pipeline's config); atomic output, so a failed or interrupted run never leaves a half-written
file that looks valid."""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import re
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import yaml

from dualspin.errors import DualspinError, OutOfRange, ParameterError, quote, raise_if_interrupted

if TYPE_CHECKING:  # pandas is imported where used, so the command line starts fast
    import pandas as pd

TABLE_SUFFIXES = (".csv", ".parquet")
MAX_YAML_BYTES = 64 * 1024  # a case file is ~600 B, the pipeline's config ~6 kB
MAX_YAML_DEPTH = 32  # nesting levels, aliases expanded
MAX_YAML_NODES = 100_000  # nodes, aliases expanded
_UMASK = os.umask(0)
os.umask(_UMASK)


WRITE_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO, errno.EROFS}


def _write_errno(exc: OSError) -> int | None:
    """The errno of a failed write (pyarrow puts it in the message only), else None."""
    if exc.errno in WRITE_ERRNOS:
        return exc.errno
    m = re.search(r"\[errno (\d+)\]", str(exc), re.I)
    return int(m.group(1)) if m and int(m.group(1)) in WRITE_ERRNOS else None


def _part_prefix(path: Path) -> str:
    """Temporary-file prefix beside ``path``: short, so any allowed name has room."""
    return f".{path.name[:64]}."


@contextlib.contextmanager
def atomic_paths(*paths: str | Path) -> Iterator[tuple[Path, ...]]:
    """Yield temporary paths beside ``paths``; rename all of them onto ``paths`` only when
    the block succeeds, so the outputs of one command appear together or not at all.

    On any exception (KeyboardInterrupt included), or after an interrupt that a library
    swallowed (:func:`~dualspin.errors.raise_if_interrupted`), every temporary ``.part`` file
    is removed and no target is touched. A write that fails for want of space (ENOSPC, a
    quota, a read-only or failing device) becomes one :class:`~dualspin.errors.DualspinError`
    naming the target.
    """
    targets = [Path(p) for p in paths]
    tmps: list[Path] = []
    try:
        for path in targets:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=_part_prefix(path), suffix=".part",
                                       dir=path.parent)
            os.close(fd)
            tmps.append(Path(tmp))
        yield tuple(tmps)
        raise_if_interrupted()
        for tmp in tmps:
            os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the usual permissions
        for tmp, path in zip(tmps, targets, strict=True):
            os.replace(tmp, path)
    except OSError as exc:
        code = _write_errno(exc)
        if code is None:
            raise
        named = [t for t, tmp in zip(targets, tmps, strict=False)
                 if exc.filename in (str(tmp), tmp)] or targets
        raise DualspinError(f"{', '.join(map(str, named))}: cannot write: "
                            f"{os.strerror(code)}; nothing written") from None
    finally:
        for tmp in tmps:
            tmp.unlink(missing_ok=True)


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success."""
    with atomic_paths(path) as (tmp,):
        yield tmp


STAGING_PREFIX = ".dualspin-staging-"


@contextlib.contextmanager
def staged_dir(out_dir: str | Path, names, optional=()) -> Iterator[Path]:
    """Yield a staging directory for the outputs ``names`` of ``out_dir``; move them into
    ``out_dir`` only when the block succeeds, so a command's outputs appear together or not
    at all.

    The staging directory is made inside ``out_dir`` (same file system: each move is a
    rename). On success every one of ``names`` the block wrote is renamed into place, after
    all of them are complete; on any exception (KeyboardInterrupt included) the staging
    directory is removed with everything in it, and so is ``out_dir`` if it was made here
    and is left empty.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        The output directory.
    names : sequence of str
        File names (no directories) the block writes into the staging directory; for
        writers that check a file's suffix (figures, recordings, tables), which cannot write
        to the ``.part`` paths of :func:`atomic_paths`.
    optional : sequence of str, optional
        Those of ``names`` the block may leave unwritten; any other one missing is an error
        and nothing is moved.
    """
    import shutil

    out = Path(out_dir)
    made = [p for p in (out, *out.parents) if not p.exists()]
    out.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=out))
    try:
        try:
            yield stage
        except DualspinError as exc:  # a failed write names the output, not its stage
            if type(exc) is not DualspinError:
                raise
            raise DualspinError(str(exc).replace(f"{stage}{os.sep}", f"{out}{os.sep}")
                                ) from None
        raise_if_interrupted()
        missing = [n for n in names if n not in optional and not (stage / n).is_file()]
        if missing:
            raise DualspinError(f"{out}: the command did not write {', '.join(missing)}; "
                                "nothing written")
        for name in names:
            if (stage / name).is_file():
                os.replace(stage / name, out / name)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        for p in made:  # innermost first
            with contextlib.suppress(OSError):
                p.rmdir()
        raise
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def check_output_path(path: str | Path, key: str, suffixes: tuple[str, ...]) -> Path:
    """An output path that can be written: allowed suffix, a one-line name the file system
    allows (length), not a directory, and a parent directory that exists (or can be made)
    and accepts new files. Checked before any work, so a long run is never lost to an
    unwritable target; ``key`` names the flag."""
    text = str(path)
    if not text.isprintable():
        raise ParameterError(key, f"{quote(text)}: the path holds a control character "
                             "(a line break?)")
    shown = text if len(text) <= 200 else quote(text)
    path = Path(path)
    if path.suffix not in suffixes:
        allowed = f"be {suffixes[0]}" if len(suffixes) == 1 else f"be one of {suffixes}"
        raise ParameterError(key, f"{shown}: suffix must {allowed}")
    parent = path.parent
    name_max, path_max = _limits(parent)
    for part in path.parts:
        if len(os.fsencode(part)) > name_max:
            raise ParameterError(key, f"{shown}: a name of {len(os.fsencode(part))} "
                                 f"bytes is longer than the {name_max} the file system allows")
    if len(os.fsencode(os.path.abspath(path))) >= path_max:
        raise ParameterError(key, f"{shown}: longer than the {path_max} bytes a path "
                             "may have")
    try:
        if path.is_dir():
            raise ParameterError(key, f"{path} is a directory")
        if path.exists() and not path.is_file():
            raise ParameterError(key, f"{path} exists and is not a regular file")
        while not parent.exists():
            parent = parent.parent
    except OSError as exc:
        raise ParameterError(key, f"{path}: {exc.strerror}") from None
    if not parent.is_dir():
        raise ParameterError(key, f"{path}: {parent} is not a directory")
    try:
        fd, probe = tempfile.mkstemp(prefix=_part_prefix(path), suffix=".part", dir=parent)
    except OSError as exc:
        raise ParameterError(key, f"{path}: cannot write in {parent}: {exc.strerror}") from None
    os.close(fd)
    os.unlink(probe)
    return path


def _limits(parent: Path) -> tuple[int, int]:
    """(longest name, longest path) in bytes on the file system holding ``parent``."""
    here = parent
    while True:
        try:
            if here.exists():
                return os.pathconf(here, "PC_NAME_MAX"), os.pathconf(here, "PC_PATH_MAX")
        except (OSError, ValueError):
            pass
        if here == here.parent:
            return 255, 4096
        here = here.parent


def _arrow_files():
    """Arrow's own local file system, for Parquet.

    Given a bare path, pandas opens a Python file object and Arrow's I/O threads read and
    write through it, taking the GIL. A thread of that pool that still wants the GIL while
    the interpreter exits is ended by the interpreter inside Arrow's C++ code, which aborts
    the process (``terminate called without an active exception``) after the work is done.
    With Arrow's file system no Arrow thread calls into Python.
    """
    import pyarrow.fs

    return pyarrow.fs.LocalFileSystem()


def check_table_suffix(path: str | Path, key: str = "path") -> Path:
    path = Path(path)
    if path.suffix not in TABLE_SUFFIXES:
        raise ParameterError(key, f"{path.name}: suffix must be one of {TABLE_SUFFIXES}")
    return path


def save_table(df: pd.DataFrame, tmp: str | Path, suffix: str) -> None:
    """Write CSV or Parquet (chosen by ``suffix``) to ``tmp`` as it is, not atomically:
    the writer inside :func:`write_table` or an :func:`atomic_paths` block."""
    if suffix == ".csv":
        df.to_csv(tmp, index=False, float_format="%.17g")
    else:
        df.to_parquet(str(tmp), index=False, filesystem=_arrow_files())


def write_table(df: pd.DataFrame, path: str | Path, key: str = "path") -> None:
    """Write CSV or Parquet by suffix, atomically; floats in CSV keep full precision."""
    path = check_table_suffix(path, key)
    with atomic_path(path) as tmp:
        save_table(df, tmp, path.suffix)


def read_table(path: str | Path) -> pd.DataFrame:
    """Read a ``.parquet`` or ``.csv`` table.

    Raises
    ------
    DualspinError
        One line naming the file when it is missing, truncated or otherwise not a table of
        its format (a damaged result: delete it and rerun).
    """
    import pandas as pd

    path = Path(path)
    try:
        if path.is_dir():  # Arrow would read it as a data set of its files
            raise IsADirectoryError(errno.EISDIR, "a directory, not a table file")
        if path.suffix == ".parquet":
            return pd.read_parquet(str(path), filesystem=_arrow_files())
        return pd.read_csv(path)
    except FileNotFoundError:
        raise DualspinError(f"{path}: no such file") from None
    except Exception as exc:  # noqa: BLE001 (pyarrow, pandas and OS errors alike)
        reason = " ".join(str(exc).split())[:200] or type(exc).__name__
        kind = "Parquet" if path.suffix == ".parquet" else "CSV"
        raise DualspinError(f"{path}: not a readable {kind} table ({reason}): the file is "
                            "damaged or incomplete; delete it and rerun") from None


def _jsonable(obj, where: str, non_finite: dict):
    """Plain JSON types; a non-finite float becomes null and its reason goes to ``non_finite``."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v, f"{where}/{k}", non_finite) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v, f"{where}/{i}", non_finite) for i, v in enumerate(obj)]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist(), where, non_finite)
    if isinstance(obj, np.generic):
        return _jsonable(obj.item(), where, non_finite)
    if isinstance(obj, float) and not np.isfinite(obj):
        non_finite[where or "/"] = f"not a finite number ({obj})"
        return None
    return obj


NON_FINITE_KEY = "non_finite"  # top-level key: JSON pointer of each null -> why it is null


def to_json(obj) -> str:
    """Strict JSON text (RFC 8259: no NaN or Infinity). Numpy scalars and arrays become plain
    numbers and lists; a non-finite float becomes null, and an object gets a top-level
    ``non_finite`` entry naming each such value (JSON pointer) and what it was. Other
    containers cannot carry the reason, so a non-finite value in them is an error."""
    non_finite: dict[str, str] = {}
    out = _jsonable(obj, "", non_finite)
    if non_finite:
        if not isinstance(out, dict) or NON_FINITE_KEY in out:
            raise ValueError(f"non-finite values at {sorted(non_finite)} cannot be annotated")
        out[NON_FINITE_KEY] = non_finite
    return json.dumps(out, indent=2, allow_nan=False) + "\n"


def write_json(obj, path: str | Path) -> None:
    """Write :func:`to_json` text atomically: every JSON result goes through here."""
    write_text(to_json(obj), path)


def write_text(text: str, path: str | Path) -> None:
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text)


# -- YAML input ---------------------------------------------------------------------------
def read_input(path: str | Path, limit: int = MAX_YAML_BYTES) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    Opened without blocking, so a FIFO or a device (``/dev/zero``) is refused at once
    rather than read until memory runs out; errors name the path.
    """
    key = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise ParameterError(key, f"cannot read: {exc.strerror}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            what = ("a directory" if stat.S_ISDIR(mode)
                    else "not a regular file (a FIFO or a device)")
            raise ParameterError(key, f"cannot read: is {what}")
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as f:
            data = f.read(limit + 1)
    except OSError as exc:
        raise ParameterError(key, f"cannot read: {exc.strerror}") from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise ParameterError(key, f"is larger than {limit // 1024} KiB, the limit of a YAML "
                             "input")
    return data


# The YAML 1.2 core schema (spec section 10.3.2): PyYAML resolves YAML 1.1, where 0300 is
# octal 192, 5:00 is 300, on/yes are booleans and 1e-2 is a string.
_CORE = (  # tag, regular expression, first characters
    ("null", r"~|null|Null|NULL|", ["~", "n", "N", ""]),
    ("bool", r"true|True|TRUE|false|False|FALSE", list("tTfF")),
    ("int", r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+", list("-+0123456789")),
    ("float", r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
     r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)", list("-+0123456789.")),
)
_FLOAT_MAX_BITS = 1024  # an integer of more bits is beyond the largest double


class YAML12Loader(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser,
                   yaml.composer.Composer, yaml.constructor.SafeConstructor,
                   yaml.resolver.BaseResolver):
    """PyYAML's safe loader with the YAML 1.2 core schema, duplicate keys refused and the
    nesting bounded while it is parsed (:data:`MAX_YAML_DEPTH`)."""

    def __init__(self, stream):
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        yaml.composer.Composer.__init__(self)
        yaml.constructor.SafeConstructor.__init__(self)
        yaml.resolver.BaseResolver.__init__(self)
        self.depth = 0

    def compose_node(self, parent, index):
        self.depth += 1
        try:
            if self.depth > MAX_YAML_DEPTH:
                raise yaml.composer.ComposerError(
                    None, None, f"nested deeper than {MAX_YAML_DEPTH} levels",
                    self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1

    def construct_yaml_int(self, node):
        text = self.construct_scalar(node)
        if len(text) > 400:
            return OutOfRange(text)
        if text.startswith(("0o", "0x")):
            value = int(text[2:], 8 if text[1] == "o" else 16)
        else:
            value = int(text, 10)  # leading zeros are decimal
        return OutOfRange(text) if value.bit_length() > _FLOAT_MAX_BITS else value

    def construct_yaml_float(self, node):
        text = self.construct_scalar(node)
        lower = text.lower()
        if lower.endswith(".inf"):
            return -math.inf if lower[0] == "-" else math.inf
        if lower == ".nan":
            return math.nan
        value = float(text)
        mantissa = lower.split("e")[0]
        if math.isinf(value) or (value == 0.0 and re.search("[1-9]", mantissa)):
            return OutOfRange(text)  # overflows to inf or underflows to 0
        return value

    def construct_yaml_bool(self, node):
        return self.construct_scalar(node).lower() == "true"

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                duplicate = key in seen
            except TypeError:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping", node.start_mark, "found an unhashable key",
                    key_node.start_mark) from None
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping", node.start_mark,
                    f"found duplicate key {quote(key)}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


for _tag, _rx, _first in _CORE:
    YAML12Loader.add_implicit_resolver(f"tag:yaml.org,2002:{_tag}", re.compile(f"^(?:{_rx})$"),
                                       _first)
for _tag in ("int", "float", "bool"):
    YAML12Loader.add_constructor(f"tag:yaml.org,2002:{_tag}",
                                 getattr(YAML12Loader, f"construct_yaml_{_tag}"))


def _expansion(node, level: int, memo: dict, active: set) -> tuple[int, int]:
    """(nodes, height) of ``node`` with every alias expanded; refused beyond the limits."""
    key = id(node)
    if key in active:
        raise yaml.composer.ComposerError(None, None, "found a recursive alias",
                                          node.start_mark)
    if key not in memo:
        active.add(key)
        if isinstance(node, yaml.SequenceNode):
            children = node.value
        elif isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        else:
            children = []
        size, height = 1, 1
        for child in children:
            s, h = _expansion(child, level + 1, memo, active)
            size, height = size + s, max(height, h + 1)
            if size > MAX_YAML_NODES:
                raise yaml.composer.ComposerError(
                    None, None, f"aliases expand to more than {MAX_YAML_NODES} nodes",
                    node.start_mark)
        active.discard(key)
        memo[key] = size, height
    size, height = memo[key]
    if level + height > MAX_YAML_DEPTH + 1:
        raise yaml.composer.ComposerError(
            None, None, f"aliases expand to nesting deeper than {MAX_YAML_DEPTH} levels",
            node.start_mark)
    return size, height


def parse_yaml(data: bytes, source: str):
    """Parse one YAML 1.2 document (UTF-8 bytes) with :class:`YAML12Loader`; aliases are
    expanded under :data:`MAX_YAML_NODES` and :data:`MAX_YAML_DEPTH`. Errors are one
    :class:`ParameterError` naming ``source:line:column``."""
    if b"\0" in data:
        raise ParameterError(source, "is a binary file, not YAML")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(
            source, f"is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})"
        ) from None
    loader = YAML12Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _expansion(node, 1, {}, set())
        return loader.construct_document(node)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        context = f" ({exc.context})" if exc.context else ""
        raise ParameterError(where, f"{exc.problem}{context}") from None
    except yaml.YAMLError as exc:  # reader errors (control characters) carry no mark
        raise ParameterError(source, " ".join(str(exc).split())[:200]) from None
    finally:
        loader.dispose()


def read_yaml(path: str | Path, limit: int = MAX_YAML_BYTES):
    """Read and parse a YAML input file: :func:`read_input`, then :func:`parse_yaml`. The
    one YAML loader of the package: case files, design specs and the pipeline's config."""
    return parse_yaml(read_input(path, limit), str(path))


def _merge(base: dict, update: dict) -> None:
    """Deep-update ``base`` with ``update`` as Snakemake merges config files (mappings merged
    key by key, everything else replaced)."""
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _merge(base[key], value)
        else:
            base[key] = value


def load_config(files, overrides=None) -> dict:
    """The pipeline's config read as YAML 1.2: the config files merged in order, then the
    command line's overrides.

    Snakemake reads its config files as YAML 1.1, where ``0300`` is 192, ``5:00`` is 300,
    ``on`` is true and ``1e-2`` a string. The workflow replaces its config with this reading
    (every file through :func:`read_yaml`: bounded, no duplicate keys), so the numbers the
    pipeline uses are the ones the case files would give.

    Parameters
    ----------
    files : sequence of str or pathlib.Path
        The config files, lowest precedence first (the Snakefile's ``configfile:``, then
        ``--configfile`` ones).
    overrides : mapping, optional
        ``--config KEY=VALUE`` values (as Snakemake parsed them), applied last.

    Returns
    -------
    dict
        The merged config.

    Raises
    ------
    ParameterError
        Naming the file (and ``line:column``) when one cannot be read or parsed, or does not
        hold a mapping at its top.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "a.yaml").write_text("sweep: {n: 0300, trust: 1e-2, name: on}\\n")
    >>> _ = (d / "b.yaml").write_text("sweep: {name: off}\\n")
    >>> load_config([d / "a.yaml", d / "b.yaml"])
    {'sweep': {'n': 300, 'trust': 0.01, 'name': 'off'}}
    """
    merged: dict = {}
    for path in files:
        data = read_yaml(path)
        if data is None:
            continue
        if not isinstance(data, dict):
            raise ParameterError(str(path), "must hold a mapping of config keys, got "
                                 f"{type(data).__name__}")
        _merge(merged, data)
    _merge(merged, dict(overrides or {}))
    return merged
