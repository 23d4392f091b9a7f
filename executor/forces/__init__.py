"""Fingertip forces: the force problem, its QP, torques, capacity and disturbance margins.

Takes contacts, friction and the load (a :class:`~executor.forces.problem.ForceProblem`,
built by hand or from a plan's grasp); gives the fingertip forces that hold it
(:class:`~executor.forces.solution.ForceSolution`), the joint torques τ = Jᵀf,
the largest load the grasp resists in each direction (and its picture) and the
margin of each scenario disturbance.
"""
