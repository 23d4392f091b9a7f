"""Test-wide settings: property tests draw the same examples on every run (seeded).

``HYPOTHESIS_PROFILE=explore pytest`` draws fresh random examples instead, to hunt
for new counterexamples locally.
"""

import os
import sys
from pathlib import Path

from hypothesis import settings

settings.register_profile("seeded", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "seeded"))

# The hand-made plans of the reach tests (test_reach_plans.py) serve the IK, simulation and
# benchmark code too: importable from every test directory, not only after reaching/ was collected.
sys.path.insert(0, str(Path(__file__).parent / "executor" / "reaching"))
