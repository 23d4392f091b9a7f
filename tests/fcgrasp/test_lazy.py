"""Deferred imports (fcgrasp.lazy.defer_imports): a module runs at its first use, exactly once.

Each case runs in a fresh interpreter (deferral is for the rest of a process) on a small
package written into a temporary directory; its modules count how often they ran.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

FILES = {
    "pkg/__init__.py": "import runs\nruns.append('pkg')\nVALUE = 1\n",
    "pkg/sub.py": (
        "import runs\nruns.append('pkg.sub')\nfrom . import helper\nSUB = helper.HELP + 1\n"
    ),
    "pkg/helper.py": "import runs\nruns.append('pkg.helper')\nHELP = 41\n",
    "pkg/user.py": "from pkg import sub\nimport runs\nruns.append('pkg.user')\n",
    "plain.py": "import runs\nruns.append('plain')\nNAME = 'plain'\n",
    "runs.py": "log = []\nappend = log.append\n",
}


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    for name, text in FILES.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return tmp_path


def run(tree: Path, deferred: tuple[str, ...], body: str) -> dict:
    """Run ``body`` with ``deferred`` deferred; it fills ``out``, returned with the runs."""
    code = textwrap.dedent(
        f"""
        import json, sys
        sys.path.insert(0, {str(tree)!r})
        import runs
        from fcgrasp.lazy import defer_imports
        defer_imports({deferred!r})
        out = {{}}
        """
    )
    code += textwrap.dedent(body) + "\nout['runs'] = runs.log\nprint(json.dumps(out))\n"
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    return json.loads(done.stdout)


def test_a_deferred_module_runs_at_its_first_use_and_once(tree):
    out = run(
        tree,
        ("plain",),
        """
        import plain
        out["before"] = list(runs.log)
        out["name"] = plain.NAME
        import plain as again
        out["same"] = again is plain and sys.modules["plain"] is plain
        out["type"] = type(plain).__name__
        """,
    )
    assert out["before"] == []
    assert out["name"] == "plain"
    assert out["same"] and out["type"] == "module"
    assert out["runs"] == ["plain"]


def test_a_deferred_package_runs_before_its_submodule(tree):
    out = run(
        tree,
        ("pkg",),
        """
        import pkg.sub
        out["sub"] = pkg.sub.SUB
        out["value"] = pkg.VALUE
        """,
    )
    assert out["runs"] == ["pkg", "pkg.sub", "pkg.helper"]  # the package first, as always
    assert out["sub"] == 42 and out["value"] == 1


def test_a_submodule_imported_from_its_package_is_deferred(tree):
    out = run(
        tree,
        ("pkg.sub",),
        """
        import pkg.user
        out["before"] = list(runs.log)
        out["sub"] = pkg.user.sub.SUB
        out["attribute"] = pkg.sub is sys.modules["pkg.sub"]
        """,
    )
    assert out["before"] == ["pkg", "pkg.user"]  # `from pkg import sub` did not run it
    assert out["sub"] == 42 and out["attribute"]
    assert out["runs"] == ["pkg", "pkg.user", "pkg.sub", "pkg.helper"]


def test_from_a_deferred_module_import_a_name_runs_it_at_once(tree):
    out = run(tree, ("plain",), "from plain import NAME\nout['name'] = NAME\n")
    assert out == {"name": "plain", "runs": ["plain"]}


def test_a_name_the_module_lacks_is_still_an_attribute_error(tree):
    out = run(
        tree,
        ("plain",),
        """
        import plain
        try:
            plain.MISSING
        except AttributeError as error:
            out["error"] = str(error)
        out["has"] = hasattr(plain, "MISSING")
        """,
    )
    assert "MISSING" in out["error"] and out["has"] is False
    assert out["runs"] == ["plain"]


def test_a_missing_module_is_still_not_found_and_the_finder_leaves(tree):
    out = run(
        tree,
        ("no_such_module", "plain"),
        """
        from fcgrasp.lazy import _DeferringFinder
        try:
            import no_such_module
        except ModuleNotFoundError:
            out["missing"] = True
        import plain
        out["finders"] = sum(isinstance(f, _DeferringFinder) for f in sys.meta_path)
        """,
    )
    assert out["missing"] and out["finders"] == 0


def test_an_extension_module_is_imported_as_usual(tree):
    """A compiled module can only be made by its own loader: it is not deferred."""
    out = run(
        tree,
        ("numpy._core._multiarray_umath",),
        """
        import numpy
        module = sys.modules["numpy._core._multiarray_umath"]
        out["type"] = type(module).__name__
        out["works"] = float(numpy.add(1.0, 2.0))
        """,
    )
    assert out["type"] == "module" and out["works"] == 3.0
