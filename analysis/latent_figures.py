#!/usr/bin/python3
"""Latent cross-correlation matrices of world-model agents (the paper's "latent representation
structure" figure), from the latent traces of `lidarad eval --trace-latent FILE`:

    /usr/bin/python3 -m analysis.latent_figures LABEL=LATENT.csv [LABEL=LATENT.csv ...] [--dest DIR]

For each agent, the latent state the policy reads at every evaluated step (a world model's
deterministic state h_t, one row per step) is standardised per dimension over all the steps of
the file, and the normalised cross-correlation matrix C = Z^T Z / N (N steps, Z the standardised
[N, D] matrix; the paper's eq. for C with both views equal) is drawn as a heat map, one panel per
agent. Dimensions that never change (standard deviation below 1e-6) have no correlation and are
left out; their number is printed. The redundancy figures printed and written to
`latent_correlation.json`: the mean |C_ij| over i != j and the share of pairs with |C_ij| > 0.5.
Lower means less redundant dimensions (the paper's reading: a more diagonal pattern).

Caveats, as computed here: the steps of an episode are not independent samples (consecutive
states are alike), so the matrices describe the states the agent visited in these episodes, not a
population; compare agents on the same scenario, seeds and number of steps.
"""
import argparse
import csv
import json
import sys
from pathlib import Path
from typing import Dict, List

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis.trace_figures import TraceError, labelled_files, save  # noqa: E402

matplotlib.rcParams["svg.fonttype"] = "none"
CONSTANT_STD = 1e-6  # a dimension whose standard deviation over the steps is below this is constant


class LatentError(ValueError):
    """A latent trace that is not what `lidarad eval --trace-latent` writes (the message names file:line)."""


def read_latent(path) -> np.ndarray:
    """The [N, D] latent rows of a `--trace-latent` CSV (columns seed, step, h0 ... h{D-1})."""
    path = Path(path)
    try:
        f = path.open(newline="")
    except OSError as e:
        raise LatentError(f"{path}: cannot read the latent trace ({e.strerror})") from None
    with f:
        reader = csv.reader(f)
        header = next(reader, None)
        if not header or header[:2] != ["seed", "step"] or len(header) < 3 or not header[2].startswith("h"):
            raise LatentError(f"{path}:1: not a lidarad eval --trace-latent file (expected columns seed,step,h0,...)")
        rows = []
        for row in reader:
            if len(row) != len(header):
                raise LatentError(f"{path}:{reader.line_num}: expected {len(header)} values, got {len(row)}")
            try:
                rows.append([float(v) for v in row[2:]])
            except ValueError:
                raise LatentError(f"{path}:{reader.line_num}: expected numbers") from None
    if len(rows) < 2:
        raise LatentError(f"{path}: a correlation needs at least 2 steps, the file holds {len(rows)}")
    return np.array(rows)


def correlation(latent: np.ndarray) -> dict:
    """The normalised cross-correlation of the non-constant dimensions of [N, D] `latent`."""
    std = latent.std(axis=0)
    keep = std >= CONSTANT_STD
    z = (latent[:, keep] - latent[:, keep].mean(axis=0)) / std[keep]
    c = z.T @ z / latent.shape[0]
    d = c.shape[0]
    off = np.abs(c[~np.eye(d, dtype=bool)]) if d > 1 else np.zeros(0)
    return {"matrix": c, "steps": int(latent.shape[0]), "dims": int(latent.shape[1]),
            "constant_dims": int((~keep).sum()),
            "mean_abs_offdiag": float(off.mean()) if off.size else float("nan"),
            "share_abs_offdiag_gt_0.5": float((off > 0.5).mean()) if off.size else float("nan")}


def figure(results: Dict[str, dict], dest: Path) -> List[Path]:
    n = len(results)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n + 0.8, 4.2), squeeze=False)
    im = None
    for ax, (label, r) in zip(axes[0], results.items()):
        im = ax.imshow(r["matrix"], cmap="RdBu_r", vmin=-1, vmax=1, interpolation="nearest")
        ax.set_title(f"{label}\nmean |C_ij| (i≠j) = {r['mean_abs_offdiag']:.3f}", fontsize=9)
        ax.set_xlabel("latent dimension")
        ax.set_ylabel("latent dimension")
    fig.colorbar(im, ax=list(axes[0]), label="normalised cross-correlation", shrink=0.85)
    fig.suptitle("Latent cross-correlation", y=1.06)
    return save(fig, dest, "latent_correlation")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m analysis.latent_figures", description=__doc__.split("\n\n")[0])
    ap.add_argument("latents", nargs="+", metavar="LABEL=FILE", help="a latent trace of lidarad eval --trace-latent")
    ap.add_argument("--dest", help="folder for the figure and the JSON (default: beside the first file)")
    a = ap.parse_args(argv)
    try:
        files = labelled_files(a.latents, "the latent traces")
        results = {label: correlation(read_latent(path)) for label, path in files.items()}
        dest = Path(a.dest) if a.dest else Path(next(iter(files.values()))).resolve().parent
        written = figure(results, dest)
    except (LatentError, TraceError) as err:
        print(f"analysis.latent_figures: {err}", file=sys.stderr)
        return 2
    summary = {label: {k: v for k, v in r.items() if k != "matrix"} | {"file": files[label]}
               for label, r in results.items()}
    (dest / "latent_correlation.json").write_text(json.dumps(summary, indent=2) + "\n")
    print("| agent | steps | dims | constant dims | mean abs C_ij (i≠j) | share abs C_ij > 0.5 |")
    print("|---|---:|---:|---:|---:|---:|")
    for label, r in results.items():
        print(f"| {label} | {r['steps']} | {r['dims']} | {r['constant_dims']} | {r['mean_abs_offdiag']:.3f} "
              f"| {r['share_abs_offdiag_gt_0.5']:.3f} |")
    for p in written + [dest / "latent_correlation.json"]:
        print(f"analysis.latent_figures: wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
