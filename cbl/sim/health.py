"""Divergence detection: a one-line reason instead of a crash."""

from __future__ import annotations

import mujoco

_WATCHED = (
    (mujoco.mjtWarning.mjWARN_BADQACC, "the simulation diverged (bad acceleration)"),
    (mujoco.mjtWarning.mjWARN_BADQVEL, "the simulation diverged (bad velocity)"),
    (mujoco.mjtWarning.mjWARN_BADQPOS, "the simulation diverged (bad position)"),
    (mujoco.mjtWarning.mjWARN_BADCTRL, "a motor command was not finite"),
    (mujoco.mjtWarning.mjWARN_CONTACTFULL, "too many contacts for the model's memory"),
    (mujoco.mjtWarning.mjWARN_CNSTRFULL, "too many constraints for the model's memory"),
    (mujoco.mjtWarning.mjWARN_INERTIA, "a body's inertia became invalid"),
)


class Health:
    def __init__(self, d: mujoco.MjData):
        self._numbers = d.warning.number  # a live view of MuJoCo's warning counters
        self._watched = [(int(w), why) for w, why in _WATCHED]
        self.reason: str | None = None

    def reset(self) -> None:
        self.reason = None

    def fail(self, reason: str) -> None:
        """A problem found outside MuJoCo's warnings (the object fell out of play)."""
        if self.reason is None:
            self.reason = reason

    def check(self, d: mujoco.MjData) -> str | None:
        """Record and return the first problem found now, keeping the first one of an episode."""
        if self.reason is not None:
            return self.reason
        # MuJoCo itself flags non-finite positions, velocities and accelerations (and resets)
        if max(self._numbers.tolist()):  # counters >= 0 (ndarray.any() costs a few times more)
            for w, why in self._watched:
                if self._numbers[w]:
                    self.reason = f"{why} at t={d.time:.3f} s"
                    return self.reason
        return self.reason
