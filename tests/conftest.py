"""Test-wide settings: property tests draw the same examples on every run (seeded).

``HYPOTHESIS_PROFILE=explore pytest`` draws fresh random examples instead, to hunt
for new counterexamples locally.
"""

import os

from hypothesis import settings

settings.register_profile("seeded", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "seeded"))
