"""The image Jacobian of a tracking tick: the plant's form against the formula written out.

``cbl.sim.camera.image_jacobian_rows`` (scalar sums, then one product with the camera's stacked
[jacr; jacp] columns, taken into a buffer) against the same Jacobian as R^T, a skew matrix and
the pinhole's derivative in numpy (what the plant did before session 19: ~10 small arrays a
call). Both on Dexter's head camera in MuJoCo at scene small_front, seed 0; the two must agree.
Printed: microseconds per call (fastest of ``--repeats`` rounds of ``--calls``), and the ratio.
Nothing is asserted.

    python benchmarks/image_jacobian.py [--calls N] [--repeats N]
"""

from __future__ import annotations

import argparse
import timeit
from pathlib import Path

import mujoco
import numpy as np

import cbl.sim
import _args  # benchmarks/_args.py: the shared argument types
from cbl.lang.load import load_program
from cbl.sim import camera as cam

ROOT = Path(__file__).resolve().parents[1]


def written_out(f, pos, mat, p, jacp, jacr):
    x, y, z = mat.T @ (p - pos)
    s, r = -z, p - pos
    skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    proj = np.array([[f / s, 0.0, f * x / (s * s)], [0.0, -f / s, -f * y / (s * s)]])
    return proj @ (mat.T @ (skew @ jacr - jacp))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=_args.positive, default=20000)
    ap.add_argument("--repeats", type=_args.positive, default=5)
    args = ap.parse_args()
    robot = load_program(ROOT / "programs" / "reach_touch.cbl").robot
    plant = cbl.sim.load(robot)
    plant.reset("small_front", 0)
    m, d = plant.model, plant.data
    c = plant.b.vision.cameras[plant.b.image_camera["q_sat"]]
    pos, mat = d.cam_xpos[c.id], d.cam_xmat[c.id].reshape(3, 3)
    target = d.xpos[plant.b.objects[plant.presentation.object].body].copy()
    dofs = plant.b.motors.dofadr[plant.b.effectors["head"].motors]
    jac6, cols = np.zeros((6, m.nv)), np.zeros((6, dofs.size))
    jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))

    def before():
        mujoco.mj_jac(m, d, jacp, jacr, pos, c.body)
        return written_out(c.f, pos, mat, target, jacp.take(dofs, axis=1), jacr.take(dofs, axis=1))

    def now():
        mujoco.mj_jac(m, d, jac6[3:], jac6[:3], pos, c.body)
        return cam.image_jacobian_rows(c.f, pos, mat, target) @ jac6.take(dofs, axis=1, out=cols)

    assert np.allclose(before(), now(), rtol=1e-9, atol=1e-9), "the two forms differ"
    times = {}
    for name, fn in (("written out", before), ("plant", now)):
        times[name] = min(timeit.repeat(fn, number=args.calls, repeat=args.repeats)) / args.calls * 1e6
    print(f"image Jacobian q_sat/head (mj_jac included), fastest of {args.repeats} x {args.calls} calls:")
    for name, us in times.items():
        print(f"  {name:<12} {us:6.2f} us")
    print(f"  ratio plant / written out {times['plant'] / times['written out']:.2f}")


if __name__ == "__main__":
    main()
