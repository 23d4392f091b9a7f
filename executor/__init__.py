"""fcgrasp's executor: hand model, inverse kinematics, force QP, simulation and the CLI.

Depends on the planner package :mod:`fcgrasp`; the reverse never holds.
"""
