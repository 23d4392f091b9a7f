"""What a batch runs: one job per scenario file or object file, each with its name and folder.

An object (a URDF or a mesh, ``fcgrasp batch --objects``) runs the scenario template with
its ``object.urdf`` or ``object.mesh`` set to the object's file (and ``object.mu`` to
``--mu`` when given); without ``--template``, the template is a scenario of the object
alone, every other key at its default. A job is plain data, so that it can be sent to a
worker process or a Ray task unchanged; it carries the template's text, not its path, so a
worker on another machine needs the object's file (and the template's hand URDF, if any)
but not the template.
"""

from __future__ import annotations

import glob
from dataclasses import dataclass
from pathlib import Path

from fcgrasp.errors import InputError


@dataclass(frozen=True)
class Job:
    """One run of a batch: ``kind`` "scenario" (``source`` a scenario file) or "object"
    (``source`` a URDF or mesh, run with ``template``, the template's TOML text, "" for
    none, its relative paths taken from ``template_path``'s folder)."""

    name: str
    kind: str
    source: str
    out: str
    template: str = ""
    template_path: str = ""
    mu: float | None = None


def expand_objects(patterns: list[str]) -> list[Path]:
    """The files each pattern names (a path, or a glob with ``*``, ``?``, ``[...]``, ``**``),
    sorted within a pattern, each file once; a pattern matching no file is bad input."""
    seen: set[Path] = set()
    files: list[Path] = []
    for pattern in patterns:
        matches = sorted(glob.glob(pattern, recursive=True)) if glob.has_magic(pattern) else []
        if not glob.has_magic(pattern) and Path(pattern).exists():
            matches = [pattern]
        matches = [m for m in matches if Path(m).is_file()]
        if not matches:
            raise InputError(f"--objects {pattern}: matches no file")
        for match in matches:
            resolved = Path(match).resolve()
            if resolved not in seen:
                seen.add(resolved)
                files.append(Path(match))
    return files


def object_names(paths: list[Path]) -> list[str]:
    """Each object's name: its file stem, or as many of its last folders as make it unique
    (``a/model.obj`` and ``b/model.obj`` are ``a/model`` and ``b/model``)."""

    def tail(path: Path, depth: int) -> str:
        parts = [*path.resolve().parent.parts[1:], path.stem]
        return "/".join(parts[-depth:])

    depth = {path: 1 for path in paths}
    while True:
        names = {path: tail(path, depth[path]) for path in paths}
        clashing = [p for p in paths if list(names.values()).count(names[p]) > 1]
        if not clashing:
            return [names[path] for path in paths]
        for path in clashing:
            depth[path] += 1


def scenario_names(paths: list[str]) -> list[str]:
    """Each scenario's name, its file stem, which must be unique: each runs into out/<stem>."""
    seen: dict[str, str] = {}
    for path in paths:
        stem = Path(path).stem
        if stem in seen:
            raise InputError(
                f"scenarios {seen[stem]} and {path} would share the output directory {stem!r}"
            )
        seen[stem] = path
    return list(seen)


def make_jobs(
    scenarios: list[str],
    objects: list[str],
    out: Path,
    template: Path | None = None,
    mu: float | None = None,
) -> list[Job]:
    """The jobs of a batch, scenarios first, then objects, in input order."""
    from executor.scenario.file import read_scenario_document

    text = ""
    if template is not None:
        read_scenario_document(template)  # one line naming the file when it does not read
        text = template.read_text()
    jobs = [
        Job(name, "scenario", str(path), str(out / name))
        for name, path in zip(scenario_names(scenarios), scenarios, strict=True)
    ]
    files = expand_objects(objects) if objects else []
    taken = {job.name for job in jobs}
    for name, path in zip(object_names(files), files, strict=True):
        if name in taken:
            raise InputError(f"object {path} and a scenario would share the output directory")
        jobs.append(Job(name, "object", str(path), str(out / name), text, str(template or ""), mu))
    return jobs


def object_scenario(job: Job):
    """The :class:`executor.scenario.file.Scenario` of an object job: the template with the
    object set (``object.urdf`` for a ``.urdf``, else ``object.mesh``) and named.

    Its one-line error names the object's file when the object key is at fault, else the
    template's."""
    from executor.scenario.file import scenario_from_document, tomllib

    template = job.template_path or "the template"
    try:
        document = tomllib.loads(job.template)
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"{template}: not valid TOML ({error})") from None
    source = Path(job.source).resolve()
    section = document.get("object", {})
    if isinstance(section, dict):  # else the validation names the key
        section = {k: v for k, v in section.items() if k not in ("mesh", "urdf")}
        section["urdf" if source.suffix.lower() == ".urdf" else "mesh"] = str(source)
        if job.mu is not None:
            section["mu"] = job.mu
        document["object"] = section
    document["name"] = job.name
    try:
        return scenario_from_document(document, Path(job.template_path or source))
    except InputError as error:
        message = str(error)
        about_object = "'object.mesh'" in message or "'object.urdf'" in message
        raise InputError(f"{job.source if about_object else template}: {message}") from None


def load_job(job: Job):
    """The scenario a job runs (:class:`InputError` when it does not load)."""
    from executor.scenario.file import load_scenario

    return load_scenario(job.source) if job.kind == "scenario" else object_scenario(job)


def check_some_job_loads(jobs: list[Job]) -> None:
    """A batch none of whose scenarios loads has nothing to run: bad input, one line.

    When one loads, the others become rows "refused" (one failure stops nothing). An
    object's check is its scenario: the template with the object's file, which must exist
    and have a known format; its mesh is read by the run.
    """
    from fcgrasp.errors import FcgraspError
    from fcgrasp.loading import FORMATS

    errors = []
    for job in jobs:
        try:
            suffix = Path(job.source).suffix.lower().lstrip(".")
            if job.kind == "object" and suffix not in (*FORMATS, "urdf"):
                known = ", ".join("." + f for f in (*FORMATS, "urdf"))
                raise InputError(
                    f"{job.source}: unknown object format {Path(job.source).suffix or '(none)'!r}"
                    f" (expected one of {known})"
                )
            load_job(job)
            return
        except FcgraspError as error:
            message = str(error)  # most name their file; a mesh's or URDF's names the key
            if job.template_path and message.startswith(job.template_path):
                raise  # the template is at fault: the same for every object
            errors.append(message if message.startswith(job.source) else f"{job.source}: {message}")
    more = f" (none of the {len(errors)} inputs loads)" if len(errors) > 1 else ""
    raise InputError(f"{errors[0]}{more}")
