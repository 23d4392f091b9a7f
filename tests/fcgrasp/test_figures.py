"""``fcgrasp plan MESH --figures DIR``: the PNGs of the auxiliary planes, names and count."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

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
