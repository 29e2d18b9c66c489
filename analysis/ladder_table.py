#!/usr/bin/python3
"""The learning-ladder table: SR / RC / RW / AS of every run's evaluations against env steps.

    /usr/bin/python3 -m analysis.ladder_table DIR [DIR ...]
    /usr/bin/python3 -m analysis.ladder_table --wide 6250 DIR [DIR ...]
    /usr/bin/python3 -m analysis.ladder_table --kind eval_averaged ...

Each DIR is a run directory written by `lidarad train` or holds some (any depth). For each run it
prints one row per evaluation (env step, SR %, RC %, RW mean, AS km/h, SD = mean |Δsteer| per step),
then a summary line: the first evaluation with SR >= 90 %, the lowest SR of the evaluations after
it, the best SR, the last one, and the lowest AS of the evaluations after 10k env steps (issue 12's
"never stands still": above 10 km/h).

`--wide EVERY` prints the runs' curves side by side instead: one row per run, one column per
nominal evaluation step k * EVERY (an evaluation at env step s goes to column round(s / EVERY)),
each cell the SR %, with the AS in km/h in brackets where it is below 10. Runs whose names differ
only in a trailing `_sN` (the seed) also get a row with their mean SR, in the columns every one of
them has.

`--kind` reads another evaluation of the runs: `eval_averaged` (the averaged actor of `lidarad
train --eval-averaged`), `eval_actor` (the actor itself, `--eval-actor`, where the recipe evaluates
the averaged actor) or `eval_stochastic` (the sampled policy of `--eval-stochastic`); the default
is the protocol's evaluation, `eval`.
"""
import argparse
import re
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


def named_runs(root: Path):
    """(name, run directory) of every run in or under `root`: the name is the path below `root`,
    or root's own name when it is a run."""
    if (root / "metrics.jsonl").is_file():
        return [(root.name, root)]
    runs = sorted(p.parent for p in root.rglob("metrics.jsonl"))
    if not runs:
        raise RunDirError(f"no run directories (metrics.jsonl) under {root}")
    return [(str(run.relative_to(root)), run) for run in runs]


SEED_SUFFIX = re.compile(r"^(.*)_s(\d+)$")


KINDS = ("eval", "eval_averaged", "eval_actor", "eval_stochastic")


def wide(named, every: int, kind: str = "eval") -> str:
    """The curves of the (name, run directory) pairs side by side (see the module's text)."""
    if every <= 0:
        raise ValueError("--wide needs a positive number of env steps")
    curves, groups = [], {}
    for name, run in named:
        cells = {}
        for e in (rec for rec, _ in rows(run, kind)):
            cells.setdefault(round(e["env_step"] / every), (100 * e["eval/success_rate"], e["eval/average_speed_kmh"]))
        curves.append((name, cells))
        m = SEED_SUFFIX.match(name)
        if m:
            groups.setdefault(m.group(1), []).append(cells)
    cols = sorted({c for _, cells in curves for c in cells if c > 0})
    if not cols:
        raise RunDirError("no evaluations in these runs")
    cols = list(range(cols[0], cols[-1] + 1))
    label = lambda c: f"{c * every / 1000:g}k"  # noqa: E731
    out = ["| run | " + " | ".join(label(c) for c in cols) + " |", "|---|" + "---:|" * len(cols)]
    for name, cells in curves:
        shown = [f"{cells[c][0]:.0f}" + (f" ({cells[c][1]:.1f})" if cells[c][1] < 10 else "") if c in cells else ""
                 for c in cols]
        out.append(f"| {name} | " + " | ".join(shown) + " |")
    for base, seeds in groups.items():
        if len(seeds) < 2:
            continue
        means = [f"{sum(s[c][0] for s in seeds) / len(seeds):.1f}" if all(c in s for s in seeds) else "" for c in cols]
        out.append(f"| {base}_s* (mean of {len(seeds)}) | " + " | ".join(means) + " |")
    return "\n".join(out)


def report(root: Path, kind: str = "eval") -> str:
    out, lines = [], []
    for name, run in named_runs(root):
        evs = [rec for rec, _ in rows(run, kind)]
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
    ap.add_argument("roots", nargs="+", metavar="DIR")
    ap.add_argument("--wide", type=int, metavar="EVERY", help="curves side by side, a column per EVERY env steps")
    ap.add_argument("--kind", choices=KINDS, default="eval",
                    help="which evaluation: the protocol's (eval, the default) or a diagnostic one")
    a = ap.parse_args(argv)
    if a.wide is not None and a.wide <= 0:
        ap.error("--wide needs a positive number of env steps")
    try:
        if a.wide is not None:
            print(wide([nr for root in a.roots for nr in named_runs(Path(root))], a.wide, a.kind))
        else:
            print("\n".join(report(Path(root), a.kind) for root in a.roots))
    except RunDirError as err:
        print(f"analysis.ladder_table: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
