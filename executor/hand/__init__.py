"""The hand model: the URDF loaded into Pinocchio, its kinematics and collision checks.

Takes a URDF file (default: ``hand_model/urdf``); gives a
:class:`~executor.hand.model.Hand` (model, joint limits, fingertip radius),
fingertip positions and Jacobians for a configuration, and the collisions of a
configuration against an object's mesh, the table and itself.
"""
