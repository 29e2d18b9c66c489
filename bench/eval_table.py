#!/usr/bin/python3
"""Evaluation results of `lidarad train` runs against env steps, as a Markdown table.

Usage: /usr/bin/python3 bench/eval_table.py RUN_DIR [RUN_DIR ...]

Reads each RUN_DIR/metrics.jsonl (records with "type": "eval") and prints one row per run and
evaluation: env step, return mean +- std, success rate and route completion (both in %), and the
run's update rate at that point (from the train record logged just before the evaluation).
"""
import json
import sys
from pathlib import Path


def rows(run_dir):
    path = Path(run_dir) / "metrics.jsonl"
    if not path.is_file():
        sys.exit(f"eval_table: {path}: no such file (expected a lidarad train run directory)")
    last_train = {}
    with path.open() as f:
        for line_no, line in enumerate(f, 1):
            try:
                rec = json.loads(line)
            except json.JSONDecodeError as e:
                sys.exit(f"eval_table: {path}:{line_no}: not JSON ({e})")
            if rec.get("type") == "train":
                last_train = rec
            elif rec.get("type") == "eval":
                yield rec, last_train


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(argv) >= 2 else 2
    print("| run | env step | return | SR % | RC % | updates | updates/s |")
    print("|---|---|---|---|---|---|---|")
    for run_dir in argv[1:]:
        name = Path(run_dir).name
        seen = set()
        for ev, tr in rows(run_dir):
            step = ev["env_step"]
            if step in seen:  # a resumed or finished run may evaluate the same step twice
                continue
            seen.add(step)
            print(f"| {name} | {step} | {ev['eval/return']:.1f} ± {ev['eval/return_std']:.1f} | "
                  f"{100 * ev['eval/success_rate']:.0f} | {100 * ev['eval/route_completion']:.1f} | "
                  f"{tr.get('updates', 0)} | {tr.get('updates_per_second', 0):.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
