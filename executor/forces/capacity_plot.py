"""A picture of a grasp's capacity (PNG, JPEG, PDF or SVG): the force and torque surfaces.

Each direction d of the Fibonacci sphere is drawn at s(d)·d, s the capacity
along d; the points are joined by the sphere's triangulation (the convex hull
of the unit directions) and coloured by s. The weakest direction is marked.
Uses matplotlib's object API with the Agg canvas: no global backend, no display.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from executor.forces.capacity import CapacityResult
from fcgrasp.errors import InputError

PICTURE_FORMATS = {".png": "png", ".jpg": "jpeg", ".jpeg": "jpeg", ".pdf": "pdf", ".svg": "svg"}
"""File suffix (any case) -> the matplotlib format written."""
MESH_Z, MARKER_Z = 1, 3
"""Drawing order in a panel (its depth sort is off): the weakest direction over the surface."""


def picture_format(path: str | Path) -> str:
    """The matplotlib format named by the suffix of ``path``; :class:`InputError` for others.

    matplotlib would write PNG into ``p.xyz`` (its default) and its suffixes
    include raw RGBA and LaTeX code: only pictures are taken.
    """
    suffix = Path(path).suffix
    if suffix.lower() not in PICTURE_FORMATS:
        what = f"cannot write a {suffix!r} picture" if suffix else "no suffix to name the format"
        raise InputError(f"{path}: {what}; use {_names()}")
    return PICTURE_FORMATS[suffix.lower()]


def _names() -> str:
    suffixes = list(PICTURE_FORMATS)
    return ", ".join(suffixes[:-1]) + " or " + suffixes[-1]


def plot_capacity(result: CapacityResult, path: str | Path, title: str | None = None) -> Path:
    """Write the capacity picture of ``result`` to ``path`` and return the path.

    The format follows the suffix: .png, .jpg/.jpeg, .pdf or .svg (:func:`picture_format`).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from scipy.spatial import ConvexHull, QhullError

    picture = picture_format(path)
    if not result.holds_load:
        raise InputError("the grasp cannot hold its load: there is no capacity to plot")
    if len(result.directions) < 4:
        raise InputError("a capacity plot needs at least 4 directions")
    try:
        triangles = ConvexHull(result.directions).simplices
    except QhullError:
        raise InputError(
            "a capacity plot needs directions around the sphere; these lie in one plane"
        ) from None
    figure = Figure(figsize=(11, 5.2), dpi=110)
    FigureCanvasAgg(figure)
    panels = (
        (result.force, "extra force", "N"),
        (result.torque, "extra torque about the centre of mass", "N·m"),
    )
    for index, (values, label, unit) in enumerate(panels, start=1):
        # matplotlib's depth sort puts every collection above every line and text, so the
        # weakest direction vanished behind the surface: artists go by MESH_Z and MARKER_Z.
        axes = figure.add_subplot(1, 2, index, projection="3d", computed_zorder=False)
        _surface(figure, axes, result.directions, np.asarray(values), triangles, unit)
        axes.set_title(f"{label} ({unit})\nmin {np.min(values):.3g} {unit}", fontsize=10)
    problem = result.problem
    figure.suptitle(
        title
        or (
            f"grasp capacity: mass {problem.mass:g} kg, mu {problem.mu:g}, "
            f"f_n in [{problem.f_min.min():g}, {problem.f_max.max():g}] N, "
            f"{len(result.directions)} directions"
        ),
        fontsize=11,
    )
    path = Path(path)
    figure.savefig(path, format=picture)
    return path


def _surface(figure, axes, directions, values, triangles, unit: str) -> None:
    """One capacity surface, coloured by magnitude, with the weakest direction marked."""
    from matplotlib import cm
    from matplotlib.colors import Normalize
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    finite = np.isfinite(values)
    if not finite.any():
        axes.text2D(0.5, 0.5, "unbounded in every direction", transform=axes.transAxes)
        return
    top = float(values[finite].max())
    shown = np.where(finite, values, top)  # unbounded directions drawn at the largest finite
    points = directions * shown[:, None]
    norm = Normalize(vmin=0.0, vmax=top if top > 0 else 1.0)
    colours = cm.viridis(norm(shown[triangles].mean(axis=1)))
    mesh = Poly3DCollection(
        points[triangles], facecolors=colours, edgecolors="k", linewidths=0.2, zorder=MESH_Z
    )
    mesh.set_alpha(0.6)
    axes.add_collection3d(mesh)
    reach = max(top, 1e-9) * 1.05
    weakest = int(np.argmin(values))
    tip, out = points[weakest], directions[weakest] * reach
    # Drawn over the surface, wherever the view puts it: dashed from the origin to the
    # weakest point (inside the surface), solid from there outwards.
    marker = {"color": "red", "zorder": MARKER_Z}
    axes.plot([0, tip[0]], [0, tip[1]], [0, tip[2]], linestyle="--", linewidth=1.2, **marker)
    axes.plot([tip[0], out[0]], [tip[1], out[1]], [tip[2], out[2]], linewidth=2, **marker)
    axes.scatter(*tip, s=25, depthshade=False, **marker)
    axes.text(*out, " weakest" + _far_side(axes, directions[weakest]), fontsize=8, **marker)
    for setter in (axes.set_xlim, axes.set_ylim, axes.set_zlim):
        setter(-reach, reach)
    axes.set_box_aspect((1, 1, 1))
    axes.set_xlabel("x")
    axes.set_ylabel("y")
    axes.set_zlabel("z")
    mappable = cm.ScalarMappable(norm=norm, cmap=cm.viridis)
    figure.colorbar(mappable, ax=axes, shrink=0.6, pad=0.1, label=unit)


def _far_side(axes, direction: np.ndarray) -> str:
    """The label's note when ``direction`` points away from the viewer: drawn over the
    surface, the marker no longer shows its depth."""
    elev, azim = np.radians(axes.elev), np.radians(axes.azim)
    eye = np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])
    return " (far side)" if float(direction @ eye) < 0 else ""
