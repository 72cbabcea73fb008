"""Python bytecodes per control tick, by function or by state: the exact count of the work.

    python bench/bytecodes.py [cap|towel|sheet|pinch|peg ...] [--seed 0] [--states DIR]
                              [--by-state] [--state NAME] [--top 20]

Runs one episode of the task (as `bench/controller_cost.py` records it: mj_step replaced
by copying the recorded state in) under `sys.settrace` with opcode events and counts the
bytecodes each function executes, divided by the episode's ticks. Unlike a time or an
instruction count, the number does not move with the machine's load or memory layout, so
it says exactly whether a change took work out of a tick (though not what a bytecode
costs: a call into C counts one). The harness' own functions (the fake mj_step and the
scene hooks it leaves out) are listed but not summed. ``--by-state`` gives the ticks
and bytecodes per tick of each state, ``--state NAME`` the functions within one.
"""
from __future__ import annotations

import argparse
import collections
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

import controller_cost  # noqa: E402

HARNESS = ("controller_cost.py", "bytecodes.py")


def count(which: str, seed: int, states: Path | None, by_state: bool, only: str | None):
    """(ticks, Counter of bytecodes by key, Counter of ticks by state)."""
    import mujoco

    from primdsl.runtime.interpreter import run_program

    p, ticks, _success, rows = controller_cost.recorded(which, seed, states)
    be = controller_cost._fake_backend(p, seed, rows)
    counts: collections.Counter = collections.Counter()
    state_ticks: collections.Counter = collections.Counter()

    def tracer(frame, event, arg):
        frame.f_trace_opcodes = True
        frame.f_trace_lines = False
        co = frame.f_code
        key = (co.co_filename.rsplit("/", 1)[-1], co.co_name, co.co_firstlineno)

        def local(frame, event, arg):
            if event == "opcode":
                if by_state:
                    counts[be.state] += 1
                elif only is None or be.state == only:
                    counts[key] += 1
            return local
        return local

    step = be.step

    def counted_step() -> None:
        state_ticks[be.state] += 1
        step()

    be.step = counted_step  # type: ignore[method-assign]
    real = mujoco.mj_step
    mujoco.mj_step = controller_cost._Fake(rows)
    sys.settrace(tracer)
    try:
        r = run_program(p.program, be, wall_limit=1200.0)
    finally:
        sys.settrace(None)
        mujoco.mj_step = real
    if r.ticks != ticks:
        raise SystemExit(f"the counted episode took {r.ticks} ticks, the recorded one {ticks}: not the same path")
    return ticks, counts, state_ticks


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("which", nargs="*", default=list(controller_cost.DEFAULT))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--states", type=Path, help="keep the recorded states here (read back when there)")
    ap.add_argument("--by-state", action="store_true")
    ap.add_argument("--state", help="count only the functions run in this state")
    ap.add_argument("--top", type=int, default=20)
    args = ap.parse_args(argv)
    for which in args.which:
        ticks, counts, state_ticks = count(which, args.seed, args.states, args.by_state, args.state)
        task, hand = controller_cost.TASKS[which]
        if args.by_state:
            total = sum(counts.values())
            print(f"{task} on {hand}, seed {args.seed}: {ticks} ticks, {total / ticks:.1f} bytecodes a tick "
                  "(with the counting step's own)")
            for s, n in state_ticks.most_common(args.top):
                print(f"  {s:32s} {n:6d} ticks {counts[s] / n:7.1f} a tick")
            continue
        n = state_ticks[args.state] if args.state else ticks
        own = sum(v for k, v in counts.items() if k[0] not in HARNESS)
        where = f" in state {args.state} ({n} ticks)" if args.state else ""
        print(f"{task} on {hand}, seed {args.seed}, {ticks} ticks{where}: {own / max(n, 1):.1f} bytecodes a tick")
        for k, v in counts.most_common(args.top):
            mark = " (harness)" if k[0] in HARNESS else ""
            print(f"  {v / max(n, 1):7.1f}  {k[0]}:{k[2]} {k[1]}{mark}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
