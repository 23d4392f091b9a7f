"""fcgrasp batch: parallel runs, one failure doesn't stop the others, a summary CSV."""

from __future__ import annotations

import csv
from pathlib import Path

from executor.cli import main

ROOT = Path(__file__).resolve().parents[2]


def test_batch_goes_on_after_a_bad_scenario(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[object]\nmu = 0.5\n")
    heavy = ROOT / "scenarios" / "too_heavy.toml"
    out = tmp_path / "out"
    assert main(["batch", str(bad), str(heavy), "--out", str(out), "--jobs", "2"]) == 1
    captured = capsys.readouterr()
    assert "[2/2]" in captured.err
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert [row["scenario"] for row in rows] == ["bad", "too_heavy"]
    assert rows[0]["exit"] == "2" and "object.mesh" in rows[0]["reason"]
    assert rows[1]["exit"] == "1" and rows[1]["stage"] == "forces"
    assert (out / "too_heavy" / "result.json").exists()
    assert "too_heavy" in captured.out
