"""Fingertip contact of one three-finger hand with a ball: forces, their Jacobians, the push.

The model (docs/kinematic.md, "Hands"). The wrist is taken to aim the palm at the object, so the
ball's centre lies on the palm's axis at D = palm_to_cp + |cp - c| from the palm, where cp is
the arm's control point and c the ball's centre. Each finger is one link of length ``finger``
on the palm at radius ``base``; flexion beta swings its tip in the finger's (radial, axial)
plane to

    rho = base - finger * sin(beta),  z = finger * cos(beta)

(beta = 0: straight ahead; beta > 0: curling toward the axis; beta < 0: splayed open). The tip
touches the ball when its distance to the centre, d = sqrt(rho^2 + (z - D)^2), is below the
ball's radius r; the fingertip pad is a linear spring, so the normal force is

    f = k (r - d)   in contact,  0 otherwise.

The spread joint turns fingers 1 and 2 about the palm axis; with the ball on that axis it
changes no distance, so its force Jacobian column is zero (stated, not hidden). Because the
palm is aimed at the ball, contact depends only on the flexions and on |cp - c|; the arm's
orientation beyond its control point is not modelled.

Jacobians: df/dbeta = k L (rho cos(beta) + (z - D) sin(beta)) / d, and df/dD = -k (D - z) / d
(D moves with the arm through |cp - c|). ``push`` is the force the fingertips and the palm
(a spring ``palm_stiffness`` when the palm itself is inside the ball, D < r) exert on the ball
along the axis from the palm toward its centre, P = sum_i f_i (D - z_i) / d_i (+ palm), and
``stiffness`` = -dP/dD = -sum_i (df_i/dD (D - z_i)/d_i + f_i rho_i^2 / d_i^3) (+ palm): how
much the push falls as the ball moves away along the axis; ``dpush`` = dP/dbeta_i =
df_i/dbeta_i (D - z_i)/d_i + f_i L rho_i (sin(beta_i) rho_i - cos(beta_i)(z_i - D)) / d_i^3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class HandGeometry:
    base: float  # radius of the finger bases on the palm (m)
    finger: float  # finger length, base to tip (m)
    palm_to_cp: float  # palm to control point along the palm axis (m)
    stiffness: float  # fingertip pad spring k (N/m)
    palm_stiffness: float  # palm spring (N/m), pushes a ball the palm enters


@dataclass
class Contact:
    """One hand's contact this tick: forces (3), dforce/dflexion (3), dforce/dD (3), the
    number of fingertips touching, the push on the ball along the palm axis (N) and its
    stiffness -dP/dD (N/m)."""

    force: list[float]
    dforce: list[float]
    dforce_dD: list[float]
    touching: int
    push: float
    stiffness: float = 0.0
    dpush: tuple[float, float, float] = (0.0, 0.0, 0.0)


NO_CONTACT = Contact([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0, 0.0)


def contact(g: HandGeometry, b1: float, b2: float, b3: float, distance: float,
            radius: float) -> Contact:
    """The hand's contact for flexions b1..b3 with a ball of ``radius`` whose centre is
    ``distance`` from the control point."""
    D = g.palm_to_cp + distance
    far = radius + g.finger + g.base
    if D - far > 0.0:  # out of every fingertip's reach and the palm's: the common case
        return NO_CONTACT
    k, L, base = g.stiffness, g.finger, g.base
    force, dforce, dD = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    dpush = [0.0, 0.0, 0.0]
    push = stiffness = 0.0
    touching = 0
    for i, b in enumerate((b1, b2, b3)):
        c, s = math.cos(b), math.sin(b)
        rho = base - L * s
        dz = L * c - D
        d = math.sqrt(rho * rho + dz * dz)
        depth = radius - d
        if depth > 0.0 and d > 0.0:
            touching += 1
            force[i] = k * depth
            dforce[i] = k * L * (rho * c + dz * s) / d
            dD[i] = k * dz / d
            push -= force[i] * dz / d  # the normal's axial part: (D - z) / d
            stiffness += dD[i] * dz / d - force[i] * rho * rho / (d * d * d)
            dpush[i] = -dforce[i] * dz / d + force[i] * L * rho * (s * rho - c * dz) / (d * d * d)
    if D < radius:
        push += g.palm_stiffness * (radius - D)
        stiffness += g.palm_stiffness
    return Contact(force, dforce, dD, touching, push, stiffness, tuple(dpush))
