"""``fcgrasp forces PLAN.json --mass KG``: fingertip forces that hold the planned grasp.

Reads a plan (``fcgrasp plan --json``): μ and the centre of mass from it, the
contacts of its grasp ``--grasp K`` (default 0, the best; the number ``fcgrasp
reach`` reports). Every contact of the plan must lie on its face of the plan's
mesh, as ``fcgrasp reach`` checks it (exit 2 otherwise). Solves the force QP
(least squeeze with a friction margin, docs/forces.md) in the plan's object
frame, with gravity along the outward normal of the plan's support face (the
object resting on it, as reach and run place it; −z without one) unless
``--gravity`` is given. ``--capacity`` adds the force-distribution analysis to
the output, ``--plot`` writes its picture (with or without ``--capacity``).
Exit 0 with forces, 1 when none exist (or the plan has no grasp), 2 on bad
input, 3 when the solvers failed on a problem that has forces (an internal
failure, not an answer).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from executor.cli.output import format_table, print_json

NOT_PRESSING = "n/a (f_n = 0)"
"""The ratio cell of a finger that does not press: margin / (mu f_n) has no value."""
MIN_DIRECTIONS, MAX_DIRECTIONS = 4, 4096
"""Capacity directions: one LP each (~6 ms), so 4096 take ~25 s."""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "forces", help="fingertip forces for a planned grasp (QP)", description=__doc__
    )
    parser.add_argument("plan", type=Path, help="plan JSON (fcgrasp plan --json)")
    parser.add_argument("--mass", type=float, required=True, metavar="KG", help="object mass")
    parser.add_argument(
        "--grasp", type=int, default=0, metavar="K", help="which of the plan's grasps (0: the best)"
    )
    parser.add_argument(
        "--wrench",
        type=float,
        nargs=6,
        metavar=("FX", "FY", "FZ", "TX", "TY", "TZ"),
        help="external wrench on the object (N, N*m about the centre of mass), besides gravity",
    )
    parser.add_argument(
        "--gravity",
        type=float,
        nargs=3,
        metavar=("GX", "GY", "GZ"),
        help="m/s^2, object frame (default: 9.81 along the support face's outward normal)",
    )
    parser.add_argument("--f-max", type=float, default=None, metavar="N", help="max normal force")
    parser.add_argument("--f-min", type=float, default=None, metavar="N", help="min normal force")
    parser.add_argument(
        "--margin", type=float, default=None, help="fraction of mu kept in reserve (0.2)"
    )
    parser.add_argument("--cone-sides", type=int, default=None, help="friction pyramid sides m")
    parser.add_argument("--solver", default="osqp", help="qpsolvers solver name (osqp)")
    parser.add_argument("--capacity", action="store_true", help="force-distribution analysis")
    parser.add_argument("--directions", type=int, default=64, help="capacity directions (64)")
    parser.add_argument(
        "--plot", type=Path, metavar="FILE", help="write the capacity picture (.png .jpg .pdf .svg)"
    )
    parser.add_argument("--json", action="store_true", help="print JSON (schema 1)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from executor.forces.capacity import grasp_capacity
    from executor.forces.from_plan import force_problem
    from executor.forces.solve import solve_forces
    from executor.plans.reader import read_plan

    _check_options(args)
    plan = read_plan(args.plan)
    problem = force_problem(
        plan,
        args.grasp,
        mass=args.mass,
        external_wrench=args.wrench,
        gravity=args.gravity,
        f_min=args.f_min,
        f_max=args.f_max,
        margin=args.margin,
        cone_sides=args.cone_sides,
    )
    if problem is None:
        return _no_grasp(args, plan.reason)
    solution = solve_forces(problem, solver=args.solver)
    capacity = None
    if solution.ok and (args.capacity or args.plot):
        capacity = grasp_capacity(problem, args.directions)
        if args.plot:
            _plot(capacity, args.plot)
    capacity = capacity if args.capacity else None  # --plot alone draws, --capacity prints
    if args.json:
        print_json({**solution.as_dict(), "capacity": capacity and capacity.as_dict()})
    else:
        _print_text(solution, capacity, args.plot)
    return solution.exit_code


def _check_options(args: argparse.Namespace) -> None:
    """The solver, --directions and a --plot file that can be written, before any solving."""
    from executor.forces.solve import check_solver
    from fcgrasp.errors import InputError

    check_solver(args.solver)

    if not MIN_DIRECTIONS <= args.directions <= MAX_DIRECTIONS:
        raise InputError(
            f"--directions must be from {MIN_DIRECTIONS} to {MAX_DIRECTIONS}, got {args.directions}"
        )
    if args.plot is not None:
        from executor.forces.capacity_plot import picture_format

        if args.plot.is_dir():
            raise InputError(f"--plot {args.plot}: is a directory, expected a picture file name")
        if not args.plot.parent.is_dir():
            raise InputError(f"--plot {args.plot}: {args.plot.parent} is not an existing directory")
        try:
            picture_format(args.plot)
        except InputError as error:
            raise InputError(f"--plot {error}") from None
        _probe_writable(args.plot)


def _probe_writable(path: Path) -> None:
    """InputError unless ``path`` can be opened for writing; a file made by the probe is removed.

    Permission bits cannot tell (root writes into a read-only directory, not into /proc).
    """
    from fcgrasp.errors import InputError

    existed = path.exists()
    try:
        with open(path, "ab"):
            pass
    except OSError as error:
        raise InputError(f"--plot {path}: cannot write ({error.strerror or error})") from None
    if not existed:
        path.unlink()


def _plot(capacity, path: Path) -> None:
    """Write the capacity picture (its format from the suffix); an unwritable path is bad input."""
    from executor.forces.capacity_plot import plot_capacity
    from fcgrasp.errors import InputError

    try:
        plot_capacity(capacity, path)
    except OSError as error:
        raise InputError(f"--plot {path}: cannot write ({error.strerror or error})") from None


def _no_grasp(args: argparse.Namespace, reason: str) -> int:
    """The answer for a plan without a grasp: its reason, as ``fcgrasp check`` gives it."""
    if args.json:
        print_json({"status": "infeasible", "reason": reason, "fingers": [], "capacity": None})
    else:
        print(f"no grasp: {reason}")
    return 1


def _print_text(solution, capacity, plot: Path | None) -> None:
    if not solution.ok:
        print(f"{solution.status}: {solution.reason}")
        return
    print(
        f"optimal ({solution.solver}: {solution.solver_status}{_fallback(solution)}, "
        f"{solution.solve_time * 1e3:.3g} ms): friction margin {solution.margin_used:g} of mu "
        f"= {solution.problem.mu:g} kept (asked {solution.margin_target:g}), "
        f"equilibrium residual {solution.residual:.2g}"
    )
    headers = ["finger", "force [N]", "f_n [N]", "|f_t| [N]", "margin [N]", "ratio"]
    rows = [
        [
            f.finger,
            *(_clean(value) for value in (f.force, f.f_normal, f.f_tangential, f.margin)),
            NOT_PRESSING if f.margin_ratio is None else f.margin_ratio,
        ]
        for f in solution.fingers
    ]
    print(format_table(headers, rows))
    if capacity is not None:
        print()
        print(format_table(["direction", "force [N]", "torque [N*m]"], capacity.rows()))
        print(
            f"capacity over {len(capacity.directions)} directions: "
            f"min force {capacity.min_force:.4g} N, min torque {capacity.min_torque:.4g} N*m"
        )
    if plot is not None:
        print(f"plot: {plot}")


def _fallback(solution) -> str:
    """' after osqp: STATUS' when another solver tried first, at the margin that answered."""
    others = [
        (name, status)
        for margin, name, status in solution.attempts
        if name != solution.solver and margin == solution.margin_used
    ]
    return f" after {others[-1][0]}: {others[-1][1]}" if others else ""


def _clean(value):
    """Round solver dust (|x| < SOLVER_DUST, 1e-9 N) to zero for the text table."""
    import numpy as np

    from executor.forces.solution import SOLVER_DUST

    cleaned = np.where(np.abs(value) < SOLVER_DUST, 0.0, value)
    return cleaned if cleaned.ndim else float(cleaned)
