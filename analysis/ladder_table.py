#!/usr/bin/python3
"""The learning-ladder table: SR / RC / RW / AS of every run's evaluations against env steps.

    /usr/bin/python3 -m analysis.ladder_table DIR

DIR holds run directories (any depth) written by `lidarad train`. For each run it prints one row
per evaluation (env step, SR %, RC %, RW mean, AS km/h, SD = mean |Δsteer| per step), then a summary
line: the first evaluation with SR >= 90 %, the lowest SR of the evaluations after it, the best SR,
the last one, and the lowest AS of the evaluations after 10k env steps (issue 12's "never stands
still": above 10 km/h).
"""
import argparse
import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from analysis.eval_table import rows  # noqa: E402
from analysis.rundir import RunDirError  # noqa: E402


STILL_AFTER = 10000  # env steps after which the lowest AS is reported


def summary(evs):
    """(first step with SR >= 90 %, lowest SR after it, best SR, last SR, last step, lowest AS in
    km/h after STILL_AFTER env steps); None where there is nothing to report."""
    first = next((e for e in evs if e["eval/success_rate"] >= 0.9), None)
    after = [e["eval/success_rate"] for e in evs if first and e["env_step"] > first["env_step"]]
    best = max((e["eval/success_rate"] for e in evs), default=None)
    last = evs[-1] if evs else None
    speeds = [e["eval/average_speed_kmh"] for e in evs if e["env_step"] > STILL_AFTER]
    return (first["env_step"] if first else None, min(after) if after else None, best,
            last["eval/success_rate"] if last else None, last["env_step"] if last else 0,
            min(speeds) if speeds else None)


def report(root: Path) -> str:
    runs = sorted(p.parent for p in root.rglob("metrics.jsonl"))
    if not runs:
        raise RunDirError(f"no run directories (metrics.jsonl) under {root}")
    out, lines = [], []
    for run in runs:
        evs = [rec for rec, _ in rows(run)]
        name = str(run.relative_to(root))
        out += [f"\n### {name}\n", "| env step | SR % | RC % | RW | AS km/h | SD |", "|---:|---:|---:|---:|---:|---:|"]
        for e in evs:
            sd = e.get("eval/steering_delta")
            out.append(f"| {e['env_step']} | {100 * e['eval/success_rate']:.0f} | {100 * e['eval/route_completion']:.1f} | "
                       f"{e['eval/return']:.1f} | {e['eval/average_speed_kmh']:.1f} | "
                       f"{'—' if sd is None else f'{sd:.3f}'} |")
        lines.append((name,) + summary(evs))
    out += [f"\n| run | last step | first SR>=90% at | min SR after | best SR | last SR | min AS after {STILL_AFTER // 1000}k |",
            "|---|---:|---:|---:|---:|---:|---:|"]
    pct = lambda v: "—" if v is None else f"{100 * v:.0f}"  # noqa: E731
    for name, first, low, best, last, step, slow in lines:
        out.append(f"| {name} | {step} | {first if first is not None else '—'} | {pct(low)} | {pct(best)} | {pct(last)} | "
                   f"{'—' if slow is None else f'{slow:.1f}'} |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m analysis.ladder_table", description=__doc__.split("\n\n")[0])
    ap.add_argument("root", metavar="DIR")
    a = ap.parse_args(argv)
    try:
        print(report(Path(a.root)))
    except RunDirError as err:
        print(f"analysis.ladder_table: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
