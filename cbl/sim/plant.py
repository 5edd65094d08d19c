"""The MuJoCo plant: Dexter (or any robot with ``mujoco`` bindings) behind the Plant protocol.

Physics runs at ``physics_hz``, control at ``control_hz``; each :meth:`step` commits the tick's
motor commands to the position servos and runs the physics substeps. Signals come from the
robot's own senses: stereo vision of the saturated target (``cbl.sim.vision``) from camera
frames at ``mujoco.vision.frame_hz`` (30 Hz: between frames a percept is the last frame's),
fingertip touch sensors and joint encoders every tick. Everything is in the description's
robot frame. Names were resolved once at load (``cbl.sim.binding``); the tick does no named
lookups. Each signal, image
Jacobian and x quantity is computed at most once per control tick (controllers, predicates and
observers ask for the same ones): code that moves the data itself between ticks calls
:meth:`refresh` to have them read again, a camera frame included.
"""

from __future__ import annotations

import math
from typing import Mapping

import mujoco
import numpy as np

from cbl.errors import CblPlantError, CblRuntimeError, did_you_mean
from cbl.robot import Robot
from cbl.sim import camera as cam
from cbl.sim.binding import Binding, bind
from cbl.tables import Tables
from cbl.sim.health import Health
from cbl.sim.model import load_model
from cbl.plants import DEFAULT_RATES
from cbl.sim.motors import Commands
from cbl.sim.objectmodel import ObjectModel
from cbl.sim.regrasp import Regrasp
from cbl.sim.scenes import Presentation, draw, place, position_at
from cbl.sim.vision import Blob, Percept, Stereo


PHYSICS_HZ = DEFAULT_RATES["mujoco"]["physics_hz"]  # MuJoCo's default rate here (500 Hz)
CONTROL_HZ = DEFAULT_RATES["mujoco"]["control_hz"]  # the control ticks' rate (100 Hz)
_NO_SENSORS = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


class MujocoPlant:
    """A robot simulated in MuJoCo. ``model``/``data`` are MuJoCo's, for observers to read."""

    def __init__(self, robot: Robot, *, physics_hz: float = PHYSICS_HZ, control_hz: float = CONTROL_HZ,
                 seed: int = 0, render: bool = False):
        self.robot = robot
        t = Tables(robot.path / "robot.toml")
        top = t.table(robot.plant, "mujoco", "mujoco")
        self.model = load_model(robot.path / t.string(top, "model", "mujoco.model"))
        self.b: Binding = bind(robot, self.model)
        self.substeps = substeps(physics_hz, control_hz)
        self.model.opt.timestep = 1.0 / physics_hz
        self._opt = self.model.opt
        self.data = mujoco.MjData(self.model)
        self.n_motor = len(self.b.motors.joints)
        self.control_dt = self.substeps / physics_hz
        self.seed = seed
        self.commands = Commands(self.b.motors, self.control_dt, self.data)
        self.health = Health(self.data)
        v = self.b.vision
        self.object_model = ObjectModel(v.sample_s, v.velocity_window_s, self.b.still_speed,
                                        self.b.large_volume)
        self.presentation: Presentation | None = None
        self._eyes = None
        if render:
            from cbl.sim.render import Eyes

            self._eyes = Eyes(self.model, v)
        self.stereo = Stereo(self.model, self.data, v)
        self._prepare_buffers()
        self.reset(None, seed)

    # --- the protocol -----------------------------------------------------------------------

    @property
    def time(self) -> float:
        return float(self.data.time)

    def motor_indices(self, effector: str) -> np.ndarray:
        return self._effector(effector).motors

    def motor_limits(self, effector: str) -> tuple[np.ndarray, np.ndarray]:
        ix = self._effector(effector).motors
        return self.b.motors.lower[ix], self.b.motors.upper[ix]

    def signal(self, sensor: str) -> np.ndarray | None:
        memo = self._signals.get(sensor)  # controllers, predicates and observers ask again
        if memo is None:
            memo = self._signals[sensor] = [-1, None]  # [tick, value], updated in place
        elif memo[0] == self._tick:
            return memo[1]
        value = memo[1] = self._read(sensor)
        memo[0] = self._tick
        return value

    def _read(self, sensor: str) -> np.ndarray | None:
        src = self.b.sources.get(sensor) or self._source(sensor)
        if src == "touch":
            adr, out = self._touch_read[sensor]
            self._sensordata.take(adr, out=out)
            return out if _any_at_least(out.tolist(), self.b.contact_n) else None
        if src == "joints":
            adr, out = self._joint_read[sensor]
            return self._qpos.take(adr, out=out)
        p = self.percept()
        if src == "stereo":
            if p.x is None:
                return None
            out = self._view_buf[sensor]
            if self._view_frame.get(sensor) != self._frame:  # a new frame: into the robot frame
                np.multiply(self.b.signs, p.x, out=out)
                self._view_frame[sensor] = self._frame
            return out
        blob = (p.left, p.right)[self.b.image_camera[sensor]]
        if blob is None:
            return None
        out = self._view_buf[sensor]
        out[0], out[1] = blob.u, blob.v
        return out

    def signal_jacobian(self, sensor: str, effector: str) -> np.ndarray | None:
        fixed = self._constant_jac.get(sensor)  # touch, joints, stereo: asked for every tick
        if fixed is not None and effector in fixed:
            return fixed[effector]
        memo = self._image_jac.get((sensor, effector))
        if memo is None:  # a pair first asked for: its names are checked once
            self._source(sensor)  # (an unknown sensor or effector is named in the error)
            self._effector(effector)
        if memo is None or memo[0] != self._tick:
            memo = self._image_jac[(sensor, effector)] = (
                self._tick, self._image_jacobian(sensor, effector))
        return memo[1]

    def quantity(self, effector: str, type_: str) -> tuple[np.ndarray, np.ndarray] | None:
        eb = self.b.effectors.get(effector) or self._effector(effector)
        if type_ == "theta":
            adr, q = self._theta_read[effector]
            return self._qpos.take(adr, out=q), self._eye[effector]
        if type_ != "x" or not eb.sites:
            return None
        x, J = self._x_quantity[effector]
        if self._x_stamp.get(effector) != self._tick:
            m, d, jacp = self.model, self.data, self._jacp_flat
            for site, block, at, signs, xpos, xblock in self._x_sites[effector]:
                mujoco.mj_jacSite(m, d, self._jacp, None, site)
                jacp.take(at, out=block)  # the effector's columns, flat (an axis take costs more)
                np.multiply(block, signs, out=block)
                np.multiply(self.b.signs, xpos, out=xblock)
            self._x_stamp[effector] = self._tick
        return x, J

    def named_reference(self, name: str, sensor: str) -> np.ndarray | None:
        if name == "center" and self._source(sensor) == "image":
            center = self._centers.get(sensor)  # (asked for every tick track runs)
            if center is None:
                c = self.b.vision.cameras[self.b.image_camera[sensor]]
                center = self._centers[sensor] = np.array([0.5 * c.width, 0.5 * c.height])
                center.setflags(write=False)
            return center
        return None

    def apply(self, indices: np.ndarray, dq: np.ndarray) -> None:
        if self._preshapes and indices is not self._preshaped:  # (the same motors again: no change)
            self._preshape(indices)
            self._preshaped = indices
        self.commands.add(indices, dq)

    def step(self) -> None:
        m, d = self.model, self.data
        self.commands.commit(d)
        pres = self.presentation
        if pres is not None and pres.stop_time > 0.0:
            ob = self.b.objects[pres.object]
            if ob.holder >= 0:
                t_end = d.time + self.control_dt
                d.mocap_pos[ob.holder] = self.b.signs * position_at(pres, t_end)
        self.physics()
        mujoco.mj_kinematics(m, d)  # the poses of the state the substeps ended in
        mujoco.mj_comPos(m, d)  # (the Jacobians need it; camera poses are set per frame)
        self._tick += 1
        for grasp, shapes in self._regrasps:  # (the reading is this tick's, kept for the controllers)
            grasp.tick(self.signal(grasp.sensor) is not None, self.commands, shapes)
        self._checked = self._tick
        lost = self._lost
        if lost is not None and self._qpos.item(lost[1]) < lost[2] and self.health.reason is None:
            self.health.fail(f"the {lost[0]} fell out of play (its centre "
                             f"below z = {lost[2]:g} m) at t={d.time:.3f} s")
            self._fell = True
        if self.health.check(d) is None:
            p = self.percept()  # (a new frame when one is due: the object model sees it)
            if self._remembered != self._frame and self.object_model.due(self._frame_time):
                self._remember(p)

    def physics(self) -> None:
        """One control tick's substeps of MuJoCo alone. The sensors are read after the last
        substep only, so the others skip them (the same states and readings)."""
        m, d = self.model, self.data
        if self.substeps > 1:
            opt = self._opt
            flags = opt.disableflags
            opt.disableflags = flags | _NO_SENSORS
            mujoco.mj_step(m, d, self.substeps - 1)
            opt.disableflags = flags
        mujoco.mj_step(m, d)

    def refresh(self) -> None:
        """The data was moved by hand (a test, a probe): every sense reads it anew, and the
        cameras take a frame of it now."""
        self._tick += 1
        self._next_frame = -math.inf

    def context(self) -> Mapping[str, np.ndarray | str | None]:
        """The object model's features, with the latest frame's percept in it (recorded once
        however often the context is read: a program with features in its state reads it every
        tick, and the velocity fit must not see one frame many times)."""
        p = self.percept()
        if self._remembered != self._frame and p.x is not None:
            self._remember(p)
        return self.object_model.features()

    def reset(self, scene: str | None, seed: int) -> None:
        m, d = self.model, self.data
        mujoco.mj_resetDataKeyframe(m, d, self.b.home)
        pres = None
        if scene is not None:
            if scene not in self.robot.scenes:
                raise CblRuntimeError(f"robot '{self.robot.name}' has no scene '{scene}'"
                                      f"{did_you_mean(scene, list(self.robot.scenes))}")
            pres = draw(self.robot.scenes[scene], self.b.objects, np.random.default_rng(seed))
        self.presentation = pres
        ob = self.b.objects[pres.object] if pres is not None else None
        self._lost = None
        self._fell = False
        if ob is not None and ob.lost_below is not None:
            self._lost = (ob.name, ob.qadr + 2, ob.lost_below)
        place(m, d, self.b.objects, pres, self.b.signs)
        mujoco.mj_forward(m, d)
        self.commands.reset(d)
        for shape in self._preshapes:
            shape.reset(self.commands)
        self._preshaped = None  # the motors pre-shapes last followed
        for grasp, _ in self._regrasps:
            grasp.reset(self.commands)
        self.health.reset()
        self.object_model.reset()
        self._noise = np.random.default_rng([self.seed, seed])
        self._preroll()
        self.refresh()
        self._remember(self.percept())

    def restorable(self) -> bool:
        """Is the problem :meth:`status` reports one an experimenter mends by putting the scene
        back (the object fell out of play), not a failure of the simulation?"""
        return self._fell  # (set only when the fall is the episode's first problem)

    def status(self) -> str | None:
        if self._checked == self._tick:  # checked by this tick's step: only steps warn
            return self.health.reason
        return self.health.check(self.data)

    # --- perception -------------------------------------------------------------------------

    def percept(self) -> Percept:
        """The percept of the presented target in the cameras' latest frame. A frame is taken
        on the first control tick at or after it is due (every 1/frame_hz s of simulated time,
        on the cameras' own clock): between frames the percept is the last frame's."""
        if self._percept_tick == self._tick:
            return self._percept
        self._percept_tick = self._tick
        t = self.data.time
        if t < self._next_frame - 1e-9:
            return self._percept
        due = self._next_frame + self._frame_period
        self._next_frame = due if due > t + 1e-9 else t + self._frame_period
        self._frame += 1
        self._frame_time = t
        self._camlight()
        blobs: tuple[Blob | None, Blob | None] = (None, None)
        stereo = self.stereo
        poses = stereo.poses()
        pres = self.presentation
        if pres is not None:
            if self._eyes is not None:
                blobs = self._eyes.blobs(self.data)
            else:
                blobs = stereo.blobs(self.b.objects[pres.object], self._noise, poses)
        self._percept = stereo.percept(blobs, poses)
        return self._percept

    def _camlight(self) -> None:
        """The cameras' poses for this tick (a frame, an image Jacobian), set once per tick."""
        if self._camlight_tick != self._tick:
            mujoco.mj_camlight(self.model, self.data)
            self._camlight_tick = self._tick

    def _preroll(self) -> None:
        """The robot has watched the scene for a velocity window when the episode begins: the
        object model gets the percepts of the object's last positions (a held ball rode its
        holder at the scene's velocity), so a moving ball's motion is known from the start."""
        pres = self.presentation
        if pres is None:
            return
        m, d, ob = self.model, self.data, self.b.objects[pres.object]
        start = d.qpos[ob.qadr:ob.qadr + 3].copy()
        v = self.b.signs * np.asarray(pres.velocity) if pres.stop_time > 0.0 else np.zeros(3)
        dt = self.b.vision.sample_s
        for k in range(int(round(self.b.vision.velocity_window_s / dt)), 0, -1):
            d.qpos[ob.qadr:ob.qadr + 3] = start - v * (k * dt)
            mujoco.mj_kinematics(m, d)
            self.refresh()
            p = self.percept()
            if p.x is not None:
                self.object_model.record(-k * dt, self.b.signs * p.x, p.radius)
        d.qpos[ob.qadr:ob.qadr + 3] = start
        mujoco.mj_forward(m, d)

    def _preshape(self, indices: np.ndarray) -> None:
        """Pre-shapes follow the effector driven (``indices``: one controller's motors)."""
        for shape in self._preshapes:
            shape.drive(self.commands, indices)

    def _remember(self, p: Percept) -> None:
        """The object model records the latest frame's percept, at the time it was taken."""
        self._remembered = self._frame
        x = None if p.x is None else self.b.signs * p.x
        self.object_model.record(self._frame_time, x, p.radius)

    def _image_jacobian(self, sensor: str, effector: str) -> np.ndarray | None:
        if not self._moves_cameras[effector]:
            return None
        c = self.b.vision.cameras[self.b.image_camera[sensor]]
        p = self.percept()
        blob = (p.left, p.right)[self.b.image_camera[sensor]]
        if blob is None:
            return None
        m, d = self.model, self.data
        self._camlight()
        pos, mat = d.cam_xpos[c.id], d.cam_xmat[c.id].reshape(3, 3)
        target = p.x if p.x is not None else pos + self.b.vision.nominal_depth * np.array(
            cam.ray(c.f, c.width, c.height, d.cam_xmat[c.id], blob.u, blob.v))
        jac6 = self._jac6  # rows 0-2 the angular Jacobian, 3-5 the linear one
        mujoco.mj_jac(m, d, jac6[3:], jac6[:3], pos, c.body)
        cols = self._jac6_cols[effector]
        return cam.image_jacobian_rows(c.f, pos, mat, target) @ jac6.take(self._dofs[effector],
                                                                          axis=1, out=cols)

    # --- set-up -----------------------------------------------------------------------------

    def _effector(self, effector: str):
        eb = self.b.effectors.get(effector)
        if eb is None:
            raise CblRuntimeError(f"robot '{self.robot.name}' has no effector '{effector}'"
                                  f"{did_you_mean(effector, list(self.b.effectors))}")
        return eb

    def _source(self, sensor: str) -> str:
        src = self.b.sources.get(sensor)
        if src is None:
            raise CblRuntimeError(f"robot '{self.robot.name}' has no sensor '{sensor}'"
                                  f"{did_you_mean(sensor, list(self.b.sources))}")
        return src

    def _prepare_buffers(self) -> None:
        nv = self.model.nv
        self._jacp = np.zeros((3, nv))
        self._jac6 = np.zeros((6, nv))  # a camera's [jacr; jacp] (each half C-contiguous)
        self._view_buf = {s: np.zeros(3 if src == "stereo" else 2)  # one per sensor: memoized
                          for s, src in self.b.sources.items() if src in ("stereo", "image")}
        self._touch_read = {s: (tb.adr, np.zeros(tb.adr.size)) for s, tb in self.b.touch.items()}
        qadr = self.b.motors.qadr  # the measured configuration: qpos at these, one take
        self._joint_read = {s: (qadr[self.b.effectors[e].motors],
                                np.zeros(self.b.effectors[e].motors.size))
                            for s, e in self.b.joint_sensor.items()}
        self._theta_read = {e: (qadr[eb.motors], np.zeros(eb.motors.size))
                            for e, eb in self.b.effectors.items()}
        self._eye = {e: np.eye(eb.motors.size) for e, eb in self.b.effectors.items()}
        self._x_quantity = {e: (np.zeros(3 * len(eb.sites)), np.zeros((3 * len(eb.sites),
                                                                         eb.motors.size)))
                            for e, eb in self.b.effectors.items() if eb.sites}
        self._x_stamp: dict[str, int] = {}
        # per site: its Jacobian rows as one flat view, their places in the flat 3 x nv jacp,
        # the frame's signs per entry, its position row and its x rows (made once)
        xpos, self._jacp_flat = self.data.site_xpos, self._jacp.reshape(-1)
        self._x_sites = {}
        for e, (x, J) in self._x_quantity.items():
            eb, n = self.b.effectors[e], J.shape[1]
            at = (np.arange(3)[:, None] * nv + self.b.motors.dofadr[eb.motors]).ravel()
            self._x_sites[e] = [(site, J[3 * i:3 * i + 3].reshape(-1), at,
                                 np.repeat(self.b.signs, n), xpos[site], x[3 * i:3 * i + 3])
                                for i, site in enumerate(eb.sites)]
        self._dofs = {e: self.b.motors.dofadr[eb.motors] for e, eb in self.b.effectors.items()}
        self._jac6_cols = {e: np.zeros((6, d.size)) for e, d in self._dofs.items()}
        self._moves_cameras = {e: bool(np.isin(eb.motors, self.b.vision.moved_by).any())
                               for e, eb in self.b.effectors.items()}
        self._constant_jac = self._constant_jacobians()
        self._preshapes = [Preshape(self.n_motor, eb.motors, *eb.preshape)
                           for eb in self.b.effectors.values() if eb.preshape is not None]
        # each hand's reflex, with the pre-shapes that hold its fingers while they are on
        self._regrasps = [(Regrasp(tb.name, tb.motor, tb.regrasp_after),
                           [sh for sh in self._preshapes if np.isin(tb.motor, sh.ix).any()])
                          for tb in self.b.touch.values() if tb.regrasp_after > 0]
        self._tick = 0
        self._signals: dict[str, list] = {}  # sensor -> [tick, value]
        self._image_jac: dict[tuple[str, str], tuple[int, np.ndarray | None]] = {}
        self._centers: dict[str, np.ndarray] = {}  # the image centre per image sensor (read-only)
        self._view_frame: dict[str, int] = {}  # stereo sensor -> the frame its buffer holds
        d = self.data  # views of MuJoCo's arrays, made once (each attribute access makes one)
        self._sensordata, self._qpos = d.sensordata, d.qpos
        self._percept_tick = -1
        self._frame_period = 1.0 / self.b.vision.frame_hz
        self._next_frame = -math.inf  # when the cameras' next frame is due (simulated s)
        self._frame = 0  # frames taken
        self._frame_time = 0.0  # when the latest was taken
        self._camlight_tick = -1
        self._checked = -1  # the tick whose step checked the health
        # the presented object's name, qpos z address and height under which it is out of play
        self._lost: tuple[str, int, float] | None = None
        self._fell = False
        self._remembered = -1  # the frame whose percept the object model holds
        self._percept = Percept(None, None, None, math.nan)

    def _constant_jacobians(self) -> dict[str, dict[str, np.ndarray | None]]:
        """sensor -> effector -> its Jacobian, for the sensors whose Jacobian is constant: touch
        stiffness and joint sensors (None where the effector moves none of it), stereo (None:
        no motor of the robot moves the target). Built once."""
        out: dict[str, dict[str, np.ndarray | None]] = {
            s: dict.fromkeys(self.b.effectors) for s, src in self.b.sources.items()
            if src in ("touch", "joints", "stereo")}
        for e, eb in self.b.effectors.items():
            col = {int(k): i for i, k in enumerate(eb.motors)}
            for s, tb in self.b.touch.items():
                J = np.zeros((tb.adr.size, eb.motors.size))
                for row, (k, g) in enumerate(zip(tb.motor, tb.gain)):
                    if int(k) in col:
                        J[row, col[int(k)]] = g
                if J.any():
                    out[s][e] = J
            for s, owner in self.b.joint_sensor.items():
                rows = self.b.effectors[owner].motors
                J = np.zeros((rows.size, eb.motors.size))
                for r, k in enumerate(rows):
                    if int(k) in col:
                        J[r, col[int(k)]] = 1.0
                if J.any():
                    out[s][e] = J
        return out


class Preshape:
    """An effector's pre-shape: its motors ``ix`` go to ``q`` when a controller drives all of
    the effector's motors, and back to their home command when one drives only some of them
    (a one-arm reach after a two-armed one gets its hand's home shape back)."""

    def __init__(self, n_motor: int, motors: np.ndarray, ix: np.ndarray, q: np.ndarray):
        self.mask = np.zeros(n_motor, dtype=bool)
        self.mask[motors] = True
        self.n, self.ix, self.q = motors.size, ix, q
        self.home = np.zeros(ix.size)
        self.on = False
        self._hits: dict[int, tuple[np.ndarray, int]] = {}  # id(indices) -> (indices, hit)

    def reset(self, commands: Commands) -> None:
        self.home[:] = commands.q[self.ix]
        self.on = False
        self._hits.clear()

    def drive(self, commands: Commands, indices: np.ndarray) -> None:
        got = self._hits.get(id(indices))  # a controller drives the same array every tick
        if got is None or got[0] is not indices:
            got = self._hits[id(indices)] = (indices, int(np.count_nonzero(self.mask[indices])))
        hit = got[1]
        if hit == self.n and not self.on:
            commands.preset(self.ix, self.q)
            self.on = True
        elif 0 < hit < self.n and self.on:
            commands.preset(self.ix, self.home)
            self.on = False


def _any_at_least(values: list[float], level: float) -> bool:
    """max(values) >= level as numpy says it: False when any value is nan (a nan makes the
    sum nan; the forces are never infinite of both signs)."""
    s = sum(values)
    return s == s and max(values) >= level


MAX_SUBSTEPS = 1000  # physics steps a control tick: a run past this would not end in a day
MAX_CONTROL_HZ = 10_000.0


def substeps(physics_hz: float, control_hz: float) -> int:
    if not (0 < physics_hz < math.inf and 0 < control_hz < math.inf):  # (nan fails too)
        raise CblPlantError("physics_hz and control_hz must be positive and finite")
    if control_hz > MAX_CONTROL_HZ:
        raise CblPlantError(f"control_hz ({control_hz:g}) is at most {MAX_CONTROL_HZ:g}")
    n = physics_hz / control_hz
    if abs(n - round(n)) > 1e-9 or round(n) < 1:
        raise CblPlantError(f"physics_hz ({physics_hz:g}) must be a whole multiple of "
                            f"control_hz ({control_hz:g})")
    if round(n) > MAX_SUBSTEPS:
        raise CblPlantError(f"physics_hz ({physics_hz:g}) is at most {MAX_SUBSTEPS} physics "
                            f"steps a control tick ({MAX_SUBSTEPS * control_hz:g} at "
                            f"{control_hz:g} Hz control)")
    return int(round(n))
