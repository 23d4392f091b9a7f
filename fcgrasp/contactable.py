"""Which faces a fingertip can touch, decided before §3.1 rather than found out at §4.

A contact keeps the security distance from its face's border (§4), and a
fingertip sphere of radius r touching a face must stay clear of the table. Heights
are measured along ``up``, the table's normal in the object frame (+z for a mesh as
it stands; a run passes its resting pose's). The sphere's centre lies r out along the
face's outward normal n, so its lowest point is h + r (n · up) − r above the table
for a contact at height h: the contact needs h >= r (1 − n · up)
(:func:`tip_clear_height`), r on a wall, 2r under an overhang, less on a face
turned up. A face with no point at least the security distance inside its border,
or none at that height, takes no contact; the planner drops it before §3.1, so the
cubic stages never see it. A face partly lower is kept by its part above (its
polygon is clipped), so that §4 places no contact lower.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from fcgrasp import convex
from fcgrasp.errors import InputError
from fcgrasp.polyhedron import Face, Polyhedron

UP = (0.0, 0.0, 1.0)
"""The table's normal for a mesh as it stands (DESIGN.md: z up, the object on z = min z)."""


def tip_clear_height(tip_radius: float, outward_up: float) -> float:
    """The least height above the table of a contact whose fingertip sphere (radius
    ``tip_radius``) clears the table, on a surface whose outward normal n has n · up =
    ``outward_up``: r (1 − n · up)."""
    return tip_radius * (1.0 - max(-1.0, min(1.0, outward_up)))


def patch_levels(
    face: Face, up: np.ndarray, tip_radius: float, patch_distance: float, table: float
) -> np.ndarray | None:
    """Per true triangle of a planar patch (or a bent face), the least height along ``up``
    of a contact on the patch's plane whose fingertip clears the table, or None when no
    triangle needs one (NaN: that triangle needs none).

    §4's contact moves onto the true triangle t under it, by up to ``patch_distance``
    along the patch normal n, which may lower it by h |n · up|: it clears when its point
    on the plane is at least :func:`tip_clear_height` of t's normal plus that loss above
    the table. A triangle all of whose points are that high already needs nothing, so a
    triangle turned down but far above the table cuts nothing.
    """
    corners = face.triangles
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    lengths = np.linalg.norm(normals, axis=1)
    outward_up = (normals @ up) / np.where(lengths > 0, lengths, 1.0)  # wound outward
    move = patch_distance * abs(float(face.normal @ up))
    levels = table + tip_radius * (1.0 - np.clip(outward_up, -1.0, 1.0)) + move
    reaching = (corners @ up).min(axis=1) < levels - move
    if not reaching.any():
        return None
    return np.where(reaching, levels, np.nan)


def unit_up(up: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """``up`` as a unit 3-vector (:class:`InputError` when it is not a finite non-zero one)."""
    vector = np.asarray(up, dtype=float).reshape(-1)
    norm = float(np.linalg.norm(vector)) if vector.shape == (3,) else 0.0
    if not (np.isfinite(vector).all() and norm > 0):
        raise InputError(f"the up direction must be a non-zero 3-vector, got {up!r}")
    return vector / norm


def contactable_polyhedron(
    polyhedron: Polyhedron,
    security_distance: float,
    tip_radius: float,
    up: tuple[float, float, float] | np.ndarray = UP,
) -> Polyhedron:
    """The polyhedron to plan on: uncontactable faces marked with their reason, faces partly
    too low for the fingertip clipped to the part high enough."""
    up = unit_up(up)
    table = float((polyhedron.vertices @ up).min())
    size = polyhedron.size  # the planner's size, however the object turns
    support = set(polyhedron.support_faces)
    faces = list(polyhedron.faces)
    reasons: dict[int, str] = {}
    for face in polyhedron.faces:
        if face.id in support:
            continue
        one_convex = not face.holes and len(face.convex_pieces) == 1 and len(face.vertices) >= 3
        lowest, allowed = None, None  # a flat face's least height; a patch's allowed part
        if tip_radius > 0 and face.spread == 0:
            lowest = table + tip_clear_height(tip_radius, -float(face.normal @ up))
        elif tip_radius > 0:
            levels = patch_levels(face, up, tip_radius, polyhedron.patch_distance, table)
            allowed = None if levels is None else _high_enough(face, up, levels, size)
        if one_convex and allowed is None:
            reason, clipped = _convex_face(face, up, lowest, security_distance, size)
        else:
            if lowest is not None:
                allowed = _above(face, up, lowest, size)
            reason, clipped = _any_face(face, allowed, security_distance, size)
        if reason == "degenerate":
            reasons[face.id] = "has no area (its outline is degenerate)"
        elif reason == "low":
            reasons[face.id] = (
                f"lies too low above the table for the fingertip (radius {tip_radius * 1e3:.3g} "
                f"mm) to touch it clear of the table"
            )
        elif reason == "narrow":
            reasons[face.id] = (
                f"has no point {security_distance * 1e3:.3g} mm (the security distance) "
                "inside its border" + (" high enough for the fingertip" if tip_radius > 0 else "")
            )
        elif clipped is not None:
            faces[face.id] = clipped
    return polyhedron.replace(faces=tuple(faces), uncontactable=reasons)


Check = tuple[str | None, Face | None]
"""Why a face cannot take a contact ("degenerate", "low", "narrow"; None: it can) and the
face cut to its part high enough for the fingertip when that is less than all of it."""


def _convex_face(
    face: Face, up: np.ndarray, lowest: float | None, security_distance: float, size: float
) -> Check:
    """:data:`Check` of a convex face without holes, by the planner's convex kernel: the
    points of a convex polygon at least d inside its border are its edges moved in by d;
    ``lowest`` the least height along ``up`` of a contact (None: any)."""
    piece = face.convex_pieces[0]
    if lowest is not None:
        gradient = face.frame[:2] @ up  # height(a, b) = centroid . up + (a, b) . gradient
        level = lowest - face.centroid @ up
        if float(np.hypot(*gradient)) < 1e-12:  # a horizontal face: all of it or none
            piece = piece if level <= 0 else []
        else:
            piece = convex.clip(piece, -gradient[0], -gradient[1], -level)
        if not piece or convex.area(piece) <= 1e-12 * size * size:
            return "low", None
    if not convex.inset(piece, security_distance):
        return "narrow", None
    if lowest is not None and convex.area(piece) < face.area * (1 - 1e-9):
        return None, dataclasses.replace(face, vertices=face.to_3d(piece), area=convex.area(piece))
    return None, None


def _any_face(face: Face, allowed, security_distance: float, size: float) -> Check:
    """:data:`Check` of any face, by shapely (holes, non-convex outlines, degenerate rings);
    ``allowed`` the part of its 2-D frame high enough for the fingertip (None: all)."""
    region = _region(face)
    if region.is_empty:
        return "degenerate", None
    if allowed is not None:
        region = region.intersection(allowed)
        if region.is_empty or region.area <= 1e-12 * size * size:
            return "low", None
    if region.buffer(-security_distance).is_empty:
        return "narrow", None
    if allowed is not None and region.area < face.area * (1 - 1e-9):
        return None, _clipped(face, region)
    return None, None


def _high_enough(face: Face, up: np.ndarray, levels: np.ndarray, size: float):
    """The part of a patch's 2-D frame high enough for the fingertip on each true triangle
    (:func:`patch_levels`): the union of each triangle's projection cut at its level."""
    import shapely
    from shapely.geometry import Polygon

    parts = []
    for corners, level in zip(face.triangles, levels, strict=True):
        part = Polygon(face.to_2d(corners))
        if not part.is_valid or part.area == 0:
            continue
        parts.append(part if np.isnan(level) else part.intersection(_above(face, up, level, size)))
    # The parts of two triangles cut at different heights share a piece of edge whose
    # ends float rounding moves apart: snapped to 1e-9 of the size, they join (unsnapped,
    # random_urdfs 023's largest patch fell into hairline-separated halves).
    return shapely.union_all(parts, grid_size=1e-9 * size)


def _region(face: Face):
    """The face's polygon in its 2-D frame, made valid; rings of fewer than 3 points left out."""
    from shapely.geometry import Polygon

    if len(face.vertices) < 3 or not np.isfinite(face.normal).all():
        return Polygon()
    holes = [face.to_2d(hole) for hole in face.holes if len(hole) >= 3]
    region = Polygon(face.to_2d(face.vertices), holes)
    return region if region.is_valid else region.buffer(0)


def _above(face: Face, up: np.ndarray, height: float, size: float):
    """The half-plane of the face's 2-D frame where the face's plane lies at least
    ``height`` along ``up``."""
    from shapely.geometry import Polygon

    # height(a, b) = centroid . up + a (u . up) + b (v . up) over the face's frame (u, v).
    gradient = face.frame[:2] @ up
    level = height - face.centroid @ up
    far = 20.0 * size
    norm = float(np.hypot(*gradient))
    if norm < 1e-12:  # a horizontal face: all of it or none
        box = [(-far, -far), (far, -far), (far, far), (-far, far)]
        return Polygon(box) if level <= 0 else Polygon()
    up = gradient / norm
    along = np.array([-up[1], up[0]])
    base = up * level / norm
    corners = [base - far * along, base + far * along]
    corners += [corners[1] + 2 * far * up, corners[0] + 2 * far * up]
    return Polygon([tuple(c) for c in corners])


def _clipped(face: Face, region) -> Face:
    """The face cut to ``region`` (2-D, its frame); the largest piece when it splits."""
    if region.geom_type != "Polygon":
        polygons = [g for g in getattr(region, "geoms", []) if g.geom_type == "Polygon"]
        region = max(polygons, key=lambda part: part.area)
    outer = region.exterior if region.exterior.is_ccw else region.exterior.reverse()
    holes = tuple(_lift(face, r if not r.is_ccw else r.reverse()) for r in region.interiors)
    return dataclasses.replace(face, vertices=_lift(face, outer), holes=holes, area=region.area)


def _lift(face: Face, ring) -> np.ndarray:
    """3-D points of a 2-D ring of the face's frame (its closing point left out)."""
    return face.to_3d(np.asarray(ring.coords)[:-1])
