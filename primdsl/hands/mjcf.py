"""Derive a hand profile from a MuJoCo MJCF model (`primdsl hand import MODEL.xml`).

The model is compiled by MuJoCo itself (defaults classes, includes and mesh folders resolve
as in simulation) and read from the compiled arrays (docs/hands.md, "MJCF import"):

- the palm is the first body, going down from the top of the subtree holding the actuated
  joints (or from `root`), under which two or more fingers start, or one 1-DOF finger that
  closes towards geometry of the body itself (a fixed jaw). Joints on the palm and above it
  are not finger joints; three or more actuated ones are the profile's ``[arm]``;
- without `root`, a robot whose chains below the palm are not fingers (palms of their own
  further down; legs on a floating base) is refused, listing the candidate palms;
- fingers are the palm's child subtrees with joints, jointless ones with a sensor or a
  finger's name, palm geoms read by a contact sensor, fixed jaws; loops closed by a
  connect/weld equality are one finger; couplings come from actuators and equalities, the
  motion from the driven joint axes, the sensing from the sensors on the finger's bodies;
- the palm is named by its body, the profile after the file unless the model's name says
  more, the thumb is found by its opposition.

Guarantees: `import_mjcf` returns a valid `HandProfile` or raises `ProfileError` with
``file:line:`` messages; no traceback for a bad file; `hand_import_main` leaves no temporary
file behind. mujoco and numpy are imported only when it is called.
"""
from __future__ import annotations

import os
import re
import sys
import tempfile
import xml.parsers.expat
from dataclasses import field
from types import SimpleNamespace
from pathlib import Path
from typing import IO, Any

from primdsl.records import record
from primdsl.hands.profile import Arm, Finger, HandProfile, ProfileError
from primdsl.hands.write import dump_toml

_FINGER_WORDS = re.compile(r"finger|thumb|digit|tip|claw|jaw", re.IGNORECASE)
_SEPARATORS = "_-. "
_PARALLEL = 0.05  # |sin| below which two axes count as parallel (about 3 degrees)
_JAW_ALIGNMENT = 0.8  # |cos| between a moving jaw's closing motion and the way to a fixed jaw geom
_THUMB_ANGLE = 30.0  # degrees a thumb points away from the other fingers, at least
_LEG_JOINTS = 5  # a chain of this many joints on a floating base is a leg, not a finger
_GENERIC_NAMES = frozenset({"scene", "model", "robot", "hand", "gripper", "mujoco", "main", "right_hand",
                            "left_hand", "arm", "mjmodel"})
_SENSING_RANK = {"none": 0, "motor_current": 1, "tactile": 2, "ft6": 3}
_SENSORS = {  # MuJoCo sensor types (those this MuJoCo has) -> the sensing kind they give
    "ft6": ("mjSENS_FORCE", "mjSENS_TORQUE", "mjSENS_CONTACT"),
    "tactile": ("mjSENS_TOUCH", "mjSENS_TACTILE"),
    "motor_current": ("mjSENS_ACTUATORFRC", "mjSENS_JOINTACTFRC", "mjSENS_TENDONACTFRC"),
}


@record(frozen=False, kw_only=False)
class _Outline:
    """What a plain XML pass sees: the root element, the model name and first lines of tags."""

    root: str
    model: str
    lines: dict[str, int] = field(default_factory=dict)

    def line(self, *tags: str) -> int:
        return next((self.lines[tag] for tag in tags if tag in self.lines), 1)


def import_mjcf(path: str | Path, root: str | None = None) -> HandProfile:
    """The hand profile of the MJCF model at `path`; with `root`, of the subtree below that body."""
    path = Path(path)
    outline = _outline(path)
    model = _compile(path, outline)
    return _Hand(model, path, outline, root).profile()


def hand_import_main(model_path: str | Path, out: Path | None = None, stdout: IO[str] | None = None,
                     stderr: IO[str] | None = None, root: str | None = None) -> int:
    """CLI body of ``primdsl hand import MODEL.xml [--root BODY] [-o PROFILE.toml]``: 0 on
    success, 1 on error.

    Writes the TOML to `stdout`, or to `out` atomically (a temporary file beside it, then
    renamed; `out` a directory: ``out/NAME.toml``); problems go to `stderr` one per line. The
    temporary file never survives: it is removed whatever goes wrong.
    """
    stdout = stdout or sys.stdout
    stderr = stderr or sys.stderr
    try:
        profile = import_mjcf(model_path, root)
        text = dump_toml(profile)
    except ProfileError as error:
        for message in error.messages:
            print(message, file=stderr)
        return 1
    if out is None:
        stdout.write(text)
        return 0
    out = Path(out)
    if out.is_dir():
        out = out / f"{profile.name}.toml"
    temporary = None
    try:
        descriptor, temporary = tempfile.mkstemp(dir=out.parent or ".", prefix=f".{out.name}.", suffix=".tmp")
        with os.fdopen(descriptor, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(temporary, out)
        temporary = None
    except OSError as error:
        print(f"{out}: cannot write: {error.strerror or error}", file=stderr)
        return 1
    finally:
        if temporary is not None:
            try:
                os.unlink(temporary)
            except OSError:
                pass
    return 0


def _outline(path: Path) -> _Outline:
    parser = xml.parsers.expat.ParserCreate()
    found: list[_Outline] = []

    def start(tag: str, attributes: dict[str, str]) -> None:
        if not found:
            found.append(_Outline(tag, attributes.get("model", "")))
        found[0].lines.setdefault(tag, parser.CurrentLineNumber)

    parser.StartElementHandler = start
    try:
        with path.open("rb") as handle:
            parser.ParseFile(handle)
    except OSError as error:
        raise ProfileError([f"{path}: cannot read: {error.strerror or error}"]) from None
    except xml.parsers.expat.ExpatError as error:
        text = xml.parsers.expat.ErrorString(error.code)
        raise ProfileError([f"{path}:{error.lineno}:{error.offset + 1}: not well-formed XML: {text}"]) from None
    outline = found[0]
    if outline.root != "mujoco":
        hint = " (a URDF robot; compile it to MJCF first)" if outline.root == "robot" else ""
        raise ProfileError([f"{path}:{outline.line(outline.root)}: not an MJCF model: the root element is "
                            f"<{outline.root}>, not <mujoco>{hint}"])
    return outline


def _compile(path: Path, outline: _Outline) -> Any:
    import mujoco

    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except (ValueError, RuntimeError) as error:
        message = " ".join(str(error).split())
        line = re.search(r"line (\d+)", message)
        number = int(line[1]) if line else outline.line("mujoco")
        raise ProfileError([f"{path}:{number}: MuJoCo cannot load the model: {message}"]) from None


class _Hand:
    """The analysis of one compiled model; `profile` builds the result."""

    def __init__(self, model: Any, path: Path, outline: _Outline, root: str | None = None) -> None:
        import mujoco

        self.model = model
        self.path = path
        self.outline = outline
        self.root: int | None = None
        if root is not None:
            body = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, root))
            if body < 0:
                named = [model.body(b).name for b in range(1, model.nbody) if model.body(b).name]
                listed = ", ".join(named[:12]) + (", ..." if len(named) > 12 else "")
                raise ProfileError([f"{path}:{outline.line('worldbody', 'mujoco')}: no body named {root!r} "
                                    f"to take as the root (bodies: {listed or 'none named'})"])
            self.root = body
        self.data = mujoco.MjData(model)
        mujoco.mj_forward(model, self.data)
        self.children: dict[int, list[int]] = {body: [] for body in range(model.nbody)}
        for body in range(1, model.nbody):
            self.children[int(model.body_parentid[body])].append(body)
        self.k = _constants(mujoco)
        self.joints_of: dict[int, list[int]] = {body: [] for body in range(model.nbody)}
        for joint in range(model.njnt):
            if model.jnt_type[joint] != self.k.jnt_free:
                self.joints_of[int(model.jnt_bodyid[joint])].append(joint)
        self._group_joints()

    # --- couplings: joints that one actuator or an equality ties together ---------------------

    def _group_joints(self) -> None:
        m = self.model
        parent = list(range(m.njnt))

        def find(joint: int) -> int:
            while parent[joint] != joint:
                parent[joint] = parent[parent[joint]]
                joint = parent[joint]
            return joint

        def union(joints: list[int]) -> None:
            for other in joints[1:]:
                parent[find(other)] = find(joints[0])

        self.actuator_joints = [sorted(self._transmission(actuator)) for actuator in range(m.nu)]
        for joints in self.actuator_joints:
            union(joints)
        self.locked: set[int] = set()
        edges: list[int] = []
        for eq in range(m.neq):
            if not m.eq_active0[eq]:
                continue
            first, second = int(m.eq_obj1id[eq]), int(m.eq_obj2id[eq])
            if m.eq_type[eq] == self.k.eq_joint:
                if second < 0:
                    self.locked.add(first)
                else:
                    union([first, second])
                    edges.append(first)
            elif m.eq_type[eq] == self.k.eq_tendon:
                union(self._tendon_joints(first) + (self._tendon_joints(second) if second >= 0 else []))
        self.group_of = {joint: find(joint) for joint in range(m.njnt)}
        actuators: dict[int, list[int]] = {}
        for actuator, joints in enumerate(self.actuator_joints):
            if joints:
                actuators.setdefault(self.group_of[joints[0]], []).append(actuator)
        self.group_actuators = actuators
        self.group_dof: dict[int, int] = {}
        for group, acting in actuators.items():
            members = [j for j in range(m.njnt) if self.group_of[j] == group and j not in self.locked]
            tied = sum(1 for joint in edges if self.group_of[joint] == group)
            self.group_dof[group] = max(min(len(acting), len(members) - tied), 0)

    def _transmission(self, actuator: int) -> set[int]:
        m = self.model
        joints: set[int] = set()
        start, count = int(self.data.moment_rowadr[actuator]), int(self.data.moment_rownnz[actuator])
        for k in range(start, start + count):
            if abs(self.data.actuator_moment[k]) > 1e-9:
                joints.add(int(m.dof_jntid[self.data.moment_colind[k]]))
        kind, target = m.actuator_trntype[actuator], int(m.actuator_trnid[actuator][0])
        if kind in (self.k.trn_joint, self.k.trn_jointinparent):
            joints.add(target)
        elif kind == self.k.trn_tendon:
            joints.update(self._tendon_joints(target))
        return {joint for joint in joints if m.jnt_type[joint] != self.k.jnt_free}

    def _tendon_joints(self, tendon: int) -> list[int]:
        m = self.model
        start, count = int(m.tendon_adr[tendon]), int(m.tendon_num[tendon])
        return [int(m.wrap_objid[w]) for w in range(start, start + count)
                if m.wrap_type[w] == self.k.wrap_joint]

    def _driven(self, joint: int) -> bool:
        return self.group_of[joint] in self.group_actuators and joint not in self.locked

    # --- the kinematic tree: palm and fingers ----------------------------------------------------

    def _subtree(self, body: int) -> list[int]:
        bodies, stack = [], [body]
        while stack:
            current = stack.pop()
            bodies.append(current)
            stack.extend(reversed(self.children[current]))
        return sorted(bodies)

    def _ancestors(self, body: int) -> list[int]:
        chain = [body]
        while chain[-1] != 0:
            chain.append(int(self.model.body_parentid[chain[-1]]))
        return chain

    def _holds_driven(self, body: int) -> bool:
        return any(self._driven(j) for b in self._subtree(body) for j in self.joints_of[b])

    def _is_fixed_finger(self, body: int) -> bool:
        bodies = self._subtree(body)
        if any(self.joints_of[b] for b in bodies) or not any(self.model.body_geomnum[b] for b in bodies):
            return False
        named = any(_FINGER_WORDS.search(self.model.body(b).name) for b in bodies)
        return named or self._sensing(bodies) != "none"

    def _palm(self) -> int:
        m = self.model
        if m.nu == 0:
            raise ProfileError([f"{self.path}:{self.outline.line('actuator', 'mujoco')}: the model has no "
                                "actuators, so no finger can move: not a hand"])
        driven = [int(m.jnt_bodyid[j]) for joints in self.actuator_joints for j in joints]
        if self.root is not None:
            inside = set(self._subtree(self.root))
            driven = [b for b in driven if b in inside]
            if not driven:
                raise ProfileError([f"{self.path}:{self.outline.line('actuator', 'mujoco')}: no actuator moves a "
                                    f"joint below {self._body_name(self.root)!r}, so no finger can move: not a hand"])
        elif not driven:
            raise ProfileError([f"{self.path}:{self.outline.line('actuator', 'mujoco')}: no actuator moves a "
                                "joint, so no finger can move: not a hand"])
        if self.root is not None:
            body = self.root
        else:
            tops = {self._ancestors(body)[-2] for body in driven}  # the world children holding them
            body = tops.pop() if len(tops) == 1 else 0
        while True:
            below = [c for c in self.children[body] if self._holds_driven(c) or self._is_fixed_finger(c)]
            if len(below) + len(self._palm_tips(body)) >= 2 or self._jaws(body):
                return body
            if not below:
                name = self._body_name(body)
                raise ProfileError([f"{self.path}:{self.outline.line('worldbody', 'mujoco')}: no palm: below "
                                    f"{name!r} the kinematic tree does not branch into two or more fingers, and "
                                    "no moving finger closes towards a fixed jaw"])
            body = below[0]

    def _body_name(self, body: int) -> str:
        if body == 0:
            return "world"
        name = self.model.body(body).name
        if name:
            return name
        parent = int(self.model.body_parentid[body])
        return f"body {body} (unnamed, a child of {self._body_name(parent)})"

    def _jaws(self, body: int) -> list[int]:
        """Geoms of `body` that its one moving child, a 1-DOF jaw, closes towards: fixed jaws."""
        import mujoco
        import numpy as np

        m, d = self.model, self.data
        moving = [c for c in self.children[body] if self._holds_driven(c)]
        if len(moving) != 1 or any(self._is_fixed_finger(c) for c in self.children[body]):
            return []
        bodies = self._subtree(moving[0])
        joints = [j for b in bodies for j in self.joints_of[b] if self._driven(j)]
        groups = {self.group_of[j] for j in joints}
        if len(groups) != 1 or self.group_dof.get(next(iter(groups)), 0) != 1:
            return []
        deepest = max(bodies, key=lambda b: (len(self._ancestors(b)), b))
        geoms = [g for b in bodies for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b])
                 if m.geom_contype[g] or m.geom_conaffinity[g]]
        if not geoms:
            return []
        anchor = d.xanchor[joints[0]]
        tip_geom = max(geoms, key=lambda g: (m.geom_bodyid[g] == deepest, float(np.linalg.norm(d.geom_xpos[g] - anchor))))
        tip = d.geom_xpos[tip_geom].copy()
        jacp = np.zeros((3, m.nv))
        mujoco.mj_jac(m, d, jacp, None, tip, int(m.geom_bodyid[tip_geom]))
        velocity = sum(jacp[:, int(m.jnt_dofadr[j])] for j in joints)
        speed = float(np.linalg.norm(velocity))
        if speed < 1e-9:
            return []
        best, found = _JAW_ALIGNMENT, []
        for g in range(m.body_geomadr[body], m.body_geomadr[body] + m.body_geomnum[body]):
            if not (m.geom_contype[g] or m.geom_conaffinity[g]):
                continue
            way = d.geom_xpos[g] - tip
            length = float(np.linalg.norm(way))
            if length < 1e-9:
                continue
            alignment = abs(float(np.dot(way, velocity))) / (length * speed)
            if alignment > best:
                best, found = alignment, [g]
        return found

    def _palm_candidates(self, fingers: list[list[int]]) -> list[int]:
        """Bodies inside the would-be fingers that are palms of their own (a gripper, a hand)."""
        found = []
        for bodies in fingers:
            for body in bodies:
                if body == bodies[0]:
                    continue
                below = [c for c in self.children[body] if self._holds_driven(c) or self._is_fixed_finger(c)]
                if len(below) + len(self._palm_tips(body)) >= 2 or self._jaws(body):
                    if not any(a in found for a in self._ancestors(body)):
                        found.append(body)
        return found

    def _refuse_non_hands(self, palm: int, fingers: list[list[int]]) -> None:
        """Without a root: refuse robots whose chains below the palm are not fingers (see module doc)."""
        m = self.model
        line = self.outline.line("worldbody", "mujoco")
        nested = self._palm_candidates(fingers)
        names = ", ".join(repr(self._body_name(b)) for b in nested)
        if nested:
            raise ProfileError([f"{self.path}:{line}: not a hand: below {self._body_name(palm)!r} the chains are "
                                f"not fingers, they hold {len(nested)} palm{'s' if len(nested) > 1 else ''} of their "
                                f"own; import one hand with --root BODY, one of: {names}"])
        floating = any(m.jnt_type[j] == self.k.jnt_free for b in self._ancestors(palm) for j in range(m.njnt)
                       if int(m.jnt_bodyid[j]) == b)
        long = [bodies for bodies in fingers if sum(len(self.joints_of[b]) for b in bodies) >= _LEG_JOINTS]
        if floating and long:
            raise ProfileError([f"{self.path}:{line}: not a hand: {self._body_name(palm)!r} is a floating base "
                                f"and {len(long)} of its chains have {_LEG_JOINTS} or more joints (legs); import "
                                "the hand with --root BODY, its palm body"])

    def _palm_tips(self, body: int) -> list[int]:
        """Geoms of `body` read by a contact sensor: fingertips fixed to the palm itself."""
        m, k = self.model, self.k
        tips: set[int] = set()
        for sensor in range(m.nsensor):
            if m.sensor_type[sensor] != k.sensor_contact:
                continue
            for objtype, objid in ((m.sensor_objtype[sensor], m.sensor_objid[sensor]),
                                   (m.sensor_reftype[sensor], m.sensor_refid[sensor])):
                if objtype == k.obj_geom and objid >= 0 and m.geom_bodyid[objid] == body:
                    tips.add(int(objid))
        return sorted(tips)

    def _finger_bodies(self, palm: int) -> list[list[int]]:
        m = self.model
        seeds = [c for c in self.children[palm]
                 if any(self.joints_of[b] for b in self._subtree(c)) or self._is_fixed_finger(c)]
        seed_of = {b: i for i, seed in enumerate(seeds) for b in self._subtree(seed)}
        merged = list(range(len(seeds)))
        for eq in range(m.neq):
            if not m.eq_active0[eq] or m.eq_type[eq] not in (self.k.eq_connect, self.k.eq_weld):
                continue
            ends = [self._eq_body(eq, 1), self._eq_body(eq, 2)]
            found = [seed_of[b] for b in ends if b in seed_of]
            if len(found) == 2 and merged[found[0]] != merged[found[1]]:
                old, new = merged[found[1]], merged[found[0]]
                merged = [new if group == old else group for group in merged]
        fingers: dict[int, list[int]] = {}
        for index, seed in enumerate(seeds):
            fingers.setdefault(merged[index], []).extend(self._subtree(seed))
        return [sorted(bodies) for bodies in fingers.values()]

    def _eq_body(self, eq: int, end: int) -> int:
        m = self.model
        obj = int(m.eq_obj1id[eq] if end == 1 else m.eq_obj2id[eq])
        if obj < 0:
            return 0
        if m.eq_objtype[eq] == self.k.obj_site:
            return int(m.site_bodyid[obj])
        return obj

    # --- per finger: motion, sensing, fingertip --------------------------------------------------

    def _motion(self, joints: list[int], palm: int) -> tuple[str, str | None]:
        import numpy as np

        if not joints:
            return "fixed", None
        types = [self.model.jnt_type[j] for j in joints]
        if any(t == self.k.jnt_ball for t in types):
            return "3d", None
        rotation = self.data.xmat[palm].reshape(3, 3)
        axes = [rotation.T @ self.data.xaxis[j] for j in joints]
        hinges = [a for a, t in zip(axes, types) if t == self.k.jnt_hinge]
        slides = [a for a, t in zip(axes, types) if t == self.k.jnt_slide]

        def parallel(a: Any, b: Any) -> bool:
            return float(np.linalg.norm(np.cross(a, b))) < _PARALLEL

        if not hinges:
            if all(parallel(slides[0], s) for s in slides):
                return "line", "xyz"[int(np.argmax(np.abs(slides[0])))]
            other = next(s for s in slides if not parallel(slides[0], s))
            normal = np.cross(slides[0], other)
            if any(abs(float(np.dot(normal, s))) > _PARALLEL * np.linalg.norm(normal) for s in slides):
                return "3d", None
        else:
            normal = hinges[0]
            if not all(parallel(normal, h) for h in hinges) or any(
                abs(float(np.dot(normal, s))) > _PARALLEL for s in slides
            ):
                return "3d", None
        return ("yz", "xz", "xy")[int(np.argmax(np.abs(normal)))], None

    def _sensing(self, bodies: list[int]) -> str:
        m = self.model
        best = "none"
        wanted = set(bodies)
        for sensor in range(m.nsensor):
            kind = self.k.sensing.get(int(m.sensor_type[sensor]))
            if kind is None or _SENSING_RANK[kind] <= _SENSING_RANK[best]:
                continue
            attached = self._object_bodies(int(m.sensor_objtype[sensor]), int(m.sensor_objid[sensor]))
            attached |= self._object_bodies(int(m.sensor_reftype[sensor]), int(m.sensor_refid[sensor]))
            if attached & wanted:
                best = kind
        return best

    def _object_bodies(self, objtype: int, objid: int) -> set[int]:
        m, k = self.model, self.k
        if objid < 0:
            return set()
        if objtype in (k.obj_body, k.obj_xbody):
            return {objid}
        if objtype == k.obj_geom:
            return {int(m.geom_bodyid[objid])}
        if objtype == k.obj_site:
            return {int(m.site_bodyid[objid])}
        if objtype == k.obj_joint:
            return {int(m.jnt_bodyid[objid])}
        if objtype == k.obj_actuator:
            return {int(m.jnt_bodyid[j]) for j in self.actuator_joints[objid]}
        return set()

    def _radius(self, bodies: list[int]) -> float | None:
        m = self.model
        round_types = self.k.round_geoms
        depth = {b: len(self._ancestors(b)) for b in bodies}
        for body in sorted(bodies, key=lambda b: -depth[b]):
            geoms = [g for g in range(m.body_geomadr[body], m.body_geomadr[body] + m.body_geomnum[body])
                     if m.geom_contype[g] or m.geom_conaffinity[g]]
            if geoms:
                sizes = [float(m.geom_size[g][0]) for g in geoms if m.geom_type[g] in round_types]
                return round(min(sizes) * 1000, 1) if sizes else None
        return None

    # --- the profile -------------------------------------------------------------------------------

    def profile(self) -> HandProfile:
        m = self.model
        palm = self._palm()
        finger_bodies = self._finger_bodies(palm)
        if self.root is None:
            self._refuse_non_hands(palm, finger_bodies)
        tips = self._palm_tips(palm)
        jaws = [g for g in self._jaws(palm) if g not in tips]
        tips = tips + jaws
        names = _finger_names([[m.geom(g).name] for g in tips]
                              + [[m.body(b).name for b in bodies] for bodies in finger_bodies])
        fingers = [self._palm_tip_finger(name, geom, palm, geom in jaws) for name, geom in zip(names, tips)]
        groups_of_finger: list[set[int]] = [set() for _ in tips]
        for name, bodies in zip(names[len(tips):], finger_bodies):
            joints = [j for b in bodies for j in self.joints_of[b]]
            finger, groups = self._finger(name, bodies, sorted(joints), palm)
            fingers.append(finger)
            groups_of_finger.append(groups)
        coupled = _coupled_fingers(names, groups_of_finger)
        independent = len(names) - sum(len(group) - 1 for group in coupled)
        moving_groups = sum(1 for f in fingers if f.dof and not any(f.name in g for g in coupled)) + len(coupled)
        if independent == 1 or (moving_groups == 1 and len(fingers) <= 3):
            kind = "gripper"
        elif len(names) >= 4 and self._thumb(palm, finger_bodies) is not None:
            kind = "anthropomorphic"
        else:
            kind = "multi_fingered"
        label = _label(self.outline.model, self.path.stem)
        where = f"{self.path.parent.name}/{self.path.name}" if self.path.parent.name else self.path.name
        return HandProfile(
            name=_identifier(label.lower()),
            title=f"{label} (imported from {self.path.name})",
            kind=kind,
            source=(f"MJCF model {where}, imported by primdsl: fingers, joints, DOF, couplings and sensing "
                    f"come from its kinematic tree, actuators, tendons, equalities and sensors; palm "
                    f"'{self._body_name(palm)}'; MJCF gives no fingertip force limit"),
            arm=self._arm(palm),
            coupled=coupled,
            finger=fingers,
        )

    def _arm(self, palm: int) -> Arm | None:
        """The arm: three or more actuated joints on the palm and above it."""
        joints = [j for b in self._ancestors(palm) for j in self.joints_of[b] if self._driven(j)]
        if len(joints) < 3:
            return None
        names = ", ".join(self._joint_name(j) for j in sorted(joints))
        return Arm(name=f"the {len(joints)} actuated joints above the palm ({names})", control="position",
                   source=f"{self.path.name}: actuated joints on the palm body and above it")

    def _thumb(self, palm: int, fingers: list[list[int]]) -> int | None:
        """The index of the finger that opposes the others (see the module docstring), or None."""
        import numpy as np

        d = self.data
        rotation = d.xmat[palm].reshape(3, 3)
        pointing: dict[int, Any] = {}
        for index, bodies in enumerate(fingers):
            deepest = max(bodies, key=lambda b: (len(self._ancestors(b)), b))
            way = rotation.T @ (d.xpos[deepest] - d.xpos[bodies[0]])
            if float(np.linalg.norm(way)) > 1e-9:
                pointing[index] = way / np.linalg.norm(way)
        if len(pointing) < 4:
            return None

        def angle(a: Any, b: Any) -> float:
            return float(np.degrees(np.arccos(np.clip(np.dot(a, b), -1.0, 1.0))))

        best: tuple[float, int] | None = None
        for k, u in pointing.items():
            others = [v for i, v in pointing.items() if i != k]
            mean = np.mean(others, axis=0)
            if float(np.linalg.norm(mean)) < 1e-9:
                continue
            mean = mean / np.linalg.norm(mean)
            away, spread = angle(u, mean), max(angle(v, mean) for v in others)
            if away >= _THUMB_ANGLE and spread <= away / 2 and (best is None or away > best[0]):
                best = (away, k)
        return best[1] if best else None

    def _finger(self, name: str, bodies: list[int], joints: list[int], palm: int) -> tuple[Finger, set[int]]:
        m = self.model
        driven = [j for j in joints if self._driven(j)]
        groups = {self.group_of[j] for j in driven}
        dof, couplings = 0, []
        for group in sorted(groups):
            members = [j for j in driven if self.group_of[j] == group]
            dof += min(self.group_dof[group], len(members))
            if self.group_dof[group] == 1 and len(members) >= 2:
                couplings.append(tuple(self._joint_name(j) for j in members))
        motion, axis = self._motion(driven, palm) if dof else ("fixed", None)
        actuators = sorted({a for g in groups for a in self.group_actuators[g]})
        acting = ", ".join(m.actuator(a).name or f"actuator {a}" for a in actuators) or "none (fixed)"
        first, last = m.body(bodies[0]).name, m.body(bodies[-1]).name
        span = first if first == last else f"{first} to {last}"
        return Finger(
            name=name,
            joints=tuple(self._joint_name(j) for j in joints),
            dof=dof,
            couplings=tuple(couplings),
            motion=motion,
            axis=axis,
            sensing=self._sensing(bodies),
            radius=self._radius(bodies),
            source=f"{self.path.name}: bodies {span}; actuators {acting}",
        ), groups

    def _palm_tip_finger(self, name: str, geom: int, palm: int, jaw: bool = False) -> Finger:
        m = self.model
        size = float(m.geom_size[geom][0])
        what = "the fixed jaw the moving finger closes towards" if jaw else "read by a contact sensor"
        return Finger(
            name=name, dof=0, motion="fixed", sensing=self._sensing([palm]) if jaw else "ft6",
            radius=round(size * 1000, 1) if m.geom_type[geom] in self.k.round_geoms else None,
            source=f"{self.path.name}: geom {m.geom(geom).name or geom} on the palm, {what}",
        )

    def _joint_name(self, joint: int) -> str:
        return self.model.joint(joint).name or f"joint{joint}"


def _constants(mujoco: Any) -> SimpleNamespace:
    """The MuJoCo enum values used here, as plain ints (numpy scalars and pybind enums mix badly)."""
    j, e, o, t = mujoco.mjtJoint, mujoco.mjtEq, mujoco.mjtObj, mujoco.mjtTrn
    g = mujoco.mjtGeom
    return SimpleNamespace(
        jnt_free=int(j.mjJNT_FREE), jnt_ball=int(j.mjJNT_BALL), jnt_slide=int(j.mjJNT_SLIDE),
        jnt_hinge=int(j.mjJNT_HINGE), eq_connect=int(e.mjEQ_CONNECT), eq_weld=int(e.mjEQ_WELD),
        eq_joint=int(e.mjEQ_JOINT), eq_tendon=int(e.mjEQ_TENDON), obj_body=int(o.mjOBJ_BODY),
        obj_xbody=int(o.mjOBJ_XBODY), obj_geom=int(o.mjOBJ_GEOM), obj_site=int(o.mjOBJ_SITE),
        obj_joint=int(o.mjOBJ_JOINT), obj_actuator=int(o.mjOBJ_ACTUATOR), trn_joint=int(t.mjTRN_JOINT),
        trn_jointinparent=int(t.mjTRN_JOINTINPARENT), trn_tendon=int(t.mjTRN_TENDON),
        wrap_joint=int(mujoco.mjtWrap.mjWRAP_JOINT), sensor_contact=int(getattr(mujoco.mjtSensor, "mjSENS_CONTACT", -1)),
        round_geoms=(int(g.mjGEOM_SPHERE), int(g.mjGEOM_CAPSULE), int(g.mjGEOM_CYLINDER)),
        sensing={int(getattr(mujoco.mjtSensor, name)): kind for kind, names in _SENSORS.items()
                 for name in names if hasattr(mujoco.mjtSensor, name)},
    )


def _coupled_fingers(names: list[str], groups: list[set[int]]) -> tuple[tuple[str, ...], ...]:
    """Fingers that share an actuated coupling group, as groups of two or more, in finger order."""
    owner = list(range(len(names)))
    for i in range(len(names)):
        for k in range(i + 1, len(names)):
            if groups[i] & groups[k] and owner[k] != owner[i]:
                old = owner[k]
                owner = [owner[i] if o == old else o for o in owner]
    result = []
    for o in dict.fromkeys(owner):
        members = tuple(n for n, g in zip(names, owner) if g == o)
        if len(members) >= 2:
            result.append(members)
    return tuple(result)


def _finger_names(body_names: list[list[str]]) -> list[str]:
    """Name each finger from the common prefix of its bodies' names, then drop what all share."""
    names = []
    for index, bodies in enumerate(body_names):
        named = [b for b in bodies if b]
        stem = os.path.commonprefix(named).strip(_SEPARATORS) if len(named) > 1 else (named[0] if named else "")
        names.append(stem or (named[0] if named else f"finger{index + 1}"))
    if len(names) > 1:
        prefix = os.path.commonprefix(names)
        prefix = prefix[: max(prefix.rfind(c) for c in _SEPARATORS) + 1]
        suffix = os.path.commonprefix([n[::-1] for n in names])[::-1]
        cut = [i for i, c in enumerate(suffix) if c in _SEPARATORS]
        suffix = suffix[cut[0]:] if cut else ""
        trimmed = [n[len(prefix): len(n) - len(suffix)].strip(_SEPARATORS) for n in names]
        if all(trimmed):
            names = trimmed
    unique: list[str] = []
    for name in (_identifier(n) for n in names):
        candidate, count = name, 2
        while candidate in unique:
            candidate, count = f"{name}_{count}", count + 1
        unique.append(candidate)
    return unique


def _label(model: str, stem: str) -> str:
    """The profile's name: the file's, unless the model's name says more (see the module docstring)."""
    def words(text: str) -> set[str]:
        return {w for w in re.split(r"[^a-z0-9]+", text.lower()) if w}

    if not model or model.lower().replace(" ", "_") in _GENERIC_NAMES:
        return stem
    if stem.lower() in _GENERIC_NAMES or words(model) > words(stem):
        return model
    return stem


def _identifier(text: str) -> str:
    name = re.sub(r"[^A-Za-z0-9_.\-]+", "_", text.strip()).strip("_") or "hand"
    return name if re.match(r"[A-Za-z_]", name) else f"h_{name}"
