"""PNG figures of a plan's auxiliary planes, in the manner of the paper's Figs. 3, 5, 6 and 9.

:func:`write_figures` writes, into a directory (created if missing):

* ``<stem>_grasp0_pi_s.png``: Π_s of the first grasp's set (grasp 0: grasps are
  numbered from 0, as in the plan's JSON) (Figs. 3a, 5 left):
  the projected faces A_i^s, the two lines bounding each face's strip along the
  x axis of Π_s (n_b^s, e or L_c, or n_2^s by type, the direction of e_A1A2),
  the common band (T^s_123 for non-parallel sets, F^s_ig for double sets,
  F^s_123 of A^s_13 and A^s_2 for simple sets), the region F^s, c_m^s, c_I^s,
  the distances d_1^s and d_2^s (eq. 2) and e_A1A2;
* ``<stem>_grasp0_pi_l.png``, for non-parallel sets only (Fig. 3c): Π_l with
  A_i^l, the strips along n_i^l and T^l_123;
* ``<stem>_grasp<k>_pi_p.png`` for each grasp k (Figs. 5 right, 6, 9): Π_p with
  the object's section, the segments a_i, U_a, P^p, c_ua, c_I^p, and for
  §4.1 sets P_m, the lines Lc^p_1, L_pm1 and L_pm2, P_I and the three force
  lines from the contacts meeting at P_I; for §4.2 sets a'_1, a'_2, c_a'i,
  L_p3 and P_1..P_3; the distances d_1^p..d_4^p (eqs. 2, 4); and an inset
  enlarging the construction's points when they crowd each other.

A plan without a grasp gives no figure. Axes are in centimetres with equal
scales. Matplotlib is imported lazily, inside the drawing functions of
:mod:`fcgrasp.figure_parts`, through its object-oriented Agg canvas (no
pyplot, no global backend switch), so planning without figures never loads it.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import LineString
from shapely.geometry.base import BaseGeometry

from fcgrasp import convex, planar
from fcgrasp import figure_parts as parts
from fcgrasp.output_dir import make_output_dir
from fcgrasp.position import projections

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from fcgrasp.frames import PlaneFrame
    from fcgrasp.planner import Grasp, Plan


def write_figures(plan: Plan, directory: str | Path) -> list[Path]:
    """Write the PNGs described in the module docstring; return their paths in order."""
    directory = make_output_dir(directory, "--figures")
    if not plan.grasps:
        return []
    stem = Path(plan.polyhedron.source).stem
    first = plan.grasps[0]
    written = [parts.save(_draw_pi_s(plan, first), directory / f"{stem}_grasp0_pi_s.png")]
    if first.face_set.kind == "non-parallel" and "T^l_123" in first.face_set.position.regions:
        written.append(parts.save(_draw_pi_l(plan, first), directory / f"{stem}_grasp0_pi_l.png"))
    for rank, grasp in enumerate(plan.grasps):
        written.append(
            parts.save(_draw_pi_p(plan, grasp), directory / f"{stem}_grasp{rank}_pi_p.png")
        )
    return written


def _title(plan: Plan, grasp: Grasp, plane: str) -> str:
    """Object, set (face ids by role, numbered from 0 as in the JSON) and type, then the plane."""
    ids = grasp.face_set.ids
    stem = Path(plan.polyhedron.source).stem
    roles = ", ".join(f"{role} = face {i}" for role, i in zip(parts.ROLES, ids, strict=True))
    return (
        f"{stem}: set {{{ids[0]}, {ids[1]}, {ids[2]}}} ({roles}; ids from 0)\n"
        f"{grasp.face_set.kind}, {plane}"
    )


def _object_outline(axes: Axes, plan: Plan, frame: PlaneFrame, label: str) -> BaseGeometry:
    """The object's projection on a plane (its convex hull U_ob), drawn as an outline."""
    points = frame.project(plan.polyhedron.vertices)
    hull = shapely.MultiPoint(points).convex_hull
    xy = np.asarray(hull.exterior.coords) * parts.CM
    axes.plot(xy[:, 0], xy[:, 1], color="0.4", lw=1, ls=":", label=label)
    return parts.view_box(points)


def _draw_pi_s(plan: Plan, grasp: Grasp):
    """Π_s (Figs. 3a and 5, left): A_i^s, the strips along e_A1A2, the band, F^s, c_m^s."""
    face_set, position = grasp.face_set, grasp.face_set.position
    frame, regions = position.frame_s, position.regions
    figure, axes = parts.new_axes()
    view = _object_outline(axes, plan, frame, "$U_{ob}^s$ (object's projection)")
    parts.draw_faces(axes, position.projections, face_set.ids, "s")
    x_axis = np.array([1.0, 0.0])
    if face_set.kind == "simple-opposite-parallel":
        a13 = planar.from_pieces(regions["A^s_13"])
        parts.draw_region(
            axes,
            a13,
            facecolor="none",
            edgecolor="purple",
            hatch="xx",
            label=r"$A^s_{13}=A^s_1\cap A^s_3$",
        )
        banded = [(a13, 0, "strip of $A^s_{13}$"), (position.projections[1], 1, None)]
        band_name, band = r"$F^s_{123}$ band", regions["F^s_123"]
    else:
        banded = [(region, i, None) for i, region in enumerate(position.projections)]
        key = "T^s_123" if "T^s_123" in regions else "F^s_ig"
        band_name = "$T^s_{123}$ band" if key == "T^s_123" else "$F^s_{ig}$ band"
        band = regions[key]
    for region, index, label in banded:
        label = label or f"strip of $A_{index + 1}^s$"
        parts.strip_lines(axes, region, x_axis, view, index, label)
    center = planar.centroid(view)
    parts.draw_region(
        axes,
        planar.band(*band, np.array([0.0, 1.0]), center, 10.0),
        view,
        facecolor="gold",
        alpha=0.25,
        zorder=0,
        label=band_name,
    )
    if "F^s_ig" in regions and "T^s_123" in regions:
        lo, hi = regions["F^s_ig"]
        for value, label in ((lo, "$F^s_{ig}$ band"), (hi, None)):
            parts.draw_line(axes, (0.0, value), x_axis, view, label, color="darkorange", lw=1.2)
    parts.draw_region(
        axes,
        planar.from_convex(position.f_region),
        facecolor="none",
        edgecolor="black",
        hatch="//",
        linewidth=1.5,
        label="$F^s$",
    )
    com = frame.project(plan.polyhedron.center_of_mass)
    parts.draw_point(axes, com, "$c_m^s$ (centre of mass)", "P", "black")
    c_i_s = np.array(convex.centroid(position.f_region))
    parts.draw_point(axes, c_i_s, "$c_I^s$ (centroid of $F^s$)", "D", "darkorange")
    measures = grasp.quality.measures
    _draw_distances(axes, c_i_s, com, measures.d1_s, measures.d2_s, "s")
    anchor = com if grasp.plane.through_com else c_i_s
    parts.draw_line(
        axes,
        anchor,
        x_axis,
        view,
        "$e_{A1A2}$ (trace of $\\Pi_p$ if orthogonal to $A_3$)",
        color="black",
        lw=1.5,
    )
    contacts = frame.project(grasp.points)
    axes.plot(
        contacts[:, 0] * parts.CM, contacts[:, 1] * parts.CM, "kx", label="contacts (projected)"
    )
    direction = {
        "non-parallel": "$n_b^s$",
        "double-opposite-parallel": f"${regions.get('e_A1A2', 'e')}$",
        "simple-opposite-parallel": "$n_2^s$",
    }[face_set.kind]
    parts.finish(
        axes, view, _title(plan, grasp, f"$\\Pi_s$ (parallel to $A_3$, x along {direction})")
    )
    return figure


def _draw_pi_l(plan: Plan, grasp: Grasp):
    """Π_l (Fig. 3c): A_i^l, the strips along n_i^l, T^l_123."""
    face_set, regions = grasp.face_set, grasp.face_set.position.regions
    frame = regions["frame_l"]
    figure, axes = parts.new_axes()
    view = _object_outline(axes, plan, frame, "object's projection")
    a_l = projections(face_set.faces, frame, grasp.face_set.position.tol)
    parts.draw_faces(axes, a_l, face_set.ids, "l")
    for index, (region, face) in enumerate(zip(a_l, face_set.faces, strict=True)):
        direction = frame.project(face.normal)
        parts.strip_lines(axes, region, direction, view, index, f"strip along $n_{index + 1}^l$")
        start = np.asarray(region.centroid.coords[0])
        parts.arrow(axes, start, direction, view, parts.COLOURS[index], f"$n_{index + 1}^l$")
    parts.draw_region(
        axes,
        planar.from_convex(regions["T^l_123"]),
        view,
        facecolor="gold",
        alpha=0.3,
        edgecolor="darkorange",
        zorder=0,
        label="$T^l_{123}$",
    )
    com = frame.project(plan.polyhedron.center_of_mass)
    parts.draw_point(axes, com, "$c_m^l$ (centre of mass)", "P", "black")
    parts.finish(axes, view, _title(plan, grasp, "$\\Pi_l$ (contains $n_b^s$ and $n_3$)"))
    return figure


def _section(plan: Plan, frame: PlaneFrame, height: float) -> np.ndarray:
    """The object's section by Π_p as 2-D segments (k, 2, 2)."""
    import trimesh

    segments = trimesh.intersections.mesh_plane(
        plan.polyhedron.mesh, plane_normal=frame.normal, plane_origin=frame.normal * height
    )
    return frame.project(np.asarray(segments).reshape(-1, 3)).reshape(-1, 2, 2)


def _draw_pi_p(plan: Plan, grasp: Grasp):
    """Π_p (Figs. 5 right, 6, 9, 7), with an inset when the construction's points cluster."""
    plane = grasp.plane
    figure, axes = parts.new_axes()
    section = _section(plan, plane.frame, plane.height)
    outline = (
        section.reshape(-1, 2) if len(section) else plane.frame.project(plan.polyhedron.vertices)
    )
    view = parts.view_box(np.vstack([outline, *plane.segments]))
    zoom = parts.zoom_box(_construction_points(plan, grasp), view)
    _draw_pi_p_content(axes, plan, grasp, section, view, name_points=zoom is None)
    note = f"$\\Pi_p$ {plane.orientation}; $\\varepsilon$ = {grasp.closure.epsilon:.3g}"
    parts.finish(axes, view, _title(plan, grasp, f"{note}, Q = {grasp.quality.total:.3f}"))
    if zoom is not None:
        inset = figure.add_axes(ZOOM_PLACE)
        _draw_pi_p_content(inset, plan, grasp, section, zoom, name_points=True)
        parts.finish_zoom(axes, inset, zoom)
    return figure


ZOOM_PLACE = (0.74, 0.04, 0.24, 0.24)
"""Where the Π_p inset sits in the figure (fractions), below the legend."""


def _construction_points(plan: Plan, grasp: Grasp) -> list:
    """The 2-D points of §3.3 and §4 inside the grasp plane that may crowd each other."""
    plane, details = grasp.plane, grasp.construction.details
    com = plane.frame.project(plan.polyhedron.center_of_mass)
    named = [details.get(key) for key in ("P_m", "P_m1", "P_m2")]
    return [plane.c_ua, plane.c_ip, com, grasp.construction.meeting_point, *named]


def _draw_pi_p_content(
    axes: Axes, plan: Plan, grasp: Grasp, section: np.ndarray, view: BaseGeometry,
    name_points: bool,
) -> None:  # fmt: skip
    """Everything of Π_p on ``axes``; ``name_points`` writes the crowded points' names."""
    from matplotlib.collections import LineCollection

    plane, construction = grasp.plane, grasp.construction
    axes.add_collection(
        LineCollection(
            section * parts.CM, colors="0.4", linewidths=1, label="object's section by $\\Pi_p$"
        )
    )
    u_a, p_region = planar.from_convex(plane.u_a), planar.from_convex(plane.p_region)
    parts.draw_region(axes, u_a, facecolor="lightgrey", alpha=0.5, label="$U_a$")
    parts.draw_region(axes, p_region, facecolor="gold", alpha=0.45, label="$P^p$")
    parts.draw_region(axes, p_region.boundary, color="darkorange", linewidth=1.2)  # slivers
    for index, segment in enumerate(plane.segments):
        label = f"$a_{index + 1}$ ({parts.ROLES[index]}, face {grasp.face_set.ids[index]})"
        parts.draw_region(axes, LineString(segment), color=parts.COLOURS[index], label=label)
    names = {
        "c_ua": "$c_{ua}$", "c_ip": "$c_I^p$", "P_m": "$P_m$", "P_I": "$P_I$",
    } if name_points else {}  # fmt: skip
    parts.draw_point(
        axes, plane.c_ua, "$c_{ua}$ (centroid of $U_a$)", "s", "dimgray", names.get("c_ua")
    )
    parts.draw_point(
        axes, plane.c_ip, "$c_I^p$ (centroid of $P^p$)", "D", "darkorange", names.get("c_ip"),
        (-18, -14),
    )  # fmt: skip
    com = plane.frame.project(plan.polyhedron.center_of_mass)
    parts.draw_point(axes, com, "$c_m^p$ (centre of mass)", "P", "black")
    size = float(np.ptp(np.asarray(view.exterior.coords), axis=0).max())
    _draw_distances_p(axes, grasp, com, 0.0 if name_points else 0.12 * size)
    if construction.meeting_point is not None:
        _draw_meeting(axes, grasp, view, names)
    else:
        _draw_double(axes, grasp, view)
    for index, point in enumerate(construction.points_2d):
        parts.draw_point(
            axes, point, f"$P_{index + 1}$", "o", parts.COLOURS[index], f"$P_{index + 1}$"
        )
        parts.arrow(
            axes, point, plane.normals[index], view, parts.COLOURS[index], f"$n_{index + 1}^p$"
        )


def _towards(start: np.ndarray, through: np.ndarray, length: float | None):
    """The point at ``length`` from ``start`` on the ray through ``through`` (a d_2/d_4 end)."""
    step = np.asarray(through, dtype=float) - start
    norm = float(np.linalg.norm(step))
    if length is None or norm == 0:
        return None
    return start + length * step / norm


def _draw_distances(axes: Axes, centre, com, d1, d2, plane: str, named_from: float = 0.0):
    """d_1 (c_m to the centroid) and d_2 (the centroid to the border towards c_m), eq. (2)."""
    axes.plot([], [], color="0.25", lw=1.0, label="$d_1$..$d_4$ (§3.3 distances)")
    if d1 is None:
        return
    parts.distance(axes, com, centre, f"$d_1^{plane}$", named_from=named_from)
    end = _towards(centre, com, d2)
    parts.distance(axes, centre, end, f"$d_2^{plane}$", "0.5", named_from)


def _draw_distances_p(axes: Axes, grasp: Grasp, com: np.ndarray, named_from: float) -> None:
    """d_1^p..d_4^p of eqs. (2) and (4) on Π_p."""
    plane, measures = grasp.plane, grasp.quality.measures
    _draw_distances(axes, plane.c_ip, com, measures.d1_p, measures.d2_p, "p", named_from)
    parts.distance(axes, plane.c_ip, plane.c_ua, "$d_3^p$", "tab:purple", named_from)
    end = _towards(plane.c_ip, plane.c_ua, measures.d4_p)
    parts.distance(axes, plane.c_ip, end, "$d_4^p$", "tab:pink", named_from)


def _draw_meeting(axes: Axes, grasp: Grasp, view: BaseGeometry, names: dict) -> None:
    """§4.1 (Fig. 6): P_m, Lc^p_1, L_pm1 and L_pm2 to P_m1 and P_m2, P_I, the force lines."""
    construction, plane = grasp.construction, grasp.plane
    details = construction.details
    parts.draw_line(
        axes,
        plane.c_ip,
        (0.0, 1.0),
        view,
        "$Lc^p_1$ (through $c_I^p$, orthogonal to $a_3$)",
        color="darkorange",
        ls=":",
        lw=1.2,
    )
    parts.draw_point(
        axes,
        details.get("P_m"),
        "$P_m$ (midpoint of $c_I^p$, $c_{ua}$)",
        "^",
        "purple",
        names.get("P_m"),
    )
    for key in ("P_m1", "P_m2"):
        parts.draw_point(axes, details.get(key), "$P_{m1}$, $P_{m2}$", "v", "purple")
        if details.get("P_m") is not None and details.get(key) is not None:
            xy = np.array([details["P_m"], details[key]]) * parts.CM
            label = "$L_{pm1}$, $L_{pm2}$ (through $P_m$ along $n_1^p$, $n_2^p$)"
            axes.plot(xy[:, 0], xy[:, 1], color="purple", ls="--", lw=1.0, label=label)
    meeting = construction.meeting_point
    for index, point in enumerate(construction.points_2d):
        xy = np.array([point, meeting]) * parts.CM
        axes.plot(
            xy[:, 0], xy[:, 1], color=parts.COLOURS[index], lw=1.5, label="force lines to $P_I$"
        )
    parts.draw_point(axes, meeting, "$P_I$ (meeting point)", "*", "black", names.get("P_I"))


def _draw_double(axes: Axes, grasp: Grasp, view: BaseGeometry) -> None:
    """§4.2 (Fig. 7): a'_1, a'_2, c_a'i and L_p3."""
    details = grasp.construction.details
    for index, piece in enumerate(details.get("a'", [])):
        xy = np.asarray(piece) * parts.CM
        axes.plot(
            xy[:, 0],
            xy[:, 1],
            color="black",
            lw=1.5,
            ls="--",
            label="$a'_1$, $a'_2$ (non-overlapping shadows)",
        )
        parts.draw_point(
            axes,
            details["c_a'"][index],
            "$c_{a'1}$, $c_{a'2}$ (centroids of $Ra'_i$)",
            "s",
            parts.COLOURS[index],
            f"$c_{{a'{index + 1}}}$",
        )
    if "P_3" in details:
        parts.draw_line(
            axes,
            details["P_3"],
            (0.0, 1.0),
            view,
            "$L_{p3}$ (orthogonal to $a_3$ at $P_3$)",
            color="black",
            ls=":",
            lw=1.2,
        )
