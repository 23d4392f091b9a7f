"""§4: the contact points P1, P2, P3 on the segments a_i of the grasp plane Π_p.

All construction is 2-D in Π_p (x along e_A1A2, y along n3, so a_3 is
horizontal and "orthogonal to a_3" is vertical); the points are lifted to 3-D
at the end.

Decisions (docs/planner.md):

* §4.1 step 1: "c^p_1" is read as c_I^p, the centroid of P^p (the OCR turns
  the subscript I into 1); the force lines "with the directions n_i^p" from
  P_I are full lines, and P_i is where the line meets a_i.
* §4.2: a'_1 and a'_2 split the overlap of the two segments' shadows on a_3's
  line at the split that keeps the shorter of the two pieces longest; P_2 is
  sought on a'_2 (the part of a_2 on its own side) rather than on all of a_2.
  "P_1 = the projection of c_a'1 on a_1" projects along n_1^p, the direction
  of the strip Ra'_1 that c_a'1 is the centroid of, so P_1 falls in a'_1.
  The paper puts P1 and P2 on opposite sides of L_p3 but does not say what to
  do when c_ua's foot on a_3 leaves no room for that: P3 then moves along a_3
  to the nearest point the two pieces can straddle, and a set where none
  exists, or whose P1 and P2 still fall on one side, fails §4 with that reason.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fcgrasp import convex
from fcgrasp.grasp_plane import GraspPlane, GraspPlaneError
from fcgrasp.tolerances import Tolerances


@dataclass(frozen=True, eq=False)
class ContactConstruction:
    """The contact points (3-D, object frame) and the 2-D entities that built them."""

    points: np.ndarray
    points_2d: np.ndarray
    meeting_point: np.ndarray | None
    details: dict


def construct_contacts(plane: GraspPlane, kind: str, tol: Tolerances) -> ContactConstruction:
    """§4.1 for non-parallel and simple sets, §4.2 for double sets."""
    if kind == "double-opposite-parallel":
        points_2d, details = _double(plane, tol)
        meeting = None
    else:
        meeting, details = _meeting_point(plane, tol)
        points_2d = np.array(
            [
                _line_meets_segment(meeting, direction, segment, tol)
                for direction, segment in zip(plane.normals, plane.segments, strict=True)
            ]
        )
    return ContactConstruction(plane.lift(points_2d), points_2d, meeting, details)


def _meeting_point(plane: GraspPlane, tol: Tolerances) -> tuple[np.ndarray, dict]:
    """§4.1 steps 1-5: the point P_I where the three force lines meet."""
    c_i = plane.c_ip
    p_m = 0.5 * (c_i + plane.c_ua)
    candidates = []
    for direction in plane.normals[:2]:
        if abs(direction[0]) < 1e-12:  # L_pm parallel to Lc^p_1: no intersection
            candidates.append(None)
            continue
        t = (c_i[0] - p_m[0]) / direction[0]
        candidates.append(p_m + t * direction)
    inside = [c is not None and convex.contains(plane.p_region, c, tol.tie) for c in candidates]
    details = {"P_m": p_m, "P_m1": candidates[0], "P_m2": candidates[1]}
    if inside[0] and inside[1]:
        distances = [np.linalg.norm(c - c_i) for c in candidates]
        return candidates[int(np.argmin(distances))], details
    if inside[0] or inside[1]:
        return candidates[0 if inside[0] else 1], details
    # Neither: the point of Lc^p_1 ∩ P^p closest to a_3.
    span = convex.chord(plane.p_region, c_i, (0.0, 1.0))
    if span is None:
        raise GraspPlaneError("4.1: Lc^p_1 misses P^p")
    chord = np.array([[c_i[0], c_i[1] + t] for t in span])
    a3 = plane.segments[2]
    return chord[int(np.argmin(np.abs(chord[:, 1] - a3[:, 1].mean())))], details


def _line_meets_segment(point, direction, segment: np.ndarray, tol: Tolerances) -> np.ndarray:
    """Where the line through ``point`` with ``direction`` meets the segment (end points).

    A line passing within ``tol.tie`` of an end meets the segment there
    (P_I on a corner of P^p sends its line through an end of a_i). A force
    line parallel to its segment would run along the face, which a normal
    projected on Π_p never does; it counts as a miss.
    """
    start, end = segment[0], segment[-1]
    normal = np.array([-direction[1], direction[0]]) / np.hypot(direction[0], direction[1])
    side_start, side_end = float((start - point) @ normal), float((end - point) @ normal)
    low, high = min(side_start, side_end), max(side_start, side_end)
    if side_start == side_end or low > tol.tie or high < -tol.tie:
        raise GraspPlaneError("4.1: a force line from P_I misses its segment a_i")
    weight = min(1.0, max(0.0, side_start / (side_start - side_end)))
    return start + weight * (end - start)


def _double(plane: GraspPlane, tol: Tolerances) -> tuple[np.ndarray, dict]:
    """§4.2: P3 below c_ua, P1 and P2 on opposite sides of L_p3 at equal distances."""
    segments = plane.segments
    trimmed = _separate_shadows(segments[0], segments[1])
    regions = []
    for piece, direction in zip(trimmed, plane.normals[:2], strict=True):
        strip = convex.strip(piece.tolist(), direction)
        region = convex.clip_band(plane.u_a, *strip) if strip is not None else []
        if not region:
            raise GraspPlaneError("4.2: Ra'_i is empty")
        regions.append(region)
    centres = [np.array(convex.centroid(region)) for region in regions]
    a3 = segments[2]
    x3 = _thumb_abscissa(plane.c_ua[0], a3, trimmed, tol)
    p3 = np.array([x3, _y_at(a3, x3)])
    far = int(np.argmax([abs(c[0] - p3[0]) for c in centres]))
    near = 1 - far
    d_m = abs(centres[far][0] - p3[0])
    p_far = _line_meets_segment(centres[far], plane.normals[far], trimmed[far], tol)
    side = np.sign(p_far[0] - p3[0]) or 1.0
    target_x = p3[0] - side * d_m
    piece = trimmed[near]
    lo, hi = sorted(piece[:, 0])
    if lo - tol.tie <= target_x <= hi + tol.tie:
        p_near = np.array([target_x, _y_at(piece, target_x)])
    else:  # the end of a'_near on the other side of L_p3, farthest from it
        p_near = np.array([lo if side > 0 else hi, _y_at(piece, lo if side > 0 else hi)])
    if (p_far[0] - p3[0]) * (p_near[0] - p3[0]) >= 0:
        raise GraspPlaneError("4.2: P1 and P2 fall on the same side of L_p3")
    points = np.empty((3, 2))
    points[far], points[near], points[2] = p_far, p_near, p3
    return points, {"a'": trimmed, "c_a'": centres, "P_3": p3, "d_m": d_m}


def _thumb_abscissa(c_ua_x: float, a3: np.ndarray, trimmed, tol: Tolerances) -> float:
    """P3's x: below c_ua on a_3, moved (if need be) to where a'_1 and a'_2 can straddle it.

    The fingers straddle L_p3 only if one of a'_1, a'_2 reaches left of P3 and the
    other right of it: x3 in (l_left, r_right) (the shadows are separated, so one
    piece is left of the other). c_ua's foot on a_3 is kept when it lies there;
    otherwise the nearest abscissa of a_3 that does, ``tol.length`` inside.
    """
    x_lo, x_hi = sorted(a3[:, 0])
    left, right = sorted((sorted(piece[:, 0]) for piece in trimmed), key=sum)
    low, high = max(x_lo, left[0] + tol.length), min(x_hi, right[1] - tol.length)
    if low > high:
        raise GraspPlaneError("4.2: no point of a_3 lies between a'_1 and a'_2")
    return float(np.clip(c_ua_x, low, high))


def _y_at(segment: np.ndarray, x: float) -> float:
    """The y of a non-vertical segment's supporting line at abscissa x."""
    (x0, y0), (x1, y1) = segment[0], segment[-1]
    if abs(x1 - x0) < 1e-15:
        return float(0.5 * (y0 + y1))
    return float(y0 + (x - x0) * (y1 - y0) / (x1 - x0))


def _separate_shadows(first: np.ndarray, second: np.ndarray) -> list[np.ndarray]:
    """a'_1, a'_2: sub-segments whose shadows on the x axis (a_3's line) do not overlap.

    With segment a on the left of a split s and b on its right, a keeps
    x <= s and b keeps x >= s; s = (l_a + r_b) / 2 clipped to the overlap
    balances the two pieces. Both orders are tried; the better one is kept.
    """
    segments = (first, second)
    best_score, best_pieces = 0.0, None
    for left, right in ((0, 1), (1, 0)):
        l_a, r_a = sorted(segments[left][:, 0])
        l_b, r_b = sorted(segments[right][:, 0])
        split = float(np.clip(0.5 * (l_a + r_b), min(l_b, r_a), max(l_b, r_a)))
        kept_left, kept_right = (l_a, min(r_a, split)), (max(l_b, split), r_b)
        score = min(kept_left[1] - kept_left[0], kept_right[1] - kept_right[0])
        if score > best_score:
            pieces = [np.empty(0), np.empty(0)]
            pieces[left] = _clip_x(segments[left], *kept_left)
            pieces[right] = _clip_x(segments[right], *kept_right)
            best_score, best_pieces = score, pieces
    if best_pieces is None:
        raise GraspPlaneError("4.2: a_1 and a_2 cannot be separated along a_3")
    return best_pieces


def _clip_x(segment: np.ndarray, x_lo: float, x_hi: float) -> np.ndarray:
    """The part of a segment with x_lo <= x <= x_hi."""
    return np.array([[x, _y_at(segment, x)] for x in (x_lo, x_hi)])
