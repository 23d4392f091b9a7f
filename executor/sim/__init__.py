"""The PyBullet run: object and hand bodies, the phases of a grasp, the verdict and logs.

Takes a hand, a :class:`~executor.sim.types.GraspToExecute` (object mesh and
mass, pose, joint values, fingertip forces) and
:class:`~executor.sim.types.SimSettings`; gives a
:class:`~executor.sim.types.SimResult` (held or dropped, why, peaks per phase)
and writes log.jsonl, PyBullet's state logs and a picture.
"""
