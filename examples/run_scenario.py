"""Run a scenario end to end (plan, reach, forces, PyBullet) and print its result.

python examples/run_scenario.py [SCENARIO.toml] [OUT_DIR]
(default: scenarios/cube.toml into a temporary directory)
"""

import json
import sys
import tempfile
from pathlib import Path

from executor import load_scenario, run_scenario

ROOT = Path(__file__).resolve().parents[1]
path = sys.argv[1] if len(sys.argv) > 1 else ROOT / "scenarios" / "cube.toml"
out = Path(sys.argv[2]) if len(sys.argv) > 2 else Path(tempfile.mkdtemp())

# The scenario file is checked whole before anything runs (docs/scenarios.md).
scenario = load_scenario(path)
# Writes plan.json, reach.json, forces.json, result.json, log.jsonl and grasp.png into out.
outcome = run_scenario(scenario, out)

print(f"{scenario.name}: {'held' if outcome.held else 'not held'} (exit code {outcome.code})")
if outcome.reason:
    print(f"reason: {outcome.reason}")
result = json.loads((out / "result.json").read_text())
print(f"stage reached: {result['stage']}; files in {out}: {sorted(p.name for p in out.iterdir())}")
