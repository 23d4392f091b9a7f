"""``fcgrasp plan MESH --figures DIR``: the PNGs of the auxiliary planes, names and count."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from executor.cli import main

OBJECTS = Path(__file__).resolve().parents[2] / "scenarios" / "objects"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def png_names(directory: Path) -> list[str]:
    """The PNG files written, each checked to be a non-empty PNG."""
    names = sorted(path.name for path in directory.iterdir())
    for name in names:
        data = (directory / name).read_bytes()
        assert data.startswith(PNG_MAGIC) and len(data) > 10_000, name
    return names


@pytest.mark.parametrize(
    ("mesh", "expected"),
    [
        # A simple opposite-parallel set: Π_s and Π_p.
        ("cube.stl", ["cube_grasp0_pi_p.png", "cube_grasp0_pi_s.png"]),
        # A non-parallel set: Π_s, Π_l and Π_p.
        (
            "tetrahedron.stl",
            [
                "tetrahedron_grasp0_pi_l.png",
                "tetrahedron_grasp0_pi_p.png",
                "tetrahedron_grasp0_pi_s.png",
            ],
        ),
        # A double opposite-parallel set (§4.2): Π_s and Π_p.
        ("l_extrusion.obj", ["l_extrusion_grasp0_pi_p.png", "l_extrusion_grasp0_pi_s.png"]),
    ],
)
def test_plan_writes_the_documented_figures(tmp_path, capsys, mesh, expected):
    out = tmp_path / "figures" / "nested"  # created with its parents
    assert main(["plan", str(OBJECTS / mesh), "--mu", "0.5", "--figures", str(out)]) == 0
    assert png_names(out) == expected


def test_top_k_adds_one_grasp_plane_per_grasp(tmp_path, capsys):
    argv = ["plan", str(OBJECTS / "box.obj"), "--mu", "0.5", "--top", "2"]
    assert main([*argv, "--figures", str(tmp_path)]) == 0
    assert png_names(tmp_path) == [
        "box_grasp0_pi_p.png",
        "box_grasp0_pi_s.png",
        "box_grasp1_pi_p.png",
    ]


def test_no_grasp_no_figure(tmp_path, capsys):
    argv = ["plan", str(OBJECTS / "tetrahedron.stl"), "--mu", "0.30", "--figures", str(tmp_path)]
    assert main(argv) == 1
    assert list(tmp_path.iterdir()) == []


def test_figures_path_that_is_a_file_is_bad_input(tmp_path, capsys):
    blocker = tmp_path / "taken.png"
    blocker.write_bytes(b"not a directory")
    argv = ["plan", str(OBJECTS / "cube.stl"), "--mu", "0.5", "--figures", str(blocker)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not a directory" in err and "Traceback" not in err


def test_figures_directory_that_is_not_writable_is_bad_input(tmp_path, capsys, monkeypatch):
    # The first PNG raised PermissionError (a traceback) after planning. Tests may run as
    # root, for whom a chmod does not bite, so the directory is reported unwritable.
    real_access = os.access
    monkeypatch.setattr(
        os, "access", lambda path, mode: Path(path) != tmp_path and real_access(path, mode)
    )
    argv = ["plan", str(OBJECTS / "cube.stl"), "--mu", "0.5", "--figures", str(tmp_path)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err == f"fcgrasp: error: --figures {tmp_path}: not writable\n"
    assert list(tmp_path.iterdir()) == []


def test_planning_without_figures_does_not_import_matplotlib():
    code = (
        "import sys; from executor.cli import main; "
        f"main(['plan', {str(OBJECTS / 'cube.stl')!r}, '--mu', '0.5']); "
        "sys.exit(int('matplotlib' in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, check=False)
    assert result.returncode == 0, result.stderr.decode()


def test_zoom_box_only_for_clustered_points():
    from shapely.geometry import box

    from fcgrasp import figure_parts

    view = box(0.0, 0.0, 0.1, 0.1)  # 10 cm
    near = [(0.050, 0.050), (0.051, 0.050), None, (0.050, 0.052)]  # within 2 mm
    zoom = figure_parts.zoom_box(near, view)
    # Half side max(0.75 · 2 mm, 0.005 · 10 cm) = 1.5 mm about the points' box centre.
    assert zoom.bounds == pytest.approx((0.049, 0.0495, 0.052, 0.0525))
    alike = figure_parts.zoom_box([(0.05, 0.05), (0.05, 0.05)], view)
    assert alike.bounds == pytest.approx((0.0495, 0.0495, 0.0505, 0.0505))  # 0.5 mm
    assert figure_parts.zoom_box([(0.01, 0.01), (0.03, 0.01)], view) is None  # 20% of the view
    assert figure_parts.zoom_box([(0.05, 0.05)], view) is None


def _arrow_lengths(axes) -> dict[str, float]:
    """The §3.3 distance arrows of an axes by their name: length in cm."""
    arrows = [a for a in axes.texts if a.arrow_patch and a.arrowprops["arrowstyle"] == "<->"]
    names = [t.get_text() for t in axes.texts if t.get_text().startswith("$d_")]
    return {
        name: float(np.hypot(*np.subtract(arrow.xy, arrow.xyann)))
        for arrow, name in zip(arrows, names, strict=True)
    }


def test_paper_example_grasp_plane_has_an_inset_and_the_distances_of_its_quality():
    # Its c_ua, c_I^p, c_m^p, P_m and P_I lie within 3 mm of each other on a 7 cm section.
    from fcgrasp import figures
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import plan

    result = plan(load_polyhedron(OBJECTS / "paper_example.obj"), mu=0.36)
    grasp = result.grasps[0]
    figure = figures._draw_pi_p(result, grasp)
    main_axes, inset = figure.axes
    x0, x1 = inset.get_xlim()
    y0, y1 = inset.get_ylim()
    for point in (grasp.plane.c_ua, grasp.plane.c_ip, grasp.construction.meeting_point):
        assert x0 <= point[0] * 100 <= x1 and y0 <= point[1] * 100 <= y1
    lengths = _arrow_lengths(inset)
    m = grasp.quality.measures
    expected = {"$d_1^p$": m.d1_p, "$d_2^p$": m.d2_p, "$d_3^p$": m.d3_p, "$d_4^p$": m.d4_p}
    assert set(lengths) == set(expected)
    for name, length in lengths.items():
        assert length == pytest.approx(expected[name] * 100, rel=1e-9), name
    # The long ones (d_2^p up to P^p's border, d_4^p to U_a's) are named on the main axes too.
    assert {t.get_text() for t in main_axes.texts} >= {"$d_2^p$", "$d_4^p$", "$P_1$"}
    assert "$P_I$" not in {t.get_text() for t in main_axes.texts}
