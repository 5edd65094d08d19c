"""The kinematic Dexter: a light plant with Dexter's resources for fast experiments.

Same robot description (robots/dexter/robot.toml), same programs as the MuJoCo plant, no
physics engine. Pure numpy and plain floats; it never imports mujoco or rerun.

Modelled: two 7-DoF WAM-like arms (analytic forward kinematics and control-point Jacobians,
joint limits, joint speed limits, each hand kept on its own side of the midline); three-finger
hands whose fingertip pads are linear springs on the ball (forces, their Jacobians, a contact
threshold); a small ball held on a stick moving at the scene's velocity until its holder stops,
a large ball free on the table that one hand bumps away and two hands squeeze (quasi-static
balance along the squeeze); a pan/tilt head with a pinhole stereo pair (MuJoCo's projection,
analytic image Jacobian, triangulation) and the object model built from the views alone;
optional seeded pixel and force noise.

Not modelled: arm dynamics (inertia, gravity, torques, servo lag), the wrist's orientation
(the palm is taken to face the object), the spread joint's effect, collisions (except the
midline), occlusion, tangential friction and spin of the ball, table edges, rendering.
docs/kinematic.md has the numbers and what was measured.
"""

from cbl.kinematic.model import DexterModel, model_with
from cbl.kinematic.plant import KinematicPlant, load

__all__ = ["DexterModel", "KinematicPlant", "load", "model_with"]
