"""Which faces a fingertip can touch, decided before §3.1 rather than found out at §4.

A contact keeps the security distance from its face's border (§4), and a
fingertip of radius r cannot touch a point lower than r above the table: its
sphere would go through the table. A face with no point at least the security
distance inside its border, or with no such point r or more above the table,
takes no contact; the planner drops it before §3.1, so the cubic stages never
see it. A face partly lower than r is kept by its part above r (its polygon
is clipped to z >= z_min + r), so that §4 places no contact below r.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from fcgrasp import convex
from fcgrasp.polyhedron import Face, Polyhedron


def contactable_polyhedron(
    polyhedron: Polyhedron, security_distance: float, tip_radius: float
) -> Polyhedron:
    """The polyhedron to plan on: uncontactable faces marked with their reason, faces partly
    below the fingertip radius clipped to the part above it."""
    table = float(polyhedron.vertices[:, 2].min())
    size = float(np.ptp(polyhedron.vertices, axis=0).max())
    support = set(polyhedron.support_faces)
    faces = list(polyhedron.faces)
    reasons: dict[int, str] = {}
    for face in polyhedron.faces:
        if face.id in support:
            continue
        one_convex = not face.holes and len(face.convex_pieces) == 1 and len(face.vertices) >= 3
        check = _convex_face if one_convex else _any_face
        reason, clipped = check(face, table + tip_radius if tip_radius > 0 else None,
                                security_distance, size)  # fmt: skip
        if reason == "degenerate":
            reasons[face.id] = "has no area (its outline is degenerate)"
        elif reason == "low":
            reasons[face.id] = (
                f"lies lower than the fingertip radius ({tip_radius * 1e3:.3g} mm) above the table"
            )
        elif reason == "narrow":
            reasons[face.id] = (
                f"has no point {security_distance * 1e3:.3g} mm (the security distance) "
                "inside its border" + (" above the fingertip radius" if tip_radius > 0 else "")
            )
        elif clipped is not None:
            faces[face.id] = clipped
    return dataclasses.replace(polyhedron, faces=tuple(faces), uncontactable=reasons)


Check = tuple[str | None, Face | None]
"""Why a face cannot take a contact ("degenerate", "low", "narrow"; None: it can) and the
face cut to its part above the fingertip radius when that is less than all of it."""


def _convex_face(face: Face, lowest: float | None, security_distance: float, size: float) -> Check:
    """:data:`Check` of a convex face without holes, by the planner's convex kernel: the
    points of a convex polygon at least d inside its border are its edges moved in by d."""
    piece = face.convex_pieces[0]
    if lowest is not None:
        gradient = face.frame[:2, 2]  # z(a, b) = centroid_z + (a, b) . gradient
        level = lowest - face.centroid[2]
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


def _any_face(face: Face, lowest: float | None, security_distance: float, size: float) -> Check:
    """:data:`Check` of any face, by shapely (holes, non-convex outlines, degenerate rings)."""
    region = _region(face)
    if region.is_empty:
        return "degenerate", None
    if lowest is not None:
        region = region.intersection(_above(face, lowest, size))
        if region.is_empty or region.area <= 1e-12 * size * size:
            return "low", None
    if region.buffer(-security_distance).is_empty:
        return "narrow", None
    if lowest is not None and region.area < face.area * (1 - 1e-9):
        return None, _clipped(face, region)
    return None, None


def _region(face: Face):
    """The face's polygon in its 2-D frame, made valid; rings of fewer than 3 points left out."""
    from shapely.geometry import Polygon

    if len(face.vertices) < 3 or not np.isfinite(face.normal).all():
        return Polygon()
    holes = [face.to_2d(hole) for hole in face.holes if len(hole) >= 3]
    region = Polygon(face.to_2d(face.vertices), holes)
    return region if region.is_valid else region.buffer(0)


def _above(face: Face, height: float, size: float):
    """The half-plane of the face's 2-D frame where the face's plane lies at z >= height."""
    from shapely.geometry import Polygon

    # z(a, b) = centroid_z + a u_z + b v_z over the face's frame (u, v).
    gradient = face.frame[:2, 2]
    level = height - face.centroid[2]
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
