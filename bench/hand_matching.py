"""Time `hand_mapping` of the towel task on synthetic hands of 10 to 1,000 fingers.

Each hand has the fig6_minimal fingers (a fixed finger and a 2-DOF x-z finger, both with
force sensing) among decoys (1-DOF line fingers without force sensing, every fourth pair
coupled), the real fingers last, so the search has to look at all of them. Prints the
time of one `hand_mapping` per size and the ratio to the 10-finger hand.

    python bench/hand_matching.py [--sizes 10,80,160,1000]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import primdsl
from primdsl.analysis import hand_mapping
from primdsl.hands import Finger, HandProfile
from primdsl.hands.profile import Arm

ROOT = Path(__file__).resolve().parents[1]


def big_hand(n: int) -> HandProfile:
    fingers = [Finger(name=f"d{i}", joints=(f"d{i}_j",), dof=1, motion="line", axis="xyz"[i % 3],
                      sensing="motor_current", source="decoy") for i in range(n - 2)]
    fingers += [Finger(name="fixed", dof=0, motion="fixed", sensing="ft6", source="fig6 finger 1"),
                Finger(name="mover", joints=("m1", "m2"), dof=2, motion="xz", sensing="ft6", source="fig6 finger 2")]
    coupled = [(f"d{i}", f"d{i + 1}") for i in range(0, n - 3, 8)]
    return HandProfile(name=f"hand{n}", title="synthetic", kind="multi_fingered", source="bench",
                       arm=Arm(name="an arm", control="position", source="bench"),
                       finger=fingers, coupled=coupled)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="10,80,160,1000")
    args = ap.parse_args()
    doc = primdsl.load(ROOT / "tasks" / "towel_picking.prim")
    base = None
    for n in (int(x) for x in args.sizes.split(",")):
        hand = big_hand(n)
        t0 = time.perf_counter()
        res = hand_mapping(doc, hand)
        dt = time.perf_counter() - t0
        base = base or dt
        print(f"{n:5d} fingers: {dt:7.3f} s  (x{dt / base:6.1f})  mapping {res.mapping}")


if __name__ == "__main__":
    main()
