"""Plan over pybullet_data's random_urdfs (1,000 objects of touching pieces): outcomes and times.

Each object is planned as ``fcgrasp plan OBJ.urdf --mu 0.5`` plans it (in process,
one process a worker), and every grasp is checked again by the independent closure
test on the true mesh: its contacts on the joined solid's surface with that
surface's normals. Prints the outcome table (grasp, no grasp with reasons, refused
with reasons, timeouts), CPU-time percentiles, and with ``--write`` replaces its section of
docs/dataset.md (the rest of that page is kept).

``--run DIR`` also runs the same objects end to end (``fcgrasp batch --objects``:
plan, reach, forces, simulation, with each URDF's mass and no disturbance) into DIR,
and prints held, dropped, unreachable and no grasp, and the held rate of the grasps
that reach found reachable.

    python benchmarks/bench_dataset.py                     # all 1,000
    python benchmarks/bench_dataset.py --sample 100 --seed 1 --jobs 2
    python benchmarks/bench_dataset.py --sample 100 --seed 7 --run /tmp/held100
"""

from __future__ import annotations

import argparse
import collections
import glob
import multiprocessing
import os
import re
import signal
import time
import warnings
from pathlib import Path

import numpy as np

RUN_TIMEOUT = 180.0
"""Wall seconds an end-to-end run may take (``fcgrasp batch --timeout``)."""

DOCS = Path(__file__).resolve().parent.parent / "docs" / "dataset.md"


def dataset() -> list[str]:
    """The random_urdfs URDF paths, sorted."""
    import pybullet_data

    pattern = os.path.join(pybullet_data.getDataPath(), "random_urdfs", "*", "*.urdf")
    return sorted(glob.glob(pattern))


def plan_one(job: tuple[str, float, float, float]) -> dict:
    """Load and plan one object; the outcome, the reason, CPU seconds, ε and the re-check."""
    path, mu, tip_radius, timeout = job
    from fcgrasp.errors import FcgraspError
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.planner import plan

    row = {"object": Path(path).stem, "faces": None, "epsilon": None, "rechecked": None}
    signal.signal(signal.SIGPROF, _timeout)
    signal.setitimer(signal.ITIMER_PROF, timeout)  # CPU time (SIGPROF), as the figures are
    start = time.process_time()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            polyhedron = load_polyhedron(path)
            result = plan(polyhedron, mu, tip_radius=tip_radius)
    except _Timeout:
        row.update(outcome="timeout", reason=f"more than {timeout:g} s of CPU")
    except FcgraspError as error:
        row.update(outcome="refused", reason=_general(str(error)))
    except Exception as error:  # an internal failure: counted, named, and the batch goes on
        row.update(outcome="crashed", reason=f"{type(error).__name__}: {_general(str(error))}")
        print(f"{row['object']}: crashed: {error}", flush=True)
    else:
        row["faces"] = len(result.polyhedron.contactable_faces)
        if result.grasps:
            grasp = result.grasps[0]
            row.update(outcome="grasp", reason="", epsilon=grasp.closure.epsilon)
            row["rechecked"] = recheck(grasp, result.polyhedron, mu)
        else:
            row.update(outcome="no grasp", reason=_general(result.reason))
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
    row["cpu"] = time.process_time() - start
    return row


class _Timeout(Exception):
    pass


def _timeout(signum, frame):
    raise _Timeout


def recheck(grasp, polyhedron, mu: float) -> bool:
    """The grasp's contacts lie on the true mesh with its normals, and are force-closure."""
    import trimesh

    from fcgrasp.closure import check_force_closure

    mesh = polyhedron.mesh
    _, distance, triangle = trimesh.proximity.closest_point(mesh, grasp.points)
    size = float(np.ptp(polyhedron.vertices, axis=0).max())
    if distance.max() > 1e-6 * size:
        return False
    true_normals = -np.asarray(mesh.face_normals)[triangle]
    if (np.einsum("ij,ij->i", true_normals, grasp.normals) < np.cos(np.radians(0.01))).any():
        return _on_triangle_with_normal(mesh, grasp, size)
    closure = check_force_closure(
        grasp.points, grasp.normals, mu, polyhedron.center_of_mass, polyhedron.torque_scale
    )
    return bool(closure.force_closure)


def _on_triangle_with_normal(mesh, grasp, size: float) -> bool:
    """Each contact lies on some triangle of the mesh whose inward normal it has (a contact
    on an edge is nearest to either triangle)."""
    normals = -np.asarray(mesh.face_normals)
    for point, normal in zip(grasp.points, grasp.normals, strict=True):
        matching = np.flatnonzero(normals @ normal > np.cos(np.radians(0.01)))
        corners = np.asarray(mesh.triangles)[matching]
        import trimesh

        nearest = trimesh.triangles.closest_point(corners, np.repeat([point], len(corners), 0))
        if not len(corners) or np.linalg.norm(nearest - point, axis=1).min() > 1e-6 * size:
            return False
    return True


def _general(reason: str) -> str:
    """A reason without its object's numbers, so that equal reasons count together."""
    reason = re.sub(r"^\S+\.urdf: ", "", reason)
    reason = re.sub(r"\(face \d+ [^)]*\)", "(face N ...)", reason)
    reason = re.sub(r"[-+]?\d[\d.,]*(e[-+]?\d+)?", "#", reason)
    return reason[:140]


def summarise(rows: list[dict], wall: float, jobs: int) -> str:
    """The outcome table, the reasons and the time percentiles, as Markdown."""
    counts = collections.Counter(row["outcome"] for row in rows)
    total = len(rows)
    lines = ["| outcome | objects | share |", "|---|---|---|"]
    for outcome in ("grasp", "no grasp", "refused", "timeout", "crashed"):
        lines.append(f"| {outcome} | {counts[outcome]} | {100 * counts[outcome] / total:.1f} % |")
    grasped = [row for row in rows if row["outcome"] == "grasp"]
    failed_recheck = [row["object"] for row in grasped if not row["rechecked"]]
    named = f" ({', '.join(failed_recheck)})" if failed_recheck else ""
    lines += [
        "",
        f"Grasps that fail the re-check on the true mesh: {len(failed_recheck)}{named}.",
        "",
    ]
    reasons = collections.Counter(
        (row["outcome"], row["reason"]) for row in rows if row["outcome"] != "grasp"
    )
    if reasons:
        lines += ["| outcome | reason (numbers as #) | objects |", "|---|---|---|"]
        for (outcome, reason), n in reasons.most_common(12):
            lines.append(f"| {outcome} | {reason} | {n} |")
        lines.append("")
    cpu = np.array([row["cpu"] for row in rows])
    lines += [
        "| CPU time per object (load + plan) | s |",
        "|---|---|",
        *(f"| p{p} | {np.percentile(cpu, p):.2f} |" for p in (10, 50, 90, 99)),
        f"| max | {cpu.max():.2f} |",
        "",
        f"{total} objects in {wall:.0f} s of wall time on {jobs} worker(s).",
    ]
    eps = [row["epsilon"] for row in grasped]
    if eps:
        lines.append(f"ε of the first grasp: median {np.median(eps):.3g}, min {min(eps):.3g}.")
    return "\n".join(lines)


def main() -> None:
    import fcgrasp.loading
    import fcgrasp.planner  # noqa: F401

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=None, help="plan N objects, not all")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sample")
    parser.add_argument("--mu", type=float, default=0.5)
    parser.add_argument("--tip-radius", type=float, default=0.0, help="m (plan's default: 0)")
    parser.add_argument("--timeout", type=float, default=60.0, help="CPU seconds an object")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--write", action="store_true", help="write docs/dataset.md")
    parser.add_argument("--run", metavar="DIR", help="also run every object end to end into DIR")
    args = parser.parse_args()
    paths = dataset()
    if args.sample is not None:
        rng = np.random.default_rng(args.seed)
        paths = sorted(rng.choice(paths, size=min(args.sample, len(paths)), replace=False))
    jobs = [(path, args.mu, args.tip_radius, args.timeout) for path in paths]
    start = time.perf_counter()
    with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
        rows = list(pool.imap(plan_one, jobs, chunksize=4))
    table = summarise(rows, time.perf_counter() - start, args.jobs)
    if args.run:
        table += "\n\n" + run_table(paths, args.run, args.mu, args.jobs)
    print(table)
    if args.write:
        command = "python benchmarks/bench_dataset.py " + " ".join(
            f"--{k.replace('_', '-')} {v}"
            for k, v in vars(args).items()
            if v is not None and k not in ("write", "run")
        )
        write_section(DOCS, _section(table, command))


def run_table(paths: list[str], out: str, mu: float, jobs: int) -> str:
    """The objects run end to end by ``fcgrasp batch --objects`` (resumed in ``out``):
    outcome counts and the held rate of the grasps reach found reachable."""
    from executor.scenario.batch import run_batch

    start = time.perf_counter()
    rows = run_batch([], out, jobs, objects=paths, mu=mu, timeout=RUN_TIMEOUT).rows
    counts = collections.Counter(row["outcome"] for row in rows)
    reached = counts["held"] + counts["dropped"] + counts["infeasible"]
    lines = ["| end to end (`fcgrasp batch --objects`) | objects |", "|---|---|"]
    for outcome in ("held", "dropped", "infeasible", "unreachable", "no grasp", "refused",
                    "timeout", "crashed"):  # fmt: skip
        lines.append(f"| {outcome} | {counts[outcome]} |")
    rate = f"{100 * counts['held'] / reached:.1f} %" if reached else "none reached"
    lines += [
        "",
        f"Held of the reachable grasps (held + dropped + infeasible): {counts['held']} of "
        f"{reached}, {rate}. {len(rows)} objects in {time.perf_counter() - start:.0f} s of "
        f"wall time on {jobs} worker(s).",
    ]
    return "\n".join(lines)


BEGIN = "<!-- bench_dataset.py: begin -->"
END = "<!-- bench_dataset.py: end -->"


def write_section(path: Path, section: str) -> None:
    """Replace the text between BEGIN and END in `path`; the rest of the page stays."""
    text = path.read_text()
    head, _, rest = text.partition(BEGIN)
    _, found, tail = rest.partition(END)
    if not found:
        raise SystemExit(f"{path} has no {BEGIN} ... {END} section to replace")
    path.write_text(f"{head}{BEGIN}\n{section}\n{END}{tail}")


def _section(table: str, command: str) -> str:
    return (
        "Planned as `fcgrasp plan OBJ.urdf --mu 0.5` plans them. Every grasp is also "
        "re-checked by the independent closure test with its contacts on the joined "
        "solid's true surface and that surface's normals.\n\n"
        f"Command: `{command}`\n\n{table}"
    )


if __name__ == "__main__":
    main()
