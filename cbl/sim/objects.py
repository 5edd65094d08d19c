"""The saturated targets of a description (``[mujoco.objects]``): bodies, holders, stands.

Each object is a free ball with one sphere geom. ``holder``: a mocap body that carries it (the
experimenter's stick, a soft weld in the model); ``stop_y``: where a moving holder stops;
``rest_on``: the box or cylinder it rests on (a mocap stand is set down under it);
``backstop``: a mocap box set down against its far side; ``park``: where it waits while
another object is presented; ``radius``: the radii of the scenes it plays; ``lost_below``: a
world height under which its centre is out of play (it fell off the table), which ends the
episode.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Mapping

import mujoco
import numpy as np

if TYPE_CHECKING:
    from cbl.sim.binding import Binder

OBJ = mujoco.mjtObj


@dataclass(frozen=True)
class ObjectBinding:
    """A saturated target and how a scene presents it."""

    name: str
    body: int
    geom: int
    qadr: int  # its free joint's qpos address (7 values)
    dofadr: int  # ... and dof address (6 values)
    holder: int  # mocap index of its holder, or -1 for a free object
    radius: tuple[float, float]
    stop_y: float | None  # a moving holder stops at |y| = stop_y (robot frame)
    rest_z: float | None  # a free object rests with its centre at rest_z + radius
    rest_mocap: int  # mocap index of a movable support (a stand) set down under it, or -1
    park: np.ndarray  # world position while another object is presented
    mass: float
    backstop: int = -1  # mocap index of a stop set down touching the ball's far side, or -1
    backstop_gap: float = 0.0  # from the stop's origin to its face toward the ball (m)
    lost_below: float | None = None  # world z under which its centre is out of play, or None



def bind_objects(b: "Binder") -> dict[str, ObjectBinding]:
    m, t = b.m, b.t
    out = {}
    for name, o in t.table(b.top, "objects", "mujoco.objects").items():
        key = f"mujoco.objects.{name}"
        if not isinstance(o, dict):
            raise t.fail(key, "must be a table")
        body = b.id(OBJ.mjOBJ_BODY, t.string(o, "body", f"{key}.body"), f"{key}.body")
        geom = b.id(OBJ.mjOBJ_GEOM, t.string(o, "geom", f"{key}.geom"), f"{key}.geom")
        if m.body_jntnum[body] != 1 or m.jnt_type[m.body_jntadr[body]] != mujoco.mjtJoint.mjJNT_FREE:
            raise t.fail(f"{key}.body", f"body '{o['body']}' must have one free joint")
        if m.geom_type[geom] != mujoco.mjtGeom.mjGEOM_SPHERE or m.geom_bodyid[geom] != body:
            raise t.fail(f"{key}.geom", f"geom '{o['geom']}' must be a sphere of its body")
        holder = -1
        if "holder" in o:
            hb = b.id(OBJ.mjOBJ_BODY, t.string(o, "holder", f"{key}.holder"), f"{key}.holder")
            holder = int(m.body_mocapid[hb])
            if holder < 0:
                raise t.fail(f"{key}.holder", f"body '{o['holder']}' is not a mocap body")
        rest_z, rest_mocap = _support(b, o, key)
        lo, hi = t.numbers(o, "radius", f"{key}.radius", 2)
        stop, gap = _backstop(b, o, key)
        j = int(m.body_jntadr[body])
        out[name] = ObjectBinding(
            name=name, body=body, geom=geom, qadr=int(m.jnt_qposadr[j]),
            dofadr=int(m.jnt_dofadr[j]), holder=holder, radius=(lo, hi),
            stop_y=t.number(o, "stop_y", f"{key}.stop_y") if "stop_y" in o else None,
            rest_z=rest_z, rest_mocap=rest_mocap,
            park=np.array(t.numbers(o, "park", f"{key}.park", 3)),
            mass=float(m.body_mass[body]), backstop=stop, backstop_gap=gap,
            lost_below=t.number(o, "lost_below", f"{key}.lost_below") if "lost_below" in o else None)
    if not out:
        raise t.fail("mujoco.objects", "names no object")
    for name, scene in b.robot.scenes.items():  # each draw of a scene must be some object
        lo, hi = scene.radius.low[0], scene.radius.high[0]
        if not any(ob.radius[0] <= lo and hi <= ob.radius[1] for ob in out.values()):
            ranges = ", ".join(f"{n} [{ob.radius[0]:g}, {ob.radius[1]:g}]" for n, ob in out.items())
            raise t.fail(f"scenes.{name}.radius", f"[{lo:g}, {hi:g}] m lies in no object's radius "
                         f"range of [mujoco.objects] ({ranges})")
    return out


def _support(b: "Binder", o: Mapping[str, Any], key: str) -> tuple[float | None, int]:
    """The height a free ball rests on (the top of a box or cylinder) and, when that geom
    belongs to a mocap body (a stand), the mocap set down under the ball."""
    if "rest_on" not in o:
        return None, -1
    m = b.m
    g = b.id(OBJ.mjOBJ_GEOM, b.t.string(o, "rest_on", f"{key}.rest_on"), f"{key}.rest_on")
    half = {int(mujoco.mjtGeom.mjGEOM_BOX): 2, int(mujoco.mjtGeom.mjGEOM_CYLINDER): 1}.get(int(m.geom_type[g]))
    if half is None:
        raise b.t.fail(f"{key}.rest_on", f"geom '{o['rest_on']}' must be a box or a cylinder")
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    top = float(d.geom_xpos[g, 2] + m.geom_size[g, half])
    return top, int(m.body_mocapid[m.geom_bodyid[g]])

def _backstop(b: "Binder", o: Mapping[str, Any], key: str) -> tuple[int, float]:
    """A mocap body with one box, set down against the far side (+x) of a free ball."""
    if "backstop" not in o:
        return -1, 0.0
    m = b.m
    name = b.t.string(o, "backstop", f"{key}.backstop")
    b = b.id(OBJ.mjOBJ_BODY, name, f"{key}.backstop")
    g = int(m.body_geomadr[b])
    if m.body_mocapid[b] < 0 or m.body_geomnum[b] != 1 or m.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX:
        raise b.t.fail(f"{key}.backstop", f"body '{name}' must be a mocap body with one box")
    return int(m.body_mocapid[b]), float(m.geom_size[g, 0])
