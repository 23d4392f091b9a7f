"""fcgrasp batch resumes: a rerun into the same folder skips what finished, --force reruns
it, Ctrl-C (a SIGINT to the batch alone) ends the running runs and writes the summary of
what finished, and a rerun after it runs the rest and none of the finished again."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from executor.cli import main

ROOT = Path(__file__).resolve().parents[3]
OBJECTS = ROOT / "scenarios" / "objects"
FAST = "[hand]\nf_max = 0.6\n"
"""A template whose runs stop at the force QP (infeasible): under a second each."""
QUICK = "[execution]\nhold_time = 0.2\nlift_height = 0.02\n"


@pytest.fixture(autouse=True)
def own_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))


def rows_of(out: Path) -> dict[str, dict]:
    return {row["name"]: row for row in json.loads((out / "summary.json").read_text())["rows"]}


def test_a_rerun_skips_what_finished_and_force_reruns_it(tmp_path, capsys):
    template = tmp_path / "fast.toml"
    template.write_text(FAST)
    out = tmp_path / "out"
    two = [str(OBJECTS / "box.obj"), str(OBJECTS / "cube.stl")]
    base = ["batch", "--template", str(template), "--out", str(out), "--jobs", "1"]
    assert main([*base, "--objects", *two]) == 1
    first = rows_of(out)
    assert sorted(first) == ["box", "cube"]
    # one more object: only it runs; the two finished rows come back unchanged
    assert main([*base, "--objects", *two, str(OBJECTS / "wedge.off")]) == 1
    second = rows_of(out)
    assert {k: second[k] for k in first} == first and second["wedge"]["outcome"] == "infeasible"
    assert "3 of 3 finished (2 from an earlier batch)" in capsys.readouterr().out
    assert len((out / "rows.jsonl").read_text().splitlines()) == 3
    # --force: everything again, the row log started afresh
    assert main([*base, "--objects", *two, "--force"]) == 1
    assert len((out / "rows.jsonl").read_text().splitlines()) == 2
    assert sorted(rows_of(out)) == ["box", "cube"]


def test_a_rerun_with_other_settings_is_refused(tmp_path, capsys):
    template = tmp_path / "fast.toml"
    template.write_text(FAST)
    out = tmp_path / "out"
    base = ["batch", "--objects", str(OBJECTS / "box.obj"), "--template", str(template)]
    assert main([*base, "--out", str(out)]) == 1
    capsys.readouterr()
    assert main([*base, "--out", str(out), "--mu", "0.3"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds a batch run with other settings" in err
    assert main([*base, "--out", str(out), "--mu", "0.3", "--force"]) == 1


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_writes_the_summary_of_what_finished_and_a_rerun_does_the_rest(tmp_path):
    template = tmp_path / "quick.toml"
    template.write_text(QUICK)
    out = tmp_path / "out"
    objects = [str(OBJECTS / name) for name in ("box.obj", "cube.stl", "tetrahedron.stl")]
    # One worker: when the first run finishes, the second is running and the third waits.
    command = [sys.executable, "-m", "executor.cli", "batch", "--objects", *objects,
               "--template", str(template), "--out", str(out), "--jobs", "1"]  # fmt: skip
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    # SIGINT as a terminal delivers it: a shell that runs this suite in the background
    # (`cmd &`) leaves SIGINT ignored in its children, and Python then never raises
    # KeyboardInterrupt, so the child restores the default before it starts.
    batch = subprocess.Popen(command, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                             env=env, preexec_fn=_default_sigint)  # fmt: skip
    for line in batch.stderr:  # the first finished run
        if line.startswith("[1/3]"):
            break
    interrupted_at = time.monotonic()
    batch.send_signal(signal.SIGINT)  # to the batch alone, not to its workers
    _, stderr = batch.communicate(timeout=60)
    assert batch.returncode == 130, stderr
    assert time.monotonic() - interrupted_at < 15  # the running run was ended, not awaited
    assert "fcgrasp: interrupted: " in stderr and "Traceback" not in stderr
    finished = rows_of(out)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] and summary["finished"] == len(finished) < 3
    assert (out / "summary.csv").read_text().count("\n") == 1 + len(finished)
    assert (out / "summary.png").exists()
    # the rerun runs the others, and none of the finished again
    assert main(["batch", "--objects", *objects, "--template", str(template), "--out", str(out),
                 "--jobs", "2"]) == 0  # fmt: skip
    after = rows_of(out)
    assert sorted(after) == ["box", "cube", "tetrahedron"]
    assert {name: after[name] for name in finished} == finished
    assert len((out / "rows.jsonl").read_text().splitlines()) == 3
