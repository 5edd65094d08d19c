"""The numbers of the kinematic Dexter, in one frozen value (docs/kinematic.md explains each).

Units: metres, seconds, radians, newtons. Frame: the robot description's (x ahead, z up, the
robot's left toward -y). Only the left arm's joint limits and rest posture are given; the right
arm is its mirror image (cbl.kinematic.arm). Scenes (object radius, position, velocity ranges)
are not here: they are read from the robot description every time.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

from cbl.errors import CblUsageError
from cbl.kinematic.arm import ArmGeometry
from cbl.kinematic.camera import HeadGeometry
from cbl.kinematic.hand import HandGeometry


@dataclass(frozen=True)
class DexterModel:
    control_dt: float = 0.01  # 100 Hz control ticks

    # arms: WAM-like proportions; shoulders at y = -+0.25
    shoulder_left: tuple[float, float, float] = (0.0, -0.25, 1.3)
    shoulder_right: tuple[float, float, float] = (0.0, 0.25, 1.3)
    upper_arm: float = 0.55
    forearm: float = 0.30
    wrist_to_cp: float = 0.13  # wrist centre to the control point (palm 0.06 + 0.07)
    arm_low: tuple[float, ...] = (-1.5, -2.0, -2.0, -2.6, -2.0, -1.5, -2.5)
    arm_high: tuple[float, ...] = (1.5, 0.8, 2.0, 0.0, 2.0, 1.5, 2.5)
    arm_rest: tuple[float, ...] = (-0.3, -0.1, 0.0, -2.0, 0.0, -0.5, 0.0)  # cp (0.36, -0.36, 1.02)
    arm_speed: float = 0.4  # largest joint speed (rad/s); an arm's command is scaled to it
    midline_margin: float = 0.06  # each control point stays this far on its own side of y = 0

    # hands: spread + three one-link fingers (cbl.kinematic.hand)
    finger_base: float = 0.05
    finger_length: float = 0.09
    palm_to_cp: float = 0.07
    fingertip_stiffness: float = 400.0  # N/m: 2 N = 5 mm of pad compression
    palm_stiffness: float = 2000.0
    spread_low: float = 0.0
    spread_high: float = 3.14
    flex_low: float = -0.8
    flex_high: float = 0.55
    hand_rest: tuple[float, float, float, float] = (0.0, 0.35, 0.35, 0.35)
    hand_speed: float = 1.5  # rad/s
    contact_threshold: float = 0.05  # N: a hand's force signal is defined once a fingertip feels this
    grip_offset: float = 0.005  # two-handed reach: palms end (radius + this) from the centre

    # head: pan/tilt with a stereo pair, 320x240, fovy 60 (degrees)
    neck: tuple[float, float, float] = (-0.02, 0.0, 1.60)
    camera_ahead: float = 0.065
    camera_above: float = 0.0
    baseline: float = 0.10
    image_width: int = 320
    image_height: int = 240
    fovy: float = 60.0
    near: float = 0.05
    pan_low: float = -1.2
    pan_high: float = 1.2
    tilt_low: float = 0.0
    tilt_high: float = 1.4
    head_rest: tuple[float, float] = (0.6, 0.9)  # turned right, as the MJCF keyframe: small_hidden out of view
    head_speed: float = 2.0  # rad/s

    # objects: a ball up to this radius is held on a stick (moves at the scene's velocity,
    # contact does not move it); a larger one lies free on the table and rolls when pushed
    held_radius: float = 0.08
    ball_mass: float = 0.5  # kg, the free ball
    rolling_damping: float = 5.0  # N s/m, the free ball's rolling resistance (viscous: no static hold)
    contact_damping: float = 10.0  # N s/m per touching fingertip (and the palm), free ball only

    # perception
    velocity_window: int = 10  # ticks: finite-difference span of the perceived velocity
    motion_threshold: float = 0.05  # m/s along y: slower is `still`
    pixel_noise: float = 0.0  # std of pixel coordinates and apparent radius (px)
    force_noise: float = 0.0  # std of each fingertip force in contact (N)

    def arm(self, side: str) -> ArmGeometry:
        right = side == "right"
        return ArmGeometry(self.shoulder_right if right else self.shoulder_left,
                           self.upper_arm, self.forearm, self.wrist_to_cp, right)

    def hand(self) -> HandGeometry:
        return HandGeometry(self.finger_base, self.finger_length, self.palm_to_cp,
                            self.fingertip_stiffness, self.palm_stiffness)

    def head(self) -> HeadGeometry:
        return HeadGeometry(self.neck, self.camera_ahead, self.camera_above, self.baseline,
                            self.image_width, self.image_height, self.fovy, self.near)


FIELDS = tuple(f.name for f in fields(DexterModel))


def model_with(base: DexterModel | None = None, **options: Any) -> DexterModel:
    """``base`` (the default model) with some numbers changed: ``model_with(pixel_noise=0.5)``."""
    unknown = sorted(set(options) - set(FIELDS))
    if unknown:
        from cbl.errors import did_you_mean

        raise CblUsageError(f"kinematic plant: unknown option '{unknown[0]}'"
                            f"{did_you_mean(unknown[0], list(FIELDS))}")
    m = replace(base if base is not None else DexterModel(), **options)
    _validate(m)
    return m


def _validate(m: DexterModel) -> None:
    positive = ("control_dt", "upper_arm", "forearm", "wrist_to_cp", "arm_speed", "finger_length",
                "palm_to_cp", "fingertip_stiffness", "palm_stiffness", "hand_speed", "baseline",
                "fovy", "near", "head_speed", "held_radius", "ball_mass", "velocity_window")
    nonnegative = ("contact_threshold", "pixel_noise", "force_noise", "rolling_damping",
                   "contact_damping", "motion_threshold", "midline_margin", "grip_offset",
                   "finger_base")
    for name in (*positive, *nonnegative, "fovy"):
        v = getattr(m, name)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v:
            raise CblUsageError(f"kinematic plant: {name} must be a number, not {v!r}")
    if not isinstance(m.velocity_window, int) or m.velocity_window < 1:
        raise CblUsageError("kinematic plant: velocity_window must be a whole number of ticks >= 1")
    for name in ("image_width", "image_height"):
        v = getattr(m, name)
        if not isinstance(v, int) or isinstance(v, bool) or v < 2:
            raise CblUsageError(f"kinematic plant: {name} must be a whole number of pixels >= 2, not {v}")
    if not 0 < m.fovy < 180:
        raise CblUsageError(f"kinematic plant: fovy must be between 0 and 180 degrees, not {m.fovy}")
    for name in positive:
        if not getattr(m, name) > 0:
            raise CblUsageError(f"kinematic plant: {name} must be > 0, not {getattr(m, name)}")
    for name in nonnegative:
        if not getattr(m, name) >= 0:
            raise CblUsageError(f"kinematic plant: {name} must be >= 0, not {getattr(m, name)}")
