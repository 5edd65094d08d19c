"""The kinematic Dexter: a light plant with Dexter's resources for fast experiments.

Same robot description (robots/dexter/robot.toml), same programs as the MuJoCo plant, no physics
engine: kinematic arms with analytic Jacobians, spring fingertips, a held or rolling ball, a
pinhole stereo head. What it models and what it does not: docs/kinematic.md. Pure numpy (and
plain floats); it never imports mujoco or rerun.
"""

from cbl.kinematic.model import DexterModel, model_with
from cbl.kinematic.plant import KinematicPlant, load

__all__ = ["DexterModel", "KinematicPlant", "load", "model_with"]
