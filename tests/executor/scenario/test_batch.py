"""fcgrasp batch: parallel runs, one failure doesn't stop the others, a summary CSV."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest

from executor.cli import main
from executor.scenario import batch

ROOT = Path(__file__).resolve().parents[3]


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


def test_batch_refuses_scenarios_sharing_an_output_directory(tmp_path, capsys):
    # a/box.toml and b/box.toml both ran into out/box, each overwriting the other's files.
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "box.toml").write_text("[object]\nmu = 0.5\n")
    paths = [str(tmp_path / folder / "box.toml") for folder in ("a", "b")]
    assert main(["batch", *paths, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "would share the output directory 'box'" in err
    assert not (tmp_path / "out").exists()


def test_batch_out_that_is_a_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[object]\nmu = 0.5\n")
    assert main(["batch", str(bad), "--out", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.toml: exists and is not a directory" in err


def test_batch_starts_no_more_processes_than_scenarios(tmp_path, monkeypatch):
    # With fork the pool starts max_workers processes at once: --jobs 1000 forked 1000.
    workers = []

    class Recording(batch.ProcessPoolExecutor):
        def __init__(self, max_workers=None, **options):
            workers.append(max_workers)
            super().__init__(max_workers=max_workers, **options)

    monkeypatch.setattr(batch, "ProcessPoolExecutor", Recording)
    (tmp_path / "bad.obj").write_text("not a mesh\n")  # loads as a scenario, fails in its run
    bad = tmp_path / "bad.toml"
    bad.write_text('[object]\nmesh = "bad.obj"\nmu = 0.5\n')
    rows = batch.run_batch([str(bad)], tmp_path / "out", jobs=1000, progress=io.StringIO())
    assert workers == [1] and rows[0]["exit"] == 2


def test_a_run_that_crashes_is_a_row_with_exit_3_and_its_exception(tmp_path, monkeypatch):
    # Exit 3 was in summary.csv but documented nowhere (executor/scenario/batch.py, EXIT_CRASHED).
    import executor.scenario.run

    def crash(scenario, out, cache_dir=None):
        raise ValueError("min() arg is an empty sequence")

    monkeypatch.setattr(executor.scenario.run, "run_scenario", crash)
    row = batch.run_one(str(ROOT / "scenarios" / "box.toml"), str(tmp_path))
    assert batch.EXIT_CRASHED == 3 and row["exit"] == batch.EXIT_CRASHED
    assert row["stage"] == "error" and not row["held"]
    assert row["reason"] == "ValueError: min() arg is an empty sequence"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (None, "bad.toml: no such scenario file"),
        ("garbage = [", "bad.toml: not valid TOML"),
        ("[object]\nmu = 0.5\n", "bad.toml: scenario key 'object.mesh' is missing"),
        # A missing mesh's message names the key only: the scenario file is put before it.
        ('[object]\nmesh = "gone.obj"\nmu = 0.5\n', "bad.toml: scenario key 'object.mesh'"),
    ],
)
def test_batch_whose_only_scenario_is_bad_exits_2_with_one_line(tmp_path, capsys, text, message):
    # It ran, printed a table and exited 1, as if a grasp had been tried and not held.
    bad = tmp_path / "bad.toml"
    if text is not None:
        bad.write_text(text)
    assert main(["batch", str(bad), "--out", str(tmp_path / "out")]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1 and message in captured.err
    assert not (tmp_path / "out" / "summary.csv").exists()


def test_the_summary_table_cuts_long_reasons_the_csv_keeps_them(tmp_path, capsys, monkeypatch):
    # 12 unreachable attempts made a 1,500-character reason, and the table's dashed
    # separator as wide.
    reason = "unreachable: " + "; ".join(
        f"grasp {k}: out of reach: " + "x" * 100 for k in range(12)
    )
    row = dict(scenario="s", exit=1, held=False, stage="reach", grasp="", seconds=1.0)
    monkeypatch.setattr(batch, "run_batch", lambda *args: [{**row, "reason": reason}])
    assert main(["batch", "s.toml", "--out", str(tmp_path)]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert max(len(line) for line in lines) < 300
    assert lines[2].endswith(reason[:199] + "… (whole reason in summary.csv)")
    assert batch.short_reason("dropped: short") == "dropped: short"
