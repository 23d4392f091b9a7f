"""The convex-decomposition cache: in the user's cache directory, keyed by the mesh's
content and the decomposition's settings, and rebuilt when a file fails to load."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from pybullet_probe import probed
from test_sim_object import u_extrusion

from executor.cli import main
from executor.sim import object_body
from executor.sim.object_body import (
    cached_intact,
    default_cache_dir,
    exact_parts,
    store_cached,
    writable_cache_dir,
)
from fcgrasp.errors import FcgraspWarning

ROOT = Path(__file__).resolve().parents[3]


def test_the_default_cache_dir_honours_xdg_cache_home(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert default_cache_dir() == tmp_path / "fcgrasp" / "convex"


def test_a_run_writes_nothing_beside_its_scenario(tmp_path, monkeypatch):
    # The cache was written into scenarios/.cache/: a read-only folder gave a PermissionError.
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    folder = tmp_path / "inputs"
    folder.mkdir()
    shutil.copy(ROOT / "scenarios" / "objects" / "l_extrusion.obj", folder)
    (folder / "l.toml").write_text(
        '[object]\nmesh = "l_extrusion.obj"\n[execution]\nhold_time = 0.1\nlift_height = 0.01\n'
    )
    assert main(["run", str(folder / "l.toml"), "--out", str(tmp_path / "out")]) in (0, 1)
    assert sorted(p.name for p in folder.iterdir()) == ["l.toml", "l_extrusion.obj"]
    assert list((tmp_path / "cache" / "fcgrasp" / "convex").glob("convex_*.obj"))


def body_parts(mesh, cache: Path) -> Path:
    """The cached OBJ of parts of ``mesh``'s PyBullet body (keyed in the body's frame)."""
    with probed(mesh, cache) as (_, shape):
        assert shape == "exact convex pieces"
    (parts,) = cache.glob("convex_*.obj")
    return parts


def test_a_cut_short_or_emptied_cache_file_is_rebuilt(tmp_path):
    mesh = u_extrusion()
    parts = body_parts(mesh, tmp_path)
    whole = parts.read_text()
    assert cached_intact(parts) and whole.startswith(object_body.CACHE_HEADER)
    parts.write_text(whole[: len(whole) // 2])  # a batch killed while another wrote it
    assert not cached_intact(parts)
    assert body_parts(mesh, tmp_path) == parts and parts.read_text() == whole
    parts.write_text("")  # emptied: was trusted, and PyBullet raised pybullet.error
    with probed(mesh, tmp_path) as (distance, _):
        assert distance([0.0, 0.01, 0.02]) > 0.019  # the U's channel, not a block
    assert parts.read_text() == whole


def test_a_cache_file_bullet_does_not_load_is_rebuilt(tmp_path):
    # Its checksum matches (written whole) but it is no OBJ of parts Bullet can read.
    mesh = u_extrusion()
    parts = body_parts(mesh, tmp_path)
    whole = parts.read_text()
    store_cached(parts, "not an obj\n")
    assert cached_intact(parts)
    assert body_parts(mesh, tmp_path) == parts and parts.read_text() == whole


def test_the_key_holds_the_settings_and_a_failed_search_is_cached(tmp_path, monkeypatch):
    mesh = u_extrusion()
    out = exact_parts(mesh.vertices, mesh.faces, tmp_path)
    monkeypatch.setattr(object_body, "MAX_PIECES", 2)  # the U needs 3: no exact decomposition
    calls = []
    search = object_body.convex_pieces

    def counted(*args, **kwargs):
        calls.append(1)
        return search(*args, **kwargs)

    monkeypatch.setattr(object_body, "convex_pieces", counted)
    assert exact_parts(mesh.vertices, mesh.faces, tmp_path) is None
    assert exact_parts(mesh.vertices, mesh.faces, tmp_path) is None
    assert len(calls) == 1  # the second answer came from the cache
    assert len(list(tmp_path.glob("convex_*.none"))) == 1 and out.exists()


def test_a_cache_dir_that_cannot_be_made_falls_back_with_a_warning(tmp_path):
    blocked = tmp_path / "file"
    blocked.write_text("")  # a file where the directory should be
    with pytest.warns(FcgraspWarning, match="convex decompositions are kept in"):
        fallback = writable_cache_dir(blocked / "convex")
    assert fallback.is_dir() and fallback != blocked / "convex"
    mesh = u_extrusion()
    assert exact_parts(mesh.vertices, mesh.faces, blocked / "convex").parent == fallback
