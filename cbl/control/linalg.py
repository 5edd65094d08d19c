"""Damped pseudo-inverse and nullspace projectors.

Damping scheme (selective, continuous): with J = U diag(s) V^T, each singular value s is
inverted as

    1/s        where s >= damping   (exact: away from singularities J# is the Moore-Penrose
                                     pseudo-inverse, so J J# J = J and J# J J# = J# hold)
    s/damping^2  where s <  damping (goes smoothly to 0 as s -> 0, never above 1/damping)

The two branches meet at s = damping, so J# is continuous in J, and ||J#|| <= 1/damping
everywhere: a singular Jacobian never asks for an unbounded step. ``damping = 0`` gives the
plain pseudo-inverse (with exact zeros left at zero).
"""

from __future__ import annotations

import numpy as np

DEFAULT_DAMPING = 1e-6
_TINY = np.finfo(float).tiny


def inverse_singular_values(s: np.ndarray, damping: float) -> np.ndarray:
    """The damped inverses of singular values ``s`` (see the module docstring)."""
    d2 = damping * damping
    out = np.zeros_like(s)
    big = s >= damping
    nz = big & (s > 0.0)
    out[nz] = 1.0 / s[nz]
    small = ~big
    if d2 > 0.0:
        out[small] = s[small] / d2
    return out


def damped_pinv(J: np.ndarray, damping: float = DEFAULT_DAMPING) -> np.ndarray:
    """The damped pseudo-inverse J# (n x m) of J (m x n); see the module docstring.

    A single row (1 x n, a potential's gradient) takes the fast path
    J# = J^T / max(|J|^2, damping^2), which is the same scheme without an SVD.
    """
    if damping < 0.0:
        raise ValueError(f"damping must be >= 0, not {damping}")
    J = np.asarray(J, dtype=float)
    if J.ndim != 2:
        raise ValueError(f"J must be a matrix, not shape {J.shape}")
    if J.shape[0] == 1:
        return row_pinv(J[0], damping)[:, None]
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    return (Vt.T * inverse_singular_values(s, damping)) @ U.T


def row_pinv(g: np.ndarray, damping: float = DEFAULT_DAMPING) -> np.ndarray:
    """The damped pseudo-inverse of one row ``g`` (n,), as a vector (n,)."""
    gg = float(g @ g)
    return g / max(gg, damping * damping, _TINY)


def nullspace(J: np.ndarray, J_pinv: np.ndarray) -> np.ndarray:
    """The nullspace projector I - J# J (n x n): motions that leave J's output unchanged to
    first order (exactly so where J# is undamped)."""
    J = np.asarray(J, dtype=float)
    J_pinv = np.asarray(J_pinv, dtype=float)
    n = J.shape[1]
    if J.shape[0] == 1:
        return np.eye(n) - np.outer(J_pinv[:, 0], J[0])
    return np.eye(n) - J_pinv @ J
