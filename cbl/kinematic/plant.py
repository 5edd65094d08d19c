"""KinematicPlant: the Plant protocol on the kinematic Dexter (docs/kinematic.md).

Every control tick: the tick's commands (``apply``) pass the midline, speed and joint limits
and move the joints (cbl.kinematic.body); the ball moves (held: constant velocity; free:
pushed by the hands, cbl.kinematic.ball); the cameras take a frame (cbl.kinematic.perception).
Forward kinematics and fingertip contact are computed when first asked for in a tick and then
reused: a tick is the unit of caching, so code that writes ``q`` or the ball directly (tests)
calls ``invalidate()``.
"""

from __future__ import annotations

import math
from typing import Callable, Mapping

import numpy as np

from cbl.errors import CblResourceError, did_you_mean
from cbl.kinematic.arm import ArmKinematics
from cbl.kinematic.ball import Ball, Push, draw_ball, grasped, holder_stop, planar_axis, step_ball
from cbl.kinematic.body import HEAD_PART, SIDES, Body
from cbl.kinematic.camera import HeadPose
from cbl.kinematic.hand import NO_CONTACT, Contact, contact
from cbl.kinematic.jacobians import force_jacobians, image_jacobian_of
from cbl.kinematic.model import DexterModel, model_with
from cbl.kinematic.motors import EFFECTORS, HAND, HEAD, N_MOTOR
from cbl.kinematic.perception import Perception
from cbl.robot import Robot

SENSORS = ("x_sat", "q_sat", "f_hand_left", "f_hand_right", "f_hand_both", "theta_head")
FEATURES = ("position", "velocity", "volume", "locale", "scale", "motion")
_NOISE_SEED = 0x6B696E  # the sensor noise stream: default_rng([seed, this])


class KinematicPlant:
    """Dexter without a physics engine: kinematic arms, spring fingertips, a held or rolling
    ball, a pinhole stereo head.

    ``robot``: a description with Dexter's resources (LANGUAGE.md s.2); its scenes are read
    from it at every ``reset``. ``model``: the numbers (cbl.kinematic.model.DexterModel);
    keyword options change single numbers of it (``pixel_noise=0.5``).
    """

    def __init__(self, robot: Robot, model: DexterModel | None = None, **options: float):
        check_robot(robot)
        self.robot = robot
        self.model = m = model_with(model, **options)
        self.n_motor = N_MOTOR
        self.control_dt = float(m.control_dt)
        self.body = Body(m)
        self.q = self.body.q
        self.low, self.high = self.body.low, self.body.high
        self.ball: Ball | None = None
        self._indices = {e: _frozen(np.arange(a, b)) for e, (a, b) in EFFECTORS.items()}
        self._hand = m.hand()
        self._head = m.head()
        self._pose = HeadPose(self._head, *self.q[HEAD].tolist())
        self._perception = Perception(self._head, m.velocity_window, m.held_radius,
                                      m.motion_threshold)
        self._stop_y = holder_stop(robot)
        self._tick = 0
        self._contacts: dict[str, tuple[int, Contact]] = {s: (-1, NO_CONTACT) for s in SIDES}
        self._t = 0.0
        self._status: str | None = None
        self._view_changed = True
        self._noise = np.random.default_rng(0)
        self._force_noise: np.ndarray | None = None
        self._prev_cp = {s: np.zeros(3) for s in SIDES}
        self._x_sat = np.zeros(3)
        self._q_sat = np.zeros(2)
        self._f = {"left": np.zeros(3), "right": np.zeros(3)}
        self._f_both = np.zeros(6)
        self._center = _frozen(np.array([self._head.width / 2.0, self._head.height / 2.0]))
        self._both_x = np.zeros(6)
        self._both_jac = np.zeros((6, 14))
        self._signals = self._signal_table()
        self._jacobians = self._jacobian_table()
        self._quantities = self._quantity_table()
        self.reset(None, 0)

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
            _span(effector)  # an unknown effector is an error; a missing quantity is None
            return None
        return get()

    def named_reference(self, name: str, sensor: str) -> np.ndarray | None:
        if name == "center" and sensor == "q_sat":
            return self._center
        return None

    def apply(self, indices: np.ndarray, dq: np.ndarray) -> None:
        self.body.apply(indices, dq)

    def step(self) -> None:
        moved = self.body.move()
        if HEAD_PART in moved:
            self._pose = HeadPose(self._head, *self.q[HEAD].tolist())
            self._view_changed = True
        if self.ball is not None:
            self._move_ball()
        self._t += self.control_dt
        self._tick += 1
        if self.model.force_noise > 0:
            self._force_noise = self._noise.standard_normal(6) * self.model.force_noise
        self._look()
        if moved and not math.isfinite(float(self.q @ self.q)):
            self._status = "the joint configuration is not finite (a command was NaN or infinite)"

    def context(self) -> Mapping[str, np.ndarray | str | None]:
        return self._perception.context()

    def reset(self, scene: str | None, seed: int) -> None:
        self.body.reset()
        self._t = 0.0
        self._tick += 1
        self._status = None
        self._pose = HeadPose(self._head, *self.q[HEAD].tolist())
        self._noise = np.random.default_rng([seed, _NOISE_SEED])
        self._force_noise = None
        self.ball = None
        if scene is not None:
            if scene not in self.robot.scenes:
                raise _unknown("scene", scene, self.robot.scenes)
            self.ball = draw_ball(self.robot.scenes[scene], np.random.default_rng(seed),
                                  self.model.held_radius, self._stop_y)
        for side in SIDES:
            self._prev_cp[side][:] = self.body.fk(side).cp
        self._perception.clear()
        self._preroll()

    def status(self) -> str | None:
        return self._status

    # --- extras for tests, recorders and benchmarks ----------------------------------------

    def arm(self, side: str) -> ArmKinematics:
        """The arm's kinematics now (``cp``, ``jac``, ``elbow``, ``wrist``)."""
        return self.body.fk(side)

    def contact(self, side: str) -> Contact:
        """The hand's fingertip contact now (forces without sensor noise)."""
        return self._contact(side)

    def scene_points(self) -> dict[str, np.ndarray]:
        """What a recording shows of this plant (``cbl.record.scene``): each arm as its shoulder,
        elbow, wrist and control point, and the ball's centre, in the frame of the MuJoCo
        plant's recordings (its world: the robot frame mirrored in y), so that both plants'
        recordings look alike."""
        out = {}
        for side in SIDES:
            k = self.body.fk(side)
            pts = np.array([k.geometry.shoulder, k.elbow, k.wrist, k.cp])
            pts[:, 1] *= -1.0
            out[f"arm_{side}"] = pts
        if self.ball is not None:
            c = self.ball.position.copy()
            c[1] = -c[1]
            out["ball"] = c
        return out

    @property
    def perception(self) -> Perception:
        return self._perception

    @property
    def tick(self) -> int:
        """A counter that changes whenever the state may have: the key of per-tick caches."""
        return self._tick

    def invalidate(self) -> None:
        """Forget this tick's cached kinematics, contact and view after writing ``q`` or the
        ball directly (the protocol's own calls never need it)."""
        self.body.reset_cache()
        self._tick += 1
        self._pose = HeadPose(self._head, *self.q[HEAD].tolist())
        self._view_changed = True
        self._look()

    # --- the ball ---------------------------------------------------------------------------

    def _move_ball(self) -> None:
        ball, m = self.ball, self.model
        assert ball is not None
        if not ball.free:
            if ball.travel > 0.0 and ball.velocity.any():
                step_ball(ball, [], m.ball_mass, m.rolling_damping, self.control_dt)
                self._view_changed = True
            return
        pushes = self._pushes(ball)
        if pushes or ball.velocity.any():
            step_ball(ball, pushes, m.ball_mass, m.rolling_damping, self.control_dt)
            self._view_changed = True
            if not math.isfinite(float(ball.position @ ball.position)):
                self._status = "the ball's state is not finite"

    def _pushes(self, ball: Ball) -> list[Push]:
        """The hands' pushes on the free ball, from the contact at the new configuration."""
        out = []
        self._tick += 1  # the joints moved: contact is computed anew
        for side in SIDES:
            cp = self.body.fk(side).cp
            prev = self._prev_cp[side]
            vx = float(cp[0] - prev[0]) / self.control_dt
            vy = float(cp[1] - prev[1]) / self.control_dt
            prev[:] = cp
            push = self._push(side, ball, vx, vy)
            if push is not None:
                out.append(push)
        return out

    def _push(self, side: str, ball: Ball, vx: float = 0.0, vy: float = 0.0) -> Push | None:
        """One hand's push on the free ball now (the palm moving at vx, vy), or None."""
        c = self._contact(side)
        if c.push <= 0.0:
            return None
        cp = self.body.fk(side).cp
        axis = planar_axis(cp, ball.position)
        if axis is None:
            return None
        d = ball.position - cp
        dist = float(np.sqrt(d @ d))
        h = math.hypot(float(d[0]), float(d[1])) / max(dist, 1e-12)
        palm = self._hand.palm_to_cp + dist < ball.radius
        damping = self.model.contact_damping * (c.touching + (1 if palm else 0))
        return Push(axis[0], axis[1], c.push * h, damping, vx, vy, c.stiffness * h * h)

    def grasp(self) -> tuple[Push, Push] | None:
        """The two hands' pushes when they grasp the free ball now (cbl.kinematic.ball)."""
        ball = self.ball
        if ball is None or not ball.free:
            return None
        a, b = self._push("left", ball), self._push("right", ball)
        if a is None or b is None or not grasped([a, b]):
            return None
        return a, b

    # --- perception -------------------------------------------------------------------------

    def _preroll(self) -> None:
        """The robot has watched the scene for ``velocity_window`` ticks when the episode
        begins, so a moving ball's velocity is perceived from the first tick."""
        ball = self.ball
        self._view_changed = True
        if ball is None:
            self._publish()
            return
        n, dt = self.model.velocity_window, self.control_dt
        for k in range(n, 0, -1):
            past = ball.position - ball.velocity * (k * dt)
            self._frame(tuple(past.tolist()), -k * dt)
        self._look()

    def _look(self) -> None:
        if self.ball is None:
            return
        if self._view_changed or self.model.pixel_noise > 0:
            self._frame(tuple(self.ball.position.tolist()), self._t)
            self._view_changed = False
        else:
            self._perception.repeat(self._t)

    def _frame(self, centre: tuple[float, float, float], time: float) -> None:
        assert self.ball is not None
        noise = None
        if self.model.pixel_noise > 0:
            noise = self._noise.standard_normal(5) * self.model.pixel_noise
        self._perception.frame(self._pose, centre, self.ball.radius, time, noise)
        self._publish()

    def _publish(self) -> None:
        p = self._perception
        if p.x_hat is not None:
            self._x_sat[:] = p.x_hat
        if p.q_left is not None:
            self._q_sat[:] = p.q_left

    # --- signals ----------------------------------------------------------------------------

    def _signal_table(self) -> dict[str, Callable[[], np.ndarray | None]]:
        p = self._perception
        head = self.q[HEAD]
        return {
            "x_sat": lambda: self._x_sat if p.x_hat is not None else None,
            "q_sat": lambda: self._q_sat if p.q_left is not None else None,
            "theta_head": lambda: head,
            "f_hand_left": lambda: self._force("left"),
            "f_hand_right": lambda: self._force("right"),
            "f_hand_both": self._force_both,
        }

    def _force(self, side: str) -> np.ndarray | None:
        """The hand's three fingertip forces, defined once one of them reaches the contact
        threshold (a grazing touch below it does not register)."""
        c = self._contact(side)
        if c.touching == 0 or max(c.force) < self.model.contact_threshold:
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
        left = self._force("left")
        right = self._force("right") if left is not None else None
        if left is None or right is None:
            return None
        self._f_both[:3] = left
        self._f_both[3:] = right
        return self._f_both

    def _contact(self, side: str) -> Contact:
        tick, c = self._contacts[side]
        if tick == self._tick:
            return c
        ball = self.ball
        if ball is None:
            c = NO_CONTACT
        else:
            cx, cy, cz = self.body.fk(side).cp.tolist()
            bx, by, bz = ball.position.tolist()
            dist = math.sqrt((cx - bx) ** 2 + (cy - by) ** 2 + (cz - bz) ** 2)
            _, b1, b2, b3 = self.q[HAND[side]].tolist()
            c = contact(self._hand, b1, b2, b3, dist, ball.radius)
        self._contacts[side] = (self._tick, c)
        return c

    # --- Jacobians and quantities ---------------------------------------------------------

    def _jacobian_table(self) -> dict[tuple[str, str], Callable[[], np.ndarray] | None]:
        table: dict[tuple[str, str], Callable[[], np.ndarray] | None] = {
            (s, e): None for s in SENSORS for e in EFFECTORS}
        table["q_sat", "head"] = image_jacobian_of(self)
        eye = _frozen(np.eye(2))
        table["theta_head", "head"] = lambda: eye
        table.update(force_jacobians(self))
        return table

    def _quantity_table(self) -> dict[tuple[str, str], Callable[[], tuple[np.ndarray, np.ndarray]]]:
        table: dict[tuple[str, str], Callable[[], tuple[np.ndarray, np.ndarray]]] = {}
        for e, (a, b) in EFFECTORS.items():
            view, eye = self.q[a:b], _frozen(np.eye(b - a))
            table[e, "theta"] = (lambda v=view, i=eye: (v, i))
        for side in SIDES:
            table[f"arm_{side}", "x"] = (lambda s=side: self._arm_x(s))
        table["arm_both", "x"] = self._both_arms_x
        return table

    def _arm_x(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        k = self.body.fk(side)
        return k.cp, k.jac

    def _both_arms_x(self) -> tuple[np.ndarray, np.ndarray]:
        """Each palm beside the object: the control points shifted toward each other by the
        perceived radius plus the grip offset, so that reaching x_sat with both puts the
        palms on either side of the ball (left at -y, right at +y)."""
        left, right = self.body.fk("left"), self.body.fk("right")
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


def _span(effector: str) -> tuple[int, int]:
    try:
        return EFFECTORS[effector]
    except KeyError:
        raise _unknown("effector", effector, EFFECTORS) from None


def _unknown(kind: str, name: str, known: Mapping[str, object] | tuple[str, ...]) -> CblResourceError:
    return CblResourceError(f"the kinematic Dexter has no {kind} '{name}'"
                            f"{did_you_mean(name, list(known))}")


def check_robot(robot: Robot) -> None:
    """CblResourceError unless ``robot`` has every effector, sensor and feature the model reads."""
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
