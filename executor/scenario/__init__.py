"""Scenarios: a scenario file run end to end, and many of them in a batch.

Takes a scenario file (TOML, docs/scenarios.md); gives a
:class:`~executor.scenario.file.Scenario`, and from running it plan.json,
reach.json, forces.json and result.json in an output directory with a
:class:`~executor.scenario.run.RunOutcome` (exit code, held, reason). A batch
runs several in processes and writes summary.csv.
"""
