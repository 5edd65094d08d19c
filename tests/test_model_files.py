"""The files an MJCF model reads (cbl.model_files), for the robot description's hash."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from cbl.model_files import model_files

ROOT = Path(__file__).resolve().parents[1]


def _write(d: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        (d / name).parent.mkdir(parents=True, exist_ok=True)
        (d / name).write_text(text)


def test_includes_and_assets_are_followed_by_mujocos_path_rules(tmp_path):
    _write(tmp_path, {
        "robot.xml": """<mujoco><compiler assetdir="assets" texturedir="tex"/>
            <include file="parts/arm.xml"/>
            <asset><mesh name="base" file="base.stl"/>
                   <texture name="sky" type="skybox" fileup="up.png" filedown="down.png"/>
                   <hfield name="floor" file="/abs/floor.png"/></asset>
            <worldbody/></mujoco>""",
        # an include is relative to the main model's folder, not to the including file
        "parts/arm.xml": """<mujoco><include file="parts/hand.xml"/>
            <asset><mesh name="arm" file="arm.stl"/></asset></mujoco>""",
        "parts/hand.xml": "<mujoco><asset><skin file='hand.skn'/></asset></mujoco>",
    })
    got = model_files(tmp_path / "robot.xml")
    assert got == [tmp_path / "robot.xml", tmp_path / "parts/arm.xml", tmp_path / "parts/hand.xml",
                   tmp_path / "assets/base.stl", tmp_path / "tex/up.png", tmp_path / "tex/down.png",
                   Path("/abs/floor.png"), tmp_path / "assets/arm.stl", tmp_path / "assets/hand.skn"]


def test_strippath_cycles_and_broken_files(tmp_path):
    _write(tmp_path, {
        "m.xml": """<mujoco><compiler meshdir="meshes" strippath="true"/>
            <include file="m.xml"/><include file="missing.xml"/><include file="bad.xml"/>
            <asset><mesh file="some/where/link.obj"/><mesh file="meshes/link.obj"/></asset>
            </mujoco>""",
        "bad.xml": "<mujoco><unclosed></mujoco>",
    })
    got = model_files(tmp_path / "m.xml")
    assert got == [tmp_path / "m.xml", tmp_path / "missing.xml", tmp_path / "bad.xml",
                   tmp_path / "meshes/link.obj"]
    assert model_files(tmp_path / "bad.xml") == [tmp_path / "bad.xml"]


def test_an_edited_mesh_or_include_is_another_robot(tmp_path):
    """robot_hash covers what the model loads; dexter's own hash is what it was before
    includes and assets were followed (dexter.xml has neither), so saved runs still resume."""
    from cbl.learn.plan import robot_hash
    from cbl.robot import description_files, load_robot

    d = tmp_path / "dexter"
    shutil.copytree(ROOT / "robots" / "dexter", d)
    robot = load_robot(d)
    assert [f.name for f in description_files(robot, "mujoco")] == ["robot.toml", "dexter.xml"]
    plain = robot_hash(robot, "mujoco")
    xml = (d / "dexter.xml").read_text()
    (d / "dexter.xml").write_text(xml.replace(
        "</mujoco>", '<include file="extra/props.xml"/>\n</mujoco>'))
    with_include = robot_hash(robot, "mujoco")  # the include missing: hashed as missing
    _write(d, {"extra/props.xml": '<mujoco><asset><mesh name="cup" file="cup.stl"/></asset></mujoco>',
               "cup.stl": "solid cup\nendsolid cup\n"})
    assert [f.relative_to(d).as_posix() for f in description_files(robot, "mujoco")] == [
        "robot.toml", "dexter.xml", "extra/props.xml", "cup.stl"]
    hashes = [plain, with_include, robot_hash(robot, "mujoco")]
    (d / "cup.stl").write_text("solid cup\n  facet\nendsolid cup\n")
    hashes.append(robot_hash(robot, "mujoco"))
    (d / "extra/props.xml").write_text((d / "extra/props.xml").read_text() + "<!-- edit -->")
    hashes.append(robot_hash(robot, "mujoco"))
    assert len(set(hashes)) == len(hashes)


def _tetrahedron(path: Path, size: float) -> None:
    import struct

    tris = (((0, 0, 0), (1, 0, 0), (0, 1, 0)), ((0, 0, 0), (0, 1, 0), (0, 0, 1)),
            ((0, 0, 0), (0, 0, 1), (1, 0, 0)), ((1, 0, 0), (0, 0, 1), (0, 1, 0)))
    data = b"\0" * 80 + struct.pack("<I", len(tris))
    for t in tris:
        data += struct.pack("<3f", 0, 0, 0) + b"".join(
            struct.pack("<3f", *(c * size for c in v)) for v in t) + b"\0\0"
    path.write_bytes(data)


def test_the_files_listed_are_those_mujoco_reads(tmp_path):
    """Beside the main model first, else beside the file that names it (MuJoCo 4's fallback),
    checked against MuJoCo itself: its timestep and its mesh's size tell which file it read."""
    import mujoco

    _write(tmp_path, {"main.xml": '<mujoco><include file="opt.xml"/><include file="parts/arm.xml"/>'
                                  "</mujoco>",
                      "parts/arm.xml": '<mujoco><include file="hand.xml"/><asset><mesh name="tet" '
                                       'file="tet.stl"/></asset><worldbody><geom type="mesh" '
                                       'mesh="tet"/></worldbody></mujoco>',
                      "parts/hand.xml": '<mujoco><option timestep="0.005"/></mujoco>',
                      "opt.xml": "<mujoco><compiler angle=\"radian\"/></mujoco>"})
    _tetrahedron(tmp_path / "parts" / "tet.stl", 0.3)
    main = tmp_path / "main.xml"
    assert model_files(main)[3:] == [tmp_path / "parts/hand.xml", tmp_path / "parts/tet.stl"]
    m = mujoco.MjModel.from_xml_path(str(main))
    assert m.opt.timestep == 0.005
    big = float(np.ptp(m.mesh_vert))
    # the same names beside the main model too: those come first, for MuJoCo and for the list
    _write(tmp_path, {"hand.xml": '<mujoco><option timestep="0.003"/></mujoco>'})
    _tetrahedron(tmp_path / "tet.stl", 0.1)
    assert model_files(main)[3:] == [tmp_path / "hand.xml", tmp_path / "tet.stl"]
    m = mujoco.MjModel.from_xml_path(str(main))
    assert m.opt.timestep == 0.003
    assert abs(float(np.ptp(m.mesh_vert)) - big / 3) < 1e-3 * big
