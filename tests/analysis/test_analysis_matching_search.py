"""The bounded search of `feasibility` gives what trying every permutation gives."""
from __future__ import annotations

import random
import time
from itertools import permutations

import pytest

from analysis_helpers import small
from primdsl.analysis import requirements
from primdsl.analysis.matching import (PALM, _finger_shortfalls, _hand_wide, _needed, _pair_shortfalls, _same_name,
                                       feasibility)
from primdsl.hands import Finger, HandProfile
from primdsl.hands.profile import Arm

MOTIONS = [("fixed", 0, None), ("line", 1, "x"), ("line", 1, "z"), ("xz", 2, None), ("xy", 2, None),
           ("3d", 3, None), ("3d", 2, None)]


def random_hand(rng: random.Random, n: int) -> HandProfile:
    fingers = []
    for i in range(n):
        motion, dof, axis = rng.choice(MOTIONS)
        name = rng.choice(["f1", "f2", "f3", "th", "ff"]) + f"_{i}" if rng.random() < 0.8 else ("f1", "f2", "f3")[i % 3]
        if any(f.name == name for f in fingers):
            name = f"x{i}"
        fingers.append(Finger(name=name, joints=tuple(f"{name}_j{k}" for k in range(dof)), dof=dof, motion=motion,
                              axis=axis, sensing=rng.choice(["ft6", "none", "tactile"]),
                              max_force=rng.choice([None, 1.0, 10.0]), source="test"))
    moving = [f.name for f in fingers if f.dof]
    coupled = []
    while len(moving) >= 2 and rng.random() < 0.5:
        a, b = rng.sample(moving, 2)
        moving = [m for m in moving if m not in (a, b)]
        coupled.append((a, b))
    return HandProfile(name="h", title="t", kind="multi_fingered", source="t", finger=fingers, coupled=coupled)


def brute(req, profile):
    """The old search: every permutation, the least key, the first on a tie."""
    task = list(req.fingers)
    cands = list(profile.fingers)
    if any(n.fixed and not n.force_sensor for n in req.fingers.values()):
        cands.append(PALM)
    best = None
    for chosen in permutations(cands, len(task)):
        mapping = dict(zip(task, chosen))
        palm = PALM in chosen
        sf = _hand_wide(req, profile, 1 if palm else 0)
        for name, finger in mapping.items():
            sf += _finger_shortfalls(name, req.fingers[name], finger, profile, None)
        sf += _pair_shortfalls(req, mapping, profile)
        surplus = sum(max(f.dof - _needed(req.fingers[n]), 0) for n, f in mapping.items())
        same = sum(_same_name(n, f.name) for n, f in mapping.items())
        key = (len(sf), -same, surplus, palm)
        if best is None or key < best[0]:
            best = (key, {n: f.name for n, f in mapping.items()}, [s.text for s in sf])
    return best


TASKS = [("Press1(f1), Support2(env)/Search3(f2)", "Grasp12(f1, f2)"),
         ("Grasp123(f1, f2, f3)", "Press1(f1), Support2(env)/Search3(f2)/Support3(f3)"),
         ("Grasp12(f1, f2), Press3(f1, f2)",)]


@pytest.mark.parametrize("task", range(len(TASKS)))
def test_the_search_equals_every_permutation(task: int) -> None:
    fingers = ("f1", "f2", "f3") if task == 1 else ("f1", "f2")
    req = requirements(small(*TASKS[task], fingers=fingers))
    rng = random.Random(task)
    sizes = [3, 4, 5, 13] if len(fingers) == 3 else [3, 4, 5, 14, 16]  # over 12: the pruned search
    for case in range(30 if len(fingers) == 3 else 60):
        hand = random_hand(rng, rng.choice(sizes))
        answer = feasibility(req, hand)
        _, mapping, unmet = brute(req, hand)
        assert (answer.mapping or answer.near_miss) == mapping, (case, hand)
        assert sorted(answer.unmet) == sorted(unmet)


def test_a_thousand_fingers_take_about_as_long_per_finger_as_a_hundred() -> None:
    req = requirements(small(*TASKS[0]))

    def hand(n: int) -> HandProfile:
        decoys = [Finger(name=f"d{i}", joints=(f"d{i}_j",), dof=1, motion="line", axis="x", sensing="none",
                         source="t") for i in range(n - 2)]
        real = [Finger(name="a", dof=0, motion="fixed", sensing="ft6", source="t"),
                Finger(name="b", joints=("b1", "b2"), dof=2, motion="xz", sensing="ft6", source="t")]
        return HandProfile(name="h", title="t", kind="multi_fingered", source="t", finger=decoys + real,
                           arm=Arm(name="arm", control="position", source="t"),
                           coupled=[(f"d{i}", f"d{i + 1}") for i in range(0, n - 3, 10)])

    times = {}
    for n in (100, 1000):
        profile = hand(n)
        best = float("inf")
        for _ in range(5):  # the best of five: the machine is shared
            t0 = time.perf_counter()
            answer = feasibility(req, profile)
            best = min(best, time.perf_counter() - t0)
        times[n] = best
        assert answer.mapping == {"f1": "a", "f2": "b"}
    assert times[1000] < 30 * times[100] + 0.1  # near-linear: 10x the fingers, not 100x the time
