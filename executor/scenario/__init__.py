"""Scenarios: a scenario file run end to end, and many of them in a batch.

Takes a scenario file (TOML, docs/scenarios.md); gives a
:class:`~executor.scenario.file.Scenario`, and from running it plan.json,
reach.json, forces.json and result.json in an output directory with a
:class:`~executor.scenario.run.RunOutcome` (exit code, held, reason). A batch
runs many scenarios or objects (a template each) on persistent worker processes or Ray
tasks, resumably, and writes summary.csv, summary.json and summary.png.
"""
