"""Reachability: can the hand put its fingertips on a plan's contacts?

Takes a :class:`~executor.hand.model.Hand` and a plan
(:class:`~executor.plans.reader.Plan`) with the object's pose; gives, per
candidate grasp, a :class:`~executor.reaching.reach.Report` (reachable or the
reason, wrist pose and joint values). Inside: the IK terms, the step QP, the
starts, the approach/retract paths and the JSON report.
"""
