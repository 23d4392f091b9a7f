"""Drawing helpers of :mod:`fcgrasp.figures`: regions, points, lines, strips, arrows, axes.

Coordinates come in metres (2-D, in a plane's frame) and are drawn in
centimetres. Matplotlib is imported inside the functions that need it.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import box as shapely_box
from shapely.geometry.base import BaseGeometry

from fcgrasp import planar

if TYPE_CHECKING:
    from matplotlib.axes import Axes

CM = 100.0
"""Metres to centimetres: every coordinate is drawn in cm."""
COLOURS = ("tab:blue", "tab:green", "tab:red")
"""Finger 1, finger 2, thumb."""
ROLES = ("finger 1", "finger 2", "thumb")
DASHES = ("--", "-.", ":")
"""Strip lines of finger 1, finger 2 and the thumb (coinciding lines stay visible)."""


def new_axes() -> tuple:
    """A figure with one axes on the Agg canvas."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(10.5, 6.5), dpi=100)
    FigureCanvasAgg(figure)
    axes = figure.add_axes((0.08, 0.09, 0.6, 0.78))
    return figure, axes


def save(figure, path: Path) -> Path:
    """Render the figure to a PNG file."""
    figure.savefig(path, dpi=100)
    return path


def finish(axes: Axes, view: BaseGeometry, title: str) -> None:
    """Equal scales on the view box, cm labels, the legend outside the axes."""
    x0, y0, x1, y1 = view.bounds
    axes.set_xlim(x0 * CM, x1 * CM)
    axes.set_ylim(y0 * CM, y1 * CM)
    axes.set_aspect("equal", adjustable="box")
    axes.set_xlabel("x (cm)")
    axes.set_ylabel("y (cm)")
    axes.set_title(title, fontsize=10)
    axes.grid(True, linewidth=0.3, alpha=0.5)
    handles, labels = axes.get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    axes.legend(
        unique.values(), unique.keys(), loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8
    )


def finish_zoom(axes: Axes, inset: Axes, view: BaseGeometry) -> None:
    """The inset's limits on ``view``, equal scales, no labels; its frame drawn on ``axes``."""
    x0, y0, x1, y1 = view.bounds
    inset.set_xlim(x0 * CM, x1 * CM)
    inset.set_ylim(y0 * CM, y1 * CM)
    inset.set_aspect("equal", adjustable="box")
    inset.tick_params(labelsize=7)
    inset.set_title("zoom (cm)", fontsize=8)
    axes.indicate_inset_zoom(inset, edgecolor="0.3")


def zoom_box(points_2d: list, view: BaseGeometry, share: float = 0.12) -> BaseGeometry | None:
    """A box around clustered points when they span under ``share`` of the view, else None.

    The constructions of §3.3 and §4 (c_ua, c_I^p, c_m^p, P_m, P_I) often sit
    within a millimetre of each other on a face several centimetres wide, where
    their labels overlap: an inset shows them apart.
    """
    points = np.array([p for p in points_2d if p is not None], dtype=float).reshape(-1, 2)
    size = float(np.ptp(np.asarray(view.exterior.coords), axis=0).max())
    if len(points) < 2 or float(np.ptp(points, axis=0).max()) >= share * size:
        return None
    lo, hi = points.min(axis=0), points.max(axis=0)
    half = max(0.75 * float((hi - lo).max()), 0.005 * size)
    centre = 0.5 * (lo + hi)
    return shapely_box(*(centre - half), *(centre + half))


def distance(
    axes: Axes, start, end, text: str, colour: str = "0.25", named_from: float = 0.0
) -> None:
    """A measured distance (d_1..d_4 of §3.3): a double arrow from ``start`` to ``end``,
    named when it is at least ``named_from`` long (m; shorter ones are named in the inset)."""
    if start is None or end is None:
        return
    length = float(np.linalg.norm(np.asarray(end) - np.asarray(start)))
    if length == 0:
        return
    (x0, y0), (x1, y1) = np.asarray(start) * CM, np.asarray(end) * CM
    style = {"arrowstyle": "<->", "color": colour, "lw": 1.0, "shrinkA": 0, "shrinkB": 0}
    axes.annotate("", xy=(x1, y1), xytext=(x0, y0), arrowprops=style, zorder=6)
    if length < named_from:
        return
    axes.annotate(
        text, ((x0 + x1) / 2, (y0 + y1) / 2), textcoords="offset points", xytext=(3, 3),
        color=colour, fontsize=8, zorder=6,
    )  # fmt: skip


def view_box(points_2d: np.ndarray, margin: float = 0.25) -> BaseGeometry:
    """A box around 2-D points, enlarged by ``margin`` of its largest side."""
    lo, hi = points_2d.min(axis=0), points_2d.max(axis=0)
    pad = margin * float((hi - lo).max())
    return shapely_box(*(lo - pad), *(hi + pad))


def draw_region(axes: Axes, region: BaseGeometry, view: BaseGeometry | None = None, **style):
    """Draw a shapely geometry (polygons filled, lines and points stroked), clipped to ``view``."""
    if region is None or region.is_empty:
        return
    if view is not None:
        region = region.intersection(view)
    label = style.pop("label", None)
    for part in getattr(region, "geoms", [region]):
        if isinstance(part, shapely.Polygon):
            xy = np.asarray(part.exterior.coords) * CM
            axes.fill(xy[:, 0], xy[:, 1], label=label, **style)
            for hole in part.interiors:
                ring = np.asarray(hole.coords) * CM
                axes.fill(ring[:, 0], ring[:, 1], color="white")
        elif isinstance(part, shapely.LineString | shapely.LinearRing):
            xy = np.asarray(part.coords) * CM
            colour = style.get("edgecolor", style.get("facecolor", style.get("color", "k")))
            width = style.get("linewidth", 3)
            axes.plot(xy[:, 0], xy[:, 1], color=colour, linewidth=width, label=label)
        elif isinstance(part, shapely.Point):
            axes.plot(part.x * CM, part.y * CM, "o", color=style.get("edgecolor", "k"), label=label)
        elif hasattr(part, "geoms"):
            draw_region(axes, part, None, label=label, **style)
        label = None


def draw_point(
    axes: Axes, point, label: str, marker: str = "o", colour: str = "k", text=None, offset=(5, 5)
) -> None:
    """A marked point with a legend entry and an optional text label beside it."""
    if point is None:
        return
    x, y = np.asarray(point, dtype=float) * CM
    axes.plot(x, y, marker, color=colour, markersize=7, label=label, zorder=5)
    if text:
        axes.annotate(text, (x, y), textcoords="offset points", xytext=offset, fontsize=9)


def draw_line(axes: Axes, point, direction, view: BaseGeometry, label: str, **style) -> None:
    """The line through ``point`` with ``direction``, clipped to the view box."""
    size = float(np.ptp(np.asarray(view.exterior.coords), axis=0).max())
    segment = planar.line(point, direction, 4 * size).intersection(view)
    if segment.is_empty:
        return
    xy = np.asarray(segment.coords) * CM
    axes.plot(xy[:, 0], xy[:, 1], label=label, **style)


def strip_lines(axes, region, direction, view, index: int, label: str) -> None:
    """The two lines along ``direction`` through the region's extreme points (its strip)."""
    if region is None or region.is_empty or np.linalg.norm(direction) < 1e-12:
        return
    across = planar.perpendicular(direction)
    lo, hi = planar.extent(region, across)
    for value in (lo, hi):
        style = {"color": COLOURS[index], "ls": DASHES[index], "lw": 1.3, "zorder": 4}
        draw_line(axes, value * across, direction, view, label, **style)
        label = None


def draw_faces(axes: Axes, regions, ids, suffix: str) -> None:
    """The three projected faces A_i^<suffix>, in their role colours."""
    for index, region in enumerate(regions):
        draw_region(
            axes,
            region,
            facecolor=COLOURS[index],
            edgecolor=COLOURS[index],
            alpha=0.35,
            zorder=2,
            label=f"$A_{index + 1}^{suffix}$ ({ROLES[index]}, face {ids[index]})",
        )


def arrow(axes: Axes, start, direction, view: BaseGeometry, colour: str, text: str) -> None:
    """An arrow of a fifth of the view's size along ``direction``, labelled."""
    size = float(np.ptp(np.asarray(view.exterior.coords), axis=0).max())
    d = np.asarray(direction, dtype=float)
    d = 0.15 * size * d / np.linalg.norm(d)
    x, y = np.asarray(start) * CM
    axes.annotate(
        "",
        xy=(x + d[0] * CM, y + d[1] * CM),
        xytext=(x, y),
        arrowprops={"arrowstyle": "->", "color": colour, "lw": 1.5},
    )
    axes.annotate(text, (x + d[0] * CM, y + d[1] * CM), color=colour, fontsize=10)
