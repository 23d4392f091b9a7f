"""fcgrasp batch --backend ray: the same rows as the local workers, but for timing fields.

Runs on a local Ray of 2 CPUs (``ray`` is in the test extra, so CI runs it)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executor.cli import main
from executor.scenario.batch_rows import TIMING_FIELDS

pytest.importorskip("ray", reason="ray is in the test extra: pip install -e '.[test]'")

ROOT = Path(__file__).resolve().parents[3]
OBJECTS = ROOT / "scenarios" / "objects"


def test_ray_and_local_give_the_same_rows(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    template = tmp_path / "quick.toml"
    template.write_text("[execution]\nhold_time = 0.2\nlift_height = 0.02\n")
    (tmp_path / "broken.obj").write_text("not a mesh\n")
    objects = [str(OBJECTS / "tetrahedron.stl"), str(tmp_path / "broken.obj")]
    heavy = str(ROOT / "scenarios" / "too_heavy.toml")
    rows = {}
    for backend in ("local", "ray"):
        out = tmp_path / backend
        code = main(["batch", heavy, "--objects", *objects, "--template", str(template),
                     "--out", str(out), "--jobs", "2", "--backend", backend])  # fmt: skip
        assert code == 1
        document = json.loads((out / "summary.json").read_text())
        assert document["backend"] == backend
        rows[backend] = [
            {k: v for k, v in row.items() if k not in TIMING_FIELDS} for row in document["rows"]
        ]
    assert [row["outcome"] for row in rows["local"]] == ["infeasible", "held", "refused"]
    assert rows["ray"] == rows["local"]
