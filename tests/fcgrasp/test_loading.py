"""Loading meshes: every bad input raises the project's error naming it; fixable defects warn."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from fcgrasp.errors import FcgraspWarning, InputError, MeshError
from fcgrasp.loading import load_polyhedron, polyhedron_from_arrays

# A unit cube [0, 1]^3 with outward winding: 8 corners, 12 triangles (two per side).
CUBE_VERTICES = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
    dtype=float,
)
CUBE_TRIANGLES = np.array(
    [
        [0, 2, 1], [0, 3, 2],  # bottom z = 0
        [4, 5, 6], [4, 6, 7],  # top z = 1
        [0, 1, 5], [0, 5, 4],  # y = 0
        [1, 2, 6], [1, 6, 5],  # x = 1
        [2, 3, 7], [2, 7, 6],  # y = 1
        [3, 0, 4], [3, 4, 7],  # x = 0
    ]
)  # fmt: skip
# A tetrahedron with corners at the origin and the three unit points; volume 1/6.
TETRA_VERTICES = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
TETRA_TRIANGLES = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]])


def _coordinates(vertex) -> str:
    return " ".join(repr(float(value)) for value in vertex)


def write_obj(path: Path, vertices, triangles) -> Path:
    lines = [f"v {_coordinates(v)}" for v in vertices]
    lines += ["f " + " ".join(str(int(i) + 1) for i in t) for t in triangles]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_off(path: Path, vertices, triangles) -> Path:
    lines = ["OFF", f"{len(vertices)} {len(triangles)} 0"]
    lines += [_coordinates(v) for v in vertices]
    lines += ["3 " + " ".join(str(int(i)) for i in t) for t in triangles]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_ply(path: Path, vertices, triangles) -> Path:
    header = [
        "ply",
        "format ascii 1.0",
        f"element vertex {len(vertices)}",
        "property float x",
        "property float y",
        "property float z",
        f"element face {len(triangles)}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    lines = header + [_coordinates(v) for v in vertices]
    lines += ["3 " + " ".join(str(int(i)) for i in t) for t in triangles]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_stl(path: Path, vertices, triangles) -> Path:
    lines = ["solid test"]
    for triangle in triangles:
        lines += [" facet normal 0 0 0", "  outer loop"]
        lines += [f"   vertex {_coordinates(vertices[i])}" for i in triangle]
        lines += ["  endloop", " endfacet"]
    path.write_text("\n".join([*lines, "endsolid test"]) + "\n")
    return path


WRITERS = {"obj": write_obj, "off": write_off, "ply": write_ply, "stl": write_stl}


def load_quietly(path: Path, **options):
    """Load and return (polyhedron, messages of the FcgraspWarnings raised)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        polyhedron = load_polyhedron(path, **options)
    messages = [str(w.message) for w in caught if issubclass(w.category, FcgraspWarning)]
    return polyhedron, messages


# --- files that cannot be read -------------------------------------------------------------


def test_missing_file(tmp_path):
    with pytest.raises(MeshError, match="no such file"):
        load_polyhedron(tmp_path / "absent.stl")


@pytest.mark.parametrize("name", ["folder.obj", "meshes", "notes.txt"])
def test_directory_is_not_a_file(tmp_path, name):
    # Whatever its suffix: "meshes" had an "unknown mesh format '(none)'".
    (tmp_path / name).mkdir()
    with pytest.raises(MeshError, match=re.escape(f"{name}: is a directory, not a mesh file")):
        load_polyhedron(tmp_path / name)


def test_empty_file(tmp_path):
    (tmp_path / "empty.stl").write_text("")
    with pytest.raises(MeshError, match=r"empty\.stl: the file is empty"):
        load_polyhedron(tmp_path / "empty.stl")


@pytest.mark.parametrize(
    "name, content, message",
    [
        ("garbage.ply", b"\x00\x01 not a ply header" * 4, "cannot read the PLY file"),
        ("garbage.off", b"OFF\n3 x\n", "cannot read the OFF file"),
        # Text without a single vertex or triangle reads as an empty mesh.
        ("comments.obj", b"# only a comment\n", "the mesh has no triangles"),
        ("garbage.stl", b"\x00\x01 not an stl" * 4, "the mesh has no triangles"),
    ],
)
def test_unreadable_file(tmp_path, name, content, message):
    (tmp_path / name).write_bytes(content)
    with pytest.raises(MeshError, match=message):
        load_polyhedron(tmp_path / name)


@pytest.mark.parametrize("name, shown", [("mesh.xyz", "'.xyz'"), ("mesh", "'(none)'")])
def test_unknown_format(tmp_path, name, shown):
    (tmp_path / name).write_text("1 2 3\n")
    with pytest.raises(
        MeshError, match=re.escape(f"unknown mesh format {shown}; expected one of .stl")
    ):
        load_polyhedron(tmp_path / name)


def test_format_is_read_from_the_suffix_case_insensitively(tmp_path):
    path = write_obj(tmp_path / "CUBE.OBJ", CUBE_VERTICES, CUBE_TRIANGLES)
    polyhedron, messages = load_quietly(path)
    assert len(polyhedron.faces) == 6 and messages == []


# --- meshes that are not one valid closed solid ---------------------------------------------


@pytest.mark.parametrize("kind", ["obj", "off", "stl"])
def test_two_disconnected_bodies(tmp_path, kind):
    vertices = np.vstack([CUBE_VERTICES, CUBE_VERTICES + 3.0])
    triangles = np.vstack([CUBE_TRIANGLES, CUBE_TRIANGLES + 8])
    path = WRITERS[kind](tmp_path / f"two.{kind}", vertices, triangles)
    apart = r"2 pieces that do not join into one solid \(2 bodies\): piece\(s\) [01] lie 3\.46e\+03"
    with pytest.raises(MeshError, match=apart):
        load_polyhedron(path)


@pytest.mark.parametrize("kind", ["obj", "stl"])
def test_mesh_with_a_missing_triangle_is_not_closed(tmp_path, kind):
    # Removing one triangle leaves its three edges with a single use each.
    path = WRITERS[kind](tmp_path / f"open.{kind}", CUBE_VERTICES, CUBE_TRIANGLES[:-1])
    with pytest.raises(MeshError, match=r"not closed after vertex merging \(3 open edge\(s\)\)"):
        load_polyhedron(path)


def test_stl_gaps_smaller_than_the_merge_tolerance_are_closed(tmp_path):
    # STL repeats every corner; corners 1e-12 apart (10^-12 of the size) are the same vertex.
    corners = CUBE_VERTICES[CUBE_TRIANGLES].reshape(-1, 3)
    corners = corners + np.random.default_rng(0).uniform(-1e-12, 1e-12, corners.shape)
    path = write_stl(tmp_path / "jitter.stl", corners, np.arange(36).reshape(12, 3))
    polyhedron, messages = load_quietly(path)
    assert len(polyhedron.vertices) == 8 and polyhedron.volume == pytest.approx(1.0)
    assert messages == []  # merging STL corners is that format's normal reading


def test_stl_gaps_larger_than_the_merge_tolerance_leave_the_mesh_open(tmp_path):
    corners = CUBE_VERTICES[CUBE_TRIANGLES].reshape(-1, 3).copy()
    corners[0] += [1e-4, 0, 0]  # one corner of triangle 0 moved by 10^-4 of the size
    path = write_stl(tmp_path / "gap.stl", corners, np.arange(36).reshape(12, 3))
    with pytest.raises(MeshError, match="not closed after vertex merging"):
        load_polyhedron(path)


def test_edge_shared_by_more_than_two_triangles(tmp_path):
    # Two tetrahedra glued along the edge 0-3: that edge has four uses.
    # The tetrahedron turned half a turn about z: vertices 0 and 3 stay where they are.
    mirrored = TETRA_VERTICES * [-1, -1, 1]
    vertices = np.vstack([TETRA_VERTICES, mirrored[1:3]])  # new vertices 4, 5
    second = np.array([[0, 5, 4], [0, 4, 3], [4, 5, 3], [5, 0, 3]])
    triangles = np.vstack([TETRA_TRIANGLES, second])
    joined = polyhedron_from_arrays(vertices, triangles)
    assert joined.pieces == 2
    # Each piece grows by 0.6e-4 to 1.8e-4 of the size (fcgrasp.pieces): twice the volume
    # and at most each piece's area times the largest offset more.
    single = polyhedron_from_arrays(TETRA_VERTICES, TETRA_TRIANGLES)
    grown = 2 * sum(face.area for face in single.faces) * 1.8e-4
    assert 2 * single.volume < joined.volume <= 2 * single.volume + grown


def test_zero_volume(tmp_path):
    # A "tetrahedron" whose four corners lie in the plane z = 0: closed, every
    # triangle has area 1/2, but the enclosed volume is 0.
    flat = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=float)
    path = write_off(tmp_path / "flat.off", flat, TETRA_TRIANGLES)
    with pytest.raises(MeshError, match=r"flat\.off: the mesh has zero volume"):
        load_polyhedron(path)


def test_negative_volume_is_an_inside_out_mesh(tmp_path):
    # Every triangle reversed: consistent winding, volume -1 m^3.
    path = write_obj(tmp_path / "inside_out.obj", CUBE_VERTICES, CUBE_TRIANGLES[:, ::-1])
    with pytest.raises(MeshError, match=r"negative volume \(-1 m\^3\).*wound inside out"):
        load_polyhedron(path)


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf"])
@pytest.mark.parametrize("kind", ["obj", "off", "stl"])
def test_non_finite_coordinates_in_a_file(tmp_path, kind, bad):
    path = WRITERS[kind](tmp_path / f"bad.{kind}", TETRA_VERTICES, TETRA_TRIANGLES)
    text = path.read_text().replace("1.0", bad, 1)
    path.write_text(text)
    with pytest.raises(MeshError, match="vertex coordinates contain NaN or infinite values"):
        load_polyhedron(path)


def test_non_finite_coordinates_in_arrays():
    vertices = TETRA_VERTICES.copy()
    vertices[2, 1] = np.nan
    with pytest.raises(MeshError, match="<arrays>: vertex coordinates contain NaN"):
        polyhedron_from_arrays(vertices, TETRA_TRIANGLES)


def test_collinear_triangle_is_degenerate(tmp_path):
    # The tetrahedron plus a sliver with corners (0,0,0), (0.5,0,0), (1,0,0): zero area.
    vertices = np.vstack([TETRA_VERTICES, [[0.5, 0.0, 0.0]]])
    triangles = np.vstack([TETRA_TRIANGLES, [[0, 4, 1]]])
    path = write_obj(tmp_path / "sliver.obj", vertices, triangles)
    with pytest.raises(
        MeshError, match=r"1 degenerate triangle\(s\) of zero area \(first: triangle 4\)"
    ):
        load_polyhedron(path)


def test_triangle_collapsing_after_vertex_merging_is_degenerate(tmp_path):
    # Vertex 4 duplicates vertex 1, so triangle 0 = (0, 1, 4) repeats a corner once merged.
    vertices = np.vstack([CUBE_VERTICES, CUBE_VERTICES[1]])
    triangles = np.vstack([[[0, 1, 8]], CUBE_TRIANGLES])
    with pytest.raises(MeshError, match=r"1 degenerate triangle\(s\).*first: triangle 0"):
        polyhedron_from_arrays(vertices, triangles, report_duplicates=False)


def test_all_vertices_at_one_point():
    with pytest.raises(MeshError, match="zero size"):
        polyhedron_from_arrays(np.zeros((4, 3)), TETRA_TRIANGLES)


@pytest.mark.parametrize(
    "factor, shown", [(1e-300, "1e-300"), (1e-7, "1e-07"), (1e7, "1e+07"), (1e300, "1e+300")]
)
def test_size_outside_the_supported_range(factor, shown):
    # Areas and volumes of a 1e300 m cube overflow; a 1e-300 m one breaks vertex merging.
    with pytest.raises(MeshError, match=rf"the mesh is {re.escape(shown)} m across; expected"):
        polyhedron_from_arrays(CUBE_VERTICES * factor, CUBE_TRIANGLES)


@pytest.mark.parametrize("factor", [1e-6, 1e6])
def test_sizes_at_the_ends_of_the_range_load(factor):
    polyhedron = polyhedron_from_arrays(CUBE_VERTICES * factor, CUBE_TRIANGLES)
    assert len(polyhedron.faces) == 6
    assert polyhedron.volume == pytest.approx(factor**3)


def test_triangles_too_small_for_a_normal():
    # A 1 mm prism with 0.1 um triangular ends (4.3e-15 m^2): not degenerate relative to its
    # size, but below trimesh's zero for a normal, which would leave those faces without one.
    side = 1e-7
    ends = [[0, 0], [side, 0], [side / 2, side * np.sqrt(3) / 2]]
    vertices = np.array([[x, *end] for x in (0.0, 1e-3) for end in ends])
    triangles = [[0, 2, 1], [3, 4, 5], [0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4], [2, 0, 3],
                 [2, 3, 5]]  # fmt: skip
    with pytest.raises(MeshError, match=r"2 triangle\(s\) too small to have a normal"):
        polyhedron_from_arrays(vertices, triangles)


def test_no_triangles():
    with pytest.raises(MeshError, match="the mesh has no triangles"):
        polyhedron_from_arrays(TETRA_VERTICES, np.empty((0, 3), dtype=int))


def test_triangle_index_out_of_range():
    with pytest.raises(MeshError, match="refers to a vertex that does not exist"):
        polyhedron_from_arrays(TETRA_VERTICES, np.vstack([TETRA_TRIANGLES[:3], [[0, 1, 4]]]))


# --- parameters -----------------------------------------------------------------------------


@pytest.mark.parametrize("scale", [0.0, -0.01, float("nan"), float("inf")])
def test_bad_scale(tmp_path, scale):
    path = write_obj(tmp_path / "cube.obj", CUBE_VERTICES, CUBE_TRIANGLES)
    with pytest.raises(InputError, match="scale must be a positive number"):
        load_polyhedron(path, scale=scale)


@pytest.mark.parametrize("tolerance", [-0.1, np.pi / 2, float("nan")])
def test_bad_angle_tolerance(tolerance):
    with pytest.raises(InputError, match=r"angle tolerance must be in \[0, pi/2\)"):
        polyhedron_from_arrays(CUBE_VERTICES, CUBE_TRIANGLES, angle_tolerance=tolerance)


def test_scale_converts_units(tmp_path):
    # A 1 unit cube read in centimetres: 0.01 m sides, volume 1e-6 m^3, faces 1e-4 m^2.
    path = write_obj(tmp_path / "cube.obj", CUBE_VERTICES, CUBE_TRIANGLES)
    polyhedron, _ = load_quietly(path, scale=0.01)
    assert polyhedron.volume == pytest.approx(1e-6)
    assert [face.area for face in polyhedron.faces] == pytest.approx([1e-4] * 6)
    np.testing.assert_allclose(polyhedron.center_of_mass, [0.005, 0.005, 0.005])
    np.testing.assert_allclose(polyhedron.bounds, [[0, 0, 0], [0.01, 0.01, 0.01]])


# --- fixable defects: fixed, with a warning --------------------------------------------------


@pytest.mark.parametrize("kind", ["obj", "off", "ply"])
def test_duplicate_vertices_are_merged_with_a_warning(tmp_path, kind):
    # Every triangle with its own three corners: 36 vertices for 8 distinct ones, 28 duplicates.
    corners = CUBE_VERTICES[CUBE_TRIANGLES].reshape(-1, 3)
    path = WRITERS[kind](tmp_path / f"soup.{kind}", corners, np.arange(36).reshape(12, 3))
    polyhedron, messages = load_quietly(path)
    assert messages == [f"{path}: merged 28 duplicate vertices"]
    assert len(polyhedron.vertices) == 8 and len(polyhedron.faces) == 6
    assert polyhedron.volume == pytest.approx(1.0)


def test_stl_corner_merging_is_not_reported(tmp_path):
    path = write_stl(tmp_path / "cube.stl", CUBE_VERTICES, CUBE_TRIANGLES)
    polyhedron, messages = load_quietly(path)
    assert messages == [] and len(polyhedron.vertices) == 8


@pytest.mark.parametrize("flipped", [[0], [0, 5, 7], [1, 2, 4, 6, 9]])
@pytest.mark.parametrize("kind", ["obj", "ply", "stl"])
def test_inconsistent_winding_is_fixed_with_a_warning(tmp_path, kind, flipped):
    triangles = CUBE_TRIANGLES.copy()
    triangles[flipped] = triangles[flipped][:, ::-1]
    path = WRITERS[kind](tmp_path / f"flipped.{kind}", CUBE_VERTICES, triangles)
    polyhedron, messages = load_quietly(path)
    assert messages == [f"{path}: fixed inconsistent triangle winding"]
    assert polyhedron.volume == pytest.approx(1.0)
    assert len(polyhedron.faces) == 6
    # Fixed winding: every face normal points from its centroid towards the centre (0.5)^3.
    for face in polyhedron.faces:
        expected = (0.5 - face.centroid) / np.linalg.norm(0.5 - face.centroid)
        np.testing.assert_allclose(face.normal, expected, atol=1e-12)


def test_a_clean_mesh_raises_no_warning(tmp_path):
    path = write_ply(tmp_path / "cube.ply", CUBE_VERTICES, CUBE_TRIANGLES)
    _, messages = load_quietly(path)
    assert messages == []


def test_polygon_faces_in_obj_and_off_are_triangulated(tmp_path):
    # The same cube written with one quad per side.
    quads = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    obj = "".join(f"v {_coordinates(v)}\n" for v in CUBE_VERTICES)
    obj += "".join("f " + " ".join(str(i + 1) for i in q) + "\n" for q in quads)
    (tmp_path / "quads.obj").write_text(obj)
    off = "OFF\n8 6 0\n" + "".join(f"{_coordinates(v)}\n" for v in CUBE_VERTICES)
    off += "".join("4 " + " ".join(map(str, q)) + "\n" for q in quads)
    (tmp_path / "quads.off").write_text(off)
    for name in ("quads.obj", "quads.off"):
        polyhedron, messages = load_quietly(tmp_path / name)
        assert len(polyhedron.triangles) == 12 and len(polyhedron.faces) == 6
        assert polyhedron.volume == pytest.approx(1.0) and messages == []
