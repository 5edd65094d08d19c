"""The 3-D scene of a MuJoCo plant in a recording: geoms, body poses, contacts, fingertip forces.

A tiny real MJCF model stands in for Dexter; the recorder sees it as the MuJoCo plant offers
itself: ``model``, ``data``, ``time``, ``control_dt``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from cbl.lang.checked import CheckedProgram, ControllerAction, PotentialDef, PrimitiveDef, ProgramDef, Slot, StateItem
from cbl.record import Recorder
from cbl.record.readback import read_recording
from cbl.runtime.observer import TickView

XML = """
<mujoco>
  <compiler angle="radian"/>
  <asset><mesh name="tet" vertex="0 0 0  0.1 0 0  0 0.1 0  0 0 0.1"/></asset>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.1"/>
    <geom name="table" type="box" pos="0.5 0 0.2" size="0.2 0.3 0.02"/>
    <geom name="proxy" type="box" pos="0 0 1" size="0.1 0.1 0.1" group="3"/>
    <body name="arm" pos="0 0 0.5">
      <joint name="j" type="hinge" axis="0 1 0"/>
      <geom name="link" type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
      <body name="tip" pos="0.3 0 0">
        <geom name="pad" type="cylinder" size="0.02 0.01"/>
        <site name="tip_site" size="0.02"/>
      </body>
    </body>
    <body name="ball" pos="0.5 0 0.4"><freejoint/>
      <geom name="ball" type="sphere" size="0.04" rgba="1 0 0 1"/></body>
    <body name="deco" pos="-0.3 0 0.1"><geom name="tet" type="mesh" mesh="tet"/>
      <geom name="egg" type="ellipsoid" size="0.05 0.03 0.02" pos="0 0.2 0"/></body>
  </worldbody>
  <sensor><force name="tip_force" site="tip_site"/></sensor>
</mujoco>"""


class TinyMujocoPlant:
    """Just what the recorder reads of a MuJoCo plant."""

    def __init__(self) -> None:
        self.model = mujoco.MjModel.from_xml_string(XML)
        self.data = mujoco.MjData(self.model)
        self.control_dt = 0.01
        self.substeps = 5

    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(self, arm_angle: float = 0.0) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.data.joint("j").qpos[:] = arm_angle
        mujoco.mj_forward(self.model, self.data)

    def step(self) -> None:
        mujoco.mj_step(self.model, self.data, self.substeps)
        mujoco.mj_kinematics(self.model, self.data)  # poses of the new state (notes: gotcha 2)


def _checked() -> CheckedProgram:
    p = PrimitiveDef("reach", Slot("x_sat", "resource", "x", ("x_sat",)),
                     Slot("arm_left", "resource", "theta", ("arm_left",)))
    prog = ProgramDef("go", (ControllerAction((p,)),), (StateItem("potential", "reach"),))
    return CheckedProgram("t.cbl", None, {"reach": PotentialDef("reach", "x", "theta", "quadratic")},
                          {"go": prog}, {})


TICKS = 60
ROWS = TICKS + 1  # per episode: the reset pose at its start, then every tick


def _run(r: Recorder, plant: TinyMujocoPlant, episode: int, arm_angle: float) -> None:
    plant.reset(arm_angle)
    r.on_episode_start(episode, None, episode)
    for k in range(1, TICKS + 1):
        plant.step()
        r.on_tick(TickView(k, plant.time, "go", ("0",), "reach(x_sat, arm_left)", ()))


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("mj") / "scene.rrd"
    plant = TinyMujocoPlant()
    with Recorder(path, checked=_checked(), program="go", plant=plant) as r:
        _run(r, plant, 0, 0.0)
        plant.model.geom("ball").size[0] = 0.06  # the next scene has a larger ball
        _run(r, plant, 1, math.pi / 2)
    return read_recording(path), plant


def test_geoms_become_shapes_in_their_bodies(recorded):
    rec, _ = recorded
    expect = {
        "/world/world/floor": "Boxes3D:half_sizes",
        "/world/world/table": "Boxes3D:half_sizes",
        "/world/arm/link": "Capsules3D:lengths",
        "/world/tip/pad": "Cylinders3D:lengths",
        "/world/ball/ball": "Ellipsoids3D:half_sizes",
        "/world/deco/tet": "Mesh3D:vertex_positions",
        "/world/deco/egg": "Ellipsoids3D:half_sizes",
    }
    for path, component in expect.items():
        assert component in rec[path].components(), path
    assert "/world/world/proxy" not in rec.entities  # group 3: hidden, as in MuJoCo's viewer
    length = rec["/world/arm/link"].values("Capsules3D:lengths")[0][0]
    assert length == pytest.approx(0.3)
    assert len(rec["/world/deco/tet"].values("Mesh3D:vertex_positions")[0]) == 4


def test_changed_geoms_are_redrawn_at_the_next_episode(recorded):
    rec, _ = recorded
    _, radii = rec["/world/ball/ball"].rows("Ellipsoids3D:half_sizes", "episode")
    assert [r[0][0] for r in radii] == pytest.approx([0.04, 0.06])
    assert len(rec["/world/world/table"].values("Boxes3D:half_sizes")) == 1


def test_moving_bodies_have_a_pose_per_tick(recorded):
    rec, plant = recorded
    t, pos = rec["/world/ball"].rows("Transform3D:translation", "sim_time")
    assert len(t) == 2 * ROWS
    z = np.array([p[0][2] for p in pos[:ROWS]])
    assert z[0] > z[-1] and z[-1] == pytest.approx(0.22 + 0.04, abs=2e-3)  # fell onto the table
    assert "/world/deco" in rec.entities  # fixed: one pose
    assert len(rec["/world/deco"].values("Transform3D:translation")) == 1
    _, quat = rec["/world/arm"].rows("Transform3D:quaternion", "sim_time")
    # the second episode starts with the arm turned 90 degrees about y: xyzw, not wxyz
    assert np.array(quat[ROWS][0]) == pytest.approx([0, math.sin(math.pi / 4), 0, math.cos(math.pi / 4)],
                                                     abs=0.05)


def test_contacts_and_fingertip_forces_are_arrows(recorded):
    rec, _ = recorded
    _, vectors = rec["/world/contacts"].rows("Arrows3D:vectors")
    assert len(vectors) == 2 * ROWS
    assert len(vectors[0]) == 0 and len(vectors[ROWS - 1]) >= 1  # the ball lands on the table
    assert rec["/world/fingertip_forces"].static("Arrows3D:labels") == [["tip_force"]]
    _, tips = rec["/world/fingertip_forces"].rows("Arrows3D:vectors")
    assert all(len(v) == 1 for v in tips)


def test_recorded_time_runs_on_across_episodes(recorded):
    rec, _ = recorded
    t, _ = rec["/world/ball"].rows("Transform3D:translation", "sim_time")
    assert np.all(np.diff(t) > 0)
    # the second episode's reset pose comes one tick after the first episode's end
    assert t[ROWS] - t[ROWS - 1] == pytest.approx(0.01, abs=1e-6)
    assert t[0] == 0.0


def test_the_3d_view_looks_at_the_robot_from_ahead_and_above():
    from cbl.record.mujoco_scene import MujocoScene

    plant = TinyMujocoPlant()
    plant.reset()
    position, target = MujocoScene(plant.model, plant.data).eye()
    bodies = plant.data.xpos[1:]
    assert np.allclose(target, np.median(bodies, axis=0))
    assert position[0] > target[0] and position[1] < target[1] and position[2] > target[2]
