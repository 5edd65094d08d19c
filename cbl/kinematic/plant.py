"""KinematicPlant: the Plant protocol on the kinematic Dexter (docs/kinematic.md).

Every control tick: the commands of the tick (``apply``) pass the midline, speed and joint
limits (cbl.kinematic.motors) and move the joints; the ball moves (held: constant velocity;
free: pushed by the hands, cbl.kinematic.ball); the cameras take a frame (cbl.kinematic.perception).
Forward kinematics and fingertip contact are computed when first asked for after a change and
then reused for the rest of the tick.
"""

from __future__ import annotations

import math
from typing import Callable, Mapping

import numpy as np

from cbl.errors import CblResourceError, did_you_mean
from cbl.kinematic.arm import ArmKinematics, mirror_limits
from cbl.kinematic.ball import Ball, Push, draw_ball, planar_axis, step_ball
from cbl.kinematic.camera import HeadPose, image_jacobian, ray
from cbl.kinematic.hand import NO_CONTACT, Contact, contact
from cbl.kinematic.model import DexterModel, model_with
from cbl.kinematic.motors import ARM, EFFECTORS, HAND, HEAD, N_MOTOR, SpeedLimit, midline
from cbl.kinematic.perception import Perception
from cbl.robot import Robot

SIDES = ("left", "right")
SENSORS = ("x_sat", "q_sat", "f_hand_left", "f_hand_right", "f_hand_both", "theta_head")
FEATURES = ("position", "velocity", "volume", "locale", "scale", "motion")
NOMINAL_DEPTH = 0.7  # m: depth for the image Jacobian before anything was triangulated


class KinematicPlant:
    """Dexter without physics engine: kinematic arms, spring fingertips, pinhole stereo head.

    ``robot``: a description with Dexter's resources (LANGUAGE.md s.2); its scenes are read
    from it at every ``reset``. ``model``: the numbers (cbl.kinematic.model.DexterModel);
    keyword options change single numbers of the default model (``pixel_noise=0.5``).
    """

    def __init__(self, robot: Robot, model: DexterModel | None = None, **options: float):
        _check_robot(robot)
        self.robot = robot
        self.model = m = model_with(**options) if model is None else model
        if model is not None and options:
            from dataclasses import replace

            self.model = m = replace(model, **options)
        self.n_motor = N_MOTOR
        self.control_dt = float(m.control_dt)
        self._indices = {e: _frozen(np.arange(a, b)) for e, (a, b) in EFFECTORS.items()}
        self.low, self.high, self.rest = _limits(m)
        speeds = np.concatenate([np.full(14, m.arm_speed), np.full(8, m.hand_speed),
                                 np.full(2, m.head_speed)])
        self._speed = SpeedLimit(speeds * self.control_dt)
        self.q = self.rest.copy()
        self._dq = np.zeros(N_MOTOR)
        self._commanded = False
        self._arms = {s: ArmKinematics(m.arm(s)) for s in SIDES}
        self._arm_fresh = {s: False for s in SIDES}
        self._hand = m.hand()
        self._head = m.head()
        self._pose = HeadPose(self._head, *self.rest[HEAD])
        self._perception = Perception(self._head, m.velocity_window, m.held_radius,
                                      m.motion_threshold)
        self._contacts: dict[str, Contact] = {"left": NO_CONTACT, "right": NO_CONTACT}
        self._contacts_fresh = False
        self.ball: Ball | None = None
        self._t = 0.0
        self._status: str | None = None
        self._noise_rng = np.random.default_rng(0)
        self._pixel_noise: np.ndarray | None = None
        self._force_noise: np.ndarray | None = None
        self._buffers()
        self._signals: dict[str, Callable[[], np.ndarray | None]] = {
            "x_sat": self._x_sat, "q_sat": self._q_sat, "theta_head": self._theta_head,
            "f_hand_left": lambda: self._force("left"),
            "f_hand_right": lambda: self._force("right"),
            "f_hand_both": self._force_both,
        }
        self._jacobians = self._jacobian_table()
        self._quantities = self._quantity_table()
        self.reset(None, 0)

    def _buffers(self) -> None:
        self._x_sat_buf = np.zeros(3)
        self._q_sat_buf = np.zeros(2)
        self._center = _frozen(np.array([self._head.width / 2.0, self._head.height / 2.0]))
        self._f = {"left": np.zeros(3), "right": np.zeros(3)}
        self._f_both = np.zeros(6)
        self._head_view = self.q[HEAD]
        self._eye = {e: _frozen(np.eye(b - a)) for e, (a, b) in EFFECTORS.items()}
        self._image_jac = np.zeros((2, 2))
        self._both_x = np.zeros(6)
        self._both_jac = np.zeros((6, 14))
        self._prev_cp = {s: np.zeros(3) for s in SIDES}

    # --- the Plant protocol -----------------------------------------------------------------

    @property
    def time(self) -> float:
        return self._t

    def motor_indices(self, effector: str) -> np.ndarray:
        try:
            return self._indices[effector]
        except KeyError:
            raise _unknown("effector", effector, EFFECTORS) from None

    def motor_limits(self, effector: str) -> tuple[np.ndarray, np.ndarray]:
        a, b = _span(effector)
        return self.low[a:b], self.high[a:b]

    def signal(self, sensor: str) -> np.ndarray | None:
        try:
            get = self._signals[sensor]
        except KeyError:
            raise _unknown("sensor", sensor, SENSORS) from None
        return get()

    def signal_jacobian(self, sensor: str, effector: str) -> np.ndarray | None:
        try:
            get = self._jacobians[sensor, effector]
        except KeyError:
            if sensor not in SENSORS:
                raise _unknown("sensor", sensor, SENSORS) from None
            raise _unknown("effector", effector, EFFECTORS) from None
        return None if get is None else get()

    def quantity(self, effector: str, type_: str) -> tuple[np.ndarray, np.ndarray] | None:
        get = self._quantities.get((effector, type_))
        if get is None:
            _span(effector)  # an unknown effector is an error, a missing quantity is None
            return None
        return get()

    def named_reference(self, name: str, sensor: str) -> np.ndarray | None:
        if name == "center" and sensor == "q_sat":
            return self._center
        return None

    def apply(self, indices: np.ndarray, dq: np.ndarray) -> None:
        self._dq[indices] += dq
        self._commanded = True

    def step(self) -> None:
        if self._commanded:
            self._move()
        if self.ball is not None:
            self._move_ball()
        self._t += self.control_dt
        if self._noise_rng is not None and self.model.force_noise > 0:
            self._force_noise = self._noise_rng.standard_normal(6) * self.model.force_noise
        self._contacts_fresh = False
        self._look()
        if not (math.isfinite(float(self.q.sum())) and self._ball_finite()):
            self._status = "the kinematic state is not finite (a command was NaN or infinite)"

    def context(self) -> Mapping[str, np.ndarray | str]:
        return self._perception.context()

    def reset(self, scene: str | None, seed: int) -> None:
        m = self.model
        self.q[:] = self.rest
        self._dq.fill(0.0)
        self._commanded = False
        self._t = 0.0
        self._status = None
        self._arm_fresh = {s: False for s in SIDES}
        self._contacts_fresh = False
        self._pose = HeadPose(self._head, *self.q[HEAD])
        self._noise_rng = np.random.default_rng([seed, 0x6B696E])
        self._force_noise = None
        self.ball = None
        if scene is not None:
            if scene not in self.robot.scenes:
                raise _unknown("scene", scene, self.robot.scenes)
            rng = np.random.default_rng(seed)
            self.ball = draw_ball(self.robot.scenes[scene], rng, m.held_radius)
        self._perception.clear()
        self._preroll()

    def status(self) -> str | None:
        return self._status

    # --- extras for tests, recorders and benchmarks ----------------------------------------

    def arm(self, side: str) -> ArmKinematics:
        """The arm's kinematics at the current configuration (``cp``, ``jac``, ``elbow``...)."""
        return self._fk(side)

    def contact(self, side: str) -> Contact:
        """The hand's fingertip contact now (forces without sensor noise)."""
        return self._contact_now()[side]

    @property
    def perception(self) -> Perception:
        return self._perception

    # --- motion -----------------------------------------------------------------------------

    def _move(self) -> None:
        m, dq = self.model, self._dq
        for side, sign, wall in (("left", 1, -m.midline_margin), ("right", -1, m.midline_margin)):
            arm = dq[ARM[side]]
            if arm.any():
                k = self._fk(side)
                self._prev_cp[side][:] = k.cp
                midline(arm, float(k.cp[1]), k.jac[1], wall, sign)
                self._arm_fresh[side] = False
        self._speed.apply(dq)
        moved_head = bool(dq[HEAD].any())
        self.q += dq
        np.clip(self.q, self.low, self.high, out=self.q)
        if moved_head:
            self._pose = HeadPose(self._head, float(self.q[22]), float(self.q[23]))
            self._view_changed = True
        dq.fill(0.0)
        self._commanded = False

    def _move_ball(self) -> None:
        ball, m = self.ball, self.model
        assert ball is not None
        if not ball.free:
            if ball.velocity.any():
                step_ball(ball, [], m.ball_mass, m.rolling_damping, self.control_dt)
                self._view_changed = True
            return
        pushes = self._pushes(ball)
        if pushes or ball.velocity.any():
            step_ball(ball, pushes, m.ball_mass, m.rolling_damping, self.control_dt)
            self._view_changed = True

    def _pushes(self, ball: Ball) -> list[Push]:
        out = []
        m, dt = self.model, self.control_dt
        contacts = self._contact_now()
        for side in SIDES:
            c = contacts[side]
            if c.push <= 0.0:
                continue
            cp = self._fk(side).cp
            axis = planar_axis(cp, ball.position)
            if axis is None:
                continue
            d = ball.position - cp
            horizontal = math.hypot(float(d[0]), float(d[1])) / max(float(np.linalg.norm(d)), 1e-12)
            palm = self._hand.palm_to_cp + float(np.linalg.norm(d)) < ball.radius
            prev = self._prev_cp[side]
            hand_speed = ((float(cp[0] - prev[0]) * axis[0] + float(cp[1] - prev[1]) * axis[1])
                          / dt)
            self._prev_cp[side][:] = cp
            damping = m.contact_damping * (c.touching + (1 if palm else 0))
            out.append(Push(axis[0], axis[1], c.push * horizontal, damping, hand_speed))
        return out

    def _ball_finite(self) -> bool:
        b = self.ball
        return b is None or math.isfinite(float(b.position.sum() + b.velocity.sum()))

    # --- perception -------------------------------------------------------------------------

    def _preroll(self) -> None:
        """The robot has watched the scene for ``velocity_window`` ticks when the episode
        begins, so a moving ball's velocity is perceived from the first tick."""
        ball = self.ball
        self._view_changed = True
        if ball is None:
            self._publish()
            return
        n = self.model.velocity_window
        for k in range(n, 0, -1):
            past = ball.position - ball.velocity * (k * self.control_dt)
            self._frame(tuple(float(x) for x in past), -k * self.control_dt)
        self._view_changed = True
        self._look()

    def _look(self) -> None:
        ball = self.ball
        if ball is None:
            return
        noisy = self.model.pixel_noise > 0
        if self._view_changed or noisy:
            self._frame((float(ball.position[0]), float(ball.position[1]),
                         float(ball.position[2])), self._t)
            self._view_changed = False
        elif self._perception.x_hat is not None:
            self._perception._update_model(self._t, self._perception.x_hat)

    def _frame(self, centre: tuple[float, float, float], time: float) -> None:
        assert self.ball is not None
        noise = None
        if self.model.pixel_noise > 0:
            noise = self._noise_rng.standard_normal(5) * self.model.pixel_noise
        self._perception.frame(self._pose, centre, self.ball.radius, time, noise)
        self._publish()

    def _publish(self) -> None:
        p = self._perception
        if p.x_hat is not None:
            self._x_sat_buf[:] = p.x_hat
        if p.q_left is not None:
            self._q_sat_buf[:] = p.q_left

    # --- signals ----------------------------------------------------------------------------

    def _x_sat(self) -> np.ndarray | None:
        return self._x_sat_buf if self._perception.x_hat is not None else None

    def _q_sat(self) -> np.ndarray | None:
        return self._q_sat_buf if self._perception.q_left is not None else None

    def _theta_head(self) -> np.ndarray:
        return self._head_view

    def _force(self, side: str) -> np.ndarray | None:
        c = self._contact_now()[side]
        if c.touching == 0:
            return None
        f = self._f[side]
        f[:] = c.force
        if self._force_noise is not None:
            off = 0 if side == "left" else 3
            f += self._force_noise[off:off + 3]
            np.maximum(f, 0.0, out=f)
        return f

    def _force_both(self) -> np.ndarray | None:
        """Both hands' six forces; defined only while each hand touches (a two-handed touch)."""
        left, right = self._force("left"), self._force("right")
        if left is None or right is None:
            return None
        self._f_both[:3] = left
        self._f_both[3:] = right
        return self._f_both

    # --- kinematics and contact, cached per tick -----------------------------------------

    def _fk(self, side: str) -> ArmKinematics:
        k = self._arms[side]
        if not self._arm_fresh[side]:
            k.update(self.q[ARM[side]])
            self._arm_fresh[side] = True
        return k

    def _contact_now(self) -> dict[str, Contact]:
        if not self._contacts_fresh:
            ball = self.ball
            for side in SIDES:
                if ball is None:
                    self._contacts[side] = NO_CONTACT
                    continue
                cp = self._fk(side).cp
                h = self.q[HAND[side]]
                dist = math.dist((float(cp[0]), float(cp[1]), float(cp[2])),
                                 (float(ball.position[0]), float(ball.position[1]),
                                  float(ball.position[2])))
                self._contacts[side] = contact(self._hand, float(h[1]), float(h[2]), float(h[3]),
                                               dist, ball.radius)
            self._contacts_fresh = True
        return self._contacts

    # --- Jacobians and quantities ---------------------------------------------------------

    def _jacobian_table(self) -> dict[tuple[str, str], Callable[[], np.ndarray] | None]:
        from cbl.kinematic.jacobians import force_jacobians

        table: dict[tuple[str, str], Callable[[], np.ndarray] | None] = {
            (s, e): None for s in SENSORS for e in EFFECTORS}
        table["q_sat", "head"] = self._q_sat_jacobian
        eye = self._eye["head"]
        table["theta_head", "head"] = lambda: eye
        table.update(force_jacobians(self))
        return table

    def _q_sat_jacobian(self) -> np.ndarray:
        p = self._perception
        pose = self._pose
        if p.x_hat is not None:
            point = p.x_hat
        else:  # along the pixel's ray at the last triangulated depth (or a nominal one)
            q = p.q_left if p.q_left is not None else (self._head.width / 2, self._head.height / 2)
            depth = NOMINAL_DEPTH
            if p.seen:
                last = p.context()["position"]
                depth = max(self._head.near * 2, float(np.dot(last - pose.left, pose.f)))
            d = ray(self._head, pose, q[0], q[1])
            o = pose.left
            point = (o[0] + depth * d[0], o[1] + depth * d[1], o[2] + depth * d[2])
        self._image_jac.reshape(-1)[:] = image_jacobian(self._head, pose, point)
        return self._image_jac

    def _quantity_table(self) -> dict[tuple[str, str], Callable[[], tuple[np.ndarray, np.ndarray]]]:
        table: dict[tuple[str, str], Callable[[], tuple[np.ndarray, np.ndarray]]] = {}
        for e, (a, b) in EFFECTORS.items():
            view, eye = self.q[a:b], self._eye[e]
            table[e, "theta"] = (lambda v=view, i=eye: (v, i))
        for side in SIDES:
            table[f"arm_{side}", "x"] = (lambda s=side: self._arm_x(s))
        table["arm_both", "x"] = self._both_arms_x
        return table

    def _arm_x(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        k = self._fk(side)
        return k.cp, k.jac

    def _both_arms_x(self) -> tuple[np.ndarray, np.ndarray]:
        """Each palm beside the object: the control points shifted toward each other by the
        perceived radius plus the grip offset, so that reaching x_sat with both puts the
        palms on either side of the ball (left at -y, right at +y)."""
        left, right = self._fk("left"), self._fk("right")
        s = self._perception.r_hat + self.model.grip_offset
        x = self._both_x
        x[:3] = left.cp
        x[3:] = right.cp
        x[1] += s
        x[4] -= s
        J = self._both_jac
        J[:3, :7] = left.jac
        J[3:, 7:] = right.jac
        return x, J


def load(robot: Robot, **options: float) -> KinematicPlant:
    """The kinematic Dexter for ``robot`` (the plant registry's entry point)."""
    return KinematicPlant(robot, **options)


def _limits(m: DexterModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    al, ah = np.array(m.arm_low), np.array(m.arm_high)
    rl, rh = mirror_limits(al, ah)
    from cbl.kinematic.arm import MIRROR_SIGN

    hl = np.array([m.spread_low] + [m.flex_low] * 3)
    hh = np.array([m.spread_high] + [m.flex_high] * 3)
    low = np.concatenate([al, rl, hl, hl, [m.pan_low, m.tilt_low]])
    high = np.concatenate([ah, rh, hh, hh, [m.pan_high, m.tilt_high]])
    rest_arm = np.array(m.arm_rest)
    rest = np.concatenate([rest_arm, rest_arm * MIRROR_SIGN, m.hand_rest, m.hand_rest,
                           m.head_rest])
    if np.any(rest < low) or np.any(rest > high) or np.any(low > high):
        from cbl.errors import CblUsageError

        raise CblUsageError("kinematic plant: the rest posture lies outside the joint limits")
    return low, high, rest


def _span(effector: str) -> tuple[int, int]:
    try:
        return EFFECTORS[effector]
    except KeyError:
        raise _unknown("effector", effector, EFFECTORS) from None


def _unknown(kind: str, name: str, known: Mapping[str, object] | tuple[str, ...]) -> CblResourceError:
    return CblResourceError(f"the kinematic Dexter has no {kind} '{name}'"
                            f"{did_you_mean(name, list(known))}")


def _check_robot(robot: Robot) -> None:
    for kind, names, have in (("effector", EFFECTORS, robot.effectors),
                              ("sensor", SENSORS, robot.sensors),
                              ("feature", FEATURES, robot.features)):
        for n in names:
            if n not in have:
                raise CblResourceError(f"the kinematic plant models Dexter: robot '{robot.name}' "
                                       f"has no {kind} '{n}'")


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a
