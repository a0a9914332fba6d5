"""The layering of DESIGN.md is a contract: import-linter checks it on every `make test`.

The contracts live in pyproject.toml (``[tool.importlinter]``): the layers from ``_kernels`` up to
``cli``, and no library module importing the root package. The first test checks today's tree;
the second plants violations in a copy and checks that each is caught, so a contract that has
silently stopped matching anything fails too.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import importlinter  # noqa: F401 - a dev extra; without it the contract must fail, not skip

ROOT = Path(__file__).resolve().parents[1]
LINT = ("import sys; from importlinter.cli import lint_imports; "
        "sys.exit(lint_imports(config_filename=sys.argv[1], no_cache=True, no_logo=True))")


def lint(src):
    """(exit code, output) of import-linter over the package in folder ``src``."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(src), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.run([sys.executable, "-c", LINT, str(ROOT / "pyproject.toml")], cwd=src,
                          env=env, capture_output=True, text=True, timeout=300)
    return proc.returncode, proc.stdout + proc.stderr


def test_the_code_keeps_the_layer_contracts():
    rc, out = lint(ROOT / "src")
    assert rc == 0, out
    assert "BROKEN" not in out and "Contracts: 2 kept, 0 broken" in out, out


def _plant(path, line):
    path.write_text(path.read_text() + "\n\n" + line + "\n")


def test_planted_violations_are_caught(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(ROOT / "src" / "mantis", src / "mantis",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    m = src / "mantis"
    # a lazy import inside a function counts as much as one at the top of the module
    _plant(m / "spatial" / "so3.py", "def _planted():\n    from ..viz import plots  # noqa")
    _plant(m / "_kernels" / "so3.py", "from ..errors import MantisError  # noqa")
    _plant(m / "kinematics" / "forward.py", "import mantis  # noqa")
    (m / "newpackage").mkdir()
    (m / "newpackage" / "__init__.py").write_text("")
    # a package of the open issues is bound the moment it exists
    (m / "control").mkdir(exist_ok=True)          # exists now: overwrite its __init__
    (m / "control" / "__init__.py").write_text("from ..viz import plots  # noqa\n")
    (m / "sensors").mkdir(exist_ok=True)        # exists now: overwrite its __init__
    (m / "sensors" / "__init__.py").write_text("")
    _plant(m / "planning" / "graphs.py", "def _planted():\n    from .. import sensors  # noqa")
    rc, out = lint(src)
    assert rc == 1, out
    flat = " ".join(out.split())
    assert "mantis.spatial.so3 -> mantis.viz" in flat, out
    assert "mantis._kernels.so3 -> mantis.errors" in flat, out
    assert "mantis.kinematics.forward -> mantis" in flat, out
    assert "newpackage" in flat, out  # exhaustive: a new package must be given a layer
    assert "mantis.control -> mantis.viz" in flat, out
    assert "mantis.planning.graphs -> mantis.sensors" in flat, out  # planning is below sensors
