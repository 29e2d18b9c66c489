#!/usr/bin/python3
"""The learning-ladder table: SR / RC / RW / AS of every run's evaluations against env steps.

Usage: /usr/bin/python3 bench/ladder_table.py DIR [--every N]

DIR holds run directories (any depth) written by `lidarad train`. For each run it prints one row
per evaluation (env step, SR %, RC %, RW mean, AS km/h), then a summary line: the first evaluation
with SR >= 90 %, the lowest SR of the evaluations after it, the best SR and the last one.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import eval_table  # noqa: E402  (the one metrics.jsonl reader)


def evaluations(run_dir):
    """The run's evaluation records in order (metrics.jsonl is read by eval_table.rows)."""
    return [rec for rec, _ in eval_table.rows(run_dir)]


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    root = Path(argv[1])
    runs = sorted(p.parent for p in root.rglob("metrics.jsonl"))
    if not runs:
        sys.exit(f"ladder_table: no run directories (metrics.jsonl) under {root}")
    summary = []
    for run in runs:
        evs = evaluations(run)
        name = str(run.relative_to(root))
        print(f"\n### {name}\n")
        print("| env step | SR % | RC % | RW | AS km/h |")
        print("|---:|---:|---:|---:|---:|")
        for e in evs:
            print(f"| {e['env_step']} | {100 * e['eval/success_rate']:.0f} | {100 * e['eval/route_completion']:.1f} | "
                  f"{e['eval/return']:.1f} | {e['eval/average_speed_kmh']:.1f} |")
        first = next((e for e in evs if e["eval/success_rate"] >= 0.9), None)
        after = [e["eval/success_rate"] for e in evs if first and e["env_step"] > first["env_step"]]
        best = max((e["eval/success_rate"] for e in evs), default=None)
        last = evs[-1] if evs else None
        summary.append((name, first["env_step"] if first else None, min(after) if after else None, best,
                        last["eval/success_rate"] if last else None, last["env_step"] if last else 0))
    print("\n| run | last step | first SR>=90% at | min SR after | best SR | last SR |")
    print("|---|---:|---:|---:|---:|---:|")
    pct = lambda v: "—" if v is None else f"{100 * v:.0f}"
    for name, first, low, best, last, step in summary:
        print(f"| {name} | {step} | {first if first is not None else '—'} | {pct(low)} | {pct(best)} | {pct(last)} |")


if __name__ == "__main__":
    main(sys.argv)
