"""Which grasps the simulator holds over a mass sweep: ``python benchmarks/bench_hold.py``.

Every shipped scenario's object (scenarios/*.toml, one row set per distinct mesh, μ, pose
and force limits) and issue 19's regular tetrahedron (vertices 0.05·(1,1,1), (1,−1,−1),
(−1,1,−1), (−1,−1,1) m, written to a temporary directory) are run with each mass of
``--masses`` (kg) and no disturbance. One row per run: the friction margin the force QP
kept, the largest planned normal force, the warnings given before the simulation, the
verdict, and whether the row breaks the rule of issue 19: a grasp whose QP kept its
margin holds, and a run that drops warned first ("BAD" otherwise).

    python benchmarks/bench_hold.py --masses 0.02 0.05 0.08 0.1 0.15 0.2 0.25 0.3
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


def run_one(scenario, mass: float, out: Path, cache: Path) -> dict:
    """One run of ``scenario`` at ``mass`` without disturbances: the row's fields."""
    from executor.scenario.run import run_scenario

    settings = dataclasses.replace(scenario.settings, disturbances=())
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


def verdict_of(row: dict) -> str:
    """held / dropped / stopped (a stage said no before the simulation), and BAD when the
    row breaks the rule: simulated, QP margin kept, not held; or dropped with no warning."""
    if row["stage"] != "simulate":
        return "stopped"
    if row["held"]:
        return "held"
    bad = (row["margin"] is not None and row["margin"] > 0) or not row["warned"]
    return "dropped BAD" if bad else "dropped"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--masses", type=float, nargs="+", default=list(MASSES))
    parser.add_argument("scenarios", nargs="*", type=Path)
    args = parser.parse_args()
    from executor.scenario.file import load_scenario

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        paths = args.scenarios or [*sorted((ROOT / "scenarios").glob("*.toml"))]
        paths.append(tetrahedron_scenario(tmp))
        scenarios = distinct([load_scenario(p) for p in paths])
        print(f"{'object':<22} {'kg':>5} {'margin':>6} {'f_n N':>6} {'warn':>4} "
              f"{'cpu s':>5}  verdict      reason")  # fmt: skip
        rows = []
        for scenario in scenarios:
            for mass in args.masses:
                row = run_one(scenario, mass, tmp / "run", tmp / "cache")
                rows.append(row)
                margin = "-" if row["margin"] is None else f"{row['margin']:g}"
                f_n = "-" if row["f_n"] is None else f"{row['f_n']:.1f}"
                print(
                    f"{row['object']:<22} {mass:>5g} {margin:>6} {f_n:>6} "
                    f"{len(row['warned']):>4} {row['cpu']:>5.1f}  {verdict_of(row):<12} "
                    f"{row['reason'][:90]}",
                    flush=True,
                )
        simulated = [r for r in rows if r["stage"] == "simulate"]
        bad = [r for r in rows if verdict_of(r).endswith("BAD")]
        print(
            f"\n{len(rows)} runs: {len(simulated)} simulated, "
            f"{sum(r['held'] for r in simulated)} held, {len(bad)} break the rule (BAD)"
        )


if __name__ == "__main__":
    main()
