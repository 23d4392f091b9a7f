"""Plan three-finger force-closure grasps on a mesh and print them.

python examples/plan_mesh.py [MESH] [MU]      (default: the shipped cube, mu = 0.5)
"""

import sys
from pathlib import Path

from fcgrasp import load_polyhedron, plan

ROOT = Path(__file__).resolve().parents[1]
mesh = sys.argv[1] if len(sys.argv) > 1 else ROOT / "scenarios" / "objects" / "cube.stl"
mu = float(sys.argv[2]) if len(sys.argv) > 2 else 0.5

# The mesh in metres (scale= converts other units); faces are planar patches with
# inward normals, numbered from 0.
polyhedron = load_polyhedron(mesh)
print(f"{mesh}: {len(polyhedron.faces)} faces, support faces {polyhedron.support_faces}")

# The planner ranks face triples by quality Q and builds contact points on the best ones;
# every grasp is verified force-closure (its epsilon is the Ferrari-Canny measure).
result = plan(polyhedron, mu, top_k=3)
if not result.grasps:
    print(f"no grasp: {result.reason}")
    sys.exit(1)

for k, grasp in enumerate(result.grasps):
    print(
        f"grasp {k}: faces {grasp.face_set.ids} ({grasp.face_set.kind}), "
        f"Q = {grasp.quality.total:.3f}, epsilon = {grasp.closure.epsilon:.4f}"
    )
    # Fingers 1 and 2, then the thumb (3): point and inward normal, object frame.
    rows = zip(grasp.points, grasp.normals, strict=True)
    for finger, (point, normal) in enumerate(rows, start=1):
        point, normal = (point.round(4) + 0.0).tolist(), (normal.round(3) + 0.0).tolist()
        print(f"  finger {finger}: point {point} normal {normal}")
