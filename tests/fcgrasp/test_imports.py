"""Planning starts fast: importing the planner loads neither scipy nor trimesh (issue 17)."""

import subprocess
import sys


def test_import_planner_loads_no_scipy_or_trimesh():
    code = (
        "import sys, fcgrasp.planner, fcgrasp.closure, fcgrasp.polyhedron; "
        "print(sorted(m for m in ('scipy', 'trimesh', 'networkx') if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
