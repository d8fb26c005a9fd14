"""The command-line package: its entry points, its module per subcommand, its imports."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

import dualspin

CLI = Path(dualspin.__file__).parent / "cli"
ENV = {**os.environ, "PYTHONPATH": str(CLI.parent.parent)}


@pytest.mark.parametrize("module", ["dualspin", "dualspin.cli"])
def test_module_entry_points(module):
    p = subprocess.run([sys.executable, "-m", module, "--version"], env=ENV,
                       capture_output=True, text=True, timeout=60)
    assert (p.returncode, p.stdout.strip(), p.stderr) == (0, f"dualspin {dualspin.__version__}",
                                                           "")


def test_package_import_is_light():
    """``import dualspin.cli`` loads no numpy: ``python -m dualspin.cli`` installs its
    interrupt handlers first."""
    code = "import sys, dualspin.cli; print('numpy' in sys.modules)"
    p = subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True, text=True,
                       timeout=60)
    assert p.stdout.strip() == "False", p.stderr


def test_one_module_per_subcommand():
    from dualspin.cli import COMMANDS, build_parser

    for name, (add, run) in COMMANDS.items():
        assert add.__module__ == run.__module__ == f"dualspin.cli.{name}"
    assert set(build_parser()._subparsers._group_actions[0].choices) == set(COMMANDS)


def test_no_private_name_imported_across_modules():
    for path in CLI.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("dualspin"):
                private = [a.name for a in node.names if a.name.startswith("_")
                           and a.name != "__version__"]
                assert not private, f"{path.name} imports {private} from {node.module}"
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                    and node.value.id in {"shared", "search", "commands", "kbm"} \
                    and node.attr.startswith("_"):
                raise AssertionError(f"{path.name} uses {node.value.id}.{node.attr}")
