"""`primdsl tune FILE --hand H --param NAME=LOW..HIGH ... --budget TRIALS`: Optuna (extra
``[tune]``) searches the values that maximise the lower bound of the 95 % Wilson interval
of success. Each candidate runs the same `--trials` seeds; the study stops before it
would spend more than the budget. Prints the best values with their units, the --set
line that reproduces them, and each parameter's importance (PED-ANOVA)."""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from .common import EXIT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, missing_extra
from .run import add_engine_options, add_task_options

HELP = "search parameter values for the most robust success (Optuna, extra [tune])"


def configure(t: argparse.ArgumentParser) -> None:
    t.set_defaults(func=run)
    t.add_argument("file", metavar="FILE", help="a task file")
    add_task_options(t)
    t.add_argument("--param", action="append", default=[], required=True, metavar="NAME=LOW..HIGH",
                   help="a parameter to search between LOW and HIGH, with units (e.g. 'f_grasp=2 N..10 N'); repeatable")
    t.add_argument("--budget", type=int, required=True, metavar="TRIALS",
                   help="the most simulated trials the study may spend")
    t.add_argument("--trials", type=int, default=10, metavar="T", help="seeds per candidate (default 10)")
    t.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the first trial, and of the sampler")
    t.add_argument("--wall-limit", type=float, default=None, metavar="SEC", help="wall seconds a trial may take")
    t.add_argument("--format", choices=("text", "json"), default="text")
    add_engine_options(t)


def run(args: argparse.Namespace) -> int:
    from .sweep import prepare

    try:
        import optuna
    except ImportError:
        return missing_extra("primdsl tune", "tune", "optuna")
    n_params = len(args.param)
    if args.budget < n_params:
        print(f"primdsl tune: a budget of {args.budget} trials is below the number of parameters ({n_params})",
              file=sys.stderr)
        return EXIT_USAGE
    if args.trials >= 1 and args.budget // args.trials < n_params:
        print(f"primdsl tune: a budget of {args.budget} trials at --trials {args.trials} a candidate evaluates "
              f"{args.budget // args.trials} candidates, fewer than the {n_params} parameters: raise --budget or "
              "lower --trials", file=sys.stderr)
        return EXIT_USAGE
    got, status = prepare(args, "tune", grid=False)
    if got is None:
        return status
    ranges, base, faults, jobs = got
    return _study(args, optuna, ranges, faults, jobs)


def _study(args: argparse.Namespace, optuna: Any, ranges: list, faults: Any, jobs: int) -> int:
    from primdsl.sim.engines import EngineError, open_engine
    from primdsl.sim.run import WALL_LIMIT, wilson
    from primdsl.sim.sweep import Interrupted, SweepInputError, fmt_value, plan_points, run_points

    from .term import Bar

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    dists = {r.name: optuna.distributions.FloatDistribution(r.low, r.high) for r in ranges}
    study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=args.seed))
    candidates = args.budget // args.trials
    rows: list[dict[str, Any]] = []
    spent = 0
    interrupted = False
    bar = Bar(candidates * args.trials, "candidates' trials", enabled=not args.no_progress)
    try:
        with bar, open_engine(args.engine, jobs if jobs > 1 else 1, address=args.address) as eng:
            for _ in range(candidates):
                trial = study.ask(dists)
                values = {r.name: float(f"{trial.params[r.name]:.4g}") for r in ranges}
                try:
                    plans = plan_points(args.file, args.hand, ranges, [values], args.scene, args.set,
                                        rig=args.rig, tip_sensors=args.tip_sensors)
                except SweepInputError as exc:  # e.g. a value the hand cannot exert
                    study.tell(trial, state=optuna.trial.TrialState.FAIL)
                    rows.append({"number": trial.number, "values": values, "trials": 0, "successes": 0,
                                 "success_rate": 0.0, "lower_bound": 0.0, "problem": str(exc)})
                    continue
                try:
                    res = run_points(plans, ranges, [values], seed=args.seed, trials=args.trials, faults=faults,
                                     engine=args.engine, eng=eng, on_trial=lambda v, r: bar.advance(r.success),
                                     wall_limit=args.wall_limit or WALL_LIMIT)
                except Interrupted as exc:
                    res, interrupted = exc.summary, True
                pt = res.points[0]
                spent += pt.trials
                lb = wilson(pt.successes, pt.trials)[0] if pt.trials else 0.0
                if interrupted:
                    break
                study.tell(trial, lb)
                rows.append({"number": trial.number, "values": values, "trials": pt.trials,
                             "successes": pt.successes, "success_rate": round(pt.successes / pt.trials, 6),
                             "lower_bound": round(lb, 6), "failures": pt.to_dict()["failures"]})
    except KeyboardInterrupt:
        interrupted = True
    except EngineError as exc:
        print(f"primdsl tune: {exc}", file=sys.stderr)
        return EXIT_ERRORS
    done = [r for r in rows if r["trials"]]
    if not done:
        print("primdsl tune: no candidate finished", file=sys.stderr)
        return EXIT_INTERRUPTED if interrupted else EXIT_ERRORS
    best = max(done, key=lambda r: (r["lower_bound"], r["success_rate"], -r["number"]))
    by_name = {r.name: r for r in ranges}
    best_units = {k: f"{fmt_value(v)} {by_name[k].unit}".rstrip() for k, v in best["values"].items()}
    set_line = " ".join(f"--set '{by_name[k].setting(v)}'" for k, v in best["values"].items())
    importance, why = _importance(optuna, study, [r.name for r in ranges])
    out = {"task": str(args.file), "hand": args.hand, "faults": args.faults or "none",
           "seeds": [args.seed, args.seed + args.trials - 1], "budget": args.budget, "trials": spent,
           "best": best_units, "lower_bound": best["lower_bound"], "success_rate": best["success_rate"],
           "successes": best["successes"], "set": set_line, "importance": importance,
           "interrupted": interrupted, "study": rows}
    if args.format == "json":
        print(json.dumps(out, indent=2))
    else:
        print(_text(out, ranges, why))
    return EXIT_INTERRUPTED if interrupted else EXIT_OK


def _importance(optuna: Any, study: Any, names: list[str]) -> tuple[dict[str, float], str]:
    """Each parameter's share of the variation of the objective (PED-ANOVA), or why not."""
    if len(names) == 1:
        return {names[0]: 1.0}, ""
    try:
        from optuna.importance import PedAnovaImportanceEvaluator, get_param_importances

        imp = get_param_importances(study, evaluator=PedAnovaImportanceEvaluator(), normalize=True)
    except Exception as exc:  # too few complete candidates, all equal, ...
        return {}, f"not computable from {len(study.trials)} candidates ({type(exc).__name__})"
    return {k: round(float(v), 4) for k, v in imp.items()}, ""


def _text(out: dict[str, Any], ranges: list, why: str) -> str:
    from .term import table

    names = [r.name for r in ranges]
    units = {r.name: r.unit for r in ranges}
    lines = [f"{out['task']} on {out['hand']}, faults {out['faults']}: {len(out['study'])} candidates, "
             f"{out['trials']} of {out['budget']} trials, seeds {out['seeds'][0]}-{out['seeds'][1]} each"]
    if out["interrupted"]:
        lines.append("  interrupted: the best of the candidates that finished")
    rows = [[str(r["number"]), *(f"{r['values'][n]:g}" for n in names), f"{r['successes']}/{r['trials']}",
             f"{100 * r['lower_bound']:.1f} %"] for r in out["study"]]
    heads = ["#", *(f"{n} ({units[n]})" if units[n] else n for n in names), "successes", "lower bound"]
    lines.append(table(heads, rows, right=tuple(range(len(heads)))))
    lines.append("best: " + ", ".join(f"{k} = {v}" for k, v in out["best"].items())
                 + f": {out['successes']} successes, lower bound of the 95 % interval {100 * out['lower_bound']:.1f} %")
    lines.append(f"reproduce: {out['set']}")
    if out["importance"]:
        lines.append("importance: " + ", ".join(f"{k} {100 * v:.0f} %" for k, v in out["importance"].items()))
    elif why:
        lines.append(f"importance: {why}")
    return "\n".join(lines)
