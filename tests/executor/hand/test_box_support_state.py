"""coal's box support scale is the same in every process, whatever it asked coal first.

coal 3.0 keeps the factor by which a box's support scales its negative half-sides in a
function-local static that the process's first box query sets (1 + 1e-10 for a direction
with a zero component, else 1): a reach's answer depended on the worker's earlier objects
(random_urdfs 204 after 201, docs/dataset.md). executor.hand.collision fixes it at 1 on
import (``_fix_box_support``). The state is per process, so each case runs in a fresh
interpreter.
"""

from __future__ import annotations

import json
import subprocess
import sys

# Distances that carry the scale: the probe of box_support_scale (axis-aligned, so it is also
# the query that sets 1 + 1e-10 when it comes first) and the palm box against a tetrahedron
# mesh, turned, as the IK's clearance rows ask it.
QUERIES = """
import coal, numpy as np, pinocchio as pin

def box_to_ball():
    ball = coal.Transform3s(np.eye(3), np.array([-3.0, 0.0, 0.0]))
    return coal.distance(coal.Box(2.0, 2.0, 2.0), coal.Transform3s(), coal.Ellipsoid(0.5, 0.5, 0.5),
                         ball, coal.DistanceRequest(), coal.DistanceResult())

def palm_to_mesh():
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(4, 4)
    mesh.addVertices(np.array([[0.0, 0, 0], [0.06, 0, 0], [0, 0.05, 0], [0.01, 0.01, 0.04]]))
    mesh.addTriangles(np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]], dtype=np.int32))
    mesh.endModel()
    palm = coal.Transform3s(pin.rpy.rpyToMatrix(0.2, -2.9, 0.4), np.array([0.02, 0.01, -0.03]))
    return coal.distance(coal.Box(0.1, 0.08, 0.02), palm, mesh, coal.Transform3s(),
                         coal.DistanceRequest(), coal.DistanceResult())

def digit_to_palm():
    tip = coal.Transform3s(pin.rpy.rpyToMatrix(0.3, 0.5, 0.7), np.array([0.05, 0.02, 0.03]))
    return coal.distance(coal.Cylinder(0.009, 0.055), tip, coal.Box(0.1, 0.08, 0.02),
                         coal.Transform3s(), coal.DistanceRequest(), coal.DistanceResult())
"""


def run(script: str) -> dict:
    """Run ``script`` (after :data:`QUERIES`) in a fresh interpreter; the JSON it prints."""
    done = subprocess.run(
        [sys.executable, "-c", QUERIES + script], capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.splitlines()[-1])


def test_the_box_distances_are_the_same_whichever_box_query_comes_first():
    script = """
import json
import executor.hand.collision
first = [{first}]
print(json.dumps({{"ball": box_to_ball().hex(),
                   "palm": palm_to_mesh().hex(), "digit": digit_to_palm().hex()}}))
"""
    axis_first = run(script.format(first="box_to_ball()"))
    turned_first = run(script.format(first="digit_to_palm()"))
    assert axis_first == turned_first
    assert float.fromhex(axis_first["ball"]) == 1.5  # the box exact: nothing scaled


def test_without_the_fix_the_first_query_decides():
    """The coal behaviour the fix works around, so that the test above can fail: in a process
    that never imports executor, the box query that comes first sets the scale."""
    script = """
import json
first = {first}
print(json.dumps({{"ball": box_to_ball()}}))
"""
    assert abs(run(script.format(first="box_to_ball()"))["ball"] - (1.5 - 1e-10)) < 1e-15
    assert run(script.format(first="digit_to_palm()"))["ball"] == 1.5


def test_a_box_query_before_the_import_is_reported():
    script = """
import json, warnings
box_to_ball()  # axis-aligned, before the import: coal fixes 1 + 1e-10
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    import executor.hand.collision as collision
from fcgrasp.errors import FcgraspWarning
print(json.dumps({"scale": collision.BOX_SUPPORT_SCALE,
                  "warned": [str(w.message) for w in caught if w.category is FcgraspWarning]}))
"""
    found = run(script)
    assert abs(found["scale"] - (1.0 + 1e-10)) < 1e-15
    assert len(found["warned"]) == 1 and "box support scale" in found["warned"][0]
