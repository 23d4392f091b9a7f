"""Write the meshes the project ships: ``python scenarios/objects/make_objects.py``.

Each object is an exact solid from :mod:`fcgrasp.shapes`, in metres, standing
on z = 0. The formats vary on purpose so that every loader is exercised.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from fcgrasp import shapes
from fcgrasp.paper_example import paper_example_mesh

HERE = Path(__file__).resolve().parent

L_OUTLINE = np.array(
    [[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.08], [0.0, 0.08]]
)


def shipped_objects() -> dict[str, trimesh.Trimesh]:
    """File name -> mesh of every shipped object."""
    return {
        "cube.stl": shapes.box(0.05, 0.05, 0.05),
        "box.obj": shapes.box(0.10, 0.06, 0.04),
        "triangular_prism.ply": shapes.prism(shapes.regular_polygon(3, 0.04), 0.06),
        "wedge.off": shapes.wedge(0.08, 0.06, 0.04),
        "tetrahedron.stl": shapes.regular_tetrahedron(0.08),
        "l_extrusion.obj": shapes.prism(L_OUTLINE, 0.04),
        "paper_example.obj": paper_example_mesh(),
    }


def main() -> None:
    for name, mesh in shipped_objects().items():
        mesh.export(HERE / name)
        print(f"wrote {name}: {len(mesh.faces)} triangles")


if __name__ == "__main__":
    main()
