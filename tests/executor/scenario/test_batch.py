"""fcgrasp batch: scenarios and objects on persistent workers, one failure stops nothing,
outcome words, timeouts, summaries, and an output folder that is never left empty."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest

from executor.cli import main
from executor.scenario import batch, batch_local
from executor.scenario.batch_jobs import Job, expand_objects, make_jobs, object_names
from executor.scenario.batch_rows import OUTCOMES, outcome_word, run_job

ROOT = Path(__file__).resolve().parents[3]
OBJECTS = ROOT / "scenarios" / "objects"
QUICK = "[execution]\nhold_time = 0.2\nlift_height = 0.02\n"
"""A template whose runs are short (a 2 cm lift, 0.2 s hold, no disturbance)."""


@pytest.fixture(autouse=True)
def own_cache(tmp_path, monkeypatch):
    """Each test's convex-decomposition cache in its own folder (workers inherit it)."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))


def cube_urdf(folder: Path) -> Path:
    """An object URDF of the shipped 5 cm cube, 0.2 kg, its centre of mass at its centre."""
    urdf = folder / "cube.urdf"
    urdf.write_text(
        '<robot name="cube"><link name="l"><inertial><origin xyz="0 0 0.025"/>'
        '<mass value="0.2"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/>'
        f'</inertial><collision><geometry><mesh filename="{OBJECTS / "cube.stl"}"/></geometry>'
        "</collision></link></robot>\n"
    )
    return urdf


def test_batch_goes_on_after_a_bad_scenario(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[object]\nmu = 0.5\n")
    heavy = ROOT / "scenarios" / "too_heavy.toml"
    out = tmp_path / "out"
    assert main(["batch", str(bad), str(heavy), "--out", str(out), "--jobs", "2"]) == 1
    captured = capsys.readouterr()
    assert "[2/2]" in captured.err and "bad: refused" in captured.err
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert [row["name"] for row in rows] == ["bad", "too_heavy"]
    assert rows[0]["outcome"] == "refused" and rows[0]["exit"] == "2"
    assert "object.mesh" in rows[0]["reason"]
    assert rows[1]["outcome"] == "infeasible" and rows[1]["exit"] == "1"
    assert rows[1]["stage"] == "forces" and float(rows[1]["epsilon"]) > 0
    assert (out / "too_heavy" / "result.json").exists()
    assert "too_heavy" in captured.out and "held 0, not held 1" in captured.out
    document = json.loads((out / "summary.json").read_text())
    assert document["counts"]["refused"] == 1 and document["counts"]["infeasible"] == 1
    assert [row["outcome"] for row in document["rows"]] == ["refused", "infeasible"]
    assert (out / "summary.png").stat().st_size > 10_000


def test_objects_run_the_template_and_a_bad_object_is_a_row(tmp_path, capsys):
    # A mesh and a URDF through one template; a file that is no mesh is "refused".
    template = tmp_path / "quick.toml"
    template.write_text("[object]\nmu = 0.5\nmass = 5.0\n[hand]\nf_max = 3.0\n")
    (tmp_path / "broken.obj").write_text("not a mesh\n")
    urdf = cube_urdf(tmp_path)
    out = tmp_path / "out"
    args = ["--objects", str(OBJECTS / "box.obj"), str(tmp_path / "broken.obj"), str(urdf)]
    assert main(["batch", *args, "--template", str(template), "--out", str(out)]) == 1
    rows = json.loads((out / "summary.json").read_text())["rows"]
    assert [(r["name"], r["outcome"]) for r in rows] == [
        ("box", "infeasible"),  # 5 kg against 3 N fingertips: the template applies
        ("broken", "refused"),
        ("cube", "infeasible"),
    ]
    # the template's mass wins over the URDF's; the scenario is named after the object
    result = json.loads((out / "cube" / "result.json").read_text())
    assert result["name"] == "cube" and result["mass"] == 5.0
    assert "broken" in rows[1]["reason"] or "mesh" in rows[1]["reason"]


def test_an_object_urdf_gives_its_mass(tmp_path):
    urdf = cube_urdf(tmp_path)
    template = "[hand]\nf_max = 0.6\n"  # forces infeasible: the run stops before simulating
    job = Job("cube", "object", str(urdf), str(tmp_path / "cube"), template, "", 0.7)
    row = run_job(job)
    result = json.loads((tmp_path / "cube" / "result.json").read_text())
    assert row["outcome"] == "infeasible"
    assert result["mass_source"] == "urdf" and result["mass"] == 0.2 and result["mu"] == 0.7


def test_a_run_over_the_timeout_is_a_row_timeout_and_the_batch_goes_on(tmp_path, capsys):
    template = tmp_path / "long.toml"
    template.write_text("[execution]\nhold_time = 60.0\n")  # a minute of simulation
    (tmp_path / "broken.obj").write_text("not a mesh\n")
    out = tmp_path / "out"
    objects = [str(OBJECTS / "cube.stl"), str(tmp_path / "broken.obj")]
    code = main(["batch", "--objects", *objects, "--template", str(template), "--out", str(out),
                 "--jobs", "1", "--timeout", "3"])  # fmt: skip
    assert code == 1
    rows = {row["name"]: row for row in csv.DictReader((out / "summary.csv").open())}
    assert rows["cube"]["outcome"] == "timeout" and rows["cube"]["exit"] == "124"
    assert rows["cube"]["reason"] == "timeout: over 3 s"
    assert rows["broken"]["outcome"] == "refused"  # run by the worker started after the kill
    assert "[2/2]" in capsys.readouterr().err


def test_the_pool_starts_no_more_workers_than_jobs(tmp_path, monkeypatch):
    # With --jobs 1000 the old pool forked 1000 processes for one scenario.
    started = []
    original = batch_local._Worker.__init__

    def recording(self, context):
        started.append(self)
        original(self, context)

    monkeypatch.setattr(batch_local._Worker, "__init__", recording)
    (tmp_path / "bad.obj").write_text("not a mesh\n")  # loads as a scenario, fails in its run
    bad = tmp_path / "bad.toml"
    bad.write_text('[object]\nmesh = "bad.obj"\nmu = 0.5\n')
    result = batch.run_batch([str(bad)], tmp_path / "out", jobs=1000, progress=io.StringIO())
    assert len(started) == 1 and result.rows[0]["outcome"] == "refused"


def test_a_run_that_crashes_is_a_row_crashed_with_its_exception(tmp_path, monkeypatch):
    import executor.scenario.run

    def crash(scenario, out, cache_dir=None):
        raise ValueError("min() arg is an empty sequence")

    monkeypatch.setattr(executor.scenario.run, "run_scenario", crash)
    job = Job("box", "scenario", str(ROOT / "scenarios" / "box.toml"), str(tmp_path / "box"))
    row = run_job(job)
    assert row["outcome"] == "crashed" and row["exit"] == OUTCOMES["crashed"] == 3
    assert row["stage"] == "error"
    assert row["reason"] == "ValueError: min() arg is an empty sequence"


def test_outcome_words_by_exit_code_and_stage():
    assert outcome_word(0, "simulate") == "held"
    assert outcome_word(1, "simulate") == "dropped"
    assert outcome_word(1, "plan") == "no grasp"
    assert outcome_word(1, "reach") == "unreachable"
    assert outcome_word(1, "forces") == "infeasible"
    assert outcome_word(2, "input") == "refused"
    assert outcome_word(3, "forces") == "crashed"  # the force solvers failed: internal
    assert set(OUTCOMES.values()) == {0, 1, 2, 3, 124}


def test_object_names_are_stems_made_unique_by_their_folders(tmp_path):
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "model.obj").write_text("")
    (tmp_path / "a" / "other.obj").write_text("")
    files = expand_objects([str(tmp_path / "*" / "*.obj")])
    assert object_names(files) == ["a/model", "other", "b/model"]  # folders only where needed
    # a glob that matches nothing is bad input, one line naming it
    with pytest.raises(Exception, match=r"--objects .*\*\.stl: matches no file"):
        expand_objects([str(tmp_path / "*.stl")])


def test_a_template_at_fault_is_one_line_naming_it(tmp_path, capsys):
    template = tmp_path / "t.toml"
    template.write_text("[planner]\ntop_k = 0\n")
    out = tmp_path / "out"
    assert main(["batch", "--objects", str(OBJECTS / "box.obj"), "--template", str(template),
                 "--out", str(out)]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{template}: scenario key 'planner.top_k'" in err
    assert not out.exists()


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
    heavy = ROOT / "scenarios" / "too_heavy.toml"
    out = tmp_path / "taken"
    out.write_text("")
    assert main(["batch", str(heavy), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "taken: exists and is not a directory" in err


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
def test_batch_whose_only_scenario_is_bad_exits_2_and_leaves_no_folder(
    tmp_path, capsys, text, message
):
    # It ran, printed a table and exited 1, as if a grasp had been tried and not held; then
    # it exited 2 but left an empty output folder behind.
    bad = tmp_path / "bad.toml"
    if text is not None:
        bad.write_text(text)
    assert main(["batch", str(bad), "--out", str(tmp_path / "out")]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1 and message in captured.err
    assert not (tmp_path / "out").exists()


def test_a_batch_of_objects_none_of_which_loads_leaves_no_folder(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("")
    (tmp_path / "data.csv").write_text("")
    out = tmp_path / "out"
    assert main(["batch", "--objects", str(tmp_path / "*"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown object format" in err and "none of the 2" in err
    assert not out.exists()


def test_ray_without_ray_is_one_line(tmp_path, capsys, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray" or name.startswith("ray."):
            raise ImportError("No module named 'ray'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    out = tmp_path / "out"
    heavy = str(ROOT / "scenarios" / "too_heavy.toml")
    assert main(["batch", heavy, "--out", str(out), "--backend", "ray"]) == 2
    err = capsys.readouterr().err
    assert err == "fcgrasp: error: --backend ray needs Ray, an optional extra: " \
        "pip install -e '.[ray]'\n"  # fmt: skip
    assert not out.exists()


def test_the_summary_table_cuts_long_reasons_the_csv_keeps_them(tmp_path, capsys, monkeypatch):
    # 12 unreachable attempts made a 1,500-character reason, and the table's dashed
    # separator as wide.
    reason = "unreachable: " + "; ".join(
        f"grasp {k}: out of reach: " + "x" * 100 for k in range(12)
    )
    row = dict(name="s", outcome="unreachable", exit=1, stage="reach", grasp="", epsilon="",
               plan_seconds=1.0, seconds=1.0, input="s.toml", reason=reason)  # fmt: skip
    result = batch.BatchResult([row], 1, 0, False, tmp_path)
    monkeypatch.setattr(batch, "run_batch", lambda *args, **kwargs: result)
    assert main(["batch", "s.toml", "--out", str(tmp_path)]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert max(len(line) for line in lines) < 350  # not 1,500
    assert lines[2].endswith(reason[:199] + "… (whole reason in summary.csv)")
    assert batch.short_reason("dropped: short") == "dropped: short"


def test_jobs_of_scenarios_and_objects_keep_the_input_order(tmp_path):
    jobs = make_jobs(
        [str(ROOT / "scenarios" / "box.toml")],
        [str(OBJECTS / "wedge.off"), str(OBJECTS / "cube.stl")],
        tmp_path,
    )
    assert [(job.name, job.kind) for job in jobs] == [
        ("box", "scenario"),
        ("wedge", "object"),
        ("cube", "object"),
    ]
    assert jobs[1].out == str(tmp_path / "wedge")
