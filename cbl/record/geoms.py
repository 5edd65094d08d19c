"""MuJoCo geoms as Rerun shapes, each under ``/world/<body>/<geom>`` in its body's frame.

Planes become thin boxes, spheres and ellipsoids ellipsoids, capsules and cylinders their
Rerun namesakes, meshes triangle meshes; height fields and SDFs are skipped. Geoms in groups
3-5 (hidden in MuJoCo's own viewer: collision proxies, sites) are skipped too.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
import rerun as rr

from cbl.record import paths as P

G = mujoco.mjtGeom
HIDDEN_GROUP = 3
INFINITE_PLANE = 2.0  # half-size drawn for a plane of size 0 (infinite in MuJoCo)


def body_name(m: Any, b: int) -> str:
    return m.body(b).name or f"body{b}"


def geom_name(m: Any, g: int) -> str:
    return m.geom(g).name or f"geom{g}"


def geom_path(m: Any, g: int) -> str:
    return P.path(P.WORLD, body_name(m, int(m.geom_bodyid[g])), geom_name(m, g))


def visible_geoms(m: Any) -> list[int]:
    return [g for g in range(m.ngeom)
            if m.geom_group[g] < HIDDEN_GROUP and _rgba(m, g)[3] > 0 and shape(m, g) is not None]


def xyzw(wxyz: np.ndarray) -> np.ndarray:
    """MuJoCo quaternions are (w, x, y, z); Rerun's are (x, y, z, w)."""
    return np.roll(np.asarray(wxyz, dtype=float), -1, axis=-1)


def pose(m: Any, g: int) -> rr.Transform3D:
    """The geom in its body's frame."""
    return rr.Transform3D(translation=m.geom_pos[g],
                          quaternion=rr.Quaternion(xyzw=xyzw(m.geom_quat[g])))


def shape(m: Any, g: int) -> Any | None:
    """The Rerun archetype drawing geom ``g`` in its own frame, or None for a kind we skip."""
    t, size = int(m.geom_type[g]), np.asarray(m.geom_size[g], dtype=float)
    color = [_color(m, g)]
    if t == G.mjGEOM_PLANE:
        hx, hy = (s if s > 0 else INFINITE_PLANE for s in size[:2])
        return rr.Boxes3D(centers=[[0, 0, -0.001]], half_sizes=[[hx, hy, 0.001]], colors=color,
                          fill_mode="solid")
    if t == G.mjGEOM_BOX:
        return rr.Boxes3D(half_sizes=[size], colors=color, fill_mode="solid")
    if t == G.mjGEOM_SPHERE:
        return rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=color, fill_mode="solid")
    if t == G.mjGEOM_ELLIPSOID:
        return rr.Ellipsoids3D(half_sizes=[size], colors=color, fill_mode="solid")
    if t == G.mjGEOM_CAPSULE:  # Rerun's capsule starts at its origin and runs along +z
        return rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]],
                             translations=[[0, 0, -size[1]]], colors=color)
    if t == G.mjGEOM_CYLINDER:
        return rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], centers=[[0, 0, 0]],
                              colors=color, fill_mode="solid")
    if t == G.mjGEOM_MESH and m.geom_dataid[g] >= 0:
        return _mesh(m, int(m.geom_dataid[g]), color[0])
    return None


def _mesh(m: Any, mesh: int, color: np.ndarray) -> rr.Mesh3D:
    v0, nv = int(m.mesh_vertadr[mesh]), int(m.mesh_vertnum[mesh])
    f0, nf = int(m.mesh_faceadr[mesh]), int(m.mesh_facenum[mesh])
    return rr.Mesh3D(vertex_positions=m.mesh_vert[v0: v0 + nv],
                     triangle_indices=m.mesh_face[f0: f0 + nf], albedo_factor=color)


def _rgba(m: Any, g: int) -> np.ndarray:
    mat = int(m.geom_matid[g])
    return np.asarray(m.mat_rgba[mat] if mat >= 0 else m.geom_rgba[g], dtype=float)


def _color(m: Any, g: int) -> np.ndarray:
    return np.clip(np.round(_rgba(m, g) * 255), 0, 255).astype(np.uint8)


def snapshot(m: Any, geoms: list[int]) -> np.ndarray:
    """What a geom's drawing depends on, one row per geom: a scene reset may resize the ball."""
    idx = np.asarray(geoms, dtype=int)
    rgba = np.array([_rgba(m, g) for g in geoms]).reshape(-1, 4)
    return np.hstack([m.geom_size[idx], m.geom_pos[idx], m.geom_quat[idx], rgba,
                      m.geom_type[idx][:, None], m.geom_dataid[idx][:, None]]).astype(float)
