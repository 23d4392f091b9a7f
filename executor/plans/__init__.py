"""Plan files: the one reader every command shares.

Takes a plan document (``fcgrasp plan --json``, schema 1) or a plan in memory
(:class:`fcgrasp.planner.Plan`); gives a :class:`~executor.plans.reader.Plan`:
the object's mesh, loaded once and with every contact checked on its face, the
ranked grasps as arrays, and the plan's μ and centre of mass. ``check``,
``reach``, ``forces`` and ``run`` all take that value.
"""
