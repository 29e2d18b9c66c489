"""Figures of an experiment's runs (PNG, PDF and SVG with its text kept as text; matplotlib, headless):

    /usr/bin/python3 -m analysis.figures EXPERIMENT.yaml [--budget NAME] [--out-root DIR] [--dest DIR]

  curves_<scenario>.png/pdf   return and SR against env steps: mean over seeds and a min-max band
                              (the training evaluations of metrics.jsonl), one line per method
  spectrum.png/pdf            the table's metrics per method, each normalised to the best method
                              (the paper's ablation spectrum; kinds ablation and horizon)
  horizon.png/pdf             SR and RW against the ARC-CL horizon K (kind horizon; labels K<n>)
  density.png/pdf             SR per test density, grouped bars per method and scenario
                              (kind generalization)

Each figure is written once per format; a figure whose runs have no data yet is skipped with a
line that says so.
"""
import argparse
import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis import experiment as exp_mod  # noqa: E402
from analysis import tables  # noqa: E402
from analysis.run import REPO, plan  # noqa: E402
from analysis.rundir import RunDirError, eval_records  # noqa: E402


# SVG keeps its text as text, so the figures' labels can be read back (tests/analysis)
matplotlib.rcParams["svg.fonttype"] = "none"
FORMATS = ("png", "pdf", "svg")


def save(fig, dest: Path, name: str):
    for ext in FORMATS:
        fig.savefig(dest / f"{name}.{ext}", dpi=120, bbox_inches="tight")
    plt.close(fig)
    return [dest / f"{name}.{ext}" for ext in FORMATS]


def curves(e, budget, out_root, dest):
    """Per scenario: eval return and SR (%) against env steps, mean and min-max band over seeds."""
    written = []
    runs = plan(e, budget, out_root)
    for sc in [Path(s).stem for s in e.scenarios]:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        drawn = False
        for m in e.methods:
            if not m.learned:
                continue
            per_seed = [eval_records(r.train_dir) for r in runs if r.scenario_name == sc and r.method.label == m.label]
            per_seed = [recs for recs in per_seed if recs]
            if not per_seed:
                continue
            steps = sorted({rec["env_step"] for recs in per_seed for rec in recs})
            for ax, key, scale in [(axes[0], "eval/return", 1.0), (axes[1], "eval/success_rate", 100.0)]:
                # each seed's curve on the common steps (its last value held), then mean and band
                ys = np.array([np.interp(steps, [r["env_step"] for r in recs], [scale * r[key] for r in recs])
                               for recs in per_seed])
                line, = ax.plot(steps, ys.mean(axis=0), label=f"{m.label} ({len(per_seed)} seed{'' if len(per_seed) == 1 else 's'})")
                ax.fill_between(steps, ys.min(axis=0), ys.max(axis=0), color=line.get_color(), alpha=0.2)
            drawn = True
        if not drawn:
            plt.close(fig)
            print(f"analysis.figures: no training evaluations yet for {sc}: curves skipped")
            continue
        axes[0].set(xlabel="env steps", ylabel="evaluation return", title=f"{sc}: return")
        axes[1].set(xlabel="env steps", ylabel="success rate (%)", title=f"{sc}: success rate", ylim=(-2, 102))
        axes[0].legend(fontsize=8)
        written += save(fig, dest, f"curves_{sc}")
    return written


def spectrum(t, dest):
    """Each metric of the table per method, normalised by the largest |mean| of that metric."""
    labels = [row["name"][0] for row in t["rows"]]
    metrics = [c[-1] for c in t["columns"]]
    vals = np.array([[c.get("mean", np.nan) for c in row["cells"]] for row in t["rows"]], dtype=float)
    if np.all(np.isnan(vals)):
        print("analysis.figures: no finished runs: spectrum skipped")
        return []
    scale = np.nanmax(np.abs(vals), axis=0)
    scale[~(scale > 0)] = 1.0
    fig, ax = plt.subplots(figsize=(1.2 * len(metrics) + 3, 4))
    width = 0.8 / len(labels)
    x = np.arange(len(metrics))
    for i, lab in enumerate(labels):
        ax.bar(x + i * width, vals[i] / scale, width, label=lab)
    ax.set_xticks(x + 0.4 - width / 2, metrics)
    ax.set(ylabel="value / best |value| of the metric", title=f"{t['experiment']}: metric spectrum")
    ax.legend(fontsize=8)
    return save(fig, dest, "spectrum")


def horizon(t, dest):
    ks, sr, rw = [], [], []
    metrics = [c[-1] for c in t["columns"]]
    for row in t["rows"]:
        m = re.fullmatch(r"K(\d+)", row["name"][0])
        if not m:
            continue
        cells = dict(zip(metrics, row["cells"]))
        ks.append(int(m.group(1)))
        sr.append(cells.get("SR", {}).get("mean", np.nan))
        rw.append(cells.get("RW", {}).get("mean", np.nan))
    if not ks or np.all(np.isnan(sr)):
        print("analysis.figures: no finished K runs: horizon skipped")
        return []
    order = np.argsort(ks)
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.plot(np.array(ks)[order], np.array(sr)[order], "o-", label="SR (%)")
    ax.set(xlabel="ARC-CL horizon K", ylabel="success rate (%)", title=f"{t['experiment']}: horizon sweep", ylim=(0, 100))
    ax2 = ax.twinx()
    ax2.plot(np.array(ks)[order], np.array(rw)[order], "s--", color="tab:orange", label="RW")
    ax2.set_ylabel("reward")
    return save(fig, dest, "horizon")


def density(t, dest):
    """SR against test density: one group of bars per scenario and density, one bar per method."""
    methods = sorted({c[0] for c in t["columns"]}, key=[c[0] for c in t["columns"]].index)
    metric = "SR" if any(c[-1] == "SR" for c in t["columns"]) else t["columns"][0][-1]
    idx = [i for i, c in enumerate(t["columns"]) if c[-1] == metric]
    groups = [" ".join(row["name"]) for row in t["rows"]]
    vals = np.array([[row["cells"][i].get("mean", np.nan) for i in idx] for row in t["rows"]], dtype=float)
    if np.all(np.isnan(vals)):
        print("analysis.figures: no finished runs: density bars skipped")
        return []
    fig, ax = plt.subplots(figsize=(1.1 * len(groups) + 3, 4))
    width = 0.8 / len(methods)
    x = np.arange(len(groups))
    for j, m in enumerate(methods):
        ax.bar(x + j * width, vals[:, j], width, label=m)
    ax.set_xticks(x + 0.4 - width / 2, groups, rotation=30, ha="right")
    ax.set(ylabel=f"{metric}" + (" (%)" if metric in ("SR", "RC") else ""), title=f"{t['experiment']}: by test density")
    if metric in ("SR", "RC"):
        ax.set_ylim(0, 100)  # percentages: an all-zero row still shows its scale
    ax.legend(fontsize=8)
    return save(fig, dest, "density")


def make_all(e, budget, out_root: Path, dest: Path):
    dest.mkdir(parents=True, exist_ok=True)
    t = tables.build(e, budget, out_root)
    written = []
    if any(m.learned for m in e.methods):
        written += curves(e, budget, out_root, dest)
    if t["kind"] in ("ablation", "horizon"):
        written += spectrum(t, dest)
    if t["kind"] == "horizon":
        written += horizon(t, dest)
    if t["kind"] == "generalization":
        written += density(t, dest)
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m analysis.figures", description=__doc__.split("\n\n")[0])
    ap.add_argument("experiment")
    ap.add_argument("--budget")
    ap.add_argument("--out-root", default=str(REPO / "runs" / "experiments"))
    ap.add_argument("--dest", help="folder for the figures (default: the experiment's run folder /figures)")
    a = ap.parse_args(argv)
    loaded = exp_mod.load_for_command(a.experiment, a.budget)
    if loaded is None:
        return 2
    e, budget = loaded
    dest = Path(a.dest) if a.dest else Path(a.out_root) / e.name / budget.name / "figures"
    try:
        for p in make_all(e, budget, Path(a.out_root), dest):
            print(f"analysis.figures: wrote {p}")
    except RunDirError as err:
        print(f"analysis.figures: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
