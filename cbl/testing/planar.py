"""PlanarPlant: a small kinematic plant for tests, described as data (robots/planar).

A two-link arm in the plane z = 0 (effector ``arm``; its ``x`` quantity is the hand position),
a one-joint hand at its tip (effector ``hand``; ``f_hand`` is the finger force), a pan/tilt
pinhole camera (effector ``head``; ``q_sat`` is the target's image coordinate, ``x_sat`` its
position, both undefined while the target is out of view), and one ball target that can be
present, absent or moving. Motor vector: arm (2), hand (1), head (2).

Touch: within ``radius + contact_margin`` of the target centre the hand senses a soft spring,
f = k s softplus((g - g_c) / s) for finger closure g (so the force, and its gradient, grow
smoothly as the finger closes onto the target at g_c); farther away ``f_hand`` is undefined.

``apply`` is kinematic: q += dq, clipped to the joint limits. Signals are computed at
``reset``/``step`` (one value per tick, optional Gaussian noise per sensor).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from cbl.errors import CblResourceError, CblRuntimeError, did_you_mean
from cbl.robot import Robot, installed_robots, load_robot

PLANAR_DIR = installed_robots() / "planar"
EFFECTORS = {"arm": slice(0, 2), "hand": slice(2, 3), "head": slice(3, 5)}
_IDENTITY_SENSORS = {"theta_arm": "arm", "theta_head": "head"}


def load_planar() -> Robot:
    """The planar robot's description (robots/planar/robot.toml, installed with CBL)."""
    if not (PLANAR_DIR / "robot.toml").is_file():
        raise CblResourceError(f"no planar robot description at {PLANAR_DIR}")
    return load_robot(PLANAR_DIR)


class PlanarPlant:
    """The Plant protocol on the planar robot. ``noise`` (sensor -> std) overrides the file's."""

    def __init__(self, robot: Robot | None = None, *, noise: Mapping[str, float] | None = None,
                 scene: str | None = None, seed: int = 0):
        self.robot = robot if robot is not None else load_planar()
        cfg: Mapping[str, Any] = self.robot.plant.get("planar", {})
        self._cfg = cfg
        self.control_dt = float(cfg.get("control_dt", 0.01))
        self.n_motor = 5
        self.links = _floats(cfg, "links", 2)
        self.low = np.concatenate([_floats(cfg, f"{e}_low", n) for e, n in _SIZES])
        self.high = np.concatenate([_floats(cfg, f"{e}_high", n) for e, n in _SIZES])
        self.home = np.concatenate([_floats(cfg, f"{e}_home", n) for e, n in _SIZES])
        self.camera = _floats(cfg, "camera", 3)
        self.focal = float(cfg.get("focal", 200.0))
        self.image = _floats(cfg, "image", 2)
        self.center = self.image / 2.0
        self.noise = {**dict(cfg.get("noise", {})), **dict(noise or {})}
        self._indices = {e: np.arange(s.start, s.stop) for e, s in EFFECTORS.items()}
        self._eye = {e: np.eye(s.stop - s.start) for e, s in EFFECTORS.items()}
        self.q = self.home.copy()
        self.target_position = np.zeros(3)
        self.target_velocity = np.zeros(3)
        self.target_radius = 0.03
        self.target_present = True
        self._t = 0.0
        self._rng = np.random.default_rng(seed)
        self._sig: dict[str, np.ndarray | None] = {}
        self._jac: dict[tuple[str, str], np.ndarray | None] = {}
        self._hand = np.zeros(3)
        self._hand_jac = np.zeros((3, 2))
        self.reset(scene, seed)

    # --- the Plant protocol ------------------------------------------------------------------

    @property
    def time(self) -> float:
        return self._t

    def motor_indices(self, effector: str) -> np.ndarray:
        return self._indices[self._effector(effector)]

    def motor_limits(self, effector: str) -> tuple[np.ndarray, np.ndarray]:
        s = EFFECTORS[self._effector(effector)]
        return self.low[s], self.high[s]

    def signal(self, sensor: str) -> np.ndarray | None:
        if sensor not in self._sig:
            raise CblRuntimeError(f"planar has no sensor '{sensor}'"
                                  f"{did_you_mean(sensor, list(self.robot.sensors))}")
        return self._sig[sensor]

    def signal_jacobian(self, sensor: str, effector: str) -> np.ndarray | None:
        self.signal(sensor)
        return self._jac.get((sensor, self._effector(effector)))

    def quantity(self, effector: str, type_: str) -> tuple[np.ndarray, np.ndarray] | None:
        e = self._effector(effector)
        if type_ == "theta":
            return self.q[EFFECTORS[e]], self._eye[e]
        if e == "arm" and type_ == "x":
            return self._hand, self._hand_jac
        return None

    def named_reference(self, name: str, sensor: str) -> np.ndarray | None:
        if name == "center" and sensor == "q_sat":
            return self.center
        return None

    def apply(self, indices: np.ndarray, dq: np.ndarray) -> None:
        self.q[indices] += dq
        np.clip(self.q, self.low, self.high, out=self.q)

    def step(self) -> None:
        self._t += self.control_dt
        self.target_position += self.target_velocity * self.control_dt
        self._refresh()

    def context(self) -> Mapping[str, np.ndarray | str]:
        """The target's true features (zeros when absent); the planar robot does not model
        perceiving them."""
        p = self.target_position if self.target_present else np.zeros(3)
        v = self.target_velocity if self.target_present else np.zeros(3)
        vol = 4.0 / 3.0 * math.pi * self.target_radius ** 3 if self.target_present else 0.0
        motion = "right" if v[1] > 1e-6 else "left" if v[1] < -1e-6 else "still"
        return {"position": p.copy(), "velocity": v.copy(), "volume": np.array([vol]),
                "locale": "left" if p[1] < 0 else "right", "motion": motion}

    def reset(self, scene: str | None, seed: int) -> None:
        """Home pose, time 0, and a target drawn from ``scene`` (None: the first scene)."""
        rng = np.random.default_rng(seed)
        self._rng = np.random.default_rng([seed, 1])  # the noise stream
        names = list(self.robot.scenes)
        name = scene if scene is not None else (names[0] if names else None)
        self.q[:] = self.home
        self._t = 0.0
        if name is not None:
            if name not in self.robot.scenes:
                raise CblRuntimeError(f"planar has no scene '{name}'{did_you_mean(name, names)}")
            sc = self.robot.scenes[name]
            self.target_radius = float(rng.uniform(sc.radius.low[0], sc.radius.high[0]))
            self.target_position = rng.uniform(sc.position.low, sc.position.high)
            self.target_velocity = rng.uniform(sc.velocity.low, sc.velocity.high)
            self.target_present = name not in self._cfg.get("absent_scenes", [])
        self._refresh()

    def status(self) -> str | None:
        return None

    # --- test hooks --------------------------------------------------------------------------

    def set_target(self, position: Any = None, velocity: Any = None, radius: float | None = None,
                   present: bool | None = None) -> None:
        """Move, restyle, hide (present=False) or show the target; signals update now."""
        if position is not None:
            self.target_position = np.array(position, dtype=float)
        if velocity is not None:
            self.target_velocity = np.array(velocity, dtype=float)
        if radius is not None:
            self.target_radius = float(radius)
        if present is not None:
            self.target_present = bool(present)
        self._refresh()

    def set_configuration(self, effector: str, values: Any) -> None:
        """Put an effector's joints at ``values`` (clipped); signals update now."""
        self.q[EFFECTORS[self._effector(effector)]] = values
        np.clip(self.q, self.low, self.high, out=self.q)
        self._refresh()

    # --- the model ---------------------------------------------------------------------------

    def _effector(self, name: str) -> str:
        if name not in EFFECTORS:
            raise CblRuntimeError(f"planar has no effector '{name}'"
                                  f"{did_you_mean(name, list(EFFECTORS))}")
        return name

    def _refresh(self) -> None:
        arm_kinematics(self.q[0:2], self.links, self._hand, self._hand_jac)
        sig, jac = self._sig, self._jac
        sig.clear()
        jac.clear()
        sig["theta_arm"], sig["theta_head"] = self.q[0:2].copy(), self.q[3:5].copy()
        for s, e in _IDENTITY_SENSORS.items():
            jac[(s, e)] = self._eye[e]
        seen = self._view() if self.target_present else None
        sig["x_sat"] = self.target_position.copy() if seen is not None else None
        sig["q_sat"] = seen[0] if seen is not None else None
        if seen is not None:
            jac[("q_sat", "head")] = seen[1]
        touch = self._touch() if self.target_present else None
        sig["f_hand"] = touch[0] if touch is not None else None
        if touch is not None:
            jac[("f_hand", "hand")] = touch[1]
        for s, v in sig.items():
            std = float(self.noise.get(s, 0.0))
            if v is not None and std > 0.0:
                v += self._rng.normal(0.0, std, v.shape)

    def _view(self) -> tuple[np.ndarray, np.ndarray] | None:
        got = camera_projection(self.target_position - self.camera, self.q[3], self.q[4],
                                self.focal)
        if got is None or float(self._cfg.get("near", 0.05)) > got[2]:
            return None
        uv, J, _ = got
        if np.any(np.abs(uv) > self.image / 2.0):
            return None
        return uv + self.center, J

    def _touch(self) -> tuple[np.ndarray, np.ndarray] | None:
        reach = self.target_radius + float(self._cfg.get("contact_margin", 0.02))
        if float(np.linalg.norm(self._hand - self.target_position)) > reach:
            return None
        k = float(self._cfg.get("stiffness", 10.0))
        s = float(self._cfg.get("softness", 0.3))
        x = (self.q[2] - float(self._cfg.get("contact_closure", 0.6))) / s
        f = k * s * (math.log1p(math.exp(-abs(x))) + max(x, 0.0))
        return np.array([f]), np.array([[k / (1.0 + math.exp(-x))]])


_SIZES = (("arm", 2), ("hand", 1), ("head", 2))


def arm_kinematics(q: np.ndarray, links: np.ndarray, x: np.ndarray, J: np.ndarray) -> None:
    """Hand position ``x`` (3,) and d x / d q ``J`` (3 x 2) of the two-link arm, in place."""
    l1, l2 = links
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    c12, s12 = math.cos(q[0] + q[1]), math.sin(q[0] + q[1])
    x[:] = (l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0.0)
    J[0] = (-l1 * s1 - l2 * s12, -l2 * s12)
    J[1] = (l1 * c1 + l2 * c12, l2 * c12)
    J[2] = 0.0


def camera_projection(p: np.ndarray, pan: float, tilt: float,
                      focal: float) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Image offset (u, v) from the centre of point ``p`` (camera-relative), d(u, v)/d(pan,
    tilt) and the depth; ``None`` behind the camera. Pan turns toward +y, tilt looks down;
    u grows toward the image's right (+y at pan 0), v downward."""
    cp, sp, ct, st = math.cos(pan), math.sin(pan), math.cos(tilt), math.sin(tilt)
    fwd = np.array([ct * cp, ct * sp, -st])
    right = np.array([-sp, cp, 0.0])
    down = np.array([-st * cp, -st * sp, -ct])
    a, b, z = float(p @ right), float(p @ down), float(p @ fwd)
    if z <= 0.0:
        return None
    da = (float(p @ np.array([-cp, -sp, 0.0])), 0.0)  # d right / d pan; right has no tilt
    db = (-st * a, -z)
    dz = (ct * a, b)
    J = np.array([[focal * (da[i] * z - a * dz[i]) / (z * z) for i in range(2)],
                  [focal * (db[i] * z - b * dz[i]) / (z * z) for i in range(2)]])
    return np.array([focal * a / z, focal * b / z]), J, z


def _floats(cfg: Mapping[str, Any], key: str, n: int) -> np.ndarray:
    v = cfg.get(key)
    if not isinstance(v, list) or len(v) != n or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        raise CblResourceError(f"planar robot: key 'planar.{key}' must be {n} numbers")
    return np.array(v, dtype=float)
