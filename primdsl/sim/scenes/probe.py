"""A probe scene: a table and a wall, for testing the rig and the backend.

Nominal task frame: world origin. The table's top face is the plane ``z = table_z``
(task frame), the wall's face the plane ``x = wall_x`` (normal -x). Nothing moves, the
verdict is always a success; `contact_with` helps tests ask what a tip touches.
"""
from __future__ import annotations


import mujoco
import numpy as np

from primdsl.records import record
from primdsl.sim.scene import Verdict


@record(frozen=False, kw_only=False)
class ProbeScene:
    """Table top at `table_z`, wall face at `wall_x` (both task frame, metres)."""

    table_z: float = 0.0
    wall_x: float = 0.10
    palm: tuple[float, float, float] = (0.0, 0.0, 0.10)
    friction: float = 0.8
    timestep: float = 0.001
    sensor_noise: float = 0.0
    name: str = "probe"

    def build(self, spec: mujoco.MjSpec) -> None:
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = 10.0
        w = spec.worldbody
        w.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.3, 0.3, 0.02],
                   pos=[0.0, 0.0, self.table_z - 0.02], friction=[self.friction, 0.005, 0.0001])
        w.add_geom(name="wall", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.02, 0.3, 0.3],
                   pos=[self.wall_x + 0.02, 0.0, self.table_z + 0.3],
                   friction=[self.friction, 0.005, 0.0001])

    def nominal_frame(self) -> np.ndarray:
        return np.zeros(3)

    def palm_home(self) -> tuple[float, float, float]:
        return self.palm

    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self._model = model

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        pass

    def after_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        pass

    def verdict(self, model: mujoco.MjModel, data: mujoco.MjData) -> Verdict:
        return Verdict(True)
