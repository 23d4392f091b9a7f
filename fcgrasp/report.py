"""The plan as a document of schema 1 (docs/planner.md, "The plan document").

Its points and normals are NumPy arrays: ``fcgrasp plan --json`` writes it with
``executor.cli.output.to_jsonable`` (arrays to lists, 12 significant digits).
"""

from __future__ import annotations

from pathlib import Path

from fcgrasp.planner import Grasp, Plan


def plan_document(result: Plan, scale: float = 1.0) -> dict:
    """The ``fcgrasp plan --json`` document, without the schema field.

    ``scale`` is recorded as ``object.scale``: give the one the mesh was loaded
    with (the polyhedron does not keep it), so that ``fcgrasp reach`` and
    ``fcgrasp forces`` reload the mesh at the size the contacts were planned at.
    """
    polyhedron = result.polyhedron
    quality_of = {r.face_set.ids: r for r in result.ranking}
    face_sets = []
    for face_set in result.face_sets:
        ranked = quality_of.get(face_set.ids)
        stage = face_set.stage
        if ranked is not None and ranked.reason is not None:
            stage = ranked.reason
        face_sets.append(
            {
                "faces": list(face_set.ids),
                "thumb": face_set.ids[2],
                "type": face_set.kind,
                "stage": stage,
                "quality": ranked.quality.as_dict() if ranked and ranked.quality else None,
            }
        )
    grasps = [grasp_document(grasp) for grasp in result.grasps]
    source = Path(polyhedron.source)
    document = {
        "object": {
            # Absolute, so that the plan can be read from anywhere (fcgrasp reach reloads it).
            "source": str(source.resolve()) if source.is_file() else polyhedron.source,
            "scale": scale,
            "angle_tolerance": polyhedron.angle_tolerance,
            "center_of_mass": polyhedron.center_of_mass,
            "support_faces": list(polyhedron.support_faces),
            "patch_angle": polyhedron.patch_angle,
            "patch_distance": polyhedron.patch_distance,
            "pieces": polyhedron.pieces,
            "faces": [_face_document(face, polyhedron) for face in polyhedron.faces],
        },
        "mu": result.mu,
        "planning_mu": result.planning_mu,
        "security_distance": result.security_distance,
        "tip_radius": result.tip_radius,
        "up": list(result.up),
        "face_sets": face_sets,
        "grasp": grasps[0] if grasps else None,
        "grasps": grasps,
        "reason": result.reason,
        "rejected_grasps": [
            {"faces": list(ids), "reason": reason} for ids, reason in result.failures
        ],
    }
    return document


def _face_document(face, polyhedron) -> dict:
    """A face: id, inward normal, centroid, area, and whether a fingertip can touch it."""
    document = {"id": face.id, "normal": face.normal, "centroid": face.centroid, "area": face.area}
    if face.spread:
        document["spread"] = face.spread
    if face.id in polyhedron.support_faces:
        document.update(contactable=False, reason="a support face (it rests on the table)")
    elif face.id in polyhedron.uncontactable:
        document.update(contactable=False, reason=polyhedron.uncontactable[face.id])
    else:
        document["contactable"] = True
    return document


def grasp_document(grasp: Grasp) -> dict:
    """One grasp: faces, type, Q, the three contacts and the closure verdict."""
    face_set = grasp.face_set
    contacts = [
        {"finger": finger, "face": face.id, "point": point, "normal": normal}
        for finger, (face, point, normal) in enumerate(
            zip(face_set.faces, grasp.points, grasp.normals, strict=True), start=1
        )
    ]
    return {
        "faces": list(face_set.ids),
        "thumb": face_set.ids[2],
        "type": face_set.kind,
        "Q": grasp.quality.total,
        "quality": grasp.quality.as_dict(),
        "contacts": contacts,
        **grasp.closure.as_dict(),
    }
