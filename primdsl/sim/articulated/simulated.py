"""The hand profile an articulated simulation offers the analysis (no mujoco import here).

An MJCF model imported by `primdsl.hands.import_mjcf` describes the hand alone. Simulated,
it is carried by the rig's arm, so `simulated_profile` adds an ``[arm]`` (force
controlled: the arm's axes take position, force and impedance commands as the rig's do);
with ``tip_sensors`` every finger without force sensing gets the 3-axis fingertip
contact force sensor the simulation adds (counted as ``tactile``: a net contact force at
the fingertip), so feasibility counts it and the report says it was added.
"""
from __future__ import annotations

from pathlib import Path

from primdsl.hands.profile import Arm, HandProfile

TIP_SENSOR_SOURCE = "a 3-axis fingertip contact force sensor added in simulation (--tip-sensors)"


def is_model(hand: str | Path) -> bool:
    """True for an MJCF model path (what ``--hand`` simulates as articulated bodies)."""
    return str(hand).lower().endswith((".xml", ".mjcf"))


def simulated_profile(profile: HandProfile, *, tip_sensors: bool, arm: bool = True) -> HandProfile:
    """`profile` as the simulation offers it: with the simulated arm, and with the added
    fingertip sensors when asked (module docstring)."""
    fingers = profile.fingers
    if tip_sensors:
        fingers = tuple(f if f.force_sensing else f.model_copy(update={
            "sensing": "tactile", "source": f"{f.source}; {TIP_SENSOR_SOURCE}"}) for f in fingers)
    update: dict = {"fingers": fingers}
    if arm and profile.arm is None:
        update["arm"] = Arm(name="simulated arm", control="force",
                            source="the simulation's gravity-compensated Cartesian arm carrying the palm")
    return profile.model_copy(update=update)


def sensor_finger_names(profile: HandProfile) -> list[str]:
    """The profile fingers that had no force sensing of their own (they get a tip sensor)."""
    return [f.name for f in profile.fingers if not f.force_sensing]
