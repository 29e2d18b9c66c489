#!/usr/bin/python3
"""What the world models' reward and continue heads predict on the replayed terminal rows, in
windows of env steps, as a Markdown table.

    /usr/bin/python3 -m analysis.terminal_heads [--window 12000] RUN_DIR [RUN_DIR ...]

Reads the train records of each RUN_DIR/metrics.jsonl that carry `wm/terminal_reward_pred`,
`wm/terminal_reward_abs_err`, `wm/terminal_p_cont` and `wm/terminal_rows` (docs/training.md; the
world-model agents log them since session 12) and prints, per run and window of env steps, their
means over the records logged in the window: reward predicted / |error| / P(continue) and the
terminal rows per batch that held one. A record at env step s falls in window floor((s - 1) / W),
so the record logged at 12000 closes the window 0-12k. A run without these keys has no rows.

Where the records also carry `imagine/alive_h` and `replay/alive_h` (since session 14: how often
the imagined and the replayed futures of the same start states survive the imagination horizon,
model/wm_agent.h HorizonSurvival), the last two columns give their window means; "—" otherwise.
"""
import argparse
import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from analysis.rundir import RunDirError, train_run_records  # noqa: E402

KEYS = ("wm/terminal_reward_pred", "wm/terminal_reward_abs_err", "wm/terminal_p_cont", "wm/terminal_rows")
SURVIVAL = ("imagine/alive_h", "replay/alive_h")  # optional: averaged over the records that have them


def windows(run_dir, window: int):
    """[(window start, window end, {key: mean})] in env steps, for the windows holding a record; the
    SURVIVAL keys appear where some record of the window has them."""
    sums, extra = {}, {}
    for rec in train_run_records(run_dir):
        if rec.get("type") != "train" or not all(k in rec for k in KEYS):
            continue
        w = (int(rec["env_step"]) - 1) // window
        acc = sums.setdefault(w, [0, {k: 0.0 for k in KEYS}])
        acc[0] += 1
        for k in KEYS:
            acc[1][k] += float(rec[k])
        for k in SURVIVAL:
            if k in rec:
                e = extra.setdefault((w, k), [0, 0.0])
                e[0] += 1
                e[1] += float(rec[k])
    out = []
    for w, (n, s) in sorted(sums.items()):
        means = {k: v / n for k, v in s.items()}
        means.update({k: extra[(w, k)][1] / extra[(w, k)][0] for k in SURVIVAL if (w, k) in extra})
        out.append((w * window, (w + 1) * window, means))
    return out


def table(run_dirs, window: int) -> str:
    out = ["| run | env steps | reward predicted | abs error | P(continue) | terminal rows / batch | "
           "imagined alive_H | replayed alive_H |",
           "|---|---|---|---|---|---|---|---|"]
    opt = lambda m, k: f"{m[k]:.3f}" if k in m else "—"  # noqa: E731
    for run_dir in run_dirs:
        for lo, hi, m in windows(run_dir, window):
            out.append(f"| {Path(run_dir).name} | {lo // 1000}-{hi // 1000}k | {m[KEYS[0]]:.2f} | {m[KEYS[1]]:.2f} | "
                       f"{m[KEYS[2]]:.2f} | {m[KEYS[3]]:.2f} | {opt(m, SURVIVAL[0])} | {opt(m, SURVIVAL[1])} |")
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m analysis.terminal_heads", description=__doc__.split("\n\n")[0])
    p.add_argument("run_dirs", nargs="+", help="lidarad train run directories")
    p.add_argument("--window", type=int, default=12000, help="window length in env steps (default 12000)")
    a = p.parse_args(argv)
    if a.window <= 0:
        p.error("--window must be > 0")
    try:
        print(table(a.run_dirs, a.window))
    except RunDirError as e:
        print(f"analysis.terminal_heads: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
