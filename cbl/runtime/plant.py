"""The plant protocol: the narrow interface between the CBL core and a robot.

A plant is anything that can sense and move: the MuJoCo Dexter (``cbl.sim``), the kinematic
test plants of the test suite, a real robot. The core asks it for signals, Jacobians and
context, and gives it motor commands; it never reaches past this interface.

Motor variables: the plant numbers every motor variable it has in one global motor vector of
length ``n_motor``. An effector is a set of indices into it (``motor_indices``); composite
controllers work over the union of their effectors' indices.

Arrays returned by a plant are the plant's own buffers: the core reads them within the tick
and does not keep or modify them.
"""

from __future__ import annotations

from typing import Mapping, Protocol, runtime_checkable

import numpy as np

from cbl.robot import Robot



@runtime_checkable
class Plant(Protocol):
    robot: Robot
    n_motor: int
    control_dt: float  # seconds of plant time per control tick

    @property
    def time(self) -> float:
        """Plant time in seconds since the episode began."""

    def motor_indices(self, effector: str) -> np.ndarray:
        """Indices (int, ascending) of ``effector``'s motor variables in the motor vector."""

    def motor_limits(self, effector: str) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper limits of ``effector``'s motor variables."""

    def signal(self, sensor: str) -> np.ndarray | None:
        """The sensor's current value, or ``None`` when it has no target (undefined reference:
        no saturated object in view, no fingertip contact)."""

    def signal_jacobian(self, sensor: str, effector: str) -> np.ndarray | None:
        """d signal / d motor variables of ``effector`` (dim(signal) x n), or ``None`` when the
        effector does not move this signal."""

    def quantity(self, effector: str, type_: str) -> tuple[np.ndarray, np.ndarray] | None:
        """The effector's own quantity of a type and its Jacobian: for ``arm_left`` and ``x``,
        the palm position (3,) and d position / d joints (3 x 7); for ``arm_both``, both palms
        stacked (6,) and (6 x 14). ``None`` when the effector has no such quantity."""

    def named_reference(self, name: str, sensor: str) -> np.ndarray | None:
        """A reference the runtime knows by name (``center``: the image centre for ``q``)."""

    def apply(self, indices: np.ndarray, dq: np.ndarray) -> None:
        """Command a change ``dq`` of the motor variables ``indices`` for this control tick.
        Commands of one tick add up; the plant clips to its limits."""

    def step(self) -> None:
        """Advance one control tick (the MuJoCo plant runs its physics substeps here)."""

    def context(self) -> Mapping[str, np.ndarray | str]:
        """The context features as the robot perceives them (LANGUAGE.md s.2)."""

    def reset(self, scene: str | None, seed: int) -> None:
        """Begin a new episode in ``scene`` (a scene of the robot description), seeded."""

    def status(self) -> str | None:
        """``None`` while healthy; otherwise a one-line reason the episode must end
        (the simulation diverged, the robot hit something it must not).

        Optional: a plant whose problems are sometimes ones an experimenter mends by putting
        the scene back (the object fell off the table) has ``restorable() -> bool``, true
        while the reported problem is such a one; the run parameter ``restores`` then lets the
        episode go on after a ``reset`` to its own scene and seed. Without it, every problem
        ends the episode."""
