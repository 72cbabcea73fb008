"""What a scene file builds in MuJoCo: joints with their limits, springs and friction
between a body and its parent, meshes and MJCF beside the scene file, cameras; and the
predicates read that physics (a hinge's angle, a body's rise, contacts)."""
from __future__ import annotations

import math
import struct
from pathlib import Path

import pytest

from primdsl.cli import main
from primdsl.sim.scene import SimFinger, SimHand
from primdsl.sim.scenes.data import DataScene
from primdsl.sim.scenes.spec import load_scene_file

pytestmark = pytest.mark.sim

SCENE = '''name = "lid_box"
[palm]
start = "0, 0, 120 mm"
[[finger]]
name = "f1"
start = "60, 0, 80 mm"
[[body]]
name = "table"
shape = "box"
size = "300, 300, 20 mm"
pos = "0, 0, -10 mm"
[[body]]
name = "base"
shape = "box"
size = "60, 60, 30 mm"
pos = "0, 0, 15 mm"
[[body]]
name = "lid"
parent = "base"
shape = "box"
size = "60, 60, 4 mm"
pos = "0, 0, 17 mm"
mass = "20 g"
[[body]]
name = "knob"
shape = "mesh"
mesh = "knob.stl"
pos = "100, 0, 5 mm"
[[joint]]
name = "lid_hinge"
body = "lid"
type = "hinge"
axis = "+y"
pos = "-30, 0, 32 mm"
range = "-90, 0 deg"
stiffness = "0.02 N*m/rad"
damping = "0.001 N*m*s/rad"
friction = "0.001 N*m"
[[mjcf]]
file = "drawer.xml"
pos = "0, 120, 0 mm"
prefix = "d_"
[[face]]
id = 1
body = "lid"
side = "+z"
[[camera]]
name = "side"
pos = "0, -300, 100 mm"
look_at = "0, 0, 20 mm"
[verdict]
success = "joint(lid_hinge) < -30 deg and joint(d_slide) > 10 mm"
[[failure]]
class = "lid_fell"
when = "rise(lid) < -5 mm"
'''
DRAWER = '''<mujoco><worldbody><body name="drawer" pos="0 0 0.02">
  <joint name="slide" type="slide" axis="0 1 0" range="0 0.1"/>
  <geom type="box" size="0.03 0.03 0.02" mass="0.1"/>
</body></worldbody></mujoco>'''


def _stl(path: Path) -> None:
    """A binary STL tetrahedron, 20 mm."""
    v = [(0, 0, 0), (0.02, 0, 0), (0, 0.02, 0), (0, 0, 0.02)]
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    data = b"\0" * 80 + struct.pack("<I", len(faces))
    for f in faces:
        data += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *v[i]) for i in f) + b"\0\0"
    path.write_bytes(data)


@pytest.fixture()
def scene_file(tmp_path) -> Path:
    (tmp_path / "drawer.xml").write_text(DRAWER, encoding="utf-8")
    _stl(tmp_path / "knob.stl")
    p = tmp_path / "lid_box.toml"
    p.write_text(SCENE, encoding="utf-8")
    return p


def _backend(spec):
    from primdsl.sim.backend import MujocoBackend

    hand = SimHand("probe", (SimFinger("f1", "f1", ("x", "y", "z"), (0.06, 0.0, -0.04)),))
    return MujocoBackend(DataScene(spec, 0), hand, 0)


def test_joints_meshes_mjcf_and_cameras_are_built(scene_file, capsys):
    spec, diags = load_scene_file(scene_file)
    assert not diags, diags
    assert spec.body_names()[-1] == "d_drawer" and "d_slide" in spec.joint_names()
    be = _backend(spec)
    m, d, scene = be.model, be.data, be.scene
    j = m.joint("lid_hinge")
    assert tuple(m.jnt_range[j.id]) == pytest.approx((-math.pi / 2, 0.0))
    assert m.jnt_stiffness[j.id] == pytest.approx(0.02) and m.dof_frictionloss[j.dofadr[0]] == pytest.approx(0.001)
    assert m.body_parentid[m.body("lid").id] == m.body("base").id
    assert m.geom("knob_geom").type == 7  # mjGEOM_MESH
    assert m.camera("side").id >= 0
    assert not scene.verdict(m, d).success
    d.qpos[m.jnt_qposadr[j.id]] = math.radians(-40)  # open the lid, pull the drawer
    d.qpos[m.jnt_qposadr[m.joint("d_slide").id]] = 0.02
    import mujoco

    mujoco.mj_forward(m, d)
    v = scene.verdict(m, d)
    assert v.success, v.detail
    assert v.measures["joint(lid_hinge)"] == pytest.approx(math.radians(-40))
    assert main(["scene", "check", "--build", str(scene_file)]) == 0


def test_a_scene_mujoco_cannot_build_is_c011(scene_file, capsys):
    (scene_file.parent / "drawer.xml").write_text(DRAWER.replace('type="box"', 'type="boxx"'), encoding="utf-8")
    assert main(["scene", "check", "--build", str(scene_file)]) == 1
    err = capsys.readouterr().err
    assert "error[C011]: MuJoCo cannot build scene 'lid_box'" in err and "Traceback" not in err
