"""The pure core stays pure: cbl.control and cbl.testing import with mujoco and rerun gone."""

from __future__ import annotations

import subprocess
import sys

SCRIPT = """
import sys
for name in ("mujoco", "rerun", "rerun_sdk"):
    sys.modules[name] = None  # any import of them now raises ImportError
import cbl.control, cbl.control.compose, cbl.control.linalg, cbl.control.potentials
import cbl.control.predicate, cbl.control.primitive, cbl.control.reference, cbl.control.sampled
import cbl.testing, cbl.testing.planar, cbl.testing.mapplant
plant = cbl.testing.PlanarPlant(scene="front")
from cbl.lang.checked import PotentialDef
p = cbl.control.Primitive(PotentialDef("reach", "x", "theta", "quadratic"), "x_sat", "arm", plant)
cbl.control.Composite([p]).tick(plant)
bad = [m for m in sys.modules if m.split(".")[0] in ("mujoco", "rerun") and sys.modules[m] is not None]
print("loaded:", bad)
sys.exit(1 if bad else 0)
"""


def test_control_and_testing_import_without_mujoco_or_rerun():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
