"""Prioritized composition ``p0 <| p1 <| ... <| pk`` (paper eq. 2, LANGUAGE.md s.8).

Over the union of the primitives' motor variables, from the highest priority down:

    dtau = -gain * (J_k# phi_k + N_k J_{k-1}# phi_{k-1} + N_{k,k-1} J_{k-2}# phi_{k-2} + ...)

where N_{k..i} = I - J_S# J_S is the nullspace projector of the stacked Jacobians J_S of all
superiors, each J (1 x n, the potential's gradient) embedded into the union's columns. Law
``transpose`` uses J^T phi in place of J# phi (the authors' default; unlike the pseudo-inverse
its step depends on the potential's units, so its gain needs tuning per potential).

The step is capped at ``max_step`` (Euclidean norm per tick) by priority: terms are added from
the highest down, and the first that would cross the cap is shortened to end on it, with the
lower ones dropped for that tick. So an inferior never slows a superior (capping the sum would:
a touch that closes the hand at full speed would shorten the reach's step), and the superior's
direction is kept. The result goes to ``plant.apply``.

The stacked projector is built one superior at a time (Gram-Schmidt): with h = N g,
N <- N - h h^T / (g N g^T), which is exactly I - J_S# J_S for linearly independent rows. It is
kept implicit, N = I - sum_j w_j h_j h_j^T, so applying it costs O(n) per superior, with no
n x n matrix and no SVD. Damping (see :mod:`cbl.control.linalg`), scale-free:

- a gradient counts as singular when |J| < damping * phi, i.e. where the exact step phi/|J|
  would exceed 1/damping motor units (near a kinematic singularity |J| -> 0 while phi does not;
  at a goal both vanish and phi/|J| -> 0, so the goal itself is never damped): there
  J# = J^T / (damping * phi)^2, continuous and with a step below 1/damping;
- a superior whose gradient lies (almost) in the span of higher ones, |h| < rank_tol |g|,
  is damped the same way in the projector update, so N stays finite with eigenvalues in [0, 1].

Undefined primitives (no reference) contribute nothing and constrain nothing.

A known property of the gradient form: a 1 x n J leaves its controller a nullspace of rank
n - 1, which is first-order only. An inferior on the *same* joints (posture <| reach on one
arm) moves along the superior's level set and costs it a residual error that shrinks with
``max_step`` (about 2 cm at the default on the planar arm). Inferiors on other joints (the
paper's touch(f, hand) <| reach(x, arm)) cost it nothing.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np

from cbl.control.primitive import Primitive
from cbl.errors import CblRuntimeError, did_you_mean

if TYPE_CHECKING:
    from cbl.runtime.plant import Plant

LAWS = ("pinv", "transpose")
_TINY = float(np.finfo(float).tiny)


class Composite:
    """A controller action: ``primitives[0]`` lowest priority, ``primitives[-1]`` highest.

    ``gain``: scales the step (pinv: the first-order change of phi is -gain * phi per tick,
    so 1 halves a linear error). ``max_step``: the largest norm of one tick's dtau, in motor
    units (``inf``: no cap). ``damping``: in 1/motor unit, see the module docstring.
    ``rank_tol``: how close to parallel two gradients may come before damping.
    ``dtau`` holds the last command (over ``union``).
    """

    def __init__(self, primitives: Sequence[Primitive], law: str = "pinv", gain: float = 1.0,
                 max_step: float = 0.05, damping: float = 0.5, rank_tol: float = 1e-3):
        if not primitives:
            raise CblRuntimeError("a composite needs at least one primitive")
        if law not in LAWS:
            raise CblRuntimeError(f"unknown control law '{law}'{did_you_mean(law, LAWS)}")
        for name, v in (("gain", gain), ("damping", damping), ("rank_tol", rank_tol)):
            if not (math.isfinite(v) and v >= 0):
                raise CblRuntimeError(f"composite: {name} must be a finite number >= 0, not {v}")
        if not max_step > 0:  # inf: no cap
            raise CblRuntimeError(f"composite: max_step must be > 0, not {max_step}")
        self.primitives = tuple(primitives)
        self.law, self.gain, self.max_step = law, float(gain), float(max_step)
        self.damping, self.rank_tol = float(damping), float(rank_tol)
        self.union = np.unique(np.concatenate([p.indices for p in self.primitives]))
        n, m = self.union.size, len(self.primitives)
        self._G = np.zeros((m, n))
        self._rows = [self._row(i, p) for i, p in enumerate(self.primitives)]
        # N g = g where no superior shares a column (touch(f, hand) <| reach(x, arm)): every
        # h_j . g is an exact zero, so the projection is skipped (only zeros' signs differ)
        self._alone = [not np.isin(p.indices, [k for q in self.primitives[i + 1:] for k in q.indices]).any()
                       for i, p in enumerate(self.primitives)]
        self._H = np.zeros((m, n))  # h_j = N_{<j} g_j of the superiors so far
        self._hs: list[np.ndarray] = [self._H[0]] * m
        self._ws = [0.0] * m  # and their weights w_j
        self._tmp = np.zeros(n)
        self._term = np.zeros(n)
        self.dtau = np.zeros(n)
        # what compose() walks each tick, highest priority first (the options are fixed)
        self._down = [(i, self.primitives[i], self._rows[i], self._alone[i]) for i in range(m - 1, -1, -1)]
        self._pinv, self._cap2 = law == "pinv", self.max_step * self.max_step

    def _row(self, i: int, p: Primitive) -> tuple[np.ndarray, np.ndarray, slice | np.ndarray | None]:
        """(the primitive's gradient over the union, its grad buffer, where it goes)."""
        pos = np.searchsorted(self.union, p.indices)
        if np.array_equal(pos, np.arange(self.union.size)):
            return p.grad, p.grad, None  # it spans the union in order: use its buffer as is
        if pos.size and np.all(np.diff(pos) == 1):
            return self._G[i], p.grad, slice(int(pos[0]), int(pos[-1]) + 1)
        return self._G[i], p.grad, pos

    def tick(self, plant: "Plant") -> None:
        """Evaluate every primitive, compose, cap the step and command the plant."""
        for p in self.primitives:
            p.evaluate()
        self.compose()
        plant.apply(self.union, self.dtau)

    def compose(self) -> np.ndarray:
        """dtau from the primitives' current phi and grad (no plant access)."""
        dtau, term, hs, ws = self.dtau, self._term, self._hs, self._ws
        pinv, gain, cap2, damping = self._pinv, self.gain, self._cap2, self.damping
        k = 0  # superiors so far: N = I - sum_{j<k} ws[j] hs[j] hs[j]^T
        norm2 = 0.0  # |dtau|^2
        for i, p, (g, grad, where), alone in self._down:
            if not p.defined:
                continue
            if where is not None:
                g[where] = grad
            phi = p.phi
            gg = float(grad.dot(grad))
            eps2 = (damping * phi) ** 2
            coef = -gain * (phi / max(gg, eps2, _TINY) if pinv else phi)
            if k == 0:  # the highest defined primitive: its term straight into dtau
                np.multiply(g, coef, out=dtau)
                norm2 = float(dtau.dot(dtau))
                if not math.isfinite(norm2):
                    self._finite(norm2)
                if norm2 > cap2:
                    np.multiply(dtau, math.sqrt(cap2 / norm2), out=dtau)
                    return dtau
                v = g
            else:
                v = g if alone else self._project(g, k)
                np.multiply(v, coef, out=term)
                norm2 = self._add(dtau, term, norm2, cap2)
                if norm2 < 0.0:
                    return dtau
            if i == 0:
                return dtau
            c = gg if k == 0 else float(g.dot(v))
            hs[k] = v
            ws[k] = 1.0 / max(c, self.rank_tol * self.rank_tol * gg, eps2, _TINY)
            k += 1
        if k == 0:  # nothing defined: no motion
            dtau.fill(0.0)
        return dtau

    def _project(self, g: np.ndarray, k: int) -> np.ndarray:
        """N g into the k-th h buffer, N from the k superiors before it."""
        out, tmp, hs, ws = self._H[k], self._tmp, self._hs, self._ws
        np.multiply(hs[0], ws[0] * float(hs[0].dot(g)), out=tmp)
        np.subtract(g, tmp, out=out)
        for j in range(1, k):
            np.multiply(hs[j], ws[j] * float(hs[j].dot(g)), out=tmp)
            np.subtract(out, tmp, out=out)
        return out

    def _add(self, dtau: np.ndarray, term: np.ndarray, norm2: float, cap2: float) -> float:
        """dtau += term within the step cap: the new |dtau|^2, or -1 once the cap is reached
        (the term was shortened to end on it; lower priorities get nothing)."""
        tt = float(term.dot(term))
        self._finite(tt)
        dt = float(dtau.dot(term))
        room = cap2 - norm2
        if tt + 2.0 * dt <= room:
            np.add(dtau, term, out=dtau)
            return norm2 + 2.0 * dt + tt
        # the largest a in [0, 1] with |dtau + a term| = max_step
        a = (-dt + math.sqrt(max(dt * dt + tt * room, 0.0))) / tt
        np.multiply(term, a, out=term)
        np.add(dtau, term, out=dtau)
        return -1.0

    def _finite(self, x: float) -> None:
        if not math.isfinite(x):
            raise CblRuntimeError(
                "controller " + " <| ".join(p.text for p in self.primitives)
                + " computed a non-finite step (a plant signal or Jacobian is not finite)")
