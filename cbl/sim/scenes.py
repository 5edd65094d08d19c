"""Scenes: draw an object presentation from a scene's ranges, and put it into the world.

A :class:`Presentation` is plain data in the robot frame: which object, its radius, where it
starts and how it moves. A held object rides its holder (a mocap body, the experimenter's
stick) at the drawn velocity until |y| reaches the holder's ``stop_y`` on the side it moves
toward, then stays there; a free object is set down resting on its surface, with its backstop
(if it has one: a rail the experimenter put down) touching its far side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import mujoco
import numpy as np

from cbl.errors import CblRuntimeError
from cbl.robot import SceneDef
from cbl.sim.objects import ObjectBinding


@dataclass(frozen=True)
class Presentation:
    scene: str
    object: str
    radius: float
    position: tuple[float, float, float]  # start, robot frame
    velocity: tuple[float, float, float]
    stop_time: float  # when a moving holder stops (inf: never; 0: still)


def draw(scene: SceneDef, objects: Mapping[str, ObjectBinding],
         rng: np.random.Generator) -> Presentation:
    """Radius, position and velocity uniformly from the scene's ranges; the object by radius."""
    r = float(rng.uniform(scene.radius.low[0], scene.radius.high[0]))
    p = rng.uniform(scene.position.low, scene.position.high)
    v = rng.uniform(scene.velocity.low, scene.velocity.high)
    ob = _object_for(scene.name, r, objects)
    if ob.rest_z is not None:
        p[2] = ob.rest_z + r
    return Presentation(scene.name, ob.name, r, tuple(map(float, p)), tuple(map(float, v)),
                        _stop_time(ob, p, v))


def _object_for(scene: str, r: float, objects: Mapping[str, ObjectBinding]) -> ObjectBinding:
    for ob in objects.values():
        if ob.radius[0] <= r <= ob.radius[1]:
            return ob
    raise CblRuntimeError(f"scene '{scene}': no object of radius {r:.3f} m in the robot's "
                          f"mujoco.objects ({', '.join(objects)})")


def _stop_time(ob: ObjectBinding, p: np.ndarray, v: np.ndarray) -> float:
    if not np.any(v):
        return 0.0
    if ob.stop_y is None or abs(v[1]) < 1e-12:
        return math.inf
    target = math.copysign(ob.stop_y, v[1])
    return max(0.0, (target - p[1]) / v[1])


def position_at(pres: Presentation, t: float) -> np.ndarray:
    """Where the holder of a held presentation is at episode time ``t`` (robot frame)."""
    s = min(t, pres.stop_time)
    return np.asarray(pres.position) + s * np.asarray(pres.velocity)


def set_radius(m: mujoco.MjModel, ob: ObjectBinding, r: float) -> None:
    """Resize a sphere in place: its size, its bounds for collision, its inertia."""
    m.geom_size[ob.geom, 0] = r
    m.geom_rbound[ob.geom] = r
    m.geom_aabb[ob.geom] = (0.0, 0.0, 0.0, r, r, r)
    m.body_inertia[ob.body] = 0.4 * ob.mass * r * r


def place(m: mujoco.MjModel, d: mujoco.MjData, objects: Mapping[str, ObjectBinding],
          pres: Presentation | None, signs: np.ndarray) -> None:
    """Park every object, then put the presented one (and its stand and backstop) at its start.
    Call after resetting to the home keyframe, which parks the stands and backstops."""
    for ob in objects.values():
        _put(m, d, ob, ob.park, np.zeros(3))
    if pres is None:
        return
    ob = objects[pres.object]
    set_radius(m, ob, pres.radius)
    p = signs * np.asarray(pres.position)
    v = signs * np.asarray(pres.velocity)
    _put(m, d, ob, p, v)
    if ob.rest_mocap >= 0:
        d.mocap_pos[ob.rest_mocap, :2] = p[:2]
    if ob.backstop >= 0:
        d.mocap_pos[ob.backstop] = (p[0] + pres.radius + ob.backstop_gap, p[1], p[2])


def _put(m: mujoco.MjModel, d: mujoco.MjData, ob: ObjectBinding, p: np.ndarray,
         v: np.ndarray) -> None:
    d.qpos[ob.qadr:ob.qadr + 3] = p
    d.qpos[ob.qadr + 3:ob.qadr + 7] = (1.0, 0.0, 0.0, 0.0)
    d.qvel[ob.dofadr:ob.dofadr + 6] = (*v, 0.0, 0.0, 0.0)
    if ob.holder >= 0:
        d.mocap_pos[ob.holder] = p
        d.mocap_quat[ob.holder] = (1.0, 0.0, 0.0, 0.0)
