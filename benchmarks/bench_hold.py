"""Which grasps the simulator holds over a mass sweep: ``python benchmarks/bench_hold.py``.

Every shipped scenario's object (scenarios/*.toml, one row set per distinct mesh, μ, pose
and force limits) and issue 19's regular tetrahedron (vertices 0.05·(1,1,1), (1,−1,−1),
(−1,1,−1), (−1,−1,1) m, written to a temporary directory) are run with each mass of
``--masses`` (kg) and no disturbance. One row per run: the friction margin the force QP
kept, the largest planned normal force, the warnings given before the simulation, the
verdict, and whether the row breaks the rule of issue 19: a grasp whose QP kept its
margin holds, and a run that drops warned first ("BAD" otherwise).

``--pushes`` runs each object at its scenario mass instead, once per push of half its
weight along ±x, ±y, ±z (0.5 s from 0.2 s of a 1 s hold), the push the run's one
disturbance; a row is BAD when it is not held and was not warned of.

    python benchmarks/bench_hold.py --masses 0.02 0.05 0.08 0.1 0.15 0.2 0.25 0.3
    python benchmarks/bench_hold.py --pushes
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MASSES = (0.02, 0.05, 0.08, 0.1, 0.15, 0.2, 0.25, 0.3)
TETRAHEDRON = 0.05 * np.array([(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)], dtype=float)


def tetrahedron_scenario(folder: Path) -> Path:
    """Issue 19's tetrahedron as a scenario file in ``folder`` (μ 0.5, f_max 20 N)."""
    import trimesh

    trimesh.convex.convex_hull(TETRAHEDRON).export(folder / "issue19_tetrahedron.stl")
    path = folder / "issue19_tetrahedron.toml"
    path.write_text(
        'name = "issue19_tetrahedron"\n[object]\nmesh = "issue19_tetrahedron.stl"\n'
        'mu = 0.5\npose = "auto"\n[hand]\nf_max = 20.0\n'
    )
    return path


def distinct(scenarios: list) -> list:
    """One scenario per object and limits (push_too_hard is the box with a push)."""
    seen, out = set(), []
    for s in scenarios:
        key = (str(s.mesh), s.scale, s.mu, s.pose, s.f_min, s.f_max)
        if key not in seen:
            seen.add(key)
            out.append(s)
    return out


DIRECTIONS = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0),
              "+z": (0, 0, 1), "-z": (0, 0, -1)}  # fmt: skip
"""The six pushes of the disturbance sweep: half the weight, 0.5 s from 0.2 s of a 1 s hold."""


def scenario_mass(scenario) -> float:
    """The mass a run of ``scenario`` takes (its own, the URDF's, or wood)."""
    from executor.scenario.object_mass import run_mass
    from fcgrasp.loading import load_polyhedron
    from fcgrasp.urdf import read_urdf

    urdf = None if scenario.object_urdf is None else read_urdf(scenario.object_urdf)
    return run_mass(scenario, load_polyhedron(scenario.mesh, scale=scenario.scale), urdf)[0]


def run_one(scenario, mass: float, out: Path, cache: Path, push=None) -> dict:
    """One run of ``scenario`` at ``mass`` with ``push`` (a force, N) or no disturbance."""
    from executor.scenario.run import run_scenario
    from executor.sim.types import Disturbance

    if push is None:
        settings = dataclasses.replace(scenario.settings, disturbances=())
    else:
        settings = dataclasses.replace(
            scenario.settings, hold_time=1.0,
            disturbances=(Disturbance(force=tuple(push), start=0.2, duration=0.5),),
        )  # fmt: skip
    scenario = dataclasses.replace(scenario, mass=mass, settings=settings)
    started = time.process_time()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        outcome = run_scenario(scenario, out, cache_dir=cache)
    result = outcome.result
    forces_file = out / "forces.json"
    margin = json.loads(forces_file.read_text())["margin_used"] if forces_file.exists() else None
    forces = [abs(f["planned_normal"]) for f in result.get("fingers", [])]
    return {
        "object": scenario.name,
        "mass": mass,
        "stage": result.get("stage"),
        "margin": margin,
        "f_n": max(forces) if forces else None,
        "warned": [str(w.message) for w in caught],
        "held": outcome.held,
        "reason": outcome.reason or "",
        "cpu": time.process_time() - started,
    }


def verdict_of(row: dict, pushed: bool = False) -> str:
    """held / not held / stopped (a stage said no before the simulation), and BAD when the
    row breaks the rule: not held without a warning, or (no push) with the QP's margin kept."""
    if row["stage"] != "simulate":
        return "stopped"
    if row["held"]:
        return "held"
    kept = not pushed and row["margin"] is not None and row["margin"] > 0
    bad = kept or not row["warned"]
    return "not held BAD" if bad else "not held"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--masses", type=float, nargs="+", default=list(MASSES))
    parser.add_argument(
        "--pushes",
        action="store_true",
        help="the 6-direction half-weight disturbance sweep instead",
    )
    parser.add_argument("scenarios", nargs="*", type=Path)
    args = parser.parse_args()
    from executor.scenario.file import load_scenario

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        paths = args.scenarios or [*sorted((ROOT / "scenarios").glob("*.toml"))]
        paths.append(tetrahedron_scenario(tmp))
        scenarios = distinct([load_scenario(p) for p in paths])
        print(f"{'object':<22} {'kg':>5} {'push':>4} {'margin':>6} {'f_n N':>6} {'warn':>4} "
              f"{'cpu s':>5}  verdict      reason")  # fmt: skip
        rows = []
        for scenario in scenarios:
            if args.pushes:
                mass = scenario_mass(scenario)
                runs = [(mass, name, 0.5 * mass * 9.81 * np.array(d))
                        for name, d in DIRECTIONS.items()]  # fmt: skip
            else:
                runs = [(mass, "-", None) for mass in args.masses]
            for mass, name, push in runs:
                row = run_one(scenario, mass, tmp / "run", tmp / "cache", push)
                rows.append(row)
                margin = "-" if row["margin"] is None else f"{row['margin']:g}"
                f_n = "-" if row["f_n"] is None else f"{row['f_n']:.1f}"
                shown = verdict_of(row, args.pushes)
                print(
                    f"{row['object']:<22} {mass:>5.3g} {name:>4} {margin:>6} {f_n:>6} "
                    f"{len(row['warned']):>4} {row['cpu']:>5.1f}  {shown:<12} "
                    f"{row['reason'][:90]}",
                    flush=True,
                )
        simulated = [r for r in rows if r["stage"] == "simulate"]
        bad = [r for r in rows if verdict_of(r, args.pushes).endswith("BAD")]
        print(
            f"\n{len(rows)} runs: {len(simulated)} simulated, "
            f"{sum(r['held'] for r in simulated)} held, {len(bad)} break the rule (BAD)"
        )


if __name__ == "__main__":
    main()
