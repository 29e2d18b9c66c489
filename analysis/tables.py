"""Tables of an experiment's runs: Markdown and LaTeX (booktabs, the paper's layout), each cell the
mean +- standard deviation over seeds with a 95 % bootstrap interval of the mean, and a manifest
(manifest.json) that ties every cell to the run folders it averages.

    /usr/bin/python3 -m analysis.tables EXPERIMENT.yaml [--budget NAME] [--out-root DIR] [--dest DIR]

Kinds (the experiment's `table.kind`):
  overall         rows methods; columns scenario x metrics, at the first test density (Table II)
  ablation        rows methods; columns metrics on the first scenario (Table III; nAUC from the
                  training curve over the budget)
  horizon         as ablation (the ARC-CL horizon sweep: one method per K)
  generalization  rows scenario x test density; columns method x metrics (Table IV)
  curves          as overall (the training curves are analysis.figures' business)
A cell of a run that has not finished is "–" and the manifest lists what is missing.
"""
import argparse
import json
import math
import sys
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from analysis import experiment as exp_mod
from analysis.run import REPO, density_tag, plan
from analysis.rundir import RunDirError, eval_records, normalized_auc

BOOTSTRAP_RESAMPLES = 10000


def bootstrap_ci(values: List[float], seed: int = 0, level: float = 0.95):
    """The percentile bootstrap interval of the mean (BOOTSTRAP_RESAMPLES resamples, seeded); a
    single value gives (v, v)."""
    x = np.asarray(values, dtype=float)
    if len(x) < 2:
        return (float(x[0]), float(x[0])) if len(x) else (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, len(x), size=(BOOTSTRAP_RESAMPLES, len(x)))].mean(axis=1)
    lo, hi = np.percentile(means, [100 * (1 - level) / 2, 100 * (1 + level) / 2])
    return float(lo), float(hi)


def run_value(run, metric: str, density) -> Optional[float]:
    """One run's value of `metric` (analysis.experiment.METRICS) at test density `density`, or None."""
    key, scale = exp_mod.METRICS[metric]
    if metric == "nAUC":
        recs = eval_records(run.train_dir) if run.train_dir is not None else None  # idm-mobil: no training
        return normalized_auc(recs, run.budget.steps) if recs else None
    s = run.test_summary(density)
    if s is None:
        return None
    return float(s[key]["mean"]) * scale


def cell(runs, metric: str, density) -> Dict:
    vals, dirs, missing = [], [], []
    for r in runs:
        v = run_value(r, metric, density)
        src = str((r.train_dir or r.dir) if metric == "nAUC" else r.test_dir(density))
        if v is None:
            missing.append(src)
        else:
            vals.append(v)
            dirs.append(src)
    out = {"metric": metric, "runs": dirs, "values": vals, "missing": missing}
    if vals:
        out["mean"] = float(np.mean(vals))
        out["std"] = float(np.std(vals))  # population std over seeds, as the per-seed spread
        out["ci95"] = list(bootstrap_ci(vals))
    return out


def fmt(c: Dict, latex: bool) -> str:
    if "mean" not in c:
        return "–" if not latex else "--"
    pm = r" \pm " if latex else " ± "
    s = f"{c['mean']:.2f}{pm}{c['std']:.2f}"
    return f"${s}$" if latex else s


def build(e: exp_mod.Experiment, budget: exp_mod.Budget, out_root: Path) -> Dict:
    """The table as rows of cells (each with its runs), for every kind."""
    runs = plan(e, budget, out_root)
    by = {}
    for r in runs:
        by.setdefault((r.scenario_name, r.method.label), []).append(r)
    kind, metrics = e.table["kind"], e.table["metrics"]
    scen = [Path(s).stem for s in e.scenarios]
    labels = [m.label for m in e.methods]
    t = {"experiment": e.name, "file": e.file, "budget": budget.name, "steps": budget.steps, "kind": kind,
         "metrics": metrics, "seeds": e.seeds_of(budget)}
    if kind == "generalization":
        t["columns"] = [[m, k] for m in labels for k in metrics]
        t["rows"] = [{"name": [s, density_tag(d)],
                      "cells": [cell(by[(s, m)], k, d) for m in labels for k in metrics]}
                     for s in scen for d in e.test_densities]
    elif kind in ("ablation", "horizon"):
        t["columns"] = [[k] for k in metrics]
        t["rows"] = [{"name": [m], "cells": [cell(by[(scen[0], m)], k, e.test_densities[0]) for k in metrics]}
                     for m in labels]
    else:
        t["columns"] = [[s, k] for s in scen for k in metrics]
        t["rows"] = [{"name": [m], "cells": [cell(by[(s, m)], k, e.test_densities[0]) for s in scen for k in metrics]}
                     for m in labels]
    return t


def markdown(t: Dict) -> str:
    head = ["scenario / density" if t["kind"] == "generalization" else "method"]
    head += [" ".join(c) for c in t["columns"]]
    lines = [f"{t['experiment']} at budget {t['budget']} ({t['steps']} env steps), mean ± std over seeds {t['seeds']}",
             "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in t["rows"]:
        lines.append("| " + " | ".join([" ".join(row["name"])] + [fmt(c, False) for c in row["cells"]]) + " |")
    return "\n".join(lines) + "\n"


def latex(t: Dict) -> str:
    """booktabs, grouped column headers as in the paper (a \\cmidrule under each group)."""
    esc = lambda s: str(s).replace("_", r"\_").replace("%", r"\%")
    nlead = 2 if t["kind"] == "generalization" else 1
    groups = []
    for c in t["columns"]:
        g = c[0] if len(c) > 1 else ""
        if groups and groups[-1][0] == g:
            groups[-1][1] += 1
        else:
            groups.append([g, 1])
    out = [r"\begin{tabular}{" + "l" * nlead + "c" * len(t["columns"]) + "}", r"\toprule"]
    if any(g for g, _ in groups):
        out.append(" & " * nlead + " & ".join(rf"\multicolumn{{{n}}}{{c}}{{\textbf{{{esc(g)}}}}}" for g, n in groups) + r" \\")
        col, rules = nlead + 1, []
        for _, n in groups:
            rules.append(rf"\cmidrule(lr){{{col}-{col + n - 1}}}")
            col += n
        out.append("".join(rules))
    lead = ["Scenario", "Density"] if nlead == 2 else ["Method"]
    out.append(" & ".join(lead + [esc(c[-1]) for c in t["columns"]]) + r" \\")
    out.append(r"\midrule")
    for row in t["rows"]:
        out.append(" & ".join([esc(x) for x in row["name"]] + [fmt(c, True) for c in row["cells"]]) + r" \\")
    out += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m analysis.tables", description=__doc__.split("\n\n")[0])
    ap.add_argument("experiment")
    ap.add_argument("--budget")
    ap.add_argument("--out-root", default=str(REPO / "runs" / "experiments"), help="root of the run folders (as analysis.run --out)")
    ap.add_argument("--dest", help="folder for table.md, table.tex, manifest.json (default: the experiment's run folder)")
    a = ap.parse_args(argv)
    loaded = exp_mod.load_for_command(a.experiment, a.budget)
    if loaded is None:
        return 2
    e, budget = loaded
    try:
        t = build(e, budget, Path(a.out_root))
    except RunDirError as err:
        print(f"analysis.tables: {err}", file=sys.stderr)
        return 2
    dest = Path(a.dest) if a.dest else Path(a.out_root) / e.name / budget.name
    dest.mkdir(parents=True, exist_ok=True)
    (dest / "table.md").write_text(markdown(t))
    (dest / "table.tex").write_text(latex(t))
    (dest / "manifest.json").write_text(json.dumps(t, indent=1) + "\n")
    print(markdown(t))
    missing = sum(len(c["missing"]) for row in t["rows"] for c in row["cells"])
    if missing:
        print(f"analysis.tables: {missing} run values missing (runs not finished; listed in {dest / 'manifest.json'})")
    print(f"analysis.tables: wrote {dest}/table.md, table.tex, manifest.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
