"""§3.1: the exclusion of nested finger projections, A1^s ⊂ A2^s (or the reverse).

The fingers' faces are projected on a plane Π_s parallel to A3; a set whose
projection of one finger's face lies inside the other's is rejected. The
test compares bounding boxes first, then areas of the faces' convex pieces'
overlaps (:mod:`fcgrasp.convex`); a face seen edge-on is a segment whose
containment shapely decides. §3.2's non-parallel and simple procedures
(:mod:`fcgrasp.position`) run it on their own Π_s; double sets handle
containment in their steps 3-4 (:mod:`fcgrasp.double_parallel`).
"""

from __future__ import annotations

import shapely

from fcgrasp import convex, planar
from fcgrasp.frames import PlaneFrame, maps_and_boxes, project_face, project_pieces, thumb_plane
from fcgrasp.polyhedron import Face
from fcgrasp.tolerances import TIE, Tolerances


def fingers_nested(faces: tuple[Face, Face, Face], tol: Tolerances) -> str | None:
    """§3.1's exclusion of A1^s ⊂ A2^s (or the reverse), on the plane parallel to A3."""
    frame = thumb_plane(faces[2].normal, None)
    return nested_stage(faces, frame, *maps_and_boxes(faces, frame), tol)


def nested_stage(faces, frame: PlaneFrame, maps, boxes, tol: Tolerances) -> str | None:
    """The nesting verdict from the fingers' projections on a plane parallel to A3.

    ``maps`` project the faces on the plane and ``boxes`` are their projections'
    bounding boxes (:func:`~fcgrasp.frames.maps_and_boxes`). Only fingers whose boxes
    nest (within ``tol.tie``) can nest, so the containment test (:func:`_inside`), and
    the projection of the pieces it needs, run for those alone. The side faces of a
    prism project with exactly equal heights, so both tests must allow float noise.
    """
    slack = tol.tie
    for inner, outer in ((0, 1), (1, 0)):
        (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = boxes[inner], boxes[outer]
        boxed = ax0 >= bx0 - slack and ay0 >= by0 - slack and ax1 <= bx1 + slack
        if (
            boxed
            and ay1 <= by1 + slack
            and _inside(
                *project_pieces((faces[inner], faces[outer]), frame, (maps[inner], maps[outer])),
                faces,
                frame,
                (inner, outer),
                tol,
                2 * (ax1 - ax0 + ay1 - ay0),
            )
        ):
            return f"3.1: A^s_{inner + 1} inside A^s_{outer + 1}"
    return None


def _inside(inner, outer, faces, frame: PlaneFrame, indices, tol: Tolerances, perimeter) -> bool:
    """Is one projected face inside another? By areas of the convex pieces' overlaps.

    ``inner`` lies in ``outer`` when the overlap leaves outside it no more than a
    sliver ``tol.tie`` wide along the perimeter of its bounding box (the pieces of each
    face are disjoint), and that within ``tol.tie`` of ``outer`` (:func:`_within_tie`): a
    border shared exactly moves by float noise. A face seen edge-on (its
    projection keeps at most :data:`~fcgrasp.tolerances.TIE` of its area: float
    noise leaves a sliver) is a segment; shapely decides its containment, and one
    along the border of the other projection (within ``tol.tie``) is not inside.
    """
    area = sum(convex.area(piece) for piece in inner)
    if area <= max(tol.area, TIE * faces[indices[0]].area):
        segment, region = (project_face(faces[i], frame, tol.area) for i in indices)
        segment = shapely.make_valid(segment)  # a polygon collapsed to a sliver is invalid
        along_border = region.boundary.buffer(tol.tie).covers(segment)
        return planar.region_inside(segment, region, tol.area) and not along_border
    convexes = [other for other in outer if convex.area(other) > 0]
    overlap = sum(convex.area(part) for part in convex.pairwise_intersections(inner, convexes))
    outside = area - overlap
    if outside <= tol.area:
        return True
    return outside <= tol.tie * perimeter and _within_tie(inner, outer, tol)


def _within_tie(inner, outer, tol: Tolerances) -> bool:
    """Does ``inner`` lie in ``outer`` grown by ``tol.tie`` (convex pieces, shapely)?

    The area test lets through a sliver up to ``tol.tie`` wide along the whole perimeter,
    and also a shorter, thicker one of that area (random hull 6 at μ 0.8: 14 mm long and
    up to 19 µm thick, 9 times the tie; not inside): only a part that lies within the tie
    of the outer projection is float noise.
    """
    grown = shapely.union_all([shapely.Polygon(p) for p in outer if len(p) >= 3]).buffer(tol.tie)
    region = shapely.union_all([shapely.Polygon(p) for p in inner if len(p) >= 3])
    return region.difference(grown).area <= tol.area
