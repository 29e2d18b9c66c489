#!/usr/bin/python3
"""Evaluation results of `lidarad train` runs against env steps, as a Markdown table.

    /usr/bin/python3 -m analysis.eval_table RUN_DIR [RUN_DIR ...]

Reads each RUN_DIR/metrics.jsonl (records with "type": "eval") and prints one row per run and
evaluation: env step, return mean +- std, success rate and route completion (both in %), and the
run's update count and rate at that point (from the train record logged just before the evaluation).
"""
import argparse
import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from analysis.rundir import RunDirError, train_run_records  # noqa: E402


def rows(run_dir, kind: str = "eval"):
    """(eval record, the train record logged before it) for each evaluation of the run, once per
    env step (a resumed or finished run may evaluate the same step twice: the first is kept).
    `kind` picks the evaluation: "eval" (the protocol's), or a diagnostic one of `lidarad train`,
    "eval_averaged" (--eval-averaged), "eval_actor" (--eval-actor) or "eval_stochastic"
    (--eval-stochastic), whose keys come
    back renamed to eval/... so that every reader handles them alike."""
    last_train, seen = {}, set()
    prefix = kind + "/"
    for rec in train_run_records(run_dir):
        if rec.get("type") == "train":
            last_train = rec
        elif rec.get("type") == kind and rec.get("env_step") not in seen:
            seen.add(rec.get("env_step"))
            yield {("eval/" + k[len(prefix):] if k.startswith(prefix) else k): v for k, v in rec.items()}, last_train


def table(run_dirs) -> str:
    out = ["| run | env step | return | SR % | RC % | updates | updates/s |", "|---|---|---|---|---|---|---|"]
    for run_dir in run_dirs:
        name = Path(run_dir).name
        for ev, tr in rows(run_dir):
            out.append(f"| {name} | {ev['env_step']} | {ev['eval/return']:.1f} ± {ev['eval/return_std']:.1f} | "
                       f"{100 * ev['eval/success_rate']:.0f} | {100 * ev['eval/route_completion']:.1f} | "
                       f"{tr.get('updates', 0)} | {tr.get('updates_per_second', 0):.2f} |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m analysis.eval_table", description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dirs", nargs="+", metavar="RUN_DIR")
    a = ap.parse_args(argv)
    try:
        print(table(a.run_dirs))
    except RunDirError as err:
        print(f"analysis.eval_table: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
