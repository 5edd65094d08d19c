"""A robot description's names resolved to MuJoCo ids, once, at load time.

The ``mujoco`` tables of ``robot.toml`` say what each effector, sensor and object is in the
MJCF model; :func:`bind` checks every name against the model and returns plain arrays of ids
and addresses, so the control tick never looks a name up. A missing name is one
CblResourceError naming ``robot.toml``, the key and the nearest names in the model.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Mapping

import mujoco
import numpy as np

from cbl.errors import did_you_mean
from cbl.robot import Robot
from cbl.tables import Tables
from cbl.sim.frame import frame_signs
from cbl.sim.objects import ObjectBinding, bind_objects

OBJ = mujoco.mjtObj


@dataclass(frozen=True)
class Motors:
    """The motor vector: one entry per commanded joint, in description order."""

    joints: tuple[str, ...]
    qadr: np.ndarray  # qpos address of each motor joint
    dofadr: np.ndarray  # dof address (Jacobian column) of each motor joint
    lower: np.ndarray
    upper: np.ndarray
    band: np.ndarray  # following error: how far a command may lead the measured joint (rad)
    speed: np.ndarray  # the joints' speed limits (rad/s)
    servo: np.ndarray  # actuator ids of every position servo the plant drives
    servo_motor: np.ndarray  # the motor each of those servos follows


@dataclass(frozen=True)
class EffectorBinding:
    name: str
    motors: np.ndarray  # ascending indices into the motor vector
    sites: tuple[int, ...]  # control points, stacked in this order as the x quantity
    # the pre-shape: motors (indices into the motor vector) commanded to these angles while a
    # controller drives this whole effector (a two-handed reach opens both hands); cbl.sim.plant
    preshape: tuple[np.ndarray, np.ndarray] | None = None


@dataclass(frozen=True)
class TouchBinding:
    """Fingertip normal forces: touch sensor addresses and the stiffness model of closing."""

    name: str
    adr: np.ndarray  # sensordata address of each fingertip's touch sensor
    motor: np.ndarray  # the motor (flexion joint) that presses each fingertip
    gain: np.ndarray  # d force / d commanded flexion (N/rad): servo kp / lever to the pad
    # control ticks without contact after which opened fingers go back home (0: never);
    # cbl.sim.regrasp
    regrasp_after: int = 0


@dataclass(frozen=True)
class Camera:
    id: int
    body: int
    width: int
    height: int
    f: float  # focal length in pixels


@dataclass(frozen=True)
class Vision:
    cameras: tuple[Camera, Camera]  # the stereo pair, left first
    occlusion: bool
    pixel_noise: float
    frame_hz: float  # the cameras' frame rate: a percept is of the latest frame
    sample_s: float
    velocity_window_s: float
    nominal_depth: float
    moved_by: np.ndarray  # motors on the cameras' kinematic chain


@dataclass(frozen=True)
class Binding:
    home: int  # keyframe id
    signs: np.ndarray  # robot frame = signs * world frame
    contact_n: float
    still_speed: float
    large_volume: float
    motors: Motors
    effectors: Mapping[str, EffectorBinding]
    sources: Mapping[str, str]  # sensor -> stereo | image | touch | joints
    touch: Mapping[str, TouchBinding]
    image_camera: Mapping[str, int]  # image sensor -> index into vision.cameras
    joint_sensor: Mapping[str, str]  # joints sensor -> its effector
    vision: Vision
    objects: Mapping[str, ObjectBinding]


def bind(robot: Robot, model: mujoco.MjModel) -> Binding:
    """Resolve every ``mujoco`` name of ``robot`` in ``model``."""
    return Binder(robot, model).binding()


class Binder:
    """Reads one description's ``mujoco`` tables against one model."""

    def __init__(self, robot: Robot, model: mujoco.MjModel):
        self.robot, self.m = robot, model
        self.t = Tables(robot.path / "robot.toml")
        self.top = self.t.table(robot.plant, "mujoco", "mujoco")

    def id(self, kind: int, name: str, key: str) -> int:
        """The id of ``name`` in the model, or an error naming ``key`` and the nearest names."""
        i = mujoco.mj_name2id(self.m, kind, name)
        if i < 0:
            known = [mujoco.mj_id2name(self.m, kind, j) or "" for j in range(_count(self.m, kind))]
            what = {OBJ.mjOBJ_JOINT: "joint", OBJ.mjOBJ_SITE: "site", OBJ.mjOBJ_BODY: "body",
                    OBJ.mjOBJ_GEOM: "geom", OBJ.mjOBJ_CAMERA: "camera", OBJ.mjOBJ_SENSOR: "sensor",
                    OBJ.mjOBJ_KEY: "keyframe"}[kind]
            raise self.t.fail(key, f"no {what} '{name}' in {self.top.get('model')}"
                                   f"{did_you_mean(name, [k for k in known if k])}")
        return i

    def binding(self) -> Binding:
        t, top = self.t, self.top
        motors, effectors = self.effectors()
        sources, touch, image, joints = self.sensors(motors, effectors)
        ctx = t.table(top, "context", "mujoco.context", required=False)
        return Binding(
            home=self.id(OBJ.mjOBJ_KEY, t.string(top, "home", "mujoco.home", "home"), "mujoco.home"),
            signs=frame_signs(t.string(top, "frame", "mujoco.frame", "world"),
                              f"{t.file}: key 'mujoco.frame'"),
            contact_n=t.number(top, "contact_n", "mujoco.contact_n", 0.02, positive=True),
            still_speed=t.number(ctx, "still_speed", "mujoco.context.still_speed", 0.05, True),
            large_volume=t.number(ctx, "large_volume", "mujoco.context.large_volume", 0.002, True),
            motors=motors, effectors=effectors, sources=sources, touch=touch,
            image_camera=image, joint_sensor=joints,
            vision=self.vision(motors), objects=bind_objects(self),
        )

    # --- effectors and the motor vector ---------------------------------------------------

    def effectors(self) -> tuple[Motors, dict[str, EffectorBinding]]:
        m, t = self.m, self.t
        names: list[str] = []
        band: list[float] = []
        speed: list[float] = []
        also: dict[int, list[int]] = {}
        own: dict[str, tuple[list[int], list[int]]] = {}
        for e, d in self.robot.effectors.items():
            mj = t.table(d.plant, "mujoco", f"effectors.{e}.mujoco")
            if "of" in mj:
                continue
            key = f"effectors.{e}.mujoco"
            js = t.strings(mj, "joints", f"{key}.joints")
            fe = t.number(mj, "following_error", f"{key}.following_error", 0.1, positive=True)
            sp = t.number(mj, "speed", f"{key}.speed", 2.0, positive=True)
            first = len(names)
            for j in js:
                self.id(OBJ.mjOBJ_JOINT, j, f"{key}.joints")
                if j in names:
                    raise t.fail(f"{key}.joints", f"joint '{j}' already belongs to another effector")
                names.append(j)
                band.append(fe)
                speed.append(sp)
            for j, followers in t.table(mj, "also", f"{key}.also", required=False).items():
                if j not in js:
                    raise t.fail(f"{key}.also", f"'{j}' is not one of this effector's joints")
                if not isinstance(followers, list):
                    raise t.fail(f"{key}.also.{j}", "must be a list of joint names")
                also[names.index(j)] = [self.id(OBJ.mjOBJ_JOINT, x, f"{key}.also.{j}")
                                        for x in followers]
            sites = [self.id(OBJ.mjOBJ_SITE, mj["site"], f"{key}.site")] if "site" in mj else []
            own[e] = (list(range(first, len(names))), sites)
        jid = np.array([m.joint(j).id for j in names], dtype=np.intp)
        if np.any(m.jnt_type[jid] != mujoco.mjtJoint.mjJNT_HINGE):
            bad = names[int(np.flatnonzero(m.jnt_type[jid] != mujoco.mjtJoint.mjJNT_HINGE)[0])]
            raise t.fail("effectors", f"joint '{bad}' is not a hinge")
        if not np.all(m.jnt_limited[jid]):
            bad = names[int(np.flatnonzero(m.jnt_limited[jid] == 0)[0])]
            raise t.fail("effectors", f"joint '{bad}' has no range")
        servo, servo_motor = self.servos(names, jid, also)
        motors = Motors(tuple(names), m.jnt_qposadr[jid].copy(), m.jnt_dofadr[jid].copy(),
                        m.jnt_range[jid, 0].copy(), m.jnt_range[jid, 1].copy(), np.array(band),
                        np.array(speed), servo, servo_motor)
        out = {e: EffectorBinding(e, np.array(ix, dtype=np.intp), tuple(s))
               for e, (ix, s) in own.items()}
        for e, d in self.robot.effectors.items():
            if e not in out:
                out[e] = self.union(e, out)
        for e, d in self.robot.effectors.items():
            shape = self.preshape(e, t.table(d.plant, "mujoco", f"effectors.{e}.mujoco"), motors)
            if shape is not None:
                out[e] = replace(out[e], preshape=shape)
        return motors, {e: out[e] for e in self.robot.effectors}

    def preshape(self, e: str, mj: Mapping[str, Any],
                 motors: Motors) -> tuple[np.ndarray, np.ndarray] | None:
        """``preshape = { joint = angle, ... }``: motor joints (of any effector) and the angles
        they are commanded to while ``e`` is driven."""
        key = f"effectors.{e}.mujoco.preshape"
        table = self.t.table(mj, "preshape", key, required=False)
        if not table:
            return None
        ix, val = [], []
        for j, v in table.items():
            if j not in motors.joints:
                raise self.t.fail(key, f"'{j}' is not a motor joint{did_you_mean(j, list(motors.joints))}")
            k = motors.joints.index(j)
            a = self.t.number(table, j, f"{key}.{j}")
            if not motors.lower[k] <= a <= motors.upper[k]:
                raise self.t.fail(f"{key}.{j}", f"{a:g} is outside the joint's range "
                                                f"{motors.lower[k]:g}..{motors.upper[k]:g}")
            ix.append(k)
            val.append(a)
        return np.array(ix, dtype=np.intp), np.array(val)

    def servos(self, names: list[str], jid: np.ndarray,
               also: dict[int, list[int]]) -> tuple[np.ndarray, np.ndarray]:
        """Every motor joint (and each of its ``also`` followers) has one position servo."""
        m = self.m
        by_joint: dict[int, list[int]] = {}
        for a in range(m.nu):
            if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT:
                by_joint.setdefault(int(m.actuator_trnid[a, 0]), []).append(a)
        servo, follows = [], []
        for k, j in enumerate(jid):
            for target in [int(j), *also.get(k, [])]:
                acts = by_joint.get(target, [])
                if len(acts) != 1 or not _is_position(m, acts[0]):
                    raise self.t.fail("effectors", f"joint '{m.joint(target).name}' needs exactly "
                                                   "one position servo in the model")
                servo.append(acts[0])
                follows.append(k)
        return np.array(servo, dtype=np.intp), np.array(follows, dtype=np.intp)

    def union(self, e: str, done: dict[str, EffectorBinding]) -> EffectorBinding:
        key = f"effectors.{e}.mujoco.of"
        mj = self.t.table(self.robot.effectors[e].plant, "mujoco", f"effectors.{e}.mujoco")
        parts = self.t.strings(mj, "of", key)
        for p in parts:
            if p not in done:
                raise self.t.fail(key, f"'{p}' is not an effector with joints"
                                       f"{did_you_mean(p, list(done))}")
        ix = np.concatenate([done[p].motors for p in parts])
        if len(set(ix.tolist())) != ix.size or np.any(np.diff(ix) <= 0):
            raise self.t.fail(key, "the parts must be disjoint and in motor order")
        return EffectorBinding(e, ix, tuple(s for p in parts for s in done[p].sites))

    # --- sensors --------------------------------------------------------------------------

    def sensors(self, motors: Motors, effectors: Mapping[str, EffectorBinding]):
        t = self.t
        sources: dict[str, str] = {}
        touch: dict[str, TouchBinding] = {}
        image: dict[str, int] = {}
        joints: dict[str, str] = {}
        cams = self.camera_names()
        stacked = []
        for s, d in self.robot.sensors.items():
            key = f"sensors.{s}.mujoco"
            mj = t.table(d.plant, "mujoco", key)
            if "of" in mj:
                stacked.append((s, t.strings(mj, "of", f"{key}.of")))
                continue
            src = t.string(mj, "source", f"{key}.source")
            if src == "touch":
                touch[s] = self.touch(s, mj, key, motors)
            elif src == "image":
                cam = t.string(mj, "camera", f"{key}.camera")
                if cam not in cams:
                    raise t.fail(f"{key}.camera", f"'{cam}' is not one of mujoco.vision.cameras")
                image[s] = cams.index(cam)
            elif src == "joints":
                e = t.string(mj, "effector", f"{key}.effector")
                if e not in effectors:
                    raise t.fail(f"{key}.effector", f"unknown effector '{e}'")
                joints[s] = e
            elif src != "stereo":
                raise t.fail(f"{key}.source", f"'{src}': sources are stereo, image, touch, joints")
            sources[s] = src
        for s, parts in stacked:
            if not all(p in touch for p in parts):
                raise t.fail(f"sensors.{s}.mujoco.of", "only touch sensors can be stacked")
            ps = [touch[p] for p in parts]
            touch[s] = TouchBinding(s, *(np.concatenate([getattr(p, f) for p in ps])
                                         for f in ("adr", "motor", "gain")))
            sources[s] = "touch"
        return sources, touch, image, joints

    def touch(self, s: str, mj: Mapping[str, Any], key: str, motors: Motors) -> TouchBinding:
        m, t = self.m, self.t
        names = t.strings(mj, "sensors", f"{key}.sensors")
        flex = t.strings(mj, "joints", f"{key}.joints", n=len(names))
        adr, motor, gain = [], [], []
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)
        for sn, jn in zip(names, flex):
            sid = self.id(OBJ.mjOBJ_SENSOR, sn, f"{key}.sensors")
            if m.sensor_type[sid] != mujoco.mjtSensor.mjSENS_TOUCH:
                raise t.fail(f"{key}.sensors", f"sensor '{sn}' is not a touch sensor")
            if jn not in motors.joints:
                raise t.fail(f"{key}.joints", f"'{jn}' is not a motor joint of any effector")
            k = motors.joints.index(jn)
            j = m.joint(jn).id
            act = motors.servo[list(motors.servo_motor).index(k)]
            lever = _lever(d.site_xpos[m.sensor_objid[sid]], d.xanchor[j], d.xaxis[j])
            adr.append(m.sensor_adr[sid])
            motor.append(k)
            gain.append(float(m.actuator_gainprm[act, 0]) / lever)
        after = t.number(mj, "regrasp_after", f"{key}.regrasp_after", 0, minimum=0)
        if not after.is_integer():
            raise t.fail(f"{key}.regrasp_after", f"must be a whole number of control ticks, not {after:g}")
        return TouchBinding(s, np.array(adr, dtype=np.intp), np.array(motor, dtype=np.intp),
                            np.array(gain), int(after))

    # --- vision ---------------------------------------------------------------------------

    def camera_names(self) -> list[str]:
        v = self.t.table(self.top, "vision", "mujoco.vision")
        return self.t.strings(v, "cameras", "mujoco.vision.cameras", n=2)

    def vision(self, motors: Motors) -> Vision:
        m, t = self.m, self.t
        v = t.table(self.top, "vision", "mujoco.vision")
        cams = []
        for c in self.camera_names():
            i = self.id(OBJ.mjOBJ_CAMERA, c, "mujoco.vision.cameras")
            w, h = (int(x) for x in m.cam_resolution[i])
            f = 0.5 * h / np.tan(np.deg2rad(m.cam_fovy[i]) / 2)
            cams.append(Camera(i, int(m.cam_bodyid[i]), w, h, float(f)))
        chain = _ancestors(m, cams[0].body)
        moved = [k for k, j in enumerate(motors.joints) if m.jnt_bodyid[m.joint(j).id] in chain]
        return Vision(
            (cams[0], cams[1]),
            t.flag(v, "occlusion", "mujoco.vision.occlusion", True),
            t.number(v, "pixel_noise", "mujoco.vision.pixel_noise", 0.0, minimum=0.0),
            t.number(v, "frame_hz", "mujoco.vision.frame_hz", 30.0, positive=True),
            t.number(v, "sample_s", "mujoco.vision.sample_s", 0.05, positive=True),
            t.number(v, "velocity_window_s", "mujoco.vision.velocity_window_s", 0.25, True),
            t.number(v, "nominal_depth", "mujoco.vision.nominal_depth", 0.8, positive=True),
            np.array(moved, dtype=np.intp),
        )

def _is_position(m: mujoco.MjModel, a: int) -> bool:
    """gain kp, bias -kp q (- kv qdot): MuJoCo's position actuator."""
    return (m.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_AFFINE
            and m.actuator_biasprm[a, 1] == -m.actuator_gainprm[a, 0] != 0)


def _count(m: mujoco.MjModel, kind: int) -> int:
    return {OBJ.mjOBJ_JOINT: m.njnt, OBJ.mjOBJ_SITE: m.nsite, OBJ.mjOBJ_BODY: m.nbody,
            OBJ.mjOBJ_GEOM: m.ngeom, OBJ.mjOBJ_CAMERA: m.ncam, OBJ.mjOBJ_SENSOR: m.nsensor,
            OBJ.mjOBJ_KEY: m.nkey}[kind]


def _ancestors(m: mujoco.MjModel, body: int) -> set[int]:
    out = set()
    while body > 0:
        out.add(body)
        body = int(m.body_parentid[body])
    return out


def _lever(p: np.ndarray, anchor: np.ndarray, axis: np.ndarray) -> float:
    """Distance from point ``p`` to the joint axis through ``anchor``."""
    r = p - anchor
    return float(np.linalg.norm(r - axis * (r @ axis)))
