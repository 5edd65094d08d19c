"""Test doubles shipped with CBL: small plants that implement the Plant protocol exactly.

``PlanarPlant``: a kinematic planar arm, hand and pan/tilt camera (robots/planar).
``MapPlant``: sensors and quantities given as functions of the motor vector, for property tests.
"""

from cbl.testing.mapplant import Map, MapPlant, make_robot
from cbl.testing.planar import PLANAR_DIR, PlanarPlant, load_planar

__all__ = ["Map", "MapPlant", "PLANAR_DIR", "PlanarPlant", "load_planar", "make_robot"]
